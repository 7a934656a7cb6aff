"""sturdy's coordinates and MuJoCo's, and a configuration moved along a tangent vector.

sturdy uses Pinocchio's conventions. A free-flyer base (``floating_base: FreeFlyer``, the joint
``root_joint``) has ``q = (x, y, z, qx, qy, qz, qw)`` and ``v = (ν, ω)``, its linear and angular
velocity both in the base's own frame; ``a = dv/dt`` of those components. Moving ``q`` along a
tangent vector ``ξ = (ν, ω)`` is ``q ⊕ ξ = M · exp(ξ)`` on SE(3) (:func:`integrate`). MuJoCo's free
joint has ``qpos = (x, y, z, qw, qx, qy, qz)`` and ``qvel`` = (linear velocity in the world frame,
angular velocity in the body frame). Scalar joints are one coordinate in both, matched by name.
"""

import numpy as np

#: sturdy's names of a free-flyer's coordinates, after the joint's name.
FREE_FLYER = ("x", "y", "z", "qx", "qy", "qz", "qw")


def free_flyer(q_names):
    """The name of the free-flyer joint that leads ``q_names``, or None (sturdy puts the base
    first)."""
    names = list(q_names)
    if len(names) < 7:
        return None
    joint = names[0][: -len("_x")] if names[0].endswith("_x") else None
    if joint is None or names[:7] != ["%s_%s" % (joint, s) for s in FREE_FLYER]:
        return None
    return joint


def quat_multiply(a, b):
    """``a ⊗ b`` of quaternions ``(x, y, z, w)``."""
    av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
    return np.concatenate([aw * bv + bw * av + np.cross(av, bv), [aw * bw - av @ bv]])


def quat_exp(omega):
    """The unit quaternion ``(x, y, z, w)`` of the rotation vector ``omega``."""
    theta = float(np.linalg.norm(omega))
    # sin(θ/2)/θ by its series near 0, where the quotient loses its digits.
    s = 0.5 - theta**2 / 48.0 if theta < 1e-4 else np.sin(0.5 * theta) / theta
    return np.concatenate([s * np.asarray(omega, dtype=float), [np.cos(0.5 * theta)]])


def rotation(quat):
    """The rotation matrix of the unit quaternion ``(x, y, z, w)``."""
    x, y, z, w = quat
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def se3_exp(xi):
    """The SE(3) exponential of ``ξ = (ν, ω)``: (translation ``V(ω) ν``, quaternion ``exp(ω)``),
    ``V(ω) = 1 + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²``."""
    nu, omega = np.asarray(xi[:3], dtype=float), np.asarray(xi[3:6], dtype=float)
    theta = float(np.linalg.norm(omega))
    if theta < 1e-4:  # the coefficients' series: 1/2 − θ²/24, 1/6 − θ²/120
        a, b = 0.5 - theta**2 / 24.0, 1.0 / 6.0 - theta**2 / 120.0
    else:
        a, b = (1 - np.cos(theta)) / theta**2, (theta - np.sin(theta)) / theta**3
    k = _skew(omega)
    return (np.eye(3) + a * k + b * k @ k) @ nu, quat_exp(omega)


def integrate(q, xi, free):
    """``q ⊕ ξ``: scalar coordinates ``q + ξ``; a leading free-flyer (``free``) moved by the SE(3)
    exponential in its own frame, ``p + R dp``, ``quat ⊗ exp(ω)`` (Pinocchio's ``integrate``)."""
    q, xi = np.asarray(q, dtype=float), np.asarray(xi, dtype=float)
    if not free:
        return q + xi
    dp, dquat = se3_exp(xi[:6])
    out = np.empty_like(q)
    out[:3] = q[:3] + rotation(q[3:7]) @ dp
    quat = quat_multiply(q[3:7], dquat)
    out[3:7] = quat / np.linalg.norm(quat)
    out[7:] = q[7:] + xi[6:]
    return out
