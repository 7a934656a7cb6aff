//! The primal-dual barrier method with a filter line search (A. Wächter and L. T. Biegler, "On
//! the implementation of an interior-point filter line-search algorithm for large-scale
//! nonlinear programming", Math. Prog. 106(1), 2006; equation numbers below are theirs).
//!
//! Inequalities get slacks: `g_L <= g(x) <= g_U` with `g_L < g_U` becomes `g(x) - s = 0`,
//! `g_L <= s <= g_U`; equalities stay `g(x) - g_L = 0`. The primal vector is `w = (x, s)`.

use crate::barrier::{barrier, barrier_slope, complementarity_sum, norm_1, norm_inf, Bounds};
use crate::constants::C;
use crate::curvature::CurvatureSearch;
use crate::kkt::{Inertia, KktSolver};
use crate::line_search::{
    filter_test, fraction_to_boundary, primal_fraction_to_boundary, Reference, TrialPoint,
    Watchdog, WATCHDOG_TRIALS, WATCHDOG_TRIGGER,
};
use crate::mu_oracle::QualityModel;
use crate::options::{MuGlobalization, MuOracle, MuStrategy, Options};
use crate::problem::Problem;
use crate::restoration::{
    failed_restoration, restore, MainProblemState, RestorationExit, Restored,
};
use crate::scaled::Nlp;
use std::time::Instant;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Status {
    /// The scaled optimality error is below `tol`.
    Optimal,
    /// Below `acceptable_tol` for `acceptable_iter` iterations in a row.
    Acceptable,
    /// The constraints look locally infeasible.
    LocallyInfeasible,
    /// The iterates grow without bound (an unbounded problem, most likely).
    Diverging,
    /// `max_iter` reached.
    MaxIterations,
    /// `max_wall_time` reached.
    MaxTime,
    /// The line search could not make progress and no restoration phase could help.
    RestorationFailed,
    /// The problem could not be evaluated at the starting point.
    EvaluationError,
    /// The KKT matrix could not be factored with any regularisation.
    LinearAlgebraError,
    /// The iteration callback asked to stop, or a stop was requested
    /// ([`crate::request_stop`], the command line's Ctrl-C).
    UserStop,
    /// An option lies outside its domain ([`Options::validate`]; IPOPT's `Invalid_Option`).
    InvalidOption,
    /// A bound is NaN or crosses its partner, or the starting point is not finite where no
    /// bound fixes it (IPOPT's `Invalid_Problem_Definition`).
    InvalidProblem,
}

/// The variant's name, as IPOPT's status names are printed (`Optimal`, `LocallyInfeasible`).
impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

/// A starting point with multipliers, for warm starts (the robust pipeline and disturbance
/// re-plans start from earlier solutions). Build it from a [`Solution`] with
/// [`WarmStart::from`].
#[derive(Clone, Debug)]
pub struct WarmStart {
    /// Primal point.
    pub x: Vec<f64>,
    /// Constraint multipliers.
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers.
    pub z_l: Vec<f64>,
    /// Upper-bound multipliers.
    pub z_u: Vec<f64>,
}

impl From<&Solution> for WarmStart {
    fn from(s: &Solution) -> Self {
        WarmStart {
            x: s.x.clone(),
            lambda: s.lambda.clone(),
            z_l: s.z_l.clone(),
            z_u: s.z_u.clone(),
        }
    }
}

/// What the iteration callback sees, once per iteration (unscaled where it matters).
#[derive(Debug)]
pub struct Iterate<'a> {
    /// Iteration number.
    pub iter: usize,
    /// Objective (unscaled).
    pub objective: f64,
    /// Primal infeasibility (scaled constraints, max norm).
    pub inf_pr: f64,
    /// Dual infeasibility (max norm).
    pub inf_du: f64,
    /// Barrier parameter.
    pub mu: f64,
    /// The step that led here (max norm of the primal step; 0 at the start).
    pub step: f64,
    /// Hessian regularisation δ_w of that step (0 when none was needed).
    pub regularization: f64,
    /// Dual step length of that step.
    pub alpha_du: f64,
    /// Primal step length of that step.
    pub alpha_pr: f64,
    /// Line-search trials of that step.
    pub line_search_trials: usize,
    /// Primal variables.
    pub x: &'a [f64],
}

impl Iterate<'_> {
    /// The log line's columns after `iter` (IPOPT's: objective, inf_pr, inf_du, lg(mu),
    /// ||d||, lg(rg), alpha_du, alpha_pr, ls), with `objective` and `inf_pr` given.
    pub(crate) fn log_columns(&self, objective: f64, inf_pr: f64) -> String {
        let rg = if self.regularization > 0.0 {
            format!("{:6.1}", self.regularization.log10())
        } else {
            "     -".into()
        };
        format!(
            "{objective:14.7e} {inf_pr:8.2e} {:8.2e} {:5.1} {:8.2e} {rg} {:8.2e} {:8.2e} {:3}",
            self.inf_du,
            self.mu.log10(),
            self.step,
            self.alpha_du,
            self.alpha_pr,
            self.line_search_trials
        )
    }
}

/// The result of a solve: the status, and the last iterate whatever the status.
#[derive(Clone, Debug)]
pub struct Solution {
    /// How the solve ended.
    pub status: Status,
    /// The primal variables.
    pub x: Vec<f64>,
    /// The constraint multipliers (IPOPT's sign convention: `∇f + Jᵀλ - z_L + z_U = 0`).
    pub lambda: Vec<f64>,
    /// Multipliers of the lower variable bounds.
    pub z_l: Vec<f64>,
    /// Multipliers of the upper variable bounds.
    pub z_u: Vec<f64>,
    /// `f(x)` (unscaled).
    pub objective: f64,
    /// Constraint violation `max |g - clamp(g, g_L, g_U)|` (unscaled).
    pub constraint_violation: f64,
    /// Dual infeasibility `‖∇f + Jᵀλ − z_L + z_U‖_∞` (unscaled) at the last iterate whose
    /// optimality error was measured; NaN where it was not.
    pub dual_infeasibility: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Restoration phases entered.
    pub restorations: usize,
    /// Where the time went.
    pub stats: Stats,
}

/// Timings of a solve, in seconds (a restoration phase's linear algebra included).
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    /// Wall-clock time of the whole solve.
    pub total_time: f64,
    /// Time in the problem's evaluations (functions and derivatives).
    pub eval_time: f64,
    /// Time in KKT factorisations and solves.
    pub linalg_time: f64,
    /// Numeric factorisations done (inertia corrections included).
    pub factorizations: usize,
    /// Of `linalg_time`, the time in numeric factorisations (the rest: solves, refinement).
    pub factor_time: f64,
    /// Triangular solves with the factors (refinement and GMRES steps included).
    pub solves: usize,
    /// Second-order corrections accepted by the line search.
    pub second_order_corrections: usize,
}

/// The parts of the optimality error, each `[scaled, unscaled]` as in IPOPT's final summary:
/// scaled is what the termination tests see (the scaled problem, the dual infeasibility divided
/// by s_d and the complementarity by s_c); unscaled is the original problem's, without them.
/// Large multipliers make s_d large, and the scaled test then passes with an unscaled dual
/// infeasibility far above `tol`: compare solvers on the unscaled figures.
#[derive(Clone, Copy)]
struct FinalErrors {
    dual: [f64; 2],
    primal: [f64; 2],
    complementarity: [f64; 2],
    overall: [f64; 2],
}

impl Default for FinalErrors {
    fn default() -> Self {
        FinalErrors {
            dual: [f64::NAN; 2],
            primal: [f64::NAN; 2],
            complementarity: [f64::NAN; 2],
            overall: [f64::NAN; 2],
        }
    }
}

impl FinalErrors {
    fn log(&self) {
        log::info!("                         (scaled)   (unscaled)");
        for (name, [a, b]) in [
            ("dual infeasibility ", self.dual),
            ("constraint violation", self.primal),
            ("complementarity    ", self.complementarity),
            ("overall NLP error  ", self.overall),
        ] {
            log::info!("{name}   {a:10.3e}   {b:10.3e}");
        }
    }
}

/// The primal-dual error of the barrier problem, `‖∇L‖₁ + ‖c‖₁ + ‖SZe − μe‖₁` (IPOPT's
/// `primal_dual_system_error`, which the soft restoration phase reduces).
fn primal_dual_error(
    grad_lag: &[f64],
    c: &[f64],
    w: &[f64],
    z_l: &[f64],
    z_u: &[f64],
    b: &Bounds,
    mu: f64,
) -> f64 {
    let mut compl = 0.0;
    for i in 0..w.len() {
        if b.has_lower[i] {
            compl += ((w[i] - b.lower[i]) * z_l[i] - mu).abs();
        }
        if b.has_upper[i] {
            compl += ((b.upper[i] - w[i]) * z_u[i] - mu).abs();
        }
    }
    norm_1(grad_lag) + norm_1(c) + compl
}

/// The Newton step's right-hand side for barrier parameter `mu`: `-(∇φ_μ + J_cᵀ y)` (zero on
/// fixed variables) over `-c`.
#[allow(clippy::too_many_arguments)]
fn newton_rhs(
    rhs: &mut [f64],
    grad: &[f64],
    jty: &[f64],
    c: &[f64],
    w: &[f64],
    b: &Bounds,
    fixed: &[bool],
    mu: f64,
) {
    let nw = w.len();
    for i in 0..nw {
        let mut g = grad[i] + jty[i];
        if b.has_lower[i] {
            g -= mu / (w[i] - b.lower[i]);
        }
        if b.has_upper[i] {
            g += mu / (b.upper[i] - w[i]);
        }
        rhs[i] = if fixed[i] { 0.0 } else { -g };
    }
    for (r, ci) in rhs[nw..].iter_mut().zip(c) {
        *r = -ci;
    }
}

/// The bound-multiplier steps that go with the primal step `dw` (from the linearised
/// complementarity: `dz_L = μ/(w − w_L) − z_L − Σ_L dw`, `dz_U = μ/(w_U − w) − z_U + Σ_U dw`).
#[allow(clippy::too_many_arguments)]
fn multiplier_steps(
    w: &[f64],
    dw: &[f64],
    z_l: &[f64],
    z_u: &[f64],
    b: &Bounds,
    mu: f64,
    dzl: &mut [f64],
    dzu: &mut [f64],
) {
    for i in 0..w.len() {
        dzl[i] = if b.has_lower[i] {
            let s = w[i] - b.lower[i];
            mu / s - z_l[i] - z_l[i] / s * dw[i]
        } else {
            0.0
        };
        dzu[i] = if b.has_upper[i] {
            let s = b.upper[i] - w[i];
            mu / s - z_u[i] + z_u[i] / s * dw[i]
        } else {
            0.0
        };
    }
}

/// Solves the problem from its starting point.
///
/// ```
/// use sturdy_nlp::{solve, EvalError, Options, Problem, Status};
/// /// min (x0 - 1)² + (x1 - 2)²  s.t.  x0 + x1 = 1
/// struct Small;
/// impl Problem for Small {
///     fn num_variables(&self) -> usize { 2 }
///     fn num_constraints(&self) -> usize { 1 }
///     fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
///         xl.fill(f64::NEG_INFINITY); xu.fill(f64::INFINITY); gl[0] = 1.0; gu[0] = 1.0;
///     }
///     fn initial_point(&self, x: &mut [f64]) { x.fill(0.0) }
///     fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> { Ok((x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2)) }
///     fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
///         g[0] = 2.0 * (x[0] - 1.0); g[1] = 2.0 * (x[1] - 2.0); Ok(())
///     }
///     fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> { g[0] = x[0] + x[1]; Ok(()) }
///     fn jacobian_pattern(&self) -> Vec<(usize, usize)> { vec![(0, 0), (0, 1)] }
///     fn jacobian_values(&mut self, _: &[f64], v: &mut [f64]) -> Result<(), EvalError> { v.fill(1.0); Ok(()) }
///     fn hessian_pattern(&self) -> Vec<(usize, usize)> { vec![(0, 0), (1, 1)] }
///     fn hessian_values(&mut self, _: &[f64], s: f64, _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
///         v.fill(2.0 * s); Ok(())
///     }
/// }
/// let sol = solve(&mut Small, &Options { print_level: 0, ..Options::default() });
/// assert_eq!(sol.status, Status::Optimal);
/// assert!((sol.x[0] - 0.0).abs() < 1e-7 && (sol.x[1] - 1.0).abs() < 1e-7);
/// ```
pub fn solve<P: Problem>(problem: &mut P, options: &Options) -> Solution {
    solve_with(problem, options, None, None)
}

/// [`solve`] from a warm start (primal point and multipliers of an earlier solve, used instead
/// of the problem's starting point, pushed into the bounds by only `warm_start_bound_push`),
/// and with a callback that sees every iterate and returns `false` to stop the solve
/// ([`Status::UserStop`]). With a warm start, set `mu_init` small (e.g. 1e-6) so that the
/// barrier does not push the iterate away from the earlier solution.
pub fn solve_with<P: Problem>(
    problem: &mut P,
    options: &Options,
    warm: Option<&WarmStart>,
    callback: Option<&mut dyn FnMut(&Iterate) -> bool>,
) -> Solution {
    solve_inner(problem, options, warm, callback, 0)
}

/// [`solve`] for a problem behind `&mut dyn Problem`.
pub(crate) fn solve_dyn(problem: &mut dyn Problem, options: &Options) -> Solution {
    solve_inner(problem, options, None, None, 0)
}

/// Why the problem cannot be solved as stated, if so: a bound that is NaN or lies above its
/// upper partner, or a starting point (already pushed into the bounds) that is not finite.
fn invalid_problem(
    x0: &[f64],
    x_l: &[f64],
    x_u: &[f64],
    g_l: &[f64],
    g_u: &[f64],
) -> Option<String> {
    for (what, lower, upper) in [("variable", x_l, x_u), ("constraint", g_l, g_u)] {
        for (i, (&lo, &up)) in lower.iter().zip(upper).enumerate() {
            if lo.is_nan()
                || up.is_nan()
                || lo > up
                || lo == f64::INFINITY
                || up == f64::NEG_INFINITY
            {
                return Some(format!("{what} {i}: bounds [{lo}, {up}]"));
            }
        }
    }
    let i = x0.iter().position(|x| !x.is_finite())?;
    Some(format!("variable {i}: starting value {}", x0[i]))
}

/// Restorations allowed in one solve before giving up.
const MAX_RESTORATIONS: usize = 50;

/// The method; `depth` 1 inside a restoration phase (which does not restore again).
pub(crate) fn solve_inner(
    problem: &mut dyn Problem,
    options: &Options,
    warm: Option<&WarmStart>,
    mut callback: Option<&mut dyn FnMut(&Iterate) -> bool>,
    depth: usize,
) -> Solution {
    let start = Instant::now();
    let mut restorations = 0usize;
    let (n, m) = (problem.num_variables(), problem.num_constraints());
    let (mut x_l, mut x_u, mut g_l, mut g_u) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    problem.bounds(&mut x_l, &mut x_u, &mut g_l, &mut g_u);
    let mut x0 = vec![0.0; n];
    match warm {
        Some(ws) if ws.x.len() == n => x0.copy_from_slice(&ws.x),
        _ => problem.initial_point(&mut x0),
    }
    let bound_push = if warm.is_some() {
        options.warm_start_bound_push
    } else {
        options.bound_push
    };
    let bound_frac = if warm.is_some() {
        options.warm_start_bound_push
    } else {
        options.bound_frac
    };
    let jac_pattern = problem.jacobian_pattern();
    let hess_pattern = problem.hessian_pattern();
    let mut slack_of_row = vec![None; m];
    let mut row_of_slack = Vec::new();
    for i in 0..m {
        if g_l[i] != g_u[i] {
            slack_of_row[i] = Some(row_of_slack.len());
            row_of_slack.push(i);
        }
    }
    let ns = row_of_slack.len();
    let nw = n + ns;
    let failed = |status, x: Vec<f64>| Solution {
        status,
        lambda: vec![0.0; m],
        z_l: vec![0.0; n],
        z_u: vec![0.0; n],
        objective: f64::NAN,
        constraint_violation: f64::NAN,
        dual_infeasibility: f64::NAN,
        iterations: 0,
        restorations: 0,
        stats: Stats::default(),
        x,
    };
    // Starting point pushed into the bounds (Sec 3.6).
    let push = |v: f64, lo: f64, up: f64| -> f64 {
        let (mut pl, mut pu) = (
            bound_push * lo.abs().max(1.0),
            bound_push * up.abs().max(1.0),
        );
        if lo.is_finite() && up.is_finite() {
            pl = pl.min(bound_frac * (up - lo));
            pu = pu.min(bound_frac * (up - lo));
        }
        let mut v = v;
        if lo.is_finite() {
            v = v.max(lo + pl);
        }
        if up.is_finite() {
            v = v.min(up - pu);
        }
        if lo.is_finite() && up.is_finite() && lo == up {
            v = lo;
        }
        v
    };
    for i in 0..n {
        x0[i] = push(x0[i], x_l[i], x_u[i]);
    }
    if let Err(e) = options.validate() {
        log::error!("invalid option {e}");
        return failed(Status::InvalidOption, x0);
    }
    if let Some(why) = invalid_problem(&x0, &x_l, &x_u, &g_l, &g_u) {
        log::error!("invalid problem: {why}");
        return failed(Status::InvalidProblem, x0);
    }
    // Gradient-based scaling at the starting point.
    let mut grad0 = vec![0.0; n];
    let mut jac0 = vec![0.0; jac_pattern.len()];
    if problem.gradient(&x0, &mut grad0).is_err()
        || problem.jacobian_values(&x0, &mut jac0).is_err()
    {
        return failed(Status::EvaluationError, x0);
    }
    let gmax = options.nlp_scaling_max_gradient;
    let obj_scale = (gmax / norm_inf(&grad0).max(1e-300)).min(1.0);
    let mut row_max = vec![0.0f64; m];
    for (&(r, _), &v) in jac_pattern.iter().zip(&jac0) {
        row_max[r] = row_max[r].max(v.abs());
    }
    let con_scale: Vec<f64> = row_max
        .iter()
        .map(|&r| (gmax / r.max(1e-300)).min(1.0))
        .collect();
    let mut w_l = x_l.clone();
    let mut w_u = x_u.clone();
    for &r in &row_of_slack {
        w_l.push(g_l[r] * con_scale[r]);
        w_u.push(g_u[r] * con_scale[r]);
    }
    let mut nlp = Nlp {
        problem,
        n,
        m,
        slack_of_row,
        row_of_slack,
        w_l,
        w_u,
        g_eq: g_l.clone(),
        g_l,
        g_u,
        obj_scale,
        con_scale,
        jac: vec![0.0; jac_pattern.len()],
        hess: vec![0.0; hess_pattern.len()],
        jac_pattern,
        hess_pattern,
        g: vec![0.0; m],
        grad: vec![0.0; nw],
        lambda_buf: vec![0.0; m],
        evals_time: 0.0,
        nested: Stats::default(),
    };
    let mut w = x0.clone();
    {
        let mut g = vec![0.0; m];
        if nlp.problem.constraints(&x0, &mut g).is_err() {
            return failed(Status::EvaluationError, x0);
        }
        for k in 0..ns {
            let r = nlp.row_of_slack[k];
            let s = push(g[r] * nlp.con_scale[r], nlp.w_l[n + k], nlp.w_u[n + k]);
            w.push(s);
        }
    }
    // KKT structure: [[H + Σ + δ_w, J_cᵀ], [J_c, -δ_c]] of order nw + m, lower triangle.
    let mut kkt_pattern: Vec<(usize, usize)> = Vec::new();
    for &(r, c) in &nlp.hess_pattern {
        kkt_pattern.push((r, c));
    }
    for &(r, c) in &nlp.jac_pattern {
        kkt_pattern.push((nw + r, c));
    }
    for (k, &r) in nlp.row_of_slack.iter().enumerate() {
        kkt_pattern.push((nw + r, n + k));
    }
    let kkt_dump = options.dump_kkt.as_deref().map(kkt_dump_request);
    let mut kkt = match KktSolver::analyze_kkt(nw + m, nw, &kkt_pattern, options.linear_solver) {
        Ok(mut k) => {
            k.set_pivot_tolerance(options.pivtol);
            log::debug!(
                "KKT matrix: order {}, {} entries in the lower triangle, {} in the factor",
                nw + m,
                kkt_pattern.len(),
                k.factor_nnz()
            );
            k
        }
        Err(e) => {
            log::error!("KKT analysis failed: {e}");
            return failed(Status::LinearAlgebraError, x0);
        }
    };
    let mut kkt_values = vec![0.0; kkt_pattern.len()];
    let mut kkt_shift = vec![0.0; nw + m];
    let mut rhs = vec![0.0; nw + m];

    // Fixed variables (x_L = x_U) are parameters, as IPOPT's `make_parameter`: no barrier
    // terms, and their KKT rows and columns reduce to the identity, so that they never move.
    let fixed: Vec<bool> = (0..nw)
        .map(|i| nlp.w_l[i].is_finite() && nlp.w_l[i] == nlp.w_u[i])
        .collect();
    let has_l: Vec<bool> = (0..nw)
        .map(|i| nlp.w_l[i].is_finite() && !fixed[i])
        .collect();
    let has_u: Vec<bool> = (0..nw)
        .map(|i| nlp.w_u[i].is_finite() && !fixed[i])
        .collect();
    let hess_touches_fixed: Vec<bool> = nlp
        .hess_pattern
        .iter()
        .map(|&(r, c)| fixed[r] || fixed[c])
        .collect();
    let jac_touches_fixed: Vec<bool> = nlp.jac_pattern.iter().map(|&(_, c)| fixed[c]).collect();
    // An equality of fixed variables only (the contact heights at a re-plan's fixed first
    // knot, say) is a constant: its row of the KKT matrix is zero, and the matrix singular for
    // the whole solve. Such a row gets −1 on its diagonal, as a fixed variable gets 1: its
    // multiplier is then decoupled, and the rest of the matrix keeps its inertia and its exact
    // Newton step (no δ_c for the Jacobian's sake). Its violation, which no step can change,
    // still counts in θ. An inequality always has its slack (not in the pattern) to move.
    let mut row_free: Vec<bool> = nlp.slack_of_row.iter().map(|s| s.is_some()).collect();
    for (&(r, _), &on_fixed) in nlp.jac_pattern.iter().zip(&jac_touches_fixed) {
        if !on_fixed {
            row_free[r] = true;
        }
    }
    if row_free.iter().any(|&f| !f) {
        log::debug!(
            "{} constraints of fixed variables only",
            row_free.iter().filter(|&&f| !f).count()
        );
    }
    let (bl, bu) = (nlp.w_l.clone(), nlp.w_u.clone());
    let bounds = Bounds {
        lower: &bl,
        upper: &bu,
        has_lower: &has_l,
        has_upper: &has_u,
    };
    let mut z_l: Vec<f64> = has_l
        .iter()
        .map(|&h| if h { options.bound_mult_init_val } else { 0.0 })
        .collect();
    let mut z_u: Vec<f64> = has_u
        .iter()
        .map(|&h| if h { options.bound_mult_init_val } else { 0.0 })
        .collect();
    let mut y = vec![0.0; m];
    if let Some(ws) =
        warm.filter(|ws| ws.lambda.len() == m && ws.z_l.len() == n && ws.z_u.len() == n)
    {
        // Into the scaled problem: y = λ σ / s_c; bound multipliers times σ; slack bounds take
        // the multiplier of their row (stationarity in s: -y - z_L + z_U = 0).
        for i in 0..m {
            y[i] = ws.lambda[i] * nlp.obj_scale / nlp.con_scale[i];
        }
        for i in 0..n {
            if has_l[i] {
                z_l[i] = (ws.z_l[i] * nlp.obj_scale).max(options.warm_start_mult_bound_push);
            }
            if has_u[i] {
                z_u[i] = (ws.z_u[i] * nlp.obj_scale).max(options.warm_start_mult_bound_push);
            }
        }
        for (k, &r) in nlp.row_of_slack.iter().enumerate() {
            let i = n + k;
            if has_l[i] {
                z_l[i] = (-y[r]).max(options.warm_start_mult_bound_push);
            }
            if has_u[i] {
                z_u[i] = y[r].max(options.warm_start_mult_bound_push);
            }
        }
    }
    let mut mu = options.mu_init;
    let mut c = vec![0.0; m];
    let (f0, c0, d0) = (
        nlp.objective(&w),
        nlp.residual(&w, &mut c),
        nlp.derivatives(&w),
    );
    let mut f = match (f0, c0, d0) {
        (Ok(fv), Ok(()), Ok(())) => fv,
        _ => return failed(Status::EvaluationError, x0),
    };
    // `constr_mult_init_max = 0`: no estimate at the start (IPOPT's meaning).
    if warm.is_none() && m > 0 && options.constr_mult_init_max > 0.0 {
        least_squares_multipliers(
            &nlp,
            &mut kkt,
            &mut kkt_values,
            &mut kkt_shift,
            (&jac_touches_fixed, &row_free),
            &fixed,
            (&z_l, &z_u),
            &mut rhs,
            &mut y,
            (options.constr_mult_init_max, options.max_refinement_steps),
        );
    }
    let theta0 = norm_1(&c);
    let theta_max = 1e4 * theta0.max(1.0);
    let theta_min = 1e-4 * theta0.max(1.0);
    let mut filter: Vec<(f64, f64)> = Vec::new();
    let mut delta_w_last = 0.0f64;
    // δ_w of the step that led to this iterate (the log's lg(rg); 0: none).
    let mut delta_w_shown = 0.0f64;
    // And of the step before it; and whether a trial with δ_w > 0 failed in the last
    // iteration's correction.
    let mut delta_w_before = 0.0f64;
    let mut delta_w_trial_failed = false;
    // The inertia correction's proofs that δ_w = 0 would fail (see `InertiaCorrection::run`).
    let mut curvature_search = CurvatureSearch::default();
    // Whether the constraint Jacobian is taken as rank-deficient, so that every iteration starts
    // with δ_c (IPOPT's structural-degeneracy test, `degen_iters_max`): decided by the first
    // iteration's factorisation, or by δ_c needed in [`DEGENERATE_ITERATIONS`] iterations in a
    // row. Without a null-pivot test a dependent row's pivot is rounding noise: its sign can
    // make the inertia look right for a matrix that is numerically singular, and the step from
    // it is garbage; δ_c = 1e-8 μ^¼ costs nothing measurable where it is not needed. Until
    // then δ_c is added only in the iterations that need it: taking a single need later on as
    // rank-deficiency for good made the robust standing stage's path a matter of rounding
    // (11-21 iterations, median 14, over tiny changes of its start, where IPOPT's median is
    // 12; docs/solver.md, "When δ_c stays on").
    let mut degeneracy = Degeneracy::Undetermined;
    // Whether the Hessian is taken as singular on the null space of the Jacobian, so that every
    // iteration skips the δ_w = 0 trial (IPOPT's `hess_degenerate`): decided when that trial
    // came out singular, with δ_c on, in [`DEGENERATE_ITERATIONS`] iterations in a row. Contact
    // problems have such directions for good (the redundant forces and corrections of a foot
    // held at two points); without the rule each of their iterations factors a singular
    // matrix first.
    let mut hessian_degeneracy = Degeneracy::Regular(0);
    // The tail's steps towards the matrix without δ_c (see δ_c below).
    let mut tail_backoff = TailBackoff::default();
    let mut acceptable_count = 0;
    // Iterations in a row taken by the soft restoration phase.
    let mut soft_iters = 0usize;
    // Line searches in a row that shortened the step, and the watchdog they trigger.
    let mut shortened = 0usize;
    let mut watchdog = Watchdog {
        active: false,
        trials: 0,
        mu: 0.0,
        reference: Reference::default(),
        alpha_max: 0.0,
        alpha_du: 0.0,
        f: 0.0,
        w: Vec::with_capacity(nw),
        c: Vec::with_capacity(m),
        y: Vec::with_capacity(m),
        z_l: Vec::with_capacity(nw),
        z_u: Vec::with_capacity(nw),
        dw: Vec::with_capacity(nw),
        dy: Vec::with_capacity(m),
        dzl: Vec::with_capacity(nw),
        dzu: Vec::with_capacity(nw),
    };
    let status;
    // Number of bounds that carry barrier terms (fixed for the solve).
    let nz = (has_l.iter().filter(|&&h| h).count() + has_u.iter().filter(|&&h| h).count()) as f64;
    let mut iter = 0usize;
    // Adaptive barrier update: needs bounds to measure complementarity on.
    let adaptive = options.mu_strategy == MuStrategy::Adaptive && nz > 0.0;
    let mut free_mode = adaptive;
    let mut kkt_refs = std::collections::VecDeque::new();
    // (objective, constraint violation) of free-mode iterates (`ObjConstrFilter`).
    let mut mu_filter: Vec<(f64, f64)> = Vec::new();
    let mut mu_max = f64::NAN;
    let (mut dw, mut dy) = (vec![0.0; nw], vec![0.0; m]);
    let (mut dzl, mut dzu) = (vec![0.0; nw], vec![0.0; nw]);
    let (mut step_aff, mut step_cen) = (vec![0.0; nw], vec![0.0; nw]);
    // The quality function's two whole solutions (primal and multiplier parts), μ = 0 and μ =
    // the average complementarity: the step for any μ is their affine combination.
    let (mut full_aff, mut full_avg) = (vec![0.0; nw + m], vec![0.0; nw + m]);
    let (mut z_l_trial, mut z_u_trial) = (vec![0.0; nw], vec![0.0; nw]);
    let mut quality = QualityModel::default();
    let mut grad_lag = vec![0.0; nw];
    // From the scaled problem's dual infeasibility to the original's: the Lagrangian is scaled
    // by the objective's factor, a slack by its row's.
    let unscale_du: Vec<f64> = (0..nw)
        .map(|i| {
            if i < n {
                1.0 / nlp.obj_scale
            } else {
                nlp.con_scale[nlp.row_of_slack[i - n]] / nlp.obj_scale
            }
        })
        .collect();
    // The optimality error's parts at the last iterate where they were measured.
    let mut last_errors = FinalErrors::default();
    let mut jty = vec![0.0; nw];
    let mut trial = TrialPoint {
        w: vec![0.0; nw],
        c: vec![0.0; m],
    };
    // Per-iteration buffers, allocated once.
    let mut lambda_scaled = vec![0.0; m];
    let mut rhs_top = vec![0.0; nw];
    let mut rhs_saved = vec![0.0; nw + m];
    // The monotone rule's last barrier parameter: once μ is there, the barrier problem is the
    // NLP to within tol.
    let final_mu = options.tol / 10.0;
    // δ_c on the free constraint rows, removed from the search-direction solves in the tail
    // (see `KktSolver::solve_unregularised`).
    let mut tail_regularisation = vec![0.0; nw + m];
    let mut c_soc = vec![0.0; m];
    let mut sigma_diag = vec![0.0; nw];
    let (mut alpha_pr, mut alpha_du, mut ls_count) = (0.0, 0.0, 0usize);
    let mut linalg_time = 0.0;
    let mut factorizations = 0usize;
    let mut second_order_corrections = 0usize;
    if options.print_level >= 5 && depth == 0 {
        log::info!(
            "iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls"
        );
    }
    loop {
        // Optimality errors (Eq 5, 7).
        nlp.jac_t_times(&y, &mut jty);
        for i in 0..nw {
            grad_lag[i] = if fixed[i] {
                0.0
            } else {
                nlp.grad[i] + jty[i] - z_l[i] + z_u[i]
            };
        }
        let slack_l = |i: usize, w: &[f64]| w[i] - bl[i];
        let slack_u = |i: usize, w: &[f64]| bu[i] - w[i];
        let compl = |mu: f64, w: &[f64]| {
            let mut e = 0.0f64;
            for i in 0..nw {
                if has_l[i] {
                    e = e.max((slack_l(i, w) * z_l[i] - mu).abs());
                }
                if has_u[i] {
                    e = e.max((slack_u(i, w) * z_u[i] - mu).abs());
                }
            }
            e
        };
        let s_d = ((norm_1(&y) + norm_1(&z_l) + norm_1(&z_u)) / (m as f64 + nz).max(1.0))
            .max(C.s_max)
            / C.s_max;
        let s_c = ((norm_1(&z_l) + norm_1(&z_u)) / nz.max(1.0)).max(C.s_max) / C.s_max;
        let inf_du = norm_inf(&grad_lag);
        let inf_pr = norm_inf(&c);
        if !(inf_du.is_finite() && inf_pr.is_finite()) {
            // A watchdog trial, taken without the acceptance test, may land where the
            // derivatives or multipliers overflow: back to where the watchdog started.
            if watchdog.active {
                log::debug!("watchdog: non-finite optimality error, back to its start");
                watchdog.active = false;
                shortened = 0;
                f = watchdog.restore_point(&mut w, &mut c, &mut y, &mut z_l, &mut z_u);
                if nlp.derivatives(&w).is_ok() {
                    continue;
                }
            }
            log::debug!("optimality error not finite: inf_du {inf_du:e}, inf_pr {inf_pr:e}");
            status = Status::EvaluationError;
            break;
        }
        let compl0 = compl(0.0, &w);
        let err0 = (inf_du / s_d).max(inf_pr).max(compl0 / s_c);
        last_errors = FinalErrors {
            dual: [
                inf_du / s_d,
                grad_lag
                    .iter()
                    .zip(&unscale_du)
                    .fold(0.0f64, |a, (g, u)| a.max((g * u).abs())),
            ],
            primal: [
                inf_pr,
                c.iter()
                    .zip(&nlp.con_scale)
                    .fold(0.0f64, |a, (ci, sc)| a.max((ci / sc).abs())),
            ],
            complementarity: [compl0 / s_c, compl0 / nlp.obj_scale],
            overall: [err0, f64::NAN],
        };
        last_errors.overall[1] = last_errors.dual[1]
            .max(last_errors.primal[1])
            .max(last_errors.complementarity[1]);
        let it = Iterate {
            iter,
            objective: f / nlp.obj_scale,
            inf_pr,
            inf_du,
            mu,
            step: if iter == 0 { 0.0 } else { norm_inf(&dw) },
            regularization: delta_w_shown,
            alpha_du,
            alpha_pr,
            line_search_trials: ls_count,
            x: &w[..n],
        };
        // A restoration's iterations are logged by its caller, as the main problem's.
        if options.print_level >= 5 && depth == 0 {
            log::info!("{iter:4} {}", it.log_columns(it.objective, inf_pr));
        }
        if let Some(cb) = callback.as_mut() {
            if !cb(&it) {
                status = Status::UserStop;
                break;
            }
        }
        if err0 <= options.tol {
            status = Status::Optimal;
            break;
        }
        if err0 <= options.acceptable_tol {
            acceptable_count += 1;
            // 0 turns the test off, as in IPOPT.
            if options.acceptable_iter > 0 && acceptable_count >= options.acceptable_iter {
                status = Status::Acceptable;
                break;
            }
        } else {
            acceptable_count = 0;
        }
        if crate::interrupt::stop_requested() {
            if depth == 0 {
                log::warn!("stop requested: the solve ends at iteration {iter}");
            }
            status = Status::UserStop;
            break;
        }
        if iter >= options.max_iter {
            status = Status::MaxIterations;
            break;
        }
        if start.elapsed().as_secs_f64() > options.max_wall_time {
            status = Status::MaxTime;
            break;
        }
        if norm_inf(&w[..n]) > 1e20 {
            status = Status::Diverging;
            break;
        }
        // Barrier update. Adaptive (Sec 3.5 of the paper, IPOPT's `mu_strategy adaptive` with
        // the KKT-error globalisation): in free mode the probing oracle picks μ after the
        // factorisation below, as long as the optimality error keeps falling against its recent
        // history; otherwise, and always in monotone mode, the Fiacco-McCormick rule (Eq 7).
        let mut probe = false;
        if adaptive {
            // Free mode's progress test (IPOPT's CheckSufficientProgress).
            let theta_now = norm_1(&c);
            let progress = match options.adaptive_mu_globalization {
                MuGlobalization::ObjConstrFilter => {
                    let margin = 1e-5 * err0.min(1.0);
                    mu_filter
                        .iter()
                        .all(|&(fi, ti)| f + margin <= fi || theta_now + margin <= ti)
                }
                MuGlobalization::KktError => {
                    kkt_refs.len() < options.adaptive_mu_kkterror_red_iters
                        || err0
                            <= options.adaptive_mu_kkterror_red_fact
                                * kkt_refs.iter().fold(0.0f64, |a, &b| a.max(b))
                }
                MuGlobalization::NeverMonotoneMode => true,
            };
            let avg_compl = complementarity_sum(&w, &z_l, &z_u, &bounds) / nz;
            if mu_max.is_nan() {
                mu_max = 1e3 * avg_compl;
            }
            if free_mode && !progress {
                free_mode = false;
                mu = (options.adaptive_mu_monotone_init_factor * avg_compl)
                    .clamp(options.mu_min, mu_max);
                filter.clear();
            } else if progress {
                free_mode = true;
                probe = true;
                // Remember the point as accepted.
                match options.adaptive_mu_globalization {
                    MuGlobalization::ObjConstrFilter => {
                        mu_filter.retain(|&(fi, ti)| fi < f || ti < theta_now);
                        mu_filter.push((f, theta_now));
                    }
                    MuGlobalization::KktError => {
                        kkt_refs.push_back(err0);
                        if kkt_refs.len() > options.adaptive_mu_kkterror_red_iters {
                            kkt_refs.pop_front();
                        }
                    }
                    MuGlobalization::NeverMonotoneMode => {}
                }
            }
        }
        if !probe {
            while (inf_du / s_d).max(inf_pr).max(compl(mu, &w) / s_c) <= C.kappa_eps * mu
                && mu > final_mu
            {
                mu = final_mu.max((C.kappa_mu * mu).min(mu.powf(C.theta_mu)));
                filter.clear();
            }
        }
        // Hessian of the Lagrangian (scaled: σ = obj_scale, λ = scaled multipliers).
        {
            for i in 0..m {
                lambda_scaled[i] = y[i] * nlp.con_scale[i];
            }
            let lambda = &lambda_scaled;
            let (xw, sigma) = (&w[..n], nlp.obj_scale);
            let mut hess = std::mem::take(&mut nlp.hess);
            let r = nlp.timed(|p| p.hessian_values(xw, sigma, lambda, &mut hess));
            nlp.hess = hess;
            if let Err(e) = r {
                log::debug!("Hessian of the Lagrangian: {}", e.0);
                status = Status::EvaluationError;
                break;
            }
        }
        let nh = nlp.hess_pattern.len();
        for (k, (&h, &skip)) in nlp.hess.iter().zip(&hess_touches_fixed).enumerate() {
            kkt_values[k] = if skip { 0.0 } else { h };
        }
        for (k, (&a, &skip)) in nlp.jac.iter().zip(&jac_touches_fixed).enumerate() {
            kkt_values[nh + k] = if skip { 0.0 } else { a };
        }
        for v in kkt_values[nh + nlp.jac.len()..].iter_mut() {
            *v = -1.0;
        }
        sigma_diag.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..nw {
            if has_l[i] {
                sigma_diag[i] += z_l[i] / slack_l(i, &w);
            }
            if has_u[i] {
                sigma_diag[i] += z_u[i] / slack_u(i, &w);
            }
        }
        newton_rhs(&mut rhs, &nlp.grad, &jty, &c, &w, &bounds, &fixed, mu);
        // Inertia correction (Algorithm IC).
        let t_la = Instant::now();
        let wanted = Inertia {
            positive: nw,
            negative: m,
            zero: 0,
        };
        // δ_c = δ̄_c μ^κ_c regularises the constraint rows of a singular matrix (a rank-deficient
        // Jacobian); δ_w convexifies the Hessian where the inertia shows negative curvature.
        // In the tail (μ at its final value, and the last step taken in full at its first
        // trial: the local regime, where the Newton step is to be trusted) the step is solved
        // towards the matrix without δ_c (docs/solver.md, "Regularisation in the tail").
        // Without the second condition, walking re-plans that creep with short steps at the
        // final μ got the unregularised steps too, and several ran into the iteration limit.
        // There δ_c only has to keep the factorisation stable, and a smaller one (κ_c = 1/2
        // instead of IPOPT's 1/4) leaves GMRES fewer directions to recover (stand_shift: 14
        // iterations and 84 passes instead of 16 and 130). After the n-th such step cut by the
        // line search, the next 2^n tail iterations take IPOPT's regularised step
        // ([`TailBackoff`]): without that,
        // unregularised steps that the line search cuts and regularised ones that it takes in
        // full alternated at the final μ (the standing task under Hermite-Simpson: 1624
        // iterations to `Acceptable`; with the back-off 21 to `Optimal`).
        let full_step = alpha_pr >= 1.0 && ls_count <= 1;
        let in_tail = tail_backoff.allows(
            full_step,
            mu <= final_mu && full_step && options.tail_gmres_steps > 0,
        );
        let delta_c_bar = 1e-8 * mu.powf(if in_tail { 0.5 } else { 0.25 });
        let mut correction = InertiaCorrection {
            wanted,
            delta_w: 0.0,
            delta_c: if degeneracy == Degeneracy::Degenerate {
                delta_c_bar
            } else {
                0.0
            },
            delta_c_bar,
            delta_w_last,
            factorizations: 0,
            wrong_inertia_taken: false,
            second_trial_first: options.delta_w_second_trial_first
                && delta_w_shown > 0.0
                && (delta_w_before > 0.0 || delta_w_trial_failed),
            delta_w_trial_failed: false,
            skip_zero_trial: hessian_degeneracy == Degeneracy::Degenerate,
            singular_without_delta_w: false,
        };
        let accept_wrong = options.neg_curv_test_tol > 0.0;
        let factored = correction.run(
            &mut kkt,
            (&kkt_values, &mut kkt_shift),
            (&sigma_diag, &fixed, &row_free),
            (accept_wrong, &mut curvature_search),
            |kkt, k| {
                if let Some((path, dump_k)) = &kkt_dump {
                    if *dump_k == factorizations + k && depth == 0 {
                        match kkt.write_matrix_market(path) {
                            Ok(()) => log::info!(
                                "KKT matrix of factorisation {dump_k} (order {}, primal part {nw}) written to {}",
                                kkt.dim(),
                                path.display()
                            ),
                            Err(e) => log::warn!("could not write {}: {e}", path.display()),
                        }
                    }
                }
            },
        );
        factorizations += correction.factorizations;
        let delta_c = correction.delta_c;
        // In the tail (see δ_c above) the step is solved towards the matrix without δ_c.
        let unregularise = delta_c > 0.0 && in_tail;
        tail_backoff.record(unregularise);
        if unregularise {
            for i in 0..m {
                tail_regularisation[nw + i] = if row_free[i] { -delta_c } else { 0.0 };
            }
        }
        let tail = unregularise.then_some(&tail_regularisation[..]);
        if !factored {
            status = Status::LinearAlgebraError;
            break;
        }
        // With the quality function, the two residuals of the solves whose combination is the
        // step (see below), and the average complementarity.
        let mut combination = None;
        // Mehrotra's probe only sets σ; in the tail, at μ's floor, μ stays there and the probe
        // (an affine solve, with its GMRES steps) is skipped (docs/solver.md, "Regularisation
        // in the tail").
        let keep_floor =
            options.mu_oracle == MuOracle::Probing && unregularise && mu <= options.mu_min;
        if probe && !keep_floor {
            // Free mode: μ = σ · (average complementarity), σ from the oracle. Both oracles look
            // along the affine-scaling step (μ = 0); the quality function also along the
            // centring step (the step's part that is linear in μ).
            let avg = complementarity_sum(&w, &z_l, &z_u, &bounds) / nz;
            // The quality function's two solves share their passes over the factor.
            newton_rhs(&mut rhs, &nlp.grad, &jty, &c, &w, &bounds, &fixed, 0.0);
            let (residual_aff, residual_avg) = match options.mu_oracle {
                MuOracle::QualityFunction => {
                    newton_rhs(&mut full_avg, &nlp.grad, &jty, &c, &w, &bounds, &fixed, avg);
                    solve_direction_pair(&mut kkt, &mut rhs, &mut full_avg, options, tail)
                }
                MuOracle::Probing => (solve_direction(&mut kkt, &mut rhs, options, tail), 0.0),
            };
            step_aff.copy_from_slice(&rhs[..nw]);
            let sigma = match options.mu_oracle {
                MuOracle::Probing => {
                    // Mehrotra: σ = (μ_aff / average)³, μ_aff the complementarity after the
                    // affine step to the boundary.
                    multiplier_steps(&w, &step_aff, &z_l, &z_u, &bounds, 0.0, &mut dzl, &mut dzu);
                    let a_pr = primal_fraction_to_boundary(&w, &step_aff, &bounds, 1.0);
                    let a_du = fraction_to_boundary(&z_l, &dzl, 1.0)
                        .min(fraction_to_boundary(&z_u, &dzu, 1.0));
                    for i in 0..nw {
                        trial.w[i] = w[i] + a_pr * step_aff[i];
                        dzl[i] = z_l[i] + a_du * dzl[i];
                        dzu[i] = z_u[i] + a_du * dzu[i];
                    }
                    let mu_aff = complementarity_sum(&trial.w, &dzl, &dzu, &bounds) / nz;
                    (mu_aff / avg).powi(3).min(options.sigma_max)
                }
                MuOracle::QualityFunction => {
                    full_aff.copy_from_slice(&rhs);
                    combination = Some((residual_aff, residual_avg, avg));
                    for i in 0..nw {
                        step_cen[i] = full_avg[i] - step_aff[i];
                    }
                    quality.load(&w, &z_l, &z_u, &bounds, &step_aff, &step_cen, avg);
                    quality.tau = C.tau_min.max(1.0 - err0);
                    quality.dual = grad_lag.iter().map(|v| v * v).sum::<f64>() / nw.max(1) as f64;
                    quality.primal = c.iter().map(|v| v * v).sum::<f64>() / m.max(1) as f64;
                    quality.minimise(options.sigma_min, options.sigma_max, options.mu_min, mu_max)
                }
            };
            let mu_new = (sigma * avg).clamp(options.mu_min, mu_max);
            if mu_new != mu {
                // The filter holds barrier values of the old μ.
                filter.clear();
            }
            mu = mu_new;
            newton_rhs(&mut rhs, &nlp.grad, &jty, &c, &w, &bounds, &fixed, mu);
        }
        // Fraction to the boundary: free mode ties it to the optimality error, the monotone rule
        // to μ.
        let tau = if probe {
            C.tau_min.max(1.0 - err0)
        } else {
            C.tau_min.max(1.0 - mu)
        };
        rhs_top.copy_from_slice(&rhs[..nw]);
        let rhs_norm = norm_inf(&rhs);
        rhs_saved.copy_from_slice(&rhs);
        let mut residual = match combination {
            // The right-hand side is affine in μ, so the step is too: no third solve. Its
            // residual is at most the same combination of the two solves' residuals.
            Some((residual_aff, residual_avg, avg)) => {
                let t = mu / avg;
                for ((r, &a), &b) in rhs.iter_mut().zip(&full_aff).zip(&full_avg) {
                    *r = a + t * (b - a);
                }
                (1.0 - t).abs() * residual_aff + t.abs() * residual_avg
            }
            None => solve_direction(&mut kkt, &mut rhs, options, tail),
        };
        log::trace!("KKT solve: residual {residual:.2e} of right-hand side {rhs_norm:.2e}");
        // An inaccurate solve (IPOPT's residual_ratio_max): factor again with a stricter pivot
        // threshold, if there is one, and solve again if the inertia is still right.
        while residual > 1e-10 * rhs_norm.max(1.0) && kkt.increase_quality(options.pivtolmax) {
            factorizations += 1;
            if kkt.factorize(&kkt_values, &kkt_shift).ok() != Some(wanted) {
                break;
            }
            rhs.copy_from_slice(&rhs_saved);
            residual = solve_direction(&mut kkt, &mut rhs, options, tail);
            log::trace!("KKT solve again: residual {residual:.2e}");
        }
        // The inertia-free test (`neg_curv_test_tol`): a factorisation with too many negative
        // pivots was taken as it is; its step stands if its curvature `dᵀ(W + Σ + δ_w I)d` is
        // at least `neg_curv_test_tol · dᵀd`, else δ_w is raised as for a wrong inertia (and
        // then until the inertia is right) and the step solved again.
        if correction.wrong_inertia_taken {
            let (curvature, length) = kkt.primal_curvature(&rhs[..nw]);
            log::trace!("curvature test: {curvature:.3e} against {length:.3e}");
            if curvature < options.neg_curv_test_tol * length {
                correction.factorizations = 0;
                let refactored = correction.raise_delta_w()
                    && correction.run(
                        &mut kkt,
                        (&kkt_values, &mut kkt_shift),
                        (&sigma_diag, &fixed, &row_free),
                        (false, &mut curvature_search),
                        |_, _| {},
                    );
                factorizations += correction.factorizations;
                if !refactored {
                    status = Status::LinearAlgebraError;
                    break;
                }
                rhs.copy_from_slice(&rhs_saved);
                residual = solve_direction(&mut kkt, &mut rhs, options, tail);
                log::trace!("KKT solve after the curvature test: residual {residual:.2e}");
            }
        }
        // The correction's outcome: whether δ_c stays on from now on (`Degeneracy`), δ_w
        // remembered for the next iteration's first trial and shown in the log.
        let before = degeneracy;
        degeneracy = degeneracy.after(correction.delta_c > 0.0);
        if degeneracy == Degeneracy::Degenerate && before != Degeneracy::Degenerate {
            log::debug!("constraint Jacobian taken as rank-deficient: δ_c from now on");
        }
        if !correction.skip_zero_trial {
            hessian_degeneracy = hessian_degeneracy
                .after(correction.singular_without_delta_w && correction.delta_w > 0.0);
            if hessian_degeneracy == Degeneracy::Degenerate {
                log::debug!("Hessian taken as singular on the null space: δ_w > 0 from now on");
            }
        }
        if correction.delta_w > 0.0 {
            delta_w_last = correction.delta_w;
        }
        delta_w_before = delta_w_shown;
        delta_w_trial_failed = correction.delta_w_trial_failed;
        delta_w_shown = correction.delta_w;
        linalg_time += t_la.elapsed().as_secs_f64();
        dw.copy_from_slice(&rhs[..nw]);
        dy.copy_from_slice(&rhs[nw..]);
        hold_fixed_rows(&mut dy, &row_free);
        multiplier_steps(&w, &dw, &z_l, &z_u, &bounds, mu, &mut dzl, &mut dzu);
        alpha_du = fraction_to_boundary(&z_l, &dzl, tau).min(fraction_to_boundary(&z_u, &dzu, tau));
        let mut alpha_max = primal_fraction_to_boundary(&w, &dw, &bounds, tau);
        let mut accepted = None;
        let mut alpha = alpha_max;
        ls_count = 0;
        // The watchdog (see [`Watchdog`]): its trials take the full step; a failed watchdog
        // returns to where it started, with that point's direction (the factorisation at hand
        // is then not of that point: no second-order correction or soft step follows).
        let mut reverted = false;
        let mut watchdog_step = false;
        if watchdog.active && watchdog.mu != mu {
            watchdog.active = false;
            shortened = 0;
        }
        let current = Reference {
            theta: norm_1(&c),
            phi: barrier(f, &w, &bounds, mu),
            grad_phi_d: barrier_slope(&nlp.grad, &w, &dw, &bounds, mu),
        };
        if !watchdog.active && shortened >= WATCHDOG_TRIGGER && soft_iters == 0 && depth == 0 {
            log::debug!("watchdog started at iteration {iter}");
            watchdog.active = true;
            watchdog.trials = 0;
            watchdog.mu = mu;
            watchdog.reference = current;
            watchdog.alpha_max = alpha_max;
            watchdog.alpha_du = alpha_du;
            watchdog.f = f;
            for (dst, src) in [
                (&mut watchdog.w, &w),
                (&mut watchdog.c, &c),
                (&mut watchdog.y, &y),
                (&mut watchdog.z_l, &z_l),
                (&mut watchdog.z_u, &z_u),
                (&mut watchdog.dw, &dw),
                (&mut watchdog.dy, &dy),
                (&mut watchdog.dzl, &dzl),
                (&mut watchdog.dzu, &dzu),
            ] {
                dst.clear();
                dst.extend_from_slice(src);
            }
        }
        if watchdog.active {
            ls_count = 1;
            let evaluated = trial.evaluate(&mut nlp, &w, &dw, alpha_max, &bounds, mu);
            let verdict = evaluated.ok().map(|(f_trial, theta_t, phi_t)| {
                let test = filter_test(
                    theta_t,
                    phi_t,
                    watchdog.alpha_max,
                    &filter,
                    watchdog.reference,
                    (theta_min, theta_max),
                );
                (f_trial, test)
            });
            match verdict {
                Some((f_trial, Some(augment))) => {
                    log::debug!("watchdog: success at iteration {iter}");
                    accepted = Some((f_trial, augment));
                    watchdog.active = false;
                    shortened = 0;
                }
                Some((f_trial, None)) if watchdog.trials < WATCHDOG_TRIALS => {
                    accepted = Some((f_trial, false));
                    watchdog.trials += 1;
                    watchdog_step = true;
                }
                _ => {
                    log::debug!(
                        "watchdog: back to its start after {} trials",
                        watchdog.trials
                    );
                    watchdog.active = false;
                    shortened = 0;
                    reverted = true;
                    // (f is taken from the accepted trial point below.)
                    watchdog.restore_point(&mut w, &mut c, &mut y, &mut z_l, &mut z_u);
                    dw.copy_from_slice(&watchdog.dw);
                    dy.copy_from_slice(&watchdog.dy);
                    dzl.copy_from_slice(&watchdog.dzl);
                    dzu.copy_from_slice(&watchdog.dzu);
                    alpha_max = watchdog.alpha_max;
                    alpha_du = watchdog.alpha_du;
                    alpha = alpha_max;
                    if nlp.derivatives(&w).is_err() {
                        status = Status::EvaluationError;
                        break;
                    }
                }
            }
        }
        // Filter line search (Sec 2.3), from the current point (or the watchdog's start).
        let reference = if reverted {
            watchdog.reference
        } else {
            current
        };
        let Reference {
            theta,
            phi,
            grad_phi_d,
        } = reference;
        let alpha_min = if grad_phi_d < 0.0 {
            C.gamma_alpha
                * C.gamma_theta
                    .min(C.gamma_phi * theta / -grad_phi_d)
                    .min(C.delta * theta.powf(C.s_theta) / (-grad_phi_d).powf(C.s_phi))
        } else {
            C.gamma_alpha * C.gamma_theta
        };
        let acceptable = |theta_t: f64, phi_t: f64, alpha: f64, filter: &[(f64, f64)]| {
            filter_test(
                theta_t,
                phi_t,
                alpha,
                filter,
                reference,
                (theta_min, theta_max),
            )
        };
        // In the soft restoration phase (below) the backtracking search is skipped.
        while accepted.is_none() && alpha >= alpha_min && soft_iters == 0 {
            ls_count += 1;
            if let Ok((f_trial, theta_t, phi_t)) =
                trial.evaluate(&mut nlp, &w, &dw, alpha, &bounds, mu)
            {
                log::trace!(
                    "  trial α = {alpha:.3e}: θ {theta:.6e} -> {theta_t:.6e}, φ {phi:.10e} -> {phi_t:.10e} (∇φᵀd = {grad_phi_d:.3e}, filter of {})",
                    filter.len()
                );
                if let Some(augment) = acceptable(theta_t, phi_t, alpha, &filter) {
                    accepted = Some((f_trial, augment));
                    break;
                }
                // Second-order correction (Sec 2.4) after a rejected full step that did not
                // reduce the violation: re-solve with the constraints' curvature folded into the
                // right-hand side, c_soc = α c(w) + c(w + α d), up to four times.
                if ls_count == 1 && theta_t >= theta && !reverted {
                    for i in 0..m {
                        c_soc[i] = alpha * c[i] + trial.c[i];
                    }
                    let mut theta_old = theta_t;
                    for _ in 0..4 {
                        rhs[..nw].copy_from_slice(&rhs_top);
                        for i in 0..m {
                            rhs[nw + i] = -c_soc[i];
                        }
                        let t = Instant::now();
                        solve_direction(&mut kkt, &mut rhs, options, tail);
                        linalg_time += t.elapsed().as_secs_f64();
                        let alpha_soc = primal_fraction_to_boundary(&w, &rhs[..nw], &bounds, tau);
                        let Ok((f_soc, theta_soc, phi_soc)) =
                            trial.evaluate(&mut nlp, &w, &rhs[..nw], alpha_soc, &bounds, mu)
                        else {
                            break;
                        };
                        log::trace!(
                            "  second-order correction α = {alpha_soc:.3e}: θ {theta_soc:.6e}, φ {phi_soc:.10e}"
                        );
                        if let Some(augment) = acceptable(theta_soc, phi_soc, alpha, &filter) {
                            // The corrected step replaces the Newton step.
                            dw.copy_from_slice(&rhs[..nw]);
                            dy.copy_from_slice(&rhs[nw..]);
                            hold_fixed_rows(&mut dy, &row_free);
                            multiplier_steps(&w, &dw, &z_l, &z_u, &bounds, mu, &mut dzl, &mut dzu);
                            alpha_du = fraction_to_boundary(&z_l, &dzl, tau)
                                .min(fraction_to_boundary(&z_u, &dzu, tau));
                            alpha = alpha_soc;
                            second_order_corrections += 1;
                            accepted = Some((f_soc, augment));
                            break;
                        }
                        if theta_soc > 0.99 * theta_old {
                            break;
                        }
                        theta_old = theta_soc;
                        for i in 0..m {
                            c_soc[i] = alpha_soc * c_soc[i] + trial.c[i];
                        }
                    }
                    if accepted.is_some() {
                        break;
                    }
                }
            }
            alpha *= 0.5;
        }
        if accepted.is_none() && depth == 0 && !reverted {
            // IPOPT's soft restoration phase: before the restoration proper, the full step cut
            // to the boundary (one length for the primal and dual variables) is taken if the
            // filter accepts it, or if it reduces the primal-dual error of the barrier
            // problem, `‖∇L‖₁ + ‖c‖₁ + ‖SZe − μe‖₁` (μ = 0 in free mode), by a factor 1 − 1e-4.
            // Near an optimum, where rounding makes the barrier function's descent unreliable,
            // this keeps Newton's method going where a line search would fail. At most
            // `MAX_SOFT_ITERS` in a row.
            // Only near feasibility (θ <= θ_min): far from it, the restoration proper is what
            // reduces θ, and soft steps (which may raise θ) would undo its work.
            const MAX_SOFT_ITERS: usize = 10;
            if soft_iters < MAX_SOFT_ITERS && theta <= theta_min {
                let a_soft = alpha_max.min(alpha_du);
                ls_count += 1;
                if let Ok((f_trial, theta_t, phi_t)) =
                    trial.evaluate(&mut nlp, &w, &dw, a_soft, &bounds, mu)
                {
                    let mu_pd = if probe { 0.0 } else { mu };
                    if let Some(augment) = acceptable(theta_t, phi_t, 0.0, &filter) {
                        accepted = Some((f_trial, augment));
                        soft_iters = 0;
                    } else if nlp.derivatives(&trial.w).is_ok() {
                        // The trial point's multipliers and its primal-dual error.
                        let e_now =
                            primal_dual_error(&grad_lag, &c, &w, &z_l, &z_u, &bounds, mu_pd);
                        for i in 0..m {
                            lambda_scaled[i] = y[i] + a_soft * dy[i];
                        }
                        nlp.jac_t_times(&lambda_scaled, &mut jty);
                        for i in 0..nw {
                            z_l_trial[i] = z_l[i] + a_soft * dzl[i];
                            z_u_trial[i] = z_u[i] + a_soft * dzu[i];
                            grad_lag[i] = if fixed[i] {
                                0.0
                            } else {
                                nlp.grad[i] + jty[i] - z_l_trial[i] + z_u_trial[i]
                            };
                        }
                        let e_trial = primal_dual_error(
                            &grad_lag, &trial.c, &trial.w, &z_l_trial, &z_u_trial, &bounds, mu_pd,
                        );
                        log::debug!(
                            "soft restoration step α = {a_soft:.3e}: primal-dual error {e_now:.6e} -> {e_trial:.6e}"
                        );
                        // A trial where the barrier is infinite can have a finite primal-dual
                        // error, but the bound multipliers' safeguard (κ_Σ μ / slack) made the
                        // next iteration's dual infeasibility infinite (docs/solver.md).
                        if e_trial <= (1.0 - 1e-4) * e_now && phi_t.is_finite() {
                            accepted = Some((f_trial, false));
                            soft_iters += 1;
                        } else if nlp.derivatives(&w).is_err() {
                            status = Status::EvaluationError;
                            break;
                        }
                    }
                    if accepted.is_some() {
                        alpha = a_soft;
                        alpha_du = a_soft;
                    }
                }
            }
            if accepted.is_none() {
                soft_iters = 0;
            }
        }
        let Some((f_new, augment)) = accepted else {
            if depth > 0 || restorations >= MAX_RESTORATIONS {
                status = failed_restoration(err0, options);
                break;
            }
            restorations += 1;
            // Feasibility restoration (Sec 3.3): the current point enters the filter, and the
            // restoration must find a point acceptable to it.
            filter.push(((1.0 - C.gamma_theta) * theta, phi - C.gamma_phi * theta));
            // The restoration's iterations come out of the same iteration budget.
            let budget = Options {
                max_iter: options.max_iter.saturating_sub(iter).max(1),
                ..options.clone()
            };
            let main = MainProblemState {
                filter: &filter,
                mu,
                bounds: &bounds,
                exit: RestorationExit::for_restoration(restorations),
                iteration: iter,
            };
            match restore(&mut nlp, &w, &main, &budget) {
                Restored::Point(w_new, inner_iterations) => {
                    iter += inner_iterations;
                    w.copy_from_slice(&w_new);
                    let (fr, cr, dr) = (
                        nlp.objective(&w),
                        nlp.residual(&w, &mut c),
                        nlp.derivatives(&w),
                    );
                    match (fr, cr, dr) {
                        (Ok(fv), Ok(()), Ok(())) => f = fv,
                        _ => {
                            status = Status::EvaluationError;
                            break;
                        }
                    }
                    let theta_new = norm_1(&c);
                    let phi_new = barrier(f, &w, &bounds, mu);
                    if filter
                        .iter()
                        .any(|&(ft, fp)| theta_new >= ft && phi_new >= fp)
                    {
                        status = Status::RestorationFailed;
                        break;
                    }
                    // Fresh multipliers: least squares for y (0 where they come out larger
                    // than `constr_mult_reset_threshold`), bound multipliers within the safeguard.
                    y.iter_mut().for_each(|v| *v = 0.0);
                    least_squares_multipliers(
                        &nlp,
                        &mut kkt,
                        &mut kkt_values,
                        &mut kkt_shift,
                        (&jac_touches_fixed, &row_free),
                        &fixed,
                        (&z_l, &z_u),
                        &mut rhs,
                        &mut y,
                        (
                            options.constr_mult_reset_threshold,
                            options.max_refinement_steps,
                        ),
                    );
                    factorizations += 1;
                    for i in 0..nw {
                        if has_l[i] {
                            let s = slack_l(i, &w);
                            z_l[i] = z_l[i].clamp(mu / (C.kappa_sigma * s), C.kappa_sigma * mu / s);
                        }
                        if has_u[i] {
                            let s = slack_u(i, &w);
                            z_u[i] = z_u[i].clamp(mu / (C.kappa_sigma * s), C.kappa_sigma * mu / s);
                        }
                    }
                    alpha_pr = 0.0;
                    iter += 1;
                    continue;
                }
                // The restoration's iterations count, as IPOPT's, whatever its outcome.
                Restored::Infeasible(inner_iterations) => {
                    iter += inner_iterations;
                    status = Status::LocallyInfeasible;
                    break;
                }
                Restored::Failed(inner_iterations) => {
                    iter += inner_iterations;
                    status = failed_restoration(err0, options);
                    break;
                }
            }
        };
        if augment {
            filter.push(((1.0 - C.gamma_theta) * theta, phi - C.gamma_phi * theta));
        }
        if !watchdog_step {
            shortened = if alpha < alpha_max { shortened + 1 } else { 0 };
        }
        alpha_pr = alpha;
        w.copy_from_slice(&trial.w);
        c.copy_from_slice(&trial.c);
        f = f_new;
        for i in 0..m {
            y[i] += alpha_pr * dy[i];
        }
        for i in 0..nw {
            // Step, then the safeguard of Eq 16 keeping z close to μ / slack.
            if has_l[i] {
                let s = slack_l(i, &w);
                z_l[i] = (z_l[i] + alpha_du * dzl[i])
                    .clamp(mu / (C.kappa_sigma * s), C.kappa_sigma * mu / s);
            }
            if has_u[i] {
                let s = slack_u(i, &w);
                z_u[i] = (z_u[i] + alpha_du * dzu[i])
                    .clamp(mu / (C.kappa_sigma * s), C.kappa_sigma * mu / s);
            }
        }
        if let Err(e) = nlp.derivatives(&w) {
            log::debug!("derivatives at the new iterate: {}", e.0);
            status = Status::EvaluationError;
            break;
        }
        iter += 1;
    }
    // Unscale.
    let x = w[..n].to_vec();
    let mut g = vec![0.0; m];
    let _ = nlp.problem.constraints(&x, &mut g);
    let violation = (0..m).fold(0.0f64, |v, i| {
        v.max(nlp.g_l[i] - g[i]).max(g[i] - nlp.g_u[i])
    });
    let objective = nlp.problem.objective(&x).unwrap_or(f64::NAN);
    let lambda: Vec<f64> = (0..m)
        .map(|i| y[i] * nlp.con_scale[i] / nlp.obj_scale)
        .collect();
    let total = start.elapsed().as_secs_f64();
    if options.print_level >= 5 && iter > 0 && depth == 0 {
        last_errors.log();
    }
    // A restoration's summary is its caller's to report.
    let linalg_time = linalg_time + nlp.nested.linalg_time;
    log::log!(
        if depth == 0 {
            log::Level::Info
        } else {
            log::Level::Debug
        },
        "{status:?} after {iter} iterations: objective {objective:.10e}, constraint violation {violation:.2e}; \
         time {total:.4} s (function evaluations {:.4} s, linear algebra {linalg_time:.4} s)",
        nlp.evals_time
    );
    Solution {
        status,
        lambda,
        z_l: z_l[..n].iter().map(|z| z / nlp.obj_scale).collect(),
        z_u: z_u[..n].iter().map(|z| z / nlp.obj_scale).collect(),
        objective,
        constraint_violation: violation.max(0.0),
        dual_infeasibility: last_errors.dual[1],
        iterations: iter,
        restorations,
        stats: Stats {
            total_time: total,
            eval_time: nlp.evals_time,
            linalg_time,
            factorizations: factorizations + nlp.nested.factorizations,
            factor_time: kkt.factor_seconds() + nlp.nested.factor_time,
            solves: kkt.solve_count() + nlp.nested.solves,
            second_order_corrections,
        },
        x,
    }
}

/// The back-off of the tail's steps towards the matrix without δ_c (see `solve_inner`): after
/// the n-th of them that the line search cut (not taken in full at its first trial), the next
/// 2^n iterations that would be in the tail take IPOPT's regularised step instead.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct TailBackoff {
    /// Tail steps cut so far.
    cuts: u32,
    /// Tail iterations still to skip.
    wait: usize,
    /// Whether the last step was one towards the matrix without δ_c.
    last_unregularised: bool,
}

impl TailBackoff {
    /// Whether this iteration may be in the tail (`in_tail`: the tail's own conditions hold),
    /// given whether the last step was taken in full at its first trial.
    fn allows(&mut self, full_step: bool, in_tail: bool) -> bool {
        if self.last_unregularised && !full_step {
            self.cuts += 1;
            self.wait = 1usize << self.cuts.min(20);
            log::debug!(
                "a step towards the matrix without δ_c was cut: the next {} tail iterations regularised",
                self.wait
            );
        }
        if in_tail && self.wait > 0 {
            self.wait -= 1;
            return false;
        }
        in_tail
    }

    /// Records whether this iteration's step is one towards the matrix without δ_c.
    fn record(&mut self, unregularised: bool) {
        self.last_unregularised = unregularised;
    }
}

/// Iterations in a row that need δ_c before the constraint Jacobian is taken as rank-deficient
/// (IPOPT's `degen_iters_max`).
const DEGENERATE_ITERATIONS: usize = 3;

/// What the inertia corrections have shown of the constraint Jacobian's rank (IPOPT's
/// `jac_degenerate`, see `solve_inner`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Degeneracy {
    /// Before the first iteration.
    Undetermined,
    /// Of full rank as far as seen; the count of the last iterations in a row that needed δ_c.
    Regular(usize),
    /// Rank-deficient: every iteration starts with δ_c.
    Degenerate,
}

impl Degeneracy {
    /// The state after an iteration whose factorisation did (`needed_delta_c`) or did not need
    /// δ_c.
    fn after(self, needed_delta_c: bool) -> Degeneracy {
        match (self, needed_delta_c) {
            (Degeneracy::Degenerate, _) => Degeneracy::Degenerate,
            (Degeneracy::Undetermined, true) => Degeneracy::Degenerate,
            (Degeneracy::Regular(n), true) if n + 1 >= DEGENERATE_ITERATIONS => {
                Degeneracy::Degenerate
            }
            (Degeneracy::Regular(n), true) => Degeneracy::Regular(n + 1),
            (_, false) => Degeneracy::Regular(0),
        }
    }
}

/// Algorithm IC (Sec 3.1): factorisations with growing δ_w (and δ_c where the matrix is
/// singular) until the inertia is right.
struct InertiaCorrection {
    wanted: Inertia,
    delta_w: f64,
    delta_c: f64,
    delta_c_bar: f64,
    /// δ_w of the last iteration that needed one (0: none yet).
    delta_w_last: f64,
    /// Factorisations done by the last [`InertiaCorrection::run`].
    factorizations: usize,
    /// The last run stopped at a non-singular matrix with too many negative pivots, as the
    /// inertia-free test allows: its step's curvature is to be tested.
    wrong_inertia_taken: bool,
    /// Factor with Algorithm IC's second trial first, and its first (δ_w = 0) only where
    /// [`CurvatureSearch`] cannot prove it fails (see `run`). Set where the last two
    /// iterations needed δ_w, or the last one needed more than its first δ_w trial: after a
    /// single small correction δ_w = 0 often passes again (stand_shift), and the second trial
    /// would be a factorisation more. Not with δ_c on from the start (a rank-deficient
    /// Jacobian): with δ_c ~1e-9 `K(0)` is so ill-conditioned that its factor's inertia and
    /// the curvature search can disagree (a standing re-plan's restoration: negative
    /// curvature −8.9e-5 found where the factor of `K(0)`, solve residual 1e-1, showed the
    /// right inertia), and the path would part from Algorithm IC's.
    second_trial_first: bool,
    /// A factorisation with δ_w > 0 had the wrong inertia in the last run.
    delta_w_trial_failed: bool,
    /// Start at δ_w > 0 (Algorithm IC's second trial), without the δ_w = 0 one: the Hessian is
    /// taken as singular on the null space (IPOPT's `hess_degenerate`).
    skip_zero_trial: bool,
    /// The δ_w = 0 factorisation of the last run was singular although δ_c was on.
    singular_without_delta_w: bool,
}

impl InertiaCorrection {
    /// Factors `values + diag(shift)` from the current δ_w and δ_c, raising them until the
    /// inertia is `wanted` (or, with `accept_wrong`, until the matrix is non-singular with at
    /// least as many negative pivots as constraints). `after(kkt, k)` follows the k-th
    /// factorisation (1-based). False if no correction worked.
    ///
    /// With `second_trial_first` (and not `accept_wrong`) the trials are Algorithm IC's, and
    /// end at the same matrix, with the δ_w = 0 one left out where it is known to fail
    /// (crate::curvature): the first factorisation is the second trial's, δ₁ = δ_w,last / 3.
    /// If its inertia is right and `search` proves negative curvature that δ₁ hides, δ_w = 0
    /// would have failed: done. If it has too many negative eigenvalues, so has `K(0)`
    /// (eigenvalues fall with δ_w): on to Algorithm IC's third trial. Without a proof, δ_w = 0
    /// is factored after all, with δ₁'s factor kept aside ([`KktSolver::swap_spare`]) and
    /// taken back if δ_w = 0 fails. A singular matrix at δ₁ (its δ_c is for Algorithm IC to
    /// decide at δ_w = 0) starts the trials again from δ_w = 0.
    fn run(
        &mut self,
        kkt: &mut KktSolver,
        (values, shift): (&[f64], &mut [f64]),
        (sigma_diag, fixed, row_free): (&[f64], &[bool], &[bool]),
        (accept_wrong, search): (bool, &mut CurvatureSearch),
        mut after: impl FnMut(&KktSolver, usize),
    ) -> bool {
        let (nw, m) = (sigma_diag.len(), row_free.len());
        self.wrong_inertia_taken = false;
        // The factorisation is the second trial's, with the first (δ_w = 0) not yet known to
        // fail; then, the second trial's δ_w while its factor is kept aside for δ_w = 0.
        let mut second_trial = false;
        let mut kept_second_trial = None;
        if self.skip_zero_trial && self.delta_w == 0.0 && !self.raise_delta_w() {
            return false;
        }
        if std::mem::take(&mut self.second_trial_first)
            && !accept_wrong
            && self.delta_w == 0.0
            && self.delta_c == 0.0
        {
            second_trial = self.raise_delta_w();
            if !second_trial {
                self.delta_w = 0.0;
            }
        }
        for attempt in 0..60 {
            self.write_shift(shift, sigma_diag, fixed, row_free);
            self.factorizations += 1;
            let inertia = match kkt.factorize(values, shift) {
                Ok(i) => i,
                Err(_) => return false,
            };
            after(kkt, self.factorizations);
            log::trace!(
                "inertia correction {attempt}: {inertia:?}, δ_w {:e}, δ_c {:e}, {} delayed pivots, {} tiny",
                self.delta_w,
                self.delta_c,
                kkt.delayed_pivots(),
                kkt.tiny_pivots()
            );
            // Pivots that are rounding noise (a matrix singular to working precision) make
            // the inertia a matter of chance, so without δ_c they get it as a singular matrix
            // does, even where their signs came out as wanted (docs/solver.md: stand_shift at
            // 41 knots went astray from such a factor).
            let noise = kkt.tiny_pivots() > 0 && self.delta_c == 0.0;
            let right = inertia == self.wanted && !noise;
            self.delta_w_trial_failed |= !right && self.delta_w > 0.0;
            let too_many_negative = inertia.zero == 0 && inertia.negative > m && !noise;
            if self.delta_w == 0.0 && self.delta_c > 0.0 && inertia.zero > 0 {
                self.singular_without_delta_w = true;
            }
            if std::mem::take(&mut second_trial) {
                if right {
                    if search.proves_negative_curvature(kkt, self.delta_w, fixed, &shift[nw..]) {
                        log::trace!("δ_w = 0 left out: negative curvature on the null space");
                        return true;
                    }
                    // No proof: the first trial after all, with this factor kept aside.
                    kept_second_trial = kkt.swap_spare().then_some(self.delta_w);
                    self.delta_w = 0.0;
                    continue;
                }
                if !too_many_negative {
                    // Singular: δ_c is Algorithm IC's to decide at δ_w = 0.
                    self.delta_w = 0.0;
                    continue;
                }
                // Fewer positive eigenvalues still at δ_w = 0: on to the third trial.
            } else if right {
                return true;
            } else if let Some(delta_w) = kept_second_trial.take() {
                if too_many_negative {
                    // Algorithm IC's next trial is the factor kept aside.
                    kkt.swap_spare();
                    self.delta_w = delta_w;
                    self.write_shift(shift, sigma_diag, fixed, row_free);
                    log::trace!("inertia correction: back to δ_w {delta_w:e}");
                    return true;
                }
            }
            // A singular matrix first gets δ_c alone (IPOPT's PerturbForSingularity). So does
            // one with too few negative eigenvalues: δ_w cannot add any (eigenvalues only grow
            // with it), and the missing ones are rows of a rank-deficient Jacobian whose zero
            // pivot came out as rounding noise of the wrong sign. Too many negative ones, or a
            // singularity that δ_c did not cure, raise δ_w.
            let too_few_negative = inertia.zero == 0 && inertia.negative < m;
            if (inertia.zero > 0 || too_few_negative || noise) && self.delta_c == 0.0 {
                self.delta_c = self.delta_c_bar;
                continue;
            }
            if accept_wrong && inertia.zero == 0 && inertia.negative > m {
                self.wrong_inertia_taken = true;
                return true;
            }
            if !self.raise_delta_w() {
                return false;
            }
        }
        false
    }

    /// The diagonal added to the KKT matrix: `Σ + δ_w` on the free primal rows (1 on the fixed
    /// ones), `−δ_c` on the free constraint rows (−1 on those of fixed variables).
    fn write_shift(
        &self,
        shift: &mut [f64],
        sigma_diag: &[f64],
        fixed: &[bool],
        row_free: &[bool],
    ) {
        let nw = sigma_diag.len();
        for i in 0..nw {
            shift[i] = if fixed[i] {
                1.0
            } else {
                sigma_diag[i] + self.delta_w
            };
        }
        for (i, &free) in row_free.iter().enumerate() {
            shift[nw + i] = if free { -self.delta_c } else { -1.0 };
        }
    }

    /// The next δ_w of Algorithm IC: 1e-4 or a third of the last iteration's at first, then
    /// ×100 (no earlier δ_w) or ×8. False past 1e40.
    fn raise_delta_w(&mut self) -> bool {
        self.delta_w = if self.delta_w == 0.0 {
            if self.delta_w_last == 0.0 {
                1e-4
            } else {
                (self.delta_w_last / 3.0).max(1e-20)
            }
        } else if self.delta_w_last == 0.0 {
            100.0 * self.delta_w
        } else {
            8.0 * self.delta_w
        };
        self.delta_w <= 1e40
    }
}

/// A search-direction solve: with the factor, and in the tail (`tail` holds δ_c's diagonal)
/// towards the matrix without δ_c. Returns the factored system's residual.
fn solve_direction(
    kkt: &mut KktSolver,
    rhs: &mut [f64],
    options: &Options,
    tail: Option<&[f64]>,
) -> f64 {
    match tail {
        Some(removed) => kkt.solve_unregularised(
            rhs,
            options.max_refinement_steps,
            removed,
            options.tail_gmres_steps,
        ),
        None => kkt.solve(rhs, options.max_refinement_steps),
    }
}

/// [`solve_direction`] for two right-hand sides, sharing the passes over the factor; each
/// result is the one `solve_direction` gives it alone.
fn solve_direction_pair(
    kkt: &mut KktSolver,
    rhs1: &mut [f64],
    rhs2: &mut [f64],
    options: &Options,
    tail: Option<&[f64]>,
) -> (f64, f64) {
    match tail {
        Some(removed) => kkt.solve_unregularised_pair(
            rhs1,
            rhs2,
            options.max_refinement_steps,
            removed,
            options.tail_gmres_steps,
        ),
        None => kkt.solve_pair(rhs1, rhs2, options.max_refinement_steps),
    }
}

/// The file and factorisation of [`Options::dump_kkt`]'s `FILE[:K]` (K = 1 without a number).
fn kkt_dump_request(spec: &str) -> (std::path::PathBuf, usize) {
    let numbered = spec
        .rsplit_once(':')
        .and_then(|(path, k)| Some((path.into(), k.parse::<usize>().ok()?.max(1))));
    numbered.unwrap_or_else(|| (spec.into(), 1))
}

/// Zeroes the multiplier steps of the constraints of fixed variables only: their KKT rows are
/// `−Δy = −c`, so a violated one would otherwise move its multiplier by its (unchangeable)
/// violation at every iteration, and with it s_d.
fn hold_fixed_rows(dy: &mut [f64], row_free: &[bool]) {
    for (d, &free) in dy.iter_mut().zip(row_free) {
        if !free {
            *d = 0.0;
        }
    }
}

/// Least-squares constraint multipliers (Sec 3.6): `[[I, Jᵀ], [J, 0]] [d; y] = [-(∇f - z_L +
/// z_U); 0]`, written to `y` unless larger than `threshold` (then `y` is left as it is; 0: no
/// limit). Used at a cold start (`constr_mult_init_max`) and after a restoration phase
/// (`constr_mult_reset_threshold`). Overwrites the KKT values.
#[allow(clippy::too_many_arguments)]
fn least_squares_multipliers(
    nlp: &Nlp<'_>,
    kkt: &mut KktSolver,
    kkt_values: &mut [f64],
    kkt_shift: &mut [f64],
    (jac_touches_fixed, row_free): (&[bool], &[bool]),
    fixed: &[bool],
    (z_l, z_u): (&[f64], &[f64]),
    rhs: &mut [f64],
    y: &mut [f64],
    (threshold, refinements): (f64, usize),
) {
    let (nw, nh) = (fixed.len(), nlp.hess_pattern.len());
    kkt_values[..nh].iter_mut().for_each(|v| *v = 0.0);
    for (k, (&a, &skip)) in nlp.jac.iter().zip(jac_touches_fixed).enumerate() {
        kkt_values[nh + k] = if skip { 0.0 } else { a };
    }
    kkt_values[nh + nlp.jac.len()..]
        .iter_mut()
        .for_each(|v| *v = -1.0);
    kkt_shift[..nw].iter_mut().for_each(|v| *v = 1.0);
    // Rows of fixed variables only are decoupled (see `row_free` in the solve).
    for (v, &free) in kkt_shift[nw..].iter_mut().zip(row_free) {
        *v = if free { 0.0 } else { -1.0 };
    }
    let m = kkt_shift.len() - nw;
    if kkt
        .factorize(kkt_values, kkt_shift)
        .is_ok_and(|i| i.positive == nw && i.negative == m)
    {
        for i in 0..nw {
            rhs[i] = if fixed[i] {
                0.0
            } else {
                -(nlp.grad[i] - z_l[i] + z_u[i])
            };
        }
        rhs[nw..].iter_mut().for_each(|v| *v = 0.0);
        kkt.solve(rhs, refinements);
        let size = norm_inf(&rhs[nw..]);
        let kept = threshold <= 0.0 || size <= threshold;
        log::trace!("least-squares multipliers: |y| = {size:.3e}, kept: {kept}");
        if kept {
            y.copy_from_slice(&rhs[nw..]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cut unregularised step skips the next 2, then 4, 8, ... tail iterations; iterations
    /// outside the tail do not count, and a step taken in full does not start a wait.
    #[test]
    fn tail_backoff_doubles_the_wait_after_each_cut_step() {
        let mut b = TailBackoff::default();
        // Two tail steps taken in full: no wait.
        assert!(b.allows(true, true));
        b.record(true);
        assert!(b.allows(true, true));
        b.record(true);
        // The second is cut: the next two tail iterations are regularised.
        assert!(!b.allows(false, false));
        b.record(false);
        assert!(!b.allows(true, true));
        b.record(false);
        // Outside the tail nothing is skipped and the wait keeps.
        assert!(!b.allows(true, false));
        b.record(false);
        assert!(!b.allows(true, true));
        b.record(false);
        assert!(b.allows(true, true));
        b.record(true);
        // Cut again: four iterations now.
        assert!(!b.allows(false, false));
        b.record(false);
        let skipped = (0..6)
            .take_while(|_| {
                let allowed = b.allows(true, true);
                b.record(allowed);
                !allowed
            })
            .count();
        assert_eq!(skipped, 4);
        // A regularised step cut by the line search starts no wait.
        let mut c = TailBackoff::default();
        c.record(false);
        assert!(c.allows(false, true));
    }

    /// The first iteration decides at once; later, only `DEGENERATE_ITERATIONS` needs in a row
    /// make the Jacobian rank-deficient, and an iteration without δ_c restarts the count.
    #[test]
    fn degeneracy_needs_the_first_iteration_or_several_in_a_row() {
        let run = |needs: &[bool]| {
            needs
                .iter()
                .fold(Degeneracy::Undetermined, |d, &n| d.after(n))
        };
        assert_eq!(run(&[true]), Degeneracy::Degenerate);
        assert_eq!(run(&[true, false]), Degeneracy::Degenerate);
        assert_eq!(run(&[false]), Degeneracy::Regular(0));
        assert_eq!(run(&[false, true]), Degeneracy::Regular(1));
        assert_eq!(
            run(&[false, true, true, false, true]),
            Degeneracy::Regular(1)
        );
        let in_a_row = [vec![false], vec![true; DEGENERATE_ITERATIONS]].concat();
        assert_eq!(run(&in_a_row), Degeneracy::Degenerate);
        assert_eq!(
            run(&in_a_row[..DEGENERATE_ITERATIONS]),
            Degeneracy::Regular(DEGENERATE_ITERATIONS - 1)
        );
    }
}
