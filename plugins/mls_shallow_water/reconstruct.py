"""The solver's field between particles: linear interpolation of h and u, dry beyond a front, bores sharp.

Between neighbouring particles h and u are linear; beyond the end particles
they are constant (outflow, wall); where the end particle is a front node
(``h = 0``) and between two front nodes the bed is dry: ``h = 0``, ``u = 0`` (the
velocity of no water is taken as zero, as the exact solutions do). The
integral of this h over [a, b] is what :func:`.kernels.totals` reports as the
mass.

Over a bottom (:func:`dry_aware_surface`) the free surface ``eta`` is linear
between the particles and the depth shown is ``max(0, eta - b(x))`` with the
case's exact bottom: a lake at rest is shown exactly (its h is level surface
less bottom, kinks and shorelines included), Thacker's planar surface too.
(Its integral differs from :func:`.kernels.totals`' ``int h dx`` of the
linear h by ``int (b_lin - b) dx``, O(gap^2 b'') per unit length.)

Bore post-processing (``postprocess``, the counterpart of conservative-particles'
Remark 18). The scheme captures a bore in a few particles with intermediate
depths, their masses right (the scheme is conservative) but the jump, drawn
linearly between them, smeared over two to three gaps: that alone is an L1
error of about ``|[h]| x 1.5 gaps`` (wet dam break, n = 800: 3.6e-3 of the
7.7e-3). Shown instead is a jump between the two particles A, B that bracket
the bore, from ``(h_A, u_A)`` to ``(h_B, u_B)`` at the position ``x_s`` where

    h_A (x_s - x_A) + h_B (x_B - x_s) = int_{x_A}^{x_B} (linear interpolant of h) dx,

so the shown field holds exactly the mass of the linear one (and the
history's mass stays the integral of the shown field); the particles
themselves are not changed. The root lies in ``[x_A, x_B]`` because h is
monotone there. A bore is found (:func:`bore_windows`) from its steepest pair
k, which must be compressive (``u_{k+1} < u_k``: every shallow-water shock
is; the fan's edges are expansive), a local maximum of ``|h_{k+1} - h_k| / gap``
and, with the window A..B grown from it over the neighbouring pairs whose
jumps have the same sign and at least ``WINDOW_FRACTION`` of its jump (at most
``MAX_WINDOW`` gaps), at least ``STEEPNESS`` times steeper than the pairs
just outside the window; its jump must be at least ``MIN_JUMP`` of the
depth. A smooth profile fails the steepness test (its gradient changes by
O(gap) from pair to pair), so smooth flow is shown linearly, as without the
post-processing.
"""

from __future__ import annotations

import numpy as np
from numba import njit

WINDOW_FRACTION = 0.05
MAX_WINDOW = 6
STEEPNESS = 4.0
MIN_JUMP = 0.01


@njit(cache=True)
def _wet_pair(h, k):
    return h[k] > 0.0 and h[k + 1] > 0.0


@njit(cache=True)
def _steepness(x, h, k):
    """``|h_{k+1} - h_k| / (x_{k+1} - x_k)`` of the pair k."""
    return abs(h[k + 1] - h[k]) / (x[k + 1] - x[k])


@njit(cache=True)
def bore_windows(x, h, u):
    """``(A, B)``: index arrays of the particles that bracket each bore (module
    docstring), in increasing order and not overlapping."""
    return bore_windows_of(x, h, h, u)


@njit(cache=True)
def bore_windows_of(x, f, h, u):
    """:func:`bore_windows` of the depth-like field f (h, or over a bottom the
    surface eta: a bore is a jump of both) with the depths h for wetness and
    for the scale of the smallest jump."""
    n = x.shape[0]
    starts = np.empty(n, dtype=np.int64)
    ends = np.empty(n, dtype=np.int64)
    count = 0
    k = 1
    while k < n - 2:
        if not (_wet_pair(h, k) and u[k + 1] < u[k]):
            k += 1
            continue
        d = f[k + 1] - f[k]
        steep = _steepness(x, f, k)
        if not (steep >= _steepness(x, f, k - 1) and steep > _steepness(x, f, k + 1)):
            k += 1
            continue
        lo = k
        hi = k
        while lo - 1 >= 0 and _wet_pair(h, lo - 1) and (f[lo] - f[lo - 1]) * d > 0.0 \
                and abs(f[lo] - f[lo - 1]) > WINDOW_FRACTION * abs(d):
            lo -= 1
        while hi + 1 < n - 1 and _wet_pair(h, hi + 1) and (f[hi + 2] - f[hi + 1]) * d > 0.0 \
                and abs(f[hi + 2] - f[hi + 1]) > WINDOW_FRACTION * abs(d):
            hi += 1
        ok = hi - lo + 1 <= MAX_WINDOW and lo >= 1 and hi + 2 <= n - 1 and (count == 0 or lo >= ends[count - 1])
        if ok:
            ok = _wet_pair(h, lo - 1) and _wet_pair(h, hi + 1)
        if ok:
            outside = max(_steepness(x, f, lo - 1), _steepness(x, f, hi + 1))
            jump = abs(f[hi + 1] - f[lo])
            ok = steep >= STEEPNESS * outside and jump >= MIN_JUMP * max(h[lo], h[hi + 1])
        if ok:
            starts[count] = lo
            ends[count] = hi + 1
            count += 1
            k = hi + 1
        else:
            k += 1
    return starts[:count].copy(), ends[:count].copy()


@njit(cache=True)
def jump_positions(x, h, starts, ends):
    """``x_s`` of each window: where the jump from h_A to h_B holds the mass of the
    linear interpolant over ``[x_A, x_B]`` (module docstring)."""
    out = np.empty(starts.shape[0])
    for w in range(starts.shape[0]):
        i, j = starts[w], ends[w]
        area = 0.0
        for k in range(i, j):
            area += 0.5 * (x[k + 1] - x[k]) * (h[k] + h[k + 1])
        # h_A (x_s - x_A) + h_B (x_B - x_s) = area, relative to x_A (every term O(h_A (x_B - x_A)))
        out[w] = x[i] + (area - h[j] * (x[j] - x[i])) / (h[i] - h[j])
    return out


def dry_aware_linear(x, h, u, postprocess: bool = False):
    """``reconstructor(xgrid) -> {"h": ..., "u": ...}`` for sorted particles (with
    ``postprocess``, bores shown as jumps placed by mass conservation)."""
    return _shown_field(x, h, u, np.array(h, dtype=float), None, postprocess)


def dry_aware_surface(x, h, u, eta, bottom, postprocess: bool = False):
    """Over a bottom: :func:`dry_aware_linear` with the free surface ``eta`` (at the
    particles; ``b`` at a front node) linear between the particles and the depth
    ``max(0, eta - b(x))`` with the exact bottom ``bottom(xgrid)``, so that a level
    surface is shown level and a shoreline where the surface meets the bottom;
    bores are jumps of eta, placed by the same mass balance (the bottom's
    integral is the same on both sides of the jump, so it drops out)."""
    return _shown_field(x, h, u, np.array(eta, dtype=float), bottom, postprocess)


def _shown_field(x, h, u, f, bottom, postprocess):
    """The reconstructor of the depth-like field f (h, or eta with its bottom)."""
    x = np.array(x, dtype=float)
    h = np.array(h, dtype=float)
    u = np.array(u, dtype=float)
    n = len(x)
    if postprocess and n >= 4:
        starts, ends = bore_windows_of(x, f, h, u)
        xs = jump_positions(x, f, starts, ends)
    else:
        starts = ends = np.zeros(0, dtype=np.int64)
        xs = np.zeros(0)

    def reconstruct(xg):
        xg = np.asarray(xg, dtype=float)
        fg = np.interp(xg, x, f)
        ug = np.interp(xg, x, u)
        i = np.searchsorted(x, xg, side="right") - 1
        dry = ((i < 0) & (h[0] <= 0.0)) | ((i >= n - 1) & (h[-1] <= 0.0))
        if n > 1:
            ic = np.clip(i, 0, n - 2)
            dry |= (i >= 0) & (i < n - 1) & (h[ic] <= 0.0) & (h[ic + 1] <= 0.0)
        if len(starts):
            w = np.searchsorted(x[starts], xg, side="right") - 1
            wc = np.maximum(w, 0)
            inside = (w >= 0) & (xg < x[ends[wc]])
            side = np.where(xg < xs[wc], starts[wc], ends[wc])
            fg[inside] = f[side[inside]]
            ug[inside] = u[side[inside]]
        hg = fg if bottom is None else np.maximum(0.0, fg - np.asarray(bottom(xg), dtype=float))
        hg[dry] = 0.0
        ug[dry] = 0.0
        return {"h": hg, "u": ug}

    reconstruct.bores = xs  # the jump positions shown (for tests and plots)
    return reconstruct
