"""The state of the event-driven particle method as the numba kernels see it,
and the names of its blocks, rows, slots and codes.

The state ``st`` is a tuple of five arrays: the elements as a structure of
arrays in a few blocks (a numba call that passes the state costs per array,
so few arrays keep the calls cheap); a row is one field, a column one element
slot:

* ``st[ST_F]`` float64 ``(F_ROWS, capacity)``: ``F_X``, ``F_U``, ``F_S`` -- a
  characteristic particle moves on ``x(t) = X + S t`` with ``S = f'(U)``; a
  tracked shock is at ``X`` at time ``F_TS``, ``U`` the mean of its two states
  and ``S`` its Rankine-Hugoniot speed then; ``F_PHI`` and ``F_T0`` are the
  area constant Phi0 of a shock and the time t0 it holds at;
* ``st[ST_I]`` int64 ``(I_ROWS, capacity)``: ``I_KIND`` (element kind, ``DEAD``
  for a free slot), ``I_PREV`` / ``I_NEXT`` (the doubly linked list, -1 beyond
  an open end), ``I_VER`` (version: a heap entry is valid while it is
  unchanged), ``I_QL`` / ``I_QR`` (a shock's virtual particles), ``I_FREE``
  (the stack of free slots, ``meta[M_FREE]`` deep);
* ``st[ST_HEAP]`` float64 ``(2 capacity, 4)``: the event heap (:mod:`.heap`);
* ``st[ST_META]`` int64 ``(M_SIZE,)``: list ends and count, heap size, slots used,
  event counters, the failure code;
* ``st[ST_FMETA]`` float64 ``(FM_SIZE,)``: the time, the inflow through open ends
  (a Kahan sum and its compensation), the time up to which the boundary flux
  is integrated, the failure time.

The run's constants are the tuple ``prm`` (:func:`make_params`, slots
``P_*``).

Plain tuples, not named ones: with the state as a NamedTuple the event loop
ran ~8 % slower (CPU time, burgers-sine-nwave at 10^5 particles), and numba's
cache pickles a NamedTuple's class into its index, so after a rename of the
class every stale cache entry fails to load (``AttributeError``) instead of
being recompiled.
"""

from __future__ import annotations

import numpy as np

# blocks of the state tuple st
ST_F, ST_I, ST_HEAP, ST_META, ST_FMETA = range(5)

# rows of st[ST_F]
F_X, F_U, F_S, F_PHI, F_T0, F_TS = range(6)
F_ROWS = 6
# rows of st[ST_I]
I_KIND, I_PREV, I_NEXT, I_VER, I_QL, I_QR, I_FREE = range(7)
I_ROWS = 7

# slots of the run's constants prm
P_FLUX_KIND, P_FLUX_A, P_PERIODIC, P_LENGTH, P_A, P_B, P_D_MAX, P_TRACK, P_T_END = range(9)


def make_params(*, flux_kind: int, flux_a: float, periodic: bool, length: float, a: float, b: float, d_max: float,
                track: bool, t_end: float) -> tuple:
    """The tuple prm: the flux's code (:mod:`pmbench.models.fluxes`) and
    parameter, whether the domain [a, b] of that length is periodic, the gap
    that gets a particle inserted, tracked shocks (choice A) or merges
    (choice B), the final time."""
    return (int(flux_kind), float(flux_a), bool(periodic), float(length), float(a), float(b), float(d_max),
            bool(track), float(t_end))


# element kinds (st[ST_I][I_KIND])
DEAD = -1
CHAR = 0
MERGED = 1
INFL = 2
SHOCK = 3
VIRTUAL = 4
INFL_SHOCK = 5

# event types
EV_COLLIDE = 1
EV_INSERT = 2
EV_MEET = 3
EV_RECHECK = 4

# st[ST_META]
M_HEAD = 0
M_TAIL = 1
M_COUNT = 2
M_HSIZE = 3  # entries in the heap
M_FREE = 4
M_USED = 5
M_EVENTS = 6
M_MERGES = 7
M_INSERTS = 8
M_SHOCKS = 9
M_ABSORB = 10
M_SHOCKMERGE = 11
M_DROPPED = 12
M_INFLOW_INS = 13
M_SPECIAL = 14
M_RECHECK = 15
M_FAIL = 16
M_CLUSTER = 17
M_TVD_VIOL = 18
M_MAXCLUSTER = 19
M_PUSHES = 20
M_ENTROPY_VIOL = 21
M_BOUNDARY_MERGES = 22
M_SIZE = 24

# st[ST_FMETA]
FM_T = 0
FM_INFLOW = 1
FM_TB = 2
FM_FAILT = 3
FM_INFLOW_C = 5
FM_SIZE = 8

# failure codes (st[ST_META][M_FAIL])
FAIL_ORDER = 1
FAIL_FEW = 2
FAIL_SPECIAL = 3
FAIL_SHOCK = 4
FAIL_NAN = 5

# return codes of run_events
RUN_DONE = 0
RUN_SPACE = 1
RUN_FAIL = 2

INF = np.inf
