//! The filter line search (Wächter & Biegler 2006, Sec 2.3): the reference point of a search,
//! the filter's acceptance test of a trial point, IPOPT's watchdog, and the fraction-to-the-
//! boundary rule (Eq 15) that bounds the step lengths.

use super::search_direction::{hold_fixed_rows, multiplier_steps, solve_direction, Step};
use super::state::{Direction, Ipm, Point};
use super::Status;
use crate::barrier::{barrier, barrier_slope, norm_1, Bounds};
use crate::constants::C;
use crate::problem::EvalError;
use crate::scaled::Nlp;
use std::ops::ControlFlow::{self, Break, Continue};
use std::time::Instant;

/// The line search's reference point: its violation θ, barrier objective φ and directional
/// derivative ∇φᵀd along the search direction.
#[derive(Clone, Copy, Default)]
pub(super) struct Reference {
    pub(super) theta: f64,
    pub(super) phi: f64,
    pub(super) grad_phi_d: f64,
}

/// The filter line search's acceptance test (Sec 2.3) of a trial point with violation
/// `theta_t` and barrier objective `phi_t`, reached with step `alpha`, against the reference
/// point: `Some(augment the filter?)` when acceptable.
pub(super) fn filter_test(
    theta_t: f64,
    phi_t: f64,
    alpha: f64,
    filter: &[(f64, f64)],
    r: Reference,
    (theta_min, theta_max): (f64, f64),
) -> Option<bool> {
    if !phi_t.is_finite()
        || theta_t > theta_max
        || filter.iter().any(|&(ft, fp)| theta_t >= ft && phi_t >= fp)
    {
        return None;
    }
    let switching = r.grad_phi_d < 0.0
        && alpha * (-r.grad_phi_d).powf(C.s_phi) > C.delta * r.theta.powf(C.s_theta);
    if r.theta <= theta_min && switching {
        (phi_t <= r.phi + C.eta_phi * alpha * r.grad_phi_d).then_some(false)
    } else {
        (theta_t <= (1.0 - C.gamma_theta) * r.theta || phi_t <= r.phi - C.gamma_phi * r.theta)
            .then_some(true)
    }
}

/// IPOPT's watchdog (Chamberlain et al.'s non-monotone technique): after
/// `WATCHDOG_TRIGGER` line searches in a row that had to shorten the step, the full step is
/// taken without the acceptance test for up to `WATCHDOG_TRIALS` iterations; if none of them
/// reaches a point acceptable against the point where the watchdog started, the iterate goes
/// back there and a normal line search follows along that point's direction.
pub(super) struct Watchdog {
    pub(super) active: bool,
    pub(super) trials: usize,
    pub(super) mu: f64,
    pub(super) reference: Reference,
    pub(super) alpha_max: f64,
    pub(super) alpha_du: f64,
    /// The iterate where the watchdog started, and its direction.
    pub(super) start: Point,
    pub(super) direction: Direction,
}

pub(super) const WATCHDOG_TRIGGER: usize = 10;
pub(super) const WATCHDOG_TRIALS: usize = 3;

/// The largest primal step in (0, 1] that keeps every bounded component a fraction `τ` of its
/// distance away from its bound (Eq 15).
pub(super) fn primal_fraction_to_boundary(w: &[f64], dw: &[f64], b: &Bounds, tau: f64) -> f64 {
    let mut alpha = 1.0f64;
    for i in 0..w.len() {
        if b.has_lower[i] && dw[i] < 0.0 {
            alpha = alpha.min(-tau * (w[i] - b.lower[i]) / dw[i]);
        }
        if b.has_upper[i] && dw[i] > 0.0 {
            alpha = alpha.min(tau * (b.upper[i] - w[i]) / dw[i]);
        }
    }
    alpha
}

/// The largest α in (0, 1] keeping `v + α dv >= (1 - τ) v` for the positive `v` (Eq 15).
pub(super) fn fraction_to_boundary(v: &[f64], dv: &[f64], tau: f64) -> f64 {
    let mut alpha = 1.0f64;
    for (&vi, &di) in v.iter().zip(dv) {
        if di < 0.0 {
            alpha = alpha.min(-tau * vi / di);
        }
    }
    alpha
}

/// A trial point of the line search (or of a correction, the watchdog or the soft restoration
/// step): `w + α d` and its constraint values, in buffers reused from iteration to iteration.
pub(super) struct TrialPoint {
    pub(super) w: Vec<f64>,
    pub(super) c: Vec<f64>,
}

impl TrialPoint {
    /// Sets the point to `w + α d` and evaluates it: its objective, violation θ (1-norm) and
    /// barrier objective φ_μ, or the error of an evaluation.
    pub(super) fn evaluate(
        &mut self,
        nlp: &mut Nlp<'_>,
        w: &[f64],
        d: &[f64],
        alpha: f64,
        bounds: &Bounds,
        mu: f64,
    ) -> Result<(f64, f64, f64), EvalError> {
        for ((t, &wi), &di) in self.w.iter_mut().zip(w).zip(d) {
            *t = wi + alpha * di;
        }
        let f = nlp.objective(&self.w)?;
        nlp.residual(&self.w, &mut self.c)?;
        Ok((f, norm_1(&self.c), barrier(f, &self.w, bounds, mu)))
    }
}

/// The line search's state between iterations.
pub(super) struct LineSearch {
    pub(super) trial: TrialPoint,
    pub(super) watchdog: Watchdog,
    /// Line searches in a row that shortened the step (they start the watchdog).
    pub(super) shortened: usize,
    /// Iterations in a row taken by the soft restoration phase.
    pub(super) soft_iters: usize,
    /// The last step's primal and dual lengths and its trials (for the log).
    pub(super) alpha_pr: f64,
    pub(super) alpha_du: f64,
    pub(super) trials: usize,
}

impl LineSearch {
    /// The state at the start, with buffers of `pt`'s sizes.
    pub(super) fn new(pt: &Point) -> LineSearch {
        let (nw, m) = (pt.w.len(), pt.c.len());
        LineSearch {
            trial: TrialPoint {
                w: vec![0.0; nw],
                c: vec![0.0; m],
            },
            watchdog: Watchdog {
                active: false,
                trials: 0,
                mu: 0.0,
                reference: Reference::default(),
                alpha_max: 0.0,
                alpha_du: 0.0,
                start: pt.clone(),
                direction: Direction::zeros(nw, m),
            },
            shortened: 0,
            soft_iters: 0,
            alpha_pr: 0.0,
            alpha_du: 0.0,
            trials: 0,
        }
    }
}

/// Soft restoration steps allowed in a row.
const MAX_SOFT_ITERS: usize = 10;

/// A trial point the line search accepted: its objective, whether it augments the filter, its
/// primal step length, and whether it is a watchdog trial (taken without the test).
pub(super) struct Accepted {
    pub(super) f: f64,
    pub(super) augment: bool,
    pub(super) alpha: f64,
    pub(super) watchdog_step: bool,
}

/// How a line search ended: the point it searched from, the largest step length from there,
/// and the accepted trial point, if any (none: the restoration phase follows).
pub(super) struct Search {
    pub(super) reference: Reference,
    pub(super) alpha_max: f64,
    pub(super) accepted: Option<Accepted>,
}

/// What the watchdog's trial came to.
enum WatchdogTrial {
    /// Acceptable against the watchdog's start: the watchdog ends.
    Success(f64, bool),
    /// Not acceptable, taken anyway.
    Taken(f64),
    /// Its trials are used up: back to its start, and a line search from there.
    Reverted,
}

/// The primal-dual error of the barrier problem, `‖∇L‖₁ + ‖c‖₁ + ‖SZe − μe‖₁` (IPOPT's
/// `primal_dual_system_error`, which the soft restoration phase reduces).
fn primal_dual_error(
    grad_lag: &[f64],
    c: &[f64],
    w: &[f64],
    (z_l, z_u): (&[f64], &[f64]),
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

impl Ipm<'_, '_, '_> {
    /// The filter line search along `self.dir` (Sec 2.3): the watchdog's trial where it is
    /// active, backtracking from the largest step with second-order corrections (Sec 2.4), and
    /// IPOPT's soft restoration step where backtracking fails.
    pub(super) fn line_search(&mut self, probe: bool, step: &Step) -> ControlFlow<Status, Search> {
        let (mut alpha_max, mu) = (step.alpha_max, self.mu);
        self.search.trials = 0;
        let mut accepted = None;
        let mut reverted = false;
        let watchdog = &mut self.search.watchdog;
        if watchdog.active && watchdog.mu != mu {
            watchdog.active = false;
            self.search.shortened = 0;
        }
        let bounds = self.st.bounds();
        let current = Reference {
            theta: norm_1(&self.pt.c),
            phi: barrier(self.pt.f, &self.pt.w, &bounds, mu),
            grad_phi_d: barrier_slope(&self.nlp.grad, &self.pt.w, &self.dir.dw, &bounds, mu),
        };
        let s = &self.search;
        if !s.watchdog.active
            && s.shortened >= WATCHDOG_TRIGGER
            && s.soft_iters == 0
            && self.depth == 0
        {
            self.start_watchdog(current, alpha_max);
        }
        if self.search.watchdog.active {
            let full = |f, augment, watchdog_step| Accepted {
                f,
                augment,
                alpha: alpha_max,
                watchdog_step,
            };
            match self.watchdog_trial(alpha_max)? {
                WatchdogTrial::Success(f, augment) => accepted = Some(full(f, augment, false)),
                WatchdogTrial::Taken(f) => accepted = Some(full(f, false, true)),
                WatchdogTrial::Reverted => {
                    reverted = true;
                    alpha_max = self.search.watchdog.alpha_max;
                }
            }
        }
        let reference = if reverted {
            self.search.watchdog.reference
        } else {
            current
        };
        if accepted.is_none() {
            accepted = self.backtrack(reference, alpha_max, step, reverted);
        }
        if accepted.is_none() && self.depth == 0 && !reverted {
            if self.search.soft_iters < MAX_SOFT_ITERS && reference.theta <= self.theta_min {
                accepted = self.soft_restoration_step(reference, alpha_max, probe)?;
            }
            if accepted.is_none() {
                self.search.soft_iters = 0;
            }
        }
        Continue(Search {
            reference,
            alpha_max,
            accepted,
        })
    }

    /// Starts the watchdog at the current iterate and direction.
    fn start_watchdog(&mut self, current: Reference, alpha_max: f64) {
        log::debug!("watchdog started at iteration {}", self.count.iter);
        let watchdog = &mut self.search.watchdog;
        watchdog.active = true;
        watchdog.trials = 0;
        watchdog.mu = self.mu;
        watchdog.reference = current;
        watchdog.alpha_max = alpha_max;
        watchdog.alpha_du = self.search.alpha_du;
        watchdog.start.copy_from(&self.pt);
        watchdog.direction.copy_from(&self.dir);
    }

    /// The watchdog's full step, tested against the point where it started. A failed watchdog
    /// returns there, with that point's direction and step lengths (the factorisation at hand
    /// is then not of that point: no second-order correction or soft step follows).
    fn watchdog_trial(&mut self, alpha_max: f64) -> ControlFlow<Status, WatchdogTrial> {
        let (bounds, mu, iter) = (self.st.bounds(), self.mu, self.count.iter);
        let s = &mut self.search;
        s.trials = 1;
        let evaluated = s.trial.evaluate(
            &mut self.nlp,
            &self.pt.w,
            &self.dir.dw,
            alpha_max,
            &bounds,
            mu,
        );
        let verdict = evaluated.ok().map(|(f_trial, theta_t, phi_t)| {
            let test = filter_test(
                theta_t,
                phi_t,
                s.watchdog.alpha_max,
                &self.filter,
                s.watchdog.reference,
                (self.theta_min, self.theta_max),
            );
            (f_trial, test)
        });
        match verdict {
            Some((f_trial, Some(augment))) => {
                log::debug!("watchdog: success at iteration {iter}");
                s.watchdog.active = false;
                s.shortened = 0;
                Continue(WatchdogTrial::Success(f_trial, augment))
            }
            Some((f_trial, None)) if s.watchdog.trials < WATCHDOG_TRIALS => {
                s.watchdog.trials += 1;
                Continue(WatchdogTrial::Taken(f_trial))
            }
            _ => {
                log::debug!(
                    "watchdog: back to its start after {} trials",
                    s.watchdog.trials
                );
                s.watchdog.active = false;
                s.shortened = 0;
                self.pt.copy_from(&s.watchdog.start);
                self.dir.copy_from(&s.watchdog.direction);
                s.alpha_du = s.watchdog.alpha_du;
                if self.nlp.derivatives(&self.pt.w).is_err() {
                    return Break(Status::EvaluationError);
                }
                Continue(WatchdogTrial::Reverted)
            }
        }
    }

    /// Backtracking from step length `alpha` (halved per trial down to α_min, Eq 23), with a
    /// second-order correction after a rejected first trial that did not reduce the violation;
    /// skipped in the soft restoration phase.
    fn backtrack(
        &mut self,
        reference: Reference,
        mut alpha: f64,
        step: &Step,
        reverted: bool,
    ) -> Option<Accepted> {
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
        let mu = self.mu;
        while alpha >= alpha_min && self.search.soft_iters == 0 {
            self.search.trials += 1;
            let (trial, bounds) = (&mut self.search.trial, self.st.bounds());
            if let Ok((f_trial, theta_t, phi_t)) =
                trial.evaluate(&mut self.nlp, &self.pt.w, &self.dir.dw, alpha, &bounds, mu)
            {
                log::trace!(
                    "  trial α = {alpha:.3e}: θ {theta:.6e} -> {theta_t:.6e}, φ {phi:.10e} -> {phi_t:.10e} (∇φᵀd = {grad_phi_d:.3e}, filter of {})",
                    self.filter.len()
                );
                let thetas = (self.theta_min, self.theta_max);
                if let Some(augment) =
                    filter_test(theta_t, phi_t, alpha, &self.filter, reference, thetas)
                {
                    return Some(Accepted {
                        f: f_trial,
                        augment,
                        alpha,
                        watchdog_step: false,
                    });
                }
                if self.search.trials == 1 && theta_t >= theta && !reverted {
                    let corrected = self.second_order_correction(reference, alpha, theta_t, step);
                    if corrected.is_some() {
                        return corrected;
                    }
                }
            }
            alpha *= 0.5;
        }
        None
    }

    /// Second-order corrections (Sec 2.4) of a rejected full step `alpha`: re-solves with the
    /// constraints' curvature folded into the right-hand side, `c_soc = α c(w) + c(w + α d)`,
    /// up to four times while the violation falls. An accepted correction replaces the
    /// direction.
    fn second_order_correction(
        &mut self,
        reference: Reference,
        alpha: f64,
        theta_t: f64,
        step: &Step,
    ) -> Option<Accepted> {
        let (nw, m, mu, options) = (self.st.nw, self.st.m, self.mu, self.options);
        let (st, pt, buf, kkt) = (&self.st, &self.pt, &mut self.buf, &mut self.kkt);
        let bounds = st.bounds();
        let trial = &mut self.search.trial;
        for i in 0..m {
            buf.c_soc[i] = alpha * pt.c[i] + trial.c[i];
        }
        let mut theta_old = theta_t;
        for _ in 0..4 {
            kkt.rhs[..nw].copy_from_slice(&buf.rhs_top);
            for i in 0..m {
                kkt.rhs[nw + i] = -buf.c_soc[i];
            }
            let t = Instant::now();
            let tail = step.unregularised.then_some(&buf.tail_regularisation[..]);
            solve_direction(&mut kkt.solver, &mut kkt.rhs, options, tail);
            self.count.linalg_time += t.elapsed().as_secs_f64();
            let d_soc = &kkt.rhs[..nw];
            let alpha_soc = primal_fraction_to_boundary(&pt.w, d_soc, &bounds, step.tau);
            let Ok((f_soc, theta_soc, phi_soc)) =
                trial.evaluate(&mut self.nlp, &pt.w, d_soc, alpha_soc, &bounds, mu)
            else {
                break;
            };
            log::trace!(
                "  second-order correction α = {alpha_soc:.3e}: θ {theta_soc:.6e}, φ {phi_soc:.10e}"
            );
            let thetas = (self.theta_min, self.theta_max);
            if let Some(augment) =
                filter_test(theta_soc, phi_soc, alpha, &self.filter, reference, thetas)
            {
                // The corrected step replaces the Newton step.
                let dir = &mut self.dir;
                dir.dw.copy_from_slice(&kkt.rhs[..nw]);
                dir.dy.copy_from_slice(&kkt.rhs[nw..]);
                hold_fixed_rows(&mut dir.dy, &st.row_free);
                multiplier_steps(pt, &dir.dw, &bounds, mu, &mut dir.dzl, &mut dir.dzu);
                self.search.alpha_du = fraction_to_boundary(&pt.z_l, &dir.dzl, step.tau)
                    .min(fraction_to_boundary(&pt.z_u, &dir.dzu, step.tau));
                self.count.second_order_corrections += 1;
                return Some(Accepted {
                    f: f_soc,
                    augment,
                    alpha: alpha_soc,
                    watchdog_step: false,
                });
            }
            if theta_soc > 0.99 * theta_old {
                break;
            }
            theta_old = theta_soc;
            for i in 0..m {
                buf.c_soc[i] = alpha_soc * buf.c_soc[i] + trial.c[i];
            }
        }
        None
    }

    /// IPOPT's soft restoration phase: before the restoration proper, the full step cut to the
    /// boundary (one length for the primal and dual variables) is taken if the filter accepts
    /// it, or if it reduces the primal-dual error of the barrier problem (μ = 0 in free mode)
    /// by a factor 1 − 1e-4. Near an optimum, where rounding makes the barrier function's
    /// descent unreliable, this keeps Newton's method going where a line search would fail. At
    /// most `MAX_SOFT_ITERS` in a row, and only near feasibility (θ <= θ_min): far from it, the
    /// restoration proper is what reduces θ, and soft steps (which may raise θ) would undo its
    /// work.
    fn soft_restoration_step(
        &mut self,
        reference: Reference,
        alpha_max: f64,
        probe: bool,
    ) -> ControlFlow<Status, Option<Accepted>> {
        let (st, pt, mu) = (&self.st, &self.pt, self.mu);
        let bounds = st.bounds();
        let s = &mut self.search;
        let a_soft = alpha_max.min(s.alpha_du);
        s.trials += 1;
        let Ok((f_trial, theta_t, phi_t)) =
            s.trial
                .evaluate(&mut self.nlp, &pt.w, &self.dir.dw, a_soft, &bounds, mu)
        else {
            return Continue(None);
        };
        let mu_pd = if probe { 0.0 } else { mu };
        let thetas = (self.theta_min, self.theta_max);
        let mut accepted = None;
        if let Some(augment) = filter_test(theta_t, phi_t, 0.0, &self.filter, reference, thetas) {
            accepted = Some((f_trial, augment));
            s.soft_iters = 0;
        } else if self.nlp.derivatives(&s.trial.w).is_ok() {
            // The trial point's multipliers and its primal-dual error.
            let (buf, dir) = (&mut self.buf, &self.dir);
            let e_now = primal_dual_error(
                &buf.grad_lag,
                &pt.c,
                &pt.w,
                (&pt.z_l, &pt.z_u),
                &bounds,
                mu_pd,
            );
            for i in 0..st.m {
                buf.lambda_scaled[i] = pt.y[i] + a_soft * dir.dy[i];
            }
            self.nlp.jac_t_times(&buf.lambda_scaled, &mut buf.jty);
            for i in 0..st.nw {
                buf.z_l_trial[i] = pt.z_l[i] + a_soft * dir.dzl[i];
                buf.z_u_trial[i] = pt.z_u[i] + a_soft * dir.dzu[i];
                buf.grad_lag[i] = if st.fixed[i] {
                    0.0
                } else {
                    self.nlp.grad[i] + buf.jty[i] - buf.z_l_trial[i] + buf.z_u_trial[i]
                };
            }
            let z_trial = (&buf.z_l_trial[..], &buf.z_u_trial[..]);
            let e_trial = primal_dual_error(
                &buf.grad_lag,
                &s.trial.c,
                &s.trial.w,
                z_trial,
                &bounds,
                mu_pd,
            );
            log::debug!(
                "soft restoration step α = {a_soft:.3e}: primal-dual error {e_now:.6e} -> {e_trial:.6e}"
            );
            // A trial where the barrier is infinite can have a finite primal-dual error, but
            // the bound multipliers' safeguard (κ_Σ μ / slack) made the next iteration's dual
            // infeasibility infinite (docs/solver.md).
            if e_trial <= (1.0 - 1e-4) * e_now && phi_t.is_finite() {
                accepted = Some((f_trial, false));
                s.soft_iters += 1;
            } else if self.nlp.derivatives(&pt.w).is_err() {
                return Break(Status::EvaluationError);
            }
        }
        if accepted.is_some() {
            s.alpha_du = a_soft;
        }
        Continue(accepted.map(|(f, augment)| Accepted {
            f,
            augment,
            alpha: a_soft,
            watchdog_step: false,
        }))
    }

    /// Moves to the accepted trial point (Sec 2.3): the filter augmented where the test says
    /// so, the multipliers stepped (the bound multipliers then held within κ_Σ of μ / slack,
    /// Eq 16), the derivatives evaluated there.
    pub(super) fn accept_trial(
        &mut self,
        reference: Reference,
        alpha_max: f64,
        a: Accepted,
    ) -> ControlFlow<Status> {
        let Reference { theta, phi, .. } = reference;
        if a.augment {
            self.filter
                .push(((1.0 - C.gamma_theta) * theta, phi - C.gamma_phi * theta));
        }
        let s = &mut self.search;
        if !a.watchdog_step {
            s.shortened = if a.alpha < alpha_max {
                s.shortened + 1
            } else {
                0
            };
        }
        s.alpha_pr = a.alpha;
        let (st, pt, dir, mu) = (&self.st, &mut self.pt, &self.dir, self.mu);
        pt.w.copy_from_slice(&s.trial.w);
        pt.c.copy_from_slice(&s.trial.c);
        pt.f = a.f;
        for i in 0..st.m {
            pt.y[i] += s.alpha_pr * dir.dy[i];
        }
        for i in 0..st.nw {
            if st.has_l[i] {
                let sl = st.slack_l(i, &pt.w);
                pt.z_l[i] = (pt.z_l[i] + s.alpha_du * dir.dzl[i])
                    .clamp(mu / (C.kappa_sigma * sl), C.kappa_sigma * mu / sl);
            }
            if st.has_u[i] {
                let su = st.slack_u(i, &pt.w);
                pt.z_u[i] = (pt.z_u[i] + s.alpha_du * dir.dzu[i])
                    .clamp(mu / (C.kappa_sigma * su), C.kappa_sigma * mu / su);
            }
        }
        if let Err(e) = self.nlp.derivatives(&self.pt.w) {
            log::debug!("derivatives at the new iterate: {}", e.0);
            return Break(Status::EvaluationError);
        }
        self.count.iter += 1;
        Continue(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds<'a>(l: &'a [f64], u: &'a [f64], hl: &'a [bool], hu: &'a [bool]) -> Bounds<'a> {
        Bounds {
            lower: l,
            upper: u,
            has_lower: hl,
            has_upper: hu,
        }
    }

    /// Eq 15: every positive component keeps at least (1 − τ) of itself, the binding one
    /// exactly that; a step that moves nothing towards zero is taken whole.
    #[test]
    fn fraction_to_the_boundary_stops_the_binding_component_at_its_margin() {
        let (v, dv, tau) = ([1.0, 2.0, 0.5], [-4.0, 1.0, -0.1], 0.99);
        let a = fraction_to_boundary(&v, &dv, tau);
        assert_eq!(a, tau * 1.0 / 4.0);
        for i in 0..3 {
            assert!(v[i] + a * dv[i] >= (1.0 - tau) * v[i] * (1.0 - 1e-15));
        }
        assert_eq!(fraction_to_boundary(&v, &[1.0, 0.0, 2.0], tau), 1.0);
        // The primal rule measures the distance to each bound that carries a barrier term.
        let (l, u) = ([0.0, f64::NEG_INFINITY], [1.0, 3.0]);
        let b = bounds(&l, &u, &[true, false], &[true, true]);
        let a = primal_fraction_to_boundary(&[0.5, 2.0], &[1.0, -10.0], &b, tau);
        assert_eq!(a, tau * 0.5);
    }

    /// The filter's test (Sec 2.3): a point the filter dominates, past θ_max or with a
    /// non-finite barrier value is refused; away from feasibility a sufficient decrease of θ or
    /// φ is accepted and augments the filter; near it, when the switching condition holds,
    /// Armijo's condition on φ decides and the filter is left as it is.
    #[test]
    fn the_filter_test_follows_the_switching_rule() {
        let thetas = (1e-4, 1e4);
        let far = Reference {
            theta: 1.0,
            phi: 10.0,
            grad_phi_d: -1.0,
        };
        assert_eq!(filter_test(0.5, 11.0, 1.0, &[], far, thetas), Some(true));
        assert_eq!(
            filter_test(0.5, 11.0, 1.0, &[(0.6, 12.0)], far, thetas),
            Some(true)
        );
        assert_eq!(
            filter_test(0.5, 11.0, 1.0, &[(0.4, 10.5)], far, thetas),
            None
        );
        assert_eq!(filter_test(2e4, 0.0, 1.0, &[], far, thetas), None);
        assert_eq!(filter_test(0.5, f64::NAN, 1.0, &[], far, thetas), None);
        // Neither θ nor φ decreases enough: θ_t > (1 − γ_θ) θ and φ_t > φ − γ_φ θ.
        assert_eq!(filter_test(1.0, 10.0, 1.0, &[], far, thetas), None);
        let near = Reference {
            theta: 1e-6,
            phi: 10.0,
            grad_phi_d: -1.0,
        };
        assert_eq!(filter_test(1e-6, 9.0, 1.0, &[], near, thetas), Some(false));
        // Armijo: φ_t <= φ + η_φ α ∇φᵀd, here 10 − 1e-4.
        assert_eq!(
            filter_test(1e-7, 10.0 - 0.5e-4, 1.0, &[], near, thetas),
            None
        );
    }

    /// `‖∇L‖₁ + ‖c‖₁ + ‖SZe − μe‖₁` by hand.
    #[test]
    fn the_primal_dual_error_sums_the_three_residuals() {
        let (l, u) = ([0.0, 0.0], [2.0, 0.0]);
        let b = bounds(&l, &u, &[true, true], &[true, false]);
        let (w, z_l, z_u) = ([0.5, 1.0], [2.0, 0.1], [4.0, 0.0]);
        let e = primal_dual_error(&[1.0, -2.0], &[0.5], &w, (&z_l, &z_u), &b, 0.1);
        // |0.5·2 − 0.1| + |1·0.1 − 0.1| + |(2 − 0.5)·4 − 0.1| = 0.9 + 0 + 5.9.
        assert!((e - (3.0 + 0.5 + 0.9 + 5.9)).abs() < 1e-14, "{e}");
    }
}
