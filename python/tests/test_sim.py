"""The closed-loop execution in MuJoCo (sturdy.sim): an unpushed plan is tracked with its stance
points where the plan has them, and the verdict separates a small push from a large one."""

import os

import pytest

import sturdy

sim = pytest.importorskip("sturdy.sim", reason="needs MuJoCo (pip install mujoco)")

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


@pytest.fixture(scope="module")
def stand():
    return sturdy.solve(os.path.join(ROOT, "tasks", "stand_shift.ron"))


def test_the_model_has_the_tasks_coordinates_and_contact_spheres(stand):
    model, spheres = sim.build_model(stand.task)
    assert model.nq == len(stand.task.q_names)
    assert sorted(spheres) == sorted(stand.task.contacts)
    assert all(g >= 0 for g in spheres.values())


def test_the_model_has_the_urdfs_bodies_for_the_fall_check(stand):
    model, _ = sim.build_model(stand.task)
    names = {model.geom(i).name for i in range(model.ngeom)}
    # The planar biped's visual boxes and cylinders, but not its feet (they touch by spheres).
    assert {"body_upper_body", "body_l_thigh", "body_l_shank", "body_r_shank"} <= names
    assert not any(n.startswith("body_") and "foot" in n for n in names)
    # Massless: the URDF's inertial elements keep the robot's mass (plus the 1e-6 kg MuJoCo
    # gives each massless link).
    assert abs(model.body_subtreemass[0] - 80.0) < 1e-4


def test_the_unpushed_plan_stays_upright_with_its_feet_in_place(stand):
    run = sim.track(stand, hold=1.0)
    assert run.survived, run.failure
    assert run.max_slip < 1e-3 and run.max_lift < 1e-3
    # The recorded motion ends at the plan's end plus the hold.
    assert abs(run.t[-1] - (stand.t[-1] + 1.0)) < 0.01


def test_a_small_push_is_survived_and_a_large_one_is_not(stand):
    small = sim.track(stand, push=sim.Push(time=0.5, force=(30.0, 0.0), duration=0.1), hold=1.0)
    assert small.survived, small.failure
    large = sim.track(stand, push=sim.Push(time=0.5, force=(500.0, 0.0), duration=0.1), hold=1.0)
    assert not large.survived and "stance point" in large.slipped


def test_the_qp_controller_rejects_a_push_joint_pd_does_not(stand):
    push = sim.Push(time=0.5, force=(120.0, 0.0), duration=0.1)
    qp = sim.track(stand, push=push, controller="qp", hold=1.5)
    assert qp.survived, qp.failure
    pd = sim.track(stand, push=push, hold=1.5)
    assert not pd.survived
    with pytest.raises(ValueError, match="controller"):
        sim.track(stand, controller="lqr")


def test_a_robot_knocked_over_is_seen_to_fall(stand):
    run = sim.track(stand, push=sim.Push(time=0.3, force=(-1500.0, 0.0), duration=0.3), hold=1.0)
    assert run.fell and ("fell below" in run.failure or "touched the ground" in run.failure)
    assert run.t[-1] < stand.t[-1] + 1.0  # the run stops at the fall


def test_the_plan_is_replanned_in_the_loop_at_the_push(stand):
    push = sim.Push(time=0.41, force=(120.0, 0.0), duration=0.1)
    run = sim.track(stand, push=push, controller="qp", hold=1.0, replan=sim.Replan(latency=0.01))
    assert len(run.replans) == 1
    onset, knot, status, latency = run.replans[0]
    # The first knot at or after the onset (knots every 20 ms), the given latency.
    assert (onset, knot, latency) == (0.41, 21, 0.01)
    assert status == "Optimal"
    assert run.survived, run.failure
    plain = sim.track(stand, push=push, controller="qp", hold=1.0)
    assert not plain.replans


class _RobotTask:
    """The parts of a task that the MuJoCo model reads, for a robot without a task file."""

    def __init__(self, urdf, base):
        robot = sturdy.Robot(urdf, base=base)
        self.robot, self.urdf = robot, urdf
        self.q_names, self.v_names = robot.q_names, robot.v_names
        self.contact_points, self.friction = [], 0.7


@pytest.mark.parametrize("base", ["free-flyer", "euler-zyx", "planar"])
def test_mujocos_coordinates_move_the_robot_as_sturdys_do(base):
    """Oracle: sturdy's own dynamics. At random states mapped to MuJoCo's coordinates, MuJoCo's
    centre of mass, its velocity and the inverse dynamics equal sturdy's."""
    import mujoco
    import numpy as np

    from sturdy.coordinates import rotation

    task = _RobotTask(os.path.join(ROOT, "robots", "biped3d.urdf"), base)
    model, _ = sim.build_model(task)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT  # no ground, no joint limits
    coords = sim.Coordinates(task, model)
    data, rng = mujoco.MjData(model), np.random.default_rng(7)
    robot = task.robot
    for _ in range(5):
        q = robot.neutral() + rng.uniform(-0.5, 0.5, robot.nq)
        if base == "free-flyer":
            q[3:7] /= np.linalg.norm(q[3:7])
        v, a = rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)
        data.qpos[:], data.qvel[:], data.qacc[:] = coords.qpos(q), coords.qvel(q, v), coords.qacc(q, v, a)
        mujoco.mj_inverse(model, data)
        mujoco.mj_subtreeVel(model, data)
        assert np.allclose(coords.q(data.qpos), q, atol=1e-15)
        assert np.abs(data.subtree_com[0] - robot.center_of_mass(q)).max() < 1e-6
        assert np.abs(data.subtree_linvel[0] - robot.com_jacobian(q) @ v).max() < 1e-6
        tau, mj = robot.rnea(q, v, a), data.qfrc_inverse.copy()
        if base == "free-flyer":  # the base's force: MuJoCo's in the world frame
            mj[:3] = rotation(q[3:7]).T @ mj[:3]
        scale = 1 + np.abs(tau).max()
        assert np.abs(mj[coords.mv] - tau[coords.iv]).max() < 1e-6 * scale
        if base == "free-flyer":
            assert np.abs(mj[:6] - tau[:6]).max() < 1e-6 * scale
        # The difference of two configurations moves one onto the other.
        q_ref = q + rng.uniform(-0.01, 0.01, robot.nq)
        if base == "free-flyer":
            q_ref[3:7] /= np.linalg.norm(q_ref[3:7])
        moved = data.qpos.copy()
        mujoco.mj_integratePos(model, moved, coords.error(q_ref, data.qpos), 1.0)
        assert np.abs(coords.q(moved) - q_ref).max() < 1e-4  # to second order in the step


@pytest.fixture(scope="module")
def biped3d():
    return sturdy.solve(os.path.join(ROOT, "tasks", "biped3d_weight_shift.ron"))


def test_a_free_flyer_plan_is_tracked_with_its_feet_in_place(biped3d):
    run = sim.track(biped3d, controller="qp", hold=0.5)
    assert run.survived, run.failure
    assert run.max_slip < 1e-3 and run.max_lift < 1e-3
    assert run.q.shape[1] == len(biped3d.task.q_names)
    # The torso moved 5 cm to the left, as planned.
    y = list(biped3d.task.q_names).index("root_joint_y")
    assert abs(run.q[-1, y] - biped3d.q[-1, y]) < 5e-3


def test_a_sideways_push_on_the_3d_biped_is_survived_small_and_not_large(biped3d):
    small = sim.track(biped3d, push=sim.Push(time=0.4, force=(0.0, 40.0, 0.0), duration=0.1),
                      controller="qp", hold=1.0)
    assert small.survived, small.failure
    large = sim.track(biped3d, push=sim.Push(time=0.4, force=(0.0, 1500.0, 0.0), duration=0.2),
                      controller="qp", hold=1.0)
    assert not large.survived


def test_gains_too_stiff_for_the_robot_are_reported_not_scored_as_a_fall():
    solo = sturdy.solve(os.path.join(ROOT, "tasks", "solo12_stand_shift.ron"))
    # Refused before the run (solo12's knees move 0.54 g m²: kd <= 1.08 at 0.5 ms) ...
    with pytest.raises(ValueError, match="kd 40 is too high for joint .*KFE"):
        sim.track(solo, controller="pd", kp=400.0, kd=40.0, hold=0.2)
    # ... and, when a stiffness alone makes it diverge, stopped with the gains named.
    with pytest.raises(sim.Diverged, match="gains kp 2e\\+07, kd 0.1 are too high"):
        sim.track(solo, controller="pd", kp=2e7, kd=0.1, hold=0.2)
    assert sim.track(solo, controller="pd", kp=10.0, kd=0.5, hold=0.5).survived
    run = sim.track(solo, controller="qp", hold=0.5)
    assert run.survived and run.max_slip < 1e-3, run.failure
