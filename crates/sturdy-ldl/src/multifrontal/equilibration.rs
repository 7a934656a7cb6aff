use super::*;

impl Multifrontal {
    /// Ruiz's symmetric equilibration, three sweeps: `S ← S / sqrt(max |row of S K S|)`.
    /// Inertia is unchanged (a congruence), and the threshold and null-pivot tests become
    /// independent of how the rows happen to be scaled (MUMPS and MA57 scale too). Leaves the
    /// values in the factor's order in `permuted`, not yet scaled: the fronts scale their own
    /// entries as they assemble them (in parallel).
    pub(super) fn equilibrate(&mut self, values: &[f64]) {
        // The values in the permuted order once, then sweeps over contiguous arrays.
        self.permuted.clear();
        self.permuted.extend(self.a_src.iter().map(|&k| values[k]));
        self.row_scale.fill(1.0);
        let (t, permuted, split) = (&self.tree, &self.permuted[..], self.equilibrate_split);
        let parallel = split > 0;
        for sweep in 0..3 {
            // Each half of the columns takes the row maxima of its entries; the maximum of
            // the two is the whole's, whatever the order (NaN is skipped either way).
            let halves = (&mut self.row_max[..], &mut self.row_max2[..]);
            // At the first sweep S = I: the products with 1 are exact, so they are skipped.
            let sweep_halves = if sweep == 0 {
                row_maxima_in_halves::<true>
            } else {
                row_maxima_in_halves::<false>
            };
            sweep_halves(parallel, t, permuted, &self.row_scale, split, halves);
            for ((s, &r1), &r2) in self
                .row_scale
                .iter_mut()
                .zip(&self.row_max)
                .zip(&self.row_max2)
            {
                let r = r1.max(r2);
                if r > 0.0 && r.is_finite() {
                    *s /= r.sqrt();
                }
            }
        }
    }
}

/// [`row_maxima`] of the columns `..split` into the first buffer and of `split..` into the
/// second, on two threads with `parallel`.
pub(super) fn row_maxima_in_halves<const UNIT: bool>(
    parallel: bool,
    t: &Tree,
    values: &[f64],
    scale: &[f64],
    split: usize,
    (first, second): (&mut [f64], &mut [f64]),
) {
    parallel::both(
        parallel,
        || row_maxima::<UNIT>(t, values, scale, 0..split, first),
        || row_maxima::<UNIT>(t, values, scale, split..t.n, second),
    );
}

/// The largest `|s_i a_ij s_j|` of each row `i` over the entries of columns `cols` of the
/// permuted lower triangle (with `UNIT`, `s = 1`), into `out` (all rows; zero where none).
pub(super) fn row_maxima<const UNIT: bool>(
    t: &Tree,
    values: &[f64],
    scale: &[f64],
    cols: std::ops::Range<usize>,
    out: &mut [f64],
) {
    out.fill(0.0);
    parallel::vectorized(RowMaxima::<UNIT> {
        t,
        values,
        scale,
        cols,
        out,
    });
}

/// [`row_maxima`]'s loop as a [`parallel::Kernel`].
struct RowMaxima<'a, const UNIT: bool> {
    t: &'a Tree,
    values: &'a [f64],
    scale: &'a [f64],
    cols: std::ops::Range<usize>,
    out: &'a mut [f64],
}

impl<const UNIT: bool> parallel::Kernel for RowMaxima<'_, UNIT> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let RowMaxima {
            t,
            values,
            scale,
            cols,
            out,
        } = self;
        for col in cols {
            let range = t.a_col_ptr[col]..t.a_col_ptr[col + 1];
            let sc = scale[col];
            // Column `col`'s own maximum in a register: its rows are all at or below it.
            let mut col_max = out[col];
            for (&row, &a) in t.a_row[range.clone()].iter().zip(&values[range]) {
                let v = if UNIT {
                    a.abs()
                } else {
                    (a * scale[row] * sc).abs()
                };
                out[row] = out[row].max(v);
                col_max = col_max.max(v);
            }
            out[col] = out[col].max(col_max);
        }
    }
}
