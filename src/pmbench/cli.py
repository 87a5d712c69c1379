"""The ``pmbench`` command line: parses arguments and calls one function of
:mod:`pmbench.commands` per command.

Exit codes: 0 done (solver failures are results, not errors), 1 the gate
failed (an unexpected failure or a missed expectation, see ``pmbench run``),
2 bad input (a case file, a name, a parameter: one sentence on stderr),
also 1 when a Dask cluster cannot run the matrix (no scheduler at the
address, or it went away: finished rows are kept, a re-run resumes),
130 interrupted (Ctrl-C or SIGTERM; finished rows are kept).
"""

from __future__ import annotations

import argparse
import math
import os
import shlex
import signal
import sys
import time

from . import commands
from ._version import __version__


def _parse_params(items) -> dict:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise commands.UsageError(f"--param {item!r} must be key=value")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def _seconds(text: str) -> float:
    """--timeout: a finite positive number of seconds."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and 0 < value <= 1e6):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds up to 1e6, got {text!r}")
    return value


def _megabytes(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of megabytes, got {text!r}") from None
    if not (math.isfinite(value) and value >= 64):
        raise argparse.ArgumentTypeError(f"must be at least 64 (megabytes), got {text!r}")
    return value


def _resolution(text: str) -> int:
    """--n: a particle or cell count a run can hold."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of particles or cells, got {text!r}") from None
    if not 2 <= value <= 10**8:
        raise argparse.ArgumentTypeError(f"must be from 2 to 1e8, got {text!r}")
    return value


def _jobs(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of processes, got {text!r}") from None
    if not 1 <= value <= 1024:
        raise argparse.ArgumentTypeError(f"must be from 1 to 1024, got {text!r}")
    return value


class Progress:
    """A one-line progress bar on a terminal, a line per run otherwise."""

    def __init__(self, quiet=False, stream=None):
        self.quiet = quiet
        stream = stream if stream is not None else sys.stderr  # bound at call time (a caller may swap stderr)
        self.stream = stream
        self.tty = stream.isatty()
        self.start = time.monotonic()

    def __call__(self, done, total, task, row):
        if self.quiet:
            return
        width = 24
        filled = int(width * done / max(total, 1))
        bar = "#" * filled + "." * (width - filled)
        status = row.get("status", "?")
        extra = f"{row.get('wall_s', float('nan')):.3g}s" if status == "ok" else str(row.get("reason", ""))[:60]
        line = f"[{bar}] {done}/{total} {task.label} {status} {extra}"
        if self.tty:
            self.stream.write("\r" + line[:150].ljust(150))
            if done == total:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def _command(args) -> str:
    return " ".join(["pmbench", *map(shlex.quote, args.argv)])


def cmd_list(args) -> int:
    print(commands.list_items(args.what or "all", plugin_paths=args.plugins))
    return 0


def cmd_run(args) -> int:
    summary = commands.run(
        args.cases, all_cases=args.all, solvers=args.solver, ns=args.n, params=_parse_params(args.param),
        full=args.full, out=args.out, fresh=args.fresh, jobs=args.jobs, timeout=args.timeout, memory_mb=args.memory,
        stability=False if args.no_stability else None, report=not args.no_report, gate=not args.no_gate,
        retry_timeouts=args.retry_timeouts, compare_to=args.compare, gate_time=args.gate_time,
        plugin_paths=args.plugins, executor=args.executor, scheduler=args.scheduler, progress=Progress(args.quiet),
        command=_command(args))
    return summary.exit_code


def cmd_baseline(args) -> int:
    commands.save_baseline(args.dir, args.source, force=args.force)
    return 0


def cmd_compare(args) -> int:
    _, text, code = commands.compare(args.base, args.new, rel=args.rel, gate_time=args.gate_time)
    print(text)
    return code


def cmd_report(args) -> int:
    commands.build_report(args.dir)
    return 0


def cmd_stability(args) -> int:
    if args.dt and not args.param_name:
        param, values = "dt", args.dt
    else:
        param, values = args.param_name or "cfl", args.cfl or args.values
    commands.stability(args.case, args.solver, param=param, values=values, ns=args.n, out=args.out, jobs=args.jobs,
                       timeout=args.timeout, memory_mb=args.memory, report=not args.no_report,
                       plugin_paths=args.plugins, executor=args.executor, scheduler=args.scheduler,
                       progress=Progress(args.quiet), command=_command(args))
    return 0


def cmd_scaling(args) -> int:
    commands.scaling(args.case, args.solver, args.n, repeat=args.repeat, out=args.out, timeout=args.timeout,
                     report=not args.no_report, plugin_paths=args.plugins, executor=args.executor,
                     scheduler=args.scheduler, progress=Progress(args.quiet), command=_command(args))
    return 0


def cmd_cache(args) -> int:
    print(commands.cache(args.action or "show"))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pmbench", description="Verification and benchmarks for particle methods for 1D conservation laws.")
    p.add_argument("--version", action="version", version=f"pmbench {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    def cluster(sp, executor_help):
        sp.add_argument("--executor", choices=("local", "dask"), default=None, help=executor_help)
        sp.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                        help="run on the workers of this running Dask scheduler (implies --executor dask)")

    def common(sp, out=True, pool=True):
        sp.add_argument("--plugins", action="append", metavar="PATH", help="a plugin file or folder (repeatable; also PMBENCH_PLUGINS)")
        if pool:
            sp.add_argument("--jobs", type=_jobs, default=None, help="parallel worker processes (default: cores)")
            sp.add_argument("--memory", type=_megabytes, default=None, metavar="MB",
                            help="memory limit per worker in MB (default: 80%% of the machine shared by the workers)")
            cluster(sp, "local: the local worker pool (default); dask: Dask workers, a local cluster of --jobs "
                        "processes or the scheduler of --scheduler / PMBENCH_SCHEDULER (pip install 'pmbench[dask]')")
        sp.add_argument("--timeout", type=_seconds, default=120.0, help="time limit per run in seconds, warm-up included (default 120)")
        sp.add_argument("-q", "--quiet", action="store_true", help="no progress output")
        if out:
            sp.add_argument("--out", default=commands.DEFAULT_OUT, help=f"output directory (default {commands.DEFAULT_OUT}/)")
            sp.add_argument("--no-report", action="store_true", help="write the CSV files only")

    sp = sub.add_parser("list", help="list solvers and/or cases")
    sp.add_argument("what", nargs="?", choices=("solvers", "cases"))
    sp.add_argument("--plugins", action="append", metavar="PATH")
    sp.set_defaults(func=cmd_list)

    sp = sub.add_parser("run", help="run solvers on cases and write results and the report")
    sp.add_argument("cases", nargs="*", metavar="CASE", help="case names or TOML files")
    sp.add_argument("--all", action="store_true", help="every case with every solver that supports it")
    sp.add_argument("--full", action="store_true", help="the cases' [run.full] resolutions")
    sp.add_argument("--solver", action="append", metavar="S", help="only this solver (repeatable)")
    sp.add_argument("--n", type=_resolution, nargs="+", metavar="N", help="resolutions instead of the cases' own")
    sp.add_argument("--param", action="append", metavar="KEY=VALUE", help="a solver parameter (repeatable)")
    sp.add_argument("--fresh", action="store_true", help="do not reuse finished rows")
    sp.add_argument("--retry-timeouts", action="store_true", help="run again the rows that failed on their time limit")
    sp.add_argument("--no-stability", action="store_true", help="skip the default stability maps of --all")
    sp.add_argument("--no-gate", action="store_true", help="exit 0 even when a verdict is an unexpected failure")
    sp.add_argument("--compare", metavar="BASE", help="then compare with a baseline (exit 1 on a regression)")
    sp.add_argument("--gate-time", type=float, metavar="RATIO", help="with --compare: a run slower than RATIO x is a regression")
    common(sp)
    sp.set_defaults(func=cmd_run)

    sp = sub.add_parser("baseline", help="save results as a baseline (the explicit bless)")
    sp.add_argument("action", choices=("save",))
    sp.add_argument("dir", help="the baseline folder to write")
    sp.add_argument("--from", dest="source", default=commands.DEFAULT_OUT, help=f"the results folder (default {commands.DEFAULT_OUT})")
    sp.add_argument("--force", action="store_true", help="save even rows that fail their expectations")
    sp.set_defaults(func=cmd_baseline)

    sp = sub.add_parser("compare", help="what changed from a baseline to new results (exit 1 on a regression)")
    sp.add_argument("base", help="a baseline or results folder")
    sp.add_argument("new", nargs="?", default=commands.DEFAULT_OUT, help=f"a results folder (default {commands.DEFAULT_OUT})")
    sp.add_argument("--rel", type=float, default=0.01, help="relative change of an error that counts (default 0.01)")
    sp.add_argument("--gate-time", type=float, metavar="RATIO", help="a run slower than RATIO x its baseline is a regression")
    sp.set_defaults(func=cmd_compare)

    sp = sub.add_parser("report", help="rebuild the report from the CSV files and stored profiles")
    sp.add_argument("dir", nargs="?", default=commands.DEFAULT_OUT)
    sp.set_defaults(func=cmd_report)

    sp = sub.add_parser("stability", help="a stability map: outcome over (cfl or dt) x n")
    sp.add_argument("case")
    sp.add_argument("--solver", required=True)
    sp.add_argument("--cfl", type=float, nargs="+", help="values of the solver's cfl parameter")
    sp.add_argument("--dt", type=float, nargs="+", help="fixed time steps (the solver's dt parameter)")
    sp.add_argument("--param-name", default=None, help="another parameter to sweep instead of cfl/dt")
    sp.add_argument("--values", type=float, nargs="+", help="the values of --param-name")
    sp.add_argument("--n", type=_resolution, nargs="+", required=True)
    common(sp)
    sp.set_defaults(func=cmd_stability)

    sp = sub.add_parser("scaling", help="wall time against n with the fitted exponent")
    sp.add_argument("case")
    sp.add_argument("--solver", required=True)
    sp.add_argument("--n", type=_resolution, nargs="+", required=True)
    sp.add_argument("--repeat", type=int, default=1, help="runs per n (the fastest counts)")
    common(sp, pool=False)
    cluster(sp, "local: in this process (default); dask: the whole study on one Dask worker, of a local "
                "cluster or of --scheduler / PMBENCH_SCHEDULER (pip install 'pmbench[dask]')")
    sp.set_defaults(func=cmd_scaling)

    sp = sub.add_parser("cache", help="where the compiled kernels are kept; 'clear' deletes them")
    sp.add_argument("action", nargs="?", choices=("show", "clear"))
    sp.set_defaults(func=cmd_cache)
    return p


def _terminate(signum, frame):  # SIGTERM: stop like Ctrl-C (workers stopped, rows kept)
    raise KeyboardInterrupt


def main(argv=None) -> int:
    from .case import CaseError
    from .params import ParameterError
    from .registry import UnknownName
    from .store import OutputError

    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = argv
    previous = signal.signal(signal.SIGTERM, _terminate) if _main_thread() else None
    try:
        return int(args.func(args) or 0)
    except (CaseError, ParameterError, UnknownName, OutputError, commands.UsageError) as exc:
        msg = exc.args[0] if exc.args else str(exc)
        print(f"pmbench: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\npmbench: interrupted; finished rows are kept, a re-run completes the rest", file=sys.stderr)
        return 130
    except Exception as exc:
        from .runner.matrix import RunAborted

        if not isinstance(exc, RunAborted):
            raise
        print(f"pmbench: {exc}", file=sys.stderr)
        return 1
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread() and os.name == "posix"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
