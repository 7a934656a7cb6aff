//! The Jacobians of Eq 12: the contact points' `J_λ` and the centre of mass's `J_com`, in the
//! components that forces have in the model (x, z planar; x, y, z in 3D).

use sturdy_contact::{contact_positions, force_dim, ContactPoint};
use sturdy_dynamics::{com_jacobian, forward_kinematics, frame_jacobian, Data};
use sturdy_model::Model;
use sturdy_spatial::Real;

/// Components of the CoM push `κ`: 2 (x, z) in a planar model, 3 (x, y, z) otherwise.
pub fn kappa_dim(model: &Model) -> usize {
    force_dim(model)
}

/// `J_λ` and `J_com` at one configuration, row-major.
#[derive(Clone, Debug)]
pub struct ForceJacobians<T> {
    /// `(nc · dim) x nv`: row `c · dim + i` is component `i` of contact `c`'s velocity.
    pub contacts: Vec<T>,
    /// `dim x nv`: the CoM velocity's components.
    pub com: Vec<T>,
    /// Velocity dimension.
    pub nv: usize,
    /// Force components per point (2 or 3).
    pub dim: usize,
}

/// The world rows kept for a force of `dim` components (planar: x and z).
fn kept_rows(dim: usize) -> &'static [usize] {
    if dim == 2 {
        &[0, 2]
    } else {
        &[0, 1, 2]
    }
}

/// `J_λ` of every contact point and `J_com` at `q`. A point at offset `r` (world) from its
/// frame's origin moves with `v_o + ω × r`, so its rows are the frame's linear rows minus
/// `[r]× J_ω`.
pub fn force_jacobians<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
) -> ForceJacobians<T> {
    let (nv, dim) = (model.nv, force_dim(model));
    let rows = kept_rows(dim);
    forward_kinematics(model, data, q);
    let points = contact_positions(model, data, contacts, q);
    let origins: Vec<ContactPoint> = contacts
        .iter()
        .map(|c| ContactPoint {
            offset: [0.0; 3],
            ..c.clone()
        })
        .collect();
    let origins = contact_positions(model, data, &origins, q);
    let mut frame = vec![T::zero(); 6 * nv];
    let mut jc = Vec::with_capacity(contacts.len() * dim * nv);
    for (c, point) in contacts.iter().enumerate() {
        frame_jacobian(model, data, point.frame, &mut frame);
        let r = points[c] - origins[c];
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
                jc.push(lin + turn);
            }
        }
    }
    let mut com3 = vec![T::zero(); 3 * nv];
    com_jacobian(model, data, q, &mut com3);
    let com = rows
        .iter()
        .flat_map(|&row| com3[row * nv..(row + 1) * nv].iter().copied())
        .collect();
    ForceJacobians {
        contacts: jc,
        com,
        nv,
        dim,
    }
}
