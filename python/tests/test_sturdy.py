"""Tests of the Python bindings: shapes against the task, the same bits as the command line and
as the Rust crate, physical identities of the dynamics, and the errors bad input gets."""

import json
import math
import os
import subprocess
import tempfile

import numpy as np
import pytest

import sturdy

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
STAND = os.path.join(ROOT, "tasks", "stand_shift.ron")
BIPED = os.path.join(ROOT, "robots", "planar_biped.urdf")
BIPED3D = os.path.join(ROOT, "robots", "biped3d.urdf")


def cargo(*args):
    """Runs cargo in the repository (release build) and returns its stdout."""
    done = subprocess.run(
        ["cargo", *args], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


@pytest.fixture(scope="module")
def stand():
    return sturdy.load_task(STAND), sturdy.solve(STAND)


def test_a_solve_returns_arrays_shaped_as_the_task(stand):
    task, sol = stand
    n = len(task.times)
    assert sol.status == "Optimal" and sol.success
    assert sol.t.shape == (n,)
    assert sol.q.shape == (n, len(task.q_names))
    assert sol.v.shape == sol.a.shape == (n, len(task.v_names))
    assert sol.u.shape == (n, len(task.u_names))
    assert sorted(sol.forces) == sorted(task.contacts)
    for f in sol.forces.values():
        assert f.shape == (n, task.force_dim)
    # A plain task has no robustness columns; the solution's times are the task's.
    assert sol.rho is None and sol.suf_direction is None
    np.testing.assert_array_equal(sol.t, task.times)
    stages = json.loads(sol.json())["stages"]
    assert [s["name"] for s in stages] == ["trajectory"]


def test_the_arrays_are_the_csv_columns(stand):
    task, sol = stand
    lines = sol.csv().strip().split("\n")
    header = lines[0].split(",")
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    col = {name: rows[:, i] for i, name in enumerate(header)}
    for j, name in enumerate(task.q_names):
        np.testing.assert_array_equal(sol.q[:, j], col["q." + name])
    for j, name in enumerate(task.u_names):
        np.testing.assert_array_equal(sol.u[:, j], col["u." + name])
    np.testing.assert_array_equal(sol.forces["l_heel"][:, 1], col["lambda.l_heel.z"])


def test_a_solve_from_python_equals_the_command_lines_to_the_bit(stand):
    _, sol = stand
    with tempfile.TemporaryDirectory() as out:
        cargo("run", "--release", "-q", "--", "solve", STAND, "--no-plots", "--out", out)
        with open(os.path.join(out, "trajectory.csv")) as f:
            assert f.read() == sol.csv()
        with open(os.path.join(out, "result.json")) as f:
            cli = json.load(f)
    mine = json.loads(sol.json())
    for key in ("status", "trajectory", "check", "bounds", "stance"):
        assert mine[key] == cli[key], key
    assert [s["iterations"] for s in mine["stages"]] == [s["iterations"] for s in cli["stages"]]


def test_a_replan_after_a_push_equals_sturdy_disturb_to_the_bit(stand):
    _, sol = stand
    re = sol.replan(10, [30.0, 0.0], duration="knot", strategy="non-robust")
    assert re.success
    # The re-plan covers the knots from the push on and starts from the reference's state.
    np.testing.assert_array_equal(re.t, sol.t[10:])
    np.testing.assert_array_equal(re.q[0], sol.q[10])
    np.testing.assert_array_equal(re.v[0], sol.v[10])
    assert re.task.name == sol.task.name
    with tempfile.TemporaryDirectory() as out:
        cargo(
            "run", "--release", "-q", "--", "disturb", STAND, "--knot", "10", "--direction", "1,0",
            "--magnitude", "30", "--duration", "knot", "--strategy", "non-robust", "--out", out,
        )
        with open(os.path.join(out, "trajectory.csv")) as f:
            assert f.read() == re.csv()
    with pytest.raises(ValueError, match="knot 51: the trajectory has 51 knots"):
        sol.replan(51, [30.0, 0.0])
    with pytest.raises(ValueError, match="force: length 3"):
        sol.replan(10, [30.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="strategy"):
        sol.replan(10, [30.0, 0.0], strategy="robustly")
    # A push over a number of knots: one knot is "knot"; more differ from it and from "held".
    assert sol.replan(10, [30.0, 0.0], duration=1, strategy="non-robust").csv() == re.csv()
    four = sol.replan(10, [30.0, 0.0], duration=4, strategy="non-robust")
    held = sol.replan(10, [30.0, 0.0], strategy="non-robust")
    assert four.success and four.csv() not in (re.csv(), held.csv())
    for bad in (0, -2, "twice", 1.5):
        with pytest.raises(ValueError, match="duration"):
            sol.replan(10, [30.0, 0.0], duration=bad)


def test_the_metric_of_a_plan_is_its_exact_suf_radius(stand):
    _, sol = stand
    rho = sol.metric()
    assert rho.shape == sol.t.shape and (rho > 0).all()
    # The robust pipeline's own ρ is the same exact metric of its trajectory.
    robust = sturdy.solve(os.path.join(ROOT, "tasks", "stand_shift_robust.ron"))
    np.testing.assert_array_equal(robust.metric(), robust.rho)
    # Robust against plain: the thesis's comparison (stand_shift_robust's ρ ≈ 300 N, the plain 57).
    assert robust.rho.mean() > 4 * rho.mean()


def test_a_task_from_ron_text_equals_the_file():
    with open(STAND) as f:
        text = f.read()
    task = sturdy.Task.from_ron(text, STAND)
    assert task.name == "stand_shift"
    np.testing.assert_array_equal(sturdy.solve(task).q, sturdy.solve(STAND).q)
    with pytest.raises(sturdy.SturdyError, match=r"in_code.ron:1:5: Unexpected end of RON"):
        sturdy.Task.from_ron("Task(", os.path.join(ROOT, "tasks", "in_code.ron"))


def test_a_robust_task_returns_rho_and_the_suf_direction():
    path = os.path.join(ROOT, "tasks", "stand_shift_robust.ron")
    sol = sturdy.solve(sturdy.Task.load(path))
    n = len(sol.t)
    assert sol.success
    assert sol.rho.shape == (n,) and np.all(sol.rho > 0)
    assert sol.suf_direction.shape == (n, 2)
    # A direction of the x-z plane: unit length wherever ρ > 0.
    np.testing.assert_allclose(np.linalg.norm(sol.suf_direction, axis=1), 1.0, atol=1e-9)


def random_states(robot, rng, count):
    q = []
    for _ in range(count):
        qi = robot.neutral() + rng.uniform(-0.5, 0.5, robot.nq)
        q.append(qi)
    return [(qi, rng.normal(size=robot.nv), rng.normal(size=robot.nv), rng.normal(size=robot.nv)) for qi in q]


@pytest.mark.parametrize("urdf", [BIPED, BIPED3D])
def test_the_dynamics_equal_the_rust_crates_to_the_bit(urdf):
    robot = sturdy.Robot(urdf)
    if robot.nq != robot.nv:
        pytest.skip("a quaternion base: random q off the unit sphere")
    states = random_states(robot, np.random.default_rng(7), 5)
    text = "\n".join(" ".join(repr(float(x)) for x in np.concatenate(s)) for s in states)
    out = subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "sturdy-dynamics", "--example", "evaluate", "--", urdf],
        cwd=ROOT, input=text, capture_output=True, text=True, check=True,
    ).stdout.strip().split("\n")
    assert len(out) == len(states)
    for (q, v, a, tau), line in zip(states, out):
        rnea, aba, crba, com = ([float(x) for x in part.split()] for part in line.split(" | "))
        assert robot.rnea(q, v, a).tolist() == rnea
        assert robot.aba(q, v, tau).tolist() == aba
        assert robot.crba(q).ravel().tolist() == crba
        assert robot.center_of_mass(q).tolist() == com


def test_the_dynamics_satisfy_their_identities():
    robot = sturdy.Robot(BIPED)
    rng = np.random.default_rng(3)
    for q, v, a, _ in random_states(robot, rng, 5):
        m = robot.crba(q)
        # M is symmetric positive definite, and M a = rnea(q, 0, a) − rnea(q, 0, 0).
        np.testing.assert_allclose(m, m.T, atol=1e-12)
        assert np.all(np.linalg.eigvalsh(m) > 0)
        zero = np.zeros(robot.nv)
        np.testing.assert_allclose(m @ a, robot.rnea(q, zero, a) - robot.rnea(q, zero, zero), atol=1e-9)
        # ABA inverts RNEA.
        np.testing.assert_allclose(robot.aba(q, v, robot.rnea(q, v, a)), a, atol=1e-8)
        # The CoM Jacobian is the derivative of the CoM (central differences).
        jc, h = robot.com_jacobian(q), 1e-6
        fd = np.column_stack([
            (robot.center_of_mass(q + h * e) - robot.center_of_mass(q - h * e)) / (2 * h)
            for e in np.eye(robot.nq)
        ])
        np.testing.assert_allclose(jc, fd, atol=1e-7)
    # Moving the planar base along x moves a heel along x one for one.
    j = robot.frame_jacobian(robot.neutral(), "r_heel")
    assert j.shape == (6, robot.nv)
    assert j[0, robot.v_names.index("base_x")] == 1.0


def test_bad_input_raises_clear_exceptions():
    robot = sturdy.Robot(BIPED)
    q, v = robot.neutral(), np.zeros(robot.nv)
    with pytest.raises(ValueError, match="q: length 3 where the robot has 9"):
        robot.rnea([0.0, 0.0, 0.0], v, v)
    bad = v.copy()
    bad[2] = math.nan
    with pytest.raises(ValueError, match=r"a\[2\] is NaN"):
        robot.rnea(q, v, bad)
    with pytest.raises(ValueError, match="1-D array"):
        robot.crba("not numbers")
    with pytest.raises(ValueError, match="no frame"):
        robot.frame_jacobian(q, "l_hand")
    with pytest.raises(sturdy.SturdyError, match="no_such.urdf"):
        sturdy.Robot("no_such.urdf")
    with pytest.raises(sturdy.SturdyError, match="no_such.ron"):
        sturdy.solve("no_such.ron")
    with tempfile.NamedTemporaryFile("w", suffix=".ron", delete=False) as f:
        f.write('Task(name: "typo", duratoin: 1.0)')
    try:
        with pytest.raises(sturdy.SturdyError, match="duratoin"):
            sturdy.load_task(f.name)
    finally:
        os.unlink(f.name)


def test_the_solvers_log_goes_to_pythons_logging(caplog):
    import logging

    with caplog.at_level(logging.INFO):
        sturdy.solve(os.path.join(ROOT, "tasks", "cartpole_swingup.ron"))
    assert any("iter" in r.getMessage() and "objective" in r.getMessage() for r in caplog.records)
