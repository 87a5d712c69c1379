"""The event loop of the particle method (numba): the events in time order
over a doubly linked list of elements and a heap of pair events (the state:
:mod:`.layout`; the events: :mod:`.merge`, :mod:`.insert`,
:mod:`.track_events`; their scheduling: :mod:`.schedule`, :mod:`.shocks`,
:mod:`.heap`; open ends: :mod:`.boundaries`).

Elements (structure of arrays, one slot each):

* characteristic particles (kind CHAR, MERGED = a shock particle of choice B,
  INFL = an inflection particle, INFL_SHOCK = an inflection particle made by
  the special merge): ``x(t) = X + S t`` with ``S = f'(U)`` (``du/dt = 0``);
* tracked shocks (kind SHOCK, choice A): position ``X`` at time ``TS``, left
  and right states given by the similarity interpolants through the virtual
  particles ``QL``/``QR`` (kind VIRTUAL: characteristics that entered the
  shock, still moving, no longer in the list);
* periodic domains: positions are unwrapped; the pair (last, ``head``) is
  measured with ``+L``.

Events, one per neighbouring pair, keyed by its left element, valid while
``VER`` of that element is unchanged: collision (3, 4), insertion (gap reaches
``d_max``), meeting of a tracked shock with a neighbour, or a re-check.

Conservation: a merge solves the area balance (16) over the stencil L..R, an
insertion puts the particle on the interpolant (the area (15) is unchanged),
a tracked shock sits where the area between its anchors is
``Phi0 + [g](t - t0)``, which is the Rankine-Hugoniot condition integrated
exactly (no ODE error). Open ends: the inflow ``int f(u(a,t)) - f(u(b,t)) dt``
is accumulated exactly between events.
"""

from __future__ import annotations

from numba import njit

from .boundaries import boundary_flux
from .chain import charlike
from .heap import heap_compact, heap_pop
from .insert import do_insert
from .layout import (EV_COLLIDE, EV_INSERT, EV_MEET, FM_FAILT, FM_T, FM_TB, I_KIND, I_NEXT, I_VER, M_COUNT, M_EVENTS,
                     M_FAIL, M_FREE, M_HSIZE, M_RECHECK, M_USED, P_PERIODIC, P_TRACK, RUN_DONE, RUN_FAIL, RUN_SPACE,
                     ST_F, ST_FMETA, ST_HEAP, ST_I, ST_META, VIRTUAL)
from .merge import do_merge
from .schedule import schedule
from .track_events import absorb, create_shock, merge_shocks


@njit(cache=True)
def run_events(st, prm, infl, t_stop):
    """Process the events in time order up to t_stop (<= t_end).

    Returns RUN_DONE, RUN_SPACE (grow the arrays and call again: nothing was
    half done) or RUN_FAIL (meta[M_FAIL] says what, fmeta[FM_FAILT] when)."""
    H, meta, fmeta = st[ST_HEAP], st[ST_META], st[ST_FMETA]
    KIND, NEXT, VER = st[ST_I][I_KIND], st[ST_I][I_NEXT], st[ST_I][I_VER]
    cap = st[ST_F].shape[1]
    hcap = H.shape[0]
    periodic = prm[P_PERIODIC]
    track = prm[P_TRACK]
    while True:
        if meta[M_HSIZE] > 4 * (meta[M_COUNT] + 64) and meta[M_HSIZE] > 1024:
            heap_compact(H, meta, VER, KIND)
        if meta[M_HSIZE] + 64 > hcap or meta[M_FREE] + (cap - meta[M_USED]) < 64:
            return RUN_SPACE
        if meta[M_HSIZE] == 0:
            break
        te = H[0, 0]
        if te > t_stop:
            break
        i = int(H[0, 1])
        v = int(H[0, 2])
        ty = int(H[0, 3])
        heap_pop(H, meta)
        if KIND[i] < 0 or VER[i] != v or KIND[i] == VIRTUAL:
            continue
        j = NEXT[i]
        if j < 0:
            continue
        if not periodic:
            boundary_flux(st, prm, fmeta[FM_TB], te)
            if KIND[i] < 0 or VER[i] != v:
                continue  # dropped at the boundary
            j = NEXT[i]
            if j < 0:
                continue
        fmeta[FM_T] = te
        meta[M_EVENTS] += 1
        code = 0
        if ty == EV_COLLIDE:
            if track:
                create_shock(st, prm, i, te)
            else:
                code = do_merge(st, prm, infl, i, te)
        elif ty == EV_INSERT:
            do_insert(st, prm, i, te)
        elif ty == EV_MEET:
            ki = charlike(KIND[i])
            kj = charlike(KIND[j])
            if ki and not kj:
                code = absorb(st, prm, j, i, True, te)
            elif kj and not ki:
                code = absorb(st, prm, i, j, False, te)
            elif not ki and not kj:
                code = merge_shocks(st, prm, i, j, te)
            else:
                schedule(st, prm, i, te)
        else:
            meta[M_RECHECK] += 1
            schedule(st, prm, i, te)
        if code != 0:
            meta[M_FAIL] = code
            fmeta[FM_FAILT] = te
            return RUN_FAIL
    if not periodic:
        boundary_flux(st, prm, fmeta[FM_TB], t_stop)
    fmeta[FM_T] = t_stop
    return RUN_DONE
