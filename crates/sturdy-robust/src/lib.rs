//! Robustness against unknown pushes on the centre of mass (thesis Section II-C2 to III-A).
//!
//! A force `κ` on the CoM (2 components in a planar model, 3 in 3D) is absorbed without
//! changing the motion when torques and contact forces change linearly with it,
//! `u⁺ = u + K_u κ`, `λ⁺ = λ + K_λ κ` (Eq 10-11), such that the equation of motion still holds
//! (Eq 12) and the torque limits and friction cones still do (Eq 13-14). The radius `ρ` of the
//! largest ball of such forces is the smallest unrejectable force (SUF). With `K̄ = K ρ`
//! (Eq 20) the conditions become Eq 24 (the unactuated rows: the contact forces alone must
//! balance the push) and the norm rows of Eq 25 (torques) and Eq 22 (friction).
//!
//! This crate holds
//! - the rows of Eq 22, 24 and 25, generic over [`Real`](sturdy_spatial::Real), so that the
//!   transcription traces them into the robust NLP (Eq 31) and the f64 path evaluates them
//!   ([`margins`]);
//! - the exact metric at a fixed trajectory, a second-order-cone program per knot solved by
//!   Clarabel without any smoothing ([`suf_radius`], Eq 29: Eq 30 without `ε` and slack), and
//!   the SUF direction (Eq 32-36);
//! - the independent check of a radius: for a push of given direction, the largest magnitude
//!   that *some* change of torques and contact forces absorbs, one LP per direction, with the
//!   contact Jacobians taken from the inverse dynamics rather than from frame Jacobians
//!   ([`largest_absorbable_push`], [`check_radius`]).
//!
//! ```
//! use sturdy_contact::ContactPoint;
//! use sturdy_model::{load_urdf_file, neutral, ModelOptions};
//! use sturdy_robust::{suf_radius, KnotState, SufProblem};
//! let model = load_urdf_file(
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/planar_biped.urdf"),
//!     ModelOptions::default(),
//! )
//! .unwrap();
//! let contacts: Vec<ContactPoint> = ["l_heel", "l_toe", "r_heel", "r_toe"]
//!     .iter()
//!     .map(|f| ContactPoint { name: f.to_string(), frame: model.frame_index(f).unwrap(), offset: [0.0; 3] })
//!     .collect();
//! let limit = vec![200.0; model.actuated_dofs().len()];
//! let problem = SufProblem { model: &model, contacts: &contacts, friction: 0.7, torque_limit: &limit };
//! // Standing still with no torques and no forces: nothing can be absorbed.
//! let q = neutral(&model);
//! let u = vec![0.0; limit.len()];
//! let lambda = vec![0.0; 8];
//! let stance = [true; 4];
//! let knot = KnotState { q: &q, u: &u, lambda: &lambda, stance: &stance };
//! let metric = suf_radius(&problem, &knot).unwrap();
//! assert!(metric.rho.abs() < 1e-6);
//! ```

pub mod check;
pub mod jacobians;
pub mod margins;
pub mod metric;

pub use check::{check_radius, largest_absorbable_push, RadiusCheck};
pub use jacobians::{force_jacobians, kappa_dim, ForceJacobians};
pub use margins::{disturbance_map, friction_margins, torque_margins, unactuated_balance};
pub use metric::{
    resists_every_direction, suf_radius, KnotRobustness, KnotState, RobustError, SufProblem,
};
