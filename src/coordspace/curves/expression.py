r"""Safe arithmetic expressions of s1, with exact first and second derivatives.

A coordination curve may be given in a scenario file as s2 = f(s1), e.g. ``"s1**2"``. The
text is user input, so it is never handed to Python (no ``eval``, ``exec``, ``compile`` or
``ast``): a tokenizer and a recursive-descent parser turn it into a small immutable tree,
which is evaluated on numpy arrays in forward mode, carrying (f, f', f'') through every node
with the sum, product, quotient, power and chain rules.

The language, with Python's precedence (lowest first)::

    expression := term (("+" | "-") term)*
    term       := factor (("*" | "/") factor)*
    factor     := ("+" | "-") factor | power
    power      := atom ["**" factor]                (right-associative: 2**3**2 = 2**9)
    atom       := number | "s1" | "pi" | function "(" expression ")" | "(" expression ")"

so ``-s1**2`` is -(s1²) and ``2**-1`` is 0.5. Numbers are decimal, with an optional
fraction and exponent (``2``, ``0.5``, ``.5``, ``1e-3``). The functions are
:data:`FUNCTIONS`: sqrt, sin, cos, tan, exp and log (natural). For a**b with b free of s1,
the power rule is used; otherwise a**b = exp(b log a), defined for a > 0.

Values outside a function's domain give nan or ±inf (numpy's rules, without warnings);
whoever uses the values decides what is acceptable (:mod:`coordspace.curves.coordination` rejects
them). Where the rules meet an indeterminate form at a point x where f is finite (a
sub-expression's infinite derivative multiplied by a zero, e.g. s1*sqrt(s1) at s1 = 0:
f' = sqrt(s1) + s1/(2 sqrt(s1)) = 0 + 0·∞), the derivative there is its limit at x, from
the side or sides where f is defined (:func:`derivative_limit`): 0 for the slope of
s1*sqrt(s1) at 0, +inf for its second derivative 3/(4 sqrt(s1)); nan where no limit exists
(the sides disagree, as for the slope of sqrt((s1 - 0.5)**2) at 0.5, or the derivative
oscillates).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from coordspace.curves.expression_syntax import (
    CONSTANTS,
    FUNCTIONS,
    MAX_DEPTH,
    MAX_LENGTH,
    MAX_NESTING,
    VARIABLE,
    Binary,
    Call,
    Node,
    Number,
    Unary,
    Variable,
    parse_tree,
)
from coordspace.curves.jets import BINARY, call
from coordspace.exceptions import CurveError

__all__ = [
    "CONSTANTS",
    "FUNCTIONS",
    "MAX_DEPTH",
    "MAX_LENGTH",
    "MAX_NESTING",
    "VARIABLE",
    "Binary",
    "Call",
    "Expression",
    "ExpressionValue",
    "Node",
    "Number",
    "Unary",
    "Variable",
    "derivative_limit",
    "parse_expression",
]

_DEFAULT_FIELD = "coordination.curve"


# ------------------------------------------------------------------------ values
@dataclass(frozen=True)
class ExpressionValue:
    """f(s1) and its exact derivatives, each of the shape of s1 (floats for a scalar s1).

    Attributes:
        value: f(s1).
        first: df/ds1.
        second: d²f/ds1².
    """

    value: np.ndarray
    first: np.ndarray
    second: np.ndarray


@dataclass(frozen=True)
class Expression:
    """A parsed expression of s1; build it with :func:`parse_expression`.

    Attributes:
        text: The text it was parsed from, without surrounding whitespace.
        tree: Its expression tree.
    """

    text: str
    tree: Node
    _program: tuple = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # post-order, built without recursion so that evaluation needs none either
        order, stack = [], [self.tree]
        while stack:
            node = stack.pop()
            order.append(node)
            if isinstance(node, Unary):
                stack.append(node.operand)
            elif isinstance(node, Binary):
                stack.extend((node.left, node.right))
            elif isinstance(node, Call):
                stack.append(node.argument)
        object.__setattr__(self, "_program", tuple(reversed(order)))

    def __str__(self) -> str:
        return self.text

    def evaluate(self, s1: np.ndarray | float) -> ExpressionValue:
        """f(s1), f'(s1) and f''(s1), exactly (up to rounding).

        Where a derivative is indeterminate (nan) although f is finite, it is replaced by
        its limit (:func:`derivative_limit`).

        Args:
            s1: Values of the variable, any shape (a scalar gives floats).

        Returns:
            An :class:`ExpressionValue` of arrays of the shape of ``s1``.
        """
        x = np.asarray(s1, dtype=float)
        v, d1, d2 = self._jet(x)
        todo = np.isfinite(v) & (np.isnan(d1) | np.isnan(d2)) & np.isfinite(x)
        if todo.any():
            at = x[todo]
            for order, d in ((1, d1), (2, d2)):
                sel = np.isnan(d[todo])
                if sel.any():
                    filled = d[todo]
                    filled[sel] = [derivative_limit(self, float(a), order) for a in at[sel]]
                    d[todo] = filled
        if x.ndim == 0:
            return ExpressionValue(float(v), float(d1), float(d2))
        return ExpressionValue(v, d1, d2)

    def _jet(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """f, f', f'' by the forward-mode rules alone, arrays of the shape of ``x``."""
        stack: list[tuple] = []
        with np.errstate(all="ignore"):
            for node in self._program:
                if isinstance(node, Number):
                    stack.append((np.float64(node.value), 0.0, 0.0, True))
                elif isinstance(node, Variable):
                    stack.append((x, 1.0, 0.0, False))
                elif isinstance(node, Unary):
                    v, d1, d2, const = stack.pop()
                    stack.append((-v, -d1, -d2, const))
                elif isinstance(node, Binary):
                    right = stack.pop()
                    stack.append(BINARY[node.op](stack.pop(), right))
                else:
                    stack.append(call(node.function, stack.pop()))
        (v, d1, d2, _), = stack
        v, d1, d2 = (np.broadcast_to(np.asarray(a, dtype=float), x.shape).copy()
                     for a in (v, d1, d2))
        return v, d1, d2

    def __call__(self, s1: np.ndarray | float) -> np.ndarray:
        """f(s1), of the shape of ``s1``."""
        return self.evaluate(s1).value


def parse_expression(text: str, field: str = _DEFAULT_FIELD) -> Expression:
    """Parse ``text``, an arithmetic expression of s1, safely.

    Args:
        text: The expression, e.g. ``"s1**2"`` or ``"3*s1**2 - 2*s1**3"``; at most
            :data:`MAX_LENGTH` characters.
        field: Name of the input, used in error messages (e.g. the scenario field).

    Returns:
        The parsed :class:`Expression`.

    Raises:
        CurveError: ``text`` is not a string, is empty, too long or too deeply nested, or
            is not a valid expression; the message gives the column (also in the error's
            ``column``; counted from 1 in the text without surrounding whitespace) and what
            was expected there.
    """
    if not isinstance(text, str):
        raise CurveError(field, text, "must be a string: an expression of s1, e.g. \"s1**2\"")
    stripped = text.strip()
    if not stripped:
        raise CurveError(field, text, "expected s2 as an expression of s1, e.g. \"s1**2\"",
                         message="the expression is empty; expected s2 as an expression of "
                                 "s1, e.g. \"s1**2\"")
    if len(stripped) > MAX_LENGTH:
        raise CurveError(field, f"{stripped[:40]}...", f"at most {MAX_LENGTH} characters",
                         message=f"the expression has {len(stripped)} characters, at most "
                                 f"{MAX_LENGTH} are accepted")
    tree = parse_tree(stripped, field)
    return Expression(stripped, tree)


# ------------------------------------------------------------------------ limits
#: Steps h of the limit: 2**-12, 2**-18 and 2**-24 (times max(1, |x|)), small enough to see
#: the limit and large enough that rounding (about eps/h² in a second derivative) stays far
#: below what counts as a change.
_LIMIT_STEPS = (2.0**-12, 2.0**-18, 2.0**-24)
#: Differences between the derivatives at those steps smaller than this (relative to 1 and
#: to their size) mean the derivative has settled.
_LIMIT_SETTLED = 1e-6
#: Differences shrinking by a factor below this converge (d ≈ L + c h^p, p > 0.025); the
#: others do not (d ≈ c h^p with p < 0, or c log h).
_LIMIT_SHRINK = 0.9


def derivative_limit(expression: Expression, x: float, order: int) -> float:
    """The limit of the ``order``-th derivative (1 or 2) of ``expression`` at ``x``.

    For a point where the forward-mode rules give an indeterminate form. The derivative is
    evaluated at x ± h for three steps h shrinking by 64 each: on each side where f is
    defined, a derivative whose differences shrink (as for L + c h^p, p > 0) converges, to
    the extrapolation of its geometric tail; one whose differences do not shrink (c h^p with
    p < 0, c log h) diverges, to ±inf. Both sides must agree where both are defined.

    Args:
        expression: The expression.
        x: The point.
        order: 1 (f') or 2 (f'').

    Returns:
        The limit, ±inf where the derivative diverges, nan where there is none.
    """
    scale = max(1.0, abs(x))
    limits = []
    for side in (1.0, -1.0):
        at = x + side * scale * np.array(_LIMIT_STEPS)
        value, *derivatives = expression._jet(at)
        d = derivatives[order - 1]
        if not (np.all(np.isfinite(value)) and np.all(np.isfinite(d))):
            continue  # f is not defined (or not smooth) on this side
        limits.append(_tail_limit(d))
    if not limits:
        return math.nan
    if len(limits) == 2 and not _same_limit(*limits):
        return math.nan
    return limits[0]


def _tail_limit(d: np.ndarray) -> float:
    """The limit of a sequence d0, d1, d2 taken at geometrically shrinking steps."""
    step1, step2 = d[1] - d[0], d[2] - d[1]
    ratio = step2 / step1 if step1 != 0 else math.inf
    if 0 < ratio < _LIMIT_SHRINK:  # d ≈ L + c h^p, p > 0: L = d2 + step2·ratio/(1 − ratio)
        return float(d[2] + step2 * ratio / (1 - ratio))
    if abs(step2) <= _LIMIT_SETTLED * max(1.0, abs(d[2])):
        return float(d[2])
    if ratio >= _LIMIT_SHRINK:  # d ≈ c h^p with p < 0, or c log h: it diverges
        return math.copysign(math.inf, step2)
    return math.nan  # oscillating


def _same_limit(a: float, b: float) -> bool:
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= 1e-6 * max(1.0, abs(a), abs(b))
