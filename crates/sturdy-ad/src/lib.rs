//! # sturdy-ad
//!
//! Automatic differentiation for sturdy, in the manner of CasADi's SX graphs: generic Rust code
//! (the dynamics crate, unchanged) runs once on the traced scalar [`Var`], which records an
//! expression graph with hash-consing (equal sub-expressions are one node), constant folding and
//! algebraic simplification (`x·0`, `x·1`, `x+0`, `x−x`, double negation, ...). The graph is
//! compiled into flat [`Tape`]s: the value `F(x, p)`, the sparse Jacobian `∂F/∂x`, and the
//! sparse lower-triangular Hessian of `Σ wᵢ Fᵢ` (what an interior-point method needs for the
//! Lagrangian). Derivatives are built symbolically (reverse mode; reverse over reverse for the
//! Hessian) as nodes of the same graph, so they are simplified and share work with the value.
//! Evaluating a tape allocates nothing; [`Tape::eval_many`] runs it at many points (the knots
//! of a trajectory).
//!
//! See [`Function`] for an example and docs/ad.md for how tracing works and what cannot be
//! traced.
#![warn(missing_docs)]
// Index loops over node ids read like the graph algorithms they implement.
#![allow(clippy::needless_range_loop)]

mod derivative;
mod function;
mod graph;
mod tape;
mod var;

pub use function::{Function, SparseTape};
pub use graph::{BinOp, Graph, Node, NodeId, UnOp};
pub use tape::{Tape, Workspace, LANES};
pub use var::Var;
