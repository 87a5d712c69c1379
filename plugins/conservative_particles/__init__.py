"""Solver family 2: the exactly conservative particle method of Farjoun &
Seibold, J. Comput. Phys. 228 (2009) 5298-5315 (``conservative-particles``).

Modules: :mod:`.layout` (the state the kernels share: named rows, slots and
codes), :mod:`.area` (what the method needs of the flux: the area function
(14), the inverse of f'), :mod:`.heap` (the event queue), :mod:`.chain` (the
linked list and its bookkeeping), :mod:`.schedule` (the next event of a pair),
:mod:`.merge` and :mod:`.insert` (the two events of choice B), :mod:`.shocks`
and :mod:`.track_events` (tracked shocks, choice A), :mod:`.boundaries` (open
ends), :mod:`.events` (the event loop), :mod:`.state` (the arrays, totals,
extraction), :mod:`.initial` (initial particles), :mod:`.reconstruct` (the
interpolant and the post-processing), :mod:`.solver` (orchestration).
"""

import pmbench

from .solver import ConservativeParticles


@pmbench.hookimpl
def pmbench_register_solvers(register):
    register(ConservativeParticles())
