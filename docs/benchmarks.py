#!/usr/bin/env python3
"""Measures and rewrites the tables of docs/benchmarks.md.

    python3 docs/benchmarks.py                  # every table (about 15 minutes)
    python3 docs/benchmarks.py tasks library    # some of them

Each table of the doc sits between `<!-- benchmarks.py: NAME -->` and `<!-- /benchmarks.py -->`
and is replaced by this script's measurement of it; the prose around the tables is the doc's
own. Run it on a quiet machine (nothing else running): the tables are one run's figures, and
the machine line above them says what it ran on.

Tables:
  machine   the CPU, the cores, the Rust toolchain, the load at the start
  tasks     whole `sturdy solve TASK --no-plots` runs of every task file, taking turns
  robust    the robust pipeline's stages (from the same runs as `tasks`)
  library   a crate depending on sturdy-task by path against the CLI (library_vs_cli.py)
  dynamics  sturdy's dynamics (criterion) against Pinocchio (../shared/tools/pinocchio-bench,
            or the script named by PINOCCHIO_BENCH), both robots
  solver    the cart-pole swing-up (both barrier updates) and the Hock-Schittkowski suite

Environment: RUNS (whole runs per task, default 5; the library table takes RUNS + 4).
"""

import importlib.util
import os
import re
import statistics
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
DOC = os.path.join(ROOT, "docs", "benchmarks.md")
BENCHES = os.path.join(ROOT, "crates", "sturdy-task", "benches")
SOLVE = os.path.join(ROOT, "target", "release", "sturdy")
# The project's targets for whole runs on this machine.
TARGETS = {
    "stand_shift": 0.1,
    "walk_2m_5steps": 0.5,
    "stand_shift_robust": 0.5,
    "walk_2m_5steps_robust": 1.5,
}
# The tasks with targets first, then the other task files.
TASKS = ["tasks/%s.ron" % t for t in TARGETS] + sorted(
    os.path.join("tasks", f)
    for f in os.listdir(os.path.join(ROOT, "tasks"))
    if f.endswith(".ron") and f[: -len(".ron")] not in TARGETS
)
MEDIAN = statistics.median


def load(name):
    """A script of crates/sturdy-task/benches as a module."""
    spec = importlib.util.spec_from_file_location(name, os.path.join(BENCHES, name + ".py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run(cmd, **kw):
    """Runs `cmd` in the repository; returns stdout and stderr together."""
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, **kw)
    if done.returncode != 0:
        sys.exit("%s failed:\n%s%s" % (" ".join(cmd), done.stdout[-2000:], done.stderr[-2000:]))
    return done.stdout + done.stderr


def name_of(task):
    return os.path.basename(task)[: -len(".ron")]


def seconds(values):
    return "%.3f s (%.3f-%.3f)" % (MEDIAN(values), min(values), max(values))


def machine():
    model = "unknown CPU"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    rustc = run(["rustc", "--version"]).split()[1]
    with open("/proc/loadavg") as f:
        load_avg = f.read().split()[0]
    return "Machine: %s, %d cores; rustc %s; load average %s at the start." % (
        model,
        os.cpu_count(),
        rustc,
        load_avg,
    )


def whole_runs(runs):
    """Every task file's whole runs: {task name: [(total, stages)]}."""
    measured = load("whole_runs").measure(runs, ["%s:%s" % (SOLVE, t) for t in TASKS])
    return {name_of(pair.split(":", 1)[1]): r for pair, r in measured.items()}


def stage_column(runs, i, what):
    """The i-th stage's figure over the runs: iterations or factorisations (first run)."""
    stage = runs[0][1][i]
    return stage[2] if what == "iterations" else stage[7]


def tasks_table(measured):
    rows = [
        "| task | target | whole run: median (range) | iterations | factorisations |",
        "|---|---|---|---|---|",
    ]
    for name, runs in measured.items():
        totals = [t for t, _ in runs]
        stages = [i for i, s in enumerate(runs[0][1]) if s[0] != "metric"]
        iterations = " + ".join(stage_column(runs, i, "iterations") for i in stages)
        factorisations = " + ".join(stage_column(runs, i, "factorisations") for i in stages)
        target = "%g s" % TARGETS[name] if name in TARGETS else ""
        rows.append(
            "| %s | %s | %s | %s | %s |" % (name, target, seconds(totals), iterations, factorisations)
        )
    return "\n".join(rows)


def robust_table(measured):
    rows = [
        "| task | stage 1 | metric | robust stage | of which linear algebra | whole run: median (range) |",
        "|---|---|---|---|---|---|",
    ]
    for name, runs in measured.items():
        if not name.endswith("_robust"):
            continue
        cells = []
        for i, stage in enumerate(runs[0][1]):
            setup_solve = MEDIAN(float(r[1][i][3]) + float(r[1][i][4]) for r in runs)
            if stage[0] == "metric":
                cells.append("%.3f s" % setup_solve)
            else:
                cells.append("%s, %s it., %.3f s" % (stage[1], stage[2], setup_solve))
        linalg = MEDIAN(float(r[1][-1][6]) for r in runs)
        totals = [t for t, _ in runs]
        rows.append(
            "| %s | %s | %.3f s | %s |" % (name, " | ".join(cells), linalg, seconds(totals))
        )
    return "\n".join(rows)


def library_table(runs):
    library = load("library_vs_cli").build_library()
    tasks = ["tasks/stand_shift.ron", "tasks/walk_2m_5steps.ron", "tasks/walk_2m_5steps_robust.ron"]
    pairs = [p for t in tasks for p in ("%s:%s" % (SOLVE, t), "%s:%s" % (library, t))]
    measured = load("whole_runs").measure(runs, pairs)
    rows = [
        "| task | `sturdy solve`: median (range) | library: median (range) | library / CLI |",
        "|---|---|---|---|",
    ]
    for task in tasks:
        cli = [t for t, _ in measured["%s:%s" % (SOLVE, task)]]
        lib = [t for t, _ in measured["%s:%s" % (library, task)]]
        rows.append(
            "| %s | %s | %s | %.2f |"
            % (name_of(task), seconds(cli), seconds(lib), MEDIAN(lib) / MEDIAN(cli))
        )
    return "\n".join(rows)


# sturdy's criterion names, Pinocchio's, and the row titles.
ALGORITHMS = [
    ("rnea", "rnea", "RNEA"),
    ("crba", "crba", "CRBA"),
    ("aba", "aba", "ABA (forward dynamics)"),
    ("frame_jacobian", "frameJacobian", "frame Jacobian"),
    ("nonlinear_effects", "nonLinearEffects", "nonlinear effects"),
    ("center_of_mass", "centerOfMass", "centre of mass"),
    ("com_jacobian", "jacobianCenterOfMass", "CoM Jacobian"),
]
UNITS = {"ps": 1e-6, "ns": 1e-3, "µs": 1.0, "us": 1.0, "ms": 1e3}


def sturdy_dynamics():
    """{(robot, algorithm): µs}, criterion's median estimate."""
    text = run(["cargo", "bench", "-q", "-p", "sturdy-dynamics", "--bench", "dynamics"])
    times = {}
    pattern = r"^(\w+)/(\w+)\s+time:\s+\[\S+ \S+ (\S+) (\S+) \S+ \S+\]"
    for robot, algorithm, value, unit in re.findall(pattern, text, re.M):
        times[(robot, algorithm)] = float(value) * UNITS[unit]
    return times


def pinocchio_dynamics():
    """{(robot, algorithm): µs}, the tool's median over its runs."""
    tool = os.environ.get(
        "PINOCCHIO_BENCH", os.path.join(ROOT, "..", "shared", "tools", "pinocchio-bench")
    )
    text = run([tool, "robots/planar_biped.urdf", "robots/biped3d.urdf:free-flyer"])
    times, robot = {}, None
    for line in text.splitlines():
        header = re.match(r"^robots/(\w+)\.urdf(:free-flyer)?: nq", line)
        if header:
            robot = header.group(1)
        entry = re.match(r"^\s+(\w+)\s+([\d.]+) us$", line)
        if entry and robot:
            times[(robot, entry.group(1))] = float(entry.group(2))
    return times


def dynamics_tables():
    ours, theirs = sturdy_dynamics(), pinocchio_dynamics()
    tables = {}
    for robot in ["planar_biped", "biped3d"]:
        rows = ["| algorithm | sturdy | Pinocchio | Pinocchio / sturdy |", "|---|---:|---:|---:|"]
        for name, pin_name, title in ALGORITHMS:
            a, b = ours[(robot, name)], theirs[(robot, pin_name)]
            rows.append("| %s | %.3f µs | %.3f µs | %.1f |" % (title, a, b, b / a))
        tables["dynamics-" + robot] = "\n".join(rows)
    return tables


def solver_table():
    cart = run(
        ["cargo", "test", "-q", "-p", "sturdy-nlp", "--release", "--test", "cart_pole_swing_up",
         "--", "--nocapture"]
    )
    hs = run(
        ["cargo", "test", "-q", "-p", "sturdy-nlp", "--release", "--test", "hock_schittkowski",
         "--", "--nocapture", "--test-threads", "1"]
    )
    rows = [
        "| problem | variables | iterations | factorisations | total | per iteration | per factorisation (with solves) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    pattern = (
        r"swing-up \((\w+) barrier update\): (\d+) variables, (\d+) iterations, (\d+) "
        r"factorisations, .*?; total ([\d.]+) ms, ([\d.]+) ms per iteration, ([\d.]+) ms per "
        r"factorisation"
    )
    for m in re.finditer(pattern, cart):
        rows.append(
            "| cart-pole swing-up, %s μ | %s | %s | %s | %s ms | %s ms | %s ms |" % m.groups()
        )
    totals = re.findall(r"\b(\d+) iterations, (\d+) factorisations over the suite", hs)
    # The suite's runs in the order of the test file: default options, adaptive, inertia-free.
    for label, (iterations, factorisations) in zip(
        ["Hock-Schittkowski, 39 problems", "the same, adaptive μ"], totals
    ):
        rows.append("| %s | 2-5 each | %s | %s | | | |" % (label, iterations, factorisations))
    return "\n".join(rows)


def replace(doc, name, table):
    begin, end = "<!-- benchmarks.py: %s -->" % name, "<!-- /benchmarks.py -->"
    at = doc.find(begin)
    if at < 0:
        sys.exit("docs/benchmarks.md has no %s" % begin)
    stop = doc.find(end, at)
    return doc[: at + len(begin)] + "\n" + table + "\n" + doc[stop:]


def main():
    wanted = sys.argv[1:] or ["machine", "tasks", "robust", "library", "dynamics", "solver"]
    runs = int(os.environ.get("RUNS", "5"))
    run(["cargo", "build", "--release", "-q", "-p", "sturdy-cli"])
    tables = {}
    if "machine" in wanted:
        tables["machine"] = machine()
    if "tasks" in wanted or "robust" in wanted:
        measured = whole_runs(runs)
        if "tasks" in wanted:
            tables["tasks"] = tasks_table(measured)
        if "robust" in wanted:
            tables["robust"] = robust_table(measured)
    if "library" in wanted:
        tables["library"] = library_table(runs + 4)
    if "dynamics" in wanted:
        tables.update(dynamics_tables())
    if "solver" in wanted:
        tables["solver"] = solver_table()
    with open(DOC) as f:
        doc = f.read()
    for name, table in tables.items():
        doc = replace(doc, name, table)
    # Written whole at the end: an interrupted run leaves the doc as it was.
    with open(DOC + ".tmp", "w") as f:
        f.write(doc)
    os.replace(DOC + ".tmp", DOC)
    print("rewrote %s: %s" % (os.path.relpath(DOC, ROOT), ", ".join(tables)))


if __name__ == "__main__":
    main()
