//! Disturbance rejection (Section III-B, Eq 37): at an instance of disturbance (IoD), a push
//! on the CoM, and the rest of the trajectory re-planned from the IoD with its state and
//! torques fixed, with a robust or a non-robust rejection strategy; and the largest push in
//! a direction that the re-plan still handles, by bisection (Table I).

use crate::error::TaskError;
use crate::pipeline::{
    extract, robustness_metric, solve_nlp, solve_stage, warm_options, Outcome, StageReport,
};
use crate::schema::{Condition, Robustness};
use crate::task::{
    MaximisePush, PointCondition, Replan, ResolvedCondition, ResolvedPoint, ResolvedTask,
};
use crate::trajectory::{RobustKnots, Trajectory};
use serde::{Deserialize, Serialize};
use sturdy_nlp::Status;

/// How long the push lasts (the thesis does not say).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PushDuration {
    /// From the IoD to the end of the trajectory.
    Held,
    /// At the IoD knot only.
    Knot,
    /// Over this many knots from the IoD's (`Knots(1)` is `Knot`): a push of a given
    /// duration, as a closed-loop re-plan meets it.
    Knots(usize),
}

/// The rejection strategy: the re-plan's objective with or without the robustness term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Strategy {
    /// Eq 37 as stated: with the robustness term.
    Robust,
    /// Without it (Eq 9 from the IoD).
    NonRobust,
}

/// When the torques respond to a push.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Reaction {
    /// From the knot after the push's: the push knot's torques stay as planned (Eq 37g, the
    /// thesis's), so the push changes that knot's acceleration.
    #[default]
    NextKnot,
    /// At the push's knot already: its torques are free within their limits, as the SUF
    /// (Eq 30) assumes; a push within ρ then needs no change of the motion.
    AtPush,
}

/// A push on the CoM.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Push {
    /// The instance of disturbance (knot index of the reference trajectory).
    pub knot: usize,
    /// The force (N; x, z planar; x, y, z in 3D).
    pub force: Vec<f64>,
    /// How long it lasts.
    pub duration: PushDuration,
    /// When the torques respond to it.
    #[serde(default)]
    pub reaction: Reaction,
}

/// The task of re-planning `reference` from the push's knot on: knots `knot..N`, the state at
/// the first fixed to the reference's (Eq 37c) and its torques too (37g, unless the push's
/// reaction is [`Reaction::AtPush`]), the final
/// conditions as the task's (relative ones taken from the reference's first knot), the push
/// in the dynamics, and the robustness term kept or dropped by `strategy`.
pub fn replan_task(
    task: &ResolvedTask,
    reference: &Trajectory,
    push: &Push,
    strategy: Strategy,
) -> Result<ResolvedTask, TaskError> {
    let n = task.times.len();
    let k0 = push.knot;
    if k0 + 1 >= n {
        return Err(TaskError::Invalid {
            path: task.path.clone(),
            place: "disturbance".into(),
            message: format!(
                "the instance of disturbance (knot {k0}) must come before the last knot ({})",
                n - 1
            ),
        });
    }
    let nk = sturdy_robust::kappa_dim(&task.model);
    if push.force.len() != nk {
        return Err(TaskError::Invalid {
            path: task.path.clone(),
            place: "disturbance".into(),
            message: format!(
                "the push has {} components, the model's CoM force {nk}",
                push.force.len()
            ),
        });
    }
    if let Some(x) = push.force.iter().find(|x| !x.is_finite()) {
        return Err(TaskError::Invalid {
            path: task.path.clone(),
            place: "disturbance".into(),
            message: format!(
                "the push {:?} N has a component {x}: not a finite number",
                push.force
            ),
        });
    }
    let mut sub = task.clone();
    sub.times = task.times[k0..].to_vec();
    sub.task.duration = task.times[n - 1] - task.times[k0];
    sub.task.knots = n - k0;
    sub.task.time_steps = None;
    sub.schedule.stance = task
        .schedule
        .stance
        .iter()
        .map(|s| s[k0..].to_vec())
        .collect();
    // Eq 37c: the state at the IoD as planned.
    sub.task.initial.at_rest = false;
    sub.initial = (0..task.model.nq)
        .map(|i| ResolvedCondition {
            index: i,
            condition: Condition::Value(reference.q[k0][i]),
        })
        .collect();
    // v at the IoD: fixed through the bounds of the first knot (see `FirstKnot` in formulation/replan.rs).
    sub.final_ = task
        .final_
        .iter()
        .map(|c| ResolvedCondition {
            index: c.index,
            condition: match c.condition {
                Condition::Relative(d) => Condition::Value(reference.q[0][c.index] + d),
                other => other,
            },
        })
        .collect();
    sub.points = replan_points(task, reference, k0);
    // Impacts after the IoD, renumbered; one at the IoD is behind it (the first knot's v is
    // the reference's, after the impact).
    sub.impacts = task
        .impacts
        .iter()
        .filter(|i| i.knot > k0)
        .map(|i| crate::task::ResolvedImpact {
            knot: i.knot - k0,
            landing: i.landing.clone(),
        })
        .collect();
    // The first knot's velocities are the reference's (FirstKnot); a relative final one is
    // measured from the reference's first knot.
    sub.boundary_velocities[0].clear();
    for c in &mut sub.boundary_velocities[1] {
        if let Condition::Relative(d) = c.condition {
            c.condition = Condition::Value(reference.v[0][c.index] + d);
        }
    }
    // Periodicity ties the last knot to the first, which the re-plan does not have: its
    // position rows become final values from the reference's first knot (the velocity rows
    // are dropped).
    if let Some(p) = sub.periodic.take() {
        sub.final_
            .retain(|c| !p.q.iter().any(|r| r.last == c.index));
        sub.final_.extend(p.q.iter().map(|r| ResolvedCondition {
            index: r.last,
            condition: Condition::Value(r.sign * reference.q[0][r.first] + r.shift),
        }));
    }
    let zeros = vec![0.0; nk];
    sub.replan = Some(Replan {
        push: (0..n - k0)
            .map(|k| match (push.duration, k) {
                (PushDuration::Held, _) | (PushDuration::Knot, 0) => push.force.clone(),
                (PushDuration::Knots(m), k) if k < m => push.force.clone(),
                _ => zeros.clone(),
            })
            .collect(),
        first_torques: match push.reaction {
            Reaction::NextKnot => Some(reference.u[k0].clone()),
            Reaction::AtPush => None,
        },
        first_velocities: reference.v[k0].clone(),
        maximise: None,
    });
    match strategy {
        Strategy::NonRobust => sub.task.robustness = None,
        Strategy::Robust => {
            if sub.task.robustness.is_none() {
                sub.task.robustness = Some(Robustness::default());
            }
        }
    }
    Ok(sub)
}

/// The task-space terms of a re-plan from knot `k0`: their knots from `k0` on, renumbered; a
/// relative condition made absolute with the reference's value at its first knot.
fn replan_points(task: &ResolvedTask, reference: &Trajectory, k0: usize) -> Vec<ResolvedPoint> {
    let model = &task.model;
    let mut data = sturdy_dynamics::Data::<f64>::new(model);
    task.points
        .iter()
        .filter_map(|term| {
            let knots: Vec<usize> = term
                .knots
                .iter()
                .filter(|&&k| k >= k0)
                .map(|k| k - k0)
                .collect();
            if knots.is_empty() {
                return None;
            }
            let condition = term.condition.map(|c| match c {
                PointCondition::Relative(d) => {
                    let start = term.value(model, &mut data, &reference.q[0], &reference.v[0]);
                    PointCondition::Bounds(start + d, start + d)
                }
                bounds => bounds,
            });
            Some(ResolvedPoint {
                knots,
                condition,
                ..term.clone()
            })
        })
        .collect()
}

/// The reference trajectory from knot `k0` on (with its robustness variables, or the exact
/// metric's where it has none and the re-plan is robust).
fn guess_from(
    sub: &ResolvedTask,
    reference: &Trajectory,
    k0: usize,
) -> Result<Trajectory, TaskError> {
    let slice = |x: &[Vec<f64>]| x[k0..].to_vec();
    let mut g = Trajectory {
        t: reference.t[k0..].to_vec(),
        q: slice(&reference.q),
        v: slice(&reference.v),
        a: slice(&reference.a),
        u: slice(&reference.u),
        lambda: slice(&reference.lambda),
        midpoints: None,
        robust: None,
        correction: None,
        columns: reference
            .columns
            .iter()
            .map(|(name, c)| (name.clone(), c[k0..].to_vec()))
            .collect(),
    };
    if let Some(spec) = &sub.task.robustness {
        match &reference.robust {
            Some(r) => {
                g.robust = Some(RobustKnots {
                    kbar: slice(&r.kbar),
                    rho: r.rho[k0..].to_vec(),
                    slack: r.slack[k0..].to_vec(),
                })
            }
            None => {
                let m = robustness_metric(sub, &g)?;
                sub.metric.0.warm_start(&mut g, &m, spec);
            }
        }
    }
    Ok(g)
}

/// A re-plan's outcome.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Rejection {
    /// The push.
    pub push: Push,
    /// The strategy.
    pub strategy: Strategy,
    /// The solve.
    pub stage: StageReport,
    /// The exact robustness measure per knot of the re-planned trajectory (from the IoD on).
    pub rho: Vec<f64>,
    /// The re-planned trajectory's knot times.
    pub t: Vec<f64>,
}

impl Rejection {
    /// Whether the re-plan found a trajectory.
    pub fn rejected(&self) -> bool {
        matches!(self.stage.status, Status::Optimal | Status::Acceptable)
    }
}

/// A re-plan: the task it solved (knots from the IoD), its outcome (a result file can be
/// written from the two), and the summary.
#[derive(Clone, Debug)]
pub struct Replanned {
    /// The re-plan's task.
    pub task: ResolvedTask,
    /// Its solve, with the exact metric of the re-planned trajectory.
    pub outcome: Outcome,
    /// The summary.
    pub rejection: Rejection,
}

/// Re-plans `reference` after `push` (Eq 37), warm-started from the reference.
pub fn reject(
    task: &ResolvedTask,
    reference: &Trajectory,
    push: &Push,
    strategy: Strategy,
) -> Result<Replanned, TaskError> {
    let sub = replan_task(task, reference, push, strategy)?;
    let guess = guess_from(&sub, reference, push.knot)?;
    let options = warm_options(&sub, sub.task.robustness.as_ref());
    let (status, trajectory, stage) = solve_stage(&sub, &guess, "replan", &options);
    let mut rejection = Rejection {
        push: push.clone(),
        strategy,
        stage: stage.clone(),
        rho: Vec::new(),
        t: sub.times.clone(),
    };
    // The metric of a failed re-plan's last iterate (which may violate the dynamics) is only
    // informative, and its cone programs may fail there: that must not end a bisection.
    let metric = match robustness_metric(&sub, &trajectory) {
        Ok(metric) => Some(metric),
        Err(e) if !rejection.rejected() => {
            log::warn!("no metric for the failed re-plan's last iterate: {e}");
            None
        }
        Err(e) => return Err(e),
    };
    rejection.rho = metric.iter().flat_map(|m| m.value.clone()).collect();
    Ok(Replanned {
        task: sub,
        outcome: Outcome {
            status,
            trajectory,
            stages: vec![stage],
            metric,
        },
        rejection,
    })
}

/// One step of a bisection.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BisectionStep {
    /// Push magnitude (N).
    pub magnitude: f64,
    /// Solver status of the re-plan.
    pub status: Status,
    /// Its iterations.
    pub iterations: usize,
    /// For a re-plan that did not converge: the feasibility re-solve ([`feasibility_replan`])
    /// from the motion of the largest push handled so far (before one, from the re-plan's last
    /// iterate), when one was run.
    #[serde(default)]
    pub feasibility: Option<FeasibilityCheck>,
    /// When that re-solve ended neither verified nor `LocallyInfeasible` (an iteration limit,
    /// say) and started from another push's motion: a second re-solve, from the failed
    /// re-plan's last iterate.
    #[serde(default)]
    pub retry: Option<FeasibilityCheck>,
    /// Whether the push was handled: the re-plan converged, or a re-plan that does not (its
    /// last iterate, or the feasibility re-solve's) passes the f64 verifier to
    /// [`VERIFIED_TOLERANCE`].
    #[serde(default)]
    pub handled: bool,
}

/// What a feasibility re-solve found ([`feasibility_replan`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FeasibilityCheck {
    /// Solver status of the re-solve.
    pub status: Status,
    /// Its iterations.
    pub iterations: usize,
    /// Whether its last iterate passes the f64 verifier (push included) to
    /// [`VERIFIED_TOLERANCE`]: a re-plan that handles the push, if not an optimal one.
    pub verified: bool,
    /// The verifier's largest dynamics residual at that iterate (N or N m).
    pub residual: f64,
}

/// The tolerance of the f64 verifier (dynamics residual, defects, stance, friction, limits,
/// conditions; the stance drift too) by which a re-plan that did not converge still counts as
/// handling its push: the tasks' own end-to-end tests use the same 1e-6.
pub const VERIFIED_TOLERANCE: f64 = 1e-6;

/// A failed re-plan's second chance: the non-robust re-plan of `push` with its objective
/// scaled by 1e-6 ([`ResolvedTask::objective_scale`]) (the objective then only picks among feasible motions, and keeps the
/// reduced Hessian positive definite in the torques and forces), started from `start`, a
/// re-plan trajectory from the same knot (the bisection passes the motion of its largest
/// handled push: the nearest feasible one it knows; else the failed re-plan's last iterate). A
/// verified re-solve shows that the push is feasible and the failure was the optimiser's; a
/// `LocallyInfeasible` one is a second infeasibility verdict, from another start.
pub fn feasibility_replan(
    task: &ResolvedTask,
    reference: &Trajectory,
    push: &Push,
    start: &Trajectory,
) -> Result<(FeasibilityCheck, Trajectory), TaskError> {
    let mut sub = replan_task(task, reference, push, Strategy::NonRobust)?;
    sub.objective_scale = 1e-6;
    let options = warm_options(&sub, None);
    // A robust re-plan's trajectory carries its K̄, ρ and slack, which this re-plan has not.
    let mut start = start.clone();
    start.robust = None;
    let (_, trajectory, stage) = solve_stage(&sub, &start, "feasibility", &options);
    let check = crate::verify(&sub, &trajectory);
    log::info!(
        "feasibility re-solve: {} after {} iterations; {}",
        stage.status,
        stage.iterations,
        check.summary()
    );
    Ok((
        FeasibilityCheck {
            status: stage.status,
            iterations: stage.iterations,
            verified: check.holds(VERIFIED_TOLERANCE, VERIFIED_TOLERANCE),
            residual: check.dynamics,
        },
        trajectory,
    ))
}

/// The largest push as one NLP: the re-plan with the push's magnitude `α` a variable and
/// `−w α` added to its objective, started from the bisection's largest handled push.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PushNlp {
    /// Solver status. At `Optimal`, `magnitude` is a local maximum of the push the re-plan
    /// handles (up to where the rest of the objective's slope in α reaches `weight`).
    pub status: Status,
    /// The push magnitude at the last iterate (N).
    pub magnitude: f64,
    /// The magnitude of the start's push (N): the largest push whose re-plan converged.
    #[serde(default)]
    pub start: f64,
    /// The weight `w` (per N).
    pub weight: f64,
    /// Iterations.
    pub iterations: usize,
    /// The last iterate's constraint violation.
    pub constraint_violation: f64,
    /// The re-plan at the last iterate, as a re-plan of a push of `magnitude` N (its task and
    /// trajectory: for [`crate::verify()`] and for writing results).
    #[serde(skip)]
    pub replan: Option<(ResolvedTask, Trajectory)>,
}

/// The largest push.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LargestPush {
    /// The largest magnitude that was handled (N): its re-plan converged, or a verified
    /// motion was found for it (see [`BisectionStep::handled`]).
    pub rejected: f64,
    /// The smallest that was not (N).
    pub failed: f64,
    /// Whether the failure bracketing the result is an infeasibility verdict: its feasibility
    /// re-solve ended `LocallyInfeasible` (rather than at an iteration cap or another solver
    /// failure). A local method's verdict, not a proof.
    pub failure_is_infeasibility: bool,
    /// Every step, in order.
    pub steps: Vec<BisectionStep>,
    /// The cross-check: the largest push as one NLP ([`largest_push_nlp`]), from the
    /// largest handled push; None when no push was handled.
    pub nlp: Option<PushNlp>,
}

/// The largest multiple of `unit` (a push whose force is a unit direction) that the re-plan
/// still handles, by bisection between 0 and a magnitude that fails (found by doubling from
/// `start`), to a relative width of `tolerance`.
#[allow(clippy::too_many_arguments)]
pub fn largest_push(
    task: &ResolvedTask,
    reference: &Trajectory,
    unit: &Push,
    strategy: Strategy,
    start: f64,
    tolerance: f64,
) -> Result<LargestPush, TaskError> {
    let mut steps = Vec::new();
    // The re-plan of the largest push that converged so far (the NLP's start), and the motion
    // of the largest push handled so far (a feasibility re-solve's start).
    let mut best: Option<Replanned> = None;
    let mut nearest: Option<Trajectory> = None;
    let mut attempt = |magnitude: f64| -> Result<(bool, bool), TaskError> {
        let push = Push {
            force: unit.force.iter().map(|d| d * magnitude).collect(),
            ..unit.clone()
        };
        let replanned = reject(task, reference, &push, strategy)?;
        let r = replanned.rejection.clone();
        log::info!(
            "push {magnitude:.1} N: {} after {} iterations",
            r.stage.status,
            r.stage.iterations
        );
        // A re-plan that did not converge still handles the push if a verified motion exists:
        // its own last iterate, or that of a feasibility re-solve from the largest handled
        // push's motion (or, before one, from the failed last iterate).
        let (mut feasibility, mut retry) = (None, None);
        let own_verified = r.rejected()
            || crate::verify(&replanned.task, &replanned.outcome.trajectory)
                .holds(VERIFIED_TOLERANCE, VERIFIED_TOLERANCE);
        let mut handled = own_verified;
        if own_verified {
            nearest = Some(replanned.outcome.trajectory.clone());
        } else {
            let start = nearest.as_ref().unwrap_or(&replanned.outcome.trajectory);
            let (check, motion) = feasibility_replan(task, reference, &push, start)?;
            handled = check.verified;
            let undecided = !check.verified && check.status != Status::LocallyInfeasible;
            let mut found = check.verified.then_some(motion);
            if undecided && nearest.is_some() {
                let (check, motion) =
                    feasibility_replan(task, reference, &push, &replanned.outcome.trajectory)?;
                handled = check.verified;
                found = check.verified.then_some(motion);
                retry = Some(check);
            }
            if let Some(motion) = found {
                nearest = Some(motion);
            }
            feasibility = Some(check);
        }
        // Each success is larger than the ones before it (doubling, then bisecting above `lo`).
        if r.rejected() {
            best = Some(replanned);
        }
        // An infeasibility verdict: the (last) feasibility re-solve, too, found no feasible
        // motion.
        let verdict = !handled
            && retry
                .as_ref()
                .or(feasibility.as_ref())
                .is_some_and(|f| f.status == Status::LocallyInfeasible);
        steps.push(BisectionStep {
            magnitude,
            status: r.stage.status,
            iterations: r.stage.iterations,
            feasibility,
            retry,
            handled,
        });
        Ok((handled, verdict))
    };
    let (mut lo, mut hi) = (0.0, start);
    let mut infeasible = false;
    for _ in 0..12 {
        let (ok, verdict) = attempt(hi)?;
        if !ok {
            infeasible = verdict;
            break;
        }
        lo = hi;
        hi *= 2.0;
    }
    while hi - lo > tolerance * hi {
        let mid = 0.5 * (lo + hi);
        let (ok, verdict) = attempt(mid)?;
        if ok {
            lo = mid;
        } else {
            hi = mid;
            infeasible = verdict;
        }
    }
    let nlp = match &best {
        Some(start) => Some(largest_push_nlp(task, reference, start)?),
        None => None,
    };
    Ok(LargestPush {
        rejected: lo,
        failed: hi,
        failure_is_infeasibility: infeasible,
        steps,
        nlp,
    })
}

/// The largest push in the direction of `start`'s push, at its knot and for its duration, as
/// one NLP: the re-plan of Eq 37 with the magnitude `α` a variable, maximised, started from
/// `start` (a re-plan that succeeded; `--find-max` passes the bisection's largest). The
/// objective is the re-plan's plus `−w α`, with `w` such that `w α` is 1e4 times `start`'s
/// objective at its magnitude: the rest of the objective only picks among the motions that
/// handle the largest push, unless its slope in α reaches `w` first. Where it ends `Optimal`,
/// its `α` is a local maximum, and a bisection failure below it was the solver's, not an
/// infeasibility.
pub fn largest_push_nlp(
    task: &ResolvedTask,
    reference: &Trajectory,
    start: &Replanned,
) -> Result<PushNlp, TaskError> {
    let push = &start.rejection.push;
    let magnitude = push.force.iter().map(|x| x * x).sum::<f64>().sqrt();
    if magnitude <= 0.0 {
        return Err(TaskError::Invalid {
            path: task.path.clone(),
            place: "disturbance".into(),
            message: "the largest push as one NLP needs a start with a non-zero push".into(),
        });
    }
    let unit = Push {
        force: push.force.iter().map(|x| x / magnitude).collect(),
        ..push.clone()
    };
    let mut sub = replan_task(task, reference, &unit, start.rejection.strategy)?;
    let weight = 1e4 * start.rejection.stage.objective.abs().max(1.0) / magnitude;
    let start_magnitude = magnitude;
    if let Some(r) = sub.replan.as_mut() {
        r.maximise = Some(MaximisePush {
            weight,
            start: magnitude,
        });
    }
    let options = warm_options(&sub, sub.task.robustness.as_ref());
    let (nlp, blocks, sol, stage) =
        solve_nlp(&sub, &start.outcome.trajectory, "largest_push", &options);
    let magnitude = blocks
        .push_magnitude
        .map(|b| sol.x[nlp.layout().range(0, b)][0])
        .unwrap_or(f64::NAN);
    let trajectory = extract(&nlp, &blocks, &sol.x, &sub);
    let mut at_magnitude = sub;
    if let Some(r) = at_magnitude.replan.as_mut() {
        r.maximise = None;
        r.push
            .iter_mut()
            .for_each(|p| p.iter_mut().for_each(|x| *x *= magnitude));
    }
    log::info!(
        "largest push as one NLP: {} after {} iterations, {magnitude:.1} N",
        stage.status,
        stage.iterations
    );
    Ok(PushNlp {
        status: stage.status,
        magnitude,
        start: start_magnitude,
        weight,
        iterations: stage.iterations,
        constraint_violation: stage.constraint_violation,
        replan: Some((at_magnitude, trajectory)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The push in the re-plan's dynamics knot by knot: the force over the knots its duration
    /// covers, zero after.
    #[test]
    fn a_push_acts_over_the_knots_its_duration_covers() {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../tasks/stand_shift.ron");
        let task = crate::load_task(&path).unwrap();
        let reference = crate::trajectory::initial_guess(&task).unwrap();
        let rows = |duration| {
            let push = Push {
                knot: 40,
                force: vec![50.0, -10.0],
                duration,
                reaction: Reaction::NextKnot,
            };
            let sub = replan_task(&task, &reference, &push, Strategy::NonRobust).unwrap();
            let rows = sub.replan.unwrap().push;
            assert!(rows.iter().all(|f| *f == push.force || *f == [0.0, 0.0]));
            rows.iter().map(|f| *f == push.force).collect::<Vec<bool>>()
        };
        let n = task.times.len() - 40;
        assert_eq!(rows(PushDuration::Held), vec![true; n]);
        let once: Vec<bool> = (0..n).map(|k| k == 0).collect();
        assert_eq!(rows(PushDuration::Knot), once);
        assert_eq!(rows(PushDuration::Knots(1)), once);
        let three: Vec<bool> = (0..n).map(|k| k < 3).collect();
        assert_eq!(rows(PushDuration::Knots(3)), three);
        // Longer than the rest of the motion: held to the end.
        assert_eq!(rows(PushDuration::Knots(1000)), vec![true; n]);
    }
}
