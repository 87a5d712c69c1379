"""The build identity of a results directory: what produced its rows, where
and when (``meta.json`` beside the CSV files). Rows are reused on a re-run only
when the build matches (:func:`build_id`), so rows from other code or another
machine are never mixed with new ones; the report shows it as its header."""

from __future__ import annotations

import datetime
import json
import os
import platform
import subprocess
from pathlib import Path

from ._version import __version__

META_FILE = "meta.json"


def _git_commit() -> str:
    """The commit of pmbench's own source (an editable install, or a run from its checkout)."""
    here = Path(__file__).resolve().parent
    places = [here]
    if (Path.cwd() / "src" / "pmbench").is_dir():
        places.append(Path.cwd())
    for where in places:
        try:
            out = subprocess.run(["git", "-C", str(where), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                                 text=True, timeout=5)
            if out.returncode != 0 or not out.stdout.strip():
                continue
            dirty = subprocess.run(["git", "-C", str(where), "status", "--porcelain", "--untracked-files=no"],
                                   capture_output=True, text=True, timeout=5).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            continue
        return out.stdout.strip() + (" (with uncommitted changes)" if dirty else "")
    return ""


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def collect(command: str | None, cases: dict | None = None) -> dict:
    import numba
    import numpy

    return {
        "pmbench": __version__,
        "commit": _git_commit(),
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "machine": f"{_cpu()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "numba": numba.__version__,
        "numpy": numpy.__version__,
        "command": command or "",
        "cases": cases or {},
    }


BUILD_KEYS = ("pmbench", "commit", "machine", "python", "numba", "numpy")


def build_id(info: dict) -> tuple:
    """What must match for stored rows to be comparable with new ones: the
    code (version and commit), the machine and the numerical stack."""
    return tuple(info.get(k, "") for k in BUILD_KEYS)


def case_info(case) -> dict:
    return {"title": case.title, "purpose": case.purpose, "equations": case.equations, "t_end": case.run.t_end,
            "x": list(case.domain.x), "fields": list(case.fields), "totals": list(case.system.conserved)}


def save(out_dir, meta: dict) -> None:
    from .atomic import atomic_write_text

    atomic_write_text(Path(out_dir) / META_FILE, json.dumps(meta, indent=1, sort_keys=True))


def load(out_dir) -> dict | None:
    path = Path(out_dir) / META_FILE
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def same_build(info: dict | None, current: dict | None = None) -> bool:
    """Whether rows recorded under ``info`` came from this code on this machine."""
    return info is None or build_id(info) == build_id(current or collect(None))
