"""Pushes of growing magnitude on a tracked plan in MuJoCo (sturdy.sim), one line per push:
the verdict, the largest slide and lift of a stance point. Also the unpushed walk.

    python python/examples/push_ladder.py [TASK ...]      # default: tasks/stand_shift.ron
"""

import os
import sys

import sturdy
import sturdy.sim as sim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def ladder(path, forces=(30.0, 60.0, 120.0, 250.0, 500.0), at=0.5, duration=0.1):
    sol = sturdy.solve(path)
    print("%s (%s), joint PD kp 400, kd 40:" % (sol.task.name, sol.status))
    run = sim.track(sol)
    print("  no push: %s" % (run.failure or "upright, stance points within %.2f mm" % (1e3 * max(run.max_slip, run.max_lift))))
    if run.fell:
        return
    for f in forces:
        run = sim.track(sol, push=sim.Push(time=at, force=(f, 0.0), duration=duration))
        verdict = run.failure or "survived"
        print("  %5.0f N along +x at %.2f s for %.2f s: %s" % (f, at, duration, verdict))


if __name__ == "__main__":
    for path in sys.argv[1:] or [os.path.join(ROOT, "tasks", "stand_shift.ron")]:
        ladder(path)
