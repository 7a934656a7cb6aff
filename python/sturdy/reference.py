"""A solved plan as a function of time, interpolated between knots the way its collocation
scheme integrates it, so that a tracking controller follows the motion the solver verified.

    ref = Reference(solution)
    q, v, a, u, lam, k = ref.at(0.4125)

The schemes (docs/tasks.md, `scheme`), with ``τ = t − t_k`` in the interval ``[t_k, t_{k+1}]``
of length ``h``:

- ``ConstantAcceleration``: a, u and λ of knot k hold over the interval (zero-order hold);
  ``v = v_k + a_k τ``, ``q = q_k + v_k τ + a_k τ²/2``. Interpolating u linearly instead would
  feed the next knot's torques half an interval (12.5 ms on the walks) early.
- ``Trapezoidal``: a, u, λ linear; each of q, v quadratic with its derivative linear
  (M. Kelly, SIAM Review 59(4), 2017, Eq 4.10).
- ``SecondOrderTrapezoidal``: a, u, λ linear; v quadratic, q cubic (the polynomial of the
  scheme's q rule, thesis Appendix B).
- ``HermiteSimpson``: a, u, λ quadratic through the knots and the interval's midpoint; q, v
  cubic (Kelly Eq 4.13, 4.14).

A free-flyer base moves on SE(3): each scheme's polynomial gives the displacement ``ξ(τ)`` in
the tangent space and ``q = q_k ⊕ ξ(τ)`` (:func:`sturdy.coordinates.integrate`), as the solver's
configuration defect has it at ``τ = h``.

At a plastic impact (result.json's ``impacts``) the velocity jumps: the interval into the
impact knot ends at the velocity before it (the ``v_minus.*`` columns), the knot itself holds
the velocity after it.

After the last knot: the final pose at rest (v = a = 0) with the final torques and forces.
"""

import json

import numpy as np

from .coordinates import free_flyer, integrate

SCHEMES = ("ConstantAcceleration", "Trapezoidal", "SecondOrderTrapezoidal", "HermiteSimpson")


class Reference:
    """The plan of ``solution`` at any time; contact forces side by side in the order of
    ``solution.task.contact_points`` (x, z per point on a planar robot)."""

    def __init__(self, solution):
        result = json.loads(solution.json())
        self.scheme = result["task"]["scheme"]
        if self.scheme not in SCHEMES:
            raise ValueError("scheme %r: not one of %s" % (self.scheme, ", ".join(SCHEMES)))
        contacts = [name for name, _, _ in solution.task.contact_points]
        self.t = np.asarray(solution.t)
        self.q, self.v, self.a, self.u = (np.asarray(x) for x in (solution.q, solution.v, solution.a, solution.u))
        self.lam = np.hstack([solution.forces[c] for c in contacts]) if contacts else np.zeros((len(self.t), 0))
        self.free = free_flyer(solution.task.q_names) is not None
        # The velocity each interval ends at: v⁻ into an impact knot.
        self.v_end = self.v.copy()
        columns = result["trajectory"].get("components", {})
        for k in result.get("impacts", []):
            self.v_end[k] = [columns["v_minus." + n][k] for n in solution.task.v_names]
        self.mid = None
        if self.scheme == "HermiteSimpson":
            # result.json's midpoints: one column per coordinate, joint or force component.
            m = result["midpoints"]
            task = solution.task
            names = {"q": task.q_names, "v": task.v_names, "a": task.v_names, "u": task.u_names}
            cols = {x: np.array([m[x][n] for n in names[x]]).T for x in names}
            keys = [k for c in contacts for k in sorted(m["lambda"]) if k.split(".")[0] == c]
            lam = np.array([m["lambda"][k] for k in keys]).T if keys else np.zeros((len(m["t"]), 0))
            self.mid = (cols["q"], cols["v"], cols["a"], cols["u"], lam)

    def knot(self, t):
        """The knot that starts the interval holding ``t`` (the last knot after the plan)."""
        return min(max(int(np.searchsorted(self.t, t, side="right")) - 1, 0), len(self.t) - 1)

    def at(self, t):
        """(q, v, a, u, λ, k) at time ``t``; k is :meth:`knot`."""
        k = self.knot(t)
        if k == len(self.t) - 1:
            zero = np.zeros_like(self.v[-1])
            return self.q[-1], zero, zero, self.u[-1], self.lam[-1], k
        h = self.t[k + 1] - self.t[k]
        tau = max(t - self.t[k], 0.0)
        s = tau / h
        q0, v0, a0, v1, a1 = self.q[k], self.v[k], self.a[k], self.v_end[k + 1], self.a[k + 1]
        if self.scheme == "ConstantAcceleration":
            q = integrate(q0, v0 * tau + 0.5 * a0 * tau**2, self.free)
            return q, v0 + a0 * tau, a0, self.u[k], self.lam[k], k
        linear = [(1 - s) * x[k] + s * x[k + 1] for x in (self.a, self.u, self.lam)]
        if self.scheme == "Trapezoidal":
            q = integrate(q0, v0 * tau + (v1 - v0) * tau**2 / (2 * h), self.free)
            v = v0 + a0 * tau + (a1 - a0) * tau**2 / (2 * h)
            return (q, v) + tuple(linear) + (k,)
        if self.scheme == "SecondOrderTrapezoidal":
            q = integrate(q0, v0 * tau + 0.5 * a0 * tau**2 + (a1 - a0) * tau**3 / (6 * h), self.free)
            v = v0 + a0 * tau + (a1 - a0) * tau**2 / (2 * h)
            return (q, v) + tuple(linear) + (k,)
        qm, vm, am, um, lm = (x[k] for x in self.mid)
        q = integrate(q0, _simpson_state(0.0, v0, vm, v1, tau, h), self.free)
        v = _simpson_state(v0, a0, am, a1, tau, h)
        a, u, lam = (_quadratic(x0, xm, x1, tau, h) for x0, xm, x1 in (
            (a0, am, a1), (self.u[k], um, self.u[k + 1]), (self.lam[k], lm, self.lam[k + 1])))
        return q, v, a, u, lam, k


def _quadratic(x0, xm, x1, tau, h):
    """The quadratic through (0, x0), (h/2, xm), (h, x1) at τ (Kelly Eq 4.14)."""
    return (2 / h**2) * ((tau - h / 2) * (tau - h) * x0 - 2 * tau * (tau - h) * xm + tau * (tau - h / 2) * x1)


def _simpson_state(x0, f0, fm, f1, tau, h):
    """The cubic state of Hermite-Simpson collocation whose derivative is the quadratic
    through f0, fm, f1 (Kelly Eq 4.13)."""
    return (x0 + f0 * tau + 0.5 * (-3 * f0 + 4 * fm - f1) * tau**2 / h
            + (2 * f0 - 4 * fm + 2 * f1) * tau**3 / (3 * h**2))
