"""The output directory of a run: ``results.csv`` (and ``stability.csv``,
``scaling.csv``), the stored profiles and ``meta.json``.

Nothing written half, nothing lost:

* every file is written atomically (temporary file, fsync, rename): a run
  killed at any moment leaves the old or the new file, never a part;
* each finished row is first appended to ``<file>.log`` (one JSON line, under
  an exclusive ``flock`` on ``.pmbench.lock``) and the CSV is rewritten from
  CSV + log at most every :data:`COMPACT_EVERY` seconds and at the end, so two
  ``pmbench run`` commands writing into one directory merge their rows;
* rows are reused by a re-run only when ``meta.json``'s build identity (code,
  machine, numerical stack: :mod:`pmbench.build`) matches this one; otherwise
  the directory's results start afresh (and the caller says so).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from . import build
from .atomic import atomic_write_bytes, atomic_write_csv, atomic_write_text  # noqa: F401  (re-exported)

FIRST_COLUMNS = [
    "case", "solver", "variant", "n", "status", "verdict", "reason", "t", "wall_s", "wall_s_min", "wall_s_spread",
    "repeats", "peak_mb", "steps", "particle_steps_per_s", "family", "equations", "params", "events",
]
KEY = ("case", "solver", "variant", "n", "params")
PROFILE_DIR = "profiles"
LOCK_FILE = ".pmbench.lock"
COMPACT_EVERY = 2.0
RESULT_FILES = ("results.csv", "stability.csv", "scaling.csv", "convergence.csv", "verdicts.csv")
TEXT_COLUMNS = ("case", "solver", "variant", "status", "verdict", "reason", "params", "events", "family",
                "equations", "param", "host", "verdict_detail", "error_basis", "exact_note", "metrics_error")


@contextlib.contextmanager
def locked(out_dir):
    """An exclusive lock on the output directory (released when the process dies)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with open(out_dir / LOCK_FILE, "a+") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def row_key(row) -> tuple:
    n = row.get("n", 0)
    try:
        n = int(n)
    except (TypeError, ValueError):
        n = 0
    return tuple(n if k == "n" else str(row.get(k, "") if row.get(k) is not None else "") for k in KEY)


def order_columns(frame: pd.DataFrame) -> pd.DataFrame:
    first = [c for c in FIRST_COLUMNS if c in frame.columns]
    rest = sorted(c for c in frame.columns if c not in first)
    return frame[first + rest]


def read_csv(path: Path) -> pd.DataFrame:
    frame = pd.read_csv(path, keep_default_na=False, na_values=["", "nan", "NaN"], low_memory=False)
    for c in TEXT_COLUMNS:
        if c in frame:
            col = frame[c].astype(object)
            frame[c] = col.where(col.notna(), "").astype(str)
    return frame


def _json_value(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (np.bool_,)):
        return bool(v)
    return str(v)


def _read_log(path: Path) -> list[dict]:
    """The complete JSON lines of a row log (a line cut by a kill is skipped)."""
    rows = []
    try:
        with open(path, "rb") as fh:
            for line in fh:
                if not line.endswith(b"\n"):
                    break
                try:
                    rec = json.loads(line)
                except ValueError:
                    continue
                if isinstance(rec, dict):
                    rows.append(rec)
    except FileNotFoundError:
        pass
    return rows


def _clean(rec: dict) -> dict | None:
    """A stored row as the runner uses it, or None when it names no case or
    no whole n (a results file edited by hand or written by something else)."""
    rec = {k: (float("nan") if v is None else v) for k, v in rec.items()}
    rec["variant"] = rec.get("variant") or ""
    n = rec.get("n")
    if not isinstance(n, (int, np.integer)) or isinstance(n, bool):
        try:
            n = float(n)
        except (TypeError, ValueError, OverflowError):
            return None
        if not n.is_integer():  # also nan and inf
            return None
    if not (isinstance(rec.get("case"), str) and rec["case"]):
        return None
    rec["n"] = int(n)
    return rec


def read_rows(path: Path) -> list[dict]:
    """The rows of a store file: its CSV and the rows logged since it was last written."""
    rows: dict[tuple, dict] = {}
    path = Path(path)
    if path.exists():
        try:
            frame = read_csv(path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, ValueError):
            frame = pd.DataFrame()
        for rec in frame.to_dict("records"):
            rec = _clean(rec)
            if rec is not None:
                rows[row_key(rec)] = rec
    for rec in _read_log(path.with_name(path.name + ".log")):
        rec = _clean(rec)
        if rec is not None:
            rows[row_key(rec)] = rec
    return list(rows.values())


def read_results(path: Path) -> pd.DataFrame:
    """A store file as a DataFrame (CSV and log), columns in the standard order."""
    rows = read_rows(path)
    if not rows:
        return pd.DataFrame(columns=FIRST_COLUMNS)
    frame = order_columns(pd.DataFrame(rows))
    for c in TEXT_COLUMNS:
        if c in frame:
            col = frame[c].astype(object)
            frame[c] = col.where(col.notna(), "").astype(str)
    return frame


class ResultStore:
    """The rows of one store file (``results.csv`` by default) of an output directory."""

    def __init__(self, out_dir, fresh: bool = False, filename: str = "results.csv", profiles: bool = True):
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.path = self.dir / filename
        self.log = self.dir / (filename + ".log")
        self.profiles = profiles
        self._compacted = time.monotonic()
        with locked(self.dir):
            if fresh:
                self.path.unlink(missing_ok=True)
                self.log.unlink(missing_ok=True)
            self.rows: dict[tuple, dict] = {row_key(r): r for r in read_rows(self.path)}

    def has(self, key, retry_timeouts: bool = False) -> bool:
        row = self.rows.get(key)
        if row is None:
            return False
        if retry_timeouts and str(row.get("timed_out", "")).lower() in ("true", "1", "1.0"):
            return False
        return True

    def add(self, row: dict, profile: dict | None = None) -> None:
        """Keep a finished row: its profile file, then one logged line; the CSV follows."""
        if profile and self.profiles:
            self.write_profile(row, profile)
        self.rows[row_key(row)] = row
        line = json.dumps(row, default=_json_value, allow_nan=True) + "\n"
        with locked(self.dir):
            with open(self.log, "a", encoding="utf-8") as fh:
                fh.write(line)
                fh.flush()
                os.fsync(fh.fileno())
            if time.monotonic() - self._compacted > COMPACT_EVERY:
                self._compact()

    def flush(self) -> None:
        """Rewrite the CSV from the CSV and the log (every writer's rows), then empty the log."""
        with locked(self.dir):
            self._compact()

    def _compact(self) -> None:
        merged = {row_key(r): r for r in read_rows(self.path)}
        for key, row in self.rows.items():
            merged.setdefault(key, row)
        self.rows.update(merged)
        frame = order_columns(pd.DataFrame(list(merged.values()))) if merged else pd.DataFrame(columns=FIRST_COLUMNS)
        atomic_write_csv(self.path, frame)
        self.log.unlink(missing_ok=True)
        self._compacted = time.monotonic()

    def frame(self) -> pd.DataFrame:
        if not self.rows:
            return pd.DataFrame(columns=FIRST_COLUMNS)
        return order_columns(pd.DataFrame(list(self.rows.values())))

    # --- profiles ---------------------------------------------------------------
    @staticmethod
    def profile_name(row) -> str:
        label = row["solver"] + (f"~{row['variant']}" if row.get("variant") else "")
        return f"{row['case']}/{label}/n{int(row['n'])}.npz"

    def write_profile(self, row, profile: dict) -> None:
        import io

        buf = io.BytesIO()
        arrays = {}
        for k, v in profile.items():
            if isinstance(v, (dict, list, str)) and not isinstance(v, np.ndarray):
                arrays[k] = np.array(json.dumps(v))
            elif k.startswith(("particle_", "cell_edges", "drifthist_", "hist_", "wave_")) or np.ndim(v) == 0:
                arrays[k] = np.asarray(v)  # exact values: particles, histories (drifts near 1e-16)
            else:
                arrays[k] = np.asarray(v, dtype=np.float32)  # plotting grids: float32 is plenty
        np.savez_compressed(buf, **arrays)
        atomic_write_bytes(self.dir / PROFILE_DIR / self.profile_name(row), buf.getvalue())


def load_profile(out_dir, row) -> dict | None:
    path = Path(out_dir) / PROFILE_DIR / ResultStore.profile_name(row)
    if not path.exists():
        return None
    with np.load(path, allow_pickle=False) as data:
        out = {}
        for k in data.files:
            v = data[k]
            if v.dtype.kind == "U" and v.ndim == 0:
                out[k] = json.loads(str(v))
            else:
                out[k] = v
        return out


class OutputError(Exception):
    """An output directory that cannot be used (a file, no permission); one sentence."""


def open_output(out_dir, command: str, cases, fresh: bool = False) -> tuple[bool, str]:
    """Prepare an output directory for a run: when its rows came from another
    build (or ``fresh``), its results start afresh; ``meta.json`` records this
    run's build, command and cases. Returns (fresh, note) with note the one
    line to tell the user ('' when nothing needs saying). A directory that
    cannot be made, locked or written raises :class:`OutputError`."""
    out = Path(out_dir)
    try:
        return _open_output(out, command, cases, fresh)
    except OSError as exc:
        raise OutputError(f"{out}: cannot be used as the output folder ({exc.strerror or exc})") from None


def _open_output(out: Path, command: str, cases, fresh: bool) -> tuple[bool, str]:
    out.mkdir(parents=True, exist_ok=True)
    note = ""
    with locked(out):
        old = build.load(out)
        current = build.collect(command)
        has_rows = any((out / f).exists() or (out / (f + ".log")).exists() for f in RESULT_FILES)
        if not fresh and has_rows and old is not None and not build.same_build(old, current):
            note = f"the results in {out} came from other code or another machine; running afresh"
            fresh = True
        if fresh:
            for f in RESULT_FILES:
                (out / f).unlink(missing_ok=True)
                (out / (f + ".log")).unlink(missing_ok=True)
        keep = {} if fresh else (old or {})
        current["cases"] = {**keep.get("cases", {}), **{c.name: build.case_info(c) for c in cases}}
        current["commands"] = [c for c in keep.get("commands", []) if c != command] + [command]
        build.save(out, current)
    return fresh, note

