"""The MuJoCo model of a task's robot: the URDF compiled by MuJoCo's own importer, its base as
the task has it, the task's contact points as small spheres with its friction on a ground plane,
and geometry for the check that no body but a foot touches the ground.

- Bases: a URDF whose base is joints (the planar biped's slide-slide-hinge) stays as it is:
  MuJoCo has no other degrees of freedom, and a planar model stays planar. A task's
  ``floating_base`` adds MuJoCo's counterpart under the root link: ``FreeFlyer`` a free joint,
  ``PlanarXZ`` and ``EulerZyx`` the same scalar joints in the same order (MuJoCo composes a
  body's joints in order, each about its axis after the ones before, as sturdy's chain of
  massless links does).
- Masses: the URDF's inertial elements. Links without mass (a planar base's carriers) get
  MuJoCo's lower bound (``boundmass``, ``boundinertia``: 1e-6 kg, 1e-10 kg m²).
- Geometry: MuJoCo keeps a URDF's ``<collision>`` elements; those that are meshes are dropped
  (their files are not shipped). The ``<visual>`` boxes, cylinders and spheres are added as
  collision bodies; a link with none gets a capsule (radius 1.5 cm) from its origin to each
  child joint, so that a solo12 knee on the ground is seen. Feet touch the ground only by their
  contact spheres.
- Contact spheres: radius 5 mm, their lowest point at the task's point when the foot is as the
  plan first holds it in stance (level, for a flat foot; the lower leg's slant, for solo12's point
  feet); the sphere's own z axis points from the point to its centre (:func:`contact_point`).

:class:`Coordinates` maps sturdy's q, v, a to MuJoCo's qpos, qvel, qacc and back.
"""

import xml.etree.ElementTree as ElementTree

import numpy as np

from .coordinates import free_flyer, rotation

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
CAPSULE_RADIUS = 0.015
# The scalar joints of sturdy's PlanarXZ and EulerZyx bases: (name, MuJoCo type, axis).
_SLIDE, _HINGE = mujoco.mjtJoint.mjJNT_SLIDE, mujoco.mjtJoint.mjJNT_HINGE
BASE_JOINTS = {
    "PlanarXZ": [("base_x", _SLIDE, (1, 0, 0)), ("base_z", _SLIDE, (0, 0, 1)), ("base_pitch", _HINGE, (0, 1, 0))],
    "EulerZyx": [("base_x", _SLIDE, (1, 0, 0)), ("base_y", _SLIDE, (0, 1, 0)), ("base_z", _SLIDE, (0, 0, 1)),
                 ("base_yaw", _HINGE, (0, 0, 1)), ("base_pitch", _HINGE, (0, 1, 0)),
                 ("base_roll", _HINGE, (1, 0, 0))],
}


def build_model(task, timestep=5e-4, plan=None):
    """The MuJoCo model of ``task``'s robot with its contact spheres and a ground plane; returns
    (model, sphere geom ids by contact name). ``plan``: a solution of the task, whose first
    stance pose of each point orients its sphere (default: the body's z axis up)."""
    urdf = _urdf(task)
    up = _contact_normals(task, urdf, plan) if plan is not None else {}
    spec = _spec(task, urdf, timestep)
    for name, body, pos in task.contact_points:
        u = up.get(name, np.array([0.0, 0.0, 1.0]))
        g = spec.body(body).add_geom()
        g.name = "contact_" + name
        g.type = mujoco.mjtGeom.mjGEOM_SPHERE
        g.size = [SPHERE_RADIUS, 0.0, 0.0]
        # The sphere touches the ground where the point does: its centre a radius above it.
        g.pos = list(np.asarray(pos) + SPHERE_RADIUS * u)
        g.quat = list(_quat_from_z(u))
        g.friction = [task.friction, 0.005, 0.0001]
        g.solref = SOLREF
        g.condim = 3
        g.contype, g.conaffinity = ROBOT_CONTACT
    _add_bodies(spec, task, urdf)
    model = spec.compile()
    Coordinates(task, model)  # every coordinate of the task has its MuJoCo counterpart
    ids = {name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "contact_" + name)
           for name, _, _ in task.contact_points}
    return model, ids


def contact_point(data, gid):
    """The task's contact point on contact sphere ``gid``: the body-fixed point a radius from
    the sphere's centre against the sphere's z axis (its lowest point while the foot is as it
    was placed). Not the sphere's lowest point in the world: as a foot rolls about its toe by an
    angle θ the sphere rolls on the ground, its lowest point moves by r θ (2.6 mm at 30°)
    while the task's point, which the plan holds still, moves by r (θ − sin θ) (0.1 mm)."""
    return data.geom_xpos[gid] - SPHERE_RADIUS * data.geom_xmat[gid].reshape(3, 3)[:, 2]


def sphere_gap(data, gid):
    """The height of contact sphere ``gid`` above the ground (negative: pressed into it)."""
    return float(data.geom_xpos[gid][2] - SPHERE_RADIUS)


class Coordinates:
    """sturdy's coordinates of ``task`` against MuJoCo's of ``model`` (module
    :mod:`sturdy.coordinates` has the conventions). Raises ValueError when a coordinate of the
    task has no counterpart."""

    def __init__(self, task, model):
        names, nv = list(task.q_names), len(task.v_names)
        self.root = free_flyer(names)
        self.nq, self.nv = len(names), nv
        if model.nq != self.nq or model.nv != nv:
            raise ValueError("MuJoCo's model has %d coordinates and %d velocities, the task %d and %d"
                             % (model.nq, model.nv, self.nq, nv))
        start = 7 if self.root else 0
        iq, mq, mv = [], [], []
        for i in range(start, len(names)):
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, names[i])
            if jid < 0:
                raise ValueError("the task's coordinate %r is not a joint of MuJoCo's model" % names[i])
            iq.append(i)
            mq.append(model.jnt_qposadr[jid])
            mv.append(model.jnt_dofadr[jid])
        self.iq = np.array(iq, dtype=int)
        self.iv = self.iq - (1 if self.root else 0)
        self.mq, self.mv = np.array(mq, dtype=int), np.array(mv, dtype=int)
        self.fq = self.fv = None
        if self.root:
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, self.root)
            if jid < 0 or model.jnt_type[jid] != mujoco.mjtJoint.mjJNT_FREE:
                raise ValueError("MuJoCo's model has no free joint %r" % self.root)
            self.fq, self.fv = model.jnt_qposadr[jid], model.jnt_dofadr[jid]
        self.height = self.fq + 2 if self.root else (
            self.mq[names.index("base_z") - start] if "base_z" in names else None)

    def qpos(self, q):
        """MuJoCo's qpos of sturdy's ``q``."""
        out = np.zeros(self.nq)
        out[self.mq] = q[self.iq]
        if self.root:
            out[self.fq:self.fq + 3] = q[:3]
            out[self.fq + 3] = q[6]
            out[self.fq + 4:self.fq + 7] = q[3:6]
        return out

    def qvel(self, q, v):
        """MuJoCo's qvel of sturdy's ``v`` at ``q``."""
        out = np.zeros(self.nv)
        out[self.mv] = v[self.iv]
        if self.root:
            out[self.fv:self.fv + 3] = rotation(q[3:7]) @ v[:3]
            out[self.fv + 3:self.fv + 6] = v[3:6]
        return out

    def qacc(self, q, v, a):
        """MuJoCo's qacc of sturdy's ``a`` at ``(q, v)``: the world-frame linear velocity
        ``R ν`` has the derivative ``R (ν̇ + ω × ν)``."""
        out = np.zeros(self.nv)
        out[self.mv] = a[self.iv]
        if self.root:
            out[self.fv:self.fv + 3] = rotation(q[3:7]) @ (a[:3] + np.cross(v[3:6], v[:3]))
            out[self.fv + 3:self.fv + 6] = a[3:6]
        return out

    def q(self, qpos):
        """sturdy's q of MuJoCo's ``qpos``."""
        out = np.zeros(self.nq)
        out[self.iq] = qpos[self.mq]
        if self.root:
            out[:3] = qpos[self.fq:self.fq + 3]
            out[3:6] = qpos[self.fq + 4:self.fq + 7]
            out[6] = qpos[self.fq + 3]
        return out

    def error(self, q_ref, qpos):
        """``q_ref ⊖ qpos`` in MuJoCo's velocity coordinates: the scalar joints' differences;
        a free joint's position error in the world frame and its orientation error as the
        rotation vector in the body frame that turns the body to the reference."""
        out = np.zeros(self.nv)
        out[self.mv] = q_ref[self.iq] - qpos[self.mq]
        if self.root:
            out[self.fv:self.fv + 3] = q_ref[:3] - qpos[self.fq:self.fq + 3]
            ref = np.concatenate([[q_ref[6]], q_ref[3:6]])
            mujoco.mju_subQuat(out[self.fv + 3:self.fv + 6], ref, qpos[self.fq + 3:self.fq + 7])
        return out

    def dofs(self, names, task):
        """MuJoCo's velocity addresses of the task's scalar joints ``names``."""
        v_names = list(task.v_names)
        return [int(self.mv[list(self.iv).index(v_names.index(n))]) for n in names]


def _urdf(task):
    """The task's URDF as MuJoCo should read it: without mesh collision elements."""
    tree = ElementTree.parse(str(task.urdf))
    for link in tree.getroot().iter("link"):
        for c in list(link.findall("collision")):
            if c.find("geometry/mesh") is not None:
                link.remove(c)
    return tree


def _base(task, urdf):
    """The task's floating base as sturdy added it: "FreeFlyer", "PlanarXZ", "EulerZyx" or
    None (the URDF's own joints, such as the planar biped's)."""
    names = list(task.q_names)
    if free_flyer(names):
        return "FreeFlyer"
    if names and names[0] in {j.get("name") for j in urdf.getroot().iter("joint")}:
        return None
    for base, joints in sorted(BASE_JOINTS.items(), key=lambda kv: -len(kv[1])):
        if names[:len(joints)] == [j[0] for j in joints]:
            return base
    return None


def _spec(task, urdf, timestep):
    """The MuJoCo spec of the robot, its base and the ground, without contact spheres."""
    spec = mujoco.MjSpec.from_string(ElementTree.tostring(urdf.getroot(), encoding="unicode"))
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
    for g in spec.geoms:  # the URDF's own collision primitives: like every robot geom
        g.contype, g.conaffinity = ROBOT_CONTACT
    ground = spec.worldbody.add_geom()
    ground.name = "ground"
    ground.type = mujoco.mjtGeom.mjGEOM_PLANE
    ground.size = [0.0, 0.0, 1.0]
    ground.friction = [task.friction, 0.005, 0.0001]
    ground.solref = SOLREF
    base, root = _base(task, urdf), _root_link(urdf)
    if base == "FreeFlyer":
        spec.body(root).add_freejoint().name = free_flyer(task.q_names)
    elif base is not None:
        for name, kind, axis in BASE_JOINTS[base]:
            j = spec.body(root).add_joint()
            j.name, j.type, j.axis = name, kind, list(axis)
    return spec


def _root_link(urdf):
    children = {j.find("child").get("link") for j in urdf.getroot().iter("joint")}
    roots = [link.get("name") for link in urdf.getroot().iter("link") if link.get("name") not in children]
    return roots[0]


def _contact_normals(task, urdf, plan):
    """Per contact point: the world's up direction in its body's frame at the plan's first knot
    with the point in stance (none: not in the dict)."""
    model = _spec(task, urdf, 1e-3).compile()
    coords, data = Coordinates(task, model), mujoco.MjData(model)
    out = {}
    for name, body, _ in task.contact_points:
        knots = np.flatnonzero(np.asarray(task.stance[name], dtype=bool))
        if len(knots) == 0:
            continue
        data.qpos[:] = coords.qpos(np.asarray(plan.q[knots[0]]))
        mujoco.mj_kinematics(model, data)
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
        out[name] = data.xmat[bid].reshape(3, 3).T @ np.array([0.0, 0.0, 1.0])
    return out


def _quat_from_z(u):
    """A quaternion (w, x, y, z) that turns the z axis onto the unit vector ``u``."""
    z = np.array([0.0, 0.0, 1.0])
    axis, c = np.cross(z, u), float(z @ u)
    if np.linalg.norm(axis) < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0]) if c > 0 else np.array([0.0, 1.0, 0.0, 0.0])
    q = np.concatenate([[1.0 + c], axis])
    return q / np.linalg.norm(q)


def _add_bodies(spec, task, urdf):
    """Collision bodies for the fall check (module docs): the visual primitives of every link
    that is not a foot, else capsules to its child joints."""
    feet = {body for _, body, _ in task.contact_points}
    visuals = _urdf_visuals(urdf)
    children = {}
    for j in urdf.getroot().iter("joint"):
        origin = j.find("origin")
        xyz = [float(x) for x in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
        children.setdefault(j.find("parent").get("link"), []).append(xyz)
    for link in urdf.getroot().iter("link"):
        name = link.get("name")
        if name in feet or spec.body(name) is None:
            continue  # a foot touches the ground by its spheres
        shapes = visuals.get(name)
        if shapes is None:
            shapes = [(mujoco.mjtGeom.mjGEOM_CAPSULE, end) for end in children.get(name, [])
                      if np.linalg.norm(end) > 0.01]
        for i, (kind, geometry) in enumerate(shapes):
            g = spec.body(name).add_geom()
            g.name = "body_" + name + ("" if i == 0 else "_%d" % i)
            g.type = kind
            if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                g.fromto = [0.0, 0.0, 0.0] + list(geometry)
                g.size = [CAPSULE_RADIUS, 0.0, 0.0]
            else:
                g.size, g.pos, g.quat = geometry
            g.contype, g.conaffinity = ROBOT_CONTACT
            g.mass = 0.0  # the URDF's inertial elements give the masses


def _urdf_visuals(urdf):
    """The boxes, cylinders and spheres of the URDF's <visual> elements by link, as (MuJoCo
    geom type, (size, position, quaternion)). Meshes are left out."""
    out = {}
    for link in urdf.getroot().iter("link"):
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
            out.setdefault(link.get("name"), []).append((kind, (size, xyz, quat)))
    return out
