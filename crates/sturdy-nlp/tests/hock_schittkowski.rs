//! The Hock-Schittkowski set (tests/common/hs.rs) solved to its published optima under the
//! default options, the adaptive barrier update and the inertia-free curvature test; and
//! infeasible, unbounded, warm-started and interrupted solves.

#[macro_use]
#[path = "common/hs.rs"]
mod hs;

use hs::{k, problems, Hs, Traced, INF};
use sturdy_nlp::{solve, MuStrategy, Options, Problem, Status};
use sturdy_spatial::Real;

/// Problems where this solver does not match the published optimum, reported by the test but
/// not counted as failures: HS013 is degenerate (LICQ fails at
/// the solution; we stop at f = 1.0000115, 1.2e-5 above the optimum), HS044 is nonconvex and we
/// end at the local minimum f = -13 instead of the published -15. Both still end `Optimal` at a
/// KKT point, which is asserted. ripopt, run on the same set (benches/hs_backends.rs),
/// ends at the same local minimum of HS044 and at 0.99398 (slightly infeasible) on HS013.
const KNOWN_DEVIATIONS: [&str; 2] = ["HS013", "HS044"];

/// What one run over the suite found.
struct SuiteRun {
    failures: Vec<String>,
    second_order_corrections: usize,
    restorations: usize,
    iterations: usize,
    factorizations: usize,
}

fn run_suite(options: &Options) -> SuiteRun {
    let mut run = SuiteRun {
        failures: Vec::new(),
        second_order_corrections: 0,
        restorations: 0,
        iterations: 0,
        factorizations: 0,
    };
    for hs in problems() {
        let name = hs.name;
        let f_star = hs.f_star;
        let f64_value = (hs.fg64)(&hs.x0)[0];
        let mut p = Traced::new(hs);
        // The traced problem agrees with its f64 twin at the start.
        assert!(
            (p.objective(&p.hs.x0.clone()).unwrap() - f64_value).abs()
                <= 1e-12 * f64_value.abs().max(1.0)
        );
        let sol = solve(&mut p, options);
        // The HS tables give 7-10 significant digits: compare to 1e-6 relative (absolute
        // near 0).
        let ok = sol.status == Status::Optimal
            && (sol.objective - f_star).abs() <= 1e-6 * f_star.abs().max(1.0)
            && sol.constraint_violation <= 1e-7;
        println!(
            "{name}: {:?} in {} iterations ({} second-order corrections, {} restorations), f = {:.10e} (published {f_star:.10e})",
            sol.status, sol.iterations, sol.stats.second_order_corrections, sol.restorations, sol.objective
        );
        run.second_order_corrections += sol.stats.second_order_corrections;
        run.restorations += sol.restorations;
        run.iterations += sol.iterations;
        run.factorizations += sol.stats.factorizations;
        if KNOWN_DEVIATIONS.contains(&name) {
            if sol.status != Status::Optimal {
                run.failures
                    .push(format!("{name}: {:?}, not at a KKT point", sol.status));
            }
            continue;
        }
        if !ok {
            run.failures.push(format!(
                "{name}: {:?}, f = {} vs {f_star}, violation {:e}",
                sol.status, sol.objective, sol.constraint_violation
            ));
        }
    }
    println!(
        "{} iterations, {} factorisations over the suite",
        run.iterations, run.factorizations
    );
    run
}

#[test]
fn hock_schittkowski_problems_reach_their_published_optima() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let total = problems().len();
    let run = run_suite(&options);
    // The suite exercises the second-order correction and the restoration phase on feasible
    // problems (the output names them per problem).
    assert!(
        run.second_order_corrections > 0 && run.restorations > 0,
        "{} corrections, {} restorations",
        run.second_order_corrections,
        run.restorations
    );
    // At least 35 problems must match their published optimum.
    assert!(
        total - KNOWN_DEVIATIONS.len() >= 35,
        "only {} problems",
        total - KNOWN_DEVIATIONS.len()
    );
    assert!(
        run.failures.is_empty(),
        "{} of {total} failed:\n{}",
        run.failures.len(),
        run.failures.join("\n")
    );
}

#[test]
fn hock_schittkowski_problems_with_the_adaptive_barrier_update() {
    let options = Options {
        print_level: 0,
        mu_strategy: MuStrategy::Adaptive,
        ..Options::default()
    };
    let run = run_suite(&options);
    assert!(
        run.failures.is_empty(),
        "{} failed:\n{}",
        run.failures.len(),
        run.failures.join("\n")
    );
}

/// The inertia-free test keeps the optima, and takes some wrong-inertia factorisations as
/// they are (fewer factorisations than correcting every one).
#[test]
fn hock_schittkowski_problems_with_the_inertia_free_curvature_test() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let corrected = run_suite(&options);
    let run = run_suite(&Options {
        neg_curv_test_tol: 1e-11,
        ..options
    });
    assert!(
        run.failures.is_empty(),
        "{} failed:\n{}",
        run.failures.len(),
        run.failures.join("\n")
    );
    assert!(
        run.factorizations < corrected.factorizations,
        "{} factorisations against {} with every inertia corrected",
        run.factorizations,
        corrected.factorizations
    );
}

fn infeasible<T: Real>(x: &[T]) -> Vec<T> {
    // min x0² + x1²  s.t.  x0² + x1² + 1 = 0 (no real point satisfies it).
    vec![
        x[0] * x[0] + x[1] * x[1],
        x[0] * x[0] + x[1] * x[1] + k(1.0),
    ]
}

fn infeasible_pair<T: Real>(x: &[T]) -> Vec<T> {
    // min (x0 - 1)²  s.t.  x0 >= 2 and x0 <= 1 written as two constraints.
    vec![(x[0] - k(1.0)).powi(2), x[0], x[0]]
}

fn unbounded<T: Real>(x: &[T]) -> Vec<T> {
    // min -x0 - x1  s.t.  x0 - x1 = 0, x >= 0.
    vec![-x[0] - x[1], x[0] - x[1]]
}

#[test]
fn infeasible_problems_end_locally_infeasible() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    for hs in [
        hs!(
            "infeasible",
            n = 2,
            x0 = [1.0, 1.0],
            xl = [-INF; 2],
            xu = [INF; 2],
            gl = [0.0],
            gu = [0.0],
            f = 0.0,
            infeasible
        ),
        hs!(
            "infeasible pair",
            n = 1,
            x0 = [0.0],
            xl = [-INF],
            xu = [INF],
            gl = [2.0, -INF],
            gu = [INF, 1.0],
            f = 0.0,
            infeasible_pair
        ),
    ] {
        let name = hs.name;
        let sol = solve(&mut Traced::new(hs), &options);
        assert_eq!(sol.status, Status::LocallyInfeasible, "{name}: {sol:?}");
        // Declared by a restoration phase that converged to a stationary point of the violation.
        assert!(sol.restorations >= 1, "{name}");
        assert!(sol.constraint_violation > 0.1, "{name}");
        // The restoration's own linear algebra is counted too: every iteration, of the main
        // problem or of the restoration, factors the KKT matrix at least once and solves
        // with it, and the parts stay within the whole.
        let st = sol.stats;
        assert!(
            st.factorizations >= sol.iterations,
            "{name}: {st:?}, {} iterations",
            sol.iterations
        );
        assert!(st.solves >= sol.iterations, "{name}: {st:?}");
        assert!(
            st.factor_time <= st.linalg_time && st.linalg_time <= st.total_time,
            "{name}: {st:?}"
        );
    }
}

#[test]
fn unbounded_problems_end_diverging() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let hs = hs!(
        "unbounded",
        n = 2,
        x0 = [1.0, 1.0],
        xl = [0.0; 2],
        xu = [INF; 2],
        gl = [0.0],
        gu = [0.0],
        f = 0.0,
        unbounded
    );
    let sol = solve(&mut Traced::new(hs), &options);
    assert_eq!(sol.status, Status::Diverging, "{sol:?}");
}

/// HS071 of the suite.
fn hs071_problem() -> Hs {
    problems()
        .into_iter()
        .find(|p| p.name == "HS071")
        .expect("HS071 is in the suite")
}
#[test]
fn a_warm_start_from_the_solution_converges_at_once() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let cold = solve(&mut Traced::new(hs071_problem()), &options);
    assert_eq!(cold.status, Status::Optimal);
    let warm_options = Options {
        mu_init: 1e-9,
        ..options.clone()
    };
    let warm = sturdy_nlp::solve_with(
        &mut Traced::new(hs071_problem()),
        &warm_options,
        Some(&(&cold).into()),
        None,
    );
    assert_eq!(warm.status, Status::Optimal);
    assert!(
        warm.iterations <= 3,
        "warm start took {} iterations (cold {})",
        warm.iterations,
        cold.iterations
    );
    assert!((warm.objective - cold.objective).abs() < 1e-8);
}

#[test]
fn the_callback_sees_every_iterate_and_can_stop() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let mut seen = Vec::new();
    let mut cb = |it: &sturdy_nlp::Iterate| {
        seen.push((it.iter, it.objective));
        it.iter < 3
    };
    let sol = sturdy_nlp::solve_with(
        &mut Traced::new(hs071_problem()),
        &options,
        None,
        Some(&mut cb),
    );
    assert_eq!(sol.status, Status::UserStop);
    assert_eq!(
        seen.iter().map(|s| s.0).collect::<Vec<_>>(),
        vec![0, 1, 2, 3]
    );
    // The last iterate is returned, inside the bounds.
    assert_eq!(sol.iterations, 3);
    assert!(sol.x.iter().all(|&v| (1.0..=5.0).contains(&v)));
}

#[test]
fn the_default_backend_is_the_method_itself() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let direct = solve(&mut Traced::new(hs071_problem()), &options);
    let through = sturdy_nlp::solve_with_backend(
        &mut Traced::new(hs071_problem()),
        &options,
        sturdy_nlp::Backend::default(),
    );
    assert_eq!(
        (direct.status, direct.iterations),
        (through.status, through.iterations)
    );
    assert_eq!(direct.x, through.x);
}
