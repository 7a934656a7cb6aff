//! The sparse symmetric (indefinite) linear solver of the interior-point method: `K x = r` for
//! the KKT matrix, by faer's sparse LDLᵀ. The fill-reducing ordering and symbolic analysis are
//! done once per sparsity structure ([`KktSolver::analyze`]); each iteration only refactors the
//! values ([`KktSolver::factorize`]) and reports the inertia (how many positive, negative and
//! zero pivots: IPOPT's inertia correction needs it), and [`KktSolver::solve`] applies iterative
//! refinement. After `analyze`, nothing allocates.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use thiserror::Error;

use crate::multifrontal::{bucket, Multifrontal};
use crate::vector::{dot, norm_inf};

mod refinement;

use refinement::{Gmres, Refinement};

/// Signs of the pivots of a factorisation: by Sylvester's law of inertia, the numbers of
/// positive, negative and zero eigenvalues of the matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Inertia {
    /// Positive pivots.
    pub positive: usize,
    /// Negative pivots.
    pub negative: usize,
    /// Zero pivots (a singular matrix).
    pub zero: usize,
}

impl Inertia {
    /// Counts one 1x1 pivot by its sign; one that is zero or not finite counts as zero.
    pub(crate) fn count_pivot(&mut self, d: f64) {
        if !d.is_finite() || d == 0.0 {
            self.zero += 1;
        } else if d > 0.0 {
            self.positive += 1;
        } else {
            self.negative += 1;
        }
    }
}

/// Which sparse `LDLᵀ` factors the KKT matrix. Without pivoting (faer's, simplicial or
/// supernodal) a zero diagonal entry met before its partner stops the factorisation, and only
/// regularisation gets past it; the pivoting one factors any non-singular matrix as it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Factorization {
    /// faer's choice by the flop count of the symbolic analysis: simplicial for the planar
    /// trajectory problems, supernodal (dense blocks) for the 3D ones, where it is 1.5x faster.
    Auto,
    /// Column by column, without pivoting ([`KktSolver::analyze`]).
    Simplicial,
    /// Dense supernodes.
    Supernodal,
    /// Multifrontal `LDLᵀ` with threshold 1x1/2x2 pivoting and delayed pivots (as MA27 and
    /// MA57): true inertia without perturbing a non-singular KKT matrix whose constraint rows
    /// have zero diagonal entries. The interior-point method's default.
    #[default]
    Pivoting,
}

/// Threshold `u` of the pivoting factorisation's pivot test `|pivot| >= u · column max`:
/// IPOPT's default for MA27 and MA57 (`ma27_pivtol`), small so that few pivots are delayed.
/// [`KktSolver::increase_quality`] raises it where a solve turns out inaccurate.
pub const DEFAULT_PIVOT_TOL: f64 = 1e-8;

/// The factorisation behind a [`KktSolver`].
enum Engine {
    /// faer's `LDLᵀ` without pivoting, simplicial or supernodal.
    Faer {
        symbolic: Box<SymbolicCholesky<usize>>,
        l_values: Vec<f64>,
        factor_mem: MemBuffer,
        solve_mem: MemBuffer,
    },
    /// Ours, with pivoting.
    Multifrontal(Box<Multifrontal>),
}

/// What can go wrong in the linear algebra.
#[derive(Debug, Error)]
pub enum KktError {
    /// An entry of the pattern lies above the diagonal or outside the matrix.
    #[error("KKT pattern entry ({row}, {col}) is not in the lower triangle of a {n} x {n} matrix")]
    Pattern {
        /// Row.
        row: usize,
        /// Column.
        col: usize,
        /// Order of the matrix.
        n: usize,
    },
    /// faer could not analyse the pattern.
    #[error("symbolic factorisation failed: {0}")]
    Symbolic(String),
    /// Values of the wrong length.
    #[error("expected {expected} values, got {got}")]
    Values {
        /// Number of pattern entries.
        expected: usize,
        /// Number given.
        got: usize,
    },
}

/// A symmetric sparse matrix given by its lower-triangle pattern, analysed once and factored
/// many times.
pub struct KktSolver {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// For each entry of the caller's pattern, its position in the CSC values (duplicates add).
    slot_of_entry: Vec<usize>,
    values: Vec<f64>,
    engine: Engine,
    /// Scratch for iterative refinement, one per right-hand side of [`KktSolver::solve_pair`].
    refinement: [Refinement; 2],
    factored: bool,
    gmres: [Gmres; 2],
    /// Triangular solves (`L D Lᵀ x = b`) and seconds in factorisations, since the analysis.
    solves: usize,
    factor_seconds: f64,
    /// The matrix and state of the factorisation set aside by [`KktSolver::swap_spare`].
    spare_values: Vec<f64>,
    spare_factored: bool,
}

impl KktSolver {
    /// Analyses an `n x n` symmetric matrix whose lower triangle has non-zeros at `pattern`
    /// (row >= column; repeated entries are summed). The diagonal is always included, so that
    /// regularisation can be added to it.
    pub fn analyze(n: usize, pattern: &[(usize, usize)]) -> Result<KktSolver, KktError> {
        KktSolver::analyze_with(n, pattern, Factorization::default())
    }

    /// As [`KktSolver::analyze`], with the kind of factorisation chosen.
    pub fn analyze_with(
        n: usize,
        pattern: &[(usize, usize)],
        factorization: Factorization,
    ) -> Result<KktSolver, KktError> {
        KktSolver::analyze_kkt(n, n, pattern, factorization)
    }

    /// As [`KktSolver::analyze_with`], for a KKT matrix whose indices from `n_primal` on are
    /// constraint rows (no diagonal but regularisation): the pivoting factorisation then
    /// orders each constraint next to one of its variables, which spares it most delayed
    /// pivots.
    pub fn analyze_kkt(
        n: usize,
        n_primal: usize,
        pattern: &[(usize, usize)],
        factorization: Factorization,
    ) -> Result<KktSolver, KktError> {
        for &(row, col) in pattern {
            if row < col || row >= n {
                return Err(KktError::Pattern { row, col, n });
            }
        }
        // Columns of the lower triangle: the diagonal plus every pattern entry, sorted, unique;
        // and the slot of each pattern entry in them.
        let (col_ptr, row_idx, slot_of_entry) = lower_csc(n, pattern);
        let mut diagonal_given = vec![false; n];
        for &(row, col) in pattern {
            if row == col {
                diagonal_given[row] = true;
            }
        }
        let engine = match factorization {
            Factorization::Pivoting => Engine::Multifrontal(Box::new(Multifrontal::analyze(
                n,
                &col_ptr,
                &row_idx,
                (n_primal < n).then_some(n_primal),
                &diagonal_given,
                DEFAULT_PIVOT_TOL,
            )?)),
            _ => {
                let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
                let params = CholeskySymbolicParams {
                    supernodal_flop_ratio_threshold: match factorization {
                        Factorization::Auto => SupernodalThreshold::AUTO,
                        Factorization::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
                        _ => SupernodalThreshold::FORCE_SUPERNODAL,
                    },
                    ..Default::default()
                };
                let symbolic =
                    factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, params)
                        .map_err(|e| KktError::Symbolic(format!("{e:?}")))?;
                Engine::Faer {
                    factor_mem: MemBuffer::new(
                        symbolic
                            .factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default()),
                    ),
                    solve_mem: MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq)),
                    l_values: vec![0.0; symbolic.len_val()],
                    symbolic: Box::new(symbolic),
                }
            }
        };
        let nnz = row_idx.len();
        Ok(KktSolver {
            n,
            engine,
            col_ptr,
            row_idx,
            slot_of_entry,
            values: vec![0.0; nnz],
            refinement: Default::default(),
            factored: false,
            gmres: Default::default(),
            solves: 0,
            factor_seconds: 0.0,
            spare_values: Vec::new(),
            spare_factored: false,
        })
    }

    /// Order of the matrix.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Non-zeros of the factor L (a measure of fill-in).
    pub fn factor_nnz(&self) -> usize {
        match &self.engine {
            Engine::Faer { l_values, .. } => l_values.len(),
            Engine::Multifrontal(mf) => mf.factor_nnz(),
        }
    }

    /// Raises the pivoting factorisation's threshold `u` to `min(u_max, u^0.75)`, as IPOPT does
    /// when a solve is inaccurate (more stable pivots, more of them delayed). False when it is
    /// at `u_max` already or the factorisation does not pivot; the next
    /// [`KktSolver::factorize`] uses the new threshold.
    pub fn increase_quality(&mut self, u_max: f64) -> bool {
        match &mut self.engine {
            Engine::Multifrontal(mf) if mf.pivot_tol() < u_max => {
                let u = mf.pivot_tol().powf(0.75).min(u_max);
                log::debug!("pivot tolerance raised to {u:.1e}");
                mf.set_pivot_tol(u);
                true
            }
            _ => false,
        }
    }

    /// Sets the pivoting factorisation's threshold `u` (no effect without pivoting).
    pub fn set_pivot_tolerance(&mut self, u: f64) {
        if let Engine::Multifrontal(mf) = &mut self.engine {
            mf.set_pivot_tol(u);
        }
    }

    /// Swaps the last factorisation (with its matrix) and the one set aside by the previous
    /// call, if any: the next [`KktSolver::factorize`] then leaves the last one intact, and
    /// another call brings it back. False without pivoting (faer's factor is not kept), where
    /// nothing changes.
    pub fn swap_spare(&mut self) -> bool {
        let Engine::Multifrontal(mf) = &mut self.engine else {
            return false;
        };
        mf.swap_spare();
        if self.spare_values.len() != self.values.len() {
            self.spare_values = vec![0.0; self.values.len()];
        }
        std::mem::swap(&mut self.values, &mut self.spare_values);
        std::mem::swap(&mut self.factored, &mut self.spare_factored);
        true
    }

    /// Pivots the last factorisation delayed to a later front (0 without pivoting).
    pub fn delayed_pivots(&self) -> usize {
        match &self.engine {
            Engine::Faer { .. } => 0,
            Engine::Multifrontal(mf) => mf.delayed_pivots(),
        }
    }

    /// Pivots of the last factorisation below 1e-15 of its equilibrated rows (0 without
    /// pivoting): rounding noise around zero where the matrix is singular to working precision,
    /// whose signs, and so the inertia, are then a matter of chance.
    pub fn tiny_pivots(&self) -> usize {
        match &self.engine {
            Engine::Faer { .. } => 0,
            Engine::Multifrontal(mf) => mf.tiny_pivots(),
        }
    }

    /// Factors the matrix with `values` at the analysed pattern (in the caller's order) plus
    /// `diagonal_shift[i]` on each diagonal entry (IPOPT's δ_w and −δ_c regularisation, and the
    /// barrier terms Σ), and returns its inertia. A zero pivot makes the factorisation stop:
    /// the matrix is reported singular (`zero > 0`) and must not be used to solve.
    pub fn factorize(
        &mut self,
        values: &[f64],
        diagonal_shift: &[f64],
    ) -> Result<Inertia, KktError> {
        if values.len() != self.slot_of_entry.len() {
            return Err(KktError::Values {
                expected: self.slot_of_entry.len(),
                got: values.len(),
            });
        }
        self.values.iter_mut().for_each(|v| *v = 0.0);
        for (&slot, &v) in self.slot_of_entry.iter().zip(values) {
            self.values[slot] += v;
        }
        for (j, &d) in diagonal_shift.iter().enumerate().take(self.n) {
            self.values[self.col_ptr[j]] += d;
        }
        let started = std::time::Instant::now();
        let inertia = match &mut self.engine {
            Engine::Multifrontal(mf) => mf.factorize(&self.values),
            Engine::Faer {
                symbolic,
                l_values,
                factor_mem,
                ..
            } => {
                let sym = SymbolicSparseColMatRef::new_checked(
                    self.n,
                    self.n,
                    &self.col_ptr,
                    None,
                    &self.row_idx,
                );
                let a = SparseColMatRef::new(sym, &self.values);
                let result = symbolic.factorize_numeric_ldlt(
                    l_values,
                    a,
                    Side::Lower,
                    LdltRegularization::default(),
                    Par::Seq,
                    MemStack::new(factor_mem),
                    Default::default(),
                );
                if result.is_err() {
                    Inertia {
                        zero: 1,
                        ..Inertia::default()
                    }
                } else {
                    faer_inertia(symbolic, l_values, self.n)
                }
            }
        };
        self.factored = inertia.zero == 0;
        self.factor_seconds += started.elapsed().as_secs_f64();
        Ok(inertia)
    }

    /// Writes the matrix of the last factorisation (regularisation included) to `path` in the
    /// Matrix Market format (`coordinate real symmetric`, lower triangle, 1-based), for a
    /// look at it elsewhere (SciPy's `mmread`, MATLAB) or for timing the factorisation alone
    /// (`cargo run --release -p sturdy-ldl --example kkt_bench`).
    pub fn write_matrix_market(&self, path: &std::path::Path) -> std::io::Result<()> {
        use std::io::Write;
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "%%MatrixMarket matrix coordinate real symmetric")?;
        writeln!(out, "{} {} {}", self.n, self.n, self.row_idx.len())?;
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                writeln!(
                    out,
                    "{} {} {:e}",
                    self.row_idx[p] + 1,
                    j + 1,
                    self.values[p]
                )?;
            }
        }
        out.flush()
    }

    /// `y = K x` with the values of the last factorisation (both triangles).
    pub fn multiply(&self, x: &[f64], y: &mut [f64]) {
        sturdy_parallel::vectorized(Multiply { kkt: self, x, y });
    }

    #[inline(always)]
    fn multiply_into(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.n {
            // Row j's sum stays in a register over its column: the same additions in the same
            // order as `y[j] += …` per entry, without reloading y[j] after each store to y[i]
            // (i ≠ j, which the compiler cannot assume).
            let (xj, mut yj) = (x[j], y[j]);
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let (i, v) = (self.row_idx[p], self.values[p]);
                if i == j {
                    yj += v * xj;
                } else {
                    y[i] += v * xj;
                    yj += v * x[i];
                }
            }
            y[j] = yj;
        }
    }

    /// `(dᵀ K₁₁ d, dᵀd)` for `d` over the first `d.len()` indices (the primal block `W + Σ +
    /// δ_w I` of a KKT matrix), with the values of the last factorisation.
    pub fn primal_curvature(&self, d: &[f64]) -> (f64, f64) {
        let n = d.len();
        let mut curvature = 0.0;
        for j in 0..n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[p];
                if i < n {
                    let v = self.values[p] * d[i] * d[j];
                    curvature += if i == j { v } else { 2.0 * v };
                }
            }
        }
        (curvature, d.iter().map(|x| x * x).sum())
    }

    /// Triangular solves done since the analysis (refinement and GMRES steps included).
    pub fn solve_count(&self) -> usize {
        self.solves
    }

    /// Seconds spent in numeric factorisations since the analysis.
    pub fn factor_seconds(&self) -> f64 {
        self.factor_seconds
    }
}

/// The signs of the pivots of the current factor: the diagonal `D` of `LDLᵀ`, the first
/// entry of each column of a simplicial factor, the diagonal of each supernode's dense
/// diagonal block in a supernodal one. A pivot that is not finite counts as zero.
fn faer_inertia(symbolic: &SymbolicCholesky<usize>, l_values: &[f64], n: usize) -> Inertia {
    let mut inertia = Inertia::default();
    let mut count = |d: f64| inertia.count_pivot(d);
    match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => {
            for &start in &s.col_ptr()[..n] {
                count(l_values[start]);
            }
        }
        SymbolicCholeskyRaw::Supernodal(s) => {
            for sn in 0..s.n_supernodes() {
                let (begin, end) = (s.supernode_begin()[sn], s.supernode_end()[sn]);
                let ncols = end - begin;
                let nrows = ncols + s.col_ptr_for_row_idx()[sn + 1] - s.col_ptr_for_row_idx()[sn];
                let start = s.col_ptr_for_val()[sn];
                for j in 0..ncols {
                    count(l_values[start + j * nrows + j]);
                }
            }
        }
    }
    inertia
}

/// The lower-triangle CSC (`col_ptr`, `row_idx`) of the diagonal and `pattern` (row >= column,
/// repeats allowed): each column's rows sorted and unique. Also the slot of each pattern entry
/// in it. Two stable bucket passes, by row then by column, leave the rows of each column in
/// order without sorting.
fn lower_csc(n: usize, pattern: &[(usize, usize)]) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    // Entry e < pattern.len() is a pattern entry, the others the diagonal.
    let entry = |e: usize| {
        if e < pattern.len() {
            pattern[e]
        } else {
            (e - pattern.len(), e - pattern.len())
        }
    };
    let total = pattern.len() + n;
    let (_, by_row) = bucket(n, (0..total).map(|e| (entry(e).0, e)));
    let (raw_ptr, by_col) = bucket(n, by_row.iter().map(|&e| (entry(e).1, e)));
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(total);
    let mut slot = vec![0; pattern.len()];
    col_ptr.push(0);
    for c in 0..n {
        for &e in &by_col[raw_ptr[c]..raw_ptr[c + 1]] {
            let row = entry(e).0;
            if row_idx.len() == col_ptr[c] || row_idx.last() != Some(&row) {
                row_idx.push(row);
            }
            if e < pattern.len() {
                slot[e] = row_idx.len() - 1;
            }
        }
        col_ptr.push(row_idx.len());
    }
    (col_ptr, row_idx, slot)
}

/// [`KktSolver::multiply`] as a [`sturdy_parallel::Kernel`].
struct Multiply<'a> {
    kkt: &'a KktSolver,
    x: &'a [f64],
    y: &'a mut [f64],
}

impl sturdy_parallel::Kernel for Multiply<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        self.kkt.multiply_into(self.x, self.y);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `multiply` keeps each row's sum in a register; the result must be the one of the plain
    /// loop that adds every entry's two products to `y` in memory, to the bit (the residuals of
    /// refinement and GMRES, and with them every trajectory, depend on it), and the symmetric
    /// product to rounding (a dense oracle).
    #[test]
    fn multiply_gives_the_entry_by_entry_product_bit_for_bit() {
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = 60;
        let mut pattern = Vec::new();
        for j in 0..n {
            for i in j..n {
                if i == j || next() < 0.15 {
                    pattern.push((i, j));
                }
            }
        }
        // Some entries twice (they add), and a large diagonal so that the factorisation goes.
        pattern.extend_from_within(5..15);
        let values: Vec<f64> = pattern
            .iter()
            .map(|&(i, j)| if i == j { 50.0 + next() } else { next() - 0.5 })
            .collect();
        let mut kkt = KktSolver::analyze(n, &pattern).expect("pattern");
        kkt.factorize(&values, &vec![0.0; n]).expect("values");
        let x: Vec<f64> = (0..n).map(|_| next() * 2.0 - 1.0).collect();
        let mut y = vec![0.0; n];
        kkt.multiply(&x, &mut y);

        let mut reference = vec![0.0; n];
        for j in 0..n {
            for p in kkt.col_ptr[j]..kkt.col_ptr[j + 1] {
                let (i, v) = (kkt.row_idx[p], kkt.values[p]);
                reference[i] += v * x[j];
                if i != j {
                    reference[j] += v * x[i];
                }
            }
        }
        for (a, b) in y.iter().zip(&reference) {
            assert_eq!(a.to_bits(), b.to_bits());
        }

        let mut dense = vec![0.0; n * n];
        for (&(i, j), &v) in pattern.iter().zip(&values) {
            dense[i * n + j] += v;
            if i != j {
                dense[j * n + i] += v;
            }
        }
        for i in 0..n {
            let yi: f64 = (0..n).map(|j| dense[i * n + j] * x[j]).sum();
            assert!((yi - y[i]).abs() <= 1e-12 * (1.0 + yi.abs()), "row {i}");
        }
    }

    /// A factor set aside by `swap_spare` survives the next factorisation, and swapping back
    /// gives its solves (and its matrix, for refinement) to the bit; a second swap gives the
    /// other factor's.
    #[test]
    fn a_factor_kept_aside_comes_back_whole() {
        // K = [[h, 1], [1, 0]]: a KKT matrix with one variable and one constraint.
        let mut kkt = KktSolver::analyze(2, &[(0, 0), (1, 0), (1, 1)]).unwrap();
        let solve = |kkt: &mut KktSolver| {
            let mut x = [1.0, 2.0];
            kkt.solve(&mut x, 2);
            x
        };
        let first = kkt.factorize(&[4.0, 1.0, 0.0], &[0.0, 0.0]).unwrap();
        let x_first = solve(&mut kkt);
        assert!(kkt.swap_spare());
        let second = kkt.factorize(&[-3.0, 1.0, 0.0], &[0.0, 0.0]).unwrap();
        let x_second = solve(&mut kkt);
        assert_eq!((first.positive, first.negative), (1, 1));
        assert_eq!((second.positive, second.negative), (1, 1));
        assert_ne!(x_first, x_second);
        assert!(kkt.swap_spare());
        assert_eq!(solve(&mut kkt), x_first);
        assert!(kkt.swap_spare());
        assert_eq!(solve(&mut kkt), x_second);
        // Without pivoting the factor is not kept.
        let mut faer =
            KktSolver::analyze_with(2, &[(0, 0), (1, 0), (1, 1)], Factorization::Simplicial)
                .unwrap();
        assert!(!faer.swap_spare());
    }
}
