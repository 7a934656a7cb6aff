//! The exact robustness metric at a fixed knot (Eq 29: Eq 30 without smoothing and slack),
//! solved as a second-order-cone program by Clarabel, and the SUF direction (Eq 32-36).

use crate::jacobians::{force_jacobians, kappa_dim, ForceJacobians};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use sturdy_contact::{force_dim, friction_cone, ContactPoint};
use sturdy_dynamics::Data;
use sturdy_model::Model;
use thiserror::Error;

/// What the metric needs to know about the robot and its limits.
#[derive(Clone, Copy, Debug)]
pub struct SufProblem<'a> {
    /// The robot.
    pub model: &'a Model,
    /// Contact points, in the order of the force vector.
    pub contacts: &'a [ContactPoint],
    /// Friction coefficient of Eq 8.
    pub friction: f64,
    /// Symmetric torque limit per actuated dof (order of [`Model::actuated_dofs`]);
    /// `f64::INFINITY` for an unlimited one.
    pub torque_limit: &'a [f64],
}

impl SufProblem<'_> {
    /// The unactuated velocity indices (the floating base): the rows of Eq 24.
    pub fn unactuated(&self) -> Vec<usize> {
        let act = self.model.actuated_dofs();
        (0..self.model.nv).filter(|i| !act.contains(i)).collect()
    }
    /// `(actuator index, dof)` of the actuated dofs with a finite torque limit.
    pub fn limited_actuators(&self) -> Vec<(usize, usize)> {
        self.model
            .actuated_dofs()
            .into_iter()
            .enumerate()
            .filter(|&(i, _)| self.torque_limit[i].is_finite())
            .collect()
    }
}

/// The planned state of one knot.
#[derive(Clone, Copy, Debug)]
pub struct KnotState<'a> {
    /// Coordinates.
    pub q: &'a [f64],
    /// Actuated torques.
    pub u: &'a [f64],
    /// Contact forces, `dim` per contact.
    pub lambda: &'a [f64],
    /// Whether each contact is in stance.
    pub stance: &'a [bool],
}

/// The metric at one knot.
#[derive(Clone, Debug, PartialEq)]
pub struct KnotRobustness {
    /// `ρ`: the radius of the largest ball of CoM pushes absorbed by linear changes of the
    /// torques and contact forces (N).
    pub rho: f64,
    /// `K̄_λ` (row-major, `nc · dim` rows, `nκ` columns; 0 for contacts off the ground).
    pub kbar: Vec<f64>,
    /// The SUF direction `ξ` (Eq 32), unit; `None` where `ρ = 0`.
    pub direction: Option<Vec<f64>>,
    /// The limit the SUF meets (`"torque <actuator>"` or `"friction <contact> <row>"`).
    pub binding: Option<String>,
}

/// What can go wrong in the conic sub-problems.
#[derive(Debug, Error)]
pub enum RobustError {
    /// Clarabel did not solve the problem.
    #[error("the conic solver ended with status {0}")]
    Conic(String),
    /// Clarabel rejected the problem data.
    #[error("the conic solver rejected the problem: {0}")]
    Setup(String),
}

/// Whether the contacts in stance can balance a CoM push of any direction through the
/// unactuated dofs, i.e. whether `J_λ,appᵀ` (restricted to the stance points) has full row
/// rank. Where it has not (one point in stance, or a 3D foot on a line of points), Eq 24 has
/// more independent equations than `K̄_λ` has free entries: it forces `ρ = 0` and its rows
/// are linearly dependent, so the robust NLP fixes `ρ = 0` there instead.
pub fn resists_every_direction(problem: &SufProblem, q: &[f64], stance: &[bool]) -> bool {
    let model = problem.model;
    let mut data = Data::<f64>::new(model);
    let jac = force_jacobians(model, &mut data, problem.contacts, q);
    let unact = problem.unactuated();
    let dim = force_dim(model);
    let cols: Vec<usize> = (0..problem.contacts.len())
        .filter(|&c| stance[c])
        .flat_map(|c| (0..dim).map(move |l| c * dim + l))
        .collect();
    if cols.len() < unact.len() {
        return false;
    }
    let m = nalgebra::DMatrix::from_fn(unact.len(), cols.len(), |i, j| {
        jac.contacts[cols[j] * jac.nv + unact[i]]
    });
    let sv = m.singular_values();
    let max = sv.iter().cloned().fold(0.0f64, f64::max);
    sv.iter().filter(|&&s| s > 1e-9 * max.max(1e-300)).count() == unact.len()
}

/// A sparse matrix under construction, as triplets.
#[derive(Default)]
pub(crate) struct Triplets {
    pub rows: Vec<usize>,
    pub cols: Vec<usize>,
    pub vals: Vec<f64>,
    pub b: Vec<f64>,
}

impl Triplets {
    pub fn push(&mut self, row: usize, col: usize, v: f64) {
        if v != 0.0 {
            self.rows.push(row);
            self.cols.push(col);
            self.vals.push(v);
        }
    }
    /// Starts a new row with right-hand side `b`; returns its index.
    pub fn row(&mut self, b: f64) -> usize {
        self.b.push(b);
        self.b.len() - 1
    }
    pub fn matrix(&self, n: usize) -> CscMatrix<f64> {
        CscMatrix::new_from_triplets(
            self.b.len(),
            n,
            self.rows.clone(),
            self.cols.clone(),
            self.vals.clone(),
        )
    }
}

/// Solves `min qᵀx` subject to `A x + s = b`, `s ∈ cones` with Clarabel; `lenient` accepts
/// a solve that stalled for lack of progress.
pub(crate) fn solve_conic(
    q: &[f64],
    a: &Triplets,
    cones: &[SupportedConeT<f64>],
    lenient: bool,
) -> Result<Vec<f64>, RobustError> {
    let n = q.len();
    let p = CscMatrix::zeros((n, n));
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| RobustError::Setup(format!("{e:?}")))?;
    let mut solver = DefaultSolver::new(&p, q, &a.matrix(n), &a.b, cones, settings)
        .map_err(|e| RobustError::Setup(format!("{e}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
        // Stalled at (nearly) the optimum: acceptable for the metric, which is reported, not
        // for the check, which must prove what it says.
        SolverStatus::InsufficientProgress if lenient => Ok(solver.solution.x.clone()),
        s => Err(RobustError::Conic(format!("{s:?}"))),
    }
}

/// The coefficients `a_i` of the friction-cone rows (Eq 8) for a force of `dim` components.
pub(crate) fn cone_rows(dim: usize, mu: f64) -> Vec<Vec<f64>> {
    let per_axis: Vec<Vec<f64>> = (0..dim)
        .map(|l| {
            let mut e = vec![0.0; dim];
            e[l] = 1.0;
            friction_cone(&e, mu)
        })
        .collect();
    (0..per_axis[0].len())
        .map(|i| per_axis.iter().map(|r| r[i]).collect())
        .collect()
}

/// The exact metric at one knot: `max ρ` subject to Eq 24, `‖K̄_u,i‖ <= ū_i − |u_i|` (Eq 21
/// with Eq 23) and `‖a_i K̄_λ,c‖ <= −a_i λ_c` (Eq 22) for the contacts in stance, `ρ >= 0`:
/// a second-order-cone program in `(K̄_λ, ρ)`, without the smoothing `ε` or the slack that
/// the NLP needs. Margins that the trajectory violates count as 0.
pub fn suf_radius(problem: &SufProblem, knot: &KnotState) -> Result<KnotRobustness, RobustError> {
    let model = problem.model;
    let mut data = Data::<f64>::new(model);
    let jac = force_jacobians(model, &mut data, problem.contacts, knot.q);
    exact_metric(problem, knot, &jac)
}

fn exact_metric(
    problem: &SufProblem,
    knot: &KnotState,
    jac: &ForceJacobians<f64>,
) -> Result<KnotRobustness, RobustError> {
    let model = problem.model;
    let (nv, dim, nk) = (model.nv, force_dim(model), kappa_dim(model));
    let nc = problem.contacts.len();
    let stance: Vec<usize> = (0..nc).filter(|&c| knot.stance[c]).collect();
    // Variables: K̄ rows of the stance contacts (row-major), then ρ.
    let var = |pos: usize, l: usize, j: usize| (pos * dim + l) * nk + j;
    let n = stance.len() * dim * nk + 1;
    let rho = n - 1;
    let mut a = Triplets::default();
    let mut cones = Vec::new();
    // G[r, j] coefficients on the variables.
    let g_row = |a: &mut Triplets, row: usize, r: usize, j: usize, sign: f64| {
        for (pos, &c) in stance.iter().enumerate() {
            for l in 0..dim {
                a.push(
                    row,
                    var(pos, l, j),
                    sign * jac.contacts[(c * dim + l) * nv + r],
                );
            }
        }
        a.push(row, rho, sign * jac.com[j * nv + r]);
    };
    // Eq 24.
    let unact = problem.unactuated();
    for &r in &unact {
        for j in 0..nk {
            let row = a.row(0.0);
            g_row(&mut a, row, r, j, 1.0);
        }
    }
    cones.push(SupportedConeT::ZeroConeT(unact.len() * nk));
    // ρ >= 0.
    let row = a.row(0.0);
    a.push(row, rho, -1.0);
    cones.push(SupportedConeT::NonnegativeConeT(1));
    // Torque rows: (ū − |u|, −G[dof]) in the second-order cone: s = b − A x.
    let limited = problem.limited_actuators();
    for &(i, dof) in &limited {
        a.row((problem.torque_limit[i] - knot.u[i].abs()).max(0.0));
        for j in 0..nk {
            let row = a.row(0.0);
            g_row(&mut a, row, dof, j, 1.0);
        }
        cones.push(SupportedConeT::SecondOrderConeT(1 + nk));
    }
    // Friction rows: (−a_i λ_c, a_i K̄_c).
    let rows = cone_rows(dim, problem.friction);
    for (pos, &c) in stance.iter().enumerate() {
        let lc = &knot.lambda[c * dim..(c + 1) * dim];
        for ai in &rows {
            let margin: f64 = -ai.iter().zip(lc).map(|(x, y)| x * y).sum::<f64>();
            a.row(margin.max(0.0));
            for j in 0..nk {
                let row = a.row(0.0);
                for (l, &coef) in ai.iter().enumerate() {
                    a.push(row, var(pos, l, j), -coef);
                }
            }
            cones.push(SupportedConeT::SecondOrderConeT(1 + nk));
        }
    }
    let mut cost = vec![0.0; n];
    cost[rho] = -1.0;
    let x = solve_conic(&cost, &a, &cones, true)?;
    let rho_value = x[rho].max(0.0);
    let mut kbar = vec![0.0; nc * dim * nk];
    for (pos, &c) in stance.iter().enumerate() {
        for l in 0..dim {
            for j in 0..nk {
                kbar[(c * dim + l) * nk + j] = x[var(pos, l, j)];
            }
        }
    }
    // The SUF direction (Eq 32-36): the limit with the least room left; the push along its
    // normal in κ-space, ξ = w/‖w‖ with w = a_i K̄ (signed for the torque row that is closer
    // to its limit), reaches it at |κ| = ρ.
    let mut best: Option<(f64, Vec<f64>, String)> = None;
    if rho_value > 1e-9 {
        let g = crate::margins::disturbance_map(jac, &kbar, rho_value);
        let mut consider = |gap: f64, w: Vec<f64>, name: String| {
            if best.as_ref().is_none_or(|b| gap < b.0) {
                best = Some((gap, w, name));
            }
        };
        for &(i, dof) in &limited {
            let sign = if knot.u[i] >= 0.0 { 1.0 } else { -1.0 };
            let w: Vec<f64> = (0..nk).map(|j| -sign * g[dof * nk + j]).collect();
            let margin = (problem.torque_limit[i] - knot.u[i].abs()).max(0.0);
            consider(margin - norm(&w), w, format!("torque {}", i));
        }
        for &c in &stance {
            let lc = &knot.lambda[c * dim..(c + 1) * dim];
            for (r, ai) in rows.iter().enumerate() {
                let margin: f64 = -ai.iter().zip(lc).map(|(x, y)| x * y).sum::<f64>();
                let w: Vec<f64> = (0..nk)
                    .map(|j| (0..dim).map(|l| ai[l] * kbar[(c * dim + l) * nk + j]).sum())
                    .collect();
                let name = format!("friction {} {}", problem.contacts[c].name, r);
                consider(margin.max(0.0) - norm(&w), w, name);
            }
        }
    }
    let (direction, binding) = match best {
        Some((_, w, name)) if norm(&w) > 0.0 => {
            let nw = norm(&w);
            (Some(w.iter().map(|x| x / nw).collect()), Some(name))
        }
        _ => (None, None),
    };
    Ok(KnotRobustness {
        rho: rho_value,
        kbar,
        direction,
        binding,
    })
}

pub(crate) fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}
