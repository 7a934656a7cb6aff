//! The [`Model`]: a kinematic tree of bodies and joints, read-only once built.

use crate::ModelWarning;
use sturdy_spatial::{Axis, Inertia, Vec3, SE3};

/// The kind of a joint, and so its configuration and velocity spaces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// Rotation about an axis (nq = nv = 1).
    Revolute {
        /// Axis in the joint frame.
        axis: Axis,
    },
    /// Rotation about an axis without position limits (nq = nv = 1; the angle is not wrapped).
    Continuous {
        /// Axis in the joint frame.
        axis: Axis,
    },
    /// Translation along an axis (nq = nv = 1).
    Prismatic {
        /// Axis in the joint frame.
        axis: Axis,
    },
    /// Free-flyer: q = (x, y, z, qx, qy, qz, qw) with a unit quaternion, v = (linear, angular)
    /// velocity in the body frame (nq = 7, nv = 6), as in Pinocchio.
    FreeFlyer,
}

impl JointKind {
    /// Number of configuration coordinates.
    pub fn nq(&self) -> usize {
        match self {
            JointKind::FreeFlyer => 7,
            _ => 1,
        }
    }
    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        match self {
            JointKind::FreeFlyer => 6,
            _ => 1,
        }
    }
    /// A short name: "revolute", "continuous", "prismatic", "free-flyer".
    pub fn name(&self) -> &'static str {
        match self {
            JointKind::Revolute { .. } => "revolute",
            JointKind::Continuous { .. } => "continuous",
            JointKind::Prismatic { .. } => "prismatic",
            JointKind::FreeFlyer => "free-flyer",
        }
    }
    /// The axis of a one-degree-of-freedom joint.
    pub fn axis(&self) -> Option<Axis> {
        match *self {
            JointKind::Revolute { axis }
            | JointKind::Continuous { axis }
            | JointKind::Prismatic { axis } => Some(axis),
            JointKind::FreeFlyer => None,
        }
    }
}

/// Where a joint of the model comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum JointOrigin {
    /// A `<joint>` of the URDF.
    Urdf,
    /// One of the three elementary joints a URDF `planar` joint is expanded into.
    PlanarExpansion(String),
    /// The floating base added by [`crate::FloatingBase`].
    FloatingBase,
}

/// A movable joint; joint `i` moves body `i`.
#[derive(Clone, Debug)]
pub struct Joint {
    /// Name (the URDF joint name).
    pub name: String,
    /// Kind and axis.
    pub kind: JointKind,
    /// Parent body (`None`: the world).
    pub parent: Option<usize>,
    /// Placement of the joint frame in the parent body frame (at zero configuration the child
    /// body frame coincides with it).
    pub placement: SE3<f64>,
    /// First index in the configuration vector q.
    pub idx_q: usize,
    /// First index in the velocity vector v.
    pub idx_v: usize,
    /// Lower position limits, one per configuration coordinate (-inf: none).
    pub lower: Vec<f64>,
    /// Upper position limits (+inf: none).
    pub upper: Vec<f64>,
    /// Velocity limits, one per velocity coordinate (+inf: none).
    pub velocity_limit: Vec<f64>,
    /// Effort (torque or force) limits, one per velocity coordinate; 0 for a passive joint.
    pub effort_limit: Vec<f64>,
    /// Whether a motor drives it (false for floating-base and passive joints).
    pub actuated: bool,
    /// Where it comes from.
    pub origin: JointOrigin,
    /// A joint that follows another (URDF `<mimic>`): no coordinates of its own, `idx_q` and
    /// `idx_v` are those of the joint it follows ([`Follows`]).
    pub follows: Option<Follows>,
    /// First index of its motion-subspace columns in the dynamics' workspace: `idx_v`, or past
    /// `nv` for a joint that follows another.
    pub idx_s: usize,
}

/// A dependent joint coordinate (URDF `<mimic>`, Pinocchio's mimic joints):
/// `q = multiplier · q[idx_q] + offset` and `q̇ = multiplier · v[idx_v]`, the indices being
/// those of the joint it follows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Follows {
    /// The joint it follows (an index into [`Model::joints`]; never a follower itself).
    pub joint: usize,
    /// Gear ratio.
    pub multiplier: f64,
    /// Offset (rad or m).
    pub offset: f64,
}

impl Joint {
    /// The factor of its velocity coordinate: the mimic multiplier, or 1.
    #[inline(always)]
    pub fn factor(&self) -> f64 {
        self.follows.map_or(1.0, |f| f.multiplier)
    }
    /// Its one coordinate's value in `q` (a one-degree-of-freedom joint).
    #[inline(always)]
    pub fn coordinate<T: sturdy_spatial::Real>(&self, q: &[T]) -> T {
        match self.follows {
            Some(f) => T::from_f64(f.multiplier) * q[self.idx_q] + T::from_f64(f.offset),
            None => q[self.idx_q],
        }
    }
    /// Number of configuration coordinates.
    pub fn nq(&self) -> usize {
        self.kind.nq()
    }
    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        self.kind.nv()
    }
}

/// A rigid body: a URDF link together with everything attached to it by fixed joints.
#[derive(Clone, Debug)]
pub struct Body {
    /// The URDF link name.
    pub name: String,
    /// Inertia about the body frame origin, with fixed children lumped in.
    pub inertia: Inertia<f64>,
}

/// What a frame marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// The frame of a body (a link moved by a joint).
    Body,
    /// A link attached by a fixed joint (a sensor, a contact point, a merged link).
    Fixed,
    /// The root link, fixed to the world.
    Root,
}

/// A named frame: every URDF link is one.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The URDF link name.
    pub name: String,
    /// The body it is attached to (`None`: the world).
    pub body: Option<usize>,
    /// Its placement in the body frame.
    pub placement: SE3<f64>,
    /// What it marks.
    pub kind: FrameKind,
}

/// A floating base to add on top of a URDF whose root link is the robot's trunk, as Pinocchio's
/// `buildModel(urdf, root_joint)` does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FloatingBase {
    /// The root link is fixed to the world.
    #[default]
    None,
    /// Planar base in the x-z plane: joints `base_x` (prismatic x), `base_z` (prismatic z),
    /// `base_pitch` (revolute y), passive, through massless links.
    PlanarXZ,
    /// A free-flyer joint `root_joint` (7 coordinates, 6 velocities), passive.
    FreeFlyer,
    /// A 3D base of six scalar joints through massless links: `base_x`, `base_y`, `base_z`
    /// (prismatic), then `base_yaw` (revolute z), `base_pitch` (revolute y), `base_roll`
    /// (revolute x), passive: ZYX Euler angles, so that q and v have the same size (what
    /// collocation schemes written for scalar coordinates need), singular at pitch ±90°.
    EulerZyx,
}

/// A robot: bodies in topological (depth-first) order, so that every parent comes before its
/// children and each subtree is a contiguous range.
#[derive(Clone, Debug)]
pub struct Model {
    /// The robot name.
    pub name: String,
    /// Movable joints; joint `i` connects `joints[i].parent` to body `i`.
    pub joints: Vec<Joint>,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Named frames (every URDF link).
    pub frames: Vec<Frame>,
    /// Dimension of the configuration vector.
    pub nq: usize,
    /// Dimension of the velocity vector.
    pub nv: usize,
    /// Gravity acceleration in the world frame.
    pub gravity: Vec3<f64>,
    /// Name of the URDF root link.
    pub root_link: String,
    /// Mass of the links fixed to the world (not part of the dynamics).
    pub world_mass: f64,
    /// `subtree_end[i]`: bodies `i..subtree_end[i]` are body `i` and its descendants.
    pub subtree_end: Vec<usize>,
    /// `dof_body[k]`: the body moved by velocity coordinate `k`.
    pub dof_body: Vec<usize>,
    /// The URDF's `<mimic>` joints: dependent coordinates ([`Joint::follows`]), or independent
    /// ones under [`crate::ModelOptions::independent_mimics`] (Pinocchio's default model).
    pub mimics: Vec<Mimic>,
    /// What the URDF says that was accepted with a warning.
    pub warnings: Vec<ModelWarning>,
    planar: bool,
    followers: bool,
}

/// A joint that follows another: `q[joint] = multiplier · q[master] + offset` (URDF `<mimic>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mimic {
    /// The following joint (an index into [`Model::joints`]).
    pub joint: usize,
    /// The joint it follows.
    pub master: usize,
    /// Gear ratio.
    pub multiplier: f64,
    /// Offset (rad or m).
    pub offset: f64,
}

impl Model {
    pub(crate) fn assemble(
        name: String,
        joints: Vec<Joint>,
        bodies: Vec<Body>,
        frames: Vec<Frame>,
        root_link: String,
        world_mass: f64,
    ) -> Model {
        let n = joints.len();
        let mut subtree_end: Vec<usize> = (1..=n).collect();
        for i in (0..n).rev() {
            if let Some(p) = joints[i].parent {
                subtree_end[p] = subtree_end[p].max(subtree_end[i]);
            }
        }
        let nq = joints.iter().map(|j| j.nq()).sum();
        let nv = joints.iter().map(|j| j.nv()).sum();
        let dof_body = joints
            .iter()
            .enumerate()
            .flat_map(|(i, j)| std::iter::repeat_n(i, j.nv()))
            .collect();
        let planar = is_planar(&joints);
        Model {
            name,
            joints,
            bodies,
            frames,
            nq,
            nv,
            gravity: Vec3::new(0.0, 0.0, -9.81),
            root_link,
            world_mass,
            subtree_end,
            dof_body,
            mimics: Vec::new(),
            warnings: Vec::new(),
            planar,
            followers: false,
        }
    }

    /// Whether some joint follows another ([`Joint::follows`]).
    pub fn has_followers(&self) -> bool {
        self.followers
    }

    /// Notes that joints follow others (the mimic fold, after setting [`Joint::follows`]).
    pub(crate) fn set_followers(&mut self) {
        self.followers = self.joints.iter().any(|j| j.follows.is_some());
    }

    /// Motion-subspace columns in the dynamics' workspace: `nv`, plus one per follower.
    pub fn nslots(&self) -> usize {
        self.nv + self.joints.iter().filter(|j| j.follows.is_some()).count()
    }

    /// Number of bodies (= movable joints).
    pub fn nbodies(&self) -> usize {
        self.bodies.len()
    }

    /// Whether every joint keeps motion in the world x-z plane (rotation about y, translation in
    /// x-z), so that the planar fast path of the dynamics applies. Computed when the model is
    /// built.
    pub fn is_planar(&self) -> bool {
        self.planar
    }

    /// Forces the general spatial algorithms even for a planar model (for comparisons).
    pub fn disable_planar_fast_path(&mut self) {
        self.planar = false;
    }

    /// Total mass of the moving bodies.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// Index of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of the frame with this name.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Velocity indices of the actuated coordinates, in order (the columns of the selection
    /// matrix S of Eq 1).
    pub fn actuated_dofs(&self) -> Vec<usize> {
        self.joints
            .iter()
            .filter(|j| j.actuated && j.follows.is_none())
            .flat_map(|j| j.idx_v..j.idx_v + j.nv())
            .collect()
    }

    /// A name per velocity coordinate: the joint name, suffixed for multi-dof joints.
    pub fn velocity_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.nv);
        for j in self.joints.iter().filter(|j| j.follows.is_none()) {
            match j.kind {
                JointKind::FreeFlyer => {
                    for s in ["vx", "vy", "vz", "wx", "wy", "wz"] {
                        names.push(format!("{}_{s}", j.name));
                    }
                }
                _ => names.push(j.name.clone()),
            }
        }
        names
    }

    /// A name per configuration coordinate.
    pub fn configuration_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.nq);
        for j in self.joints.iter().filter(|j| j.follows.is_none()) {
            match j.kind {
                JointKind::FreeFlyer => {
                    for s in ["x", "y", "z", "qx", "qy", "qz", "qw"] {
                        names.push(format!("{}_{s}", j.name));
                    }
                }
                _ => names.push(j.name.clone()),
            }
        }
        names
    }

    /// Whether body `a` is `b` or one of its ancestors.
    pub fn is_ancestor_or_self(&self, a: usize, b: usize) -> bool {
        a <= b && b < self.subtree_end[a]
    }
}

/// A rotation that keeps the y axis (a rotation about y).
fn rotation_about_y(x: &SE3<f64>) -> bool {
    let r = &x.rot.0;
    let tol = 1e-12;
    (r[1][1] - 1.0).abs() < tol
        && r[0][1].abs() < tol
        && r[1][0].abs() < tol
        && r[2][1].abs() < tol
        && r[1][2].abs() < tol
}

fn is_planar(joints: &[Joint]) -> bool {
    !joints.is_empty()
        && joints.iter().all(|j| {
            rotation_about_y(&j.placement)
                && match j.kind {
                    JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                        let a = axis.unit();
                        a.0[0].abs() < 1e-12 && a.0[2].abs() < 1e-12
                    }
                    JointKind::Prismatic { axis } => axis.unit().0[1].abs() < 1e-12,
                    JointKind::FreeFlyer => false,
                }
        })
}
