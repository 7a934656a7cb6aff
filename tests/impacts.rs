//! Plastic impacts at touch-downs (`touch_down`, docs/equations.md Eq I): the solved impacts
//! obey the impact law by an oracle of their own (CRBA's mass matrix and finite-difference
//! Jacobians, where the checker uses RNEA and frame Jacobians), lose the kinetic energy
//! Carnot's theorem says they lose, and bad impact specifications are refused by place.

use std::path::{Path, PathBuf};
use sturdy_contact::contact_positions;
use sturdy_dynamics::{crba, Data};
use sturdy_nlp::Status;
use sturdy_task::task::{parse_task, resolve};
use sturdy_task::verify::LIMITS;
use sturdy_task::{load_task, solve_task, verify, ResolvedTask, Trajectory};

fn tasks_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks")
}

/// A shipped task file with `edit` applied to its text, resolved.
fn edited(name: &str, edit: impl Fn(String) -> String) -> Result<ResolvedTask, String> {
    let path = tasks_dir().join(format!("{name}.ron"));
    let text = edit(std::fs::read_to_string(&path).unwrap());
    let task = parse_task(&text, &path).map_err(|e| e.to_string())?;
    resolve(task, &path).map_err(|e| e.to_string())
}

fn column<'a>(tr: &'a Trajectory, name: &str) -> &'a [f64] {
    tr.columns
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, c)| &c[..])
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// `vᵀ M v`.
fn quadratic(m: &[f64], v: &[f64]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| v[i] * (0..n).map(|j| m[i * n + j] * v[j]).sum::<f64>())
        .sum()
}

/// Contact `c`'s world point Jacobian at `q` by central differences (a planar robot: q and v
/// alike), column by column.
fn jacobian_fd(task: &ResolvedTask, q: &[f64], c: usize) -> Vec<[f64; 3]> {
    let mut data = Data::<f64>::new(&task.model);
    let eps = 1e-6;
    (0..q.len())
        .map(|j| {
            let mut at = |d: f64| {
                let mut x = q.to_vec();
                x[j] += d;
                contact_positions(&task.model, &mut data, &task.contacts[c..=c], &x)[0]
            };
            let (p, m) = (at(eps), at(-eps));
            [
                (p.x() - m.x()) / (2.0 * eps),
                (p.y() - m.y()) / (2.0 * eps),
                (p.z() - m.z()) / (2.0 * eps),
            ]
        })
        .collect()
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn the_impacts_of_a_periodic_step_obey_the_impact_law_and_lose_carnots_energy() {
    let task = load_task(tasks_dir().join("walk_step_impact.ron")).unwrap();
    let out = solve_task(&task).unwrap();
    assert_eq!(out.status, Status::Optimal);
    let tr = &out.trajectory;
    assert_eq!(verify(&task, tr).failures(&LIMITS), vec![]);
    // The right heel strikes, then the right toe: two impacts.
    let knots: Vec<usize> = task.impacts.iter().map(|i| i.knot).collect();
    assert_eq!(knots.len(), 2, "{:?}", task.impacts);
    let nv = task.model.nv;
    let mut data = Data::<f64>::new(&task.model);
    for impact in &task.impacts {
        let k = impact.knot;
        let v_minus: Vec<f64> = task
            .v_names
            .iter()
            .map(|n| column(tr, &format!("v_minus.{n}"))[k])
            .collect();
        let dv: Vec<f64> = (0..nv).map(|i| tr.v[k][i] - v_minus[i]).collect();
        let m = crba(&task.model, &mut data, &tr.q[k]).to_vec();
        // M Δv = Σ Jᵀ Λ over the points in stance at the knot.
        let mut residual: Vec<f64> = (0..nv)
            .map(|i| (0..nv).map(|j| m[i * nv + j] * dv[j]).sum())
            .collect();
        for (c, point) in task.contacts.iter().enumerate() {
            let axes = ["x", "z"];
            let l: Vec<f64> = axes
                .iter()
                .map(|a| column(tr, &format!("impulse.{}.{a}", point.name))[k])
                .collect();
            if !task.schedule.in_stance(c, k) {
                assert!(l.iter().all(|x| *x == 0.0), "{} in swing", point.name);
                continue;
            }
            let j = jacobian_fd(&task, &tr.q[k], c);
            for (col, r) in residual.iter_mut().enumerate() {
                *r -= j[col][0] * l[0] + j[col][2] * l[1];
            }
            if impact.landing.contains(&c) {
                // A landing point strikes: pushed up by the ground, arriving downwards.
                let approach: f64 = (0..nv).map(|col| j[col][2] * v_minus[col]).sum();
                assert!(
                    l[1] > 0.0 && approach < 0.0,
                    "{}: Λ_z {} v_z {approach}",
                    point.name,
                    l[1]
                );
            }
        }
        let worst = residual.iter().fold(0.0f64, |w, x| w.max(x.abs()));
        assert!(worst < 1e-6, "knot {k}: |M Δv − Σ Jᵀ Λ| = {worst:e}");
        // Carnot: with J v⁺ = 0 at every stance point, T⁻ − T⁺ = ½ Δvᵀ M Δv > 0.
        let (before, after) = (0.5 * quadratic(&m, &v_minus), 0.5 * quadratic(&m, &tr.v[k]));
        let lost = 0.5 * quadratic(&m, &dv);
        assert!(lost > 1e-3, "knot {k}: {lost} J");
        assert!(
            ((before - after) - lost).abs() < 1e-6 * before,
            "knot {k}: {before} − {after} against {lost}"
        );
    }
    // With no impulse and v⁻ = v⁺ the continuous landing is a point of this NLP, at the same
    // cost: the impacts' optimum costs no more (0.304 against walk_step_periodic's 0.345).
    let plain = load_task(tasks_dir().join("walk_step_periodic.ron")).unwrap();
    let plain = solve_task(&plain).unwrap();
    assert!(out.stages[0].objective <= plain.stages[0].objective);
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn one_listed_impact_is_the_only_velocity_jump_and_a_replan_keeps_it() {
    let task = edited("walk_step_impact", |t| {
        t.replace(
            "touch_down: Impact,",
            r#"touch_down: ImpactAt([(contact: "r_heel", at: Time(0.34))]),"#,
        )
    })
    .unwrap();
    assert_eq!(task.impacts.len(), 1);
    let k = task.impacts[0].knot;
    let out = solve_task(&task).unwrap();
    assert_eq!(out.status, Status::Optimal);
    let tr = &out.trajectory;
    assert_eq!(verify(&task, tr).failures(&LIMITS), vec![]);
    let jump = |knot: usize| -> f64 {
        (0..task.model.nv)
            .map(|i| {
                (tr.v[knot][i] - column(tr, &format!("v_minus.{}", task.v_names[i]))[knot]).abs()
            })
            .fold(0.0, f64::max)
    };
    assert!(
        jump(k) > 1e-2,
        "the heel strike changes the velocity: {}",
        jump(k)
    );
    // v⁻ is fixed to 0 at the other knots: no jump but at k.
    for knot in (1..tr.t.len()).filter(|&j| j != k) {
        assert!(column(tr, &format!("v_minus.{}", task.v_names[0]))[knot] == 0.0);
    }
    // A push before the impact: the re-plan keeps the impact, renumbered, and passes the check.
    let push = sturdy_task::disturb::Push {
        knot: 5,
        force: vec![40.0, 0.0],
        duration: sturdy_task::disturb::PushDuration::Knot,
        reaction: Default::default(),
    };
    let replanned =
        sturdy_task::disturb::reject(&task, tr, &push, sturdy_task::disturb::Strategy::NonRobust)
            .unwrap();
    assert!(
        replanned.rejection.rejected(),
        "{:?}",
        replanned.rejection.stage.status
    );
    assert_eq!(replanned.task.impacts[0].knot, k - 5);
    let check = verify(&replanned.task, &replanned.outcome.trajectory);
    assert!(check.impact < 1e-6 && check.defect < 1e-6, "{check:?}");
}

/// The error of `edit` applied to walk_step_impact.
fn refused(edit: impl Fn(String) -> String) -> String {
    match edited("walk_step_impact", edit) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

fn impact_at(contact: &str, at: &str) -> impl Fn(String) -> String {
    let spec = format!(r#"touch_down: ImpactAt([(contact: "{contact}", at: {at})]),"#);
    move |t: String| t.replace("touch_down: Impact,", &spec)
}

#[test]
fn an_impact_on_a_point_not_touching_down_is_refused_with_its_place() {
    // The left heel is in swing at 0.3 s.
    let e = refused(impact_at("l_heel", "Time(0.3)"));
    assert!(
        e.contains("touch_down.ImpactAt[0].at") && e.contains("l_heel is in swing at knot 15"),
        "{e}"
    );
    // The left toe has been down since the start.
    let e = refused(impact_at("l_toe", "Knot(5)"));
    assert!(
        e.contains("in stance at knot 4 already") && e.contains("touches down at no knot"),
        "{e}"
    );
    let e = refused(impact_at("r_heel", "Knot(0)"));
    assert!(
        e.contains("the first knot has no velocity before it"),
        "{e}"
    );
    let e = refused(impact_at("r_heel", "All"));
    assert!(e.contains("one knot, Knot(k), Time(t) or End"), "{e}");
    let e = refused(impact_at("r_hell", "Knot(17)"));
    assert!(e.contains("r_hell") && e.contains("r_heel"), "{e}");
    let e = refused(impact_at("r_heel", "Knot(99)"));
    assert!(e.contains("Knot(99): the task has knots 0 to 21"), "{e}");
}

#[test]
fn impacts_need_a_touch_down_and_a_scheme_without_midpoints() {
    let e = refused(|t| {
        t.replace(
            "name: \"walk_step_impact\",",
            "name: \"walk_step_impact\", scheme: HermiteSimpson,",
        )
    });
    assert!(
        e.contains("touch_down") && e.contains("HermiteSimpson"),
        "{e}"
    );
    let stand = tasks_dir().join("stand_shift.ron");
    let text = std::fs::read_to_string(&stand)
        .unwrap()
        .replace("Task(\n", "Task(\n    touch_down: Impact,\n");
    let e = match parse_task(&text, Path::new(&stand)).map(|t| resolve(t, &stand)) {
        Ok(Err(e)) => e.to_string(),
        other => panic!("{:?}", other.map(|r| r.is_ok())),
    };
    assert!(
        e.contains("touch_down") && e.contains("no touch-down"),
        "{e}"
    );
}
