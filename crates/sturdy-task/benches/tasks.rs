//! The whole solve of each task file, from the resolved task to the trajectory (tracing,
//! assembly, solve, extraction; reading the file and writing results aside); for the robust
//! task, the three-stage pipeline and the final exact metric:
//!
//!     cargo bench -p sturdy-task --bench tasks
use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;

fn tasks(c: &mut Criterion) {
    let mut group = c.benchmark_group("solve");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for name in [
        "stand_shift",
        "walk_2m_5steps",
        "walk_1p5m_ds30",
        "stand_shift_robust",
    ] {
        let path = format!("{}/../../tasks/{name}.ron", env!("CARGO_MANIFEST_DIR"));
        let mut task = sturdy_task::load_task(&path).unwrap();
        task.task.solver.print_level = 0;
        // (The robust stage derives its options from these: print_level 0 carries over.)
        group.bench_function(name, |b| {
            b.iter(|| {
                let out = sturdy_task::solve_task(&task).unwrap();
                assert!(out.converged());
                out
            })
        });
    }
    group.finish();
}

criterion_group!(benches, tasks);
criterion_main!(benches);
