//! The feasibility restoration phase (Wächter & Biegler 2006, Sec 3.3): when the filter line
//! search cannot find an acceptable step, find a less infeasible point close to the current one
//! by solving, with the same interior-point method,
//!
//!   min  ρ Σ (pᵢ + nᵢ) + ζ/2 ‖D_R (w − w_R)‖²   s.t.  c(w) − p + n = 0,  w_L <= w <= w_U,  p, n >= 0
//!
//! (Eq 30) with ρ = 1000, ζ = √μ and D_R = diag(min(1, 1/|w_R|)). Its solution either reduces
//! the constraint violation, and the main iteration goes on from there, or is a stationary point
//! of the violation that is still infeasible: the problem is locally infeasible.

use std::cell::RefCell;
use std::rc::Rc;

use crate::problem::{EvalError, Problem};

/// What the restoration problem needs of the (scaled) main problem.
pub(crate) trait Feasibility {
    /// Number of primal variables `w` (variables and slacks).
    fn nw(&self) -> usize;
    /// Number of constraints.
    fn m(&self) -> usize;
    /// Bounds of `w`.
    fn w_bounds(&self) -> (&[f64], &[f64]);
    /// `c(w)`.
    fn residual(&mut self, w: &[f64], c: &mut [f64]) -> Result<(), EvalError>;
    /// The objective `f(w)`.
    fn objective(&mut self, w: &[f64]) -> Result<f64, EvalError>;
    /// The pattern of `∂c/∂w` (rows, columns in `w`).
    fn jacobian_pattern(&self) -> Vec<(usize, usize)>;
    /// Its values at `w`.
    fn jacobian_values(&mut self, w: &[f64], values: &mut [f64]) -> Result<(), EvalError>;
    /// The lower-triangle pattern of `Σ λᵢ ∇²cᵢ(w)`.
    fn hessian_pattern(&self) -> Vec<(usize, usize)>;
    /// Its values (no objective term).
    fn constraint_hessian(
        &mut self,
        w: &[f64],
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError>;
}

const RHO: f64 = 1000.0;

/// The main problem at the last point where the restoration evaluated its constraints: what
/// the caller needs to decide whether that point may end the restoration (acceptable to the
/// main problem's filter), without evaluating the main problem again.
#[derive(Default)]
pub(crate) struct LastPoint {
    /// `w` (the restoration variables' first block).
    pub w: Vec<f64>,
    /// `c(w)`.
    pub c: Vec<f64>,
    /// `f(w)`, NaN where it could not be evaluated.
    pub f: f64,
}

/// The restoration problem over `v = (w, p, n)`.
pub(crate) struct Restoration<'a, F: Feasibility> {
    pub inner: &'a mut F,
    w_r: Vec<f64>,
    d_r: Vec<f64>,
    zeta: f64,
    mu_r: f64,
    c_r: Vec<f64>,
    c: Vec<f64>,
    n_jac_w: usize,
    n_hess_w: usize,
    last: Rc<RefCell<LastPoint>>,
}

impl<'a, F: Feasibility> Restoration<'a, F> {
    /// The restoration problem at the point `w_r` where the line search failed.
    pub fn new(inner: &'a mut F, w_r: &[f64], mu: f64) -> Result<Self, EvalError> {
        let m = inner.m();
        let mut c_r = vec![0.0; m];
        inner.residual(w_r, &mut c_r)?;
        let mu_r = mu.max(c_r.iter().fold(0.0f64, |a, v| a.max(v.abs())));
        let n_jac_w = inner.jacobian_pattern().len();
        let n_hess_w = inner.hessian_pattern().len();
        Ok(Restoration {
            d_r: w_r
                .iter()
                .map(|v| (1.0 / v.abs().max(1e-300)).min(1.0))
                .collect(),
            w_r: w_r.to_vec(),
            zeta: mu.sqrt(),
            mu_r,
            c: vec![0.0; m],
            c_r,
            inner,
            n_jac_w,
            n_hess_w,
            last: Rc::default(),
        })
    }

    /// The barrier parameter to start the restoration with.
    pub fn mu(&self) -> f64 {
        self.mu_r
    }

    /// The main problem at the last point where the constraints were evaluated; shared, so that
    /// an iteration callback can read it while the restoration is being solved.
    pub fn last_point(&self) -> Rc<RefCell<LastPoint>> {
        Rc::clone(&self.last)
    }

    /// `‖c(w)‖_∞` at the restoration's starting point.
    pub fn inf_pr_start(&self) -> f64 {
        self.c_r.iter().fold(0.0f64, |a, v| a.max(v.abs()))
    }

    /// `‖c(w)‖₁` at the restoration's starting point.
    pub fn theta_start(&self) -> f64 {
        self.c_r.iter().map(|v| v.abs()).sum()
    }
}

impl<F: Feasibility> Problem for Restoration<'_, F> {
    fn num_variables(&self) -> usize {
        self.inner.nw() + 2 * self.inner.m()
    }
    fn num_constraints(&self) -> usize {
        self.inner.m()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        let nw = self.inner.nw();
        let (lo, up) = self.inner.w_bounds();
        x_l[..nw].copy_from_slice(lo);
        x_u[..nw].copy_from_slice(up);
        x_l[nw..].fill(0.0);
        x_u[nw..].fill(f64::INFINITY);
        g_l.fill(0.0);
        g_u.fill(0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        // w = w_R; p and n solve the barrier problem in (p, n) for fixed w (Eq 33).
        let (nw, m) = (self.inner.nw(), self.inner.m());
        x[..nw].copy_from_slice(&self.w_r);
        for i in 0..m {
            let a = (self.mu_r - RHO * self.c_r[i]) / (2.0 * RHO);
            let n = a + (a * a + self.mu_r * self.c_r[i] / (2.0 * RHO)).sqrt();
            x[nw + m + i] = n;
            x[nw + i] = self.c_r[i] + n;
        }
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let nw = self.inner.nw();
        let mut f = RHO * x[nw..].iter().sum::<f64>();
        for j in 0..nw {
            f += 0.5 * self.zeta * (self.d_r[j] * (x[j] - self.w_r[j])).powi(2);
        }
        Ok(f)
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let nw = self.inner.nw();
        for j in 0..nw {
            grad[j] = self.zeta * self.d_r[j] * self.d_r[j] * (x[j] - self.w_r[j]);
        }
        grad[nw..].fill(RHO);
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        let (nw, m) = (self.inner.nw(), self.inner.m());
        self.inner.residual(&x[..nw], &mut self.c)?;
        for i in 0..m {
            g[i] = self.c[i] - x[nw + i] + x[nw + m + i];
        }
        let f = self.inner.objective(&x[..nw]).unwrap_or(f64::NAN);
        let mut last = self.last.borrow_mut();
        last.w.clear();
        last.w.extend_from_slice(&x[..nw]);
        last.c.clear();
        last.c.extend_from_slice(&self.c);
        last.f = f;
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let (nw, m) = (self.inner.nw(), self.inner.m());
        let mut p = self.inner.jacobian_pattern();
        for i in 0..m {
            p.push((i, nw + i));
            p.push((i, nw + m + i));
        }
        p
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        let nw = self.inner.nw();
        let k = self.n_jac_w;
        self.inner.jacobian_values(&x[..nw], &mut values[..k])?;
        for pair in values[k..].chunks_mut(2) {
            pair[0] = -1.0;
            pair[1] = 1.0;
        }
        Ok(())
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let nw = self.inner.nw();
        let mut p = self.inner.hessian_pattern();
        p.extend((0..nw).map(|j| (j, j)));
        p
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let nw = self.inner.nw();
        let k = self.n_hess_w;
        self.inner
            .constraint_hessian(&x[..nw], lambda, &mut values[..k])?;
        for j in 0..nw {
            values[k + j] = sigma * self.zeta * self.d_r[j] * self.d_r[j];
        }
        Ok(())
    }
}
