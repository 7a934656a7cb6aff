//! Forward kinematics: body and frame placements, velocities and accelerations; frame
//! velocity and (classical) acceleration.

use crate::data::{with_ws, Buffers, Data};
use sturdy_model::{Joint, JointKind, Model};
use sturdy_spatial::{Mat3, Motion, Planar, Real, Space, Spatial, Vec3, SE3};

/// A [`Space`] that can also build the transform of every joint kind.
pub(crate) trait JointSpace<T: Real>: Space<T> {
    /// Placement of a free-flyer `(x, y, z, qx, qy, qz, qw)`.
    fn free_flyer(q: &[T]) -> Self::Transform;
}

impl<T: Real> JointSpace<T> for Spatial {
    #[inline(always)]
    fn free_flyer(q: &[T]) -> SE3<T> {
        SE3::new(
            Mat3::from_quaternion(q[3], q[4], q[5], q[6]),
            Vec3::new(q[0], q[1], q[2]),
        )
    }
}

impl<T: Real> JointSpace<T> for Planar {
    /// Never called: a model with a free-flyer is not planar.
    fn free_flyer(_q: &[T]) -> <Planar as Space<T>>::Transform {
        <Planar as Space<T>>::identity()
    }
}

/// The joint transform `X_J(q)` of one joint (child frame in joint frame).
#[inline(always)]
pub(crate) fn joint_transform<T: Real, S: JointSpace<T>>(
    kind: &JointKind,
    q: &[T],
) -> S::Transform {
    match kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => S::revolute(axis, q[0]),
        JointKind::Prismatic { axis } => S::prismatic(axis, q[0]),
        JointKind::FreeFlyer => S::free_flyer(q),
    }
}

/// `S q̇` for joint `j`: the joint velocity (or acceleration) in the body frame; a joint that
/// follows another moves by its multiplier times the followed coordinate's rate.
#[inline(always)]
pub(crate) fn joint_motion<T: Real, S: Space<T>>(
    ws: &Buffers<T, S>,
    j: &Joint,
    x: &[T],
) -> S::Motion {
    let (iv, is) = (j.idx_v, j.idx_s);
    if let Some(f) = j.follows {
        return S::scale_motion(&ws.subspace[is], T::from_f64(f.multiplier) * x[iv]);
    }
    let mut m = S::scale_motion(&ws.subspace[is], x[iv]);
    for k in 1..j.nv() {
        m = m + S::scale_motion(&ws.subspace[is + k], x[iv + k]);
    }
    m
}

/// `Sᵀ f` for joint `j`: calls `out(l, S_l · f)` for each of its velocity indices `l`. The
/// free-flyer's S is the identity (the components of f, no products); every other joint kind has
/// one degree of freedom. A joint that follows another gives the multiplier times its own
/// `S · f` to the followed coordinate: callers add, since two joints may share an index.
#[inline(always)]
pub(crate) fn project_force<T: Real, S: Space<T>>(
    subspace: &[S::Motion],
    j: &Joint,
    f: &S::Force,
    mut out: impl FnMut(usize, T),
) {
    match j.kind {
        JointKind::FreeFlyer => {
            for (l, x) in S::force_to_spatial(f).to_array().into_iter().enumerate() {
                out(j.idx_v + l, x);
            }
        }
        _ => match j.follows {
            Some(m) => out(
                j.idx_v,
                T::from_f64(m.multiplier) * S::dot(&subspace[j.idx_s], f),
            ),
            None => out(j.idx_v, S::dot(&subspace[j.idx_s], f)),
        },
    }
}

/// Fills `li_m_i` for body `i`.
#[inline(always)]
pub(crate) fn update_joint<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    i: usize,
    q: &[T],
) {
    let j = &model.joints[i];
    ws.li_m_i[i] = match &j.kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => S::revolute_link(
            &ws.placement[i],
            ws.pure_translation[i],
            axis,
            j.coordinate(q),
        ),
        kind if j.follows.is_some() => S::link(
            &ws.placement[i],
            &joint_transform::<T, S>(kind, &[j.coordinate(q)]),
        ),
        kind => S::link(
            &ws.placement[i],
            &joint_transform::<T, S>(kind, &q[j.idx_q..j.idx_q + j.nq()]),
        ),
    };
}

fn placements<T: Real, S: JointSpace<T>>(model: &Model, ws: &mut Buffers<T, S>, q: &[T]) {
    for i in 0..model.nbodies() {
        update_joint(model, ws, i, q);
        ws.o_m_i[i] = match model.joints[i].parent {
            Some(p) => S::compose_link(&ws.o_m_i[p], &ws.li_m_i[i]),
            None => S::link_to_transform(&ws.li_m_i[i]),
        };
    }
}

fn publish_placements<T: Real, S: JointSpace<T>>(ws: &Buffers<T, S>, body: &mut [SE3<T>]) {
    for (out, x) in body.iter_mut().zip(&ws.o_m_i) {
        *out = S::transform_to_se3(x);
    }
}

/// World placements of every body at configuration `q`, into [`Data::body_placements`]
/// (Pinocchio's `forwardKinematics`). Frame quantities ([`frame_placement`],
/// [`crate::frame_jacobian`], ...) are computed from these on demand; [`Data::frame_placements`]
/// is filled by [`update_frame_placements`] or [`frames_forward_kinematics`].
pub fn forward_kinematics<T: Real>(model: &Model, data: &mut Data<T>, q: &[T]) {
    let body = &mut data.body_placements;
    with_ws!(data, ws => {
        placements(model, ws, q);
        publish_placements(ws, body);
    })
}

/// The world placement of a frame from the body placements of the last kinematics call.
pub fn frame_placement<T: Real>(model: &Model, data: &Data<T>, frame: usize) -> SE3<T> {
    let f = &model.frames[frame];
    let local = SE3::from_f64(&f.placement);
    match f.body {
        Some(b) => data.body_placements[b].compose(&local),
        None => local,
    }
}

/// Fills [`Data::frame_placements`] from the body placements of the last kinematics call.
pub fn update_frame_placements<T: Real>(model: &Model, data: &mut Data<T>) {
    for f in 0..model.frames.len() {
        data.frame_placements[f] = frame_placement(model, data, f);
    }
}

/// [`forward_kinematics`] then [`update_frame_placements`]: world placements of every body and
/// frame.
///
/// ```
/// use sturdy_dynamics::{frames_forward_kinematics, Data};
/// use sturdy_model::{load_urdf_file, neutral, ModelOptions};
/// let model = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/planar_biped.urdf"),
///                            ModelOptions::default()).unwrap();
/// let mut data = Data::<f64>::new(&model);
/// frames_forward_kinematics(&model, &mut data, &neutral(&model));
/// let toe = &data.frame_placements[model.frame_index("l_toe").unwrap()];
/// assert!(toe.trans.x() > 0.0 && toe.trans.z() < 0.0); // ahead of and below the hip
/// ```
pub fn frames_forward_kinematics<T: Real>(model: &Model, data: &mut Data<T>, q: &[T]) {
    forward_kinematics(model, data, q);
    update_frame_placements(model, data);
}

/// Placements, and body velocities and accelerations for `(q, v, a)` (no gravity; an empty `a`
/// means zero), for [`frame_velocity`] and [`frame_acceleration`].
pub fn forward_kinematics_motion<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    a: &[T],
) {
    let body = &mut data.body_placements;
    with_ws!(data, ws => {
        motion_pass(model, ws, q, v, a);
        publish_placements(ws, body);
    })
}

fn motion_pass<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    q: &[T],
    v: &[T],
    a: &[T],
) {
    for i in 0..model.nbodies() {
        let j = &model.joints[i];
        update_joint(model, ws, i, q);
        let vj = joint_motion(ws, j, v);
        // An empty `a` means zero joint accelerations.
        let aj = if a.is_empty() {
            S::motion_zero()
        } else {
            joint_motion(ws, j, a)
        };
        let x = ws.li_m_i[i];
        let (vi, ai, oi) = match j.parent {
            Some(p) => (
                S::link_inv_act_motion(&x, &ws.v[p]) + vj,
                S::link_inv_act_motion(&x, &ws.a[p]) + aj,
                S::compose_link(&ws.o_m_i[p], &x),
            ),
            None => (vj, aj, S::link_to_transform(&x)),
        };
        ws.v[i] = vi;
        ws.a[i] = ai + S::cross_motion(&vi, &vj);
        ws.o_m_i[i] = oi;
    }
}

fn body_motion<T: Real>(data: &Data<T>, b: usize) -> (Motion<T>, Motion<T>) {
    match &data.ws {
        crate::data::Workspace::Planar(ws) => (ws.v[b].to_spatial(), ws.a[b].to_spatial()),
        crate::data::Workspace::Spatial(ws) => (ws.v[b], ws.a[b]),
    }
}

/// The frame's velocity after [`forward_kinematics_motion`], world-aligned: linear velocity of
/// the frame origin and angular velocity, both in world coordinates (Pinocchio's
/// `LOCAL_WORLD_ALIGNED`).
pub fn frame_velocity<T: Real>(model: &Model, data: &Data<T>, frame: usize) -> Motion<T> {
    let f = &model.frames[frame];
    let Some(b) = f.body else {
        return Motion::zero();
    };
    let local = SE3::<T>::from_f64(&f.placement);
    let vf = local.inv_act_motion(&body_motion(data, b).0);
    let r = frame_placement(model, data, frame).rot;
    Motion::new(r.mul_vec(&vf.lin), r.mul_vec(&vf.ang))
}

/// The frame's classical acceleration after [`forward_kinematics_motion`], world-aligned:
/// `d/dt` of the world velocity of the frame origin, and the angular acceleration. With `a = 0`
/// this is `J̇ v` of [`crate::frame_jacobian`].
pub fn frame_acceleration<T: Real>(model: &Model, data: &Data<T>, frame: usize) -> Motion<T> {
    let f = &model.frames[frame];
    let Some(b) = f.body else {
        return Motion::zero();
    };
    let local = SE3::<T>::from_f64(&f.placement);
    let (vb, ab) = body_motion(data, b);
    let (vf, af) = (local.inv_act_motion(&vb), local.inv_act_motion(&ab));
    let lin = af.lin + vf.ang.cross(&vf.lin);
    let r = frame_placement(model, data, frame).rot;
    Motion::new(r.mul_vec(&lin), r.mul_vec(&af.ang))
}

/// Placements and body velocities only.
pub(crate) fn velocity_pass<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    q: &[T],
    v: &[T],
) {
    for i in 0..model.nbodies() {
        let j = &model.joints[i];
        update_joint(model, ws, i, q);
        let vj = joint_motion(ws, j, v);
        let x = ws.li_m_i[i];
        match j.parent {
            Some(p) => {
                ws.v[i] = S::link_inv_act_motion(&x, &ws.v[p]) + vj;
                ws.o_m_i[i] = S::compose_link(&ws.o_m_i[p], &x);
            }
            None => {
                ws.v[i] = vj;
                ws.o_m_i[i] = S::link_to_transform(&x);
            }
        }
    }
}

/// Placements only (no frames).
pub(crate) fn placement_pass<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    q: &[T],
) {
    placements(model, ws, q);
}

/// `J̇ v` of a frame: its classical acceleration (world-aligned, linear part first) at `(q, v)`
/// with zero joint accelerations, so that the frame's acceleration is `J a + J̇ v`. Runs
/// [`forward_kinematics_motion`] itself.
///
/// ```
/// use sturdy_dynamics::{frame_jdot_v, Data};
/// use sturdy_model::{load_urdf_file, neutral, ModelOptions};
/// let model = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/cart_pole.urdf"),
///                            ModelOptions::default()).unwrap();
/// let mut data = Data::<f64>::new(&model);
/// let tip = model.frame_index("pole_tip").unwrap();
/// // Upright pole spinning at 2 rad/s: the tip (1 m up) accelerates towards the pivot, 4 m/s².
/// let jdv = frame_jdot_v(&model, &mut data, &neutral(&model), &[0.0, 2.0], tip);
/// assert!((jdv.lin.z() + 4.0).abs() < 1e-12);
/// ```
pub fn frame_jdot_v<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    frame: usize,
) -> Motion<T> {
    forward_kinematics_motion(model, data, q, v, &[]);
    frame_acceleration(model, data, frame)
}
