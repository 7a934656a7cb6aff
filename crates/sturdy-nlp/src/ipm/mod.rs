//! The primal-dual barrier method with a filter line search (A. Wächter and L. T. Biegler, "On
//! the implementation of an interior-point filter line-search algorithm for large-scale
//! nonlinear programming", Math. Prog. 106(1), 2006; equation numbers below are theirs).
//!
//! Inequalities get slacks: `g_L <= g(x) <= g_U` with `g_L < g_U` becomes `g(x) - s = 0`,
//! `g_L <= s <= g_U`; equalities stay `g(x) - g_L = 0`. The primal vector is `w = (x, s)`.
//!
//! The method in IPOPT's parts, one file each; an iteration ([`Ipm::iteration`]) runs them in
//! this order:
//!
//! | file | part |
//! |---|---|
//! | state.rs | the solver's state: structure, iterate, direction, KKT system, filter, counters |
//! | init.rs | the starting point, scaling, slacks, the KKT analysis, the starting multipliers |
//! | convergence.rs | the optimality error (Eq 5, 6) and the termination tests |
//! | barrier_update.rs | μ: the monotone rule (Eq 7) or the adaptive update and its oracles (mu_oracle.rs) |
//! | search_direction.rs | the Newton step from the KKT system (Sec 2.2) |
//! | inertia.rs | Algorithm IC (Sec 3.1), with curvature.rs's proofs that δ_w = 0 fails |
//! | line_search.rs | the filter line search (Sec 2.3), second-order corrections (2.4), the watchdog, the soft restoration step |
//! | restoration.rs | the feasibility restoration phase (Sec 3.3) |

mod barrier_update;
mod convergence;
mod curvature;
mod inertia;
mod init;
pub(crate) mod line_search;
mod mu_oracle;
pub(crate) mod restoration;
mod search_direction;
mod state;

use state::Ipm;
use std::ops::ControlFlow::{self, Break, Continue};

use crate::options::Options;
use crate::problem::Problem;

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

/// The method; `depth` 1 inside a restoration phase (which does not restore again).
pub(crate) fn solve_inner(
    problem: &mut dyn Problem,
    options: &Options,
    warm: Option<&WarmStart>,
    callback: Option<&mut dyn FnMut(&Iterate) -> bool>,
    depth: usize,
) -> Solution {
    let mut ipm = match Ipm::new(problem, options, warm, callback, depth) {
        Ok(ipm) => ipm,
        Err(solution) => return *solution,
    };
    if options.print_level >= 5 && depth == 0 {
        log::info!(
            "iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls"
        );
    }
    let status = loop {
        if let Break(status) = ipm.iteration() {
            break status;
        }
    };
    ipm.finish(status)
}

impl Ipm<'_, '_, '_> {
    /// One iteration: the optimality error and the termination tests, the barrier update, the
    /// search direction, the line search, and the step to the accepted point (or the
    /// restoration phase). `Break`: the solve ends with this status.
    fn iteration(&mut self) -> ControlFlow<Status> {
        let Some(errors) = self.optimality_error()? else {
            return Continue(());
        };
        self.check_termination(&errors)?;
        let probe = self.update_barrier(&errors);
        let step = self.search_direction(&errors, probe)?;
        let search = self.line_search(probe, &step)?;
        match search.accepted {
            Some(accepted) => self.accept_trial(search.reference, search.alpha_max, accepted),
            None => self.restoration_phase(errors.overall, search.reference),
        }
    }

    /// The solution in the user's scaling, with the final summary.
    fn finish(self, status: Status) -> Solution {
        let (n, m, nlp, pt) = (self.st.n, self.st.m, self.nlp, self.pt);
        let iter = self.count.iter;
        let x = pt.w[..n].to_vec();
        let mut g = vec![0.0; m];
        let _ = nlp.problem.constraints(&x, &mut g);
        let violation = (0..m).fold(0.0f64, |v, i| {
            v.max(nlp.g_l[i] - g[i]).max(g[i] - nlp.g_u[i])
        });
        let objective = nlp.problem.objective(&x).unwrap_or(f64::NAN);
        let lambda: Vec<f64> = (0..m)
            .map(|i| pt.y[i] * nlp.con_scale[i] / nlp.obj_scale)
            .collect();
        let total = self.start.elapsed().as_secs_f64();
        if self.options.print_level >= 5 && iter > 0 && self.depth == 0 {
            self.last_errors.log();
        }
        // A restoration's summary is its caller's to report.
        let linalg_time = self.count.linalg_time + nlp.nested.linalg_time;
        log::log!(
            if self.depth == 0 {
                log::Level::Info
            } else {
                log::Level::Debug
            },
            "{status:?} after {iter} iterations: objective {objective:.10e}, constraint violation {violation:.2e}; \
             time {total:.4} s (function evaluations {:.4} s, linear algebra {linalg_time:.4} s)",
            nlp.evals_time
        );
        let kkt = &self.kkt.solver;
        Solution {
            status,
            lambda,
            z_l: pt.z_l[..n].iter().map(|z| z / nlp.obj_scale).collect(),
            z_u: pt.z_u[..n].iter().map(|z| z / nlp.obj_scale).collect(),
            objective,
            constraint_violation: violation.max(0.0),
            dual_infeasibility: self.last_errors.dual[1],
            iterations: iter,
            restorations: self.count.restorations,
            stats: Stats {
                total_time: total,
                eval_time: nlp.evals_time,
                linalg_time,
                factorizations: self.count.factorizations + nlp.nested.factorizations,
                factor_time: kkt.factor_seconds() + nlp.nested.factor_time,
                solves: kkt.solve_count() + nlp.nested.solves,
                second_order_corrections: self.count.second_order_corrections,
            },
            x,
        }
    }
}
