//! Recursive Newton-Euler algorithm: inverse dynamics `τ = M(q) a + h(q, v) - Σ Jᵢᵀ fᵢ`.

use crate::data::{with_ws, Buffers, Data};
use crate::kinematics::{joint_motion, project_force, update_joint, JointSpace};
use sturdy_model::Model;
use sturdy_spatial::{Force, Real};

/// Inverse dynamics (Featherstone's RNEA): the generalised forces `τ` that produce
/// accelerations `a` at `(q, v)` under gravity, into [`Data::tau`]. This is the left side of
/// Eq 1 of the thesis, `M(q) q̈ + C(q, q̇) q̇ + g(q)`.
///
/// ```
/// use sturdy_dynamics::{rnea, Data};
/// use sturdy_model::{load_urdf_file, neutral, ModelOptions};
/// let model = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/planar_biped.urdf"),
///                            ModelOptions::default()).unwrap();
/// let mut data = Data::<f64>::new(&model);
/// let (q, zero) = (neutral(&model), vec![0.0; model.nv]);
/// let tau = rnea(&model, &mut data, &q, &zero, &zero);
/// // Holding the robot still in the air: the vertical base force carries its weight.
/// let z = model.joint_index("base_z").unwrap();
/// assert!((tau[z] - 80.0 * 9.81).abs() < 1e-9);
/// ```
pub fn rnea<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
    a: &[T],
) -> &'d [T] {
    let tau = &mut data.tau;
    with_ws!(data, ws => rnea_impl(model, ws, tau, q, v, a, None));
    &data.tau
}

/// [`rnea`] with external forces: `fext[i]` acts on body `i`, expressed in the body frame
/// (force, and moment about the body origin). For a planar model only the in-plane components
/// count.
pub fn rnea_with_external_forces<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    fext: &[Force<T>],
) -> &'d [T] {
    let tau = &mut data.tau;
    with_ws!(data, ws => rnea_impl(model, ws, tau, q, v, a, Some(fext)));
    &data.tau
}

/// The nonlinear effects `h(q, v) = C(q, v) v + g(q)` (RNEA with zero acceleration).
pub fn nonlinear_effects<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
) -> &'d [T] {
    let tau = &mut data.tau;
    let zero: [T; 0] = [];
    with_ws!(data, ws => rnea_impl(model, ws, tau, q, v, &zero, None));
    &data.tau
}

/// The generalised gravity forces `g(q)` (RNEA with zero velocity and acceleration).
pub fn gravity_torques<'d, T: Real>(model: &Model, data: &'d mut Data<T>, q: &[T]) -> &'d [T] {
    let tau = &mut data.tau;
    let zero: [T; 0] = [];
    with_ws!(data, ws => rnea_impl(model, ws, tau, q, &zero, &zero, None));
    &data.tau
}

/// An empty `v` or `a` slice means zero (skips the work).
pub(crate) fn rnea_impl<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    tau: &mut [T],
    q: &[T],
    v: &[T],
    a: &[T],
    fext: Option<&[Force<T>]>,
) {
    let has_v = !v.is_empty();
    let has_a = !a.is_empty();
    for i in 0..model.nbodies() {
        let j = &model.joints[i];
        update_joint(model, ws, i, q);
        let x = ws.li_m_i[i];
        let (vp, ap) = match j.parent {
            Some(p) => (
                S::link_inv_act_motion(&x, &ws.v[p]),
                S::link_inv_act_motion(&x, &ws.a[p]),
            ),
            None => (
                S::motion_zero(),
                S::link_inv_act_motion(&x, &ws.minus_gravity),
            ),
        };
        let mut ai = ap;
        if has_a {
            ai = ai + joint_motion(ws, j, a);
        }
        let inertia = ws.inertia[i];
        let mut f;
        if has_v {
            let vj = joint_motion(ws, j, v);
            let vi = vp + vj;
            ai = ai + S::cross_motion(&vi, &vj);
            ws.v[i] = vi;
            f = S::inertia_mul(&inertia, &ai) + S::cross_force(&vi, &S::inertia_mul(&inertia, &vi));
        } else {
            ws.v[i] = S::motion_zero();
            f = S::inertia_mul(&inertia, &ai);
        }
        if let Some(fe) = fext {
            f = f - S::force_from_spatial(&fe[i]);
        }
        ws.a[i] = ai;
        ws.f[i] = f;
    }
    // A joint that follows another shares its coordinate: entries are then added up.
    let add = model.has_followers();
    if add {
        tau.iter_mut().for_each(|x| *x = T::zero());
    }
    for i in (0..model.nbodies()).rev() {
        let j = &model.joints[i];
        let f = ws.f[i];
        project_force::<T, S>(&ws.subspace, j, &f, |k, x| {
            if add {
                tau[k] += x;
            } else {
                tau[k] = x;
            }
        });
        if let Some(p) = j.parent {
            ws.f[p] = ws.f[p] + S::link_act_force(&ws.li_m_i[i], &f);
        }
    }
}
