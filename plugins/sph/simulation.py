"""One SPH run: the particle arrays, the boundaries and the step loop (plain
Python calling one numba kernel per stage; no Python loop over particles).

Boundaries, per end of the domain:

* ``outflow``: frozen BUFFER particles beyond the end, spaced ``m / rho_b``,
  carrying the boundary state (the initial state at that end) and moving
  with their own velocity. A buffer particle that crosses into the domain
  becomes a real particle (inflow, e.g. Noh's right end, cold gas at
  u = -1), and new buffer particles are spawned at the outer edge of the
  buffer zone so that it stays filled; a real particle that leaves becomes a
  buffer particle frozen in its state at that time (zero-gradient outflow),
  and buffer particles beyond the zone are deleted. The zone is at least
  1.5 times as wide as the supports of the real particles reach past the end.
* ``reflective``: mirror particles (``2 x_w - x``, ``-u``) of the real
  particles near the wall, rebuilt every step.
* ``periodic``: periodic copies of the particles near the other end; the
  accelerations found on a copy go to its twin, so pair forces stay
  antisymmetric across the wrap.

Conservation bookkeeping: ``history`` holds the totals of the real particles
and ``inflow_<total>``: the content of particles that entered minus that of
those that left, plus the time integral (trapezoid over the two half kicks)
of the force and work of buffer and mirror particles on the real ones; so
``drift_<total>`` measures the interior scheme (round-off for mass and
momentum, time-integration error for energy with ``energy = "symmetric"``).

Failures become a ``failed`` result with the time: non-finite state,
non-positive internal energy, the total energy changing by more than half
its scale (a blow-up, e.g. a fixed dt over the stability limit), a time step
collapsing below ``1e-6`` of the first one, a particle crossing a wall or
jumping past a whole buffer zone in one step.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

import pmbench

from . import ghosts as gh
from . import integrate as it
from . import interactions as ia
from . import layout as lay
from .kernels import KERNELS, support
from .reconstruct import SPHReconstructor
from .setup import place

HISTORY_SAMPLES = 200
H_TOL = 1e-5
H_MAXIT = 50
MM_DECAY = 0.1
CD_DECAY = 0.1
DT_COLLAPSE = 1e-6
BLOWUP = 0.5
MAX_GROWTH = 50  # real particles may grow to this many times n through inflow


class SimulationFailed(Exception):
    pass


class Simulation:
    """State and stepping of one run (``case``, ``n``, solver parameters)."""

    def __init__(self, case, n: int, params: dict):
        self.case = case
        self.n = int(n)
        self.gamma = float(case.parameters["gamma"])
        self.kid = KERNELS[params["kernel"]]
        self.R = float(support(self.kid))
        self.eta = float(params["eta"])
        self.adaptive = params["smoothing"] == "adaptive"
        self.alpha = float(params["alpha"])
        self.beta = float(params["beta"])
        self.alpha_u = float(params["conductivity"])
        self.energy_form = ia.SYMMETRIC if params["energy"] == "symmetric" else ia.LECTURE
        self.switch = params["viscosity_switch"]
        self.alpha_min = min(float(params["alpha_min"]), self.alpha) if self.switch != "none" else self.alpha
        self.cfl = float(params["cfl"])
        self.dt_fixed = float(params["dt"])
        a, b = case.domain.x
        self.a, self.b = a, b
        kinds = {"outflow": gh.OPEN, "reflective": gh.WALL, "periodic": gh.PERIODIC}
        self.left_kind = kinds[case.domain.left]
        self.right_kind = kinds[case.domain.right]
        self.t = 0.0
        self.steps = 0
        self.events = {"particle_steps": 0, "inflow_particles": 0, "outflow_particles": 0,
                       "buffer_spawned": 0, "buffer_deleted": 0, "resorts": 0, "full_sorts": 0,
                       "relayouts": 0, "h_unconverged": 0}
        self.boundary = np.zeros(2)      # force, work rate of buffers/mirrors on the fluid
        self.inflow = np.zeros(3)        # cumulative mass, momentum, energy brought in
        self.tot = np.zeros(4)
        self.dt_min = math.inf
        self.dt_max = 0.0
        self._init_particles()

    # --- set-up ----------------------------------------------------------------
    def _init_particles(self):
        pl = place(self.case, self.n, self.eta, self.R)
        self.mass = pl.mass
        npart = len(pl.x)
        F, I = lay.empty(npart)
        F[lay.X] = pl.x
        F[lay.M] = pl.mass
        rho0 = pl.fields["rho"]
        F[lay.V] = pl.fields["u"]
        F[lay.E] = pl.fields["p"] / ((self.gamma - 1.0) * rho0)
        if pl.extra_energy is not None:
            F[lay.E] += pl.extra_energy / pl.mass  # pieces too thin for a particle (a blast's deposit)
        F[lay.HFIX] = self.eta * pl.mass / rho0
        F[lay.H] = F[lay.HFIX]
        F[lay.RHO] = rho0
        F[lay.OMEGA] = 1.0
        F[lay.ALPHA] = self.alpha
        I[lay.KIND] = np.where(pl.buffer, lay.BUFFER, lay.REAL)
        # the end states as the SPH sum of their own uniform lattice sees them
        self.ends = {}
        for end, st in pl.ends.items():
            rho_s, h_s, om_s = self._lattice_density(st.rho)
            e = st.p / ((self.gamma - 1.0) * st.rho)
            self.ends[end] = dict(rho=rho_s, h=h_s, omega=om_s, u=st.u, e=e, spacing=st.spacing,
                                  hfix=self.eta * pl.mass / st.rho,
                                  zone=2.0 * self.R * max(h_s, self.eta * st.spacing))
            sel = pl.buffer & ((pl.x < self.a) if end == "left" else (pl.x >= self.b))
            F[lay.RHO, sel] = rho_s
            F[lay.H, sel] = h_s
            F[lay.OMEGA, sel] = om_s
            F[lay.V, sel] = st.u
            F[lay.E, sel] = e
        F[lay.VP] = F[lay.V]
        F[lay.EP] = F[lay.E]
        it.buffer_pressure(F, I, self.gamma)
        self.gl, self.gr, self.np = 0, 0, npart
        self.F, self.I = F, I
        self._ghosts(force_layout=True)
        self._density_and_forces(predicted=False)
        if self.case.initial.kind == "expression":
            # smooth data: thermal energy from the SPH density, so the initial pressure is exact
            real = self.I[lay.KIND] == lay.REAL
            p0 = self.case.initial.evaluate(self.F[lay.X, real], self.case.domain)["p"]
            self.F[lay.E, real] = p0 / ((self.gamma - 1.0) * self.F[lay.RHO, real])
            self._density_and_forces(predicted=False)
        it.totals(self.F, self.I, self.tot)
        self.e_scale = abs(self.tot[2])
        self.history = [(0.0, *self.tot[:3], *self.inflow)]
        self.dt0 = None
        self.dt_limit = None

    def _lattice_density(self, rho):
        """(rho, h, Omega) of the middle particle of a uniform lattice of spacing m/rho."""
        k = int(np.ceil(3 * self.R * self.eta)) + 4
        x = (np.arange(-k, k + 1)) * (self.mass / rho)
        F, I = lay.empty(x.size)
        F[lay.X] = x
        F[lay.M] = self.mass
        F[lay.HFIX] = self.eta * self.mass / rho
        F[lay.H] = F[lay.HFIX]
        I[lay.KIND] = lay.BUFFER
        I[lay.KIND, k] = lay.REAL
        ia.density(F, I, self.kid, self.adaptive, self.eta, 1e-7, 100, self.gamma)
        return float(F[lay.RHO, k]), float(F[lay.H, k]), float(F[lay.OMEGA, k])

    # --- layout, ghosts and boundaries -------------------------------------------
    def _particles(self):
        return self.gl, self.gl + self.np

    def _relayout(self, Fp, Ip, nl, nr):
        n = nl + Fp.shape[1] + nr
        F, I = lay.empty(n)
        F[:, nl:nl + Fp.shape[1]] = Fp
        I[:, nl:nl + Fp.shape[1]] = Ip
        self.F, self.I = F, I
        self.gl, self.gr, self.np = nl, nr, Fp.shape[1]
        self.events["relayouts"] += 1

    def _ghosts(self, force_layout=False, Fp=None, Ip=None):
        """Place the ghost layers; re-lay the arrays out when their sizes change
        (or when new particle arrays ``Fp, Ip`` replace the particles)."""
        if Fp is None:
            lo, hi = self._particles()
            nl, nr = gh.ghost_counts(self.F, lo, hi, self.a, self.b, self.left_kind, self.right_kind, self.R)
            changed = force_layout or nl != self.gl or nr != self.gr
            if changed and nl >= 0:
                Fp, Ip = self.F[:, lo:hi].copy(), self.I[:, lo:hi].copy()
        else:
            nl, nr = gh.ghost_counts(Fp, 0, Fp.shape[1], self.a, self.b, self.left_kind, self.right_kind, self.R)
            changed = True
        if nl < 0:
            raise SimulationFailed(f"the kernel support exceeds half the periodic box at t = {self.t:.6g}")
        if changed:
            self._relayout(Fp, Ip, nl, nr)
        gh.place_ghosts(self.F, self.I, self.gl, self.np, self.gr, self.a, self.b, self.left_kind, self.right_kind)

    def _sort(self):
        lo, hi = self._particles()
        xs = self.F[lay.X, lo:hi]
        if it.is_sorted(xs):
            return
        perm, ok = it.insertion_order(xs, 8 * (hi - lo) + 64)
        if not ok:
            perm = np.argsort(xs, kind="stable")
            self.events["full_sorts"] += 1
        self.F[:, lo:hi] = self.F[:, lo:hi][:, perm]
        self.I[:, lo:hi] = self.I[:, lo:hi][:, perm]
        self.events["resorts"] += 1

    def _open_ends(self):
        """Conversions at the open ends, then spawn/delete buffer particles; returns
        new particle arrays if their number changed (else None)."""
        lo, hi = self._particles()
        F, I = self.F, self.I
        left = self.left_kind == gh.OPEN
        right = self.right_kind == gh.OPEN
        zl = self.ends["left"]["zone"] if left else 0.0
        zr = self.ends["right"]["zone"] if right else 0.0
        content = np.zeros(3)
        entered, gone, escaped = it.convert_at_ends(F, I, lo, hi, self.a, self.b, left, right, zl, zr, content)
        if escaped:
            raise SimulationFailed(f"{escaped} particle(s) jumped past the whole buffer zone in one step at t = {self.t:.6g}")
        self.inflow += content
        self.events["inflow_particles"] += int(entered)
        self.events["outflow_particles"] += int(gone)
        new_left = new_right = None
        del_left = del_right = 0
        xs = F[lay.X, lo:hi]
        for end, on in (("left", left), ("right", right)):
            if not on:
                continue
            st = self.ends[end]
            xe = self.a if end == "left" else self.b
            reach = gh.real_reach(F, I, lo, hi, xe, self.R, end == "left")
            st["zone"] = max(st["zone"], 1.5 * reach + st["spacing"])
            zone, dx = st["zone"], st["spacing"]
            if zone > self.b - self.a:
                raise SimulationFailed(f"the kernels at the {end} end reach farther than the domain is long "
                                       f"(h = {reach / self.R:.3g}) at t = {self.t:.6g}")
            if end == "left":
                outer = self.a - zone
                del_left = int(np.searchsorted(xs, outer - dx, side="left"))
                first = xs[del_left] if del_left < len(xs) else self.a
                k = int(np.floor((first - outer) / dx))
                if k > 0:
                    new_left = (first - dx * np.arange(k, 0, -1), st)
            else:
                outer = self.b + zone
                del_right = len(xs) - int(np.searchsorted(xs, outer + dx, side="right"))
                last = xs[len(xs) - del_right - 1] if del_right < len(xs) else self.b
                k = int(np.floor((outer - last) / dx))
                if k > 0:
                    new_right = (last + dx * np.arange(1, k + 1), st)
        if new_left is None and new_right is None and del_left == 0 and del_right == 0:
            return None
        keep = slice(lo + del_left, hi - del_right)
        for d, sl in ((del_left, slice(lo, lo + del_left)), (del_right, slice(hi - del_right, hi))):
            if d and np.any(I[lay.KIND, sl] == lay.REAL):
                raise SimulationFailed(f"real particles left the buffer zone at t = {self.t:.6g}")
        self.events["buffer_deleted"] += del_left + del_right
        parts_F = [F[:, keep]]
        parts_I = [I[:, keep]]
        for where, new in (("left", new_left), ("right", new_right)):
            if new is None:
                continue
            xb, st = new
            Fb, Ib = self._buffer_block(xb, st)
            self.events["buffer_spawned"] += len(xb)
            if where == "left":
                parts_F.insert(0, Fb)
                parts_I.insert(0, Ib)
            else:
                parts_F.append(Fb)
                parts_I.append(Ib)
        return np.concatenate(parts_F, axis=1), np.concatenate(parts_I, axis=1)

    def _buffer_block(self, xb, st):
        F, I = lay.empty(len(xb))
        I[lay.KIND] = lay.BUFFER
        F[lay.X] = xb
        F[lay.M] = self.mass
        F[lay.V] = F[lay.VP] = st["u"]
        F[lay.E] = F[lay.EP] = st["e"]
        F[lay.RHO] = st["rho"]
        F[lay.H] = st["h"]
        F[lay.HFIX] = st["hfix"]
        F[lay.OMEGA] = st["omega"]
        F[lay.ALPHA] = self.alpha
        it.buffer_pressure(F, I, self.gamma)
        return F, I

    # --- physics -----------------------------------------------------------------
    def _density_and_forces(self, predicted=True):
        F, I = self.F, self.I
        if not predicted:
            it.equation_of_state(F, I, self.gamma, False)  # EP = E, VP = V
        unconv = ia.density(F, I, self.kid, self.adaptive, self.eta, H_TOL, H_MAXIT, self.gamma)
        self.events["h_unconverged"] += int(unconv)
        gh.copy_ghost_states(F, I)
        ia.forces(F, I, self.kid, self.alpha, self.beta, self.alpha_u, self.energy_form, self.boundary)

    def _switch(self, dt):
        if self.switch == "morris-monaghan":
            it.morris_monaghan(self.F, self.I, self.alpha_min, self.alpha, MM_DECAY)
        elif self.switch == "cullen-dehnen":
            it.cullen_dehnen(self.F, self.I, dt, self.alpha_min, self.alpha, CD_DECAY)

    def next_dt(self, t_end):
        if self.dt_fixed > 0:
            dt = self.dt_fixed
        else:
            if self.dt_limit is None:
                self.dt_limit = it.time_step(self.F, self.I, self.beta, self.alpha)
            dt = self.cfl * self.dt_limit
            if self.dt0 is None:
                self.dt0 = dt
            if not (dt >= DT_COLLAPSE * self.dt0):
                raise SimulationFailed(f"time step collapsed to {dt:.3g} (first step {self.dt0:.3g}) at t = {self.t:.6g}")
        if self.t + dt > t_end or t_end - (self.t + dt) < 1e-12 * max(1.0, t_end):
            dt = t_end - self.t
        return dt

    def step(self, dt):
        """One kick-drift-kick step of length dt (raises SimulationFailed)."""
        F, I = self.F, self.I
        st, k = it.kick_drift(F, I, dt, self.adaptive, self.alpha_min, self.alpha)
        self.t += dt
        self._check(st, k, self.t)
        self.inflow[1:] += 0.5 * dt * self.boundary
        if self.left_kind == gh.PERIODIC:
            it.wrap_periodic(F, I, self.a, self.b)
        self._sort()
        lo, hi = self._particles()
        if self.left_kind == gh.WALL and F[lay.X, lo] < self.a:
            raise SimulationFailed(f"a particle crossed the wall at x = {self.a:g} at t = {self.t:.6g}")
        if self.right_kind == gh.WALL and F[lay.X, hi - 1] > self.b:
            raise SimulationFailed(f"a particle crossed the wall at x = {self.b:g} at t = {self.t:.6g}")
        new = None
        if gh.OPEN in (self.left_kind, self.right_kind):
            new = self._open_ends()
        if new is not None:
            self._ghosts(Fp=new[0], Ip=new[1])
        else:
            self._ghosts()
        self._density_and_forces(predicted=True)
        self._switch(dt)
        st, k, self.dt_limit = it.kick_finish(self.F, self.I, dt, self.alpha_min, self.alpha, self.beta, self.tot)
        self._check(st, k, self.t)
        self.inflow[1:] += 0.5 * dt * self.boundary
        nreal = int(self.tot[3])
        if nreal == 0:
            raise SimulationFailed(f"no particle is left in the domain at t = {self.t:.6g}")
        if nreal > MAX_GROWTH * self.n:
            raise SimulationFailed(f"{nreal} particles after inflow (more than {MAX_GROWTH} n) at t = {self.t:.6g}")
        self.steps += 1
        self.events["particle_steps"] += nreal
        self.dt_min = min(self.dt_min, dt)
        self.dt_max = max(self.dt_max, dt)
        drift = self.tot[2] - self.history[0][3] - self.inflow[2]
        scale = max(self.e_scale, abs(self.history[0][3] + self.inflow[2]))
        if not abs(drift) <= BLOWUP * scale:
            raise SimulationFailed(f"total energy changed by {drift / scale:+.3g} of its scale (blow-up) at t = {self.t:.6g}")

    def _check(self, status, k, t):
        if status == it.OK:
            return
        x = self.F[lay.X, k]
        if status == it.NONFINITE:
            raise SimulationFailed(f"non-finite state near x = {x:.4g} at t = {t:.6g}")
        raise SimulationFailed(f"non-positive internal energy near x = {x:.4g} at t = {t:.6g}")

    # --- the run -------------------------------------------------------------------
    def run(self, t_end):
        """Step to t_end; returns the reason of a failure ('' when it got there)."""
        every = t_end / HISTORY_SAMPLES
        next_sample = every
        try:
            while self.t < t_end * (1 - 1e-14):
                pmbench.check_time(self.t)
                dt = self.next_dt(t_end)
                self.step(dt)
                if self.t >= next_sample or self.t >= t_end * (1 - 1e-14):
                    self.history.append((self.t, *self.tot[:3], *self.inflow))
                    next_sample = (math.floor(self.t / every) + 1) * every
        except SimulationFailed as exc:
            self.history.append((self.t, *self.tot[:3], *self.inflow))
            return str(exc)
        return ""

    # --- output ----------------------------------------------------------------------
    def history_frame(self):
        cols = ["t", "mass", "momentum", "energy", "inflow_mass", "inflow_momentum", "inflow_energy"]
        return pd.DataFrame(self.history, columns=cols).drop_duplicates(subset="t", keep="last")

    def final_state(self):
        """Real particles (x, rho, u, p, mass, h) with p from the final e."""
        it.equation_of_state(self.F, self.I, self.gamma, False)
        gh.copy_ghost_states(self.F, self.I)
        real = self.I[lay.KIND] == lay.REAL
        F = self.F
        return dict(x=F[lay.X, real].copy(), rho=F[lay.RHO, real].copy(), u=F[lay.V, real].copy(),
                    p=F[lay.PRES, real].copy(), mass=F[lay.M, real].copy(), h=F[lay.H, real].copy())

    def reconstructor(self):
        F = self.F
        return SPHReconstructor(self.kid, F[lay.X].copy(), F[lay.H].copy(), F[lay.M].copy(), F[lay.RHO].copy(),
                                F[lay.V].copy(), F[lay.PRES].copy(), self.case.domain)
