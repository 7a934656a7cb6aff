//! Which contact rows the transcription states for the standing task. The second point's
//! height at the final knot follows from the other rows only when the task is at rest at both
//! ends under the trapezoidal scheme (docs/tasks.md); it is left out then, and only then. That
//! the dropped heights still come out zero is checked on the solved task by the f64 verifier
//! (tests/tasks.rs checks every stance point at every knot).

fn standing(edit: impl Fn(&mut sturdy_task::Task)) -> sturdy_task::ResolvedTask {
    let path =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/stand_shift.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut task = sturdy_task::parse_task(&text, &path).unwrap();
    edit(&mut task);
    sturdy_task::resolve(task, &path).unwrap()
}

/// Knots at which each named term is stated.
fn knots(task: &sturdy_task::ResolvedTask, term: &str) -> usize {
    let (nlp, _, _) = sturdy_task::build(task).unwrap();
    nlp.term_stats()
        .iter()
        .filter(|t| t.name == term)
        .map(|t| t.instances)
        .sum()
}

#[test]
fn the_final_toe_heights_are_left_out_only_where_the_rest_implies_them() {
    let n = 51;
    let stand = standing(|_| {});
    assert_eq!(stand.times.len(), n);
    for heel in ["l_heel.height", "r_heel.height"] {
        assert_eq!(knots(&stand, heel), n, "{heel}");
    }
    for toe in ["l_toe.height", "r_toe.height"] {
        assert_eq!(knots(&stand, toe), n - 1, "{toe}");
    }
    // Not at rest at the end, or another scheme: the implication fails, all rows stay.
    let moving = standing(|t| t.final_.at_rest = false);
    let second_order = standing(|t| t.scheme = sturdy_task::Scheme::SecondOrderTrapezoidal);
    for task in [&moving, &second_order] {
        for toe in ["l_toe.height", "r_toe.height"] {
            assert_eq!(knots(task, toe), n, "{toe}");
        }
    }
}
