#!/usr/bin/env python3
"""Measures and rewrites the tables of docs/benchmarks.md.

    python3 docs/benchmarks.py                  # every table (about 20 minutes)
    python3 docs/benchmarks.py tasks library    # some of them

Each table of the doc sits between `<!-- benchmarks.py: NAME -->` and `<!-- /benchmarks.py -->`
and is replaced by this script's measurement of it; the prose around the tables is the doc's
own. Run it on a quiet machine (nothing else running): the tables are one run's figures, and
the machine line above them says what it ran on.

Tables:
  machine       the CPU, the cores, the Rust toolchain, the load at the start
  tasks         whole `sturdy solve TASK --no-plots` runs of every task file, taking turns
  robust        the robust pipeline's stages (from the same runs as `tasks`)
  ipopt         the robust stages' ρ and iterations, and IPOPT (CasADi) on the same NLPs
  library       a crate depending on sturdy-task by path against the CLI (library_vs_cli.py)
  dynamics      sturdy's dynamics (criterion) against Pinocchio (../shared/tools/pinocchio-bench,
                or the script named by PINOCCHIO_BENCH), both robots
  instructions  instructions per call of CRBA, RNEA and ABA (callgrind on profile_loop)
  ad            the inverse-dynamics residual's tapes (criterion) against CasADi's SX VM
  lanes         the same tapes at 109 points per call (`eval_many`; the same criterion run)
  solver        the cart-pole swing-up (both barrier updates) and the Hock-Schittkowski suite
  kkt           the walking task's KKT matrix and factorisations, and the evaluations' share
                of the solves (kkt-evaluations), from whole runs of walk_2m_5steps and stand_shift
  simplicial    the swing-up task file at 4001 knots with the pivoting and the simplicial LDLᵀ
  ripopt        the Hock-Schittkowski suite with sturdy's solver and ripopt, same run

Environment: RUNS (whole runs per task, default 5; the library table takes RUNS + 4).
"""

import functools
import importlib.util
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
DOC = os.path.join(ROOT, "docs", "benchmarks.md")
BENCHES = os.path.join(ROOT, "crates", "sturdy-task", "benches")
SOLVE = os.path.join(ROOT, "target", "release", "sturdy")
CASADI_VENV = os.path.join(ROOT, "target", "casadi-venv")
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


def run_to(cmd, path):
    """Runs `cmd` in the repository with its stdout written to the file `path`."""
    with open(path, "w") as f:
        done = subprocess.run(cmd, cwd=ROOT, stdout=f, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        sys.exit("%s failed:\n%s" % (" ".join(cmd), done.stderr[-2000:]))


def casadi_python():
    """The python of target/casadi-venv, made first if missing (casadi 3.8.2, numpy)."""
    python = os.path.join(CASADI_VENV, "bin", "python")
    if not os.path.exists(python):
        run(["python3", "-m", "venv", CASADI_VENV])
        run([os.path.join(CASADI_VENV, "bin", "pip"), "install", "-q", "casadi==3.8.2", "numpy"])
    return python


def variant(task, name, edits):
    """A copy of the task file TASK as target/bench-tasks/NAME.ron, each (old, new) of `edits`
    replaced, the robot's path made absolute (the copy lives in another folder)."""
    with open(os.path.join(ROOT, task)) as f:
        text = f.read()
    for old, new in edits + [('"../robots/', '"%s/robots/' % ROOT)]:
        if old not in text:
            sys.exit("%s has no %r" % (task, old))
        text = text.replace(old, new)
    path = os.path.join(ROOT, "target", "bench-tasks", name + ".ron")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)
    return path


def name_of(task):
    return os.path.basename(task)[: -len(".ron")]


def seconds(values):
    return "%.3f s (%.3f-%.3f)" % (MEDIAN(values), min(values), max(values))


def spaced(n):
    """An integer as the doc writes it, a space between thousands: 10 155."""
    return "{:,}".format(n).replace(",", " ")


def us(value):
    """Microseconds, three significant digits."""
    decimals = 0 if value >= 100 else 1 if value >= 10 else 2 if value >= 1 else 3
    return "%.*f µs" % (decimals, value)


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


# The columns of a stage as whole_runs.STAGE matches it (strings).
COLUMN = {"iterations": 2, "solve": 4, "evaluations": 5, "linear algebra": 6,
          "factorisations": 7, "factorisation time": 8}


def whole_runs(runs, tasks=TASKS):
    """Whole runs of the task files (every one by default): {task name: [(total, stages)]},
    each stage a tuple of strings (COLUMN)."""
    measured = load("whole_runs").measure(runs, ["%s:%s" % (SOLVE, t) for t in tasks])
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


# IPOPT's options for the robust stages: those of the task files' robust stage.
IPOPT_OPTIONS = '{"bound_push":1e-6,"bound_frac":1e-6,"mu_strategy":"monotone","mu_init":1e-2}'
ITERATION = re.compile(r"^\[INFO \]\s+(\d+)\s+\S+\s+\S+\s+\S+\s+(-?[\d.]+)\s", re.M)


def robust_stage(task, export=None):
    """One `sturdy solve TASK --no-plots [--export-nlp DIR]`: the mean exact ρ of the
    non-robust and of the robust trajectory, the robust stage's status, iterations, solve time
    and iterations at μ = 1e-2 (lg(mu) -2.0 in its log)."""
    with tempfile.TemporaryDirectory() as out:
        cmd = [SOLVE, "solve", task, "--no-plots", "--out", out]
        log = run(cmd + (["--export-nlp", export] if export else []))
    before = re.search(r"\(metric\): mean .*? ([\d.]+) over", log).group(1)
    after = re.search(r"^robustness: mean .*?\(exact ρ\) ([\d.]+) N", log, re.M).group(1)
    status, iterations, solve = re.search(
        r"\[robust\]: (\w+) after (\d+) iterations.*?solve ([\d.]+) s", log
    ).groups()
    robust_log = log[log.index("(robust): "):]
    at_1e2 = sum(i != "0" and mu == "-2.0" for i, mu in ITERATION.findall(robust_log))
    return before, after, "%s, %s it. (%d at μ = 1e-2), %s s" % (status, iterations, at_1e2, solve)


def ipopt_table():
    """The robust tasks' robust stage: `sturdy solve TASK --no-plots --export-nlp DIR`, then
    `target/casadi-venv/bin/python crates/sturdy-transcription/benches/casadi_ipopt.py
    DIR/TASK_robust.nlp.json IPOPT_OPTIONS` on the very NLP; and the walk once more with a
    firmer K̄_λ regularisation (`regularization: 1e-4` in the task's robustness options)."""
    python = casadi_python()
    rows = [
        "| robust stage | mean exact ρ: non-robust → robust | sturdy: status, iterations (at μ = "
        "1e-2), solve | IPOPT (CasADi, MUMPS): status, iterations, solve |",
        "|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as export:
        for task in ["stand_shift_robust", "walk_2m_5steps_robust"]:
            before, after, ours = robust_stage("tasks/%s.ron" % task, export)
            nlp = os.path.join(export, "%s_robust.nlp.json" % task)
            text = run([python, "crates/sturdy-transcription/benches/casadi_ipopt.py", nlp,
                        IPOPT_OPTIONS])
            version, status, iterations, solve = re.search(
                r"^casadi (\S+) ipopt: (\w+) after (\d+) iterations.*?solve ([\d.]+) s", text, re.M
            ).groups()
            theirs = "%s, %s it., %.1f s" % (status, iterations, float(solve))
            rows.append("| %s | %s → %s N | %s | %s |" % (task, before, after, ours, theirs))
    rows[0] = rows[0].replace("CasADi", "CasADi " + version)
    firmer = variant(
        "tasks/walk_2m_5steps_robust.ron",
        "walk_2m_5steps_robust_regularization_1e-4",
        [("weight: 20.0,", "weight: 20.0,\n        regularization: 1e-4,")],
    )
    before, after, ours = robust_stage(firmer)
    rows.append("| walk_2m_5steps_robust, `regularization: 1e-4` | %s → %s N | %s | |"
                % (before, after, ours))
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


PROFILE_LOOP = os.path.join(ROOT, "target", "release", "examples", "profile_loop")
CALLS = 20000


def callgrind(algorithm, robot, calls):
    """Instructions of one `profile_loop ALGO ROBOT` run with N=calls under callgrind: all of
    them, and those in libm's sincos."""
    out = os.path.join(ROOT, "target", "callgrind.out")
    run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out, PROFILE_LOOP, algorithm,
         robot], env=dict(os.environ, N=str(calls)))
    text = run(["callgrind_annotate", "--auto=no", "--threshold=100", out])
    os.remove(out)
    total, sincos = 0, 0
    for count, where in re.findall(r"^\s*([\d,]+) \([ \d.]+%\)\s+(\S+)", text, re.M):
        count = int(count.replace(",", ""))
        if where == "PROGRAM":  # PROGRAM TOTALS
            total = count
        elif "sincos" in where.rsplit(":", 1)[-1]:
            sincos += count
    return total, sincos


def instructions_table():
    """Instructions per call, `valgrind --tool=callgrind target/release/examples/profile_loop
    ALGO ROBOT` with N=20000 minus N=0 (`cargo build --release -p sturdy-dynamics --example
    profile_loop`), and the share of libm's sincos in them."""
    run(["cargo", "build", "--release", "-q", "-p", "sturdy-dynamics", "--example",
         "profile_loop"])
    rows = ["| | planar_biped | biped3d |", "|---|---:|---:|"]
    for algorithm, title in [("crba", "CRBA"), ("rnea", "RNEA (v, a given)"), ("aba", "ABA")]:
        cells = []
        for robot in ["planar", "biped3d"]:
            total0, sincos0 = callgrind(algorithm, robot, 0)
            total, sincos = callgrind(algorithm, robot, CALLS)
            calls = total - total0
            share = 100 * (sincos - sincos0) / calls
            cells.append("%s (%.0f %% sincos)" % (spaced(round(calls / CALLS)), share))
        rows.append("| %s | %s |" % (title, " | ".join(cells)))
    return "\n".join(rows)


AD_SIZES = re.compile(
    r"graph (\d+) nodes.*?value tape (\d+) ops \((\d+) slots\); Jacobian (\d+) non-zeros, tape "
    r"(\d+) ops \((\d+) slots\); Lagrangian Hessian (\d+) non-zeros \(lower\), tape (\d+) ops "
    r"\((\d+) slots\)\s+set-up: trace \+ value tape ([\d.]+) ms, Jacobian ([\d.]+) ms, Hessian "
    r"([\d.]+) ms",
    re.S,
)
TAPES = [("value", "value"), ("jacobian", "Jacobian values"),
         ("lagrangian_hessian", "Lagrangian-Hessian values")]
KNOTS = 109


@functools.cache
def ad_bench():
    """`cargo bench -p sturdy-ad --bench ad`: the sizes it prints, and criterion's median
    estimates in µs, {(group, function): µs}, from target/criterion/*/*/new/estimates.json."""
    sizes = AD_SIZES.search(run(["cargo", "bench", "-q", "-p", "sturdy-ad", "--bench", "ad"]))
    medians = {}
    for group in ["residual", "residual_at_109_knots"]:
        folder = os.path.join(ROOT, "target", "criterion", group)
        for function in os.listdir(folder):
            path = os.path.join(folder, function, "new", "estimates.json")
            if os.path.exists(path):
                with open(path) as f:
                    medians[(group, function)] = json.load(f)["median"]["point_estimate"] / 1e3
    return sizes.groups(), medians


def casadi_residual():
    """CasADi's SX VM on the very graph: `cargo run --release -p sturdy-ad --example
    export_residual > target/residual.graph`, then `target/casadi-venv/bin/python
    crates/sturdy-ad/benches/casadi_compare.py target/residual.graph`. Returns its version and
    {tape: (µs through map, µs without map's overhead, instructions, non-zeros)}."""
    graph = os.path.join(ROOT, "target", "residual.graph")
    run_to(["cargo", "run", "-q", "--release", "-p", "sturdy-ad", "--example", "export_residual"],
           graph)
    text = run([casadi_python(), "crates/sturdy-ad/benches/casadi_compare.py", graph])
    pattern = (r"^\s+(\w+)\s+([\d.]+) us\s+[\d.]+ us\s+(-?[\d.]+) us\s+(\d+) instructions\s+"
               r"(\d+) non-zeros")
    tapes = {m[0]: (float(m[1]), float(m[2]), spaced(int(m[3])), m[4])
             for m in re.findall(pattern, text, re.M)}
    return re.search(r"^casadi (\S+)", text, re.M).group(1), tapes


def ad_table():
    """The residual's tapes: sizes and times (ad_bench) against CasADi's (casadi_residual),
    and the targets."""
    sizes, medians = ad_bench()
    (nodes, v_ops, v_slots, j_nnz, j_ops, j_slots, h_nnz, h_ops, h_slots, t_v, t_j, t_h) = sizes
    version, casadi = casadi_residual()
    ours = {tape: medians[("residual", tape)] for tape, _ in TAPES}
    rows = [
        "| | sturdy-ad | ratio to value | CasADi %s SX VM |" % version,
        "|---|---:|---:|---:|",
        "| graph after tracing | %s nodes | | (same graph, rebuilt node by node) |" % nodes,
        "| value tape | %s instructions, %s slots | | %s instructions |"
        % (spaced(int(v_ops)), v_slots, casadi["value"][2]),
        "| Jacobian | %s non-zeros; %s instructions, %s slots | | %s non-zeros; %s instructions |"
        % (j_nnz, spaced(int(j_ops)), j_slots, casadi["jacobian"][3], casadi["jacobian"][2]),
        "| Lagrangian Hessian (lower) | %s non-zeros; %s instructions, %s slots | | %s non-zeros; "
        "%s instructions |"
        % (h_nnz, spaced(int(h_ops)), h_slots, casadi["lagrangian_hessian"][3],
           casadi["lagrangian_hessian"][2]),
    ]
    for tape, title in TAPES:
        mapped, vm = casadi[tape][:2]
        both = "%s through `map`, ≈ %s without its overhead" if tape == "value" else "%s, ≈ %s"
        ratio = ours[tape] / ours["value"]
        rows.append("| %s | %s | %.1f | %s |"
                    % (title, us(ours[tape]), ratio, both % (us(mapped), us(vm))))
    rows.append("| f64 code run directly (allocates its `Data`) | %s | | |"
                % us(medians[("residual", "f64_direct")]))
    rows.append("| set-up (trace + compile) | %s ms value, %s ms Jacobian, %s ms Hessian | | |"
                % (t_v, t_j, t_h))
    missed = [
        title for (tape, title), limit in zip(TAPES, [1.0, 3.0, 6.0])
        if ours[tape] >= limit or ours[tape] >= casadi[tape][1]
    ]
    verdict = "met" if not missed else "not met (%s)" % ", ".join(missed)
    rows.append("\nTarget: value < 1 µs, Jacobian < 3 µs, Lagrangian Hessian < 6 µs, ahead of "
                "CasADi's SX virtual machine on the same function (without `map`'s overhead): "
                "%s." % verdict)
    return "\n".join(rows)


def lanes_table():
    """The tapes at one point per call and at 109 per call (`eval_many`), from ad_bench."""
    _, medians = ad_bench()
    rows = [
        "| tape | one point per call | %d points per call, per point | ratio |" % KNOTS,
        "|---|---:|---:|---:|",
    ]
    for tape, title in TAPES:
        one, many = medians[("residual", tape)], medians[("residual_at_109_knots", tape)]
        rows.append("| %s | %s | %s (%s per call) | %.1f |"
                    % (title, us(one), us(many / KNOTS), us(many), one / (many / KNOTS)))
    return "\n".join(rows)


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


def kkt_texts(runs):
    """`whole_runs.py RUNS target/release/sturdy:tasks/walk_2m_5steps.ron
    target/release/sturdy:tasks/stand_shift.ron`, and the KKT matrix's order and factor from
    `sturdy -v solve tasks/walk_2m_5steps.ron --no-plots` (its DEBUG line): the walk's
    factorisations (kkt) and both tasks' evaluations (kkt-evaluations)."""
    with tempfile.TemporaryDirectory() as out:
        log = run([SOLVE, "-v", "solve", "tasks/walk_2m_5steps.ron", "--no-plots", "--out", out])
    order, factor_entries = re.search(
        r"KKT matrix: order (\d+), \d+ entries in the lower triangle, (\d+) in the factor", log
    ).groups()
    measured = whole_runs(runs, ["tasks/walk_2m_5steps.ron", "tasks/stand_shift.ron"])

    def median(task, column):  # of the first (only) stage, in s
        return MEDIAN(float(stages[0][COLUMN[column]]) for _, stages in measured[task])

    walk = measured["walk_2m_5steps"][0][1][0]
    iterations, factorisations = walk[COLUMN["iterations"]], walk[COLUMN["factorisations"]]
    factor_time = median("walk_2m_5steps", "factorisation time")
    kkt = (
        "On the walking task's KKT matrix (order %s, %s entries in `L`) one factorisation takes "
        "%.1f ms and the %s iterations' %s factorisations %.3f s of the solve's %.3f s (medians of "
        "%d whole runs, `whole_runs.py %d target/release/sturdy:tasks/walk_2m_5steps.ron`; the "
        "order from `sturdy -v solve`)."
        % (spaced(int(order)), spaced(int(factor_entries)),
           factor_time / int(factorisations) * 1e3, iterations, factorisations, factor_time,
           median("walk_2m_5steps", "solve"), runs, runs)
    )
    evaluations = (
        "Inside `sturdy solve` the evaluations take %.3f s of walk_2m_5steps's %.3f s solve and "
        "%.3f s of stand_shift's %.3f s (on the machine's %d cores; medians of %d whole runs; why "
        "eight lanes: docs/decisions.md)."
        % (median("walk_2m_5steps", "evaluations"), median("walk_2m_5steps", "solve"),
           median("stand_shift", "evaluations"), median("stand_shift", "solve"), os.cpu_count(),
           runs)
    )
    return {"kkt": kkt, "kkt-evaluations": evaluations}


def simplicial_table(runs):
    """tasks/cartpole_swingup.ron at 4001 knots with `linear_solver: Pivoting` (the default)
    and `Simplicial`, through whole_runs.py (medians)."""
    files = {
        solver: variant(
            "tasks/cartpole_swingup.ron",
            "cartpole_swingup_4001_%s" % solver,
            [("knots: 101,", "knots: 4001,"),
             ("    guess:", "    solver: (linear_solver: %s),\n    guess:" % solver)],
        )
        for solver in ["Pivoting", "Simplicial"]
    }
    measured = whole_runs(runs, list(files.values()))
    rows = [
        "| `linear_solver` | iterations | factorisations | per factorisation | linear algebra "
        "| solve |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for solver, path in files.items():
        stages = [s[0] for _, s in measured[name_of(path)]]
        factor, linalg, solve = (
            MEDIAN(float(s[COLUMN[c]]) for s in stages)
            for c in ("factorisation time", "linear algebra", "solve")
        )
        first = stages[0]
        iterations, factorisations = first[COLUMN["iterations"]], first[COLUMN["factorisations"]]
        rows.append("| %s | %s | %s | %.2f ms | %.3f s | %.3f s |"
                    % (solver + (" (the default)" if solver == "Pivoting" else ""), iterations,
                       factorisations, factor / int(factorisations) * 1e3, linalg, solve))
    return "\n".join(rows)


def ripopt_table():
    """`cargo bench -p sturdy-nlp --features ripopt --bench hs_backends`: both solvers on the
    Hock-Schittkowski set in the same run (one run's times)."""
    text = run(["cargo", "bench", "-q", "-p", "sturdy-nlp", "--features", "ripopt", "--bench",
                "hs_backends"])
    with open(os.path.join(ROOT, "Cargo.lock")) as f:
        version = re.search(r'name = "ripopt"\nversion = "([^"]+)"', f.read()).group(1)
    statuses = re.findall(r"^HS\d+\s+Sturdy: (\w+) .*Ripopt: (\w+) ", text, re.M)
    totals = re.findall(
        r"^(?:sturdy|ripopt): (\d+) iterations, (\d+) not at the published optimum, ([\d.]+) ms$",
        text, re.M,
    )
    n = len(statuses)
    rows = [
        "| | iterations (all %d) | `Optimal` | not at the published optimum | time for all %d "
        "(one run) |" % (n, n),
        "|---|---:|---:|---:|---:|",
    ]
    for b, (name, (iterations, off, ms)) in enumerate(
        zip(["sturdy-nlp", "ripopt %s" % version], totals)
    ):
        optimal = sum(s[b] == "Optimal" for s in statuses)
        if b == 0:
            iterations += " (restoration iterations included)"
        rows.append("| %s | %s | %d | %s | %s ms |" % (name, iterations, optimal, off, ms))
    different = re.findall(r"^  (HS\d+): the backends reach different optima \((\S+) vs (\S+)\)",
                           text, re.M)
    agree = "Where both end `Optimal`, they agree on the objective to 1e-6"
    if different:
        agree += " except " + ", ".join(
            "%s (%.8g vs %.8g)" % (p, float(a), float(b)) for p, a, b in different
        )
    return "\n".join(rows) + "\n\n" + agree + "."


def replan_table():
    """`target/python-venv/bin/python python/benches/replan_latency.py`: the Eq 37 re-plan from
    Python on the planar biped's tasks (the package installed into target/python-venv first)."""
    python = os.path.join(ROOT, "target", "python-venv", "bin", "python")
    if not os.path.exists(python):
        run(["python3", "-m", "venv", os.path.join(ROOT, "target", "python-venv")])
    run([python, "-m", "pip", "install", "-q", "./python"])
    return run([python, os.path.join("python", "benches", "replan_latency.py")]).strip()


def replace(doc, name, table):
    begin, end = "<!-- benchmarks.py: %s -->" % name, "<!-- /benchmarks.py -->"
    at = doc.find(begin)
    if at < 0:
        sys.exit("docs/benchmarks.md has no %s" % begin)
    stop = doc.find(end, at)
    return doc[: at + len(begin)] + "\n" + table + "\n" + doc[stop:]


SECTIONS = ["machine", "tasks", "robust", "ipopt", "library", "dynamics", "instructions", "ad",
            "lanes", "solver", "kkt", "simplicial", "ripopt", "replan"]


def main():
    wanted = sys.argv[1:] or SECTIONS
    unknown = [w for w in wanted if w not in SECTIONS]
    if unknown:
        sys.exit("no section %s; the sections: %s" % (", ".join(unknown), " ".join(SECTIONS)))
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
    if "ipopt" in wanted:
        tables["ipopt"] = ipopt_table()
    if "library" in wanted:
        tables["library"] = library_table(runs + 4)
    if "dynamics" in wanted:
        tables.update(dynamics_tables())
    if "instructions" in wanted:
        tables["instructions"] = instructions_table()
    if "ad" in wanted:
        tables["ad"] = ad_table()
    if "lanes" in wanted:
        tables["lanes"] = lanes_table()
    if "solver" in wanted:
        tables["solver"] = solver_table()
    if "kkt" in wanted:
        tables.update(kkt_texts(runs))
    if "simplicial" in wanted:
        tables["simplicial"] = simplicial_table(runs)
    if "ripopt" in wanted:
        tables["ripopt"] = ripopt_table()
    if "replan" in wanted:
        tables["replan"] = replan_table()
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
