"""Exact solution of the continuity equation ``rho_t + (v(x) rho)_x = 0``, v > 0.

Along a characteristic ``dx/dt = v(x)`` the flux density ``q = v rho`` is
constant (``q_t + v q_x = v (rho_t + (v rho)_x) = 0``), so

    rho(x, t) = rho0(X) v(X) / v(x),

with ``X`` the foot of the characteristic through (x, t). With the travel time
``T(x) = int_a^x ds / v(s)`` the characteristics are ``T(x(t)) = T(X) + t``,
so ``X`` solves ``T(X) = T(x) - t``: on a periodic domain modulo the period of
T, ``P = T(b)``; on an interval a foot left of a means the characteristic came
in through the left boundary at time ``t - T(x)``, where the inflow density
``rho_b`` is needed.

T is a composite Gauss-Legendre integral on a fixed node grid (``nodes``
sub-intervals, ``order``-point rule: round-off for an analytic 1/v), and the
foot is found by Newton's method with ``T' = 1/v`` inside the node interval
that brackets it -- all vectorised.
"""

from __future__ import annotations

import numpy as np

from ..models import SYSTEMS
from .base import ExactNotAvailable, ExactSolution, Wave

__all__ = ["ContinuityExact"]


def _vectorised(fun):
    """``fun`` as a function returning a float array of the shape of its argument."""

    def call(x):
        x = np.asarray(x, dtype=float)
        return np.broadcast_to(np.asarray(fun(x), dtype=float), x.shape).astype(float, copy=True)

    return call


def _compensated_cumsum(terms) -> np.ndarray:
    """``[0, t0, t0 + t1, ...]`` with Kahan-compensated summation."""
    out = np.zeros(len(terms) + 1)
    total, carry = 0.0, 0.0
    for k, term in enumerate(terms):
        y = float(term) - carry
        new = total + y
        carry = (new - total) - y
        total = new
        out[k + 1] = total
    return out


class ContinuityExact(ExactSolution):
    """Exact ``rho(x, t)`` for ``rho_t + (v(x) rho)_x = 0`` with ``v > 0`` on the domain.

    ``velocity`` is an :class:`~pmbench.expressions.Expression` or any
    vectorised callable v(x); ``rho0`` a vectorised callable; ``domain`` has
    ``.x = (a, b)`` and ``.periodic``. On a periodic domain v and rho0 are taken
    periodic. On an interval, characteristics that entered through the left
    boundary x = a (where ``T(x) < t``) carry the inflow density ``inflow`` --
    a callable ``rho_b(t)`` or a constant -- at the time they entered,
    ``rho = rho_b(t - T(x)) v(a) / v(x)``; without ``inflow`` sampling there
    raises :class:`ExactNotAvailable`. The right boundary is an outflow
    (v > 0) and needs nothing.

    ``waves(t)`` is empty for smooth data. Optional ``rho0_jumps``: positions
    where rho0 is discontinuous; they travel along characteristics and are
    listed as ``contact`` (speed nan: not constant). With ``inflow`` the
    characteristic from (a, 0) is listed too -- a ``contact`` if
    ``rho_b(0) != rho0(a)``, else a ``kink``.

    ``period`` is the travel time ``T(b) - T(a)`` across the domain (the period
    in t of the whole solution on a periodic domain).
    """

    def __init__(self, velocity, rho0, domain, inflow=None, *, rho0_jumps=(), nodes: int = 512, order: int = 16):
        super().__init__(SYSTEMS["continuity"], {"velocity": velocity}, domain)
        self.velocity = _vectorised(velocity)
        self.rho0 = _vectorised(rho0)
        self.periodic = bool(domain.periodic)
        if inflow is None or callable(inflow):
            self.inflow = None if inflow is None else _vectorised(inflow)
        else:
            value = float(inflow)
            self.inflow = lambda t: np.full(np.shape(t), value)
        self.rho0_jumps = np.asarray(rho0_jumps, dtype=float).reshape(-1)
        a, b = (float(e) for e in domain.x)
        self.a, self.b = a, b
        self._gauss_nodes, self._gauss_weights = np.polynomial.legendre.leggauss(order)
        self._z = np.linspace(a, b, nodes + 1)
        vz = self.velocity(self._z)
        self._vz = vz
        if not np.all(np.isfinite(vz)) or vz.min() <= 0:
            raise ValueError("the velocity must be positive and finite on the domain")
        pieces = self._travel_time_from(self._z[:-1], self._z[1:])
        self._T = _compensated_cumsum(pieces)
        self.period = float(self._T[-1])

    # --- travel time ------------------------------------------------------------
    def _travel_time_from(self, z, x):
        """``int_z^x ds / v(s)`` by the Gauss-Legendre rule on [z, x] (arrays)."""
        z = np.asarray(z, dtype=float)
        x = np.asarray(x, dtype=float)
        half = 0.5 * (x - z)
        s = (z + half)[..., None] + half[..., None] * self._gauss_nodes
        return half * (self._gauss_weights / self.velocity(s)).sum(axis=-1)

    def travel_time(self, x) -> np.ndarray:
        """``T(x) = int_a^x ds / v(s)`` for x in [a, b]."""
        x = np.asarray(x, dtype=float)
        k = np.clip(np.searchsorted(self._z, x, side="right") - 1, 0, self._z.size - 2)
        return self._T[k] + self._travel_time_from(self._z[k], x)

    def _position(self, tau) -> np.ndarray:
        """The x in [a, b] with ``T(x) = tau`` (tau in [0, T(b)]): cubic Hermite
        interpolation of x(T) in the node interval bracketing tau (dx/dT = v),
        then Newton ``x <- x - (T(x) - tau) v(x)`` (T' = 1/v) until the step is
        round-off."""
        tau = np.asarray(tau, dtype=float)
        shape = tau.shape
        tau = tau.reshape(-1)
        k = np.clip(np.searchsorted(self._T, tau, side="right") - 1, 0, self._z.size - 2)
        lo, hi = self._z[k], self._z[k + 1]
        dT = self._T[k + 1] - self._T[k]
        s = (tau - self._T[k]) / dT
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        x = h00 * lo + h10 * dT * self._vz[k] + h01 * hi + h11 * dT * self._vz[k + 1]
        x = np.clip(x, lo, hi)
        active = np.arange(tau.size)
        for _ in range(50):
            xa, ka = x[active], k[active]
            r = self._T[ka] + self._travel_time_from(self._z[ka], xa) - tau[active]
            x_new = np.clip(xa - r * self.velocity(xa), lo[active], hi[active])
            x[active] = x_new
            moving = np.abs(x_new - xa) > 4e-16 * (1.0 + np.abs(xa))
            active = active[moving]
            if active.size == 0:
                break
        return x.reshape(shape)

    def foot(self, x, t: float):
        """``(X, entered)``: the foot X of the characteristic through (x, t) and,
        on an interval, the time the characteristic came in through x = a
        (nan where it started inside at t = 0)."""
        x = np.asarray(x, dtype=float)
        if self.periodic:
            x = self.domain.wrap(x)
        tau = self.travel_time(x) - t
        entered = np.full(x.shape, np.nan)
        if self.periodic:
            tau = np.mod(tau, self.period)
            tau = np.where(tau >= self.period, 0.0, tau)
        else:
            inside = tau >= 0
            entered = np.where(inside, np.nan, -tau)
            tau = np.where(inside, tau, 0.0)
        return self._position(tau), entered

    # --- the contract -------------------------------------------------------------
    def sample(self, x, t: float) -> dict[str, np.ndarray]:
        """``{"rho": rho0(X) v(X) / v(x)}`` (inflow values where the foot is the left boundary)."""
        if not float(t) >= 0:
            raise ValueError(f"the time must be a non-negative number, got {t!r}")
        x = np.asarray(x, dtype=float)
        xw = self.domain.wrap(x) if self.periodic else x
        X, entered = self.foot(xw, t)
        q = self.rho0(X) * self.velocity(X)
        came_in = np.isfinite(entered)
        if came_in.any():
            if self.inflow is None:
                where = float(xw[came_in].min())
                raise ExactNotAvailable(
                    f"the characteristic through x = {where:g} at t = {t:g} entered through the left boundary "
                    f"x = {self.a:g}; give ContinuityExact an inflow density rho_b(t)"
                )
            q = np.where(came_in, self.inflow(np.where(came_in, entered, 0.0)) * float(self.velocity(self.a)), q)
        return {"rho": q / self.velocity(xw)}

    def _carry(self, x0, t: float) -> np.ndarray:
        """Where the characteristics from x0 at time 0 are at time t (those still in the domain)."""
        tau = self.travel_time(np.asarray(x0, dtype=float)) + t
        if self.periodic:
            tau = np.mod(tau, self.period)
        else:
            tau = tau[tau <= self.period]
        return self._position(tau)

    def waves(self, t: float) -> list[Wave]:
        """[] for smooth data; carried ``rho0_jumps`` and the inflow front otherwise."""
        out = [Wave("contact", float(x)) for x in self._carry(self.rho0_jumps, t)] if self.rho0_jumps.size else []
        if self.inflow is not None and not self.periodic and 0 < t <= self.period:
            jump = float(self.inflow(np.array(0.0))) != float(self.rho0(np.array(self.a)))
            out.append(Wave("contact" if jump else "kink", float(self._position(np.array(t)))))
        return sorted(out, key=lambda w: w.x)
