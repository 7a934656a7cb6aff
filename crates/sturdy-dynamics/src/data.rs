//! [`Data`]: the mutable workspace every algorithm writes into, allocated once per model.

use sturdy_model::{JointKind, Model};
use sturdy_spatial::{Mat3, Motion, Planar, Real, Space, Spatial, Vec3, SE3};

/// The per-body buffers of one algebra (planar or spatial). Model constants are converted into
/// the scalar type once, here, not at every call.
pub(crate) struct Buffers<T: Real, S: Space<T>> {
    /// Joint placements in the parent body frame.
    pub placement: Vec<S::Transform>,
    /// Body inertias in the body frame.
    pub inertia: Vec<S::Inertia>,
    /// Motion-subspace columns, one per velocity coordinate, in the body frame.
    pub subspace: Vec<S::Motion>,
    /// `-gravity` as a spatial acceleration of the world (Featherstone's trick).
    pub minus_gravity: S::Motion,
    /// Placement of body i in its parent body.
    pub li_m_i: Vec<S::Link>,
    /// Whether joint i's placement has no rotation (cheaper link transforms).
    pub pure_translation: Vec<bool>,
    /// Placement of body i in the world.
    pub o_m_i: Vec<S::Transform>,
    /// Body velocities (body frame).
    pub v: Vec<S::Motion>,
    /// Body accelerations (body frame).
    pub a: Vec<S::Motion>,
    /// Body forces (RNEA) or articulated bias forces (ABA).
    pub f: Vec<S::Force>,
    /// Composite inertias (CRBA).
    pub ycrb: Vec<S::Inertia>,
    /// Articulated-body inertias (ABA).
    pub ia: Vec<S::Matrix>,
    /// `U = IA S`, one per velocity coordinate (ABA).
    pub u: Vec<S::Force>,
    /// Joint-space `D⁻¹`, row-major, per joint (ABA).
    pub d_inv: Vec<[T; 36]>,
    /// `u = τ - Sᵀ pA` per velocity coordinate (ABA).
    pub u_tau: Vec<T>,
    /// Subtree first moments and masses in the world frame (centre-of-mass Jacobian).
    pub subtree_h: Vec<Vec3<T>>,
    pub subtree_m: Vec<T>,
}

impl<T: Real, S: Space<T>> Buffers<T, S> {
    fn new(model: &Model) -> Self {
        let n = model.nbodies();
        // One column per velocity coordinate, in order, then the followers' (`Joint::idx_s`).
        let mut subspace = Vec::with_capacity(model.nslots());
        let (leaders, followers): (Vec<_>, Vec<_>) =
            model.joints.iter().partition(|j| j.follows.is_none());
        for j in leaders.into_iter().chain(followers) {
            for col in motion_subspace(&j.kind) {
                subspace.push(S::motion_from_spatial(&col));
            }
        }
        let g = model.gravity;
        Buffers {
            placement: model
                .joints
                .iter()
                .map(|j| S::transform_from_se3(&j.placement))
                .collect(),
            inertia: model
                .bodies
                .iter()
                .map(|b| S::inertia_from_spatial(&b.inertia))
                .collect(),
            subspace,
            minus_gravity: S::motion_from_spatial(&Motion::new(-g, Vec3::zero())),
            li_m_i: vec![S::link_identity(); n],
            pure_translation: model
                .joints
                .iter()
                .map(|j| j.placement.rot == Mat3::identity())
                .collect(),
            o_m_i: vec![S::identity(); n],
            v: vec![S::motion_zero(); n],
            a: vec![S::motion_zero(); n],
            f: vec![S::force_zero(); n],
            ycrb: vec![S::inertia_zero(); n],
            ia: vec![S::matrix_from_inertia(&S::inertia_zero()); n],
            u: vec![S::force_zero(); model.nv],
            d_inv: vec![[T::zero(); 36]; n],
            u_tau: vec![T::zero(); model.nv],
            subtree_h: vec![Vec3::zero(); n],
            subtree_m: vec![T::zero(); n],
        }
    }
}

/// The motion-subspace columns of a joint in its (child) frame.
pub fn motion_subspace(kind: &JointKind) -> Vec<Motion<f64>> {
    let z = Vec3::zero();
    match kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
            vec![Motion::new(z, axis.unit())]
        }
        JointKind::Prismatic { axis } => vec![Motion::new(axis.unit(), z)],
        JointKind::FreeFlyer => (0..6)
            .map(|k| {
                let mut e = [0.0; 6];
                e[k] = 1.0;
                Motion::new(Vec3([e[0], e[1], e[2]]), Vec3([e[3], e[4], e[5]]))
            })
            .collect(),
    }
}

pub(crate) enum Workspace<T: Real> {
    Planar(Buffers<T, Planar>),
    Spatial(Buffers<T, Spatial>),
}

/// The results and scratch buffers of the algorithms for one [`Model`], as Pinocchio's `Data`.
/// Create it once with [`Data::new`] and reuse it: the algorithms allocate nothing.
///
/// It picks the planar algebra for planar models ([`Model::is_planar`]) and the spatial one
/// otherwise; results are the same either way (tests check it), the planar path is faster.
pub struct Data<T: Real> {
    /// Joint torques/forces from [`crate::rnea`] (length nv).
    pub tau: Vec<T>,
    /// Joint-space mass matrix from [`crate::crba`], row-major nv x nv, both triangles filled.
    pub mass_matrix: Vec<T>,
    /// Joint accelerations from [`crate::aba`] (length nv).
    pub ddq: Vec<T>,
    /// World placements of the bodies, from [`crate::forward_kinematics`].
    pub body_placements: Vec<SE3<T>>,
    /// World placements of the frames, from [`crate::update_frame_placements`] or
    /// [`crate::frames_forward_kinematics`].
    pub frame_placements: Vec<SE3<T>>,
    pub(crate) ws: Workspace<T>,
    pub(crate) nv: usize,
}

impl<T: Real> Data<T> {
    /// Allocates the workspace for `model`.
    pub fn new(model: &Model) -> Self {
        let ws = if model.is_planar() {
            Workspace::Planar(Buffers::new(model))
        } else {
            Workspace::Spatial(Buffers::new(model))
        };
        let n = model.nbodies();
        Data {
            tau: vec![T::zero(); model.nv],
            mass_matrix: vec![T::zero(); model.nv * model.nv],
            ddq: vec![T::zero(); model.nv],
            body_placements: vec![SE3::identity(); n],
            frame_placements: vec![SE3::identity(); model.frames.len()],
            ws,
            nv: model.nv,
        }
    }

    /// Whether the planar fast path is in use.
    pub fn uses_planar_algebra(&self) -> bool {
        matches!(self.ws, Workspace::Planar(_))
    }

    /// Entry (i, j) of the mass matrix.
    pub fn mass_matrix_entry(&self, i: usize, j: usize) -> T {
        self.mass_matrix[i * self.nv + j]
    }
}

/// Runs `$body` with `$ws` bound to the workspace of whichever algebra the data uses.
macro_rules! with_ws {
    ($data:expr, $ws:ident => $body:expr) => {
        match &mut $data.ws {
            $crate::data::Workspace::Planar($ws) => $body,
            $crate::data::Workspace::Spatial($ws) => $body,
        }
    };
}
pub(crate) use with_ws;
