"""Exact Euler Riemann solver (pmbench.exact_solutions.euler).

Every asserted number comes from Toro, *Riemann Solvers and Numerical Methods
for Fluid Dynamics*, Table 4.3, from a closed-form condition (Rankine-Hugoniot,
Riemann invariants, Lax entropy conditions, vacuum front speeds, the Noh
strong-shock relations, the integral form of the conservation law) or from a
bound stated next to it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from pmbench.exact_solutions.base import WAVE_KINDS
from pmbench.exact_solutions.euler import EulerRiemann
from pmbench.models.euler import Euler
from pmbench.quadrature import cell_integrals

RH_RTOL = 1e-10  # jump conditions at the computed star state (p* converged to ~1e-14)
INVARIANT_RTOL = 1e-10
CONSERVATION_RTOL = 1e-12

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def state(rho, u, p):
    return {"rho": rho, "u": u, "p": p}


def assert_printed(value, printed: str):
    """``value`` agrees with the table entry to the printed digits: within half
    a unit in the last printed digit."""
    decimals = len(printed.split(".")[1])
    half_unit = 0.5 * 10.0**-decimals
    assert abs(value - float(printed)) <= half_unit, f"{value!r} does not round to {printed}"


# --- Toro, Table 4.3 (gamma = 1.4) --------------------------------------------------

# test: (left, right, p*, u*, rho*_L, rho*_R, left wave, right wave)
TORO_TESTS = {
    1: (state(1.0, 0.0, 1.0), state(0.125, 0.0, 0.1), "0.30313", "0.92745", "0.42632", "0.26557", "rarefaction", "shock"),
    2: (state(1.0, -2.0, 0.4), state(1.0, 2.0, 0.4), "0.00189", None, "0.02185", "0.02185", "rarefaction", "rarefaction"),
    3: (state(1.0, 0.0, 1000.0), state(1.0, 0.0, 0.01), "460.894", "19.5975", "0.57506", "5.99924", "rarefaction", "shock"),
    4: (state(1.0, 0.0, 0.01), state(1.0, 0.0, 100.0), "46.0950", "-6.19633", "5.99242", "0.57511", "shock", "rarefaction"),
}
TORO_TEST5 = ("1691.64", "8.68975", "14.2823", "31.0426")


@pytest.mark.parametrize("number", sorted(TORO_TESTS))
def test_toro_table_4_3_star_states(number):
    left, right, p_star, u_star, rho_l, rho_r, left_wave, right_wave = TORO_TESTS[number]
    sol = EulerRiemann(left, right, gamma=1.4)
    assert_printed(sol.p_star, p_star)
    if u_star is None:  # test 2 is symmetric: u* = 0 exactly, up to round-off
        assert abs(sol.u_star) <= 1e-14
    else:
        assert_printed(sol.u_star, u_star)
    assert_printed(sol.rho_star_left, rho_l)
    assert_printed(sol.rho_star_right, rho_r)
    assert (sol.left_wave, sol.right_wave) == (left_wave, right_wave)
    assert not sol.vacuum


def test_toro_test5_is_the_collision_of_the_shocks_of_tests_3_and_4():
    """Toro's test 5 takes the post-shock states of tests 3 and 4 as its data;
    with those states (full precision) the table's star state is reproduced."""
    t3 = EulerRiemann(*TORO_TESTS[3][:2], gamma=1.4)
    t4 = EulerRiemann(*TORO_TESTS[4][:2], gamma=1.4)
    left = state(t3.rho_star_right, t3.u_star, t3.p_star)
    right = state(t4.rho_star_left, t4.u_star, t4.p_star)
    # the data as printed in Table 4.1
    for value, printed in zip((*left.values(), *right.values()), ("5.99924", "19.5975", "460.894", "5.99242", "-6.19633", "46.0950")):
        assert_printed(value, printed)
    sol = EulerRiemann(left, right, gamma=1.4)
    for value, printed in zip((sol.p_star, sol.u_star, sol.rho_star_left, sol.rho_star_right), TORO_TEST5):
        assert_printed(value, printed)
    assert (sol.left_wave, sol.right_wave) == ("shock", "shock")


def test_toro_test5_from_the_printed_data():
    """With the data rounded to the six printed digits the star state moves by
    a few parts in 1e6 (p* = 1691.64 becomes 1691.647): agreement to 1e-5."""
    sol = EulerRiemann(state(5.99924, 19.5975, 460.894), state(5.99242, -6.19633, 46.0950), gamma=1.4)
    for value, printed in zip((sol.p_star, sol.u_star, sol.rho_star_left, sol.rho_star_right), TORO_TEST5):
        assert value == pytest.approx(float(printed), rel=1e-5)


def test_noh_strong_shocks():
    """Cold gas (p = 0) colliding at +-u0: two shocks with (strong-shock limit)
    rho* = rho0 (g+1)/(g-1), u* = 0, p* = rho0 u0^2 (g+1)/2, S = -+u0 (g-1)/2."""
    g, rho0, u0 = 5.0 / 3.0, 1.0, 1.0
    sol = EulerRiemann(state(rho0, u0, 0.0), state(rho0, -u0, 0.0), gamma=g)
    assert sol.p_star == pytest.approx(rho0 * u0**2 * (g + 1) / 2, rel=1e-13)
    assert abs(sol.u_star) <= 1e-14
    assert sol.rho_star_left == pytest.approx(rho0 * (g + 1) / (g - 1), rel=1e-13)
    shocks = [w.speed for w in sol.waves(1.0) if w.kind == "shock"]
    assert shocks == pytest.approx([-u0 * (g - 1) / 2, u0 * (g - 1) / 2], rel=1e-13)
    check_structure(sol)


# --- structure checks for any solution ---------------------------------------------

def sound_speed(q, g):
    return np.sqrt(g * q["p"] / q["rho"])


def sample_at(sol, xi):
    """State(s) at xi = x - x0 for t = 1."""
    return sol.sample(sol.x0 + np.atleast_1d(np.asarray(xi, dtype=float)), 1.0)


def region_point(ws, i):
    """A point in the region between wave i-1 and wave i (speeds; ends padded by 1)."""
    lo = ws[i - 1].speed if i > 0 else ws[0].speed - 1.0
    hi = ws[i].speed if i < len(ws) else ws[-1].speed + 1.0
    return 0.5 * (lo + hi)


def assert_rankine_hugoniot(a, b, s, g):
    """Mass, momentum and energy fluxes equal on both sides in the frame of the shock."""
    fluxes = []
    for q in (a, b):
        rho, w, p = float(q["rho"][0]), float(q["u"][0]) - s, float(q["p"][0])
        energy = p / (g - 1) + 0.5 * rho * w * w
        fluxes.append((rho * w, rho * w * w + p, w * (energy + p)))
    for fa, fb in zip(*fluxes):
        assert abs(fa - fb) <= RH_RTOL * (abs(fa) + abs(fb))


def check_fan(sol, ws, i, family):
    """Rarefaction between waves i and i+1 of the ``family`` (-1: left, +1: right):
    constant invariant u - family 2c/(g-1), constant entropy p/rho^g, xi = u + family c
    inside, continuous at both edges."""
    g = sol.gamma
    outer = sol.left if family < 0 else sol.right
    riemann = outer.u - family * 2 * outer.c / (g - 1)
    entropy = outer.p / outer.rho**g
    scale = abs(outer.u) + outer.c
    a, b = ws[i].speed, ws[i + 1].speed
    assert b >= a - 1e-12 * scale
    xi = np.linspace(a, b, 23)[1:-1]
    if b > a:
        q = sample_at(sol, xi)
        c = sound_speed(q, g)
        assert np.all(q["rho"] > 0) and np.all(q["p"] > 0)
        assert np.allclose(q["u"] - family * 2 * c / (g - 1), riemann, rtol=0, atol=INVARIANT_RTOL * scale)
        assert np.allclose(q["p"] / q["rho"] ** g, entropy, rtol=INVARIANT_RTOL, atol=0)
        assert np.allclose(q["u"] + family * c, xi, rtol=0, atol=INVARIANT_RTOL * scale)
    # the inner edge: star state (same invariants) or vacuum front (c = 0 there)
    inner_kind = ws[i + 1].kind if family < 0 else ws[i].kind
    inner_speed = b if family < 0 else a
    if inner_kind == "dry_front":
        assert inner_speed == pytest.approx(riemann, rel=1e-13, abs=1e-13 * scale)
    else:
        star = sample_at(sol, region_point(ws, i + 2) if family < 0 else region_point(ws, i))
        c_star = sound_speed(star, g)[0]
        assert star["u"][0] - family * 2 * c_star / (g - 1) == pytest.approx(riemann, abs=INVARIANT_RTOL * scale)
        assert star["p"][0] / star["rho"][0] ** g == pytest.approx(entropy, rel=INVARIANT_RTOL)
        assert inner_speed == pytest.approx(star["u"][0] + family * c_star, abs=INVARIANT_RTOL * scale)
    # the outer edge is the head, moving at u_K + family c_K
    head = a if family < 0 else b
    assert head == pytest.approx(outer.u + family * outer.c, abs=1e-14 * scale)


def check_structure(sol):
    """Every wave of the solution satisfies its jump or invariant conditions."""
    g = sol.gamma
    ws = sol.speeds()
    assert all(w.kind in WAVE_KINDS for w in ws)
    assert [w.x for w in sol.waves(1.0)] == sorted(sol.x0 + w.speed for w in ws)
    # far field: the initial states
    far = sample_at(sol, [ws[0].speed - 1.0, ws[-1].speed + 1.0])
    for k in ("rho", "u", "p"):
        assert far[k][0] == (getattr(sol.left, k))
        assert far[k][1] == (getattr(sol.right, k))
    for i, w in enumerate(ws):
        if w.kind == "shock":
            a, b = sample_at(sol, region_point(ws, i)), sample_at(sol, region_point(ws, i + 1))
            assert_rankine_hugoniot(a, b, w.speed, g)
            # Lax entropy condition: characteristics of the family run into the shock
            family = -1 if i == 0 else +1
            ca, cb = sound_speed(a, g)[0], sound_speed(b, g)[0]
            tol = 1e-12 * (abs(w.speed) + ca + cb)
            assert a["u"][0] + family * ca >= w.speed - tol >= b["u"][0] + family * cb - 2 * tol
            assert b["p"][0] >= a["p"][0] if family < 0 else a["p"][0] >= b["p"][0]
        elif w.kind == "contact":
            a, b = sample_at(sol, region_point(ws, i)), sample_at(sol, region_point(ws, i + 1))
            assert a["p"][0] == pytest.approx(b["p"][0], rel=1e-14)
            assert a["u"][0] == pytest.approx(b["u"][0], rel=1e-14, abs=1e-14)
            assert w.speed == pytest.approx(a["u"][0], rel=1e-14, abs=1e-14)
        elif w.kind == "rarefaction_head":
            nxt = ws[i + 1].kind if i + 1 < len(ws) else None
            if nxt in ("rarefaction_tail", "dry_front"):
                check_fan(sol, ws, i, -1)
            else:
                check_fan(sol, ws, i - 1, +1)
    # vacuum between two fronts
    fronts = [i for i, w in enumerate(ws) if w.kind == "dry_front"]
    if len(fronts) == 2:
        q = sample_at(sol, np.linspace(ws[fronts[0]].speed, ws[fronts[1]].speed, 12)[:-1])
        assert np.all(q["rho"] == 0) and np.all(q["p"] == 0) and np.all(q["u"] == 0)


positive = st.floats(-2.0, 2.0).map(lambda e: 10.0**e)
velocity = st.floats(-10.0, 10.0)
gas = st.builds(state, positive, velocity, positive)
gammas = st.floats(1.05, 3.0)


@SETTINGS
@given(gas, gas, gammas)
@example(state(3.0, -1.0, 1.0), state(3.0, 1.0, 1.0), 3.0)  # c = 1: u_R - u_L = 2 (c_L + c_R)/(g-1), zero-width vacuum
def test_random_riemann_problems_satisfy_jump_and_invariant_conditions(left, right, g):
    sol = EulerRiemann(left, right, gamma=g)
    critical = 2 * (sol.left.c + sol.right.c) / (g - 1)
    assert sol.vacuum == (right["u"] - left["u"] >= critical)
    if not sol.vacuum:
        assert sol.p_star > 0
        assert sol.left_wave == ("shock" if sol.p_star > left["p"] else "rarefaction")
        assert sol.right_wave == ("shock" if sol.p_star > right["p"] else "rarefaction")
    check_structure(sol)


@SETTINGS
@given(gas, gas, gammas, st.floats(-5.0, 5.0), st.floats(0.1, 3.0))
def test_mirror_symmetry(left, right, g, x0, t):
    """x -> 2 x0 - x, u -> -u maps the problem (L, R) to (R', L')."""
    sol = EulerRiemann(left, right, g, x0)
    mirror = EulerRiemann(state(right["rho"], -right["u"], right["p"]), state(left["rho"], -left["u"], left["p"]), g, x0)
    x = x0 + np.linspace(-40.0, 40.0, 157) * t + 1e-3 * math.pi
    q, m = sol.sample(x, t), mirror.sample(2 * x0 - x, t)
    assert np.allclose(q["rho"], m["rho"], rtol=1e-12, atol=0)
    assert np.allclose(q["p"], m["p"], rtol=1e-12, atol=0)
    assert np.allclose(q["u"], -m["u"], rtol=1e-12, atol=1e-12 * (1 + np.abs(q["u"]).max()))


# --- vacuum ----------------------------------------------------------------------

def test_generated_vacuum():
    """u_R - u_L = 8 > 2 (c_L + c_R)/(g-1) = 20 sqrt(0.56) = 7.48: two fans and a vacuum."""
    g = 1.4
    left, right = state(1.0, -4.0, 0.4), state(1.0, 4.0, 0.4)
    sol = EulerRiemann(left, right, g)
    c = math.sqrt(g * 0.4)
    assert sol.vacuum and sol.p_star == 0 and sol.rho_star_left == 0 and sol.rho_star_right == 0
    assert (sol.left_wave, sol.right_wave) == ("rarefaction", "rarefaction")
    ws = sol.waves(1.0)
    assert [w.kind for w in ws] == ["rarefaction_head", "dry_front", "dry_front", "rarefaction_head"]
    expected = [-4 - c, -4 + 2 * c / (g - 1), 4 - 2 * c / (g - 1), 4 + c]
    assert [w.speed for w in ws] == pytest.approx(expected, rel=1e-14)
    t = 0.3
    assert [w.x for w in sol.waves(t)] == pytest.approx([s * t for s in expected], rel=1e-14)
    # sampled states: positive in the fans, zero in the vacuum
    xi = np.linspace(-6.0, 6.0, 601) + 1e-3
    q = sample_at(sol, xi)
    in_vacuum = (xi >= expected[1]) & (xi < expected[2])
    assert np.all(q["rho"][in_vacuum] == 0) and np.all(q["p"][in_vacuum] == 0) and np.all(q["u"][in_vacuum] == 0)
    assert np.all(q["rho"][~in_vacuum] > 0) and np.all(q["p"][~in_vacuum] > 0)
    # near the front the sound speed vanishes linearly: c = (g-1)/(g+1) (front - xi)
    delta = 1e-3
    near = sample_at(sol, [expected[1] - delta, expected[2] + delta])
    assert sound_speed(near, g) == pytest.approx([(g - 1) / (g + 1) * delta] * 2, rel=1e-9)
    check_structure(sol)


@pytest.mark.parametrize("side", ["right", "left"])
def test_vacuum_initially_on_one_side(side):
    """Gas at rest (rho = 1, p = 1, g = 1.4) next to a vacuum: a fan from the head
    -+c to the front +-2c/(g-1); vacuum beyond the front."""
    g = 1.4
    gas_state, vacuum = state(1.0, 0.0, 1.0), state(0.0, 0.0, 0.0)
    c = math.sqrt(g)
    if side == "right":
        sol, sign = EulerRiemann(gas_state, vacuum, g), +1.0
        assert (sol.left_wave, sol.right_wave) == ("rarefaction", None)
    else:
        sol, sign = EulerRiemann(vacuum, gas_state, g), -1.0
        assert (sol.left_wave, sol.right_wave) == (None, "rarefaction")
    assert sol.vacuum and sol.p_star == 0
    front = sign * 2 * c / (g - 1)
    kinds = {w.kind: w.speed for w in sol.waves(1.0)}
    assert kinds["dry_front"] == pytest.approx(front, rel=1e-15)
    assert kinds["rarefaction_head"] == pytest.approx(-sign * c, rel=1e-15)
    assert sol.u_star == pytest.approx(front, rel=1e-15)
    t = 0.25
    x = np.linspace(-3.0, 3.0, 401) + 1e-4
    q = sol.sample(x, t)
    beyond = sign * x >= sign * front * t
    assert np.all(q["rho"][beyond] == 0) and np.all(q["p"][beyond] == 0) and np.all(q["u"][beyond] == 0)
    assert np.all(q["rho"][~beyond] > 0) and np.all(q["p"][~beyond] > 0)
    # mass leaves only into the fan: the density decreases monotonically towards the vacuum
    fan = (~beyond) & (sign * x > -c * t)
    assert np.all(np.diff(q["rho"][fan]) * sign < 0)
    check_structure(sol)


@SETTINGS
@given(gas, gammas, st.booleans())
def test_random_expansion_into_vacuum(gas_state, g, vacuum_on_right):
    vacuum = state(0.0, 0.0, 0.0)
    left, right = (gas_state, vacuum) if vacuum_on_right else (vacuum, gas_state)
    sol = EulerRiemann(left, right, g)
    c = math.sqrt(g * gas_state["p"] / gas_state["rho"])
    sign = 1.0 if vacuum_on_right else -1.0
    assert sol.vacuum_fronts == pytest.approx((gas_state["u"] + sign * 2 * c / (g - 1),), rel=1e-14)
    check_structure(sol)


# --- conservation: the integral form of the conservation law ------------------------

def check_conservation(sol, t):
    """int_a^b U(x, t) dx = int_a^b U(x, 0) dx + (F(U_L) - F(U_R)) t over an interval
    containing all waves; integrated by Gauss-Legendre split at the wave positions."""
    system, params = Euler(), {"gamma": sol.gamma}
    ws = sol.waves(t)
    a, b = ws[0].x - 1.0, ws[-1].x + 1.0
    edges = np.linspace(a, b, 41)
    totals = cell_integrals(lambda x: system.conserved_densities(sol.sample(x, t), params), edges, [w.x for w in ws])
    qL = {k: np.array([getattr(sol.left, k)]) for k in ("rho", "u", "p")}
    qR = {k: np.array([getattr(sol.right, k)]) for k in ("rho", "u", "p")}
    UL, UR = system.conserved_densities(qL, params), system.conserved_densities(qR, params)
    FL, FR = system.flux(qL, params), system.flux(qR, params)
    for key in system.conserved:
        now = totals[key].sum()
        expected = UL[key][0] * (sol.x0 - a) + UR[key][0] * (b - sol.x0) + (FL[key][0] - FR[key][0]) * t
        scale = (abs(UL[key][0]) * (sol.x0 - a) + abs(UR[key][0]) * (b - sol.x0)
                 + (abs(FL[key][0]) + abs(FR[key][0])) * t + np.abs(totals[key]).sum())
        assert abs(now - expected) <= CONSERVATION_RTOL * scale, (key, now, expected)


# gamma = 1 + 2/k: the fans are polynomials in x (rho ~ c^k, p ~ c^(k+2)), so the
# 10-point Gauss rule integrates them exactly for k <= 7 (degree <= 2*10 - 1)
polynomial_gammas = st.integers(1, 7).map(lambda k: 1.0 + 2.0 / k)


@SETTINGS
@given(gas, gas, polynomial_gammas, st.floats(-2.0, 2.0), st.floats(0.05, 2.0))
def test_conservation_random(left, right, g, x0, t):
    check_conservation(EulerRiemann(left, right, g, x0), t)


@pytest.mark.parametrize(
    "left, right",
    [
        (state(1.0, 0.0, 1.0), state(0.0, 0.0, 0.0)),
        (state(0.0, 0.0, 0.0), state(1.0, 0.5, 2.0)),
        (state(1.0, -4.0, 0.4), state(1.0, 4.0, 0.4)),
        (state(1.0, 1.0, 0.0), state(1.0, -1.0, 0.0)),
        *[TORO_TESTS[n][:2] for n in sorted(TORO_TESTS)],
    ],
)
def test_conservation_cases(left, right):
    check_conservation(EulerRiemann(left, right, 1.4, 0.3), 0.2)


# --- interface --------------------------------------------------------------------

def test_initial_data_at_t0_and_shapes():
    sol = EulerRiemann(state(1.0, 0.5, 1.0), state(0.125, -0.5, 0.1), 1.4, x0=0.5)
    q = sol.sample(np.array([[0.0, 0.5], [0.49, 1.0]]), 0.0)
    assert q["rho"].shape == (2, 2)
    assert q["rho"].tolist() == [[1.0, 0.125], [1.0, 0.125]]
    assert q["u"].tolist() == [[0.5, -0.5], [0.5, -0.5]]
    assert all(w.x == 0.5 for w in sol.waves(0.0))
    # at a discontinuity the right state holds
    shock = [w for w in sol.waves(0.1) if w.kind == "shock"][0]
    assert sol.sample([shock.x], 0.1)["rho"][0] == 0.125


def test_bad_input():
    with pytest.raises(ValueError):
        EulerRiemann(state(-1.0, 0.0, 1.0), state(1.0, 0.0, 1.0), 1.4)
    with pytest.raises(ValueError):
        EulerRiemann(state(1.0, 0.0, 1.0), state(1.0, 0.0, 1.0), 1.0)
    with pytest.raises(ValueError):
        EulerRiemann({"rho": 1.0, "u": 0.0}, state(1.0, 0.0, 1.0), 1.4)
    with pytest.raises(ValueError):
        EulerRiemann(state(1.0, 0.0, 1.0), state(1.0, 0.0, 1.0), 1.4).sample([0.0], -1.0)
