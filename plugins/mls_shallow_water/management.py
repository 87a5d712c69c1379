"""Particle management between steps (numba): open ends and splitting.

Open ends, mass form (``depth = "mass"``): the end particle's cell reaches the
boundary and its mass takes the boundary flux during the step (:mod:`.kernels`),
so nothing is lost or created here:

* merge: a particle that has left [a, b] is merged into its inner neighbour,
  whose cell then reaches the end (masses add, ``sum m u`` is kept); with a
  front node as inner neighbour (water leaving next to a dry bed) it is
  removed and its mass counted as outflow;
* split the end cell: where the fluid comes in, the end particle drifts away
  from the boundary and its cell grows; once ``x_0 - a >= 1.5 gap``
  (gap = x_1 - x_0) a particle with the end state is put at ``x_0 - gap`` and
  takes the part ``[a, x_0 - gap/2]`` of the cell and its mass at the end
  depth, so the sum of the masses and the depths are unchanged. Likewise at b.

Open ends, lecture form:

* drop: a particle that has left [a, b] is removed (its mass leaves with it);
* insert: at an end where the fluid moves in (``u_0 > 0`` at a, ``u_N < 0`` at
  b), once ``x_0 - a >= 1.5 gap`` a particle carrying the boundary state (the
  end particle's h, u: zero gradient, which is the far-field state) is put at
  ``x_0 - gap``; its mass is the mass that flowed in through a since the
  previous insertion there (the time integral of the boundary flux), so the
  particle masses follow the inflow up to one particle. Likewise at b.

Split: a wet particle whose cell (:func:`.kernels.cell_lengths`) is longer than
``split * s0`` (s0 the initial mean spacing) becomes two, one at the middle
of each half of its cell, ``[e_l, x_j]`` and ``[x_j, e_r]``; their values come
from the first-order Taylor expansion with the MLS slopes, limited to lie
between ``q_j`` and the neighbour's value on that side (so depths stay between
neighbours; towards a front node, h = 0, the depth is kept >= h_j/4, the
value of the quadratic front profile mid-way), their masses are ``m_j``
shared in proportion to ``h_child * half length`` (sum exact), and a common
velocity shift restores ``sum m u`` exactly. Next to a front the children lie
on the front profile (:func:`.front.split_at_front`). In the mass form the
children's and their neighbours' cells change with the new positions, so
their masses are then re-shared over each block of changed particles to
give the intended depths (:func:`_remap_masses`; block mass and momentum
exact). This keeps a dry front resolved where the fan stretches the particles
apart. (The children's slopes come from the radius MLS fit of :mod:`.mls`,
whatever ``fit`` the steps use: a split is rare, and the values are limited
to lie between the neighbours anyway.) Over a bottom (:func:`split_long_on`)
what is interpolated and limited is the free surface, the children's depths
are it less the bottom at the children (a level surface stays level), and
next to a shoreline the cell is halved as elsewhere.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .bottom import bottom_at, bottom_points, extend_values
from .front import split_at_front
from .kernels import OUTFLOW, REFLECTIVE, cell_lengths, extend
from .massform import mass_cells
from .mls import gradients


@njit(cache=True)
def drop_outside(x, h, u, m, a, b, left_bc, right_bc):
    """Remove particles beyond an outflow end; returns the arrays and the count removed."""
    n = x.shape[0]
    keep = np.ones(n, dtype=np.bool_)
    removed = 0
    for j in range(n):
        if (left_bc == OUTFLOW and x[j] < a) or (right_bc == OUTFLOW and x[j] > b):
            keep[j] = False
            removed += 1
    if removed == 0:
        return x, h, u, m, 0
    return x[keep], h[keep], u[keep], m[keep], removed


@njit(cache=True)
def insert_inflow(x, h, u, m, a, b, left_bc, right_bc, pending_left, pending_right):
    """Add boundary-state particles where fluid has moved in at an outflow end.
    ``pending_*`` is the mass that came in through that end since its last
    insertion (the time integral of the boundary flux); the new particle gets
    it. Returns the arrays, the count added and the pending masses left."""
    added = 0
    for _ in range(8):  # a step moves the end particle by less than one gap
        n = x.shape[0]
        if n < 2:
            break
        did = False
        if left_bc == OUTFLOW and h[0] > 0.0 and u[0] > 0.0:
            gap = x[1] - x[0]
            if x[0] - a >= 1.5 * gap:
                mn = pending_left if pending_left > 0.0 else h[0] * (x[0] - 0.5 * gap - a)
                pending_left = 0.0
                x = np.concatenate((np.array([x[0] - gap]), x))
                h = np.concatenate((np.array([h[0]]), h))
                u = np.concatenate((np.array([u[0]]), u))
                m = np.concatenate((np.array([mn]), m))
                added += 1
                did = True
        n = x.shape[0]
        if right_bc == OUTFLOW and h[n - 1] > 0.0 and u[n - 1] < 0.0:
            gap = x[n - 1] - x[n - 2]
            if b - x[n - 1] >= 1.5 * gap:
                mn = pending_right if pending_right > 0.0 else h[n - 1] * (b - x[n - 1] - 0.5 * gap)
                pending_right = 0.0
                x = np.concatenate((x, np.array([x[n - 1] + gap])))
                h = np.concatenate((h, np.array([h[n - 1]])))
                u = np.concatenate((u, np.array([u[n - 1]])))
                m = np.concatenate((m, np.array([mn])))
                added += 1
                did = True
        if not did:
            break
    return x, h, u, m, added, pending_left, pending_right


@njit(cache=True)
def merge_outside(x, h, u, m, a, b, left_bc, right_bc):
    """Mass form: a particle that has left [a, b] at an open end is merged into
    its inner neighbour, whose cell then reaches the end (masses add, ``sum m u``
    is kept); one whose inner neighbour is a front node is removed with its
    mass. Returns the arrays, the count merged or removed and the mass removed."""
    n = x.shape[0]
    if n == 0 or not ((left_bc == OUTFLOW and x[0] < a) or (right_bc == OUTFLOW and x[n - 1] > b)):
        return x, h, u, m, 0, 0.0  # sorted: only an end particle can have left
    lo = 0
    hi = n - 1
    mm = m.copy()
    uu = u.copy()
    removed = 0.0
    while left_bc == OUTFLOW and lo < hi and x[lo] < a:
        total = mm[lo] + mm[lo + 1]
        if mm[lo + 1] > 0.0:
            uu[lo + 1] = (mm[lo] * uu[lo] + mm[lo + 1] * uu[lo + 1]) / total
            mm[lo + 1] = total
        else:
            removed += mm[lo]
        lo += 1
    while right_bc == OUTFLOW and hi > lo and x[hi] > b:
        total = mm[hi] + mm[hi - 1]
        if mm[hi - 1] > 0.0:
            uu[hi - 1] = (mm[hi] * uu[hi] + mm[hi - 1] * uu[hi - 1]) / total
            mm[hi - 1] = total
        else:
            removed += mm[hi]
        hi -= 1
    merged = lo + (n - 1 - hi)
    if merged == 0:
        return x, h, u, m, 0, 0.0
    return x[lo:hi + 1].copy(), h[lo:hi + 1].copy(), uu[lo:hi + 1], mm[lo:hi + 1], merged, removed


@njit(cache=True)
def split_inflow(x, h, u, m, a, b, left_bc, right_bc):
    """Mass form: at an open end where fluid comes in, the end particle's cell
    (reaching the end) grows; once ``x_0 - a >= 1.5 gap`` a particle with the
    end state is put at ``x_0 - gap`` and takes the part ``[a, x_0 - gap/2]`` of
    the cell, ``h_0 (x_0 - gap/2 - a)`` of the mass (the rest stays, so the sum is
    exact and the depths are unchanged). Likewise at b. Returns the arrays and
    the count added."""
    added = 0
    for _ in range(8):
        n = x.shape[0]
        if n < 2:
            break
        did = False
        if left_bc == OUTFLOW and m[0] > 0.0 and m[1] > 0.0 and u[0] > 0.0:
            gap = x[1] - x[0]
            if x[0] - a >= 1.5 * gap:
                mn = h[0] * (x[0] - 0.5 * gap - a)
                m = m.copy()
                m[0] -= mn
                x = np.concatenate((np.array([x[0] - gap]), x))
                h = np.concatenate((np.array([h[0]]), h))
                u = np.concatenate((np.array([u[0]]), u))
                m = np.concatenate((np.array([mn]), m))
                added += 1
                did = True
        n = x.shape[0]
        if right_bc == OUTFLOW and m[n - 1] > 0.0 and m[n - 2] > 0.0 and u[n - 1] < 0.0:
            gap = x[n - 1] - x[n - 2]
            if b - x[n - 1] >= 1.5 * gap:
                mn = h[n - 1] * (b - x[n - 1] - 0.5 * gap)
                m = m.copy()
                m[n - 1] -= mn
                x = np.concatenate((x, np.array([x[n - 1] + gap])))
                h = np.concatenate((h, np.array([h[n - 1]])))
                u = np.concatenate((u, np.array([u[n - 1]])))
                m = np.concatenate((m, np.array([mn])))
                added += 1
                did = True
        if not did:
            break
    return x, h, u, m, added


@njit(cache=True)
def _limited(q, slope, dxc, q_side):
    """``q + slope dxc`` limited to the interval between q and q_side."""
    v = q + slope * dxc
    lo = min(q, q_side)
    hi = max(q, q_side)
    return min(max(v, lo), hi)


@njit(cache=True)
def split_long(x, h, u, m, a, b, left_bc, right_bc, max_length, radius, kind, alpha, ng, mass_form=False):
    """Split every wet particle whose cell is longer than ``max_length`` (not the
    end particles at a domain boundary, whose cell grows until an inflow
    insertion); returns the arrays and the count split. (A flat bed:
    :func:`split_long_on` with an empty bottom table.)"""
    return split_long_on(x, h, u, m, a, b, left_bc, right_bc, max_length, radius, kind, alpha, ng, mass_form,
                         np.zeros((2, 0)))


@njit(cache=True)
def split_long_on(x, h, u, m, a, b, left_bc, right_bc, max_length, radius, kind, alpha, ng, mass_form, bottom):
    """:func:`split_long` over a bottom (its table, :mod:`.bottom`; empty: flat).
    Over a bottom the children's depths come from the free surface, limited
    between the parent's and the neighbour's surface as h is on a flat bed,
    less the bottom at the child (so a level surface stays level), and are
    kept >= h_j/4; next to a front the cell is halved as elsewhere (the front
    profile of :func:`.front.split_at_front` is the flat bed's Ritter profile)."""
    n = x.shape[0]
    sloped = bottom.shape[1] > 0
    if max_length <= 0.0 or n < 3:
        return x, h, u, m, 0
    widest = 0.0  # a cell is never longer than x_{j+1} - x_{j-1}: skip the lengths when none can be too long
    for j in range(1, n - 1):
        widest = max(widest, x[j + 1] - x[j - 1])
    if widest <= max_length:
        return x, h, u, m, 0
    lengths = cell_lengths(x, h, a, b)
    mark = np.zeros(n, dtype=np.bool_)
    count = 0
    for j in range(1, n - 1):
        if h[j] > 0.0 and m[j] > 0.0 and lengths[j] > max_length:
            mark[j] = True
            count += 1
    if count == 0:
        return x, h, u, m, 0
    xe, he, ue, first = extend(x, h, u, a, b, left_bc, right_bc, ng)
    hx = np.empty(n)
    ux = np.empty(n)
    gradients(xe, he, ue, first, first + n, radius, kind, alpha, hx, ux)
    q = h  # the depth-like field the children interpolate: h, or over a bottom the surface eta
    if sloped:
        bp = np.empty(n)
        bottom_points(bottom, x, bp, np.empty(max(n - 1, 0)))
        q = h + bp  # a front node (h = 0) carries eta = b
        ee = extend_values(q, first, xe.shape[0], left_bc, right_bc, REFLECTIVE)
        spare = np.empty(n)
        gradients(xe, ee, ee, first, first + n, radius, kind, alpha, hx, spare)
    nn = n + count
    xo = np.empty(nn)
    ho = np.empty(nn)
    uo = np.empty(nn)
    mo = np.empty(nn)
    k = 0
    for j in range(n):
        if not mark[j]:
            xo[k] = x[j]
            ho[k] = h[j]
            uo[k] = u[j]
            mo[k] = m[j]
            k += 1
            continue
        if (h[j + 1] <= 0.0 or h[j - 1] <= 0.0):  # next to a front: split on the front parabola
            side = 1.0 if h[j + 1] <= 0.0 else -1.0
            inner = j - 1 if side > 0.0 else j + 1
            ok, sl, hl, ml, ul, sr, hr, mr, ur = split_at_front(
                abs(x[j] - x[inner]), h[inner], h[j], m[j], u[inner], u[j])
            if ok:
                first_ = (sl, hl, ml, ul) if side > 0.0 else (sr, hr, mr, ur)
                second = (sr, hr, mr, ur) if side > 0.0 else (sl, hl, ml, ul)
                for c, (sc, hc, mc, uc) in enumerate((first_, second)):
                    xo[k + c] = x[j] + side * sc
                    ho[k + c] = hc
                    mo[k + c] = mc
                    uo[k + c] = uc
                shift = (m[j] * u[j] - ml * ul - mr * ur) / m[j]
                uo[k] += shift
                uo[k + 1] += shift
                k += 2
                continue
        # the cell [el, er] (to the midpoints, or all the way to a front node) cut in its middle
        el = x[j - 1] if h[j - 1] <= 0.0 else 0.5 * (x[j - 1] + x[j])
        er = x[j + 1] if h[j + 1] <= 0.0 else 0.5 * (x[j] + x[j + 1])
        mid = 0.5 * (el + er)
        ll = mid - el
        lr = er - mid
        xl = 0.5 * (el + mid)
        xr = 0.5 * (mid + er)
        hl = _limited(q[j], hx[j], xl - x[j], q[j - 1])
        hr = _limited(q[j], hx[j], xr - x[j], q[j + 1])
        if sloped:
            hl = max(hl - bottom_at(bottom, xl), 0.25 * h[j])
            hr = max(hr - bottom_at(bottom, xr), 0.25 * h[j])
        if h[j - 1] <= 0.0:  # towards a front: at least the quadratic (Ritter) profile's h_j/4
            hl = max(hl, 0.25 * h[j])
        if h[j + 1] <= 0.0:
            hr = max(hr, 0.25 * h[j])
        ul = _limited(u[j], ux[j], xl - x[j], u[j - 1])
        ur = _limited(u[j], ux[j], xr - x[j], u[j + 1])
        wl = hl * ll
        wr = hr * lr
        if not wl + wr > 0.0:
            wl = ll
            wr = lr
        ml = m[j] * wl / (wl + wr)
        mr = m[j] - ml
        shift = (m[j] * u[j] - ml * ul - mr * ur) / m[j]
        xo[k] = xl
        ho[k] = hl
        uo[k] = ul + shift
        mo[k] = ml
        xo[k + 1] = xr
        ho[k + 1] = hr
        uo[k + 1] = ur + shift
        mo[k + 1] = mr
        k += 2
    if mass_form:
        _remap_masses(xo, ho, uo, mo, mark, a, b)
    return xo, ho, uo, mo, count


@njit(cache=True)
def _remap_masses(x, h, u, m, mark, a, b):
    """Mass form after splits: the children and their neighbours have new cells
    ``V_i`` (:func:`.massform.mass_cells`); over each contiguous block of them the
    masses become ``m_i = lambda h_i V_i`` (h_i the children's depths, the
    neighbours' old ones) with lambda keeping the block's mass, and a common
    velocity shift keeps its ``sum m u`` (the block's outer cell edges have not
    moved, so the depths stay as targeted)."""
    n = x.shape[0]
    changed = np.zeros(n, dtype=np.bool_)
    k = 0
    for j in range(mark.shape[0]):  # output index of every split particle's children
        if mark[j]:
            for i in range(k - 1, k + 3):
                if 0 <= i < n and m[i] > 0.0:
                    changed[i] = True
            k += 2
        else:
            k += 1
    v = mass_cells(x, m, a, b)
    i = 0
    while i < n:
        if not changed[i]:
            i += 1
            continue
        e = i
        while e + 1 < n and changed[e + 1]:
            e += 1
        mass = 0.0
        mom = 0.0
        target = 0.0
        for q in range(i, e + 1):
            mass += m[q]
            mom += m[q] * u[q]
            target += h[q] * v[q]
        if target > 0.0 and mass > 0.0:
            new_mom = 0.0
            for q in range(i, e + 1):
                m[q] = h[q] * v[q] * mass / target
                new_mom += m[q] * u[q]
            shift = (mom - new_mom) / mass
            for q in range(i, e + 1):
                u[q] += shift
        i = e + 1
