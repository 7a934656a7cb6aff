//! The filter line search (Wächter & Biegler 2006, Sec 2.3): the reference point of a search,
//! the filter's acceptance test of a trial point, IPOPT's watchdog, and the fraction-to-the-
//! boundary rule (Eq 15) that bounds the step lengths.

use crate::barrier::{barrier, norm_1, Bounds};
use crate::constants::C;
use crate::problem::EvalError;
use crate::scaled::Nlp;

/// The line search's reference point: its violation θ, barrier objective φ and directional
/// derivative ∇φᵀd along the search direction.
#[derive(Clone, Copy, Default)]
pub(crate) struct Reference {
    pub(crate) theta: f64,
    pub(crate) phi: f64,
    pub(crate) grad_phi_d: f64,
}

/// The filter line search's acceptance test (Sec 2.3) of a trial point with violation
/// `theta_t` and barrier objective `phi_t`, reached with step `alpha`, against the reference
/// point: `Some(augment the filter?)` when acceptable.
pub(crate) fn filter_test(
    theta_t: f64,
    phi_t: f64,
    alpha: f64,
    filter: &[(f64, f64)],
    r: Reference,
    (theta_min, theta_max): (f64, f64),
) -> Option<bool> {
    if !phi_t.is_finite()
        || theta_t > theta_max
        || filter.iter().any(|&(ft, fp)| theta_t >= ft && phi_t >= fp)
    {
        return None;
    }
    let switching = r.grad_phi_d < 0.0
        && alpha * (-r.grad_phi_d).powf(C.s_phi) > C.delta * r.theta.powf(C.s_theta);
    if r.theta <= theta_min && switching {
        (phi_t <= r.phi + C.eta_phi * alpha * r.grad_phi_d).then_some(false)
    } else {
        (theta_t <= (1.0 - C.gamma_theta) * r.theta || phi_t <= r.phi - C.gamma_phi * r.theta)
            .then_some(true)
    }
}

/// IPOPT's watchdog (Chamberlain et al.'s non-monotone technique): after
/// `WATCHDOG_TRIGGER` line searches in a row that had to shorten the step, the full step is
/// taken without the acceptance test for up to `WATCHDOG_TRIALS` iterations; if none of them
/// reaches a point acceptable against the point where the watchdog started, the iterate goes
/// back there and a normal line search follows along that point's direction.
pub(crate) struct Watchdog {
    pub(crate) active: bool,
    pub(crate) trials: usize,
    pub(crate) mu: f64,
    pub(crate) reference: Reference,
    pub(crate) alpha_max: f64,
    pub(crate) alpha_du: f64,
    pub(crate) f: f64,
    pub(crate) w: Vec<f64>,
    pub(crate) c: Vec<f64>,
    pub(crate) y: Vec<f64>,
    pub(crate) z_l: Vec<f64>,
    pub(crate) z_u: Vec<f64>,
    pub(crate) dw: Vec<f64>,
    pub(crate) dy: Vec<f64>,
    pub(crate) dzl: Vec<f64>,
    pub(crate) dzu: Vec<f64>,
}

impl Watchdog {
    /// Puts the iterate back where the watchdog started.
    pub(crate) fn restore_point(
        &self,
        w: &mut [f64],
        c: &mut [f64],
        y: &mut [f64],
        z_l: &mut [f64],
        z_u: &mut [f64],
    ) -> f64 {
        w.copy_from_slice(&self.w);
        c.copy_from_slice(&self.c);
        y.copy_from_slice(&self.y);
        z_l.copy_from_slice(&self.z_l);
        z_u.copy_from_slice(&self.z_u);
        self.f
    }
}

pub(crate) const WATCHDOG_TRIGGER: usize = 10;
pub(crate) const WATCHDOG_TRIALS: usize = 3;

/// The largest primal step in (0, 1] that keeps every bounded component a fraction `τ` of its
/// distance away from its bound (Eq 15).
pub(crate) fn primal_fraction_to_boundary(w: &[f64], dw: &[f64], b: &Bounds, tau: f64) -> f64 {
    let mut alpha = 1.0f64;
    for i in 0..w.len() {
        if b.has_lower[i] && dw[i] < 0.0 {
            alpha = alpha.min(-tau * (w[i] - b.lower[i]) / dw[i]);
        }
        if b.has_upper[i] && dw[i] > 0.0 {
            alpha = alpha.min(tau * (b.upper[i] - w[i]) / dw[i]);
        }
    }
    alpha
}

/// The largest α in (0, 1] keeping `v + α dv >= (1 - τ) v` for the positive `v` (Eq 15).
pub(crate) fn fraction_to_boundary(v: &[f64], dv: &[f64], tau: f64) -> f64 {
    let mut alpha = 1.0f64;
    for (&vi, &di) in v.iter().zip(dv) {
        if di < 0.0 {
            alpha = alpha.min(-tau * vi / di);
        }
    }
    alpha
}

/// A trial point of the line search (or of a correction, the watchdog or the soft restoration
/// step): `w + α d` and its constraint values, in buffers reused from iteration to iteration.
pub(crate) struct TrialPoint {
    pub(crate) w: Vec<f64>,
    pub(crate) c: Vec<f64>,
}

impl TrialPoint {
    /// Sets the point to `w + α d` and evaluates it: its objective, violation θ (1-norm) and
    /// barrier objective φ_μ, or the error of an evaluation.
    pub(crate) fn evaluate(
        &mut self,
        nlp: &mut Nlp<'_>,
        w: &[f64],
        d: &[f64],
        alpha: f64,
        bounds: &Bounds,
        mu: f64,
    ) -> Result<(f64, f64, f64), EvalError> {
        for ((t, &wi), &di) in self.w.iter_mut().zip(w).zip(d) {
            *t = wi + alpha * di;
        }
        let f = nlp.objective(&self.w)?;
        nlp.residual(&self.w, &mut self.c)?;
        Ok((f, norm_1(&self.c), barrier(f, &self.w, bounds, mu)))
    }
}
