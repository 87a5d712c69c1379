"""Exact shallow-water Riemann solver (pmbench.exact_solutions.shallow_water).

Every asserted number comes from the Stoker / Ritter dam-break solutions (the
values h_m = 7.26920, S = 9.354 for 10 | 5 m, g = 9.81, are those of the
design notes), from a closed-form condition (Rankine-Hugoniot, Riemann
invariants, Lax entropy conditions, dry-front speeds, the integral form of
the conservation law) or from a bound stated next to it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from pmbench.exact_solutions.base import WAVE_KINDS
from pmbench.exact_solutions.shallow_water import ShallowWaterRiemann
from pmbench.models.shallow_water import ShallowWater
from pmbench.quadrature import cell_integrals

RH_RTOL = 1e-10
INVARIANT_RTOL = 1e-10
CONSERVATION_RTOL = 1e-12

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def water(h, u):
    return {"h": h, "u": u}


def sample_at(sol, xi):
    """State(s) at xi = x - x0 for t = 1."""
    return sol.sample(sol.x0 + np.atleast_1d(np.asarray(xi, dtype=float)), 1.0)


# --- dam breaks --------------------------------------------------------------------

def test_stoker_wet_dam_break():
    """10 | 5 m at rest, g = 9.81: h_m = 7.26920, bore speed S = h_m u_m/(h_m - h_R) = 9.354;
    h_m solves 2 (c_L - c_m) = (h_m - h_R) sqrt(g (h_m + h_R)/(2 h_m h_R)), u_m = 2 (c_L - c_m)."""
    g, hl, hr = 9.81, 10.0, 5.0
    sol = ShallowWaterRiemann(water(hl, 0.0), water(hr, 0.0), g)
    hm, um = sol.h_star, sol.u_star
    assert abs(hm - 7.26920) <= 0.5e-5
    cl, cm = math.sqrt(g * hl), math.sqrt(g * hm)
    assert 2 * (cl - cm) == pytest.approx((hm - hr) * math.sqrt(g * (hm + hr) / (2 * hm * hr)), rel=1e-13)
    assert um == pytest.approx(2 * (cl - cm), rel=1e-13)
    bore = hm * um / (hm - hr)
    assert abs(bore - 9.354) <= 0.5e-3
    shocks = [w for w in sol.waves(1.0) if w.kind == "shock"]
    assert len(shocks) == 1 and shocks[0].speed == pytest.approx(bore, rel=1e-13)
    assert (sol.left_wave, sol.right_wave, sol.dry) == ("rarefaction", "shock", False)
    check_structure(sol)


@pytest.mark.parametrize("hl, g", [(1.0, 9.81), (10.0, 9.81), (0.3, 1.0)])
def test_ritter_dry_dam_break(hl, g):
    """Dry bed: h = (2 c_L - xi)^2/(9 g), u = (2/3)(xi + c_L) for -c_L < xi < 2 c_L;
    h = 4/9 h_L at the dam site for every t > 0; dry front at x0 + 2 c_L t."""
    x0 = 0.7
    sol = ShallowWaterRiemann(water(hl, 0.0), water(0.0, 0.0), g, x0)
    cl = math.sqrt(g * hl)
    assert sol.dry and sol.h_star == 0 and (sol.left_wave, sol.right_wave) == ("rarefaction", None)
    for t in (1e-3, 0.1, 1.0, 7.5):
        at_dam = sol.sample([x0], t)
        assert at_dam["h"][0] == pytest.approx(4.0 / 9.0 * hl, rel=1e-14)
        assert at_dam["u"][0] == pytest.approx(2.0 / 3.0 * cl, rel=1e-14)
        kinds = {w.kind: w.x for w in sol.waves(t)}
        assert kinds["dry_front"] == pytest.approx(x0 + 2 * cl * t, rel=1e-14)
        assert kinds["rarefaction_head"] == pytest.approx(x0 - cl * t, rel=1e-14)
        x = x0 + (np.linspace(-1.5 * cl, 2.5 * cl, 401) + 1e-3 * cl) * t
        q = sol.sample(x, t)
        xi = (x - x0) / t
        fan = (xi > -cl) & (xi < 2 * cl)
        assert np.allclose(q["h"][fan], (2 * cl - xi[fan]) ** 2 / (9 * g), rtol=1e-13, atol=1e-15 * hl)
        assert np.allclose(q["u"][fan], 2.0 / 3.0 * (xi[fan] + cl), rtol=1e-13, atol=1e-14 * cl)
        assert np.all(q["h"][xi <= -cl] == hl) and np.all(q["u"][xi <= -cl] == 0)
        assert np.all(q["h"][xi >= 2 * cl] == 0) and np.all(q["u"][xi >= 2 * cl] == 0)
    check_structure(sol)


def test_dry_bed_on_the_left():
    """Mirror of Ritter with a moving right state: front at u_R - 2 c_R, head at u_R + c_R."""
    g, hr, ur = 9.81, 2.0, 0.5
    sol = ShallowWaterRiemann(water(0.0, 0.0), water(hr, ur), g)
    cr = math.sqrt(g * hr)
    assert sol.dry and (sol.left_wave, sol.right_wave) == (None, "rarefaction")
    assert [w.kind for w in sol.waves(1.0)] == ["dry_front", "rarefaction_head"]
    assert [w.speed for w in sol.waves(1.0)] == pytest.approx([ur - 2 * cr, ur + cr], rel=1e-14)
    assert sol.u_star == pytest.approx(ur - 2 * cr, rel=1e-14)
    q = sample_at(sol, [ur - 2 * cr - 1e-3, ur, ur + cr + 1e-3])
    assert q["h"][0] == 0 and q["u"][0] == 0
    assert q["h"][1] == pytest.approx(4.0 / 9.0 * hr, rel=1e-14)  # c = 2 c_R/3 at xi = u_R
    assert q["h"][2] == hr
    check_structure(sol)


def test_generated_dry_region():
    """u_R - u_L = 14 >= 2 (c_L + c_R) = 4 sqrt(9.81) = 12.53: fans to the fronts u_L + 2 c_L, u_R - 2 c_R."""
    g = 9.81
    sol = ShallowWaterRiemann(water(1.0, -7.0), water(1.0, 7.0), g)
    c = math.sqrt(g)
    assert sol.dry and sol.h_star == 0 and (sol.left_wave, sol.right_wave) == ("rarefaction", "rarefaction")
    ws = sol.waves(1.0)
    assert [w.kind for w in ws] == ["rarefaction_head", "dry_front", "dry_front", "rarefaction_head"]
    expected = [-7 - c, -7 + 2 * c, 7 - 2 * c, 7 + c]
    assert [w.speed for w in ws] == pytest.approx(expected, rel=1e-14)
    xi = np.linspace(-10.0, 10.0, 801) + 1e-4
    q = sample_at(sol, xi)
    dry = (xi >= expected[1]) & (xi < expected[2])
    assert np.all(q["h"][dry] == 0) and np.all(q["u"][dry] == 0)
    assert np.all(q["h"][~dry] > 0)
    check_structure(sol)


def test_dry_region_criterion():
    """Just wet / just dry on either side of u_R - u_L = 2 (c_L + c_R)."""
    g, h = 9.81, 1.0
    critical = 4 * math.sqrt(g * h)
    wet = ShallowWaterRiemann(water(h, -0.5 * critical * (1 - 1e-6)), water(h, 0.5 * critical * (1 - 1e-6)), g)
    assert not wet.dry and 0 < wet.h_star < 1e-10 * h
    dry = ShallowWaterRiemann(water(h, -0.5 * critical * (1 + 1e-6)), water(h, 0.5 * critical * (1 + 1e-6)), g)
    assert dry.dry


# --- structure checks for any solution ---------------------------------------------

def region_point(ws, i):
    """A point (speed) in the region between wave i-1 and wave i (ends padded by 1)."""
    lo = ws[i - 1].speed if i > 0 else ws[0].speed - 1.0
    hi = ws[i].speed if i < len(ws) else ws[-1].speed + 1.0
    return 0.5 * (lo + hi)


def assert_rankine_hugoniot(a, b, s, g):
    """Mass and momentum fluxes equal on both sides in the frame of the bore."""
    fluxes = []
    for q in (a, b):
        h, w = float(q["h"][0]), float(q["u"][0]) - s
        fluxes.append((h * w, h * w * w + 0.5 * g * h * h))
    for fa, fb in zip(*fluxes):
        assert abs(fa - fb) <= RH_RTOL * (abs(fa) + abs(fb))


def check_fan(sol, ws, i, family):
    """Rarefaction between waves i and i+1 of the ``family`` (-1: left, +1: right):
    constant invariant u - family 2c, xi = u + family c inside, continuous at both edges."""
    g = sol.g
    outer = sol.left if family < 0 else sol.right
    riemann = outer.u - family * 2 * outer.c
    scale = abs(outer.u) + outer.c
    a, b = ws[i].speed, ws[i + 1].speed
    assert b >= a - 1e-12 * scale
    if b > a:
        xi = np.linspace(a, b, 23)[1:-1]
        q = sample_at(sol, xi)
        c = np.sqrt(g * q["h"])
        assert np.all(q["h"] > 0)
        assert np.allclose(q["u"] - family * 2 * c, riemann, rtol=0, atol=INVARIANT_RTOL * scale)
        assert np.allclose(q["u"] + family * c, xi, rtol=0, atol=INVARIANT_RTOL * scale)
    inner_kind = ws[i + 1].kind if family < 0 else ws[i].kind
    inner_speed = b if family < 0 else a
    if inner_kind == "dry_front":
        assert inner_speed == pytest.approx(riemann, rel=1e-13, abs=1e-13 * scale)
    else:
        star = sample_at(sol, region_point(ws, i + 2) if family < 0 else region_point(ws, i))
        c_star = math.sqrt(g * star["h"][0])
        assert star["u"][0] - family * 2 * c_star == pytest.approx(riemann, abs=INVARIANT_RTOL * scale)
        assert inner_speed == pytest.approx(star["u"][0] + family * c_star, abs=INVARIANT_RTOL * scale)
    head = a if family < 0 else b
    assert head == pytest.approx(outer.u + family * outer.c, abs=1e-14 * scale)


def check_structure(sol):
    """Every wave of the solution satisfies its jump or invariant conditions."""
    g = sol.g
    ws = sol.speeds()
    assert all(w.kind in WAVE_KINDS for w in ws)
    assert [w.x for w in sol.waves(1.0)] == sorted(sol.x0 + w.speed for w in ws)
    far = sample_at(sol, [ws[0].speed - 1.0, ws[-1].speed + 1.0])
    for k in ("h", "u"):
        assert far[k][0] == getattr(sol.left, k)
        assert far[k][1] == getattr(sol.right, k)
    for i, w in enumerate(ws):
        if w.kind == "shock":
            a, b = sample_at(sol, region_point(ws, i)), sample_at(sol, region_point(ws, i + 1))
            assert_rankine_hugoniot(a, b, w.speed, g)
            family = -1 if i == 0 else +1
            ca, cb = math.sqrt(g * a["h"][0]), math.sqrt(g * b["h"][0])
            tol = 1e-12 * (abs(w.speed) + ca + cb)
            assert a["u"][0] + family * ca >= w.speed - tol >= b["u"][0] + family * cb - 2 * tol
            assert b["h"][0] >= a["h"][0] if family < 0 else a["h"][0] >= b["h"][0]
        elif w.kind == "rarefaction_head":
            nxt = ws[i + 1].kind if i + 1 < len(ws) else None
            if nxt in ("rarefaction_tail", "dry_front"):
                check_fan(sol, ws, i, -1)
            else:
                check_fan(sol, ws, i - 1, +1)
    fronts = [i for i, w in enumerate(ws) if w.kind == "dry_front"]
    if len(fronts) == 2:
        q = sample_at(sol, np.linspace(ws[fronts[0]].speed, ws[fronts[1]].speed, 12)[:-1])
        assert np.all(q["h"] == 0) and np.all(q["u"] == 0)


depth = st.floats(-2.0, 1.0).map(lambda e: 10.0**e)
velocity = st.floats(-10.0, 10.0)
wet = st.builds(water, depth, velocity)
gravity = st.floats(0.5, 20.0)


@SETTINGS
@given(wet, wet, gravity)
@example(water(1.0, -4.0), water(1.0, 0.0), 1.0)  # u_R - u_L = 2 (c_L + c_R): dry region of zero width
def test_random_riemann_problems_satisfy_jump_and_invariant_conditions(left, right, g):
    sol = ShallowWaterRiemann(left, right, g)
    critical = 2 * (math.sqrt(g * left["h"]) + math.sqrt(g * right["h"]))
    assert sol.dry == (right["u"] - left["u"] >= critical)
    if not sol.dry:
        assert sol.h_star > 0
        assert sol.left_wave == ("shock" if sol.h_star > left["h"] else "rarefaction")
        assert sol.right_wave == ("shock" if sol.h_star > right["h"] else "rarefaction")
    check_structure(sol)


@SETTINGS
@given(wet, gravity, st.booleans())
def test_random_dry_bed(wet_state, g, dry_on_right):
    left, right = (wet_state, water(0.0, 0.0)) if dry_on_right else (water(0.0, 0.0), wet_state)
    sol = ShallowWaterRiemann(left, right, g)
    c = math.sqrt(g * wet_state["h"])
    sign = 1.0 if dry_on_right else -1.0
    assert sol.dry_fronts == pytest.approx((wet_state["u"] + sign * 2 * c,), rel=1e-14, abs=1e-14 * c)
    check_structure(sol)


@SETTINGS
@given(wet, wet, gravity, st.floats(-5.0, 5.0), st.floats(0.1, 3.0))
def test_mirror_symmetry(left, right, g, x0, t):
    """x -> 2 x0 - x, u -> -u maps the problem (L, R) to (R', L')."""
    sol = ShallowWaterRiemann(left, right, g, x0)
    mirror = ShallowWaterRiemann(water(right["h"], -right["u"]), water(left["h"], -left["u"]), g, x0)
    x = x0 + np.linspace(-40.0, 40.0, 157) * t + 1e-3 * math.pi
    q, m = sol.sample(x, t), mirror.sample(2 * x0 - x, t)
    assert np.allclose(q["h"], m["h"], rtol=1e-12, atol=0)
    assert np.allclose(q["u"], -m["u"], rtol=1e-12, atol=1e-12 * (1 + np.abs(q["u"]).max()))


# --- conservation: the integral form of the conservation law ------------------------

def check_conservation(sol, t):
    """int_a^b U(x, t) dx = int_a^b U(x, 0) dx + (F(U_L) - F(U_R)) t over an interval
    containing all waves; Gauss-Legendre split at the wave positions (fans are
    polynomials in x: h quadratic, h u cubic, so the quadrature is exact)."""
    system, params = ShallowWater(), {"g": sol.g}
    ws = sol.waves(t)
    a, b = ws[0].x - 1.0, ws[-1].x + 1.0
    edges = np.linspace(a, b, 41)
    totals = cell_integrals(lambda x: system.conserved_densities(sol.sample(x, t), params), edges, [w.x for w in ws])
    qL = {k: np.array([getattr(sol.left, k)]) for k in ("h", "u")}
    qR = {k: np.array([getattr(sol.right, k)]) for k in ("h", "u")}
    UL, UR = system.conserved_densities(qL, params), system.conserved_densities(qR, params)
    FL, FR = system.flux(qL, params), system.flux(qR, params)
    for key in system.conserved:
        now = totals[key].sum()
        expected = UL[key][0] * (sol.x0 - a) + UR[key][0] * (b - sol.x0) + (FL[key][0] - FR[key][0]) * t
        scale = (abs(UL[key][0]) * (sol.x0 - a) + abs(UR[key][0]) * (b - sol.x0)
                 + (abs(FL[key][0]) + abs(FR[key][0])) * t + np.abs(totals[key]).sum())
        assert abs(now - expected) <= CONSERVATION_RTOL * scale, (key, now, expected)


@SETTINGS
@given(wet, wet, gravity, st.floats(-2.0, 2.0), st.floats(0.05, 2.0))
def test_conservation_random(left, right, g, x0, t):
    check_conservation(ShallowWaterRiemann(left, right, g, x0), t)


@pytest.mark.parametrize(
    "left, right",
    [
        (water(10.0, 0.0), water(5.0, 0.0)),
        (water(1.0, 0.0), water(0.0, 0.0)),
        (water(0.0, 0.0), water(2.0, 0.5)),
        (water(1.0, -7.0), water(1.0, 7.0)),
        (water(1.0, -5.0), water(1.0, 5.0)),
        (water(1.0, 3.0), water(1.0, -3.0)),
    ],
)
def test_conservation_cases(left, right):
    check_conservation(ShallowWaterRiemann(left, right, 9.81, 0.3), 0.2)


# --- interface --------------------------------------------------------------------

def test_initial_data_at_t0_and_shapes():
    sol = ShallowWaterRiemann(water(2.0, 0.5), water(1.0, -0.5), 9.81, x0=0.5)
    q = sol.sample(np.array([[0.0, 0.5], [0.49, 1.0]]), 0.0)
    assert q["h"].shape == (2, 2)
    assert q["h"].tolist() == [[2.0, 1.0], [2.0, 1.0]]
    assert q["u"].tolist() == [[0.5, -0.5], [0.5, -0.5]]
    assert all(w.x == 0.5 for w in sol.waves(0.0))
    shock = [w for w in sol.waves(0.1) if w.kind == "shock"][-1]
    assert sol.sample([shock.x], 0.1)["h"][0] == 1.0  # the right state at a discontinuity


def test_bad_input():
    with pytest.raises(ValueError):
        ShallowWaterRiemann(water(-1.0, 0.0), water(1.0, 0.0), 9.81)
    with pytest.raises(ValueError):
        ShallowWaterRiemann(water(1.0, 0.0), water(1.0, 0.0), 0.0)
    with pytest.raises(ValueError):
        ShallowWaterRiemann({"h": 1.0}, water(1.0, 0.0), 9.81)
