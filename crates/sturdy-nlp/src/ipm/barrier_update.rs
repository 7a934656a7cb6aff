//! The barrier update: the monotone Fiacco-McCormick rule (Eq 7, 8; IPOPT's
//! `MonotoneMuUpdate`), and the adaptive update (Nocedal, Wächter and Waltz, "Adaptive barrier
//! update strategies for nonlinear interior methods", SIAM J. Optim. 19(4), 2009; IPOPT's
//! `AdaptiveMuUpdate`): in free mode an oracle picks μ from the factored KKT matrix
//! (Mehrotra's probing, or the quality function of [`crate::ipm::mu_oracle`]) as long as the
//! iterates make progress by the globalisation's measure; otherwise the monotone rule.

use super::convergence::Errors;
use super::line_search::{fraction_to_boundary, primal_fraction_to_boundary};
use super::mu_oracle::QualityModel;
use super::search_direction::{
    multiplier_steps, newton_rhs, solve_direction, solve_direction_pair,
};
use super::state::{Buffers, Ipm};
use crate::barrier::{complementarity_sum, norm_1};
use crate::constants::C;
use crate::options::{MuGlobalization, MuOracle, MuStrategy, Options};
use std::collections::VecDeque;

/// The adaptive update's memory, and the monotone rule's last value.
pub(super) struct BarrierUpdate {
    /// `mu_strategy adaptive`, on a problem with bounds to measure complementarity on.
    adaptive: bool,
    /// Whether the oracle picks μ (free mode) or the monotone rule does.
    free_mode: bool,
    /// The last optimality errors of free-mode iterates (`KktError` globalisation).
    kkt_refs: VecDeque<f64>,
    /// (objective, constraint violation) of free-mode iterates (`ObjConstrFilter`).
    mu_filter: Vec<(f64, f64)>,
    /// The largest μ the oracle may pick: 1e3 × the first average complementarity.
    mu_max: f64,
    quality: QualityModel,
    /// The monotone rule's last barrier parameter: once μ is there, the barrier problem is the
    /// NLP to within `tol`.
    pub(super) final_mu: f64,
}

impl BarrierUpdate {
    pub(super) fn new(options: &Options, nz: f64) -> BarrierUpdate {
        let adaptive = options.mu_strategy == MuStrategy::Adaptive && nz > 0.0;
        BarrierUpdate {
            adaptive,
            free_mode: adaptive,
            kkt_refs: VecDeque::new(),
            mu_filter: Vec::new(),
            mu_max: f64::NAN,
            quality: QualityModel::default(),
            final_mu: options.tol / 10.0,
        }
    }
}

impl Ipm<'_, '_, '_> {
    /// The barrier update before the search direction: true where μ is the oracle's to pick
    /// once the KKT matrix is factored ([`Ipm::choose_mu`]); else μ follows the monotone rule
    /// here (Eq 7: while `E_μ <= κ_ε μ`, μ ← max(μ_final, min(κ_μ μ, μ^θ_μ))). A new μ empties
    /// the filter, which holds barrier values of the old one.
    pub(super) fn update_barrier(&mut self, e: &Errors) -> bool {
        let probe = self.adaptive_mode(e);
        if !probe {
            let final_mu = self.barrier.final_mu;
            while e.barrier_error(&self.st, &self.pt, self.mu) <= C.kappa_eps * self.mu
                && self.mu > final_mu
            {
                self.mu = final_mu.max((C.kappa_mu * self.mu).min(self.mu.powf(C.theta_mu)));
                self.filter.clear();
            }
        }
        probe
    }

    /// The adaptive update's choice of mode (IPOPT's `CheckSufficientProgress`): free mode
    /// while the iterates progress by the globalisation's measure, remembering each such
    /// iterate; back to the monotone rule, from a μ of `adaptive_mu_monotone_init_factor` ×
    /// the average complementarity, when they do not. True in free mode.
    fn adaptive_mode(&mut self, e: &Errors) -> bool {
        let options = self.options;
        let b = &mut self.barrier;
        if !b.adaptive {
            return false;
        }
        let (f, theta_now) = (self.pt.f, norm_1(&self.pt.c));
        let progress = match options.adaptive_mu_globalization {
            MuGlobalization::ObjConstrFilter => {
                let margin = 1e-5 * e.overall.min(1.0);
                (b.mu_filter.iter()).all(|&(fi, ti)| f + margin <= fi || theta_now + margin <= ti)
            }
            MuGlobalization::KktError => {
                b.kkt_refs.len() < options.adaptive_mu_kkterror_red_iters
                    || e.overall
                        <= options.adaptive_mu_kkterror_red_fact
                            * b.kkt_refs.iter().fold(0.0f64, |a, &r| a.max(r))
            }
            MuGlobalization::NeverMonotoneMode => true,
        };
        let (pt, bounds) = (&self.pt, self.st.bounds());
        let avg_compl = complementarity_sum(&pt.w, &pt.z_l, &pt.z_u, &bounds) / self.st.nz;
        if b.mu_max.is_nan() {
            b.mu_max = 1e3 * avg_compl;
        }
        if b.free_mode && !progress {
            b.free_mode = false;
            self.mu = (options.adaptive_mu_monotone_init_factor * avg_compl)
                .clamp(options.mu_min, b.mu_max);
            self.filter.clear();
            return false;
        }
        if !progress {
            return false;
        }
        b.free_mode = true;
        // Remember the point as accepted.
        match options.adaptive_mu_globalization {
            MuGlobalization::ObjConstrFilter => {
                b.mu_filter.retain(|&(fi, ti)| fi < f || ti < theta_now);
                b.mu_filter.push((f, theta_now));
            }
            MuGlobalization::KktError => {
                b.kkt_refs.push_back(e.overall);
                if b.kkt_refs.len() > options.adaptive_mu_kkterror_red_iters {
                    b.kkt_refs.pop_front();
                }
            }
            MuGlobalization::NeverMonotoneMode => {}
        }
        true
    }

    /// Free mode's μ = σ · (average complementarity), σ from the oracle, with the factored
    /// KKT matrix; leaves the Newton right-hand side for the new μ in `kkt.rhs`. Both oracles
    /// look along the affine-scaling step (μ = 0); the quality function also along the
    /// centring step (the step's part that is linear in μ), and then returns the two solves'
    /// residuals and the average complementarity: the step for the new μ is their
    /// combination, without a third solve.
    pub(super) fn choose_mu(&mut self, e: &Errors, unregularised: bool) -> Option<(f64, f64, f64)> {
        let (options, st, pt, nw) = (self.options, &self.st, &self.pt, self.st.nw);
        let bounds = st.bounds();
        let Buffers {
            grad_lag,
            jty,
            tail_regularisation,
            step_aff,
            step_cen,
            full_aff,
            full_avg,
            ..
        } = &mut self.buf;
        let (grad, jty) = (&self.nlp.grad, &*jty);
        let tail = unregularised.then_some(&tail_regularisation[..]);
        let avg = complementarity_sum(&pt.w, &pt.z_l, &pt.z_u, &bounds) / st.nz;
        let rhs = &mut self.kkt.rhs;
        // The quality function's two solves share their passes over the factor.
        newton_rhs(rhs, grad, jty, pt, st, 0.0);
        let kkt = &mut self.kkt.solver;
        let (residual_aff, residual_avg) = match options.mu_oracle {
            MuOracle::QualityFunction => {
                newton_rhs(full_avg, grad, jty, pt, st, avg);
                solve_direction_pair(kkt, rhs, full_avg, options, tail)
            }
            MuOracle::Probing => (solve_direction(kkt, rhs, options, tail), 0.0),
        };
        step_aff.copy_from_slice(&rhs[..nw]);
        let mut combination = None;
        let b = &mut self.barrier;
        let sigma = match options.mu_oracle {
            MuOracle::Probing => {
                // Mehrotra: σ = (μ_aff / average)³, μ_aff the complementarity after the
                // affine step to the boundary (in the direction's and the trial's buffers).
                let (dzl, dzu) = (&mut self.dir.dzl, &mut self.dir.dzu);
                multiplier_steps(pt, step_aff, &bounds, 0.0, dzl, dzu);
                let a_pr = primal_fraction_to_boundary(&pt.w, step_aff, &bounds, 1.0);
                let a_du = fraction_to_boundary(&pt.z_l, dzl, 1.0)
                    .min(fraction_to_boundary(&pt.z_u, dzu, 1.0));
                let trial_w = &mut self.search.trial.w;
                for i in 0..nw {
                    trial_w[i] = pt.w[i] + a_pr * step_aff[i];
                    dzl[i] = pt.z_l[i] + a_du * dzl[i];
                    dzu[i] = pt.z_u[i] + a_du * dzu[i];
                }
                let mu_aff = complementarity_sum(trial_w, dzl, dzu, &bounds) / st.nz;
                (mu_aff / avg).powi(3).min(options.sigma_max)
            }
            MuOracle::QualityFunction => {
                full_aff.copy_from_slice(rhs);
                combination = Some((residual_aff, residual_avg, avg));
                for i in 0..nw {
                    step_cen[i] = full_avg[i] - step_aff[i];
                }
                let q = &mut b.quality;
                q.load(&pt.w, &pt.z_l, &pt.z_u, &bounds, step_aff, step_cen, avg);
                q.tau = C.tau_min.max(1.0 - e.overall);
                q.dual = grad_lag.iter().map(|v| v * v).sum::<f64>() / nw.max(1) as f64;
                q.primal = pt.c.iter().map(|v| v * v).sum::<f64>() / st.m.max(1) as f64;
                q.minimise(
                    options.sigma_min,
                    options.sigma_max,
                    options.mu_min,
                    b.mu_max,
                )
            }
        };
        let mu_new = (sigma * avg).clamp(options.mu_min, b.mu_max);
        if mu_new != self.mu {
            // The filter holds barrier values of the old μ.
            self.filter.clear();
        }
        self.mu = mu_new;
        newton_rhs(rhs, grad, jty, pt, st, self.mu);
        combination
    }
}

#[cfg(test)]
mod tests {
    use crate::{solve_with, EvalError, MuStrategy, Options, Problem, Status};

    /// min Σ (x_i − 2)² with 0 <= x_i <= 1: the optimum sits on the upper bounds, so the
    /// barrier parameter has to go all the way down.
    struct Box3;

    impl Problem for Box3 {
        fn num_variables(&self) -> usize {
            3
        }
        fn num_constraints(&self) -> usize {
            0
        }
        fn bounds(&self, xl: &mut [f64], xu: &mut [f64], _: &mut [f64], _: &mut [f64]) {
            xl.fill(0.0);
            xu.fill(1.0);
        }
        fn initial_point(&self, x: &mut [f64]) {
            x.fill(0.5)
        }
        fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
            Ok(x.iter().map(|v| (v - 2.0) * (v - 2.0)).sum())
        }
        fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
            for (gi, xi) in g.iter_mut().zip(x) {
                *gi = 2.0 * (xi - 2.0);
            }
            Ok(())
        }
        fn constraints(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Ok(())
        }
        fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
            vec![]
        }
        fn jacobian_values(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
            Ok(())
        }
        fn hessian_pattern(&self) -> Vec<(usize, usize)> {
            vec![(0, 0), (1, 1), (2, 2)]
        }
        fn hessian_values(
            &mut self,
            _: &[f64],
            s: f64,
            _: &[f64],
            v: &mut [f64],
        ) -> Result<(), EvalError> {
            v.fill(2.0 * s);
            Ok(())
        }
    }

    fn barrier_parameters(options: &Options) -> (Status, Vec<f64>) {
        let mut mus = Vec::new();
        let mut record = |it: &crate::Iterate| {
            mus.push(it.mu);
            true
        };
        let sol = solve_with(&mut Box3, options, None, Some(&mut record));
        (sol.status, mus)
    }

    /// Monotone mode: every change of μ is Eq 7's rule, `μ ← max(tol/10, min(κ_μ μ, μ^θ_μ))`,
    /// applied once or several times, and μ never rises; with the optimum on the bounds it
    /// falls by orders of magnitude before the solve ends.
    #[test]
    fn the_monotone_rule_is_fiacco_mccormick() {
        let options = Options {
            print_level: 0,
            ..Options::default()
        };
        let (status, mus) = barrier_parameters(&options);
        assert_eq!(status, Status::Optimal);
        let final_mu = options.tol / 10.0;
        let rule = |mu: f64| final_mu.max((0.2 * mu).min(mu.powf(1.5)));
        assert_eq!(mus[0], options.mu_init);
        for pair in mus.windows(2) {
            let (mut mu, next) = (pair[0], pair[1]);
            while mu > next && mu > final_mu {
                mu = rule(mu);
            }
            assert_eq!(mu, next, "μ {} -> {}", pair[0], pair[1]);
        }
        assert!(*mus.last().unwrap() < 1e-6 * options.mu_init, "{mus:?}");
    }

    /// Adaptive mode: the oracle's μ stays within [mu_min, 1e3 × the first average
    /// complementarity], and the solve ends at the same optimum.
    #[test]
    fn the_adaptive_update_stays_within_its_bounds() {
        let options = Options {
            print_level: 0,
            mu_strategy: MuStrategy::Adaptive,
            ..Options::default()
        };
        let (status, mus) = barrier_parameters(&options);
        assert_eq!(status, Status::Optimal);
        // The start is pushed to 0.5 and z = 1: average complementarity 0.5.
        let mu_max = 1e3 * 0.5;
        assert!(
            mus.iter()
                .skip(1)
                .all(|&mu| mu >= options.mu_min && mu <= mu_max),
            "{mus:?}"
        );
        assert!(mus.iter().any(|&mu| mu != options.mu_init), "μ never moved");
    }
}
