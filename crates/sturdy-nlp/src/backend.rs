//! The solver-backend seam: the same [`Problem`] solved by sturdy's own method or, behind the
//! `ripopt` cargo feature, by ripopt (a pure-Rust IPOPT port), for benchmarks and cross-checks.

use crate::ipm::{solve_dyn, Solution};
use crate::options::Options;
use crate::problem::Problem;

/// Which solver runs a problem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Backend {
    /// sturdy-nlp's interior-point method (the default).
    #[default]
    Sturdy,
    /// ripopt, when built with the `ripopt` feature.
    #[cfg(feature = "ripopt")]
    Ripopt,
}

/// Solves `problem` with the chosen backend; the options that both understand are passed on.
pub fn solve_with_backend(
    problem: &mut dyn Problem,
    options: &Options,
    backend: Backend,
) -> Solution {
    match backend {
        Backend::Sturdy => solve_dyn(problem, options),
        #[cfg(feature = "ripopt")]
        Backend::Ripopt => ripopt_backend::solve(problem, options),
    }
}

#[cfg(feature = "ripopt")]
mod ripopt_backend {
    use super::*;
    use crate::ipm::{Stats, Status};
    use std::cell::RefCell;
    use std::time::Instant;

    /// ripopt evaluates through `&self`: the problem sits in a `RefCell`.
    struct Adapter<'a> {
        inner: RefCell<&'a mut dyn Problem>,
        n: usize,
        m: usize,
    }

    impl ripopt::NlpProblem for Adapter<'_> {
        fn num_variables(&self) -> usize {
            self.n
        }
        fn num_constraints(&self) -> usize {
            self.m
        }
        fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
            let (mut g_l, mut g_u) = (vec![0.0; self.m], vec![0.0; self.m]);
            self.inner.borrow().bounds(x_l, x_u, &mut g_l, &mut g_u);
        }
        fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
            let (mut x_l, mut x_u) = (vec![0.0; self.n], vec![0.0; self.n]);
            self.inner.borrow().bounds(&mut x_l, &mut x_u, g_l, g_u);
        }
        fn initial_point(&self, x0: &mut [f64]) {
            self.inner.borrow().initial_point(x0);
        }
        fn objective(&self, x: &[f64], _new_x: bool, obj: &mut f64) -> bool {
            match self.inner.borrow_mut().objective(x) {
                Ok(f) => {
                    *obj = f;
                    true
                }
                Err(_) => false,
            }
        }
        fn gradient(&self, x: &[f64], _new_x: bool, grad: &mut [f64]) -> bool {
            self.inner.borrow_mut().gradient(x, grad).is_ok()
        }
        fn constraints(&self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
            self.inner.borrow_mut().constraints(x, g).is_ok()
        }
        fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
            self.inner.borrow().jacobian_pattern().into_iter().unzip()
        }
        fn jacobian_values(&self, x: &[f64], _new_x: bool, vals: &mut [f64]) -> bool {
            self.inner.borrow_mut().jacobian_values(x, vals).is_ok()
        }
        fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
            self.inner.borrow().hessian_pattern().into_iter().unzip()
        }
        fn hessian_values(
            &self,
            x: &[f64],
            _new_x: bool,
            obj_factor: f64,
            lambda: &[f64],
            vals: &mut [f64],
        ) -> bool {
            self.inner
                .borrow_mut()
                .hessian_values(x, obj_factor, lambda, vals)
                .is_ok()
        }
    }

    pub(super) fn solve(problem: &mut dyn Problem, options: &Options) -> Solution {
        let start = Instant::now();
        let (n, m) = (problem.num_variables(), problem.num_constraints());
        let (mut x_l, mut x_u, mut g_l, mut g_u) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        problem.bounds(&mut x_l, &mut x_u, &mut g_l, &mut g_u);
        let adapter = Adapter {
            inner: RefCell::new(problem),
            n,
            m,
        };
        let opts = ripopt::SolverOptions {
            tol: options.tol,
            max_iter: options.max_iter,
            print_level: options.print_level,
            ..Default::default()
        };
        let r = ripopt::solve(&adapter, &opts);
        use ripopt::SolveStatus as R;
        let status = match r.status {
            R::Optimal => Status::Optimal,
            R::Acceptable => Status::Acceptable,
            R::Infeasible | R::LocalInfeasibility => Status::LocallyInfeasible,
            R::MaxIterations => Status::MaxIterations,
            R::MaxTimeExceeded => Status::MaxTime,
            R::DivergingIterates => Status::Diverging,
            R::RestorationFailed => Status::RestorationFailed,
            R::EvaluationError => Status::EvaluationError,
            R::UserRequestedStop => Status::UserStop,
            _ => Status::LinearAlgebraError,
        };
        let violation = (0..m).fold(0.0f64, |v, i| {
            let g = r.constraint_values.get(i).copied().unwrap_or(f64::NAN);
            v.max(g_l[i] - g).max(g - g_u[i])
        });
        Solution {
            status,
            objective: r.objective,
            constraint_violation: violation.max(0.0),
            dual_infeasibility: f64::NAN,
            iterations: r.iterations,
            restorations: 0,
            lambda: r.constraint_multipliers,
            z_l: r.bound_multipliers_lower,
            z_u: r.bound_multipliers_upper,
            stats: Stats {
                total_time: start.elapsed().as_secs_f64(),
                ..Stats::default()
            },
            x: r.x,
        }
    }
}
