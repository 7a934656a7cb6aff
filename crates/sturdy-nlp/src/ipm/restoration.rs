//! The feasibility restoration phase (Wächter & Biegler 2006, Sec 3.3): when the filter line
//! search cannot find an acceptable step, find a less infeasible point close to the current one
//! by solving, with the same interior-point method,
//!
//!   min  ρ Σ (pᵢ + nᵢ) + ζ/2 ‖D_R (w − w_R)‖²   s.t.  c(w) − p + n = 0,  w_L <= w <= w_U,  p, n >= 0
//!
//! (Eq 30) with ρ = 1000, ζ = √μ and D_R = diag(min(1, 1/|w_R|)). Its solution either reduces
//! the constraint violation, and the main iteration goes on from there, or is a stationary point
//! of the violation that is still infeasible: the problem is locally infeasible.
//!
//! Below the problem is its driver, [`restore`]: how the main iteration runs it and what it
//! makes of the result.

use std::cell::RefCell;
use std::rc::Rc;

use super::line_search::Reference;
use super::search_direction::least_squares_multipliers;
use super::state::Ipm;
use super::{solve_inner, Iterate, Status};
use crate::barrier::{barrier, norm_1, norm_inf, Bounds};
use crate::constants::C;
use crate::options::{MuStrategy, Options};
use crate::problem::{EvalError, Problem};
use crate::scaled::Nlp;
use std::ops::ControlFlow::{self, Break, Continue};

/// What the restoration problem needs of the (scaled) main problem.
pub(crate) trait Feasibility {
    /// Number of primal variables `w` (variables and slacks).
    fn nw(&self) -> usize;
    /// Number of constraints.
    fn m(&self) -> usize;
    /// Bounds of `w`.
    fn w_bounds(&self) -> (&[f64], &[f64]);
    /// `c(w)`.
    fn residual(&mut self, w: &[f64], c: &mut [f64]) -> Result<(), EvalError>;
    /// The objective `f(w)`.
    fn objective(&mut self, w: &[f64]) -> Result<f64, EvalError>;
    /// The pattern of `∂c/∂w` (rows, columns in `w`).
    fn jacobian_pattern(&self) -> Vec<(usize, usize)>;
    /// Its values at `w`.
    fn jacobian_values(&mut self, w: &[f64], values: &mut [f64]) -> Result<(), EvalError>;
    /// The lower-triangle pattern of `Σ λᵢ ∇²cᵢ(w)`.
    fn hessian_pattern(&self) -> Vec<(usize, usize)>;
    /// Its values (no objective term).
    fn constraint_hessian(
        &mut self,
        w: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError>;
}

const RHO: f64 = 1000.0;

/// The main problem at the last point where the restoration evaluated its constraints: what
/// the caller needs to decide whether that point may end the restoration (acceptable to the
/// main problem's filter), without evaluating the main problem again.
#[derive(Default)]
pub(crate) struct LastPoint {
    /// `w` (the restoration variables' first block).
    pub w: Vec<f64>,
    /// `c(w)`.
    pub c: Vec<f64>,
    /// `f(w)`, NaN where it could not be evaluated.
    pub f: f64,
}

/// The restoration problem over `v = (w, p, n)`.
pub(crate) struct Restoration<'a, F: Feasibility> {
    pub inner: &'a mut F,
    w_r: Vec<f64>,
    d_r: Vec<f64>,
    zeta: f64,
    mu_r: f64,
    c_r: Vec<f64>,
    c: Vec<f64>,
    n_jac_w: usize,
    n_hess_w: usize,
    last: Rc<RefCell<LastPoint>>,
}

impl<'a, F: Feasibility> Restoration<'a, F> {
    /// The restoration problem at the point `w_r` where the line search failed.
    pub fn new(inner: &'a mut F, w_r: &[f64], mu: f64) -> Result<Self, EvalError> {
        let m = inner.m();
        let mut c_r = vec![0.0; m];
        inner.residual(w_r, &mut c_r)?;
        let mu_r = mu.max(norm_inf(&c_r));
        let n_jac_w = inner.jacobian_pattern().len();
        let n_hess_w = inner.hessian_pattern().len();
        Ok(Restoration {
            d_r: w_r
                .iter()
                .map(|v| (1.0 / v.abs().max(1e-300)).min(1.0))
                .collect(),
            w_r: w_r.to_vec(),
            zeta: mu.sqrt(),
            mu_r,
            c: vec![0.0; m],
            c_r,
            inner,
            n_jac_w,
            n_hess_w,
            last: Rc::default(),
        })
    }

    /// The barrier parameter to start the restoration with.
    pub fn mu(&self) -> f64 {
        self.mu_r
    }

    /// The main problem at the last point where the constraints were evaluated; shared, so that
    /// an iteration callback can read it while the restoration is being solved.
    pub fn last_point(&self) -> Rc<RefCell<LastPoint>> {
        Rc::clone(&self.last)
    }

    /// `‖c(w)‖_∞` at the restoration's starting point.
    pub fn inf_pr_start(&self) -> f64 {
        norm_inf(&self.c_r)
    }

    /// `‖c(w)‖₁` at the restoration's starting point.
    pub fn theta_start(&self) -> f64 {
        self.c_r.iter().map(|v| v.abs()).sum()
    }
}

impl<F: Feasibility> Problem for Restoration<'_, F> {
    fn num_variables(&self) -> usize {
        self.inner.nw() + 2 * self.inner.m()
    }
    fn num_constraints(&self) -> usize {
        self.inner.m()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        let nw = self.inner.nw();
        let (lo, up) = self.inner.w_bounds();
        x_l[..nw].copy_from_slice(lo);
        x_u[..nw].copy_from_slice(up);
        x_l[nw..].fill(0.0);
        x_u[nw..].fill(f64::INFINITY);
        g_l.fill(0.0);
        g_u.fill(0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        // w = w_R; p and n solve the barrier problem in (p, n) for fixed w (Eq 33).
        let (nw, m) = (self.inner.nw(), self.inner.m());
        x[..nw].copy_from_slice(&self.w_r);
        for i in 0..m {
            let a = (self.mu_r - RHO * self.c_r[i]) / (2.0 * RHO);
            let n = a + (a * a + self.mu_r * self.c_r[i] / (2.0 * RHO)).sqrt();
            x[nw + m + i] = n;
            x[nw + i] = self.c_r[i] + n;
        }
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let nw = self.inner.nw();
        let mut f = RHO * x[nw..].iter().sum::<f64>();
        for j in 0..nw {
            f += 0.5 * self.zeta * (self.d_r[j] * (x[j] - self.w_r[j])).powi(2);
        }
        Ok(f)
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let nw = self.inner.nw();
        for j in 0..nw {
            grad[j] = self.zeta * self.d_r[j] * self.d_r[j] * (x[j] - self.w_r[j]);
        }
        grad[nw..].fill(RHO);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        let (nw, m) = (self.inner.nw(), self.inner.m());
        self.inner.residual(&x[..nw], &mut self.c)?;
        for i in 0..m {
            g[i] = self.c[i] - x[nw + i] + x[nw + m + i];
        }
        let f = self.inner.objective(&x[..nw]).unwrap_or(f64::NAN);
        let mut last = self.last.borrow_mut();
        last.w.clear();
        last.w.extend_from_slice(&x[..nw]);
        last.c.clear();
        last.c.extend_from_slice(&self.c);
        last.f = f;
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let (nw, m) = (self.inner.nw(), self.inner.m());
        let mut p = self.inner.jacobian_pattern();
        for i in 0..m {
            p.push((i, nw + i));
            p.push((i, nw + m + i));
        }
        p
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let nw = self.inner.nw();
        let k = self.n_jac_w;
        self.inner.jacobian_values(&x[..nw], &mut values[..k])?;
        for pair in values[k..].chunks_mut(2) {
            pair[0] = -1.0;
            pair[1] = 1.0;
        }
        Ok(())
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let nw = self.inner.nw();
        let mut p = self.inner.hessian_pattern();
        p.extend((0..nw).map(|j| (j, j)));
        p
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let nw = self.inner.nw();
        let k = self.n_hess_w;
        self.inner
            .constraint_hessian(&x[..nw], lambda, &mut values[..k])?;
        for j in 0..nw {
            values[k + j] = sigma * self.zeta * self.d_r[j] * self.d_r[j];
        }
        Ok(())
    }
}

// The restoration driver: how the main iteration runs the restoration problem above (in
// passes, each re-centred at the point the previous one reached) and what it makes of the
// result.

pub(crate) enum Restored {
    /// A less infeasible point, and the restoration's iterations.
    Point(Vec<f64>, usize),
    /// The restoration converged to a point that is still infeasible, after these iterations.
    Infeasible(usize),
    /// The restoration could not finish, after these iterations.
    Failed(usize),
}

/// Where the main iteration stands when it calls the restoration phase: what a restoration
/// iterate must achieve to end it.
pub(crate) struct MainProblemState<'a> {
    /// The main filter, with the entry of the point where the restoration starts.
    pub(crate) filter: &'a [(f64, f64)],
    /// The main barrier parameter.
    pub(crate) mu: f64,
    pub(crate) bounds: &'a Bounds<'a>,
    /// When the restoration may end (see [`RestorationExit`]).
    pub(crate) exit: RestorationExit,
    /// The main iteration that called the restoration (its log lines continue from there).
    pub(crate) iteration: usize,
}

/// When a restoration phase may end, by how many the solve has had: the first ones at their
/// first iterate acceptable to the main filter (IPOPT's rule, for all of them); later ones once
/// their own constraints hold tightly, which breaks a cycle of restorations more often; and
/// from then on only at the restoration problem's optimum, where [`restore`] can tell local
/// infeasibility from progress. Without that last stage an infeasible re-plan (a held 400 N
/// push in single stance) cycled through thirty restorations, each cutting the violation by
/// 10 % and the main phase raising it again, and ended `RestorationFailed` at the iteration
/// limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum RestorationExit {
    /// At the first iterate acceptable to the main filter (the first two restorations).
    FirstAcceptable,
    /// Once its own constraints hold tightly and Σ (p + n) < 0.9 θ_R (the third to sixth).
    Tight,
    /// Only at its optimum (from the seventh on).
    Converged,
}

impl RestorationExit {
    /// The exit rule of a solve's `k`-th restoration phase (from 1).
    pub(crate) fn for_restoration(k: usize) -> RestorationExit {
        match k {
            0..=2 => RestorationExit::FirstAcceptable,
            3..=6 => RestorationExit::Tight,
            _ => RestorationExit::Converged,
        }
    }
}

/// Restoration passes from re-centred proximity terms before a verdict (see [`restore`]).
const MAX_RESTORATION_PASSES: usize = 5;

/// How one pass of the restoration ended.
enum Pass {
    /// Stopped by the exit test at a point acceptable to the main problem.
    Exit,
    /// Solved the restoration problem to optimality.
    Converged,
    /// Anything else (iteration limit, evaluation errors, a failed line search).
    Other,
}

/// Runs the restoration phase from `w`: the problem of [`Restoration`] above, in passes.
///
/// The restoration problem's optimum balances the violation against the proximity term
/// ζ/2 ‖D_R (w − w_R)‖², so a restoration that converges far from w_R at a point that is
/// still infeasible may be held back by the proximity term rather than sitting at a
/// stationary point of the violation (a re-plan of the walking task was declared infeasible
/// so, its violation cut from 0.36 to 8e-4, a problem IPOPT solves). Such a pass is followed
/// by another one centred at the point it reached (a proximal-point iteration); local
/// infeasibility is the verdict only for a pass that converges without reducing the
/// violation of its own start by κ_resto = 0.9.
pub(crate) fn restore(
    nlp: &mut Nlp<'_>,
    w: &[f64],
    main: &MainProblemState,
    options: &Options,
) -> Restored {
    let mut c = vec![0.0; nlp.m];
    let mut start = w.to_vec();
    let mut iterations = 0;
    // The violation where the first pass started (each pass reports its own).
    let mut theta_first = f64::NAN;
    for pass_index in 0..MAX_RESTORATION_PASSES {
        let budget = Options {
            max_iter: options.max_iter.saturating_sub(iterations).max(1),
            ..options.clone()
        };
        let first_line = main.iteration + 1 + iterations;
        let (w_new, pass, theta_r, inner_iterations) =
            match restoration_pass(nlp, &start, main, &budget, first_line) {
                Some(r) => r,
                None => return Restored::Failed(iterations),
            };
        iterations += inner_iterations;
        if pass_index == 0 {
            theta_first = theta_r;
        }
        if nlp.residual(&w_new, &mut c).is_err() {
            return Restored::Failed(iterations);
        }
        let theta_new = norm_1(&c);
        match pass {
            Pass::Exit => return Restored::Point(w_new, iterations),
            // Infeasible where IPOPT's constr_viol_tol (1e-4) is not met, unless the proximity
            // term may have held it back.
            Pass::Converged if norm_inf(&c) > 1e-4 => {
                if theta_new > 0.9 * theta_r {
                    return Restored::Infeasible(iterations);
                }
                start = w_new;
                continue;
            }
            _ => {}
        }
        // Converged within 1e-4 or stopped otherwise: progress if the violation went down.
        return if theta_new <= (1.0 - C.gamma_theta) * theta_first || theta_new <= options.tol {
            Restored::Point(w_new, iterations)
        } else {
            // Without reducing a violation that was already within 1e-4: the point is
            // feasible enough, the line search failed for another reason (stagnation near an
            // optimum); not a proof of infeasibility.
            Restored::Failed(iterations)
        };
    }
    Restored::Failed(iterations)
}

/// One restoration solve from `w`, the proximity term centred there: the point reached, how
/// the pass ended, the violation (1-norm) at `w` and the iterations. `None` if the
/// restoration problem cannot be set up at `w`. Its iterations are logged as IPOPT does, an
/// `r` after the number (from `first_line` on), with the main problem's objective and
/// violation and the restoration's own other columns.
fn restoration_pass(
    nlp: &mut Nlp<'_>,
    w: &[f64],
    main: &MainProblemState,
    options: &Options,
    first_line: usize,
) -> Option<(Vec<f64>, Pass, f64, usize)> {
    let nw = w.len();
    let mu = main.mu;
    let obj_scale = nlp.obj_scale;
    let mut r = Restoration::new(nlp, w, mu).ok()?;
    let theta_r = r.theta_start();
    let m = r.num_constraints();
    // The start (w_R and the closed-form p, n) is interior and satisfies the restoration's
    // constraints; the cold-start bound push (1e-2) would move w_R's components that sit near
    // a bound, and the slacks among them enter c(w) directly. IPOPT starts the restoration
    // from w_R unchanged; the warm-start push does the same here.
    let inner = Options {
        mu_init: r.mu(),
        mu_strategy: MuStrategy::Monotone,
        print_level: 0,
        bound_push: options.warm_start_bound_push,
        bound_frac: options.warm_start_bound_push,
        // The restoration problem's own least-squares start as before, whatever the main
        // problem's `constr_mult_init_max` (IPOPT keeps the restoration's options apart too,
        // under `resto.`, where this one defaults to 0).
        constr_mult_init_max: Options::default().constr_mult_init_max,
        ..options.clone()
    };
    log::debug!("restoration phase from θ = {theta_r:.3e}");
    // IPOPT's exit test (RestoConvergenceCheck): from the second iteration on, the restoration
    // ends at the first iterate that reduces the main problem's violation (max norm) to
    // κ_resto = 0.9 of where it started (or to the tolerance) and is acceptable to the main
    // filter, the restoration start's entry among it; our addition: with less violation in
    // the 1-norm too (the max norm alone let a restoration on a re-plan return with the
    // 1-norm doubled, the filter taking it for its lower barrier value).
    let last = r.last_point();
    let inf_pr_max = (0.9 * r.inf_pr_start()).max(options.tol.min(1e-4));
    let acceptable_to_main = |it: &Iterate| -> bool {
        if it.iter == 0 {
            return false;
        }
        let p = last.borrow();
        if p.w.len() != nw || p.w[..] != it.x[..nw] || norm_inf(&p.c) > inf_pr_max {
            return false;
        }
        let (theta, phi) = (norm_1(&p.c), barrier(p.f, &p.w, main.bounds, mu));
        theta <= (1.0 - C.gamma_theta) * theta_r
            && phi.is_finite()
            && !main.filter.iter().any(|&(ft, fp)| theta >= ft && phi >= fp)
    };
    // Once early exits have not helped (see [`RestorationExit`]), the restoration goes
    // on until its own constraints hold to 1e-9 of θ_R and Σ (p + n) is below 0.9 θ_R: the
    // main phase then restarts from a point that is feasible to that precision, which breaks
    // a cycle of restorations more often than a first acceptable point does.
    let tight = |it: &Iterate| {
        let pn: f64 = it.x[nw..nw + 2 * m].iter().sum();
        it.iter > 0 && it.inf_pr <= 1e-9 * theta_r.max(1.0) && pn <= 0.9 * theta_r
    };
    let log_lines = options.print_level >= 5;
    let mut keep_going = |it: &Iterate| {
        if log_lines {
            let p = last.borrow();
            let (f, inf_pr) = if p.w.len() == nw && p.w[..] == it.x[..nw] {
                (p.f / obj_scale, norm_inf(&p.c))
            } else {
                (f64::NAN, f64::NAN)
            };
            log::info!("{:4}r{}", first_line + it.iter, it.log_columns(f, inf_pr));
        }
        match main.exit {
            RestorationExit::FirstAcceptable => !acceptable_to_main(it),
            RestorationExit::Tight => !tight(it),
            RestorationExit::Converged => true,
        }
    };
    let sol = solve_inner(&mut r, &inner, None, Some(&mut keep_going), 1);
    drop(r);
    // Its linear algebra is the main solve's too.
    let (nested, inner_stats) = (&mut nlp.nested, &sol.stats);
    nested.linalg_time += inner_stats.linalg_time;
    nested.factorizations += inner_stats.factorizations;
    nested.factor_time += inner_stats.factor_time;
    nested.solves += inner_stats.solves;
    log::debug!(
        "restoration: {:?} after {} iterations",
        sol.status,
        sol.iterations
    );
    let pass = match sol.status {
        Status::UserStop => Pass::Exit,
        Status::Optimal | Status::Acceptable => Pass::Converged,
        _ => Pass::Other,
    };
    Some((sol.x[..nw].to_vec(), pass, theta_r, sol.iterations))
}

/// The status when no acceptable step exists and the restoration phase cannot help: as
/// IPOPT, a current point that already meets `acceptable_tol` is returned as `Acceptable`.
pub(crate) fn failed_restoration(err: f64, options: &Options) -> Status {
    if err <= options.acceptable_tol {
        Status::Acceptable
    } else {
        Status::RestorationFailed
    }
}

/// Restorations allowed in one solve before giving up.
const MAX_RESTORATIONS: usize = 50;

impl Ipm<'_, '_, '_> {
    /// Feasibility restoration (Sec 3.3) when the line search found no acceptable point: the
    /// current point (`reference`) enters the filter, and the restoration must find a point
    /// acceptable to it; the main iteration goes on from there with fresh multipliers. `err`
    /// is the optimality error here (a failed restoration at an acceptable point ends
    /// `Acceptable`).
    pub(super) fn restoration_phase(
        &mut self,
        err: f64,
        reference: Reference,
    ) -> ControlFlow<Status> {
        let options = self.options;
        if self.depth > 0 || self.count.restorations >= MAX_RESTORATIONS {
            return Break(failed_restoration(err, options));
        }
        self.count.restorations += 1;
        let Reference { theta, phi, .. } = reference;
        self.filter
            .push(((1.0 - C.gamma_theta) * theta, phi - C.gamma_phi * theta));
        // The restoration's iterations come out of the same iteration budget.
        let budget = Options {
            max_iter: options.max_iter.saturating_sub(self.count.iter).max(1),
            ..options.clone()
        };
        let bounds = self.st.bounds();
        let main = MainProblemState {
            filter: &self.filter,
            mu: self.mu,
            bounds: &bounds,
            exit: RestorationExit::for_restoration(self.count.restorations),
            iteration: self.count.iter,
        };
        // The restoration's iterations count, as IPOPT's, whatever its outcome.
        match restore(&mut self.nlp, &self.pt.w, &main, &budget) {
            Restored::Point(w_new, inner_iterations) => {
                self.count.iter += inner_iterations;
                self.pt.w.copy_from_slice(&w_new);
                self.restart_after_restoration()
            }
            Restored::Infeasible(inner_iterations) => {
                self.count.iter += inner_iterations;
                Break(Status::LocallyInfeasible)
            }
            Restored::Failed(inner_iterations) => {
                self.count.iter += inner_iterations;
                Break(failed_restoration(err, options))
            }
        }
    }

    /// The main iteration's restart at the point a restoration returned: evaluated there,
    /// refused if the filter still dominates it; fresh multipliers (least squares for y, 0
    /// where they come out larger than `constr_mult_reset_threshold`; bound multipliers within
    /// the safeguard).
    fn restart_after_restoration(&mut self) -> ControlFlow<Status> {
        let (options, mu) = (self.options, self.mu);
        let pt = &mut self.pt;
        match (
            self.nlp.objective(&pt.w),
            self.nlp.residual(&pt.w, &mut pt.c),
            self.nlp.derivatives(&pt.w),
        ) {
            (Ok(fv), Ok(()), Ok(())) => pt.f = fv,
            _ => return Break(Status::EvaluationError),
        }
        let theta_new = norm_1(&pt.c);
        let phi_new = barrier(pt.f, &pt.w, &self.st.bounds(), mu);
        if (self.filter.iter()).any(|&(ft, fp)| theta_new >= ft && phi_new >= fp) {
            return Break(Status::RestorationFailed);
        }
        pt.y.iter_mut().for_each(|v| *v = 0.0);
        let limits = (
            options.constr_mult_reset_threshold,
            options.max_refinement_steps,
        );
        let z = (&pt.z_l[..], &pt.z_u[..]);
        let t = std::time::Instant::now();
        least_squares_multipliers(&self.nlp, &self.st, &mut self.kkt, z, &mut pt.y, limits);
        self.count.linalg_time += t.elapsed().as_secs_f64();
        self.count.factorizations += 1;
        let st = &self.st;
        for i in 0..st.nw {
            if st.has_l[i] {
                let s = st.slack_l(i, &pt.w);
                pt.z_l[i] = pt.z_l[i].clamp(mu / (C.kappa_sigma * s), C.kappa_sigma * mu / s);
            }
            if st.has_u[i] {
                let s = st.slack_u(i, &pt.w);
                pt.z_u[i] = pt.z_u[i].clamp(mu / (C.kappa_sigma * s), C.kappa_sigma * mu / s);
            }
        }
        self.search.alpha_pr = 0.0;
        self.count.iter += 1;
        Continue(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exit rules by restoration count, and the status when none can help.
    #[test]
    fn later_restorations_exit_later_and_a_failure_at_an_acceptable_point_is_acceptable() {
        let rules: Vec<RestorationExit> = (1..=8).map(RestorationExit::for_restoration).collect();
        assert_eq!(rules[..2], [RestorationExit::FirstAcceptable; 2]);
        assert_eq!(rules[2..6], [RestorationExit::Tight; 4]);
        assert_eq!(rules[6..], [RestorationExit::Converged; 2]);
        let options = Options::default();
        assert_eq!(
            failed_restoration(options.acceptable_tol / 2.0, &options),
            Status::Acceptable
        );
        assert_eq!(
            failed_restoration(options.acceptable_tol * 2.0, &options),
            Status::RestorationFailed
        );
    }
}
