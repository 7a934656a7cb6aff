//! The optimality error and the termination tests (Eq 5, 6; IPOPT's `OptErrorConvCheck`).

use super::state::{Ipm, Point, Structure};
use super::{Iterate, Status};
use crate::barrier::{norm_1, norm_inf};
use crate::constants::C;
use std::ops::ControlFlow::{self, Break, Continue};

/// The optimality error's parts at the current iterate (Eq 5): the dual and primal
/// infeasibilities, the scaling factors s_d and s_c (Eq 6), and the error E_0 itself.
#[derive(Clone, Copy)]
pub(super) struct Errors {
    pub(super) inf_du: f64,
    pub(super) inf_pr: f64,
    pub(super) s_d: f64,
    pub(super) s_c: f64,
    /// `E_0 = max(‖∇L‖∞ / s_d, ‖c‖∞, ‖SZe‖∞ / s_c)`.
    pub(super) overall: f64,
}

impl Errors {
    /// `E_μ` (Eq 5 with μ), the barrier problem's error at `pt`.
    pub(super) fn barrier_error(&self, st: &Structure, pt: &Point, mu: f64) -> f64 {
        (self.inf_du / self.s_d)
            .max(self.inf_pr)
            .max(complementarity_error(st, pt, mu) / self.s_c)
    }
}

/// `max |(w − w_L) z_L − μ|, |(w_U − w) z_U − μ|` over the bounds with barrier terms.
pub(super) fn complementarity_error(st: &Structure, pt: &Point, mu: f64) -> f64 {
    let mut e = 0.0f64;
    for i in 0..st.nw {
        if st.has_l[i] {
            e = e.max((st.slack_l(i, &pt.w) * pt.z_l[i] - mu).abs());
        }
        if st.has_u[i] {
            e = e.max((st.slack_u(i, &pt.w) * pt.z_u[i] - mu).abs());
        }
    }
    e
}

/// The parts of the optimality error, each `[scaled, unscaled]` as in IPOPT's final summary:
/// scaled is what the termination tests see (the scaled problem, the dual infeasibility divided
/// by s_d and the complementarity by s_c); unscaled is the original problem's, without them.
/// Large multipliers make s_d large, and the scaled test then passes with an unscaled dual
/// infeasibility far above `tol`: compare solvers on the unscaled figures.
#[derive(Clone, Copy)]
pub(super) struct FinalErrors {
    pub(super) dual: [f64; 2],
    pub(super) primal: [f64; 2],
    pub(super) complementarity: [f64; 2],
    pub(super) overall: [f64; 2],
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
    pub(super) fn log(&self) {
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

impl Ipm<'_, '_, '_> {
    /// The optimality error at the current iterate, with the gradient of the Lagrangian left
    /// in `buf.grad_lag`. `Continue(None)`: it was not finite at a watchdog trial, and the iterate is
    /// back where the watchdog started (measure again).
    pub(super) fn optimality_error(&mut self) -> ControlFlow<Status, Option<Errors>> {
        let (st, pt) = (&self.st, &self.pt);
        let (m, nw) = (st.m, st.nw);
        self.nlp.jac_t_times(&pt.y, &mut self.buf.jty);
        for i in 0..nw {
            self.buf.grad_lag[i] = if st.fixed[i] {
                0.0
            } else {
                self.nlp.grad[i] + self.buf.jty[i] - pt.z_l[i] + pt.z_u[i]
            };
        }
        let nz = st.nz;
        let s_d = ((norm_1(&pt.y) + norm_1(&pt.z_l) + norm_1(&pt.z_u)) / (m as f64 + nz).max(1.0))
            .max(C.s_max)
            / C.s_max;
        let s_c = ((norm_1(&pt.z_l) + norm_1(&pt.z_u)) / nz.max(1.0)).max(C.s_max) / C.s_max;
        let inf_du = norm_inf(&self.buf.grad_lag);
        let inf_pr = norm_inf(&pt.c);
        if !(inf_du.is_finite() && inf_pr.is_finite()) {
            // A watchdog trial, taken without the acceptance test, may land where the
            // derivatives or multipliers overflow: back to where the watchdog started.
            if self.search.watchdog.active {
                log::debug!("watchdog: non-finite optimality error, back to its start");
                self.search.watchdog.active = false;
                self.search.shortened = 0;
                self.pt.copy_from(&self.search.watchdog.start);
                if self.nlp.derivatives(&self.pt.w).is_ok() {
                    return Continue(None);
                }
            }
            log::debug!("optimality error not finite: inf_du {inf_du:e}, inf_pr {inf_pr:e}");
            return Break(Status::EvaluationError);
        }
        let compl0 = complementarity_error(st, pt, 0.0);
        let overall = (inf_du / s_d).max(inf_pr).max(compl0 / s_c);
        let unscaled_dual = (self.buf.grad_lag.iter())
            .zip(&st.unscale_du)
            .fold(0.0f64, |a, (g, u)| a.max((g * u).abs()));
        let unscaled_primal = (pt.c.iter())
            .zip(&self.nlp.con_scale)
            .fold(0.0f64, |a, (ci, sc)| a.max((ci / sc).abs()));
        let unscaled_compl = compl0 / self.nlp.obj_scale;
        self.last_errors = FinalErrors {
            dual: [inf_du / s_d, unscaled_dual],
            primal: [inf_pr, unscaled_primal],
            complementarity: [compl0 / s_c, unscaled_compl],
            overall: [
                overall,
                unscaled_dual.max(unscaled_primal).max(unscaled_compl),
            ],
        };
        Continue(Some(Errors {
            inf_du,
            inf_pr,
            s_d,
            s_c,
            overall,
        }))
    }

    /// The iterate as the callback sees it, logged; then the termination tests, in IPOPT's
    /// order: the callback, `tol`, `acceptable_tol` over `acceptable_iter` iterations, a stop
    /// request, the iteration and time limits, divergence. `Break`: the solve ends so.
    pub(super) fn check_termination(&mut self, e: &Errors) -> ControlFlow<Status> {
        let (options, iter) = (self.options, self.count.iter);
        let it = Iterate {
            iter,
            objective: self.pt.f / self.nlp.obj_scale,
            inf_pr: e.inf_pr,
            inf_du: e.inf_du,
            mu: self.mu,
            step: if iter == 0 {
                0.0
            } else {
                norm_inf(&self.dir.dw)
            },
            regularization: self.inertia.delta_w_shown,
            alpha_du: self.search.alpha_du,
            alpha_pr: self.search.alpha_pr,
            line_search_trials: self.search.trials,
            x: &self.pt.w[..self.st.n],
        };
        // A restoration's iterations are logged by its caller, as the main problem's.
        if options.print_level >= 5 && self.depth == 0 {
            log::info!("{iter:4} {}", it.log_columns(it.objective, e.inf_pr));
        }
        if let Some(cb) = self.callback.as_mut() {
            if !cb(&it) {
                return Break(Status::UserStop);
            }
        }
        if e.overall <= options.tol {
            return Break(Status::Optimal);
        }
        if e.overall <= options.acceptable_tol {
            self.count.acceptable += 1;
            // 0 turns the test off, as in IPOPT.
            if options.acceptable_iter > 0 && self.count.acceptable >= options.acceptable_iter {
                return Break(Status::Acceptable);
            }
        } else {
            self.count.acceptable = 0;
        }
        if crate::interrupt::stop_requested() {
            if self.depth == 0 {
                log::warn!("stop requested: the solve ends at iteration {iter}");
            }
            return Break(Status::UserStop);
        }
        if iter >= options.max_iter {
            return Break(Status::MaxIterations);
        }
        if self.start.elapsed().as_secs_f64() > options.max_wall_time {
            return Break(Status::MaxTime);
        }
        if norm_inf(&self.pt.w[..self.st.n]) > 1e20 {
            return Break(Status::Diverging);
        }
        Continue(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The complementarity part of the error is the largest `|s z − μ|` over the bounds with
    /// barrier terms; E_μ takes the largest of the three scaled parts.
    #[test]
    fn the_complementarity_error_is_the_largest_deviation_from_mu() {
        let st = Structure::for_bounds(vec![0.0, f64::NEG_INFINITY], vec![1.0, 3.0], 0);
        let pt = Point {
            w: vec![0.25, 1.0],
            c: vec![],
            f: 0.0,
            y: vec![],
            z_l: vec![2.0, 0.0],
            z_u: vec![0.5, 0.125],
        };
        // (0.25·2, 0.75·0.5, 2·0.125) = (0.5, 0.375, 0.25).
        assert_eq!(complementarity_error(&st, &pt, 0.0), 0.5);
        assert_eq!(complementarity_error(&st, &pt, 0.375), 0.125);
        let e = Errors {
            inf_du: 0.3,
            inf_pr: 0.1,
            s_d: 2.0,
            s_c: 4.0,
            overall: 0.0,
        };
        assert_eq!(e.barrier_error(&st, &pt, 0.0), 0.15);
        assert_eq!(e.barrier_error(&st, &pt, 10.0), (10.0 - 0.25) / 4.0);
    }
}
