"""The Eq 37 re-plan's latency from Python (`Solution.replan`, warm-started from the plan):
every fifth knot of the plan's first 80 %, a push of 100 N along +x over 4 knots (0.1 s), both
strategies, the torques free at the push's knot (`reaction="at-push"`, as in the loop). Prints
a markdown table: re-plans, how many ended Optimal or Acceptable, and the wall time's median,
90th percentile and largest. Runs one re-plan at a time (the machine's other core idle).

    target/python-venv/bin/python python/benches/replan_latency.py [TASK ...]
"""

import os
import sys
import time

import numpy as np

import sturdy

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TASKS = ["stand_shift", "stand_shift_robust", "walk_2m_5steps", "walk_2m_5steps_robust"]


def latencies(sol, strategy):
    """(seconds, status) of each re-plan of ``sol``."""
    n = len(sol.t)
    out = []
    for k in range(1, int(0.8 * n), 5):
        start = time.perf_counter()
        new = sol.replan(k, (100.0, 0.0), duration=4, strategy=strategy, reaction="at-push")
        out.append((time.perf_counter() - start, new.status))
    return out


def main(names):
    print("| plan | strategy | re-plans | converged | median | 90th percentile | largest |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for name in names:
        sol = sturdy.solve(os.path.join(ROOT, "tasks", name + ".ron"))
        for strategy in ("non-robust", "robust"):
            runs = latencies(sol, strategy)
            t = np.array([s for s, _ in runs])
            ok = sum(st in ("Optimal", "Acceptable") for _, st in runs)
            print("| %s | %s | %d | %d | %.0f ms | %.0f ms | %.0f ms |" % (
                name, strategy, len(runs), ok, 1e3 * np.median(t), 1e3 * np.percentile(t, 90), 1e3 * t.max()))
            sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:] or TASKS)
