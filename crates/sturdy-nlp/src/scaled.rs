//! The scaled view of the user's problem that the method works on: inequalities get slacks
//! (`g(x) - s = 0`, `g_L <= s <= g_U`), so the primal vector is `w = (x, s)`; the objective and
//! the constraint rows are scaled by the gradient-based factors of the starting point; and
//! evaluation time is measured.

use crate::ipm::restoration::Feasibility;
use crate::problem::{EvalError, Problem};
use std::time::Instant;

/// The scaled problem in the `w = (x, s)` form, with the evaluation buffers.
pub(crate) struct Nlp<'p> {
    pub(crate) problem: &'p mut dyn Problem,
    pub(crate) n: usize,
    pub(crate) m: usize,
    /// Slack index of each inequality row (`None`: equality).
    pub(crate) slack_of_row: Vec<Option<usize>>,
    /// Row of each slack.
    pub(crate) row_of_slack: Vec<usize>,
    pub(crate) w_l: Vec<f64>,
    pub(crate) w_u: Vec<f64>,
    /// Right-hand side of the equality rows (`g_L`).
    pub(crate) g_eq: Vec<f64>,
    pub(crate) g_l: Vec<f64>,
    pub(crate) g_u: Vec<f64>,
    pub(crate) obj_scale: f64,
    pub(crate) con_scale: Vec<f64>,
    pub(crate) jac_pattern: Vec<(usize, usize)>,
    pub(crate) hess_pattern: Vec<(usize, usize)>,
    pub(crate) jac: Vec<f64>,
    pub(crate) hess: Vec<f64>,
    pub(crate) g: Vec<f64>,
    pub(crate) grad: Vec<f64>,
    pub(crate) lambda_buf: Vec<f64>,
    pub(crate) evals_time: f64,
    /// The linear algebra of nested solves on this problem's behalf (restoration phases,
    /// which factor their own KKT matrices): added to the solve's figures at its end.
    pub(crate) nested: crate::ipm::Stats,
}

impl Nlp<'_> {
    pub(crate) fn timed<T>(
        &mut self,
        f: impl FnOnce(&mut dyn Problem) -> Result<T, EvalError>,
    ) -> Result<T, EvalError> {
        let t = Instant::now();
        let r = f(self.problem);
        self.evals_time += t.elapsed().as_secs_f64();
        r
    }

    /// Scaled objective at `w`.
    pub(crate) fn objective(&mut self, w: &[f64]) -> Result<f64, EvalError> {
        let n = self.n;
        let f = self.timed(|p| p.objective(&w[..n]))?;
        if f.is_finite() {
            Ok(self.obj_scale * f)
        } else {
            Err(EvalError("objective is not finite".into()))
        }
    }

    /// Scaled constraint residual `c(w)` into `c`.
    pub(crate) fn residual(&mut self, w: &[f64], c: &mut [f64]) -> Result<(), EvalError> {
        let n = self.n;
        let mut g = std::mem::take(&mut self.g);
        let r = self.timed(|p| p.constraints(&w[..n], &mut g));
        if r.is_ok() {
            for i in 0..self.m {
                let t = match self.slack_of_row[i] {
                    Some(k) => w[n + k],
                    None => self.g_eq[i] * self.con_scale[i],
                };
                c[i] = self.con_scale[i] * g[i] - t;
            }
        }
        self.g = g;
        r?;
        if c.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(EvalError("constraints are not finite".into()))
        }
    }

    /// Scaled gradient of f w.r.t. w (zero for slacks) and the Jacobian values.
    pub(crate) fn derivatives(&mut self, w: &[f64]) -> Result<(), EvalError> {
        let n = self.n;
        let (mut grad, mut jac) = (
            std::mem::take(&mut self.grad),
            std::mem::take(&mut self.jac),
        );
        let r = self.timed(|p| {
            p.gradient(&w[..n], &mut grad[..n])?;
            p.jacobian_values(&w[..n], &mut jac)
        });
        for v in grad[..n].iter_mut() {
            *v *= self.obj_scale;
        }
        for (v, &(row, _)) in jac.iter_mut().zip(&self.jac_pattern) {
            *v *= self.con_scale[row];
        }
        self.grad = grad;
        self.jac = jac;
        r
    }

    /// `y = J_cᵀ v`.
    pub(crate) fn jac_t_times(&self, v: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|x| *x = 0.0);
        for (&(r, c), &a) in self.jac_pattern.iter().zip(&self.jac) {
            y[c] += a * v[r];
        }
        for (k, &r) in self.row_of_slack.iter().enumerate() {
            y[self.n + k] -= v[r];
        }
    }
}

impl Feasibility for Nlp<'_> {
    fn nw(&self) -> usize {
        self.n + self.row_of_slack.len()
    }
    fn m(&self) -> usize {
        self.m
    }
    fn w_bounds(&self) -> (&[f64], &[f64]) {
        (&self.w_l, &self.w_u)
    }
    fn residual(&mut self, w: &[f64], c: &mut [f64]) -> Result<(), EvalError> {
        Nlp::residual(self, w, c)
    }
    fn objective(&mut self, w: &[f64]) -> Result<f64, EvalError> {
        Nlp::objective(self, w)
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = self.jac_pattern.clone();
        p.extend(
            self.row_of_slack
                .iter()
                .enumerate()
                .map(|(k, &r)| (r, self.n + k)),
        );
        p
    }
    fn jacobian_values(&mut self, w: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.derivatives(w)?;
        let k = self.jac.len();
        values[..k].copy_from_slice(&self.jac);
        values[k..].fill(-1.0);
        Ok(())
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        self.hess_pattern.clone()
    }
    fn constraint_hessian(
        &mut self,
        w: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = self.n;
        let mut scaled = std::mem::take(&mut self.lambda_buf);
        for ((out, l), s) in scaled.iter_mut().zip(lambda).zip(&self.con_scale) {
            *out = l * s;
        }
        let r = self.timed(|p| p.hessian_values(&w[..n], 0.0, &scaled, values));
        self.lambda_buf = scaled;
        r
    }
}
