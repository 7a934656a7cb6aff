"""sturdy from Python: trajectories for legged robots that stay upright when pushed.

Tasks are the command line's RON files; a solve runs the pipeline the task names (for robust
tasks the thesis's three stages) and returns the trajectory as numpy arrays::

    import sturdy
    sol = sturdy.solve("tasks/stand_shift.ron")
    sol.status, sol.q.shape, sol.forces["l_heel"].shape

A robot loads from its URDF and evaluates the rigid-body algorithms on numpy arrays::

    robot = sturdy.Robot("robots/planar_biped.urdf")
    tau = robot.rnea(robot.neutral(), v, a)

Errors of sturdy's own (a task file, a URDF) raise :class:`SturdyError` with the command line's
message; arrays of the wrong length or with NaN raise :class:`ValueError`. The solver's log goes
to :mod:`logging` (``logging.basicConfig(level=logging.INFO)`` shows the iterations).
"""

from ._sturdy import Robot, Solution, SturdyError, Task, solve


def load_task(path):
    """Reads and checks the task file at ``path`` (the same as :meth:`Task.load`)."""
    return Task.load(path)


__all__ = ["Robot", "Solution", "SturdyError", "Task", "load_task", "solve"]
