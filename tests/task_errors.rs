//! Bad input through the `sturdy` command: each error names the file and the place, with the
//! closest valid names for a typo; a solve that fails still writes its last iterate with its
//! status and exits non-zero; earlier results are never half-overwritten.

use std::path::{Path, PathBuf};
use std::process::Command;

fn sturdy(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sturdy"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn tasks_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks")
}

/// A scratch folder for one test (under target/, removed first).
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The standing task with `edit` applied, written next to a copy of the robot so that the
/// relative URDF path still resolves.
fn edited_task(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(tasks_dir().join("stand_shift.ron")).unwrap();
    let robots = dir.join("robots");
    std::fs::create_dir_all(&robots).unwrap();
    std::fs::copy(
        tasks_dir().join("../robots/planar_biped.urdf"),
        robots.join("planar_biped.urdf"),
    )
    .unwrap();
    let tasks = dir.join("tasks");
    std::fs::create_dir_all(&tasks).unwrap();
    let path = tasks.join("task.ron");
    let edited = edit(text.clone());
    assert_ne!(
        edited, text,
        "the edit found nothing to change in stand_shift.ron"
    );
    std::fs::write(&path, edited).unwrap();
    path
}

#[test]
fn a_ron_syntax_error_reports_file_line_and_column() {
    let dir = scratch("syntax");
    // Drop the comma after `knots: 51`.
    let path = edited_task(&dir, |t| t.replace("knots: 51,", "knots: 51"));
    let line = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .position(|l| l.contains("schedule:"))
        .unwrap()
        + 1;
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    let expected = format!("{}:{line}:", path.display());
    assert!(err.contains(&expected), "wanted {expected} in: {err}");
    assert!(err.to_lowercase().contains("expected"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
}

#[test]
fn an_unknown_field_is_named_with_the_valid_ones() {
    let dir = scratch("field");
    let path = edited_task(&dir, |t| t.replace("knots: 51,", "knotz: 51,"));
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(err.contains("knotz") && err.contains("knots"), "{err}");
    assert!(err.contains(&path.display().to_string()), "{err}");
}

#[test]
fn an_unknown_joint_is_reported_with_the_closest_names() {
    let dir = scratch("joint");
    let path = edited_task(&dir, |t| {
        t.replace("Relative(0.06)", "Relative(0.06), \"l_kne\": Value(0.2)")
    });
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("final.joints") && err.contains("\"l_kne\""),
        "{err}"
    );
    assert!(err.contains("closest: l_knee"), "{err}");
}

#[test]
fn an_unknown_frame_is_reported_with_the_closest_names() {
    let dir = scratch("frame");
    let path = edited_task(&dir, |t| t.replace("frame: \"l_toe\"", "frame: \"l_too\""));
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("contacts[1].frame") && err.contains("closest: l_toe"),
        "{err}"
    );
}

#[test]
fn a_missing_urdf_names_the_task_and_the_robot_file() {
    let dir = scratch("urdf");
    let path = edited_task(&dir, |t| {
        t.replace("planar_biped.urdf", "no_such_robot.urdf")
    });
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("task.ron") && err.contains("no_such_robot.urdf"),
        "{err}"
    );
}

#[test]
fn a_failed_solve_writes_its_last_iterate_and_exits_non_zero() {
    let dir = scratch("failed");
    let path = edited_task(&dir, |t| {
        t.replace(
            "solver: (mu_strategy: Adaptive",
            "solver: (max_iter: 3, mu_strategy: Adaptive",
        )
    });
    let out = dir.join("out");
    let (code, stdout, err) = sturdy(&[
        "solve",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(code, Some(2), "{stdout}{err}");
    assert!(stdout.contains("MaxIterations"), "{stdout}");
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(result["status"], "MaxIterations");
    assert_eq!(result["stages"][0]["iterations"], 3);
    // The last iterate is there, named.
    assert_eq!(
        result["trajectory"]["q"]["base_x"]
            .as_array()
            .unwrap()
            .len(),
        51
    );
    assert!(std::fs::read_to_string(out.join("trajectory.csv"))
        .unwrap()
        .starts_with("t,q.base_x,"));
}

#[test]
fn earlier_results_are_never_half_overwritten() {
    let dir = scratch("atomic");
    std::fs::write(dir.join("result.json"), "old result").unwrap();
    std::fs::write(dir.join("trajectory.csv"), "old csv").unwrap();
    // The second file cannot be written (a folder is in its way): nothing may change.
    std::fs::create_dir_all(dir.join("plots.svg")).unwrap();
    let files = vec![
        ("result.json".to_string(), b"new result".to_vec()),
        ("plots.svg/inner".to_string(), b"x".to_vec()),
        ("trajectory.csv".to_string(), b"new csv".to_vec()),
    ];
    assert!(sturdy_task::write_files(&dir, &files).is_err());
    assert_eq!(
        std::fs::read_to_string(dir.join("result.json")).unwrap(),
        "old result"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("trajectory.csv")).unwrap(),
        "old csv"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    // A complete write replaces both.
    let files = vec![
        ("result.json".to_string(), b"new result".to_vec()),
        ("trajectory.csv".to_string(), b"new csv".to_vec()),
    ];
    sturdy_task::write_files(&dir, &files).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("result.json")).unwrap(),
        "new result"
    );
}

#[test]
fn an_infeasible_task_ends_locally_infeasible_and_still_writes_its_result() {
    let dir = scratch("infeasible");
    // Torque limits of 1 N m at the hips and knees (0.75 N m at the ankles): the robot cannot
    // hold itself up, let alone shift its upper body.
    let path = edited_task(&dir, |t| {
        t.replace(
            "    schedule: Always,",
            "    schedule: Always,\n    bounds: (torque_scale: 0.005),",
        )
    });
    let out = dir.join("out");
    let (code, stdout, err) = sturdy(&[
        "solve",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(code, Some(2), "{stdout}{err}");
    assert!(stdout.contains("LocallyInfeasible"), "{stdout}");
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(result["status"], "LocallyInfeasible");
    assert!(
        result["stages"][0]["constraint_violation"]
            .as_f64()
            .unwrap()
            > 1e-4
    );
    // The torque limits held in the last iterate: it is the constraints that could not be met.
    let u = result["trajectory"]["u"]["l_knee"].as_array().unwrap();
    assert!(u.iter().all(|x| x.as_f64().unwrap().abs() <= 1.0 + 1e-6));
}

#[test]
fn sweep_and_disturb_reject_bad_arguments_before_solving() {
    let stand = tasks_dir().join("stand_shift.ron");
    let stand = stand.to_str().unwrap();
    let (code, _, err) = sturdy(&["disturb", stand, "--knot", "999"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("--knot 999") && err.contains("knots 0 to 50"),
        "{err}"
    );
    let (code, _, err) = sturdy(&["disturb", stand, "--knot", "3", "--duration", "forever"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("--duration forever") && err.contains("\"held\""),
        "{err}"
    );
    let (code, _, err) = sturdy(&["disturb", stand, "--knot", "3", "--strategy", "brave"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("--strategy brave"), "{err}");
    let cartpole = tasks_dir().join("cartpole_swingup.ron");
    let (code, _, err) = sturdy(&["sweep", cartpole.to_str().unwrap(), "--weights", "0,1"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("needs contacts"), "{err}");
}

/// `sturdy check` on the standing task with `robustness` set to `options`: its error output.
fn robustness_error(name: &str, options: &str) -> String {
    let dir = scratch(name);
    let path = edited_task(&dir, |t| {
        t.replace(
            "    solver: (",
            &format!("    robustness: {options},\n    solver: ("),
        )
    });
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    err
}

#[test]
fn a_typo_in_the_robustness_options_names_the_field() {
    let err = robustness_error("robustness_typo", "(wieght: 1.0)");
    assert!(err.contains("wieght") && err.contains("weight"), "{err}");
}

#[test]
fn robustness_options_out_of_their_domain_are_errors() {
    let err = robustness_error("robustness_domain", "(smoothing: 0.0)");
    assert!(
        err.contains("robustness.smoothing") && err.contains("positive"),
        "{err}"
    );
}

/// `sturdy check` on the standing task with `from` replaced by `to`: its exit code and error.
fn check_edited(name: &str, from: &str, to: &str) -> (Option<i32>, String) {
    let dir = scratch(name);
    let path = edited_task(&dir, |t| t.replacen(from, to, 1));
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert!(err.contains(&path.display().to_string()), "{err}");
    (code, err)
}

#[test]
fn bad_values_are_errors_that_name_their_place() {
    for (name, from, to, place) in [
        (
            "nan_cost",
            "torque: 1.0",
            "torque: NaN",
            "costs.torque: NaN",
        ),
        (
            "negative_cost",
            "force: 0.1",
            "force: -0.1",
            "costs.force: -0.1",
        ),
        (
            "nan_guess",
            "\"base_z\": 0.944",
            "\"base_z\": NaN",
            "guess.Poses[0].joints.base_z: NaN",
        ),
        (
            "nan_relative",
            "Relative(0.06)",
            "Relative(NaN)",
            "final.joints.base_x: Relative(NaN)",
        ),
        (
            "inf_value",
            "Value(0.0)",
            "Value(inf)",
            "initial.joints.base_x: Value(inf)",
        ),
        (
            "nan_range",
            "Value(0.0)",
            "Range(NaN, 0.1)",
            "initial.joints.base_x: Range(NaN, 0.1)",
        ),
        (
            "mu_init",
            "mu_init: 1.0",
            "mu_init: 0.0",
            "solver.mu_init: 0 must be a positive number",
        ),
        (
            "pivtol",
            "mu_init: 1.0,",
            "mu_init: 1.0, pivtol: NaN,",
            "solver.pivtol: NaN",
        ),
        (
            "knots",
            "knots: 51",
            "knots: 100000000000",
            "knots: 100000000000 knots: at most",
        ),
        (
            "twice",
            "\"base_x\": Value(0.0)",
            "\"base_x\": Value(0.0), \"base_x\": Value(0.5)",
            "\"base_x\" appears twice",
        ),
        (
            "world",
            "frame: \"l_toe\"",
            "frame: \"world\"",
            "contacts[1].frame: \"world\" is fixed to the world",
        ),
        (
            "outside_limits",
            "\"base_x\": Value(0.0)",
            "\"base_x\": Value(0.0), \"l_knee\": Value(-1.0)",
            "initial.joints.l_knee: Value(-1) lies outside the coordinate's limits [-0.0873, 2.4435]",
        ),
        (
            "stance",
            "schedule: Always",
            "schedule: Explicit({\"l_heel\": [(start: 0.0, end: NaN)]})",
            "schedule.\"l_heel\"[0]: stance from 0 s to NaN s",
        ),
        (
            "offset",
            "frame: \"l_toe\"",
            "frame: \"l_toe\", offset: (0.0, NaN, 0.0)",
            "contacts[1].offset",
        ),
    ] {
        let (code, err) = check_edited(name, from, to);
        assert_eq!(code, Some(1), "{name}: {err}");
        assert!(err.contains(place), "{name}: wanted {place} in: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: one line: {err}");
    }
}

#[test]
fn a_guess_pose_outside_the_task_is_a_warning_not_an_error() {
    let (code, err) = check_edited("late_pose", "(time: 1.0,", "(time: 5.0,");
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("guess.Poses[1].time: 5 s lies outside the task's 0-1 s"),
        "{err}"
    );
}

#[test]
fn an_output_path_that_is_a_file_is_an_error_before_the_solve() {
    let dir = scratch("out_is_a_file");
    let file = dir.join("taken");
    std::fs::write(&file, "not a folder").unwrap();
    let task = tasks_dir().join("cartpole_swingup.ron");
    let (code, out, err) = sturdy(&[
        "solve",
        task.to_str().unwrap(),
        "--no-plots",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("taken: not a folder"), "{err}");
    assert!(!out.contains("iterations"), "solved first: {out}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}

/// Ctrl-C (SIGINT) during a solve: the solve ends at its next iteration, its last iterate is
/// written with the status `UserStop`, and the exit code is 130, as for a run ended by Ctrl-C.
#[cfg(unix)]
#[test]
fn ctrl_c_ends_the_solve_and_still_writes_its_last_iterate() {
    interrupt_a_solve("INT");
}

/// SIGTERM (a cluster's time limit, `kill`) is handled as Ctrl-C.
#[cfg(unix)]
#[test]
fn sigterm_ends_the_solve_as_ctrl_c_does() {
    interrupt_a_solve("TERM");
}

#[cfg(unix)]
fn interrupt_a_solve(signal: &str) {
    let dir = scratch(&format!("interrupted-{signal}"));
    // A tolerance no solve reaches and no acceptable stop: only the interrupt ends it.
    let path = edited_task(&dir, |t| {
        t.replace(
            "mu_init: 1.0,",
            "mu_init: 1.0, tol: 1e-30, acceptable_iter: 0, max_iter: 1000000,",
        )
    });
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sturdy"))
        .args(["solve", path.to_str().unwrap(), "--no-plots", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    std::thread::sleep(std::time::Duration::from_millis(400));
    let killed = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            panic!("the solve did not stop within 60 s of SIG{signal}");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    let output = child.wait_with_output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr),
    );
    assert_eq!(status.code(), Some(130), "{stdout}\n{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(stdout.contains("UserStop after"), "{stdout}");
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(result["stages"][0]["status"], "UserStop", "{result}");
}

/// `sturdy ARGS` on the standing task edited by `edit`: exit 1 (bad input) with an error that
/// contains each of `expected`, before any solve.
fn refused(dir: &str, edit: impl Fn(String) -> String, args: &[&str], expected: &[&str]) {
    let dir = scratch(dir);
    let path = edited_task(&dir, edit);
    let mut full = vec![args[0], path.to_str().unwrap()];
    full.extend(&args[1..]);
    let out = dir.join("out");
    if args[0] != "check" {
        full.extend(["--out", out.to_str().unwrap()]);
    }
    let (code, stdout, err) = sturdy(&full);
    assert_eq!(code, Some(1), "{stdout}{err}");
    for e in expected {
        assert!(err.contains(e), "{e:?} not in: {err}");
    }
    assert!(
        !err.contains("panicked") && !stdout.contains("iterations"),
        "{stdout}{err}"
    );
}

#[test]
fn numbers_that_overflow_or_are_not_numbers_are_refused_by_name() {
    let no_knee = |t: String| {
        t.replace(
            "    schedule: Always,",
            "    schedule: Always,\n    bounds: (torque: {\"l_knee\": 0.0}, torque_scale: inf),",
        )
    };
    refused(
        "torque-scale-inf",
        no_knee,
        &["solve"],
        &["task.ron", "bounds.torque_scale"],
    );
    let wrapping = |t: String| {
        t.replace(
            "    knots: 51,",
            "    knots: 51,\n    time_steps: [(duration: 0.5, intervals: 18446744073709551615), (duration: 0.5, intervals: 51)],",
        )
    };
    refused(
        "time-steps-wrap",
        wrapping,
        &["solve"],
        &["task.ron", "time_steps"],
    );
    let same = |t: String| t.replace("\"stand_shift\"", "\"../../escaped\"");
    refused(
        "name-escapes",
        same,
        &["solve"],
        &["task.ron", "name", "one folder name"],
    );
    for flag in [
        ["--magnitude", "NaN"],
        ["--magnitude", "inf"],
        ["--direction", "NaN,1"],
    ] {
        refused(
            "disturb-nan",
            |t| t.replace("knots: 51,", "knots: 51, "),
            &["disturb", "--knot", "10", flag[0], flag[1]],
            &[flag[0]],
        );
    }
}

#[test]
fn a_gait_naming_a_foot_twice_is_refused() {
    let dir = scratch("gait-twice");
    let text = std::fs::read_to_string(tasks_dir().join("walk_2m_5steps.ron")).unwrap();
    let edited = text.replace(
        r#"(heel: "l_heel", toe: "l_toe")"#,
        r#"(heel: "r_heel", toe: "r_toe")"#,
    );
    assert_ne!(edited, text);
    // Beside the copy of the robot that the standing task's edit makes.
    let path = edited_task(&dir, |t| t + " ").with_file_name("walk.ron");
    std::fs::write(&path, edited).unwrap();
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("\"r_heel\" is named twice"), "{err}");
}

/// `sturdy check TASK | head -1`: the closed pipe is not a crash.
#[cfg(unix)]
#[test]
fn a_closed_stdout_pipe_is_a_quiet_exit() {
    use std::io::BufRead;
    let mut child = Command::new(env!("CARGO_BIN_EXE_sturdy"))
        .args(["check"])
        .arg(tasks_dir().join("walk_2m_5steps.ron"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    // The reader is dropped here: the pipe is closed with most of the output unread.
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(first.starts_with("task \"walk_2m_5steps\""), "{first}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn an_output_folder_holds_one_runs_files() {
    let dir = scratch("one-run");
    let robust = edited_task(&dir, |t| {
        t.replace(
            "    guess: Poses([",
            "    robustness: (weight: 20.0, solver: (mu_strategy: Monotone, mu_init: 0.01, constr_mult_init_max: 0.0, bound_push: 1e-6, bound_frac: 1e-6)),\n    guess: Poses([",
        )
    });
    let plain = dir.join("tasks/plain.ron");
    std::fs::copy(tasks_dir().join("stand_shift.ron"), &plain).unwrap();
    let out = dir.join("out");
    let run = |task: &Path| {
        let (code, stdout, err) = sturdy(&[
            "solve",
            task.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(0), "{stdout}{err}");
    };
    run(&robust);
    assert!(out.join("suf.svg").exists());
    run(&plain);
    assert!(
        !out.join("suf.svg").exists(),
        "the robust run's plot is left"
    );
    let manifest = std::fs::read_to_string(out.join(".sturdy-files")).unwrap();
    let mut listed: Vec<&str> = manifest.lines().collect();
    let mut present: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".sturdy-files")
        .collect();
    listed.sort();
    present.sort();
    assert_eq!(listed, present);
}

#[cfg(unix)]
#[test]
fn outputs_that_cannot_be_written_are_found_before_the_solve() {
    let dir = scratch("unwritable");
    let path = edited_task(&dir, |t| t.replace("knots: 51,", "knots: 51, "));
    // A folder where trajectory.csv goes.
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("trajectory.csv")).unwrap();
    let (code, stdout, err) = sturdy(&[
        "solve",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("trajectory.csv exists and is not a regular file"),
        "{err}"
    );
    assert!(
        !stdout.contains("iterations") && !out.join("result.json").exists(),
        "{stdout}"
    );
    // A FIFO as the exported NLP: refused, left a FIFO.
    let fifo = dir.join("nlp.fifo");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let (code, _, err) = sturdy(&[
            "check",
            path.to_str().unwrap(),
            "--export",
            fifo.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(1), "{err}");
        assert!(err.contains("not a regular file"), "{err}");
        assert!(!std::fs::symlink_metadata(&fifo).unwrap().is_file());
    }
    // A folder without write permission (not for root, whom permissions do not stop).
    let locked = dir.join("locked");
    std::fs::create_dir_all(&locked).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o500)).unwrap();
    if std::fs::write(locked.join("probe"), "x").is_err() {
        let (code, stdout, err) = sturdy(&[
            "solve",
            path.to_str().unwrap(),
            "--out",
            locked.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(1), "{err}");
        assert!(!stdout.contains("iterations"), "solved first: {stdout}");
    }
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o700)).unwrap();
}

#[test]
fn hermite_simpson_on_a_quaternion_base_is_refused_by_name() {
    let dir = scratch("hs-free-flyer");
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    std::fs::create_dir_all(dir.join("tasks")).unwrap();
    std::fs::copy(
        tasks_dir().join("../robots/biped3d.urdf"),
        dir.join("robots/biped3d.urdf"),
    )
    .unwrap();
    let text = std::fs::read_to_string(tasks_dir().join("biped3d_weight_shift.ron")).unwrap();
    let path = dir.join("tasks/hs.ron");
    std::fs::write(
        &path,
        text.replace(
            "    knots: 41,",
            "    knots: 41,\n    scheme: HermiteSimpson,",
        ),
    )
    .unwrap();
    let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("hs.ron") && err.contains("scheme") && err.contains("free-flyer"),
        "{err}"
    );
}

#[test]
fn a_device_or_a_folder_as_the_task_is_refused_without_reading_it_whole() {
    let dir = scratch("task-device");
    let mut paths = vec![dir.clone()];
    if Path::new("/dev/zero").exists() {
        paths.push(PathBuf::from("/dev/zero"));
    }
    for path in paths {
        let (code, _, err) = sturdy(&["check", path.to_str().unwrap()]);
        assert_eq!(code, Some(1), "{err}");
        assert!(
            err.contains("a folder") || err.contains("larger than 16 MiB"),
            "{err}"
        );
    }
}

#[test]
fn bad_task_space_terms_are_refused_by_place() {
    let term = |t: &str| {
        let t = t.to_string();
        move |text: String| text.replace("    guess:", &format!("    points: [{t}],\n    guess:"))
    };
    for (entry, expected) in [
        (
            r#"(point: Frame("upper_bdy"), quantity: Tilt, at: All, condition: Range(0.0, 0.1))"#,
            "upper_body",
        ),
        (
            r#"(point: Com, quantity: Tilt, at: All, condition: Range(0.0, 0.1))"#,
            "points[0].quantity",
        ),
        (
            r#"(point: Com, quantity: Position, at: End, condition: Value(0.0))"#,
            "points[0].axis",
        ),
        (
            r#"(point: Frame("l_toe"), quantity: Tilt, axis: Z, at: End, condition: Value(0.0))"#,
            "a tilt has no axis",
        ),
        (
            r#"(point: Com, quantity: Position, axis: X, at: Start, condition: Relative(0.1))"#,
            "cannot hold there",
        ),
        (
            r#"(point: Com, quantity: Position, axis: X, at: Time(7.0), condition: Value(0.0))"#,
            "points[0].at",
        ),
        (
            r#"(point: Com, quantity: Position, axis: X, at: Between(0.505, 0.515), condition: Value(0.0))"#,
            "holds no knot",
        ),
        (
            r#"(point: Com, quantity: Position, axis: X, at: End)"#,
            "a condition, a cost or both",
        ),
        (
            r#"(point: Frame("upper_body"), quantity: Tilt, at: All, condition: Range(0.0, 4.0))"#,
            "[0, π]",
        ),
        (
            r#"(point: Com, quantity: Velocity, axis: Z, at: All, cost: (target: 0.0, weight: -1.0))"#,
            "points[0].cost",
        ),
    ] {
        refused(
            "bad-points",
            term(entry),
            &["check"],
            &["task.ron", expected],
        );
    }
}

#[test]
fn bad_periodicity_is_refused_by_place() {
    let with = |p: &str| {
        let p = p.to_string();
        move |text: String| text.replace("    guess:", &format!("    periodic: {p},\n    guess:"))
    };
    for (entry, expected) in [
        (r#"(swap: Pairs([("l_hipp", "r_hip")]))"#, "l_hip"),
        (
            r#"(swap: Pairs([("l_hip", "r_hip"), ("r_hip", "l_knee")]))"#,
            "paired more than once",
        ),
        (r#"(free: ["base_y"])"#, "periodic.free"),
        (
            r#"(free: ["base_x"], shift: {"base_x": 0.5})"#,
            "a free coordinate has no shift",
        ),
    ] {
        refused(
            "bad-periodic",
            with(entry),
            &["check"],
            &["task.ron", expected],
        );
    }
}

#[test]
fn bad_boundary_velocities_are_refused_by_place() {
    for (from, to, expected) in [
        (
            r#"final: (at_rest: true, joints: {"base_x": Relative(0.06)}),"#,
            r#"final: (at_rest: true, joints: {"base_x": Relative(0.06)}, velocities: {"base_x": Value(0.1)}),"#,
            "at_rest already sets",
        ),
        (
            r#"final: (at_rest: true, joints: {"base_x": Relative(0.06)}),"#,
            r#"final: (joints: {"base_x": Relative(0.06)}, velocities: {"base_xx": Value(0.1)}),"#,
            "base_x",
        ),
        (
            r#"initial: (at_rest: true, joints: {"base_x": Value(0.0)}),"#,
            r#"initial: (joints: {"base_x": Value(0.0)}, velocities: {"l_knee": Relative(0.1)}),"#,
            "initial.velocities.l_knee",
        ),
    ] {
        refused(
            "bad-velocities",
            |t| t.replace(from, to),
            &["check"],
            &["task.ron", expected],
        );
    }
}

/// A pendulum whose second joint follows the first (URDF `<mimic>`), with ranges `lower..1`.
fn mimic_pendulum(lower: f64) -> sturdy_model::Model {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;
    let joint = |name: &str, p: &str, c: &str, extra: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{p}"/><child link="{c}"/><axis xyz="0 1 0"/><limit lower="{lower}" upper="1" effort="10" velocity="5"/>{extra}</joint>"#
        )
    };
    let xml = format!(
        r#"<robot name="p"><link name="a"/><link name="b">{inertial}</link><link name="c">{inertial}</link>{}{}</robot>"#,
        joint("j", "a", "b", ""),
        joint(
            "k",
            "b",
            "c",
            r#"<mimic joint="j" multiplier="-2" offset="0.5"/>"#
        )
    );
    sturdy_model::load_urdf_str(&xml, Default::default()).unwrap()
}

#[test]
fn a_mimic_joint_narrows_the_range_of_the_joint_it_follows() {
    // q_k = −2 q_j + 0.5 within [−1, 1]: q_j within [−0.25, 0.75], and j's own [−1, 1].
    let task = sturdy_task::TaskBuilder::new("p", 1.0, 3)
        .model(mimic_pendulum(-1.0))
        .build()
        .unwrap();
    assert_eq!(task.q_names, vec!["j".to_string()]);
    assert_eq!((task.q_lower[0], task.q_upper[0]), (-0.25, 0.75));
    // Ranges that leave no position: k within [0.9, 1] needs q_j within [−0.25, −0.2], outside
    // j's own [0.9, 1].
    let e = sturdy_task::TaskBuilder::new("p", 1.0, 3)
        .model(mimic_pendulum(0.9))
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("joint k follows j") && e.contains("no position"),
        "{e}"
    );
}
