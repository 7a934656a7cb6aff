//! The conic sub-problems per knot: the exact SUF metric (one SOCP) and one LP of the check,
//! on the planar biped standing with its legs apart.
//!
//!     cargo bench -p sturdy-robust --bench metric
use criterion::{criterion_group, criterion_main, Criterion};
use sturdy_contact::ContactPoint;
use sturdy_model::{load_urdf_file, neutral, ModelOptions};
use sturdy_robust::{largest_absorbable_push, suf_radius, KnotState, SufProblem};

fn metric(c: &mut Criterion) {
    let model = load_urdf_file(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../robots/planar_biped.urdf"
        ),
        ModelOptions::default(),
    )
    .unwrap();
    let contacts: Vec<ContactPoint> = ["l_heel", "l_toe", "r_heel", "r_toe"]
        .iter()
        .map(|f| ContactPoint {
            name: f.to_string(),
            frame: model.frame_index(f).unwrap(),
            offset: [0.0; 3],
        })
        .collect();
    let mut q = neutral(&model);
    q[model.joint_index("l_hip").unwrap()] = 0.25;
    q[model.joint_index("r_hip").unwrap()] = -0.25;
    let limit = vec![150.0; model.actuated_dofs().len()];
    let u = vec![5.0; limit.len()];
    // About the robot's weight shared by the four points, a little tangential force.
    let lambda = [10.0, 190.0, -5.0, 190.0, 5.0, 190.0, -10.0, 190.0];
    let stance = [true; 4];
    let problem = SufProblem {
        model: &model,
        contacts: &contacts,
        friction: 0.7,
        torque_limit: &limit,
    };
    let knot = KnotState {
        q: &q,
        u: &u,
        lambda: &lambda,
        stance: &stance,
    };
    c.bench_function("suf_radius (SOCP, one knot)", |b| {
        b.iter(|| suf_radius(&problem, &knot).unwrap())
    });
    c.bench_function("largest_absorbable_push (LP, one direction)", |b| {
        b.iter(|| largest_absorbable_push(&problem, &knot, &[1.0, 0.0]).unwrap())
    });
}

criterion_group!(benches, metric);
criterion_main!(benches);
