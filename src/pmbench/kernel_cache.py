"""Where numba keeps the compiled kernels: a folder of pmbench's own, never
beside the installed code.

numba's ``cache=True`` writes ``.nbi``/``.nbc`` files into the ``__pycache__``
folder next to each module by default. Inside an installed package that is
wrong twice over: a read-only site-packages cannot cache at all, and the
leftover folders survive ``pip uninstall`` (turning ``site-packages/pmbench``
into a namespace package that shadows a later editable install). So pmbench
points numba at one cache folder before anything is compiled
(:func:`configure`, called when ``pmbench`` is imported, so it covers the
built-in families and users' folder plugins alike):

1. ``NUMBA_CACHE_DIR`` when the user set it;
2. else ``PMBENCH_CACHE_DIR``/``numba``;
3. else the per-user cache folder, ``platformdirs.user_cache_dir("pmbench")``
   + ``/numba`` (``~/.cache/pmbench/numba`` on Linux);
4. if none of these is writable, a temporary folder for this process (kernels
   compile once per run, with one warning line); if not even that, caching
   is off (one warning line), and pmbench still runs.

The choice is written to the environment (``NUMBA_CACHE_DIR``, and
``NUMBA_CACHE_LOCATOR_CLASSES=UserProvidedCacheLocator`` so numba never falls
back to ``__pycache__``), which worker processes inherit. Clear the cache with
``pmbench cache clear`` (or delete the folder ``pmbench cache`` prints).
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

LOCATOR = "UserProvidedCacheLocator"
_state: dict = {"dir": None, "note": ""}


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
        return True
    except OSError:
        return False


def default_cache_root() -> Path | None:
    """``PMBENCH_CACHE_DIR`` or the per-user cache folder of pmbench (None if it cannot be named)."""
    if os.environ.get("PMBENCH_CACHE_DIR"):
        return Path(os.environ["PMBENCH_CACHE_DIR"]).expanduser()
    try:
        import platformdirs

        return Path(platformdirs.user_cache_dir("pmbench", appauthor=False))
    except Exception:  # no home directory, no passwd entry: fall through to a temporary folder
        return None


def _chosen() -> tuple[Path | None, str]:
    """The cache folder and, if it is not the permanent one, why (one line)."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    candidates = []
    if user:
        candidates.append(Path(user).expanduser())
    else:
        root = default_cache_root()
        if root is not None:
            candidates.append(root / "numba")
    for path in candidates:
        if _writable(path):
            return path, ""
    where = str(candidates[0]) if candidates else "no per-user cache folder"
    try:
        tmp = Path(tempfile.mkdtemp(prefix="pmbench-numba-"))
        return tmp, f"the kernel cache ({where}) is not writable; compiled kernels last for this run only ({tmp})"
    except OSError:
        return None, f"no writable folder for compiled kernels ({where}); numba caching is off"


def _disable_numba_caching() -> None:
    """Make ``@njit(cache=True)`` compile without caching (no writable folder anywhere)."""
    from numba.core import dispatcher

    dispatcher.Dispatcher.enable_caching = lambda self: None


def configure() -> Path | None:
    """Point numba at pmbench's kernel cache (idempotent); returns the folder, or None if caching is off."""
    if _state["dir"] is not None or _state["note"]:
        return _state["dir"]
    path, note = _chosen()
    if path is not None:
        os.environ["NUMBA_CACHE_DIR"] = str(path)
        os.environ["NUMBA_CACHE_LOCATOR_CLASSES"] = LOCATOR
        if "numba" in sys.modules:  # imported before pmbench: make numba read the new settings
            from numba.core import config

            config.reload_config()
    else:
        _disable_numba_caching()
    _state["dir"], _state["note"] = path, note
    if note:
        print(f"pmbench: {note}", file=sys.stderr)
    return path


def cache_dir() -> Path | None:
    return configure()


def clear() -> int:
    """Delete every compiled kernel in the cache folder; returns the number of files removed."""
    path = configure()
    if path is None or not path.exists():
        return 0
    count = sum(1 for p in path.rglob("*") if p.is_file())
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True, exist_ok=True)
    return count
