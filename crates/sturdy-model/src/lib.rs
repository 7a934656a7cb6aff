//! # sturdy-model
//!
//! Robots described by a URDF, turned into a [`Model`]: a validated kinematic tree whose bodies
//! are in topological order with parent indices, as Pinocchio's `Model`.
//!
//! - The URDF is read with urdf-rs and checked as a graph with petgraph: exactly one root, no
//!   cycle, every joint's parent and child exist, unique names; masses, inertias and limits are
//!   validated. Every failure is a typed [`ModelError`] naming the file and the element. What
//!   Pinocchio accepts but no physical robot has (an indefinite tensor, a joint that moves no
//!   mass) loads with a [`ModelWarning`], and is refused with [`ModelOptions::strict`].
//! - Before that, the text is made safe to parse: at most [`MAX_FILE_BYTES`], nesting at most
//!   [`MAX_DEPTH`], comments read as urdfdom reads them, xacro leftovers refused.
//! - Fixed joints are merged: the child's inertia is lumped into the parent body and the child
//!   kept as a named [`Frame`] (contact points, sensors).
//! - Joint kinds: revolute, continuous, prismatic, floating (free-flyer, quaternion: nq != nv),
//!   planar (expanded into two prismatic and one continuous joint through massless bodies).
//! - A floating base can be added on top of a URDF whose root is the trunk
//!   ([`FloatingBase::PlanarXZ`] or [`FloatingBase::FreeFlyer`]).
//! - Actuation: a movable joint is actuated iff its `<limit effort>` is positive; `effort="0"`
//!   marks a passive joint, and a movable joint without an `effort` attribute is passive with a
//!   warning.
//! - `<mimic>` joints are dependent coordinates ([`Joint::follows`], Pinocchio's `mimic=True`),
//!   or independent ones under [`ModelOptions::independent_mimics`] (Pinocchio's default);
//!   listed in [`Model::mimics`].
//!
//! ```
//! use sturdy_model::{load_urdf_file, FloatingBase, ModelOptions};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/biped3d.urdf");
//! let options = ModelOptions::with_base(FloatingBase::FreeFlyer);
//! let model = load_urdf_file(path, options).unwrap();
//! assert_eq!((model.nq, model.nv), (19, 18));
//! assert!((model.total_mass() - 80.0).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

mod config;
mod document;
mod error;
mod mimic;
mod model;
mod tangent;
mod urdf;

pub use config::{difference, free_flyer_placement, integrate, neutral, random_configuration};
pub use document::{MAX_DEPTH, MAX_FILE_BYTES};
pub use error::{ModelError, ModelErrorKind, ModelWarning};
pub use model::{
    Body, FloatingBase, Follows, Frame, FrameKind, Joint, JointKind, JointOrigin, Mimic, Model,
};
pub use tangent::{configuration_defect, quaternion_norms, SERIES_TERMS};
pub use urdf::{load_urdf_file, load_urdf_str, ModelOptions};
