"""The plan between knots (sturdy.reference): each scheme's interpolant meets the solver's next
knot (the collocation defects, solved to tolerance, are the oracle), and its derivatives are
the plan's own velocities and accelerations where the scheme's polynomials say so."""

import json
import os

import numpy as np
import pytest

import sturdy
from sturdy.reference import SCHEMES, Reference

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TASK = os.path.join(ROOT, "tasks", "stand_shift.ron")


@pytest.fixture(scope="module", params=SCHEMES)
def plan(request):
    with open(TASK) as f:
        text = f.read()
    text = text.replace('name: "stand_shift",', 'name: "stand_shift", scheme: %s,' % request.param, 1)
    if request.param == "HermiteSimpson":
        # Hermite-Simpson takes 539 iterations at 51 knots (83 s), 5 s at 26.
        text = text.replace("knots: 51,", "knots: 26,", 1)
    sol = sturdy.solve(sturdy.Task.from_ron(text, TASK))
    assert sol.success, sol.status
    return request.param, sol, Reference(sol)


def test_the_interpolant_starts_at_one_knot_and_ends_at_the_next(plan):
    scheme, sol, ref = plan
    assert ref.scheme == scheme
    for k in range(0, len(sol.t) - 1, 7):
        q, v, _, _, _, j = ref.at(sol.t[k])
        assert j == k
        assert np.array_equal(q, sol.q[k]) and np.array_equal(v, sol.v[k])
        q, v, _, _, _, j = ref.at(sol.t[k + 1] - 1e-12)
        assert j == k
        # The defects hold to the solver's tolerance (and the stabilising correction, |Gᵀμ| of
        # a few 1e-6, under the trapezoidal schemes).
        assert np.abs(q - sol.q[k + 1]).max() < 1e-5, scheme
        assert np.abs(v - sol.v[k + 1]).max() < 1e-5, scheme


def test_the_velocity_is_the_derivative_of_the_interpolated_position_where_the_scheme_says(plan):
    scheme, sol, ref = plan
    eps = 1e-6
    for k in range(0, len(sol.t) - 1, 5):
        t = 0.5 * (sol.t[k] + sol.t[k + 1])
        q_dot = (ref.at(t + eps)[0] - ref.at(t - eps)[0]) / (2 * eps)
        v_dot = (ref.at(t + eps)[1] - ref.at(t - eps)[1]) / (2 * eps)
        _, v, a, _, _, _ = ref.at(t)
        # v' = a under every scheme; q' = v where q's polynomial is v's integral.
        assert np.abs(v_dot - a).max() < 1e-5 * (1 + np.abs(a).max()), scheme
        if scheme in ("ConstantAcceleration", "SecondOrderTrapezoidal"):
            assert np.abs(q_dot - v).max() < 1e-6 * (1 + np.abs(v).max()), scheme


def test_constant_acceleration_holds_the_knots_torques_and_forces_over_the_interval(plan):
    scheme, sol, ref = plan
    if scheme != "ConstantAcceleration":
        pytest.skip("zero-order hold: ConstantAcceleration only")
    k = 10
    t = sol.t[k] + 0.7 * (sol.t[k + 1] - sol.t[k])
    _, _, a, u, lam, _ = ref.at(t)
    assert np.array_equal(a, sol.a[k]) and np.array_equal(u, sol.u[k])
    assert np.array_equal(lam[:2], sol.forces[sol.task.contact_points[0][0]][k])


def test_after_the_plan_the_final_pose_is_held_at_rest(plan):
    _, sol, ref = plan
    q, v, a, u, _, k = ref.at(sol.t[-1] + 1.0)
    assert k == len(sol.t) - 1
    assert np.array_equal(q, sol.q[-1]) and not v.any() and not a.any()
    assert np.array_equal(u, sol.u[-1])


def test_a_free_flyer_moves_on_se3_and_meets_the_next_knot():
    """Oracle: the solver's configuration defect on SE(3) (to its tolerance), and Pinocchio's
    integrate convention (the body-frame step: p + R V(ω) ν)."""
    from sturdy.coordinates import integrate, rotation

    sol = sturdy.solve(os.path.join(ROOT, "tasks", "biped3d_weight_shift.ron"))
    ref = Reference(sol)
    assert ref.free
    for k in range(0, len(sol.t) - 1, 6):
        q, _, _, _, _, _ = ref.at(sol.t[k + 1] - 1e-12)
        assert np.abs(q - sol.q[k + 1]).max() < 1e-5
        q_mid = ref.at(0.5 * (sol.t[k] + sol.t[k + 1]))[0]
        assert abs(np.linalg.norm(q_mid[3:7]) - 1.0) < 1e-12
    # A pure translation in the body frame; a rotation by π/2 about z, then a step along x.
    q0 = np.zeros(7 + 12)
    q0[6] = 1.0
    xi = np.zeros(18)
    xi[0] = 1.0
    assert np.allclose(integrate(q0, xi, True)[:3], [1.0, 0.0, 0.0])
    xi[:] = 0.0
    xi[5] = np.pi / 2
    turned = integrate(q0, xi, True)
    assert np.allclose(rotation(turned[3:7]) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    xi[:] = 0.0
    xi[0] = 1.0
    assert np.allclose(integrate(turned, xi, True)[:3], [0.0, 1.0, 0.0])


def test_an_interval_into_a_plastic_impact_ends_at_the_velocity_before_it():
    """Oracle: the solver's v defects into the impact knots, which end at v⁻ (trapezoidal: q's
    polynomial too, whose defect also carries the stabilising correction, up to 1e-3 where the
    stance foot rolls); the knot itself holds the velocity after the impact."""
    path = os.path.join(ROOT, "tasks", "walk_step_impact.ron")
    with open(path) as f:
        text = f.read().replace("touch_down: Impact,", "touch_down: Impact, scheme: Trapezoidal,", 1)
    sol = sturdy.solve(sturdy.Task.from_ron(text, path))
    assert sol.success, sol.status
    ref = Reference(sol)
    impacts = json.loads(sol.json())["impacts"]
    assert len(impacts) == 2
    for k in impacts:
        q, v, _, _, _, _ = ref.at(sol.t[k] - 1e-12)
        assert np.abs(q - sol.q[k]).max() < 2e-3
        assert np.abs(v - ref.v_end[k]).max() < 1e-6
        assert np.abs(v - sol.v[k]).max() > 1e-2  # the jump
        assert np.array_equal(ref.at(sol.t[k])[1], sol.v[k])
