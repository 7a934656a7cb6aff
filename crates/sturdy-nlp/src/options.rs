//! Solver options, with IPOPT's names and defaults.

/// Options of the interior-point method. Names and defaults follow IPOPT where it has the
/// option.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Options {
    /// Convergence tolerance on the scaled optimality error.
    pub tol: f64,
    /// "Acceptable" tolerance: reached for `acceptable_iter` iterations in a row, the solve
    /// stops with [`crate::Status::Acceptable`].
    pub acceptable_tol: f64,
    /// Consecutive acceptable iterations needed; 0 turns the acceptable stop off (IPOPT's
    /// meaning).
    pub acceptable_iter: usize,
    /// Iteration limit.
    pub max_iter: usize,
    /// Wall-clock limit in seconds.
    pub max_wall_time: f64,
    /// Initial barrier parameter.
    pub mu_init: f64,
    /// Relative push of the starting point into the bounds.
    pub bound_push: f64,
    /// Relative push as a fraction of the bound gap.
    pub bound_frac: f64,
    /// Initial bound multipliers.
    pub bound_mult_init_val: f64,
    /// Least-squares initial constraint multipliers larger than this are discarded (set to 0);
    /// 0: no estimate is computed (IPOPT's meaning), which saves a factorisation where the
    /// estimate would be discarded anyway.
    pub constr_mult_init_max: f64,
    /// After a restoration phase, least-squares constraint multipliers larger than this are
    /// discarded (set to 0); 0 keeps every estimate (IPOPT's meaning). IPOPT's default is 0;
    /// here 1000, the threshold sturdy has always used there (docs/solver.md).
    pub constr_mult_reset_threshold: f64,
    /// Bound push (absolute and relative) of a warm-started point.
    pub warm_start_bound_push: f64,
    /// Smallest bound multiplier of a warm start.
    pub warm_start_mult_bound_push: f64,
    /// Gradient-based scaling: functions whose gradient at the start exceeds this are scaled
    /// down to it.
    pub nlp_scaling_max_gradient: f64,
    /// Iterative-refinement steps per linear solve.
    pub max_refinement_steps: usize,
    /// GMRES steps per search-direction solve towards the KKT matrix without δ_c, in the tail
    /// (δ_c on, μ at the monotone rule's final value `tol / 10`, and the last step taken in
    /// full at its first trial); 0 turns them off. Not an IPOPT option: see docs/solver.md,
    /// "Regularisation in the tail".
    pub tail_gmres_steps: usize,
    /// The inertia-free curvature test (Chiang and Zavala, "An inertia-free filter line-search
    /// algorithm for large-scale nonlinear programming", Comput. Optim. Appl. 64, 2016):
    /// when positive, a non-singular KKT matrix with too many negative pivots is not
    /// corrected at once; its step `d` stands if `dᵀ(W + Σ + δ_w I)d >= neg_curv_test_tol ·
    /// dᵀd`, and δ_w is raised only if it fails. 0: IPOPT's default (every wrong inertia is
    /// corrected).
    pub neg_curv_test_tol: f64,
    /// After two iterations that needed δ_w (or one whose first δ_w trial failed), factor the
    /// inertia correction's second trial first and leave out its δ_w = 0 trial where a
    /// curvature search proves that it fails (docs/solver.md, "The δ_w = 0 trial left out
    /// where it provably fails"): the same steps with fewer factorisations. Not an IPOPT
    /// option; false: IPOPT's Algorithm IC as it is.
    pub delta_w_second_trial_first: bool,
    /// The KKT factorisation: `Pivoting` (multifrontal with 1x1/2x2 threshold pivoting, as
    /// IPOPT's MA27/MA57; the default), or faer's `Simplicial` or `Supernodal` `LDLᵀ` without
    /// pivoting.
    pub linear_solver: crate::Factorization,
    /// Pivot threshold of the pivoting factorisation (IPOPT's `ma27_pivtol`).
    pub pivtol: f64,
    /// Largest pivot threshold it is raised to when a solve is inaccurate (`ma27_pivtolmax`).
    pub pivtolmax: f64,
    /// Barrier-parameter strategy: `Monotone` (IPOPT's default) or `Adaptive`.
    pub mu_strategy: MuStrategy,
    /// Smallest barrier parameter of the adaptive strategy.
    pub mu_min: f64,
    /// Adaptive strategy: how free mode picks μ, `QualityFunction` (IPOPT's default oracle) or
    /// `Probing` (Mehrotra's).
    pub mu_oracle: MuOracle,
    /// Adaptive strategy: the largest centring factor σ of the oracle.
    pub sigma_max: f64,
    /// Adaptive strategy: the smallest centring factor σ of the quality-function oracle.
    pub sigma_min: f64,
    /// Adaptive strategy: the test of free mode's progress, failing which the monotone rule
    /// takes over (IPOPT's `adaptive_mu_globalization`).
    pub adaptive_mu_globalization: MuGlobalization,
    /// Adaptive strategy, `KktError` globalisation: iterations of the KKT-error history that
    /// free mode must improve on.
    pub adaptive_mu_kkterror_red_iters: usize,
    /// Adaptive strategy, `KktError` globalisation: required reduction of the KKT error against
    /// that history.
    pub adaptive_mu_kkterror_red_fact: f64,
    /// Adaptive strategy: on falling back to monotone mode, μ = this × average complementarity.
    pub adaptive_mu_monotone_init_factor: f64,
    /// `FILE[:K]`: write the KKT matrix of the main solve's K-th factorisation (default the
    /// first) to FILE in the Matrix Market format (lower triangle), for SciPy, MATLAB or the
    /// `kkt_bench` example. A debugging aid; `sturdy solve --dump-kkt` sets it.
    pub dump_kkt: Option<String>,
    /// Print level of the iteration log (0: none, 5: one line an iteration).
    pub print_level: u8,
}

/// How the barrier parameter μ is updated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MuStrategy {
    /// Fiacco-McCormick: μ decreases once the barrier problem is solved to `κ_ε μ`.
    #[default]
    Monotone,
    /// An oracle ([`MuOracle`]) picks μ every iteration while the KKT error keeps falling
    /// ("free mode"); otherwise the monotone rule takes over until progress resumes.
    Adaptive,
}

/// How the adaptive strategy decides that free mode makes progress.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MuGlobalization {
    /// Each free-mode iterate must improve the objective or the constraint violation on every
    /// earlier free-mode iterate (a filter of `(f, θ)` pairs, margin `1e-5 · min(1, error)`).
    #[default]
    ObjConstrFilter,
    /// The optimality error must fall below the largest of the last
    /// `adaptive_mu_kkterror_red_iters` free-mode errors (times `adaptive_mu_kkterror_red_fact`).
    KktError,
    /// Free mode always (no global convergence guarantee).
    NeverMonotoneMode,
}

/// How the adaptive strategy's free mode picks μ = σ · (average complementarity).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MuOracle {
    /// The σ that minimises a model of the next iterate's optimality error (Nocedal, Wächter
    /// and Waltz, "Adaptive barrier update strategies for nonlinear interior methods", SIAM J.
    /// Optim. 19(4), 2009): a golden-section search along the affine and centring steps.
    #[default]
    QualityFunction,
    /// Mehrotra's probing: σ = (complementarity after the affine step / before)³.
    Probing,
}

/// An option outside its domain (IPOPT's `Invalid_Option`): [`Options::validate`] names it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name}: {value} must be {must}")]
pub struct InvalidOption {
    /// The option's name (the field's).
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// Its domain, in words.
    pub must: &'static str,
}

impl InvalidOption {
    /// The message without the option's name: "0 must be positive".
    pub fn must_be(&self) -> String {
        format!("{} must be {}", self.value, self.must)
    }
}

/// The set an option's value must lie in (NaN lies in none).
#[derive(Clone, Copy)]
enum Domain {
    /// `x > 0`, infinity included (a tolerance or a limit that can be switched off).
    Positive,
    /// `0 < x < ∞`.
    PositiveNumber,
    /// `x >= 0`, infinity included.
    NonNegative,
    /// `0 <= x < ∞`.
    NonNegativeNumber,
    /// `0 < x <= 0.5` (a fraction of a bound gap: at most half of it).
    UpToHalf,
    /// `0 < x < 1`.
    Fraction,
}

impl Domain {
    fn holds(self, x: f64) -> bool {
        match self {
            Domain::Positive => x > 0.0,
            Domain::PositiveNumber => x > 0.0 && x.is_finite(),
            Domain::NonNegative => x >= 0.0,
            Domain::NonNegativeNumber => x >= 0.0 && x.is_finite(),
            Domain::UpToHalf => x > 0.0 && x <= 0.5,
            Domain::Fraction => x > 0.0 && x < 1.0,
        }
    }

    fn words(self) -> &'static str {
        match self {
            Domain::Positive => "positive",
            Domain::PositiveNumber => "a positive number",
            Domain::NonNegative => "non-negative",
            Domain::NonNegativeNumber => "a non-negative number",
            Domain::UpToHalf => "in (0, 0.5]",
            Domain::Fraction => "in (0, 1)",
        }
    }
}

impl Options {
    /// Checks every numeric option against its domain (IPOPT's, where it has the option):
    /// NaN fails every test. [`crate::solve`] runs it first and ends with
    /// [`crate::Status::InvalidOption`] if it fails.
    ///
    /// ```
    /// use sturdy_nlp::Options;
    /// let options = Options { mu_init: 0.0, ..Options::default() };
    /// let err = options.validate().unwrap_err();
    /// assert_eq!(err.to_string(), "mu_init: 0 must be a positive number");
    /// ```
    pub fn validate(&self) -> Result<(), InvalidOption> {
        use Domain::*;
        // One option a line (rustfmt would split the long ones over five).
        #[rustfmt::skip]
        let table = [
            ("tol", self.tol, PositiveNumber),
            ("acceptable_tol", self.acceptable_tol, Positive),
            ("max_wall_time", self.max_wall_time, Positive),
            ("mu_init", self.mu_init, PositiveNumber),
            ("bound_push", self.bound_push, PositiveNumber),
            ("bound_frac", self.bound_frac, UpToHalf),
            ("bound_mult_init_val", self.bound_mult_init_val, PositiveNumber),
            ("constr_mult_init_max", self.constr_mult_init_max, NonNegative),
            ("constr_mult_reset_threshold", self.constr_mult_reset_threshold, NonNegative),
            // The push and the fraction of a warm start at once: `bound_frac`'s domain.
            ("warm_start_bound_push", self.warm_start_bound_push, UpToHalf),
            ("warm_start_mult_bound_push", self.warm_start_mult_bound_push, PositiveNumber),
            ("nlp_scaling_max_gradient", self.nlp_scaling_max_gradient, Positive),
            ("neg_curv_test_tol", self.neg_curv_test_tol, NonNegativeNumber),
            ("pivtol", self.pivtol, Fraction),
            ("pivtolmax", self.pivtolmax, Fraction),
            ("mu_min", self.mu_min, PositiveNumber),
            ("sigma_max", self.sigma_max, PositiveNumber),
            ("sigma_min", self.sigma_min, NonNegativeNumber),
            ("adaptive_mu_kkterror_red_fact", self.adaptive_mu_kkterror_red_fact, Fraction),
            ("adaptive_mu_monotone_init_factor", self.adaptive_mu_monotone_init_factor, PositiveNumber),
        ];
        if let Some(&(name, value, domain)) = table.iter().find(|(_, x, d)| !d.holds(*x)) {
            return Err(InvalidOption {
                name,
                value,
                must: domain.words(),
            });
        }
        // Options whose domain depends on another.
        if self.pivtolmax < self.pivtol {
            return Err(InvalidOption {
                name: "pivtolmax",
                value: self.pivtolmax,
                must: "at least pivtol",
            });
        }
        if self.sigma_min > self.sigma_max {
            return Err(InvalidOption {
                name: "sigma_min",
                value: self.sigma_min,
                must: "at most sigma_max",
            });
        }
        Ok(())
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tol: 1e-8,
            acceptable_tol: 1e-6,
            acceptable_iter: 15,
            max_iter: 3000,
            max_wall_time: 1e20,
            mu_init: 0.1,
            bound_push: 1e-2,
            bound_frac: 1e-2,
            bound_mult_init_val: 1.0,
            constr_mult_init_max: 1000.0,
            constr_mult_reset_threshold: 1000.0,
            warm_start_bound_push: 1e-9,
            warm_start_mult_bound_push: 1e-9,
            nlp_scaling_max_gradient: 100.0,
            max_refinement_steps: 3,
            tail_gmres_steps: 10,
            neg_curv_test_tol: 0.0,
            delta_w_second_trial_first: true,
            linear_solver: crate::Factorization::Pivoting,
            pivtol: 1e-8,
            pivtolmax: 1e-4,
            mu_strategy: MuStrategy::Monotone,
            mu_min: 1e-11,
            mu_oracle: MuOracle::QualityFunction,
            sigma_max: 100.0,
            sigma_min: 1e-6,
            adaptive_mu_globalization: MuGlobalization::ObjConstrFilter,
            adaptive_mu_kkterror_red_iters: 4,
            adaptive_mu_kkterror_red_fact: 0.9999,
            adaptive_mu_monotone_init_factor: 0.8,
            print_level: 5,
            dump_kkt: None,
        }
    }
}
