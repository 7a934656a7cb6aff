//! Collocation on the configuration manifold, generic over the scalar (so that the very same
//! code is traced into the NLP and evaluated in f64).
//!
//! A collocation scheme moves a configuration by a displacement `ξ` in the tangent space (for
//! the constant-acceleration scheme `ξ = h v₀ + h²/2 a₀`). For scalar joints `q₁ = q₀ + ξ`; for
//! a free-flyer `q₁ = q₀ ⊕ ξ = M₀ · exp(ξ)` on SE(3), as Pinocchio's `integrate` defines it. The defect
//! [`configuration_defect`] has one row per velocity coordinate (the dimension of the
//! tangent space), zero exactly where the scheme holds:
//!
//! - translation: `R₀ᵀ (p₁ − p₀) − V(ω) ν`, the step in the start frame against the SE(3)
//!   exponential's (`ξ = (ν, ω)`, `V(ω) = 1 + a(θ)[ω]× + b(θ)[ω]×²`);
//! - rotation: `2 vec((q₀ ⊗ exp(ω))⁻¹ ⊗ q₁)`, twice the vector part of the error quaternion
//!   (the error angle to first order).
//!
//! The exponential's coefficients `sin(θ/2)/θ`, `cos(θ/2)`, `a(θ) = (1 − cos θ)/θ²` and
//! `b(θ) = (θ − sin θ)/θ³` are even functions of `θ = |ω|`, written as their Taylor
//! polynomials in `θ²` ([`SERIES_TERMS`] terms): no square root, no branch on `θ = 0` (a traced
//! scalar has no value to branch on), and accurate to 1e-15 up to `θ = 2` rad per interval,
//! far beyond what a trajectory turns between two knots.
//!
//! With the defect the quaternion's norm is a variable of its own: [`quaternion_norms`] gives
//! the rows `|quat|² − 1` that fix it.

use crate::{JointKind, Model};
use sturdy_spatial::{Mat3, Real, Vec3};

/// Terms of each series: the first omitted is below 1e-15 for `θ ≤ 2` rad.
pub const SERIES_TERMS: usize = 12;

/// `Σ_n c_n x^n` with `c_n = sign^n / denominator(n)`, by Horner's rule.
fn series<T: Real>(x: T, coefficient: impl Fn(usize) -> f64) -> T {
    let mut s = T::from_f64(coefficient(SERIES_TERMS - 1));
    for n in (0..SERIES_TERMS - 1).rev() {
        s = s * x + T::from_f64(coefficient(n));
    }
    s
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

fn alternating(n: usize) -> f64 {
    if n % 2 == 0 {
        1.0
    } else {
        -1.0
    }
}

/// `(sin(θ/2)/θ, cos(θ/2), (1 − cos θ)/θ², (θ − sin θ)/θ³)` at `x = θ²`.
fn exp_coefficients<T: Real>(x: T) -> [T; 4] {
    let p = |n: usize| 2f64.powi(2 * n as i32);
    [
        series(x, |n| alternating(n) / (2.0 * p(n) * factorial(2 * n + 1))),
        series(x, |n| alternating(n) / (p(n) * factorial(2 * n))),
        series(x, |n| alternating(n) / factorial(2 * n + 2)),
        series(x, |n| alternating(n) / factorial(2 * n + 3)),
    ]
}

/// Quaternion product `a ⊗ b`, `(x, y, z, w)`.
pub(crate) fn quat_mul<T: Real>(a: [T; 4], b: [T; 4]) -> [T; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

fn conj<T: Real>(q: [T; 4]) -> [T; 4] {
    [-q[0], -q[1], -q[2], q[3]]
}

/// The defect of `q₁ = q₀ ⊕ ξ`, one row per velocity coordinate (module docs).
pub fn configuration_defect<T: Real>(model: &Model, q0: &[T], q1: &[T], xi: &[T]) -> Vec<T> {
    let mut rows = Vec::with_capacity(model.nv);
    for j in model.joints.iter().filter(|j| j.follows.is_none()) {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match j.kind {
            JointKind::FreeFlyer => rows.extend(free_flyer_defect(
                &q0[iq..iq + 7],
                &q1[iq..iq + 7],
                &xi[iv..iv + 6],
            )),
            _ => rows.push(q1[iq] - q0[iq] - xi[iv]),
        }
    }
    rows
}

fn free_flyer_defect<T: Real>(q0: &[T], q1: &[T], xi: &[T]) -> [T; 6] {
    let nu = Vec3([xi[0], xi[1], xi[2]]);
    let w = Vec3([xi[3], xi[4], xi[5]]);
    let [s_half, c_half, a, b] = exp_coefficients(w.dot(&w));
    let quat0 = [q0[3], q0[4], q0[5], q0[6]];
    let r0 = Mat3::from_quaternion(quat0[0], quat0[1], quat0[2], quat0[3]);
    let step = Vec3([q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]]);
    let wx = w.skew();
    let v_nu = nu + wx.mul_vec(&nu).scale(a) + wx.mul_vec(&wx.mul_vec(&nu)).scale(b);
    let t = r0.tr_mul_vec(&step) - v_nu;
    let delta = [w[0] * s_half, w[1] * s_half, w[2] * s_half, c_half];
    let reached = quat_mul(quat0, delta);
    let e = quat_mul(conj(reached), [q1[3], q1[4], q1[5], q1[6]]);
    let two = T::from_f64(2.0);
    [t[0], t[1], t[2], two * e[0], two * e[1], two * e[2]]
}

/// `|quat|² − 1` for each free-flyer's quaternion in `q` (in joint order).
pub fn quaternion_norms<T: Real>(model: &Model, q: &[T]) -> Vec<T> {
    model
        .joints
        .iter()
        .filter(|j| j.kind == JointKind::FreeFlyer)
        .map(|j| {
            let quat = &q[j.idx_q + 3..j.idx_q + 7];
            quat.iter().fold(T::zero(), |s, &x| s + x * x) - T::one()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModelOptions;
    use crate::{difference, integrate, load_urdf_file, random_configuration, FloatingBase};

    fn biped() -> Model {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/biped3d.urdf");
        load_urdf_file(path, ModelOptions::with_base(FloatingBase::FreeFlyer)).unwrap()
    }

    #[test]
    fn the_series_equal_the_closed_forms_up_to_two_radians() {
        for theta in [0.0, 1e-8, 1e-3, 0.1, 0.5, 1.0, 2.0] {
            let got = exp_coefficients(theta * theta);
            let t2 = theta * theta;
            // Below 1e-2 the closed forms lose their digits (cancellation): two Taylor terms.
            let want = if theta < 1e-2 {
                [
                    0.5 - t2 / 48.0,
                    1.0 - t2 / 8.0,
                    0.5 - t2 / 24.0,
                    1.0 / 6.0 - t2 / 120.0,
                ]
            } else {
                [
                    (theta / 2.0).sin() / theta,
                    (theta / 2.0).cos(),
                    (1.0 - theta.cos()) / (theta * theta),
                    (theta - theta.sin()) / (theta * theta * theta),
                ]
            };
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-14, "θ = {theta}: {g} vs {w}");
            }
        }
    }

    #[test]
    fn the_defect_vanishes_on_the_closed_form_integrate_and_measures_its_log() {
        let model = biped();
        let mut seed = 11u64;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..50 {
            let q0 = random_configuration(&model, &mut uniform);
            let xi: Vec<f64> = (0..model.nv).map(|_| 2.0 * uniform() - 1.0).collect();
            let q1 = integrate(&model, &q0, &xi, 1.0);
            let d = configuration_defect(&model, &q0, &q1, &xi);
            assert!(d.iter().all(|x| x.abs() < 1e-12), "{d:?}");
            // Off the step, the defect is the error's log to first order.
            let err: Vec<f64> = (0..model.nv)
                .map(|_| 1e-5 * (2.0 * uniform() - 1.0))
                .collect();
            let q1e = integrate(&model, &q1, &err, 1.0);
            let d = configuration_defect(&model, &q0, &q1e, &xi);
            let log = difference(&model, &integrate(&model, &q0, &xi, 1.0), &q1e);
            // The translation rows are in the start frame, the log's in the reached one: equal
            // for the rotation rows and for the scalar joints, to first order.
            for i in 3..model.nv {
                assert!(
                    (d[i] - log[i]).abs() < 1e-9,
                    "row {i}: {} vs {}",
                    d[i],
                    log[i]
                );
            }
            let norms = quaternion_norms(&model, &q1);
            assert!(norms[0].abs() < 1e-14);
        }
    }
}
