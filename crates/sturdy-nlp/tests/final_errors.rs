//! The unscaled dual infeasibility a solve reports is the original problem's, whatever the
//! gradient-based scaling did: recomputed here from the returned point and multipliers with the
//! problem's own derivatives.

use sturdy_nlp::{EvalError, Options, Problem, Status};

/// min 1e3 ((x₀ − 3)⁴ + (x₁ − 2)²) s.t. 1e3 (x₀ + x₁) = 4e3, x₁ >= 0: gradients of 1e5 and 1e3
/// at the start, so that both the objective and the constraint are scaled down (IPOPT's
/// `nlp_scaling_max_gradient` = 100).
struct Steep;

impl Problem for Steep {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        xl.copy_from_slice(&[f64::NEG_INFINITY, 0.0]);
        xu.fill(f64::INFINITY);
        gl[0] = 4e3;
        gu[0] = 4e3;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[0.0, 0.0]);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(1e3 * ((x[0] - 3.0).powi(4) + (x[1] - 2.0).powi(2)))
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = 4e3 * (x[0] - 3.0).powi(3);
        g[1] = 2e3 * (x[1] - 2.0);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = 1e3 * (x[0] + x[1]);
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1)]
    }
    fn jacobian_values(&mut self, _: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v.fill(1e3);
        Ok(())
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1)]
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        _: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        v[0] = 12e3 * sigma * (x[0] - 3.0).powi(2);
        v[1] = 2e3 * sigma;
        Ok(())
    }
}

/// `‖∇f + Jᵀλ − z_L + z_U‖_∞` at the returned point, from the problem itself.
fn dual_infeasibility(sol: &sturdy_nlp::Solution) -> f64 {
    let mut g = [0.0; 2];
    Steep.gradient(&sol.x, &mut g).unwrap();
    (0..2)
        .map(|i| (g[i] + 1e3 * sol.lambda[0] - sol.z_l[i] + sol.z_u[i]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn reported_dual_infeasibility_is_the_original_problems() {
    // Stopped early, where the dual infeasibility is far from zero and a wrong unscaling would
    // show (the objective's factor here is 1/1080).
    for max_iter in [1, 2, 3] {
        let options = Options {
            max_iter,
            print_level: 0,
            ..Options::default()
        };
        let sol = sturdy_nlp::solve(&mut Steep, &options);
        assert_eq!(sol.status, Status::MaxIterations);
        let expected = dual_infeasibility(&sol);
        assert!(expected > 1e-3, "{expected}");
        assert!(
            (sol.dual_infeasibility - expected).abs() <= 1e-9 * expected,
            "after {max_iter}: reported {} against {expected}",
            sol.dual_infeasibility
        );
    }
    let sol = sturdy_nlp::solve(&mut Steep, &Options::default());
    assert_eq!(sol.status, Status::Optimal);
    // Stationary: 4 (x₀ − 3)³ = 2 (x₁ − 2) on x₀ + x₁ = 4.
    let (a, b) = (sol.x[0], sol.x[1]);
    assert!((a + b - 4.0).abs() < 1e-9 && (2.0 * (a - 3.0).powi(3) - (b - 2.0)).abs() < 1e-6);
    let expected = dual_infeasibility(&sol);
    assert!((sol.dual_infeasibility - expected).abs() <= 1e-9 + 1e-6 * expected);
}
