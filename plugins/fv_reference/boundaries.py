"""Ghost cells: two at each end of every row of a state array ``U[m, n + 4]``
(interior cells ``2 .. n + 1``).

* outflow: zero gradient, ``U_ghost = U_edge``;
* periodic: ``U_{-1} = U_{n-1}``, ``U_{-2} = U_{n-2}`` (and the mirror at the right);
* reflective: mirror image, ``U_{-1-j} = S U_j`` with ``S = diag(sign)``, the
  velocity (momentum) rows reversed (sign -1) and the others kept.

And the first-order flags ``low[k]`` of the positivity fallback: their ghost
images, their count, and the flagging of an inadmissible cell.
"""

from __future__ import annotations

from numba import njit

from . import status as st

OUTFLOW = 0
PERIODIC = 1
REFLECTIVE = 2
BOUNDARIES = {"outflow": OUTFLOW, "periodic": PERIODIC, "reflective": REFLECTIVE}


@njit(cache=True, error_model="numpy")
def fill_ghosts(U, left, right, sign):
    """Set the ghost cells 0, 1 and N-2, N-1 of every row of U (N = U.shape[1] >= 6)."""
    m, N = U.shape
    for v in range(m):
        if left == PERIODIC:
            U[v, 1] = U[v, N - 3]
            U[v, 0] = U[v, N - 4]
        elif left == REFLECTIVE:
            U[v, 1] = sign[v] * U[v, 2]
            U[v, 0] = sign[v] * U[v, 3]
        else:
            U[v, 1] = U[v, 2]
            U[v, 0] = U[v, 2]
        if right == PERIODIC:
            U[v, N - 2] = U[v, 2]
            U[v, N - 1] = U[v, 3]
        elif right == REFLECTIVE:
            U[v, N - 2] = sign[v] * U[v, N - 3]
            U[v, N - 1] = sign[v] * U[v, N - 4]
        else:
            U[v, N - 2] = U[v, N - 3]
            U[v, N - 1] = U[v, N - 3]


@njit(cache=True, error_model="numpy")
def mirror_flags(low, left, right):
    """Copy the first-order flags of interior cells to their ghost images, so that
    a periodic or mirrored ghost is reconstructed like the cell it copies."""
    N = low.shape[0]
    if left == PERIODIC:
        low[1] = low[N - 3]
        low[0] = low[N - 4]
    elif left == REFLECTIVE:
        low[1] = low[2]
        low[0] = low[3]
    if right == PERIODIC:
        low[N - 2] = low[2]
        low[N - 1] = low[3]
    elif right == REFLECTIVE:
        low[N - 2] = low[N - 3]
        low[N - 1] = low[N - 4]


@njit(cache=True, error_model="numpy")
def count_flags(low):
    """How many interior cells (2 .. N-3) carry the first-order flag."""
    c = 0
    for k in range(2, low.shape[0] - 2):
        c += low[k]
    return c


@njit(error_model="numpy")
def flag_bad_cell(code, bad, k, low, out):
    """Cell k is inadmissible with status ``bad``: flag it and its neighbours first
    order; the first such cell of a step sets the returned status and
    ``out[OUT_BAD_CELL]`` (``code`` is the status so far). Not cached: it
    reads :mod:`.status`."""
    if code == st.OK:
        code = bad
        out[st.OUT_BAD_CELL] = k - 2
    low[k - 1] = 1
    low[k] = 1
    low[k + 1] = 1
    return code
