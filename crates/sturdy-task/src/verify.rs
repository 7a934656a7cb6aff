//! An independent check of a trajectory with the f64 dynamics: RNEA, frame placements and
//! frame Jacobians, not the traced residual that the NLP used.

use crate::schema::{Condition, Scheme};
use crate::task::ResolvedTask;
use crate::trajectory::Trajectory;
use serde::{Deserialize, Serialize};
use sturdy_dynamics::{
    com_jacobian, forward_kinematics, frame_jacobian, frame_placement, rnea, Data,
};
use sturdy_spatial::Vec3;

/// The worst violations found (all in SI units; 0 is perfect).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    /// Largest |RNEA(q, v, a) − Sᵀu − Σ J_cᵀ λ_c − J_comᵀ κ| over knots and coordinates (N or
    /// N m), with a re-plan's push κ (Eq 37).
    pub dynamics: f64,
    /// Largest defect of q and of v under the task's scheme.
    pub defect: f64,
    /// Largest |height| of a stance point (m).
    pub stance_height: f64,
    /// Largest tangential drift of a stance point over one stance phase (m).
    pub stance_drift: f64,
    /// Largest speed of a stance point (m/s): a point in stance stands still.
    pub stance_velocity: f64,
    /// Deepest ground penetration of a swing point (m; 0 when none).
    pub penetration: f64,
    /// Largest shortfall of a swing point below its least height
    /// ([`ResolvedTask::swing_height`]: the task's clearance away from lift-off and
    /// touch-down; m, 0 when none).
    pub clearance: f64,
    /// Largest friction-cone violation `|λ_t| − μ λ_z` (N; 0 when inside).
    pub friction: f64,
    /// Largest negative normal force or non-zero force in swing (N).
    pub force_sign: f64,
    /// Largest torque beyond its limit (N m).
    pub torque: f64,
    /// Largest coordinate beyond its range.
    pub position: f64,
    /// Largest velocity beyond its limit.
    pub velocity: f64,
    /// Largest violation of the initial and final conditions.
    pub conditions: f64,
    /// Largest |a| at the last knot of a task that ends at rest (a static equilibrium: the
    /// final torques hold the final pose).
    pub equilibrium: f64,
    /// Largest violation of the plastic impacts (docs/equations.md, Eq I):
    /// `|M (v⁺ − v⁻) − Σ Jᵀ Λ|` (N s), a stance point's speed after the impact is in
    /// `stance_velocity`, an impulse outside its friction cone or on a point in swing (N s).
    #[serde(default)]
    pub impact: f64,
    /// Knot-to-knot roughness of the torques and contact forces ([`roughness`]): the largest
    /// oscillation from knot to knot (a zig-zag or a one-knot spike; steps do not count)
    /// within the stretches where no contact switches, relative to the signal's range over the
    /// trajectory.
    pub roughness: f64,
    /// [`crate::schema::ContactRows::Stabilized`]: the largest component of the q defects'
    /// corrections `Gᵀμ` (m or rad; 0 for the exact trajectory, of the order of the scheme's
    /// error otherwise). Reported, not a check.
    pub stabilisation: f64,
    /// The signal where the roughness is largest (`u.<joint>` or `lambda.<contact>.<axis>`)
    /// and its knot.
    pub roughest: String,
}

/// What a trajectory must meet to pass the check ([`Verification::failures`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Residuals, defects, heights, limits, conditions and equilibrium (SI units).
    pub tolerance: f64,
    /// Drift of a stance point (m).
    pub drift: f64,
    /// Speed of a stance point (m/s).
    pub stance_velocity: f64,
    /// Roughness ([`Verification::roughness`]); `None`: not checked (a re-plan after a push
    /// held at one knot has a physical spike there).
    pub roughness: Option<f64>,
}

/// The limits every trajectory `sturdy solve` writes must meet: 1e-6 in SI units, stance
/// points still to 1e-4 m/s, roughness at most [`ROUGHNESS_LIMIT`].
pub const LIMITS: Limits = Limits {
    tolerance: 1e-6,
    drift: 1e-6,
    stance_velocity: 1e-4,
    roughness: Some(ROUGHNESS_LIMIT),
};

/// The largest roughness a trajectory may show: an oscillation from knot to knot of a tenth
/// of the signal's range (a zig-zag of ±5 %).
pub const ROUGHNESS_LIMIT: f64 = 0.1;

/// One check a trajectory failed: its name, the value found and the limit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckFailure {
    /// The item ([`Verification`]'s field name).
    pub check: String,
    /// The value found.
    pub value: f64,
    /// The limit it exceeds.
    pub limit: f64,
}

impl Verification {
    /// The items a user looks at first, for a one-line report: `residual …, defect …,
    /// stance height … m, drift … m, stance speed … m/s, clearance shortfall … m, friction … N,
    /// torque excess … N m, final |a| …, roughness …`.
    pub fn summary(&self) -> String {
        let impact = if self.impact != 0.0 {
            format!(", impact {:.1e} N s", self.impact)
        } else {
            String::new()
        };
        format!(
            "residual {:.1e}, defect {:.1e}, stance height {:.1e} m, drift {:.1e} m, stance speed {:.1e} m/s, clearance shortfall {:.1e} m, friction {:.1e} N, torque excess {:.1e} N m, final |a| {:.1e}, roughness {:.3} ({}), |Gᵀμ| {:.1e}",
            self.dynamics, self.defect, self.stance_height, self.stance_drift, self.stance_velocity, self.clearance, self.friction, self.torque, self.equilibrium, self.roughness, self.roughest, self.stabilisation
        ) + &impact
    }

    /// Whether every item is within `tol` (and the drift within `drift_tol`), stance
    /// velocities within [`LIMITS`]'s; roughness is not checked.
    pub fn holds(&self, tol: f64, drift_tol: f64) -> bool {
        self.failures(&Limits {
            tolerance: tol,
            drift: drift_tol,
            roughness: None,
            ..LIMITS
        })
        .is_empty()
    }

    /// The checks that exceed `limits` (NaN counts as a failure).
    pub fn failures(&self, limits: &Limits) -> Vec<CheckFailure> {
        let tol = limits.tolerance;
        let mut items = vec![
            ("dynamics", self.dynamics, tol),
            ("defect", self.defect, tol),
            ("stance_height", self.stance_height, tol),
            ("stance_drift", self.stance_drift, limits.drift),
            (
                "stance_velocity",
                self.stance_velocity,
                limits.stance_velocity,
            ),
            ("penetration", self.penetration, tol),
            ("clearance", self.clearance, tol),
            ("friction", self.friction, tol),
            ("force_sign", self.force_sign, tol),
            ("torque", self.torque, tol),
            ("position", self.position, tol),
            ("velocity", self.velocity, tol),
            ("conditions", self.conditions, tol),
            ("equilibrium", self.equilibrium, tol),
            ("impact", self.impact, tol),
        ];
        if let Some(r) = limits.roughness {
            items.push(("roughness", self.roughness, r));
        }
        items
            .into_iter()
            .filter(|&(_, value, limit)| !(value <= limit))
            .map(|(check, value, limit)| CheckFailure {
                check: check.into(),
                value,
                limit,
            })
            .collect()
    }
}

/// Knot-to-knot roughness of one signal: the largest oscillation over five consecutive knots
/// that are all `inside`, relative to the signal's range over every knot (0 for a constant
/// signal), with the middle knot. With `d_k = 2 (x_k − x̂_k)` the deviation from the line
/// through the neighbours (the second difference on a uniform grid), three consecutive `d`
/// that alternate in sign are an oscillation of amplitude `min |d|`: a zig-zag of amplitude
/// `A` gives `2A`, a one-knot spike of height `A` gives `A`; a step (a contact switching, a
/// torque that jumps) gives only two and counts 0, and a smooth signal gives `d` of one sign.
fn signal_roughness(t: &[f64], x: &[f64], inside: impl Fn(usize) -> bool) -> (f64, usize) {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let range = hi - lo;
    let mut worst = (0.0, 0);
    if !(range > 1e-9 * hi.abs().max(lo.abs()).max(1.0)) || x.len() < 5 {
        return worst;
    }
    let d: Vec<f64> = (1..x.len() - 1)
        .map(|k| {
            let (h0, h1) = (t[k] - t[k - 1], t[k + 1] - t[k]);
            2.0 * (x[k] - (h1 * x[k - 1] + h0 * x[k + 1]) / (h0 + h1))
        })
        .collect();
    // d[i] belongs to knot i + 1.
    for k in 2..x.len() - 2 {
        if !(k - 2..=k + 2).all(&inside) {
            continue;
        }
        let (a, b, c) = (d[k - 2], d[k - 1], d[k]);
        if a * b < 0.0 && b * c < 0.0 {
            let r = a.abs().min(b.abs()).min(c.abs()) / range;
            if !(r <= worst.0) {
                worst = (r, k);
            }
        }
    }
    worst
}

/// The roughness of the torques and of the contact forces, and the roughest signal with its
/// knot ([`Verification::roughness`]), over the windows of five knots in which no contact
/// switches (at a touch-down or lift-off the dynamics change at once, and a torque may jump);
/// a force also only over knots where it can be non-zero ([`ResolvedTask::loaded`]).
pub fn roughness(task: &ResolvedTask, tr: &Trajectory) -> (f64, String) {
    let n = tr.t.len();
    let nc = task.contacts.len();
    let same_contacts = |k: usize| {
        k + 1 >= n
            || (0..nc).all(|c| task.schedule.in_stance(c, k) == task.schedule.in_stance(c, k + 1))
    };
    // Knot k is inside when the contacts do not switch between k and its neighbours; the
    // window k−2..k+2 is inside when all its knots are.
    let steady = |k: usize| (k == 0 || same_contacts(k - 1)) && same_contacts(k);
    let mut worst = (0.0, String::new());
    let mut consider = |r: (f64, usize), name: &str| {
        if !(r.0 <= worst.0) {
            worst = (r.0, format!("{name} at knot {}", r.1));
        }
    };
    for (i, name) in task.u_names.iter().enumerate() {
        let x: Vec<f64> = (0..n).map(|k| tr.u[k][i]).collect();
        consider(signal_roughness(&tr.t, &x, steady), &format!("u.{name}"));
    }
    let dim = task.force_dim();
    for (j, name) in task.lambda_names().iter().enumerate() {
        let c = j / dim;
        let x: Vec<f64> = (0..n).map(|k| tr.lambda[k][j]).collect();
        let inside = |k: usize| steady(k) && task.loaded(c, k);
        consider(
            signal_roughness(&tr.t, &x, inside),
            &format!("lambda.{name}"),
        );
    }
    worst
}

/// World position of a contact point at the last kinematics call.
fn point_position(task: &ResolvedTask, data: &Data<f64>, c: usize) -> Vec3<f64> {
    let p = &task.contacts[c];
    let x = frame_placement(&task.model, data, p.frame);
    x.act_point(&Vec3::new(p.offset[0], p.offset[1], p.offset[2]))
}

/// The values at one collocation point: q, v, a, u, λ.
type PointValues<'a> = (&'a [f64], &'a [f64], &'a [f64], &'a [f64], &'a [f64]);

/// Checks one collocation point (a knot or a midpoint) with the contacts in stance given by
/// `in_stance` and the CoM push `push` (empty when there is none): the dynamics residual with
/// the contact forces through the frame Jacobians, heights, friction cones, force signs, and
/// the limits. Returns the contact positions.
fn check_point(
    task: &ResolvedTask,
    data: &mut Data<f64>,
    (q, v, a, u, l): PointValues,
    push: &[f64],
    in_stance: &dyn Fn(usize) -> bool,
    r: &mut Verification,
) -> Vec<Vec3<f64>> {
    let model = &task.model;
    let dim = task.force_dim();
    let nv = model.nv;
    let mut res = rnea(model, data, q, v, a).to_vec();
    for (i, &d) in task.actuated.iter().enumerate() {
        res[d] -= u[i];
    }
    if push.iter().any(|&x| x != 0.0) {
        let mut j = vec![0.0; 3 * nv];
        com_jacobian(model, data, q, &mut j);
        // κ's components are (x, z) planar and (x, y, z) in 3D.
        let rows: &[usize] = if push.len() == 2 { &[0, 2] } else { &[0, 1, 2] };
        for (col, x) in res.iter_mut().enumerate() {
            *x -= rows
                .iter()
                .zip(push)
                .map(|(&row, &k)| j[row * nv + col] * k)
                .sum::<f64>();
        }
    }
    forward_kinematics(model, data, q);
    let mut positions = Vec::with_capacity(task.contacts.len());
    for c in 0..task.contacts.len() {
        let p = point_position(task, data, c);
        positions.push(p);
        let f = if dim == 2 {
            [l[c * dim], 0.0, l[c * dim + 1]]
        } else {
            [l[c * dim], l[c * dim + 1], l[c * dim + 2]]
        };
        let mut speed = [0.0; 3];
        for (col, vel) in point_jacobian(task, data, c).into_iter().enumerate() {
            res[col] -= vel[0] * f[0] + vel[1] * f[1] + vel[2] * f[2];
            for (s, x) in speed.iter_mut().zip(vel) {
                *s += x * v[col];
            }
        }
        if in_stance(c) {
            r.stance_height = r.stance_height.max(p.z().abs());
            let speed = speed.iter().map(|x| x * x).sum::<f64>().sqrt();
            r.stance_velocity = r.stance_velocity.max(speed);
            let tangential = (f[0] * f[0] + f[1] * f[1]).sqrt();
            let mu = if dim == 2 {
                task.task.friction
            } else {
                // The pyramid inscribed in the cone: |λx|, |λy| <= μ/√2 λz.
                task.task.friction / std::f64::consts::SQRT_2
            };
            let excess = if dim == 2 {
                tangential - mu * f[2]
            } else {
                (f[0].abs() - mu * f[2]).max(f[1].abs() - mu * f[2])
            };
            r.friction = r.friction.max(excess);
            r.force_sign = r.force_sign.max(-f[2]);
        } else {
            r.penetration = r.penetration.max(-p.z());
            r.force_sign = r
                .force_sign
                .max(f.iter().fold(0.0f64, |m, x| m.max(x.abs())));
        }
    }
    r.dynamics = r
        .dynamics
        .max(res.iter().fold(0.0f64, |m, x| m.max(x.abs())));
    for (i, &x) in u.iter().enumerate() {
        r.torque = r.torque.max(x.abs() - task.u_limit[i]);
    }
    for i in 0..model.nq {
        r.position = r
            .position
            .max(q[i] - task.q_upper[i])
            .max(task.q_lower[i] - q[i]);
    }
    for i in 0..nv {
        r.velocity = r.velocity.max(v[i].abs() - task.v_limit[i]);
    }
    positions
}

/// The columns of contact `c`'s world point Jacobian at the last kinematics call, from the
/// frame Jacobian: the frame origin's linear rows plus `ω × o` for the point's offset `o`.
fn point_jacobian(task: &ResolvedTask, data: &mut Data<f64>, c: usize) -> Vec<[f64; 3]> {
    let (model, nv) = (&task.model, task.model.nv);
    let frame = task.contacts[c].frame;
    let mut j = vec![0.0; 6 * nv];
    frame_jacobian(model, data, frame, &mut j);
    let x = frame_placement(model, data, frame);
    let o = point_position(task, data, c) - x.trans;
    let o = [o.x(), o.y(), o.z()];
    (0..nv)
        .map(|col| {
            let lin = [j[col], j[nv + col], j[2 * nv + col]];
            let w = [j[3 * nv + col], j[4 * nv + col], j[5 * nv + col]];
            [
                lin[0] + w[1] * o[2] - w[2] * o[1],
                lin[1] + w[2] * o[0] - w[0] * o[2],
                lin[2] + w[0] * o[1] - w[1] * o[0],
            ]
        })
        .collect()
}

/// The largest shortfall of a swing point below [`ResolvedTask::swing_height`] at the knots.
fn clearance_shortfall(task: &ResolvedTask, positions: &[Vec<Vec3<f64>>]) -> f64 {
    let mut worst = 0.0f64;
    for (k, pk) in positions.iter().enumerate() {
        for (c, p) in pk.iter().enumerate() {
            if let Some(least) = task.swing_height(c, k) {
                worst = worst.max(least - p.z());
            }
        }
    }
    worst
}

/// [`crate::schema::ContactRows::Stabilized`]: the q defects' corrections `Σ_j G_j(q_{k+1})ᵀ μ_j` per
/// interval, with `G_j` the frame Jacobians' rows of the held components' points (zero rows
/// for intervals without a correction, or a trajectory without `μ`).
fn stabilising_corrections(
    task: &ResolvedTask,
    tr: &Trajectory,
    data: &mut Data<f64>,
) -> Vec<Vec<f64>> {
    let model = &task.model;
    let nv = model.nv;
    let n = tr.t.len();
    let mut out = vec![vec![0.0; nv]; n.saturating_sub(1)];
    let Some(mu) = &tr.correction else {
        return out;
    };
    for (k, comps) in crate::formulation::correction_components(task)
        .iter()
        .enumerate()
    {
        forward_kinematics(model, data, &tr.q[k + 1]);
        for (j, &(c, axis)) in comps.iter().enumerate() {
            let columns = point_jacobian(task, data, c);
            for (out, vel) in out[k].iter_mut().zip(columns) {
                *out += vel[axis] * mu[k][j];
            }
        }
    }
    out
}

/// The largest violation of the task-space conditions (a tilt's on its cosine, as the NLP's
/// row), the values evaluated anew in f64.
fn point_conditions(task: &ResolvedTask, tr: &Trajectory, data: &mut Data<f64>) -> f64 {
    let model = &task.model;
    let mut worst = 0.0f64;
    for term in &task.points {
        let mut value = |k: usize| term.value(model, data, &tr.q[k], &tr.v[k]);
        for &k in &term.knots {
            let e = match term.condition {
                Some(crate::task::PointCondition::Bounds(lo, up)) => {
                    let x = value(k);
                    (lo - x).max(x - up).max(0.0)
                }
                Some(crate::task::PointCondition::Relative(d)) => (value(k) - value(0) - d).abs(),
                None => 0.0,
            };
            worst = worst.max(e);
        }
    }
    worst
}

/// The defects of a model with a free-flyer: the q defect on the manifold,
/// `sturdy_model::configuration_defect` in f64 (tested in sturdy-model against the closed-form
/// `integrate` and `difference`, which follow Pinocchio's conventions), and each quaternion's distance from unit norm.
fn manifold_defects(
    task: &ResolvedTask,
    tr: &Trajectory,
    ends: &[Vec<f64>],
    correction: &[Vec<f64>],
    r: &mut Verification,
) {
    let model = &task.model;
    for k in 0..tr.t.len() {
        for norm in sturdy_model::quaternion_norms(model, &tr.q[k]) {
            r.defect = r.defect.max(norm.abs());
        }
    }
    for k in 0..tr.t.len() - 1 {
        let h = tr.t[k + 1] - tr.t[k];
        let (v0, v1, a0, a1) = (&tr.v[k], &ends[k + 1], &tr.a[k], &tr.a[k + 1]);
        let (xi, dv): (Vec<f64>, Vec<f64>) = (0..model.nv)
            .map(|i| match task.task.scheme {
                Scheme::SecondOrderTrapezoidal => (
                    h * v0[i] + h * h / 6.0 * (2.0 * a0[i] + a1[i]),
                    v1[i] - v0[i] - h / 2.0 * (a0[i] + a1[i]),
                ),
                Scheme::ConstantAcceleration => {
                    (h * v0[i] + h * h / 2.0 * a0[i], v1[i] - v0[i] - h * a0[i])
                }
                // Trapezoidal (Hermite-Simpson is refused for a free-flyer when resolved).
                _ => (
                    h / 2.0 * (v0[i] + v1[i]),
                    v1[i] - v0[i] - h / 2.0 * (a0[i] + a1[i]),
                ),
            })
            .unzip();
        let dq = sturdy_model::configuration_defect(model, &tr.q[k], &tr.q[k + 1], &xi);
        for i in 0..model.nv {
            let dq = dq[i] - correction[k][i];
            r.defect = r.defect.max(dq.abs()).max(dv[i].abs());
        }
    }
}

/// The velocity each interval ends at, per knot: `v`, or at a plastic impact the velocity
/// before it (the result's `v_minus.*` columns); checks the impacts (Eq I1, I3) into
/// `r.impact`. A task with impacts whose result lacks the columns fails the check.
fn impact_velocities(
    task: &ResolvedTask,
    tr: &Trajectory,
    data: &mut Data<f64>,
    r: &mut Verification,
) -> Vec<Vec<f64>> {
    let mut ends = tr.v.clone();
    if task.impacts.is_empty() {
        return ends;
    }
    let model = &task.model;
    let (nv, dim) = (model.nv, task.force_dim());
    let column = |name: String| tr.columns.iter().find(|(n, _)| *n == name).map(|(_, c)| c);
    let v_minus: Option<Vec<_>> = task
        .v_names
        .iter()
        .map(|n| column(format!("v_minus.{n}")))
        .collect();
    let names = crate::formulation::impulse_names(task);
    let impulse: Option<Vec<_>> = names
        .iter()
        .map(|n| column(format!("impulse.{n}")))
        .collect();
    let (Some(v_minus), Some(impulse)) = (v_minus, impulse) else {
        r.impact = f64::INFINITY;
        return ends;
    };
    let zero = vec![0.0; nv];
    for impact in &task.impacts {
        let k = impact.knot;
        let vm: Vec<f64> = v_minus.iter().map(|c| c[k]).collect();
        let dv: Vec<f64> = (0..nv).map(|i| tr.v[k][i] - vm[i]).collect();
        // M Δv = RNEA(q, 0, Δv) − RNEA(q, 0, 0).
        let gravity = rnea(model, data, &tr.q[k], &zero, &zero).to_vec();
        let mut res: Vec<f64> = rnea(model, data, &tr.q[k], &zero, &dv)
            .iter()
            .zip(&gravity)
            .map(|(a, g)| a - g)
            .collect();
        forward_kinematics(model, data, &tr.q[k]);
        let mu = if dim == 2 {
            task.task.friction
        } else {
            task.task.friction / std::f64::consts::SQRT_2
        };
        for c in 0..task.contacts.len() {
            let l: Vec<f64> = (0..dim).map(|i| impulse[c * dim + i][k]).collect();
            let f = if dim == 2 {
                [l[0], 0.0, l[1]]
            } else {
                [l[0], l[1], l[2]]
            };
            if !task.schedule.in_stance(c, k) {
                r.impact = r.impact.max(f.iter().fold(0.0f64, |m, x| m.max(x.abs())));
                continue;
            }
            let excess = (f[0].abs() - mu * f[2])
                .max(f[1].abs() - mu * f[2])
                .max(-f[2]);
            r.impact = r.impact.max(excess);
            for (col, jc) in point_jacobian(task, data, c).into_iter().enumerate() {
                res[col] -= jc[0] * f[0] + jc[1] * f[1] + jc[2] * f[2];
            }
        }
        r.impact = r.impact.max(res.iter().fold(0.0f64, |m, x| m.max(x.abs())));
        ends[k] = vm;
    }
    r.impact = r.impact.max(0.0);
    ends
}

/// Horizontal distance between two points.
fn horizontal_distance(a: Vec3<f64>, b: Vec3<f64>) -> f64 {
    let d = a - b;
    (d.x() * d.x() + d.y() * d.y()).sqrt()
}

/// Checks `tr` against the task's dynamics, contacts, limits and conditions (at the knots, and
/// at the midpoints of a Hermite-Simpson trajectory).
pub fn verify(task: &ResolvedTask, tr: &Trajectory) -> Verification {
    let model = &task.model;
    let mut data = Data::<f64>::new(model);
    let n = tr.t.len();
    let nv = model.nv;
    let mut r = Verification::default();
    let stance = |c: usize, k: usize| task.schedule.in_stance(c, k);
    let push = |k: usize| -> Vec<f64> {
        task.replan
            .as_ref()
            .map(|r| r.push[k].clone())
            .unwrap_or_default()
    };
    let positions: Vec<Vec<Vec3<f64>>> = (0..n)
        .map(|k| {
            let point = (
                &tr.q[k][..],
                &tr.v[k][..],
                &tr.a[k][..],
                &tr.u[k][..],
                &tr.lambda[k][..],
            );
            check_point(task, &mut data, point, &push(k), &|c| stance(c, k), &mut r)
        })
        .collect();
    let correction = stabilising_corrections(task, tr, &mut data);
    r.stabilisation = correction
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    // The velocity each interval ends at: v⁻ into an impact.
    let ends = impact_velocities(task, tr, &mut data, &mut r);
    if model.nq != model.nv {
        manifold_defects(task, tr, &ends, &correction, &mut r);
    } else {
        for k in 0..n - 1 {
            let h = tr.t[k + 1] - tr.t[k];
            for i in 0..nv {
                let (dq, dv) = match (&task.task.scheme, &tr.midpoints) {
                    (Scheme::HermiteSimpson, Some(m)) => {
                        let simpson = |y: &[Vec<f64>], yd: &[Vec<f64>], ydm: &[Vec<f64>]| {
                            y[k + 1][i]
                                - y[k][i]
                                - h / 6.0 * (yd[k][i] + 4.0 * ydm[k][i] + yd[k + 1][i])
                        };
                        let hermite = |y: &[Vec<f64>], yd: &[Vec<f64>], ym: &[Vec<f64>]| {
                            ym[k][i]
                                - 0.5 * (y[k][i] + y[k + 1][i])
                                - h / 8.0 * (yd[k][i] - yd[k + 1][i])
                        };
                        let dq = simpson(&tr.q, &tr.v, &m.v)
                            .abs()
                            .max(hermite(&tr.q, &tr.v, &m.q).abs());
                        let dv = simpson(&tr.v, &tr.a, &m.a)
                            .abs()
                            .max(hermite(&tr.v, &tr.a, &m.v).abs());
                        (dq, dv)
                    }
                    (Scheme::HermiteSimpson, None) => (f64::INFINITY, f64::INFINITY),
                    (Scheme::SecondOrderTrapezoidal, _) => (
                        tr.q[k + 1][i]
                            - tr.q[k][i]
                            - h * tr.v[k][i]
                            - h * h / 6.0 * (2.0 * tr.a[k][i] + tr.a[k + 1][i]),
                        ends[k + 1][i] - tr.v[k][i] - h / 2.0 * (tr.a[k][i] + tr.a[k + 1][i]),
                    ),
                    (Scheme::ConstantAcceleration, _) => (
                        tr.q[k + 1][i] - tr.q[k][i] - h * tr.v[k][i] - h * h / 2.0 * tr.a[k][i],
                        ends[k + 1][i] - tr.v[k][i] - h * tr.a[k][i],
                    ),
                    (Scheme::Trapezoidal, _) => (
                        tr.q[k + 1][i] - tr.q[k][i] - h / 2.0 * (tr.v[k][i] + ends[k + 1][i]),
                        ends[k + 1][i] - tr.v[k][i] - h / 2.0 * (tr.a[k][i] + tr.a[k + 1][i]),
                    ),
                };
                let dq = dq - correction[k][i];
                r.defect = r.defect.max(dq.abs()).max(dv.abs());
            }
        }
    }
    // Midpoints: in stance when both knots are; a stance point must not move from its place at
    // the interval's first knot.
    if let Some(m) = &tr.midpoints {
        for k in 0..n - 1 {
            let both = |c: usize| stance(c, k) && stance(c, k + 1);
            let point = (
                &m.q[k][..],
                &m.v[k][..],
                &m.a[k][..],
                &m.u[k][..],
                &m.lambda[k][..],
            );
            // A push held over an interval acts at its midpoint too (as in the transcription).
            let (p0, p1) = (push(k), push(k + 1));
            let mid_push: Vec<f64> = p0.iter().zip(&p1).map(|(a, b)| 0.5 * (a + b)).collect();
            let pm = check_point(task, &mut data, point, &mid_push, &both, &mut r);
            for c in (0..task.contacts.len()).filter(|&c| both(c)) {
                r.stance_drift = r
                    .stance_drift
                    .max(horizontal_distance(pm[c], positions[k][c]));
            }
        }
    }
    // Drift of each stance point over each of its stance phases.
    for c in 0..task.contacts.len() {
        for (first, last) in task.schedule.phases(c) {
            let p0 = positions[first][c];
            for pk in positions.iter().take(last + 1).skip(first) {
                r.stance_drift = r.stance_drift.max(horizontal_distance(pk[c], p0));
            }
        }
    }
    r.clearance = clearance_shortfall(task, &positions);
    if task.task.final_.at_rest {
        r.equilibrium = tr.a[n - 1].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    }
    (r.roughness, r.roughest) = roughness(task, tr);
    // Conditions.
    for (knot, conds, rest) in [
        (0, &task.initial, task.task.initial.at_rest),
        (n - 1, &task.final_, task.task.final_.at_rest),
    ] {
        if rest {
            r.conditions = r
                .conditions
                .max(tr.v[knot].iter().fold(0.0f64, |m, x| m.max(x.abs())));
        }
        let velocities = &task.boundary_velocities[if knot == 0 { 0 } else { 1 }];
        for (conds, x) in [(conds, &tr.q), (velocities, &tr.v)] {
            for c in conds {
                let (value, first) = (x[knot][c.index], x[0][c.index]);
                let e = match c.condition {
                    Condition::Value(t) => (value - t).abs(),
                    Condition::Range(lo, up) => (lo - value).max(value - up).max(0.0),
                    Condition::Relative(d) => (value - first - d).abs(),
                };
                r.conditions = r.conditions.max(e);
            }
        }
    }
    r.conditions = r.conditions.max(point_conditions(task, tr, &mut data));
    if let Some(p) = &task.periodic {
        for (rows, x) in [(&p.q, &tr.q), (&p.v, &tr.v)] {
            for row in rows {
                let e = x[n - 1][row.last] - row.sign * x[0][row.first] - row.shift;
                r.conditions = r.conditions.max(e.abs());
            }
        }
    }
    for x in [
        &mut r.friction,
        &mut r.force_sign,
        &mut r.torque,
        &mut r.position,
        &mut r.velocity,
        &mut r.penetration,
    ] {
        *x = x.max(0.0);
    }
    r
}

#[cfg(test)]
mod tests {
    use super::signal_roughness;

    #[test]
    fn roughness_counts_zig_zags_and_spikes_but_not_steps_or_smooth_signals() {
        let t: Vec<f64> = (0..40).map(|k| 0.025 * k as f64).collect();
        let all = |_| true;
        // A sine of 0.42 s sampled every 25 ms: d keeps its sign except near the zeros.
        let sine: Vec<f64> = t
            .iter()
            .map(|&t| (2.0 * std::f64::consts::PI * t / 0.42).sin())
            .collect();
        assert!(signal_roughness(&t, &sine, all).0 < 1e-12);
        // A step of 1 (the range): not an oscillation.
        let step: Vec<f64> = (0..40).map(|k| if k < 20 { 0.0 } else { 1.0 }).collect();
        assert_eq!(signal_roughness(&t, &step, all).0, 0.0);
        // A ramp with a ±A zig-zag on top: d = ±4A, relative to the range.
        let a = 0.05;
        let zig: Vec<f64> = (0..40)
            .map(|k| k as f64 / 39.0 + if k % 2 == 0 { a } else { -a })
            .collect();
        let range = zig.iter().cloned().fold(f64::MIN, f64::max)
            - zig.iter().cloned().fold(f64::MAX, f64::min);
        let (r, _) = signal_roughness(&t, &zig, all);
        assert!((r - 4.0 * a / range).abs() < 1e-12, "{r}");
        // A one-knot spike of height 1 at knot 20: min |d| = 1 at its middle knot.
        let spike: Vec<f64> = (0..40).map(|k| if k == 20 { 1.0 } else { 0.0 }).collect();
        assert_eq!(signal_roughness(&t, &spike, all), (1.0, 20));
        // Outside the knots that count, nothing.
        assert_eq!(signal_roughness(&t, &spike, |k| k > 25).0, 0.0);
    }
}
