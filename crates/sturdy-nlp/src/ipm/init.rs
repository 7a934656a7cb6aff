//! Initialisation (Sec 3.6; IPOPT's `DefaultIterateInitializer`): the starting point pushed
//! into the bounds, the gradient-based scaling, the slacks, the KKT matrix's structure and its
//! symbolic analysis, and the starting multipliers (a warm start's, or least squares).

use super::barrier_update::BarrierUpdate;
use super::convergence::FinalErrors;
use super::inertia::InertiaHistory;
use super::line_search::LineSearch;
use super::search_direction::least_squares_multipliers;
use super::state::{barrier_bounds, Buffers, Counters, Direction, Ipm, Kkt, Point, Structure};
use super::{Iterate, Solution, Stats, Status, WarmStart};
use crate::barrier::{norm_1, norm_inf};
use crate::options::Options;
use crate::problem::Problem;
use crate::scaled::Nlp;
use std::time::Instant;
use sturdy_ldl::KktSolver;

/// The solution of a solve that ends before its first iteration.
fn failed(status: Status, x: Vec<f64>, m: usize) -> Box<Solution> {
    let n = x.len();
    Box::new(Solution {
        status,
        lambda: vec![0.0; m],
        z_l: vec![0.0; n],
        z_u: vec![0.0; n],
        objective: f64::NAN,
        constraint_violation: f64::NAN,
        dual_infeasibility: f64::NAN,
        iterations: 0,
        restorations: 0,
        stats: Stats::default(),
        x,
    })
}

/// How far a starting value is pushed into its bounds (Sec 3.6): `bound_push` and
/// `bound_frac`, or a warm start's `warm_start_bound_push` for both.
#[derive(Clone, Copy)]
struct Push {
    push: f64,
    frac: f64,
}

impl Push {
    fn apply(self, v: f64, lo: f64, up: f64) -> f64 {
        let (mut pl, mut pu) = (self.push * lo.abs().max(1.0), self.push * up.abs().max(1.0));
        if lo.is_finite() && up.is_finite() {
            pl = pl.min(self.frac * (up - lo));
            pu = pu.min(self.frac * (up - lo));
        }
        let mut v = v;
        if lo.is_finite() {
            v = v.max(lo + pl);
        }
        if up.is_finite() {
            v = v.min(up - pu);
        }
        if lo.is_finite() && up.is_finite() && lo == up {
            v = lo;
        }
        v
    }
}

/// Why the problem cannot be solved as stated, if so: a bound that is NaN or lies above its
/// upper partner, or a starting point (already pushed into the bounds) that is not finite.
fn invalid_problem(
    x0: &[f64],
    x_l: &[f64],
    x_u: &[f64],
    g_l: &[f64],
    g_u: &[f64],
) -> Option<String> {
    for (what, lower, upper) in [("variable", x_l, x_u), ("constraint", g_l, g_u)] {
        for (i, (&lo, &up)) in lower.iter().zip(upper).enumerate() {
            if lo.is_nan()
                || up.is_nan()
                || lo > up
                || lo == f64::INFINITY
                || up == f64::NEG_INFINITY
            {
                return Some(format!("{what} {i}: bounds [{lo}, {up}]"));
            }
        }
    }
    let i = x0.iter().position(|x| !x.is_finite())?;
    Some(format!("variable {i}: starting value {}", x0[i]))
}

/// The scaled problem in the `w = (x, s)` form, from the bounds and the starting point `x0`
/// (pushed into them): every inequality row gets a slack, and the objective and each row a
/// factor that brings its gradient at `x0` to at most `nlp_scaling_max_gradient`.
fn scaled_problem<'p>(
    problem: &'p mut dyn Problem,
    options: &Options,
    x0: &[f64],
    (x_l, x_u, g_l, g_u): (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>),
) -> Result<Nlp<'p>, Status> {
    let (n, m) = (x_l.len(), g_l.len());
    let jac_pattern = problem.jacobian_pattern();
    let hess_pattern = problem.hessian_pattern();
    let mut slack_of_row = vec![None; m];
    let mut row_of_slack = Vec::new();
    for i in 0..m {
        if g_l[i] != g_u[i] {
            slack_of_row[i] = Some(row_of_slack.len());
            row_of_slack.push(i);
        }
    }
    let nw = n + row_of_slack.len();
    // Gradient-based scaling at the starting point.
    let mut grad0 = vec![0.0; n];
    let mut jac0 = vec![0.0; jac_pattern.len()];
    if problem.gradient(x0, &mut grad0).is_err() || problem.jacobian_values(x0, &mut jac0).is_err()
    {
        return Err(Status::EvaluationError);
    }
    let gmax = options.nlp_scaling_max_gradient;
    let obj_scale = (gmax / norm_inf(&grad0).max(1e-300)).min(1.0);
    let mut row_max = vec![0.0f64; m];
    for (&(r, _), &v) in jac_pattern.iter().zip(&jac0) {
        row_max[r] = row_max[r].max(v.abs());
    }
    let con_scale: Vec<f64> = row_max
        .iter()
        .map(|&r| (gmax / r.max(1e-300)).min(1.0))
        .collect();
    let mut w_l = x_l;
    let mut w_u = x_u;
    for &r in &row_of_slack {
        w_l.push(g_l[r] * con_scale[r]);
        w_u.push(g_u[r] * con_scale[r]);
    }
    Ok(Nlp {
        problem,
        n,
        m,
        slack_of_row,
        row_of_slack,
        w_l,
        w_u,
        g_eq: g_l.clone(),
        g_l,
        g_u,
        obj_scale,
        con_scale,
        jac: vec![0.0; jac_pattern.len()],
        hess: vec![0.0; hess_pattern.len()],
        jac_pattern,
        hess_pattern,
        g: vec![0.0; m],
        grad: vec![0.0; nw],
        lambda_buf: vec![0.0; m],
        evals_time: 0.0,
        nested: Stats::default(),
    })
}

/// The fixed variables, the bounds with barrier terms, the rows of fixed variables only.
fn structure(nlp: &Nlp<'_>) -> Structure {
    let (n, m) = (nlp.n, nlp.m);
    let nw = n + nlp.row_of_slack.len();
    let (fixed, has_l, has_u) = barrier_bounds(&nlp.w_l, &nlp.w_u);
    let hess_touches_fixed = nlp
        .hess_pattern
        .iter()
        .map(|&(r, c)| fixed[r] || fixed[c])
        .collect();
    let jac_touches_fixed: Vec<bool> = nlp.jac_pattern.iter().map(|&(_, c)| fixed[c]).collect();
    let mut row_free: Vec<bool> = nlp.slack_of_row.iter().map(|s| s.is_some()).collect();
    for (&(r, _), &on_fixed) in nlp.jac_pattern.iter().zip(&jac_touches_fixed) {
        if !on_fixed {
            row_free[r] = true;
        }
    }
    if row_free.iter().any(|&f| !f) {
        log::debug!(
            "{} constraints of fixed variables only",
            row_free.iter().filter(|&&f| !f).count()
        );
    }
    let nz = (has_l.iter().filter(|&&h| h).count() + has_u.iter().filter(|&&h| h).count()) as f64;
    let unscale_du = (0..nw)
        .map(|i| {
            if i < n {
                1.0 / nlp.obj_scale
            } else {
                nlp.con_scale[nlp.row_of_slack[i - n]] / nlp.obj_scale
            }
        })
        .collect();
    Structure {
        n,
        m,
        nw,
        fixed,
        has_l,
        has_u,
        w_l: nlp.w_l.clone(),
        w_u: nlp.w_u.clone(),
        hess_touches_fixed,
        jac_touches_fixed,
        row_free,
        nz,
        unscale_du,
    }
}

/// The KKT matrix's pattern `[[H + Σ + δ_w, J_cᵀ], [J_c, −δ_c]]` (lower triangle, the slacks'
/// −1 entries last) and its symbolic analysis.
fn analyse_kkt(nlp: &Nlp<'_>, nw: usize, options: &Options) -> Result<Kkt, Status> {
    let mut pattern: Vec<(usize, usize)> = nlp.hess_pattern.clone();
    for &(r, c) in &nlp.jac_pattern {
        pattern.push((nw + r, c));
    }
    for (k, &r) in nlp.row_of_slack.iter().enumerate() {
        pattern.push((nw + r, nlp.n + k));
    }
    let order = nw + nlp.m;
    match KktSolver::analyze_kkt(order, nw, &pattern, options.linear_solver) {
        Ok(mut solver) => {
            solver.set_pivot_tolerance(options.pivtol);
            log::debug!(
                "KKT matrix: order {order}, {} entries in the lower triangle, {} in the factor",
                pattern.len(),
                solver.factor_nnz()
            );
            Ok(Kkt {
                solver,
                values: vec![0.0; pattern.len()],
                shift: vec![0.0; order],
                rhs: vec![0.0; order],
                dump: options.dump_kkt.as_deref().map(kkt_dump_request),
            })
        }
        Err(e) => {
            log::error!("KKT analysis failed: {e}");
            Err(Status::LinearAlgebraError)
        }
    }
}

/// The file and factorisation of [`Options::dump_kkt`]'s `FILE[:K]` (K = 1 without a number).
fn kkt_dump_request(spec: &str) -> (std::path::PathBuf, usize) {
    let numbered = spec
        .rsplit_once(':')
        .and_then(|(path, k)| Some((path.into(), k.parse::<usize>().ok()?.max(1))));
    numbered.unwrap_or_else(|| (spec.into(), 1))
}

/// The bound multipliers at `bound_mult_init_val` and `y = 0`, or a warm start's multipliers
/// carried into the scaled problem: `y = λ σ / s_c`, bound multipliers times σ (at least
/// `warm_start_mult_bound_push`); a slack's bounds take its row's multiplier (stationarity in
/// s: `−y − z_L + z_U = 0`).
fn starting_multipliers(
    nlp: &Nlp<'_>,
    st: &Structure,
    warm: Option<&WarmStart>,
    options: &Options,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (n, m) = (st.n, st.m);
    let init = |has: &Vec<bool>| -> Vec<f64> {
        has.iter()
            .map(|&h| if h { options.bound_mult_init_val } else { 0.0 })
            .collect()
    };
    let (mut z_l, mut z_u, mut y) = (init(&st.has_l), init(&st.has_u), vec![0.0; m]);
    let Some(ws) = warm.filter(|ws| ws.lambda.len() == m && ws.z_l.len() == n && ws.z_u.len() == n)
    else {
        return (y, z_l, z_u);
    };
    let floor = options.warm_start_mult_bound_push;
    for i in 0..m {
        y[i] = ws.lambda[i] * nlp.obj_scale / nlp.con_scale[i];
    }
    for i in 0..n {
        if st.has_l[i] {
            z_l[i] = (ws.z_l[i] * nlp.obj_scale).max(floor);
        }
        if st.has_u[i] {
            z_u[i] = (ws.z_u[i] * nlp.obj_scale).max(floor);
        }
    }
    for (k, &r) in nlp.row_of_slack.iter().enumerate() {
        let i = n + k;
        if st.has_l[i] {
            z_l[i] = (-y[r]).max(floor);
        }
        if st.has_u[i] {
            z_u[i] = y[r].max(floor);
        }
    }
    (y, z_l, z_u)
}

impl<'p, 'o, 'c> Ipm<'p, 'o, 'c> {
    /// The state at the starting point, or the solution of a solve that cannot start
    /// (an invalid option or problem, an evaluation error there, a failed KKT analysis).
    pub(super) fn new(
        problem: &'p mut dyn Problem,
        options: &'o Options,
        warm: Option<&WarmStart>,
        callback: Option<&'c mut dyn FnMut(&Iterate) -> bool>,
        depth: usize,
    ) -> Result<Self, Box<Solution>> {
        let start = Instant::now();
        let (n, m) = (problem.num_variables(), problem.num_constraints());
        let (mut x_l, mut x_u, mut g_l, mut g_u) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        problem.bounds(&mut x_l, &mut x_u, &mut g_l, &mut g_u);
        let mut x0 = vec![0.0; n];
        match warm {
            Some(ws) if ws.x.len() == n => x0.copy_from_slice(&ws.x),
            _ => problem.initial_point(&mut x0),
        }
        let push = match warm {
            Some(_) => Push {
                push: options.warm_start_bound_push,
                frac: options.warm_start_bound_push,
            },
            None => Push {
                push: options.bound_push,
                frac: options.bound_frac,
            },
        };
        for i in 0..n {
            x0[i] = push.apply(x0[i], x_l[i], x_u[i]);
        }
        if let Err(e) = options.validate() {
            log::error!("invalid option {e}");
            return Err(failed(Status::InvalidOption, x0, m));
        }
        if let Some(why) = invalid_problem(&x0, &x_l, &x_u, &g_l, &g_u) {
            log::error!("invalid problem: {why}");
            return Err(failed(Status::InvalidProblem, x0, m));
        }
        let mut nlp = match scaled_problem(problem, options, &x0, (x_l, x_u, g_l, g_u)) {
            Ok(nlp) => nlp,
            Err(status) => return Err(failed(status, x0, m)),
        };
        // The slacks at the scaled constraint values, pushed into their bounds.
        let mut w = x0.clone();
        let mut g = vec![0.0; m];
        if nlp.problem.constraints(&x0, &mut g).is_err() {
            return Err(failed(Status::EvaluationError, x0, m));
        }
        for k in 0..nlp.row_of_slack.len() {
            let r = nlp.row_of_slack[k];
            w.push(push.apply(g[r] * nlp.con_scale[r], nlp.w_l[n + k], nlp.w_u[n + k]));
        }
        let nw = w.len();
        let mut kkt = match analyse_kkt(&nlp, nw, options) {
            Ok(kkt) => kkt,
            Err(status) => return Err(failed(status, x0, m)),
        };
        let st = structure(&nlp);
        let (mut y, z_l, z_u) = starting_multipliers(&nlp, &st, warm, options);
        let mut c = vec![0.0; m];
        let (f0, c0, d0) = (
            nlp.objective(&w),
            nlp.residual(&w, &mut c),
            nlp.derivatives(&w),
        );
        let f = match (f0, c0, d0) {
            (Ok(fv), Ok(()), Ok(())) => fv,
            _ => return Err(failed(Status::EvaluationError, x0, m)),
        };
        // `constr_mult_init_max = 0`: no estimate at the start (IPOPT's meaning). Its
        // factorisation counts with the others, in number and in linear-algebra time.
        let mut count = Counters::default();
        if warm.is_none() && m > 0 && options.constr_mult_init_max > 0.0 {
            let limits = (options.constr_mult_init_max, options.max_refinement_steps);
            let t = Instant::now();
            least_squares_multipliers(&nlp, &st, &mut kkt, (&z_l, &z_u), &mut y, limits);
            count.linalg_time += t.elapsed().as_secs_f64();
            count.factorizations += 1;
        }
        let theta0 = norm_1(&c);
        let barrier = BarrierUpdate::new(options, st.nz);
        let pt = Point {
            w,
            c,
            f,
            y,
            z_l,
            z_u,
        };
        Ok(Ipm {
            options,
            depth,
            start,
            callback,
            search: LineSearch::new(&pt),
            nlp,
            dir: Direction::zeros(nw, m),
            buf: Buffers::new(nw, m),
            st,
            pt,
            mu: options.mu_init,
            kkt,
            filter: Vec::new(),
            theta_min: 1e-4 * theta0.max(1.0),
            theta_max: 1e4 * theta0.max(1.0),
            inertia: InertiaHistory::default(),
            barrier,
            last_errors: FinalErrors::default(),
            count,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sec 3.6: a value outside or too close to a bound is pushed to `κ_1 max(1, |bound|)`
    /// inside it, or to `κ_2` of the interval when that is less; an interior value stays; a
    /// fixed variable sits on its bound.
    #[test]
    fn the_start_is_pushed_into_its_bounds() {
        let p = Push {
            push: 1e-2,
            frac: 1e-2,
        };
        assert_eq!(p.apply(-5.0, 0.0, f64::INFINITY), 1e-2);
        assert_eq!(p.apply(-5.0, 100.0, f64::INFINITY), 101.0);
        assert_eq!(p.apply(5.0, f64::NEG_INFINITY, 2.0), 2.0 - 2e-2);
        assert_eq!(p.apply(0.5, 0.0, 1.0), 0.5);
        // A narrow interval: κ_2 (u − l) = 1e-4 is less than κ_1.
        assert_eq!(p.apply(0.0, 0.0, 1e-2), 1e-4);
        assert_eq!(p.apply(9.0, 3.0, 3.0), 3.0);
        assert_eq!(p.apply(7.0, f64::NEG_INFINITY, f64::INFINITY), 7.0);
    }

    /// NaN or crossed bounds, infinite ones on the wrong side, and a start that is not finite
    /// make the problem invalid, with the place named.
    #[test]
    fn invalid_bounds_and_starts_are_named() {
        let ok = (
            vec![0.0, 1.0],
            vec![0.0, 0.0],
            vec![1.0, 2.0],
            vec![0.0],
            vec![1.0],
        );
        let check = |x0: &[f64], xl: &[f64], xu: &[f64], gl: &[f64], gu: &[f64]| {
            invalid_problem(x0, xl, xu, gl, gu)
        };
        assert_eq!(check(&ok.0, &ok.1, &ok.2, &ok.3, &ok.4), None);
        let why = check(&ok.0, &[0.0, 3.0], &ok.2, &ok.3, &ok.4).unwrap();
        assert!(why.starts_with("variable 1"), "{why}");
        let why = check(&ok.0, &ok.1, &ok.2, &[f64::NAN], &ok.4).unwrap();
        assert!(why.starts_with("constraint 0"), "{why}");
        let why = check(
            &ok.0,
            &[f64::INFINITY, 0.0],
            &[f64::INFINITY, 2.0],
            &ok.3,
            &ok.4,
        );
        assert!(why.unwrap().starts_with("variable 0"));
        let why = check(&[0.0, f64::NAN], &ok.1, &ok.2, &ok.3, &ok.4).unwrap();
        assert!(why.contains("starting value"), "{why}");
    }

    /// `FILE:K` names the K-th factorisation (at least 1), a plain file the first.
    #[test]
    fn the_kkt_dump_request_reads_its_factorisation_number() {
        assert_eq!(kkt_dump_request("a.mtx:7"), ("a.mtx".into(), 7));
        assert_eq!(kkt_dump_request("a.mtx:0"), ("a.mtx".into(), 1));
        assert_eq!(kkt_dump_request("a.mtx"), ("a.mtx".into(), 1));
        assert_eq!(kkt_dump_request("c:/x.mtx"), ("c:/x.mtx".into(), 1));
    }
}
