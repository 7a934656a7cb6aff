//! # sturdy-nlp
//!
//! The interior-point NLP solver of sturdy (IPOPT-class, after Wächter & Biegler 2006), standing
//! alone on faer, log and rayon: implement [`Problem`] and call [`solve`] (or [`solve_with`] for warm
//! starts and a callback, or [`solve_with_backend`] to pick the method). The algorithm, the
//! options and the log are described in docs/solver.md. Underneath is [`KktSolver`], the sparse
//! symmetric indefinite factorisation of the KKT matrix with inertia, symbolic analysis once per
//! structure, numeric factorisation per iteration, and iterative refinement:
//!
//! ```
//! use sturdy_nlp::KktSolver;
//! // K = [[4, 1], [1, -3]] (lower triangle: (0,0), (1,0), (1,1)): one positive, one negative
//! // eigenvalue, as a KKT matrix with one variable and one constraint.
//! let mut kkt = KktSolver::analyze(2, &[(0, 0), (1, 0), (1, 1)]).unwrap();
//! let inertia = kkt.factorize(&[4.0, 1.0, -3.0], &[0.0, 0.0]).unwrap();
//! assert_eq!((inertia.positive, inertia.negative, inertia.zero), (1, 1, 0));
//! let mut x = [5.0, -2.0]; // K (1, 1) = (5, -2)
//! kkt.solve(&mut x, 2);
//! assert!((x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14);
//! ```
#![warn(missing_docs)]
// Index loops read like the algorithm's formulas over primal components.
#![allow(clippy::needless_range_loop)]

mod backend;
mod barrier;
mod constants;
mod curvature;
mod interrupt;
mod ipm;
mod kkt;
mod line_search;
mod mu_oracle;
mod multifrontal;
mod options;
pub mod parallel;
mod problem;
mod restoration;
mod scaled;

pub use backend::{solve_with_backend, Backend};
pub use interrupt::{clear_stop_request, request_stop, stop_requested};
pub use ipm::{solve, solve_with, Iterate, Solution, Stats, Status, WarmStart};
pub use kkt::{Factorization, Inertia, KktError, KktSolver};
pub use options::{InvalidOption, MuGlobalization, MuOracle, MuStrategy, Options};
pub use problem::{EvalError, Problem};
