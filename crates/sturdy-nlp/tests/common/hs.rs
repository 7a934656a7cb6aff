//! Hock-Schittkowski test problems with their published optimal objective values, from the
//! standard starting points.
//!
//! Source: W. Hock and K. Schittkowski, "Test Examples for Nonlinear Programming Codes",
//! Lecture Notes in Economics and Mathematical Systems 187, Springer, 1981 (problem numbers
//! and optimal values as listed there; the same set as in K. Schittkowski, "More Test Examples
//! for Nonlinear Programming Codes", 1987, for HS071 and HS076).
//!
//! Derivatives come from sturdy-ad (a dev-dependency; the solver itself knows nothing of it):
//! each problem is written once, generic over `Real`. Shared by tests/hock_schittkowski.rs,
//! examples/hs_iterates.rs and benches/hs_backends.rs (each includes this file as a module).
#![allow(dead_code)]

use sturdy_ad::{Function, SparseTape, Workspace};
use sturdy_nlp::{EvalError, Problem};
use sturdy_spatial::Real;

pub const INF: f64 = f64::INFINITY;

/// A test problem: objective and constraints as one generic function `[f, g...]`.
#[derive(Clone)]
pub struct Hs {
    pub name: &'static str,
    pub n: usize,
    pub x0: Vec<f64>,
    pub x_l: Vec<f64>,
    pub x_u: Vec<f64>,
    pub g_l: Vec<f64>,
    pub g_u: Vec<f64>,
    pub f_star: f64,
    pub fg: fn(&[sturdy_ad::Var]) -> Vec<sturdy_ad::Var>,
    pub fg64: fn(&[f64]) -> Vec<f64>,
}

/// A [`Problem`] built from the traced `[f, g...]`.
pub struct Traced {
    pub hs: Hs,
    value: sturdy_ad::Tape,
    wv: Workspace,
    jac: SparseTape,
    wj: Workspace,
    hes: SparseTape,
    wh: Workspace,
    out: Vec<f64>,
    jv: Vec<f64>,
    /// Positions in the combined Jacobian of the gradient entries and of the constraint rows.
    grad_entries: Vec<(usize, usize)>,
    con_entries: Vec<usize>,
}

impl Traced {
    pub fn new(hs: Hs) -> Traced {
        let f = Function::trace(hs.n, 0, |x, _| (hs.fg)(x));
        let value = f.tape();
        let jac = f.jacobian();
        let hes = f.lagrangian_hessian();
        let grad_entries = jac
            .pattern
            .iter()
            .enumerate()
            .filter(|(_, p)| p.0 == 0)
            .map(|(k, p)| (k, p.1))
            .collect();
        let con_entries = jac
            .pattern
            .iter()
            .enumerate()
            .filter(|(_, p)| p.0 > 0)
            .map(|(k, _)| k)
            .collect();
        Traced {
            wv: value.workspace(),
            wj: jac.tape.workspace(),
            wh: hes.tape.workspace(),
            out: vec![0.0; f.n_outputs()],
            jv: vec![0.0; jac.pattern.len()],
            value,
            jac,
            hes,
            grad_entries,
            con_entries,
            hs,
        }
    }
    fn eval(&mut self, x: &[f64]) {
        self.value.eval(&mut self.wv, x, &[], &mut self.out);
    }
    fn eval_jac(&mut self, x: &[f64]) {
        self.jac.tape.eval(&mut self.wj, x, &[], &mut self.jv);
    }
}

fn finite(v: &[f64], what: &str) -> Result<(), EvalError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(EvalError(format!("{what} not finite")))
    }
}

impl Problem for Traced {
    fn num_variables(&self) -> usize {
        self.hs.n
    }
    fn num_constraints(&self) -> usize {
        self.hs.g_l.len()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        x_l.copy_from_slice(&self.hs.x_l);
        x_u.copy_from_slice(&self.hs.x_u);
        g_l.copy_from_slice(&self.hs.g_l);
        g_u.copy_from_slice(&self.hs.g_u);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.hs.x0);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.eval(x);
        finite(&self.out[..1], "objective")?;
        Ok(self.out[0])
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.eval_jac(x);
        grad.fill(0.0);
        for &(k, c) in &self.grad_entries {
            grad[c] = self.jv[k];
        }
        finite(grad, "gradient")
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.eval(x);
        g.copy_from_slice(&self.out[1..]);
        finite(g, "constraints")
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        self.con_entries
            .iter()
            .map(|&k| (self.jac.pattern[k].0 - 1, self.jac.pattern[k].1))
            .collect()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.eval_jac(x);
        for (v, &k) in values.iter_mut().zip(&self.con_entries) {
            *v = self.jv[k];
        }
        finite(values, "Jacobian")
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        self.hes.pattern.clone()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        let mut w = vec![sigma];
        w.extend_from_slice(lambda);
        self.hes.tape.eval(&mut self.wh, x, &w, values);
        finite(values, "Hessian")
    }
}

/// The problems, each written once for both scalar types through a generic function.
macro_rules! hs {
    ($name:expr, n = $n:expr, x0 = $x0:expr, xl = $xl:expr, xu = $xu:expr, gl = $gl:expr, gu = $gu:expr, f = $fstar:expr, $fun:ident) => {
        Hs {
            name: $name,
            n: $n,
            x0: $x0.to_vec(),
            x_l: $xl.to_vec(),
            x_u: $xu.to_vec(),
            g_l: $gl.to_vec(),
            g_u: $gu.to_vec(),
            f_star: $fstar,
            fg: |x| $fun(x),
            fg64: |x| $fun(x),
        }
    };
}

pub fn k<T: Real>(v: f64) -> T {
    T::from_f64(v)
}

fn hs001<T: Real>(x: &[T]) -> Vec<T> {
    vec![k::<T>(100.0) * (x[1] - x[0] * x[0]).powi(2) + (k::<T>(1.0) - x[0]).powi(2)]
}
fn hs003<T: Real>(x: &[T]) -> Vec<T> {
    vec![x[1] + k::<T>(1e-5) * (x[1] - x[0]).powi(2)]
}
fn hs004<T: Real>(x: &[T]) -> Vec<T> {
    vec![(x[0] + k(1.0)).powi(3) / k(3.0) + x[1]]
}
fn hs005<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] + x[1]).sin() + (x[0] - x[1]).powi(2) - k::<T>(1.5) * x[0]
            + k::<T>(2.5) * x[1]
            + k(1.0),
    ]
}
fn hs006<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (k::<T>(1.0) - x[0]).powi(2),
        k::<T>(10.0) * (x[1] - x[0] * x[0]),
    ]
}
fn hs007<T: Real>(x: &[T]) -> Vec<T> {
    let a = k::<T>(1.0) + x[0] * x[0];
    vec![a.ln() - x[1], a * a + x[1] * x[1] - k(4.0)]
}
fn hs008<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        k(-1.0),
        x[0] * x[0] + x[1] * x[1] - k(25.0),
        x[0] * x[1] - k(9.0),
    ]
}
fn hs009<T: Real>(x: &[T]) -> Vec<T> {
    let pi = std::f64::consts::PI;
    vec![
        (k::<T>(pi / 12.0) * x[0]).sin() * (k::<T>(pi / 16.0) * x[1]).cos(),
        k::<T>(4.0) * x[0] - k::<T>(3.0) * x[1],
    ]
}
fn hs010<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        x[0] - x[1],
        k::<T>(-3.0) * x[0] * x[0] + k::<T>(2.0) * x[0] * x[1] - x[1] * x[1] + k(1.0),
    ]
}
fn hs011<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - k(5.0)).powi(2) + x[1] * x[1] - k(25.0),
        -(x[0] * x[0]) + x[1],
    ]
}
fn hs012<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        k::<T>(0.5) * x[0] * x[0] + x[1] * x[1]
            - x[0] * x[1]
            - k::<T>(7.0) * x[0]
            - k::<T>(7.0) * x[1],
        k::<T>(25.0) - k::<T>(4.0) * x[0] * x[0] - x[1] * x[1],
    ]
}
fn hs014<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - k(2.0)).powi(2) + (x[1] - k(1.0)).powi(2),
        x[0] - k::<T>(2.0) * x[1] + k(1.0),
        -(x[0] * x[0]) / k(4.0) - x[1] * x[1] + k(1.0),
    ]
}
fn hs015<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        k::<T>(100.0) * (x[1] - x[0] * x[0]).powi(2) + (k::<T>(1.0) - x[0]).powi(2),
        x[0] * x[1] - k(1.0),
        x[0] + x[1] * x[1],
    ]
}
fn hs021<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        k::<T>(0.01) * x[0] * x[0] + x[1] * x[1] - k(100.0),
        k::<T>(10.0) * x[0] - x[1] - k(10.0),
    ]
}
fn hs022<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - k(2.0)).powi(2) + (x[1] - k(1.0)).powi(2),
        -x[0] - x[1] + k(2.0),
        -(x[0] * x[0]) + x[1],
    ]
}
fn hs023<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        x[0] * x[0] + x[1] * x[1],
        x[0] + x[1] - k(1.0),
        x[0] * x[0] + x[1] * x[1] - k(1.0),
        k::<T>(9.0) * x[0] * x[0] + x[1] * x[1] - k(9.0),
        x[0] * x[0] - x[1],
        x[1] * x[1] - x[0],
    ]
}
fn hs026<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(4),
        (k::<T>(1.0) + x[1] * x[1]) * x[0] + x[2].powi(4) - k(3.0),
    ]
}
fn hs027<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        k::<T>(0.01) * (x[0] - k(1.0)).powi(2) + (x[1] - x[0] * x[0]).powi(2),
        x[0] + x[2] * x[2] + k(1.0),
    ]
}
fn hs028<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] + x[1]).powi(2) + (x[1] + x[2]).powi(2),
        x[0] + k::<T>(2.0) * x[1] + k::<T>(3.0) * x[2] - k(1.0),
    ]
}
fn hs035<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        k::<T>(9.0) - k::<T>(8.0) * x[0] - k::<T>(6.0) * x[1] - k::<T>(4.0) * x[2]
            + k::<T>(2.0) * x[0] * x[0]
            + k::<T>(2.0) * x[1] * x[1]
            + x[2] * x[2]
            + k::<T>(2.0) * x[0] * x[1]
            + k::<T>(2.0) * x[0] * x[2],
        k::<T>(3.0) - x[0] - x[1] - k::<T>(2.0) * x[2],
    ]
}
fn hs039<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        -x[0],
        x[1] - x[0].powi(3) - x[2] * x[2],
        x[0] * x[0] - x[1] - x[3] * x[3],
    ]
}
fn hs040<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        -(x[0] * x[1] * x[2] * x[3]),
        x[0].powi(3) + x[1] * x[1] - k(1.0),
        x[0] * x[0] * x[3] - x[2],
        x[3] * x[3] - x[1],
    ]
}
fn hs042<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - k(1.0)).powi(2)
            + (x[1] - k(2.0)).powi(2)
            + (x[2] - k(3.0)).powi(2)
            + (x[3] - k(4.0)).powi(2),
        x[0] - k(2.0),
        x[2] * x[2] + x[3] * x[3] - k(2.0),
    ]
}
fn hs043<T: Real>(x: &[T]) -> Vec<T> {
    let sq = |v: T| v * v;
    vec![
        sq(x[0]) + sq(x[1]) + k::<T>(2.0) * sq(x[2]) + sq(x[3])
            - k::<T>(5.0) * x[0]
            - k::<T>(5.0) * x[1]
            - k::<T>(21.0) * x[2]
            + k::<T>(7.0) * x[3],
        k::<T>(8.0) - sq(x[0]) - sq(x[1]) - sq(x[2]) - sq(x[3]) - x[0] + x[1] - x[2] + x[3],
        k::<T>(10.0) - sq(x[0]) - k::<T>(2.0) * sq(x[1]) - sq(x[2]) - k::<T>(2.0) * sq(x[3])
            + x[0]
            + x[3],
        k::<T>(5.0) - k::<T>(2.0) * sq(x[0]) - sq(x[1]) - sq(x[2]) - k::<T>(2.0) * x[0]
            + x[1]
            + x[3],
    ]
}
fn hs046<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - x[1]).powi(2)
            + (x[2] - k(1.0)).powi(2)
            + (x[3] - k(1.0)).powi(4)
            + (x[4] - k(1.0)).powi(6),
        x[0] * x[0] * x[3] + (x[3] - x[4]).sin() - k(1.0),
        x[1] + x[2].powi(4) * x[3] * x[3] - k(2.0),
    ]
}
fn hs047<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - x[1]).powi(2)
            + (x[1] - x[2]).powi(3)
            + (x[2] - x[3]).powi(4)
            + (x[3] - x[4]).powi(4),
        x[0] + x[1] * x[1] + x[2].powi(3) - k(3.0),
        x[1] - x[2] * x[2] + x[3] - k(1.0),
        x[0] * x[4] - k(1.0),
    ]
}
fn hs048<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - k(1.0)).powi(2) + (x[1] - x[2]).powi(2) + (x[3] - x[4]).powi(2),
        x[0] + x[1] + x[2] + x[3] + x[4] - k(5.0),
        x[2] - k::<T>(2.0) * (x[3] + x[4]) + k(3.0),
    ]
}
fn hs049<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - x[1]).powi(2)
            + (x[2] - k(1.0)).powi(2)
            + (x[3] - k(1.0)).powi(4)
            + (x[4] - k(1.0)).powi(6),
        x[0] + x[1] + x[2] + k::<T>(4.0) * x[3] - k(7.0),
        x[2] + k::<T>(5.0) * x[4] - k(6.0),
    ]
}
fn hs050<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - x[1]).powi(2)
            + (x[1] - x[2]).powi(2)
            + (x[2] - x[3]).powi(4)
            + (x[3] - x[4]).powi(2),
        x[0] + k::<T>(2.0) * x[1] + k::<T>(3.0) * x[2] - k(6.0),
        x[1] + k::<T>(2.0) * x[2] + k::<T>(3.0) * x[3] - k(6.0),
        x[2] + k::<T>(2.0) * x[3] + k::<T>(3.0) * x[4] - k(6.0),
    ]
}
fn hs051<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - x[1]).powi(2)
            + (x[1] + x[2] - k(2.0)).powi(2)
            + (x[3] - k(1.0)).powi(2)
            + (x[4] - k(1.0)).powi(2),
        x[0] + k::<T>(3.0) * x[1] - k(4.0),
        x[2] + x[3] - k::<T>(2.0) * x[4],
        x[1] - x[4],
    ]
}
fn hs071<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        x[0] * x[1] * x[2] * x[3],
        x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3],
    ]
}
fn hs076<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        x[0] * x[0] + k::<T>(0.5) * x[1] * x[1] + x[2] * x[2] + k::<T>(0.5) * x[3] * x[3]
            - x[0] * x[2]
            + x[2] * x[3]
            - x[0]
            - k::<T>(3.0) * x[1]
            + x[2]
            - x[3],
        k::<T>(5.0) - x[0] - k::<T>(2.0) * x[1] - x[2] - x[3],
        k::<T>(4.0) - k::<T>(3.0) * x[0] - x[1] - k::<T>(2.0) * x[2] + x[3],
        x[1] + k::<T>(4.0) * x[2] - k(1.5),
    ]
}

fn hs013<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - k(2.0)).powi(2) + x[1] * x[1],
        (k::<T>(1.0) - x[0]).powi(3) - x[1],
    ]
}
fn hs032<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] + k::<T>(3.0) * x[1] + x[2]).powi(2) + k::<T>(4.0) * (x[0] - x[1]).powi(2),
        k::<T>(6.0) * x[1] + k::<T>(4.0) * x[2] - x[0].powi(3) - k(3.0),
        k::<T>(1.0) - x[0] - x[1] - x[2],
    ]
}
fn hs044<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        x[0] - x[1] - x[2] - x[0] * x[2] + x[0] * x[3] + x[1] * x[2] - x[1] * x[3],
        k::<T>(8.0) - x[0] - k::<T>(2.0) * x[1],
        k::<T>(12.0) - k::<T>(4.0) * x[0] - x[1],
        k::<T>(12.0) - k::<T>(3.0) * x[0] - k::<T>(4.0) * x[1],
        k::<T>(8.0) - k::<T>(2.0) * x[2] - x[3],
        k::<T>(8.0) - x[2] - k::<T>(2.0) * x[3],
        k::<T>(5.0) - x[2] - x[3],
    ]
}
fn hs065<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        (x[0] - x[1]).powi(2) + (x[0] + x[1] - k(10.0)).powi(2) / k(9.0) + (x[2] - k(5.0)).powi(2),
        k::<T>(48.0) - x[0] * x[0] - x[1] * x[1] - x[2] * x[2],
    ]
}
fn hs077<T: Real>(x: &[T]) -> Vec<T> {
    let s2 = 2f64.sqrt();
    vec![
        (x[0] - k(1.0)).powi(2)
            + (x[0] - x[1]).powi(2)
            + (x[2] - k(1.0)).powi(2)
            + (x[3] - k(1.0)).powi(4)
            + (x[4] - k(1.0)).powi(6),
        x[0] * x[0] * x[3] + (x[3] - x[4]).sin() - k(2.0 * s2),
        x[1] + x[2].powi(4) * x[3] * x[3] - k(8.0 + s2),
    ]
}
fn hs078<T: Real>(x: &[T]) -> Vec<T> {
    vec![
        x[0] * x[1] * x[2] * x[3] * x[4],
        x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3] + x[4] * x[4] - k(10.0),
        x[1] * x[2] - k::<T>(5.0) * x[3] * x[4],
        x[0].powi(3) + x[1].powi(3) + k(1.0),
    ]
}
fn hs079<T: Real>(x: &[T]) -> Vec<T> {
    let s2 = 2f64.sqrt();
    vec![
        (x[0] - k(1.0)).powi(2)
            + (x[0] - x[1]).powi(2)
            + (x[1] - x[2]).powi(2)
            + (x[2] - x[3]).powi(4)
            + (x[3] - x[4]).powi(4),
        x[0] + x[1] * x[1] + x[2].powi(3) - k(2.0 + 3.0 * s2),
        x[1] - x[2] * x[2] + x[3] + k(2.0 - 2.0 * s2),
        x[0] * x[4] - k(2.0),
    ]
}

pub fn problems() -> Vec<Hs> {
    let s3 = 3f64.sqrt();
    let pi = std::f64::consts::PI;
    vec![
        hs!(
            "HS001",
            n = 2,
            x0 = [-2.0, 1.0],
            xl = [-INF, -1.5],
            xu = [INF, INF],
            gl = [],
            gu = [],
            f = 0.0,
            hs001
        ),
        hs!(
            "HS003",
            n = 2,
            x0 = [10.0, 1.0],
            xl = [-INF, 0.0],
            xu = [INF, INF],
            gl = [],
            gu = [],
            f = 0.0,
            hs003
        ),
        hs!(
            "HS004",
            n = 2,
            x0 = [1.125, 0.125],
            xl = [1.0, 0.0],
            xu = [INF, INF],
            gl = [],
            gu = [],
            f = 8.0 / 3.0,
            hs004
        ),
        hs!(
            "HS005",
            n = 2,
            x0 = [0.0, 0.0],
            xl = [-1.5, -3.0],
            xu = [4.0, 3.0],
            gl = [],
            gu = [],
            f = -s3 / 2.0 - pi / 3.0,
            hs005
        ),
        hs!(
            "HS006",
            n = 2,
            x0 = [-1.2, 1.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0],
            gu = [0.0],
            f = 0.0,
            hs006
        ),
        hs!(
            "HS007",
            n = 2,
            x0 = [2.0, 2.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0],
            gu = [0.0],
            f = -s3,
            hs007
        ),
        hs!(
            "HS008",
            n = 2,
            x0 = [2.0, 1.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0, 0.0],
            gu = [0.0, 0.0],
            f = -1.0,
            hs008
        ),
        hs!(
            "HS009",
            n = 2,
            x0 = [0.0, 0.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0],
            gu = [0.0],
            f = -0.5,
            hs009
        ),
        hs!(
            "HS010",
            n = 2,
            x0 = [-10.0, 10.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0],
            gu = [INF],
            f = -1.0,
            hs010
        ),
        hs!(
            "HS011",
            n = 2,
            x0 = [4.9, 0.1],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0],
            gu = [INF],
            f = -8.498464223,
            hs011
        ),
        hs!(
            "HS012",
            n = 2,
            x0 = [0.0, 0.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0],
            gu = [INF],
            f = -30.0,
            hs012
        ),
        hs!(
            "HS014",
            n = 2,
            x0 = [2.0, 2.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0, 0.0],
            gu = [0.0, INF],
            f = 9.0 - 2.875 * 7f64.sqrt(),
            hs014
        ),
        hs!(
            "HS015",
            n = 2,
            x0 = [-2.0, 1.0],
            xl = [-INF, -INF],
            xu = [0.5, INF],
            gl = [0.0, 0.0],
            gu = [INF, INF],
            f = 306.5,
            hs015
        ),
        hs!(
            "HS021",
            n = 2,
            x0 = [-1.0, -1.0],
            xl = [2.0, -50.0],
            xu = [50.0, 50.0],
            gl = [0.0],
            gu = [INF],
            f = -99.96,
            hs021
        ),
        hs!(
            "HS022",
            n = 2,
            x0 = [2.0, 2.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0, 0.0],
            gu = [INF, INF],
            f = 1.0,
            hs022
        ),
        hs!(
            "HS023",
            n = 2,
            x0 = [3.0, 1.0],
            xl = [-50.0; 2],
            xu = [50.0; 2],
            gl = [0.0; 5],
            gu = [INF; 5],
            f = 2.0,
            hs023
        ),
        hs!(
            "HS026",
            n = 3,
            x0 = [-2.6, 2.0, 2.0],
            xl = [-INF; 3],
            xu = [INF; 3],
            gl = [0.0],
            gu = [0.0],
            f = 0.0,
            hs026
        ),
        hs!(
            "HS027",
            n = 3,
            x0 = [2.0, 2.0, 2.0],
            xl = [-INF; 3],
            xu = [INF; 3],
            gl = [0.0],
            gu = [0.0],
            f = 0.04,
            hs027
        ),
        hs!(
            "HS028",
            n = 3,
            x0 = [-4.0, 1.0, 1.0],
            xl = [-INF; 3],
            xu = [INF; 3],
            gl = [0.0],
            gu = [0.0],
            f = 0.0,
            hs028
        ),
        hs!(
            "HS035",
            n = 3,
            x0 = [0.5, 0.5, 0.5],
            xl = [0.0; 3],
            xu = [INF; 3],
            gl = [0.0],
            gu = [INF],
            f = 1.0 / 9.0,
            hs035
        ),
        hs!(
            "HS039",
            n = 4,
            x0 = [2.0; 4],
            xl = [-INF; 4],
            xu = [INF; 4],
            gl = [0.0, 0.0],
            gu = [0.0, 0.0],
            f = -1.0,
            hs039
        ),
        hs!(
            "HS040",
            n = 4,
            x0 = [0.8; 4],
            xl = [-INF; 4],
            xu = [INF; 4],
            gl = [0.0; 3],
            gu = [0.0; 3],
            f = -0.25,
            hs040
        ),
        hs!(
            "HS042",
            n = 4,
            x0 = [1.0; 4],
            xl = [-INF; 4],
            xu = [INF; 4],
            gl = [0.0; 2],
            gu = [0.0; 2],
            f = 28.0 - 10.0 * 2f64.sqrt(),
            hs042
        ),
        hs!(
            "HS043",
            n = 4,
            x0 = [0.0; 4],
            xl = [-INF; 4],
            xu = [INF; 4],
            gl = [0.0; 3],
            gu = [INF; 3],
            f = -44.0,
            hs043
        ),
        hs!(
            "HS046",
            n = 5,
            x0 = [0.5 * 2f64.sqrt(), 1.75, 0.5, 2.0, 2.0],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 2],
            gu = [0.0; 2],
            f = 0.0,
            hs046
        ),
        hs!(
            "HS047",
            n = 5,
            x0 = [2.0, 2f64.sqrt(), -1.0, 2.0 - 2f64.sqrt(), 0.5],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 3],
            gu = [0.0; 3],
            f = 0.0,
            hs047
        ),
        hs!(
            "HS048",
            n = 5,
            x0 = [3.0, 5.0, -3.0, 2.0, -2.0],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 2],
            gu = [0.0; 2],
            f = 0.0,
            hs048
        ),
        hs!(
            "HS049",
            n = 5,
            x0 = [10.0, 7.0, 2.0, -3.0, 0.8],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 2],
            gu = [0.0; 2],
            f = 0.0,
            hs049
        ),
        hs!(
            "HS050",
            n = 5,
            x0 = [35.0, -31.0, 11.0, 5.0, -5.0],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 3],
            gu = [0.0; 3],
            f = 0.0,
            hs050
        ),
        hs!(
            "HS051",
            n = 5,
            x0 = [2.5, 0.5, 2.0, -1.0, 0.5],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 3],
            gu = [0.0; 3],
            f = 0.0,
            hs051
        ),
        hs!(
            "HS071",
            n = 4,
            x0 = [1.0, 5.0, 5.0, 1.0],
            xl = [1.0; 4],
            xu = [5.0; 4],
            gl = [25.0, 40.0],
            gu = [INF, 40.0],
            f = 17.0140173,
            hs071
        ),
        hs!(
            "HS013",
            n = 2,
            x0 = [-2.0, -2.0],
            xl = [0.0; 2],
            xu = [INF; 2],
            gl = [0.0],
            gu = [INF],
            f = 1.0,
            hs013
        ),
        hs!(
            "HS032",
            n = 3,
            x0 = [0.1, 0.7, 0.2],
            xl = [0.0; 3],
            xu = [INF; 3],
            gl = [0.0, 0.0],
            gu = [INF, 0.0],
            f = 1.0,
            hs032
        ),
        hs!(
            "HS044",
            n = 4,
            x0 = [0.0; 4],
            xl = [0.0; 4],
            xu = [INF; 4],
            gl = [0.0; 6],
            gu = [INF; 6],
            f = -15.0,
            hs044
        ),
        hs!(
            "HS065",
            n = 3,
            x0 = [-5.0, 5.0, 0.0],
            xl = [-4.5, -4.5, -5.0],
            xu = [4.5, 4.5, 5.0],
            gl = [0.0],
            gu = [INF],
            f = 0.9535288567,
            hs065
        ),
        hs!(
            "HS077",
            n = 5,
            x0 = [2.0; 5],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 2],
            gu = [0.0; 2],
            f = 0.24150513,
            hs077
        ),
        hs!(
            "HS078",
            n = 5,
            x0 = [-2.0, 1.5, 2.0, -1.0, -1.0],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 3],
            gu = [0.0; 3],
            f = -2.91970041,
            hs078
        ),
        hs!(
            "HS079",
            n = 5,
            x0 = [2.0; 5],
            xl = [-INF; 5],
            xu = [INF; 5],
            gl = [0.0; 3],
            gu = [0.0; 3],
            f = 0.0787768209,
            hs079
        ),
        hs!(
            "HS076",
            n = 4,
            x0 = [0.5; 4],
            xl = [0.0; 4],
            xu = [INF; 4],
            gl = [0.0; 3],
            gu = [INF; 3],
            f = -4.681818181,
            hs076
        ),
    ]
}
