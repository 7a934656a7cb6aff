"""Pushes of growing magnitude on a tracked plan in MuJoCo (sturdy.sim), one line per push:
the verdict, the largest slide and lift of a stance point. Also the unpushed walk.

    python python/examples/push_ladder.py [TASK ...]      # default: tasks/stand_shift.ron
"""

import os
import sys

import sturdy
import sturdy.sim as sim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


# The controllers, at equal gains (the QP's on the base's coordinates too).
CONTROLLERS = [("pd", dict(kp=400.0, kd=40.0)), ("qp", dict(kp=400.0, kd=40.0))]


def ladder(sol, controller, gains, forces=(30.0, 60.0, 120.0, 250.0, 500.0), at=0.5, duration=0.1):
    print("%s (%s), %s kp %.0f, kd %.0f:" % (sol.task.name, sol.status, controller, gains["kp"], gains["kd"]))
    run = sim.track(sol, controller=controller, **gains)
    print("  no push: %s; stance points within %.2f mm" % (
        run.failure or "upright", 1e3 * max(run.max_slip, run.max_lift)))
    if not run.survived:
        return
    for f in forces:
        run = sim.track(sol, push=sim.Push(time=at, force=(f, 0.0), duration=duration),
                        controller=controller, **gains)
        verdict = run.failure or "survived"
        print("  %5.0f N along +x at %.2f s for %.2f s: %s" % (f, at, duration, verdict))


if __name__ == "__main__":
    for path in sys.argv[1:] or [os.path.join(ROOT, "tasks", "stand_shift.ron")]:
        sol = sturdy.solve(path)
        for controller, gains in CONTROLLERS:
            ladder(sol, controller, gains)
