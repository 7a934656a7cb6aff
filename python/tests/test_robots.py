"""Third-party robots: every URDF of example-robot-data that Pinocchio loads, sturdy loads, with
the same dynamics (Pinocchio is the oracle). Skipped, saying why, without the `robots` extra
(`pip install "./python[robots]"`)."""

import importlib.metadata
import pathlib

import numpy as np
import pytest

import sturdy

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip package `pin`) is not installed")


def robots_folder():
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    folder = pathlib.Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    return folder if folder.is_dir() else None


ROBOTS = robots_folder()
if ROBOTS is None:
    pytest.skip("example-robot-data is not installed", allow_module_level=True)
URDFS = sorted(ROBOTS.rglob("*.urdf"))


def pinocchio_model(path, free_flyer=True, mimic=True):
    """Pinocchio's model: ``mimic`` its mimic joints as dependent coordinates (sturdy's
    default), else independent ones (Pinocchio's default, sturdy's ``independent_mimics``)."""
    try:
        if free_flyer:
            return pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer(), mimic=mimic)
        return pin.buildModelFromUrdf(str(path), mimic=mimic)
    except (RuntimeError, ValueError):
        return None


@pytest.mark.parametrize("base", ["free-flyer", "none"])
def test_every_urdf_pinocchio_loads_loads(base):
    assert len(URDFS) >= 60, f"only {len(URDFS)} URDFs under {ROBOTS}"
    refused, nv = [], {}
    for path in URDFS:
        # Mimic joints dependent, as sturdy loads them, and independent, as Pinocchio does by
        # default: the same velocities and mass as Pinocchio's either way.
        for independent in (False, True):
            model = pinocchio_model(path, free_flyer=base == "free-flyer", mimic=not independent)
            if model is None:
                continue
            try:
                robot = sturdy.Robot(path, base=base, independent_mimics=independent)
                assert (robot.nv, robot.mass) == (model.nv, pytest.approx(pin.computeTotalMass(model)))
                nv[path, independent] = robot.nv
            except sturdy.SturdyError as e:
                refused.append(f"{path.name}: {e}")
    assert not refused, "\n".join(refused)
    loaded = [p for p in URDFS if (p, False) in nv]
    with_mimics = [p for p in loaded if (p, True) in nv and nv[p, False] < nv[p, True]]
    assert len(loaded) >= 60 and len(with_mimics) >= 3, (len(loaded), with_mimics)


class Coordinates:
    """Pinocchio's q and v from sturdy's, matched by joint name: sturdy keeps the URDF's order
    of children, Pinocchio sorts them by joint name, and Pinocchio writes a continuous joint's
    angle as (cos, sin)."""

    def __init__(self, robot, model):
        q_index = {n: i for i, n in enumerate(robot.q_names)}
        v_index = {n: i for i, n in enumerate(robot.v_names)}
        self.q_parts, self.v_map = [], np.zeros(model.nv, dtype=int)
        for jid in range(1, model.njoints):
            name, joint = model.names[jid], model.joints[jid]
            if "Mimic" in joint.shortname():
                continue  # no coordinate of its own, in either library
            if joint.nq == 7:
                first = q_index[f"{name}_x"]
                self.q_parts.append((joint.idx_q, "free", first))
                self.v_map[joint.idx_v : joint.idx_v + 6] = range(
                    v_index[f"{name}_vx"], v_index[f"{name}_vx"] + 6
                )
            else:
                assert joint.nv == 1, f"{name}: nq {joint.nq}, nv {joint.nv}"
                kind = "angle" if joint.nq == 2 else "scalar"
                self.q_parts.append((joint.idx_q, kind, q_index[name]))
                self.v_map[joint.idx_v] = v_index[name]
        self.nq = model.nq

    def q(self, q):
        out = np.zeros(self.nq)
        for at, kind, i in self.q_parts:
            if kind == "free":
                out[at : at + 7] = q[i : i + 7]
            elif kind == "angle":
                out[at : at + 2] = np.cos(q[i]), np.sin(q[i])
            else:
                out[at] = q[i]
        return out

    def v(self, v):
        return np.asarray(v)[self.v_map]


COMPARED = [
    "solo_description/robots/solo12.urdf",
    "talos_data/robots/talos_reduced.urdf",
    "anymal_c_simple_description/urdf/anymal.urdf",
    "go1_description/urdf/go1.urdf",
    "romeo_description/urdf/romeo_small.urdf",
    "tiago_description/robots/tiago.urdf",
    "panda_description/urdf/panda.urdf",
]


@pytest.mark.parametrize("name", COMPARED)
def test_dynamics_equal_pinocchios(name):
    path = ROBOTS / name
    model = pinocchio_model(path)
    assert model is not None, f"Pinocchio refuses {name}"
    data = model.createData()
    robot = sturdy.Robot(path, base="free-flyer")
    assert robot.nv == model.nv
    assert robot.mass == pytest.approx(pin.computeTotalMass(model), rel=1e-12)
    c = Coordinates(robot, model)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = robot.neutral()
        q[:3] = rng.uniform(-1, 1, 3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        q[7:] = rng.uniform(-1, 1, robot.nq - 7)
        v, a = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        qp, vp, ap = c.q(q), c.v(v), c.v(a)
        tau = robot.rnea(q, v, a)
        np.testing.assert_allclose(
            c.v(tau), pin.rnea(model, data, qp, vp, ap), rtol=1e-10, atol=1e-10
        )
        mass = robot.crba(q)
        mass_pin = pin.crba(model, data, qp)
        mass_pin = np.triu(mass_pin) + np.triu(mass_pin, 1).T
        np.testing.assert_allclose(
            mass[np.ix_(c.v_map, c.v_map)], mass_pin, rtol=1e-10, atol=1e-10
        )
        np.testing.assert_allclose(
            robot.center_of_mass(q), pin.centerOfMass(model, data, qp), atol=1e-12
        )
        if not any("moves only massless links" in w for w in robot.warnings):
            np.testing.assert_allclose(
                c.v(robot.aba(q, v, tau)), ap, rtol=1e-7, atol=1e-7
            )


def test_impossible_tensors_are_named_and_refused_when_strict():
    path = ROBOTS / "tiago_description/robots/tiago.urdf"
    warnings = sturdy.Robot(path, base="free-flyer").warnings
    antennas = [w for w in warnings if "antenna" in w and "indefinite" in w]
    assert len(antennas) == 2, warnings
    with pytest.raises(sturdy.SturdyError, match="strict.*base_antenna_left_link.*base_antenna_right_link"):
        sturdy.Robot(path, base="free-flyer", strict=True)
