"""Figures are not drawn again when nothing they show has changed.

Each figure job has a key: the SHA-256 of the report's own code, the
builder's name, its arguments (tables by their CSV text) and, for figures
drawn from stored profiles, the size and modification time of every profile
file its rows name. ``figures/keys.json`` maps each figure to the key it was
drawn with; a rebuild reuses ``figures/<name>.png`` when the key matches."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pandas as pd

from ..atomic import atomic_write_text

KEYS_FILE = "keys.json"
_CODE: list[str] = []


def _code_version() -> str:
    if not _CODE:
        import matplotlib

        h = hashlib.sha256(matplotlib.__version__.encode())
        for p in sorted(Path(__file__).parent.glob("*.py")):
            h.update(p.name.encode() + p.read_bytes())
        _CODE.append(h.hexdigest())
    return _CODE[0]


def _canon(x):
    if isinstance(x, pd.DataFrame):
        return ["frame", x.to_csv(index=False)]
    if hasattr(x, "colors") and isinstance(getattr(x, "colors"), dict):  # a Palette
        return ["palette", sorted(x.colors.items())]
    if isinstance(x, dict):
        return ["dict", [[str(k), _canon(v)] for k, v in sorted(x.items(), key=lambda kv: str(kv[0]))]]
    if isinstance(x, (list, tuple)):
        return [_canon(v) for v in x]
    if isinstance(x, float):
        return repr(x)
    return repr(x)


def _profile_stats(out_dir: Path, args) -> list:
    from ..store import PROFILE_DIR, ResultStore

    stats = []
    for a in args:
        if isinstance(a, pd.DataFrame) and {"case", "solver", "n"} <= set(a.columns):
            named = a[[c for c in ("case", "solver", "variant", "n") if c in a.columns]]  # what names a profile
            for row in named.to_dict("records"):
                p = out_dir / PROFILE_DIR / ResultStore.profile_name(row)
                try:
                    st = p.stat()
                    stats.append([str(p.relative_to(out_dir)), st.st_size, st.st_mtime_ns])
                except OSError:
                    stats.append([str(p.relative_to(out_dir)), None, None])
    return sorted(stats)


def job_key(out_dir, builder: str, args, kwargs, profiles: bool) -> str:
    out_dir = Path(out_dir)
    what = [_code_version(), builder, _canon(list(args)), _canon(dict(kwargs))]
    if profiles:
        what.append(_profile_stats(out_dir, args))
    return hashlib.sha256(json.dumps(what, default=str).encode()).hexdigest()


class FigureCache:
    def __init__(self, out_dir):
        self.dir = Path(out_dir) / "figures"
        try:
            self.keys = json.loads((self.dir / KEYS_FILE).read_text())
        except (OSError, ValueError):
            self.keys = {}
        if not isinstance(self.keys, dict):
            self.keys = {}

    def get(self, name: str, key: str) -> bytes | None:
        if self.keys.get(name) != key:
            return None
        try:
            return (self.dir / f"{name}.png").read_bytes()
        except OSError:
            return None

    def save(self, keys: dict) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.dir / KEYS_FILE, json.dumps(keys, indent=0, sort_keys=True))
