"""Argument checks shared by the solver and the environments: each returns the value in its
working type or raises ``ValueError`` naming the argument and what it must be.  Strings,
booleans and None are never numbers here (``float("1")`` would accept a string, ``True``
would pass for 1)."""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["floats", "number", "flag", "finite_real"]


def finite_real(value) -> bool:
    """Is ``value`` a real number (numpy's too; not a boolean) with a finite float value?  An
    integer past float range is not (``math.isfinite`` raises ``OverflowError`` on it)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def floats(name: str, value, shape: tuple | None = None, hint: str = "") -> np.ndarray:
    """``value`` as a finite float array (of ``shape`` where given)."""
    def bad():
        want = f" of shape {shape}" if shape is not None else ""
        return ValueError(f"{name}={value!r} must be finite numbers{want}{(': ' + hint) if hint else ''}.")

    if isinstance(value, (str, bytes, dict, set)) or value is None:
        raise bad()
    try:
        raw = np.asarray(value, dtype=object)
        if any(isinstance(x, (str, bytes, bool, np.bool_, dict, set)) or x is None for x in raw.ravel()):
            raise bad()
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise bad() from None
    if (shape is not None and arr.shape != shape) or not np.all(np.isfinite(arr)):
        raise bad()
    return arr


def number(name: str, value, lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False,
           unit: str = "") -> float:
    """A finite real number in ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``)."""
    ok = finite_real(value) and (value > lo if lo_open else value >= lo) and value <= hi
    if not ok:
        rng = ("" if lo == -math.inf and hi == math.inf else
               f" {'>' if lo_open else '>='} {lo:g}" if hi == math.inf else
               f" in {'(' if lo_open else '['}{lo:g}, {hi:g}]")
        raise ValueError(f"{name}={value!r} must be a finite number{rng}{(' ' + unit) if unit else ''}.")
    return float(value)


def flag(name: str, value) -> bool:
    """True or False (numpy booleans welcome; 0, 1, "yes" and None are not flags)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name}={value!r}: pass True or False.")
    return bool(value)
