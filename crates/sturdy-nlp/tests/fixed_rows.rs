//! A constraint of fixed variables only (as the contact heights at a re-plan's fixed first
//! knot) is a constant. Its row of the KKT matrix is zero, which would make the matrix singular
//! at every iteration and call for δ_c throughout. The solver decouples such rows instead, so
//! the solve is that of the problem without them.

use sturdy_nlp::{EvalError, Options, Problem, Status};

/// min (x₁ − 2)² + (x₂ − 1)⁴ s.t. x₁ + x₂ = 2, with x₀ fixed at 1 (equal bounds) and, with
/// `with_fixed_row`, a second constraint x₀² = `target` on it alone.
struct WithFixedRow {
    with_fixed_row: bool,
    target: f64,
}

impl Problem for WithFixedRow {
    fn num_variables(&self) -> usize {
        3
    }
    fn num_constraints(&self) -> usize {
        if self.with_fixed_row {
            2
        } else {
            1
        }
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], gl: &mut [f64], gu: &mut [f64]) {
        xl.copy_from_slice(&[1.0, f64::NEG_INFINITY, f64::NEG_INFINITY]);
        xu.copy_from_slice(&[1.0, f64::INFINITY, f64::INFINITY]);
        gl[0] = 2.0;
        gu[0] = 2.0;
        if self.with_fixed_row {
            gl[1] = self.target;
            gu[1] = self.target;
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[1.0, 0.0, 0.0]);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((x[1] - 2.0).powi(2) + (x[2] - 1.0).powi(4))
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g.copy_from_slice(&[0.0, 2.0 * (x[1] - 2.0), 4.0 * (x[2] - 1.0).powi(3)]);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[1] + x[2];
        if self.with_fixed_row {
            g[1] = x[0] * x[0];
        }
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = vec![(0, 1), (0, 2)];
        if self.with_fixed_row {
            p.push((1, 0));
        }
        p
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        v[0] = 1.0;
        v[1] = 1.0;
        if self.with_fixed_row {
            v[2] = 2.0 * x[0];
        }
        Ok(())
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1), (2, 2)]
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        v[0] = if self.with_fixed_row {
            2.0 * lambda[1]
        } else {
            0.0
        };
        v[1] = 2.0 * sigma;
        v[2] = 12.0 * sigma * (x[2] - 1.0).powi(2);
        Ok(())
    }
}

/// Solves [`WithFixedRow`] with the default options, quietly.
fn solve(with_fixed_row: bool, target: f64) -> sturdy_nlp::Solution {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    sturdy_nlp::solve(
        &mut WithFixedRow {
            with_fixed_row,
            target,
        },
        &options,
    )
}

#[test]
fn a_row_of_fixed_variables_leaves_the_solve_unchanged() {
    let plain = solve(false, 1.0);
    let with_row = solve(true, 1.0);
    assert_eq!(plain.status, Status::Optimal);
    assert_eq!(with_row.status, Status::Optimal);
    // The same iterations and factorisations: a singular matrix would cost a factorisation
    // more (the one that finds the zero pivot) and then δ_c on the constraint rows.
    assert_eq!(plain.iterations, with_row.iterations);
    assert_eq!(plain.stats.factorizations, with_row.stats.factorizations);
    for (a, b) in plain.x.iter().zip(&with_row.x) {
        assert!(
            (a - b).abs() <= 1e-13,
            "{:?} against {:?}",
            plain.x,
            with_row.x
        );
    }
    assert_eq!(with_row.lambda[1], 0.0);
}

#[test]
fn a_violated_row_of_fixed_variables_is_infeasible() {
    let sol = solve(true, 4.0);
    assert_eq!(sol.status, Status::LocallyInfeasible);
    assert!((sol.constraint_violation - 3.0).abs() < 1e-9);
    // Its multiplier is not moved by the violation that no step can change.
    assert_eq!(sol.lambda[1], 0.0);
}
