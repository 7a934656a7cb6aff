//! Times the pivoting factorisation and the solve on a KKT matrix written by a solve run with
//! `dump_kkt` option (`sturdy solve --dump-kkt FILE[:K]`; Matrix Market, lower triangle), and prints a hash of the
//! solution's bits, so that a change to the kernels can be checked to give identical results.
//!
//! ```sh
//! cargo run --release -- solve tasks/walk_2m_5steps.ron --no-plots --dump-kkt target/walk.mtx:20
//! cargo run --release -p sturdy-ldl --example kkt_bench -- target/walk.mtx 5153 200
//! ```
//!
//! The second argument is the primal part's order (the log line of the dump gives it), the
//! third the number of repetitions.
use std::time::Instant;
use sturdy_ldl::{Factorization, KktSolver};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: kkt_bench FILE.mtx N_PRIMAL [REPETITIONS]");
        std::process::exit(2);
    }
    let text = std::fs::read_to_string(&args[1]).unwrap_or_else(|e| {
        eprintln!("{}: {e}", args[1]);
        std::process::exit(1)
    });
    let n_primal: usize = args[2].parse().expect("N_PRIMAL: a number");
    let reps: usize = args
        .get(3)
        .map_or(50, |s| s.parse().expect("REPETITIONS: a number"));
    let mut lines = text.lines().filter(|l| !l.starts_with('%'));
    let size: Vec<usize> = lines
        .next()
        .expect("a size line")
        .split_whitespace()
        .map(|x| x.parse().expect("sizes"))
        .collect();
    let n = size[0];
    let (mut pattern, mut values) = (Vec::new(), Vec::new());
    for line in lines {
        let w: Vec<&str> = line.split_whitespace().collect();
        let (r, c): (usize, usize) = (w[0].parse().expect("row"), w[1].parse().expect("column"));
        pattern.push((r - 1, c - 1));
        values.push(w[2].parse::<f64>().expect("value"));
    }
    // The analysis, best of up to 20 (it runs once per solve).
    let mut analysis = f64::INFINITY;
    for _ in 0..reps.clamp(1, 20) {
        let t = Instant::now();
        KktSolver::analyze_kkt(n, n_primal, &pattern, Factorization::Pivoting).expect("analysis");
        analysis = analysis.min(t.elapsed().as_secs_f64());
    }
    let mut kkt =
        KktSolver::analyze_kkt(n, n_primal, &pattern, Factorization::Pivoting).expect("analysis");
    println!(
        "order {n}, analysis {:.2} ms (best), factor entries (estimate) {}",
        analysis * 1e3,
        kkt.factor_nnz()
    );
    let no_shift = vec![0.0; n];
    let mut inertia = kkt.factorize(&values, &no_shift).expect("values");
    let (mut best, t) = (f64::INFINITY, Instant::now());
    for _ in 0..reps {
        let t1 = Instant::now();
        inertia = kkt.factorize(&values, &no_shift).expect("values");
        best = best.min(t1.elapsed().as_secs_f64());
    }
    println!(
        "factorisation: best {:.3} ms, mean {:.3} ms; {inertia:?}, {} entries, {} delayed pivots",
        best * 1e3,
        t.elapsed().as_secs_f64() * 1e3 / reps as f64,
        kkt.factor_nnz(),
        kkt.delayed_pivots()
    );
    if inertia.zero > 0 {
        return;
    }
    let b: Vec<f64> = (0..n)
        .map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5)
        .collect();
    let mut x = b.clone();
    let (mut best, mut residual, t) = (f64::INFINITY, 0.0, Instant::now());
    for _ in 0..reps {
        x.copy_from_slice(&b);
        let t1 = Instant::now();
        residual = kkt.solve(&mut x, 0);
        best = best.min(t1.elapsed().as_secs_f64());
    }
    println!(
        "solve: best {:.3} ms, mean {:.3} ms; residual {residual:.2e}",
        best * 1e3,
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
    let hash = x.iter().fold(0u64, |h, v| h.rotate_left(5) ^ v.to_bits());
    println!("solution hash {hash:016x}");
    // Two right-hand sides in one pass (the second is the first reversed): each solution must
    // be the one-at-a-time solution, bit for bit.
    let b2: Vec<f64> = b.iter().rev().copied().collect();
    let mut x2 = b2.clone();
    kkt.solve(&mut x2, 0);
    let (mut p1, mut p2) = (b.clone(), b2.clone());
    let (mut best, t) = (f64::INFINITY, Instant::now());
    for _ in 0..reps {
        p1.copy_from_slice(&b);
        p2.copy_from_slice(&b2);
        let t1 = Instant::now();
        kkt.solve_pair(&mut p1, &mut p2, 0);
        best = best.min(t1.elapsed().as_secs_f64());
    }
    println!(
        "two right-hand sides in one pass: best {:.3} ms, mean {:.3} ms; {}",
        best * 1e3,
        t.elapsed().as_secs_f64() * 1e3 / reps as f64,
        if p1 == x && p2 == x2 {
            "each solution identical to its own solve"
        } else {
            "SOLUTIONS DIFFER from their own solves"
        }
    );
}
