#!/usr/bin/env python3
"""sturdy as a library against the `sturdy` command: the same whole runs, taking turns.

    cargo build --release
    python3 crates/sturdy-task/benches/library_vs_cli.py 9 tasks/stand_shift.ron tasks/walk_2m_5steps.ron

Writes a crate outside this repository (so that nothing of the workspace's own configuration
reaches it: a dependent's build), depending on sturdy-task by path, whose binary does what
`sturdy solve TASK --no-plots --out DIR` does (read the task, solve it, write result.json and
trajectory.csv) and prints the same `time:` line; builds it with `cargo build --release` in
target/library-dependent; then runs whole_runs.py with both binaries on each task.
"""

import os
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))

CARGO_TOML = """[package]
name = "library-dependent"
version = "0.1.0"
edition = "2021"

[dependencies]
sturdy-task = {{ path = "{root}/crates/sturdy-task" }}
serde_json = "1"

[workspace]
"""

MAIN_RS = r"""
// `library-dependent solve TASK --no-plots --out DIR`, as `sturdy solve` without plots.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (task, out) = (&args[2], &args[args.len() - 1]);
    let t0 = std::time::Instant::now();
    let task = sturdy_task::load_task(task).expect("task");
    let outcome = sturdy_task::solve_task(&task).expect("solve");
    let result = sturdy_task::ResultFile::new(&task, &outcome);
    let files = vec![
        ("result.json".to_string(), serde_json::to_vec_pretty(&result).unwrap()),
        ("trajectory.csv".to_string(), result.csv().into_bytes()),
    ];
    sturdy_task::write_files(std::path::Path::new(out), &files).expect("write");
    println!("{}: {}", task.task.name, outcome.status);
    println!("time: {:.3} s", t0.elapsed().as_secs_f64());
}
"""


def build_library():
    """Builds the dependent crate in target/library-dependent; returns its binary."""
    target = os.path.join(ROOT, "target", "library-dependent")
    with tempfile.TemporaryDirectory() as crate:
        os.makedirs(os.path.join(crate, "src"))
        with open(os.path.join(crate, "Cargo.toml"), "w") as f:
            f.write(CARGO_TOML.format(root=ROOT))
        with open(os.path.join(crate, "src", "main.rs"), "w") as f:
            f.write(MAIN_RS)
        env = dict(os.environ, CARGO_TARGET_DIR=target)
        env.pop("RUSTFLAGS", None)
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=crate, env=env, check=True)
    return os.path.join(target, "release", "library-dependent")


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    runs, tasks = sys.argv[1], sys.argv[2:]
    library = build_library()
    cli = os.path.join(ROOT, "target", "release", "sturdy")
    pairs = [p for t in tasks for p in ("%s:%s" % (cli, t), "%s:%s" % (library, t))]
    whole_runs = os.path.join(os.path.dirname(__file__), "whole_runs.py")
    subprocess.run([sys.executable, whole_runs, runs] + pairs, check=True)


if __name__ == "__main__":
    main()
