"""Named parameters (of a solver, or of an equation system) and how a value
given by a user reaches them.

A :class:`Param` has a default, a one-line meaning, and optionally the allowed
values (``choices``) or a ``check(value) -> problem | None``; the default also
fixes the type a value is coerced to (a CLI string ``"0.3"`` becomes a float
for a float default). :func:`resolve` applies layers of overrides in order
(e.g. a case's ``[solver.X]`` table, a variant, ``--param``) and validates
each value once, raising :class:`ParameterError` with one sentence naming
where the value came from.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, Callable, Iterable

# numbers beyond this are refused as parameter values: no physical or
# numerical parameter of a 1D benchmark needs them, and they overflow later
LARGEST = 1e100


class ParameterError(ValueError):
    """A parameter that does not exist, or a value it does not admit; one sentence."""


def _shown(value, limit: int = 80) -> str:
    """A value (or a key) as a message quotes it: its repr, shortened (a case
    file can hand over a megabyte of text or a 3000-element list)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def _key(key) -> str:
    text = str(key)
    return text if text.isidentifier() and len(text) <= 60 else _shown(text, 60)


@dataclass(frozen=True)
class Param:
    """A parameter: ``default`` (None: required), ``description`` (one line),
    ``choices`` (the allowed values) or ``check`` (returns what is wrong with a
    value, e.g. ``"a positive number"``, or None)."""

    default: Any
    description: str
    choices: tuple | None = None
    check: Callable[[Any], str | None] | None = None

    def problem(self, value) -> str | None:
        """What is wrong with an already coerced value, or None."""
        if self.choices is not None and value not in self.choices:
            return "one of " + ", ".join(map(str, self.choices))
        if self.check is not None:
            return self.check(value)
        return None


def as_param(spec) -> Param:
    """A Param from a Param, a ``(default, description[, choices])`` tuple, or a bare default."""
    if isinstance(spec, Param):
        return spec
    if isinstance(spec, tuple) and len(spec) in (2, 3):
        return Param(*spec)
    return Param(spec, "")


# --- checks --------------------------------------------------------------------

def positive(v) -> str | None:
    return None if v > 0 else "a positive number"


def non_negative(v) -> str | None:
    return None if v >= 0 else "a non-negative number"


def at_least(lo: float) -> Callable[[Any], str | None]:
    return lambda v: None if v >= lo else f"a number >= {lo:g}"


def between(lo: float, hi: float, closed: bool = True) -> Callable[[Any], str | None]:
    if closed:
        return lambda v: None if lo <= v <= hi else f"a number in [{lo:g}, {hi:g}]"
    return lambda v: None if lo < v < hi else f"a number in ({lo:g}, {hi:g})"


# --- coercion ------------------------------------------------------------------

def _finite_float(value, what: str) -> float:
    try:
        f = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"{what} must be a number, got {_shown(value)}") from None
    if not math.isfinite(f) or abs(f) >= LARGEST:
        raise ParameterError(f"{what} must be a finite number with |value| < {LARGEST:g}, got {_shown(value)}")
    return f


def coerce(value: Any, default: Any, what: str):
    """A value (a CLI string, a TOML value) converted to the type of the default."""
    if isinstance(default, bool):
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("true", "1", "yes", "on"):
            return True
        if isinstance(value, str) and value.lower() in ("false", "0", "no", "off"):
            return False
        raise ParameterError(f"{what} must be true or false, got {_shown(value)}")
    if isinstance(default, int):
        if isinstance(value, bool) or isinstance(value, str) and len(value) > 40:
            raise ParameterError(f"{what} must be an integer, got {_shown(value)}")
        f = _finite_float(value, what)
        if not f.is_integer():
            raise ParameterError(f"{what} must be an integer, got {_shown(value)}")
        return int(f)
    if isinstance(default, float) or (default is None and _looks_numeric(value)):
        if isinstance(value, bool):
            raise ParameterError(f"{what} must be a number, got {_shown(value)}")
        return _finite_float(value, what)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ParameterError(f"{what} must be a string, got {_shown(value)}")
        return value
    return value


def _looks_numeric(value) -> bool:
    if isinstance(value, bool):
        return False
    try:
        float(value)
        return True
    except (TypeError, ValueError, OverflowError):
        return False


def resolve(table: dict[str, Param], layers: Iterable[tuple[str, dict]], owner: str) -> dict:
    """The defaults of ``table`` updated by each ``(where, overrides)`` layer in
    order, every value coerced and checked. ``where`` prefixes the message
    (e.g. ``"cases/sod.toml: [solver.sph]."``; empty: ``"parameter 'k' of owner"``)."""
    params = {k: p.default for k, p in table.items()}
    for where, overrides in layers:
        for key, value in (overrides or {}).items():
            label = f"{where}{_key(key)}" if where else f"parameter '{_key(key)}' of {owner}"
            if key not in table:
                known = ", ".join(table) or "none"
                raise ParameterError(f"{label} is not a parameter of {owner} (its parameters: {known})")
            spec = table[key]
            value = coerce(value, spec.default, label)
            problem = spec.problem(value)
            if problem:
                raise ParameterError(f"{label} must be {problem}, got {_shown(value)}")
            params[key] = value
    return params


def params_key(params: dict) -> str:
    """A canonical JSON text of a parameter dict (for result rows and resume)."""
    return json.dumps(params, sort_keys=True, default=str)
