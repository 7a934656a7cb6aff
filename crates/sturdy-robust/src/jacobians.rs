//! The Jacobians of Eq 12: the contact points' `J_λ` and the centre of mass's `J_com`, in the
//! components that forces have in the model (x, z planar; x, y, z in 3D).

use sturdy_contact::{contact_jacobians, force_dim, ContactPoint};
use sturdy_dynamics::{com_jacobian, Data};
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

/// `J_λ` of every contact point ([`contact_jacobians`] in the force's rows) and `J_com` at
/// `q`.
pub fn force_jacobians<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    contacts: &[ContactPoint],
    q: &[T],
) -> ForceJacobians<T> {
    let (nv, dim) = (model.nv, force_dim(model));
    let rows = kept_rows(dim);
    let jc = contact_jacobians(model, data, contacts, q, rows);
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
