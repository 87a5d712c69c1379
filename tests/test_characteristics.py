"""Characteristic particles (``plugins/characteristics``, DESIGN.md family 1).

What the method must show: accuracy of the integrator while characteristics
are smooth, and a clean, recorded failure when they cross. Every bound is
derived in the comment next to it -- from the order of RK4 (4), of the
reconstruction (linear 2, cubic 4), from the exactness of straight
characteristics, or from the closed-form discrete breaking time -- with the
margin stated. Resolutions are the smallest that show each property.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import pmbench
from pmbench.case import Domain
from pmbench.exact_solutions import exact_solution
from pmbench.metrics import convergence_order, total_scales
from pmbench_plugins.characteristics.placement import initial_particles
from pmbench_plugins.characteristics.reconstruct import Reconstruction

SOLVER = "characteristics"
NS = [50, 100, 200, 400, 800]  # the range for the continuity orders
CROSSED = re.compile(r"^characteristics crossed at t = ([-+0-9.eE]+)")


def run(case, n, **params):
    res = pmbench.solve(case, SOLVER, n, **params)
    return res, pmbench.errors(case, res)


def case_dict(name, equations, parameters, domain, initial, t_end):
    return pmbench.load_case(dict(name=name, title=name, equations=equations, parameters=parameters,
                                  domain=domain, initial=initial, run={"t_end": t_end, "resolutions": [50, 100]}))


OPEN_CONTINUITY = case_dict(
    "continuity-open", "continuity", {"velocity": "1 + 0.5*sin(2*pi*x)"},
    {"x": [0.0, 1.0], "boundary": "outflow"}, {"kind": "expression", "rho": "1 + 0.3*cos(2*pi*x)"}, 0.5)


def test_registered_with_its_contract():
    solver = pmbench.solvers()[SOLVER]
    assert solver.family == "characteristics"
    assert set(solver.equations) == {"continuity", "scalar"}
    params = solver.parameters
    assert params["reconstruct"].choices == ("linear", "cubic")
    assert params["placement"].choices == ("uniform", "adaptive")
    assert params["reconstruct"].default == "linear"


# --- continuity: RK4 on dx/dt = v(x), drho/dt = -v'(x) rho --------------------------------

def test_rk4_particle_error_is_fourth_order_and_below_1e8_at_n200():
    # At fixed n the reconstruction does not enter the particle values: their error is RK4's
    # alone, e = C dt^4 t + O(dt^5). (1) Halving cfl halves every step: e(cfl)/e(cfl/2) = 2^4
    # = 16; the next term is smaller by ~dt max|v'| ~ 1e-2, so a 25% window [12.8, 20] is
    # ample and excludes order 3 (8) and 5 (32). (2) With C from the n = 100 run at the default
    # cfl, the n = 200 run (steps twice as short) is predicted at C dt200^4 t_end: it must be
    # within 25% of that and below the 1e-8.
    case = "continuity-sine-velocity"
    t_end = pmbench.load_case(case).run.t_end
    coarse, e_coarse = run(case, 100, cfl=1.0)
    fine, e_fine = run(case, 100)  # default cfl = 0.5
    ratio = e_coarse["particle_linf_rho"] / e_fine["particle_linf_rho"]
    assert 12.8 <= ratio <= 20.0, ratio
    dt100 = t_end / fine.steps
    C = e_fine["particle_linf_rho"] / (dt100**4 * t_end)
    res, e = run(case, 200)
    predicted = C * (t_end / res.steps) ** 4 * t_end
    assert e["particle_linf_rho"] <= 1.25 * predicted, (e["particle_linf_rho"], predicted)
    assert e["particle_linf_rho"] <= 1e-8


@pytest.mark.parametrize("placement, reconstruct, order", [
    ("uniform", "linear", 2), ("uniform", "cubic", 4), ("adaptive", "cubic", 4)])
def test_continuity_field_and_mass_converge_at_the_reconstruction_order(placement, reconstruct, order):
    # Field: particle values are exact up to RK4, O(h^4) at fixed cfl (1.5e-10 at n = 200), so
    # the L1 error is the interpolation error of a smooth rho between particles spaced O(h):
    # linear O(h^2), cubic Hermite with O(h^4) slopes O(h^4). The floors 1.9 and 3.5
    # leave 0.1 and 0.5 for pre-asymptotic terms.
    # Mass: the history holds Q_h(t) = int of the reconstruction; on the uniform periodic
    # start it is the trapezoid rule of a smooth periodic function (the cubic's Hermite
    # corrections h^2 (m_j - m_{j+1})/12 telescope), exact to round-off, and on the adaptive
    # start a rule of the same order; at t_end the same rule on the distorted particle grid
    # errs by O(h^2) / O(h^4). So drift_mass = (Q_h(t) - Q_h(0))/scale shrinks at the
    # reconstruction's order, with the same floors.
    floor = {2: 1.9, 4: 3.5}[order]
    frame = pmbench.convergence("continuity-sine-velocity", SOLVER, NS, placement=placement, reconstruct=reconstruct)
    assert (frame["status"] == "ok").all()
    assert frame.attrs["order"]["rho"] >= floor, frame[["n", "l1_rho"]]
    drift_order, _ = convergence_order(frame["n"], frame["drift_mass"].abs())
    assert drift_order >= floor, frame[["n", "drift_mass"]]


def test_periodic_particles_are_wrapped_sorted_and_the_reconstruction_periodic():
    # v > 0 carries every particle about half a period by t_end, so many have wrapped; the
    # result must list them inside [0, 1), sorted, none lost, and the reconstruction must be
    # 1-periodic (it is built with ghost nodes one period away).
    res, _ = run("continuity-sine-velocity", 50)
    x = res.x
    assert x.size == 50 and np.all((x >= 0.0) & (x < 1.0)) and np.all(np.diff(x) > 0)
    grid = np.linspace(0.0, 1.0, 101)
    rec = res.reconstruct(grid)["rho"]
    assert abs(rec[0] - rec[-1]) <= 1e-14


def test_open_interval_drops_outflow_and_feeds_inflow_particles():
    # v > 0: x = 0 is an inflow end (state rho0(0), the exact solution's inflow density) and
    # x = 1 an outflow end. A particle is inserted at 0 once the first one is h = 1/n inside:
    # after the travel time tau_h = int_0^h dx/v plus a wait of less than one step; a step is
    # at most cfl times a gap's travel time, and the newest gap takes < tau_h + dt, so
    # dt <= tau_h at cfl = 1/2 and the count k obeys t_end/(2 tau_h) - 1 <= k <= t_end/tau_h.
    # Gaps: a gap's travel time is invariant under the flow, so its length scales with v;
    # initial gaps h grow by at most v_max/v_min = 3, inserted ones (travel time
    # < tau_h + dt <= 2 tau_h ~ 2h/v(0)) reach at most 2h v_max/v(0) = 3h. So every gap stays
    # <= 3h (without insertion the gap at 0 would reach v(0) t_end = (n/2) h). The field keeps
    # the linear order (floor 1.9) and the particles the RK4 accuracy of the periodic case
    # (<= 1e-8 at n = 200).
    n = 100
    res, e = run(OPEN_CONTINUITY, n)
    assert res.ok
    s = np.linspace(0.0, 1.0 / n, 201)
    tau_h = np.trapezoid(1.0 / (1.0 + 0.5 * np.sin(2 * np.pi * s)), s)
    k = res.events["inserted"]
    assert 0.5 * 0.5 / tau_h - 1 <= k <= 0.5 / tau_h
    assert res.events["dropped"] >= 1
    assert np.all((res.x >= 0.0) & (res.x <= 1.0))
    assert np.diff(res.x).max() <= 3.0 / n
    frame = pmbench.convergence(OPEN_CONTINUITY, SOLVER, [50, 100, 200])
    assert frame.attrs["order"]["rho"] >= 1.9
    assert frame["particle_linf_rho"].iloc[-1] <= 1e-8


def test_a_density_jump_is_carried_as_an_exact_jump():
    # rho0 = 1 | 2 at x = 0.3 on the periodic domain (and 2 | 1 at the wrap point): each jump is
    # a pair of particles at one position. They share x, so every RK4 stage sees the same v and
    # v'; drho/dt = -v' rho is linear in rho, so rho_R/rho_L stays exactly 2 (round-off 1e-12)
    # and the pair stays coincident -- the jump is carried at the characteristic's position
    # with no smearing, and the L1 error keeps the linear reconstruction's order 2 (floor 1.9)
    # on the smooth parts either side.
    case = case_dict("continuity-jump", "continuity", {"velocity": "1 + 0.5*sin(2*pi*x)"},
                     {"x": [0.0, 1.0], "boundary": "periodic"},
                     {"kind": "riemann", "x0": 0.3, "left": {"rho": 1.0}, "right": {"rho": 2.0}}, 0.5)
    res = pmbench.solve(case, SOLVER, 100)
    same = np.nonzero(np.diff(res.x) == 0.0)[0]
    assert same.size == 2
    rho = res.fields["rho"]
    ratios = sorted(rho[j + 1] / rho[j] for j in same)
    assert ratios[0] == pytest.approx(0.5, rel=1e-12) and ratios[1] == pytest.approx(2.0, rel=1e-12)
    frame = pmbench.convergence(case, SOLVER, [50, 100, 200])
    assert frame.attrs["order"]["rho"] >= 1.9


def test_reflective_walls_are_not_supported():
    # Particles that only follow characteristics have nothing to do at a wall: the solver
    # declines such cases, so the harness does not run it there.
    solver = pmbench.solvers()[SOLVER]
    walled = case_dict("walled", "scalar", {"flux": "burgers"}, {"x": [0.0, 1.0], "boundary": ["reflective", "outflow"]},
                       {"kind": "expression", "u": "x"}, 0.1)
    assert not solver.supports(walled)
    assert solver.supports(pmbench.load_case("burgers-shock"))


def test_adaptive_placement_equidistributes_arc_length():
    # Positions at equal fractions of s(x) = int sqrt(1 + rho0'^2) dx, inverted on a polyline
    # of 20 n samples: each gap's arc length (measured here with 64 sub-points) equals S/n
    # up to the polyline's relative error O((1/20 n)^2 max rho0'') -- far below the 1e-3
    # asserted -- while the gaps themselves differ by the factor ~2 the slope makes.
    case = pmbench.load_case("continuity-sine-velocity")
    p = initial_particles(case, 50, "adaptive")
    x = np.concatenate([p.x, [p.x[0] + 1.0]])
    arcs = []
    for lo, hi in zip(x[:-1], x[1:]):
        s = np.linspace(lo, hi, 65)
        r = case.initial.evaluate(s, case.domain)["rho"]
        arcs.append(np.sum(np.hypot(np.diff(s), np.diff(r))))
    arcs = np.array(arcs)
    assert np.max(np.abs(arcs / arcs.mean() - 1.0)) <= 1e-3
    assert np.diff(x).max() / np.diff(x).min() >= 1.5


# --- scalar laws: straight characteristics --------------------------------------------------

def test_burgers_smooth_converges_at_the_reconstruction_order():
    # The particles move exactly (du/dt = 0 on straight lines), so their values carry only the
    # exact solution's own sampling error (pointwise <= l1_error_bound / L, amplified by at
    # most 1/(1 - t/t_b) = 2 at t = t_b/2: asserted <= 4x with margin 2), and the L1 error is
    # the reconstruction's: order 2 (linear, issue floor 1.9), 4 (cubic, floor 3.5). The
    # orders mean something only while the errors stay well above the exact's error bound.
    case = pmbench.load_case("burgers-sine-smooth")
    bound = exact_solution(case).l1_error_bound
    frame = pmbench.convergence(case, SOLVER, NS)
    assert frame["l1_u"].min() >= 100 * bound
    assert frame.attrs["order"]["u"] >= 1.9
    assert frame["particle_linf_u"].max() <= 4 * bound / case.domain.length
    cubic = pmbench.convergence(case, SOLVER, [50, 100, 200], reconstruct="cubic")
    assert cubic["l1_u"].min() >= 5 * bound
    assert cubic.attrs["order"]["u"] >= 3.5


@pytest.mark.parametrize("case", ["burgers-rarefaction", "burgers-transonic", "lwr-green-light"])
@pytest.mark.parametrize("fan", ["resolved", "pair"])
def test_rarefaction_from_a_jump_is_exact_when_f_prime_is_linear(case, fan):
    # The jump is seeded with particles at x0 whose speeds span [f'(u_L), f'(u_R)]; each moves
    # exactly, x = x0 + f'(u) t, which is the centred fan. For Burgers (f' = u) and LWR
    # (f' = 1 - 2u) the fan u((x - x0)/t) is linear in x, and so are the constant states, so
    # the linear interpolant through exact particles is the exact solution: only round-off
    # (|x| <= 2, eps 2e-16 => L1 well below 1e-12) remains -- with two fan particles as well.
    res, e = run(case, 100, fan=fan)
    assert res.ok
    assert e["l1_u"] <= 1e-12 and e["particle_linf_u"] <= 1e-13


def test_a_nonlinear_fan_needs_its_fan_particles():
    # Quartic flux, 0.5 | 1: the fan u = ((x - x0)/t)^(1/3) is curved. "resolved" seeds as many
    # particles as keep the fan's spacing ~h at t_end: linear interpolation of a smooth fan,
    # O(h^2) (floor 1.9). "pair" keeps only the two states: the one linear segment across the
    # fan misses its curvature by an amount independent of n, so its error cannot shrink
    # (asserted: not below half its n = 100 value at n = 400, where O(h^2) would give 1/16).
    case = case_dict("quartic-fan", "scalar", {"flux": "quartic"}, {"x": [-1.0, 1.0], "boundary": "outflow"},
                     {"kind": "riemann", "x0": 0.0, "left": {"u": 0.5}, "right": {"u": 1.0}}, 0.5)
    resolved = pmbench.convergence(case, SOLVER, [100, 200, 400])
    assert resolved.attrs["order"]["u"] >= 1.9
    pair = pmbench.convergence(case, SOLVER, [100, 400], fan="pair")
    assert pair["l1_u"].iloc[-1] >= 0.5 * pair["l1_u"].iloc[0]
    assert pair["l1_u"].iloc[-1] >= 100 * resolved["l1_u"].iloc[-1]


@pytest.mark.parametrize("flux, conserved", [("burgers", True), ("quartic", False)])
def test_mass_of_the_linear_interpolant(flux, conserved):
    # Q_h = sum (x_{j+1} - x_j)(u_j + u_{j+1})/2 changes at the rate
    # sum (f'(u_{j+1}) - f'(u_j))(u_j + u_{j+1})/2. For Burgers that is sum (u_{j+1}^2 - u_j^2)/2
    # = 0 on a periodic domain: conserved to round-off (n terms of size ~1e-16: <= 1e-13).
    # For f' = u^3 the summand is the difference of 3u^4/4 plus -(d^3 u_j/2 + d^4/4),
    # d = u_{j+1} - u_j = O(h), so the drift is O(h^2): order >= 1.9 (asymmetric data, so it
    # does not cancel by symmetry).
    u0 = "0.5 + 0.3*sin(2*pi*x) + 0.1*cos(6*pi*x)"
    case = case_dict(f"mass-{flux}", "scalar", {"flux": flux}, {"x": [0.0, 1.0], "boundary": "periodic"},
                     {"kind": "expression", "u": u0}, 0.1)
    scale = total_scales(case)["mass"]
    drifts = []
    for n in (100, 200, 400):
        res = pmbench.solve(case, SOLVER, n)
        assert res.ok
        mass = res.history["mass"].to_numpy()
        drifts.append(abs(mass[-1] - mass[0]) / scale)
    if conserved:
        assert max(drifts) <= 1e-13
    else:
        assert drifts[-1] > 1e-10
        assert convergence_order([100, 200, 400], drifts)[0] >= 1.9


# --- breaking: the method's failure, recorded -------------------------------------------------

@pytest.mark.parametrize("n", [100, 200])
def test_nwave_fails_at_the_discrete_breaking_time(n):
    # Exact motion: neighbours j, j+1 meet at t_j = -(x_{j+1} - x_j)/(u_{j+1} - u_j). For
    # u0 = sin(2 pi x) and a pair of spacing h = 1/n centred at m, t_j = h/(2 |cos 2 pi m| sin(pi h)),
    # smallest at m = 1/2, which is a midpoint for even n: t* = h/(2 sin(pi h))
    # = t_b (1 + (pi h)^2/6 + ...), t_b = 1/(2 pi) -- exact to round-off, and inside the
    # issue's 2% of t_b. The reason carries the same time.
    res = pmbench.solve("burgers-sine-nwave", SOLVER, n)
    assert res.status == "failed"
    m = CROSSED.match(res.reason)
    assert m, res.reason
    h = 1.0 / n
    t_star = h / (2.0 * math.sin(math.pi * h))
    t_b = 1.0 / (2.0 * math.pi)
    assert res.t == pytest.approx(t_star, rel=1e-12)
    assert float(m.group(1)) == pytest.approx(res.t, rel=1e-5)  # printed with 6 digits
    assert abs(res.t - t_b) / t_b <= 0.02


def test_breaking_time_for_a_general_flux_converges_at_second_order():
    # quartic-bump: t_b = 1/max g, g = -(f'(u0))' = -3 u0^2 u0'. The solver's first crossing
    # is 1/max_j g_h(m_j), g_h the difference quotient of f'(u0) over a gap (= g(m) + h^2 g''/24)
    # sampled at the midpoints m_j (missing the max by <= |g''| (h/2)^2 / 2); both make
    # g_h <= max g, so t_b <= t* <= t_b (1 + (h^2/6) |g''|/g) to leading order (10% margin).
    # The reported position is where that characteristic is: x_b + f'(u0(x_b)) t_b, within
    # one spacing.
    case = pmbench.load_case("quartic-bump")
    u0 = case.initial.expressions["u"]
    du0 = u0.derivative()
    x = np.linspace(-4.0, 6.0, 2_000_001)
    g = -3.0 * u0(x) ** 2 * du0(x)
    k = int(np.argmax(g))
    step = 1000 * (x[1] - x[0])
    g2 = abs(g[k + 1000] - 2 * g[k] + g[k - 1000]) / step**2
    t_b = 1.0 / g[k]
    x_break = x[k] + u0(x[k:k + 1])[0] ** 3 * t_b
    for n in (250, 500):
        res = pmbench.solve(case, SOLVER, n)
        h = 10.0 / (n - 1)
        assert res.status == "failed" and CROSSED.match(res.reason)
        assert t_b <= res.t <= t_b * (1.0 + 1.1 * h * h / 6.0 * g2 * t_b)
        where = float(re.search(r"at x = ([-+0-9.eE]+)", res.reason).group(1))
        assert abs(where - x_break) <= h


@pytest.mark.parametrize("case", ["burgers-shock", "lwr-red-light", "buckley-leverett", "burgers-piecewise-linear"])
def test_a_jump_that_is_not_a_rarefaction_fails_at_t0(case):
    # A jump carries every state between u_L and u_R at one point; their characteristics
    # x = x0 + f'(u) t form a single-valued fan only if f' increases along the path. A
    # Burgers 1 | 0, an LWR 0.5 | 1 (concave flux, u_L < u_R), the Buckley-Leverett 1 | 0
    # (f' rises then falls: f'(1) = f'(0) = 0, so the two end particles alone would never
    # meet) and the 0.5 | 0 jump of the piecewise-linear case all cross at once: failed at
    # t = 0, not an exception.
    res = pmbench.solve(case, SOLVER, 100)
    assert res.status == "failed" and res.t == 0.0
    assert res.reason.startswith("characteristics crossed at t = 0 ")


def test_pmbench_run_records_the_nwave_as_failed():
    # End to end through the CLI: exit code 0 (a solver failure is a result), and the rows say
    # failed with the crossing reason, with no metrics error.
    out = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"pmbench-characteristics-{os.getpid()}")
    cmd = [sys.executable, "-m", "pmbench.cli", "run", "burgers-sine-nwave", "--solver", SOLVER, "--n", "100",
           "--out", out, "--no-report", "--jobs", "1", "--quiet", "--fresh"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = pd.read_csv(os.path.join(out, "results.csv"))
    assert list(rows["status"]) == ["failed"]
    assert CROSSED.match(rows["reason"].iloc[0])
    assert "metrics_error" not in rows or rows["metrics_error"].isna().all()


# --- the reconstruction ------------------------------------------------------------------------

PERIODIC = Domain((0.0, 1.0), "periodic", "periodic")


def smooth(x):
    return 1.0 + 0.3 * np.cos(2 * np.pi * x) + 0.1 * np.sin(6 * np.pi * x + 0.3)


def smooth_integral():
    return 1.0  # the two modes integrate to zero over a period


@pytest.mark.parametrize("kind, floor", [("linear", 1.9), ("cubic", 3.5)])
def test_reconstruction_order_on_nonuniform_periodic_nodes(kind, floor):
    # Nodes s + 0.05 sin(2 pi s) (spacing ratio ~1.9), wrapped: linear interpolation errs by
    # h^2 |f''|/8 (order 2), the Hermite cubic with O(h^4) slopes by O(h^4) -- including at the
    # six extrema, where Fritsch-Carlson's zero slope would cost O(h^2) over two intervals
    # (order 3). The exact integral of the interpolant has the same orders. Floors 1.9 / 3.5.
    xq = (np.arange(100_000) + 0.5) / 100_000
    ns, l1, mass = [100, 200, 400], [], []
    for n in ns:
        s = (np.arange(n) + 0.5) / n
        x = np.sort(np.mod(s + 0.05 * np.sin(2 * np.pi * s), 1.0))
        rec = Reconstruction(x, smooth(x), "rho", kind, PERIODIC)
        l1.append(np.mean(np.abs(rec.values(xq) - smooth(xq))))
        mass.append(abs(rec.integral() - smooth_integral()))
    assert convergence_order(ns, l1)[0] >= floor
    assert convergence_order(ns, mass)[0] >= floor


def test_cubic_is_monotone_where_the_data_are():
    # Steep monotone data on nonuniform nodes: the Fritsch-Carlson conditions (slopes of the
    # data's sign, (alpha, beta) in the disc of radius 3) make every cubic piece monotone, so
    # the interpolant never decreases and never leaves [min, max] of the data (round-off 1e-14).
    domain = Domain((0.0, 1.0), "outflow", "outflow")
    rng = np.random.default_rng(4)
    x = np.sort(rng.uniform(0.0, 1.0, 60))
    y = np.tanh(40.0 * (x - 0.5))
    rec = Reconstruction(x, y, "u", "cubic", domain)
    v = rec.values(np.linspace(0.0, 1.0, 20_001))
    assert np.diff(v).min() >= -1e-14
    assert v.min() >= y.min() - 1e-14 and v.max() <= y.max() + 1e-14


@pytest.mark.parametrize("kind", ["linear", "cubic"])
def test_coincident_nodes_are_a_right_continuous_jump(kind):
    # Two particles at one position (a jump of the data) bound a zero-width interval: the
    # field is the left state up to it and the right state from it on; the integral of
    # piecewise-constant data is exact (slope stencils never reach across the jump, so the
    # cubic's slopes vanish on the flat data).
    domain = Domain((0.0, 1.0), "outflow", "outflow")
    x = np.array([0.0, 0.2, 0.4, 0.5, 0.5, 0.7, 0.9, 1.0])
    y = np.array([1.0, 1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 3.0])
    rec = Reconstruction(x, y, "u", kind, domain)
    v = rec.values(np.array([0.45, np.nextafter(0.5, 0.0), 0.5, 0.55]))
    assert list(v) == [1.0, 1.0, 3.0, 3.0]
    assert rec.integral() == pytest.approx(2.0, abs=1e-15)
