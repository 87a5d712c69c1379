"""A non-editable install in a read-only site-packages: nothing is written
beside the installed code, and a second run reuses the kernels compiled by
the first from pmbench's own cache folder; with no writable cache anywhere
pmbench still runs (caching off, one warning line)."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT


def _can_mount_read_only(path: Path) -> bool:
    if os.geteuid() != 0:
        return True  # chmod makes it read-only for an ordinary user
    if not shutil.which("unshare"):
        return False
    probe = subprocess.run(["unshare", "-m", "sh", "-c",
                            f"mount --bind {path} {path} && mount -o remount,bind,ro {path} {path} && ! touch {path}/.w"],
                           capture_output=True, timeout=30)
    return probe.returncode == 0


def _read_only(cmd: list[str], site: Path) -> list[str]:
    """The command run with ``site`` read-only (a private read-only bind mount for root, chmod otherwise)."""
    if os.geteuid() != 0:
        return cmd
    inner = " ".join(shlex.quote(c) for c in cmd)
    return ["unshare", "-m", "sh", "-c",
            f"mount --bind {site} {site} && mount -o remount,bind,ro {site} {site} && exec {inner}"]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    target = tmp_path_factory.mktemp("site")
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                           "--target", str(target), str(ROOT)], capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        pytest.fail(f"pip install --target failed: {proc.stderr[-2000:]}")
    if not _can_mount_read_only(target):
        pytest.skip("cannot make a folder read-only here (root without mount namespaces)")
    if os.geteuid() != 0:
        for p in target.rglob("*"):
            p.chmod(p.stat().st_mode & ~0o222)
    return target


def _run(site: Path, home: Path, out: Path, extra_env=None):
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PMBENCH_CACHE_DIR", "XDG_CACHE_HOME",
                                                             "NUMBA_CACHE_LOCATOR_CLASSES", "PMBENCH_PLUGINS")}
    env.update(HOME=str(home), PYTHONPATH=str(site), **(extra_env or {}))
    cmd = [sys.executable, "-c",
           "import sys, pmbench; assert pmbench.__file__.startswith(sys.argv[1]), pmbench.__file__; "
           "from pmbench.cli import main; sys.exit(main(sys.argv[2:]))",
           str(site), "run", "sod", "--n", "100", "--solver", "fv-reference", "--out", str(out),
           "--no-report", "--quiet", "--fresh", "--jobs", "1"]
    t0 = time.perf_counter()
    proc = subprocess.run(_read_only(cmd, site), cwd=out.parent, env=env, capture_output=True, text=True, timeout=600)
    return proc, time.perf_counter() - t0


def test_read_only_install_reuses_kernels_from_the_user_cache(site, tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    first, t_first = _run(site, home, tmp_path / "out1")
    assert first.returncode == 0, first.stderr
    second, t_second = _run(site, home, tmp_path / "out2")
    assert second.returncode == 0, second.stderr
    cached = list((home / ".cache" / "pmbench" / "numba").rglob("*.nbi"))
    assert cached, "no compiled kernel in ~/.cache/pmbench/numba"
    assert not list(site.rglob("*.nbi")) and not list(site.rglob("*.nbc")), "kernels were cached inside the package"
    # the first run compiles every fv-reference kernel it uses (seconds of LLVM work);
    # the second only loads them: its whole start-up and run must take well under half
    assert t_second < 0.5 * t_first, (t_first, t_second)


def test_no_writable_cache_anywhere_still_runs(site, tmp_path):
    """The cache folder and every temporary folder unwritable: numba caching is
    off, one warning line says so, and the run completes."""
    home = tmp_path / "home"
    home.mkdir()
    blocked = site / "no-cache-here"  # inside the read-only mount
    out = tmp_path / "out"
    env = {"NUMBA_CACHE_DIR": str(blocked), "TMPDIR": str(site)}
    code = ("import tempfile, sys; "
            "tempfile.mkdtemp = lambda *a, **k: (_ for _ in ()).throw(OSError('no temporary folder')); "
            "import pmbench; assert pmbench.__file__.startswith(sys.argv[1]); "
            "from pmbench.cli import main; sys.exit(main(sys.argv[2:]))")
    cmd = [sys.executable, "-c", code, str(site), "run", "burgers-shock", "--n", "50", "--solver", "fv-reference",
           "--out", str(out), "--no-report", "--quiet", "--jobs", "1"]
    full_env = {k: v for k, v in os.environ.items() if k not in ("PMBENCH_CACHE_DIR", "XDG_CACHE_HOME")}
    full_env.update(HOME=str(home), PYTHONPATH=str(site), **env)
    proc = subprocess.run(_read_only(cmd, site), cwd=tmp_path, env=full_env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    warnings = [line for line in proc.stderr.splitlines() if "caching is off" in line]
    assert len(warnings) == 1, proc.stderr
    assert (out / "results.csv").exists()
