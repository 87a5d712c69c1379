"""Exact solution of the continuity equation rho_t + (v(x) rho)_x = 0 (ContinuityExact).

Tolerances are round-off, the accuracy requested from an independent ODE
solve, or closed forms; none comes from a previous run of the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from pmbench.case import Domain
from pmbench.exact_solutions.base import ExactNotAvailable
from pmbench.exact_solutions.continuity import ContinuityExact
from pmbench.expressions import Expression

PERIODIC = Domain((0.0, 1.0), "periodic", "periodic")
OUTFLOW = Domain((0.0, 1.0), "outflow", "outflow")
VELOCITY = Expression("1 + 0.5*sin(2*pi*x)")


def rho0(x):
    """Smooth, positive, periodic; int_0^1 rho0 = 1 (the cos and sin terms integrate to 0)."""
    return 1.0 + 0.3 * np.cos(2 * np.pi * x) + 0.1 * np.sin(4 * np.pi * x)


def gauss_integral(fun, a, b, cells=64, order=20):
    edges = np.linspace(a, b, cells + 1)
    g, w = np.polynomial.legendre.leggauss(order)
    half = 0.5 * np.diff(edges)[:, None]
    x = 0.5 * (edges[:-1] + edges[1:])[:, None] + half * g
    return float(np.sum(fun(x.ravel()).reshape(x.shape) * w * half))


def test_travel_time_period_has_the_closed_form():
    """int_0^1 dx / (1 + b sin 2 pi x) = 1/sqrt(1 - b^2): 2/sqrt(3) for b = 1/2."""
    sol = ContinuityExact(VELOCITY, rho0, PERIODIC)
    assert abs(sol.period - 2 / math.sqrt(3)) <= 1e-14
    # and the solution returns to rho0 after one period
    x = np.linspace(0, 1, 1001)
    assert np.abs(sol.sample(x, sol.period)["rho"] - rho0(x)).max() <= 1e-12


@settings(max_examples=25, deadline=None)
@given(st.floats(0.0, 0.9), st.floats(0.0, 5.0))
def test_mass_is_conserved_on_the_periodic_domain(amplitude, t):
    """int_0^1 rho(x, t) dx = int_0^1 rho0 = 1 for v = 1 + b sin(2 pi x), any b < 1 and t."""
    v = Expression(f"1 + {amplitude!r}*sin(2*pi*x)")
    sol = ContinuityExact(v, rho0, PERIODIC)
    mass = gauss_integral(lambda x: sol.sample(x, t)["rho"], 0.0, 1.0)
    assert abs(mass - 1.0) <= 1e-12
    assert sol.waves(t) == []


@pytest.mark.parametrize("x", [0.05, 0.37, 0.5, 0.81, 0.999])
def test_agrees_with_an_independent_ode_solve(x):
    """Backward: dX/ds = -v(X) from x over time t gives the foot; forward from it,
    dx/dt = v, drho/dt = -v'(x) rho (the Lagrangian form, which does not use rho v = const),
    gives rho(x, t); DOP853 with rtol 1e-12."""
    t = 0.9
    sol = ContinuityExact(VELOCITY, rho0, PERIODIC)
    dv = VELOCITY.derivative()
    back = solve_ivp(lambda s, y: -VELOCITY(y), (0.0, t), [x], method="DOP853", rtol=1e-12, atol=1e-14)
    foot = float(back.y[0, -1])
    fwd = solve_ivp(lambda s, y: [float(VELOCITY(np.array(y[0]))), -float(dv(np.array(y[0]))) * y[1]],
                    (0.0, t), [foot, float(rho0(foot))], method="DOP853", rtol=1e-12, atol=1e-14)
    assert abs(fwd.y[0, -1] - x) <= 1e-10
    X, _ = sol.foot(np.array([x]), t)
    assert abs(float(PERIODIC.wrap(X[0] - foot + 0.5)) - 0.5) <= 1e-10
    assert abs(sol.sample(np.array([x]), t)["rho"][0] - fwd.y[1, -1]) <= 1e-10


def test_constant_velocity_translates():
    c = 0.7
    sol = ContinuityExact(Expression("0.7"), rho0, PERIODIC)
    x = np.linspace(0, 1, 513)
    for t in (0.3, 1.9):
        assert np.abs(sol.sample(x, t)["rho"] - rho0(x - c * t)).max() <= 1e-13


def test_inflow_through_the_left_boundary():
    """v = 1 + x on [0, 1]: T(x) = log(1 + x), so the foot is X = (1 + x) e^{-t} - 1 and
    rho = rho0(X) (1 + X)/(1 + x) while X >= 0; otherwise the characteristic entered at
    time t - log(1 + x), carrying rho_b there: rho = rho_b(t - log(1 + x)) * 1/(1 + x)."""
    v = Expression("1 + x")
    r0 = lambda x: 2.0 + np.sin(3 * x)  # noqa: E731
    rb = lambda s: 1.0 + 0.5 * np.cos(s)  # noqa: E731
    t = 0.4
    x = np.linspace(0, 1, 401)
    X = (1 + x) * np.exp(-t) - 1
    expected = np.where(X >= 0, r0(np.maximum(X, 0)) * (1 + np.maximum(X, 0)) / (1 + x), rb(t - np.log1p(x)) / (1 + x))
    sol = ContinuityExact(v, r0, OUTFLOW, inflow=rb)
    assert abs(sol.period - math.log(2)) <= 1e-14
    assert np.abs(sol.sample(x, t)["rho"] - expected).max() <= 1e-13
    (front,) = sol.waves(t)  # the characteristic from (0, 0): x = e^t - 1, a jump since rho_b(0) = 1.5 != rho0(0) = 2
    assert front.kind == "contact" and abs(front.x - math.expm1(t)) <= 1e-14
    no_inflow = ContinuityExact(v, r0, OUTFLOW)
    with pytest.raises(ExactNotAvailable, match="left boundary"):
        no_inflow.sample(x, t)
    right = x > math.expm1(t)
    assert np.abs(no_inflow.sample(x[right], t)["rho"] - expected[right]).max() <= 1e-13
    constant = ContinuityExact(v, r0, OUTFLOW, inflow=1.5)
    left = ~right
    assert np.abs(constant.sample(x[left], t)["rho"] - 1.5 / (1 + x[left])).max() <= 1e-13


def test_jumps_of_rho0_travel_along_characteristics():
    """A jump at x0 is at T^{-1}(T(x0) + t): for v = 1 + x, at (1 + x0) e^t - 1."""
    v = Expression("1 + x")
    r0 = lambda x: np.where(x < 0.2, 1.0, 3.0)  # noqa: E731
    sol = ContinuityExact(v, r0, OUTFLOW, rho0_jumps=[0.2])
    (jump,) = sol.waves(0.3)
    assert jump.kind == "contact" and abs(jump.x - (1.2 * math.exp(0.3) - 1)) <= 1e-14
    assert sol.waves(1.0) == []  # it has left the domain: 1.2 e - 1 > 1
