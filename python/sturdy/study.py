"""Monte-Carlo push studies in MuJoCo: survival rate against push magnitude, for plans of the
same task (plain and robust) under the same pushes, controllers and gains.

    python -m sturdy.study tasks/stand_shift.ron tasks/stand_shift_robust.ron \\
        --pushes 200 --controllers pd,qp --out results/study_stand

Each push is drawn from the seed: its magnitude uniform in [0, --max-force] N, its direction
uniform on the circle of the x-z plane (planar robots) or on the sphere (3D robots), its onset
uniform over the plan's duration, its duration uniform in [--min-duration, --max-duration] s. Every plan meets the same
pushes (paired comparison). The runs go to a process pool (--jobs, default: the CPU count) with a
progress bar. Written into --out:

- ``pushes.csv``: one row per run: the push, the plan's ρ at the push's knot and its CoM
  height, the verdicts (``upright``: not fallen; ``survived``: upright with every stance point
  held within the tolerance), why it failed, the largest slide and lift, the re-plan's status;
- ``survival.csv``: the rates per magnitude bin and direction sector (``all``, and the nearest
  axis: ``forward`` +x, ``backward``, ``up`` +z, ``down``, in 3D also ``left`` +y and
  ``right``), with their counts;
- ``survival.png`` and ``survival.svg``: survival against magnitude, one panel per controller;
- ``study.json``: the set-up (seed, ranges, gains, hold, tolerance) and per plan its mean ρ,
  CoM height range and the unpushed verdict.

``--hold-check H`` re-runs every push with the final pose held ``H`` s instead of ``--hold``,
writes those runs to ``pushes_hold_check.csv`` and counts the verdicts that change (the
evaluation window's effect; docs/closed_loop.md).
"""

import argparse
import csv
import json
import math
import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np

import sturdy

from . import sim

# The direction sectors: the nearest axis (x forward, y left, z up).
SECTORS = {"forward": (1, 0, 0), "backward": (-1, 0, 0), "left": (0, 1, 0), "right": (0, -1, 0),
           "up": (0, 0, 1), "down": (0, 0, -1)}
SECTORS_PLANAR = ("forward", "backward", "up", "down")


@dataclass(frozen=True)
class Sample:
    """One push: ``magnitude`` N from ``time`` s for ``duration`` s, along ``angle`` degrees
    from +x (towards +z on a planar robot; towards +y in 3D), in 3D raised ``elevation``
    degrees towards +z (None: planar)."""

    index: int
    magnitude: float
    angle: float
    time: float
    duration: float
    elevation: float = None

    def direction(self):
        """The unit direction: (x, z) planar, (x, y, z) in 3D."""
        a = math.radians(self.angle)
        if self.elevation is None:
            return (math.cos(a), math.sin(a))
        e = math.radians(self.elevation)
        return (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))

    def push(self):
        return sim.Push(time=self.time, force=tuple(self.magnitude * x for x in self.direction()),
                        duration=self.duration)

    def sector(self):
        """The direction sector: the nearest axis (forward, backward, up, down; in 3D also left,
        right)."""
        d = self.direction()
        if len(d) == 2:
            d = (d[0], 0.0, d[1])
        names = SECTORS_PLANAR if self.elevation is None else SECTORS
        return max(names, key=lambda s: float(np.dot(SECTORS[s], d)))


def samples(n, seed, duration, max_force=400.0, durations=(0.05, 0.3), spatial=False):
    """``n`` pushes for plans lasting ``duration`` s, drawn from ``seed`` (the same list for the
    same arguments). ``spatial``: directions uniform on the sphere (3D robots), else on the
    circle of the x-z plane."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        magnitude, angle = float(rng.uniform(0.0, max_force)), float(rng.uniform(0.0, 360.0))
        time, length = float(rng.uniform(0.0, duration)), float(rng.uniform(*durations))
        # Uniform on the sphere: the sine of the elevation uniform in [-1, 1].
        elevation = math.degrees(math.asin(rng.uniform(-1.0, 1.0))) if spatial else None
        out.append(Sample(i, magnitude, angle, time, length, elevation))
    return out


@dataclass(frozen=True)
class Item:
    """One run: a plan (task file), a controller with its gains, a push (None: unpushed), with
    or without re-planning."""

    task: str
    controller: str
    kp: float
    kd: float
    replan: bool
    latency: float
    sample: object
    hold: float
    tolerance: float


_SOLUTIONS = {}


def _solution(path):
    """The plan of a task file and its exact ρ per knot, computed once per worker process."""
    if path not in _SOLUTIONS:
        sol = sturdy.solve(path)
        _SOLUTIONS[path] = (sol, sol.metric())
    return _SOLUTIONS[path]


def run_item(item):
    """Executes one item; returns its row of pushes.csv."""
    sol, rho = _solution(item.task)
    push = item.sample.push() if item.sample is not None else None
    run = sim.track(sol, push=push, controller=item.controller, kp=item.kp, kd=item.kd,
                    hold=item.hold, tolerance=item.tolerance,
                    replan=sim.Replan(latency=item.latency) if item.replan and push is not None else None)
    s = item.sample
    k = int(np.searchsorted(sol.t, s.time, side="right")) - 1 if s is not None else 0
    row = {
        "plan": sol.task.name,
        "controller": item.controller,
        "replan": "non-robust" if item.replan else "none",
        "push": s.index if s is not None else -1,
        "magnitude": s.magnitude if s is not None else 0.0,
        "angle": s.angle if s is not None else 0.0,
        "elevation": s.elevation if s is not None and s.elevation is not None else "",
        "sector": s.sector() if s is not None else "",
        "time": s.time if s is not None else 0.0,
        "duration": s.duration if s is not None else 0.0,
        "knot": k,
        "rho": float(rho[k]),
        "upright": int(not run.fell),
        "survived": int(run.survived),
        "failure": run.failure or "",
        "max_slip_mm": 1e3 * run.max_slip,
        "max_lift_mm": 1e3 * run.max_lift,
        "replan_status": run.replans[0][2] if run.replans else "",
        "replan_latency_s": run.replans[0][3] if run.replans else 0.0,
    }
    return row


def _pool_map(items, jobs, label):
    """Runs ``items`` on ``jobs`` processes with a progress bar; rows in the items' order."""
    from tqdm import tqdm

    rows = [None] * len(items)
    # Spawned, not forked: a forked child inherits the solver's thread pool without its threads
    # and blocks on its first solve.
    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(run_item, it): i for i, it in enumerate(items)}
        for f in tqdm(as_completed(futures), total=len(items), desc=label, unit="run", file=sys.stderr):
            rows[futures[f]] = f.result()
    return rows


def survival_table(rows, bin_width):
    """Survival and upright rates per (plan, controller, re-plan, sector, magnitude bin)."""
    groups = {}
    for r in rows:
        if r["push"] < 0:
            continue
        b = int(r["magnitude"] // bin_width)
        for sector in ("all", r["sector"]):
            groups.setdefault((r["plan"], r["controller"], r["replan"], sector, b), []).append(r)
    out = []
    for (plan, ctl, rp, sector, b), rs in sorted(groups.items()):
        out.append({"plan": plan, "controller": ctl, "replan": rp, "sector": sector,
                    "magnitude_from": b * bin_width, "magnitude_to": (b + 1) * bin_width,
                    "pushes": len(rs), "survived": sum(r["survived"] for r in rs),
                    "upright": sum(r["upright"] for r in rs),
                    "survival_rate": sum(r["survived"] for r in rs) / len(rs),
                    "upright_rate": sum(r["upright"] for r in rs) / len(rs)})
    return out


def plot(table, path_stem, title):
    """survival.png and .svg: survival rate (solid) and upright rate (dotted) against push
    magnitude, over all directions, one panel per controller, one colour per plan (the lighter
    shade and square markers with re-planning)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in table if r["sector"] == "all"]
    controllers = sorted({r["controller"] for r in rows})
    plans = sorted({r["plan"] for r in rows})
    fig, axes = plt.subplots(1, len(controllers), figsize=(4.2 * len(controllers), 3.4), sharey=True,
                             squeeze=False)
    colours = plt.get_cmap("tab20")
    for ax, ctl in zip(axes[0], controllers):
        for i, plan in enumerate(plans):
            for rp in ("none", "non-robust"):
                rs = sorted((r for r in rows if (r["controller"], r["plan"], r["replan"]) == (ctl, plan, rp)),
                            key=lambda r: r["magnitude_from"])
                if not rs:
                    continue
                x = [0.5 * (r["magnitude_from"] + r["magnitude_to"]) for r in rs]
                colour = colours(2 * i + (rp != "none"))
                label = plan + (" + re-plan" if rp != "none" else "")
                ax.plot(x, [r["survival_rate"] for r in rs], "-" + ("s" if rp != "none" else "o"), ms=3.5,
                        color=colour, label=label)
                ax.plot(x, [r["upright_rate"] for r in rs], ":", color=colour, lw=1.2)
        ax.set_title("%s controller" % ctl)
        ax.set_xlabel("push magnitude [N]")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("survival rate (dotted: upright)")
    axes[0][-1].legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    for ext in ("png", "svg"):
        tmp = "%s.tmp.%s" % (path_stem, ext)
        fig.savefig(tmp, dpi=200)
        os.replace(tmp, "%s.%s" % (path_stem, ext))
    plt.close(fig)


def _write_csv(path, rows):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m sturdy.study", description=__doc__.split("\n\n")[0])
    p.add_argument("tasks", nargs="+", help="task files (RON), e.g. a plain and a robust plan of one task")
    p.add_argument("--pushes", type=int, default=200, help="pushes per plan and controller")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--max-force", type=float, default=400.0, help="largest push magnitude (N)")
    p.add_argument("--min-duration", type=float, default=0.05)
    p.add_argument("--max-duration", type=float, default=0.3)
    p.add_argument("--controllers", default="pd,qp", help="comma-separated: pd, qp")
    p.add_argument("--kp", type=float, default=400.0, help="stiffness of both controllers")
    p.add_argument("--kd", type=float, default=40.0, help="damping of both controllers")
    p.add_argument("--pd-kp", type=float, default=None,
                   help="joint PD's stiffness (N m/rad) where it differs from --kp (solo12: its light legs)")
    p.add_argument("--pd-kd", type=float, default=None, help="joint PD's damping where it differs from --kd")
    p.add_argument("--replan", action="store_true", help="also the QP controller with re-planning in the loop")
    p.add_argument("--replan-latency", type=float, default=0.01,
                   help="s from a push's onset to the re-plan's tracking (default: the 10 ms target; "
                        "python/benches/replan_latency.py measures the real one)")
    p.add_argument("--hold", type=float, default=2.0, help="final pose held after the plan (s)")
    p.add_argument("--hold-check", type=float, default=None, help="re-run every push with this hold and count changed verdicts")
    p.add_argument("--tolerance", type=float, default=0.005, help="largest slide or lift of a stance point (m)")
    p.add_argument("--bin", type=float, default=50.0, help="magnitude bin width of survival.csv (N)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out", required=True, help="output folder (created; must not hold another study)")
    a = p.parse_args(argv)
    controllers = [c for c in a.controllers.split(",") if c]
    for c in controllers:
        if c not in ("pd", "qp"):
            p.error("--controllers: %r is not pd or qp" % c)
    tasks = [os.path.abspath(t) for t in a.tasks]
    for t in tasks:
        if not os.path.isfile(t):
            p.error("%s: no such task file" % t)
    if os.path.exists(os.path.join(a.out, "pushes.csv")):
        p.error("%s already holds a study (pushes.csv); choose another --out" % a.out)
    os.makedirs(a.out, exist_ok=True)
    sols = {t: sturdy.solve(t) for t in tasks}
    for t, s in sols.items():
        if not s.success:
            p.error("%s: the plan is %s, not executable" % (t, s.status))
    duration = min(s.t[-1] for s in sols.values())
    dims = {s.task.force_dim for s in sols.values()}
    if len(dims) != 1:
        p.error("the tasks mix planar and 3D robots; a study pushes them alike")
    pushes = samples(a.pushes, a.seed, duration, a.max_force, (a.min_duration, a.max_duration),
                     spatial=dims == {3})
    modes = [(c, False) for c in controllers] + ([("qp", True)] if a.replan else [])
    gains = {"qp": (a.kp, a.kd), "pd": (a.pd_kp if a.pd_kp is not None else a.kp,
                                        a.pd_kd if a.pd_kd is not None else a.kd)}

    def items(hold, with_unpushed=True):
        out = []
        for t in tasks:
            for ctl, rp in modes:
                kp, kd = gains[ctl]
                if with_unpushed and not rp:
                    out.append(Item(t, ctl, kp, kd, False, 0.0, None, hold, a.tolerance))
                out += [Item(t, ctl, kp, kd, rp, a.replan_latency, s, hold, a.tolerance) for s in pushes]
        return out

    rows = _pool_map(items(a.hold), a.jobs, "pushes")
    _write_csv(os.path.join(a.out, "pushes.csv"), rows)
    table = survival_table(rows, a.bin)
    _write_csv(os.path.join(a.out, "survival.csv"), table)
    names = " / ".join(s.task.name for s in sols.values())
    pd_gains = "" if gains["pd"] == gains["qp"] else " (joint PD: kp %g, kd %g)" % gains["pd"]
    plot(table, os.path.join(a.out, "survival"), "%s: %d pushes up to %.0f N, kp %.0f, kd %.0f%s" % (
        names, a.pushes, a.max_force, a.kp, a.kd, pd_gains))
    summary = {"setup": {k: v for k, v in vars(a).items() if k != "tasks"}, "tasks": tasks, "plans": {}}
    for t, s in sols.items():
        height = next((n for n in ("base_z", "root_joint_z") if n in s.task.q_names), None)
        z = s.q[:, list(s.task.q_names).index(height)] if height else None
        unpushed = {r["controller"]: r["failure"] or "survived" for r in rows
                    if r["push"] < 0 and r["plan"] == s.task.name}
        summary["plans"][s.task.name] = {
            "mean_rho": float(np.mean(s.metric())),
            "base_height": [float(z.min()), float(z.max())] if z is not None else None,
            "unpushed": unpushed,
        }
    if a.hold_check is not None:
        longer = _pool_map(items(a.hold_check, with_unpushed=False), a.jobs, "hold %.1f s" % a.hold_check)
        _write_csv(os.path.join(a.out, "pushes_hold_check.csv"), longer)
        pushed = [r for r in rows if r["push"] >= 0]
        changed = [(r["plan"], r["controller"], r["replan"], r["push"]) for r, r2 in zip(pushed, longer)
                   if (r["survived"], r["upright"]) != (r2["survived"], r2["upright"])]
        summary["hold_check"] = {"hold": a.hold_check, "runs": len(pushed), "changed": len(changed),
                                 "changed_runs": changed}
        print("hold %.1f s against %.1f s: %d of %d verdicts changed" % (a.hold_check, a.hold, len(changed), len(pushed)))
    tmp = os.path.join(a.out, "study.json.tmp")
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=1)
    os.replace(tmp, os.path.join(a.out, "study.json"))
    _print_summary(table, summary)
    print("results in %s" % a.out)
    return 0


def _print_summary(table, summary):
    """Per plan and controller: the survival rate overall and per sector."""
    keys = sorted({(r["plan"], r["controller"], r["replan"]) for r in table})
    present = {r["sector"] for r in table}
    sectors = ["all"] + [x for x in SECTORS if x in present]
    print("%-28s %-4s %-10s " % ("plan", "ctl", "re-plan") + " ".join("%8s" % x for x in sectors) + "  mean rho")
    for plan, ctl, rp in keys:
        rates = []
        for sector in sectors:
            rs = [r for r in table if (r["plan"], r["controller"], r["replan"], r["sector"]) == (plan, ctl, rp, sector)]
            n = sum(r["pushes"] for r in rs)
            rates.append("%7.0f%%" % (100.0 * sum(r["survived"] for r in rs) / n) if n else "       -")
        print("%-28s %-4s %-10s %s  %.0f N" % (plan, ctl, rp, " ".join(rates), summary["plans"][plan]["mean_rho"]))


if __name__ == "__main__":
    sys.exit(main())
