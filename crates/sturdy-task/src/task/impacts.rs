//! Plastic impacts at touch-downs ([`crate::schema::TouchDown`]), resolved to the knots where
//! the velocity jumps and the points that land there.

use super::checks::At;
use super::points::knots_of;
use crate::error::TaskError;
use crate::schema::{Scheme, Task, TouchDown, When};
use sturdy_contact::{ContactPoint, Schedule};

/// One knot with a plastic impact.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedImpact {
    /// The knot (≥ 1): the velocity arriving there is `v⁻`, the knot's own `v` is `v⁺`.
    pub knot: usize,
    /// The contacts that touch down at the knot (in stance there, not at the knot before).
    pub landing: Vec<usize>,
}

/// The knots of the task's impacts, in order (none for `Continuous`).
pub(super) fn resolve_impacts(
    task: &Task,
    contacts: &[ContactPoint],
    schedule: &Schedule,
    times: &[f64],
    at: &At,
) -> Result<Vec<ResolvedImpact>, TaskError> {
    let landing =
        |c: usize, k: usize| k > 0 && schedule.in_stance(c, k) && !schedule.in_stance(c, k - 1);
    if task.touch_down != TouchDown::Continuous && task.scheme == Scheme::HermiteSimpson {
        return Err(at.invalid(
            "touch_down",
            "impacts are not written for HermiteSimpson (its midpoints would need their own \
             velocity jumps): use ConstantAcceleration, Trapezoidal or SecondOrderTrapezoidal"
                .into(),
        ));
    }
    let mut out: Vec<ResolvedImpact> = Vec::new();
    let mut add = |k: usize, c: usize| match out.iter_mut().find(|i| i.knot == k) {
        Some(i) if !i.landing.contains(&c) => i.landing.push(c),
        Some(_) => {}
        None => out.push(ResolvedImpact {
            knot: k,
            landing: vec![c],
        }),
    };
    match &task.touch_down {
        TouchDown::Continuous => {}
        TouchDown::Impact => {
            for k in 1..times.len() {
                for c in (0..contacts.len()).filter(|&c| landing(c, k)) {
                    add(k, c);
                }
            }
            if out.is_empty() {
                return Err(at.invalid(
                    "touch_down",
                    "Impact: the schedule has no touch-down (no point in stance at a knot \
                     after one in swing)"
                        .into(),
                ));
            }
        }
        TouchDown::ImpactAt(list) => {
            for (i, impact) in list.iter().enumerate() {
                let place = format!("touch_down.ImpactAt[{i}]");
                let c = contacts
                    .iter()
                    .position(|p| p.name == impact.contact)
                    .ok_or_else(|| {
                        let names: Vec<String> = contacts.iter().map(|p| p.name.clone()).collect();
                        at.unknown(
                            &format!("{place}.contact"),
                            "contact",
                            &impact.contact,
                            &names,
                        )
                    })?;
                if !matches!(impact.at, When::Knot(_) | When::Time(_) | When::End) {
                    return Err(at.invalid(
                        &format!("{place}.at"),
                        format!("{:?}: one knot, Knot(k), Time(t) or End", impact.at),
                    ));
                }
                let k = knots_of(impact.at, times, &format!("{place}.at"), at)?[0];
                let why = if k == 0 {
                    Some("the first knot has no velocity before it".to_string())
                } else if !schedule.in_stance(c, k) {
                    Some(format!(
                        "{} is in swing at knot {k}: an impact needs contact",
                        impact.contact
                    ))
                } else if !landing(c, k) {
                    Some(format!(
                        "{} is in stance at knot {} already: it touches down at {}",
                        impact.contact,
                        k - 1,
                        touch_downs(schedule, c)
                    ))
                } else {
                    None
                };
                if let Some(why) = why {
                    return Err(at.invalid(
                        &format!("{place}.at"),
                        format!("{:?} (knot {k}): {why}", impact.at),
                    ));
                }
                add(k, c);
            }
        }
    }
    out.sort_by_key(|i| i.knot);
    Ok(out)
}

/// The knots where contact `c` touches down, for a message.
fn touch_downs(schedule: &Schedule, c: usize) -> String {
    let knots: Vec<String> = schedule
        .phases(c)
        .into_iter()
        .map(|(first, _)| first)
        .filter(|&k| k > 0)
        .map(|k| k.to_string())
        .collect();
    if knots.is_empty() {
        "no knot".into()
    } else {
        format!("knots {}", knots.join(", "))
    }
}
