//! A Hessian singular on the null space of a rank-deficient Jacobian (as a foot held at two
//! points: redundant contact forces and corrections that no cost or row pins) makes the KKT
//! matrix singular at δ_w = 0 in every iteration. After three such iterations the solver takes
//! the Hessian as degenerate (IPOPT's `hess_degenerate`) and starts every inertia correction at
//! δ_w > 0, which saves the singular factorisation each iteration costs otherwise.

use sturdy_nlp::{EvalError, Options, Problem, Status};

/// Rosenbrock's function in x₀, x₁ subject to x₀ + x₂ = 1 written twice (2x₀ + 2x₂ = 2), and a
/// variable x₃ that appears nowhere: minimum at (1, 1, 0, x₃⁰).
struct DegenerateRosenbrock;

impl Problem for DegenerateRosenbrock {
    fn num_variables(&self) -> usize {
        4
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        xl.fill(f64::NEG_INFINITY);
        xu.fill(f64::INFINITY);
        gl.copy_from_slice(&[1.0, 2.0]);
        gu.copy_from_slice(&[1.0, 2.0]);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[-1.2, 1.0, 2.2, 0.5]);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2))
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        let r = x[1] - x[0] * x[0];
        g.copy_from_slice(&[-2.0 * (1.0 - x[0]) - 400.0 * x[0] * r, 200.0 * r, 0.0, 0.0]);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] + x[2];
        g[1] = 2.0 * x[0] + 2.0 * x[2];
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 2), (1, 0), (1, 2)]
    }
    fn jacobian_values(&mut self, _x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v.copy_from_slice(&[1.0, 1.0, 2.0, 2.0]);
        Ok(())
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 0), (1, 1)]
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        _lambda: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        v[0] = sigma * (2.0 - 400.0 * (x[1] - x[0] * x[0]) + 800.0 * x[0] * x[0]);
        v[1] = sigma * (-400.0 * x[0]);
        v[2] = sigma * 200.0;
        Ok(())
    }
}

#[test]
fn a_hessian_singular_on_the_null_space_is_factored_once_an_iteration() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let sol = sturdy_nlp::solve(&mut DegenerateRosenbrock, &options);
    assert_eq!(sol.status, Status::Optimal);
    for (x, want) in sol.x.iter().zip([1.0, 1.0, 0.0, 0.5]) {
        assert!((x - want).abs() < 1e-7, "{:?}", sol.x);
    }
    // Every iteration needs δ_w (x₃ has no curvature) and δ_c (the rows are dependent).
    // Algorithm IC as it is factors at least twice an iteration: δ_w = 0 is singular. Once the
    // Hessian is taken as degenerate (after three iterations) one factorisation an iteration is
    // left, but where the first δ_w trial has the wrong inertia (Rosenbrock's valley).
    let (its, facts) = (sol.iterations, sol.stats.factorizations);
    assert!(its >= 10, "{its} iterations: too few to tell");
    // Measured: 25 factorisations in 21 iterations (43 with every δ_w = 0 trial).
    assert!(
        facts <= its + 8,
        "{facts} factorisations in {its} iterations"
    );
}
