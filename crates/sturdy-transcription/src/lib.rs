//! # sturdy-transcription
//!
//! A multi-stage NLP builder for direct collocation, in the spirit of TOWR/ifopt: the decision
//! vector is laid out as named variable blocks per knot ([`Layout`]); constraints and costs are
//! [`Term`]s, functions of some blocks at knot `k` (and `k + 1`, ... for defects) traced once
//! with sturdy-ad and compiled to value, Jacobian and Lagrangian-Hessian tapes, then evaluated at
//! every knot where they apply. [`Transcription::build`] assembles the global sparse Jacobian
//! and Hessian patterns once and returns a [`TrajectoryNlp`], a [`sturdy_nlp::Problem`].
//!
//! The crate knows nothing about robots: the dynamics and contact terms are written over
//! [`sturdy_spatial::Real`] elsewhere (sturdy-contact) and handed in as closures.
//!
//! ```
//! use sturdy_transcription::{Transcription, trapezoidal_defect};
//! use sturdy_nlp::{Options, Status};
//! // A double integrator x'' = u over 1 s, 21 knots, from rest at 0 to rest at 1, min ∫u².
//! let knots = 21;
//! let mut tr = Transcription::new(knots);
//! let (x, v, u) = (tr.add_block("x", 1), tr.add_block("v", 1), tr.add_block("u", 1));
//! let h = 1.0 / (knots - 1) as f64;
//! let defect = tr.add_term(trapezoidal_defect("x_defect", tr.layout(), x, v));
//! let defect_v = tr.add_term(trapezoidal_defect("v_defect", tr.layout(), v, u));
//! let intervals: Vec<usize> = (0..knots - 1).collect();
//! tr.add_constraints(defect, &intervals, |_| vec![h], |_| (vec![0.0], vec![0.0]));
//! tr.add_constraints(defect_v, &intervals, |_| vec![h], |_| (vec![0.0], vec![0.0]));
//! let effort = tr.add_term(sturdy_transcription::Term::trace(
//!     "effort", tr.layout(), &[(0, u)], 0, |b, _| vec![b[0][0] * b[0][0]]));
//! let all: Vec<usize> = (0..knots).collect();
//! // Trapezoidal quadrature of ∫u² dt.
//! tr.add_cost(effort, &all, |_| vec![], |k| if k == 0 || k == knots - 1 { h / 2.0 } else { h });
//! for (block, value) in [(x, 0.0), (v, 0.0)] {
//!     tr.fix(block, 0, &[value]);
//! }
//! tr.fix(x, knots - 1, &[1.0]);
//! tr.fix(v, knots - 1, &[0.0]);
//! let mut nlp = tr.build();
//! let sol = sturdy_nlp::solve(&mut nlp, &Options { print_level: 0, ..Options::default() });
//! assert_eq!(sol.status, Status::Optimal);
//! // The continuous optimum is u = 6 - 12 t, ∫u² = 12; the discrete one is close.
//! assert!((sol.objective - 12.0).abs() < 0.2, "{}", sol.objective);
//! ```
#![warn(missing_docs)]

mod collocation;
mod export;
mod layout;
mod nlp;
mod plan;
mod term;
mod transcription;

pub use collocation::{
    hermite_simpson_defects, hold_difference, second_order_trapezoidal_defect, trapezoidal_defect,
};
pub use layout::{Block, Layout};
pub use nlp::{TermStats, TrajectoryNlp};
pub use term::{Term, TermId};
pub use transcription::Transcription;
