"""The registry: the solvers and cases of every plugin, built once from the
plugin sources and then passed down (``registry.case(...)``,
``registry.solver(...)``).

Order: the built-in plugins (:data:`DEFAULT_PLUGINS`: the solver families in
``plugins/``, installed as ``pmbench_plugins``, and the standard cases), then
the entry points of installed packages in group ``pmbench``, then local
folders or files from ``--plugins PATH`` / ``PMBENCH_PLUGINS``
(``os.pathsep``-separated). Local files are imported with
``importlib.util.spec_from_file_location`` and entered in ``sys.modules``
under a stable name, so numba's ``cache=True`` works for them across
processes. A plugin that fails to import, or that implements a hook pmbench
does not define (found by ``check_pending``), is reported in one line and
left out; the rest still load.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.metadata
import importlib.util
import os
import sys
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import pluggy

from . import hookspecs
from .case import Case, CaseError, case_from_dict, load_case_file
from .solver import problem_with

DEFAULT_PLUGINS = (
    "pmbench.builtin_cases",
    "pmbench_plugins.characteristics",
    "pmbench_plugins.conservative_particles",
    "pmbench_plugins.mls_shallow_water",
    "pmbench_plugins.sph",
    "pmbench_plugins.fv_reference",
)
ENTRY_POINT_GROUP = "pmbench"
ENV_VAR = "PMBENCH_PLUGINS"


def _one_line(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}".strip().splitlines()
    return text[0] if text else type(exc).__name__


def _where(exc: BaseException) -> str:
    tb = traceback.extract_tb(exc.__traceback__)
    if tb:
        frame = tb[-1]
        return f" ({Path(frame.filename).name}:{frame.lineno})"
    return ""


def local_module_name(path: Path) -> str:
    """A stable module name for a local plugin file (same in every process)."""
    digest = hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:10]
    stem = "".join(c if c.isalnum() else "_" for c in path.stem)
    return f"pmbench_local_{stem}_{digest}"


def _import_file(path: Path):
    """Import a plugin file (or a package folder with __init__.py) as a real module."""
    if path.is_dir():
        init = path / "__init__.py"
        name = local_module_name(path)
        spec = importlib.util.spec_from_file_location(name, init, submodule_search_locations=[str(path)])
    else:
        name = local_module_name(path)
        spec = importlib.util.spec_from_file_location(name, path)
    if name in sys.modules:
        return sys.modules[name]
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    return module


def local_plugin_files(paths) -> list[Path]:
    """The plugin modules in the given files/folders: ``*.py`` files (not
    starting with '_') and package folders, sorted by name."""
    out = []
    for p in paths:
        p = Path(p)
        if p.is_file():
            out.append(p)
        elif p.is_dir():
            if (p / "__init__.py").exists():
                out.append(p)
                continue
            for child in sorted(p.iterdir()):
                if child.is_file() and child.suffix == ".py" and not child.name.startswith("_"):
                    out.append(child)
                elif child.is_dir() and (child / "__init__.py").exists() and not child.name.startswith(("_", ".")):
                    out.append(child)
        else:
            out.append(p)  # reported as missing when loaded
    return out


def env_plugin_paths() -> list[str]:
    value = os.environ.get(ENV_VAR, "")
    return [p for p in value.split(os.pathsep) if p.strip()]


def build_plugin_manager(plugin_paths=(), builtins=DEFAULT_PLUGINS, entry_points: bool = True):
    """A pluggy PluginManager with every plugin that loads; returns (pm, problems)."""
    pm = pluggy.PluginManager("pmbench")
    pm.add_hookspecs(hookspecs)
    problems: list[str] = []

    def add(obj, name, label):
        try:
            pm.register(obj, name=name)
        except Exception as exc:  # wrong hook signature, duplicate name ...
            problems.append(f"plugin {label} left out: {_one_line(exc)}")

    for modname in builtins:
        try:
            module = importlib.import_module(modname)
        except Exception as exc:
            problems.append(f"plugin {modname} left out: it failed to import ({_one_line(exc)}{_where(exc)})")
            continue
        add(module, modname, modname)

    if entry_points:
        for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
            try:
                obj = ep.load()
            except Exception as exc:
                problems.append(f"plugin {ep.name} (entry point {ep.value}) left out: it failed to import ({_one_line(exc)})")
                continue
            if pm.is_registered(obj):
                continue
            add(obj, f"entrypoint:{ep.name}", f"{ep.name} (entry point {ep.value})")

    for path in local_plugin_files(plugin_paths):
        if not path.exists():
            problems.append(f"plugin path {path} left out: it does not exist")
            continue
        try:
            module = _import_file(path)
        except BaseException as exc:  # a plugin's SystemExit must not end pmbench either
            if isinstance(exc, KeyboardInterrupt):
                raise
            problems.append(f"plugin {path} left out: it failed to import ({_one_line(exc)}{_where(exc)})")
            continue
        add(module, f"local:{path.resolve()}", str(path))

    while True:
        try:
            pm.check_pending()
            break
        except pluggy.PluginValidationError as exc:
            plugin = exc.plugin
            name = pm.get_name(plugin) or str(plugin)
            pm.unregister(plugin)
            label = name.removeprefix("local:")
            problems.append(f"plugin {label} left out: {exc}")
    return pm, problems


def collect(pm, problems=None, plugin_paths=()) -> "Registry":
    """Call each plugin's hooks, one plugin at a time, so a failing hook loses only that plugin's items."""
    reg = Registry(problems=list(problems or []), plugin_paths=tuple(plugin_paths))
    reg.plugin_names = [name for name, _ in pm.list_name_plugin()]

    for impl in pm.hook.pmbench_register_solvers.get_hookimpls():  # registration order: built-ins first
        label = impl.plugin_name.removeprefix("local:")

        def register(solver, _label=label):
            problem = problem_with(solver)
            if problem:
                reg.problems.append(f"a solver from plugin {_label} left out: {problem}")
                return
            if solver.name in reg.solvers:
                reg.problems.append(f"solver {solver.name} from plugin {_label} left out: the name is already registered")
                return
            reg.solvers[solver.name] = solver

        try:
            impl.function(register=register)
        except Exception as exc:
            reg.problems.append(f"plugin {label}: pmbench_register_solvers failed ({_one_line(exc)}{_where(exc)})")

    for impl in pm.hook.pmbench_register_cases.get_hookimpls():
        label = impl.plugin_name.removeprefix("local:")

        def register(item, _label=label):
            for case, problem in _cases_from(item):
                if problem:
                    reg.problems.append(f"a case from plugin {_label} left out: {problem}")
                elif case.name in reg.cases:
                    reg.problems.append(f"case {case.name} ({case.source}) from plugin {_label} left out: the name is already registered")
                else:
                    reg.cases[case.name] = case

        try:
            impl.function(register=register)
        except Exception as exc:
            reg.problems.append(f"plugin {label}: pmbench_register_cases failed ({_one_line(exc)}{_where(exc)})")
    return reg


def _cases_from(item):
    """Yield (case, problem) for a Case, dict, TOML path, or folder of TOML files."""
    if isinstance(item, Case):
        yield item, None
        return
    try:
        if isinstance(item, dict):
            yield case_from_dict(item), None
            return
        path = Path(item)
        if path.is_dir():
            for f in sorted(path.glob("*.toml")):
                try:
                    yield load_case_file(f), None
                except CaseError as exc:
                    yield None, str(exc)
            return
        yield load_case_file(path), None
    except CaseError as exc:
        yield None, str(exc)
    except TypeError as exc:
        yield None, f"cannot register {item!r} as a case ({exc})"


class UnknownName(LookupError):
    """A case or solver name that is not registered (one sentence)."""


@dataclass
class Registry:
    """The solvers and cases the loaded plugins provide, what went wrong while
    loading them, and the local plugin paths it was built from (so a worker
    process can build the same registry)."""

    solvers: dict = field(default_factory=dict)
    cases: dict = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    plugin_names: list[str] = field(default_factory=list)
    plugin_paths: tuple = ()

    def case(self, source) -> Case:
        """A Case from a Case, a dict shaped like a case file, a path to a TOML
        file, or a registered name."""
        if isinstance(source, Case):
            return source
        if isinstance(source, dict):
            return case_from_dict(source)
        text = str(source)
        if text in self.cases:
            return self.cases[text]
        if text.endswith(".toml") or os.path.sep in text or os.path.exists(text):
            return load_case_file(text)
        raise UnknownName(f"no case named '{text}' (known: {', '.join(sorted(self.cases)) or 'none'})")

    def solver(self, source):
        """A solver object from a registered name (an object is returned as it is)."""
        if not isinstance(source, str):
            return source
        if source in self.solvers:
            return self.solvers[source]
        raise UnknownName(f"no solver named '{source}' (known: {', '.join(sorted(self.solvers)) or 'none'})")

    def solvers_for(self, case, names=None) -> list:
        """The solvers (all, or those named) that run on a case, sorted by name."""
        from .solver import supports

        picked = [self.solver(n) for n in (names or sorted(self.solvers))]
        return [s for s in picked if supports(s, case)]


def resolved_plugin_paths(plugin_paths=None) -> tuple[str, ...]:
    """``PMBENCH_PLUGINS`` then ``plugin_paths``, as absolute paths without repeats."""
    paths: list[str] = []
    for p in [*env_plugin_paths(), *(plugin_paths or ())]:
        p = str(Path(p).resolve())
        if p not in paths:
            paths.append(p)
    return tuple(paths)


_CACHE: dict[tuple, Registry] = {}


def load_registry(plugin_paths=None, refresh: bool = False) -> Registry:
    """The registry of the built-in plugins, the entry points, ``PMBENCH_PLUGINS``
    and ``plugin_paths``; built once per process for each set of paths."""
    paths = resolved_plugin_paths(plugin_paths)
    if refresh or paths not in _CACHE:
        pm, problems = build_plugin_manager(paths)
        _CACHE[paths] = collect(pm, problems, paths)
    return _CACHE[paths]
