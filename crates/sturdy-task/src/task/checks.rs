//! The checks and resolutions of [`resolve_model`](super::resolve_model): numbers, knot
//! times, contacts, schedule, limits, conditions, the guess.

use super::load::MAX_KNOTS;
use super::ResolvedCondition;
use crate::error::{closest, TaskError};
use crate::schema::{Condition, Conditions, ContactRows, ScheduleSpec, Scheme, Task};
use std::path::Path;
use sturdy_contact::{ContactPoint, Schedule, StanceInterval};
use sturdy_model::Model;

/// Where a task's errors are reported.
pub(super) struct At<'a> {
    pub(super) path: &'a Path,
}

impl At<'_> {
    pub(super) fn invalid(&self, place: &str, message: String) -> TaskError {
        TaskError::Invalid {
            path: self.path.to_path_buf(),
            place: place.to_string(),
            message,
        }
    }

    /// `name` is not among `valid`: the error names the closest valid ones.
    pub(super) fn unknown(
        &self,
        place: &str,
        what: &'static str,
        name: &str,
        valid: &[String],
    ) -> TaskError {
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
pub(super) struct Names {
    /// Coordinates (q).
    pub(super) q: Vec<String>,
    /// Velocities (v).
    pub(super) v: Vec<String>,
    /// Actuated velocities (u).
    pub(super) u: Vec<String>,
    /// Frames.
    pub(super) frames: Vec<String>,
}

impl Names {
    pub(super) fn of(model: &Model) -> Names {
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
    pub(super) fn q_index(&self, at: &At, place: &str, name: &str) -> Result<usize, TaskError> {
        self.q
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| at.unknown(place, "joint coordinate", name, &self.q))
    }
}

/// The task's name, which names its default output folder `results/<name>`: one plain folder
/// name, so that no name writes outside `results/`.
pub(super) fn check_name(name: &str, at: &At) -> Result<(), TaskError> {
    let plain = !name.is_empty()
        && name != "."
        && name != ".."
        && name.len() <= 200
        && !name
            .chars()
            .any(|c| c == '/' || c == '\\' || c.is_control());
    if plain {
        Ok(())
    } else {
        Err(at.invalid(
            "name",
            format!(
                "{name:?}: the name of the output folder results/<name>, so one folder name \
                 (no /, \\, control characters, not . or ..; at most 200 bytes)"
            ),
        ))
    }
}

/// The numbers of the task that need no model: knots, solver options, weights, duration,
/// friction, swing heights, and the scheme's contact rows.
pub(super) fn check_numbers(task: &Task, at: &At) -> Result<(), TaskError> {
    check_name(&task.name, at)?;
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
pub(super) fn knot_times(task: &Task, at: &At) -> Result<Vec<f64>, TaskError> {
    Ok(match &task.time_steps {
        None => (0..task.knots)
            .map(|k| task.duration * k as f64 / (task.knots - 1) as f64)
            .collect(),
        Some(phases) => {
            // Summed without overflow: a typo of 2^64 − 1 intervals must not wrap around.
            let intervals = phases
                .iter()
                .try_fold(0usize, |n, p| n.checked_add(p.intervals))
                .filter(|&n| n < MAX_KNOTS)
                .ok_or_else(|| {
                    at.invalid(
                        "time_steps",
                        format!("more than {MAX_KNOTS} intervals in all"),
                    )
                })?;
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
pub(super) fn resolve_contacts(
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
pub(super) fn resolve_schedule(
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
pub(super) struct Limits {
    pub(super) q_lower: Vec<f64>,
    pub(super) q_upper: Vec<f64>,
    pub(super) v_limit: Vec<f64>,
    pub(super) u_limit: Vec<f64>,
}

pub(super) fn resolve_limits(
    task: &Task,
    model: &Model,
    names: &Names,
    at: &At,
) -> Result<Limits, TaskError> {
    let actuated = model.actuated_dofs();
    let (mut q_lower, mut q_upper) = (
        vec![f64::NEG_INFINITY; model.nq],
        vec![f64::INFINITY; model.nq],
    );
    let mut v_limit = vec![f64::INFINITY; model.nv];
    let mut u_limit = vec![0.0; actuated.len()];
    for j in model.joints.iter().filter(|j| j.follows.is_none()) {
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
    // A joint that follows another (`q = multiplier · q_followed + offset`) narrows the
    // followed coordinate to what keeps it within its own range.
    for j in &model.joints {
        let Some(f) = j.follows.filter(|f| f.multiplier != 0.0) else {
            continue;
        };
        let ends = (
            (j.lower[0] - f.offset) / f.multiplier,
            (j.upper[0] - f.offset) / f.multiplier,
        );
        let (lo, up) = if f.multiplier > 0.0 {
            ends
        } else {
            (ends.1, ends.0)
        };
        let i = j.idx_q;
        q_lower[i] = q_lower[i].max(lo);
        q_upper[i] = q_upper[i].min(up);
        if !(q_lower[i] <= q_upper[i]) {
            return Err(at.invalid(
                "robot",
                format!(
                    "joint {} follows {} (x {} + {}): their ranges leave it no position",
                    j.name, model.joints[f.joint].name, f.multiplier, f.offset
                ),
            ));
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
        if !(lim.is_finite() && lim >= 0.0) {
            return Err(at.invalid(
                "bounds.torque",
                format!("{name}: {lim} must be a finite, non-negative number"),
            ));
        }
        u_limit[i] = lim;
    }
    let scale = task.bounds.torque_scale;
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(at.invalid(
            "bounds.torque_scale",
            format!("{scale} must be a finite, non-negative number"),
        ));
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
pub(super) fn resolve_conditions(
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

/// The velocity conditions of `c` (`index` in v): names, numbers, within the velocity limits,
/// and not beside `at_rest`.
pub(super) fn resolve_velocities(
    c: &Conditions,
    place: &str,
    last: bool,
    names: &Names,
    limits: &Limits,
    at: &At,
) -> Result<Vec<ResolvedCondition>, TaskError> {
    if c.at_rest && !c.velocities.is_empty() {
        return Err(at.invalid(
            &format!("{place}.velocities"),
            "at_rest already sets every velocity to 0".into(),
        ));
    }
    let mut out = Vec::new();
    for (name, &condition) in &c.velocities {
        let place = format!("{place}.velocities.{name}");
        let index = names
            .v
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| at.unknown(&place, "velocity coordinate", name, &names.v))?;
        let bad = |why: String| Err(at.invalid(&place, format!("{condition:?}: {why}")));
        let limit = limits.v_limit[index];
        match condition {
            Condition::Relative(_) if !last => {
                return bad("relative to the first knot: use it in `final`".into())
            }
            Condition::Value(x) | Condition::Relative(x) if !x.is_finite() => {
                return bad("not a finite number".into())
            }
            Condition::Range(lo, up) if !(lo <= up) => {
                return bad("the bounds must be numbers, the lower first".into())
            }
            Condition::Value(x) if x.abs() > limit => {
                return bad(format!("beyond the velocity limit {limit}"))
            }
            _ => {}
        }
        out.push(ResolvedCondition { index, condition });
    }
    Ok(out)
}

/// The guess's key poses: names and numbers (a time outside the task only warns).
pub(super) fn check_guess(task: &Task, names: &Names, at: &At) -> Result<(), TaskError> {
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
