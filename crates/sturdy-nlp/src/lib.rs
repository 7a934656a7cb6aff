//! # sturdy-nlp
//!
//! The interior-point NLP solver of sturdy (IPOPT-class, after Wächter & Biegler 2006), standing
//! alone on sturdy-ldl (its sparse LDLᵀ of the KKT matrix) and log: implement [`Problem`] and
//! call [`solve`] (or [`solve_with`] for warm starts and a callback, or [`solve_with_backend`] to
//! pick the method). The algorithm, the options and the log are described in docs/solver.md; the
//! method's parts, one file each, are listed in the `ipm` module. [`KktSolver`] and its types are
//! sturdy-ldl's, re-exported for the options that name them.
#![warn(missing_docs)]
// Index loops read like the algorithm's formulas over primal components.
#![allow(clippy::needless_range_loop)]

mod backend;
mod barrier;
mod constants;
mod interrupt;
mod ipm;
mod options;
mod problem;
mod scaled;

pub use backend::{solve_with_backend, Backend};
pub use interrupt::{clear_stop_request, request_stop, stop_requested};
pub use ipm::{solve, solve_with, Iterate, Solution, Stats, Status, WarmStart};
pub use options::{InvalidOption, MuGlobalization, MuOracle, MuStrategy, Options};
pub use problem::{EvalError, Problem};
pub use sturdy_ldl::{Factorization, Inertia, KktError, KktSolver};
