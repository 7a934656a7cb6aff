//! The rows of the robustness term, generic over `Real` (traced into the robust NLP of Eq 31,
//! and evaluated in f64 by the checks).
//!
//! `K̄_λ` is stored row-major, one row per contact-force component (`c · dim + i`), one
//! column per component of the CoM push `κ` (Eq 27).

use crate::jacobians::ForceJacobians;
use sturdy_contact::friction_cone;
use sturdy_spatial::{smooth_norm, Real};

/// `G = J_λᵀ K̄_λ + J_comᵀ ρ` (nv x nκ, row-major): the generalised force that the changes of
/// the contact forces and the push itself (per unit of `κ/ρ`) exert. Eq 20 asks
/// `S K̄_u + G = 0`: its unactuated rows must vanish (Eq 24) and its actuated rows are the
/// torque changes `K̄_u = −G_act` (Eq 23).
pub fn disturbance_map<T: Real>(jac: &ForceJacobians<T>, kbar: &[T], rho: T) -> Vec<T> {
    let nv = jac.nv;
    let nk = jac.dim;
    let rows = jac.contacts.len() / nv.max(1);
    let mut g = vec![T::zero(); nv * nk];
    for r in 0..nv {
        for j in 0..nk {
            let mut s = jac.com[j * nv + r] * rho;
            for row in 0..rows {
                s += jac.contacts[row * nv + r] * kbar[row * nk + j];
            }
            g[r * nk + j] = s;
        }
    }
    g
}

/// Eq 24: the unactuated rows of `G`, which the contact forces alone must balance
/// (`n_unactuated · nκ` equalities `= 0`).
pub fn unactuated_balance<T: Real>(g: &[T], nk: usize, unactuated: &[usize]) -> Vec<T> {
    unactuated
        .iter()
        .flat_map(|&r| g[r * nk..(r + 1) * nk].iter().copied())
        .collect()
}

/// Eq 25 with the thesis's slack (Eq 30d): for each torque-limited actuated dof `dofs[i]`
/// with torque `u[i]`, the rows `u + ‖K̄_u,i‖ + s` and `−u + ‖K̄_u,i‖ + s`, each `<=` the
/// limit. `K̄_u,i = −G[dof]` (Eq 23).
pub fn torque_margins<T: Real>(
    g: &[T],
    nk: usize,
    dofs: &[usize],
    u: &[T],
    s: T,
    eps: f64,
) -> Vec<T> {
    let mut rows = Vec::with_capacity(2 * dofs.len());
    for (i, &dof) in dofs.iter().enumerate() {
        let n = smooth_norm(&g[dof * nk..(dof + 1) * nk], eps);
        rows.push(u[i] + n + s);
        rows.push(-u[i] + n + s);
    }
    rows
}

/// Eq 22 with the slack (Eq 30c) for one contact in stance: per friction-cone row `a_i`
/// (Eq 8), `a_i λ_c + ‖a_i K̄_λ,c‖ + s <= 0`. `kbar_c` holds the contact's `dim` rows of
/// `K̄_λ`.
pub fn friction_margins<T: Real>(
    lambda_c: &[T],
    kbar_c: &[T],
    nk: usize,
    mu: f64,
    s: T,
    eps: f64,
) -> Vec<T> {
    let dim = lambda_c.len();
    let base = friction_cone(lambda_c, mu);
    // a_i K̄_c, column by column: the cone rows are linear.
    let per_column: Vec<Vec<T>> = (0..nk)
        .map(|j| {
            let col: Vec<T> = (0..dim).map(|l| kbar_c[l * nk + j]).collect();
            friction_cone(&col, mu)
        })
        .collect();
    base.iter()
        .enumerate()
        .map(|(i, &b)| {
            let w: Vec<T> = per_column.iter().map(|c| c[i]).collect();
            b + smooth_norm(&w, eps) + s
        })
        .collect()
}
