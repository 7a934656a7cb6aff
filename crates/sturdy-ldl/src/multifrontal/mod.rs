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

use crate::kkt::{Inertia, KktError};
use crate::vector::norm_inf;
use sturdy_parallel as parallel;

mod amalgamation;
mod analysis;
mod equilibration;
mod front;
mod inertia;
mod ordering;
mod schedule;
mod solve;
#[cfg(test)]
mod tests;

use amalgamation::{amalgamate, supernode_parents, AMALGAMATE_PIVOTS};
pub(crate) use ordering::bucket;
use ordering::saddle_point_order;
use schedule::{MIN_PARALLEL_ENTRIES, MIN_PARALLEL_FLOPS};
use solve::SolveScratch;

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

/// A worker's fronts, factored in order until one fails ([`Worker::factor_front`]), in the
/// CPU's vector instructions ([`parallel::vectorized`]).
struct FactorFronts<'a> {
    worker: &'a mut Worker,
    id: usize,
    tree: &'a Tree,
    matrix: Scaled<'a>,
    u: f64,
    others: &'a [Worker],
    fronts: &'a [usize],
}

impl parallel::Kernel for FactorFronts<'_> {
    type Output = bool;
    #[inline(always)]
    fn run(self) -> bool {
        for &s in self.fronts {
            let (id, tree, others) = (self.id, self.tree, self.others);
            if !self
                .worker
                .factor_front(id, tree, self.matrix, self.u, others, s)
            {
                return false;
            }
        }
        true
    }
}

/// Outcome of the pivot search in a front.
enum Pivot {
    One(usize),
    Two(usize, usize),
}

impl Multifrontal {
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
            w.failed = !parallel::vectorized(FactorFronts {
                worker: w,
                id,
                tree,
                matrix,
                u,
                others: &[],
                fronts: &tree.schedule.parallel[id],
            });
        });
        let subtrees_ok = parallel.iter().all(|w| !w.failed);
        let ok = subtrees_ok
            && parallel::vectorized(FactorFronts {
                worker: &mut top[0],
                id: nw,
                tree,
                matrix,
                u,
                others: parallel,
                fronts: &tree.schedule.top,
            });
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
/// (see the inertia correction in ipm/inertia.rs).
fn is_pivot(d: f64) -> bool {
    d.is_finite() && d != 0.0
}
