//! The solver's state (IPOPT's `IpoptData`): what stays fixed during a solve ([`Structure`]),
//! the primal-dual iterate ([`Point`]), the search direction ([`Direction`]), the KKT system
//! ([`Kkt`]), the filter, the counters, and the buffers every iteration reuses. The parts of
//! the method are `impl Ipm` blocks in the files named after them.

use super::barrier_update::BarrierUpdate;
use super::convergence::FinalErrors;
use super::inertia::InertiaHistory;
use super::line_search::LineSearch;
use super::Iterate;
use crate::barrier::Bounds;
use crate::options::Options;
use crate::scaled::Nlp;
use std::path::PathBuf;
use std::time::Instant;
use sturdy_ldl::KktSolver;

/// The scaled problem's structure, fixed for the solve.
pub(super) struct Structure {
    /// Variables of the user's problem.
    pub(super) n: usize,
    /// Constraints.
    pub(super) m: usize,
    /// Primal components `w = (x, s)`: variables and slacks.
    pub(super) nw: usize,
    /// Fixed variables (`x_L = x_U`) are parameters, as IPOPT's `make_parameter`: no barrier
    /// terms, and their KKT rows and columns reduce to the identity, so that they never move.
    pub(super) fixed: Vec<bool>,
    /// The lower bounds that carry barrier terms (finite, not of a fixed variable).
    pub(super) has_l: Vec<bool>,
    /// The upper bounds that carry barrier terms.
    pub(super) has_u: Vec<bool>,
    /// The bounds of `w`.
    pub(super) w_l: Vec<f64>,
    pub(super) w_u: Vec<f64>,
    /// Hessian and Jacobian entries in a fixed variable's row or column (left out of the KKT
    /// matrix).
    pub(super) hess_touches_fixed: Vec<bool>,
    pub(super) jac_touches_fixed: Vec<bool>,
    /// An equality of fixed variables only (the contact heights at a re-plan's fixed first
    /// knot, say) is a constant: its row of the KKT matrix is zero, and the matrix singular for
    /// the whole solve. Such a row (`row_free` false) gets −1 on its diagonal, as a fixed
    /// variable gets 1: its multiplier is then decoupled, and the rest of the matrix keeps its
    /// inertia and its exact Newton step (no δ_c for the Jacobian's sake). Its violation, which
    /// no step can change, still counts in θ. An inequality always has its slack to move.
    pub(super) row_free: Vec<bool>,
    /// Number of bounds that carry barrier terms.
    pub(super) nz: f64,
    /// From the scaled problem's dual infeasibility to the original's: the Lagrangian is scaled
    /// by the objective's factor, a slack by its row's.
    pub(super) unscale_du: Vec<f64>,
}

/// Which components of `w` are fixed (`w_L = w_U`) and which bounds carry barrier terms
/// (finite, not of a fixed component).
pub(super) fn barrier_bounds(w_l: &[f64], w_u: &[f64]) -> (Vec<bool>, Vec<bool>, Vec<bool>) {
    let nw = w_l.len();
    let fixed: Vec<bool> = (0..nw)
        .map(|i| w_l[i].is_finite() && w_l[i] == w_u[i])
        .collect();
    let has_l = (0..nw).map(|i| w_l[i].is_finite() && !fixed[i]).collect();
    let has_u = (0..nw).map(|i| w_u[i].is_finite() && !fixed[i]).collect();
    (fixed, has_l, has_u)
}

impl Structure {
    /// The structure of `m` free equality rows over variables with bounds `w_l`, `w_u` and no
    /// slacks (for the parts' unit tests).
    #[cfg(test)]
    pub(super) fn for_bounds(w_l: Vec<f64>, w_u: Vec<f64>, m: usize) -> Structure {
        let nw = w_l.len();
        let (fixed, has_l, has_u) = barrier_bounds(&w_l, &w_u);
        let count = |h: &Vec<bool>| h.iter().filter(|&&b| b).count();
        Structure {
            n: nw,
            m,
            nw,
            nz: (count(&has_l) + count(&has_u)) as f64,
            fixed,
            has_l,
            has_u,
            w_l,
            w_u,
            hess_touches_fixed: Vec::new(),
            jac_touches_fixed: Vec::new(),
            row_free: vec![true; m],
            unscale_du: vec![1.0; nw],
        }
    }

    /// The bounds of `w` with the ones that carry barrier terms.
    pub(super) fn bounds(&self) -> Bounds<'_> {
        Bounds {
            lower: &self.w_l,
            upper: &self.w_u,
            has_lower: &self.has_l,
            has_upper: &self.has_u,
        }
    }

    /// `w_i − w_L,i`.
    pub(super) fn slack_l(&self, i: usize, w: &[f64]) -> f64 {
        w[i] - self.w_l[i]
    }

    /// `w_U,i − w_i`.
    pub(super) fn slack_u(&self, i: usize, w: &[f64]) -> f64 {
        self.w_u[i] - w[i]
    }
}

/// The primal-dual iterate of the scaled problem: `w = (x, s)`, its constraint residual
/// `c(w)` and objective `f(w)`, the constraint multipliers `y` and the bound multipliers.
#[derive(Clone)]
pub(super) struct Point {
    pub(super) w: Vec<f64>,
    pub(super) c: Vec<f64>,
    pub(super) f: f64,
    pub(super) y: Vec<f64>,
    pub(super) z_l: Vec<f64>,
    pub(super) z_u: Vec<f64>,
}

impl Point {
    /// Copies `other` into this point's buffers.
    pub(super) fn copy_from(&mut self, other: &Point) {
        self.w.copy_from_slice(&other.w);
        self.c.copy_from_slice(&other.c);
        self.f = other.f;
        self.y.copy_from_slice(&other.y);
        self.z_l.copy_from_slice(&other.z_l);
        self.z_u.copy_from_slice(&other.z_u);
    }
}

/// A search direction: the primal step, and the multipliers' steps.
#[derive(Clone)]
pub(super) struct Direction {
    pub(super) dw: Vec<f64>,
    pub(super) dy: Vec<f64>,
    pub(super) dzl: Vec<f64>,
    pub(super) dzu: Vec<f64>,
}

impl Direction {
    pub(super) fn zeros(nw: usize, m: usize) -> Direction {
        Direction {
            dw: vec![0.0; nw],
            dy: vec![0.0; m],
            dzl: vec![0.0; nw],
            dzu: vec![0.0; nw],
        }
    }

    pub(super) fn copy_from(&mut self, other: &Direction) {
        self.dw.copy_from_slice(&other.dw);
        self.dy.copy_from_slice(&other.dy);
        self.dzl.copy_from_slice(&other.dzl);
        self.dzu.copy_from_slice(&other.dzu);
    }
}

/// The KKT system `[[H + Σ + δ_w, J_cᵀ], [J_c, −δ_c]]` of order `nw + m` (lower triangle):
/// the factorisation, the matrix's values (the Hessian's, the Jacobian's, the slacks' −1) and
/// its diagonal shift (`Σ + δ_w`, `−δ_c`), and the right-hand side, solved in place.
pub(super) struct Kkt {
    pub(super) solver: KktSolver,
    pub(super) values: Vec<f64>,
    pub(super) shift: Vec<f64>,
    pub(super) rhs: Vec<f64>,
    /// [`Options::dump_kkt`]: the file and the factorisation to write.
    pub(super) dump: Option<(PathBuf, usize)>,
}

/// Buffers of every iteration, allocated once.
pub(super) struct Buffers {
    /// The gradient of the Lagrangian `∇f + J_cᵀy − z_L + z_U` (0 on fixed variables).
    pub(super) grad_lag: Vec<f64>,
    /// `J_cᵀ y`.
    pub(super) jty: Vec<f64>,
    /// The multipliers as the Hessian of the Lagrangian takes them (and other m-vectors).
    pub(super) lambda_scaled: Vec<f64>,
    /// `Σ = Z_L (W − W_L)⁻¹ + Z_U (W_U − W)⁻¹`, the barrier's primal-dual Hessian.
    pub(super) sigma_diag: Vec<f64>,
    /// The Newton right-hand side's primal part, and all of it, before the solve.
    pub(super) rhs_top: Vec<f64>,
    pub(super) rhs_saved: Vec<f64>,
    /// δ_c on the free constraint rows, removed from the search-direction solves in the tail
    /// (see `KktSolver::solve_unregularised`).
    pub(super) tail_regularisation: Vec<f64>,
    /// The second-order correction's constraint values.
    pub(super) c_soc: Vec<f64>,
    /// The quality function's affine-scaling and centring steps (primal parts), and its two
    /// whole solutions (μ = 0 and μ = the average complementarity): the step for any μ is
    /// their affine combination.
    pub(super) step_aff: Vec<f64>,
    pub(super) step_cen: Vec<f64>,
    pub(super) full_aff: Vec<f64>,
    pub(super) full_avg: Vec<f64>,
    /// The soft restoration step's bound multipliers.
    pub(super) z_l_trial: Vec<f64>,
    pub(super) z_u_trial: Vec<f64>,
}

impl Buffers {
    pub(super) fn new(nw: usize, m: usize) -> Buffers {
        Buffers {
            grad_lag: vec![0.0; nw],
            jty: vec![0.0; nw],
            lambda_scaled: vec![0.0; m],
            sigma_diag: vec![0.0; nw],
            rhs_top: vec![0.0; nw],
            rhs_saved: vec![0.0; nw + m],
            tail_regularisation: vec![0.0; nw + m],
            c_soc: vec![0.0; m],
            step_aff: vec![0.0; nw],
            step_cen: vec![0.0; nw],
            full_aff: vec![0.0; nw + m],
            full_avg: vec![0.0; nw + m],
            z_l_trial: vec![0.0; nw],
            z_u_trial: vec![0.0; nw],
        }
    }
}

/// What a solve counts, for the log and [`super::Stats`].
#[derive(Default)]
pub(super) struct Counters {
    pub(super) iter: usize,
    pub(super) restorations: usize,
    pub(super) linalg_time: f64,
    pub(super) factorizations: usize,
    pub(super) second_order_corrections: usize,
    /// Iterations in a row below `acceptable_tol`.
    pub(super) acceptable: usize,
}

/// The whole state of a solve.
pub(super) struct Ipm<'p, 'o, 'c> {
    pub(super) options: &'o Options,
    /// 1 inside a restoration phase (which does not restore again, and does not log).
    pub(super) depth: usize,
    pub(super) start: Instant,
    pub(super) callback: Option<&'c mut dyn FnMut(&Iterate) -> bool>,
    pub(super) nlp: Nlp<'p>,
    pub(super) st: Structure,
    pub(super) pt: Point,
    pub(super) dir: Direction,
    /// The barrier parameter.
    pub(super) mu: f64,
    pub(super) kkt: Kkt,
    /// The filter's entries (θ, φ) (Sec 2.3).
    pub(super) filter: Vec<(f64, f64)>,
    /// θ_min and θ_max of the filter (from the starting point's violation).
    pub(super) theta_min: f64,
    pub(super) theta_max: f64,
    pub(super) inertia: InertiaHistory,
    pub(super) barrier: BarrierUpdate,
    pub(super) search: LineSearch,
    /// The optimality error's parts at the last iterate where they were measured.
    pub(super) last_errors: FinalErrors,
    pub(super) buf: Buffers,
    pub(super) count: Counters,
}
