//! Tasks: reading a task file ([`load_task`]), building one in code ([`TaskBuilder`]), and
//! resolving its names against the robot into a [`ResolvedTask`].

mod builder;
mod checks;
mod impacts;
mod load;
mod periodic;
mod points;

pub use builder::TaskBuilder;
pub use impacts::ResolvedImpact;
pub(crate) use load::fnv1a;
pub(crate) use load::read_text;
pub use load::{load_task, parse_task, resolve, resolve_model, MAX_KNOTS, MAX_TASK_BYTES};
pub use periodic::{PeriodicRow, ResolvedPeriodic};
pub use points::{PointCondition, ResolvedPoint};

use crate::formulation::{Component, Components};
use crate::metric::{Metric, RobustnessMetric};
use crate::schema::{Condition, ContactRows, Scheme, Task};
use std::path::PathBuf;
use sturdy_contact::{ContactPoint, Schedule};
use sturdy_model::Model;
use sturdy_nlp::Backend;

/// A condition on coordinate `index` at the first or last knot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolvedCondition {
    /// Index in q.
    pub index: usize,
    /// The condition.
    pub condition: Condition,
}

/// A task with every name resolved: the model, the contact points, the schedule per knot,
/// the bounds per coordinate, ready to transcribe.
#[derive(Clone, Debug)]
pub struct ResolvedTask {
    /// The task as read (defaults filled in).
    pub task: Task,
    /// The task file.
    pub path: PathBuf,
    /// The URDF file.
    pub urdf_path: PathBuf,
    /// FNV-1a 64 hash of the URDF's bytes (hex), to tie results to the model they came from
    /// (of the model's `Debug` text for a model built in memory, [`crate::TaskBuilder::model`]).
    pub urdf_hash: String,
    /// The robot.
    pub model: Model,
    /// Contact points, in task order.
    pub contacts: Vec<ContactPoint>,
    /// Stance per contact and knot.
    pub schedule: Schedule,
    /// Knot times.
    pub times: Vec<f64>,
    /// Coordinate names (q).
    pub q_names: Vec<String>,
    /// Velocity names (v, a).
    pub v_names: Vec<String>,
    /// Actuated velocity indices and their names (u).
    pub actuated: Vec<usize>,
    /// Names of the actuated coordinates.
    pub u_names: Vec<String>,
    /// Position bounds per coordinate.
    pub q_lower: Vec<f64>,
    /// Position bounds per coordinate.
    pub q_upper: Vec<f64>,
    /// Velocity limit per velocity coordinate (symmetric).
    pub v_limit: Vec<f64>,
    /// Torque limit per actuated coordinate (symmetric).
    pub u_limit: Vec<f64>,
    /// Conditions at the first knot.
    pub initial: Vec<ResolvedCondition>,
    /// Conditions at the last knot.
    pub final_: Vec<ResolvedCondition>,
    /// Velocity conditions at the first and the last knot (`index` in v).
    pub boundary_velocities: [Vec<ResolvedCondition>; 2],
    /// Tracking terms as (coordinate index, target, weight).
    pub track: Vec<(usize, f64, f64)>,
    /// Task-space conditions and costs.
    pub points: Vec<ResolvedPoint>,
    /// Periodicity between the last and the first knot.
    pub periodic: Option<ResolvedPeriodic>,
    /// The knots with a plastic impact ([`crate::schema::TouchDown`]), in order.
    pub impacts: Vec<ResolvedImpact>,
    /// A re-plan after a push (Eq 37): the push per knot and the first knot's fixed torques.
    pub replan: Option<Replan>,
    /// Components beyond those the task file asks for, appended to every NLP made from the
    /// task ([`ResolvedTask::add_component`]).
    pub components: Components,
    /// The factor on every cost term (1; the feasibility re-plan's is 1e-6, which leaves the
    /// constraints to decide).
    pub objective_scale: f64,
    /// Where to write every stage's NLP with its starting point, as
    /// `<dir>/<task>_<stage>.nlp.json` (the IPOPT cross-check's input; `sturdy solve
    /// --export-nlp DIR`).
    pub export_nlp: Option<PathBuf>,
    /// The robustness measure of the robust pipeline ([`ResolvedTask::set_metric`]; the SUF
    /// radius unless set).
    pub metric: Metric,
    /// The solver every stage runs: sturdy's own; `Ripopt` (feature `ripopt`) for cross-checks.
    pub backend: Backend,
}

/// What makes a task a re-plan from an instance of disturbance (Eq 37).
#[derive(Clone, Debug, PartialEq)]
pub struct Replan {
    /// The CoM push `κ` per knot (N; `nκ` components, zeros where there is none).
    pub push: Vec<Vec<f64>>,
    /// The torques at the first knot, which the re-plan cannot change (Eq 37g); `None`: free
    /// within their limits ([`crate::disturb::Reaction::AtPush`]).
    pub first_torques: Option<Vec<f64>>,
    /// The velocities at the first knot (Eq 37c).
    pub first_velocities: Vec<f64>,
    /// Whether the push's magnitude is a decision variable to maximise (the largest push the
    /// re-plan handles, as one NLP): `push` then holds the push per knot for a magnitude of
    /// 1 N.
    pub maximise: Option<MaximisePush>,
}

/// The push magnitude `α` as a variable (one per knot, held equal): the objective gains `−w α`,
/// and the dynamics carry `α · κ̂_k` for the unit push pattern `κ̂_k` of [`Replan::push`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaximisePush {
    /// The weight `w` of `−w α` (per N).
    pub weight: f64,
    /// The starting magnitude (N).
    pub start: f64,
}

impl ResolvedTask {
    /// Adds `component` to every NLP made from this task, after the standard ones: the solve,
    /// each stage of the robust pipeline, the points of a sweep and the re-plans of
    /// `sturdy disturb` all carry it.
    pub fn add_component(&mut self, component: impl Component + 'static) {
        self.components.0.push(std::sync::Arc::new(component));
    }

    /// Makes `metric` the robustness measure of the task's robust pipeline, sweeps and
    /// re-plans, in place of the SUF radius.
    pub fn set_metric(&mut self, metric: impl RobustnessMetric + 'static) {
        self.metric = Metric(std::sync::Arc::new(metric));
    }

    /// Force components per contact (2 planar, 3 in 3D).
    pub fn force_dim(&self) -> usize {
        sturdy_contact::force_dim(&self.model)
    }
    /// Names of the contact-force components, `<contact>.<axis>`.
    pub fn lambda_names(&self) -> Vec<String> {
        let axes = sturdy_contact::force_axes(&self.model);
        self.contacts
            .iter()
            .flat_map(|c| axes.iter().map(move |a| format!("{}.{a}", c.name)))
            .collect()
    }
    /// The time step between knots `k` and `k + 1`.
    pub fn h(&self, k: usize) -> f64 {
        self.times[k + 1] - self.times[k]
    }
    /// The robot's weight `m g` (N): the scale of the contact forces' and ρ's cost terms.
    pub fn body_weight(&self) -> f64 {
        self.model.total_mass() * 9.81
    }
    /// The scale of each actuated torque in the cost: its limit, or 1 N m where it has none.
    pub fn torque_scales(&self) -> Vec<f64> {
        self.u_limit
            .iter()
            .map(|&l| if l.is_finite() && l > 0.0 { l } else { 1.0 })
            .collect()
    }
    /// Whether contact `c` can carry a force at knot `k`: in stance, and under
    /// [`Scheme::ConstantAcceleration`] (where the knot's force acts over the interval after
    /// it) in stance at the next knot too, so that a point does not push over the interval in
    /// which it lifts off.
    pub fn loaded(&self, c: usize, k: usize) -> bool {
        let stance = |k: usize| self.schedule.in_stance(c, k);
        let n = self.times.len();
        stance(k)
            && (self.task.scheme != Scheme::ConstantAcceleration || k + 1 == n || stance(k + 1))
    }
    /// How the stance points are held: the task's choice, or [`ContactRows::Stabilized`]
    /// under the trapezoidal schemes and [`ContactRows::Position`] under Hermite-Simpson.
    pub fn contact_rows(&self) -> ContactRows {
        self.task.contact_rows.unwrap_or(match self.task.scheme {
            Scheme::HermiteSimpson => ContactRows::Position,
            _ => ContactRows::Stabilized,
        })
    }
    /// The least height of contact `c` at knot `k` ([`crate::schema::Swing`]): `None` in
    /// stance, 0 at a lift-off or touch-down knot (a swing knot next to a stance knot), the
    /// clearance (or the apex profile, where higher) at the other swing knots.
    pub fn swing_height(&self, c: usize, k: usize) -> Option<f64> {
        let n = self.times.len();
        let stance = |k: usize| self.schedule.in_stance(c, k);
        if stance(k) {
            return None;
        }
        let next_to_stance = (k > 0 && stance(k - 1)) || (k + 1 < n && stance(k + 1));
        if next_to_stance {
            return Some(0.0);
        }
        let swing = &self.task.swing;
        // The swing phase around k: from the last stance knot before it to the first after.
        let before = (0..k).rev().find(|&j| stance(j));
        let after = (k + 1..n).find(|&j| stance(j));
        let apex = match (before, after) {
            (Some(b), Some(a)) => {
                let s = (self.times[k] - self.times[b]) / (self.times[a] - self.times[b]);
                swing.apex * 4.0 * s * (1.0 - s)
            }
            _ => 0.0,
        };
        Some(swing.clearance.max(apex))
    }
}
