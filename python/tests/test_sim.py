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


def test_the_unpushed_plan_stays_upright_with_its_feet_in_place(stand):
    run = sim.track(stand, hold=1.0)
    assert not run.fell, run.failure
    assert run.max_slip < 1e-3 and run.max_lift < 1e-3
    # The recorded motion ends at the plan's end plus the hold.
    assert abs(run.t[-1] - (stand.t[-1] + 1.0)) < 0.01


def test_a_small_push_is_survived_and_a_large_one_is_not(stand):
    small = sim.track(stand, push=sim.Push(time=0.5, force=(30.0, 0.0), duration=0.1), hold=1.0)
    assert not small.fell, small.failure
    large = sim.track(stand, push=sim.Push(time=0.5, force=(500.0, 0.0), duration=0.1), hold=1.0)
    assert large.fell and "stance point" in large.failure


def test_the_qp_controller_rejects_a_push_joint_pd_does_not(stand):
    push = sim.Push(time=0.5, force=(120.0, 0.0), duration=0.1)
    qp = sim.track(stand, push=push, controller="qp", kp=100.0, kd=20.0, hold=1.5)
    assert not qp.fell, qp.failure
    pd = sim.track(stand, push=push, hold=1.5)
    assert pd.fell
    with pytest.raises(ValueError, match="controller"):
        sim.track(stand, controller="lqr")
