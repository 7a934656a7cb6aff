//! The independent check of a robustness radius: for a CoM push of a given direction, the
//! largest magnitude that *some* change of torques and contact forces absorbs with the motion
//! unchanged (`Sᵀ Δu + Σ J_cᵀ Δλ_c + J_comᵀ κ = 0`, torque limits, friction cones): one LP
//! per direction, solved by Clarabel. The contact Jacobians come from the inverse dynamics
//! with external forces (`J_cᵀ e = RNEA(q, 0, 0) − RNEA(q, 0, 0; f = e)`), not from the frame
//! Jacobians that the robust NLP traces, and no linear feedback `K` is assumed, so the radius
//! found here bounds `ρ` from above.

use crate::jacobians::kappa_dim;
use crate::metric::{cone_rows, solve_conic, KnotState, RobustError, SufProblem, Triplets};
use clarabel::solver::SupportedConeT;
use sturdy_contact::{contact_dynamics_residual, force_dim};
use sturdy_dynamics::{com_jacobian, Data};

/// A cap on the push magnitude (N), so that the LP stays bounded where nothing limits it.
const MAX_PUSH: f64 = 1e7;

/// The generalised forces of the check: `J_cᵀ` column per stance force component and `J_comᵀ`
/// column per push component, each of length nv.
struct Columns {
    contact: Vec<Vec<f64>>,
    com: Vec<Vec<f64>>,
}

fn columns(problem: &SufProblem, knot: &KnotState, stance_rows: &[usize]) -> Columns {
    let model = problem.model;
    let nv = model.nv;
    let nc = problem.contacts.len();
    let dim = force_dim(model);
    let mut data = Data::<f64>::new(model);
    let zeros_v = vec![0.0; nv];
    let zeros_u = vec![0.0; model.actuated_dofs().len()];
    // At rest with no torques: RNEA(q, 0, 0) − J_cᵀλ, so J_cᵀ e = residual(0) − residual(e).
    let mut residual = |lambda: &[f64]| {
        contact_dynamics_residual(
            model,
            &mut data,
            problem.contacts,
            knot.q,
            &zeros_v,
            &zeros_v,
            &zeros_u,
            lambda,
        )
    };
    let base = residual(&vec![0.0; nc * dim]);
    let contact = stance_rows
        .iter()
        .map(|&row| {
            let mut lambda = vec![0.0; nc * dim];
            lambda[row] = 1.0;
            let r = residual(&lambda);
            base.iter().zip(&r).map(|(b, x)| b - x).collect()
        })
        .collect();
    let mut j = vec![0.0; 3 * nv];
    com_jacobian(model, &mut data, knot.q, &mut j);
    let axes: &[usize] = if dim == 2 { &[0, 2] } else { &[0, 1, 2] };
    let com = axes
        .iter()
        .map(|&a| j[a * nv..(a + 1) * nv].to_vec())
        .collect();
    Columns { contact, com }
}

/// The largest `t >= 0` such that the push `κ = t d` (`d` of unit length, `nκ` components) is
/// absorbed at the knot by some `Δu`, `Δλ` (contacts off the ground keep `λ = 0`) within the
/// torque limits and friction cones. Margins that the trajectory violates count as 0.
pub fn largest_absorbable_push(
    problem: &SufProblem,
    knot: &KnotState,
    direction: &[f64],
) -> Result<f64, RobustError> {
    let model = problem.model;
    let (nv, dim) = (model.nv, force_dim(model));
    let nc = problem.contacts.len();
    let act = model.actuated_dofs();
    let nu = act.len();
    let stance_rows: Vec<usize> = (0..nc)
        .filter(|&c| knot.stance[c])
        .flat_map(|c| (0..dim).map(move |l| c * dim + l))
        .collect();
    let cols = columns(problem, knot, &stance_rows);
    // Variables: Δu (nu), Δλ (stance rows), t.
    let n = nu + stance_rows.len() + 1;
    let t = n - 1;
    let mut a = Triplets::default();
    // Equation of motion, unchanged: Sᵀ Δu + J_cᵀ Δλ + J_comᵀ d t = 0.
    for r in 0..nv {
        let row = a.row(0.0);
        if let Some(i) = act.iter().position(|&d| d == r) {
            a.push(row, i, 1.0);
        }
        for (k, col) in cols.contact.iter().enumerate() {
            a.push(row, nu + k, col[r]);
        }
        let push: f64 = (0..direction.len())
            .map(|j| cols.com[j][r] * direction[j])
            .sum();
        a.push(row, t, push);
    }
    let equalities = nv;
    let mut inequalities = 0;
    // Torque limits: ±(u + Δu) <= ū.
    for i in 0..nu {
        let lim = problem.torque_limit[i];
        if !lim.is_finite() {
            continue;
        }
        for sign in [1.0, -1.0] {
            let row = a.row((lim - sign * knot.u[i]).max(0.0));
            a.push(row, i, sign);
            inequalities += 1;
        }
    }
    // Friction cones: a_i (λ_c + Δλ_c) <= 0.
    let cone = cone_rows(dim, problem.friction);
    for c in (0..nc).filter(|&c| knot.stance[c]) {
        let lc = &knot.lambda[c * dim..(c + 1) * dim];
        let first = stance_rows
            .iter()
            .position(|&r| r == c * dim)
            .expect("the stance rows of a stance contact");
        for ai in &cone {
            let value: f64 = ai.iter().zip(lc).map(|(x, y)| x * y).sum();
            let row = a.row((-value).max(0.0));
            for (l, &coef) in ai.iter().enumerate() {
                a.push(row, nu + first + l, coef);
            }
            inequalities += 1;
        }
    }
    // 0 <= t <= MAX_PUSH.
    let row = a.row(0.0);
    a.push(row, t, -1.0);
    let row = a.row(MAX_PUSH);
    a.push(row, t, 1.0);
    inequalities += 2;
    let cones = [
        SupportedConeT::ZeroConeT(equalities),
        SupportedConeT::NonnegativeConeT(inequalities),
    ];
    let mut cost = vec![0.0; n];
    cost[t] = -1.0;
    let x = solve_conic(&cost, &a, &cones, false)?;
    Ok(x[t].max(0.0))
}

/// The outcome of [`check_radius`] at one knot.
#[derive(Clone, Debug, PartialEq)]
pub struct RadiusCheck {
    /// The radius checked.
    pub rho: f64,
    /// The smallest largest-absorbable push over the directions tried (refined between the
    /// sampled directions in a planar model): the true radius of the ball of absorbable
    /// pushes, up to the sampling.
    pub radius: f64,
    /// The direction of that push.
    pub worst_direction: Vec<f64>,
    /// Whether a push of `0.99 ρ` was absorbed in every direction tried.
    pub absorbed: bool,
}

/// Checks a radius `rho` at a knot against `directions` push directions (evenly spread on the
/// circle in a planar model, a Fibonacci sphere in 3D).
pub fn check_radius(
    problem: &SufProblem,
    knot: &KnotState,
    rho: f64,
    directions: usize,
) -> Result<RadiusCheck, RobustError> {
    let nk = kappa_dim(problem.model);
    let dirs: Vec<Vec<f64>> = if nk == 2 {
        (0..directions)
            .map(|k| {
                let th = 2.0 * std::f64::consts::PI * k as f64 / directions as f64;
                vec![th.cos(), th.sin()]
            })
            .collect()
    } else {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..directions)
            .map(|k| {
                let z = 1.0 - 2.0 * (k as f64 + 0.5) / directions as f64;
                let r = (1.0 - z * z).sqrt();
                let th = golden * k as f64;
                vec![r * th.cos(), r * th.sin(), z]
            })
            .collect()
    };
    let mut worst = (f64::INFINITY, 0usize);
    let mut absorbed = true;
    for (k, d) in dirs.iter().enumerate() {
        let r = largest_absorbable_push(problem, knot, d)?;
        if r < 0.99 * rho {
            absorbed = false;
        }
        if r < worst.0 {
            worst = (r, k);
        }
    }
    let mut radius = worst.0;
    let mut worst_direction = dirs[worst.1].clone();
    if nk == 2 && directions >= 3 {
        // Golden-section search for the minimum between the worst direction's neighbours.
        let step = 2.0 * std::f64::consts::PI / directions as f64;
        let centre = step * worst.1 as f64;
        let at = |th: f64| -> Result<f64, RobustError> {
            largest_absorbable_push(problem, knot, &[th.cos(), th.sin()])
        };
        let (mut lo, mut hi) = (centre - step, centre + step);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (at(x1)?, at(x2)?);
        for _ in 0..20 {
            if f1 < f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - g * (hi - lo);
                f1 = at(x1)?;
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + g * (hi - lo);
                f2 = at(x2)?;
            }
        }
        let (th, f) = if f1 < f2 { (x1, f1) } else { (x2, f2) };
        if f < radius {
            radius = f;
            worst_direction = vec![th.cos(), th.sin()];
        }
    }
    Ok(RadiusCheck {
        rho,
        radius,
        worst_direction,
        absorbed,
    })
}
