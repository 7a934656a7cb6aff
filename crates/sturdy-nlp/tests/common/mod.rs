//! A test problem shared by test files (each file is its own crate: `mod common;`).

/// min (x - 3)² over `lower <= x <= upper` from `start` (by default x >= 0 from x = 0: one
/// variable with a bound, so that the start is not already optimal).
pub struct Parabola {
    pub lower: f64,
    pub upper: f64,
    pub start: f64,
}

impl Default for Parabola {
    fn default() -> Self {
        Parabola {
            lower: 0.0,
            upper: f64::INFINITY,
            start: 0.0,
        }
    }
}

impl sturdy_nlp::Problem for Parabola {
    fn num_variables(&self) -> usize {
        1
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn bounds(&self, xl: &mut [f64], xu: &mut [f64], _: &mut [f64], _: &mut [f64]) {
        xl[0] = self.lower;
        xu[0] = self.upper;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x[0] = self.start;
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
