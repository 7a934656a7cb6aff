//! Frame Jacobians.

use crate::data::{with_ws, Buffers, Data};
use crate::kinematics::JointSpace;
use sturdy_model::Model;
use sturdy_spatial::{Real, Vec3};

/// The world-aligned Jacobian of a frame after [`crate::forward_kinematics`]: `J v` is the
/// linear velocity of the frame origin (rows 0-2) and the angular velocity (rows 3-5), both in
/// world coordinates (Pinocchio's `LOCAL_WORLD_ALIGNED`). `out` is 6 x nv, row-major; it is
/// overwritten. `J̇ v` is [`crate::frame_acceleration`] with zero joint accelerations.
///
/// ```
/// use sturdy_dynamics::{forward_kinematics, frame_jacobian, Data};
/// use sturdy_model::{load_urdf_file, neutral, ModelOptions};
/// let model = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/planar_biped.urdf"),
///                            ModelOptions::default()).unwrap();
/// let mut data = Data::<f64>::new(&model);
/// let q = neutral(&model);
/// forward_kinematics(&model, &mut data, &q);
/// let mut j = vec![0.0; 6 * model.nv];
/// frame_jacobian(&model, &mut data, model.frame_index("r_heel").unwrap(), &mut j);
/// // Moving the base along x moves the heel along x one for one.
/// let x = model.joint_index("base_x").unwrap();
/// assert_eq!(j[0 * model.nv + x], 1.0);
/// ```
pub fn frame_jacobian<T: Real>(model: &Model, data: &mut Data<T>, frame: usize, out: &mut [T]) {
    out.iter_mut().for_each(|x| *x = T::zero());
    let f = &model.frames[frame];
    let Some(b) = f.body else { return };
    let p = data.body_placements[b].act_point(&Vec3::from_f64(f.placement.trans));
    with_ws!(data, ws => jacobian_columns(model, ws, b, p, model.nv, out))
}

fn jacobian_columns<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &Buffers<T, S>,
    body: usize,
    p: Vec3<T>,
    nv: usize,
    out: &mut [T],
) {
    let mut b = Some(body);
    while let Some(i) = b {
        let j = &model.joints[i];
        for d in 0..j.nv() {
            let k = j.idx_v + d;
            let s = S::act_motion(&ws.o_m_i[i], &ws.subspace[j.idx_s + d]);
            let sw = S::motion_to_spatial(&s);
            let lin = sw.lin + sw.ang.cross(&p);
            if let Some(f) = j.follows {
                // Added to the followed joint's column (which `out` may already hold).
                let factor = T::from_f64(f.multiplier);
                for r in 0..3 {
                    out[r * nv + k] += factor * lin.0[r];
                    out[(3 + r) * nv + k] += factor * sw.ang.0[r];
                }
            } else {
                for r in 0..3 {
                    out[r * nv + k] += lin.0[r];
                    out[(3 + r) * nv + k] += sw.ang.0[r];
                }
            }
        }
        b = j.parent;
    }
}
