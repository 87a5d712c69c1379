"""What counts as a number in a case file: finite, with ``|value| < 1e100``
and, unless zero, ``|value| > 1e-100`` (double precision holds such a value
and its square; a huge integer is refused without converting it)."""

from __future__ import annotations

LARGEST = 1e100
SMALLEST = 1e-100
NUMBER = f"a number (finite, {SMALLEST:g} < |value| < {LARGEST:g}, or 0)"


def is_number(v) -> bool:
    """A finite number double precision handles (see the module docstring)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    if not abs(v) < LARGEST:  # also NaN; exact for huge ints
        return False
    return v == 0 or abs(v) > SMALLEST
