//! The contact dynamics and kinematics, generic over `Real`.

use crate::point::ContactPoint;
use sturdy_dynamics::{
    aba_with_external_forces, forward_kinematics, forward_kinematics_motion, frame_acceleration,
    frame_jacobian, frame_placement, frame_velocity, rnea_with_external_forces, Data,
};
use sturdy_model::Model;
use sturdy_spatial::{Force, Real, Vec3};

/// A contact point's offset in its frame, as constants of the scalar type.
fn offset_of<T: Real>(point: &ContactPoint) -> Vec3<T> {
    let [x, y, z] = point.offset;
    Vec3::from_f64(Vec3::new(x, y, z))
}

/// The world force vector of contact `c` from its `dim` components (planar: x, z).
fn world_force<T: Real>(lambda: &[T], dim: usize) -> Vec3<T> {
    if dim == 2 {
        Vec3::new(lambda[0], T::zero(), lambda[1])
    } else {
        Vec3::new(lambda[0], lambda[1], lambda[2])
    }
}

/// The inverse-dynamics residual of Eq 1 with the contact forces and without κ:
/// `RNEA(q, v, a) − Sᵀu − Σ_c J_cᵀ λ_c` (nv rows). `u` holds the actuated dofs' torques in
/// the order of [`Model::actuated_dofs`]; `lambda` `dim` world-frame components per contact
/// point. The contact forces enter RNEA as external forces on their bodies (a force `λ` at
/// point `p` is the wrench `(λ, p × λ)` about the world origin), which is `J_cᵀ λ_c`.
#[allow(clippy::too_many_arguments)]
pub fn contact_dynamics_residual<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
    v: &[T],
    a: &[T],
    u: &[T],
    lambda: &[T],
) -> Vec<T> {
    let fext = contact_wrenches(model, data, contacts, q, lambda);
    let tau = rnea_with_external_forces(model, data, q, v, a, &fext).to_vec();
    let mut r = tau;
    for (i, &dof) in model.actuated_dofs().iter().enumerate() {
        r[dof] -= u[i];
    }
    r
}

/// Forward dynamics with the contact forces (Eq 2-3 of the thesis without κ): the
/// accelerations `q̈ = M⁻¹(Sᵀu + Σ J_cᵀ λ_c − h)`, by ABA with the contact forces as external
/// forces.
pub fn contact_forward_dynamics<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
    v: &[T],
    u: &[T],
    lambda: &[T],
) -> Vec<T> {
    let fext = contact_wrenches(model, data, contacts, q, lambda);
    let mut tau = vec![T::zero(); model.nv];
    for (i, &dof) in model.actuated_dofs().iter().enumerate() {
        tau[dof] = u[i];
    }
    aba_with_external_forces(model, data, q, v, &tau, &fext).to_vec()
}

/// The contact forces as body-frame wrenches on their bodies (for RNEA and ABA).
fn contact_wrenches<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
    lambda: &[T],
) -> Vec<Force<T>> {
    let dim = crate::force_dim(model);
    forward_kinematics(model, data, q);
    let mut fext = vec![Force::zero(); model.nbodies()];
    for (c, point) in contacts.iter().enumerate() {
        let (body, local) = point.on_body(model);
        let Some(b) = body else { continue };
        let x = data.body_placements[b];
        let p = x.act_point(&Vec3::from_f64(local));
        let f = world_force(&lambda[c * dim..(c + 1) * dim], dim);
        let world = Force::new(f, p.cross(&f));
        let body_force = x.inv_act_force(&world);
        fext[b] = Force::new(fext[b].lin + body_force.lin, fext[b].ang + body_force.ang);
    }
    fext
}

/// World positions of the contact points at `q` (3 components each).
pub fn contact_positions<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
) -> Vec<Vec3<T>> {
    forward_kinematics(model, data, q);
    contacts
        .iter()
        .map(|point| {
            let (body, local) = point.on_body(model);
            let l = Vec3::from_f64(local);
            match body {
                Some(b) => data.body_placements[b].act_point(&l),
                None => l,
            }
        })
        .collect()
}

/// The friction-cone rows `A_λ λ <= 0` of Eq 8 for one contact force, without the row
/// `−λ_z <= 0` (a variable bound): planar `[λ_x − μ λ_z, −λ_x − μ λ_z]`; in 3D the pyramid
/// inscribed in the cone, `±λ_x − μ/√2 λ_z`, `±λ_y − μ/√2 λ_z` (conservative: every force it
/// admits is inside the true cone).
pub fn friction_cone<T: Real>(lambda: &[T], mu: f64) -> Vec<T> {
    if lambda.len() == 2 {
        let m = T::from_f64(mu) * lambda[1];
        vec![lambda[0] - m, -lambda[0] - m]
    } else {
        let m = T::from_f64(mu / std::f64::consts::SQRT_2) * lambda[2];
        vec![lambda[0] - m, -lambda[0] - m, lambda[1] - m, -lambda[1] - m]
    }
}

/// World velocities of the contact points at `(q, v)` (3 components each): the frame
/// origin's velocity plus `ω × (R offset)`.
pub fn contact_velocities<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
    v: &[T],
) -> Vec<Vec3<T>> {
    let zero = vec![T::zero(); model.nv];
    forward_kinematics_motion(model, data, q, v, &zero);
    contacts
        .iter()
        .map(|point| {
            let m = frame_velocity(model, data, point.frame);
            let x = frame_placement(model, data, point.frame);
            let o = x.rot.mul_vec(&offset_of(point));
            m.lin + m.ang.cross(&o)
        })
        .collect()
}

/// The world rows `rows` (0 = x, 1 = y, 2 = z) of each contact point's Jacobian at `q`,
/// row-major: row `c · rows.len() + i` holds `∂p_c[rows[i]] / ∂q̇` (`nv` columns). A point at
/// offset `r` (world) from its frame's origin moves with `v_o + ω × r`, so its rows are the
/// frame's linear rows minus `[r]× J_ω`.
pub fn contact_jacobians<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
    rows: &[usize],
) -> Vec<T> {
    let nv = model.nv;
    forward_kinematics(model, data, q);
    let mut frame = vec![T::zero(); 6 * nv];
    let mut out = Vec::with_capacity(contacts.len() * rows.len() * nv);
    for point in contacts {
        frame_jacobian(model, data, point.frame, &mut frame);
        let x = frame_placement(model, data, point.frame);
        let r = x.rot.mul_vec(&offset_of(point));
        let (rx, ry, rz) = (r.x(), r.y(), r.z());
        let jw = |axis: usize, col: usize| frame[(3 + axis) * nv + col];
        for &row in rows {
            for col in 0..nv {
                let lin = frame[row * nv + col];
                // (ω × r) = −[r]× ω, row by row.
                let turn = match row {
                    0 => rz * jw(1, col) - ry * jw(2, col),
                    1 => rx * jw(2, col) - rz * jw(0, col),
                    _ => ry * jw(0, col) - rx * jw(1, col),
                };
                out.push(lin + turn);
            }
        }
    }
    out
}

/// World accelerations of the contact points at `(q, v, a)` (3 components each): the frame
/// origin's classical acceleration plus `α × r + ω × (ω × r)` for the offset `r = R offset`.
pub fn contact_accelerations<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
    v: &[T],
    a: &[T],
) -> Vec<Vec3<T>> {
    forward_kinematics_motion(model, data, q, v, a);
    contacts
        .iter()
        .map(|point| {
            let vel = frame_velocity(model, data, point.frame);
            let acc = frame_acceleration(model, data, point.frame);
            let x = frame_placement(model, data, point.frame);
            let r = x.rot.mul_vec(&offset_of(point));
            acc.lin + acc.ang.cross(&r) + vel.ang.cross(&vel.ang.cross(&r))
        })
        .collect()
}
