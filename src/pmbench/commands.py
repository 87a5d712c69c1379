"""One library function per ``pmbench`` command, with the CLI's behaviour,
so a study is also run from Python: ``pmbench.commands.run(["sod"], out=...)``.

Each takes a registry (or builds the default one), reports what a user
should read through ``say`` (one line each; the CLI prints them on stderr)
and returns a summary; bad input raises the one-sentence errors the CLI
turns into exit code 2 (:class:`~pmbench.case.CaseError`,
:class:`~pmbench.params.ParameterError`, :class:`~pmbench.registry.UnknownName`,
:class:`UsageError`).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import verdicts
from .text import text_table

DEFAULT_OUT = "reports/latest"


class UsageError(Exception):
    """Bad input from the user: printed as one sentence, exit code 2."""


def _say(line: str) -> None:
    print(f"pmbench: {line}", file=sys.stderr)


def _registry(registry, plugin_paths, say):
    if registry is None:
        from .registry import load_registry

        registry = load_registry(plugin_paths)
        for problem in registry.problems:
            say(problem)
    return registry


def _executor(executor, scheduler, jobs, memory_mb, say):
    """Where the matrix runs, as a context: ``None``/``"local"`` the local pool,
    ``"dask"`` or a ``scheduler`` address a Dask cluster (:mod:`pmbench.cluster`),
    else the given ``concurrent.futures`` Executor."""
    import contextlib

    if executor == "local" and scheduler:
        raise UsageError("--scheduler runs on a Dask cluster: drop --executor local")
    if executor not in (None, "local", "dask"):
        return contextlib.nullcontext(executor)  # the caller's own Executor
    if executor != "dask" and not scheduler:
        return contextlib.nullcontext(None)  # the local pool
    from . import cluster

    try:
        cluster.require_distributed()
    except cluster.MissingExtra as exc:
        raise UsageError(str(exc)) from None
    return cluster.dask_executor(scheduler, workers=jobs, memory_mb=memory_mb, say=say)


def _executor_notes(executor) -> list[str]:
    return executor.notes() if hasattr(executor, "notes") else []


@dataclass
class RunSummary:
    """What ``run`` did: the rows, the verdict counts, where the files are, the exit code."""

    out: Path
    frame: object = None
    elapsed: float = 0.0
    report: Path | None = None
    counts: dict = field(default_factory=dict)
    groups: object = None
    exit_code: int = 0
    notes: list = field(default_factory=list)


def select_cases(registry, names=(), all_cases: bool = False):
    if all_cases:
        return [registry.cases[k] for k in sorted(registry.cases)]
    if not names:
        raise UsageError("name at least one case (or a TOML file), or use --all")
    return [registry.case(c) for c in names]


def run(cases=(), *, all_cases: bool = False, solvers=None, ns=None, params=None, full: bool = False,
        out=DEFAULT_OUT, fresh: bool = False, jobs=None, timeout: float = 120.0, memory_mb=None,
        stability: bool | None = None, report: bool = True, gate: bool = True, retry_timeouts: bool = False,
        compare_to=None, gate_time: float | None = None,
        registry=None, plugin_paths=None, executor=None, scheduler=None, progress=None, command: str = "",
        say=_say) -> RunSummary:
    """``pmbench run``: the matrix, the default stability maps (with ``all_cases``
    unless ``stability`` says otherwise), the verdicts and the report; on the
    local pool, or ``executor`` (``"dask"``, an Executor) or a Dask ``scheduler``."""
    from .runner import plan, run_matrix
    from .store import ResultStore, open_output

    registry = _registry(registry, plugin_paths, say)
    chosen = select_cases(registry, cases, all_cases)
    for s in solvers or []:
        registry.solver(s)
    tasks = plan(registry, chosen, solvers, ns, params or {}, full=full, timeout=timeout)
    if not tasks:
        raise UsageError("no selected solver supports the selected cases")
    where = _executor(executor, scheduler, jobs, memory_mb, say)
    _references(chosen, registry, say)
    fresh, note = open_output(out, command, chosen, fresh)
    if note:
        say(note)
    store = ResultStore(out, fresh=fresh)
    t0 = time.monotonic()
    with where as executor:
        try:
            run_matrix(tasks, store, registry, jobs=jobs, executor=executor, progress=progress, memory_mb=memory_mb,
                       retry_timeouts=retry_timeouts)
        finally:
            store.flush()
        if stability if stability is not None else all_cases:
            from .stability import default_maps

            default_maps(registry, out, jobs=jobs, progress=progress, timeout=timeout, fresh=fresh, solvers=solvers,
                         executor=executor, memory_mb=memory_mb)
    summary = RunSummary(out=Path(out), elapsed=time.monotonic() - t0, notes=_executor_notes(executor))
    summary.frame, groups = judge_directory(Path(out), registry, chosen)
    summary.groups = groups
    summary.counts = verdicts.counts(groups)
    say(f"{len(summary.frame)} runs in {summary.elapsed:.1f} s; results in {store.path}")
    say(verdicts.summary_line(groups))
    for _, g in groups[groups["verdict"].isin(verdicts.GATING)].iterrows():
        label = f"{g['case']} {g['solver']}" + (f" [{g['variant']}]" if g["variant"] else "")
        say(f"  {g['verdict']}: {label}: {g['verdict_detail'][:300]}")
    if gate and verdicts.gate_fails(groups):
        summary.exit_code = 1
    if compare_to is not None:
        _, text, code = compare(compare_to, out, gate_time=gate_time, say=say)
        print(text)
        summary.exit_code = max(summary.exit_code, code)
    if report:
        summary.report = build_report(out, say=say)
    for line in summary.notes:
        say(line)
    return summary


def _references(cases, registry, say) -> None:
    """Compute (once, then from the cache) the reference solutions the cases name."""
    from .exact_solutions.base import ExactNotAvailable
    from .references import ensure

    for case in cases:
        if case.reference is not None:
            try:
                ensure(case, registry, say=say)
            except ExactNotAvailable as exc:
                say(f"{case.name}: {exc}; its runs get no errors")


def own_parameters(registry, cases) -> dict:
    """(case, solver, variant) -> the params text of the case's own settings for every supporting solver."""
    from .params import params_key
    from .runner import case_parameters
    from .solver import changed_parameters, supports

    out = {}
    for case in cases:
        for solver in registry.solvers.values():
            if not supports(solver, case):
                continue
            for label, _ in case.settings(solver.name):
                try:
                    p = case_parameters(case, solver, label)
                except Exception:
                    continue
                out[(case.name, solver.name, label)] = params_key(changed_parameters(solver, p))
    return out


def judge_directory(out: Path, registry, cases=()):
    """Verdicts for the rows in ``out``: ``results.csv`` rewritten with its
    verdict columns, ``convergence.csv`` (orders) and ``verdicts.csv`` (one row
    per case, solver, variant). Returns (results, verdict groups)."""
    from .orders import convergence_table
    from .store import atomic_write_csv, locked, order_columns, read_results

    known = {**registry.cases, **{c.name: c for c in cases}}
    with locked(out):
        rows = read_results(out / "results.csv")
        rows, groups = verdicts.judge(rows, known, own_parameters(registry, known.values()))
        rows = order_columns(rows)
        atomic_write_csv(out / "results.csv", rows)
        (out / "results.csv.log").unlink(missing_ok=True)
        from .exact_solutions import has_exact_solution

        domains = {name: c.domain.x for name, c in known.items() if name in set(rows["case"]) and not has_exact_solution(c)}
        conv = convergence_table(rows, out, domains)
        if len(conv):
            conv = conv.merge(groups[verdicts.GROUP + ["verdict", "verdict_detail"]], on=verdicts.GROUP, how="left")
        atomic_write_csv(out / "convergence.csv", conv)
        atomic_write_csv(out / "verdicts.csv", groups)
    return rows, groups


def build_report(out, say=_say) -> Path:
    """``pmbench report DIR``: rebuild the page from DIR's files (no solver runs)."""
    from .report import build_report as _build

    from .store import RESULT_FILES

    out = Path(out)
    if not any((out / f).exists() or (out / (f + ".log")).exists() for f in RESULT_FILES):
        raise UsageError(f"{out} holds no results (run pmbench run --out {out} first)")
    page = _build(out)
    say(f"report {page}")
    return page


def stability(case, solver, *, param=None, values=None, ns=(), out=DEFAULT_OUT, jobs=None, timeout=120.0,
              memory_mb=None, report: bool = True, registry=None, plugin_paths=None, executor=None, scheduler=None,
              progress=None, command: str = "", say=_say):
    """``pmbench stability``: one map of outcomes over (param value) x n (where: as for :func:`run`)."""
    from .stability import stability_map
    from .store import open_output

    registry = _registry(registry, plugin_paths, say)
    if not values:
        raise UsageError("give the values to sweep with --cfl, --dt or --values")
    case = registry.case(case)
    where = _executor(executor, scheduler, jobs, memory_mb, say)
    fresh, note = open_output(out, command, [case])
    if note:
        say(note)
    with where as executor:
        store = stability_map(registry, case, solver, param or "cfl", values, ns, out, jobs=jobs, timeout=timeout,
                              progress=progress, executor=executor, memory_mb=memory_mb)
    if report:
        build_report(out, say=say)
    for line in _executor_notes(executor):
        say(line)
    return store


def scaling(case, solver, ns, *, repeat: int = 1, out=DEFAULT_OUT, timeout=120.0, report: bool = True,
            registry=None, plugin_paths=None, executor=None, scheduler=None, progress=None, command: str = "",
            say=_say):
    """``pmbench scaling``: wall time against n in one process — this one, or one
    Dask worker (``executor="dask"`` or a ``scheduler``) — with the fitted exponent."""
    from .scaling import scaling_study, store_scaling
    from .store import open_output

    registry = _registry(registry, plugin_paths, say)
    case = registry.case(case)
    registry.solver(solver)  # an unknown name is exit 2 before anything starts
    where = _executor(executor, scheduler, 1, None, say)
    fresh, note = open_output(out, command, [case])
    if note:
        say(note)
    with where as ex:
        if ex is None:
            frame = scaling_study(registry, case, solver, ns, out_dir=out, timeout=timeout, progress=progress,
                                  repeat=repeat)
        else:
            frame = _scaling_on_cluster(ex, case, solver, ns, timeout, repeat, registry.plugin_paths)
            store_scaling(out, frame)
    exp = frame.attrs.get("exponent", float("nan"))
    say(f"{registry.solver(solver).name} on {case.name}: wall time ~ n^{exp:.3f}")
    if report:
        build_report(out, say=say)
    return frame


def _scaling_on_cluster(ex, case, solver, ns, timeout, repeat, plugin_paths):
    """The whole scaling study as one task on one Dask worker (see :mod:`pmbench.scaling`)."""
    from .cluster import ClusterError
    from .cluster_worker import scaling_on_worker

    plugins = ex.ship(plugin_paths) if hasattr(ex, "ship") else ""
    try:
        frame, attrs = ex.submit(scaling_on_worker, case, solver, list(ns), timeout, repeat, plugins).result()
    except ClusterError:
        raise
    except Exception as exc:
        raise ClusterError(f"the scaling study failed on its Dask worker ({type(exc).__name__}: {exc})") from None
    frame.attrs.update(attrs)
    return frame


def list_items(what="all", *, registry=None, plugin_paths=None, say=_say) -> str:
    """``pmbench list``: the registered solvers and/or cases as text tables."""
    from .solver import parameter_table

    registry = _registry(registry, plugin_paths, say)
    parts = []
    if what in ("solvers", "all"):
        rows = []
        for name in sorted(registry.solvers):
            s = registry.solvers[name]
            params = ", ".join(f"{k}={p.default!r}" for k, p in parameter_table(s).items())
            rows.append((name, getattr(s, "family", ""), ",".join(s.equations), params))
        parts.append(text_table(rows, ("solver", "family", "equations", "parameters")))
    if what in ("cases", "all"):
        rows = [(n, c.equations, c.title, " ".join(map(str, c.run.resolutions)))
                for n, c in sorted(registry.cases.items())]
        parts.append(text_table(rows, ("case", "equations", "title", "resolutions")))
    return "\n\n".join(parts)


def save_baseline(target, source=DEFAULT_OUT, force: bool = False, say=_say) -> Path:
    """``pmbench baseline save DIR --from RESULTS``: bless the results as a baseline."""
    from .compare import CompareError, save_baseline as _save

    try:
        path, rows = _save(target, source, force)
    except CompareError as exc:
        raise UsageError(str(exc)) from None
    say(f"saved {rows} rows of {source} as the baseline {path}")
    return path


def compare(base, new=DEFAULT_OUT, *, rel: float = 0.01, gate_time: float | None = None, say=_say):
    """``pmbench compare BASE NEW``: the changes, as text, and the exit code
    (1 on a status, accuracy or order regression, or a time ratio over ``gate_time``)."""
    from .compare import CompareError, compare as _compare, render

    try:
        cmp = _compare(base, new, rel=rel)
    except CompareError as exc:
        raise UsageError(str(exc)) from None
    text = render(cmp)
    slow = cmp.time_regressions(gate_time)
    code = 1 if len(cmp.regressions) or len(slow) else 0
    return cmp, text, code


def cache(action: str = "show", say=_say) -> str:
    """``pmbench cache [clear]``: where the compiled kernels are, or delete them."""
    from . import kernel_cache

    if action == "clear":
        count = kernel_cache.clear()
        return f"removed {count} cached kernel files from {kernel_cache.cache_dir()}"
    where = kernel_cache.cache_dir()
    return str(where) if where is not None else "numba caching is off (no writable folder)"
