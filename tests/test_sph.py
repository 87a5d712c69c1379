"""The SPH solver (plugins/sph): kernels, lattice sums, particle placement,
accuracy on Sod, conservation, and the failure modes of issue 7.

Every bound is derived in the comment next to it: from quadrature exactness,
from B-spline and Poisson-summation identities, from the order of the time
integrator, from round-off, or (for the Sod thresholds) from issue 7, which
sets them against a reference SPH code (density L1 3.7e-3 at 720 particles).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import pmbench
from pmbench.exact_solutions import exact_solution
from pmbench.metrics import fine_grid
from pmbench_plugins.sph.kernels import KERNELS, kernel_values, support
from pmbench_plugins.sph.reconstruct import sph_interpolate, sph_sum
from pmbench_plugins.sph.setup import place

GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(10)
ROUND_OFF = 1e-12  # a sum of O(100) terms of size O(1), each exact to ~1e-16


def _gauss(fn, knots):
    """sum over [knots[i], knots[i+1]] of a 10-point Gauss rule: exact for
    polynomials of degree <= 19 on every piece (the kernels are degree <= 5
    between their knots)."""
    total = 0.0
    for lo, hi in zip(knots[:-1], knots[1:]):
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        total += half * float(np.sum(GAUSS_W * fn(mid + half * GAUSS_X)))
    return total


# --- kernels -----------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(KERNELS))
def test_kernel_normalised_and_its_derivatives_consistent(name):
    kid = KERNELS[name]
    h = 0.37
    R = support(kid)
    knots = h * np.arange(-R, R + 1)  # polynomial pieces between integer q
    W = lambda x: kernel_values(kid, np.asarray(x, float), h)[0]  # noqa: E731
    dWdx = lambda x: kernel_values(kid, np.asarray(x, float), h)[1]  # noqa: E731
    dWdh = lambda x: kernel_values(kid, np.asarray(x, float), h)[2]  # noqa: E731
    assert abs(_gauss(W, knots) - 1.0) <= ROUND_OFF
    # the gradient integrates to zero, and it is the derivative of W:
    # int_0^{Rh} dW/dx = W(Rh) - W(0) = -W(0); int x dW/dx = -int W = -1 (by parts)
    assert abs(_gauss(dWdx, knots)) <= ROUND_OFF
    w0 = kernel_values(kid, np.zeros(1), h)[0][0]
    assert abs(_gauss(dWdx, knots[len(knots) // 2:]) + w0) <= ROUND_OFF * max(1.0, w0)
    assert abs(_gauss(lambda x: x * dWdx(x), knots) + 1.0) <= ROUND_OFF
    # dW/dh integrates to d/dh (int W) = 0 (the grad-h term of a uniform state)
    assert abs(_gauss(dWdh, knots)) <= ROUND_OFF / h


def _lattice(dx, count):
    return (np.arange(count) - count // 2) * dx


@pytest.mark.parametrize("name", ["cubic", "quintic"])
def test_b_spline_kernels_reproduce_linear_functions_at_h_equal_dx(name):
    # M4 and M6 with h = dx are the cubic and quintic cardinal B-splines, which
    # form a partition of unity and reproduce linear functions exactly:
    # sum_j dx f(x_j) W(x - x_j, dx) = f(x) at every x in the interior.
    kid = KERNELS[name]
    dx = 1.0 / 64
    xp = _lattice(dx, 129)
    f = 2.0 + 3.0 * xp
    xq = np.random.default_rng(7).uniform(-0.5, 0.5, 50)  # >= 3 spacings from the ends
    got = sph_sum(kid, xp, np.full(xp.size, dx), np.full(xp.size, dx), f, xq)
    assert np.max(np.abs(got - (2.0 + 3.0 * xq))) <= ROUND_OFF


@pytest.mark.parametrize("name", sorted(KERNELS))
@pytest.mark.parametrize("eta", [1.2, 1.5])
def test_normalised_interpolant_exact_for_linear_functions_on_a_lattice(name, eta):
    # at a lattice point the kernel weights are symmetric, so the first moment
    # of the Shepard-normalised interpolant vanishes: a linear f is exact there
    kid = KERNELS[name]
    dx = 1.0 / 64
    xp = _lattice(dx, 129)
    f = 2.0 + 3.0 * xp
    inner = np.abs(xp) <= 0.5
    out = sph_interpolate(kid, xp, np.full(xp.size, eta * dx), np.full(xp.size, dx), f[None, :], xp[inner])
    assert np.max(np.abs(out[0] - f[inner])) <= ROUND_OFF


def test_cubic_lattice_sum_matches_poisson_summation():
    # sum_j W(j dx, eta dx) dx = 1 + 2 sum_k What(2 pi k/dx), What(k) = sinc(k h/2)^4
    # for M4: at eta = 1.2 the summation density is 0.18% high on any uniform
    # lattice (a zeroth-order error of SPH at fixed neighbour number)
    eta, dx = 1.2, 0.01
    xp = _lattice(dx, 41)
    got = sph_sum(KERNELS["cubic"], xp, np.full(41, eta * dx), np.full(41, dx), np.ones(41), np.zeros(1))[0]
    assert abs(got - (1.0 + cubic_aliasing(eta))) <= 1e-12  # tail of the sum: < 1e-13 at k = 10^4


def cubic_aliasing(eta, kmax=10_000):
    k = np.arange(1, kmax + 1)
    z = math.pi * k * eta
    return float(2.0 * np.sum((np.sin(z) / z) ** 4))


# --- initial particles ------------------------------------------------------------

def test_sod_particles_equal_mass_spacing_ratio_and_exact_mass():
    case = pmbench.load_case("sod")
    n = 800
    pl = place(case, n, 1.2, 2.0)
    real = ~pl.buffer
    x = pl.x[real]
    assert real.sum() == n and x.min() >= 0.0 and x.max() < 1.0
    # exact mass 0.5 * 1 + 0.5 * 0.125, shared equally
    assert abs(n * pl.mass - 0.5625) <= 1e-15 * 0.5625 * n
    dx = np.diff(x)
    left, right = dx[x[1:] < 0.5], dx[x[:-1] > 0.5]
    # spacing m/rho on each side: ratio rho_L/rho_R = 8; the jump sits half a spacing from both
    assert np.ptp(left) <= 1e-12 and np.ptp(right) <= 1e-12
    assert abs(right.mean() / left.mean() - 8.0) <= 1e-10
    first_right = x[x > 0.5].min()
    last_left = x[x < 0.5].max()
    assert abs((0.5 - last_left) - 0.5 * left.mean()) <= 1e-12
    assert abs((first_right - 0.5) - 0.5 * right.mean()) <= 1e-12


def test_smooth_density_particles_invert_the_exact_cumulative_mass():
    # rho = 1 + 0.2 sin(2 pi x): C(x) = x + 0.2/(2 pi) (1 - cos 2 pi x); particle j at C = (j + 1/2) m
    case = pmbench.load_case("euler-entropy-wave")
    n = 100
    pl = place(case, n, 1.2, 2.0)
    x = pl.x
    C = x + 0.2 / (2 * np.pi) * (1 - np.cos(2 * np.pi * x))
    assert abs(pl.mass - 1.0 / n) <= 1e-15
    assert np.max(np.abs(C - (np.arange(n) + 0.5) / n)) <= ROUND_OFF


# --- Sod: accuracy, order, mass, contact ------------------------------------------

@pytest.fixture(scope="module")
def sod():
    return pmbench.load_case("sod")


@pytest.mark.slow
def test_sod_density_error_order_and_exact_mass(sod):
    frame = pmbench.convergence(sod, "sph")
    assert (frame["status"] == "ok").all(), frame["reason"].tolist()
    finest = frame[frame["n"] == 800].iloc[0]
    # issue 7: at least as accurate as the reference SPH code (3.7e-3 at 720
    # particles), with 5% margin: L1 <= 3.5e-3 at about 800 particles
    assert finest["l1_rho"] <= 3.5e-3
    # discontinuities smeared over a few h ~ 1/n limit L1 to order <= 1; the
    # issue asks >= 0.6 (the reference code shows 0.6-0.8)
    assert frame.attrs["order"]["rho"] >= 0.6
    # equal fixed masses and no particle crossing the ends before t = 0.2: the mass is exact
    assert (frame["drift_mass"] == 0.0).all()
    # momentum: pair forces antisymmetric, only the buffer forces act (and are booked): round-off
    assert (frame["drift_momentum"].abs() <= 1e-12).all()


# PySPH 1.0b2 (its ADKE scheme, its Sod example run to t = 0.2) on this
# machine: density L1 3.89e-3 at 800 particles and 9.9e-4 at 10^4
PEER_L1 = {800: 3.89e-3, 10_000: 9.9e-4}
PEER_ORDER = math.log(PEER_L1[800] / PEER_L1[10_000]) / math.log(10_000 / 800)  # 0.54


def test_sod_beats_the_reference_sph_code_at_800_and_3200(sod):
    err = {n: pmbench.errors(sod, pmbench.solve(sod, "sph", n))["l1_rho"] for n in (800, 3200)}
    # at most the reference code's error at 800, and at 3200 at most its own
    # power law between 800 and 10^4 taken there: 3.89e-3 4^-0.54 = 1.84e-3
    assert err[800] <= PEER_L1[800]
    assert err[3200] <= PEER_L1[800] * (3200 / 800) ** -PEER_ORDER
    # the goal is an order >= 0.55 from 800 to 10^4 (the 10^4 run is in
    # benchmarks/bench_sph.py). Pairwise orders fall with n when a slower term
    # takes over: with a first-order part (shock width, rarefaction corners ~ h)
    # and a half-order part (the contact, spread by conductivity ~ sqrt(h)),
    # an order p from 800 to 3200 gives >= 0.55 to 10^4 once p >= 0.57; we ask
    # 0.6, a margin of 0.03. A zero-order floor (the eta = 1.2 lattice error,
    # next test) would lower the order further; the next test excludes it.
    assert math.log(err[800] / err[3200]) / math.log(4.0) >= 0.6


def test_a_uniform_state_carries_the_lattice_error_of_its_eta(sod):
    # Sod's left state ahead of the rarefaction (x < 0.16 at t = 0.2: the head
    # is at 0.263 and the start-up pulse rides on it) is a uniform lattice of
    # spacing dx. Its summation density is rho_L (1 + eps(h/dx)), eps of
    # test_cubic_lattice_sum_matches_poisson_summation, at the adaptive h/dx
    # = eta/(1 + eps), the fixed point solved below. At eta = 1 eps = 0
    # (partition of unity of the cubic B-spline): rho_L to the h iteration's
    # accuracy (steps <= 1e-5 h, so rho off by ~1e-10). At eta = 1.2 it is
    # +0.18% at every n: the L1 floor (0.18% of the mass away from the jumps)
    # that held the observed order to 0.36 from 800 to 10^4.
    for eta in (1.0, 1.2):
        ratio = eta
        for _ in range(20):
            ratio = eta / (1.0 + cubic_aliasing(ratio))
        res = pmbench.solve(sod, "sph", 800, eta=eta)
        ahead = res.fields["rho"][res.x < 0.16]
        assert ahead.size >= 100
        assert np.max(np.abs(ahead / sod.initial.left["rho"] - 1.0 - cubic_aliasing(ratio))) <= 1e-9


def test_conductivity_removes_the_contact_blip(sod):
    on = pmbench.errors(sod, pmbench.solve(sod, "sph", 800))
    off = {n: pmbench.errors(sod, pmbench.solve(sod, "sph", n, conductivity=0.0)) for n in (200, 800)}
    # issue 7: max |p - p*|/p* <= 0.02 over the contact plateau with conductivity on
    assert on["blip_p"] <= 0.02
    # the default eta = 1 (chosen for L1) must not buy it with the contact: the
    # blip is no larger than at the former default eta = 1.2
    former = pmbench.errors(sod, pmbench.solve(sod, "sph", 800, eta=1.2))
    assert on["blip_p"] <= former["blip_p"]
    # without conductivity the start-up entropy error at the contact is carried
    # unchanged: the Riemann problem has no length scale but h, so the blip
    # amplitude does not shrink with n (within 20%) and stays above the bound
    assert off[800]["blip_p"] > 0.02
    assert off[800]["blip_p"] >= 0.8 * off[200]["blip_p"]
    assert off[800]["blip_p"] > 3.0 * on["blip_p"]


def test_without_viscosity_the_shock_rings(sod):
    res = pmbench.solve(sod, "sph", 200, alpha=0.0, beta=0.0)
    assert res.ok or "at t =" in res.reason, res.reason  # a blow-up is a failed result with its time
    if res.ok:
        ref = pmbench.errors(sod, pmbench.solve(sod, "sph", 200))
        got = pmbench.errors(sod, res)
        # with no dissipation the kinetic energy the shock should turn into heat
        # stays as post-shock oscillations of the order of the jump u* = 0.93:
        # an overshoot of at least 20% of the velocity range, 5x the viscous run's
        assert got["overshoot_u"] >= 0.2
        assert got["overshoot_u"] >= 5.0 * ref["overshoot_u"]


def test_fixed_dt_over_the_limit_fails_within_two_steps(sod):
    # dt = 0.02 is 37x the Courant step (cfl = 1, eta = 1) at n = 400: the blow-up
    # (negative energy, non-finite state or energy growth) must be caught at once
    res = pmbench.solve(sod, "sph", 400, dt=0.02, timeout=30)
    assert res.status == "failed"
    assert "at t =" in res.reason and "time limit" not in res.reason
    assert res.steps <= 2


# --- conservation on the periodic box -----------------------------------------------

def test_periodic_momentum_round_off_and_energy_forms():
    case = pmbench.load_case("sod-periodic")
    n = 400
    err = {cfl: pmbench.errors(case, pmbench.solve(case, "sph", n, cfl=cfl)) for cfl in (0.3, 0.15)}
    lecture = pmbench.errors(case, pmbench.solve(case, "sph", n, energy="lecture"))
    for e in (*err.values(), lecture):
        # antisymmetric pair forces: each step changes sum m u by round-off
        # (~1e-16 of the scale); a random walk over ~1000 steps stays below 1e-14
        assert abs(e["drift_momentum"]) <= 1e-12
        assert e["drift_mass"] == 0.0
    # "symmetric" conserves energy in the semi-discrete system; kick-drift-kick
    # adds an O(dt^2) error: <= 1e-4 at the default cfl, and halving cfl must
    # divide it by about 4 (asserted: by 2, a margin of 2)
    assert abs(err[0.3]["drift_energy"]) <= 1e-4
    assert abs(err[0.15]["drift_energy"]) <= 0.5 * abs(err[0.3]["drift_energy"])
    # "lecture" does not pair with the grad-h momentum equation: its drift is
    # a property of the equations, not of dt, and larger
    assert abs(lecture["drift_energy"]) >= 10.0 * abs(err[0.3]["drift_energy"])


# --- Noh: inflow boundary and wall heating ----------------------------------------------

def test_noh_inflow_and_wall_heating():
    case = pmbench.load_case("noh")
    n = 200
    res = pmbench.solve(case, "sph", n)
    assert res.ok, res.reason
    assert res.t == case.run.t_end
    e = pmbench.errors(case, res)
    # gas enters at rho u = 1 through x = 1 for 0.6: 0.6 n particles of mass 1/n (+-1)
    assert abs(res.events["inflow_particles"] - 0.6 * n) <= 1
    assert len(res.x) == n + res.events["inflow_particles"]
    # inflow and wall forces are booked in history: mass exact, momentum to round-off
    assert abs(e["drift_mass"]) <= 1e-12 and abs(e["drift_momentum"]) <= 1e-12
    # behind the shock (x < 0.2 at t = 0.6) the Rankine-Hugoniot plateau is
    # (gamma+1)/(gamma-1) = 4; away from the wall the particles reach it within 2%
    x, rho = res.x, res.fields["rho"]
    plateau = rho[(x > 0.05) & (x < 0.17)]
    assert np.all(np.abs(plateau - 4.0) <= 0.08)
    # wall heating: the first particle is over-heated by the start-up and
    # under-dense; the dip is several times the plateau tolerance
    assert e["wall_rho"] <= 4.0 - 3 * 0.08
    assert abs(e["wall_rho_exact"] - 4.0) <= 1e-3


@pytest.mark.parametrize("name", ["toro-2", "toro-5"])
def test_open_ends_let_the_exact_mass_flux_through(name):
    # the boundary states hold at both ends until t_end, so the mass that
    # leaves (toro-2: u = -2 | 2) or enters (toro-5: u = 19.6 | -6.2) is
    # (rho_L u_L - rho_R u_R) t_end exactly, i.e. that over m particles (+-1 per end)
    case = pmbench.load_case(name)
    n = 100
    res = pmbench.solve(case, "sph", n)
    assert res.ok, res.reason
    L, R = case.initial.left, case.initial.right
    flux = (L["rho"] * L["u"] - R["rho"] * R["u"]) * case.run.t_end
    m = res.mass[0]
    net = res.events["inflow_particles"] - res.events["outflow_particles"]
    assert abs(net - flux / m) <= 2
    assert len(res.x) == n + net
    # every particle that crosses is booked in history: mass drift is round-off
    assert abs(pmbench.errors(case, res)["drift_mass"]) <= 1e-12


def test_fixed_smoothing_cannot_follow_the_rarefaction(sod):
    # with h_k fixed at eta m / rho_0 the self-contribution alone gives
    # rho_k >= m W(0, h_k) = (2/3)/eta rho_0 = 0.667 for the cubic at the
    # default eta = 1; Sod's rarefaction tail needs 0.426, so the fixed-h run
    # is much less accurate
    fixed = pmbench.solve(sod, "sph", 200, smoothing="fixed")
    assert fixed.ok, fixed.reason
    eta = fixed.params["eta"]
    left = fixed.x < 0.6  # the gas that started at rho_0 = 1 (the contact is at 0.685)
    assert fixed.fields["rho"][left].min() >= (2.0 / 3.0) / eta - 1e-12
    adaptive = pmbench.errors(sod, pmbench.solve(sod, "sph", 200))
    assert pmbench.errors(sod, fixed)["l1_rho"] >= 3.0 * adaptive["l1_rho"]


# --- the other Riemann problems and the smooth wave ---------------------------------------

@pytest.mark.parametrize("name", ["lax", "toro-1", "toro-2", "toro-3", "toro-4", "toro-5"])
def test_riemann_cases_run_and_beat_the_initial_data(name):
    case = pmbench.load_case(name)
    res = pmbench.solve(case, "sph", 100)
    assert res.status in ("ok", "failed")
    if not res.ok:
        assert "at t =" in res.reason  # a recorded failure with its time
        return
    # the solver must be much closer to the exact solution than the initial data
    # left standing (a factor 2; the waves move O(1) of the domain)
    xg, dx = fine_grid(case.domain, 100)
    frozen = np.sum(np.abs(case.initial.evaluate(xg, case.domain)["rho"]
                           - exact_solution(case).sample(xg, case.run.t_end)["rho"])) * dx
    assert pmbench.errors(case, res)["l1_rho"] <= 0.5 * frozen


def test_entropy_wave_error_is_the_kernel_aliasing():
    # constant u and p: at eta = 1.2 the density error is the lattice error of
    # the summation, rho (1 + eps) with eps of
    # test_cubic_lattice_sum_matches_poisson_summation (0.18%), against
    # int rho dx = 1: L1 = eps to within 5% (the O(h^2) smoothing error is 1e-5
    # of it at n = 400); the quintic's eps (sinc^6) is 100x smaller, so its
    # L1 is below a third of that
    case = pmbench.load_case("euler-entropy-wave")
    eps = cubic_aliasing(1.2)
    cubic = pmbench.errors(case, pmbench.solve(case, "sph", 400, eta=1.2))
    assert abs(cubic["l1_rho"] / eps - 1.0) <= 0.05
    quintic = pmbench.errors(case, pmbench.solve(case, "sph", 400, eta=1.2, kernel="quintic"))
    assert quintic["l1_rho"] <= eps / 3.0
    # at the default eta = 1 the lattice error is zero (B-spline partition of
    # unity), so the error falls with n instead of stalling: what remains is
    # first order (the conductivity diffusing e across the density gradient;
    # without it the error is O(h^2)), asked as an order >= 0.8 from 100 to 400
    default = [pmbench.errors(case, pmbench.solve(case, "sph", n))["l1_rho"] for n in (100, 400)]
    assert math.log(default[0] / default[1]) / math.log(4.0) >= 0.8


def test_sph_reconstruction_is_a_convex_average(sod):
    res = pmbench.solve(sod, "sph", 400, reconstruction="sph")
    assert res.ok and res.reconstructor is not None
    # the Shepard-normalised interpolant is a weighted mean with positive
    # weights of the particles within one support (R h <= 0.01 here): it stays
    # within their range, and it is exact on the undisturbed left state
    x = np.linspace(0.02, 0.98, 193)
    got = res.reconstruct(x)
    for f in ("rho", "u", "p"):
        v = res.fields[f]
        for xi, gi in zip(x, got[f]):
            near = np.abs(res.x - xi) <= 0.02
            assert v[near].min() - 1e-12 <= gi <= v[near].max() + 1e-12
    left = x < 0.15  # well ahead of the start-up pulse that rides on the rarefaction head (x = 0.26)
    ref = res.fields["rho"][res.x < 0.16]
    # (the particles there agree to the h iteration's accuracy, (tol = 1e-5)^2 = 1e-10)
    assert np.ptp(ref) <= 1e-9 and np.max(np.abs(got["rho"][left] - ref.mean())) <= np.ptp(ref) + 1e-12


def test_case_variants_resolve():
    from pmbench.runner import case_parameters

    solver = pmbench.load_registry().solver("sph")
    for name, labels in (("sod", {"no-conductivity", "no-viscosity", "dt-over-limit"}),
                         ("sod-periodic", {"energy-lecture"}), ("euler-entropy-wave", {"quintic", "eta-1.2"})):
        case = pmbench.load_case(name)
        have = {lab for lab, _ in case.settings("sph")}
        assert labels <= have
        for lab in labels:
            case_parameters(case, solver, lab)


@pytest.mark.parametrize("n", [100, 800, 1600])
def test_a_blast_deposit_thinner_than_the_spacing_keeps_its_energy(n):
    """Sedov's deposit [0, 1e-3] holds E0 = 0.0673185: at n = 100 no particle falls in it, at 800 one
    (spacing 1.25e-3), at 1600 one or two: point values would give 0, 1.25 E0, ...; the
    particles carry the exact integral of p/(gamma - 1) (plus the ambient gas's, 1e-10 / 0.4 per unit length)."""
    from pmbench.solver import resolve_parameters
    from pmbench_plugins.sph.simulation import Simulation
    from pmbench_plugins.sph.solver import SPHSolver

    case = pmbench.load_case("sedov-planar")
    sim = Simulation(case, n, resolve_parameters(SPHSolver(), {}))
    exact = 26.9274 * 1e-3 / 0.4 + 1e-10 * (1.0 - 1e-3) / 0.4
    assert sim.tot[2] == pytest.approx(exact, rel=1e-12)
