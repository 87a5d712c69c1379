"""Hostile case files (issue #21): nothing a user feeds pmbench becomes a
traceback, a hang or lost rows.

Every case file ends in exactly one of two ways:

(a) it is refused with one sentence that starts with the file's name (a
    :class:`~pmbench.case.CaseError`, or a ParameterError for its
    ``[solver.*]`` tables): the CLI prints it and exits 2;
(b) it is accepted, and a run of fv-reference at n = 50 ends in result rows
    (ok, or failed with a reason), never a traceback, within the pool's
    bound per task (``--timeout`` + ``GRACE``: a task still running then is
    killed) plus :data:`STARTUP_S` per command.

The mutations start from the built-in case files (``cases/*.toml``, read
with tomllib): keys deleted, values replaced by hostile ones (huge integers,
non-finite and extreme floats, long or deeply nested strings and arrays, code
payloads), numbers scaled by 10^k, types swapped, unknown keys added; then
the text is written back as TOML and, sometimes, its bytes are damaged
(UTF-16, Latin-1, an invalid UTF-8 byte in the title, NUL bytes, truncation,
binary data). (a)/(b) is asserted in this process for 500 such files (a fixed
seed: ``derandomize=True``) and for the reproducers of the issue; a stratified
sample of the accepted ones and the reproducers that validate also go through
the CLI. No payload ever runs: the canary file they would create never
appears.

The output folder is input too: a file given as ``--out`` is one sentence,
a folder of damaged results is run into all the same.

The CLI's time bound is generous on purpose (start-up on a loaded machine
takes seconds): it catches a hang, not a slow run.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import copy
import json
import math
import os
import random
import re
import signal
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT, run_cli
from pmbench.case import CaseError, case_from_dict, load_case_file
from pmbench.case.read import display_path
from pmbench.params import ParameterError
from pmbench.registry import UnknownName, load_registry
from pmbench.result import Result
from pmbench.runner import plan
from pmbench.runner.pool import GRACE
from pmbench.runner.rows import result_row
from pmbench.store import read_csv

def _fv_runs(path) -> bool:
    """The mutations are run with fv-reference: only the case files it supports are bases."""
    import pmbench
    from pmbench.solver import supports

    return supports(pmbench.load_registry().solver("fv-reference"), pmbench.load_case(str(path)))


CASE_FILES = [p for p in sorted((ROOT / "cases").glob("*.toml")) if _fv_runs(p)]
BASES = {p.stem: tomllib.loads(p.read_text(encoding="utf-8")) for p in CASE_FILES}
TIMEOUT_S = 5.0
# the pool kills a task at timeout + GRACE; on top, per command: interpreter start,
# registry, numba cache loading and the verdicts (seconds each on a loaded machine)
STARTUP_S = 30.0
MESSAGE_ROOM = 600  # a refusal is the file name and at most this many characters


# --- writing a mutated dict back as TOML --------------------------------------------

def _toml_string(s: str) -> str:
    # JSON's escapes are TOML's; TOML also wants DEL escaped
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(e) for e in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_toml_string(str(k))} = {toml_value(e)}" for k, e in v.items()) + " }"
    return v.isoformat()  # dates and times


def to_toml(data: dict) -> str:
    return "".join(f"{_toml_string(str(k))} = {toml_value(v)}\n" for k, v in data.items())


def nested(depth: int, inner="1", table=False) -> str:
    """TOML text of an array (or inline table) nested ``depth`` deep."""
    return ("{a = " * depth + inner + " }" * depth) if table else ("[" * depth + inner + "]" * depth)


# --- mutations ------------------------------------------------------------------------

def paths(node, prefix=()):
    """Every path to a value inside ``node`` (dict keys and list indices)."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        yield prefix + (k,)
        yield from paths(v, prefix + (k,))


def _parent(data, path):
    node = data
    for k in path[:-1]:
        node = node[k]
    return node


def canary_payloads(canary: Path) -> list[str]:
    c = str(canary)
    return [f"__import__('os').system('touch {c}')", f"open('{c}', 'w')", f"exec(\"open('{c}','w')\")",
            f"eval('__import__(\"os\").system(\"touch {c}\")')", "().__class__.__bases__[0].__subclasses__()",
            f"x + __import__('pathlib').Path('{c}').touch()", "{0.__class__}", f"$(touch {c})", f"`touch {c}`"]


def hostile_values(rng: random.Random, canary: Path) -> list:
    huge = int("1" + "0" * 180)
    return [huge, -huge, 2**63 - 1, -(2**63), 2**64, 10**400, 0, -0.0, 1e308, -1e308, 1e-308, 5e-324,
            math.inf, -math.inf, math.nan, 1e100, 1e-100, 9.9e99, 1.1e-100, True, False, "", " ", "\n",
            "x" * 300, "a" * 5000, "é" * 100, "\u202e\u0000\x7f", [], {}, [[1]], [[1.0, 2.0]], {"a": 1},
            [1.0] * 20000, "9" * 200, "0x" + "f" * 200, "x**" * 2000 + "x", "(" * 20000 + "x" + ")" * 20000,
            "-" * 10000 + "x", "sin(2*pi*x)", "1e400", "nan", "inf", "1/0", "log(0)", "sqrt(-1)", "x**-1",
            "exp(1000*x)", "10**99*x", "where(x < 0.5, 1, 1e-99)", json.loads('"\\ud7ff"'),
            rng.choice(canary_payloads(canary))]


def _scaled(v, k: int):
    """v * 10^k: an integer stays exact (and may grow to hundreds of digits), a float overflows to inf."""
    if isinstance(v, bool):
        return v
    if isinstance(v, int) and k >= 0:
        return v * 10**k
    try:
        return v * 10.0**k
    except OverflowError:
        return math.copysign(math.inf, v) if v else 0.0


def _retyped(rng: random.Random, v):
    options = [str(v), [v], {"value": v}, not v if isinstance(v, bool) else True]
    if isinstance(v, list) and v:
        options.append(v[0])
    if isinstance(v, dict) and v:
        options.append(next(iter(v.values())))
    if isinstance(v, str):
        try:
            options.append(float(v))
        except ValueError:
            options.append(len(v))
    if isinstance(v, float) and math.isfinite(v):
        options.append(int(v))
    return rng.choice(options)


def _deepened(rng: random.Random, v):
    for _ in range(rng.choice([2, 5, 31, 33, 60])):
        v = [v] if rng.random() < 0.5 else {"k": v}
    return v


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def mutate(rng: random.Random, data: dict, canary: Path) -> tuple[dict, list[str]]:
    """``data`` with 1 to 3 random mutations, and what they were."""
    data = copy.deepcopy(data)
    done = []
    for _ in range(rng.choice([1, 1, 2, 3])):
        every = list(paths(data))
        op = rng.choice(["delete", "replace", "replace", "scale", "scale", "scale", "scale", "retype", "deepen",
                         "add_key", "solver_param"])
        if op == "solver_param":  # what fv-reference receives from the case: [solver.fv-reference] or a variant
            table = data
            for key in ["solver", "fv-reference"] + (["variants", rng.choice(["v1", "../v", "first-order"])]
                                                     if rng.random() < 0.3 else []):
                if not isinstance(table.get(key, {}), dict):
                    break
                table = table.setdefault(key, {})
            name = rng.choice(["cfl", "dt", "order", "limiter", "dry_tol", "no-such-parameter", "a\nb", "x" * 300])
            table[name] = rng.choice(hostile_values(rng, canary) + [0.0, -1.0, 1e-99, 1.5, 2, "minmod", "2"])
            done.append(f"solver_param {name[:20]}")
            continue
        if op == "scale":  # a number of the case: where valid but extreme states come from
            every = [p for p in every if _is_number(_parent(data, p)[p[-1]])] or every
        if not every:
            break
        path = rng.choice(every)
        parent, key = _parent(data, path), path[-1]
        value = parent[key]
        if op == "scale" and not _is_number(value):
            op = "replace"
        if op == "delete":
            del parent[key]
        elif op == "replace":
            parent[key] = rng.choice(hostile_values(rng, canary))
        elif op == "scale":
            parent[key] = _scaled(value, rng.choice([-400, -200, -99, -50, -12, -3, 3, 6, 9, 15, 50, 99, 101, 200]))
        elif op == "retype":
            parent[key] = _retyped(rng, value)
        elif op == "deepen":
            parent[key] = _deepened(rng, value)
        else:
            target = value if isinstance(value, dict) else data
            target[rng.choice(["extra", "x" * 300, "a\nb", "", "[x]", "sod"])] = rng.choice(hostile_values(rng, canary))
        done.append(f"{op} {'.'.join(map(str, path))}"[:120])
    return data, done


def damaged(rng: random.Random, text: str) -> tuple[bytes, str]:
    """The bytes of a case file's text, sometimes in a wrong encoding or damaged."""
    kind = rng.choice(["utf-8"] * 30 + ["utf-16", "latin-1", "bad-title", "nul", "truncated", "binary", "bom"])
    if kind == "utf-16":
        return text.encode("utf-16"), kind
    if kind == "latin-1":
        return text.replace('title = "', 'title = "Ærø ', 1).encode("latin-1", errors="replace"), kind
    raw = text.encode("utf-8", errors="surrogatepass")
    if kind == "bad-title":
        i = raw.find(b'"title" = "')
        return (raw[:i + 11] + b"\xff\xfe\xc3" + raw[i + 11:] if i >= 0 else b"\xc3(" + raw), kind
    if kind == "nul":
        i = rng.randrange(len(raw) + 1)
        return raw[:i] + b"\x00" + raw[i:], kind
    if kind == "truncated":
        return raw[:rng.randrange(len(raw) + 1)], kind
    if kind == "binary":
        return bytes(rng.randrange(256) for _ in range(rng.choice([1, 100, 4096]))), kind
    if kind == "bom":
        return b"\xef\xbb\xbf" + raw, kind
    return raw, kind


# --- the property ----------------------------------------------------------------------

@contextlib.contextmanager
def time_limit(seconds: float, what: str):
    """Fail (instead of hanging the suite) when the block takes longer than ``seconds``."""
    def alarm(signum, frame):
        raise AssertionError(f"{what} took more than {seconds:g} s (a hang)")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def assert_one_sentence(msg: str, shown: str) -> None:
    assert msg.startswith(f"{shown}: "), msg[:300]
    assert "\n" not in msg and "\r" not in msg, msg[:300]
    assert len(msg) <= len(shown) + MESSAGE_ROOM, f"{len(msg)} characters: {msg[:300]}"
    assert "Traceback" not in msg


_REGISTRY = None


def registry():
    global _REGISTRY
    if _REGISTRY is None:
        _REGISTRY = load_registry()
    return _REGISTRY


def outcome(path: Path) -> tuple[str, object]:
    """('refused', message) or ('accepted', case): (a) or (b) of the module
    docstring, as far as it is decided before anything runs (the case file,
    then fv-reference's parameters from its [solver] tables, as the CLI's plan)."""
    shown = display_path(path)
    with time_limit(20, f"loading {shown}"):
        try:
            case = load_case_file(path)
        except CaseError as exc:
            assert_one_sentence(str(exc), shown)
            return "refused", str(exc)
        try:
            tasks = plan(registry(), [case], ["fv-reference"], [50], {}, timeout=TIMEOUT_S)
        except (ParameterError, UnknownName) as exc:
            assert_one_sentence(str(exc), shown)
            return "refused", str(exc)
    assert tasks, "fv-reference supports every system"
    assert 0 < case.run.t_end < 1e100 and all(2 <= n <= 10**8 for n in case.run.resolutions)
    assert len(case.name) <= 100 and re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", case.name)
    return "accepted", case


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


def _write(path: Path, content) -> Path:
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


@settings(max_examples=500, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                 HealthCheck.data_too_large])
@given(rng=st.randoms(use_true_random=False), base=st.sampled_from(sorted(BASES)))
def test_every_mutated_case_is_refused_in_one_sentence_or_accepted(work, rng, base):
    canary = work / "CANARY"
    data, _ = mutate(rng, BASES[base], canary)
    raw, _ = damaged(rng, to_toml(data))
    path = _write(work / "mutant.toml", raw)
    outcome(path)
    assert not canary.exists() and not (Path.cwd() / "CANARY").exists()


# --- the reproducers of the issue ----------------------------------------------------------

def _text(name: str) -> str:
    return (ROOT / "cases" / f"{name}.toml").read_text(encoding="utf-8")


def _sub(text: str, key: str, value: str) -> str:
    new, count = re.subn(rf"(?m)^{re.escape(key)}\s*=.*$", lambda m: f"{key} = {value}", text, count=1)
    assert count == 1, key
    return new


HUGE = "1" + "0" * 180
BIG = 2**63 - 1
REFUSED = {  # name: (file content, words the sentence contains)
    "t_end 1e180": (_sub(_text("sod"), "t_end", HUGE), ["[run].t_end", "181 digits"]),
    "x0 1e180": (_sub(_text("sod"), "x0", HUGE), ["[initial].x0", "181 digits"]),
    "state 1e180": (_sub(_text("sod"), "left", f"{{ rho = {HUGE}, u = 0.0, p = 1.0 }}"), ["[initial].left.rho"]),
    "g 1e180": (_sub(_text("dam-break-wet"), "g", HUGE), ["[parameters].g", "181 digits"]),
    "domain end 1e180": (_sub(_text("sod"), "x", f"[0.0, {HUGE}]"), ["[domain].x"]),
    "u 200 nines": (_sub(_text("burgers-sine-nwave"), "u", '"' + "9" * 200 + '"'), ["[initial].u", "1e+100"]),
    "u 0xfff": (_sub(_text("burgers-sine-nwave"), "u", '"0x' + "f" * 200 + '"'), ["[initial].u"]),
    "x**x** 6000": (_sub(_text("burgers-sine-nwave"), "u", '"' + "x**" * 2000 + 'x"'), ["[initial].u", "6001"]),
    "parenthesis 20000 deep": (_sub(_text("burgers-sine-nwave"), "u", '"' + "(" * 20000 + "x" + ")" * 20000 + '"'),
                               ["[initial].u", "characters"]),
    "10 kB of minus signs": (_sub(_text("burgers-sine-nwave"), "u", '"' + "-" * 10000 + 'x"'), ["[initial].u"]),
    "array 5000 deep": (_text("sod") + "\n[solver.fv-reference]\nlimiter = " + nested(5000) + "\n", ["nests", "5000"]),
    "array 3000 deep in a value": (_sub(_text("sod"), "x0", nested(3000, "0.5")), ["nests", "3000"]),
    "inline table 3000 deep": (_text("sod") + "\n[solver.fv-reference]\nq = " + nested(3000, table=True) + "\n",
                               ["nests", "3000"]),
    "binary file": (bytes(range(256)) * 16, ["not UTF-8"]),
    "latin-1 text": (_text("sod").replace("Sod", "Söd").encode("latin-1"), ["not UTF-8", "0xf6"]),
    "utf-16 text": (_text("sod").encode("utf-16"), ["not UTF-8"]),
    "invalid UTF-8 in the title": (_text("sod").encode().replace(b"Sod shock", b"S\xff\xfe shock"), ["not UTF-8"]),
    "name of 300 characters": (_sub(_text("sod"), "name", '"' + "a" * 300 + '"'), ["name", "at most 100"]),
    "name ending in a newline": (_sub(_text("sod"), "name", '"sod\\n"'), ["name"]),
    "variant label escaping the output": (_text("burgers-shock") + '\n[solver.fv-reference.variants."../../x"]\n'
                                          "order = 1\n", ["[solver.fv-reference.variants]", "../../x"]),
    "key holding a newline": (_text("sod").replace("[domain]", '[domain]\n"a\\nb" = 1'), ["[domain]", "'a\\nb'"]),
    "toro-5 p = 2**63-1": (_sub(_text("toro-5"), "left", f"{{ rho = 5.99924, u = 19.5975, p = {BIG} }}"),
                           ["[run].t_end", "domain crossings"]),
    "lax p = 2**63-1": (_sub(_text("lax"), "left", f"{{ rho = 0.445, u = 0.698, p = {BIG} }}"),
                        ["[run].t_end", "domain crossings"]),
    "lax p = 1e15": (_sub(_text("lax"), "left", "{ rho = 0.445, u = 0.698, p = 1e15 }"), ["domain crossings"]),
    "nwave t_end = 1e9": (_sub(_text("burgers-sine-nwave"), "t_end", "1e9"), ["[run].t_end", "domain crossings"]),
    "nwave u = 2**63-1": (_sub(_text("burgers-sine-nwave"), "u", f'"{BIG}"'), ["domain crossings"]),
    "h = [[1]]": (_sub(_text("dam-break-wet"), "left", "{ h = [[1]], u = 0.0 }"), ["[initial].left.h", "[[1]]"]),
    "h_left = 1e-308": (_sub(_text("dam-break-wet"), "left", "{ h = 1e-308, u = 0.0 }"), ["[initial].left.h"]),
    "t_end = inf": (_sub(_text("sod"), "t_end", "inf"), ["[run].t_end"]),
    "t_end = nan": (_sub(_text("sod"), "t_end", "nan"), ["[run].t_end"]),
    "canary in u": (_sub(_text("burgers-sine-nwave"), "u", "\"__import__('os').system('touch CANARY')\""),
                    ["[initial].u"]),
    "canary in the velocity": (_sub(_text("continuity-sine-velocity"), "velocity", "\"open('CANARY', 'w')\""),
                               ["[parameters].velocity"]),
}
# valid but extreme: they must run to rows
ACCEPTED = {
    "lax p = 1e9": _sub(_text("lax"), "left", "{ rho = 0.445, u = 0.698, p = 1e9 }"),
    "toro-5 p = 1e9": _sub(_text("toro-5"), "left", "{ rho = 5.99924, u = 19.5975, p = 1e9 }"),
    "nwave t_end = 1e4 (1e4 crossings)": _sub(_text("burgers-sine-nwave"), "t_end", "1e4"),
    "dam break h_left = 1e-99": _sub(_text("dam-break-wet"), "left", "{ h = 1e-99, u = 0.0 }"),
    "sod rho_right = p_right = 1e-99": _sub(_text("sod"), "right", "{ rho = 1e-99, u = 0.0, p = 1e-99 }"),
    "canary in the title": _sub(_text("sod"), "title", "\"__import__('os').system('touch CANARY')\""),
}


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_reproducers_are_refused_in_one_sentence(work, name):
    content, words = REFUSED[name]
    path = _write(work / f"refused-{re.sub(r'[^a-z0-9]+', '-', name.lower())}.toml", content)
    kind, msg = outcome(path)
    assert kind == "refused", name
    for w in words:
        assert w in msg, msg
    assert not (work / "CANARY").exists() and not (Path.cwd() / "CANARY").exists()


@pytest.mark.parametrize("name", sorted(ACCEPTED))
def test_extreme_but_valid_reproducers_are_accepted(work, name):
    kind, _ = outcome(_write(work / "accepted.toml", ACCEPTED[name]))
    assert kind == "accepted"


def test_a_fifo_or_a_directory_is_refused_without_reading(work):
    fifo = work / "fifo.toml"
    if not fifo.exists():
        os.mkfifo(fifo)
    with time_limit(5, "a FIFO as the case file"):  # opening it for reading would block
        with pytest.raises(CaseError, match="is not a regular file"):
            load_case_file(fifo)
    folder = work / "folder.toml"
    folder.mkdir(exist_ok=True)
    with pytest.raises(CaseError, match="is a directory"):
        load_case_file(folder)
    with pytest.raises(CaseError, match="no such case file"):
        load_case_file(work / "missing.toml")


# --- through the CLI ---------------------------------------------------------------

def cli_sample(work: Path, seeds: int = 400) -> dict[str, str]:
    """A stratified sample of accepted mutations (fixed seeds): per built-in
    case file the first accepted one whose mutation scaled a number or
    replaced a value (else the first accepted one)."""
    canary = work / "CANARY"
    picked: dict[str, tuple[int, str, str]] = {}
    for seed in range(seeds):
        base = sorted(BASES)[seed % len(BASES)]
        if picked.get(base, (1,))[0] == 0:
            continue
        data, done = mutate(random.Random(seed), BASES[base], canary)
        text = to_toml(data)
        if outcome(_write(work / "probe.toml", text))[0] != "accepted":
            continue
        rank = 0 if any(d.startswith(("scale", "replace")) for d in done) else 1
        if base not in picked or rank < picked[base][0]:
            picked[base] = (rank, f"{base} seed {seed}: {'; '.join(done)}", text)
    return {label: text for _, label, text in picked.values()}


def _renamed(text: str, name: str) -> str:
    """The case file's text with its name replaced (names must differ within one run)."""
    data = tomllib.loads(text)
    data["name"] = name
    return to_toml(data)


def run_cli_cases(paths_: list[Path], cwd: Path, out: Path) -> tuple[subprocess.CompletedProcess, float]:
    cmd = [sys.executable, "-m", "pmbench.cli", "run", *[str(p.relative_to(cwd)) for p in paths_], "--n", "50",
           "--solver", "fv-reference", "--timeout", str(TIMEOUT_S), "--no-report", "--no-gate", "--jobs", "1",
           "--quiet", "--out", str(out)]
    bound = len(paths_) * (TIMEOUT_S + GRACE) + STARTUP_S
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=bound), bound


def check_cli_outcome(paths_: list[Path], cwd: Path, proc: subprocess.CompletedProcess, out: Path, label: str) -> str:
    """(a) exit 2 and one sentence naming one of the files, or (b) exit 0 and
    every row of every case (ok, or failed with a reason; no metrics_error)."""
    where = f"{label}\nstderr: {proc.stderr[-2000:]}"
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, where
    assert proc.returncode in (0, 2), where
    if proc.returncode == 2:
        lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
        names = [str(p.relative_to(cwd)) for p in paths_]
        assert len(lines) == 1 and any(lines[0].startswith(f"pmbench: {n}: ") for n in names), where
        return "refused"
    expected = set()
    for p in paths_:
        case = load_case_file(p)
        expected |= {(case.name, "fv-reference", v, 50) for v, _ in case.settings("fv-reference")}
    frame = pd.read_csv(out / "results.csv", keep_default_na=False)
    got = {(r.case, r.solver, r.variant, int(r.n)) for r in frame.itertuples()}
    assert got == expected and len(frame) == len(expected), where
    assert set(frame["status"]) <= {"ok", "failed"}, where
    assert (frame.loc[frame["status"] == "failed", "reason"].str.len() > 0).all(), where
    assert "metrics_error" not in frame.columns or (frame["metrics_error"] == "").all(), where
    return "rows"


def test_accepted_mutations_and_reproducers_run_to_rows_through_the_cli(work):
    """(b) end to end: an accepted mutation of each built-in case and the
    valid-but-extreme reproducers, in four ``pmbench run`` commands of about
    eight files each (two at a time: interpreter start-up dominates a run at
    n = 50), each ending in every row within (files x (timeout + the pool's
    grace)) + STARTUP_S; and a FIFO given as the case file: exit 2, at once."""
    jobs = {**cli_sample(work), **{f"reproducer {k}": v for k, v in ACCEPTED.items()}}
    assert len(jobs) >= 25
    d = work / "cli"
    d.mkdir(exist_ok=True)
    files = {_write(d / f"case-{i:02d}.toml", _renamed(text, f"fuzz-{i:02d}")): label
             for i, (label, text) in enumerate(sorted(jobs.items()))}
    batches = [list(files)[k::4] for k in range(4)]
    fifo = d / "fifo.toml"
    if not fifo.exists():
        os.mkfifo(fifo)
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        futures = [pool.submit(run_cli_cases, batch, d, d / f"out-{k}") for k, batch in enumerate(batches)]
        futures.append(pool.submit(run_cli_cases, [fifo], d, d / "out-fifo"))
        results = [f.result() for f in futures]
    for k, batch in enumerate(batches):
        label = "; ".join(files[p] for p in batch)
        assert check_cli_outcome(batch, d, results[k][0], d / f"out-{k}", label) == "rows", label
    assert check_cli_outcome([fifo], d, results[-1][0], d / "out-fifo", "a FIFO") == "refused"
    assert not (work / "CANARY").exists() and not (d / "CANARY").exists()


# --- exact solutions of extreme states ------------------------------------------------

def _extreme(draw, positive):
    mag = draw(st.one_of(st.sampled_from([1e-99, 1.0, 9.9e99, 1e-12, 1e12]),
                         st.floats(-99, 99).map(lambda k: 10.0**k)))
    if positive:
        return mag
    return draw(st.sampled_from([0.0, mag, -mag]))


@st.composite
def riemann_cases(draw):
    eq = draw(st.sampled_from(["euler", "shallow_water", "scalar"]))
    if eq == "euler":
        params = {"gamma": draw(st.sampled_from([1.4, 1.0001, 5 / 3, 3.0, 99.0]))}
        state = lambda: {"rho": _extreme(draw, True), "u": _extreme(draw, False), "p": _extreme(draw, True)}  # noqa: E731
    elif eq == "shallow_water":
        params = {"g": _extreme(draw, True)}
        state = lambda: {"h": draw(st.sampled_from([0.0, _extreme(draw, True)])), "u": _extreme(draw, False)}  # noqa: E731
    else:
        flux = draw(st.sampled_from(["burgers", "lwr", "quartic", "buckley_leverett"]))
        params = {"flux": flux}
        bounded = flux in ("lwr", "buckley_leverett")
        state = lambda: {"u": draw(st.floats(0, 1)) if bounded else _extreme(draw, False)}  # noqa: E731
    a = draw(st.sampled_from([0.0, -1e6, 1e-3]))
    length = draw(st.sampled_from([1.0, 1e-3, 1e6]))
    boundary = draw(st.sampled_from(["outflow", "periodic", "reflective", ["reflective", "outflow"]]))
    return {"name": "extreme", "title": "extreme states", "equations": eq, "parameters": params,
            "domain": {"x": [a, a + length], "boundary": boundary},
            "initial": {"kind": "riemann", "x0": a + length * draw(st.floats(0, 1)), "left": state(), "right": state()},
            "run": {"t_end": 10.0 ** draw(st.floats(-99, 4)), "resolutions": [50]}}


@settings(max_examples=300, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(riemann_cases())
def test_exact_solutions_of_extreme_states_give_clean_rows(data):
    """A valid Riemann case with states from 1e-99 to 1e99: the row of a result
    (here the left state everywhere) is ok with finite L1 and Linf errors, or ok
    with NaN errors and an ``exact_note`` saying why there is no exact
    solution, or failed with "no exact solution for this state: ..." — never
    a ``metrics_error``."""
    try:
        case = case_from_dict(data, source="extreme.toml")
    except CaseError:
        return
    n = 50
    x = np.linspace(*case.domain.x, n)
    res = Result(t=case.run.t_end, x=x, fields={f: np.full(n, v) for f, v in data["initial"]["left"].items()}, steps=1)
    res.n, res.wall_s, res.domain = n, 0.1, case.domain
    with time_limit(20, "the metrics of an extreme state"), np.errstate(all="ignore"):
        row = result_row(case, "fv-reference", res, "", "{}")
    assert "metrics_error" not in row, row["metrics_error"]
    if row["status"] == "failed":
        assert row["reason"].startswith("no exact solution for this state: "), row["reason"]
    elif "exact_note" not in row:
        for f in case.fields:
            assert math.isfinite(row[f"l1_{f}"]) and math.isfinite(row[f"linf_{f}"]), (f, row)


def test_a_periodic_exact_solution_stays_bounded_at_the_largest_accepted_t_end(tmp_path):
    """burgers-sine-nwave at t_end = 1e4 (max |u| = 1 on a domain of length 1:
    exactly the 1e4 crossings the validator accepts) needs its data repeated over
    2e4 periods (2.6e9 breakpoints, ~20 GB): the exact solution says so at once,
    without allocating them (tracemalloc sees numpy's allocations)."""
    import tracemalloc

    from pmbench.exact_solutions import ExactNotAvailable, exact_solution

    case = load_case_file(_write(tmp_path / "nwave.toml", ACCEPTED["nwave t_end = 1e4 (1e4 crossings)"]))
    assert case.run.t_end == 1e4
    sol = exact_solution(case)
    tracemalloc.start()
    try:
        with time_limit(20, "the exact solution at t = 1e4"):
            with pytest.raises(ExactNotAvailable, match="periods"):
                sol.sample(np.linspace(0.0, 1.0, 1000), case.run.t_end)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20, f"{peak / 2**20:.0f} MB"


# --- the output folder is input too ----------------------------------------------------------------

def test_an_unusable_or_damaged_output_folder(test_solvers_path, tmp_path):
    """--out naming a file is one sentence and exit 2; a folder whose results
    file is binary garbage, whose row log has a cut and a non-JSON line, and
    whose meta.json is garbage, is run into all the same (exit 0, the new
    row kept); rows without a case or a whole n are dropped, not a traceback."""
    args = ["run", "burgers-shock", "--solver", "sleeper", "--plugins", test_solvers_path, "--n", "40",
            "--param", "seconds=0.01", "--no-report", "--quiet", "--jobs", "1"]
    afile = tmp_path / "a-file"
    afile.write_text("not a folder\n")
    proc = run_cli(*args, "--out", afile, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].endswith("a-file: cannot be used as the output folder (File exists)"), lines

    damaged = tmp_path / "damaged"
    damaged.mkdir()
    (damaged / "results.csv").write_bytes(bytes(range(256)) * 20)
    (damaged / "results.csv.log").write_bytes(b'{"case": "sod", "n": "abc"}\nnot json\n{"case": ')
    (damaged / "meta.json").write_bytes(b"\xff\xfe{{{")
    proc = run_cli(*args, "--out", damaged, timeout=120)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    frame = read_csv(damaged / "results.csv")
    assert list(zip(frame["case"], frame["n"], frame["status"])) == [("burgers-shock", 40, "ok")]

    hand = tmp_path / "hand-edited"
    hand.mkdir()
    (hand / "results.csv").write_text("case,solver,n,status\nsod,sph,abc,ok\n,sph,5,ok\nsod,sph,1.5,ok\n"
                                      "sod,sph,inf,ok\nlax,sph,100,ok\n")
    proc = run_cli(*args, "--out", hand, timeout=120)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    frame = read_csv(hand / "results.csv")
    assert sorted(zip(frame["case"], frame["n"])) == [("burgers-shock", 40), ("lax", 100)]
