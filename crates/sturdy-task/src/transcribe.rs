//! The trajectory optimisation of Eq 9 (and Eq 31 with a robustness term, Eq 37 for a
//! re-plan), transcribed: implicit inverse or forward dynamics, the task's collocation scheme
//! (constant acceleration over each interval by default), contact rows, costs.

use crate::resolve::ResolvedTask;
use crate::schema::{Condition, ContactRows, DynamicsForm, Scheme};
use sturdy_ad::Var;
use sturdy_contact::{
    contact_dynamics_residual, contact_forward_dynamics, contact_positions, friction_cone,
};
use sturdy_dynamics::Data;
use sturdy_spatial::Real;
use sturdy_transcription::{
    hermite_simpson_defects, hold_difference, second_order_trapezoidal_defect, trapezoidal_defect,
    Block, Term, Transcription,
};

/// The variable blocks of the transcription.
#[derive(Clone, Copy, Debug)]
pub struct Blocks {
    /// The knots' blocks.
    pub knot: PointBlocks,
    /// Hermite-Simpson: the interval midpoints' blocks, stored at the interval's first knot
    /// (fixed to 0 at the last knot, which starts no interval).
    pub mid: Option<PointBlocks>,
    /// The robustness term's blocks (Eq 28), where the task has one.
    pub robust: Option<RobustBlocks>,
    /// A re-plan's push magnitude `α` (N), where it is maximised ([`crate::MaximisePush`]).
    pub push_magnitude: Option<Block>,
    /// [`ContactRows::Stabilized`]: the correction `μ` of each stance interval's q defect,
    /// stored at the interval's first knot (unused entries fixed to 0).
    pub correction: Option<Block>,
}

/// The robustness term's blocks at each knot.
#[derive(Clone, Copy, Debug)]
pub struct RobustBlocks {
    /// `K̄_λ`, row-major: `nc · dim` rows, `nκ` columns (Eq 27).
    pub kbar: Block,
    /// `ρ` (N).
    pub rho: Block,
    /// The slack `s` of Eq 30 (N).
    pub slack: Block,
}

/// The blocks of one collocation point (a knot or a midpoint).
#[derive(Clone, Copy, Debug)]
pub struct PointBlocks {
    /// Generalised coordinates.
    pub q: Block,
    /// Generalised velocities.
    pub v: Block,
    /// Generalised accelerations.
    pub a: Block,
    /// Actuated torques (absent without actuated joints).
    pub u: Option<Block>,
    /// Contact forces (absent without contacts).
    pub lambda: Option<Block>,
}

/// Lays out Eq 9 for the task: blocks, bounds (9b-9f, 9l), dynamics residual, the scheme's
/// defects (9g), contact terms (9h-9k, with the stance point held in place), the cost (9a),
/// and the initial guess from `guess` (one row of `q, v, a, u, λ` per knot).
pub fn transcribe(
    task: &ResolvedTask,
    guess: &crate::guess::Trajectory,
) -> (Transcription, Blocks) {
    let model = &task.model;
    let (nq, nv, nu) = (model.nq, model.nv, task.actuated.len());
    let nc = task.contacts.len();
    let dim = task.force_dim();
    let n = task.times.len();
    let mut tr = Transcription::new(n);
    let q = tr.add_block("q", nq);
    let v = tr.add_block("v", nv);
    let a = tr.add_block("a", nv);
    let u = (nu > 0).then(|| tr.add_block("u", nu));
    let lambda = (nc > 0).then(|| tr.add_block("lambda", nc * dim));
    let hermite_simpson = task.task.scheme == Scheme::HermiteSimpson;
    let mid = hermite_simpson.then(|| PointBlocks {
        q: tr.add_block("q_mid", nq),
        v: tr.add_block("v_mid", nv),
        a: tr.add_block("a_mid", nv),
        u: (nu > 0).then(|| tr.add_block("u_mid", nu)),
        lambda: (nc > 0).then(|| tr.add_block("lambda_mid", nc * dim)),
    });
    let spec = task.task.robustness.as_ref();
    let robust = spec.filter(|_| nc > 0).map(|_| {
        let nk = sturdy_robust::kappa_dim(model);
        RobustBlocks {
            kbar: tr.add_block("kbar", nc * dim * nk),
            rho: tr.add_block("rho", 1),
            slack: tr.add_block("slack", 1),
        }
    });
    let maximise = task.replan.as_ref().and_then(|r| r.maximise);
    let push_magnitude = maximise.map(|_| tr.add_block("push_magnitude", 1));
    let selection = select_contact_rows(task);
    let corrections = stance_corrections(task, &selection);
    let n_correction = corrections.iter().map(Vec::len).max().unwrap_or(0);
    let correction = (n_correction > 0).then(|| tr.add_block("mu", n_correction));
    let blocks = Blocks {
        knot: PointBlocks { q, v, a, u, lambda },
        mid,
        robust,
        push_magnitude,
        correction,
    };
    let all: Vec<usize> = (0..n).collect();
    let intervals: Vec<usize> = (0..n - 1).collect();
    let zeros = |m: usize| (vec![0.0; m], vec![0.0; m]);

    // Dynamics: RNEA(q, v, a) − Sᵀu − Σ J_cᵀ λ_c = 0 (or a = ABA(q, v, u, λ)) at every knot.
    let dynamics = dynamics_term(&mut tr, task, blocks.knot, push_magnitude, "dynamics");
    let push = |k: usize| {
        task.replan
            .as_ref()
            .map(|r| r.push[k].clone())
            .unwrap_or_default()
    };
    tr.add_constraints(dynamics, &all, push, |_| zeros(nv));
    if let Some(m) = mid {
        let dynamics = dynamics_term(&mut tr, task, m, push_magnitude, "dynamics_mid");
        // A push held over an interval acts at its midpoint too.
        let mid_push = |k: usize| {
            task.replan
                .as_ref()
                .map(|r| {
                    r.push[k]
                        .iter()
                        .zip(&r.push[k + 1])
                        .map(|(a, b)| 0.5 * (a + b))
                        .collect()
                })
                .unwrap_or_default()
        };
        tr.add_constraints(dynamics, &intervals, mid_push, |_| zeros(nv));
    }
    // The largest push as one NLP: α >= 0, one value for the whole re-plan, −w α in the
    // objective.
    if let (Some(pm), Some(mp)) = (push_magnitude, maximise) {
        for k in 0..n {
            tr.set_bounds(pm, k, &[0.0], &[f64::INFINITY]);
            tr.set_guess(pm, k, &[mp.start]);
        }
        let constant = tr.add_term(hold_difference(
            "push_magnitude.constant",
            tr.layout(),
            pm,
            |x| x.to_vec(),
        ));
        tr.add_constraints(constant, &intervals, |_| vec![], |_| zeros(1));
        let gain = tr.add_term(Term::trace(
            "push_magnitude",
            tr.layout(),
            &[(0, pm)],
            0,
            |b, _| vec![b[0][0]],
        ));
        tr.add_cost(gain, &[0], |_| vec![], |_| -mp.weight);
    }

    // Collocation defects: trapezoidal (Eq 5), second-order trapezoidal, or Hermite-Simpson.
    let h: Vec<f64> = (0..n - 1).map(|k| task.h(k)).collect();
    if let Some(m) = mid {
        for (y, ydot, ym, ydotm, name) in [(q, v, m.q, m.v, "q"), (v, a, m.v, m.a, "v")] {
            let (simpson, hermite) = hermite_simpson_defects(name, tr.layout(), y, ydot, ym, ydotm);
            for term in [simpson, hermite] {
                let t = tr.add_term(term);
                tr.add_constraints(t, &intervals, |k| vec![h[k]], |_| zeros(nv));
            }
        }
    } else {
        let plain: Vec<usize> = intervals
            .iter()
            .copied()
            .filter(|&k| corrections[k].is_empty())
            .collect();
        let dq = tr.add_term(q_defect(task, tr.layout(), blocks.knot, correction, &[]));
        tr.add_constraints(dq, &plain, |k| vec![h[k]], |_| zeros(nv));
        let mut groups: std::collections::BTreeMap<&[(usize, usize)], Vec<usize>> =
            Default::default();
        for k in intervals
            .iter()
            .copied()
            .filter(|&k| !corrections[k].is_empty())
        {
            groups.entry(&corrections[k]).or_default().push(k);
        }
        for (comps, knots) in groups {
            let dq = tr.add_term(q_defect(task, tr.layout(), blocks.knot, correction, comps));
            tr.add_constraints(dq, &knots, |k| vec![h[k]], |_| zeros(nv));
        }
        let dv = tr.add_term(v_defect(task, tr.layout(), blocks.knot));
        tr.add_constraints(dv, &intervals, |k| vec![h[k]], |_| zeros(nv));
    }
    if let Some(mu) = correction {
        for (k, comps) in corrections.iter().enumerate() {
            for i in 0..n_correction {
                let free = if i < comps.len() {
                    CORRECTION_BOUND
                } else {
                    0.0
                };
                tr.set_bound(mu, k, i, -free, free);
            }
            let start = guess
                .correction
                .as_ref()
                .map(|c| c[k].clone())
                .filter(|c| c.len() == n_correction);
            tr.set_guess(mu, k, &start.unwrap_or_else(|| vec![0.0; n_correction]));
        }
    }

    // Contacts: Eq 7a (height 0 in stance), 7c (height above the swing clearance in swing), the
    // stance point held in place (the position-level form of 7b), zero stance velocities where
    // the rows are stabilised, and the friction cone (8).
    contact_terms(&mut tr, task, q, lambda, &selection);
    if let Some(m) = mid {
        midpoint_contact_terms(&mut tr, task, q, m, &selection);
    }

    // Bounds: joint ranges (9b), velocity limits, torque limits (9c), λ = 0 in swing (9l); a
    // midpoint is in stance when both its knots are.
    for k in 0..n {
        point_bounds(&mut tr, task, blocks.knot, k, |c| task.loaded(c, k));
    }
    if let Some(m) = mid {
        for k in 0..n - 1 {
            point_bounds(&mut tr, task, m, k, |c| {
                task.schedule.in_stance(c, k) && task.schedule.in_stance(c, k + 1)
            });
        }
        for b in [Some(m.q), Some(m.v), Some(m.a), m.u, m.lambda]
            .into_iter()
            .flatten()
        {
            let zero = vec![0.0; tr.layout().size(b)];
            tr.fix(b, n - 1, &zero);
        }
    }
    // A re-plan cannot change the first knot's torques (Eq 37g), unless they react at once.
    if let Some(r) = &task.replan {
        if let (Some(ub), Some(u0)) = (u, &r.first_torques) {
            tr.fix(ub, 0, u0);
        }
        tr.fix(v, 0, &r.first_velocities);
    }
    // Initial and final conditions (9e, 9f).
    for (knot, conds, rest) in [
        (0, &task.initial, task.task.initial.at_rest),
        (n - 1, &task.final_, task.task.final_.at_rest),
    ] {
        if rest {
            tr.set_bounds(v, knot, &vec![0.0; nv], &vec![0.0; nv]);
        }
        // At rest at the end is a static equilibrium: the final torques hold the final pose.
        if rest && knot == n - 1 {
            tr.set_bounds(a, knot, &vec![0.0; nv], &vec![0.0; nv]);
        }
        for rc in conds {
            let (lo, up) = (task.q_lower[rc.index], task.q_upper[rc.index]);
            match rc.condition {
                Condition::Value(x) => tr.set_bound(q, knot, rc.index, x, x),
                Condition::Range(l, u) => tr.set_bound(q, knot, rc.index, l.max(lo), u.min(up)),
                Condition::Relative(d) => {
                    let i = rc.index;
                    let name = format!("final.{}", task.q_names[i]);
                    let rel = tr.add_term(Term::trace(
                        &name,
                        tr.layout(),
                        &[(0, q), (n - 1, q)],
                        0,
                        |b, _| vec![b[1][i] - b[0][i]],
                    ));
                    tr.add_constraints(rel, &[0], |_| vec![], |_| (vec![d], vec![d]));
                }
            }
        }
    }

    // Cost (Eq 9a, as a time average): Σ_k ω_k (w_u uᵀu + w_λ λᵀλ + w_a aᵀa + Σ w (q_j − target)²)
    // with the trapezoidal weights ω_k = (h_{k−1} + h_k) / 2T of the collocation itself. The
    // thesis's uniform 1/N weighs the end knots twice as much as the dynamics do (the defects
    // integrate them with h/2): the optimum then exploits the mismatch with forces and
    // accelerations alternating from knot to knot (the trapezoidal rule cannot see such a
    // zig-zag), a nearly flat valley in which IPOPT, and sturdy, crawl for thousands of
    // iterations. With consistent weights the zig-zag only costs, and the solve converges.
    let weight: Vec<f64> = (0..n)
        .map(|k| {
            let before = if k > 0 { task.h(k - 1) } else { 0.0 };
            let after = if k + 1 < n { task.h(k) } else { 0.0 };
            // Simpson gives a knot h/6 of each adjacent interval and the midpoint 4h/6.
            let share = if hermite_simpson { 1.0 / 6.0 } else { 0.5 };
            share * (before + after) / task.task.duration
        })
        .collect();
    cost_terms(&mut tr, task, blocks.knot, "", &all, |k| weight[k]);
    rate_terms(&mut tr, task, blocks.knot);
    if let (Some(rb), Some(spec)) = (robust, spec) {
        robustness_terms(&mut tr, task, spec, blocks.knot, rb, guess, &weight);
    }
    if let Some(m) = mid {
        let mid_weight = |k: usize| 4.0 / 6.0 * task.h(k) / task.task.duration;
        cost_terms(&mut tr, task, m, "_mid", &intervals, mid_weight);
    }

    // Initial guess.
    for k in 0..n {
        tr.set_guess(q, k, &guess.q[k]);
        tr.set_guess(v, k, &guess.v[k]);
        tr.set_guess(a, k, &guess.a[k]);
        if let Some(ub) = u {
            tr.set_guess(ub, k, &guess.u[k]);
        }
        if let Some(lb) = lambda {
            tr.set_guess(lb, k, &guess.lambda[k]);
        }
    }
    if let Some(m) = mid {
        let avg = |x: &[Vec<f64>], k: usize| -> Vec<f64> {
            x[k].iter()
                .zip(&x[k + 1])
                .map(|(a, b)| 0.5 * (a + b))
                .collect()
        };
        for k in 0..n - 1 {
            tr.set_guess(m.q, k, &avg(&guess.q, k));
            tr.set_guess(m.v, k, &avg(&guess.v, k));
            tr.set_guess(m.a, k, &avg(&guess.a, k));
            if let Some(ub) = m.u {
                tr.set_guess(ub, k, &avg(&guess.u, k));
            }
            if let Some(lb) = m.lambda {
                tr.set_guess(lb, k, &avg(&guess.lambda, k));
            }
        }
    }
    (tr, blocks)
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
/// it (session 8); sturdy's robust 3D stage crept at μ = 2.5e-9 for 232 iterations, `Acceptable`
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
/// stand_shift itself `Acceptable` after 1737 iterations (tried 2026-12-13, not kept).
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
fn select_contact_rows(task: &ResolvedTask) -> ContactSelection {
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
                velocity[k].push((c, 2));
            }
            if let Some(&first) = on.first() {
                velocity[k].extend(axes_of(first, on.get(1).copied()));
            }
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

/// [`ContactRows::Stabilized`]: per interval, the (contact, world axis) components whose
/// positions the rows pin at both its knots, in the order of the correction `μ` (empty for
/// the thesis's rows).
pub(crate) fn correction_components(task: &ResolvedTask) -> Vec<Vec<(usize, usize)>> {
    stance_corrections(task, &select_contact_rows(task))
}

/// The bound on each component of the stabilising correction `μ`. At the solution `μ` is of
/// the order of the scheme's error: up to 1e-3 where a foot turns about a stance point within
/// one interval (the trapezoid's straight line in q moves the point by O(Δq²)). Unbounded, the
/// early iterates use it to move the stance legs freely, and walk_2m_5steps ends
/// `RestorationFailed`; at 1e-3 the bound binds (238 iterations); at 1e-2 it does not (32).
const CORRECTION_BOUND: f64 = 1e-2;

/// [`correction_components`] from a selection.
fn stance_corrections(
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

/// The q defect of one interval: trapezoidal (Eq 5) or second-order, with the stabilising
/// correction `− Σ_j G_j(q_{k+1})ᵀ μ_j` where `comps` are the held components ([`ContactRows`]:
/// `G_j` is the Jacobian row of component j's point position).
fn q_defect(
    task: &ResolvedTask,
    layout: &sturdy_transcription::Layout,
    p: PointBlocks,
    correction: Option<Block>,
    comps: &[(usize, usize)],
) -> Term {
    let scheme = task.task.scheme;
    let mu = correction.filter(|_| !comps.is_empty());
    match (scheme, mu) {
        (Scheme::Trapezoidal, None) => return trapezoidal_defect("q_defect", layout, p.q, p.v),
        (Scheme::SecondOrderTrapezoidal, None) => {
            return second_order_trapezoidal_defect("q_defect", layout, p.q, p.v, p.a)
        }
        _ => {}
    }
    let model = &task.model;
    let (points, label) = component_points(task, comps);
    let name = if comps.is_empty() {
        "q_defect".to_string()
    } else {
        format!("q_defect[{label}]")
    };
    let mut inputs = vec![(0, p.q), (0, p.v), (0, p.a), (1, p.q), (1, p.v), (1, p.a)];
    inputs.extend(mu.map(|b| (0, b)));
    Term::trace(&name, layout, &inputs, 1, |b, prm| {
        let mut rows = scheme_q_defect(scheme, prm[0], [b[0], b[1], b[2]], [b[3], b[4], b[5]]);
        if mu.is_some() {
            let mut data = Data::<Var>::new(model);
            for (j, &(_, axis)) in comps.iter().enumerate() {
                let g = sturdy_contact::contact_jacobians(
                    model,
                    &mut data,
                    &points[j..=j],
                    b[3],
                    &[axis],
                );
                for (r, &gi) in rows.iter_mut().zip(&g) {
                    *r -= gi * b[6][j];
                }
            }
        }
        rows
    })
}

/// The q defect of one interval under `scheme` from the knots' `(q, v, a)`: trapezoidal
/// `q₁ − q₀ − h/2 (v₀ + v₁)`, second-order `q₁ − q₀ − h v₀ − h²/6 (2 a₀ + a₁)`, or constant
/// acceleration `q₁ − q₀ − h v₀ − h²/2 a₀`.
fn scheme_q_defect(scheme: Scheme, h: Var, k0: [&[Var]; 3], k1: [&[Var]; 3]) -> Vec<Var> {
    let ([q0, v0, a0], [q1, v1, a1]) = (k0, k1);
    let c = |x: f64| Var::from_f64(x);
    (0..q0.len())
        .map(|i| match scheme {
            Scheme::SecondOrderTrapezoidal => {
                q1[i] - q0[i] - h * v0[i] - h * h * c(1.0 / 6.0) * (c(2.0) * a0[i] + a1[i])
            }
            Scheme::ConstantAcceleration => q1[i] - q0[i] - h * v0[i] - h * h * c(0.5) * a0[i],
            _ => q1[i] - q0[i] - h * c(0.5) * (v0[i] + v1[i]),
        })
        .collect()
}

/// The v defect of one interval: trapezoidal `v₁ − v₀ − h/2 (a₀ + a₁)` (both trapezoidal
/// schemes) or constant acceleration `v₁ − v₀ − h a₀`.
fn v_defect(task: &ResolvedTask, layout: &sturdy_transcription::Layout, p: PointBlocks) -> Term {
    if task.task.scheme != Scheme::ConstantAcceleration {
        return trapezoidal_defect("v_defect", layout, p.v, p.a);
    }
    Term::trace(
        "v_defect",
        layout,
        &[(0, p.v), (0, p.a), (1, p.v)],
        1,
        |b, prm| {
            (0..b[0].len())
                .map(|i| b[2][i] - b[0][i] - prm[0] * b[1][i])
                .collect()
        },
    )
}

/// Which contact rows [`contact_terms`] imposes: the knots where each point's height is
/// pinned, the held (contact, axes) with their intervals' first knots, and the (contact, world
/// axis) components of the stance points' velocities per knot.
struct ContactSelection {
    height_knots: Vec<Vec<usize>>,
    holds: std::collections::BTreeMap<(usize, Vec<usize>), Vec<usize>>,
    velocity: Vec<Vec<(usize, usize)>>,
}

/// The contact rows of [`select_contact_rows`]: heights in stance, heights above the swing
/// clearance in swing, holds, friction cones, the held components' accelerations at the first
/// knot of each stance phase, and, [`ContactRows::Stabilized`], zero stance velocities.
fn contact_terms(
    tr: &mut Transcription,
    task: &ResolvedTask,
    q: Block,
    lambda: Option<Block>,
    selection: &ContactSelection,
) {
    let model = &task.model;
    let n = task.times.len();
    let nc = task.contacts.len();
    let planar = task.force_dim() == 2;
    let stance = |c: usize, k: usize| task.schedule.in_stance(c, k);
    let (height_knots, holds) = (&selection.height_knots, &selection.holds);
    for c in 0..task.contacts.len() {
        let height = height_term(tr, task, c, q, "height");
        tr.add_constraints(
            height,
            &height_knots[c],
            |_| vec![],
            |_| (vec![0.0], vec![0.0]),
        );
        let swing: Vec<usize> = (0..n).filter(|&k| !stance(c, k)).collect();
        tr.add_constraints(
            height,
            &swing,
            |_| vec![],
            |k| {
                let least = task.swing_height(c, k).unwrap_or(0.0);
                (vec![least], vec![f64::INFINITY])
            },
        );
        if let Some(lb) = lambda {
            let cone = cone_term(tr, task, c, lb, "friction_cone");
            let on: Vec<usize> = (0..n).filter(|&k| task.loaded(c, k)).collect();
            let rows = if planar { 2 } else { 4 };
            tr.add_constraints(
                cone,
                &on,
                |_| vec![],
                |_| (vec![f64::NEG_INFINITY; rows], vec![0.0; rows]),
            );
        }
    }
    // At the first knot of each stance phase, the held components of the point's acceleration
    // are zero. The trapezoidal rule only sees a_k + a_{k+1}, so without these rows forces and
    // accelerations may alternate from knot to knot along the contact directions at no cost
    // but the small w_λ one (a nearly flat valley of the NLP); one row per held component and
    // phase fixes that mode's amplitude at the phase start without over-determining anything.
    let v = tr.layout().block("v").expect("the v block");
    let a = tr.layout().block("a").expect("the a block");
    let mut accel: std::collections::BTreeMap<(usize, Vec<usize>), Vec<usize>> = Default::default();
    // Constant acceleration has no such mode: there the rows would over-determine.
    let free_mode = task.task.scheme != Scheme::ConstantAcceleration;
    for c in (0..nc).filter(|_| free_mode) {
        for (first, last) in task.schedule.phases(c) {
            // A phase that lasts to a final rest has the mode pinned there already (a = 0).
            if last == first || (last == n - 1 && task.task.final_.at_rest) {
                continue;
            }
            let mut comps: Vec<usize> = holds
                .iter()
                .filter(|((hc, _), ks)| *hc == c && ks.contains(&first))
                .flat_map(|((_, axes), _)| axes.clone())
                .collect();
            if height_knots[c].contains(&first) {
                comps.push(2);
            }
            comps.sort_unstable();
            if !comps.is_empty() {
                accel.entry((c, comps)).or_default().push(first);
            }
        }
    }
    for ((c, comps), knots) in accel {
        let one = [task.contacts[c].clone()];
        let name = format!(
            "{}.stance_acceleration_{}",
            task.contacts[c].name,
            axes_label(&comps)
        );
        let term = tr.add_term(Term::trace(
            &name,
            tr.layout(),
            &[(0, q), (0, v), (0, a)],
            0,
            |b, _| {
                let mut data = Data::<Var>::new(model);
                let acc =
                    sturdy_contact::contact_accelerations(model, &mut data, &one, b[0], b[1], b[2])
                        [0];
                let acc = [acc.x(), acc.y(), acc.z()];
                comps.iter().map(|&i| acc[i]).collect()
            },
        ));
        let rows = comps.len();
        tr.add_constraints(
            term,
            &knots,
            |_| vec![],
            |_| (vec![0.0; rows], vec![0.0; rows]),
        );
    }
    for ((c, axes), knots) in holds {
        let (c, axes) = (*c, axes.clone());
        let one = [task.contacts[c].clone()];
        let name = format!("{}.hold_{}", task.contacts[c].name, axes_label(&axes));
        let hold = tr.add_term(hold_difference(&name, tr.layout(), q, |qk| {
            let mut data = Data::<Var>::new(model);
            let p = contact_positions(model, &mut data, &one, qk)[0];
            let p = [p.x(), p.y(), p.z()];
            axes.iter().map(|&i| p[i]).collect()
        }));
        let rows = axes.len();
        tr.add_constraints(
            hold,
            knots,
            |_| vec![],
            |_| (vec![0.0; rows], vec![0.0; rows]),
        );
    }
    if task.contact_rows() == ContactRows::Stabilized {
        stance_velocity_terms(tr, task, q, v, &selection.velocity);
    }
}

/// [`ContactRows::Stabilized`]: the stance points' velocity components of
/// [`select_contact_rows`] are zero at every stance knot whose velocities are free (not at a
/// knot at rest, where `v = 0` implies them: kept, the rows would be empty).
fn stance_velocity_terms(
    tr: &mut Transcription,
    task: &ResolvedTask,
    q: Block,
    v: Block,
    velocity: &[Vec<(usize, usize)>],
) {
    let model = &task.model;
    let n = task.times.len();
    let fixed = |k: usize| {
        (k == 0 && (task.task.initial.at_rest || task.replan.is_some()))
            || (k == n - 1 && task.task.final_.at_rest)
    };
    let mut groups: std::collections::BTreeMap<&[(usize, usize)], Vec<usize>> = Default::default();
    for (k, comps) in velocity.iter().enumerate() {
        if !comps.is_empty() && !fixed(k) {
            groups.entry(comps).or_default().push(k);
        }
    }
    for (comps, knots) in groups {
        let (points, label) = component_points(task, comps);
        let name = format!("stance_velocity[{label}]");
        let term = tr.add_term(Term::trace(
            &name,
            tr.layout(),
            &[(0, q), (0, v)],
            0,
            |b, _| {
                let mut data = Data::<Var>::new(model);
                let vel = sturdy_contact::contact_velocities(model, &mut data, &points, b[0], b[1]);
                comps
                    .iter()
                    .zip(&vel)
                    .map(|(&(_, axis), p)| [p.x(), p.y(), p.z()][axis])
                    .collect()
            },
        ));
        let rows = comps.len();
        tr.add_constraints(
            term,
            &knots,
            |_| vec![],
            |_| (vec![0.0; rows], vec![0.0; rows]),
        );
    }
}

/// The contact point of each (contact, world axis) component, and their label for term names
/// (`"l_heel.x,l_heel.z"`).
fn component_points(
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
fn axes_label(axes: &[usize]) -> String {
    axes.iter().map(|&i| ["x", "y", "z"][i]).collect()
}

/// The height of contact `c`'s point at the configuration block `q` (Eq 7a, 7c).
fn height_term(
    tr: &mut Transcription,
    task: &ResolvedTask,
    c: usize,
    q: Block,
    kind: &str,
) -> sturdy_transcription::TermId {
    let model = &task.model;
    let one = [task.contacts[c].clone()];
    let name = format!("{}.{kind}", task.contacts[c].name);
    tr.add_term(Term::trace(&name, tr.layout(), &[(0, q)], 0, |b, _| {
        let mut data = Data::<Var>::new(model);
        vec![contact_positions(model, &mut data, &one, b[0])[0].z()]
    }))
}

/// The friction-cone rows (Eq 8) of contact `c`'s force in the force block `lambda`.
fn cone_term(
    tr: &mut Transcription,
    task: &ResolvedTask,
    c: usize,
    lambda: Block,
    kind: &str,
) -> sturdy_transcription::TermId {
    let (dim, mu) = (task.force_dim(), task.task.friction);
    let name = format!("{}.{kind}", task.contacts[c].name);
    tr.add_term(Term::trace(
        &name,
        tr.layout(),
        &[(0, lambda)],
        0,
        |b, _| friction_cone(&b[0][c * dim..(c + 1) * dim], mu),
    ))
}

/// Hermite-Simpson: the contact rows at the interval midpoints. A midpoint is in stance when
/// both its knots are: the heights pinned at its first knot are pinned at it too, and the held
/// components of the point stay where they are at that knot (`p(qm_k) − p(q_k) = 0`); its
/// forces lie in the friction cone. Otherwise its height is `>= 0` (its force is 0 by bound).
fn midpoint_contact_terms(
    tr: &mut Transcription,
    task: &ResolvedTask,
    q: Block,
    mid: PointBlocks,
    selection: &ContactSelection,
) {
    let model = &task.model;
    let dim = task.force_dim();
    let n = task.times.len();
    let both =
        |c: usize, k: usize| task.schedule.in_stance(c, k) && task.schedule.in_stance(c, k + 1);
    for c in 0..task.contacts.len() {
        let height = height_term(tr, task, c, mid.q, "height_mid");
        let pinned: Vec<usize> = (0..n - 1)
            .filter(|&k| both(c, k) && selection.height_knots[c].contains(&k))
            .collect();
        let swing: Vec<usize> = (0..n - 1).filter(|&k| !both(c, k)).collect();
        tr.add_constraints(height, &pinned, |_| vec![], |_| (vec![0.0], vec![0.0]));
        tr.add_constraints(
            height,
            &swing,
            |_| vec![],
            |_| (vec![0.0], vec![f64::INFINITY]),
        );
        if let Some(lb) = mid.lambda {
            let cone = cone_term(tr, task, c, lb, "friction_cone_mid");
            let on: Vec<usize> = (0..n - 1).filter(|&k| both(c, k)).collect();
            let rows = if dim == 2 { 2 } else { 4 };
            tr.add_constraints(
                cone,
                &on,
                |_| vec![],
                |_| (vec![f64::NEG_INFINITY; rows], vec![0.0; rows]),
            );
        }
    }
    for ((c, axes), knots) in &selection.holds {
        let (c, axes) = (*c, axes.clone());
        let one = [task.contacts[c].clone()];
        let name = format!("{}.hold_mid_{}", task.contacts[c].name, axes_label(&axes));
        let hold = tr.add_term(Term::trace(
            &name,
            tr.layout(),
            &[(0, q), (0, mid.q)],
            0,
            |b, _| {
                let mut data = Data::<Var>::new(model);
                let p0 = contact_positions(model, &mut data, &one, b[0])[0];
                let pm = contact_positions(model, &mut data, &one, b[1])[0];
                let (p0, pm) = ([p0.x(), p0.y(), p0.z()], [pm.x(), pm.y(), pm.z()]);
                axes.iter().map(|&i| pm[i] - p0[i]).collect()
            },
        ));
        let rows = axes.len();
        tr.add_constraints(
            hold,
            knots,
            |_| vec![],
            |_| (vec![0.0; rows], vec![0.0; rows]),
        );
    }
}

/// The dynamics term of one collocation point: `RNEA(q, v, a) − Sᵀu − Σ J_cᵀ λ_c` (inverse)
/// or `a − ABA(q, v, u, λ)` (forward).
fn dynamics_term(
    tr: &mut Transcription,
    task: &ResolvedTask,
    p: PointBlocks,
    push_magnitude: Option<Block>,
    name: &str,
) -> sturdy_transcription::TermId {
    let model = &task.model;
    let mut inputs = vec![(0, p.q), (0, p.v), (0, p.a)];
    inputs.extend(p.u.map(|b| (0, b)));
    inputs.extend(p.lambda.map(|b| (0, b)));
    // With a variable push magnitude, the parameter is the push of 1 N, scaled by α.
    let magnitude_input = push_magnitude.map(|b| {
        inputs.push((0, b));
        inputs.len() - 1
    });
    let contacts = &task.contacts;
    let form = task.task.dynamics;
    let (has_u, has_l) = (p.u.is_some(), p.lambda.is_some());
    // A re-plan after a push: the push κ on the CoM is a parameter per knot, in the dynamics
    // row `M a + h = Sᵀu + Σ J_cᵀλ_c + J_comᵀ κ` (Eq 1 with κ; it reaches Eq 37h through f).
    let nk = if task.replan.is_some() {
        sturdy_robust::kappa_dim(model)
    } else {
        0
    };
    tr.add_term(Term::trace(name, tr.layout(), &inputs, nk, |b, kappa| {
        let mut data = Data::<Var>::new(model);
        let empty: [Var; 0] = [];
        let ub = if has_u { b[3] } else { &empty };
        let lb = match (has_u, has_l) {
            (true, true) => b[4],
            (false, true) => b[3],
            _ => &empty,
        };
        let scaled: Vec<Var>;
        let kappa = match magnitude_input {
            Some(i) => {
                scaled = kappa.iter().map(|&x| x * b[i][0]).collect();
                &scaled[..]
            }
            None => kappa,
        };
        let push = (nk > 0).then(|| com_push(model, &mut data, b[0], kappa));
        match form {
            DynamicsForm::Inverse => {
                let mut r =
                    contact_dynamics_residual(model, &mut data, contacts, b[0], b[1], b[2], ub, lb);
                if let Some(f) = &push {
                    r.iter_mut().zip(f).for_each(|(x, &y)| *x -= y);
                }
                r
            }
            DynamicsForm::Forward => {
                // ABA has no input for a CoM force: a re-plan with a push states the
                // inverse form's residual instead (the same solution set).
                let mut r =
                    contact_dynamics_residual(model, &mut data, contacts, b[0], b[1], b[2], ub, lb);
                if let Some(f) = &push {
                    r.iter_mut().zip(f).for_each(|(x, &y)| *x -= y);
                    return r;
                }
                let a = contact_forward_dynamics(model, &mut data, contacts, b[0], b[1], ub, lb);
                b[2].iter().zip(&a).map(|(&x, &y)| x - y).collect()
            }
        }
    }))
}

/// Bounds of one collocation point at knot `k`: joint ranges (9b), velocity limits, torque
/// limits (9c), and λ = 0 off contact (9l). In stance λ_z >= 0 (Eq 9d) follows from the cone
/// rows in a planar model (their sum is −2μλ_z <= 0); stating it as a bound too would make
/// three constraints active on two variables wherever a contact unloads (the cone's apex),
/// which breaks the constraint qualification the solver relies on.
fn point_bounds(
    tr: &mut Transcription,
    task: &ResolvedTask,
    p: PointBlocks,
    k: usize,
    in_stance: impl Fn(usize) -> bool,
) {
    let dim = task.force_dim();
    tr.set_bounds(p.q, k, &task.q_lower, &task.q_upper);
    let vl: Vec<f64> = task.v_limit.iter().map(|&l| -l).collect();
    tr.set_bounds(p.v, k, &vl, &task.v_limit);
    if let Some(ub) = p.u {
        let ul: Vec<f64> = task.u_limit.iter().map(|&l| -l).collect();
        tr.set_bounds(ub, k, &ul, &task.u_limit);
    }
    if let Some(lb) = p.lambda {
        for c in 0..task.contacts.len() {
            for i in 0..dim {
                let (lo, up) = if !in_stance(c) {
                    (0.0, 0.0)
                } else if i == dim - 1 && dim == 3 {
                    (0.0, f64::INFINITY)
                } else {
                    (f64::NEG_INFINITY, f64::INFINITY)
                };
                tr.set_bound(lb, k, c * dim + i, lo, up);
            }
        }
    }
}

/// The cost terms of Eq 9a on one collocation point's blocks at `knots`, weighted by
/// `weight(k)`: `w_u uᵀu + w_λ λᵀλ + w_a aᵀa + Σ w (q_j − target)²`.
fn cost_terms(
    tr: &mut Transcription,
    task: &ResolvedTask,
    p: PointBlocks,
    suffix: &str,
    knots: &[usize],
    weight: impl Fn(usize) -> f64 + Copy,
) {
    let costs = &task.task.costs;
    // Σ (x_i / scale_i)², each term dimensionless (docs/tasks.md, costs).
    let sq = |x: &[Var], scale: &[f64]| {
        x.iter().zip(scale).fold(Var::from_f64(0.0), |s, (&y, &c)| {
            s + y * y * Var::from_f64(1.0 / (c * c))
        })
    };
    let nv = task.model.nv;
    let mut squares = Vec::new();
    if let (Some(ub), true) = (p.u, costs.torque != 0.0) {
        squares.push(("cost.torque", ub, costs.torque, task.torque_scales()));
    }
    if let (Some(lb), true) = (p.lambda, costs.force != 0.0) {
        let n = task.contacts.len() * task.force_dim();
        squares.push(("cost.force", lb, costs.force, vec![task.body_weight(); n]));
    }
    if costs.acceleration != 0.0 {
        squares.push((
            "cost.acceleration",
            p.a,
            costs.acceleration,
            vec![GRAVITY; nv],
        ));
    }
    for (name, block, w, scale) in squares {
        let t = tr.add_term(Term::trace(
            &format!("{name}{suffix}"),
            tr.layout(),
            &[(0, block)],
            0,
            |b, _| vec![sq(b[0], &scale) * Var::from_f64(w)],
        ));
        tr.add_cost(t, knots, |_| vec![], weight);
    }
    for &(i, target, w) in &task.track {
        let name = format!("cost.track.{}{suffix}", task.q_names[i]);
        let t = tr.add_term(Term::trace(&name, tr.layout(), &[(0, p.q)], 0, |b, _| {
            let e = b[0][i] - Var::from_f64(target);
            vec![e * e * Var::from_f64(w)]
        }));
        tr.add_cost(t, knots, |_| vec![], weight);
    }
}

/// The costs of the torques' and contact forces' change from knot to knot
/// ([`crate::Costs::torque_rate`], [`crate::Costs::force_rate`]), weighted by `h_k / T`; a
/// force counts over the intervals its contact is in stance at both knots.
fn rate_terms(tr: &mut Transcription, task: &ResolvedTask, p: PointBlocks) {
    let costs = &task.task.costs;
    let n = task.times.len();
    let intervals: Vec<usize> = (0..n - 1).collect();
    let weight = |k: usize| task.h(k) / task.task.duration;
    let change = |layout: &sturdy_transcription::Layout,
                  name: &str,
                  block: Block,
                  w: f64,
                  rows: Vec<(usize, f64)>| {
        Term::trace(name, layout, &[(0, block), (1, block)], 0, |b, _| {
            let s = rows.iter().fold(Var::from_f64(0.0), |s, &(i, c)| {
                let d = (b[1][i] - b[0][i]) * Var::from_f64(1.0 / c);
                s + d * d
            });
            vec![s * Var::from_f64(w)]
        })
    };
    if let (Some(ub), true) = (p.u, costs.torque_rate != 0.0) {
        let rows = task.torque_scales().into_iter().enumerate().collect();
        let t = change(tr.layout(), "cost.torque_rate", ub, costs.torque_rate, rows);
        let t = tr.add_term(t);
        tr.add_cost(t, &intervals, |_| vec![], weight);
    }
    if let (Some(lb), true) = (p.lambda, costs.force_rate != 0.0) {
        let dim = task.force_dim();
        let stance = |c: usize, k: usize| task.schedule.in_stance(c, k);
        let mut groups: std::collections::BTreeMap<Vec<usize>, Vec<usize>> = Default::default();
        for k in 0..n - 1 {
            let on: Vec<usize> = (0..task.contacts.len())
                .filter(|&c| stance(c, k) && stance(c, k + 1))
                .collect();
            if !on.is_empty() {
                groups.entry(on).or_default().push(k);
            }
        }
        for (on, knots) in groups {
            let rows = on
                .iter()
                .flat_map(|&c| c * dim..(c + 1) * dim)
                .map(|i| (i, task.body_weight()))
                .collect();
            let t = change(tr.layout(), "cost.force_rate", lb, costs.force_rate, rows);
            let t = tr.add_term(t);
            tr.add_cost(t, &knots, |_| vec![], weight);
        }
    }
}

/// The robustness term of Eq 31 at every knot: Eq 24 (the unactuated rows) and Eq 25 (the
/// torque rows) in one term, Eq 22 (the friction rows) per contact in stance, `K̄_λ = 0` for
/// contacts off the ground (Eq 31p), `ρ >= 0`, `s <= 0` (the slack only relaxes), and the
/// cost `−w_ρ ρ + w_s s² + w_K ‖K̄_λ‖²` with the knots' time weights. At knots where the
/// stance points cannot balance a push of every direction (one point down; see
/// [`sturdy_robust::resists_every_direction`], judged at the guess), `ρ = 0` is forced by
/// Eq 24 anyway: the knot's `ρ`, `K̄_λ` and `s` are fixed to 0 and its rows left out, which
/// keeps the constraint Jacobian of full rank.
#[allow(clippy::too_many_arguments)]
fn robustness_terms(
    tr: &mut Transcription,
    task: &ResolvedTask,
    spec: &crate::schema::Robustness,
    p: PointBlocks,
    rb: RobustBlocks,
    guess: &crate::guess::Trajectory,
    weight: &[f64],
) {
    let model = &task.model;
    let n = task.times.len();
    let (nc, dim) = (task.contacts.len(), task.force_dim());
    let nk = sturdy_robust::kappa_dim(model);
    let eps = spec.smoothing;
    let problem = crate::solve::suf_problem(task);
    let stance = |k: usize| -> Vec<bool> { (0..nc).map(|c| task.loaded(c, k)).collect() };
    let active = robust_active_knots(task, guess);
    let unactuated = problem.unactuated();
    let limited = problem.limited_actuators();
    let (act_index, act_dof): (Vec<usize>, Vec<usize>) = limited.iter().copied().unzip();
    let contacts = &task.contacts;
    // Eq 24 and 25.
    let mut inputs = vec![(0, p.q), (0, rb.kbar), (0, rb.rho), (0, rb.slack)];
    inputs.extend(p.u.map(|b| (0, b)));
    let has_u = p.u.is_some();
    let balance = tr.add_term(Term::trace(
        "robust.balance_torque",
        tr.layout(),
        &inputs,
        0,
        |b, _| {
            let mut data = Data::<Var>::new(model);
            let jac = sturdy_robust::force_jacobians(model, &mut data, contacts, b[0]);
            let g = sturdy_robust::disturbance_map(&jac, b[1], b[2][0]);
            let mut rows = sturdy_robust::unactuated_balance(&g, nk, &unactuated);
            if has_u {
                let u: Vec<Var> = act_index.iter().map(|&i| b[4][i]).collect();
                rows.extend(sturdy_robust::torque_margins(
                    &g, nk, &act_dof, &u, b[3][0], eps,
                ));
            }
            rows
        },
    ));
    let n_balance = unactuated.len() * nk;
    let mut upper = vec![0.0; n_balance];
    let mut lower = vec![0.0; n_balance];
    if has_u {
        for &i in &act_index {
            upper.extend([task.u_limit[i], task.u_limit[i]]);
            lower.extend([f64::NEG_INFINITY, f64::NEG_INFINITY]);
        }
    }
    tr.add_constraints(
        balance,
        &active,
        |_| vec![],
        |_| (lower.clone(), upper.clone()),
    );
    // Eq 22 per contact, at its stance knots.
    if let Some(lb) = p.lambda {
        let mu = task.task.friction;
        for c in 0..nc {
            let name = format!("{}.robust_friction", contacts[c].name);
            let term = tr.add_term(Term::trace(
                &name,
                tr.layout(),
                &[(0, lb), (0, rb.kbar), (0, rb.slack)],
                0,
                |b, _| {
                    let rows = c * dim * nk..(c + 1) * dim * nk;
                    sturdy_robust::friction_margins(
                        &b[0][c * dim..(c + 1) * dim],
                        &b[1][rows],
                        nk,
                        mu,
                        b[2][0],
                        eps,
                    )
                },
            ));
            let on: Vec<usize> = active
                .iter()
                .copied()
                .filter(|&k| task.loaded(c, k))
                .collect();
            let m = if dim == 2 { 2 } else { 4 };
            tr.add_constraints(
                term,
                &on,
                |_| vec![],
                |_| (vec![f64::NEG_INFINITY; m], vec![0.0; m]),
            );
        }
    }
    // Bounds, fixed knots and the guess.
    for k in 0..n {
        let fixed = !active.contains(&k);
        let sk = stance(k);
        for c in 0..nc {
            for i in 0..dim * nk {
                let off = !sk[c] || fixed;
                let (lo, up) = if off {
                    (0.0, 0.0)
                } else {
                    (f64::NEG_INFINITY, f64::INFINITY)
                };
                tr.set_bound(rb.kbar, k, c * dim * nk + i, lo, up);
            }
        }
        if fixed {
            tr.fix(rb.rho, k, &[0.0]);
            tr.fix(rb.slack, k, &[0.0]);
        } else {
            tr.set_bounds(rb.rho, k, &[0.0], &[f64::INFINITY]);
            // The slack only relaxes (unbounded below, as the thesis's). Bounding it by
            // −sqrt(ε), which would make Eq 22 imply the cone rows and allow dropping them,
            // was measured worse: IPOPT then needs 1040 iterations on the robust standing
            // stage (49 with this form), the w_ρ = 0.5 point of the sweep fails.
            tr.set_bounds(rb.slack, k, &[f64::NEG_INFINITY], &[0.0]);
        }
        let (kbar, rho, slack) = match &guess.robust {
            Some(r) if !fixed => (r.kbar[k].clone(), r.rho[k], r.slack[k]),
            _ => (
                vec![0.0; nc * dim * nk],
                0.0,
                if fixed { 0.0 } else { -eps.sqrt() },
            ),
        };
        tr.set_guess(rb.kbar, k, &kbar);
        tr.set_guess(rb.rho, k, &[rho]);
        tr.set_guess(rb.slack, k, &[slack]);
    }
    // Cost (Eq 31a).
    let (w_rho, w_s, w_k) = (spec.weight, spec.slack_weight, spec.regularization);
    let cost = tr.add_term(Term::trace(
        "cost.robustness",
        tr.layout(),
        &[(0, rb.kbar), (0, rb.rho), (0, rb.slack)],
        0,
        |b, _| {
            let kk = b[0].iter().fold(Var::from_f64(0.0), |s, &x| s + x * x);
            let s = b[2][0];
            vec![
                Var::from_f64(-w_rho / task.body_weight()) * b[1][0]
                    + Var::from_f64(w_s) * s * s
                    + Var::from_f64(w_k) * kk,
            ]
        },
    ));
    tr.add_cost(cost, &active, |_| vec![], |k| weight[k]);
}

/// Standard gravity (m/s²): the scale of the acceleration cost.
const GRAVITY: f64 = 9.81;

/// `J_comᵀ κ`: the generalised force of a push `κ` (x, z planar; x, y, z in 3D) on the CoM.
fn com_push(
    model: &sturdy_model::Model,
    data: &mut Data<Var>,
    q: &[Var],
    kappa: &[Var],
) -> Vec<Var> {
    let nv = model.nv;
    let mut j = vec![Var::from_f64(0.0); 3 * nv];
    sturdy_dynamics::com_jacobian(model, data, q, &mut j);
    let rows: &[usize] = if kappa.len() == 2 {
        &[0, 2]
    } else {
        &[0, 1, 2]
    };
    (0..nv)
        .map(|c| {
            rows.iter()
                .zip(kappa)
                .fold(Var::from_f64(0.0), |s, (&r, &k)| s + j[r * nv + c] * k)
        })
        .collect()
}

/// The knots that get the robustness rows: those where the stance points can balance a push of
/// every direction ([`sturdy_robust::resists_every_direction`], judged at the guess).
fn robust_active_knots(task: &ResolvedTask, guess: &crate::guess::Trajectory) -> Vec<usize> {
    let nc = task.contacts.len();
    let problem = crate::solve::suf_problem(task);
    (0..task.times.len())
        .filter(|&k| {
            let stance: Vec<bool> = (0..nc).map(|c| task.loaded(c, k)).collect();
            sturdy_robust::resists_every_direction(&problem, &guess.q[k], &stance)
        })
        .collect()
}
