"""Reference solutions: a case without a closed-form solution (Shu-Osher,
Woodward-Colella) names ``reference = { solver = "fv-reference", n = ... }``;
that solver's run at n is computed once, stored, and every other run of the
case is compared with it. Errors against it are labelled "vs reference
(solver, n = ...)", never "exact".

The reference's own accuracy is measured beside it: ``self_l1[f]``, the L1
difference between the reference at n and at n/2 (for a first-order-at-shocks
method, about the error of the n/2 run, so an upper estimate of the
reference's own error). A run whose error is below it is "at reference accuracy".

Storage: content-keyed (the case's equations, parameters, domain, initial
data, t_end, the reference spec and pmbench's version) in the per-user cache
folder, ``~/.cache/pmbench/references/<key>.npz`` (beside the kernel cache,
moved by ``PMBENCH_CACHE_DIR``; a temporary folder if that is not writable).
"""

from __future__ import annotations

import hashlib
import pickle
import tempfile
from pathlib import Path

import numpy as np

from .base import ExactNotAvailable, ExactSolution

_MEMORY: dict[str, dict] = {}


def reference_key(case) -> str:
    from .._version import __version__

    content = (case.equations, sorted(case.parameters.items(), key=lambda kv: kv[0]), case.domain, case.initial,
               case.run.t_end, sorted(case.reference.items(), key=lambda kv: kv[0]), __version__)
    return hashlib.sha1(pickle.dumps(content)).hexdigest()[:20]


def reference_folder() -> Path:
    from ..kernel_cache import default_cache_root

    root = default_cache_root()
    for folder in ([root / "references"] if root is not None else []) + [Path(tempfile.gettempdir()) / "pmbench-references"]:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            return folder
        except OSError:
            continue
    raise ExactNotAvailable("no writable folder for reference solutions")


def label(case) -> str:
    ref = case.reference
    return f"vs reference ({ref['solver']}, n = {ref['n']})"


def path_of(case) -> Path:
    return reference_folder() / f"{reference_key(case)}.npz"


def load(case) -> dict | None:
    """The stored reference of a case (this process's copy, else its file), or None."""
    key = reference_key(case)
    if key in _MEMORY:
        return _MEMORY[key]
    path = path_of(case)
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: (z[k] if z[k].ndim else z[k].item()) for k in z.files}
    except (OSError, ValueError):
        return None
    _MEMORY[key] = data
    return data


def remember(case, data: dict) -> None:
    _MEMORY[reference_key(case)] = data


class ReferenceSolution(ExactSolution):
    """A stored run seen as a solution at ``t_end``: piecewise constant on its
    cells (a grid method) or linear between its particles. Cell averages over
    other cells integrate its piecewise-constant conserved densities exactly."""

    def __init__(self, case, data: dict):
        super().__init__(case.system, case.parameters, case.domain)
        self.case, self.data = case, data
        self.t_end = float(data["t"])
        self.self_l1 = {f: float(data[f"self_l1_{f}"]) for f in case.fields if f"self_l1_{f}" in data}
        self.label = label(case)

    def _check(self, t):
        if abs(float(t) - self.t_end) > 1e-9 * max(1.0, abs(self.t_end)):
            raise ExactNotAvailable(f"the reference solution exists at t = {self.t_end:g} only")

    def sample(self, x, t):
        self._check(t)
        x = np.asarray(x, dtype=float)
        d = self.data
        if "cell_edges" in d:
            edges = d["cell_edges"]
            i = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
            return {f: d[f"field_{f}"][i] for f in self.fields}
        return {f: np.interp(x, d["x"], d[f"field_{f}"]) for f in self.fields}

    def waves(self, t):
        self._check(t)
        return []

    def cell_averages(self, edges, t, order: int = 10):
        d = self.data
        if "cell_edges" not in d:
            return super().cell_averages(edges, t, order)
        self._check(t)
        ref_edges = d["cell_edges"]
        q = {f: d[f"field_{f}"] for f in self.fields}
        U = self.system.conserved_densities(q, self.params, 0.5 * (ref_edges[1:] + ref_edges[:-1]))
        edges = np.asarray(edges, dtype=float)
        out = {}
        for k, dens in U.items():
            cum = np.concatenate([[0.0], np.cumsum(dens * np.diff(ref_edges))])
            at = np.interp(edges, ref_edges, cum)  # exact: the cumulative integral is piecewise linear
            out[k] = np.diff(at) / np.diff(edges)
        return out


def reference_solution(case) -> ReferenceSolution:
    data = load(case)
    if data is None:
        raise ExactNotAvailable(f"the reference solution of {case.name} has not been computed yet "
                                f"(pmbench run {case.name} computes it once)")
    return ReferenceSolution(case, data)
