//! # sturdy-contact
//!
//! Point contacts with the ground (z = 0) for trajectory optimisation, written once over
//! [`sturdy_spatial::Real`] so that the same code is traced for derivatives and run in f64 for
//! checks:
//!
//! - [`ContactPoint`]: a frame of the model (a URDF link) and an offset in it;
//! - [`Schedule`]: which contact is in stance at which knot, explicit or generated from a
//!   [`Gait`] (human heel-strike / foot-flat / heel-off / toe-off sequence);
//! - [`friction_cone`]: the rows `A_λ λ <= 0` of Eq 8 (a linearised pyramid in 3D);
//! - [`contact_dynamics_residual`]: `RNEA(q, v, a) − Sᵀu − Σ J_cᵀ λ_c` (Eq 1 without κ);
//! - [`contact_positions`], [`contact_velocities`], [`contact_jacobians`]: the contact points'
//!   world positions (Eq 7), velocities and Jacobians.

mod dynamics;
mod gait;
mod point;

pub use dynamics::{
    contact_accelerations, contact_dynamics_residual, contact_forward_dynamics, contact_jacobians,
    contact_positions, contact_velocities, friction_cone,
};
pub use gait::{Foot, Gait, GaitError, Schedule, StanceInterval};
pub use point::{force_axes, force_dim, ContactPoint};
