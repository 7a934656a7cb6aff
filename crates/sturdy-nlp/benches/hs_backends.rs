//! The Hock-Schittkowski set (tests/common/hs.rs) with both backends in the same run, sturdy's
//! method and ripopt (a pure-Rust port of IPOPT): each problem's status, iterations and
//! objective, the totals, and the problems where both end `Optimal` at different optima.
//!
//! ```sh
//! cargo bench -p sturdy-nlp --features ripopt --bench hs_backends
//! ```

#[path = "../tests/common/hs.rs"]
mod hs;

use sturdy_nlp::{solve_with_backend, Backend, Options, Status};

fn main() {
    let options = Options {
        print_level: 0,
        ..Options::default()
    };
    let mut totals = [(0usize, 0usize, 0.0f64); 2];
    for problem in hs::problems() {
        let (name, f_star) = (problem.name, problem.f_star);
        let mut line = format!("{name:6}");
        let mut objectives = Vec::new();
        for (b, backend) in [Backend::Sturdy, Backend::Ripopt].into_iter().enumerate() {
            let mut traced = hs::Traced::new(problem.clone());
            let t = std::time::Instant::now();
            let sol = solve_with_backend(&mut traced, &options, backend);
            let dt = t.elapsed().as_secs_f64();
            let ok = sol.status == Status::Optimal
                && (sol.objective - f_star).abs() <= 1e-6 * f_star.abs().max(1.0);
            totals[b].0 += sol.iterations;
            totals[b].1 += usize::from(!ok);
            totals[b].2 += dt;
            line += &format!(
                "  {backend:?}: {:?} {:3} it f = {:.8e}",
                sol.status, sol.iterations, sol.objective
            );
            if sol.status == Status::Optimal {
                objectives.push(sol.objective);
            }
        }
        println!("{line}");
        if objectives.len() == 2
            && (objectives[0] - objectives[1]).abs() > 1e-6 * objectives[0].abs().max(1.0)
        {
            println!(
                "  {name}: the backends reach different optima ({} vs {})",
                objectives[0], objectives[1]
            );
        }
    }
    for (b, name) in ["sturdy", "ripopt"].iter().enumerate() {
        println!(
            "{name}: {} iterations, {} not at the published optimum, {:.1} ms",
            totals[b].0,
            totals[b].1,
            totals[b].2 * 1e3
        );
    }
}
