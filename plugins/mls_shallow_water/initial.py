"""Initial particles: positions (uniform or graded towards the jumps), states, masses, front nodes.

The domain is cut at the jumps of the initial data (the Riemann point ``x0``,
repeated breakpoints of piecewise-linear data); the n cells are shared among
the pieces so that no cell straddles a jump, and each particle sits at the
centre of its cell and takes the point value of the initial data there.

Graded spacing (``grading = R > 1``). A jump sampled on particles is the
start-up of every wave it breaks into, and a rarefaction fan starts out only
a few particles wide: the error made while it is (about 0.6 of the wet dam
break's L1 at n = 800 with uniform particles) is carried to the end. With
grading, the spacing at distance d from the nearest jump is

    s(d) = min(S, S/R + rate d),

fine (S/R) at the jump, growing linearly (``rate`` = ds/dd) up to the far
spacing S, which is fixed by the total count n. In the growing part the number
of particles across a fan whose ends move at fixed multiples of d is
``~ln(ratio of the ends)/rate``, independent of its age, so the fan is
resolved from its start; the graded zone, ``(1 - 1/R)/rate`` spacings wide,
holds ``(ln R - 1 + 1/R)/rate`` extra particles per side (25 for the default
R = 2.5, rate = 0.0125, over 48 far spacings) whatever n, so S approaches
the uniform spacing as n grows. The fine particles end up in the plateaus
behind the waves (Lagrangian: they stay with the water that started near
the jump), where the solution is constant, and the time step stays that of
the finest spacing (R = 2.5: 1.6 times the steps of uniform particles on
the wet dam break; see the package docstring for the trade-off).

Masses. The lecture form (``depth = "lecture"``) gives each particle
``m_j = h_j dx_j`` (dx_j its cell). The mass form (``depth = "mass"``) needs
masses consistent with the depth it derives from them, ``h_j = m_j / V_j``
(:func:`.massform.mass_cells`): ``m_j = h_j V_j``, so that the depths at
t = 0 are the sampled ones (a jump lies about midway between its two
particles, the spacing being about the same on both sides; a lake at rest
stays exactly at rest).

Dry particles (``h_j = 0``) carry no mass and are left out. Each edge of a
wet run that borders a dry cell gets a *front node* instead, at the cell
edge: a massless marker with ``h = 0`` that :mod:`.front` keeps where the
last wet particle's water ends; it closes the wet region so the fits see
``h = 0`` at the front, and nothing moves on the dry bed beyond it.

Over a bottom (:func:`shores_at_start`) the node goes to the shoreline of the
sampled data, where the line through the last two surface values meets the
bottom (the rule the steps use, :func:`.front.shore_distance`, here with the
sampled depth), before the masses are made, so that the steps find the node
where it is. A last wet particle closer than a quarter gap to its shoreline
(a sliver of water the step size would have to resolve) is left out, as
the dry ones are, and the shoreline found again from its neighbour.
"""

from __future__ import annotations

import math

import numpy as np

from .front import FLOOR, node_distance

CLIFF = 1.5  # at t = 0 a shore farther than this many gaps is a cliff (the next particle was dry)
from .massform import mass_cells


def jump_points(case) -> list[float]:
    """Positions inside the domain where the initial data jump."""
    a, b = case.domain.x
    init = case.initial
    if init.kind == "riemann":
        pts = [float(init.x0)]
    elif init.kind == "piecewise_linear":
        p = list(init.points)
        pts = [p[i] for i in range(len(p) - 1) if p[i] == p[i + 1]]
    else:
        pts = []
    return sorted({x for x in pts if a < x < b})


class _Grading:
    """The count ``G(d) = int_0^d dd'/s(d')`` of particles within distance d of a
    jump and its inverse, for ``s(d) = min(S, S/R + rate d)`` (uniform if R <= 1)."""

    def __init__(self, far: float, ratio: float, rate: float):
        self.far = far
        self.graded = ratio > 1.0 and rate > 0.0
        self.ratio, self.rate = ratio, rate
        self.knee = far * (1.0 - 1.0 / ratio) / rate if self.graded else 0.0  # where s reaches S
        self.g_knee = self._log_part(self.knee) if self.graded else 0.0

    def _log_part(self, d):
        return np.log1p(self.rate * self.ratio * d / self.far) / self.rate

    def count(self, d):
        d = np.asarray(d, dtype=float)
        if not self.graded:
            return d / self.far
        return np.where(d <= self.knee, self._log_part(np.minimum(d, self.knee)),
                        self.g_knee + (d - self.knee) / self.far)

    def distance(self, y):
        y = np.asarray(y, dtype=float)
        if not self.graded:
            return y * self.far
        inner = np.expm1(self.rate * np.minimum(y, self.g_knee)) * self.far / (self.rate * self.ratio)
        return np.where(y <= self.g_knee, inner, self.knee + (y - self.g_knee) * self.far)


def _piece_count(grading, length, jump_left, jump_right):
    if jump_left and jump_right:
        return 2.0 * float(grading.count(0.5 * length))
    if jump_left or jump_right:
        return float(grading.count(length))
    return length / grading.far


def cell_centres(a: float, b: float, n: int, cuts: list[float], ratio: float = 1.0, rate: float = 0.0):
    """n cells covering [a, b], none straddling a cut, graded towards the cuts
    (module docstring; uniform inside each piece for ``ratio = 1``); returns
    centres and lengths."""
    edges = [a, *cuts, b]
    lengths = np.diff(edges)
    sides = [(i > 0, i < len(lengths) - 1) for i in range(len(lengths))]

    def total(far):
        g = _Grading(far, ratio, rate)
        return sum(_piece_count(g, L, jl, jr) for L, (jl, jr) in zip(lengths, sides))

    lo, hi = 1e-3 * (b - a) / n, 10.0 * (b - a) / n  # total(far) decreases with far
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if total(mid) > n else (lo, mid)
        if hi / lo - 1.0 < 1e-13:
            break
    grading = _Grading(hi, ratio, rate)
    counts = np.array([_piece_count(grading, L, jl, jr) for L, (jl, jr) in zip(lengths, sides)])
    share = np.maximum(1, np.floor(counts * n / counts.sum()).astype(int))
    while share.sum() > n and share.max() > 1:
        share[np.argmax(share)] -= 1
    while share.sum() < n:
        share[np.argmax(counts / share)] += 1
    out = []
    for (x_lo, x_hi), L, (jl, jr), c, k in zip(zip(edges[:-1], edges[1:]), lengths, sides, counts, share):
        y = np.linspace(0.0, c, k + 1)  # equal counts per cell (the piece's count rescaled to k)
        if jl and jr:
            e = np.where(y <= 0.5 * c, x_lo + grading.distance(y), x_hi - grading.distance(c - y))
        elif jl:
            e = x_lo + grading.distance(y)
        elif jr:
            e = x_hi - grading.distance(c - y)
        else:
            e = x_lo + y * (L / c)
        e[0], e[-1] = x_lo, x_hi
        out.append(e if not out else e[1:])
    e = np.concatenate(out)
    return 0.5 * (e[1:] + e[:-1]), np.diff(e)


def initial_particles(case, n: int, ratio: float = 1.0, rate: float = 0.0, mass_form: bool = False):
    """``(x, h, u, m, s0)``: the particles (front nodes included, ``m = 0``, ``h = 0``)
    and the initial mean spacing ``s0 = (b - a)/n``."""
    a, b = case.domain.x
    x, dx = cell_centres(a, b, int(n), jump_points(case), ratio, rate)
    q = case.initial.evaluate(x, case.domain)
    h = np.asarray(q["h"], dtype=float)
    u = np.asarray(q["u"], dtype=float)
    wet = h > 0.0
    prev_dry = np.concatenate(([False], ~wet[:-1]))
    next_dry = np.concatenate((~wet[1:], [False]))
    left_front = wet & prev_dry
    right_front = wet & next_dry
    xs = np.concatenate((x[wet], x[left_front] - 0.5 * dx[left_front], x[right_front] + 0.5 * dx[right_front]))
    hs = np.concatenate((h[wet], np.zeros(left_front.sum() + right_front.sum())))
    us = np.concatenate((u[wet], u[left_front], u[right_front]))
    ms = np.concatenate(((h * dx)[wet], np.zeros(left_front.sum() + right_front.sum())))
    order = np.argsort(xs, kind="stable")
    xs, hs, us, ms = (np.ascontiguousarray(v[order], dtype=np.float64) for v in (xs, hs, us, ms))
    if mass_form:  # the masses whose depths m / V are the sampled h
        ms = hs * mass_cells(xs, ms, float(a), float(b))
    return xs, hs, us, ms, (b - a) / n


def shores_at_start(x, h, u, m, bottom, g):
    """Over a bottom (its table): every front node moved to the shoreline of the
    sampled data (module docstring; :func:`.front.node_distance` with the
    sampled depths), dropping last wet particles closer than ``FLOOR`` gaps to
    it; where no shore lies within ``CLIFF`` gaps (the data were dry there) the
    water ends in a cliff, a dam, and the node stays at the cell edge.
    Returns the arrays."""
    while True:
        for j in np.flatnonzero(m <= 0.0):
            if j >= 1 and m[j - 1] > 0.0:
                k, side = j - 1, 1.0
            elif j + 1 < len(x) and m[j + 1] > 0.0:
                k, side = j + 1, -1.0
            else:
                continue
            s_edge = abs(x[j] - x[k])
            s, d = node_distance(x, h, u, m, k, side, s_edge, bottom, False, 0.0, CLIFF, g)
            if s < 0.0:
                continue
            if s >= CLIFF * d:  # no shore before the dry data: the water ends in a cliff (a dam) at its cell edge
                s = s_edge
            if s < FLOOR * d:
                keep = np.arange(len(x)) != k
                x, h, u, m = (np.ascontiguousarray(v[keep]) for v in (x, h, u, m))
                break
            x[j] = x[k] + side * s
            u[j] = u[k] + (u[k] - u[k - int(side)]) * s / d
        else:
            return x, h, u, m
