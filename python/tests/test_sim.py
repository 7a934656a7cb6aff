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
