"""The ``sph`` solver: smoothed particle hydrodynamics for the 1D Euler equations.

Equations per particle k (mass m_k, fixed; see :mod:`.interactions` for the
full sums): density by summation ``rho_k = sum_j m_j W(x_k - x_j, h_k)``,
``du_k/dt = -sum_j m_j (p_k/rho_k^2 + p_j/rho_j^2 + Pi_kj) dW_kj`` (with the
grad-h factors when h is adaptive), thermal energy e_k in the ``symmetric``
or ``lecture`` form, ``p = (gamma - 1) rho e``, ``dx_k/dt = u_k``.
Kick-drift-kick leapfrog with the Courant and force time-step limits
(:mod:`.integrate`); boundaries by buffer, mirror or periodic particles
(:mod:`.simulation`); equal-mass initial particles (:mod:`.setup`).

Smoothing: ``adaptive`` (default) solves ``h_k = eta m_k / rho_k`` with the
density and adds the grad-h factors Omega; ``fixed`` keeps each particle's
initial ``h_k = eta m_k / rho_0(x_k)`` (Omega = 1): simple, but a particle
cannot see its density fall below ``W(0, h_k) m_k = (sigma / eta) rho_0``
(2/3 rho_0 for the cubic at eta = 1), so strong rarefactions come out wrong
(Sod's expands the left gas 2.3-fold).

``eta = 1`` by default: the cubic (M4) is the cubic B-spline, and at h equal
to the spacing its lattice sum is exactly one (partition of unity), so a
uniform state has its exact summation density. At the common eta = 1.2 the sum
is ``1 + 2 sum_k sinc(pi k eta)^4 = 1.0018`` on every uniform lattice
(:mod:`.kernels`), and adaptive h keeps every particle at that eta, so every
smooth region of Sod carries +0.18% of its density: an L1 floor of about
0.18% of the mass away from the jumps (8e-4), two thirds of the whole error at
10^4 particles, which held the observed order from 800 to 10^4 to 0.36
(L1 3.0e-3 -> 1.2e-3). At eta = 1: 2.1e-3 -> 2.6e-4, order 0.82 (the quintic
M6 is also a B-spline: exact at eta = 1 too). Conductivity defaults to
alpha_u = 1.5 (Price 2008 uses 1): the Sod contact blip at 800 particles is
1.2% (1.5% at alpha_u = 1, 9% without conductivity); its signal velocity
``sqrt(|p_k - p_j| / rho)`` vanishes once the contact is in pressure balance,
where ``|u_k - u_j|`` would leave a blip of 6% that does not shrink with n.
The viscosity switches (off by default) change neither the Sod error (within
6%) nor its order: Monaghan's Pi acts only on approaching pairs, so it is off in
the rarefaction already; they halve the number of steps, as the Courant limit
counts ``1.2 alpha c`` and alpha decays to alpha_min away from shocks.

The result holds the real particles (those inside the domain) with their
``rho`` (summation density), ``u`` and ``p``, ``mass`` per particle, and a
``reconstructor``: linear interpolation between particles by default
(``reconstruction = "linear"``, the harness's own), or the Shepard-normalised
SPH interpolant of :mod:`.reconstruct` (``reconstruction = "sph"``).
"""

from __future__ import annotations

import numpy as np

import pmbench

from .kernels import KERNELS
from .simulation import Simulation, SimulationFailed


class SPHSolver(pmbench.Solver):
    name = "sph"
    family = "sph"
    equations = ("euler",)
    warmup_n = 32
    # the default stability map of `pmbench run --all`: stable to cfl ~ 1.5, blown up at 2.4
    stability_defaults = {"case": "sod", "param": "cfl", "values": [0.15, 0.3, 0.6, 1.2, 2.4], "n": [100, 200, 400]}
    parameters = {
        "kernel": pmbench.Param("cubic", "smoothing kernel: M4 cubic spline, M6 quintic spline or Wendland C2", choices=tuple(KERNELS)),
        "smoothing": pmbench.Param("adaptive", "h = eta m/rho iterated with the density (grad-h terms), or fixed per particle at its initial eta m/rho0", choices=("adaptive", "fixed")),
        "eta": pmbench.Param(1.0, "smoothing length in particle spacings, h = eta m/rho"),
        "energy": pmbench.Param("symmetric", "thermal-energy equation: 'symmetric' pairs with the momentum equation (conserves total energy), 'lecture' as the lecture writes it", choices=("symmetric", "lecture")),
        "alpha": pmbench.Param(1.0, "Monaghan artificial viscosity alpha (the maximum with a switch)"),
        "beta": pmbench.Param(2.0, "Monaghan artificial viscosity beta"),
        "viscosity_switch": pmbench.Param("none", "time-dependent alpha per particle", choices=("none", "morris-monaghan", "cullen-dehnen")),
        "alpha_min": pmbench.Param(0.1, "the floor of alpha with a viscosity switch"),
        "conductivity": pmbench.Param(1.5, "Price (2008) artificial conductivity alpha_u (0 turns it off)"),
        "cfl": pmbench.Param(0.3, "Courant factor of the adaptive time step"),
        "dt": pmbench.Param(0.0, "fixed time step (0: adaptive from cfl)"),
        "reconstruction": pmbench.Param("linear", "field between particles: linear interpolation, or the SPH interpolant", choices=("linear", "sph")),
    }

    def solve(self, case, n: int, **params) -> pmbench.Result:
        t_end = case.run.t_end
        try:
            sim = Simulation(case, n, params)
        except SimulationFailed as exc:
            return pmbench.Result(t=0.0, x=np.empty(0), fields={}, status="failed", reason=str(exc))
        reason = sim.run(t_end)
        events = {k: int(v) for k, v in sim.events.items()}
        diagnostics = {"particles_final": float(sim.tot[3])}
        if sim.steps:
            diagnostics.update(dt_min=sim.dt_min, dt_max=sim.dt_max)
        if reason:
            return pmbench.Result(t=sim.t, x=np.empty(0), fields={}, status="failed", reason=reason, steps=sim.steps,
                                  events=events, history=sim.history_frame(), diagnostics=diagnostics)
        fin = sim.final_state()
        order = np.argsort(fin["x"], kind="stable")
        res = pmbench.Result(
            t=t_end,
            x=fin["x"][order],
            fields={"rho": fin["rho"][order], "u": fin["u"][order], "p": fin["p"][order]},
            steps=sim.steps,
            events=events,
            history=sim.history_frame(),
            mass=fin["mass"][order],
            diagnostics=diagnostics,
        )
        if params["reconstruction"] == "sph":
            res.reconstructor = sim.reconstructor()
        return res
