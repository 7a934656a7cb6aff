"""A planned trajectory executed in MuJoCo: the robot from the task's URDF, its contact points as
small spheres with the task's friction on a ground plane, a tracking controller, pushes on the
torso, and the verdict a person would give (fallen, or a stance foot that slid or lifted).

    import sturdy, sturdy.sim
    sol = sturdy.solve("tasks/stand_shift.ron")
    run = sturdy.sim.track(sol, push=sturdy.sim.Push(time=0.5, force=(60.0, 0.0), duration=0.1))
    run.fell, run.failure, run.max_slip

Needs the ``mujoco`` package (``pip install mujoco``). The model is built from the URDF by
MuJoCo's own importer; links without mass (a planar base's x and z carriers) get MuJoCo's lower
bound (``boundmass``, ``boundinertia``: 1e-6 kg, 1e-10 kg m²). A planar URDF (its base as
slide-slide-hinge joints) stays planar: MuJoCo has no other degrees of freedom.

Controller: the planned torques fed forward, plus joint PD on the actuated joints towards the
planned q and v (linear interpolation between knots), at every simulation step. After the
plan's last knot the final pose is held for ``hold`` seconds (the planned final torques plus
the PD), so that a robot still falling when the plan ends is seen to fall.
"""

from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence

import numpy as np

try:
    import mujoco
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError("sturdy.sim needs MuJoCo: pip install mujoco") from e

# Contact spheres: small against a foot, stiff contacts (time constant 5 ms, critical damping).
SPHERE_RADIUS = 0.005
SOLREF = (0.005, 1.0)


@dataclass
class Push:
    """A force on the torso (the base body, at its centre of mass): ``force`` in N (x, z on a
    planar robot; x, y, z in 3D), from ``time`` for ``duration`` seconds."""

    time: float
    force: Sequence[float]
    duration: float


@dataclass
class Run:
    """What a tracked execution did."""

    #: Simulated time at each recorded step (s).
    t: np.ndarray
    #: Joint positions at those times (MuJoCo's qpos, in the task's coordinate order).
    q: np.ndarray
    #: Whether the robot failed (fell, touched the ground with a body other than a foot, or a
    #: stance point slid or lifted by more than the tolerance).
    fell: bool
    #: Why, and when; None if it did not.
    failure: Optional[str]
    #: The largest horizontal slide of a stance point while the plan had it in stance (m).
    max_slip: float
    #: The largest lift of a stance point above the ground while in stance (m).
    max_lift: float
    #: Gains used: joint stiffness (N m/rad) and damping (N m s/rad).
    gains: Dict[str, float] = field(default_factory=dict)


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
    model = spec.compile()
    if model.nq != len(task.q_names):
        raise ValueError("MuJoCo's model has %d coordinates, the task %d" % (model.nq, len(task.q_names)))
    ids = {name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "contact_" + name)
           for name, _, _ in task.contact_points}
    return model, ids


def _interpolate(t, times, values):
    """Row of ``values`` at time ``t`` (linear between knots, held after the last)."""
    if t >= times[-1]:
        return values[-1]
    k = max(0, int(np.searchsorted(times, t, side="right")) - 1)
    s = (t - times[k]) / (times[k + 1] - times[k])
    return (1 - s) * values[k] + s * values[k + 1]


def track(solution, push=None, hold=2.0, kp=400.0, kd=40.0, tolerance=0.005,
          fall_height=None, timestep=5e-4, record_every=10):
    """Executes ``solution`` in MuJoCo with the feed-forward torques plus joint PD (``kp``,
    ``kd`` on every actuated joint), applying ``push`` if given, and holds the final pose for
    ``hold`` seconds. Failure: the base height coordinate below ``fall_height`` (default: 70 %
    of its planned lowest), a non-contact geom touching the ground, or a stance point moving
    more than ``tolerance`` (m) from where it touched down or lifting above it."""
    task = solution.task
    names = _quantities(task)
    model, spheres = build_model(task, timestep)
    data = mujoco.MjData(model)
    times, qp, vp, up = solution.t, solution.q, solution.v, solution.u
    actuated = [names.index(n) for n in task.u_names]
    height = names.index("base_z") if "base_z" in names else None
    if fall_height is None and height is not None:
        fall_height = 0.7 * qp[:, height].min()
    stance = task.stance
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, _base_body(model))
    data.qpos[:] = qp[0]
    data.qvel[:] = vp[0]
    mujoco.mj_forward(model, data)
    sphere_geoms = set(spheres.values())
    ground = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ground")
    touchdown: Dict[str, np.ndarray] = {}
    max_slip = max_lift = 0.0
    failure = None
    end = times[-1] + hold
    ts, qs = [], []
    step = 0
    while data.time < end and failure is None:
        t = data.time
        q_ref, v_ref, u_ref = (_interpolate(t, times, x) for x in (qp, vp, up))
        if t >= times[-1]:
            v_ref = np.zeros_like(v_ref)
        tau = np.zeros(model.nv)
        for j, dof in enumerate(actuated):
            tau[dof] = u_ref[j] + kp * (q_ref[dof] - data.qpos[dof]) + kd * (v_ref[dof] - data.qvel[dof])
        data.qfrc_applied[:] = tau
        data.xfrc_applied[:] = 0.0
        if push is not None and push.time <= t < push.time + push.duration:
            f = np.zeros(3)
            if len(push.force) == 2:
                f[0], f[2] = push.force
            else:
                f[:] = push.force
            data.xfrc_applied[base, :3] = f
        mujoco.mj_step(model, data)
        step += 1
        if step % record_every == 0:
            ts.append(data.time)
            qs.append(data.qpos.copy())
        # The verdict.
        if height is not None and data.qpos[height] < fall_height:
            failure = "the base fell below %.2f m at t = %.3f s" % (fall_height, data.time)
        for c in data.contact[: data.ncon]:
            other = c.geom2 if c.geom1 == ground else c.geom1 if c.geom2 == ground else None
            if other is not None and other not in sphere_geoms:
                failure = "%s touched the ground at t = %.3f s" % (model.geom(other).name, data.time)
        k = min(int(np.searchsorted(times, data.time, side="right")) - 1, len(times) - 1)
        for name, gid in spheres.items():
            p = data.geom_xpos[gid] - np.array([0.0, 0.0, SPHERE_RADIUS])
            if not stance[name][k]:
                touchdown.pop(name, None)
                continue
            p0 = touchdown.setdefault(name, p.copy())
            slip = float(np.linalg.norm((p - p0)[:2]))
            lift = float(p[2] - min(p0[2], 0.0))
            max_slip, max_lift = max(max_slip, slip), max(max_lift, lift)
            if failure is None and (slip > tolerance or lift > tolerance):
                failure = "stance point %s %s by %.1f mm at t = %.3f s" % (
                    name, "slid" if slip > tolerance else "lifted", 1e3 * max(slip, lift), data.time)
    return Run(t=np.array(ts), q=np.array(qs), fell=failure is not None, failure=failure,
               max_slip=max_slip, max_lift=max_lift, gains={"kp": kp, "kd": kd})


def _base_body(model):
    """The first body that carries mass: the torso of a planar base's joint chain."""
    for i in range(1, model.nbody):
        if model.body_mass[i] > 1e-3:
            return model.body(i).name
    return model.body(1).name
