import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures"
TEST_SOLVERS = FIXTURES / "solvers"


@pytest.fixture
def test_solvers_path():
    """The folder of the harness-test solvers, for --plugins / plugin_paths."""
    return str(TEST_SOLVERS)


def run_cli(*args, cwd=None, env=None, timeout=600):
    """Run ``python -m pmbench.cli ...`` in a subprocess; returns CompletedProcess."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-m", "pmbench.cli", *map(str, args)], cwd=cwd or ROOT,
                          env=full_env, capture_output=True, text=True, timeout=timeout)
