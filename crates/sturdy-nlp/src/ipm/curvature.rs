//! A certificate that a KKT matrix would have the wrong inertia without its δ_w, found with
//! the factor of the matrix with it.
//!
//! Algorithm IC of IPOPT (Wächter & Biegler 2006, Sec 3.1) factors `K(0)` first at every
//! iteration, where `K(δ) = [[W + Σ + δ I, Jᵀ], [J, −δ_c I]]`, and raises δ_w only when that
//! factor shows too many negative pivots. On the walking tasks most iterations after one that
//! needed δ_w need it again, so that first factorisation is thrown away. The solver now factors
//! `K(δ₁)` first there (δ₁ the δ_w Algorithm IC would try next) and skips `K(0)` when it
//! provably has the wrong inertia; the step is then the one Algorithm IC takes, to the bit,
//! as long as the factorisations' inertias are consistent (near a singular matrix they need
//! not be: docs/solver.md).
//!
//! The proof: with `K(δ₁)` of the right inertia (`J` of full rank, the Hessian block positive
//! definite on `J`'s null space), `K(0)` has the wrong one exactly when some `p` with `J p = 0`
//! has `pᵀ (W + Σ) p < 0`. (With δ_c on the constraint rows, `K(δ)` has the right inertia
//! exactly when `A(δ) = W + Σ + δ I + Jᵀ J / δ_c` is positive definite, by the Schur
//! complement of the constraint block; then the test is `pᵀ A(0) p < 0` for any `p`, and the
//! null space is the limit δ_c → 0.) The primal part of a solve with right-hand side `(x, 0)` is
//! `A(δ₁)⁻¹ x`, whose largest eigenvalues belong to the directions sought (those of `A(δ₁)`
//! below δ₁): a few solves with the factor (a Krylov space) and a Rayleigh–Ritz test find one.
//! The last certificate starts the next search: the negative curvature of one iterate is
//! usually that of the next.

use crate::barrier::dot;
use sturdy_ldl::KktSolver;

/// Krylov steps (solves) before the search gives up and `K(0)` is factored after all.
const STEPS: usize = 4;

/// A direction's curvature counts as negative below `−MARGIN · δ₁ · |p|²`: well clear of
/// rounding, and of a null-space direction that is only nearly in the null space.
const MARGIN: f64 = 1e-3;

/// The search's workspace: the last certificate (the next search's start) and scratch.
#[derive(Default)]
pub(super) struct CurvatureSearch {
    /// The primal part of the last certificate found (empty before the first).
    start: Vec<f64>,
    /// Orthonormal primal directions `q` of the Krylov space, and their products
    /// `((W + Σ) q, J q)`.
    basis: Vec<Vec<f64>>,
    products: Vec<Vec<f64>>,
    /// A right-hand side (or solution) of the whole KKT matrix's order.
    full: Vec<f64>,
    /// The Rayleigh–Ritz matrix and its `LDLᵀ` factor, row-major.
    gram: Vec<f64>,
}

impl CurvatureSearch {
    /// Whether the matrix last factored by `kkt`, `K(δ₁)` of the right inertia with
    /// `delta_w` = δ₁ on the primal rows not `fixed` and `−constraint_shift[r]` (δ_c, or 0) on
    /// the constraint rows, has a direction `p` with `pᵀ A(0) p < 0` (see the module's doc):
    /// then `K(0)` has too many negative eigenvalues. False if none was found within
    /// [`STEPS`] solves (there may be none).
    pub(super) fn proves_negative_curvature(
        &mut self,
        kkt: &mut KktSolver,
        delta_w: f64,
        fixed: &[bool],
        constraint_shift: &[f64],
    ) -> bool {
        let nw = fixed.len();
        let n = kkt.dim();
        self.full.resize(n, 0.0);
        self.basis.resize_with(STEPS, Vec::new);
        self.products.resize_with(STEPS, Vec::new);
        if self.start.len() != nw {
            // No certificate yet: a fixed pseudo-random start (the same in every run).
            self.start = pseudo_random(nw);
        }
        // The Krylov space's next vector: the start, then each solve's primal part.
        let mut next = std::mem::take(&mut self.start);
        let mut found = None;
        let mut k = 0;
        let mut solves = 0;
        for _ in 0..STEPS {
            // Solve K(δ₁) x = (next on the free primal rows, 0).
            let scale = 1.0 / norm(&next).max(f64::MIN_POSITIVE);
            for i in 0..nw {
                self.full[i] = if fixed[i] { 0.0 } else { next[i] * scale };
            }
            self.full[nw..].fill(0.0);
            kkt.solve_unrefined(&mut self.full);
            solves += 1;
            next.clear();
            next.extend_from_slice(&self.full[..nw]);
            // Orthonormalise against the basis (twice: classical Gram–Schmidt loses
            // orthogonality in one pass when the new vector is close to the span).
            let (done, rest) = self.basis.split_at_mut(k);
            let q = &mut rest[0];
            q.clear();
            q.extend_from_slice(&next);
            let length = norm(q);
            for _ in 0..2 {
                for b in done.iter() {
                    let d = dot(q, b);
                    q.iter_mut().zip(b).for_each(|(qi, bi)| *qi -= d * bi);
                }
            }
            let left = norm(q);
            if left.is_nan() || left <= 1e-8 * length {
                // The space is invariant (or the solve broke down): nothing more to find.
                break;
            }
            q.iter_mut().for_each(|qi| *qi /= left);
            // K(δ₁) (q, 0) = ((W + Σ + δ₁ I_free) q, J q): δ₁ q off the free rows.
            self.full[..nw].copy_from_slice(q);
            self.full[nw..].fill(0.0);
            let h = &mut self.products[k];
            h.resize(n, 0.0);
            kkt.multiply(&self.full, h);
            for i in 0..nw {
                if !fixed[i] {
                    h[i] -= delta_w * q[i];
                }
            }
            k += 1;
            if let Some(y) = self.negative_pivot(k, constraint_shift, MARGIN * delta_w) {
                found = Some(y);
                break;
            }
        }
        log::trace!(
            "curvature search: {} after {solves} solves",
            if found.is_some() {
                "negative curvature"
            } else {
                "none"
            }
        );
        match found {
            Some(y) => {
                // The certificate p = Σ y_i q_i starts the next search.
                next.clear();
                next.resize(nw, 0.0);
                for (yi, q) in y.iter().zip(&self.basis) {
                    next.iter_mut().zip(q).for_each(|(p, qi)| *p += yi * qi);
                }
                self.start = next;
                true
            }
            None => {
                // The last solve's direction (inverse iteration's) starts the next search,
                // unless the solve broke down.
                if next.iter().all(|x| x.is_finite()) {
                    self.start = next;
                }
                false
            }
        }
    }

    /// `LDLᵀ` of the Rayleigh–Ritz matrix `G = Qᵀ A(0) Q` of the first `k` basis vectors,
    /// without pivoting (`A`'s term `Jᵀ J / δ_c` only from rows with δ_c > 0: on the others
    /// `J q` is zero to the solves' accuracy). At a pivot `d_j < −margin` (G is then not
    /// positive definite), the coefficients `y = L⁻ᵀ e_j` of a direction with `yᵀ G y = d_j`;
    /// None if every pivot is above `margin`, or at the first that is not.
    fn negative_pivot(
        &mut self,
        k: usize,
        constraint_shift: &[f64],
        margin: f64,
    ) -> Option<Vec<f64>> {
        let nw = self.basis[0].len();
        let g = &mut self.gram;
        g.clear();
        g.resize(k * k, 0.0);
        for i in 0..k {
            for j in 0..=i {
                let (hi, hj) = (&self.products[i], &self.products[j]);
                // Symmetrised: the two products differ by rounding.
                let mut gij =
                    0.5 * (dot(&self.basis[i], &hj[..nw]) + dot(&self.basis[j], &hi[..nw]));
                for (r, &shift) in constraint_shift.iter().enumerate() {
                    if shift < 0.0 {
                        gij -= hi[nw + r] * hj[nw + r] / shift;
                    }
                }
                g[i * k + j] = gij;
            }
        }
        // In place: below the diagonal L (unit diagonal implied), on it D.
        for j in 0..k {
            for c in 0..j {
                let l = g[j * k + c];
                g[j * k + j] -= l * l * g[c * k + c];
            }
            let d = g[j * k + j];
            if d < -margin {
                // Back substitution Lᵀ y = e_j.
                let mut y = vec![0.0; j + 1];
                y[j] = 1.0;
                for i in (0..j).rev() {
                    y[i] = -(i + 1..=j).map(|r| g[r * k + i] * y[r]).sum::<f64>();
                }
                return Some(y);
            }
            if d <= margin {
                return None;
            }
            for i in j + 1..k {
                let mut s = g[i * k + j];
                for c in 0..j {
                    s -= g[i * k + c] * g[j * k + c] * g[c * k + c];
                }
                g[i * k + j] = s / d;
            }
        }
        None
    }
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Entries in `[−½, ½)` from a fixed linear congruential sequence.
fn pseudo_random(n: usize) -> Vec<f64> {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `K(δ) = [[diag(h) + δ I, Jᵀ], [J, 0]]` with `J = [1 1 0]`: the null space is spanned by
    /// `(1, −1, 0)` and `(0, 0, 1)`, so the reduced Hessian is `diag((h₀ + h₁)/2 ·2, h₂)` up to
    /// scaling: `K(0)` has the right inertia exactly when `h₀ + h₁ > 0` and `h₂ > 0`.
    fn factored(h: [f64; 3], delta: f64, delta_c: f64) -> KktSolver {
        let pattern = [(0, 0), (1, 1), (2, 2), (3, 0), (3, 1), (3, 3)];
        let mut kkt = KktSolver::analyze(4, &pattern).unwrap();
        let values = [h[0], h[1], h[2], 1.0, 1.0, 0.0];
        let shift = [delta, delta, delta, -delta_c];
        let inertia = kkt.factorize(&values, &shift).unwrap();
        assert_eq!(
            (inertia.positive, inertia.negative),
            (3, 1),
            "K(δ) of right inertia"
        );
        kkt
    }

    /// `pᵀ A(0) p / pᵀp` for the test matrices: `diag(h) + Jᵀ J / δ_c` (δ_c > 0), or
    /// `diag(h)` with `J p` checked to be zero.
    fn curvature(p: &[f64], h: [f64; 3], delta_c: f64) -> f64 {
        let jp = p[0] + p[1];
        let mut c: f64 = (0..3).map(|i| h[i] * p[i] * p[i]).sum();
        if delta_c > 0.0 {
            c += jp * jp / delta_c;
        } else {
            assert!(jp.abs() < 1e-12 * norm(p), "J p = {jp:e}");
        }
        c / dot(p, p)
    }

    #[test]
    fn finds_the_negative_curvature_that_delta_w_hides_and_none_where_there_is_none() {
        let fixed = [false; 3];
        let free = |h: [f64; 3], delta: f64, delta_c: f64| {
            let mut kkt = factored(h, delta, delta_c);
            let mut search = CurvatureSearch::default();
            let found = search.proves_negative_curvature(&mut kkt, delta, &fixed, &[-delta_c]);
            (found, found.then(|| curvature(&search.start, h, delta_c)))
        };
        // h₂ = −0.5: K(0) has the wrong inertia, along (0, 0, 1); δ = 1 makes it right.
        let (found, c) = free([2.0, 1.0, -0.5], 1.0, 0.0);
        assert!(found && c.unwrap() < 0.0, "{c:?}");
        // h₀ + h₁ = −0.5 < 0 along (1, −1, 0) (h₀ = 1, h₁ = −1.5), h₂ > 0.
        let (found, c) = free([1.0, -1.5, 3.0], 2.0, 0.0);
        assert!(found && c.unwrap() < 0.0, "{c:?}");
        // Negative entries of W off the null space only (h₁ < 0 but h₀ + h₁ > 0, h₂ > 0):
        // K(0) has the right inertia, and no certificate may be found.
        assert_eq!(free([3.0, -1.0, 0.5], 1.0, 0.0), (false, None));
        // With δ_c on the constraint row the test is on diag(h) + Jᵀ J / δ_c (all of R³):
        // diag(1, −1.5, 3) + 10 [1 1 0]ᵀ[1 1 0] is indefinite still, diag(3, −1, 0.5) + 10 (…)
        // positive definite.
        let (found, c) = free([1.0, -1.5, 3.0], 2.0, 0.1);
        assert!(found && c.unwrap() < 0.0, "{c:?}");
        assert_eq!(free([3.0, -1.0, 0.5], 1.0, 0.1), (false, None));
        // A fixed variable's row has no δ_w to remove: with h₂'s row fixed (its 1 is part of
        // K(0) too) the curvature left is positive.
        let mut kkt = factored([2.0, 1.0, -0.5], 1.0, 0.0);
        let mut search = CurvatureSearch::default();
        let fixed_last = [false, false, true];
        assert!(!search.proves_negative_curvature(&mut kkt, 1.0, &fixed_last, &[0.0]));
    }
}
