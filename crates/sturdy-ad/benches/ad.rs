//! Criterion benchmarks of the planar biped's inverse-dynamics residual
//! r(q, v, a, u, λ) = RNEA(q, v, a) − Sᵀu − Σ J_cᵀ λ_c (9 equations, 41 inputs): tape sizes, and
//! evaluation times of the value, the Jacobian values and the Lagrangian-Hessian values, at one
//! point per call and at a trajectory's 109 knots per call (`eval_many`).
//!
//!     cargo bench -p sturdy-ad --bench ad

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::{Duration, Instant};
use sturdy_ad::Function;

fn benches(c: &mut Criterion) {
    let model = planar_biped();
    let n = residual_inputs(&model);
    let t0 = Instant::now();
    let f = Function::trace(n, 0, |x, _| inverse_dynamics_residual(&model, x));
    let value = f.tape();
    let t1 = Instant::now();
    let jac = f.jacobian();
    let t2 = Instant::now();
    let hes = f.lagrangian_hessian();
    let t3 = Instant::now();
    println!(
        "residual: {} inputs, {} outputs; graph {} nodes after tracing\n\
         value tape {} ops ({} slots); Jacobian {} non-zeros, tape {} ops ({} slots); \
         Lagrangian Hessian {} non-zeros (lower), tape {} ops ({} slots)\n\
         set-up: trace + value tape {:.1} ms, Jacobian {:.1} ms, Hessian {:.1} ms",
        n,
        f.n_outputs(),
        f.graph_nodes(),
        value.len(),
        value.slots(),
        jac.pattern.len(),
        jac.tape.len(),
        jac.tape.slots(),
        hes.pattern.len(),
        hes.tape.len(),
        hes.tape.slots(),
        (t1 - t0).as_secs_f64() * 1e3,
        (t2 - t1).as_secs_f64() * 1e3,
        (t3 - t2).as_secs_f64() * 1e3,
    );
    let mut rng = Rng(42);
    let xs: Vec<Vec<f64>> = (0..1000).map(|_| rng.vec(n, 1.0)).collect();
    let w = rng.vec(f.n_outputs(), 1.0);
    let mut g = c.benchmark_group("residual");
    g.sample_size(60)
        .warm_up_time(Duration::from_millis(700))
        .measurement_time(Duration::from_secs(2));
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) % 1000;
        k
    };
    let (mut wv, mut y) = (value.workspace(), vec![0.0; f.n_outputs()]);
    g.bench_function("value", |b| {
        b.iter(|| {
            value.eval(&mut wv, &xs[next()], &[], &mut y);
            black_box(y[0])
        })
    });
    let (mut wj, mut jv) = (jac.tape.workspace(), vec![0.0; jac.pattern.len()]);
    g.bench_function("jacobian", |b| {
        b.iter(|| {
            jac.tape.eval(&mut wj, &xs[next()], &[], &mut jv);
            black_box(jv[0])
        })
    });
    let (mut wh, mut hv) = (hes.tape.workspace(), vec![0.0; hes.pattern.len()]);
    g.bench_function("lagrangian_hessian", |b| {
        b.iter(|| {
            hes.tape.eval(&mut wh, &xs[next()], &w, &mut hv);
            black_box(hv[0])
        })
    });
    g.bench_function("f64_direct", |b| {
        b.iter(|| black_box(inverse_dynamics_residual(&model, &xs[next()])[0]))
    });
    g.finish();

    // The same tapes at a trajectory's 109 knots in one call (`eval_many`, LANES points at a
    // time), the per-call time divided by 109 to compare with the one-point figures above.
    const KNOTS: usize = 109;
    let knots: Vec<f64> = xs[..KNOTS].concat();
    let weights: Vec<f64> = (0..KNOTS).flat_map(|_| w.iter().copied()).collect();
    let mut g = c.benchmark_group("residual_at_109_knots");
    g.sample_size(40)
        .warm_up_time(Duration::from_millis(700))
        .measurement_time(Duration::from_secs(2))
        .throughput(criterion::Throughput::Elements(KNOTS as u64));
    let mut y = vec![0.0; KNOTS * f.n_outputs()];
    g.bench_function("value", |b| {
        b.iter(|| {
            value.eval_many(&mut wv, &knots, &[], &mut y);
            black_box(y[0])
        })
    });
    let mut jv = vec![0.0; KNOTS * jac.pattern.len()];
    g.bench_function("jacobian", |b| {
        b.iter(|| {
            jac.tape.eval_many(&mut wj, &knots, &[], &mut jv);
            black_box(jv[0])
        })
    });
    let mut hv = vec![0.0; KNOTS * hes.pattern.len()];
    g.bench_function("lagrangian_hessian", |b| {
        b.iter(|| {
            hes.tape.eval_many(&mut wh, &knots, &weights, &mut hv);
            black_box(hv[0])
        })
    });
    g.finish();
}

criterion_group!(ad, benches);
criterion_main!(ad);
