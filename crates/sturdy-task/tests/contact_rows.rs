//! Which contact rows the transcription states for the standing task. The final knot's
//! position rows of points in stance throughout (heights at the last knot, holds over the last
//! interval) follow, nearly, from the other rows only when the task is at rest at both ends
//! under the trapezoidal scheme (docs/tasks.md); they are left out then, and only then. That
//! the dropped rows still come out zero to well within 1e-6 m is checked on the solved task by
//! the f64 verifier (tests/tasks.rs checks every stance point at every knot).

/// The standing task with the thesis's position rows (`contact_rows: Position`) and scheme
/// (trapezoidal), edited.
fn standing(edit: impl Fn(&mut sturdy_task::Task)) -> sturdy_task::ResolvedTask {
    stabilized(|t| {
        t.contact_rows = Some(sturdy_task::schema::ContactRows::Position);
        t.scheme = sturdy_task::schema::Scheme::Trapezoidal;
        edit(t);
    })
}

/// The standing task as its file has it (`Stabilized` rows by default), edited.
fn stabilized(edit: impl Fn(&mut sturdy_task::Task)) -> sturdy_task::ResolvedTask {
    let path =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/stand_shift.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut task = sturdy_task::task::parse_task(&text, &path).unwrap();
    edit(&mut task);
    sturdy_task::task::resolve(task, &path).unwrap()
}

/// Knots at which each named term is stated.
fn knots(task: &sturdy_task::ResolvedTask, term: &str) -> usize {
    let (nlp, _, _) = sturdy_task::pipeline::build(task).unwrap();
    nlp.term_stats()
        .iter()
        .filter(|t| t.name == term)
        .map(|t| t.instances)
        .sum()
}

#[test]
fn the_final_position_rows_are_left_out_only_where_the_rest_implies_them() {
    let n = 51;
    let heights = [
        "l_heel.height",
        "r_heel.height",
        "l_toe.height",
        "r_toe.height",
    ];
    let holds = ["l_heel.hold_x", "r_heel.hold_x"];
    let stand = standing(|_| {});
    assert_eq!(stand.times.len(), n);
    for term in heights {
        assert_eq!(knots(&stand, term), n - 1, "{term}");
    }
    for term in holds {
        assert_eq!(knots(&stand, term), n - 2, "{term}");
    }
    // Not at rest at one of the ends, or another scheme: the implication fails, all rows stay.
    let moving = standing(|t| t.final_.at_rest = false);
    let started = standing(|t| t.initial.at_rest = false);
    let second_order = standing(|t| t.scheme = sturdy_task::schema::Scheme::SecondOrderTrapezoidal);
    for task in [&moving, &started, &second_order] {
        for term in heights {
            assert_eq!(knots(task, term), n, "{term}");
        }
        for term in holds {
            assert_eq!(knots(task, term), n - 1, "{term}");
        }
    }
}

/// A re-plan states every final row but the exactly implied pitch one: after a large push the
/// near-implied ones are not (docs/tasks.md, contact rows). From the task's guess (a static
/// pose, so the first knot's pitch rate is zero and the pitch row goes).
#[test]
fn a_replan_keeps_the_final_position_rows() {
    let stand = standing(|_| {});
    let reference = sturdy_task::trajectory::initial_guess(&stand).unwrap();
    let push = sturdy_task::disturb::Push {
        knot: 25,
        force: vec![-500.0, 40.0],
        duration: sturdy_task::disturb::PushDuration::Knot,
        reaction: Default::default(),
    };
    let replan = sturdy_task::disturb::replan_task(
        &stand,
        &reference,
        &push,
        sturdy_task::disturb::Strategy::NonRobust,
    )
    .unwrap();
    let n = replan.times.len();
    assert_eq!(n, 26);
    for term in ["l_heel.height", "r_heel.height"] {
        assert_eq!(knots(&replan, term), n, "{term}");
    }
    // The second height of each foot: implied exactly at the final knot by the pitch.
    for term in ["l_toe.height", "r_toe.height"] {
        assert_eq!(knots(&replan, term), n - 1, "{term}");
    }
    for term in ["l_heel.hold_x", "r_heel.hold_x"] {
        assert_eq!(knots(&replan, term), n - 1, "{term}");
    }
}

/// The stabilised rows keep every position row (the q defects' corrections break the
/// implication), state the stance velocities at every knot whose velocities are free (not the
/// two at rest), and correct the q defect of every interval.
#[test]
fn the_stabilized_rows_keep_every_position_row_and_hold_the_velocities() {
    let stand = stabilized(|_| {});
    let n = stand.times.len();
    for term in [
        "l_heel.height",
        "r_heel.height",
        "l_toe.height",
        "r_toe.height",
    ] {
        assert_eq!(knots(&stand, term), n, "{term}");
    }
    for term in ["l_heel.hold_x", "r_heel.hold_x"] {
        assert_eq!(knots(&stand, term), n - 1, "{term}");
    }
    let (nlp, blocks, _) = sturdy_task::pipeline::build(&stand).unwrap();
    let velocity: usize = nlp
        .term_stats()
        .iter()
        .filter(|t| t.name.starts_with("stance_velocity["))
        .map(|t| t.instances)
        .sum();
    assert_eq!(velocity, n - 2);
    let corrected: usize = nlp
        .term_stats()
        .iter()
        .filter(|t| t.name.starts_with("q_defect["))
        .map(|t| t.instances)
        .sum();
    assert_eq!(corrected, n - 1);
    // Both feet flat: heel x, heel z and toe z of each, six components.
    let mu = blocks.correction.expect("a correction block");
    assert_eq!(nlp.layout().size(mu), 6);
}
