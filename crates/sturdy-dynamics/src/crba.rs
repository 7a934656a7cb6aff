//! Composite rigid-body algorithm: the joint-space mass matrix `M(q)`.

use crate::data::{with_ws, Buffers, Data};
use crate::kinematics::{project_force, update_joint, JointSpace};
use sturdy_model::Model;
use sturdy_spatial::Real;

/// The joint-space mass matrix `M(q)` of Eq 1 (Featherstone's CRBA), into
/// [`Data::mass_matrix`] (row-major, both triangles).
///
/// ```
/// use sturdy_dynamics::{crba, Data};
/// use sturdy_model::{load_urdf_file, neutral, ModelOptions};
/// let model = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/planar_biped.urdf"),
///                            ModelOptions::default()).unwrap();
/// let mut data = Data::<f64>::new(&model);
/// let m = crba(&model, &mut data, &neutral(&model));
/// let x = model.joint_index("base_x").unwrap();
/// assert!((m[x * model.nv + x] - 80.0).abs() < 1e-9); // the whole mass moves with base_x
/// ```
pub fn crba<'d, T: Real>(model: &Model, data: &'d mut Data<T>, q: &[T]) -> &'d [T] {
    let m = &mut data.mass_matrix;
    with_ws!(data, ws => crba_impl(model, ws, m, q));
    &data.mass_matrix
}

fn crba_impl<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    m: &mut [T],
    q: &[T],
) {
    let nv = model.nv;
    for i in 0..model.nbodies() {
        update_joint(model, ws, i, q);
        ws.ycrb[i] = ws.inertia[i];
    }
    // A joint that follows another shares its column (M = Gᵀ M_joints G): entries are then
    // added up. Otherwise each is written once, and those between dofs on different branches
    // stay at the zero that Data::new put there.
    let add = model.has_followers();
    if add {
        m.iter_mut().for_each(|x| *x = T::zero());
    }
    let put = |m: &mut [T], i: usize, x: T| {
        if add {
            m[i] += x;
        } else {
            m[i] = x;
        }
    };
    for i in (0..model.nbodies()).rev() {
        let j = &model.joints[i];
        for d in 0..j.nv() {
            let k = j.idx_v + d;
            // F = Ycrb S_k, carried up the tree; each ancestor dof l gets M[l][k] = S_l · F.
            let mut f = S::inertia_mul(&ws.ycrb[i], &ws.subspace[j.idx_s + d]);
            if let Some(follows) = j.follows {
                f = S::scale_force(&f, T::from_f64(follows.multiplier));
            }
            project_force::<T, S>(&ws.subspace, j, &f, |l, x| put(m, l * nv + k, x));
            let mut b = i;
            while let Some(p) = model.joints[b].parent {
                f = S::link_act_force(&ws.li_m_i[b], &f);
                project_force::<T, S>(&ws.subspace, &model.joints[p], &f, |l, x| {
                    put(m, l * nv + k, x);
                    put(m, k * nv + l, x);
                });
                b = p;
            }
        }
        if let Some(p) = j.parent {
            let y = S::link_inertia_transformed(&ws.ycrb[i], &ws.li_m_i[i]);
            ws.ycrb[p] = ws.ycrb[p] + y;
        }
    }
}
