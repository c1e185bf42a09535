"""Bounds per joint: ``lower`` and ``upper``, with a symmetric shortcut.

A bound is given either as one positive number per joint (symmetric: ``[-b, b]``) or as a
``[lower, upper]`` pair per joint, as toppra's velocity constraint accepts (dof,) or (dof, 2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from coordspace.exceptions import ModelError

__all__ = ["as_bounds", "as_per_joint", "finite_number"]


def finite_number(x: object, field: str) -> float:
    """``x`` as a float; :class:`ModelError` unless it is a finite number (not a bool)."""
    if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise ModelError(field, x, "must be a number")
    value = float(x)
    if not math.isfinite(value):
        raise ModelError(field, x, "must be a finite number")
    return value


def as_bounds(
    values: object, n: int, field: str, *, contain_zero: bool = False
) -> tuple[tuple[float, float], ...]:
    """Normalise per-joint bounds to a tuple of ``(lower, upper)`` pairs.

    Args:
        values: ``n`` positive numbers (symmetric bounds), or ``n`` pairs ``[lower, upper]``,
            or an array of shape (n,) or (n, 2).
        n: Number of joints.
        field: Name used in error messages, e.g. ``torque_limits``.
        contain_zero: Require ``lower ≤ 0 ≤ upper`` (rest must be admissible).

    Returns:
        ``n`` pairs with ``lower < upper``.

    Raises:
        ModelError: Wrong count, non-numbers, non-positive symmetric bounds, lower ≥ upper.
    """
    if isinstance(values, np.ndarray):
        values = values.tolist()
    if not isinstance(values, Sequence) or isinstance(values, (str, bytes)):
        raise ModelError(field, values,
                         f"must be a list of {n} numbers or {n} [lower, upper] pairs")
    if len(values) != n:
        raise ModelError(
            field, values, f"must have one entry per joint ({n}), has {len(values)}"
        )
    pairs = []
    for j, item in enumerate(values):
        where = f"{field}[{j}]"
        if isinstance(item, (Sequence, np.ndarray)) and not isinstance(item, (str, bytes)):
            if len(item) != 2:
                raise ModelError(where, item, "must be a [lower, upper] pair")
            lower = finite_number(item[0], f"{where}[0]")
            upper = finite_number(item[1], f"{where}[1]")
            if not lower < upper:
                raise ModelError(where, list(item), "must have lower < upper")
        else:
            b = finite_number(item, where)
            if b <= 0:
                raise ModelError(where, item, "must be > 0 (symmetric bound [-b, b])")
            lower, upper = -b, b
        if contain_zero and not lower <= 0.0 <= upper:
            raise ModelError(where, [lower, upper], "must contain 0 (lower ≤ 0 ≤ upper)")
        pairs.append((lower, upper))
    return tuple(pairs)


def as_per_joint(
    values: object, n: int, field: str, *, nonnegative: bool = True
) -> tuple[float, ...]:
    """Normalise one number per joint (e.g. friction coefficients).

    Args:
        values: A number (same for every joint) or ``n`` numbers.
        n: Number of joints.
        field: Name used in error messages.
        nonnegative: Require every value ≥ 0.

    Returns:
        ``n`` floats.
    """
    if isinstance(values, np.ndarray):
        values = values.tolist()
    if isinstance(values, (int, float, np.integer, np.floating)) and not isinstance(values, bool):
        values = [values] * n
    if not isinstance(values, Sequence) or isinstance(values, (str, bytes)):
        raise ModelError(field, values, f"must be a number or a list of {n} numbers")
    if len(values) != n:
        raise ModelError(field, values, f"must have one entry per joint ({n}), has {len(values)}")
    out = []
    for j, item in enumerate(values):
        v = finite_number(item, f"{field}[{j}]")
        if nonnegative and v < 0:
            raise ModelError(f"{field}[{j}]", item, "must be ≥ 0")
        out.append(v)
    return tuple(out)
