"""Reading a case file: from a path to the dict of its TOML, refusing what is
not a small UTF-8 text file before reading it whole.

Limits (each a one-sentence :class:`CaseError` naming the file):

* a regular file (a directory, FIFO, socket or device is refused without
  being opened, so a FIFO cannot block the run);
* at most :data:`MAX_BYTES` bytes (a case file is a page of text);
* UTF-8 text without NUL bytes (a binary, UTF-16 or Latin-1 file is named
  as such);
* arrays and inline tables nested at most :data:`MAX_NESTING` deep, counted
  by a scan of the text before :mod:`tomllib` parses it (its parser recurses
  once per level).
"""

from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path

from .model import CaseError

MAX_BYTES = 1 << 20
MAX_NESTING = 32


def display_path(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except (ValueError, OSError):
        return str(path)


def read_text(path: Path, shown: str) -> str:
    """The text of a case file, after the checks of the module docstring."""
    try:
        info = os.stat(path)
    except OSError as exc:
        if isinstance(exc, FileNotFoundError):
            raise CaseError(f"{shown}: no such case file") from None
        raise CaseError(f"{shown}: cannot be read ({exc.strerror or exc})") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a directory" if stat.S_ISDIR(info.st_mode) else "not a regular file"
        raise CaseError(f"{shown}: is {kind} (expected a TOML case file)")
    if info.st_size > MAX_BYTES:
        raise CaseError(f"{shown}: is {info.st_size} bytes (a case file has at most {MAX_BYTES} bytes)")
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            data = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise CaseError(f"{shown}: cannot be read ({exc.strerror or exc})") from None
    if len(data) > MAX_BYTES:
        raise CaseError(f"{shown}: has more than {MAX_BYTES} bytes (a case file has at most {MAX_BYTES} bytes)")
    if b"\x00" in data:
        raise CaseError(f"{shown}: is not UTF-8 text (it contains NUL bytes: a binary or UTF-16 file)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CaseError(f"{shown}: is not UTF-8 text (invalid byte 0x{data[exc.start]:02x} at offset {exc.start})") from None


def nesting_depth(text: str) -> int:
    """The deepest nesting of ``[``/``{`` in TOML text outside strings and comments."""
    depth = deepest = 0
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if c in "\"'":
            triple = text.startswith(c * 3, i)
            quote = c * 3 if triple else c
            j = i + len(quote)
            while j < n:
                if c == '"' and text[j] == "\\":
                    j += 2
                    continue
                if text.startswith(quote, j):
                    break
                if not triple and text[j] == "\n":
                    break
                j += 1
            i = j + len(quote)
            continue
        if c in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif c in "]}":
            depth = max(0, depth - 1)
        i += 1
    return deepest


def parse_toml(text: str, shown: str) -> dict:
    """The TOML document as a dict (one sentence for any syntax problem)."""
    depth = nesting_depth(text)
    if depth > MAX_NESTING:
        raise CaseError(f"{shown}: nests arrays or tables {depth} deep (at most {MAX_NESTING})")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{shown}: is not valid TOML ({exc})") from None
    except (RecursionError, MemoryError, OverflowError, ValueError) as exc:
        raise CaseError(f"{shown}: is not valid TOML ({type(exc).__name__})") from None


def read_case_dict(path: str | Path) -> tuple[dict, str]:
    """The dict of a case file and the path to show in messages."""
    path = Path(path)
    shown = display_path(path)
    return parse_toml(read_text(path, shown), shown), shown
