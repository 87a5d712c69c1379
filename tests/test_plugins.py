"""Plugin loading from the three places, and plugins that are left out."""

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from pmbench import hookspecs
from pmbench.registry import DEFAULT_PLUGINS, build_plugin_manager, collect, load_registry, local_module_name

GOOD = '''
import numpy as np
import pmbench

class Copy(pmbench.Solver):
    name = "{name}"
    family = "test"
    equations = ("scalar",)
    parameters = {{}}
    def solve(self, case, n):
        x = np.linspace(*case.domain.x, n)
        return pmbench.Result(t=case.run.t_end, x=x, fields=pmbench.exact(case, x))

@pmbench.hookimpl
def pmbench_register_solvers(register):
    register(Copy())
'''
BROKEN = "import pmbench\nraise RuntimeError('this plugin is broken on purpose')\n"
MISSPELLED = '''
import pmbench

@pmbench.hookimpl
def pmbench_register_solver(register):   # missing the final s
    pass
'''
BAD_SIGNATURE = '''
import pmbench

@pmbench.hookimpl
def pmbench_register_solvers(reg, extra):
    pass
'''
EXITS = "import sys\nsys.exit(3)\n"
CASES = '''
import pmbench

@pmbench.hookimpl
def pmbench_register_cases(register):
    register({"name": "my-case", "title": "Mine", "equations": "scalar",
              "domain": {"x": [0.0, 1.0], "boundary": "outflow"},
              "initial": {"kind": "riemann", "x0": 0.5, "left": {"u": 1.0}, "right": {"u": 0.0}},
              "run": {"t_end": 0.1, "resolutions": [10]}})
    register({"name": "bad-case", "title": "Bad", "equations": "scalar"})
'''


@pytest.fixture
def plugin_dir(tmp_path):
    d = tmp_path / "myplugins"
    d.mkdir()
    (d / "good.py").write_text(GOOD.format(name="local-copy"))
    (d / "broken.py").write_text(BROKEN)
    (d / "misspelled.py").write_text(MISSPELLED)
    (d / "badsig.py").write_text(BAD_SIGNATURE)
    (d / "exits.py").write_text(EXITS)
    (d / "cases_plugin.py").write_text(CASES)
    (d / "_private.py").write_text(BROKEN)  # not a plugin: starts with '_'
    return d


def test_local_folder_loads_good_and_reports_bad_in_one_line_each(plugin_dir):
    reg = load_registry([str(plugin_dir)], refresh=True)
    assert "local-copy" in reg.solvers
    assert "my-case" in reg.cases
    problems = "\n".join(reg.problems)
    for name in ("broken.py", "misspelled.py", "badsig.py", "exits.py"):
        lines = [p for p in reg.problems if name in p]
        assert len(lines) == 1, (name, reg.problems)
        assert "left out" in lines[0] and "\n" not in lines[0]
    assert "this plugin is broken on purpose" in problems
    assert "pmbench_register_solver" in problems  # the misspelled hook is named
    assert "bad-case" not in reg.cases and any("a case from plugin" in p for p in reg.problems)
    assert "_private" not in problems
    # the built-ins still load beside them
    assert "sod" in reg.cases


def test_env_variable_and_path_order(plugin_dir, tmp_path, monkeypatch):
    other = tmp_path / "other"
    other.mkdir()
    (other / "second.py").write_text(GOOD.format(name="env-copy"))
    monkeypatch.setenv("PMBENCH_PLUGINS", str(other))
    reg = load_registry([str(plugin_dir / "good.py")], refresh=True)
    assert {"env-copy", "local-copy"} <= set(reg.solvers)
    assert not any("broken" in p for p in reg.problems)  # only good.py was named


def test_duplicate_solver_name_is_left_out(tmp_path):
    d = tmp_path / "dups"
    d.mkdir()
    (d / "a.py").write_text(GOOD.format(name="same-name"))
    (d / "b.py").write_text(GOOD.format(name="same-name"))
    reg = load_registry([str(d)], refresh=True)
    assert "same-name" in reg.solvers
    assert sum("same-name" in p and "already registered" in p for p in reg.problems) == 1


def test_entry_point_plugins_load(tmp_path, monkeypatch):
    site = tmp_path / "site"
    site.mkdir()
    (site / "pmbench_ep_example.py").write_text(GOOD.format(name="ep-copy"))
    dist = site / "pmbench_ep_example-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: pmbench-ep-example\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[pmbench]\nexample = pmbench_ep_example\n")
    (site / "pmbench_ep_broken.py").write_text(BROKEN)
    dist2 = site / "pmbench_ep_broken-1.0.dist-info"
    dist2.mkdir()
    (dist2 / "METADATA").write_text("Metadata-Version: 2.1\nName: pmbench-ep-broken\nVersion: 1.0\n")
    (dist2 / "entry_points.txt").write_text("[pmbench]\nbroken = pmbench_ep_broken\n")
    monkeypatch.syspath_prepend(str(site))
    pm, problems = build_plugin_manager(())
    reg = collect(pm, problems)
    assert "ep-copy" in reg.solvers
    assert sum("pmbench_ep_broken" in p and "failed to import" in p for p in reg.problems) == 1


def test_builtin_plugins_come_first_and_load_cleanly(plugin_dir):
    pm, problems = build_plugin_manager([str(plugin_dir / "good.py")], entry_points=False)
    assert not problems
    names = [name for name, _ in pm.list_name_plugin()]  # registration order
    assert names[: len(DEFAULT_PLUGINS)] == list(DEFAULT_PLUGINS)
    assert names[-1].startswith("local:")
    reg = collect(pm, problems)
    assert {"characteristics", "conservative-particles", "mls-shallow-water", "sph", "fv-reference"} <= set(reg.solvers)
    # solvers are registered in load order: built-ins before the local plugin
    assert list(reg.solvers)[-1] == "local-copy"


def test_every_hook_is_documented_and_tested():
    """Each hookspec appears in the README and is implemented by a plugin that
    some test loads (datasette's meta-test); this test's own text does not count."""
    import inspect

    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text()
    own = inspect.getsource(test_every_hook_is_documented_and_tested)
    tests = "\n".join(p.read_text() for p in Path(__file__).parent.rglob("*.py")).replace(own, "")
    hooks = sorted(name for name in dir(hookspecs) if name.startswith("pmbench_"))
    assert hooks, "no hookspecs found"
    for h in hooks:
        assert h in readme, f"{h} is not documented in README.md"
        implemented = re.findall(r"@pmbench\.hookimpl\s+def " + h + r"\(", tests)
        assert implemented, f"no test plugin implements {h}"


def test_numba_cache_works_for_local_plugin_files(tmp_path):
    """A local plugin with @njit(cache=True) compiles once: the first process
    saves the kernel into pmbench's cache folder (nothing beside the plugin
    file), the second loads it from there instead of compiling (numba's own
    cache log says which)."""
    d = tmp_path / "nb"
    d.mkdir()
    (d / "kernel_plugin.py").write_text(textwrap.dedent('''
        import numpy as np
        from numba import njit
        import pmbench

        @njit(cache=True)
        def double(a):
            return 2.0 * a

        @pmbench.hookimpl
        def pmbench_register_cases(register):
            double(np.ones(3))
    '''))
    cache = tmp_path / "kernels"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "NUMBA_DEBUG_CACHE": "1"}
    code = (f"from pmbench.registry import load_registry; r = load_registry([{str(d)!r}]); "
            "assert not [p for p in r.problems if 'kernel_plugin' in p], r.problems")
    logs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300,
                           check=True).stdout for _ in range(2)]
    mine = [[line for line in log.splitlines() if "kernel_plugin.double" in line] for log in logs]
    assert any("data saved" in line for line in mine[0]), logs[0][-2000:]
    assert any("data loaded" in line for line in mine[1]), logs[1][-2000:]
    assert not any("data saved" in line for line in mine[1]), "the second process compiled again"
    assert list(cache.rglob("kernel_plugin.double-*.nbi")), "the kernel is not in pmbench's cache folder"
    assert not (d / "__pycache__").exists() or not list((d / "__pycache__").glob("*.nb*"))


def test_local_module_names_are_stable_across_processes_and_distinct_per_file(tmp_path):
    """numba's cache finds a kernel again only if its module has the same name
    in every process: the name depends on the file's path alone."""
    a, b = tmp_path / "a" / "plug.py", tmp_path / "b" / "plug.py"
    for p in (a, b):
        p.parent.mkdir()
        p.write_text("")
    code = f"from pmbench.registry import local_module_name; from pathlib import Path; print(local_module_name(Path({str(a)!r})))"
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert other.stdout.strip() == local_module_name(a)
    assert local_module_name(a) != local_module_name(b)
    assert local_module_name(a).isidentifier()
