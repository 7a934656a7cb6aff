"""A planned trajectory executed in MuJoCo: the robot from the task's URDF, its contact points as
small spheres with the task's friction on a ground plane, a tracking controller, pushes on the
torso, and the verdict a person would give (fallen, or a stance foot that slid or lifted).

    import sturdy, sturdy.sim
    sol = sturdy.solve("tasks/stand_shift.ron")
    run = sturdy.sim.track(sol, push=sturdy.sim.Push(time=0.5, force=(60.0, 0.0), duration=0.1))
    run.survived, run.fell, run.failure, run.max_slip

Needs the ``mujoco`` package (``pip install mujoco``). The model is built from the URDF by
MuJoCo's own importer; links without mass (a planar base's x and z carriers) get MuJoCo's lower
bound (``boundmass``, ``boundinertia``: 1e-6 kg, 1e-10 kg m²). A planar URDF (its base as
slide-slide-hinge joints) stays planar: MuJoCo has no other degrees of freedom. The URDF's
visual boxes, cylinders and spheres become collision bodies for the fall check.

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

from .reference import Reference

try:
    import mujoco
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError("sturdy.sim needs MuJoCo: pip install mujoco") from e

# Contact spheres: small against a foot, stiff contacts (time constant 5 ms, critical damping).
SPHERE_RADIUS = 0.005
SOLREF = (0.005, 1.0)
IMPRATIO = 100.0
# The robot's geoms collide with the ground (contype 1) but not with each other.
ROBOT_CONTACT = (2, 1)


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
    #: Joint positions at those times (MuJoCo's qpos, in the task's coordinate order).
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


def _quantities(task):
    names = list(task.q_names)
    if len(names) != len(task.v_names):
        raise ValueError("sturdy.sim handles bases described by joints (nq = nv), not quaternions")
    return names


def build_model(task, timestep=5e-4):
    """The MuJoCo model of ``task``'s robot with its contact spheres and a ground plane; returns
    (model, sphere geom ids by contact name)."""
    spec = mujoco.MjSpec.from_file(str(task.urdf))
    spec.compiler.boundmass = 1e-6
    spec.compiler.boundinertia = 1e-10
    spec.option.timestep = timestep
    spec.option.gravity = [0.0, 0.0, -9.81]
    # Elliptic friction cones, friction a hundred times stiffer than the normal direction.
    # MuJoCo's friction is soft: a foot creeps under a steady tangential force. Under
    # stand_shift_robust's internal forces (a heel carrying 8 N at its cone's edge drags its
    # foot) the feet crept 0.87 mm/s with impratio 10 and 0.05 mm/s with 100; with the default
    # pyramidal cones a heel slid 5 mm within 0.32 s (docs/closed_loop.md).
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = IMPRATIO
    ground = spec.worldbody.add_geom()
    ground.name = "ground"
    ground.type = mujoco.mjtGeom.mjGEOM_PLANE
    ground.size = [0.0, 0.0, 1.0]
    ground.friction = [task.friction, 0.005, 0.0001]
    ground.solref = SOLREF
    for name, body, pos in task.contact_points:
        g = spec.body(body).add_geom()
        g.name = "contact_" + name
        g.type = mujoco.mjtGeom.mjGEOM_SPHERE
        g.size = [SPHERE_RADIUS, 0.0, 0.0]
        # The sphere touches the ground where the point does: its centre a radius above it.
        g.pos = [pos[0], pos[1], pos[2] + SPHERE_RADIUS]
        g.friction = [task.friction, 0.005, 0.0001]
        g.solref = SOLREF
        g.condim = 3
        g.contype, g.conaffinity = ROBOT_CONTACT
    feet = {body for _, body, _ in task.contact_points}
    for link, geometry in _urdf_visuals(task.urdf):
        if link in feet or spec.body(link) is None:
            continue  # a foot touches the ground by its spheres; a merged fixed link is skipped
        g = spec.body(link).add_geom()
        g.name = "body_" + link
        g.type, g.size, g.pos, g.quat = geometry
        g.contype, g.conaffinity = ROBOT_CONTACT
        g.mass = 0.0  # the URDF's inertial elements give the masses
    model = spec.compile()
    if model.nq != len(task.q_names):
        raise ValueError("MuJoCo's model has %d coordinates, the task %d" % (model.nq, len(task.q_names)))
    ids = {name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "contact_" + name)
           for name, _, _ in task.contact_points}
    return model, ids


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
    names = _quantities(task)
    model, spheres = build_model(task, timestep)
    data = mujoco.MjData(model)
    actuated = [names.index(n) for n in task.u_names]
    height = names.index("base_z") if "base_z" in names else None
    if fall_height is None and height is not None:
        fall_height = 0.7 * solution.q[:, height].min()
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, _base_body(model))
    watch = _Watch(model, spheres, task.stance, solution.t, tolerance)
    plan = {"reference": Reference(solution)}
    if controller == "qp":
        qp = QpController(solution, model, spheres, kp=kp, kd=kd)

        def control(data):
            qp.reference = plan["reference"]
            return qp.torques(data)
    elif controller == "pd":
        def control(data):
            return _joint_pd(plan["reference"], data, actuated, kp, kd)
    else:
        raise ValueError("controller %r: \"pd\" or \"qp\"" % controller)
    data.qpos[:] = solution.q[0]
    data.qvel[:] = solution.v[0]
    mujoco.mj_forward(model, data)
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
        step += 1
        if step % record_every == 0:
            ts.append(data.time)
            qs.append(data.qpos.copy())
        if height is not None and data.qpos[height] < fall_height:
            fall = "the base fell below %.2f m at t = %.3f s" % (fall_height, data.time)
        fall = fall or watch.check(data)
    return Run(t=np.array(ts), q=np.array(qs), fell=fall is not None, slipped=watch.slipped,
               failure=fall or watch.slipped, max_slip=watch.max_slip, max_lift=watch.max_lift,
               gains={"kp": kp, "kd": kd, "controller": controller}, replans=replans)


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


def _joint_pd(reference, data, actuated, kp, kd):
    """The planned torques plus joint PD towards the planned state at ``data.time`` (after the
    plan: its final pose at rest)."""
    q_ref, v_ref, _, u_ref, _, _ = reference.at(data.time)
    tau = np.zeros(len(data.qvel))
    for j, dof in enumerate(actuated):
        tau[dof] = u_ref[j] + kp * (q_ref[dof] - data.qpos[dof]) + kd * (v_ref[dof] - data.qvel[dof])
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
            p, gap = _bottom(data, gid), _gap(data, gid)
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
        s.t. M a + h = Sᵀ u + Σ_c J_cᵀ λ_c,   |λ_x| <= μ λ_z,  λ_z >= 0,  |u| <= ū

    with ``a_des = a_plan + kp (q_plan - q) + kd (v_plan - v)`` on every coordinate (the base's
    too: the feedback that balances). The contacts: the points that are on the ground and that
    the plan holds over the interval or lands at its end (a foot that lands a little early is
    held where it landed, rather than pushed on through the ground), their accelerations
    pulled to zero drift from where they touched down. Four points on two flat feet are
    statically indeterminate: the QP resolves the split by tracking the planned λ; the
    simulator's compliant contacts make their own split of the forces the torques produce."""

    def __init__(self, solution, model, spheres, kp=400.0, kd=40.0, w_contact=1e3,
                 w_force=1e-4, w_torque=1e-4, k_contact=100.0, every=2):
        import quadprog  # here, so that a missing package fails before the run, not in it

        self.solve_qp = quadprog.solve_qp

        self.model, self.spheres = model, spheres
        self.kp, self.kd, self.every = kp, kd, every
        self.w = (w_contact, w_force, w_torque, k_contact)
        task = solution.task
        self.mu = task.friction
        names = list(task.q_names)
        self.actuated = [names.index(n) for n in task.u_names]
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
        n = nv + nu + 2 * len(active)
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
            col = nv + nu + 2 * i
            eq[:, col:col + 2] = -jc.T
            p_mat[col:col + 2, col:col + 2] = w_f * np.eye(2)
            ci = self.contacts.index(c)
            c_vec[col:col + 2] = w_f * lam_ref[2 * ci:2 * ci + 2]
            for gx, gz in ((-1.0, self.mu), (1.0, self.mu), (0.0, 1.0)):
                row = np.zeros(n)  # μ λ_z ∓ λ_x >= 0, λ_z >= 0
                row[col], row[col + 1] = gx, gz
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
        a_des = a_ref + self.kp * (q_ref - data.qpos) + self.kd * (v_ref - data.qvel)
        return a_des, u_ref, lam_ref, k

    def _down(self, data, c):
        return c in self.touchdown or _bottom(data, self.spheres[c])[2] <= 1e-3

    def _contact(self, data, c):
        """A stance point's x-z Jacobian rows and the drift its acceleration is pulled to cancel:
        `J̇ v` plus a spring to where it touched down."""
        m, k_c = self.model, self.w[3]
        point = _bottom(data, self.spheres[c])
        # Held where it touched down, on the ground.
        p0 = self.touchdown.setdefault(c, np.array([point[0], point[1], min(point[2], 0.0)]))
        mujoco.mj_jac(m, data, self.jacp, self.jacr, point, self.bodies[c])
        jc = self.jacp[[0, 2], :].copy()
        mujoco.mj_jacDot(m, data, self.jacp, self.jacr, point, self.bodies[c])
        drift = self.jacp[[0, 2], :] @ data.qvel + k_c * (point - p0)[[0, 2]]
        return jc, drift


def _urdf_visuals(path):
    """The boxes, cylinders and spheres of the URDF's <visual> elements as (link, (MuJoCo geom
    type, size, position, quaternion)): collision bodies for the check that no body but a foot
    touches the ground (MuJoCo's importer keeps only <collision> elements, which the shipped
    URDFs do not have). Meshes are left out."""
    import xml.etree.ElementTree as ElementTree

    out = []
    for link in ElementTree.parse(str(path)).getroot().iter("link"):
        for visual in link.iter("visual"):
            origin = visual.find("origin")
            xyz = [float(x) for x in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(x) for x in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            quat = np.zeros(4)
            mujoco.mju_euler2Quat(quat, np.array(rpy), "XYZ")
            shape = visual.find("geometry")
            shape = shape[0] if shape is not None and len(shape) else None
            if shape is None:
                continue
            if shape.tag == "box":
                size = [0.5 * float(x) for x in shape.get("size").split()]
                kind = mujoco.mjtGeom.mjGEOM_BOX
            elif shape.tag == "cylinder":
                size = [float(shape.get("radius")), 0.5 * float(shape.get("length")), 0.0]
                kind = mujoco.mjtGeom.mjGEOM_CYLINDER
            elif shape.tag == "sphere":
                size = [float(shape.get("radius")), 0.0, 0.0]
                kind = mujoco.mjtGeom.mjGEOM_SPHERE
            else:
                continue
            out.append((link.get("name"), (kind, size, xyz, quat)))
    return out


def _bottom(data, gid):
    """The task's contact point on contact sphere ``gid``: the body-fixed point a radius below
    the sphere's centre along the body's own z axis (the sphere's lowest point while the body
    is level). Not the sphere's lowest point in the world: as a foot rolls about its toe by an
    angle θ the sphere rolls on the ground, its lowest point moves by r θ (2.6 mm at 30°)
    while the task's point, which the plan holds still, moves by r (θ − sin θ) (0.1 mm)."""
    return data.geom_xpos[gid] - SPHERE_RADIUS * data.geom_xmat[gid].reshape(3, 3)[:, 2]


def _gap(data, gid):
    """The height of contact sphere ``gid`` above the ground (negative: pressed into it)."""
    return float(data.geom_xpos[gid][2] - SPHERE_RADIUS)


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
