//! A stop request ends every solve at its next iteration with `UserStop` and its last
//! iterate. (A file of its own: the request is process-wide, and the tests of one file run in
//! one process at the same time.)

use sturdy_nlp::{clear_stop_request, request_stop, solve, EvalError, Options, Problem, Status};

/// min (x - 3)² + (y + 1)², unconstrained but for x >= 0: a few iterations from (0, 0).
struct Bowl;

impl Problem for Bowl {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], _: &mut [f64], _: &mut [f64]) {
        xl.copy_from_slice(&[0.0, f64::NEG_INFINITY]);
        xu.fill(f64::INFINITY);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.fill(0.0);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((x[0] - 3.0).powi(2) + (x[1] + 1.0).powi(2))
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = 2.0 * (x[0] - 3.0);
        g[1] = 2.0 * (x[1] + 1.0);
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
        vec![(0, 0), (1, 1)]
    }
    fn hessian_values(
        &mut self,
        _: &[f64],
        sigma: f64,
        _: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        v.fill(2.0 * sigma);
        Ok(())
    }
}

#[test]
fn a_stop_request_ends_the_solve_at_once_and_clearing_it_lets_solves_run() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let free = solve(&mut Bowl, &options);
    assert_eq!(free.status, Status::Optimal);
    assert!(free.iterations > 1, "{} iterations", free.iterations);

    request_stop();
    let stopped = solve(&mut Bowl, &options);
    assert_eq!((stopped.status, stopped.iterations), (Status::UserStop, 0));
    // The last iterate is returned: the start, pushed into its bound.
    assert_eq!(stopped.x.len(), 2);
    assert!(stopped.x[0] > 0.0 && stopped.x.iter().all(|x| x.is_finite()));

    clear_stop_request();
    let again = solve(&mut Bowl, &options);
    assert_eq!(
        (again.status, again.iterations),
        (Status::Optimal, free.iterations)
    );
}
