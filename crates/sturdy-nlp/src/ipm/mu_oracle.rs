//! The quality-function oracle of the adaptive barrier update (Nocedal, Wächter and Waltz
//! 2009, Sec 4; IPOPT's `mu_oracle quality-function`): a model of the optimality error after
//! a step as a function of the centring factor σ, and its minimisation over σ. The probing
//! oracle (Mehrotra's rule) is a few lines of barrier_update.rs (`Ipm::choose_mu`).

use crate::barrier::Bounds;

/// The quality function of the adaptive barrier update (Nocedal, Wächter and Waltz 2009, Sec
/// 4; IPOPT's `mu_oracle quality-function` with its defaults: squared 2-norms, no centrality
/// term): for a centring factor σ, the step `aff + σ cen` is cut to the boundary, and the
/// optimality error after it is modelled as `(1 − α_du)² ‖∇L‖² + (1 − α_pr)² ‖c‖²` (each
/// averaged over its entries) plus the mean squared complementarity of the trial point.
#[derive(Default)]
pub(super) struct QualityModel {
    /// Per bound with a barrier term: its slack `s` and multiplier `z`, and the steps of both
    /// for the affine-scaling direction and per unit of σ (upper bounds with the slack's sign,
    /// so that both kinds read alike: `dz = σ avg / s − z − (z / s) ds`).
    s: Vec<f64>,
    z: Vec<f64>,
    ds_aff: Vec<f64>,
    ds_cen: Vec<f64>,
    dz_aff: Vec<f64>,
    dz_cen: Vec<f64>,
    /// Average complementarity at the current point.
    avg: f64,
    pub(super) tau: f64,
    /// Mean squared dual and primal infeasibility at the current point.
    pub(super) dual: f64,
    pub(super) primal: f64,
}

impl QualityModel {
    /// Loads the current point, its affine-scaling primal step `aff` (μ = 0) and its centring
    /// step `cen` (the step for μ = `avg` minus `aff`). The buffers keep their capacity.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn load(
        &mut self,
        w: &[f64],
        z_l: &[f64],
        z_u: &[f64],
        b: &Bounds,
        aff: &[f64],
        cen: &[f64],
        avg: f64,
    ) {
        for v in [
            &mut self.s,
            &mut self.z,
            &mut self.ds_aff,
            &mut self.ds_cen,
            &mut self.dz_aff,
            &mut self.dz_cen,
        ] {
            v.clear();
        }
        let mut push = |s: f64, z: f64, ds_aff: f64, ds_cen: f64| {
            self.s.push(s);
            self.z.push(z);
            self.ds_aff.push(ds_aff);
            self.ds_cen.push(ds_cen);
            self.dz_aff.push(-z - z / s * ds_aff);
            self.dz_cen.push(avg / s - z / s * ds_cen);
        };
        for i in 0..w.len() {
            if b.has_lower[i] {
                push(w[i] - b.lower[i], z_l[i], aff[i], cen[i]);
            }
            if b.has_upper[i] {
                push(b.upper[i] - w[i], z_u[i], -aff[i], -cen[i]);
            }
        }
        self.avg = avg;
    }

    /// The modelled optimality error after the step for μ = σ · `avg`.
    fn quality(&self, sigma: f64) -> f64 {
        let tau = self.tau;
        // The fractions to the boundary, in lanes: a minimum does not depend on the order it is
        // taken in, and selects instead of branches on the steps' signs let the loop run in
        // vector registers (the result is the plain loop's, to the bit).
        const LANES: usize = 8;
        let (mut pr, mut du) = ([1.0f64; LANES], [1.0f64; LANES]);
        // (Divided for every entry and then selected, and the minimum as a comparison, which
        // is `f64::min` wherever a NaN cannot be the running minimum: what lets the compiler
        // use vector instructions.)
        let ratio = |x: f64, dx: f64| {
            let r = -tau * x / dx;
            if dx < 0.0 {
                r
            } else {
                1.0
            }
        };
        let min = |m: f64, r: f64| if r < m { r } else { m };
        let n = self.s.len();
        let whole = n - n % LANES;
        for c in (0..whole).step_by(LANES) {
            // Slices of exactly LANES entries: one bounds check per chunk, none per lane.
            let lanes = c..c + LANES;
            let (s, z) = (&self.s[lanes.clone()], &self.z[lanes.clone()]);
            let (ds_aff, ds_cen) = (&self.ds_aff[lanes.clone()], &self.ds_cen[lanes.clone()]);
            let (dz_aff, dz_cen) = (&self.dz_aff[lanes.clone()], &self.dz_cen[lanes]);
            for l in 0..LANES {
                let ds = ds_aff[l] + sigma * ds_cen[l];
                let dz = dz_aff[l] + sigma * dz_cen[l];
                pr[l] = min(pr[l], ratio(s[l], ds));
                du[l] = min(du[l], ratio(z[l], dz));
            }
        }
        for i in whole..n {
            let ds = self.ds_aff[i] + sigma * self.ds_cen[i];
            let dz = self.dz_aff[i] + sigma * self.dz_cen[i];
            pr[0] = min(pr[0], ratio(self.s[i], ds));
            du[0] = min(du[0], ratio(self.z[i], dz));
        }
        let a_pr = pr.iter().fold(1.0f64, |a, &b| min(a, b));
        let a_du = du.iter().fold(1.0f64, |a, &b| min(a, b));
        let mut compl = 0.0;
        for i in 0..self.s.len() {
            let ds = self.ds_aff[i] + sigma * self.ds_cen[i];
            let dz = self.dz_aff[i] + sigma * self.dz_cen[i];
            let p = (self.s[i] + a_pr * ds) * (self.z[i] + a_du * dz);
            compl += p * p;
        }
        let nz = self.s.len().max(1) as f64;
        (1.0 - a_du).powi(2) * self.dual + (1.0 - a_pr).powi(2) * self.primal + compl / nz
    }

    /// σ minimising the quality function over `[σ_min, σ_max]` (bounded by `mu_lo, mu_hi`), as
    /// IPOPT: which side of σ = 1 it decreases towards, then a golden-section search there (at
    /// most 8 sections, down to a relative width of 1e-2).
    pub(super) fn minimise(&self, sigma_min: f64, sigma_max: f64, mu_lo: f64, mu_hi: f64) -> f64 {
        const TOL: f64 = 1e-2;
        let below = 1.0 - TOL;
        let (q1, q_below) = (self.quality(1.0), self.quality(below));
        // The interval, and the quality at its ends where already known.
        let (mut lo, mut up, mut q_lo, mut q_up);
        if q_below > q1 {
            (lo, up) = (1.0, sigma_max.min(mu_hi / self.avg));
            if lo >= up {
                return up;
            }
            (q_lo, q_up) = (Some(q1), None);
        } else {
            lo = sigma_min.max(mu_lo / self.avg);
            up = lo.max(below).min(mu_hi / self.avg);
            if lo >= up {
                return lo;
            }
            (q_lo, q_up) = (None, Some(q_below));
        }
        let (lo0, up0) = (lo, up);
        let g = 0.5 * (3.0 - 5f64.sqrt());
        let (mut mid1, mut mid2) = (lo + g * (up - lo), lo + (1.0 - g) * (up - lo));
        let (mut q_mid1, mut q_mid2) = (self.quality(mid1), self.quality(mid2));
        let mut sections = 0;
        while up - lo >= TOL * up && sections < 8 {
            sections += 1;
            if q_mid1 > q_mid2 {
                (lo, mid1, q_mid1) = (mid1, mid2, q_mid2);
                mid2 = lo + (1.0 - g) * (up - lo);
                q_mid2 = self.quality(mid2);
            } else {
                (up, mid2, q_mid2) = (mid2, mid1, q_mid1);
                mid1 = lo + g * (up - lo);
                q_mid1 = self.quality(mid1);
            }
        }
        let (mut sigma, q) = if q_mid1 < q_mid2 {
            (mid1, q_mid1)
        } else {
            (mid2, q_mid2)
        };
        // An end of the interval that the search never moved away from may be better still.
        if up == up0 {
            if self.quality_or(q_up.take(), up) < q {
                sigma = up;
            }
        } else if lo == lo0 && self.quality_or(q_lo.take(), lo) < q {
            sigma = lo;
        }
        sigma
    }

    fn quality_or(&self, known: Option<f64>, sigma: f64) -> f64 {
        known.unwrap_or_else(|| self.quality(sigma))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quality function as first written: one loop with branches. The lanes must give its
    /// value to the bit, for any number of entries (whole chunks and a tail) and any signs.
    fn plain_quality(m: &QualityModel, sigma: f64) -> f64 {
        let (mut a_pr, mut a_du) = (1.0f64, 1.0f64);
        for i in 0..m.s.len() {
            let ds = m.ds_aff[i] + sigma * m.ds_cen[i];
            let dz = m.dz_aff[i] + sigma * m.dz_cen[i];
            if ds < 0.0 {
                a_pr = a_pr.min(-m.tau * m.s[i] / ds);
            }
            if dz < 0.0 {
                a_du = a_du.min(-m.tau * m.z[i] / dz);
            }
        }
        let mut compl = 0.0;
        for i in 0..m.s.len() {
            let ds = m.ds_aff[i] + sigma * m.ds_cen[i];
            let dz = m.dz_aff[i] + sigma * m.dz_cen[i];
            let p = (m.s[i] + a_pr * ds) * (m.z[i] + a_du * dz);
            compl += p * p;
        }
        let nz = m.s.len().max(1) as f64;
        (1.0 - a_du).powi(2) * m.dual + (1.0 - a_pr).powi(2) * m.primal + compl / nz
    }

    #[test]
    fn the_lanes_give_the_plain_loops_quality_to_the_bit() {
        // A small linear congruential generator: values of both signs, some steps exactly 0.
        let mut state = 12345u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in [0, 1, 7, 8, 9, 64, 1001] {
            let mut m = QualityModel {
                tau: 0.99,
                dual: 0.3,
                primal: 0.7,
                avg: 0.1,
                ..Default::default()
            };
            for i in 0..n {
                m.s.push(1e-3 + next().abs());
                m.z.push(1e-3 + next().abs());
                let step = |x: f64| if i % 5 == 0 { 0.0 } else { x * 10.0 };
                m.ds_aff.push(step(next()));
                m.ds_cen.push(step(next()));
                m.dz_aff.push(step(next()));
                m.dz_cen.push(step(next()));
            }
            for sigma in [0.0, 1e-3, 0.5, 1.0, 7.0] {
                assert_eq!(
                    m.quality(sigma).to_bits(),
                    plain_quality(&m, sigma).to_bits(),
                    "n = {n}, σ = {sigma}"
                );
            }
        }
    }
}
