//! The inertia correction (Algorithm IC, Sec 3.1; IPOPT's `PDPerturbationHandler`): the KKT
//! matrix is factored with growing δ_w (and δ_c where it is singular) until its inertia is
//! `(nw, m, 0)`, with the memory of earlier iterations that IPOPT keeps (the last δ_w, whether
//! the Jacobian or the Hessian is taken as degenerate) and sturdy's additions: the skipped
//! δ_w = 0 trial where [`CurvatureSearch`] proves it fails, and the tail's steps towards the
//! matrix without δ_c ([`TailBackoff`]).

use super::curvature::CurvatureSearch;
use super::state::Ipm;
use super::Status;
use std::ops::ControlFlow::{self, Break, Continue};
use sturdy_ldl::{Inertia, KktSolver};

/// What the inertia corrections of earlier iterations leave for the next.
pub(super) struct InertiaHistory {
    /// δ_w of the last iteration that needed one (0: none yet).
    delta_w_last: f64,
    /// δ_w of the step that led to this iterate (the log's lg(rg); 0: none).
    pub(super) delta_w_shown: f64,
    /// δ_w of the step before it.
    delta_w_before: f64,
    /// Whether a trial with δ_w > 0 failed in the last iteration's correction.
    delta_w_trial_failed: bool,
    /// The proofs that δ_w = 0 would fail (see [`InertiaCorrection::run`]).
    pub(super) curvature_search: CurvatureSearch,
    /// Whether the constraint Jacobian is taken as rank-deficient, so that every iteration
    /// starts with δ_c (IPOPT's structural-degeneracy test, `degen_iters_max`): decided by the
    /// first iteration's factorisation, or by δ_c needed in [`DEGENERATE_ITERATIONS`]
    /// iterations in a row. Without a null-pivot test a dependent row's pivot is rounding
    /// noise: its sign can make the inertia look right for a matrix that is numerically
    /// singular, and the step from it is garbage; δ_c = 1e-8 μ^¼ costs nothing measurable
    /// where it is not needed. Until then δ_c is added only in the iterations that need it:
    /// taking a single need later on as rank-deficiency for good made the robust standing
    /// stage's path a matter of rounding (docs/solver.md, "When δ_c stays on").
    degeneracy: Degeneracy,
    /// Whether the Hessian is taken as singular on the null space of the Jacobian, so that
    /// every iteration skips the δ_w = 0 trial (IPOPT's `hess_degenerate`): decided when that
    /// trial came out singular, with δ_c on, in [`DEGENERATE_ITERATIONS`] iterations in a row.
    /// Contact problems have such directions for good (the redundant forces and corrections
    /// of a foot held at two points); without the rule each of their iterations factors a
    /// singular matrix first.
    hessian_degeneracy: Degeneracy,
    /// The tail's steps towards the matrix without δ_c.
    tail_backoff: TailBackoff,
}

impl Default for InertiaHistory {
    fn default() -> Self {
        InertiaHistory {
            delta_w_last: 0.0,
            delta_w_shown: 0.0,
            delta_w_before: 0.0,
            delta_w_trial_failed: false,
            curvature_search: CurvatureSearch::default(),
            degeneracy: Degeneracy::Undetermined,
            hessian_degeneracy: Degeneracy::Regular(0),
            tail_backoff: TailBackoff::default(),
        }
    }
}

impl InertiaHistory {
    /// The correction's outcome: whether δ_c stays on from now on ([`Degeneracy`]), δ_w
    /// remembered for the next iteration's first trial and shown in the log.
    pub(super) fn record(&mut self, correction: &InertiaCorrection) {
        let before = self.degeneracy;
        self.degeneracy = self.degeneracy.after(correction.delta_c > 0.0);
        if self.degeneracy == Degeneracy::Degenerate && before != Degeneracy::Degenerate {
            log::debug!("constraint Jacobian taken as rank-deficient: δ_c from now on");
        }
        if !correction.skip_zero_trial {
            self.hessian_degeneracy = self
                .hessian_degeneracy
                .after(correction.singular_without_delta_w && correction.delta_w > 0.0);
            if self.hessian_degeneracy == Degeneracy::Degenerate {
                log::debug!("Hessian taken as singular on the null space: δ_w > 0 from now on");
            }
        }
        if correction.delta_w > 0.0 {
            self.delta_w_last = correction.delta_w;
        }
        self.delta_w_before = self.delta_w_shown;
        self.delta_w_trial_failed = correction.delta_w_trial_failed;
        self.delta_w_shown = correction.delta_w;
    }
}

impl Ipm<'_, '_, '_> {
    /// Factors the assembled KKT matrix with Algorithm IC. Returns the correction (its δ_w,
    /// δ_c, and whether a wrong inertia was taken for the curvature test) and whether the step
    /// is solved towards the matrix without δ_c (the tail; `buf.tail_regularisation` then
    /// holds δ_c's diagonal).
    ///
    /// δ_c = δ̄_c μ^κ_c regularises the constraint rows of a singular matrix (a rank-deficient
    /// Jacobian); δ_w convexifies the Hessian where the inertia shows negative curvature. In
    /// the tail (μ at its final value, and the last step taken in full at its first trial:
    /// the local regime, where the Newton step is to be trusted) the step is solved towards
    /// the matrix without δ_c (docs/solver.md, "Regularisation in the tail"). Without the
    /// second condition, walking re-plans that creep with short steps at the final μ got the
    /// unregularised steps too, and several ran into the iteration limit. There δ_c only has to
    /// keep the factorisation stable, and a smaller one (κ_c = 1/2 instead of IPOPT's 1/4)
    /// leaves GMRES fewer directions to recover. After the n-th such step cut by the line
    /// search, the next 2^n tail iterations take IPOPT's regularised step ([`TailBackoff`]).
    pub(super) fn factor_kkt(&mut self) -> ControlFlow<Status, (InertiaCorrection, bool)> {
        let (options, st, h) = (self.options, &self.st, &mut self.inertia);
        let (nw, m) = (st.nw, st.m);
        let full_step = self.search.alpha_pr >= 1.0 && self.search.trials <= 1;
        let in_tail = h.tail_backoff.allows(
            full_step,
            self.mu <= self.barrier.final_mu && full_step && options.tail_gmres_steps > 0,
        );
        let delta_c_bar = 1e-8 * self.mu.powf(if in_tail { 0.5 } else { 0.25 });
        let mut correction = InertiaCorrection {
            wanted: Inertia {
                positive: nw,
                negative: m,
                zero: 0,
            },
            delta_w: 0.0,
            delta_c: if h.degeneracy == Degeneracy::Degenerate {
                delta_c_bar
            } else {
                0.0
            },
            delta_c_bar,
            delta_w_last: h.delta_w_last,
            factorizations: 0,
            wrong_inertia_taken: false,
            second_trial_first: options.delta_w_second_trial_first
                && h.delta_w_shown > 0.0
                && (h.delta_w_before > 0.0 || h.delta_w_trial_failed),
            delta_w_trial_failed: false,
            skip_zero_trial: h.hessian_degeneracy == Degeneracy::Degenerate,
            singular_without_delta_w: false,
        };
        let accept_wrong = options.neg_curv_test_tol > 0.0;
        let (dump, factorizations, depth) = (&self.kkt.dump, self.count.factorizations, self.depth);
        let factored = correction.run(
            &mut self.kkt.solver,
            (&self.kkt.values, &mut self.kkt.shift),
            (&self.buf.sigma_diag, &st.fixed, &st.row_free),
            (accept_wrong, &mut h.curvature_search),
            |kkt, k| {
                if let Some((path, dump_k)) = dump {
                    if *dump_k == factorizations + k && depth == 0 {
                        write_kkt(kkt, path, *dump_k, nw);
                    }
                }
            },
        );
        self.count.factorizations += correction.factorizations;
        let unregularised = correction.delta_c > 0.0 && in_tail;
        h.tail_backoff.record(unregularised);
        if unregularised {
            for i in 0..m {
                self.buf.tail_regularisation[nw + i] = if st.row_free[i] {
                    -correction.delta_c
                } else {
                    0.0
                };
            }
        }
        if !factored {
            return Break(Status::LinearAlgebraError);
        }
        Continue((correction, unregularised))
    }

    /// The inertia-free test (`neg_curv_test_tol`): a factorisation with too many negative
    /// pivots was taken as it is; its step (in `kkt.rhs`) stands if its curvature
    /// `dᵀ(W + Σ + δ_w I)d` is at least `neg_curv_test_tol · dᵀd`. Else δ_w is raised as for a
    /// wrong inertia (and then until the inertia is right): true, the step is to be solved
    /// again.
    pub(super) fn curvature_test_fails(
        &mut self,
        correction: &mut InertiaCorrection,
    ) -> ControlFlow<Status, bool> {
        let nw = self.st.nw;
        let (curvature, length) = self.kkt.solver.primal_curvature(&self.kkt.rhs[..nw]);
        log::trace!("curvature test: {curvature:.3e} against {length:.3e}");
        if curvature >= self.options.neg_curv_test_tol * length {
            return Continue(false);
        }
        correction.factorizations = 0;
        let refactored = correction.raise_delta_w()
            && correction.run(
                &mut self.kkt.solver,
                (&self.kkt.values, &mut self.kkt.shift),
                (&self.buf.sigma_diag, &self.st.fixed, &self.st.row_free),
                (false, &mut self.inertia.curvature_search),
                |_, _| {},
            );
        self.count.factorizations += correction.factorizations;
        if !refactored {
            return Break(Status::LinearAlgebraError);
        }
        Continue(true)
    }
}

/// Writes the factored matrix for [`crate::Options::dump_kkt`].
fn write_kkt(kkt: &KktSolver, path: &std::path::Path, k: usize, nw: usize) {
    match kkt.write_matrix_market(path) {
        Ok(()) => log::info!(
            "KKT matrix of factorisation {k} (order {}, primal part {nw}) written to {}",
            kkt.dim(),
            path.display()
        ),
        Err(e) => log::warn!("could not write {}: {e}", path.display()),
    }
}

/// The back-off of the tail's steps towards the matrix without δ_c (see [`Ipm::factor_kkt`]): after
/// the n-th of them that the line search cut (not taken in full at its first trial), the next
/// 2^n iterations that would be in the tail take IPOPT's regularised step instead.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct TailBackoff {
    /// Tail steps cut so far.
    cuts: u32,
    /// Tail iterations still to skip.
    wait: usize,
    /// Whether the last step was one towards the matrix without δ_c.
    last_unregularised: bool,
}

impl TailBackoff {
    /// Whether this iteration may be in the tail (`in_tail`: the tail's own conditions hold),
    /// given whether the last step was taken in full at its first trial.
    fn allows(&mut self, full_step: bool, in_tail: bool) -> bool {
        if self.last_unregularised && !full_step {
            self.cuts += 1;
            self.wait = 1usize << self.cuts.min(20);
            log::debug!(
                "a step towards the matrix without δ_c was cut: the next {} tail iterations regularised",
                self.wait
            );
        }
        if in_tail && self.wait > 0 {
            self.wait -= 1;
            return false;
        }
        in_tail
    }

    /// Records whether this iteration's step is one towards the matrix without δ_c.
    fn record(&mut self, unregularised: bool) {
        self.last_unregularised = unregularised;
    }
}

/// Iterations in a row that need δ_c before the constraint Jacobian is taken as rank-deficient
/// (IPOPT's `degen_iters_max`).
const DEGENERATE_ITERATIONS: usize = 3;

/// What the inertia corrections have shown of the constraint Jacobian's rank (IPOPT's
/// `jac_degenerate`, see [`InertiaHistory`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Degeneracy {
    /// Before the first iteration.
    Undetermined,
    /// Of full rank as far as seen; the count of the last iterations in a row that needed δ_c.
    Regular(usize),
    /// Rank-deficient: every iteration starts with δ_c.
    Degenerate,
}

impl Degeneracy {
    /// The state after an iteration whose factorisation did (`needed_delta_c`) or did not need
    /// δ_c.
    fn after(self, needed_delta_c: bool) -> Degeneracy {
        match (self, needed_delta_c) {
            (Degeneracy::Degenerate, _) => Degeneracy::Degenerate,
            (Degeneracy::Undetermined, true) => Degeneracy::Degenerate,
            (Degeneracy::Regular(n), true) if n + 1 >= DEGENERATE_ITERATIONS => {
                Degeneracy::Degenerate
            }
            (Degeneracy::Regular(n), true) => Degeneracy::Regular(n + 1),
            (_, false) => Degeneracy::Regular(0),
        }
    }
}

/// Algorithm IC (Sec 3.1): factorisations with growing δ_w (and δ_c where the matrix is
/// singular) until the inertia is right.
pub(super) struct InertiaCorrection {
    pub(super) wanted: Inertia,
    delta_w: f64,
    pub(super) delta_c: f64,
    delta_c_bar: f64,
    /// δ_w of the last iteration that needed one (0: none yet).
    delta_w_last: f64,
    /// Factorisations done by the last [`InertiaCorrection::run`].
    factorizations: usize,
    /// The last run stopped at a non-singular matrix with too many negative pivots, as the
    /// inertia-free test allows: its step's curvature is to be tested.
    pub(super) wrong_inertia_taken: bool,
    /// Factor with Algorithm IC's second trial first, and its first (δ_w = 0) only where
    /// [`CurvatureSearch`] cannot prove it fails (see `run`). Set where the last two
    /// iterations needed δ_w, or the last one needed more than its first δ_w trial: after a
    /// single small correction δ_w = 0 often passes again (stand_shift), and the second trial
    /// would be a factorisation more. Not with δ_c on from the start (a rank-deficient
    /// Jacobian): with δ_c ~1e-9 `K(0)` is so ill-conditioned that its factor's inertia and
    /// the curvature search can disagree (a standing re-plan's restoration: negative
    /// curvature −8.9e-5 found where the factor of `K(0)`, solve residual 1e-1, showed the
    /// right inertia), and the path would part from Algorithm IC's.
    second_trial_first: bool,
    /// A factorisation with δ_w > 0 had the wrong inertia in the last run.
    delta_w_trial_failed: bool,
    /// Start at δ_w > 0 (Algorithm IC's second trial), without the δ_w = 0 one: the Hessian is
    /// taken as singular on the null space (IPOPT's `hess_degenerate`).
    skip_zero_trial: bool,
    /// The δ_w = 0 factorisation of the last run was singular although δ_c was on.
    singular_without_delta_w: bool,
}

impl InertiaCorrection {
    /// Factors `values + diag(shift)` from the current δ_w and δ_c, raising them until the
    /// inertia is `wanted` (or, with `accept_wrong`, until the matrix is non-singular with at
    /// least as many negative pivots as constraints). `after(kkt, k)` follows the k-th
    /// factorisation (1-based). False if no correction worked.
    ///
    /// With `second_trial_first` (and not `accept_wrong`) the trials are Algorithm IC's, and
    /// end at the same matrix, with the δ_w = 0 one left out where it is known to fail
    /// (ipm/curvature.rs): the first factorisation is the second trial's, δ₁ = δ_w,last / 3.
    /// If its inertia is right and `search` proves negative curvature that δ₁ hides, δ_w = 0
    /// would have failed: done. If it has too many negative eigenvalues, so has `K(0)`
    /// (eigenvalues fall with δ_w): on to Algorithm IC's third trial. Without a proof, δ_w = 0
    /// is factored after all, with δ₁'s factor kept aside ([`KktSolver::swap_spare`]) and
    /// taken back if δ_w = 0 fails. A singular matrix at δ₁ (its δ_c is for Algorithm IC to
    /// decide at δ_w = 0) starts the trials again from δ_w = 0.
    fn run(
        &mut self,
        kkt: &mut KktSolver,
        (values, shift): (&[f64], &mut [f64]),
        (sigma_diag, fixed, row_free): (&[f64], &[bool], &[bool]),
        (accept_wrong, search): (bool, &mut CurvatureSearch),
        mut after: impl FnMut(&KktSolver, usize),
    ) -> bool {
        let (nw, m) = (sigma_diag.len(), row_free.len());
        self.wrong_inertia_taken = false;
        // The factorisation is the second trial's, with the first (δ_w = 0) not yet known to
        // fail; then, the second trial's δ_w while its factor is kept aside for δ_w = 0.
        let mut second_trial = false;
        let mut kept_second_trial = None;
        if self.skip_zero_trial && self.delta_w == 0.0 && !self.raise_delta_w() {
            return false;
        }
        if std::mem::take(&mut self.second_trial_first)
            && !accept_wrong
            && self.delta_w == 0.0
            && self.delta_c == 0.0
        {
            second_trial = self.raise_delta_w();
            if !second_trial {
                self.delta_w = 0.0;
            }
        }
        for attempt in 0..60 {
            self.write_shift(shift, sigma_diag, fixed, row_free);
            self.factorizations += 1;
            let inertia = match kkt.factorize(values, shift) {
                Ok(i) => i,
                Err(_) => return false,
            };
            after(kkt, self.factorizations);
            log::trace!(
                "inertia correction {attempt}: {inertia:?}, δ_w {:e}, δ_c {:e}, {} delayed pivots, {} tiny",
                self.delta_w,
                self.delta_c,
                kkt.delayed_pivots(),
                kkt.tiny_pivots()
            );
            // Pivots that are rounding noise (a matrix singular to working precision) make
            // the inertia a matter of chance, so without δ_c they get it as a singular matrix
            // does, even where their signs came out as wanted (docs/solver.md: stand_shift at
            // 41 knots went astray from such a factor).
            let noise = kkt.tiny_pivots() > 0 && self.delta_c == 0.0;
            let right = inertia == self.wanted && !noise;
            self.delta_w_trial_failed |= !right && self.delta_w > 0.0;
            let too_many_negative = inertia.zero == 0 && inertia.negative > m && !noise;
            if self.delta_w == 0.0 && self.delta_c > 0.0 && inertia.zero > 0 {
                self.singular_without_delta_w = true;
            }
            if std::mem::take(&mut second_trial) {
                if right {
                    if search.proves_negative_curvature(kkt, self.delta_w, fixed, &shift[nw..]) {
                        log::trace!("δ_w = 0 left out: negative curvature on the null space");
                        return true;
                    }
                    // No proof: the first trial after all, with this factor kept aside.
                    kept_second_trial = kkt.swap_spare().then_some(self.delta_w);
                    self.delta_w = 0.0;
                    continue;
                }
                if !too_many_negative {
                    // Singular: δ_c is Algorithm IC's to decide at δ_w = 0.
                    self.delta_w = 0.0;
                    continue;
                }
                // Fewer positive eigenvalues still at δ_w = 0: on to the third trial.
            } else if right {
                return true;
            } else if let Some(delta_w) = kept_second_trial.take() {
                if too_many_negative {
                    // Algorithm IC's next trial is the factor kept aside.
                    kkt.swap_spare();
                    self.delta_w = delta_w;
                    self.write_shift(shift, sigma_diag, fixed, row_free);
                    log::trace!("inertia correction: back to δ_w {delta_w:e}");
                    return true;
                }
            }
            // A singular matrix first gets δ_c alone (IPOPT's PerturbForSingularity). So does
            // one with too few negative eigenvalues: δ_w cannot add any (eigenvalues only grow
            // with it), and the missing ones are rows of a rank-deficient Jacobian whose zero
            // pivot came out as rounding noise of the wrong sign. Too many negative ones, or a
            // singularity that δ_c did not cure, raise δ_w.
            let too_few_negative = inertia.zero == 0 && inertia.negative < m;
            if (inertia.zero > 0 || too_few_negative || noise) && self.delta_c == 0.0 {
                self.delta_c = self.delta_c_bar;
                continue;
            }
            if accept_wrong && inertia.zero == 0 && inertia.negative > m {
                self.wrong_inertia_taken = true;
                return true;
            }
            if !self.raise_delta_w() {
                return false;
            }
        }
        false
    }

    /// The diagonal added to the KKT matrix: `Σ + δ_w` on the free primal rows (1 on the fixed
    /// ones), `−δ_c` on the free constraint rows (−1 on those of fixed variables).
    fn write_shift(
        &self,
        shift: &mut [f64],
        sigma_diag: &[f64],
        fixed: &[bool],
        row_free: &[bool],
    ) {
        let nw = sigma_diag.len();
        for i in 0..nw {
            shift[i] = if fixed[i] {
                1.0
            } else {
                sigma_diag[i] + self.delta_w
            };
        }
        for (i, &free) in row_free.iter().enumerate() {
            shift[nw + i] = if free { -self.delta_c } else { -1.0 };
        }
    }

    /// The next δ_w of Algorithm IC: 1e-4 or a third of the last iteration's at first, then
    /// ×100 (no earlier δ_w) or ×8. False past 1e40.
    fn raise_delta_w(&mut self) -> bool {
        self.delta_w = if self.delta_w == 0.0 {
            if self.delta_w_last == 0.0 {
                1e-4
            } else {
                (self.delta_w_last / 3.0).max(1e-20)
            }
        } else if self.delta_w_last == 0.0 {
            100.0 * self.delta_w
        } else {
            8.0 * self.delta_w
        };
        self.delta_w <= 1e40
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cut unregularised step skips the next 2, then 4, 8, ... tail iterations; iterations
    /// outside the tail do not count, and a step taken in full does not start a wait.
    #[test]
    fn tail_backoff_doubles_the_wait_after_each_cut_step() {
        let mut b = TailBackoff::default();
        // Two tail steps taken in full: no wait.
        assert!(b.allows(true, true));
        b.record(true);
        assert!(b.allows(true, true));
        b.record(true);
        // The second is cut: the next two tail iterations are regularised.
        assert!(!b.allows(false, false));
        b.record(false);
        assert!(!b.allows(true, true));
        b.record(false);
        // Outside the tail nothing is skipped and the wait keeps.
        assert!(!b.allows(true, false));
        b.record(false);
        assert!(!b.allows(true, true));
        b.record(false);
        assert!(b.allows(true, true));
        b.record(true);
        // Cut again: four iterations now.
        assert!(!b.allows(false, false));
        b.record(false);
        let skipped = (0..6)
            .take_while(|_| {
                let allowed = b.allows(true, true);
                b.record(allowed);
                !allowed
            })
            .count();
        assert_eq!(skipped, 4);
        // A regularised step cut by the line search starts no wait.
        let mut c = TailBackoff::default();
        c.record(false);
        assert!(c.allows(false, true));
    }

    /// The first iteration decides at once; later, only `DEGENERATE_ITERATIONS` needs in a row
    /// make the Jacobian rank-deficient, and an iteration without δ_c restarts the count.
    #[test]
    fn degeneracy_needs_the_first_iteration_or_several_in_a_row() {
        let run = |needs: &[bool]| {
            needs
                .iter()
                .fold(Degeneracy::Undetermined, |d, &n| d.after(n))
        };
        assert_eq!(run(&[true]), Degeneracy::Degenerate);
        assert_eq!(run(&[true, false]), Degeneracy::Degenerate);
        assert_eq!(run(&[false]), Degeneracy::Regular(0));
        assert_eq!(run(&[false, true]), Degeneracy::Regular(1));
        assert_eq!(
            run(&[false, true, true, false, true]),
            Degeneracy::Regular(1)
        );
        let in_a_row = [vec![false], vec![true; DEGENERATE_ITERATIONS]].concat();
        assert_eq!(run(&in_a_row), Degeneracy::Degenerate);
        assert_eq!(
            run(&in_a_row[..DEGENERATE_ITERATIONS]),
            Degeneracy::Regular(DEGENERATE_ITERATIONS - 1)
        );
    }

    fn correction(delta_w_last: f64, wanted: Inertia) -> InertiaCorrection {
        InertiaCorrection {
            wanted,
            delta_w: 0.0,
            delta_c: 0.0,
            delta_c_bar: 1e-8,
            delta_w_last,
            factorizations: 0,
            wrong_inertia_taken: false,
            second_trial_first: false,
            delta_w_trial_failed: false,
            skip_zero_trial: false,
            singular_without_delta_w: false,
        }
    }

    const KKT_1_1: Inertia = Inertia {
        positive: 1,
        negative: 1,
        zero: 0,
    };

    /// Algorithm IC's trials: 1e-4 and ×100 without an earlier δ_w; a third of the last one
    /// and ×8 with it; none past 1e40.
    #[test]
    fn delta_w_grows_as_algorithm_ic_says() {
        let trials = |mut c: InertiaCorrection| -> Vec<f64> {
            (0..3)
                .map(|_| {
                    assert!(c.raise_delta_w());
                    c.delta_w
                })
                .collect()
        };
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-15 * y);
        assert!(close(&trials(correction(0.0, KKT_1_1)), &[1e-4, 1e-2, 1.0]));
        assert!(close(
            &trials(correction(3e-3, KKT_1_1)),
            &[1e-3, 8e-3, 6.4e-2]
        ));
        let mut c = correction(0.0, KKT_1_1);
        c.delta_w = 1e39;
        assert!(!c.raise_delta_w());
    }

    /// `H = diag(−1, 1)` with the constraint `x₁ = 0`: the null space `e₀` has curvature −1,
    /// so the inertia is right only for δ_w > 1, and Algorithm IC's first trial past it is
    /// 100 (1e-4, 1e-2, 1, 100; at δ_w = 1 the matrix is singular). The singular trial's δ_c
    /// stays on, as IPOPT's PerturbForSingularity does.
    #[test]
    fn the_correction_stops_at_the_first_trial_with_the_right_inertia() {
        let pattern = [(0, 0), (1, 1), (2, 1)];
        let mut kkt = KktSolver::analyze_kkt(3, 2, &pattern, sturdy_ldl::Factorization::Pivoting)
            .expect("analysis");
        let values = [-1.0, 1.0, 1.0];
        let mut shift = [0.0; 3];
        let wanted = Inertia {
            positive: 2,
            negative: 1,
            zero: 0,
        };
        let mut c = correction(0.0, wanted);
        let mut search = CurvatureSearch::default();
        let mut seen = Vec::new();
        let ok = c.run(
            &mut kkt,
            (&values, &mut shift),
            (&[0.0, 0.0], &[false, false], &[true]),
            (false, &mut search),
            |_, k| seen.push(k),
        );
        assert!(ok);
        assert!((c.delta_w - 100.0).abs() < 1e-9, "δ_w {}", c.delta_w);
        assert_eq!(kkt.factorize(&values, &shift).unwrap(), wanted);
        assert_eq!(seen, (1..=c.factorizations).collect::<Vec<_>>());
    }
}
