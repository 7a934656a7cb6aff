//! Every iterate of every Hock-Schittkowski problem (tests/common/hs.rs), under the default
//! options, the adaptive barrier update and the inertia-free curvature test, printed exactly
//! (`{:e}` round-trips an f64), then each solve's end: two builds take the same path if and
//! only if their outputs are equal. benches/same_iterates.sh compares a revision with the
//! working tree this way.
//!
//! ```sh
//! cargo run --release -p sturdy-nlp --example hs_iterates > iterates.txt
//! ```

#[path = "../tests/common/hs.rs"]
mod hs;

use sturdy_nlp::{solve_with, Iterate, MuStrategy, Options};

fn main() {
    let base = Options {
        print_level: 0,
        ..Options::default()
    };
    let variants = [
        ("default", base.clone()),
        (
            "adaptive",
            Options {
                mu_strategy: MuStrategy::Adaptive,
                ..base.clone()
            },
        ),
        (
            "inertia-free",
            Options {
                neg_curv_test_tol: 1e-11,
                ..base
            },
        ),
    ];
    for (variant, options) in &variants {
        for problem in hs::problems() {
            let name = problem.name;
            let mut traced = hs::Traced::new(problem);
            let mut lines = Vec::new();
            let mut record = |it: &Iterate| {
                lines.push(format!(
                    "{variant} {name} {} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {}",
                    it.iter,
                    it.objective,
                    it.inf_pr,
                    it.inf_du,
                    it.mu,
                    it.step,
                    it.regularization,
                    it.alpha_du,
                    it.alpha_pr,
                    it.line_search_trials
                ));
                true
            };
            let sol = solve_with(&mut traced, options, None, Some(&mut record));
            for line in lines {
                println!("{line}");
            }
            println!(
                "{variant} {name} end {:?} {} {} {} x {:?}",
                sol.status, sol.iterations, sol.stats.factorizations, sol.restorations, sol.x
            );
        }
    }
}
