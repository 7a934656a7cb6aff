//! Mimic joints as dependent coordinates, against the projection of the same robot loaded with
//! independent mimic joints: with `G` the map from the dependent velocities to the independent
//! ones (a follower's entry is its multiplier times its master's), and `q̂` the independent
//! configuration (a follower's coordinate `multiplier · q_master + offset`),
//! `τ = Gᵀ τ̂(q̂, G v, G a)`, `M = Gᵀ M̂ G`, `J = Ĵ G` for frames and the CoM, the same CoM, and
//! ABA (CRBA and `LDLᵀ` for such models) inverting RNEA. The robot has what URDFs do with
//! mimics: a gripper's sibling fingers (one prismatic, negative multiplier), a finger linkage
//! whose follower is its master's child, and a chain of mimics (follower of a follower).

use sturdy_dynamics::*;
use sturdy_model::{load_urdf_str, FloatingBase, Model, ModelOptions};

const INERTIAL: &str = r#"<inertial><mass value="0.7"/><origin xyz="0.02 0.01 -0.05" rpy="0.1 0.2 0.3"/><inertia ixx="0.02" ixy="0.001" ixz="0.002" iyy="0.03" iyz="0.003" izz="0.025"/></inertial>"#;

fn urdf() -> String {
    let link = |n: &str| format!(r#"<link name="{n}">{INERTIAL}</link>"#);
    let joint = |n: &str, kind: &str, p: &str, c: &str, axis: &str, extra: &str| {
        format!(
            r#"<joint name="{n}" type="{kind}"><parent link="{p}"/><child link="{c}"/><origin xyz="0.1 0.05 -0.2" rpy="0.2 -0.1 0.3"/><axis xyz="{axis}"/><limit lower="-1" upper="1" effort="10" velocity="5"/>{extra}</joint>"#
        )
    };
    let mut body = String::new();
    for n in ["base", "arm", "palm", "left", "right", "f1", "f2", "f3"] {
        body += &link(n);
    }
    body += &joint("shoulder", "revolute", "base", "arm", "0 1 0", "");
    body += &joint("wrist", "revolute", "arm", "palm", "1 0 0", "");
    body += &joint("left", "prismatic", "palm", "left", "0 1 0", "");
    body += &joint(
        "right",
        "prismatic",
        "palm",
        "right",
        "0 1 0",
        r#"<mimic joint="left" multiplier="-1" offset="0"/>"#,
    );
    body += &joint("f1", "revolute", "palm", "f1", "0 0 1", "");
    body += &joint(
        "f2",
        "revolute",
        "f1",
        "f2",
        "0 0 1",
        r#"<mimic joint="f1" multiplier="0.7" offset="0.1"/>"#,
    );
    body += &joint(
        "f3",
        "revolute",
        "f2",
        "f3",
        "0 0 1",
        r#"<mimic joint="f2" multiplier="1.5" offset="-0.2"/>"#,
    );
    format!(r#"<robot name="gripper">{body}</robot>"#)
}

fn models() -> (Model, Model) {
    let options = ModelOptions::with_base(FloatingBase::FreeFlyer);
    let dependent = load_urdf_str(&urdf(), options).unwrap();
    let independent = load_urdf_str(
        &urdf(),
        ModelOptions {
            independent_mimics: true,
            ..options
        },
    )
    .unwrap();
    (dependent, independent)
}

/// `q̂` and `G` (row-major, n̂v × nv).
fn expansion(dep: &Model, ind: &Model, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut q_hat = vec![0.0; ind.nq];
    let mut g = vec![0.0; ind.nv * dep.nv];
    for (jd, ji) in dep.joints.iter().zip(&ind.joints) {
        assert_eq!(jd.name, ji.name);
        if jd.nq() == 7 {
            q_hat[ji.idx_q..ji.idx_q + 7].copy_from_slice(&q[jd.idx_q..jd.idx_q + 7]);
        } else {
            q_hat[ji.idx_q] = jd.coordinate(q);
        }
        for d in 0..jd.nv() {
            g[(ji.idx_v + d) * dep.nv + jd.idx_v + d] = jd.factor();
        }
    }
    (q_hat, g)
}

fn mul(a: &[f64], rows: usize, cols: usize, x: &[f64]) -> Vec<f64> {
    (0..rows)
        .map(|r| (0..cols).map(|c| a[r * cols + c] * x[c]).sum())
        .collect()
}

/// `Gᵀ x`.
fn project(g: &[f64], rows: usize, cols: usize, x: &[f64]) -> Vec<f64> {
    (0..cols)
        .map(|c| (0..rows).map(|r| g[r * cols + c] * x[r]).sum())
        .collect()
}

fn close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol * scale, "{what}[{i}]: {x} against {y}");
    }
}

#[test]
fn dependent_mimic_dynamics_are_the_projection_of_the_independent_ones() {
    let (dep, ind) = models();
    assert_eq!((dep.nq, dep.nv, ind.nv), (7 + 4, 6 + 4, 6 + 7));
    assert!(dep.warnings.is_empty(), "{:?}", dep.warnings);
    let (mut dd, mut di) = (Data::new(&dep), Data::new(&ind));
    let mut seed = 17u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (n, nh) = (dep.nv, ind.nv);
    for _ in 0..20 {
        let mut q = sturdy_model::random_configuration(&dep, &mut || 0.5 * (uniform() + 1.0));
        q[0] = uniform();
        let v: Vec<f64> = (0..n).map(|_| uniform()).collect();
        let a: Vec<f64> = (0..n).map(|_| uniform()).collect();
        let (q_hat, g) = expansion(&dep, &ind, &q);
        let (v_hat, a_hat) = (mul(&g, nh, n, &v), mul(&g, nh, n, &a));
        // RNEA.
        let tau = rnea(&dep, &mut dd, &q, &v, &a).to_vec();
        let tau_hat = rnea(&ind, &mut di, &q_hat, &v_hat, &a_hat).to_vec();
        close(&tau, &project(&g, nh, n, &tau_hat), 1e-12, "τ");
        // CRBA: M = Gᵀ M̂ G, column by column.
        let m = crba(&dep, &mut dd, &q).to_vec();
        let m_hat = crba(&ind, &mut di, &q_hat).to_vec();
        for c in 0..n {
            let gc: Vec<f64> = (0..nh).map(|r| g[r * n + c]).collect();
            let col = project(&g, nh, n, &mul(&m_hat, nh, nh, &gc));
            let mine: Vec<f64> = (0..n).map(|r| m[r * n + c]).collect();
            close(&mine, &col, 1e-12, "M");
        }
        // ABA inverts RNEA.
        let acc = aba(&dep, &mut dd, &q, &v, &tau).to_vec();
        close(&acc, &a, 1e-9, "ABA");
        // The CoM and its Jacobian, a frame Jacobian.
        close(
            &center_of_mass(&dep, &mut dd, &q).0,
            &center_of_mass(&ind, &mut di, &q_hat).0,
            1e-14,
            "CoM",
        );
        let (mut jc, mut jc_hat) = (vec![0.0; 3 * n], vec![0.0; 3 * nh]);
        com_jacobian(&dep, &mut dd, &q, &mut jc);
        com_jacobian(&ind, &mut di, &q_hat, &mut jc_hat);
        let frame = dep.frame_index("f3").unwrap();
        let (mut jf, mut jf_hat) = (vec![0.0; 6 * n], vec![0.0; 6 * nh]);
        forward_kinematics(&dep, &mut dd, &q);
        frame_jacobian(&dep, &mut dd, frame, &mut jf);
        forward_kinematics(&ind, &mut di, &q_hat);
        frame_jacobian(&ind, &mut di, ind.frame_index("f3").unwrap(), &mut jf_hat);
        for (mine, hat, rows) in [(&jc, &jc_hat, 3), (&jf, &jf_hat, 6)] {
            for r in 0..rows {
                let row_hat = &hat[r * nh..(r + 1) * nh];
                let projected = project(&g, nh, n, row_hat);
                close(&mine[r * n..(r + 1) * n], &projected, 1e-12, "J");
            }
        }
    }
}

#[test]
fn a_follower_has_no_coordinate_limit_or_torque_of_its_own() {
    let (dep, _) = models();
    let names = dep.configuration_names();
    assert!(
        !names.iter().any(|n| n == "right" || n == "f2" || n == "f3"),
        "{names:?}"
    );
    let f3 = &dep.joints[dep.joint_index("f3").unwrap()];
    let follows = f3.follows.expect("f3 follows");
    // f3 follows f2 follows f1: q_f3 = 1.5 (0.7 q_f1 + 0.1) − 0.2.
    assert_eq!(dep.joints[follows.joint].name, "f1");
    assert!((follows.multiplier - 1.05).abs() < 1e-15 && (follows.offset - (-0.05)).abs() < 1e-15);
    assert!(!f3.actuated);
    assert_eq!(dep.actuated_dofs().len(), 4);
}
