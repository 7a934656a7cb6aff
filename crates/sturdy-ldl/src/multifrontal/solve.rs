use super::*;

impl Multifrontal {
    /// Solves `K x = b` in place with the last factorisation.
    pub(crate) fn solve(&mut self, b: &mut [f64]) {
        self.solve_columns::<1>([b]);
    }

    /// Solves `K x = b` for two right-hand sides at once, in place: one pass over the factor
    /// for both. Each column's result is the one [`Multifrontal::solve`] gives it alone, to the
    /// bit (the same operations in the same order, per column).
    pub(crate) fn solve_two(&mut self, b1: &mut [f64], b2: &mut [f64]) {
        self.solve_columns::<2>([b1, b2]);
    }

    /// `K` right-hand sides, interleaved in the scratch (`x[K i..K i + K]` holds row `i` of all
    /// of them) so that each entry of `L` is loaded once for all.
    pub(super) fn solve_columns<const K: usize>(&mut self, b: [&mut [f64]; K]) {
        let n = self.tree.n;
        self.x.resize(n * K, 0.0);
        for i in 0..n {
            for (r, br) in b.iter().enumerate() {
                self.x[K * i + r] = br[self.forward[i]] * self.row_scale[i];
            }
        }
        // Each front's rows are gathered into a dense block, solved with its dense columns
        // (contiguous inner loops), and scattered back.
        self.local_rhs.resize(self.max_front * K, 0.0);
        // Forward on this thread: running the subtrees in parallel here too needs the top's
        // rows that they update replayed in the one-thread order, which costs about what it
        // saves (docs/solver.md).
        for f in &self.fronts {
            let w = &self.workers[f.worker];
            forward_front::<K>(f, w, &mut self.x, &mut self.local_rhs);
        }
        if !self.tree.schedule.parallel.is_empty() && parallel::available() {
            self.backward_in_parallel::<K>();
        } else {
            for f in self.fronts.iter().rev() {
                let w = &self.workers[f.worker];
                backward_front::<K>(f, w, &mut self.x, &mut self.local_rhs);
            }
        }
        let x = &self.x;
        for (r, br) in b.into_iter().enumerate() {
            for i in 0..n {
                br[self.forward[i]] = x[K * i + r] * self.row_scale[i];
            }
        }
    }

    /// The backward solve, the top first, then the parallel workers' subtrees at the same
    /// time, each on its own copy of `x` (a front writes only its pivots' rows and reads
    /// only its ancestors'), whose pivot rows are then copied back.
    pub(super) fn backward_in_parallel<const K: usize>(&mut self) {
        let (schedule, fronts, workers) = (&self.tree.schedule, &self.fronts, &self.workers);
        self.solve_scratch
            .resize_with(schedule.parallel.len(), Default::default);
        for &s in schedule.top.iter().rev() {
            let f = &fronts[s];
            backward_front::<K>(f, &workers[f.worker], &mut self.x, &mut self.local_rhs);
        }
        let shared = &self.x[..];
        let local_len = self.local_rhs.len();
        parallel::for_each(&mut self.solve_scratch, |id, sc| {
            sc.x.clear();
            sc.x.extend_from_slice(shared);
            sc.local.resize(local_len, 0.0);
            for &s in schedule.parallel[id].iter().rev() {
                let f = &fronts[s];
                backward_front::<K>(f, &workers[f.worker], &mut sc.x, &mut sc.local);
            }
        });
        copy_pivot_rows::<K>(&self.solve_scratch, schedule, fronts, workers, &mut self.x);
    }
}

/// A parallel worker's scratch for the backward solve: its copy of the right-hand sides and
/// one front's rows of them.
#[derive(Default)]
pub(super) struct SolveScratch {
    x: Vec<f64>,
    local: Vec<f64>,
}

/// The forward solve of one front, in place on `x` (interleaved, `K` right-hand sides):
/// `L y = b` on its rows, then, its pivots being final (no later front touches a pivot row),
/// `D z = y` on them.
pub(super) fn forward_front<const K: usize>(
    f: &FrontFactor,
    w: &Worker,
    x: &mut [f64],
    local: &mut [f64],
) {
    let rows = &w.rows[f.rows_start..f.rows_start + f.m];
    let local = &mut local[..f.m * K];
    for (l, &r) in local.chunks_exact_mut(K).zip(rows) {
        l.copy_from_slice(&x[K * r..K * r + K]);
    }
    for j in 0..f.npiv {
        let mut yj = [0.0f64; K];
        yj.copy_from_slice(&local[K * j..K * j + K]);
        if yj.iter().all(|&y| y == 0.0) {
            continue;
        }
        let start = f.l_start + column_offset(f.m, j);
        let l = &w.l[start..start + f.m - j - 1];
        for (xi, &li) in local[K * (j + 1)..].chunks_exact_mut(K).zip(l) {
            for (xr, &y) in xi.iter_mut().zip(&yj) {
                *xr -= li * y;
            }
        }
    }
    let mut j = 0;
    while j < f.npiv {
        let off = w.d_off[f.d_start + j];
        if off == 0.0 {
            let d = w.d_diag[f.d_start + j];
            for y in &mut local[K * j..K * j + K] {
                *y /= d;
            }
            j += 1;
        } else {
            let (a, c) = (w.d_diag[f.d_start + j], w.d_diag[f.d_start + j + 1]);
            let det = a * c - off * off;
            for r in 0..K {
                let (y1, y2) = (local[K * j + r], local[K * (j + 1) + r]);
                local[K * j + r] = (c * y1 - off * y2) / det;
                local[K * (j + 1) + r] = (a * y2 - off * y1) / det;
            }
            j += 2;
        }
    }
    for (&r, v) in rows.iter().zip(local.chunks_exact(K)) {
        x[K * r..K * r + K].copy_from_slice(v);
    }
}

/// Copies each parallel worker's pivot rows from its copy of the right-hand sides into `x`.
pub(super) fn copy_pivot_rows<const K: usize>(
    scratch: &[SolveScratch],
    schedule: &Schedule,
    fronts: &[FrontFactor],
    workers: &[Worker],
    x: &mut [f64],
) {
    for (sc, own) in scratch.iter().zip(&schedule.parallel) {
        for &s in own {
            let f = &fronts[s];
            let w = &workers[f.worker];
            for &r in &w.rows[f.rows_start..f.rows_start + f.npiv] {
                x[K * r..K * r + K].copy_from_slice(&sc.x[K * r..K * r + K]);
            }
        }
    }
}

/// Pivot columns that [`backward_front`] takes together: four sums, one vector register.
pub(super) const BACKWARD_BLOCK: usize = 4;

/// The backward solve `Lᵀ x = z` of one front, in place on `x` (interleaved, `K` right-hand
/// sides): its rows gathered into `local`, then its pivot columns in blocks of
/// [`BACKWARD_BLOCK`], last block first, and its pivots' rows scattered back. In a block, the
/// columns' dot products with the rows below the block (solved by then) run side by side
/// ([`dots_below`]), then the block's own triangle is solved column by column. Column by
/// column throughout, each sum would wait for the one before it (the next column starts with
/// the row just solved), and the solve would run at one addition per floating-point latency.
pub(super) fn backward_front<const K: usize>(
    f: &FrontFactor,
    w: &Worker,
    x: &mut [f64],
    local: &mut [f64],
) {
    let rows = &w.rows[f.rows_start..f.rows_start + f.m];
    let local = &mut local[..f.m * K];
    for (l, &r) in local.chunks_exact_mut(K).zip(rows) {
        l.copy_from_slice(&x[K * r..K * r + K]);
    }
    let column = |j: usize| {
        let start = f.l_start + column_offset(f.m, j);
        &w.l[start..start + f.m - j - 1]
    };
    let mut end = f.npiv;
    while end > 0 {
        let begin = end.saturating_sub(BACKWARD_BLOCK);
        // Column j holds rows j + 1..m; those below the block start at row `end`.
        let below = |j: usize| &column(j)[end - j - 1..];
        let x_below = &local[K * end..];
        // Each column's sum is in row order whatever the block's width, so the front's first
        // block, narrower where `npiv` is not a multiple of four, takes its columns one at a time.
        let mut sums = [[0.0f64; K]; BACKWARD_BLOCK];
        if end - begin == BACKWARD_BLOCK {
            sums = dots_below(std::array::from_fn(|c| below(begin + c)), x_below);
        } else {
            for (c, sum) in sums[..end - begin].iter_mut().enumerate() {
                *sum = dots_below::<1, K>([below(begin + c)], x_below)[0];
            }
        }
        for j in (begin..end).rev() {
            let sum = &mut sums[j - begin];
            let l = &column(j)[..end - j - 1];
            for (&li, xi) in l.iter().zip(local[K * (j + 1)..K * end].chunks_exact(K)) {
                for (s, &xr) in sum.iter_mut().zip(xi) {
                    *s += li * xr;
                }
            }
            for (y, s) in local[K * j..K * j + K].iter_mut().zip(*sum) {
                *y -= s;
            }
        }
        end = begin;
    }
    for (&r, v) in rows[..f.npiv].iter().zip(local.chunks_exact(K)) {
        x[K * r..K * r + K].copy_from_slice(v);
    }
}

/// `C` dot products of equal-length columns with the same rows of `x` (interleaved, `K`
/// right-hand sides), each summed in row order, side by side.
#[inline(always)]
pub(super) fn dots_below<const C: usize, const K: usize>(
    cols: [&[f64]; C],
    x: &[f64],
) -> [[f64; K]; C] {
    let mut sums = [[0.0f64; K]; C];
    let len = cols[0].len();
    let cols: [&[f64]; C] = std::array::from_fn(|c| &cols[c][..len]);
    for (i, xi) in x[..len * K].chunks_exact(K).enumerate() {
        for (sum, col) in sums.iter_mut().zip(&cols) {
            let li = col[i];
            for (s, &xr) in sum.iter_mut().zip(xi) {
                *s += li * xr;
            }
        }
    }
    sums
}
