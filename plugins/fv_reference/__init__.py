"""Solver family plugin ``fv_reference``: the classical finite-volume baseline.

``fv-reference`` is a second-order Godunov-type scheme (MUSCL-Hancock with
primitive-variable reconstruction and a choice of limiter) for all four
systems: the exact Godunov flux for scalar laws (any flux), HLLC for Euler,
the exact Godunov flux (or HLL) with dry beds for shallow water, over a
sloping bottom well balanced and depth-preserving by the hydrostatic
reconstruction (:mod:`.kernels_bathymetry`), upwind for the continuity
equation; outflow, periodic and reflective ends; exact initial cell
averages. One step driver serves the four systems (:mod:`.stepper`).
"""

import pmbench

from .solver import FVReference


@pmbench.hookimpl
def pmbench_register_solvers(register):
    register(FVReference())
