//! An independent check of a trajectory with the f64 dynamics: RNEA, frame placements and
//! frame Jacobians, not the traced residual that the NLP used.

use crate::guess::Trajectory;
use crate::resolve::ResolvedTask;
use crate::schema::{Condition, Scheme};
use sturdy_dynamics::{
    com_jacobian, forward_kinematics, frame_jacobian, frame_placement, rnea, Data,
};
use sturdy_spatial::Vec3;

/// The worst violations found (all in SI units; 0 is perfect).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verification {
    /// Largest |RNEA(q, v, a) − Sᵀu − Σ J_cᵀ λ_c − J_comᵀ κ| over knots and coordinates (N or
    /// N m), with a re-plan's push κ (Eq 37).
    pub dynamics: f64,
    /// Largest trapezoidal defect of q and of v.
    pub defect: f64,
    /// Largest |height| of a stance point (m).
    pub stance_height: f64,
    /// Largest tangential drift of a stance point over one stance phase (m).
    pub stance_drift: f64,
    /// Deepest ground penetration of a swing point (m; 0 when none).
    pub penetration: f64,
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
}

impl Verification {
    /// The items a user looks at first, for a one-line report: `residual …, defect …,
    /// stance height … m, drift … m, friction … N, torque excess … N m`.
    pub fn summary(&self) -> String {
        format!(
            "residual {:.1e}, defect {:.1e}, stance height {:.1e} m, drift {:.1e} m, friction {:.1e} N, torque excess {:.1e} N m",
            self.dynamics, self.defect, self.stance_height, self.stance_drift, self.friction, self.torque
        )
    }

    /// Whether every item is within `tol` (and the drift within `drift_tol`).
    pub fn holds(&self, tol: f64, drift_tol: f64) -> bool {
        [
            self.dynamics,
            self.defect,
            self.stance_height,
            self.penetration,
            self.friction,
            self.force_sign,
            self.torque,
            self.position,
            self.velocity,
            self.conditions,
        ]
        .iter()
        .all(|&x| x <= tol)
            && self.stance_drift <= drift_tol
    }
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
        let mut j = vec![0.0; 6 * nv];
        frame_jacobian(model, data, task.contacts[c].frame, &mut j);
        let origin = frame_placement(model, data, task.contacts[c].frame).trans;
        let o = p - origin;
        let o = [o.x(), o.y(), o.z()];
        for col in 0..nv {
            let lin = [j[col], j[nv + col], j[2 * nv + col]];
            let w = [j[3 * nv + col], j[4 * nv + col], j[5 * nv + col]];
            let vel = [
                lin[0] + w[1] * o[2] - w[2] * o[1],
                lin[1] + w[2] * o[0] - w[0] * o[2],
                lin[2] + w[0] * o[1] - w[1] * o[0],
            ];
            res[col] -= vel[0] * f[0] + vel[1] * f[1] + vel[2] * f[2];
        }
        if in_stance(c) {
            r.stance_height = r.stance_height.max(p.z().abs());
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
                    tr.v[k + 1][i] - tr.v[k][i] - h / 2.0 * (tr.a[k][i] + tr.a[k + 1][i]),
                ),
                (Scheme::Trapezoidal, _) => (
                    tr.q[k + 1][i] - tr.q[k][i] - h / 2.0 * (tr.v[k][i] + tr.v[k + 1][i]),
                    tr.v[k + 1][i] - tr.v[k][i] - h / 2.0 * (tr.a[k][i] + tr.a[k + 1][i]),
                ),
            };
            r.defect = r.defect.max(dq.abs()).max(dv.abs());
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
        for c in conds {
            let x = tr.q[knot][c.index];
            let e = match c.condition {
                Condition::Value(t) => (x - t).abs(),
                Condition::Range(lo, up) => (lo - x).max(x - up).max(0.0),
                Condition::Relative(d) => (x - tr.q[0][c.index] - d).abs(),
            };
            r.conditions = r.conditions.max(e);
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
