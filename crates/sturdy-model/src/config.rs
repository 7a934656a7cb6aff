//! Configuration-space operations: neutral and random configurations, integrate, difference.
//!
//! For every joint but the free-flyer a configuration coordinate is a velocity coordinate and
//! `integrate` is plain addition. The free-flyer's configuration is a position and a unit
//! quaternion; its velocity is a body-frame twist, integrated on SE(3) as `M · exp(v dt)`
//! (Pinocchio's convention), and `difference` is its inverse `log(M0⁻¹ M1)`.

use crate::tangent::quat_mul;
use crate::{JointKind, Model};
use sturdy_spatial::{Mat3, Vec3, SE3};

/// The zero configuration (identity quaternions).
pub fn neutral(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq];
    for j in model.joints.iter().filter(|j| j.follows.is_none()) {
        if j.kind == JointKind::FreeFlyer {
            q[j.idx_q + 6] = 1.0;
        }
    }
    q
}

/// A random configuration inside the joint limits; unlimited coordinates are drawn from
/// [-π, π] (angles) or [-1, 1] m (translations). `uniform` returns numbers in [0, 1).
pub fn random_configuration(model: &Model, uniform: &mut impl FnMut() -> f64) -> Vec<f64> {
    let mut q = neutral(model);
    for j in model.joints.iter().filter(|j| j.follows.is_none()) {
        match j.kind {
            JointKind::FreeFlyer => {
                for k in 0..3 {
                    q[j.idx_q + k] = 2.0 * uniform() - 1.0;
                }
                let quat: Vec<f64> = (0..4).map(|_| 2.0 * uniform() - 1.0).collect();
                let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
                for k in 0..4 {
                    q[j.idx_q + 3 + k] = quat[k] / n;
                }
            }
            _ => {
                let (lo, up) = (j.lower[0], j.upper[0]);
                let default = if matches!(j.kind, JointKind::Prismatic { .. }) {
                    1.0
                } else {
                    std::f64::consts::PI
                };
                let lo = if lo.is_finite() { lo } else { -default };
                let up = if up.is_finite() { up } else { default };
                q[j.idx_q] = lo + (up - lo) * uniform();
            }
        }
    }
    q
}

/// Placement of a free-flyer configuration `(x, y, z, qx, qy, qz, qw)`.
pub fn free_flyer_placement(q: &[f64]) -> SE3<f64> {
    SE3::new(
        Mat3::from_quaternion(q[3], q[4], q[5], q[6]),
        Vec3::new(q[0], q[1], q[2]),
    )
}

fn exp3(w: Vec3<f64>) -> (Mat3<f64>, [f64; 4]) {
    let t = w.norm();
    let (s_half, c_half) = if t < 1e-8 {
        (0.5 - t * t / 48.0, 1.0 - t * t / 8.0)
    } else {
        ((t / 2.0).sin() / t, (t / 2.0).cos())
    };
    let quat = [w.0[0] * s_half, w.0[1] * s_half, w.0[2] * s_half, c_half];
    (
        Mat3::from_quaternion(quat[0], quat[1], quat[2], quat[3]),
        quat,
    )
}

/// `(1 - cos t)/t²` and `(t - sin t)/t³`, with series near 0.
fn se3_coefficients(t: f64) -> (f64, f64) {
    if t < 1e-4 {
        (0.5 - t * t / 24.0, 1.0 / 6.0 - t * t / 120.0)
    } else {
        ((1.0 - t.cos()) / (t * t), (t - t.sin()) / (t * t * t))
    }
}

/// `q ⊕ v dt`: the configuration reached from `q` moving with velocity `v` for `dt`.
pub fn integrate(model: &Model, q: &[f64], v: &[f64], dt: f64) -> Vec<f64> {
    let mut out = q.to_vec();
    for j in model.joints.iter().filter(|j| j.follows.is_none()) {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.kind {
            JointKind::FreeFlyer => {
                let nu = Vec3::new(v[iv], v[iv + 1], v[iv + 2]).scale(dt);
                let w = Vec3::new(v[iv + 3], v[iv + 4], v[iv + 5]).scale(dt);
                let (_, dq) = exp3(w);
                let (a, b) = se3_coefficients(w.norm());
                let wx = w.skew();
                let vmat = Mat3::identity()
                    .add(&wx.scale(a))
                    .add(&wx.mul(&wx).scale(b));
                let m0 = free_flyer_placement(&q[iq..iq + 7]);
                let p = m0.trans + m0.rot.mul_vec(&vmat.mul_vec(&nu));
                let mut quat = quat_mul([q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]], dq);
                let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
                quat.iter_mut().for_each(|x| *x /= n);
                out[iq..iq + 3].copy_from_slice(&p.0);
                out[iq + 3..iq + 7].copy_from_slice(&quat);
            }
            _ => out[iq] += v[iv] * dt,
        }
    }
    out
}

fn log3(r: &Mat3<f64>) -> Vec3<f64> {
    let m = &r.0;
    let cos_t = ((m[0][0] + m[1][1] + m[2][2] - 1.0) / 2.0).clamp(-1.0, 1.0);
    let t = cos_t.acos();
    let axis_sin = Vec3::new(m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]).scale(0.5);
    if t < 1e-6 {
        return axis_sin;
    }
    if std::f64::consts::PI - t < 1e-6 {
        // Near π: axis from the diagonal.
        let k = (0..3)
            .max_by(|&a, &b| m[a][a].total_cmp(&m[b][b]))
            .unwrap_or(0);
        let mut a = [0.0; 3];
        a[k] = ((m[k][k] - cos_t) / (1.0 - cos_t)).max(0.0).sqrt();
        for i in 0..3 {
            if i != k {
                a[i] = (m[i][k] + m[k][i]) / (2.0 * (1.0 - cos_t) * a[k]);
            }
        }
        return Vec3(a).scale(t);
    }
    axis_sin.scale(t / t.sin())
}

/// The velocity `v` with `integrate(q0, v, 1) = q1`.
pub fn difference(model: &Model, q0: &[f64], q1: &[f64]) -> Vec<f64> {
    let mut v = vec![0.0; model.nv];
    for j in model.joints.iter().filter(|j| j.follows.is_none()) {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.kind {
            JointKind::FreeFlyer => {
                let m0 = free_flyer_placement(&q0[iq..iq + 7]);
                let m1 = free_flyer_placement(&q1[iq..iq + 7]);
                let m = m0.inverse().compose(&m1);
                let w = log3(&m.rot);
                let t = w.norm();
                let wx = w.skew();
                // V⁻¹ = 1 - ½[w] + c [w]², c = (1 - t sin t / (2 (1 - cos t))) / t².
                let c = if t < 1e-4 {
                    1.0 / 12.0 + t * t / 720.0
                } else {
                    (1.0 - t * t.sin() / (2.0 * (1.0 - t.cos()))) / (t * t)
                };
                let vinv = Mat3::identity()
                    .sub(&wx.scale(0.5))
                    .add(&wx.mul(&wx).scale(c));
                let nu = vinv.mul_vec(&m.trans);
                v[iv..iv + 3].copy_from_slice(&nu.0);
                v[iv + 3..iv + 6].copy_from_slice(&w.0);
            }
            _ => v[iv] = q1[iq] - q0[iq],
        }
    }
    v
}
