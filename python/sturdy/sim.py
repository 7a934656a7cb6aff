"""A planned trajectory executed in MuJoCo: the robot from the task's URDF, its contact points as
small spheres with the task's friction on a ground plane, a tracking controller, pushes on the
torso, and the verdict a person would give (fallen, or a stance foot that slid or lifted).

    import sturdy, sturdy.sim
    sol = sturdy.solve("tasks/stand_shift.ron")
    run = sturdy.sim.track(sol, push=sturdy.sim.Push(time=0.5, force=(60.0, 0.0), duration=0.1))
    run.survived, run.fell, run.failure, run.max_slip

Needs the ``mujoco`` package (``pip install mujoco``). The model (:mod:`sturdy.mjmodel`) is
built from the URDF by MuJoCo's own importer, with the task's base: planar robots stay planar,
free-flyer tasks (the 3D biped, solo12) get a free joint.

Controllers: ``"pd"``, the planned torques fed forward plus joint PD on the actuated joints
towards the planned q and v (between knots as the plan's collocation scheme integrates them,
:mod:`sturdy.reference`), at every simulation step; ``"qp"``, inverse dynamics with the
planned contact forces (:class:`QpController`); either with re-planning in the loop
(:class:`Replan`). After the
plan's last knot the final pose is held for ``hold`` seconds (the planned final torques plus
the PD), so that a robot still falling when the plan ends is seen to fall.
"""

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .mjmodel import Coordinates, build_model, contact_point, sphere_gap  # noqa: F401 (Coordinates: public)
from .reference import Reference

try:
    import mujoco
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError("sturdy.sim needs MuJoCo: pip install mujoco") from e

__all__ = ["Diverged", "Push", "Replan", "Run", "QpController", "build_model", "track"]


# Faster than any joint or base of a legged robot moves: the simulation has diverged.
DIVERGED_SPEED = 1e3


class Diverged(RuntimeError):
    """MuJoCo's simulation blew up: the controller's gains are too high for the robot's
    inertias at the time step (joint PD at kp 100, kd 10 does this to the 3D biped at 0.5 ms
    once a foot is in the air: its ankle-roll joint moves 2.4 g m² of foot)."""


@dataclass
class Push:
    """A force on the torso (the base body, at its centre of mass): ``force`` in N (x, z on a
    planar robot; x, y, z in 3D), from ``time`` for ``duration`` seconds."""

    time: float
    force: Sequence[float]
    duration: float


@dataclass
class Replan:
    """Re-planning in the loop: at a push's onset the rest of the motion is re-planned by the
    Eq 37 re-plan (:meth:`sturdy.Solution.replan`), warm-started from the plan being tracked,
    with the push's force over the knots its duration covers from the first knot at or after
    its onset; the controller tracks the new plan from ``latency`` seconds after the onset.
    The push is measured at its onset (force and duration), as the thesis's re-plan assumes.
    ``latency`` None: the re-plan's own solve time on this machine."""

    strategy: str = "non-robust"
    reaction: str = "at-push"
    latency: Optional[float] = None


@dataclass
class Run:
    """What a tracked execution did."""

    #: Simulated time at each recorded step (s).
    t: np.ndarray
    #: The configuration at those times, in the task's coordinates (sturdy's q).
    q: np.ndarray
    #: Whether the robot fell: its base height coordinate below the fall height, or a body
    #: other than a foot on the ground.
    fell: bool
    #: The first stance point that slid or lifted by more than the tolerance, and when; None
    #: if none did. The run goes on after it, to see whether the robot falls.
    slipped: Optional[str]
    #: The fall, or else the slip; None if neither.
    failure: Optional[str]
    #: The largest horizontal slide of a stance point while the plan had it in stance (m).
    max_slip: float
    #: The largest lift of a stance point off the ground while in stance (m).
    max_lift: float
    #: The controller and its gains (stiffness kp, damping kd).
    gains: Dict[str, object] = field(default_factory=dict)
    #: The re-plans made in the loop: (onset time, knot, status, latency in s).
    replans: List[Tuple[float, int, str, float]] = field(default_factory=list)

    @property
    def survived(self):
        """Upright, with every stance point held within the tolerance."""
        return not self.fell and self.slipped is None


def track(solution, push=None, hold=2.0, kp=400.0, kd=40.0, tolerance=0.005,
          fall_height=None, timestep=5e-4, record_every=10, controller="pd", replan=None):
    """Executes ``solution`` in MuJoCo, applying ``push`` if given, and holds the final pose for
    ``hold`` seconds. ``controller`` ``"pd"``: the feed-forward torques plus joint PD (``kp``,
    ``kd`` on every actuated joint); ``"qp"``: the inverse-dynamics QP (:class:`QpController`,
    ``kp`` and ``kd`` its gains on every coordinate, the base's included). ``replan``: a
    :class:`Replan` to re-plan at the push's onset and track the new plan.

    The verdict: fallen when the base height coordinate drops below ``fall_height`` (default:
    70 % of its planned lowest) or a body other than a foot touches the ground; slipped when a
    point the plan holds on the ground moves more than ``tolerance`` (m) along it from where it
    touched down, or lifts off it by more."""
    task = solution.task
    model, spheres = build_model(task, timestep, plan=solution)
    coords = Coordinates(task, model)
    data = mujoco.MjData(model)
    actuated = coords.dofs(task.u_names, task)
    height = coords.height
    if fall_height is None and height is not None:
        fall_height = 0.7 * min(coords.qpos(np.asarray(q))[height] for q in solution.q)
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, _base_body(model))
    watch = _Watch(model, spheres, task.stance, solution.t, tolerance)
    plan = {"reference": Reference(solution)}
    if controller == "qp":
        qp = QpController(solution, model, spheres, kp=kp, kd=kd, coords=coords)

        def control(data):
            qp.reference = plan["reference"]
            return qp.torques(data)
    elif controller == "pd":
        def control(data):
            return _joint_pd(plan["reference"], data, coords, actuated, kp, kd)
    else:
        raise ValueError("controller %r: \"pd\" or \"qp\"" % controller)
    data.qpos[:] = coords.qpos(np.asarray(solution.q[0]))
    data.qvel[:] = coords.qvel(np.asarray(solution.q[0]), np.asarray(solution.v[0]))
    mujoco.mj_forward(model, data)
    if controller == "pd":
        _check_damping(model, data, task.u_names, actuated, kd, timestep)
    end = solution.t[-1] + hold
    ts, qs, replans = [], [], []
    step, pending = 0, None
    fall = None
    while data.time < end and fall is None:
        if replan is not None and push is not None and not replans and data.time >= push.time:
            pending = _replan(solution, plan["reference"], push, replan, replans)
        if pending is not None and data.time >= pending[0]:
            plan["reference"], pending = pending[1], None
        data.qfrc_applied[:] = control(data)
        data.xfrc_applied[:] = 0.0
        if push is not None and push.time <= data.time < push.time + push.duration:
            data.xfrc_applied[base, :3] = _world_force(push.force)
        mujoco.mj_step(model, data)
        _check_finite(data, timestep, controller, kp, kd)
        step += 1
        if step % record_every == 0:
            ts.append(data.time)
            qs.append(coords.q(data.qpos))
        if height is not None and data.qpos[height] < fall_height:
            fall = "the base fell below %.2f m at t = %.3f s" % (fall_height, data.time)
        fall = fall or watch.check(data)
    return Run(t=np.array(ts), q=np.array(qs), fell=fall is not None, slipped=watch.slipped,
               failure=fall or watch.slipped, max_slip=watch.max_slip, max_lift=watch.max_lift,
               gains={"kp": kp, "kd": kd, "controller": controller}, replans=replans)


def _check_damping(model, data, names, actuated, kd, timestep):
    """Refuses joint PD damping that the explicit step makes overshoot: ``kd h / M_jj > 1`` on
    a joint whose own inertia ``M_jj`` (the mass matrix's diagonal, the links beyond the joint
    with the rest of the robot held, as with a foot in the air) is small. The velocity error
    then changes sign every step; at ``kd h / M_jj = 2`` it grows (the 3D biped's ankle roll at
    kd 10, solo12's knees at kd 2.2)."""
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    inertia, name = min((mass[dof, dof], name) for name, dof in zip(names, actuated))
    if kd * timestep > inertia:
        raise ValueError("joint PD damping kd %g is too high for joint %s at a %g s step: its "
                         "inertia %.3g kg m² allows kd <= %.3g (kd h / M_jj <= 1)"
                         % (kd, name, timestep, inertia, inertia / timestep))


def _check_finite(data, timestep, controller, kp, kd):
    """Raises :class:`Diverged` when the step produced NaN, inf or absurd velocities."""
    speed = float(np.abs(data.qvel).max())
    if data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0 or not speed < DIVERGED_SPEED:
        raise Diverged("MuJoCo's simulation diverged at t = %.4f s (a velocity of %.3g): the %s "
                       "controller's gains kp %g, kd %g are too high for this robot at a %g s step"
                       % (data.time, speed, controller, kp, kd, timestep))


def _replan(solution, reference, push, replan, replans):
    """The Eq 37 re-plan of ``solution`` (tracked as ``reference``) at ``push``'s onset: (the
    time the controller switches to it, the spliced reference), or None when the re-plan
    failed; notes it in ``replans``."""
    import time

    t = np.asarray(solution.t)
    k = int(np.searchsorted(t, push.time - 1e-12))
    if k + 1 >= len(t):
        replans.append((push.time, k, "after the last knot", 0.0))
        return None
    h = t[k + 1] - t[k]
    knots = max(1, int(round((push.time + push.duration - t[k]) / h)))
    start = time.perf_counter()
    try:
        new = solution.replan(k, list(push.force), duration=knots, strategy=replan.strategy,
                              reaction=replan.reaction)
        status, ok = new.status, new.success
    except Exception as e:  # sturdy.SturdyError: the re-plan could not be set up
        status, ok = str(e), False
    latency = replan.latency if replan.latency is not None else time.perf_counter() - start
    replans.append((push.time, k, status, latency))
    if not ok:
        return None
    return push.time + latency, _Spliced(reference, Reference(new), k)


class _Spliced:
    """A plan followed by its re-plan from knot ``k`` on (knot indices of the first)."""

    def __init__(self, first, rest, k):
        self.first, self.rest, self.k = first, rest, k

    def at(self, t):
        if t < self.rest.t[0]:
            return self.first.at(t)
        q, v, a, u, lam, j = self.rest.at(t)
        return q, v, a, u, lam, self.k + j


def _joint_pd(reference, data, coords, actuated, kp, kd):
    """The planned torques plus joint PD towards the planned state at ``data.time`` (after the
    plan: its final pose at rest); ``actuated``: MuJoCo's velocity addresses of the task's
    actuated joints."""
    q_ref, v_ref, _, u_ref, _, _ = reference.at(data.time)
    error = coords.error(q_ref, data.qpos)
    rate = coords.qvel(q_ref, v_ref) - data.qvel
    tau = np.zeros(len(data.qvel))
    for j, dof in enumerate(actuated):
        tau[dof] = u_ref[j] + kp * error[dof] + kd * rate[dof]
    return tau


def _world_force(force):
    """A push's force as a world 3-vector (x, z on a planar robot)."""
    f = np.zeros(3)
    if len(force) == 2:
        f[0], f[2] = force
    else:
        f[:] = force
    return f


class _Watch:
    """The verdict on the contacts, step by step: a body other than a foot on the ground (a
    fall), or a point in stance (by the plan's schedule) that slid or lifted from where it
    touched down (a slip)."""

    def __init__(self, model, spheres, stance, times, tolerance):
        self.model, self.spheres, self.stance, self.times = model, spheres, stance, times
        self.tolerance = tolerance
        self.ground = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ground")
        self.sphere_geoms = set(spheres.values())
        self.touchdown = {}
        self.max_slip = self.max_lift = 0.0
        self.slipped = None

    def check(self, data):
        """Notes the step's slides and lifts (``slipped`` at the first beyond the tolerance);
        returns the fall if a body other than a foot touches the ground."""
        for c in data.contact[: data.ncon]:
            other = c.geom2 if c.geom1 == self.ground else c.geom1 if c.geom2 == self.ground else None
            if other is not None and other not in self.sphere_geoms:
                return "%s touched the ground at t = %.3f s" % (self.model.geom(other).name, data.time)
        k = min(int(np.searchsorted(self.times, data.time, side="right")) - 1, len(self.times) - 1)
        for name, gid in self.spheres.items():
            if not _held(self.stance[name], k):
                self.touchdown.pop(name, None)
                continue
            p, gap = contact_point(data, gid), sphere_gap(data, gid)
            if name not in self.touchdown:
                if gap > self.tolerance:
                    continue  # planned down, not yet down here: watched from its touch-down
                self.touchdown[name] = (p.copy(), min(gap, 0.0))
            p0, gap0 = self.touchdown[name]
            slip = float(np.linalg.norm((p - p0)[:2]))
            lift = float(gap - gap0)
            self.max_slip, self.max_lift = max(self.max_slip, slip), max(self.max_lift, lift)
            if self.slipped is None and (slip > self.tolerance or lift > self.tolerance):
                self.slipped = "stance point %s %s by %.1f mm at t = %.3f s" % (
                    name, "slid" if slip > self.tolerance else "lifted", 1e3 * max(slip, lift), data.time)
        return None


class QpController:
    """Inverse dynamics with the planned contact forces, one small QP per control step (solved
    by quadprog, Goldfarb and Idnani's dual active-set method):

        min  |a - a_des|² + w_c Σ_c |J_c a + J̇_c v + k_c (p_c - p_c0)|² + w_λ |λ - λ_plan|²
             + w_u |u - u_plan|²
        s.t. M a + h = Sᵀ u + Σ_c J_cᵀ λ_c,   λ_c in the plan's friction cone,  |u| <= ū

    with ``a_des = a_plan + kp (q_plan ⊖ q) + kd (v_plan - v)`` on every coordinate (the base's
    too: the feedback that balances), in MuJoCo's coordinates (:class:`Coordinates`). The
    friction cone is the plan's: ``|λ_x| <= μ λ_z`` on a planar robot, the inscribed pyramid
    ``|λ_x|, |λ_y| <= μ/√2 λ_z`` in 3D. The contacts: the points that are on the ground and that
    the plan holds over the interval or lands at its end (a foot that lands a little early is
    held where it landed, rather than pushed on through the ground), their accelerations
    pulled to zero drift from where they touched down. Four points on two flat feet are
    statically indeterminate: the QP resolves the split by tracking the planned λ; the
    simulator's compliant contacts make their own split of the forces the torques produce."""

    def __init__(self, solution, model, spheres, kp=400.0, kd=40.0, w_contact=1e3,
                 w_force=1e-4, w_torque=1e-4, k_contact=100.0, every=2, coords=None):
        import quadprog  # here, so that a missing package fails before the run, not in it

        self.solve_qp = quadprog.solve_qp

        self.model, self.spheres = model, spheres
        self.kp, self.kd, self.every = kp, kd, every
        self.w = (w_contact, w_force, w_torque, k_contact)
        task = solution.task
        self.mu = task.friction
        self.coords = coords if coords is not None else Coordinates(task, model)
        self.actuated = self.coords.dofs(task.u_names, task)
        # The force components per point (x, z planar; x, y, z in 3D), their Jacobian rows and
        # the cone's faces on them: μ' λ_z ∓ λ_t >= 0 and λ_z >= 0.
        self.dim = task.force_dim
        self.axes = [0, 2] if self.dim == 2 else [0, 1, 2]
        mu = self.mu if self.dim == 2 else self.mu / np.sqrt(2.0)
        self.faces = [face for t in range(self.dim - 1) for face in (
            _face(self.dim, t, -1.0, mu), _face(self.dim, t, 1.0, mu))] + [_face(self.dim, None, 0.0, 1.0)]
        limits = _torque_limits(solution)
        self.u_max = np.array([limits.get(n, np.inf) for n in task.u_names])
        self.stance = task.stance
        self.contacts = [name for name, _, _ in task.contact_points]
        self.bodies = {name: model.body(body).id for name, body, _ in task.contact_points}
        self.reference = Reference(solution)
        self.jacp, self.jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        self.mass_matrix = np.zeros((model.nv, model.nv))
        self.touchdown = {}
        self.tau = np.zeros(model.nv)
        self.calls = 0

    def torques(self, data):
        """The joint torques to apply (held for ``every`` simulation steps)."""
        if self.calls % self.every == 0:
            self.tau = self._solve(data)
        self.calls += 1
        return self.tau

    def _solve(self, data):
        m, nv, nu = self.model, self.model.nv, len(self.actuated)
        mujoco.mj_forward(m, data)
        a_des, u_ref, lam_ref, k = self._reference(data)
        # The points the plan holds over this interval or lands at its end, once they are down
        # here: a late touch-down is not held in the air, an early one not pushed through the
        # ground (held, the walks' swing feet land up to 15 ms early and were then dragged).
        active = [c for c in self.contacts if self._down(data, c) and (
            _held(self.stance[c], k) or _lands(self.stance[c], k))]
        for c in self.contacts:
            if c not in active:
                self.touchdown.pop(c, None)
        d = self.dim
        n = nv + nu + d * len(active)
        w_c, w_f, w_u, _ = self.w
        # Cost ½ xᵀ P x − cᵀ x over x = (a, u, λ of the active points).
        p_mat, c_vec = np.zeros((n, n)), np.zeros(n)
        p_mat[:nv, :nv] = np.eye(nv)
        c_vec[:nv] = a_des
        p_mat[nv:nv + nu, nv:nv + nu] = w_u * np.eye(nu)
        c_vec[nv:nv + nu] = w_u * u_ref
        # Dynamics: M a − Sᵀ u − Σ J_cᵀ λ_c = −h.
        eq = np.zeros((nv, n))
        mujoco.mj_fullM(m, data, self.mass_matrix)
        eq[:, :nv] = self.mass_matrix
        for j, dof in enumerate(self.actuated):
            eq[dof, nv + j] = -1.0
        rows, rhs = [], []
        for i, c in enumerate(active):
            jc, drift = self._contact(data, c)
            p_mat[:nv, :nv] += w_c * jc.T @ jc
            c_vec[:nv] -= w_c * jc.T @ drift
            col = nv + nu + d * i
            eq[:, col:col + d] = -jc.T
            p_mat[col:col + d, col:col + d] = w_f * np.eye(d)
            ci = self.contacts.index(c)
            c_vec[col:col + d] = w_f * lam_ref[d * ci:d * ci + d]
            for face in self.faces:
                row = np.zeros(n)
                row[col:col + d] = face
                rows.append(row)
                rhs.append(0.0)
        for j in np.flatnonzero(np.isfinite(self.u_max)):
            for sign in (1.0, -1.0):  # ū ∓ u >= 0
                row = np.zeros(n)
                row[nv + j] = -sign
                rows.append(row)
                rhs.append(-self.u_max[j])
        constraints = np.vstack([eq] + rows)
        bounds = np.concatenate([-data.qfrc_bias, rhs])
        # A tiny ridge keeps P positive definite where a coordinate has no cost of its own.
        x = self.solve_qp(p_mat + 1e-9 * np.eye(n), c_vec, constraints.T, bounds, meq=nv)[0]
        tau = np.zeros(nv)
        tau[self.actuated] = x[nv:nv + nu]
        return tau

    def _reference(self, data):
        """The desired acceleration (plan plus feedback on every coordinate), the planned
        torques and contact forces at ``data.time``, and the knot it falls in."""
        q_ref, v_ref, a_ref, u_ref, lam_ref, k = self.reference.at(data.time)
        c = self.coords
        a_des = (c.qacc(q_ref, v_ref, a_ref) + self.kp * c.error(q_ref, data.qpos)
                 + self.kd * (c.qvel(q_ref, v_ref) - data.qvel))
        return a_des, u_ref, lam_ref, k

    def _down(self, data, c):
        return c in self.touchdown or contact_point(data, self.spheres[c])[2] <= 1e-3

    def _contact(self, data, c):
        """A stance point's Jacobian rows (x, z planar; x, y, z in 3D) and the drift its
        acceleration is pulled to cancel: `J̇ v` plus a spring to where it touched down."""
        m, k_c = self.model, self.w[3]
        point = contact_point(data, self.spheres[c])
        # Held where it touched down, on the ground.
        p0 = self.touchdown.setdefault(c, np.array([point[0], point[1], min(point[2], 0.0)]))
        mujoco.mj_jac(m, data, self.jacp, self.jacr, point, self.bodies[c])
        jc = self.jacp[self.axes, :].copy()
        mujoco.mj_jacDot(m, data, self.jacp, self.jacr, point, self.bodies[c])
        drift = self.jacp[self.axes, :] @ data.qvel + k_c * (point - p0)[self.axes]
        return jc, drift


def _face(dim, tangent, sign, mu):
    """A face of the friction cone on a point's force (x, z or x, y, z): ``μ λ_z + sign λ_t``
    (tangent ``t``; None: the normal alone, ``λ_z``) as a row to keep >= 0."""
    row = np.zeros(dim)
    row[-1] = mu
    if tangent is not None:
        row[tangent] = sign
    return row


def _held(stance, k):
    """Whether a point in the plan holds the ground over the interval from knot ``k``: in
    stance at both of its knots (at the last knot, at that knot). A point in stance at ``k``
    only is lifting off during the interval; one in stance at ``k + 1`` only touches down at
    its end."""
    return bool(stance[k]) and (k + 1 >= len(stance) or bool(stance[k + 1]))


def _lands(stance, k):
    """Whether a point in the plan touches down at the end of the interval from knot ``k``."""
    return not stance[k] and k + 1 < len(stance) and bool(stance[k + 1])


def _torque_limits(solution):
    """The task's resolved torque limits by actuated joint (from result.json)."""
    import json

    return json.loads(solution.json())["bounds"]["torque"]


def _base_body(model):
    """The first body that carries mass: the torso of a planar base's joint chain."""
    for i in range(1, model.nbody):
        if model.body_mass[i] > 1e-3:
            return model.body(i).name
    return model.body(1).name
