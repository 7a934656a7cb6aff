//! Oracles for the robustness code: finite differences for the force Jacobians, the NLP rows
//! (margins) against the conic metric's own assembly, and the metric against the LP check.

use sturdy_contact::{contact_dynamics_residual, contact_positions, ContactPoint};
use sturdy_dynamics::{center_of_mass, gravity_torques, Data};
use sturdy_model::{load_urdf_file, neutral, Model, ModelOptions};
use sturdy_robust::*;

fn biped() -> (Model, Vec<ContactPoint>) {
    let model = load_urdf_file(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../robots/planar_biped.urdf"
        ),
        ModelOptions::default(),
    )
    .unwrap();
    let contacts = ["l_heel", "l_toe", "r_heel", "r_toe"]
        .iter()
        .map(|f| ContactPoint {
            name: f.to_string(),
            frame: model.frame_index(f).unwrap(),
            // A point below the frame, so that the offset term of the Jacobian is exercised.
            offset: [0.01, 0.0, -0.02],
        })
        .collect();
    (model, contacts)
}

/// A stance with the legs apart, and forces that hold the robot up (least squares on the
/// unactuated rows), torques from the actuated rows: a static equilibrium.
fn standing(model: &Model, contacts: &[ContactPoint]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = neutral(model);
    let j = |n: &str| model.joint_index(n).unwrap();
    q[j("l_hip")] = 0.25;
    q[j("r_hip")] = -0.25;
    q[j("l_knee")] = -0.1;
    q[j("r_knee")] = -0.1;
    let mut data = Data::<f64>::new(model);
    let nv = model.nv;
    let g = gravity_torques(model, &mut data, &q).to_vec();
    let nl = contacts.len() * 2;
    let zeros_v = vec![0.0; nv];
    let zeros_u = vec![0.0; model.actuated_dofs().len()];
    let base = contact_dynamics_residual(
        model,
        &mut data,
        contacts,
        &q,
        &zeros_v,
        &zeros_v,
        &zeros_u,
        &vec![0.0; nl],
    );
    let jt = nalgebra::DMatrix::from_fn(nv, nl, |r, c| {
        let mut l = vec![0.0; nl];
        l[c] = 1.0;
        base[r]
            - contact_dynamics_residual(
                model, &mut data, contacts, &q, &zeros_v, &zeros_v, &zeros_u, &l,
            )[r]
    });
    let act = model.actuated_dofs();
    let unact: Vec<usize> = (0..nv).filter(|i| !act.contains(i)).collect();
    let a = nalgebra::DMatrix::from_fn(unact.len(), nl, |r, c| jt[(unact[r], c)]);
    let b = nalgebra::DVector::from_fn(unact.len(), |r, _| g[unact[r]]);
    let lambda = a.svd(true, true).solve(&b, 1e-12).unwrap();
    let tau = &jt * &lambda;
    let u: Vec<f64> = act.iter().map(|&d| g[d] - tau[d]).collect();
    (q, u, lambda.iter().copied().collect())
}

#[test]
fn force_jacobians_match_finite_differences() {
    let (model, contacts) = biped();
    let (q, _, _) = standing(&model, &contacts);
    let mut data = Data::<f64>::new(&model);
    let jac = force_jacobians(&model, &mut data, &contacts, &q);
    let h = 1e-6;
    for col in 0..model.nv {
        // Every coordinate here is a scalar joint (q and v share indices).
        let mut qp = q.clone();
        let mut qm = q.clone();
        qp[col] += h;
        qm[col] -= h;
        let pp = contact_positions(&model, &mut data, &contacts, &qp);
        let pm = contact_positions(&model, &mut data, &contacts, &qm);
        for c in 0..contacts.len() {
            let d = (pp[c] - pm[c]).scale(0.5 / h);
            for (l, fd) in [d.x(), d.z()].into_iter().enumerate() {
                let an = jac.contacts[(c * 2 + l) * model.nv + col];
                assert!(
                    (an - fd).abs() < 1e-6,
                    "contact {c} axis {l} column {col}: {an} vs {fd}"
                );
            }
        }
        let cp = center_of_mass(&model, &mut data, &qp);
        let cm = center_of_mass(&model, &mut data, &qm);
        let d = (cp - cm).scale(0.5 / h);
        for (l, fd) in [d.x(), d.z()].into_iter().enumerate() {
            let an = jac.com[l * model.nv + col];
            assert!(
                (an - fd).abs() < 1e-6,
                "CoM axis {l} column {col}: {an} vs {fd}"
            );
        }
    }
}

#[test]
fn the_exact_metric_satisfies_the_nlp_rows_and_the_lp_check_bounds_it() {
    let (model, contacts) = biped();
    let (q, u, lambda) = standing(&model, &contacts);
    let limit = vec![150.0; u.len()];
    let problem = SufProblem {
        model: &model,
        contacts: &contacts,
        friction: 0.7,
        torque_limit: &limit,
    };
    let stance = [true; 4];
    let knot = KnotState {
        q: &q,
        u: &u,
        lambda: &lambda,
        stance: &stance,
    };
    assert!(resists_every_direction(&problem, &q, &stance));
    let m = suf_radius(&problem, &knot).unwrap();
    assert!(
        m.rho > 10.0,
        "a wide stance absorbs some push: ρ = {}",
        m.rho
    );
    // The NLP's rows (margins.rs) at the metric's solution, without smoothing or slack.
    let mut data = Data::<f64>::new(&model);
    let jac = force_jacobians(&model, &mut data, &contacts, &q);
    let g = disturbance_map(&jac, &m.kbar, m.rho);
    for r in unactuated_balance(&g, 2, &problem.unactuated()) {
        assert!(r.abs() < 1e-5 * m.rho, "Eq 24 residual {r}");
    }
    let dofs: Vec<usize> = model.actuated_dofs();
    for (i, row) in torque_margins(&g, 2, &dofs, &u, 0.0, 0.0)
        .chunks(2)
        .enumerate()
    {
        assert!(row[0] <= limit[i] + 1e-5 * m.rho && row[1] <= limit[i] + 1e-5 * m.rho);
    }
    for c in 0..4 {
        for r in friction_margins(
            &lambda[2 * c..2 * c + 2],
            &m.kbar[4 * c..4 * c + 4],
            2,
            0.7,
            0.0,
            0.0,
        ) {
            assert!(r <= 1e-5 * m.rho, "Eq 22 row {r}");
        }
    }
    // The LP check: 0.99 ρ is absorbed in every direction, and ρ is at most the true radius.
    let check = check_radius(&problem, &knot, m.rho, 72).unwrap();
    eprintln!(
        "rho {} (binding {:?}), LP radius {}",
        m.rho, m.binding, check.radius
    );
    assert!(check.absorbed, "{check:?}");
    assert!(m.rho <= check.radius * (1.0 + 1e-6) + 1e-6, "{check:?}");
    // Along the SUF direction the linear feedback reaches a limit at ρ; the LP may do better.
    let xi = m.direction.clone().unwrap();
    assert!((xi[0].hypot(xi[1]) - 1.0).abs() < 1e-12);
    assert!(largest_absorbable_push(&problem, &knot, &xi).unwrap() >= 0.99 * m.rho);
}

#[test]
fn one_point_of_contact_cannot_resist_every_push() {
    let (model, contacts) = biped();
    let (q, u, mut lambda) = standing(&model, &contacts);
    let limit = vec![150.0; u.len()];
    let problem = SufProblem {
        model: &model,
        contacts: &contacts,
        friction: 0.7,
        torque_limit: &limit,
    };
    let stance = [true, false, false, false];
    lambda[2..].iter_mut().for_each(|x| *x = 0.0);
    assert!(!resists_every_direction(&problem, &q, &stance));
    let knot = KnotState {
        q: &q,
        u: &u,
        lambda: &lambda,
        stance: &stance,
    };
    assert!(suf_radius(&problem, &knot).unwrap().rho < 1e-6);
    // Wider: a whole foot (heel and toe) can.
    assert!(resists_every_direction(
        &problem,
        &q,
        &[true, true, false, false]
    ));
}
