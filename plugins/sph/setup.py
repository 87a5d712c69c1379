"""Initial particles: equal masses placed by inverting the cumulative mass.

With M the exact mass in the domain (Gauss quadrature between the
breakpoints of the initial data, exact for piecewise-polynomial density and
to round-off for smooth density) every particle has mass ``m = M / n``.
The domain is cut into pieces at the jumps of the initial data (on a
periodic domain, pieces run from jump to jump across the wrap). A piece gets
``N_i`` particles at the cumulative-mass positions ``C_i(x_j) = (j + 1/2) m``:

* a piece bounded by an open end is anchored at its other end (a jump or a
  wall), so the particles on both sides of a jump sit half a spacing from
  it: for constant states the spacing is ``m / rho`` on each side (ratio 8
  for Sod); its count is ``round(M_i / m)`` and the lattice continues beyond
  the open end as frozen buffer particles;
* a piece bounded by jumps, walls or the periodic wrap at both ends gets the
  remaining particles (largest remainders) at ``C_i(x_j) = (j + 1/2) M_i / N_i``
  so they fill it exactly (its density is then ``rho (m N_i / M_i)``, off by
  at most ``1 / (2 N_i)`` relative).

Beyond an open end the particles (buffers) carry the boundary state, the
initial state at that end; their spacing is ``m / rho_b``.

A piece too light for three particles (a deposit about as narrow as the
spacing, such as the energy of a point blast) carries its thermal energy
``E = int p/(gamma - 1) dx`` exactly rather than by point values: its
particles share E, and without any particle the nearest real particle gets
it (``extra_energy``, added to the point values), so the initial data's total
energy is kept whatever n.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(10)


@dataclass
class EndState:
    """The state at an open end and the lattice of its buffer particles."""

    rho: float
    u: float
    p: float
    spacing: float


@dataclass
class Placement:
    x: np.ndarray          # positions (sorted; real particles inside [a, b), buffers beyond)
    fields: dict           # exact initial rho, u, p at x (buffers: their end state)
    mass: float            # the particle mass m
    total_mass: float      # exact M
    buffer: np.ndarray     # True for buffer particles
    ends: dict             # "left"/"right" -> EndState for open ends
    extra_energy: np.ndarray | None = None  # thermal energy of pieces without particles, per particle


class _Cumulative:
    """``C(x) = int_p^x rho`` on [p, q] by composite 10-point Gauss (exact for
    polynomials of degree <= 19 on each of ``sub`` sub-intervals) and its inverse."""

    def __init__(self, rho, p, q, sub=256):
        self.rho, self.p, self.q = rho, p, q
        self.edges = np.linspace(p, q, sub + 1)
        lo, hi = self.edges[:-1], self.edges[1:]
        self.cum = np.concatenate([[0.0], np.cumsum(self._integral(lo, hi))])

    def _integral(self, lo, hi):
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        xq = mid[:, None] + half[:, None] * GAUSS_X[None, :]
        vals = self.rho(xq.ravel()).reshape(xq.shape)
        return (vals * GAUSS_W[None, :]).sum(axis=1) * half

    @property
    def total(self) -> float:
        return float(self.cum[-1])

    def __call__(self, x):
        x = np.clip(np.asarray(x, dtype=float), self.p, self.q)
        i = np.clip(np.searchsorted(self.edges, x, side="right") - 1, 0, len(self.edges) - 2)
        return self.cum[i] + self._integral(self.edges[i], x)

    def inverse(self, targets):
        """x with C(x) = target (Newton from linear interpolation; C' = rho > 0)."""
        t = np.asarray(targets, dtype=float)
        x = np.interp(t, self.cum, self.edges)
        scale = self.q - self.p
        for _ in range(50):
            dx = (self(x) - t) / self.rho(x)
            x = np.clip(x - dx, self.p, self.q)
            if np.max(np.abs(dx), initial=0.0) <= 1e-15 * scale:
                break
        return x


def _pieces(case):
    """``[(p, q, left_kind, right_kind)]`` with kinds 'jump', 'wall', 'open', 'wrap'."""
    dom, init = case.domain, case.initial
    a, b = dom.x
    bps = [float(v) for v in init.breakpoints(dom)]
    if dom.periodic:
        left_state = init.evaluate(np.array([a]), dom)
        right_state = init.evaluate(np.array([np.nextafter(b, a)]), dom)
        if any(abs(left_state[f][0] - right_state[f][0]) > 0 for f in left_state):
            bps = [a] + bps
        if not bps:
            return [(a, b, "wrap", "wrap")]
        pts = bps + [bps[0] + (b - a)]
        return [(pts[i], pts[i + 1], "jump", "jump") for i in range(len(pts) - 1)]
    edges = [a] + bps + [b]
    out = []
    for i in range(len(edges) - 1):
        lk = "jump" if i > 0 else ("wall" if dom.left == "reflective" else "open")
        rk = "jump" if i < len(edges) - 2 else ("wall" if dom.right == "reflective" else "open")
        out.append((edges[i], edges[i + 1], lk, rk))
    return out


def _counts(masses, kinds, n, m):
    """Particles per piece: round(M_i/m) where one end is open, largest remainders for the rest."""
    counts = np.zeros(len(masses), dtype=int)
    closed = [i for i, (lk, rk) in enumerate(kinds) if lk != "open" and rk != "open"]
    openp = [i for i in range(len(masses)) if i not in closed]
    for i in openp:
        counts[i] = int(np.floor(masses[i] / m + 0.5))
    rest = n - int(counts.sum())
    pool = closed or openp
    share = np.array([masses[i] for i in pool])
    share = rest * share / share.sum() if share.sum() > 0 else np.zeros(len(pool))
    base = np.floor(share).astype(int) if closed else np.zeros(len(pool), dtype=int)
    if not closed:  # only open pieces: fix a tie in the rounding
        base[np.argmax(share)] += rest
    else:
        left = rest - int(base.sum())
        order = np.argsort(-(share - base), kind="stable")
        base[order[:left]] += 1
    for i, c in zip(pool, base):
        counts[i] += int(c)
    return counts


def place(case, n: int, eta: float, support: float) -> Placement:
    """Equal-mass particles for the case at resolution n (see the module docstring)."""
    dom, init = case.domain, case.initial
    a, b = dom.x

    def rho_fn(x):
        return init.evaluate(np.asarray(x, dtype=float), dom)["rho"]

    pieces = _pieces(case)
    cums = [_Cumulative(rho_fn, p, q) for p, q, _, _ in pieces]
    masses = np.array([c.total for c in cums])
    M = float(masses.sum())
    m = M / n
    counts = _counts(masses, [(lk, rk) for _, _, lk, rk in pieces], n, m)

    ends = {}
    if not dom.periodic:
        for end, xe in (("left", a), ("right", b)):
            if getattr(dom, end) == "outflow":
                xs = np.array([a if end == "left" else np.nextafter(b, a)])
                s = {f: float(v[0]) for f, v in init.evaluate(xs, dom).items()}
                ends[end] = EndState(s["rho"], s["u"], s["p"], m / s["rho"])

    xs, buf = [], []
    for (p, q, lk, rk), cum, N in zip(pieces, cums, counts):
        Mi = cum.total
        if lk == "open" and rk == "open":
            t = (np.arange(N) + 0.5) * m + 0.5 * (Mi - N * m)
        elif rk == "open":
            t = (np.arange(N) + 0.5) * m
        elif lk == "open":
            t = Mi - (np.arange(N) + 0.5) * m
        else:
            t = (np.arange(N) + 0.5) * (Mi / N) if N > 0 else np.empty(0)
        inside = (t >= 0.0) & (t <= Mi)
        x = np.empty(len(t))
        x[inside] = cum.inverse(t[inside])
        # beyond an open end the boundary state continues the lattice
        hi_side = t > Mi
        lo_side = t < 0.0
        if hi_side.any():
            x[hi_side] = q + (t[hi_side] - Mi) / ends["right"].rho
        if lo_side.any():
            x[lo_side] = p + t[lo_side] / ends["left"].rho
        xs.append(x)
        buf.append(np.zeros(len(x), dtype=bool))
    x = np.concatenate(xs) if xs else np.empty(0)
    is_buffer = np.concatenate(buf) if buf else np.empty(0, dtype=bool)
    if dom.periodic:
        x = dom.wrap(x)
    order = np.argsort(x, kind="stable")
    x, is_buffer = x[order], is_buffer[order]
    fields = init.evaluate(x, dom)
    # buffer layers beyond the open ends, continuing the outermost lattice
    for end, st in ends.items():
        width = 2.0 * support * eta * st.spacing
        k = np.arange(1, int(np.ceil(width / st.spacing)) + 2)
        if end == "left":
            x0 = x[0] if len(x) else a + 0.5 * st.spacing
            xb = (x0 - k * st.spacing)[::-1]
            x = np.concatenate([xb, x])
            is_buffer = np.concatenate([np.ones(len(xb), bool), is_buffer])
            fields = {f: np.concatenate([np.full(len(xb), getattr(st, f)), v]) for f, v in fields.items()}
        else:
            x0 = x[-1] if len(x) else b - 0.5 * st.spacing
            xb = x0 + k * st.spacing
            x = np.concatenate([x, xb])
            is_buffer = np.concatenate([is_buffer, np.ones(len(xb), bool)])
            fields = {f: np.concatenate([v, np.full(len(xb), getattr(st, f))]) for f, v in fields.items()}
    # lattice points of a piece that fall outside [a, b) are buffers with the end state
    outside = (x < a) | (x >= b)
    for end, st in ends.items():
        sel = outside & ((x < a) if end == "left" else (x >= b))
        is_buffer[sel] = True
        for f in fields:
            fields[f][sel] = getattr(st, f)
    extra = _thin_piece_energy(case, pieces, counts, x, fields, is_buffer, m)
    return Placement(x=x, fields=fields, mass=m, total_mass=M, buffer=is_buffer, ends=ends, extra_energy=extra)


THIN = 3  # a piece with fewer particles carries its energy integral exactly


def _thin_piece_energy(case, pieces, counts, x, fields, is_buffer, m) -> np.ndarray:
    """Per particle, the thermal energy to add to its point value so that each
    thin piece holds its exact energy integral (see the module docstring)."""
    extra = np.zeros(len(x))
    gamma = float(case.parameters["gamma"])
    real = np.nonzero(~is_buffer)[0]
    for (p, q, _, _), N in zip(pieces, counts):
        if N >= THIN or not q > p or not len(real):
            continue
        nodes = 0.5 * (p + q) + 0.5 * (q - p) * GAUSS_X
        pressure = case.initial.evaluate(nodes, case.domain)["p"]
        energy = 0.5 * (q - p) * float(np.dot(GAUSS_W, pressure)) / (gamma - 1.0)
        mine = real[(x[real] >= p) & (x[real] < q)]
        if len(mine) == 0:
            mine = real[[np.argmin(np.abs(x[real] - 0.5 * (p + q)))]]
            extra[mine] += energy
            continue
        point = m * fields["p"][mine] / ((gamma - 1.0) * fields["rho"][mine])
        extra[mine] += energy / len(mine) - point
    return extra
