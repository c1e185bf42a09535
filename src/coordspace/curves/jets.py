"""Forward-mode differentiation rules for expression trees: jets (f, f', f'', constant).

A jet carries a value with its first and second derivatives with respect to s1, and whether
it is a constant; constants carry zero derivatives and skip the rules, so that e.g.
s1 + sqrt(0) has derivative 1, not nan.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BINARY", "call"]


def _add(a: tuple, b: tuple) -> tuple:
    return a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] and b[3]


def _sub(a: tuple, b: tuple) -> tuple:
    return a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] and b[3]


def _mul(a: tuple, b: tuple) -> tuple:
    (f, f1, f2, fc), (g, g1, g2, gc) = a, b
    if fc and gc:
        return f * g, 0.0, 0.0, True
    if fc:
        return f * g, f * g1, f * g2, False
    if gc:
        return f * g, f1 * g, f2 * g, False
    return f * g, f1 * g + f * g1, f2 * g + 2 * f1 * g1 + f * g2, False


def _div(a: tuple, b: tuple) -> tuple:
    (f, f1, f2, fc), (g, g1, g2, gc) = a, b
    h = f / g
    if gc:
        return h, (0.0 if fc else f1 / g), (0.0 if fc else f2 / g), fc
    h1 = (f1 - h * g1) / g
    return h, h1, (f2 - 2 * h1 * g1 - h * g2) / g, False


def _pow(a: tuple, b: tuple) -> tuple:
    (f, f1, f2, fc), (g, g1, g2, gc) = a, b
    h = np.power(f, g)
    if fc and gc:
        return h, 0.0, 0.0, True
    if gc:  # power rule, exponent c = g
        c = float(g)
        if c == 0.0:
            return h, 0.0, 0.0, False
        p1 = c * np.power(f, c - 1)
        second = p1 * f2 if c == 1.0 else p1 * f2 + c * (c - 1) * np.power(f, c - 2) * f1 * f1
        return h, p1 * f1, second, False
    log_f = np.log(f)
    if fc:  # h = exp(g log f) with f constant
        return h, h * log_f * g1, h * log_f * (g2 + log_f * g1 * g1), False
    r1 = f1 / f
    u1 = g1 * log_f + g * r1
    u2 = g2 * log_f + 2 * g1 * r1 + g * (f2 / f - r1 * r1)
    return h, h * u1, h * (u2 + u1 * u1), False


BINARY = {"+": _add, "-": _sub, "*": _mul, "/": _div, "**": _pow}


def _sqrt(f):
    r = np.sqrt(f)
    return r, 0.5 / r, -0.25 / (r * f)


def _tan(f):
    t = np.tan(f)
    sec2 = 1 + t * t
    return t, sec2, 2 * t * sec2


def _exp(f):
    e = np.exp(f)
    return e, e, e


# each gives g(f), g'(f) and g''(f)
_FUNCTION_RULES = {
    "sqrt": _sqrt,
    "sin": lambda f: (np.sin(f), np.cos(f), -np.sin(f)),
    "cos": lambda f: (np.cos(f), -np.sin(f), -np.cos(f)),
    "tan": _tan,
    "exp": _exp,
    "log": lambda f: (np.log(f), 1 / f, -1 / (f * f)),
}


def call(name: str, a: tuple) -> tuple:
    """The jet of function ``name`` applied to the jet ``a``."""
    f, f1, f2, fc = a
    g, g1, g2 = _FUNCTION_RULES[name](f)
    if fc:
        return g, 0.0, 0.0, True
    return g, g1 * f1, g2 * f1 * f1 + g1 * f2, False
