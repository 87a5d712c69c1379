"""The one MUSCL-Hancock step driver that every system shares, the time loop
over it, and the compiled entry points the schemes call: :data:`march`,
:data:`step` and :data:`speed`.

A system is a ``NamedTuple`` type, its *physics* (constants such as gamma or
g, per-face data such as the velocity of the continuity equation),
registered with :func:`register` together with the numba functions that
fill five roles (``p`` is the physics; ``U``/``W`` are conserved/primitive
state arrays ``[m, N]`` with two ghost columns at each end):

* ``primitives(p, U, W)``: W from U in every column;
* ``reconstruct(p, U, W, WL, WR, low, lam, limiter)``: the half-step face
  values of cells 1 .. N-2, piecewise constant where ``low[k]`` is set, and
  setting ``low[k]`` itself where the half step would be inadmissible;
* ``face_fluxes(p, WL, WR, F, left, right)``: F at the faces 2 .. N-2
  (face k lies between cells k-1 and k), walls included;
* ``update(p, U, Unew, F, low, lam, dx, left, out) -> status``: the
  conservative update ``Unew = U - lam (F_{k+1} - F_k)`` of the interior
  (plus a source term, if the system has one), its totals ``sum Unew dx``,
  its largest wave speed (for the next dt) and, after the totals, the total
  source ``sum_k s_k`` of each row a source changes, in ``out``; an
  inadmissible new cell flags itself and its neighbours in ``low`` and the
  status of the first is returned;
* ``max_speed(p, U, left) -> s``: the largest wave speed of U.

:func:`advance` is the step: ghosts, primitives, then up to ``MAX_ATTEMPTS``
rounds of reconstruction, fluxes and update, each round redoing the step with
the cells flagged by the last one piecewise constant (the positivity
fallback); then the boundary inflow ``dt (F_left - F_right)`` and the outputs
(see :mod:`.status`). ``inflow`` holds the m cumulative inflows and, after
them, one cumulative source ``sum_steps dt sum_k s_k`` per sourced row (none
for a system without a source: the flat systems pass m entries). :func:`run_steps` repeats it: the time step (fixed,
or ``cfl dx / s_max`` of the current state, the last one shortened to land on
``t_end``), the step, the history row, until ``t_end``, a failure, or as many
steps as the history block has rows. The solver calls it once per block
(hundreds of steps), not once per step: a call from Python with these
seventeen arguments costs 2-3 us (the physics NamedTuple alone about 1 us),
more than half of a whole quartic step at 1000 cells.

How the roles reach the driver, and why so: :func:`advance` calls generic
functions (``primitives(p, ...)``, ...) that numba resolves through
``@overload`` to the functions registered for the type of ``p``, once per
system at compile time, so each call is inlined as if written in place. The
alternatives, measured with numba 0.68 on this machine: a jitted function
passed as an argument, or closed over by a factory ``make_step(flux, ...)``,
cannot be cached (numba refuses, "dynamic globals", or misses the cache in
every new process and adds an index entry each time: the whole compilation,
4-16 s per system here, in every process); a first-class ``FunctionType``
argument caches, but unboxing one from Python costs about 40 us per call
(a whole Burgers step at 3200 cells takes 20 us) and its calls are
indirect, never inlined.

Caching: numba keys a cached function by its own source file only, while
:data:`step` inlines code from every module of this package and from
:mod:`pmbench.models.fluxes`. So the entry points close over
:data:`SOURCE_STAMP`, a hash of those files, which numba puts in the cache
key: an edit anywhere recompiles them (one new cache entry per edit and
system). Functions they inline are therefore not cached themselves, unless
all they call lives in their own file (a stale cached callee would survive
the recompilation).
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

from numba import njit, types
from numba.extending import overload

import pmbench.models.fluxes

from . import status as st
from .boundaries import PERIODIC, count_flags, fill_ghosts, mirror_flags

MAX_ATTEMPTS = 3
ROLES = ("primitives", "reconstruct", "face_fluxes", "update", "max_speed")
_SYSTEMS: dict[type, dict] = {}


SOURCE_FILES = tuple(sorted(Path(__file__).parent.glob("*.py"))) + (Path(pmbench.models.fluxes.__file__),)


def source_stamp(files=SOURCE_FILES) -> str:
    """A hash of the names and contents of ``files``."""
    digest = hashlib.sha256()
    for path in files:
        digest.update(Path(path).name.encode())
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()


SOURCE_STAMP = source_stamp()


def register(physics: type, **roles) -> None:
    """Declare the numba functions that fill the roles for systems of type ``physics``."""
    if set(roles) != set(ROLES):
        raise TypeError(f"a system registers exactly the roles {ROLES}, got {sorted(roles)}")
    _SYSTEMS[physics] = roles


def _generic(role: str):
    def generic(p, *args):
        raise TypeError(f"{role} is called from numba kernels only")

    generic.__name__ = generic.__qualname__ = role

    @overload(generic, jit_options={"error_model": "numpy"})
    def _resolve(p, *args):
        if isinstance(p, types.BaseNamedTuple) and p.instance_class in _SYSTEMS:
            impl = _SYSTEMS[p.instance_class][role]
            return lambda p, *args: impl(p, *args)
        return None

    return generic


primitives = _generic("primitives")
reconstruct = _generic("reconstruct")
face_fluxes = _generic("face_fluxes")
update = _generic("update")
max_speed = _generic("max_speed")


@njit(error_model="numpy")
def advance(p, U, Unew, W, WL, WR, F, low, dt, dx, limiter, order, left, right, sign, inflow, out):
    """Advance U (m x N, two ghost cells each side) by dt into Unew; add
    dt (F_left - F_right) to ``inflow[:m]`` and dt times the step's sources to
    ``inflow[m:]``; fill ``out`` (see :mod:`.status`)."""
    m, N = U.shape
    if (N < 6 or Unew.shape != U.shape or W.shape != U.shape or WL.shape != U.shape
            or WR.shape != U.shape or F.shape[0] != m or F.shape[1] < N - 1 or low.shape[0] < N
            or sign.shape[0] < m or inflow.shape[0] < m or out.shape[0] < st.OUT_TOTALS + inflow.shape[0]):
        return st.BAD_SHAPE
    fill_ghosts(U, left, right, sign)
    primitives(p, U, W)
    lam = dt / dx
    flag = 0 if order == 2 else 1
    for i in range(N):
        low[i] = flag
    code = st.OK
    for attempt in range(MAX_ATTEMPTS):
        mirror_flags(low, left, right)
        reconstruct(p, U, W, WL, WR, low, lam, limiter)
        face_fluxes(p, WL, WR, F, left, right)
        if left == PERIODIC:
            for v in range(m):
                F[v, N - 2] = F[v, 2]
        before = count_flags(low)
        code = update(p, U, Unew, F, low, lam, dx, left, out)
        if code == st.OK or order != 2 or count_flags(low) == before:
            break
    if code != st.OK:
        return code
    for v in range(m):
        inflow[v] += dt * (F[v, 2] - F[v, N - 2])
    for v in range(m, inflow.shape[0]):
        inflow[v] += dt * out[st.OUT_TOTALS + v]
    out[st.OUT_DEMOTED] = count_flags(low) if order == 2 else 0
    return st.OK


@njit(error_model="numpy")
def run_steps(p, U, Unew, W, WL, WR, F, low, dx, limiter, order, left, right, sign, inflow, out, clock, rows,
              max_steps, dt_collapse):
    """Up to ``rows.shape[0]`` steps from ``clock[CLOCK_T]`` towards ``clock[CLOCK_T_END]``
    (``clock``: see :mod:`.status`); after the i-th, ``rows[i] = (t, totals,
    inflows, sources)`` (``inflow``: see :func:`advance`). An adaptive dt below ``dt_collapse``, or one that would need
    more than ``max_steps`` steps in all, stops it (DT_COLLAPSED,
    TOO_MANY_STEPS), as does a failed step (its status). U holds the last
    valid state on return, Unew is scratch."""
    m = U.shape[0]
    if rows.shape[1] < 1 + m + inflow.shape[0] or clock.shape[0] < st.CLOCK_SIZE:
        return st.BAD_SHAPE
    t = clock[st.CLOCK_T]
    t_end = clock[st.CLOCK_T_END]
    fixed_dt = clock[st.CLOCK_DT_FIXED]
    cur = U
    nxt = Unew
    code = st.OK
    taken = 0
    for i in range(rows.shape[0]):
        if t >= t_end:
            break
        smax = clock[st.CLOCK_SPEED]
        dt = fixed_dt if fixed_dt > 0 else (clock[st.CLOCK_CFL] * dx / smax if smax > 0 else math.inf)
        last = t + dt * (1.0 + 1e-9) >= t_end  # no sliver of a last step
        if last:
            dt = t_end - t
        clock[st.CLOCK_DT] = dt
        if not last and fixed_dt == 0 and dt < dt_collapse:
            code = st.DT_COLLAPSED
            break
        if not last and clock[st.CLOCK_STEPS] + (t_end - t) / dt > max_steps:
            code = st.TOO_MANY_STEPS
            break
        code = advance(p, cur, nxt, W, WL, WR, F, low, dt, dx, limiter, order, left, right, sign, inflow, out)
        if code != st.OK:
            break
        cur, nxt = nxt, cur
        taken += 1
        t = t_end if last else t + dt
        clock[st.CLOCK_T] = t
        clock[st.CLOCK_CFL_MAX] = max(clock[st.CLOCK_CFL_MAX], dt * smax / dx)
        clock[st.CLOCK_STEPS] += 1
        clock[st.CLOCK_SPEED] = out[st.OUT_SPEED]
        clock[st.CLOCK_DEMOTED] += out[st.OUT_DEMOTED]
        rows[i, 0] = t
        for v in range(m):
            rows[i, 1 + v] = out[st.OUT_TOTALS + v]
        for v in range(inflow.shape[0]):
            rows[i, 1 + m + v] = inflow[v]
    if taken % 2 == 1:
        U[:, :] = cur
    return code


def _entry_points(stamp: str):
    @njit(cache=True, error_model="numpy")
    def march(p, U, Unew, W, WL, WR, F, low, dx, limiter, order, left, right, sign, inflow, out, clock, rows,
              max_steps, dt_collapse):
        """:func:`run_steps` (compiled and cached once per system)."""
        stamp  # noqa: B018 -- a closure constant, so part of numba's cache key
        return run_steps(p, U, Unew, W, WL, WR, F, low, dx, limiter, order, left, right, sign, inflow, out,
                         clock, rows, max_steps, dt_collapse)

    @njit(cache=True, error_model="numpy")
    def step(p, U, Unew, W, WL, WR, F, low, dt, dx, limiter, order, left, right, sign, inflow, out):
        """One :func:`advance` (for timing the step alone)."""
        stamp  # noqa: B018
        return advance(p, U, Unew, W, WL, WR, F, low, dt, dx, limiter, order, left, right, sign, inflow, out)

    @njit(cache=True, error_model="numpy")
    def speed(p, U, left):
        """The largest wave speed of U (for the first time step)."""
        stamp  # noqa: B018
        return max_speed(p, U, left)

    return march, step, speed


march, step, speed = _entry_points(SOURCE_STAMP)
