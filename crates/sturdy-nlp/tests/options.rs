//! Options keep IPOPT's names and defaults, and (with the `serde` feature) read from text with
//! unknown names rejected.

use sturdy_nlp::Options;

#[test]
fn ipopt_defaults() {
    let o = Options::default();
    assert_eq!(
        (o.tol, o.acceptable_tol, o.acceptable_iter, o.max_iter),
        (1e-8, 1e-6, 15, 3000)
    );
    assert_eq!(
        (o.mu_init, o.bound_push, o.bound_frac, o.bound_mult_init_val),
        (0.1, 1e-2, 1e-2, 1.0)
    );
    assert_eq!(o.nlp_scaling_max_gradient, 100.0);
}

#[cfg(feature = "serde")]
#[test]
fn options_read_from_json_with_defaults_and_typo_detection() {
    let o: Options = serde_json::from_str(r#"{"tol": 1e-10, "max_iter": 50}"#).unwrap();
    assert_eq!((o.tol, o.max_iter, o.mu_init), (1e-10, 50, 0.1));
    let e = serde_json::from_str::<Options>(r#"{"tolerance": 1e-10}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `tolerance`"), "{e}");
}

/// min (x - 3)² over x >= 0, from x = 0: one variable with a bound, so that the start is not
/// already optimal.
struct Parabola;

impl sturdy_nlp::Problem for Parabola {
    fn num_variables(&self) -> usize {
        1
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], _: &mut [f64], _: &mut [f64]) {
        xl[0] = 0.0;
        xu[0] = f64::INFINITY;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x[0] = 0.0;
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, sturdy_nlp::EvalError> {
        Ok((x[0] - 3.0).powi(2))
    }
    fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), sturdy_nlp::EvalError> {
        g[0] = 2.0 * (x[0] - 3.0);
        Ok(())
    }
    fn constraints(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), sturdy_nlp::EvalError> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![]
    }
    fn jacobian_values(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), sturdy_nlp::EvalError> {
        Ok(())
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn hessian_values(
        &mut self,
        _: &[f64],
        sigma: f64,
        _: &[f64],
        v: &mut [f64],
    ) -> Result<(), sturdy_nlp::EvalError> {
        v[0] = 2.0 * sigma;
        Ok(())
    }
}

/// `acceptable_iter` counts consecutive acceptable iterates, and 0 turns the acceptable stop
/// off, as in IPOPT. With an acceptable tolerance every iterate meets, 1 stops at once and 0
/// runs to the optimum.
#[test]
fn acceptable_iter_zero_turns_the_acceptable_stop_off() {
    use sturdy_nlp::{solve, Status};
    let loose = |acceptable_iter| Options {
        print_level: 0,
        acceptable_tol: 1e10,
        acceptable_iter,
        ..Options::default()
    };
    let once = solve(&mut Parabola, &loose(1));
    assert_eq!((once.status, once.iterations), (Status::Acceptable, 0));
    let off = solve(&mut Parabola, &loose(0));
    assert_eq!(off.status, Status::Optimal);
    assert!((off.x[0] - 3.0).abs() < 1e-6, "x = {}", off.x[0]);
}
