//! Which contact rows a task states: per body and knot, the heights and holds that pin its
//! stance points without redundant rows, the stance velocities of the stabilised rows, and the
//! final rows that the others imply.

use crate::schema::{Condition, ContactRows, Scheme};
use crate::task::ResolvedTask;
use sturdy_dynamics::Data;

/// The components (contact, world axis) that pin a rigid body's points `on` (in task order)
/// without redundancy ([`select_contact_rows`]): planar, the heights of the first two and the x
/// of the first; in 3D, the heights of the first three, the x and y of the first and, for a
/// second point, the horizontal component across the line between the two.
pub(super) fn body_components(task: &ResolvedTask, on: &[usize]) -> Vec<(usize, usize)> {
    let Some(&first) = on.first() else {
        return Vec::new();
    };
    let planar = task.force_dim() == 2;
    let mut out: Vec<(usize, usize)> = on
        .iter()
        .take(if planar { 2 } else { 3 })
        .map(|&c| (c, 2))
        .collect();
    out.push((first, 0));
    if !planar {
        out.push((first, 1));
        if let Some(&second) = on.get(1) {
            let local = |c: usize| task.contacts[c].on_body(&task.model).1;
            let (a, b) = (local(first), local(second));
            let d = [b.x() - a.x(), b.y() - a.y()];
            out.push((second, if d[0].abs() >= d[1].abs() { 1 } else { 0 }));
        }
    }
    out
}

/// Which contact rows [`contact_terms`] imposes: the knots where each point's height is
/// pinned, the held (contact, axes) with their intervals' first knots, and the (contact, world
/// axis) components of the stance points' velocities per knot.
pub(crate) struct ContactSelection {
    pub(super) height_knots: Vec<Vec<usize>>,
    pub(super) holds: std::collections::BTreeMap<(usize, Vec<usize>), Vec<usize>>,
    pub(super) velocity: Vec<Vec<(usize, usize)>>,
}

/// The contact kinematics rows, without the redundant ones: several stance points on one rigid
/// body (a heel and a toe on a foot) would otherwise give linearly dependent rows (the toe's
/// height and hold follow from the heel's and the foot's pitch), which make the constraint
/// Jacobian rank-deficient. Per body and knot, with the body's stance points in task order:
/// planar, the heights of the first two and the x of the first are constrained; in 3D, the
/// heights of the first three, the x and y of the first and, for a second point, the horizontal
/// component across the line between the two (taken in the body frame: feet are assumed to
/// keep their yaw within 45° of the model's). Every stance point is still checked in full by the
/// verifier. The same components, at every stance knot, are the ones whose velocities
/// [`ContactRows::Stabilized`] sets to zero.
pub(super) fn select_contact_rows(task: &ResolvedTask) -> ContactSelection {
    let model = &task.model;
    let n = task.times.len();
    let nc = task.contacts.len();
    let planar = task.force_dim() == 2;
    let body_of: Vec<Option<usize>> = task.contacts.iter().map(|p| p.on_body(model).0).collect();
    let local: Vec<[f64; 3]> = task
        .contacts
        .iter()
        .map(|p| {
            let l = p.on_body(model).1;
            [l.x(), l.y(), l.z()]
        })
        .collect();
    let stance = |c: usize, k: usize| task.schedule.in_stance(c, k);
    // The bodies that carry contact points, in task order.
    let mut bodies: Vec<Option<usize>> = Vec::new();
    for &b in &body_of {
        if !bodies.contains(&b) {
            bodies.push(b);
        }
    }
    // The horizontal axes of a body's first and second stance points.
    let axes_of = |first: usize, second: Option<usize>| -> Vec<(usize, usize)> {
        if planar {
            return vec![(first, 0)];
        }
        let mut out = vec![(first, 0), (first, 1)];
        if let Some(second) = second {
            let d = [
                local[second][0] - local[first][0],
                local[second][1] - local[first][1],
            ];
            out.push((second, if d[0].abs() >= d[1].abs() { 1 } else { 0 }));
        }
        out
    };
    // Knots at which each contact's height is pinned to 0, (contact, world axes) holds, and
    // the components whose velocities are those of the body at each knot.
    let mut height_knots: Vec<Vec<usize>> = vec![Vec::new(); nc];
    let mut holds: std::collections::BTreeMap<(usize, Vec<usize>), Vec<usize>> = Default::default();
    let mut velocity: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for k in 0..n {
        for &body in &bodies {
            let on: Vec<usize> = (0..nc)
                .filter(|&c| body_of[c] == body && stance(c, k))
                .collect();
            let max_heights = if planar { 2 } else { 3 };
            for &c in on.iter().take(max_heights) {
                height_knots[c].push(k);
            }
            velocity[k].extend(body_components(task, &on));
            if k + 1 < n {
                let held: Vec<usize> = on.iter().copied().filter(|&c| stance(c, k + 1)).collect();
                if let Some(&first) = held.first() {
                    for (c, axis) in axes_of(first, held.get(1).copied()) {
                        let axes = if c == first && !planar {
                            vec![0, 1]
                        } else {
                            vec![axis]
                        };
                        let entry = holds.entry((c, axes)).or_default();
                        if entry.last() != Some(&k) {
                            entry.push(k);
                        }
                    }
                }
            }
        }
    }
    for comps in &mut velocity {
        comps.sort_unstable();
    }
    let mut selection = ContactSelection {
        height_knots,
        holds,
        velocity,
    };
    if task.contact_rows() == ContactRows::Position {
        drop_implied_final_rows(task, &mut selection.height_knots, &mut selection.holds);
        drop_implied_final_heights(task, &body_of, &bodies, &mut selection.height_knots);
    }
    selection
}

/// Removes the final knot's position rows (heights, and holds over the last interval) of the
/// contact points in stance throughout a task at rest at both ends, under the trapezoidal
/// rule: the other rows imply them, nearly, and kept they make the constraint Jacobian
/// numerically rank-deficient.
///
/// Why they are implied: summing the q defects (Eq 5) with alternating signs cancels every
/// interior velocity, Σ_k (−1)^k (q_{k+1} − q_k) = h/2 (v_0 ± v_N), so with v_0 and v_N fixed
/// the q's obey nine linear relations that involve every knot. Where points are held (c(q_k) =
/// c_0 at every knot), those relations repeat the position rows along the normal directions of
/// the contact manifold, exactly where the rows are linear in q (a planar body's pitch) and up
/// to the manifold's curvature elsewhere. At the stand_shift optimum that gave the Jacobian eight
/// singular values between 1.2e-13 and 7.4e-9, in modes that alternate from knot to knot over
/// the holds, heights and q defects (an SVD of the exported NLP). Solvers then creep: IPOPT
/// took 171 iterations to `Acceptable` with the planar pitch's row and 140 to `Optimal` without
/// it; sturdy's robust 3D stage crept at μ = 2.5e-9 for 232 iterations, `Acceptable`
/// (71 to `Optimal` without the rows).
///
/// What is given up: the final knot's points are then placed by the last defect (q_N equals
/// q_{N−1} plus h/2 v_{N−1}), so they sit h/2 |J v_{N−1}| from where they were held. J v_{N−1},
/// the point's velocity at the knot before, is what the held positions keep near zero in a
/// slow motion: it alternates in sign from knot to knot from zero at the first knot, growing
/// by terms of order h² J̇ a. Measured: 4e-8 m on stand_shift, 6e-8 m on the 3D task, against
/// the verifier's 1e-6 m. Not for re-plans: after a large push the motion is fast and the
/// error is not small (3.6e-4 m after 2567 N at knot 25 of stand_shift, 9e-7 m after 2000 N),
/// so a re-plan states every row and leaves out only what is implied exactly
/// ([`drop_implied_final_heights`]). Letting the final velocity's components along the held
/// directions follow the collocation instead (`v_N = Σ J_cᵀ μ_c`) keeps every position exact
/// but was no better: 7.6 cm/s of base velocity at the "rest" after the 2560 N push, and
/// stand_shift itself `Acceptable` after 1737 iterations, so it is not used.
fn drop_implied_final_rows(
    task: &ResolvedTask,
    height_knots: &mut [Vec<usize>],
    holds: &mut std::collections::BTreeMap<(usize, Vec<usize>), Vec<usize>>,
) {
    let n = task.times.len();
    let applies = task.task.scheme == Scheme::Trapezoidal
        && task.task.final_.at_rest
        && task.task.initial.at_rest
        && task.replan.is_none();
    if !applies || n < 2 {
        return;
    }
    let in_stance_throughout = |c: usize| (0..n).all(|k| task.schedule.in_stance(c, k));
    for (c, knots) in height_knots.iter_mut().enumerate() {
        if in_stance_throughout(c) {
            knots.retain(|&k| k != n - 1);
        }
    }
    for ((c, _), knots) in holds.iter_mut() {
        if in_stance_throughout(*c) {
            knots.retain(|&k| k != n - 2);
        }
    }
}

/// Removes the final knot's second height row of a planar body that stands on two points
/// from a knot at rest to a final knot at rest, because the other rows imply it (for a task at
/// rest at both ends, [`drop_implied_final_rows`] has removed it already, with the rest of the
/// final rows; re-plans keep this rule only): the rows would
/// be linearly dependent, the Jacobian rank-deficient, and the solvers crawl (stand_shift:
/// IPOPT 171 iterations `Acceptable` with the row, 140 `Optimal` without).
///
/// Why it is implied: with both points at height 0 at every knot, the body's pitch θ (in a
/// planar model a sum of coordinates, so linear in q) is 0 at knots 0..N-1. Under the
/// trapezoidal rule each q defect gives θ_{k+1} − θ_k = h_k/2 (ω_k + ω_{k+1}) for the body's
/// pitch rate ω, a linear function of v. So ω alternates in sign from knot to knot, and
/// ω_0 = 0 (at rest) makes ω_{N−1} = 0. With ω_N = 0 (at rest) the last defect then gives
/// θ_N = 0: the second point's height at N follows from the first's. This needs the plain
/// trapezoidal q defect and zero velocities at the end. At the start, ω_0 = 0 is what counts:
/// a task at rest, or a re-plan whose fixed first velocities (the reference's at the instance
/// of disturbance, where the reference's own rows made ω nearly zero) give the body a pitch
/// rate ω_0 with h_{N−1}/2 |ω_0| below [`FINAL_PITCH_TOLERANCE`]. Then ω alternates at
/// ±|ω_0| and θ_N = ± h_{N−1}/2 |ω_0| follows: kept, the row asks for θ_N = 0, and the rows are
/// inconsistent by that much. A held standing re-plan (ω_0 = 5.4e-6 rad/s, so 5.4e-8 rad)
/// crawled so for 3000 iterations with multipliers of 4e5, IPOPT as well. Not for 3D, where
/// the body's orientation is not linear in q.
fn drop_implied_final_heights(
    task: &ResolvedTask,
    body_of: &[Option<usize>],
    bodies: &[Option<usize>],
    height_knots: &mut [Vec<usize>],
) {
    let n = task.times.len();
    let applies = task.force_dim() == 2
        && task.task.scheme == Scheme::Trapezoidal
        && task.task.final_.at_rest;
    if !applies || n < 2 {
        return;
    }
    let in_stance_throughout = |c: usize| (0..n).all(|k| task.schedule.in_stance(c, k));
    for &body in bodies {
        // The body's first two points are the ones whose heights are pinned.
        let points: Vec<usize> = (0..body_of.len())
            .filter(|&c| body_of[c] == body)
            .take(2)
            .collect();
        if points.len() == 2
            && points.iter().all(|&c| in_stance_throughout(c))
            && final_pitch_implied(task, task.contacts[points[0]].frame)
        {
            height_knots[points[1]].retain(|&k| k != n - 1);
        }
    }
}

/// Largest final pitch (rad) that [`drop_implied_final_heights`] lets follow from a re-plan's
/// first pitch rate instead of pinning it: 1e-7 rad moves a point 0.2 m along the foot by 2e-8
/// m, far below the 1e-6 m the verifier checks.
const FINAL_PITCH_TOLERANCE: f64 = 1e-7;

/// Whether the body of `frame` ends at pitch 0 once its other rows hold: a task at rest at its
/// start, or a re-plan whose fixed first state gives h_{N−1}/2 |ω_0| <=
/// [`FINAL_PITCH_TOLERANCE`].
fn final_pitch_implied(task: &ResolvedTask, frame: usize) -> bool {
    let Some(r) = &task.replan else {
        return task.task.initial.at_rest;
    };
    let model = &task.model;
    let mut q = vec![f64::NAN; model.nq];
    for c in &task.initial {
        if let Condition::Value(x) = c.condition {
            q[c.index] = x;
        }
    }
    if q.iter().any(|x| !x.is_finite()) || r.first_velocities.len() != model.nv {
        return false;
    }
    let mut data = Data::<f64>::new(model);
    sturdy_dynamics::forward_kinematics_motion(model, &mut data, &q, &r.first_velocities, &[]);
    let w = sturdy_dynamics::frame_velocity(model, &data, frame).ang.0;
    let n = task.times.len();
    let h_last = task.times[n - 1] - task.times[n - 2];
    0.5 * h_last * w.iter().map(|x| x * x).sum::<f64>().sqrt() <= FINAL_PITCH_TOLERANCE
}

/// [`ContactRows::Stabilized`]: per interval, the (contact, world axis) components whose
/// positions the rows pin at both its knots, in the order of the correction `μ` (empty for
/// the thesis's rows).
pub fn correction_components(task: &ResolvedTask) -> Vec<Vec<(usize, usize)>> {
    stance_corrections(task, &select_contact_rows(task))
}

/// [`correction_components`] from a selection.
pub(super) fn stance_corrections(
    task: &ResolvedTask,
    selection: &ContactSelection,
) -> Vec<Vec<(usize, usize)>> {
    let n = task.times.len();
    let mut out: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n.saturating_sub(1)];
    if task.contact_rows() != ContactRows::Stabilized {
        return out;
    }
    for (c, knots) in selection.height_knots.iter().enumerate() {
        for w in knots.windows(2).filter(|w| w[1] == w[0] + 1) {
            out[w[0]].push((c, 2));
        }
    }
    for ((c, axes), knots) in &selection.holds {
        for &k in knots {
            out[k].extend(axes.iter().map(|&a| (*c, a)));
        }
    }
    for comps in &mut out {
        comps.sort_unstable();
    }
    out
}

/// The contact point of each (contact, world axis) component, and their label for term names
/// (`"l_heel.x,l_heel.z"`).
pub(super) fn component_points(
    task: &ResolvedTask,
    comps: &[(usize, usize)],
) -> (Vec<sturdy_contact::ContactPoint>, String) {
    let points = comps
        .iter()
        .map(|&(c, _)| task.contacts[c].clone())
        .collect();
    let label: Vec<String> = comps
        .iter()
        .map(|&(c, axis)| format!("{}.{}", task.contacts[c].name, axes_label(&[axis])))
        .collect();
    (points, label.join(","))
}

/// `"xz"` for the axes `[0, 2]`.
pub(super) fn axes_label(axes: &[usize]) -> String {
    axes.iter().map(|&i| ["x", "y", "z"][i]).collect()
}
