"""Exact planar Sedov blast wave (pmbench.exact_solutions.sedov).

Every asserted number comes from a closed-form condition (strong-shock
Rankine-Hugoniot state, the swept mass, the energy in the stated convention,
Sedov's energy first integral, the centre power laws, the integral form of
the Euler equations over space-time rectangles) or from a published constant
(ExactPack / Kamm & Timmes 2007, LA-UR-07-2849) with the accuracy that
constant is shown to carry.

Tolerances: the similarity profile is integrated with DOP853 at rtol 1e-13
(its interpolant carries ~1e-13 relative); the quadratures below (10-point
Gauss on 256+ pieces split at the front and the centre) are exact to ~1e-13
on the smooth pieces. Checks at ``PROFILE_RTOL = 1e-11`` keep two orders of
margin above both.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pmbench.case import Domain
from pmbench.exact_solutions import ExactNotAvailable
from pmbench.exact_solutions.sedov import (
    SedovPlanar,
    SedovPlanarExact,
    sedov_initial_energy_density,
    sedov_profile,
    shock_constant,
)
from pmbench.models.euler import Euler
from pmbench.quadrature import integrate

GAMMA = 1.4
PROFILE_RTOL = 1e-11
EXACTPACK_E0 = 0.0673185  # planar, gamma = 1.4, rho0 = 1: "shock at r = 0.5 at t = 1"


def totals(sol, t, a, b):
    """Mass, momentum and energy of the exact profile in [a, b] (pieces split at the waves)."""
    g = sol.gamma

    def dens(x):
        q = sol.sample(x, t)
        return {"mass": q["rho"], "momentum": q["rho"] * q["u"], "energy": q["p"] / (g - 1) + 0.5 * q["rho"] * q["u"] ** 2}

    return integrate(dens, a, b, [w.x for w in sol.waves(t)], pieces=256)


def flux(q, g):
    rho, u, p = q["rho"], q["u"], q["p"]
    E = p / (g - 1) + 0.5 * rho * u * u
    return {"mass": rho * u, "momentum": rho * u * u + p, "energy": u * (E + p)}


# --- the front ----------------------------------------------------------------------

@pytest.mark.parametrize("t", [0.1, 1.0, 3.0])
def test_post_shock_state_is_the_strong_shock_jump(t):
    """Just behind the front rho = rho0 (g+1)/(g-1) = 6, u = 2D/(g+1), p = 2 rho0 D^2/(g+1);
    ahead the gas is at rest. Sampling 1e-13 r_s inside the front moves the state by
    ~1e-13 |R'| (R' = O(10)): 1e-11 is a safe bound."""
    rho0, E0 = 1.3, 0.7
    sol = SedovPlanar(GAMMA, rho0, E0)
    rs, D = sol.shock_radius(t), sol.shock_speed(t)
    behind = sol.sample([rs * (1 - 1e-13)], t)
    assert behind["rho"][0] == pytest.approx(rho0 * (GAMMA + 1) / (GAMMA - 1), rel=1e-11)
    assert behind["rho"][0] / rho0 == pytest.approx(6.0, rel=1e-11)
    assert behind["u"][0] == pytest.approx(2 * D / (GAMMA + 1), rel=1e-11)
    assert behind["p"][0] == pytest.approx(2 * rho0 * D * D / (GAMMA + 1), rel=1e-11)
    ahead = sol.sample([rs, rs * 1.01], t)  # at the front: the state to the right
    assert np.all(ahead["rho"] == rho0) and np.all(ahead["u"] == 0) and np.all(ahead["p"] == 0)
    post = sol.post_shock_state(t)
    assert post["rho"] == pytest.approx(behind["rho"][0], rel=1e-11)


@pytest.mark.parametrize("t", [0.2, 1.0, 5.0])
def test_waves_are_the_fronts_moving_at_dr_s_dt(t):
    """Fronts at x0 -/+ r_s with speeds -/+ D, D = 2 r_s/(3t) = dr_s/dt (central
    difference with step 1e-4 t: error (dt^2/6) r''' / r' = O(1e-9))."""
    sol = SedovPlanar(GAMMA, 1.0, 2.0, x0=0.3)
    rs = sol.shock_radius(t)
    kinds = [(w.kind, w.x, w.speed) for w in sol.waves(t)]
    assert [k for k, _, _ in kinds] == ["shock", "kink", "shock"]
    assert kinds[0][1] == pytest.approx(0.3 - rs, rel=1e-14) and kinds[2][1] == pytest.approx(0.3 + rs, rel=1e-14)
    dt = 1e-4 * t
    D_fd = (sol.shock_radius(t + dt) - sol.shock_radius(t - dt)) / (2 * dt)
    assert kinds[2][2] == pytest.approx(D_fd, rel=1e-7) and kinds[0][2] == -kinds[2][2]
    assert sol.time_of_radius(rs) == pytest.approx(t, rel=1e-13)


# --- the constant xi0 and the energy convention ------------------------------------------

def test_shock_constant_reproduces_exactpack_planar_case_in_the_half_space_convention():
    """ExactPack's planar case (E0 = 0.0673185, energy integrated over 0 <= r <= r_shock
    with dV = dr) puts the front at r = 0.5 at t = 1. The half-space convention gives
    r_s(1) = 0.49994: the published E0 is 3.6e-4 low (1.2e-4 in r_s, since r_s ~ E0^(1/3)),
    so we assert 2e-4 in r_s. The full-line convention (energy on both sides) needs twice the
    energy: r_s = 0.5 * 2^(-1/3) = 0.397, far outside that bound, so the convention is
    identified beyond doubt."""
    half = SedovPlanar(GAMMA, 1.0, EXACTPACK_E0, "half-space")
    full = SedovPlanar(GAMMA, 1.0, EXACTPACK_E0, "full-line")
    assert abs(half.shock_radius(1.0) / 0.5 - 1) <= 2e-4
    assert abs(full.shock_radius(1.0) / 0.5 - 1) > 0.1
    assert full.shock_radius(1.0) == pytest.approx(half.shock_radius(1.0) * 2 ** (-1 / 3), rel=1e-14)
    # xi0 = (9/(4J))^(1/3): 1.22896... (half-space) and 0.97543... (full line), to 7 digits
    assert shock_constant(GAMMA, "half-space") == pytest.approx(1.2289650, abs=5e-8)
    assert shock_constant(GAMMA, "full-line") == pytest.approx(0.9754302, abs=5e-8)


@pytest.mark.parametrize("j, sigma, E0, r_shock, printed_rtol", [
    # Kamm & Timmes / ExactPack standard cases at t = 1, rho0 = 1, gamma = 1.4; the energy is
    # sigma_j J_j (4/(j+2)^2) rho0 r^(j+2)/t^2 with sigma = 1 (half-space), 2 pi, 4 pi.
    (3, 4 * math.pi, 0.851072, 1.0, 6e-7),     # printed to 6 digits: half a unit = 5.9e-7 relative
    (2, 2 * math.pi, 0.311357, 0.75, 5e-5),    # 3.3e-5 off: the published constant carries 4-5 digits
    (1, 1.0, EXACTPACK_E0, 0.5, 5e-4),         # 3.6e-4 off (see above)
])
def test_the_same_equations_reproduce_the_published_constants(j, sigma, E0, r_shock, printed_rtol):
    """The similarity equations written for j dimensions give the published blast energies;
    the spherical one to its printed precision, which validates the equations and the
    energy integral independently of the planar constant."""
    J = sedov_profile(GAMMA, j).energy_integral
    energy = sigma * J * 4.0 / (j + 2) ** 2 * r_shock ** (j + 2)
    assert abs(energy / E0 - 1) <= printed_rtol


def test_energy_first_integral_and_swept_mass_of_the_similarity_profile():
    """Two identities the integration does not impose: (1) the energy inside x = lambda r_s(t)
    is rho0 D^2 r_s (...) = const in time, so no energy crosses that line:
    E (U - lambda) + P U = 0 (Sedov's first integral, E = R U^2/2 + P/(g-1));
    (2) int_0^1 R dlambda = 1 (all swept mass lies behind the front)."""
    prof = sedov_profile(GAMMA, 1)
    lam = np.linspace(0.0, 1.0, 20001)
    R, U, P = prof(lam)
    E = 0.5 * R * U * U + P / (GAMMA - 1)
    assert np.max(np.abs(E * (U - lam) + P * U)) <= 1e-12 * np.max(E)
    assert prof.mass_integral == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("convention", ["half-space", "full-line"])
@pytest.mark.parametrize("t", [0.3, 1.0, 2.0])
def test_profile_holds_E0_and_the_swept_mass(convention, t):
    """Quadrature of the sampled profile: energy = E0 in the convention (x > x0, or the whole
    line); mass = rho0 r_s per side (the gas between x0 and the front was swept there)."""
    rho0, E0, x0 = 1.0, EXACTPACK_E0, 0.25
    sol = SedovPlanar(GAMMA, rho0, E0, convention, x0=x0)
    rs = sol.shock_radius(t)
    right = totals(sol, t, x0, x0 + 1.5 * rs)
    both = totals(sol, t, x0 - 1.5 * rs, x0 + 1.5 * rs)
    energy = right["energy"] if convention == "half-space" else both["energy"]
    assert energy == pytest.approx(E0, rel=PROFILE_RTOL)
    assert right["mass"] - rho0 * 0.5 * rs == pytest.approx(rho0 * rs, rel=PROFILE_RTOL)
    assert both["momentum"] == pytest.approx(0.0, abs=PROFILE_RTOL * right["momentum"])


# --- the Euler equations ----------------------------------------------------------------

@pytest.mark.parametrize("x1, x2, t1, t2", [
    (0.0, 0.45, 0.5, 1.0),   # from the wall; the front crosses x2 at t = 0.854
    (0.1, 0.3, 0.8, 1.0),    # behind the front all the time: smooth flow only
    (0.3, 0.6, 0.5, 1.0),    # the front moves inside: Rankine-Hugoniot in the weak form
    (-0.1, 0.3, 0.5, 1.0),   # full line across the centre; the front crosses x2 at t = 0.657
])
def test_integral_form_of_the_euler_equations(x1, x2, t1, t2):
    """int_x1^x2 [U(t2) - U(t1)] dx + int_t1^t2 [F(x2) - F(x1)] dt = 0 for mass, momentum and
    energy over space-time rectangles, at a relative PROFILE_RTOL of the terms' size. The x
    integrals are split at the fronts, the t integrals where the front crosses x1, x2.
    (The wall at x = 0 has F = (0, p_c, 0).)"""
    convention = "half-space" if x1 >= 0 else "full-line"
    sol = SedovPlanar(GAMMA, 1.0, EXACTPACK_E0, convention)
    U2, U1 = totals(sol, t2, x1, x2), totals(sol, t1, x1, x2)

    def flux_in_time(x):
        crossing = [sol.time_of_radius(abs(x))] if x != 0 else []

        def f(ts):
            rows = [flux(sol.sample(np.array([x]), float(t)), GAMMA) for t in ts]
            return {k: np.array([r[k][0] for r in rows]) for k in rows[0]}

        return integrate(f, t1, t2, crossing, pieces=24)

    F2, F1 = flux_in_time(x2), flux_in_time(x1)
    assert F2["momentum"] + F1["momentum"] > 0  # not degenerate: pressure acts on a side
    for k in ("mass", "momentum", "energy"):
        residual = U2[k] - U1[k] + F2[k] - F1[k]
        size = abs(U2[k]) + abs(U1[k]) + abs(F2[k]) + abs(F1[k])
        assert abs(residual) <= PROFILE_RTOL * size, (k, residual, size)


# --- the centre ---------------------------------------------------------------------

def test_centre_is_finite_with_vanishing_density_and_finite_pressure():
    """At x0: rho = 0, u = 0, p = p_c = rho0 D^2 P_c > 0 (no nan, no inf). Near it
    R ~ lambda^(1/(g-1)), U ~ lambda/g, P - P_c ~ lambda^(1/(g-1)+2): at lambda = 1e-2 and
    1e-3 the log-slope of rho is 1/(g-1) = 2.5 and u/(D lambda) is 1/g to ~1e-8 (the
    corrections are O(lambda^4.5)); we assert 1e-6."""
    t = 1.0
    sol = SedovPlanar(GAMMA, 1.0, EXACTPACK_E0, "full-line")
    rs, D = sol.shock_radius(t), sol.shock_speed(t)
    q0 = sol.sample(np.array([0.0]), t)
    assert q0["rho"][0] == 0.0 and q0["u"][0] == 0.0
    assert np.isfinite(q0["p"][0]) and q0["p"][0] == pytest.approx(sol.centre_pressure(t), rel=1e-14)
    assert 0 < q0["p"][0] < sol.post_shock_state(t)["p"]
    lam = np.array([1e-3, 1e-2])
    q = sol.sample(lam * rs, t)
    slope = math.log(q["rho"][1] / q["rho"][0]) / math.log(10.0)
    assert slope == pytest.approx(1 / (GAMMA - 1), rel=1e-6)
    assert np.allclose(q["u"] / (D * lam), 1 / GAMMA, rtol=1e-6)
    assert np.allclose(q["p"], q0["p"][0], rtol=1e-6)
    # the line is symmetric: rho, p even and u odd about x0
    xs = np.linspace(0.01, 1.2, 50) * rs
    qp, qm = sol.sample(xs, t), sol.sample(-xs, t)
    assert np.array_equal(qp["rho"], qm["rho"]) and np.array_equal(qp["p"], qm["p"])
    assert np.array_equal(qp["u"], -qm["u"])


def test_time_zero_is_the_ambient_gas():
    sol = SedovPlanar(GAMMA, 2.0, 1.0, p_ambient=1e-10)
    q = sol.sample(np.linspace(-1, 1, 5), 0.0)
    assert np.all(q["rho"] == 2.0) and np.all(q["u"] == 0.0) and np.all(q["p"] == 1e-10)
    assert sol.shock_radius(0.0) == 0.0


# --- initialisation helper and the case wrapper ----------------------------------------

@pytest.mark.parametrize("convention, sides", [("half-space", 1), ("full-line", 2)])
def test_initial_energy_density_deposits_E0(convention, sides):
    """A uniform energy density e over the deposit ([x0, x0+w], or [x0-w, x0+w]) holds E0."""
    E0, w = EXACTPACK_E0, 1.0 / 400
    e = sedov_initial_energy_density(E0, w, convention)
    assert e * w * sides == pytest.approx(E0, rel=1e-15)
    with pytest.raises(ValueError):
        sedov_initial_energy_density(E0, 0.0, convention)


def test_exact_solution_wrapper_on_a_domain_with_a_wall():
    """A blast at a reflective left end is the half-space problem; the solution is exact
    until the front reaches the right end (then ExactNotAvailable); the cell averages of
    the mass add up to rho0 (length) since the gas was only moved."""
    domain = Domain((0.0, 1.0), "reflective", "outflow")
    sol = SedovPlanarExact(Euler(), {"gamma": GAMMA}, domain, E0=EXACTPACK_E0)
    assert sol.inner.convention == "half-space"
    assert [w.kind for w in sol.waves(1.0)] == ["kink", "shock"]
    edges = np.linspace(0.0, 1.0, 101)
    avg = sol.cell_averages(edges, 1.0)
    assert np.sum(avg["mass"]) * 0.01 == pytest.approx(1.0, rel=PROFILE_RTOL)
    assert np.sum(avg["energy"]) * 0.01 == pytest.approx(EXACTPACK_E0, rel=PROFILE_RTOL)
    t_out = sol.inner.time_of_radius(1.0)
    with pytest.raises(ExactNotAvailable, match="reaches the boundary"):
        sol.sample(np.array([0.5]), 1.01 * t_out)
    inside = SedovPlanarExact(Euler(), {"gamma": GAMMA}, Domain((-1.0, 1.0), "outflow", "outflow"), E0=1.0, x0=0.0)
    assert inside.inner.convention == "full-line"
    with pytest.raises(ExactNotAvailable):
        SedovPlanarExact(Euler(), {"gamma": GAMMA}, Domain((0.0, 1.0), "outflow", "outflow"), E0=1.0)
