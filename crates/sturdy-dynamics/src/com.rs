//! Centre of mass: position, velocity, Jacobian; total mass.

use crate::data::{with_ws, Buffers, Data};
use crate::kinematics::{placement_pass, velocity_pass, JointSpace};
use sturdy_model::Model;
use sturdy_spatial::{Real, Vec3};

/// Total mass of the moving bodies.
pub fn total_mass(model: &Model) -> f64 {
    model.total_mass()
}

/// World first moment `m c` of body `i` (placements must be up to date).
pub(crate) fn world_first_moment<T: Real, S: JointSpace<T>>(
    ws: &Buffers<T, S>,
    i: usize,
) -> Vec3<T> {
    let x = S::transform_to_se3(&ws.o_m_i[i]);
    x.rot.mul_vec(&S::inertia_first_moment(&ws.inertia[i]))
        + x.trans.scale(S::inertia_mass(&ws.inertia[i]))
}

/// The centre of mass in world coordinates at `q`.
///
/// ```
/// use sturdy_dynamics::{center_of_mass, Data};
/// use sturdy_model::{load_urdf_file, neutral, ModelOptions};
/// let model = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/planar_biped.urdf"),
///                            ModelOptions::default()).unwrap();
/// let mut data = Data::<f64>::new(&model);
/// let c = center_of_mass(&model, &mut data, &neutral(&model));
/// assert!(c.z() > 0.0); // standing: the upper body lifts the CoM above the hip
/// ```
pub fn center_of_mass<T: Real>(model: &Model, data: &mut Data<T>, q: &[T]) -> Vec3<T> {
    let inv_m = T::from_f64(1.0 / model.total_mass());
    with_ws!(data, ws => total_first_moment(model, ws, q).scale(inv_m))
}

/// `Σ mᵢ cᵢ` in world coordinates at `q`.
pub(crate) fn total_first_moment<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    q: &[T],
) -> Vec3<T> {
    placement_pass(model, ws, q);
    let mut h = Vec3::zero();
    for i in 0..model.nbodies() {
        h += world_first_moment(ws, i);
    }
    h
}

/// The velocity of the centre of mass in world coordinates at `(q, v)`.
pub fn center_of_mass_velocity<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
) -> Vec3<T> {
    let inv_m = T::from_f64(1.0 / model.total_mass());
    with_ws!(data, ws => linear_momentum(model, ws, q, v).scale(inv_m))
}

fn linear_momentum<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    q: &[T],
    v: &[T],
) -> Vec3<T> {
    velocity_pass(model, ws, q, v);
    let mut p = Vec3::zero();
    for i in 0..model.nbodies() {
        let rot = S::transform_to_se3(&ws.o_m_i[i]).rot;
        p += rot.mul_vec(&body_linear_momentum(ws, i));
    }
    p
}

/// Linear momentum of body `i` in its own frame: `m v + ω × h` (h = m c).
fn body_linear_momentum<T: Real, S: JointSpace<T>>(ws: &Buffers<T, S>, i: usize) -> Vec3<T> {
    let v = S::motion_to_spatial(&ws.v[i]);
    let m = S::inertia_mass(&ws.inertia[i]);
    let h = S::inertia_first_moment(&ws.inertia[i]);
    v.lin.scale(m) + v.ang.cross(&h)
}

/// The Jacobian of the centre of mass, `d com / dt = J v`, 3 x nv row-major, into `out`.
pub fn com_jacobian<T: Real>(model: &Model, data: &mut Data<T>, q: &[T], out: &mut [T]) {
    with_ws!(data, ws => com_jacobian_impl(model, ws, q, out))
}

fn com_jacobian_impl<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    q: &[T],
    out: &mut [T],
) {
    let nv = model.nv;
    let inv_m = T::from_f64(1.0 / model.total_mass());
    placement_pass(model, ws, q);
    let n = model.nbodies();
    for i in 0..n {
        ws.subtree_h[i] = world_first_moment(ws, i);
        ws.subtree_m[i] = S::inertia_mass(&ws.inertia[i]);
    }
    for i in (0..n).rev() {
        if let Some(p) = model.joints[i].parent {
            let (h, m) = (ws.subtree_h[i], ws.subtree_m[i]);
            ws.subtree_h[p] += h;
            ws.subtree_m[p] += m;
        }
    }
    // A joint that follows another adds to the followed joint's column: entries are then
    // added up. Otherwise each column is written once.
    let add = model.has_followers();
    if add {
        out.iter_mut().for_each(|x| *x = T::zero());
    }
    for i in 0..n {
        let j = &model.joints[i];
        let scale = match j.follows {
            Some(f) => inv_m * T::from_f64(f.multiplier),
            None => inv_m,
        };
        for d in 0..j.nv() {
            let k = j.idx_v + d;
            // Every point of the subtree moves with lin + ang × x (world motion at the origin);
            // mass-weighted: m_sub lin + ang × h_sub.
            let s = S::act_motion(&ws.o_m_i[i], &ws.subspace[j.idx_s + d]);
            let sw = S::motion_to_spatial(&s);
            let col = (sw.lin.scale(ws.subtree_m[i]) + sw.ang.cross(&ws.subtree_h[i])).scale(scale);
            for r in 0..3 {
                if add {
                    out[r * nv + k] += col.0[r];
                } else {
                    out[r * nv + k] = col.0[r];
                }
            }
        }
    }
}
