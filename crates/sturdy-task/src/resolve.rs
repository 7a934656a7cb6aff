//! Reading a task file and resolving its names against the robot: the [`ResolvedTask`].

use crate::error::{closest, TaskError};
use crate::formulation::{Component, Components};
use crate::metric::{Metric, RobustnessMetric};
use crate::schema::{Base, Condition, Conditions, ContactRows, ScheduleSpec, Scheme, Task};
use std::path::{Path, PathBuf};
use sturdy_contact::{ContactPoint, Schedule, StanceInterval};
use sturdy_model::{load_urdf_file, FloatingBase, Model, ModelOptions};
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
    /// Tracking terms as (coordinate index, target, weight).
    pub track: Vec<(usize, f64, f64)>,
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
    /// within their limits ([`crate::Reaction::AtPush`]).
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

/// FNV-1a, 64 bits.
pub(crate) fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// Parses a task from RON text; `path` is used in messages and to resolve relative paths.
pub fn parse_task(text: &str, path: &Path) -> Result<Task, TaskError> {
    // Optional fields are written as their value (`robustness: (weight: 1.0)`), not `Some(..)`.
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    options
        .from_str::<Task>(text)
        .map_err(|e| TaskError::Syntax {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
}

/// Reads and resolves a task file.
pub fn load_task(path: impl AsRef<Path>) -> Result<ResolvedTask, TaskError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| TaskError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let task = parse_task(&text, path)?;
    resolve(task, path)
}

/// The most knots a task may have (a limit against typos: 100 000 knots of the planar biped
/// are about four million variables).
pub const MAX_KNOTS: usize = 100_000;

/// Resolves a parsed task (from a file at `path`, or built in code with `path` naming where
/// relative paths start): loads its URDF, then [`resolve_model`].
pub fn resolve(task: Task, path: &Path) -> Result<ResolvedTask, TaskError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let urdf_path = dir.join(&task.robot.urdf);
    let floating_base = match task.robot.floating_base {
        Base::None => FloatingBase::None,
        Base::PlanarXZ => FloatingBase::PlanarXZ,
        Base::FreeFlyer => FloatingBase::FreeFlyer,
        Base::EulerZyx => FloatingBase::EulerZyx,
    };
    let model = load_urdf_file(&urdf_path, ModelOptions { floating_base }).map_err(|source| {
        TaskError::Model {
            path: path.to_path_buf(),
            source,
        }
    })?;
    let urdf_hash = fnv1a(&std::fs::read(&urdf_path).unwrap_or_default());
    resolve_model(task, model, path, urdf_path, urdf_hash)
}

/// Resolves a parsed task for a robot already in memory (`task.robot` is then not read):
/// every name checked against `model` (with the closest valid names on a typo), every number
/// checked, the knot times, contacts, schedule, limits and conditions. `path` names the task in
/// messages and result files; `urdf_path` and `urdf_hash` record where the model came from.
pub fn resolve_model(
    task: Task,
    model: Model,
    path: &Path,
    urdf_path: PathBuf,
    urdf_hash: String,
) -> Result<ResolvedTask, TaskError> {
    let at = &At { path };
    if model.nq != model.nv {
        return Err(at.invalid(
            "robot.floating_base",
            "a free-flyer (quaternion) base is not supported by the trapezoidal q-defect yet; \
             use floating_base: EulerZyx (six scalar base joints) or PlanarXZ"
                .into(),
        ));
    }
    check_numbers(&task, at)?;
    let times = knot_times(&task, at)?;
    let names = &Names::of(&model);
    let contacts = resolve_contacts(&task, &model, names, at)?;
    let schedule = resolve_schedule(&task, &contacts, &times, at)?;
    let limits = resolve_limits(&task, &model, names, at)?;
    let initial = resolve_conditions(&task.initial, "initial", false, names, &limits, at)?;
    let final_ = resolve_conditions(&task.final_, "final", true, names, &limits, at)?;
    let track = task
        .costs
        .track
        .iter()
        .map(|t| {
            Ok((
                names.q_index(at, "costs.track", &t.joint)?,
                t.target,
                t.weight,
            ))
        })
        .collect::<Result<_, TaskError>>()?;
    check_guess(&task, names, at)?;
    let Limits {
        q_lower,
        q_upper,
        v_limit,
        u_limit,
    } = limits;
    Ok(ResolvedTask {
        task,
        path: path.to_path_buf(),
        urdf_path,
        urdf_hash,
        contacts,
        schedule,
        times,
        q_names: names.q.clone(),
        v_names: names.v.clone(),
        actuated: model.actuated_dofs(),
        u_names: names.u.clone(),
        model,
        q_lower,
        q_upper,
        v_limit,
        u_limit,
        initial,
        final_,
        track,
        replan: None,
        components: Components::default(),
        objective_scale: 1.0,
        export_nlp: None,
        metric: Metric::default(),
        backend: Backend::default(),
    })
}

/// Where a task's errors are reported.
struct At<'a> {
    path: &'a Path,
}

impl At<'_> {
    fn invalid(&self, place: &str, message: String) -> TaskError {
        TaskError::Invalid {
            path: self.path.to_path_buf(),
            place: place.to_string(),
            message,
        }
    }

    /// `name` is not among `valid`: the error names the closest valid ones.
    fn unknown(&self, place: &str, what: &'static str, name: &str, valid: &[String]) -> TaskError {
        TaskError::UnknownName {
            path: self.path.to_path_buf(),
            place: place.to_string(),
            what,
            name: name.to_string(),
            candidates: closest(name, valid),
        }
    }
}

/// The model's names a task refers to.
struct Names {
    /// Coordinates (q).
    q: Vec<String>,
    /// Velocities (v).
    v: Vec<String>,
    /// Actuated velocities (u).
    u: Vec<String>,
    /// Frames.
    frames: Vec<String>,
}

impl Names {
    fn of(model: &Model) -> Names {
        let v = model.velocity_names();
        Names {
            q: model.configuration_names(),
            u: model
                .actuated_dofs()
                .iter()
                .map(|&i| v[i].clone())
                .collect(),
            v,
            frames: model.frames.iter().map(|f| f.name.clone()).collect(),
        }
    }

    /// The index of coordinate `name`.
    fn q_index(&self, at: &At, place: &str, name: &str) -> Result<usize, TaskError> {
        self.q
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| at.unknown(place, "joint coordinate", name, &self.q))
    }
}

/// The numbers of the task that need no model: knots, solver options, weights, duration,
/// friction, swing heights, and the scheme's contact rows.
fn check_numbers(task: &Task, at: &At) -> Result<(), TaskError> {
    if task.knots < 2 {
        return Err(at.invalid(
            "knots",
            format!("{} knots: at least 2 are needed", task.knots),
        ));
    }
    if task.knots > MAX_KNOTS {
        return Err(at.invalid(
            "knots",
            format!("{} knots: at most {MAX_KNOTS} are supported", task.knots),
        ));
    }
    task.solver
        .validate()
        .map_err(|e| at.invalid(&format!("solver.{}", e.name), e.must_be()))?;
    if let Some(solver) = task.robustness.as_ref().and_then(|r| r.solver.as_ref()) {
        solver
            .validate()
            .map_err(|e| at.invalid(&format!("robustness.solver.{}", e.name), e.must_be()))?;
    }
    for (field, weight) in [
        ("torque", task.costs.torque),
        ("force", task.costs.force),
        ("acceleration", task.costs.acceleration),
    ] {
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(at.invalid(
                &format!("costs.{field}"),
                format!("{weight} must be non-negative"),
            ));
        }
    }
    for (i, t) in task.costs.track.iter().enumerate() {
        if !(t.weight.is_finite() && t.weight >= 0.0) {
            return Err(at.invalid(
                &format!("costs.track[{i}].weight"),
                format!("{} must be non-negative", t.weight),
            ));
        }
        if !t.target.is_finite() {
            return Err(at.invalid(
                &format!("costs.track[{i}].target"),
                format!("{} is not a number", t.target),
            ));
        }
    }
    if let Some(r) = &task.robustness {
        for (field, value, strict) in [
            ("weight", r.weight, false),
            ("slack_weight", r.slack_weight, false),
            ("smoothing", r.smoothing, true),
            ("regularization", r.regularization, false),
        ] {
            if !(value.is_finite() && (value > 0.0 || (!strict && value == 0.0))) {
                let must = if strict { "positive" } else { "non-negative" };
                return Err(at.invalid(
                    &format!("robustness.{field}"),
                    format!("{value} must be {must}"),
                ));
            }
        }
        if task.contacts.is_empty() {
            return Err(at.invalid(
                "robustness",
                "the robustness term needs contacts: without them every push is absorbed by \
                 the fixed base"
                    .into(),
            ));
        }
    }
    if !(task.duration.is_finite() && task.duration > 0.0) {
        return Err(at.invalid("duration", format!("{} s must be positive", task.duration)));
    }
    if !(task.friction.is_finite() && task.friction > 0.0) {
        return Err(at.invalid("friction", format!("{} must be positive", task.friction)));
    }
    if task.scheme == Scheme::HermiteSimpson && task.contact_rows == Some(ContactRows::Stabilized) {
        return Err(at.invalid(
            "contact_rows",
            "Stabilized needs a trapezoidal scheme (Hermite-Simpson holds the points at its \
             midpoints instead: use Position)"
                .into(),
        ));
    }
    for (field, value) in [
        ("swing.clearance", task.swing.clearance),
        ("swing.apex", task.swing.apex),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(at.invalid(field, format!("{value} m must be non-negative")));
        }
    }
    Ok(())
}

/// The knot times: uniform, or per phase of `time_steps`.
fn knot_times(task: &Task, at: &At) -> Result<Vec<f64>, TaskError> {
    Ok(match &task.time_steps {
        None => (0..task.knots)
            .map(|k| task.duration * k as f64 / (task.knots - 1) as f64)
            .collect(),
        Some(phases) => {
            let intervals: usize = phases.iter().map(|p| p.intervals).sum();
            let total: f64 = phases.iter().map(|p| p.duration).sum();
            if intervals + 1 != task.knots {
                return Err(at.invalid(
                    "time_steps",
                    format!(
                        "{intervals} intervals make {} knots, the task has {}",
                        intervals + 1,
                        task.knots
                    ),
                ));
            }
            if (total - task.duration).abs() > 1e-9 * task.duration.max(1.0) {
                return Err(at.invalid(
                    "time_steps",
                    format!("the phases last {total} s, the task {} s", task.duration),
                ));
            }
            let mut times = vec![0.0];
            for (i, p) in phases.iter().enumerate() {
                if p.intervals == 0 || !(p.duration > 0.0) {
                    return Err(at.invalid(
                        &format!("time_steps[{i}]"),
                        "a phase needs a positive duration and at least one interval".into(),
                    ));
                }
                let t0 = *times.last().unwrap_or(&0.0);
                for j in 1..=p.intervals {
                    times.push(t0 + p.duration * j as f64 / p.intervals as f64);
                }
            }
            times
        }
    })
}

/// The contact points: frames that exist and move with the robot, finite offsets, names used
/// once.
fn resolve_contacts(
    task: &Task,
    model: &Model,
    names: &Names,
    at: &At,
) -> Result<Vec<ContactPoint>, TaskError> {
    let mut contacts = Vec::new();
    for (i, c) in task.contacts.iter().enumerate() {
        let frame = model.frame_index(&c.frame).ok_or_else(|| {
            at.unknown(
                &format!("contacts[{i}].frame"),
                "frame",
                &c.frame,
                &names.frames,
            )
        })?;
        if model.frames[frame].body.is_none() {
            return Err(at.invalid(
                &format!("contacts[{i}].frame"),
                format!(
                    "\"{}\" is fixed to the world, not carried by the robot: its contact \
                     force would act on nothing",
                    c.frame
                ),
            ));
        }
        if !c.offset.iter().all(|x| x.is_finite()) {
            return Err(at.invalid(
                &format!("contacts[{i}].offset"),
                format!("{:?}: every entry must be a number", c.offset),
            ));
        }
        if contacts.iter().any(|x: &ContactPoint| x.name == c.name) {
            return Err(at.invalid(
                &format!("contacts[{i}].name"),
                format!("\"{}\" is used twice", c.name),
            ));
        }
        contacts.push(ContactPoint {
            name: c.name.clone(),
            frame,
            offset: c.offset,
        });
    }
    Ok(contacts)
}

/// The stance of every contact at every knot.
fn resolve_schedule(
    task: &Task,
    contacts: &[ContactPoint],
    times: &[f64],
    at: &At,
) -> Result<Schedule, TaskError> {
    let contact_names: Vec<String> = contacts.iter().map(|c| c.name.clone()).collect();
    Ok(match &task.schedule {
        ScheduleSpec::Always => Schedule::always(contacts.len(), times.len()),
        ScheduleSpec::Explicit(map) => {
            for (name, phases) in map {
                if !contact_names.contains(name) {
                    return Err(at.unknown("schedule", "contact", name, &contact_names));
                }
                for (i, phase) in phases.iter().enumerate() {
                    if !(phase.start.is_finite()
                        && phase.end.is_finite()
                        && phase.start <= phase.end)
                    {
                        return Err(at.invalid(
                            &format!("schedule.\"{name}\"[{i}]"),
                            format!(
                                "stance from {} s to {} s: both must be numbers, start <= end",
                                phase.start, phase.end
                            ),
                        ));
                    }
                }
            }
            let intervals: Vec<Vec<StanceInterval>> = contact_names
                .iter()
                .map(|n| map.get(n).cloned().unwrap_or_default())
                .collect();
            Schedule::from_intervals(times, &intervals)
        }
        ScheduleSpec::Gait(gait) => {
            let iv = gait
                .intervals(task.duration)
                .map_err(|e| at.invalid("schedule.Gait", e.to_string()))?;
            for (name, _) in &iv {
                if !contact_names.contains(name) {
                    return Err(at.unknown("schedule.Gait.feet", "contact", name, &contact_names));
                }
            }
            let intervals: Vec<Vec<StanceInterval>> = contact_names
                .iter()
                .map(|n| {
                    iv.iter()
                        .find(|(c, _)| c == n)
                        .map(|(_, v)| v.clone())
                        .unwrap_or_default()
                })
                .collect();
            Schedule::from_intervals(times, &intervals)
        }
    })
}

/// The limits of the coordinates, velocities and torques: the URDF's, then `bounds`.
struct Limits {
    q_lower: Vec<f64>,
    q_upper: Vec<f64>,
    v_limit: Vec<f64>,
    u_limit: Vec<f64>,
}

fn resolve_limits(task: &Task, model: &Model, names: &Names, at: &At) -> Result<Limits, TaskError> {
    let actuated = model.actuated_dofs();
    let (mut q_lower, mut q_upper) = (
        vec![f64::NEG_INFINITY; model.nq],
        vec![f64::INFINITY; model.nq],
    );
    let mut v_limit = vec![f64::INFINITY; model.nv];
    let mut u_limit = vec![0.0; actuated.len()];
    for j in &model.joints {
        for i in 0..j.kind.nq() {
            q_lower[j.idx_q + i] = j.lower[i];
            q_upper[j.idx_q + i] = j.upper[i];
        }
        for i in 0..j.kind.nv() {
            if task.bounds.urdf_velocity_limits {
                v_limit[j.idx_v + i] = j.velocity_limit[i];
            }
            if let Some(a) = actuated.iter().position(|&d| d == j.idx_v + i) {
                u_limit[a] = j.effort_limit[i];
            }
        }
    }
    for (name, &(lo, up)) in &task.bounds.position {
        let i = names.q_index(at, "bounds.position", name)?;
        if !(lo <= up) {
            return Err(at.invalid(
                "bounds.position",
                format!("{name}: lower {lo} > upper {up}"),
            ));
        }
        q_lower[i] = lo;
        q_upper[i] = up;
    }
    for (name, &lim) in &task.bounds.velocity {
        let i =
            names.v.iter().position(|n| n == name).ok_or_else(|| {
                at.unknown("bounds.velocity", "velocity coordinate", name, &names.v)
            })?;
        if !(lim > 0.0) {
            return Err(at.invalid("bounds.velocity", format!("{name}: {lim} must be positive")));
        }
        v_limit[i] = lim;
    }
    for (name, &lim) in &task.bounds.torque {
        let i = names
            .u
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| at.unknown("bounds.torque", "actuated joint", name, &names.u))?;
        if !(lim >= 0.0) {
            return Err(at.invalid(
                "bounds.torque",
                format!("{name}: {lim} must be non-negative"),
            ));
        }
        u_limit[i] = lim;
    }
    if !(task.bounds.torque_scale >= 0.0) {
        return Err(at.invalid("bounds.torque_scale", "must be non-negative".into()));
    }
    for l in u_limit.iter_mut() {
        *l *= task.bounds.torque_scale;
    }
    Ok(Limits {
        q_lower,
        q_upper,
        v_limit,
        u_limit,
    })
}

/// The initial or final conditions (`last`): names, numbers, and values within the limits.
fn resolve_conditions(
    c: &Conditions,
    place: &str,
    last: bool,
    names: &Names,
    limits: &Limits,
    at: &At,
) -> Result<Vec<ResolvedCondition>, TaskError> {
    let mut out = Vec::new();
    for (name, &condition) in &c.joints {
        let index = names.q_index(at, &format!("{place}.joints"), name)?;
        match condition {
            Condition::Relative(_) if !last => {
                return Err(at.invalid(
                    &format!("{place}.joints.{name}"),
                    "Relative(..) is measured from the first knot: use it in `final`".into(),
                ))
            }
            Condition::Value(v) | Condition::Relative(v) if !v.is_finite() => {
                return Err(at.invalid(
                    &format!("{place}.joints.{name}"),
                    format!("{condition:?}: not a finite number"),
                ))
            }
            Condition::Value(v) if !(limits.q_lower[index] <= v && v <= limits.q_upper[index]) => {
                return Err(at.invalid(
                    &format!("{place}.joints.{name}"),
                    format!(
                        "Value({v}) lies outside the coordinate's limits [{}, {}] (the \
                         URDF's, or bounds.position)",
                        limits.q_lower[index], limits.q_upper[index]
                    ),
                ))
            }
            Condition::Range(lo, up)
                if lo <= up && (up < limits.q_lower[index] || lo > limits.q_upper[index]) =>
            {
                return Err(at.invalid(
                    &format!("{place}.joints.{name}"),
                    format!(
                        "Range({lo}, {up}) misses the coordinate's limits [{}, {}] (the \
                         URDF's, or bounds.position)",
                        limits.q_lower[index], limits.q_upper[index]
                    ),
                ))
            }
            Condition::Range(lo, up) if !(lo <= up) => {
                return Err(at.invalid(
                    &format!("{place}.joints.{name}"),
                    if lo.is_nan() || up.is_nan() {
                        format!("Range({lo}, {up}): not a number")
                    } else {
                        format!("Range({lo}, {up}): lower > upper")
                    },
                ))
            }
            _ => {}
        }
        out.push(ResolvedCondition { index, condition });
    }
    Ok(out)
}

/// The guess's key poses: names and numbers (a time outside the task only warns).
fn check_guess(task: &Task, names: &Names, at: &At) -> Result<(), TaskError> {
    if let crate::schema::Guess::Poses(poses) = &task.guess {
        for (i, pose) in poses.iter().enumerate() {
            if !pose.time.is_finite() {
                return Err(at.invalid(
                    &format!("guess.Poses[{i}].time"),
                    format!("{} is not a number", pose.time),
                ));
            }
            if pose.time < 0.0 || pose.time > task.duration {
                log::warn!(
                    "{}: guess.Poses[{i}].time: {} s lies outside the task's 0-{} s (the guess \
                     holds the nearest pose there)",
                    at.path.display(),
                    pose.time,
                    task.duration
                );
            }
            for (name, &value) in &pose.joints {
                names.q_index(at, &format!("guess.Poses[{i}]"), name)?;
                if !value.is_finite() {
                    return Err(at.invalid(
                        &format!("guess.Poses[{i}].joints.{name}"),
                        format!("{value} is not a number"),
                    ));
                }
            }
        }
    }
    Ok(())
}
