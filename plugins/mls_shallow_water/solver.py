"""Orchestration of the MLS shallow-water particle method: the time loop in Python,
one numba call per step (:func:`.advance.advance`).

Each step: ``dt = cfl min_j s_j / w_j`` (:func:`.kernels.time_step`: the
Galilean-invariant speed ``c + |du|`` of the particles, or the pair terms'
explicit limit where that is larger), one SSP Runge-Kutta step
(:func:`.kernels.rk_step`), the admissibility check, then the open-end
management (mass form: merges of particles that left into their neighbour
and splits of the grown end cell; lecture form: drops and inflow insertions)
and splits of stretched particles (:mod:`.management`); the loop adds the
totals for the history. A run ends as ``failed`` with the reason and the
time reached on non-finite values, a negative depth or mass, particles out of order
(crossed), a particle through a wall, a time step collapsing below
``DT_COLLAPSE`` of the first one (particles closing in), or fewer than three
wet particles.

History and diagnostics (mass is reported two ways, see the package docstring):

* ``history["mass"]``, ``history["momentum"]``: ``int h dx`` and ``int h u dx``
  over [a, b] of the linear field between the particles (what the harness's
  ``drift_mass`` and ``drift_momentum`` measure; the solver's reconstruction
  is that field with the bores post-processed, which keeps ``int h dx`` and
  changes ``int h u dx`` by O(|[h]| |[u]| gap) per bore); ``inflow_mass``: in the mass form the
  boundary mass flux integrated with the Runge-Kutta weights (exactly what
  the end particles took in), in the lecture form the trapezoidal time
  integral of the end particles' fluxes; ``inflow_momentum``: the
  trapezoidal integral of the end particles' momentum fluxes;
  ``particle_mass``: ``sum m_j``; over a sloping bottom ``source_momentum``:
  the bottom's force ``sum_j S_j`` integrated with the Runge-Kutta weights
  (what the scheme applied, :mod:`.bottom`; the harness judges momentum net
  of it), and ``mass`` is ``sum m_j``, the water the particles carry (the
  linear field's integral, ``drift_mass_integral``, differs from it at each
  shoreline by ``h_N s/2``, half the water of the front cell beyond its
  particle, which the cell reaching its node counts in full, :mod:`.front`);
* ``diagnostics``: ``drift_mass_integral`` (the same as the harness's drift),
  ``drift_mass_particles = (sum m(t) - sum m(0) - inflow) / sum m(0)`` (round-off
  in the mass form; in the lecture form up to the granularity of dropping and
  inserting whole particles), ``drift_momentum_particles`` (``sum m u``
  net of the inflow and the bottom's force, relative to ``sum m (|u| + c)``
  at t = 0), ``mass_inconsistency = sum_j |h_j dx_j - m_j| /
  sum m_j`` (how far the depth has drifted from the depth its mass implies
  over its cell: round-off in the mass form, which defines one by the other),
  ``linear_fit_fraction`` (share of the MLS fits that fell back to a line) and
  ``particles`` (count at the end).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

import pmbench

from . import advance as A
from . import kernels as K
from .bottom import bottom_points, bottom_table
from .front import place_fronts, place_fronts_mass
from .initial import initial_particles, shores_at_start
from .massform import depth_from_mass, mass_cells
from .mls import WEIGHTS
from .reconstruct import dry_aware_linear, dry_aware_surface
from .slopes import FITS, LIMITERS, THREE_POINT

HISTORY_ROWS = 400
DT_COLLAPSE = 1e-6  # a step below this fraction of the first one is a collapse
INTEGRATORS = {"ssp-rk2": K.SSP_RK2, "ssp-rk3": K.SSP_RK3}
DEPTHS = ("mass", "lecture")
MOMENTUMS = ("pairwise", "lecture")
RK_ARGUMENTS = ("a", "b", "left_bc", "right_bc", "g", "nu", "beta", "kappa", "fit", "radius", "kind", "alpha", "ng",
                "limit", "theta", "pairwise", "mass_form", "scheme")  # kernels.rk_step after (x, h, u, m, dt)
FAILURES = {
    1: "non-finite particle values",
    2: "negative depth",
    3: "particles crossed (order lost)",
    4: "a particle went through a wall",
}


class MLSShallowWater(pmbench.Solver):
    """Lagrangian particles for shallow water with moving-least-squares derivatives."""

    name = "mls-shallow-water"
    family = "mls"
    equations = ("shallow_water",)
    warmup_n = 40
    # where it breaks: the bore of the wet dam break against the amount of dissipation
    # (cfl is the less telling axis: the linearised bound is c dt / s = 1 for SSP-RK2
    # with the default dissipation, and up to cfl ~1.2 the runs stay equally accurate)
    stability_defaults = {"case": "dam-break-wet", "param": "viscosity", "values": [0.0, 0.1, 0.25, 0.5, 1.0, 2.0],
                          "n": [100, 200, 400]}
    parameters = {
        "cfl": pmbench.Param(0.8, "time step dt = cfl min s_j / max(c_j + |du_j|, 2 nu (c_j + 2 beta |du_j|), 2 kappa c_j) "
                             "(s_j the smaller gap; |u_j| + c_j at the end particles)"),
        "fit": pmbench.Param("three-point", "MLS fit: three-point = the quadratic through each particle and its two "
                             "neighbours (closed form); radius = over the support radius * spacing", choices=tuple(FITS)),
        "radius": pmbench.Param(1.6, "MLS support radius in units of the local particle spacing (fit = radius)"),
        "weight": pmbench.Param("gaussian", "MLS weight on |x - x0|/r < 1 (matters once the support holds > 3 points, radius >~ 2)",
                                choices=tuple(WEIGHTS)),
        "alpha": pmbench.Param(4.0, "shape of the Gaussian weight exp(-alpha d^2/r^2)"),
        "depth": pmbench.Param("mass", "mass: h_j = m_j / cell length, masses exchanged conservatively; "
                               "lecture: h carried, dh/dt = -h u_x", choices=DEPTHS),
        "momentum": pmbench.Param("pairwise", "pairwise: du_j/dt from interface pressures (conservative); "
                                  "lecture: du/dt = -g h_x", choices=MOMENTUMS),
        "viscosity": pmbench.Param(0.5, "viscous pair pressure nu hbar (-cbar du* + ...) on the limited residual jump; "
                                   "1/2 = Rusanov; 0 = off"),
        "viscosity_quadratic": pmbench.Param(2.0, "quadratic (Monaghan beta/alpha) coefficient of the viscous pressure in compression"),
        "depth_diffusion": pmbench.Param(0.5, "mass (depth) flux kappa cbar dh* on the limited residual jump; 1/2 = Rusanov; 0 = off"),
        "limiter": pmbench.Param("minmod", "limiter of the MLS slopes in the interface reconstruction: minmod(f_x, theta D_l, "
                                 "theta D_r) with minmod: the theta below, mc: theta = 2; none", choices=tuple(LIMITERS)),
        "theta": pmbench.Param(1.5, "theta of the minmod limiter (1 = classical minmod, 2 = monotonized central)"),
        "integrator": pmbench.Param("ssp-rk2", "time integrator (SSP-RK2 needs the dissipation to be stable; SSP-RK3 "
                                    "is stable without it up to cfl ~1.4)", choices=tuple(INTEGRATORS)),
        "grading": pmbench.Param(2.5, "initial spacing far from / at a jump of the data (1 = uniform particles)"),
        "grading_rate": pmbench.Param(0.0125, "growth ds/dd of the graded initial spacing with the distance d from the jump"),
        "split": pmbench.Param(3.0, "split a particle whose cell exceeds split * initial mean spacing; 0 = never"),
        "postprocess": pmbench.Param(True, "show each bore as a jump placed by mass conservation (as conservative-particles' "
                                     "Remark 18); the particles are unchanged"),
    }

    def supports(self, case) -> bool:
        """Shallow water on a bounded domain, over any bottom: a sloping one is
        handled in the free-surface form (:mod:`.bottom`), with shorelines as fronts."""
        return case.equations in self.equations and not case.domain.periodic

    def solve(self, case, n, **params):
        return run(case, int(n), params)


def _collapse_reason(x, h, dt, t) -> str:
    """Why the step collapsed: the closest pair of particles, or two fronts meeting."""
    gaps = np.diff(x)
    i = int(np.argmin(gaps)) if len(gaps) else 0
    if len(gaps) and h[i] <= 0.0 and h[i + 1] <= 0.0:
        return (f"two wet/dry fronts met near x = {x[i]:.4g} at t = {t:.6g} "
                "(merging wet regions is not implemented)")
    gap = float(gaps[i]) if len(gaps) else 0.0
    return f"time step collapsed to {dt:.3g} (particles closing in: gap {gap:.3g} near x = {x[i]:.4g}) at t = {t:.6g}"


def _bc(kind: str) -> int:
    return K.REFLECTIVE if kind == "reflective" else K.OUTFLOW


def step_arguments(case, p: dict) -> dict:
    """The kernels' arguments (by name, :data:`RK_ARGUMENTS`) for a case and the
    solver's parameters (also used by the benchmarks)."""
    a, b = (float(v) for v in case.domain.x)
    radius = float(p["radius"])
    fit = FITS[p["fit"]]
    return {"a": a, "b": b, "left_bc": _bc(case.domain.left), "right_bc": _bc(case.domain.right),
            "g": float(case.parameters["g"]), "nu": float(p["viscosity"]), "beta": float(p["viscosity_quadratic"]),
            "kappa": float(p["depth_diffusion"]), "fit": fit, "radius": radius, "kind": WEIGHTS[p["weight"]],
            "alpha": float(p["alpha"]), "ng": 2 if fit == THREE_POINT else int(math.ceil(radius)) + 1,
            "limit": LIMITERS[p["limiter"]], "theta": float(p["theta"]),
            "pairwise": p["momentum"] == "pairwise", "mass_form": p["depth"] == "mass",
            "scheme": INTEGRATORS[p["integrator"]]}


def start(case, n: int, p: dict):
    """``(x, h, u, m, s0, bottom)`` at t = 0, depths (mass form) and front nodes in
    place, and the bottom's table (:mod:`.bottom`; empty for a flat bottom)."""
    q = step_arguments(case, p)
    flat = case.system.flat(case.parameters)
    x, h, u, m, s0 = initial_particles(case, n, float(p["grading"]), float(p["grading_rate"]),
                                       q["mass_form"] and flat)
    bottom = bottom_table(case, x[m > 0], n)
    if not flat:  # nodes at the shorelines first, then the masses that hold the sampled depths there
        x, h, u, m = shores_at_start(x, h, u, m, bottom, q["g"])
        if q["mass_form"]:
            m = h * mass_cells(x, m, q["a"], q["b"])
            depth_from_mass(x, m, h, q["a"], q["b"])
        K.place_all_fronts(x, h, u, m, q["mass_form"], bottom, q["g"])
    elif q["mass_form"]:
        depth_from_mass(x, m, h, q["a"], q["b"])
        place_fronts_mass(x, h, u, m)
    else:
        place_fronts(x, h, u, m)
    return x, h, u, m, s0, bottom


def run(case, n: int, p: dict) -> pmbench.Result:
    q = step_arguments(case, p)
    a, b, g, mass_form = q["a"], q["b"], q["g"], q["mass_form"]
    t_end = float(case.run.t_end)
    x, h, u, m, s0, bottom = start(case, n, p)
    sloped = bottom.shape[1] > 0
    step_args = (float(p["cfl"]), float(p["split"]) * s0) + tuple(q[k] for k in RK_ARGUMENTS) + (bottom,)
    if np.count_nonzero(m > 0) < 3:
        return pmbench.Result(t=0.0, x=x, fields={"h": h, "u": u}, status="failed",
                              reason="fewer than 3 wet particles at t = 0")
    t, steps, particle_steps = 0.0, 0, 0
    counts = np.zeros(4, dtype=np.int64)  # linear fits, dropped / merged, inserted, split
    inflow_m = inflow_p = source_p = 0.0
    pending = np.zeros(2)  # lecture form: inflow mass not yet inserted at a, b
    rows = []
    mass0, mom0, pm0, pmu0 = K.totals(x, h, u, m, a, b)
    scale_p = float(np.sum(m * (np.abs(u) + np.sqrt(g * h)))) or 1.0
    rows.append((0.0, pm0 if sloped else mass0, mom0, 0.0, 0.0, pm0, 0.0))
    stride = None
    dt_floor = 0.0
    reason = ""
    while t < t_end:
        pmbench.check_time(t)
        count = len(x)
        xn, hn, un, mn, dt, code, step_m, step_p, step_s, step_counts = A.advance(x, h, u, m, t, t_end, dt_floor,
                                                                                  pending, *step_args)
        if stride is None:
            dt_floor = DT_COLLAPSE * dt
            stride = max(1, int(t_end / dt / HISTORY_ROWS)) if dt > 0 else 1
        if code == A.FAILED_COLLAPSE:
            reason = _collapse_reason(x, h, dt, t)
            break
        if code in FAILURES:
            reason = f"{FAILURES[code]} at t = {t + dt:.6g}"
            break
        x, h, u, m = xn, hn, un, mn
        t = t_end if dt == t_end - t else t + dt
        steps += 1
        particle_steps += count
        inflow_m += step_m
        inflow_p += step_p
        source_p += step_s
        counts += step_counts
        if code == A.FAILED_FEW_WET:
            reason = f"fewer than 3 wet particles left at t = {t:.6g}"
            break
        if steps % stride == 0 or t >= t_end:
            mass, mom, pm, _ = K.totals(x, h, u, m, a, b)
            rows.append((t, pm if sloped else mass, mom, inflow_m, inflow_p, pm, source_p))

    events = {"inserted": int(counts[2]), "dropped": int(counts[1]), "split": int(counts[3]),
              "linear_fits": int(counts[0])}
    history = pd.DataFrame(rows, columns=["t", "mass", "momentum", "inflow_mass", "inflow_momentum", "particle_mass",
                                          "source_momentum"])
    if not sloped:  # conserved: no source to account for
        history = history.drop(columns="source_momentum")
    events["particle_steps"] = particle_steps
    fields = {"h": h, "u": u}
    if reason:
        return pmbench.Result(t=t, x=x, fields=fields, status="failed", reason=reason, steps=steps,
                              events=events, history=history, mass=m)
    mass, mom, pm, pmu = K.totals(x, h, u, m, a, b)
    lengths = K.cell_lengths(x, h, a, b)
    cells = mass_cells(x, m, a, b)  # the cells the depths are the masses over
    stages = 2 if q["scheme"] == K.SSP_RK2 else 3
    diagnostics = {
        "drift_mass_integral": (mass - mass0 - inflow_m) / pm0,
        "drift_mass_particles": (pm - pm0 - inflow_m) / pm0,
        "drift_momentum_particles": (pmu - pmu0 - inflow_p - source_p) / scale_p,
        "mass_inconsistency": float(np.sum(np.abs(h * cells - m)) / pm),
        "linear_fit_fraction": events["linear_fits"] / max(1, stages * particle_steps),
        "particles": float(len(x)),
    }
    if sloped:
        bp, bm = np.empty(len(x)), np.empty(max(len(x) - 1, 0))
        bottom_points(bottom, x, bp, bm)
        shown = dry_aware_surface(x, h, u, h + bp, lambda z: case.system.bottom_at(case.parameters, z),
                                  bool(p["postprocess"]))
    else:
        shown = dry_aware_linear(x, h, u, bool(p["postprocess"]))
    return pmbench.Result(t=t, x=x, fields=fields, steps=steps, events=events, history=history,
                          mass=m, volume=lengths, reconstructor=shown, diagnostics=diagnostics)
