"""The shape of the code a newcomer reads: no import cycles in src/pmbench,
small modules, plugin paths only where a registry is built, and every
built-in solver's parameters checked before anything runs."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import pmbench
from conftest import ROOT, run_cli

SRC = ROOT / "src" / "pmbench"
MAX_LINES = 450
# where a registry is built: the public API, the CLI and its commands, the loader, a worker's start
PLUGIN_PATH_MODULES = {"__init__.py", "cli.py", "commands.py", "registry.py", "cluster.py", "runner/worker.py",
                       "runner/pool.py", "runner/matrix.py"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """Every module of the package this file imports, at the top or inside a function."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in modules}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in modules:
                    out.add(sub)
                elif target in modules:
                    out.add(target)
    out.discard(name)
    return out


def import_graph() -> dict[str, set[str]]:
    files = sorted(SRC.rglob("*.py"))
    modules = {_module_name(p) for p in files}
    return {_module_name(p): _imports(p, modules) for p in files}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles_in_the_package():
    graph = import_graph()
    assert "pmbench.runner.matrix" in graph and graph["pmbench.runner.matrix"], "the import walk found nothing"
    assert cycles(graph) == []


def test_no_module_is_oversized():
    big = []
    for root in (SRC, ROOT / "plugins"):
        for p in root.rglob("*.py"):
            lines = len(p.read_text().splitlines())
            if lines > MAX_LINES:
                big.append(f"{p.relative_to(ROOT)}: {lines} lines")
    assert not big, big


def test_plugin_paths_only_where_a_registry_is_built():
    where = {str(p.relative_to(SRC)) for p in SRC.rglob("*.py") if "plugin_paths" in p.read_text()}
    assert where, "plugin_paths appears nowhere"
    assert where <= PLUGIN_PATH_MODULES, sorted(where - PLUGIN_PATH_MODULES)


def _bad_value(spec):
    """A value the parameter does not admit, or None if every value of its type is admissible."""
    if spec.choices is not None:
        return "no-such-choice"
    if isinstance(spec.default, bool):
        return "maybe"
    if isinstance(spec.default, (int, float)):
        if spec.check is None:
            return "not-a-number"
        for candidate in (-1, 0, -1e9, 1e99):
            if spec.problem(type(spec.default)(candidate)):
                return str(candidate)
        return "not-a-number"
    return None


SOLVER_PARAMS = [(name, key) for name, s in sorted(pmbench.solvers().items())
                 for key in sorted(pmbench.solver.parameter_table(s))]


@pytest.mark.parametrize("solver,key", SOLVER_PARAMS, ids=[f"{s}.{k}" for s, k in SOLVER_PARAMS])
def test_a_bad_parameter_value_is_one_sentence_and_exit_2_before_anything_runs(solver, key, tmp_path):
    spec = pmbench.solver.parameter_table(pmbench.solvers()[solver])[key]
    bad = _bad_value(spec)
    if bad is None:
        pytest.skip(f"every string is a valid {key}")
    case = next(c for c in sorted(pmbench.cases()) if pmbench.solver.supports(pmbench.solvers()[solver], pmbench.cases()[c]))
    proc = run_cli("run", case, "--solver", solver, "--n", "8", "--param", f"{key}={bad}", "--out", tmp_path,
                   "--no-report", "--quiet", timeout=120)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and key in lines[0], proc.stderr
    assert not (tmp_path / "results.csv").exists()


def test_an_unknown_parameter_is_one_sentence_and_exit_2(tmp_path):
    proc = run_cli("run", "sod", "--param", "no_such_thing=1", "--out", tmp_path, "--no-report", "--quiet")
    assert proc.returncode == 2 and "no_such_thing" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


# what each third-party module an installed pmbench imports is part of; the core
# dependencies must cover everything outside an optional extra's modules
IMPORT_TO_DISTRIBUTION = {"numpy": "numpy", "numba": "numba", "pluggy": "pluggy", "pandas": "pandas",
                          "matplotlib": "matplotlib", "platformdirs": "platformdirs", "scipy": "scipy",
                          "llvmlite": "llvmlite", "PIL": "pillow", "cycler": "cycler"}
# hard requirements of a core dependency, so installed with it
TRANSITIVE = {"llvmlite": "numba", "pillow": "matplotlib", "cycler": "matplotlib"}
EXTRA_MODULES = {"distributed": "dask", "dask": "dask", "pytest": "test"}  # import name -> the extra providing it


def _core_dependencies() -> set[str]:
    import re
    import tomllib
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    return {re.split(r"[<>=!~\[; ]", d, maxsplit=1)[0].lower() for d in deps}


def _third_party_imports(path: Path) -> set[str]:
    import sys
    ours = {"pmbench", "pmbench_plugins", "pmbench_cases", "conftest"}
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                 else [node.module] if isinstance(node, ast.ImportFrom) and not node.level and node.module
                 else [])
        for name in names:
            top = name.split(".")[0]
            if top not in sys.stdlib_module_names and top not in ours:
                out.add(top)
    return out


def test_every_import_of_the_installed_code_is_a_declared_dependency():
    """A plain ``pip install .`` must be enough for ``pmbench run --all``: every
    third-party module imported by src/, plugins/ or cases/ is a core dependency,
    or belongs to an optional extra (dask, pytest) imported only where it is used."""
    core = _core_dependencies()
    missing = {}
    for folder in ("src/pmbench", "plugins", "cases"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            for top in _third_party_imports(path):
                if top in EXTRA_MODULES:
                    continue
                dist = IMPORT_TO_DISTRIBUTION.get(top, top)
                if dist not in core and TRANSITIVE.get(dist) not in core:
                    missing.setdefault(top, []).append(str(path.relative_to(ROOT)))
    assert not missing, f"imported but not in [project].dependencies: {missing}"
