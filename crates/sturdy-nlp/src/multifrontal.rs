//! A multifrontal `LDLᵀ` factorisation of a sparse symmetric indefinite matrix with threshold
//! pivoting and delayed pivots, after Duff & Reid ("The multifrontal solution of indefinite
//! sparse symmetric linear equations", ACM TOMS 9, 1983: the method of MA27/MA57, the linear
//! solvers IPOPT ships with).
//!
//! Why it exists: a KKT matrix `[[H + Σ, Jᵀ], [J, 0]]` has zeros on the diagonal of its
//! constraint rows, so an `LDLᵀ` in a fixed fill-reducing order meets zero or tiny pivots even
//! where the matrix is non-singular and its inertia is right. Without pivoting the only way
//! through is to perturb the matrix (IPOPT's δ_w and δ_c), which changes the Newton step. Here
//! each front (a supernode of the fill-reducing order, plus the pivots its children could not
//! take) picks 1x1 or 2x2 pivots from its fully-summed block with the threshold test
//! `|pivot| >= u · (largest entry of its column)`; a column that fails is delayed to the
//! parent front. The factorisation is then `P K Pᵀ = L D Lᵀ` with `D` block diagonal (1x1 and
//! 2x2 blocks), and its inertia is that of `D` by Sylvester's law.
//!
//! Independent subtrees of the assembly tree are factored in parallel, on rayon's threads (see
//! [`Schedule`]), with the same factor, to the bit, as on one thread; the solves run the same
//! subtrees in parallel too, with the same solution to the bit.
//!
//! The ordering and the supernodes come from faer's symbolic Cholesky analysis (AMD), once per
//! structure. The dense kernels are plain loops over column-major fronts: the trajectory
//! problems' fronts are small (tens of rows), where blocking does not pay.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::triangular::{matmul, BlockStructure};
use faer::perm::PermRef;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Accum, MatMut, MatRef, Par, Side};

use crate::barrier::norm_inf;
use crate::kkt::{Inertia, KktError};
use crate::parallel;

/// The factor of one front: its rows (global indices in the fill-reducing order, pivots
/// first), its `L` columns and its `D` blocks.
#[derive(Clone, Copy, Default)]
struct FrontFactor {
    /// Start of the front's rows in `rows`.
    rows_start: usize,
    /// Rows of the front (pivots, then the rows passed to the parent).
    m: usize,
    /// Pivots eliminated here.
    npiv: usize,
    /// Start of the front's `L` columns in `l`: column `j` holds rows `j + 1..m` (the unit
    /// diagonal and the rows above it are not stored), at [`column_offset`]`(m, j)`.
    l_start: usize,
    /// Start of the front's pivots in `d_diag` and `d_off`.
    d_start: usize,
    /// The worker whose `rows`, `l`, `d_diag` and `d_off` these index.
    worker: usize,
}

/// What a front passes to its parent: the rows of its Schur complement (the delayed pivots
/// first) and the complement's lower triangle, packed by columns (column `b` holds rows
/// `b..len`). The values stay empty when the parent is the next front: it reads them from the
/// child's front, which the factorisation keeps as `prev_front`.
#[derive(Default)]
struct Contribution {
    rows: Vec<usize>,
    delayed: usize,
    values: Vec<f64>,
}

/// The assembly tree and the matrix's pattern in the factor's order: fixed by the analysis.
struct Tree {
    n: usize,
    /// The permuted lower triangle by column: rows (the values are [`Multifrontal`]'s).
    a_col_ptr: Vec<usize>,
    a_row: Vec<usize>,
    /// Supernode `s` owns permuted columns `sn_begin[s]..sn_begin[s + 1]`; the rows of its
    /// front below them are `sn_pattern[sn_pattern_ptr[s]..sn_pattern_ptr[s + 1]]`.
    sn_begin: Vec<usize>,
    sn_pattern_ptr: Vec<usize>,
    sn_pattern: Vec<usize>,
    /// Children of each supernode in the assembly tree.
    child_ptr: Vec<usize>,
    children: Vec<usize>,
    parent: Vec<Option<usize>>,
    /// The worker that factors each supernode (see [`Schedule`]).
    owner: Vec<usize>,
    /// Whether supernode `s` leaves its Schur complement in its front for its parent, the
    /// next front of the same worker, to read in place (instead of copying it out).
    in_place: Vec<bool>,
    schedule: Schedule,
}

/// Which worker factors what. Subtrees of the assembly tree are independent (a front reads
/// only its children's complements), so disjoint subtrees are factored in parallel, one
/// group of them per worker; the fronts above them (the `top`) follow on one worker. Each
/// front's arithmetic is the same whoever factors it, so the factor is identical, to the bit,
/// for any schedule.
#[derive(Default)]
struct Schedule {
    /// Per parallel worker, its supernodes in postorder (whole subtrees).
    parallel: Vec<Vec<usize>>,
    /// The supernodes above the subtrees, in postorder: factored after them, by the worker
    /// numbered `parallel.len()`.
    top: Vec<usize>,
}

/// One worker's part of a factorisation: the factor of the fronts it factored (rows, `L`
/// columns, `D` blocks), the complements they pass up, and its scratch.
#[derive(Default)]
struct Worker {
    /// Per supernode (only those this worker factors are set).
    fronts: Vec<FrontFactor>,
    contributions: Vec<Contribution>,
    rows: Vec<usize>,
    l: Vec<f64>,
    d_diag: Vec<f64>,
    d_off: Vec<f64>,
    /// Pivots delayed to a parent front.
    delayed_pivots: usize,
    /// Whether the last factorisation met a zero pivot in this worker's fronts.
    failed: bool,
    // Scratch.
    front: Vec<f64>,
    /// The previous front, kept while its parent (the next front, in the tree's postorder)
    /// is assembled: that child's Schur complement is read from here instead of being copied
    /// out first.
    prev_front: Vec<f64>,
    front_rows: Vec<usize>,
    /// Position of each (permuted) row in the current front.
    local: Vec<usize>,
    /// A child's rows as positions in its parent's front.
    positions: Vec<usize>,
    work: Vec<f64>,
    work2: Vec<f64>,
    /// The multipliers of the pivots whose updates of the panel are pending (see
    /// [`Worker::partial_factor`]): slot `t` holds, at `t m + j`, the entry of the pivot's
    /// column in row `j` before it was scaled.
    pending_w: Vec<f64>,
    /// How many eliminated pivots may wait (at most [`PENDING_PIVOTS`]; 0: none, each
    /// updates the panel at once).
    pending_pivots: usize,
}

/// A symmetric matrix analysed once (ordering, supernodes, tree) and factored many times.
pub(crate) struct Multifrontal {
    tree: Tree,
    /// `forward[i]`: the original index of permuted index `i`.
    forward: Vec<usize>,
    /// Per entry of the permuted lower triangle, the entry of the caller's values.
    a_src: Vec<usize>,
    /// Threshold `u` of the pivot test.
    pivot_tol: f64,
    /// The last factorisation's fronts (each says which worker holds its factor).
    fronts: Vec<FrontFactor>,
    /// The parallel workers, then the one of the top of the tree.
    workers: Vec<Worker>,
    /// The solve's right-hand sides in the factor's order, interleaved, and one front's
    /// rows of them.
    x: Vec<f64>,
    local_rhs: Vec<f64>,
    /// Per parallel worker, its copy of the right-hand sides and one front's rows of them
    /// (the backward solve of its subtrees).
    solve_scratch: Vec<SolveScratch>,
    /// Rows of the largest front of the last factorisation (the solve's scratch size).
    max_front: usize,
    /// Pivots delayed in the last factorisation (a measure of the pivoting it needed).
    delayed_pivots: usize,
    /// Its pivots below [`TINY_PIVOT`].
    tiny_pivots: usize,
    /// Symmetric equilibration `S` (per permuted index): the factor is of `S K S`, whose rows
    /// have largest entries near 1, so that the pivot tests compare like with like.
    row_scale: Vec<f64>,
    row_max: Vec<f64>,
    /// The row maxima of the second half of the columns (see [`Multifrontal::equilibrate`]).
    row_max2: Vec<f64>,
    /// The sweeps' columns `..split` and `split..` go to two threads (0: one thread).
    equilibrate_split: usize,
    /// The matrix's values in the permuted CSC order (unscaled: see
    /// [`Multifrontal::equilibrate`]).
    permuted: Vec<f64>,
    /// A second factorisation set aside by [`Multifrontal::swap_spare`] (None before the
    /// first call).
    spare: Option<Box<SpareFactor>>,
}

/// What a factorisation leaves for the solves (its fronts' factors, the workers holding them,
/// the equilibration), kept aside while another factorisation is tried.
struct SpareFactor {
    fronts: Vec<FrontFactor>,
    workers: Vec<Worker>,
    row_scale: Vec<f64>,
    max_front: usize,
    delayed_pivots: usize,
    tiny_pivots: usize,
}

/// The equilibrated matrix `S K S`: `K`'s values in the factor's order and `S`.
#[derive(Clone, Copy)]
struct Scaled<'a> {
    values: &'a [f64],
    scale: &'a [f64],
}

/// Outcome of the pivot search in a front.
enum Pivot {
    One(usize),
    Two(usize, usize),
}

impl Multifrontal {
    /// Analyses the lower-triangular CSC pattern (`col_ptr`, `row_idx`, sorted rows, diagonal
    /// present) of an `n x n` symmetric matrix.
    ///
    /// With `n_primal`, indices from `n_primal` on are the constraint rows of a KKT matrix (zero
    /// on the diagonal), and `diagonal_given[i]` says whether the caller's pattern has a
    /// diagonal entry for index `i`: see [`saddle_point_order`].
    pub(crate) fn analyze(
        n: usize,
        col_ptr: &[usize],
        row_idx: &[usize],
        n_primal: Option<usize>,
        diagonal_given: &[bool],
        pivot_tol: f64,
    ) -> Result<Multifrontal, KktError> {
        let sym = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let order = match n_primal {
            Some(nw) => Some(saddle_point_order(n, nw, col_ptr, row_idx, diagonal_given)?),
            None => None,
        };
        let ordering = match &order {
            Some((fwd, inv)) => SymmetricOrdering::Custom(PermRef::new_checked(fwd, inv, n)),
            None => SymmetricOrdering::Amd,
        };
        let symbolic = factorize_symbolic_cholesky(sym, Side::Lower, ordering, params)
            .map_err(|e| KktError::Symbolic(format!("{e:?}")))?;
        let (forward, _) = match symbolic.perm() {
            Some(p) => {
                let (f, i) = p.arrays();
                (f.to_vec(), i.to_vec())
            }
            None => ((0..n).collect(), (0..n).collect()),
        };
        // faer may still choose a simplicial structure (a diagonal matrix, say): then every
        // column is a supernode of its own, with its column of L below the diagonal as pattern.
        let (sn_begin, sn_pattern_ptr, sn_pattern) = match symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(sn) => {
                let mut begin: Vec<usize> = sn.supernode_begin().to_vec();
                begin.push(n);
                (
                    begin,
                    sn.col_ptr_for_row_idx().to_vec(),
                    sn.row_idx().to_vec(),
                )
            }
            SymbolicCholeskyRaw::Simplicial(sim) => {
                let (cp, ri) = (sim.col_ptr(), sim.row_idx());
                let mut ptr = vec![0];
                let mut pattern = Vec::new();
                for j in 0..n {
                    pattern.extend(ri[cp[j]..cp[j + 1]].iter().filter(|&&r| r != j));
                    ptr.push(pattern.len());
                }
                ((0..=n).collect(), ptr, pattern)
            }
        };
        let parent = supernode_parents(n, &sn_begin, &sn_pattern_ptr, &sn_pattern);
        let (forward, inverse, sn_begin, sn_pattern_ptr, sn_pattern) = amalgamate(
            &forward,
            &sn_begin,
            &sn_pattern_ptr,
            &sn_pattern,
            &parent,
            AMALGAMATE_PIVOTS,
        );
        let ns = sn_begin.len() - 1;
        let parent = supernode_parents(n, &sn_begin, &sn_pattern_ptr, &sn_pattern);
        let mut child_count = vec![0; ns + 1];
        for p in parent.iter().flatten() {
            child_count[p + 1] += 1;
        }
        for s in 0..ns {
            child_count[s + 1] += child_count[s];
        }
        let child_ptr = child_count.clone();
        let mut children = vec![0; child_ptr[ns]];
        let mut next = child_count;
        for (s, p) in parent.iter().enumerate() {
            if let Some(p) = *p {
                children[next[p]] = s;
                next[p] += 1;
            }
        }
        // The permuted lower triangle, by column (each column's entries in the caller's order).
        let (a_col_ptr, permuted) = bucket(
            n,
            (0..n)
                .flat_map(|c| (col_ptr[c]..col_ptr[c + 1]).map(move |slot| (c, slot)))
                .map(|(c, slot)| {
                    let (pr, pc) = (inverse[row_idx[slot]], inverse[c]);
                    (pr.min(pc), (pr.max(pc), slot))
                }),
        );
        let (a_row, a_src): (Vec<usize>, Vec<usize>) = permuted.into_iter().unzip();
        let tree = Tree {
            n,
            a_col_ptr,
            a_row,
            sn_begin,
            sn_pattern_ptr,
            sn_pattern,
            child_ptr,
            children,
            parent,
            owner: Vec::new(),
            in_place: Vec::new(),
            schedule: Schedule::default(),
        };
        let mut mf = Multifrontal {
            tree,
            forward,
            a_src,
            pivot_tol,
            fronts: vec![FrontFactor::default(); ns],
            workers: Vec::new(),
            x: vec![0.0; n],
            local_rhs: Vec::new(),
            solve_scratch: Vec::new(),
            max_front: 0,
            delayed_pivots: 0,
            tiny_pivots: 0,
            row_scale: vec![1.0; n],
            row_max: vec![0.0; n],
            row_max2: vec![0.0; n],
            equilibrate_split: 0,
            permuted: Vec::new(),
            spare: None,
        };
        mf.set_workers(
            rayon::current_num_threads(),
            MIN_PARALLEL_FLOPS,
            MIN_PARALLEL_ENTRIES,
        );
        Ok(mf)
    }

    /// Multiply-adds of each front's partial factorisation (`Σ_j (m − j)²` over its pivots
    /// `j`, for a front of `m` rows), from the symbolic structure (delayed pivots aside).
    fn front_flops(&self) -> Vec<f64> {
        let t = &self.tree;
        (0..t.parent.len())
            .map(|s| {
                let nc = t.sn_begin[s + 1] - t.sn_begin[s];
                let m = nc + t.sn_pattern_ptr[s + 1] - t.sn_pattern_ptr[s];
                (0..nc).map(|j| ((m - j) * (m - j)) as f64).sum()
            })
            .collect()
    }

    /// Plans the factorisation for `workers` parallel workers, or for one thread when there
    /// are fewer than two or the factorisation has fewer than `min_flops` (the equilibration:
    /// fewer than `min_entries`). The factor does not depend on it.
    fn set_workers(&mut self, workers: usize, min_flops: f64, min_entries: usize) {
        let flops = self.front_flops();
        let workers = if flops.iter().sum::<f64>() < min_flops {
            0
        } else {
            workers
        };
        let t = &mut self.tree;
        let entries = t.a_row.len();
        self.equilibrate_split = if workers >= 2 && entries >= min_entries {
            t.a_col_ptr.partition_point(|&e| e < entries / 2)
        } else {
            0
        };
        t.schedule = Schedule::new(&t.parent, &t.child_ptr, &t.children, &flops, workers);
        t.assign_owners();
        let (n, ns) = (t.n, t.parent.len());
        self.workers = (0..=t.schedule.parallel.len())
            .map(|_| Worker::new(n, ns))
            .collect();
    }

    /// Sets how many eliminated pivots may wait to update the panel together (0: none; the
    /// factor is the same to the bit whatever the number).
    #[cfg(test)]
    fn set_pending_pivots(&mut self, pending: usize) {
        assert!(pending <= PENDING_PIVOTS);
        for w in &mut self.workers {
            w.pending_pivots = pending;
        }
    }

    /// Entries of the factor `L` stored by the last factorisation (those below its unit
    /// diagonal, in the fronts' pivot columns), or the symbolic estimate before one.
    pub(crate) fn factor_nnz(&self) -> usize {
        let stored: usize = self.workers.iter().map(|w| w.l.len()).sum();
        if stored == 0 {
            let t = &self.tree;
            (0..self.fronts.len())
                .map(|s| {
                    let nc = t.sn_begin[s + 1] - t.sn_begin[s];
                    let np = t.sn_pattern_ptr[s + 1] - t.sn_pattern_ptr[s];
                    nc * (nc + 1) / 2 + nc * np
                })
                .sum()
        } else {
            stored
        }
    }

    /// Threshold `u` of the pivot test.
    pub(crate) fn pivot_tol(&self) -> f64 {
        self.pivot_tol
    }

    /// Sets the threshold `u` of the pivot test (the next factorisation uses it).
    pub(crate) fn set_pivot_tol(&mut self, u: f64) {
        self.pivot_tol = u;
    }

    /// Swaps the last factorisation with the one set aside (none at the first call): the
    /// next [`Multifrontal::factorize`] then leaves the last one intact, and a second call
    /// brings it back.
    pub(crate) fn swap_spare(&mut self) {
        let (n, ns, nw) = (self.tree.n, self.fronts.len(), self.workers.len());
        let spare = self.spare.get_or_insert_with(|| {
            Box::new(SpareFactor {
                fronts: vec![FrontFactor::default(); ns],
                workers: (0..nw).map(|_| Worker::new(n, ns)).collect(),
                row_scale: vec![1.0; n],
                max_front: 0,
                delayed_pivots: 0,
                tiny_pivots: 0,
            })
        });
        std::mem::swap(&mut self.fronts, &mut spare.fronts);
        std::mem::swap(&mut self.workers, &mut spare.workers);
        std::mem::swap(&mut self.row_scale, &mut spare.row_scale);
        std::mem::swap(&mut self.max_front, &mut spare.max_front);
        std::mem::swap(&mut self.delayed_pivots, &mut spare.delayed_pivots);
        std::mem::swap(&mut self.tiny_pivots, &mut spare.tiny_pivots);
    }

    /// Pivots that were delayed to a parent front in the last factorisation.
    pub(crate) fn delayed_pivots(&self) -> usize {
        self.delayed_pivots
    }

    /// Factors the matrix whose lower-triangle values are `values` (in the order of the CSC
    /// given to [`Multifrontal::analyze`]) and returns the inertia. A zero pivot (an exactly
    /// singular matrix, or a non-finite entry) stops the factorisation with `zero > 0` (the
    /// rows not eliminated, a count that depends on how far the parallel workers got).
    pub(crate) fn factorize(&mut self, values: &[f64]) -> Inertia {
        self.equilibrate(values);
        for w in &mut self.workers {
            w.clear();
        }
        let (tree, u) = (&self.tree, self.pivot_tol);
        let matrix = Scaled {
            values: &self.permuted,
            scale: &self.row_scale,
        };
        let nw = tree.schedule.parallel.len();
        let (parallel, top) = self.workers.split_at_mut(nw);
        // The subtrees: this thread factors the first worker's while rayon's pool takes the
        // others; then the top of the tree, which reads their complements.
        parallel::for_each(parallel, |id, w| {
            let fronts = &tree.schedule.parallel[id];
            w.failed = !fronts
                .iter()
                .all(|&s| w.factor_front(id, tree, matrix, u, &[], s));
        });
        let subtrees_ok = parallel.iter().all(|w| !w.failed);
        let ok = subtrees_ok
            && tree
                .schedule
                .top
                .iter()
                .all(|&s| top[0].factor_front(nw, tree, matrix, u, parallel, s));
        self.delayed_pivots = self.workers.iter().map(|w| w.delayed_pivots).sum();
        if !ok {
            let pivots: usize = self.workers.iter().map(|w| w.d_diag.len()).sum();
            return Inertia {
                zero: self.tree.n - pivots,
                ..Inertia::default()
            };
        }
        for (s, f) in self.fronts.iter_mut().enumerate() {
            *f = self.workers[self.tree.owner[s]].fronts[s];
        }
        self.max_front = self.fronts.iter().map(|f| f.m).max().unwrap_or(0);
        self.inertia()
    }

    /// Ruiz's symmetric equilibration, three sweeps: `S ← S / sqrt(max |row of S K S|)`.
    /// Inertia is unchanged (a congruence), and the threshold and null-pivot tests become
    /// independent of how the rows happen to be scaled (MUMPS and MA57 scale too). Leaves the
    /// values in the factor's order in `permuted`, not yet scaled: the fronts scale their own
    /// entries as they assemble them (in parallel).
    fn equilibrate(&mut self, values: &[f64]) {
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
fn row_maxima_in_halves<const UNIT: bool>(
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
fn row_maxima<const UNIT: bool>(
    t: &Tree,
    values: &[f64],
    scale: &[f64],
    cols: std::ops::Range<usize>,
    out: &mut [f64],
) {
    out.fill(0.0);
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

impl Worker {
    fn new(n: usize, ns: usize) -> Worker {
        Worker {
            fronts: vec![FrontFactor::default(); ns],
            contributions: (0..ns).map(|_| Contribution::default()).collect(),
            local: vec![usize::MAX; n],
            pending_pivots: PENDING_PIVOTS,
            ..Worker::default()
        }
    }

    /// Forgets the last factorisation (keeping the allocations).
    fn clear(&mut self) {
        self.rows.clear();
        self.l.clear();
        self.d_diag.clear();
        self.d_off.clear();
        self.delayed_pivots = 0;
    }

    /// Assembles and partially factors the front of supernode `s`, as worker `id`, with the
    /// equilibrated matrix and threshold `u`; the complements of children factored by other
    /// workers are read from `others`. False on a zero pivot.
    fn factor_front(
        &mut self,
        id: usize,
        t: &Tree,
        Scaled { values, scale }: Scaled,
        u: f64,
        others: &[Worker],
        s: usize,
    ) -> bool {
        let own = &self.contributions;
        let contribution_of = |c: usize| match t.owner[c] {
            o if o == id => &own[c],
            o => &others[o].contributions[c],
        };
        let (begin, end) = (t.sn_begin[s], t.sn_begin[s + 1]);
        let pattern = &t.sn_pattern[t.sn_pattern_ptr[s]..t.sn_pattern_ptr[s + 1]];
        // Rows of the front: the children's delayed pivots, own columns, then the pattern. In
        // this order every child's rows (its delayed ones, then its pattern) and every column of
        // the matrix's own entries land at increasing positions, so all assembly writes below
        // the diagonal of the lower-triangle storage without comparing indices.
        self.front_rows.clear();
        for &c in &t.children[t.child_ptr[s]..t.child_ptr[s + 1]] {
            let contribution = contribution_of(c);
            self.front_rows
                .extend_from_slice(&contribution.rows[..contribution.delayed]);
        }
        self.front_rows.extend(begin..end);
        let p = self.front_rows.len();
        self.front_rows.extend_from_slice(pattern);
        let m = self.front_rows.len();
        for (i, &r) in self.front_rows.iter().enumerate() {
            self.local[r] = i;
        }
        debug_assert!(t.children[t.child_ptr[s]..t.child_ptr[s + 1]]
            .iter()
            .all(|&c| contribution_of(c)
                .rows
                .iter()
                .all(|&r| self.front_rows.get(self.local[r]) == Some(&r))
                && contribution_of(c)
                    .rows
                    .windows(2)
                    .all(|w| self.local[w[0]] < self.local[w[1]])));
        // Only the lower triangle is ever read: zero just that.
        if self.front.len() < m * m {
            self.front.resize(m * m, 0.0);
        }
        for j in 0..m {
            self.front[j * m + j..(j + 1) * m].fill(0.0);
        }
        // The matrix's own entries of the columns this supernode owns (rows at or below).
        for col in begin..end {
            let column = &mut self.front[self.local[col] * m..];
            let sc = scale[col];
            for k in t.a_col_ptr[col]..t.a_col_ptr[col + 1] {
                let row = t.a_row[k];
                column[self.local[row]] += values[k] * (scale[row] * sc);
            }
        }
        // Extend-add the children's Schur complements. The previous front, when it is a
        // child, left its complement in its own front (`prev_front`, lower triangle of the
        // trailing block); the others copied theirs out, packed.
        for ci in t.child_ptr[s]..t.child_ptr[s + 1] {
            let c = t.children[ci];
            let contribution = contribution_of(c);
            self.positions.clear();
            self.positions
                .extend(contribution.rows.iter().map(|&r| self.local[r]));
            let len = contribution.rows.len();
            let in_place = t.in_place[c];
            debug_assert!(!in_place || c + 1 == s);
            let (cm, cp) = (self.fronts[c].m, self.fronts[c].npiv);
            let mut start = 0;
            for b in 0..len {
                let column = &mut self.front[self.positions[b] * m..];
                let values = if in_place {
                    let col = (cp + b) * cm;
                    &self.prev_front[col + cp + b..col + cm]
                } else {
                    &contribution.values[start..start + len - b]
                };
                for (&ia, &x) in self.positions[b..].iter().zip(values) {
                    column[ia] += x;
                }
                start += len - b;
            }
        }
        let is_root = t.parent[s].is_none();
        let Some(npiv) = self.partial_factor(m, p, is_root, u) else {
            return false;
        };
        // Store the factor columns and pass the Schur complement up.
        let d_start = self.d_diag.len() - npiv;
        self.fronts[s] = FrontFactor {
            rows_start: self.rows.len(),
            m,
            npiv,
            l_start: self.l.len(),
            d_start,
            worker: id,
        };
        self.rows.extend_from_slice(&self.front_rows);
        for j in 0..npiv {
            self.l
                .extend_from_slice(&self.front[j * m + j + 1..(j + 1) * m]);
        }
        let len = m - npiv;
        let mut contribution = std::mem::take(&mut self.contributions[s]);
        contribution.rows.clear();
        contribution
            .rows
            .extend_from_slice(&self.front_rows[npiv..]);
        contribution.delayed = p - npiv;
        contribution.values.clear();
        // Postorder puts a front's last child right before it: then the complement stays in
        // this front, which becomes `prev_front`.
        let in_place = t.in_place[s];
        if !in_place {
            for b in 0..len {
                let col = (npiv + b) * m;
                contribution
                    .values
                    .extend_from_slice(&self.front[col + npiv + b..col + m]);
            }
        }
        self.contributions[s] = contribution;
        if in_place {
            std::mem::swap(&mut self.front, &mut self.prev_front);
        }
        self.delayed_pivots += p - npiv;
        true
    }

    /// Eliminates pivots from the first `p` (fully summed) columns of the `m x m` front, with
    /// symmetric interchanges among them; returns how many it eliminated (the rest are delayed),
    /// or None on a zero pivot. A root front must eliminate all `p`, taking the best pivot
    /// left when none passes the threshold.
    fn partial_factor(&mut self, m: usize, p: usize, is_root: bool, u: f64) -> Option<usize> {
        // Pivots are sought in panels of the fully-summed columns: eliminating one updates only
        // its panel's columns (all their rows), and the columns after the panel get the
        // panel's update at once as a matrix product. Interchanges stay inside the panel; in
        // lower-triangle storage they then touch no column after it. Candidates that fail
        // stay at the front of the next panel, which takes `PANEL` more columns.
        const PANEL: usize = 32;
        let (mut k, mut pe) = (0, 0);
        while k < p {
            let k0 = k;
            pe = (pe + PANEL).min(p);
            // Passes over the panel's candidates: one that fails is tested again only in the
            // next pass (the eliminations may have changed it).
            let (mut next, mut found_in_pass) = (k, false);
            // Pivots `pending..k` are eliminated, but their updates of the columns after
            // them wait to be applied together (see `apply_pending`), except in the column
            // tested next. That is the common case: column k passes as a 1x1 pivot, needing
            // no interchange, so only column k must be up to date for its test. Otherwise the
            // pending updates are applied first, and the general test follows.
            let mut pending = k;
            self.pending_w.resize(PENDING_PIVOTS * m, 0.0);
            while k < pe {
                next = next.max(k);
                if next == pe {
                    if !found_in_pass {
                        break;
                    }
                    (next, found_in_pass) = (k, false);
                    continue;
                }
                if next == k && self.pending_pivots > 0 {
                    self.apply_pending(m, pending, k, k);
                    if self.passes_as_one(m, k, u) {
                        self.eliminate_one_pending(m, pe, k, k - pending);
                        k += 1;
                        found_in_pass = true;
                        if k - pending == self.pending_pivots {
                            self.flush_pending(m, pe, pending, k, k);
                            pending = k;
                        }
                        continue;
                    }
                    self.flush_pending(m, pe, pending, k, k + 1);
                    pending = k;
                }
                match self.test_pivot(m, pe, k, next, u) {
                    Some(pivot) => {
                        k = self.apply_pivot(m, pe, k, pivot);
                        pending = k;
                        found_in_pass = true;
                    }
                    None => next += 1,
                }
            }
            debug_assert!(pending == k || k == pe);
            if k < pe && pe == p {
                // Every candidate failed: delay them, unless this is a root.
                if !is_root {
                    self.trailing_update(m, pe, k0, k);
                    break;
                }
                while k < p {
                    let pivot = self.best_pivot(m, p, k)?;
                    k = self.apply_pivot(m, p, k, pivot);
                }
            }
            self.trailing_update(m, pe, k0, k);
        }
        Some(k)
    }

    /// Whether column `k` (up to date) passes as a 1x1 pivot at step `k`: the first test of
    /// [`Worker::test_pivot`] for `c = k`, which reads column `k` only, and needs only its
    /// largest entry (not the row where it is).
    fn passes_as_one(&self, m: usize, k: usize, u: f64) -> bool {
        let d = self.at(m, k, k);
        let gamma = norm_inf(&self.front[k * m + k + 1..(k + 1) * m]);
        is_pivot(d) && d.abs() >= u * gamma
    }

    /// [`Worker::eliminate_one`] without the update of the fully-summed columns after `k`:
    /// its multipliers go to slot `slot` of the pending ones instead.
    fn eliminate_one_pending(&mut self, m: usize, p: usize, k: usize, slot: usize) {
        let f = &mut self.front;
        let d = f[k + k * m];
        self.pending_w[slot * m + k + 1..slot * m + p]
            .copy_from_slice(&f[k * m + k + 1..k * m + p]);
        let inv = 1.0 / d;
        for x in &mut f[k * m + k + 1..(k + 1) * m] {
            *x *= inv;
        }
        self.d_diag.push(d);
        self.d_off.push(0.0);
    }

    /// Applies the pending pivots' updates to the columns `start..p`.
    fn flush_pending(&mut self, m: usize, p: usize, from: usize, to: usize, start: usize) {
        if from < to {
            for j in start..p {
                self.apply_pending(m, from, to, j);
            }
        }
    }

    /// Applies the updates of the pending pivots `from..to` (1x1, in slots `0..to - from`) to
    /// column `j` (rows `j..m`) in one pass: each entry gets the same subtractions, in the
    /// same order, as from one [`Worker::eliminate_one`] after the other, so the factor is
    /// the same to the bit.
    fn apply_pending(&mut self, m: usize, from: usize, to: usize, j: usize) {
        let (head, tail) = self.front.split_at_mut(j * m);
        let x = &mut tail[j..m];
        let mut ls: [&[f64]; PENDING_PIVOTS] = [&[]; PENDING_PIVOTS];
        let mut ws = [0.0; PENDING_PIVOTS];
        let mut n = 0;
        for t in 0..to - from {
            let w = self.pending_w[t * m + j];
            // A zero multiplier is skipped, as `eliminate_one` skips it.
            if w != 0.0 {
                let col = (from + t) * m;
                ls[n] = &head[col + j..col + m];
                ws[n] = w;
                n += 1;
            }
        }
        match n {
            0 => {}
            1 => subtract_products::<1>(x, [ls[0]], [ws[0]]),
            2 => subtract_products::<2>(x, [ls[0], ls[1]], [ws[0], ws[1]]),
            3 => subtract_products::<3>(x, [ls[0], ls[1], ls[2]], [ws[0], ws[1], ws[2]]),
            _ => subtract_products::<4>(x, [ls[0], ls[1], ls[2], ls[3]], ws),
        }
    }

    /// Moves the pivot to position `k` (and `k + 1`) and eliminates it; returns the next `k`.
    fn apply_pivot(&mut self, m: usize, p: usize, k: usize, pivot: Pivot) -> usize {
        match pivot {
            Pivot::One(c) => {
                self.swap(m, k, c);
                self.eliminate_one(m, p, k);
                k + 1
            }
            Pivot::Two(c, r) => {
                self.swap(m, k, c);
                // `r` may have been the row swapped out of position k.
                let r = if r == k { c } else { r };
                self.swap(m, k + 1, r);
                self.eliminate_two(m, p, k);
                k + 2
            }
        }
    }

    /// The update of the columns after a panel (`pe..m`) by its pivots `k0..k1`: `A₂₂ -= L₂ D
    /// L₂ᵀ`, as one matrix product (the bulk of the flops, so faer's kernel).
    fn trailing_update(&mut self, m: usize, pe: usize, k0: usize, k1: usize) {
        let (p, rest, npiv) = (pe, m - pe, k1 - k0);
        if npiv == 0 || rest == 0 {
            return;
        }
        let d_start = self.d_diag.len() - npiv;
        // W = L₂ D, column by column (a 2x2 block mixes its two columns).
        // Every entry is written below: no zeroing.
        if self.work.len() < rest * npiv {
            self.work.resize(rest * npiv, 0.0);
        }
        let work = &mut self.work[..rest * npiv];
        let mut t = 0;
        while t < npiv {
            let (a, b) = (self.d_diag[d_start + t], self.d_off[d_start + t]);
            let k = k0 + t;
            if b == 0.0 {
                for i in 0..rest {
                    work[i + t * rest] = a * self.front[p + i + k * m];
                }
                t += 1;
            } else {
                let c = self.d_diag[d_start + t + 1];
                for i in 0..rest {
                    let (l1, l2) = (self.front[p + i + k * m], self.front[p + i + (k + 1) * m]);
                    work[i + t * rest] = a * l1 + b * l2;
                    work[i + (t + 1) * rest] = b * l1 + c * l2;
                }
                t += 2;
            }
        }
        let (left, right) = self.front[..m * m].split_at_mut(p * m);
        let l2 = MatRef::from_column_major_slice(&left[k0 * m..k1 * m], m, npiv).subrows(p, rest);
        let w = MatRef::from_column_major_slice(&self.work[..rest * npiv], rest, npiv);
        let c = MatMut::from_column_major_slice_mut(right, m, rest).subrows_mut(p, rest);
        matmul(
            c,
            BlockStructure::TriangularLower,
            Accum::Add,
            l2,
            BlockStructure::Rectangular,
            w.transpose(),
            BlockStructure::Rectangular,
            -1.0,
            Par::Seq,
        );
    }

    #[inline]
    fn at(&self, m: usize, i: usize, j: usize) -> f64 {
        self.front[i.max(j) + i.min(j) * m]
    }

    /// Largest |entry| of active column `c` (rows `k..m`, `c < p`) off the diagonal, excluding
    /// row `skip`, and the fully-summed row (in `k..p`) where it is largest.
    fn column_max(&self, m: usize, p: usize, k: usize, c: usize, skip: usize) -> (f64, usize) {
        let (gamma, arg, _) = self.column_max_parts(m, p, k, c, skip);
        (gamma, arg)
    }

    /// [`Multifrontal::column_max`], and also the column's largest |entry| without the row
    /// it returns (what the 2x2 test needs next).
    fn column_max_parts(
        &self,
        m: usize,
        p: usize,
        k: usize,
        c: usize,
        skip: usize,
    ) -> (f64, usize, f64) {
        debug_assert!(c < p);
        // The largest and second largest fully-summed entries (the largest's row is `arg`).
        let (mut arg, mut arg_val, mut second) = (usize::MAX, 0.0f64, 0.0f64);
        let mut visit = |i: usize, v: f64| {
            if i != skip {
                if v > arg_val {
                    second = arg_val;
                    arg_val = v;
                    arg = i;
                } else {
                    second = second.max(v);
                }
            }
        };
        // Above the diagonal, column c is row c of the lower storage (strided); below, it is
        // contiguous. Rows from p on are no 2x2 partners: their maximum alone is wanted, in a
        // loop that vectorises (the pivot tests are a large part of the factorisation).
        for i in k..c {
            visit(i, self.front[c + i * m].abs());
        }
        let column = &self.front[c * m..(c + 1) * m];
        for (i, v) in column[c + 1..p].iter().enumerate() {
            visit(c + 1 + i, v.abs());
        }
        let rest = &column[p..];
        let rest_max = if (p..m).contains(&skip) {
            norm_inf(&rest[..skip - p]).max(norm_inf(&rest[skip - p + 1..]))
        } else {
            norm_inf(rest)
        };
        (arg_val.max(rest_max), arg, second.max(rest_max))
    }

    /// Whether fully-summed column `c` gives an acceptable pivot at step `k`: a 1x1 pivot with
    /// `|a_cc| >= u γ_c`, or else a 2x2 pivot with the column's largest fully-summed entry
    /// that passes Duff and Reid's test `|P⁻¹| (γ_c, γ_r)ᵀ <= (1/u, 1/u)ᵀ`.
    fn test_pivot(&self, m: usize, p: usize, k: usize, c: usize, u: f64) -> Option<Pivot> {
        let d = self.at(m, c, c);
        let (gamma, r, gc) = self.column_max_parts(m, p, k, c, usize::MAX);
        if is_pivot(d) && d.abs() >= u * gamma {
            return Some(Pivot::One(c));
        }
        if r == usize::MAX {
            return None;
        }
        let (a, b, e) = (d, self.at(m, r, c), self.at(m, r, r));
        let det = a * e - b * b;
        if !is_pivot(det) {
            return None;
        }
        let gr = self.column_max(m, p, k, r, c).0;
        ((e.abs() * gc + b.abs() * gr) * u <= det.abs()
            && (b.abs() * gc + a.abs() * gr) * u <= det.abs())
        .then_some(Pivot::Two(c, r))
    }

    /// At a root, where nothing passes the threshold: the largest non-zero diagonal entry, or
    /// failing that the largest 2x2 block; None if the remaining block is zero (singular).
    fn best_pivot(&self, m: usize, p: usize, k: usize) -> Option<Pivot> {
        let best = (k..p).max_by(|&a, &b| {
            let (x, y) = (self.at(m, a, a).abs(), self.at(m, b, b).abs());
            x.total_cmp(&y)
        })?;
        let d = self.at(m, best, best);
        if is_pivot(d) {
            return Some(Pivot::One(best));
        }
        for c in k..p {
            let (_, r) = self.column_max(m, p, k, c, usize::MAX);
            if r != usize::MAX {
                let (a, b, e) = (self.at(m, c, c), self.at(m, r, c), self.at(m, r, r));
                if is_pivot(a * e - b * b) {
                    return Some(Pivot::Two(c, r));
                }
            }
        }
        None
    }

    /// Symmetric interchange of rows and columns `a` and `b` of the front (lower storage),
    /// including the `L` columns already computed, and of the front's row indices.
    fn swap(&mut self, m: usize, a: usize, b: usize) {
        if a == b {
            return;
        }
        let (p, q) = (a.min(b), a.max(b));
        let f = &mut self.front;
        for j in 0..p {
            f.swap(p + j * m, q + j * m);
        }
        for j in p + 1..q {
            f.swap(j + p * m, q + j * m);
        }
        for i in q + 1..m {
            f.swap(i + p * m, i + q * m);
        }
        f.swap(p + p * m, q + q * m);
        self.front_rows.swap(p, q);
    }

    /// Eliminates the 1x1 pivot at `k`: column `k` becomes `L`'s, and the other fully-summed
    /// columns (`..p`) are updated; the rest waits for [`Multifrontal::trailing_update`].
    fn eliminate_one(&mut self, m: usize, p: usize, k: usize) {
        let f = &mut self.front;
        let d = f[k + k * m];
        self.work.clear();
        self.work.extend_from_slice(&f[k + k * m..(k + 1) * m]);
        let inv = 1.0 / d;
        for x in &mut f[k * m + k + 1..(k + 1) * m] {
            *x *= inv;
        }
        for j in k + 1..p {
            let wj = self.work[j - k];
            if wj == 0.0 {
                continue;
            }
            let (head, tail) = f.split_at_mut(j * m);
            let lk = &head[k * m + j..(k + 1) * m];
            for (x, &l) in tail[j..m].iter_mut().zip(lk) {
                *x -= l * wj;
            }
        }
        self.d_diag.push(d);
        self.d_off.push(0.0);
    }

    /// Eliminates the 2x2 pivot at `k, k + 1`, updating the fully-summed columns as
    /// [`Multifrontal::eliminate_one`].
    fn eliminate_two(&mut self, m: usize, p: usize, k: usize) {
        let f = &mut self.front;
        let (a, b, c) = (f[k + k * m], f[k + 1 + k * m], f[k + 1 + (k + 1) * m]);
        let det = a * c - b * b;
        self.work.clear();
        self.work.extend_from_slice(&f[k * m..(k + 1) * m]);
        self.work2.clear();
        self.work2.extend_from_slice(&f[(k + 1) * m..(k + 2) * m]);
        for i in k + 2..m {
            let (w1, w2) = (self.work[i], self.work2[i]);
            f[i + k * m] = (w1 * c - w2 * b) / det;
            f[i + (k + 1) * m] = (w2 * a - w1 * b) / det;
        }
        // The 2x2 block lives in D; L's diagonal block is the identity.
        f[k + 1 + k * m] = 0.0;
        for j in k + 2..p {
            let (w1, w2) = (self.work[j], self.work2[j]);
            if w1 == 0.0 && w2 == 0.0 {
                continue;
            }
            let (head, tail) = f.split_at_mut(j * m);
            let l1 = &head[k * m + j..(k + 1) * m];
            let l2 = &head[(k + 1) * m + j..(k + 2) * m];
            for ((x, &a), &b) in tail[j..m].iter_mut().zip(l1).zip(l2) {
                *x -= a * w1 + b * w2;
            }
        }
        self.d_diag.push(a);
        self.d_off.push(b);
        self.d_diag.push(c);
        self.d_off.push(0.0);
    }
}

/// At most this many eliminated pivots wait to update the panel together.
const PENDING_PIVOTS: usize = 4;

/// `x_i ← (…((x_i − l₀ᵢ w₀) − l₁ᵢ w₁) …) − l_{N−1,i} w_{N−1}` for every `i`.
#[inline(always)]
fn subtract_products<const N: usize>(x: &mut [f64], ls: [&[f64]; N], ws: [f64; N]) {
    let len = x.len();
    let ls = ls.map(|l| &l[..len]);
    for i in 0..len {
        let mut v = x[i];
        for t in 0..N {
            v -= ls[t][i] * ws[t];
        }
        x[i] = v;
    }
}

/// A pivot of the equilibrated matrix (whose rows have largest entries near 1) smaller than
/// this is counted by [`Multifrontal::tiny_pivots`]: rounding noise around zero, if the matrix
/// is singular to working precision, or a genuinely tiny diagonal (a barrier term of a variable
/// running off to infinity).
const TINY_PIVOT: f64 = 1e-15;

impl Multifrontal {
    /// Inertia of `D`: a 1x1 block by its sign, a 2x2 block by its determinant's sign (both
    /// of the trace's sign when positive, one of each when negative); and the tiny pivots.
    fn inertia(&mut self) -> Inertia {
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
    fn count_inertia(&self, inertia: &mut Inertia, tiny: &mut usize) {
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
    fn solve_columns<const K: usize>(&mut self, b: [&mut [f64]; K]) {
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
    fn backward_in_parallel<const K: usize>(&mut self) {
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
struct SolveScratch {
    x: Vec<f64>,
    local: Vec<f64>,
}

/// The forward solve of one front, in place on `x` (interleaved, `K` right-hand sides):
/// `L y = b` on its rows, then, its pivots being final (no later front touches a pivot row),
/// `D z = y` on them.
fn forward_front<const K: usize>(f: &FrontFactor, w: &Worker, x: &mut [f64], local: &mut [f64]) {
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
fn copy_pivot_rows<const K: usize>(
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
const BACKWARD_BLOCK: usize = 4;

/// The backward solve `Lᵀ x = z` of one front, in place on `x` (interleaved, `K` right-hand
/// sides): its rows gathered into `local`, then its pivot columns in blocks of
/// [`BACKWARD_BLOCK`], last block first, and its pivots' rows scattered back. In a block, the
/// columns' dot products with the rows below the block (solved by then) run side by side
/// ([`dots_below`]), then the block's own triangle is solved column by column. Column by
/// column throughout, each sum would wait for the one before it (the next column starts with
/// the row just solved), and the solve would run at one addition per floating-point latency.
fn backward_front<const K: usize>(f: &FrontFactor, w: &Worker, x: &mut [f64], local: &mut [f64]) {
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
fn dots_below<const C: usize, const K: usize>(cols: [&[f64]; C], x: &[f64]) -> [[f64; K]; C] {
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

/// Groups `(key, value)` pairs by key (`key < keys`), stably: returns `ptr` and `values` with
/// the values of key `k` at `values[ptr[k]..ptr[k + 1]]`, in the order they came. A counting
/// sort: the analysis builds its sparse structures with it instead of a vector per key.
pub(crate) fn bucket<T: Copy + Default>(
    keys: usize,
    pairs: impl Iterator<Item = (usize, T)> + Clone,
) -> (Vec<usize>, Vec<T>) {
    let mut ptr = vec![0usize; keys + 1];
    for (k, _) in pairs.clone() {
        ptr[k + 1] += 1;
    }
    for k in 0..keys {
        ptr[k + 1] += ptr[k];
    }
    let mut next = ptr.clone();
    let mut values = vec![T::default(); ptr[keys]];
    for (k, v) in pairs {
        values[next[k]] = v;
        next[k] += 1;
    }
    (ptr, values)
}

/// A fill-reducing order for a KKT matrix that keeps each constraint row next to a variable of
/// it. A constraint row has a zero diagonal: ordered on its own, as AMD does with a row of few
/// entries, it is a zero pivot wherever it lands first and must be delayed. Here each constraint
/// is matched with a distinct variable of its row (greedily, fewest entries first), each pair is
/// one node of the graph that AMD orders, and the pair is put back as variable then constraint:
/// once the variable is eliminated, the constraint's pivot is no longer zero, and when the
/// variable's is, the two make a 2x2 pivot in the same or the parent front.
/// Returns the permutation (forward: new to old; inverse).
fn saddle_point_order(
    n: usize,
    n_primal: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    diagonal_given: &[bool],
) -> Result<(Vec<usize>, Vec<usize>), KktError> {
    // Variables of each constraint row, and the number of entries of each index.
    let mut degree = vec![0usize; n];
    let mut row_vars: Vec<Vec<usize>> = vec![Vec::new(); n - n_primal.min(n)];
    // A variable without a Hessian diagonal entry in the pattern (one that enters only
    // linearly, as accelerations do in inverse dynamics) has a zero pivot unless a bound's
    // barrier term or δ_w fills it: it needs a partner constraint most.
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            if r != c {
                degree[r] += 1;
                degree[c] += 1;
            }
            if r >= n_primal && c < n_primal {
                row_vars[r - n_primal].push(c);
            }
        }
    }
    let mut partner = vec![usize::MAX; n];
    let mut constraints: Vec<usize> = (n_primal..n).collect();
    constraints.sort_by_key(|&r| degree[r]);
    for r in constraints {
        let best = row_vars[r - n_primal]
            .iter()
            .copied()
            .filter(|&v| partner[v] == usize::MAX)
            .min_by_key(|&v| (diagonal_given[v], degree[v]));
        if let Some(v) = best {
            partner[v] = r;
            partner[r] = v;
        }
    }
    // The compressed graph: one node per pair or unpaired index.
    let mut node_of = vec![usize::MAX; n];
    let mut members: Vec<(usize, usize)> = Vec::new();
    for i in 0..n {
        if node_of[i] != usize::MAX {
            continue;
        }
        let node = members.len();
        node_of[i] = node;
        match partner[i] {
            usize::MAX => members.push((i, usize::MAX)),
            j => {
                node_of[j] = node;
                // Variable first.
                members.push((i.min(j), i.max(j)));
            }
        }
    }
    let nn = members.len();
    let mut cols: Vec<Vec<usize>> = vec![Vec::new(); nn];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            let (a, b) = (node_of[r], node_of[c]);
            if a != b {
                cols[a.min(b)].push(a.max(b));
            }
        }
    }
    let mut c_ptr = vec![0usize];
    let mut c_row = Vec::new();
    for (j, col) in cols.iter_mut().enumerate() {
        col.push(j);
        col.sort_unstable();
        col.dedup();
        c_row.extend_from_slice(col);
        c_ptr.push(c_row.len());
    }
    let graph = SymbolicSparseColMatRef::new_checked(nn, nn, &c_ptr, None, &c_row);
    let (mut node_fwd, mut node_inv) = (vec![0usize; nn], vec![0usize; nn]);
    let mut mem = MemBuffer::new(amd::order_scratch::<usize>(nn, c_row.len()));
    amd::order(
        &mut node_fwd,
        &mut node_inv,
        graph,
        amd::Control::default(),
        MemStack::new(&mut mem),
    )
    .map_err(|e| KktError::Symbolic(format!("{e:?}")))?;
    let mut forward = Vec::with_capacity(n);
    for &node in &node_fwd {
        let (a, b) = members[node];
        forward.push(a);
        if b != usize::MAX {
            forward.push(b);
        }
    }
    let mut inverse = vec![0; n];
    for (new, &old) in forward.iter().enumerate() {
        inverse[old] = new;
    }
    Ok((forward, inverse))
}

/// Supernodes are merged into their parent while the merged one has at most this many
/// columns (MA57's `NEMIN` plays the same part).
const AMALGAMATE_PIVOTS: usize = 16;

/// The parent of each supernode in the assembly tree: the supernode owning the first row of
/// its pattern.
fn supernode_parents(
    n: usize,
    sn_begin: &[usize],
    sn_pattern_ptr: &[usize],
    sn_pattern: &[usize],
) -> Vec<Option<usize>> {
    let ns = sn_begin.len() - 1;
    let mut sn_of_col = vec![0; n];
    for s in 0..ns {
        sn_of_col[sn_begin[s]..sn_begin[s + 1]].fill(s);
    }
    (0..ns)
        .map(|s| {
            sn_pattern[sn_pattern_ptr[s]..sn_pattern_ptr[s + 1]]
                .first()
                .map(|&r| sn_of_col[r])
        })
        .collect()
}

/// Relaxed amalgamation: merges small supernodes into their parents, so that the saddle-point
/// order's many fronts of one variable-constraint pair become fronts of several pivots. A
/// merged front has explicit zeros (the child's columns get the parent's whole pattern), but
/// the assembly, the copies and the pivot search per pivot shrink with the number of fronts,
/// and those dominate on small fronts. A merged child need not be the parent's last child: the
/// columns are renumbered in a postorder of the merged tree (any postorder of the elimination
/// tree gives the same fill).
///
/// Takes the ordering (`forward`: new to old) and the supernodes in it; returns the new
/// ordering (forward, inverse) and the merged supernodes in it.
#[allow(clippy::type_complexity)]
fn amalgamate(
    forward: &[usize],
    sn_begin: &[usize],
    sn_pattern_ptr: &[usize],
    sn_pattern: &[usize],
    parent: &[Option<usize>],
    max_pivots: usize,
) -> (Vec<usize>, Vec<usize>, Vec<usize>, Vec<usize>, Vec<usize>) {
    let ns = sn_begin.len() - 1;
    let n = forward.len();
    // group[s]: the supernode whose group s was merged into (the group's top). Children come
    // before parents, so a group is complete when its top's parent is considered.
    let mut top: Vec<usize> = (0..ns).collect();
    let mut pivots: Vec<usize> = (0..ns).map(|s| sn_begin[s + 1] - sn_begin[s]).collect();
    fn find(top: &mut [usize], mut s: usize) -> usize {
        while top[s] != s {
            top[s] = top[top[s]];
            s = top[s];
        }
        s
    }
    for s in 0..ns {
        let Some(p) = parent[s] else { continue };
        let (gs, gp) = (find(&mut top, s), find(&mut top, p));
        if pivots[gs] + pivots[gp] <= max_pivots {
            top[gs] = gp;
            pivots[gp] += pivots[gs];
        }
    }
    let group: Vec<usize> = (0..ns).map(|s| find(&mut top, s)).collect();
    // The merged tree, and a postorder of it (roots in their order, children in theirs).
    let mut kids: Vec<Vec<usize>> = vec![Vec::new(); ns];
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ns];
    let mut roots = Vec::new();
    for s in 0..ns {
        members[group[s]].push(s);
        if group[s] == s {
            match parent[s] {
                Some(p) => kids[group[p]].push(s),
                None => roots.push(s),
            }
        }
    }
    let mut post = Vec::new();
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for &r in &roots {
        stack.push((r, 0));
        while let Some((g, i)) = stack.pop() {
            if i < kids[g].len() {
                stack.push((g, i + 1));
                stack.push((kids[g][i], 0));
            } else {
                post.push(g);
            }
        }
    }
    // Renumber: each group's columns, its members in their old order, groups in postorder.
    let mut new_of_old = vec![0; n];
    let mut new_begin = vec![0];
    let mut next = 0;
    for &g in &post {
        for &s in &members[g] {
            for c in sn_begin[s]..sn_begin[s + 1] {
                new_of_old[c] = next;
                next += 1;
            }
        }
        new_begin.push(next);
    }
    // A group's pattern is its top's: a child's rows lie in its parent's columns and pattern.
    let mut new_ptr = vec![0];
    let mut new_pattern = Vec::new();
    for &g in &post {
        let start = new_pattern.len();
        new_pattern.extend(
            sn_pattern[sn_pattern_ptr[g]..sn_pattern_ptr[g + 1]]
                .iter()
                .map(|&r| new_of_old[r]),
        );
        new_pattern[start..].sort_unstable();
        new_ptr.push(new_pattern.len());
    }
    let mut new_forward = vec![0; n];
    for old in 0..n {
        new_forward[new_of_old[old]] = forward[old];
    }
    let mut new_inverse = vec![0; n];
    for (new, &orig) in new_forward.iter().enumerate() {
        new_inverse[orig] = new;
    }
    (new_forward, new_inverse, new_begin, new_ptr, new_pattern)
}

/// Below this many flops a factorisation stays on one thread: forking costs tens of
/// microseconds, a factorisation of 1e6 flops about 0.3 ms.
const MIN_PARALLEL_FLOPS: f64 = 1e6;

/// Below this many entries the equilibration's sweeps stay on one thread (a sweep takes about
/// 3 ns an entry).
const MIN_PARALLEL_ENTRIES: usize = 20_000;

impl Schedule {
    /// Maps subtrees to `workers` workers (Geist and Ng's layer search, "Task scheduling for
    /// parallel sparse Cholesky factorization", 1989): starting from the roots, the heaviest
    /// subtree of the layer is replaced by its children (its own front joins the top) until
    /// the estimated time, the largest worker's load plus the top's, stops improving; each
    /// layer is spread over the workers heaviest first. A chain-like tree (a trajectory's)
    /// has a heavy path, and the search walks down it to where two large branches split.
    /// With fewer than two workers, or no gain, everything is the top's.
    fn new(
        parent: &[Option<usize>],
        child_ptr: &[usize],
        children: &[usize],
        flops: &[f64],
        workers: usize,
    ) -> Schedule {
        let ns = flops.len();
        let sequential = Schedule {
            parallel: Vec::new(),
            top: (0..ns).collect(),
        };
        if workers < 2 {
            return sequential;
        }
        let mut subtree = flops.to_vec();
        let mut first = (0..ns).collect::<Vec<_>>();
        for s in 0..ns {
            if let Some(p) = parent[s] {
                subtree[p] += subtree[s];
                first[p] = first[p].min(first[s]);
            }
        }
        let total: f64 = flops.iter().sum();
        // Heaviest first onto the least loaded worker.
        let spread = |layer: &[usize]| {
            let mut sorted = layer.to_vec();
            sorted.sort_by(|&a, &b| subtree[b].total_cmp(&subtree[a]).then(a.cmp(&b)));
            let mut bins: Vec<(f64, Vec<usize>)> = vec![(0.0, Vec::new()); workers];
            for r in sorted {
                let bin = (0..workers)
                    .min_by(|&a, &b| bins[a].0.total_cmp(&bins[b].0))
                    .unwrap_or(0);
                bins[bin].0 += subtree[r];
                bins[bin].1.push(r);
            }
            bins
        };
        let mut layer: Vec<usize> = (0..ns).filter(|&s| parent[s].is_none()).collect();
        let mut top_flops = 0.0;
        let (mut best_time, mut best_layer) = (total, None);
        for _ in 0..ns {
            let load = spread(&layer).iter().map(|b| b.0).fold(0.0, f64::max);
            if load + top_flops < best_time {
                (best_time, best_layer) = (load + top_flops, Some(layer.clone()));
            }
            let Some(i) =
                (0..layer.len()).max_by(|&a, &b| subtree[layer[a]].total_cmp(&subtree[layer[b]]))
            else {
                break;
            };
            let heaviest = layer[i];
            let kids = &children[child_ptr[heaviest]..child_ptr[heaviest + 1]];
            // Splitting further cannot gain much once the heaviest is a small share.
            if kids.is_empty() || subtree[heaviest] < total / (8 * workers) as f64 {
                break;
            }
            top_flops += flops[heaviest];
            layer.swap_remove(i);
            layer.extend_from_slice(kids);
        }
        // Not worth a fork unless it saves a tenth.
        let Some(layer) = best_layer.filter(|_| best_time < 0.9 * total) else {
            return sequential;
        };
        let mut in_subtree = vec![false; ns];
        let parallel: Vec<Vec<usize>> = spread(&layer)
            .into_iter()
            .map(|(_, mut roots)| {
                roots.sort_unstable();
                let mut fronts = Vec::new();
                for r in roots {
                    // A subtree is a contiguous range of the postorder.
                    fronts.extend(first[r]..=r);
                    in_subtree[first[r]..=r].fill(true);
                }
                fronts
            })
            .collect();
        let top = (0..ns).filter(|&s| !in_subtree[s]).collect();
        Schedule { parallel, top }
    }
}

impl Tree {
    /// Sets each supernode's worker from the schedule, and which complements stay in place.
    fn assign_owners(&mut self) {
        let ns = self.parent.len();
        let top_worker = self.schedule.parallel.len();
        self.owner = vec![top_worker; ns];
        for (id, fronts) in self.schedule.parallel.iter().enumerate() {
            for &s in fronts {
                self.owner[s] = id;
            }
        }
        self.in_place = (0..ns)
            .map(|s| self.parent[s] == Some(s + 1) && self.owner[s] == self.owner[s + 1])
            .collect();
    }
}

/// Where column `j` of a front's `L` starts in its packed storage: columns `0..j` hold
/// `m − 1, m − 2, ...` entries.
fn column_offset(m: usize, j: usize) -> usize {
    j * (m - 1) - j * j.saturating_sub(1) / 2
}

/// Whether a diagonal entry (or a 2x2 block's determinant) can be a pivot: finite and not zero.
/// As in MA27 there is no relative null-pivot test: where a rank-deficient matrix leaves
/// rounding noise instead of a zero, the noise is a pivot, and the inertia it gives (too few
/// negative eigenvalues, or a random sign) is what tells the interior-point method to add δ_c
/// (see the inertia correction in `ipm.rs`).
fn is_pivot(d: f64) -> bool {
    d.is_finite() && d != 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random saddle-point pattern (lower triangle, CSC, diagonal present).
    fn random_pattern(seed: u64, nx: usize, nc: usize) -> (Vec<usize>, Vec<usize>, Vec<bool>) {
        let mut state = seed;
        let mut next = |k: usize| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) as usize) % k
        };
        let n = nx + nc;
        let mut cols: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
        for i in 0..nx {
            let j = next(nx);
            cols[i.min(j)].push(i.max(j));
        }
        for k in 0..nc {
            for _ in 0..3 {
                cols[next(nx)].push(nx + k);
            }
        }
        let (mut ptr, mut rows) = (vec![0], Vec::new());
        for c in &mut cols {
            c.sort_unstable();
            c.dedup();
            rows.extend_from_slice(c);
            ptr.push(rows.len());
        }
        let given = (0..n).map(|i| i < nx).collect();
        (ptr, rows, given)
    }

    /// The factor and the solves are the same, to the bit, whatever the number of parallel
    /// workers: each front's arithmetic does not depend on who factors it or solves with it
    /// (200 patterns and up to 6 workers: with 20 and up to 3, a parallel forward solve
    /// that replayed the subtrees' updates of the top's rows in the wrong order
    /// went unnoticed). The values make the
    /// primal block indefinite, so that pivots are delayed, also across workers' subtrees.
    /// Nor does the factor depend on how many eliminated pivots wait to update their panel
    /// together (0, each at once, is the reference).
    #[test]
    fn parallel_subtrees_and_pending_updates_give_the_sequential_factor_bit_for_bit() {
        let mut parallel_runs = 0;
        for seed in 0..200u64 {
            let (nx, nc) = (
                300 + (seed as usize * 37) % 200,
                80 + (seed as usize * 11) % 60,
            );
            let n = nx + nc;
            let (ptr, rows, given) = random_pattern(seed, nx, nc);
            let mut state = seed + 17;
            let mut uniform = || {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            let values: Vec<f64> = (0..n)
                .flat_map(|c| rows[ptr[c]..ptr[c + 1]].iter().map(move |&r| (r, c)))
                .map(|(r, c)| match (r == c, c < nx) {
                    (true, true) => 2.5 * uniform() - 0.5,
                    (true, false) => 0.0,
                    _ => 2.0 * uniform() - 1.0,
                })
                .collect();
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut mf = Multifrontal::analyze(n, &ptr, &rows, Some(nx), &given, 0.1).unwrap();
            let mut run = |workers: usize, pending: usize| {
                mf.set_workers(workers, 0.0, 0);
                mf.set_pending_pivots(pending);
                let parallel = !mf.tree.schedule.parallel.is_empty();
                let inertia = mf.factorize(&values);
                let mut x = rhs.clone();
                // And two right-hand sides in one pass, the second the first's reverse.
                let (mut x1, mut x2) = (rhs.clone(), rhs.iter().rev().copied().collect::<Vec<_>>());
                if inertia.zero == 0 {
                    mf.solve(&mut x);
                    mf.solve_two(&mut x1, &mut x2);
                }
                let bits: Vec<u64> = [x, x1, x2].concat().iter().map(|v| v.to_bits()).collect();
                (parallel, inertia, mf.delayed_pivots(), bits)
            };
            // One thread, each pivot updating its panel at once: the reference.
            let (_, inertia, delayed, x) = run(0, 0);
            for (workers, pending) in [
                (0, 1),
                (0, 2),
                (0, PENDING_PIVOTS),
                (2, 0),
                (3, 3),
                (4, PENDING_PIVOTS),
                (6, PENDING_PIVOTS),
            ] {
                let (parallel, p_inertia, p_delayed, p_x) = run(workers, pending);
                parallel_runs += usize::from(parallel);
                assert_eq!(p_inertia.zero == 0, inertia.zero == 0, "seed {seed}");
                if inertia.zero == 0 {
                    assert_eq!(p_inertia, inertia, "seed {seed}, {workers} workers");
                    assert_eq!(p_delayed, delayed, "seed {seed}, {workers} workers");
                    assert!(p_x == x, "seed {seed}, {workers} workers: solutions differ");
                }
            }
        }
        // The patterns have independent subtrees: most runs were parallel ones.
        assert!(
            parallel_runs >= 600,
            "only {parallel_runs} of 800 parallel runs were parallel"
        );
    }

    #[test]
    fn amalgamation_keeps_a_valid_assembly_tree() {
        for seed in 0..50 {
            let (nx, nc) = (30 + (seed as usize * 7) % 90, 10 + (seed as usize * 3) % 30);
            let (ptr, rows, given) = random_pattern(seed, nx, nc);
            let mf = Multifrontal::analyze(nx + nc, &ptr, &rows, Some(nx), &given, 1e-8).unwrap();
            let ns = mf.tree.sn_begin.len() - 1;
            assert_eq!(mf.tree.sn_begin[ns], nx + nc);
            for s in 0..ns {
                let pattern =
                    &mf.tree.sn_pattern[mf.tree.sn_pattern_ptr[s]..mf.tree.sn_pattern_ptr[s + 1]];
                // Sorted, below the supernode's columns.
                assert!(pattern.windows(2).all(|w| w[0] < w[1]), "seed {seed}");
                assert!(pattern.iter().all(|&r| r >= mf.tree.sn_begin[s + 1]));
                // A parent after its child (a postorder), and the child's rows in the
                // parent's columns and pattern: what the extend-add relies on.
                if let Some(p) = mf.tree.parent[s] {
                    assert!(p > s);
                    let (pb, pe) = (mf.tree.sn_begin[p], mf.tree.sn_begin[p + 1]);
                    let pp = &mf.tree.sn_pattern
                        [mf.tree.sn_pattern_ptr[p]..mf.tree.sn_pattern_ptr[p + 1]];
                    assert!(
                        pattern
                            .iter()
                            .all(|r| (pb..pe).contains(r) || pp.contains(r)),
                        "seed {seed}: supernode {s}'s rows outside its parent {p}"
                    );
                }
            }
            // Every original entry lies in some front: its column's supernode holds its row.
            let mut sn_of = vec![0; nx + nc];
            for s in 0..ns {
                sn_of[mf.tree.sn_begin[s]..mf.tree.sn_begin[s + 1]].fill(s);
            }
            for col in 0..nx + nc {
                let s = sn_of[col];
                let pattern =
                    &mf.tree.sn_pattern[mf.tree.sn_pattern_ptr[s]..mf.tree.sn_pattern_ptr[s + 1]];
                for &r in &mf.tree.a_row[mf.tree.a_col_ptr[col]..mf.tree.a_col_ptr[col + 1]] {
                    assert!(
                        r < mf.tree.sn_begin[s + 1] || pattern.contains(&r),
                        "seed {seed}"
                    );
                }
            }
            // Supernodes were merged: these sparse random patterns have fundamental supernodes
            // of one or two columns, and the merged fronts average more than four.
            assert!(
                4 * ns < nx + nc,
                "seed {seed}: {ns} fronts for order {}",
                nx + nc
            );
        }
    }
}
