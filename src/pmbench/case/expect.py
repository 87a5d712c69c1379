"""Expected results of a case, per solver and variant (the ``[expect]`` tables).

::

    [expect.fv-reference]
    order = { rho = 0.8 }          # fitted L1 order over the default resolutions at least this
    l1 = { rho = 6e-4 }            # L1 error at the finest default n at most this
    drift = 1e-12                  # |drift| of every conserved total at most this, at every n
    [expect.characteristics]
    fails = "crossed"              # an expected failure: every run fails, its reason contains this
                                   # (or a list of texts: any of them)
    [expect.sph.variants.no-conductivity]
    min = { blip_p = 0.05 }        # a designed failure mode that runs: the defect must show
    [expect.conservative-particles]
    exact = true                   # error at round-off: L1 <= 1e-12 of the exact solution's L1 norm

Keys: ``order``, ``order_last`` (per field), ``l1``, ``linf`` (per field),
``drift`` (a number for every total, or per total), ``exact``, ``fails``,
``max`` and ``min`` (bounds on any numeric column of the row at the finest
default n, e.g. a diagnostic), ``note`` (one line shown with the verdict),
``variants`` (tables of the same keys per variant label; a variant without
its own table has no expectation).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any, Mapping

from .model import CaseError, key_text
from .numbers import is_number

ROUND_OFF = 1e-12


def round_off_limit(norm: float) -> float:
    """The largest L1 error that is still round-off: ROUND_OFF times the exact
    field's L1 norm, or ROUND_OFF itself where that field vanishes (u = 0 of a
    lake at rest) or has no norm."""
    return ROUND_OFF * norm if math.isfinite(norm) and norm > 0 else ROUND_OFF

FIELD_KEYS = ("order", "order_last", "l1", "linf")
KEYS = (*FIELD_KEYS, "drift", "exact", "fails", "max", "min", "note", "variants")


@dataclass(frozen=True)
class Expectation:
    """What one (solver, variant) must show on a case; empty mappings mean no bound."""

    order: Mapping[str, float] = field(default_factory=dict)
    order_last: Mapping[str, float] = field(default_factory=dict)
    l1: Mapping[str, float] = field(default_factory=dict)
    linf: Mapping[str, float] = field(default_factory=dict)
    drift: Mapping[str, float] = field(default_factory=dict)  # total -> bound; "*" for every total
    exact: bool = False
    fails: tuple[str, ...] | None = None  # an expected failure: the reason contains one of these
    max: Mapping[str, float] = field(default_factory=dict)
    min: Mapping[str, float] = field(default_factory=dict)
    note: str = ""

    @property
    def empty(self) -> bool:
        return not (self.order or self.order_last or self.l1 or self.linf or self.drift or self.exact
                    or self.fails is not None or self.max or self.min)

    def drift_bound(self, total: str) -> float | None:
        return self.drift.get(total, self.drift.get("*"))


def _number(source, label, v, positive=True) -> float:
    if not is_number(v) or (positive and not v > 0):
        raise CaseError(f"{source}: {label} must be a {'positive ' if positive else ''}number, got {v!r}"[:300])
    return float(v)


def _table_of_numbers(source, label, v, names, what, positive=True) -> dict:
    if not isinstance(v, Mapping) or not v:
        raise CaseError(f"{source}: {label} must be a table {{ {what} = number }}, got {v!r}"[:300])
    out = {}
    for k, x in v.items():
        if names is not None and k not in names:
            raise CaseError(f"{source}: {label}.{key_text(k)} is not a {what} of this case (expected one of {', '.join(names)})")
        out[str(k)] = _number(source, f"{label}.{key_text(k)}", x, positive)
    return out


def _one(source: str, label: str, t, fields, totals) -> Expectation:
    if not isinstance(t, Mapping):
        raise CaseError(f"{source}: [{label}] must be a table of expectations, got {t!r}"[:300])
    unknown = sorted(set(t) - set(KEYS))
    if unknown:
        raise CaseError(f"{source}: [{label}].{key_text(unknown[0])} is not a known key (expected one of {', '.join(KEYS)})")
    kw: dict[str, Any] = {}
    for key in FIELD_KEYS:
        if key in t:
            kw[key] = _table_of_numbers(source, f"[{label}].{key}", t[key], fields, "field",
                                        positive=key not in ("order", "order_last"))
    if "drift" in t:
        d = t["drift"]
        kw["drift"] = ({"*": _number(source, f"[{label}].drift", d)} if not isinstance(d, Mapping)
                       else _table_of_numbers(source, f"[{label}].drift", d, totals, "conserved total"))
    if "exact" in t:
        if not isinstance(t["exact"], bool):
            raise CaseError(f"{source}: [{label}].exact must be true or false, got {t['exact']!r}"[:300])
        kw["exact"] = t["exact"]
    if "fails" in t:
        f = t["fails"]
        texts = [f] if isinstance(f, str) else f
        if not (isinstance(texts, list) and texts and all(isinstance(x, str) and x.strip() and len(x) <= 200
                                                          for x in texts)):
            raise CaseError(f"{source}: [{label}].fails must be a short text the failure reason contains "
                            f"(or a list of them), got {f!r}"[:300])
        kw["fails"] = tuple(texts)
    for key in ("max", "min"):
        if key in t:
            kw[key] = _table_of_numbers(source, f"[{label}].{key}", t[key], None, "result column", positive=False)
    if "note" in t:
        if not isinstance(t["note"], str) or len(t["note"]) > 300 or "\n" in t["note"]:
            raise CaseError(f"{source}: [{label}].note must be one line of text")
        kw["note"] = t["note"]
    exp = Expectation(**kw)
    if exp.fails is not None and (exp.order or exp.order_last or exp.l1 or exp.linf or exp.exact or exp.drift):
        raise CaseError(f"{source}: [{label}] expects a failure (fails) and bounds on results at once; "
                        "give one or the other")
    return exp


def parse_expectations(source: str, t, fields, totals) -> dict[str, dict[str, Expectation]]:
    """``{solver: {variant label ('' for the base run): Expectation}}`` from the ``[expect]`` table."""
    if not isinstance(t, Mapping):
        raise CaseError(f"{source}: [expect] must be a table of solver tables, got {t!r}"[:300])
    out: dict[str, dict[str, Expectation]] = {}
    for solver, table in t.items():
        solver_key = key_text(solver)
        if not isinstance(table, Mapping):
            raise CaseError(f"{source}: [expect.{solver_key}] must be a table of expectations, got {table!r}"[:300])
        base = {k: v for k, v in table.items() if k != "variants"}
        out[solver] = {"": _one(source, f"expect.{solver_key}", base, fields, totals)} if base else {}
        variants = table.get("variants", {})
        if not isinstance(variants, Mapping):
            raise CaseError(f"{source}: [expect.{solver_key}.variants] must be a table of variant tables")
        for label, vt in variants.items():
            out[solver][label] = _one(source, f"expect.{solver_key}.variants.{key_text(label)}", vt, fields, totals)
    return out
