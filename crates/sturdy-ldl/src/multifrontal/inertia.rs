use super::*;

/// A pivot of the equilibrated matrix (whose rows have largest entries near 1) smaller than
/// this is counted by [`Multifrontal::tiny_pivots`]: rounding noise around zero, if the matrix
/// is singular to working precision, or a genuinely tiny diagonal (a barrier term of a variable
/// running off to infinity).
pub(super) const TINY_PIVOT: f64 = 1e-15;

impl Multifrontal {
    /// Inertia of `D`: a 1x1 block by its sign, a 2x2 block by its determinant's sign (both
    /// of the trace's sign when positive, one of each when negative); and the tiny pivots.
    pub(super) fn inertia(&mut self) -> Inertia {
        let mut inertia = Inertia::default();
        self.tiny_pivots = 0;
        for w in &self.workers {
            w.count_inertia(&mut inertia, &mut self.tiny_pivots);
        }
        inertia
    }

    /// Pivots of the last factorisation below [`TINY_PIVOT`] (for a 2x2 block: its
    /// determinant over its largest entry, about its smaller eigenvalue).
    pub(crate) fn tiny_pivots(&self) -> usize {
        self.tiny_pivots
    }
}

impl Worker {
    /// Adds the inertia of this worker's `D` blocks to `inertia`, and its tiny pivots to
    /// `tiny`.
    pub(super) fn count_inertia(&self, inertia: &mut Inertia, tiny: &mut usize) {
        let mut i = 0;
        while i < self.d_diag.len() {
            if self.d_off[i] == 0.0 {
                inertia.count_pivot(self.d_diag[i]);
                *tiny += usize::from(self.d_diag[i].abs() < TINY_PIVOT);
                i += 1;
            } else {
                let (a, b, c) = (self.d_diag[i], self.d_off[i], self.d_diag[i + 1]);
                let det = a * c - b * b;
                let big = a.abs().max(b.abs()).max(c.abs());
                *tiny += usize::from(det.abs() < TINY_PIVOT * big);
                if !det.is_finite() || det == 0.0 {
                    inertia.zero += 2;
                } else if det < 0.0 {
                    inertia.positive += 1;
                    inertia.negative += 1;
                } else if a + c > 0.0 {
                    inertia.positive += 2;
                } else {
                    inertia.negative += 2;
                }
                i += 2;
            }
        }
    }
}
