//! The factorisation and the solve on a KKT matrix shaped like a trajectory problem's: `knots`
//! blocks of `per_knot` variables with a dense Hessian block each, and `per_interval`
//! constraint rows coupling each knot to the next (as collocation defects do), all three
//! methods. `cargo bench -p sturdy-ldl --bench factorize`. A KKT matrix written by a solve
//! (`--dump-kkt`) is timed by `examples/kkt_bench.rs` instead.
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use sturdy_ldl::{Factorization, KktSolver};

/// A deterministic linear congruential generator: values in [-1, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// The lower triangle's pattern and values, and the primal order.
fn trajectory_kkt(
    knots: usize,
    per_knot: usize,
    per_interval: usize,
) -> (usize, usize, Vec<(usize, usize)>, Vec<f64>) {
    let mut rng = Lcg(7);
    let nx = knots * per_knot;
    let (mut pattern, mut values) = (Vec::new(), Vec::new());
    for k in 0..knots {
        let o = k * per_knot;
        for i in 0..per_knot {
            for j in 0..=i {
                pattern.push((o + i, o + j));
                // Diagonally dominant, so the Hessian block is positive definite.
                values.push(if i == j {
                    per_knot as f64 + 1.0
                } else {
                    rng.next()
                });
            }
        }
    }
    let mut row = nx;
    for k in 0..knots - 1 {
        for _ in 0..per_interval {
            for c in k * per_knot..(k + 2) * per_knot {
                if rng.next() > 0.0 {
                    pattern.push((row, c));
                    values.push(rng.next());
                }
            }
            pattern.push((row, row));
            values.push(0.0);
            row += 1;
        }
    }
    (row, nx, pattern, values)
}

fn bench(c: &mut Criterion) {
    let (n, nx, pattern, values) = trajectory_kkt(100, 24, 16);
    let shift = vec![0.0; n];
    let mut group = c.benchmark_group(format!("kkt {n}x{n}, {} entries", pattern.len()));
    for method in [
        Factorization::Pivoting,
        Factorization::Supernodal,
        Factorization::Simplicial,
    ] {
        let mut kkt = KktSolver::analyze_kkt(n, nx, &pattern, method).expect("analysis");
        group.bench_function(format!("factorize {method:?}"), |b| {
            b.iter(|| kkt.factorize(&values, &shift).expect("factorisation"))
        });
        let rhs: Vec<f64> = (0..n).map(|i| (i % 7) as f64 - 3.0).collect();
        group.bench_function(format!("solve {method:?}"), |b| {
            b.iter_batched_ref(|| rhs.clone(), |x| kkt.solve(x, 0), BatchSize::SmallInput)
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
