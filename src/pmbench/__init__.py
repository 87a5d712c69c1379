"""pmbench: verification and benchmark harness for particle methods for 1D conservation laws.

The public Python API (a contract: these names stay):

* :func:`load_registry` — the solvers and cases of every plugin, built once;
* :func:`solvers`, :func:`cases` — what the loaded plugins registered;
* :func:`load_case` — a case from a name, a TOML path or a dict;
* :func:`solve` — one run, timed, failures captured;
* :func:`exact` — the exact solution of a case at points x;
* :func:`errors` — every metric of a result;
* :func:`convergence` — errors against n with the fitted order;
* :class:`Result`, :class:`Solver`, :class:`Param`, :data:`hookimpl`,
  :func:`check_time` — for plugins.

``plugin_paths`` (files or folders of plugins, added to ``PMBENCH_PLUGINS``)
is taken only here, where a registry is built; everything below receives the
registry.
"""

from __future__ import annotations

from . import kernel_cache

kernel_cache.configure()  # before any numba kernel is compiled or loaded

from ._version import __version__  # noqa: E402

from .case import Case, CaseError  # noqa: E402
from .hookspecs import hookimpl  # noqa: E402
from .params import Param, ParameterError  # noqa: E402
from .result import Result  # noqa: E402
from .runtime import check_time  # noqa: E402
from .solver import Solver  # noqa: E402

__all__ = [
    "Case", "CaseError", "Param", "ParameterError", "Result", "Solver", "hookimpl", "check_time",
    "load_registry", "solvers", "cases", "load_case", "solve", "exact", "errors", "convergence", "__version__",
]


def load_registry(plugin_paths=None):
    """The :class:`~pmbench.registry.Registry` of the built-in plugins, the
    entry points, ``PMBENCH_PLUGINS`` and ``plugin_paths`` (built once per process)."""
    from .registry import load_registry as _load

    return _load(plugin_paths)


def solvers(plugin_paths=None) -> dict:
    """``{name: solver}`` of every loaded plugin."""
    return dict(load_registry(plugin_paths).solvers)


def cases(plugin_paths=None) -> dict:
    """``{name: Case}`` of the standard cases and those plugins register."""
    return dict(load_registry(plugin_paths).cases)


def load_case(source, plugin_paths=None) -> Case:
    """A case from a registered name, a path to a TOML file, or a dict with the structure of one."""
    return load_registry(plugin_paths).case(source)


def solve(case, solver, n: int, *, plugin_paths=None, **params) -> Result:
    """Run ``solver`` on ``case`` with n particles/cells (names or objects).

    The case's ``[solver.<name>]`` overrides apply, then ``params``; the
    solver is warmed up first so ``result.wall_s`` excludes compilation.
    Keywords ``warmup``, ``timeout`` and ``variant`` steer the run."""
    from .runner import solve as _solve

    return _solve(load_registry(plugin_paths), case, solver, n, **params)


def exact(case, x, t=None, plugin_paths=None) -> dict:
    """The exact primitive fields of a case (object, name, path or dict) at
    points x and time t (default: the case's ``t_end``)."""
    from .exact_solutions import sample

    return sample(load_case(case, plugin_paths), x, t)


def errors(case, result, exclude: float = 0.0, plugin_paths=None) -> dict:
    """``l1_/l2_/linf_<field>``, ``drift_<total>`` and the diagnostics of a result."""
    from .metrics import errors as _errors

    return _errors(load_case(case, plugin_paths), result, exclude=exclude)


def convergence(case, solver, ns=None, *, plugin_paths=None, **params):
    """A DataFrame, one row per n; ``attrs["order"]`` holds the fitted L1 order per field."""
    from .runner import convergence as _convergence

    return _convergence(load_registry(plugin_paths), case, solver, ns, **params)
