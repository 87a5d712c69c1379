"""The README's promises: its two commands, the example plugin it shows."""

import re
from pathlib import Path


import pmbench

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
EXAMPLE = ROOT / "examples" / "rusanov_plugin.py"


def _blocks(lang):
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


def test_readme_starts_with_the_two_commands_and_ci_runs_the_second():
    sh = _blocks("sh")
    assert "pmbench run --all" in sh[0] and "pip install" in sh[0]
    assert "pytest" in sh[1] and "[test]" in sh[1]
    # the two commands come before any other content of substance
    head = README.split("---", 1)[0]
    assert sh[0] in head and sh[1] in head
    ci = (ROOT / ".ci" / "run").read_text()
    # CI proves the first contact: command 1, then exactly command 2, in one checkout
    assert sh[0].strip() in ci and sh[1].strip() in ci
    assert ci.index(sh[0].strip()) < ci.index(sh[1].strip())


def test_readme_shows_the_example_plugin_verbatim():
    assert EXAMPLE.read_text() in _blocks("python")[0] + "\n" or EXAMPLE.read_text().strip() == _blocks("python")[0].strip()


def test_the_example_plugin_loads_and_converges_on_a_shock():
    reg = pmbench.solvers([str(EXAMPLE)])
    assert "rusanov-example" in reg
    res = pmbench.solve("burgers-shock", "rusanov-example", 200, plugin_paths=[str(EXAMPLE)])
    assert res.ok
    err = pmbench.errors("burgers-shock", res)
    # first-order Rusanov smears the unit shock over O(sqrt(steps)) cells at worst;
    # its L1 is at most a few cells' width times the jump: L1 <= 10 dx = 0.1
    dx = 2.0 / 200
    assert 0 < err["l1_u"] < 10 * dx
    # the scheme is conservative: with outflow ends the flux f(1) - f(0) = 1/2 enters
    assert abs(err["drift_mass"]) < 1e-12
