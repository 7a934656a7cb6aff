//! # sturdy-spatial
//!
//! Rigid-body algebra for sturdy's dynamics, written once and generic over the scalar trait
//! [`Real`] (implemented by `f64` here and by the traced scalar of sturdy-ad), in two flavours
//! behind the [`Space`] trait:
//!
//! - [`Spatial`]: 6D motion and force vectors ([`Motion`], [`Force`]), rigid transforms ([`SE3`])
//!   with action and inverse action, rigid-body inertias ([`Inertia`]), cross products;
//! - [`Planar`]: the same restricted to the x-z plane (3 components), chosen automatically by
//!   the dynamics for models whose motion stays in that plane (about 4x fewer operations).
//!
//! ```
//! use sturdy_spatial::{Mat3, Motion, Vec3, SE3};
//! // A frame turned 90° about z and shifted 1 m along x.
//! let x = SE3::new(Mat3::principal(2, std::f64::consts::FRAC_PI_2), Vec3::new(1.0, 0.0, 0.0));
//! // The child spins about its z axis at 1 rad/s: in the parent, the body point at the parent's
//! // origin moves with w × (0 - p) = (0, -1, 0) m/s.
//! let v = x.act_motion(&Motion::new(Vec3::zero(), Vec3::new(0.0, 0.0, 1.0)));
//! assert!((v.lin.y() + 1.0).abs() < 1e-15);
//! ```
#![warn(missing_docs)]
// Index loops read like the matrix formulas they implement.
#![allow(clippy::needless_range_loop)]

mod axis;
mod linalg;
mod planar;
mod real;
mod space;
mod spatial;

pub use axis::AxisSE3;
pub use linalg::{Mat3, Vec3};
pub use planar::{PForce, PInertia, PMatrix, PMotion, PTransform};
pub use real::{smooth_norm, Real};
pub use space::{Axis, Planar, Space, Spatial, SpatialLink};
pub use spatial::{Force, Inertia, Matrix6, Motion, SE3};
