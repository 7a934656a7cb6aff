//! Contact points.

use sturdy_model::Model;
use sturdy_spatial::{Vec3, SE3};

/// A point of the robot that can touch the ground: `offset` in the frame `frame` of the model.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactPoint {
    /// Name used in outputs (`lambda.<name>.x`, ...).
    pub name: String,
    /// Frame index in [`Model::frames`].
    pub frame: usize,
    /// Offset in that frame.
    pub offset: [f64; 3],
}

impl ContactPoint {
    /// The body the point moves with (`None`: the world) and its position in that body's frame.
    pub fn on_body(&self, model: &Model) -> (Option<usize>, Vec3<f64>) {
        let f = &model.frames[self.frame];
        let x: &SE3<f64> = &f.placement;
        let o = Vec3::new(self.offset[0], self.offset[1], self.offset[2]);
        (f.body, x.act_point(&o))
    }
}

/// Components of a contact force: 2 (x, z) in a planar model, 3 (x, y, z) otherwise.
pub fn force_dim(model: &Model) -> usize {
    if model.is_planar() {
        2
    } else {
        3
    }
}

/// Names of the force components, in order.
pub fn force_axes(model: &Model) -> &'static [&'static str] {
    if model.is_planar() {
        &["x", "z"]
    } else {
        &["x", "y", "z"]
    }
}
