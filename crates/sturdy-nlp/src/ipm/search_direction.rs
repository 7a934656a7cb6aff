//! The search direction (Sec 2.2; IPOPT's `PDSearchDirCalc` and `PDFullSpaceSolver`): the
//! Newton step of the barrier problem from the KKT system, with the Hessian of the Lagrangian,
//! the primal-dual barrier Hessian Σ, the inertia correction, the barrier oracle's μ, the
//! solve (iterative refinement, stricter pivoting where it is inaccurate), and the bound
//! multipliers' steps; then the step lengths' fraction-to-the-boundary limits (Eq 15).

use super::convergence::Errors;
use super::line_search::{fraction_to_boundary, primal_fraction_to_boundary};
use super::state::Kkt;
use super::state::{Ipm, Point, Structure};
use super::Status;
use crate::barrier::{norm_inf, Bounds};
use crate::constants::C;
use crate::options::{MuOracle, Options};
use crate::scaled::Nlp;
use std::ops::ControlFlow::{self, Break, Continue};
use std::time::Instant;
use sturdy_ldl::KktSolver;

/// What the line search needs of the direction besides the direction itself.
pub(super) struct Step {
    /// The fraction to the boundary τ (Eq 15).
    pub(super) tau: f64,
    /// The largest primal step length within it.
    pub(super) alpha_max: f64,
    /// Whether the step was solved towards the matrix without δ_c (the tail).
    pub(super) unregularised: bool,
}

/// The Newton step's right-hand side for barrier parameter `mu`: `−(∇φ_μ + J_cᵀ y)` (zero on
/// fixed variables) over `−c`; `jty` is `J_cᵀ y`.
pub(super) fn newton_rhs(
    rhs: &mut [f64],
    grad: &[f64],
    jty: &[f64],
    pt: &Point,
    st: &Structure,
    mu: f64,
) {
    let (w, b) = (&pt.w, st.bounds());
    let nw = w.len();
    for i in 0..nw {
        let mut g = grad[i] + jty[i];
        if b.has_lower[i] {
            g -= mu / (w[i] - b.lower[i]);
        }
        if b.has_upper[i] {
            g += mu / (b.upper[i] - w[i]);
        }
        rhs[i] = if st.fixed[i] { 0.0 } else { -g };
    }
    for (r, ci) in rhs[nw..].iter_mut().zip(&pt.c) {
        *r = -ci;
    }
}

/// The bound-multiplier steps that go with the primal step `dw` (from the linearised
/// complementarity: `dz_L = μ/(w − w_L) − z_L − Σ_L dw`, `dz_U = μ/(w_U − w) − z_U + Σ_U dw`).
pub(super) fn multiplier_steps(
    pt: &Point,
    dw: &[f64],
    b: &Bounds,
    mu: f64,
    dzl: &mut [f64],
    dzu: &mut [f64],
) {
    let (w, z_l, z_u) = (&pt.w, &pt.z_l, &pt.z_u);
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

/// A search-direction solve: with the factor, and in the tail (`tail` holds δ_c's diagonal)
/// towards the matrix without δ_c. Returns the factored system's residual.
pub(super) fn solve_direction(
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
pub(super) fn solve_direction_pair(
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

/// Zeroes the multiplier steps of the constraints of fixed variables only: their KKT rows are
/// `−Δy = −c`, so a violated one would otherwise move its multiplier by its (unchangeable)
/// violation at every iteration, and with it s_d.
pub(super) fn hold_fixed_rows(dy: &mut [f64], row_free: &[bool]) {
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
pub(super) fn least_squares_multipliers(
    nlp: &Nlp<'_>,
    st: &Structure,
    kkt: &mut Kkt,
    (z_l, z_u): (&[f64], &[f64]),
    y: &mut [f64],
    (threshold, refinements): (f64, usize),
) {
    let (nw, m, nh) = (st.nw, st.m, nlp.hess_pattern.len());
    let (values, shift, rhs) = (&mut kkt.values, &mut kkt.shift, &mut kkt.rhs);
    values[..nh].iter_mut().for_each(|v| *v = 0.0);
    for (k, (&a, &skip)) in nlp.jac.iter().zip(&st.jac_touches_fixed).enumerate() {
        values[nh + k] = if skip { 0.0 } else { a };
    }
    values[nh + nlp.jac.len()..]
        .iter_mut()
        .for_each(|v| *v = -1.0);
    shift[..nw].iter_mut().for_each(|v| *v = 1.0);
    // Rows of fixed variables only are decoupled (see `Structure::row_free`).
    for (v, &free) in shift[nw..].iter_mut().zip(&st.row_free) {
        *v = if free { 0.0 } else { -1.0 };
    }
    if kkt
        .solver
        .factorize(values, shift)
        .is_ok_and(|i| i.positive == nw && i.negative == m)
    {
        for i in 0..nw {
            rhs[i] = if st.fixed[i] {
                0.0
            } else {
                -(nlp.grad[i] - z_l[i] + z_u[i])
            };
        }
        rhs[nw..].iter_mut().for_each(|v| *v = 0.0);
        kkt.solver.solve(rhs, refinements);
        let size = norm_inf(&rhs[nw..]);
        let kept = threshold <= 0.0 || size <= threshold;
        log::trace!("least-squares multipliers: |y| = {size:.3e}, kept: {kept}");
        if kept {
            y.copy_from_slice(&rhs[nw..]);
        }
    }
}

impl Ipm<'_, '_, '_> {
    /// The search direction `self.dir` at the current iterate, for `μ` (or, where `probe`,
    /// for the μ the oracle picks here), with the dual step length in `search.alpha_du`.
    pub(super) fn search_direction(
        &mut self,
        e: &Errors,
        probe: bool,
    ) -> ControlFlow<Status, Step> {
        self.evaluate_hessian()?;
        self.assemble_kkt();
        let t_la = Instant::now();
        let (mut correction, unregularised) = self.factor_kkt()?;
        // With the quality function, the two residuals of the solves whose combination is the
        // step, and the average complementarity.
        let mut combination = None;
        // Mehrotra's probe only sets σ; in the tail, at μ's floor, μ stays there and the probe
        // (an affine solve, with its GMRES steps) is skipped (docs/solver.md, "Regularisation
        // in the tail").
        let keep_floor = self.options.mu_oracle == MuOracle::Probing
            && unregularised
            && self.mu <= self.options.mu_min;
        if probe && !keep_floor {
            combination = self.choose_mu(e, unregularised);
        }
        // Fraction to the boundary: free mode ties it to the optimality error, the monotone rule
        // to μ.
        let tau = if probe {
            C.tau_min.max(1.0 - e.overall)
        } else {
            C.tau_min.max(1.0 - self.mu)
        };
        self.solve_newton_system(combination, unregularised, correction.wanted);
        if correction.wrong_inertia_taken && self.curvature_test_fails(&mut correction)? {
            self.kkt.rhs.copy_from_slice(&self.buf.rhs_saved);
            let tail = unregularised.then_some(&self.buf.tail_regularisation[..]);
            let residual =
                solve_direction(&mut self.kkt.solver, &mut self.kkt.rhs, self.options, tail);
            log::trace!("KKT solve after the curvature test: residual {residual:.2e}");
        }
        self.inertia.record(&correction);
        self.count.linalg_time += t_la.elapsed().as_secs_f64();
        let alpha_max = self.take_step_from_rhs(tau);
        Continue(Step {
            tau,
            alpha_max,
            unregularised,
        })
    }

    /// The Hessian of the Lagrangian at the current iterate (scaled: σ = obj_scale, λ the
    /// scaled multipliers), into `nlp.hess`.
    fn evaluate_hessian(&mut self) -> ControlFlow<Status> {
        let (n, m) = (self.st.n, self.st.m);
        for i in 0..m {
            self.buf.lambda_scaled[i] = self.pt.y[i] * self.nlp.con_scale[i];
        }
        let lambda = &self.buf.lambda_scaled;
        let (xw, sigma) = (&self.pt.w[..n], self.nlp.obj_scale);
        let mut hess = std::mem::take(&mut self.nlp.hess);
        let r = self
            .nlp
            .timed(|p| p.hessian_values(xw, sigma, lambda, &mut hess));
        self.nlp.hess = hess;
        if let Err(e) = r {
            log::debug!("Hessian of the Lagrangian: {}", e.0);
            return Break(Status::EvaluationError);
        }
        Continue(())
    }

    /// The KKT matrix's values (the Hessian's and Jacobian's, 0 where they touch a fixed
    /// variable; the slacks' −1), Σ, and the Newton right-hand side for μ.
    fn assemble_kkt(&mut self) {
        let (st, pt, values) = (&self.st, &self.pt, &mut self.kkt.values);
        let nh = self.nlp.hess_pattern.len();
        for (k, (&h, &skip)) in self.nlp.hess.iter().zip(&st.hess_touches_fixed).enumerate() {
            values[k] = if skip { 0.0 } else { h };
        }
        for (k, (&a, &skip)) in self.nlp.jac.iter().zip(&st.jac_touches_fixed).enumerate() {
            values[nh + k] = if skip { 0.0 } else { a };
        }
        for v in values[nh + self.nlp.jac.len()..].iter_mut() {
            *v = -1.0;
        }
        let sigma = &mut self.buf.sigma_diag;
        sigma.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..st.nw {
            if st.has_l[i] {
                sigma[i] += pt.z_l[i] / st.slack_l(i, &pt.w);
            }
            if st.has_u[i] {
                sigma[i] += pt.z_u[i] / st.slack_u(i, &pt.w);
            }
        }
        newton_rhs(
            &mut self.kkt.rhs,
            &self.nlp.grad,
            &self.buf.jty,
            pt,
            st,
            self.mu,
        );
    }

    /// Solves the factored system for the right-hand side in `kkt.rhs` (or combines the
    /// oracle's two solves, the right-hand side being affine in μ), saving the right-hand side
    /// first. An inaccurate solve (IPOPT's `residual_ratio_max`) is factored again with a
    /// stricter pivot threshold, if there is one, and solved again if the inertia is still
    /// right.
    fn solve_newton_system(
        &mut self,
        combination: Option<(f64, f64, f64)>,
        unregularised: bool,
        wanted: sturdy_ldl::Inertia,
    ) {
        let (nw, options) = (self.st.nw, self.options);
        let (kkt, buf) = (&mut self.kkt, &mut self.buf);
        let tail = unregularised.then_some(&buf.tail_regularisation[..]);
        buf.rhs_top.copy_from_slice(&kkt.rhs[..nw]);
        let rhs_norm = norm_inf(&kkt.rhs);
        buf.rhs_saved.copy_from_slice(&kkt.rhs);
        let mut residual = match combination {
            // The step is affine in μ too: no third solve. Its residual is at most the same
            // combination of the two solves' residuals.
            Some((residual_aff, residual_avg, avg)) => {
                let t = self.mu / avg;
                for ((r, &a), &b) in kkt.rhs.iter_mut().zip(&buf.full_aff).zip(&buf.full_avg) {
                    *r = a + t * (b - a);
                }
                (1.0 - t).abs() * residual_aff + t.abs() * residual_avg
            }
            None => solve_direction(&mut kkt.solver, &mut kkt.rhs, options, tail),
        };
        log::trace!("KKT solve: residual {residual:.2e} of right-hand side {rhs_norm:.2e}");
        while residual > 1e-10 * rhs_norm.max(1.0) && kkt.solver.increase_quality(options.pivtolmax)
        {
            self.count.factorizations += 1;
            if kkt.solver.factorize(&kkt.values, &kkt.shift).ok() != Some(wanted) {
                break;
            }
            kkt.rhs.copy_from_slice(&buf.rhs_saved);
            residual = solve_direction(&mut kkt.solver, &mut kkt.rhs, options, tail);
            log::trace!("KKT solve again: residual {residual:.2e}");
        }
    }

    /// The direction from the solved system in `kkt.rhs`, with the multipliers' steps; the
    /// dual step length into `search.alpha_du`. Returns the largest primal step length.
    fn take_step_from_rhs(&mut self, tau: f64) -> f64 {
        let (st, pt, dir, rhs) = (&self.st, &self.pt, &mut self.dir, &self.kkt.rhs);
        let (nw, bounds) = (st.nw, st.bounds());
        dir.dw.copy_from_slice(&rhs[..nw]);
        dir.dy.copy_from_slice(&rhs[nw..]);
        hold_fixed_rows(&mut dir.dy, &st.row_free);
        multiplier_steps(pt, &dir.dw, &bounds, self.mu, &mut dir.dzl, &mut dir.dzu);
        self.search.alpha_du = fraction_to_boundary(&pt.z_l, &dir.dzl, tau)
            .min(fraction_to_boundary(&pt.z_u, &dir.dzu, tau));
        primal_fraction_to_boundary(&pt.w, &dir.dw, &bounds, tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ipm::state::{Point, Structure};

    /// Two bounded components and a free one; one constraint.
    fn setup() -> (Structure, Point) {
        let st = Structure::for_bounds(
            vec![0.0, -1.0, f64::NEG_INFINITY],
            vec![2.0, f64::INFINITY, 5.0],
            1,
        );
        let pt = Point {
            w: vec![0.5, 1.0, 4.0],
            c: vec![0.25],
            f: 0.0,
            y: vec![0.0],
            z_l: vec![1.5, 0.3, 0.0],
            z_u: vec![0.7, 0.0, 2.0],
        };
        (st, pt)
    }

    /// The multiplier steps solve the linearised complementarity `Z dw + S dz = μ − S z` of
    /// every bound that carries a barrier term (with S the slack, and dw's sign for upper
    /// bounds), and are zero for the rest.
    #[test]
    fn multiplier_steps_solve_the_linearised_complementarity() {
        let (st, pt) = setup();
        let (dw, mu) = ([0.3, -0.2, 0.9], 0.05);
        let (mut dzl, mut dzu) = ([0.0; 3], [0.0; 3]);
        multiplier_steps(&pt, &dw, &st.bounds(), mu, &mut dzl, &mut dzu);
        for i in 0..3 {
            if st.has_l[i] {
                let s = st.slack_l(i, &pt.w);
                let r = pt.z_l[i] * dw[i] + s * dzl[i] - (mu - s * pt.z_l[i]);
                assert!(r.abs() < 1e-15, "lower {i}: {r}");
            } else {
                assert_eq!(dzl[i], 0.0);
            }
            if st.has_u[i] {
                let s = st.slack_u(i, &pt.w);
                let r = -pt.z_u[i] * dw[i] + s * dzu[i] - (mu - s * pt.z_u[i]);
                assert!(r.abs() < 1e-15, "upper {i}: {r}");
            } else {
                assert_eq!(dzu[i], 0.0);
            }
        }
    }

    /// The right-hand side is `−(∇f + Jᵀy − μ/(w − w_L) + μ/(w_U − w))` over `−c`.
    #[test]
    fn the_newton_right_hand_side_is_the_barrier_gradient_and_the_violation() {
        let (st, pt) = setup();
        let (grad, jty, mu) = ([1.0, -2.0, 0.5], [0.1, 0.2, 0.3], 0.1);
        let mut rhs = [0.0; 4];
        newton_rhs(&mut rhs, &grad, &jty, &pt, &st, mu);
        let expected = [
            -(1.0 + 0.1 - mu / 0.5 + mu / 1.5),
            -(-2.0 + 0.2 - mu / 2.0),
            -(0.5 + 0.3 + mu / 1.0),
            -0.25,
        ];
        for (a, b) in rhs.iter().zip(&expected) {
            assert!((a - b).abs() < 1e-15, "{rhs:?} vs {expected:?}");
        }
    }

    /// A row of fixed variables only keeps its multiplier.
    #[test]
    fn rows_of_fixed_variables_keep_their_multipliers() {
        let mut dy = [1.0, 2.0, 3.0];
        hold_fixed_rows(&mut dy, &[true, false, true]);
        assert_eq!(dy, [1.0, 0.0, 3.0]);
    }
}
