//! Task-space terms ([`crate::schema::PointTerm`]): resolved against the model and the knots,
//! and evaluated generically over the scalar (traced into the NLP, in f64 by the checker).

use super::checks::{At, Names};
use crate::error::TaskError;
use crate::schema::{Condition, Point, PointQuantity, PointTerm, Task, When, WorldAxis};
use sturdy_contact::{contact_positions, contact_velocities, ContactPoint};
use sturdy_dynamics::{center_of_mass, center_of_mass_velocity, frame_placement, Data};
use sturdy_model::Model;
use sturdy_spatial::Real;

/// A task-space term, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedPoint {
    /// A label for names and messages: `points[i]` with what it measures.
    pub label: String,
    /// The frame's point (`None`: the centre of mass).
    pub point: Option<ContactPoint>,
    /// What is measured.
    pub quantity: PointQuantity,
    /// The world axis (0, 1, 2) of a position or velocity.
    pub axis: usize,
    /// The knots.
    pub knots: Vec<usize>,
    /// The bounds on the value at those knots (a tilt's on its cosine), or the change from
    /// the first knot's value.
    pub condition: Option<PointCondition>,
    /// `(target, weight)` of the cost (a tilt's target a cosine).
    pub cost: Option<(f64, f64)>,
}

/// The condition of a [`ResolvedPoint`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PointCondition {
    /// `lower <= value <= upper`.
    Bounds(f64, f64),
    /// `value(k) − value(0) = d`.
    Relative(f64),
}

impl ResolvedPoint {
    /// Whether the value needs the velocities.
    pub fn uses_velocity(&self) -> bool {
        self.quantity == PointQuantity::Velocity
    }

    /// The value at `(q, v)` (`v` unused unless [`ResolvedPoint::uses_velocity`]): a world
    /// component of the point's position or velocity, or the cosine of the frame's tilt.
    pub fn value<T: Real>(&self, model: &Model, data: &mut Data<T>, q: &[T], v: &[T]) -> T {
        let i = self.axis;
        match (&self.point, self.quantity) {
            (None, PointQuantity::Position) => center_of_mass(model, data, q).0[i],
            (None, _) => center_of_mass_velocity(model, data, q, v).0[i],
            (Some(p), PointQuantity::Position) => {
                contact_positions(model, data, std::slice::from_ref(p), q)[0].0[i]
            }
            (Some(p), PointQuantity::Velocity) => {
                contact_velocities(model, data, std::slice::from_ref(p), q, v)[0].0[i]
            }
            (Some(p), PointQuantity::Tilt) => {
                sturdy_dynamics::frames_forward_kinematics(model, data, q);
                frame_placement(model, data, p.frame).rot.0[2][2]
            }
        }
    }
}

/// Resolves the task's `points`: names against the model (the closest on a typo), axes
/// against quantities, times against the knots, numbers against their domains.
pub(super) fn resolve_points(
    task: &Task,
    model: &Model,
    names: &Names,
    times: &[f64],
    at: &At,
) -> Result<Vec<ResolvedPoint>, TaskError> {
    task.points
        .iter()
        .enumerate()
        .map(|(i, term)| resolve_point(i, term, model, names, times, at))
        .collect()
}

fn resolve_point(
    i: usize,
    term: &PointTerm,
    model: &Model,
    names: &Names,
    times: &[f64],
    at: &At,
) -> Result<ResolvedPoint, TaskError> {
    let place = |field: &str| format!("points[{i}].{field}");
    if let Some(x) = term.offset.iter().find(|x| !x.is_finite()) {
        return Err(at.invalid(&place("offset"), format!("{x} is not a number")));
    }
    let point = match &term.point {
        Point::Com => {
            if term.offset != [0.0; 3] {
                return Err(at.invalid(&place("offset"), "the CoM has no offset".into()));
            }
            None
        }
        Point::Frame(name) => {
            let frame = model
                .frame_index(name)
                .ok_or_else(|| at.unknown(&place("point"), "frame", name, &names.frames))?;
            Some(ContactPoint {
                name: name.clone(),
                frame,
                offset: term.offset,
            })
        }
    };
    let tilt = term.quantity == PointQuantity::Tilt;
    let axis = match (term.axis, tilt) {
        (Some(_), true) => {
            return Err(at.invalid(&place("axis"), "a tilt has no axis".into()));
        }
        (None, false) => {
            return Err(at.invalid(
                &place("axis"),
                "a position or velocity needs X, Y or Z".into(),
            ));
        }
        (None, true) if point.is_none() => {
            return Err(at.invalid(
                &place("quantity"),
                "the CoM has no tilt: name a frame".into(),
            ));
        }
        (None, true) => 2,
        (Some(a), false) => match a {
            WorldAxis::X => 0,
            WorldAxis::Y => 1,
            WorldAxis::Z => 2,
        },
    };
    let knots = knots_of(term.at, times, &place("at"), at)?;
    let condition = term
        .condition
        .map(|c| condition_of(c, tilt, &knots, &place("condition"), at))
        .transpose()?;
    let cost = term
        .cost
        .map(|c| {
            if !(c.target.is_finite() && c.weight.is_finite() && c.weight >= 0.0) {
                return Err(at.invalid(
                    &place("cost"),
                    format!(
                        "target {} and weight {} (>= 0) must be numbers",
                        c.target, c.weight
                    ),
                ));
            }
            Ok((if tilt { c.target.cos() } else { c.target }, c.weight))
        })
        .transpose()?;
    if condition.is_none() && cost.is_none() {
        return Err(at.invalid(
            &place("condition"),
            "a term needs a condition, a cost or both".into(),
        ));
    }
    let what = match term.quantity {
        PointQuantity::Position => "position",
        PointQuantity::Velocity => "velocity",
        PointQuantity::Tilt => "tilt",
    };
    let of = point.as_ref().map_or("com".to_string(), |p| p.name.clone());
    let axis_name = if tilt { "" } else { [".x", ".y", ".z"][axis] };
    Ok(ResolvedPoint {
        label: format!("points[{i}].{of}.{what}{axis_name}"),
        point,
        quantity: term.quantity,
        axis,
        knots,
        condition,
        cost,
    })
}

/// The knots `when` names.
pub(super) fn knots_of(
    when: When,
    times: &[f64],
    place: &str,
    at: &At,
) -> Result<Vec<usize>, TaskError> {
    let n = times.len();
    let end = times[n - 1];
    let knots: Vec<usize> = match when {
        When::Start => vec![0],
        When::End => vec![n - 1],
        When::All => (0..n).collect(),
        When::Knot(k) if k < n => vec![k],
        When::Knot(k) => {
            return Err(at.invalid(
                place,
                format!("Knot({k}): the task has knots 0 to {}", n - 1),
            ))
        }
        When::Time(t) if (0.0..=end).contains(&t) => {
            let nearest = (0..n)
                .min_by(|&a, &b| (times[a] - t).abs().total_cmp(&(times[b] - t).abs()))
                .unwrap_or(0);
            vec![nearest]
        }
        When::Between(t0, t1) if t0 <= t1 => (0..n)
            .filter(|&k| t0 - 1e-12 <= times[k] && times[k] <= t1 + 1e-12)
            .collect(),
        other => {
            return Err(at.invalid(
                place,
                format!(
                    "{other:?}: times within the task's 0-{end} s, the first before the second"
                ),
            ))
        }
    };
    if knots.is_empty() {
        return Err(at.invalid(place, format!("{when:?} holds no knot")));
    }
    Ok(knots)
}

/// A tilt's condition is in radians, its bounds on the cosine.
fn condition_of(
    c: Condition,
    tilt: bool,
    knots: &[usize],
    place: &str,
    at: &At,
) -> Result<PointCondition, TaskError> {
    let bad = |why: &str| Err(at.invalid(place, format!("{c:?}: {why}")));
    match c {
        Condition::Value(x) | Condition::Relative(x) if !x.is_finite() => bad("not a number"),
        Condition::Range(lo, up) if lo.is_nan() || up.is_nan() || lo > up => {
            bad("the bounds must be numbers, the lower first")
        }
        Condition::Relative(_) if tilt => bad("a tilt is bounded, not relative"),
        Condition::Relative(_) if knots.contains(&0) => {
            bad("Relative(..) is measured from the first knot, so it cannot hold there")
        }
        Condition::Relative(d) => Ok(PointCondition::Relative(d)),
        Condition::Value(x) if tilt && !(0.0..=std::f64::consts::PI).contains(&x) => {
            bad("a tilt lies in [0, π]")
        }
        Condition::Range(lo, up) if tilt && (lo < 0.0 || up > std::f64::consts::PI) => {
            bad("a tilt lies in [0, π]")
        }
        Condition::Value(x) if tilt => Ok(PointCondition::Bounds(x.cos(), x.cos())),
        Condition::Range(lo, up) if tilt => Ok(PointCondition::Bounds(up.cos(), lo.cos())),
        Condition::Value(x) => Ok(PointCondition::Bounds(x, x)),
        Condition::Range(lo, up) => Ok(PointCondition::Bounds(lo, up)),
    }
}
