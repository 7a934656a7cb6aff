#!/usr/bin/env python3
"""Whole `sturdy solve TASK --no-plots` runs, the binaries and tasks taking turns, and the split
of each stage's time as the summary line gives it (medians over the runs).

    cargo build --release
    python3 crates/sturdy-task/benches/whole_runs.py 12 target/release/sturdy:tasks/stand_shift.ron \\
        target/release/sturdy:tasks/walk_2m_5steps.ron [--limit 0.1 0.5]

Each argument after the count is BINARY:TASK; comparing two builds, give both with the same
task: they alternate, so that both see the same hours of a noisy machine. Per pair it prints the
whole run (the `time:` line, from reading the task to writing the results, plots aside): median,
range, and with --limit how many runs were under that pair's limit; then per stage its status,
iterations, factorisations and solves, and the medians of set-up (tracing, compiling, assembling
the NLP), solve, evaluations, linear algebra, factorisations and the rest of the solve.
"""
import argparse
import re
import statistics
import subprocess
import tempfile

STAGE = re.compile(
    r"\[(\w+)\]: (\w+) after (\d+) iterations.*?set-up ([\d.]+) s, solve ([\d.]+) s "
    r"\(evaluations ([\d.]+) s, linear algebra ([\d.]+) s: (\d+) factorisations ([\d.]+) s, "
    r"(\d+) solves\)"
)
TOTAL = re.compile(r"^time: ([\d.]+) s", re.M)


def measure(runs, pairs):
    """Runs every BINARY:TASK pair `runs` times, taking turns; returns per pair the list of
    (whole run in s, [stage tuples as STAGE matches them])."""
    results = {p: [] for p in pairs}
    with tempfile.TemporaryDirectory() as out:
        for _ in range(runs):
            for pair in pairs:
                binary, task = pair.split(":", 1)
                done = subprocess.run(
                    [binary, "solve", task, "--no-plots", "--out", out],
                    capture_output=True,
                    text=True,
                )
                text = done.stdout + done.stderr
                total = TOTAL.search(text)
                if total is None:
                    raise SystemExit("%s: no `time:` line (exit %s)" % (pair, done.returncode))
                results[pair].append((float(total.group(1)), STAGE.findall(text)))
    return results


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", type=int)
    ap.add_argument("pairs", nargs="+", help="BINARY:TASK")
    ap.add_argument("--limit", type=float, nargs="*", default=[], help="a limit per pair (s)")
    args = ap.parse_args()
    runs = measure(args.runs, args.pairs)
    med = statistics.median
    for i, pair in enumerate(args.pairs):
        totals = [t for t, _ in runs[pair]]
        line = "%s: whole run median %.3f s, %.3f-%.3f s" % (pair, med(totals), min(totals), max(totals))
        if i < len(args.limit):
            under = sum(t < args.limit[i] for t in totals)
            line += ", %d of %d under %g s" % (under, len(totals), args.limit[i])
        print(line)
        print("  all: " + " ".join("%.3f" % t for t in totals))
        for s, first in enumerate(runs[pair][0][1]):
            rows = [[float(v) for v in stages[s][3:]] for _, stages in runs[pair]]
            setup, solve, evals, linalg, _, factor, _ = zip(*rows)
            rest = [a - b - c for a, b, c in zip(solve, evals, linalg)]
            print(
                "  %s: %s, %s iterations, %s factorisations, %s solves; medians: set-up %.4f s, "
                "solve %.4f s (evaluations %.4f s, linear algebra %.4f s of which factorisations "
                "%.4f s, the rest %.4f s)"
                % (first[0], first[1], first[2], first[7], first[9], med(setup), med(solve),
                   med(evals), med(linalg), med(factor), med(rest))
            )


if __name__ == "__main__":
    main()
