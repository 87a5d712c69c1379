"""The solver ``conservative-particles``: orchestration in Python, one kernel
call per few history samples (:func:`state.run_samples`: every event up to
each sample time, then the area, inflow and particle count there).

``steps`` counts the events processed: each is one exact time step (to the
next collision or insertion) that touches O(1) particles, so
``events["particle_steps"] = steps`` and the harness's particle-steps per
second are events per second."""

from __future__ import annotations

import numpy as np
import pandas as pd

import pmbench

from . import layout
from .initial import initial_particles
from .reconstruct import SHOCK_PARTICLES, Reconstruction
from .schedule import schedule_all
from .state import build_state, domain_area, extract, grow, run_samples

SAMPLES_PER_CALL = 16

FAIL_TEXT = {
    layout.FAIL_ORDER: "particles out of order after a merge",
    layout.FAIL_FEW: "too few particles left to merge",
    layout.FAIL_SPECIAL: "no feasible merge stencil",
    layout.FAIL_SHOCK: "the position of a tracked shock could not be solved",
    layout.FAIL_NAN: "a merge gave a non-finite value",
}


class ConservativeParticles(pmbench.Solver):
    """Farjoun & Seibold (2009): characteristic particles, exact collisions in
    time order, merges (or tracked shocks) and insertions that conserve area."""

    name = "conservative-particles"
    family = "conservative-particles"
    equations = ("scalar",)
    warmup_n = 32
    # no CFL limit (time advances exactly from event to event): the map sweeps the
    # insertion threshold instead, which sets the resolution kept in fans
    stability_defaults = {"case": "burgers-sine-nwave", "param": "d_max", "values": [0.75, 1.0, 4.0 / 3.0, 2.0, 4.0],
                          "n": [100, 200, 400]}
    parameters = {
        "shocks": pmbench.Param(
            "merge", "merge: colliding particles become one shock particle (eq. 16); "
            "track: a shock pair at the Rankine-Hugoniot position absorbs characteristics",
            choices=("merge", "track")),
        "postprocess": pmbench.Param(True, "show each shock particle as a discontinuity placed by area conservation (Remark 18)"),
        "d_max": pmbench.Param(4.0 / 3.0, "insert a particle into a gap wider than d_max times the initial spacing"),
        "history_samples": pmbench.Param(200, "times at which the total area is recorded (fewer above 10^5 particles)"),
    }

    def supports(self, case) -> bool:
        return case.equations == "scalar" and case.domain.left in ("periodic", "outflow") and case.domain.right in ("periodic", "outflow")

    def solve(self, case, n, shocks="merge", postprocess=True, d_max=4.0 / 3.0, history_samples=200):
        if not d_max > 0:
            return pmbench.Result(t=0.0, x=np.empty(0), fields={}, status="failed",
                                  reason=f"d_max must be positive, got {d_max:g} at t = 0")
        flux = case.flux
        dom = case.domain
        a, b = dom.x
        t_end = float(case.run.t_end)
        periodic = dom.periodic
        track = shocks == "track"
        infl = _inflections(case, flux)
        x, u, kinds, h = initial_particles(case, n, infl)
        st = build_state(x, u, kinds, flux, periodic)
        prm = layout.make_params(flux_kind=flux.kind, flux_a=flux.a, periodic=periodic, length=b - a, a=a, b=b,
                                 d_max=d_max * h, track=track, t_end=t_end)
        schedule_all(st, prm, 0.0)
        meta, fmeta = st[layout.ST_META], st[layout.ST_FMETA]  # kept by grow()
        samples = int(max(10, min(int(history_samples), 2 * 10**7 // max(len(x), 1))))
        times = np.linspace(0.0, t_end, samples + 1)
        mass = np.empty(samples + 1)
        inflow = np.zeros(samples + 1)
        count = np.empty(samples + 1, dtype=np.int64)
        mass[0] = domain_area(st, prm, 0.0)
        count[0] = meta[layout.M_COUNT]
        k = 1
        while k <= samples:
            # a few samples per kernel call; the run's time limit is checked between calls
            code, k = run_samples(st, prm, infl, times, k, min(k + SAMPLES_PER_CALL, samples + 1), h, mass, inflow, count)
            if code == layout.RUN_SPACE:
                st = grow(st)
                continue
            if code == layout.RUN_FAIL:
                tf = float(fmeta[layout.FM_FAILT])
                reason = FAIL_TEXT.get(int(meta[layout.M_FAIL]), "failure")
                return pmbench.Result(t=tf, x=np.empty(0), fields={}, status="failed",
                                      reason=f"{reason} at t = {tf:.6g}", steps=int(meta[layout.M_EVENTS]),
                                      events=_events(st))
            pmbench.check_time(float(times[k - 1]))
        max_count = int(count.max())
        kinds_o, pos, ul, ur, gaps = extract(st, prm, t_end)
        rec = Reconstruction(flux, dom, kinds_o, pos, ul, ur, gaps, bool(postprocess) and not track, inflections=infl)
        is_shock = kinds_o == layout.SHOCK
        xs = np.concatenate([pos, pos[is_shock]])
        us = np.concatenate([ul, ur[is_shock]])
        order = np.argsort(xs, kind="stable")
        xs, us = xs[order], us[order]
        if periodic:
            xs = dom.wrap(xs)
        history = pd.DataFrame({"t": times, "mass": mass, "inflow_mass": inflow, "particles": count})
        ev = _events(st)
        steps = int(meta[layout.M_EVENTS])
        ev["particle_steps"] = steps
        diag = {
            "particles_final": float(len(pos)),
            "particles_max": float(max_count),
            "shock_particles": float(np.isin(kinds_o, SHOCK_PARTICLES).sum() + is_shock.sum()),
            "tvd_violations": float(meta[layout.M_TVD_VIOL]),
            "entropy_violations": float(meta[layout.M_ENTROPY_VIOL]),
            "max_cluster": float(meta[layout.M_MAXCLUSTER]),
        }
        return pmbench.Result(t=t_end, x=xs, fields={"u": us}, steps=steps, events=ev, history=history,
                              reconstructor=rec, diagnostics=diag)


def _inflections(case, flux) -> np.ndarray:
    """Inflection values of the flux over the range of the data (Sec. 6)."""
    if flux.shape != "nonconvex":
        return np.empty(0)
    lo, hi = flux.u_range if flux.u_range is not None else (-1e3, 1e3)
    return np.ascontiguousarray(flux.inflection_points(lo, hi), dtype=np.float64)


def _events(st) -> dict:
    m = st[layout.ST_META]
    return {
        "merges": int(m[layout.M_MERGES]),
        "insertions": int(m[layout.M_INSERTS]),
        "cluster_merges": int(m[layout.M_CLUSTER]),
        "special_merges": int(m[layout.M_SPECIAL]),
        "shocks_created": int(m[layout.M_SHOCKS]),
        "absorptions": int(m[layout.M_ABSORB]),
        "shock_merges": int(m[layout.M_SHOCKMERGE]),
        "dropped": int(m[layout.M_DROPPED]),
        "inflow_insertions": int(m[layout.M_INFLOW_INS]),
        "rechecks": int(m[layout.M_RECHECK]),
        "boundary_merges": int(m[layout.M_BOUNDARY_MERGES]),
    }
