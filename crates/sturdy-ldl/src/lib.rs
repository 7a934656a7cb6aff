//! # sturdy-ldl
//!
//! The sparse symmetric indefinite `LDLᵀ` of sturdy's interior-point solver, for KKT matrices
//! `[[H + Σ + δ_w, Jᵀ], [J, −δ_c]]`: symbolic analysis once per structure, numeric
//! factorisation per iteration with the inertia (how many positive, negative and zero pivots:
//! the inertia correction needs it), and solves with iterative refinement. [`KktSolver`] is the
//! interface; [`Factorization`] picks the method: the multifrontal factorisation with threshold
//! 1x1/2x2 pivoting and delayed pivots (the default, after Duff & Reid, as in MA27/MA57), or
//! faer's simplicial or supernodal `LDLᵀ` without pivoting.
//!
//! | module | phase |
//! |---|---|
//! | `kkt` | the interface: analysis, factorisation, inertia, solves; refinement (classic and GMRES towards the matrix without δ_c) in `kkt/refinement.rs` |
//! | `multifrontal/ordering.rs` | the KKT-aware fill-reducing ordering (constraint rows matched to variables, AMD on the pairs) |
//! | `multifrontal/analysis.rs` | the symbolic analysis: faer's supernodal structure as the assembly tree, the fronts' patterns |
//! | `multifrontal/amalgamation.rs` | relaxed amalgamation of small supernodes |
//! | `multifrontal/schedule.rs` | independent subtrees on the available threads (Geist and Ng) |
//! | `multifrontal/equilibration.rs` | Ruiz's symmetric equilibration |
//! | `multifrontal/front.rs` | the front kernels: assembly, threshold pivoting, delayed pivots, the Schur complement |
//! | `multifrontal/inertia.rs` | the inertia of `D`, the tiny pivots |
//! | `multifrontal/solve.rs` | forward and backward solves, one or two right-hand sides |
//!
//! ```
//! use sturdy_ldl::KktSolver;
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
// Index loops read like the factorisation's formulas.
#![allow(clippy::needless_range_loop)]

mod kkt;
mod multifrontal;
pub mod vector;

pub use kkt::{Factorization, Inertia, KktError, KktSolver, DEFAULT_PIVOT_TOL};
