"""The LeBlanc shock tube against pmbench.exact_solutions.euler.EulerRiemann.

Problem: gamma = 5/3, rho = 1 | 1e-3, specific internal energy e = 0.1 | 1e-7
(p = (gamma-1) rho e = 2/30 | (2/3) 1e-10), u = 0, x in [0, 9], x0 = 3,
t = 6. A pressure ratio of 1e9 and a density ratio of 1e3: a left
rarefaction, a contact, and a right shock into an almost cold gas.

The star state is computed here a second time by an independent
implementation written from Toro, *Riemann Solvers and Numerical Methods for
Fluid Dynamics* (3rd ed.), ch. 4: the pressure function
``f(p) = f_L(p) + f_R(p) + u_R - u_L`` (eqs. 4.5-4.7), Newton's iteration
(4.44) from the PVRS guess (4.47) with a bisection safeguard, ``u*`` from
(4.9), the star densities from the isentrope (4.23) and the shock adiabat
(4.50), the shock speed from (4.59) and the fan from (4.56). Both solvers
converge to ~1e-14, so they must agree to ``AGREE_RTOL = 1e-10`` with four
orders of margin.

Published values: the ryujin code (conservation-laws/ryujin,
``source/euler/initial_state_leblanc.h``, the analytic LeBlanc solution)
prints, with x0 = 0, ``contact_velocity = 0.62183867139173454``,
``contact_pressure = 0.51557792765096996e-03``,
``pre_contact_density = 5.4079335349316249e-02``,
``post_contact_density = 3.9999980604299963e-03``,
``right_shock_speed = 0.82911836253346982``,
``rarefaction_speed = 0.49578489518897934`` (the fan's tail), i.e. 17
significant digits, as a double-precision root; we assert 1e-12 relative.
So ``p* = 5.156e-4``, ``u* = 0.6218``, and at t = 6 the shock is at
x = 3 + 6 S = 7.975 ("near x = 8").
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pmbench.exact_solutions.euler import EulerRiemann
from pmbench.models.euler import Euler
from pmbench.quadrature import cell_integrals

GAMMA = 5.0 / 3.0
X0, T, DOMAIN = 3.0, 6.0, (0.0, 9.0)
LEFT = {"rho": 1.0, "u": 0.0, "p": (GAMMA - 1.0) * 1.0 * 0.1}
RIGHT = {"rho": 1e-3, "u": 0.0, "p": (GAMMA - 1.0) * 1e-3 * 1e-7}
AGREE_RTOL = 1e-10
PUBLISHED_RTOL = 1e-12

RYUJIN = {
    "u_star": 0.62183867139173454,
    "p_star": 0.51557792765096996e-03,
    "rho_star_left": 5.4079335349316249e-02,
    "rho_star_right": 3.9999980604299963e-03,
    "shock_speed": 0.82911836253346982,
    "tail_speed": 0.49578489518897934,
}


# --- an independent star-state solver (Toro ch. 4) -----------------------------------------

def toro_pressure_function(p, rho, pk, gamma):
    """(f_K, f_K') of Toro (4.6)/(4.7) and their derivatives (4.37)."""
    ck = math.sqrt(gamma * pk / rho)
    if p > pk:  # shock
        A = 2.0 / ((gamma + 1.0) * rho)
        B = (gamma - 1.0) / (gamma + 1.0) * pk
        q = math.sqrt(A / (B + p))
        return (p - pk) * q, q * (1.0 - 0.5 * (p - pk) / (B + p))
    # rarefaction
    f = 2.0 * ck / (gamma - 1.0) * ((p / pk) ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)
    df = (1.0 / (rho * ck)) * (p / pk) ** (-(gamma + 1.0) / (2.0 * gamma))
    return f, df


def toro_star_state(left, right, gamma, tol=1e-15, max_iter=200):
    """Star pressure and velocity, star densities, right-shock and left-fan speeds."""
    rl, ul, pl = left["rho"], left["u"], left["p"]
    rr, ur, pr = right["rho"], right["u"], right["p"]
    cl, cr = math.sqrt(gamma * pl / rl), math.sqrt(gamma * pr / rr)
    du = ur - ul

    def f(p):
        fl, dfl = toro_pressure_function(p, rl, pl, gamma)
        fr, dfr = toro_pressure_function(p, rr, pr, gamma)
        return fl + fr + du, dfl + dfr

    # bracket: f is increasing, f(0+) = du - 2 (cl + cr)/(gamma-1) < 0 (no vacuum)
    lo, hi = 0.0, max(pl, pr)
    while f(hi)[0] < 0.0:
        lo, hi = hi, 2.0 * hi
    p = max(0.5 * (pl + pr) - 0.125 * du * (rl + rr) * (cl + cr), 1e-6 * min(pl, pr))  # PVRS (4.47)
    for _ in range(max_iter):
        fp, dfp = f(p)
        if fp < 0.0:
            lo = max(lo, p)
        else:
            hi = min(hi, p)
        new = p - fp / dfp
        if not lo < new < hi:  # safeguard: bisection
            new = 0.5 * (lo + hi)
        if 2.0 * abs(new - p) / (new + p) <= tol:  # Toro's CHA criterion (4.45)
            p = new
            break
        p = new
    else:
        raise RuntimeError("no convergence")
    fl, fr = toro_pressure_function(p, rl, pl, gamma)[0], toro_pressure_function(p, rr, pr, gamma)[0]
    u = 0.5 * (ul + ur) + 0.5 * (fr - fl)  # (4.9)
    g6 = (gamma - 1.0) / (gamma + 1.0)
    assert p < pl and p > pr  # left rarefaction, right shock (true for LeBlanc)
    rho_l = rl * (p / pl) ** (1.0 / gamma)  # isentrope (4.23)
    rho_r = rr * (p / pr + g6) / (g6 * p / pr + 1.0)  # shock adiabat (4.50)
    shock = ur + cr * math.sqrt((gamma + 1.0) / (2.0 * gamma) * p / pr + (gamma - 1.0) / (2.0 * gamma))  # (4.59)
    tail = u - cl * (p / pl) ** ((gamma - 1.0) / (2.0 * gamma))  # u* - c*L
    return {"p_star": p, "u_star": u, "rho_star_left": rho_l, "rho_star_right": rho_r,
            "shock_speed": shock, "tail_speed": tail, "head_speed": ul - cl}


@pytest.fixture(scope="module")
def leblanc():
    return EulerRiemann(LEFT, RIGHT, GAMMA, x0=X0)


@pytest.fixture(scope="module")
def independent():
    return toro_star_state(LEFT, RIGHT, GAMMA)


def speeds(sol):
    return {w.kind: w.speed for w in sol.waves(T)}


def test_wave_pattern_is_rarefaction_contact_shock(leblanc):
    assert (leblanc.left_wave, leblanc.right_wave, leblanc.vacuum) == ("rarefaction", "shock", False)
    assert [w.kind for w in leblanc.waves(T)] == ["rarefaction_head", "rarefaction_tail", "contact", "shock"]


@pytest.mark.parametrize("key", ["p_star", "u_star", "rho_star_left", "rho_star_right"])
def test_star_state_agrees_with_the_independent_toro_solver(leblanc, independent, key):
    assert getattr(leblanc, key) == pytest.approx(independent[key], rel=AGREE_RTOL)


def test_wave_speeds_agree_with_the_independent_toro_solver(leblanc, independent):
    s = speeds(leblanc)
    assert s["shock"] == pytest.approx(independent["shock_speed"], rel=AGREE_RTOL)
    assert s["rarefaction_tail"] == pytest.approx(independent["tail_speed"], rel=AGREE_RTOL)
    assert s["rarefaction_head"] == pytest.approx(independent["head_speed"], rel=AGREE_RTOL)
    assert s["contact"] == pytest.approx(independent["u_star"], rel=AGREE_RTOL)


@pytest.mark.parametrize("key", ["p_star", "u_star", "rho_star_left", "rho_star_right"])
def test_star_state_matches_the_published_values(leblanc, key):
    assert getattr(leblanc, key) == pytest.approx(RYUJIN[key], rel=PUBLISHED_RTOL)


def test_wave_positions_match_the_published_speeds(leblanc):
    """Shock at 3 + 6 * 0.829118 = 7.9747 ("near x = 8" at t = 6), fan tail at 5.9747,
    contact at 6.7310, fan head at 3 - 6/3 = 1: all waves stay inside [0, 9]."""
    w = {x.kind: x.x for x in leblanc.waves(T)}
    assert w["shock"] == pytest.approx(X0 + T * RYUJIN["shock_speed"], rel=PUBLISHED_RTOL)
    assert w["rarefaction_tail"] == pytest.approx(X0 + T * RYUJIN["tail_speed"], rel=PUBLISHED_RTOL)
    assert w["contact"] == pytest.approx(X0 + T * RYUJIN["u_star"], rel=PUBLISHED_RTOL)
    assert w["rarefaction_head"] == pytest.approx(1.0, rel=1e-14)
    assert 7.9 < w["shock"] < 8.0 and DOMAIN[0] < w["rarefaction_head"] and w["shock"] < DOMAIN[1]


def test_shock_is_nearly_the_strong_shock_limit(leblanc):
    """rho*_R/rho_R = (P + G)/(G P + 1), G = (g-1)/(g+1) = 1/4, P = p*/p_R = 7.7e6:
    = 4 (1 - (4 - 1/4)/(P + 4)), i.e. within 3.75*4/P = 2e-6 of the limit (g+1)/(g-1) = 4."""
    P = leblanc.p_star / RIGHT["p"]
    ratio = leblanc.rho_star_right / RIGHT["rho"]
    assert ratio == pytest.approx(4.0 * (1.0 - 3.75 / (P + 4.0)), rel=1e-13)
    assert 0 < 4.0 - ratio <= 4 * 3.75 / P


def test_fan_is_toro_closed_form(leblanc):
    """Left fan (Toro 4.56) with c_L = sqrt(g p_L/rho_L) = 1/3: with chi = (x - x0)/t,
    rho = (3/4 - 3/4 chi)^3, u = (3/4)(1/3 + chi), p = (1/15)(3/4 - 3/4 chi)^5
    (2/(g+1) = 3/4, (g-1)/((g+1) c_L) = 3/4, 2/(g-1) = 3, 2g/(g-1) = 5)."""
    w = {x.kind: x.x for x in leblanc.waves(T)}
    x = np.linspace(w["rarefaction_head"], w["rarefaction_tail"], 203)[1:-1]
    chi = (x - X0) / T
    q = leblanc.sample(x, T)
    assert np.allclose(q["rho"], (0.75 - 0.75 * chi) ** 3, rtol=1e-13, atol=0)
    assert np.allclose(q["u"], 0.75 * (1.0 / 3.0 + chi), rtol=1e-13, atol=1e-15)
    assert np.allclose(q["p"], (0.75 - 0.75 * chi) ** 5 / 15.0, rtol=1e-12, atol=0)


def test_totals_on_the_domain(leblanc):
    """No wave reaches x = 0 or x = 9 by t = 6, so mass and energy keep their initial values
    and the momentum gains (p_L - p_R) t from the boundary pressures (the waves are the
    breakpoints: the Gauss rule is exact to round-off, 1e-12 relative)."""
    system, params = Euler(), {"gamma": GAMMA}
    edges = np.linspace(*DOMAIN, 91)
    bps = [w.x for w in leblanc.waves(T)]
    sums = cell_integrals(lambda x: system.conserved_densities(leblanc.sample(x, T), params), edges, bps)
    mass0 = (X0 - DOMAIN[0]) * LEFT["rho"] + (DOMAIN[1] - X0) * RIGHT["rho"]
    energy0 = ((X0 - DOMAIN[0]) * LEFT["p"] + (DOMAIN[1] - X0) * RIGHT["p"]) / (GAMMA - 1.0)
    assert sums["mass"].sum() == pytest.approx(mass0, rel=1e-12)
    assert sums["energy"].sum() == pytest.approx(energy0, rel=1e-12)
    assert sums["momentum"].sum() == pytest.approx((LEFT["p"] - RIGHT["p"]) * T, rel=1e-12)
