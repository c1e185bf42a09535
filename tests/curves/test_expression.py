"""The safe expression parser: arithmetic, precedence, exact derivatives, errors."""

from __future__ import annotations

import builtins
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from coordspace.curves.expression import (
    MAX_LENGTH,
    Binary,
    Call,
    Number,
    Unary,
    Variable,
    parse_expression,
)
from coordspace.exceptions import CoordspaceError, CurveError

X = np.linspace(0.1, 0.9, 17)


def value(text, x=X):
    return parse_expression(text).evaluate(x).value


# ------------------------------------------------------------ against Python itself
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("2*3+4*5", 2 * 3 + 4 * 5),
        ("2+3*4**2", 2 + 3 * 4**2),
        ("-2**2", -(2**2)),
        ("(-2)**2", (-2) ** 2),
        ("2**3**2", 2**3**2),
        ("2**-1", 2**-1),
        ("2**-1**2", 2**-(1**2)),
        ("1-2-3", 1 - 2 - 3),
        ("8/4/2", 8 / 4 / 2),
        ("2*3/4*5", 2 * 3 / 4 * 5),
        ("--2", 2),
        ("-+-2", 2),
        ("-2*-3", -2 * -3),
        ("1e3 + 1.5e-3 + .5 + 5. + 1E+2", 1e3 + 1.5e-3 + 0.5 + 5.0 + 1e2),
        ("  7 /  2 ", 7 / 2),
        ("2*pi", 2 * math.pi),
        ("sqrt(2) + sin(1) - cos(2)*tan(0.5) + exp(1)/log(3)",
         math.sqrt(2) + math.sin(1) - math.cos(2) * math.tan(0.5) + math.exp(1) / math.log(3)),
    ],
)
def test_constants_match_python_arithmetic(text, expected):
    got = parse_expression(text).evaluate(0.3).value
    assert isinstance(got, float)
    assert got == pytest.approx(expected, rel=1e-15, abs=1e-15)


@pytest.mark.parametrize(
    ("text", "numpy_formula"),
    [
        ("2*s1**3 - sin(s1)/3", lambda s: 2 * s**3 - np.sin(s) / 3),
        ("-s1**2", lambda s: -(s**2)),
        ("(-s1)**2", lambda s: (-s) ** 2),
        ("s1**s1**2", lambda s: s ** (s**2)),
        ("1 - s1 - s1**2/2", lambda s: 1 - s - s**2 / 2),
        ("s1/2/s1", lambda s: s / 2 / s),
        ("exp(-s1)*cos(3*s1 + 1)", lambda s: np.exp(-s) * np.cos(3 * s + 1)),
        ("sqrt(1 + s1**2)/tan(s1 + 0.2)", lambda s: np.sqrt(1 + s**2) / np.tan(s + 0.2)),
        ("log(1 + s1) - s1**-0.5", lambda s: np.log(1 + s) - s**-0.5),
        ("s1 - sin(2*pi*s1)/(2*pi)", lambda s: s - np.sin(2 * np.pi * s) / (2 * np.pi)),
    ],
)
def test_values_match_numpy(text, numpy_formula):
    np.testing.assert_allclose(value(text), numpy_formula(X), rtol=1e-14, atol=1e-15)


def test_precedence_trees():
    s1 = Variable()
    assert parse_expression("-s1**2").tree == Unary(Binary("**", s1, Number(2.0)))
    assert parse_expression("2**3**2").tree == Binary(
        "**", Number(2.0), Binary("**", Number(3.0), Number(2.0)))
    assert parse_expression("1-2-3").tree == Binary(
        "-", Binary("-", Number(1.0), Number(2.0)), Number(3.0))
    assert parse_expression("8/4/2").tree == Binary(
        "/", Binary("/", Number(8.0), Number(4.0)), Number(2.0))
    assert parse_expression("+s1").tree == s1
    assert parse_expression("sin((s1))").tree == Call("sin", s1)


def test_shapes_and_broadcasting():
    expr = parse_expression("s1**2")
    scalar = expr.evaluate(0.5)
    assert (scalar.value, scalar.first, scalar.second) == (0.25, 1.0, 2.0)
    grid = np.linspace(0, 1, 6).reshape(2, 3)
    out = expr.evaluate(grid)
    assert out.value.shape == out.first.shape == out.second.shape == (2, 3)
    const = parse_expression("2 + 3").evaluate(np.zeros(4))
    np.testing.assert_array_equal(const.value, 5.0)
    np.testing.assert_array_equal(const.first, 0.0)
    np.testing.assert_array_equal(const.second, 0.0)
    np.testing.assert_array_equal(expr(np.array([0.0, 3.0])), [0.0, 9.0])
    assert str(expr) == "s1**2"


# ------------------------------------------------------------------ derivatives
HAND = [
    # (text, f, f', f'') with the derivatives worked out by hand
    ("2*s1**3 - sin(s1)/3",
     lambda s: 2 * s**3 - np.sin(s) / 3,
     lambda s: 6 * s**2 - np.cos(s) / 3,
     lambda s: 12 * s + np.sin(s) / 3),
    ("exp(sin(s1))",
     lambda s: np.exp(np.sin(s)),
     lambda s: np.cos(s) * np.exp(np.sin(s)),
     lambda s: (np.cos(s) ** 2 - np.sin(s)) * np.exp(np.sin(s))),
    ("sqrt(1 + s1**2)",
     lambda s: np.sqrt(1 + s**2),
     lambda s: s / np.sqrt(1 + s**2),
     lambda s: (1 + s**2) ** -1.5),
    ("s1**s1",
     lambda s: s**s,
     lambda s: s**s * (np.log(s) + 1),
     lambda s: s**s * ((np.log(s) + 1) ** 2 + 1 / s)),
    ("2**s1",
     lambda s: 2.0**s,
     lambda s: np.log(2) * 2.0**s,
     lambda s: np.log(2) ** 2 * 2.0**s),
    ("1/(1 + s1**2)",
     lambda s: 1 / (1 + s**2),
     lambda s: -2 * s / (1 + s**2) ** 2,
     lambda s: (6 * s**2 - 2) / (1 + s**2) ** 3),
    ("s1**-2",
     lambda s: s**-2.0,
     lambda s: -2 * s**-3.0,
     lambda s: 6 * s**-4.0),
    ("tan(s1)",
     np.tan,
     lambda s: 1 / np.cos(s) ** 2,
     lambda s: 2 * np.tan(s) / np.cos(s) ** 2),
    ("log(s1)*cos(s1)",
     lambda s: np.log(s) * np.cos(s),
     lambda s: np.cos(s) / s - np.log(s) * np.sin(s),
     lambda s: -np.cos(s) / s**2 - 2 * np.sin(s) / s - np.log(s) * np.cos(s)),
    ("s1/(2 - s1)",
     lambda s: s / (2 - s),
     lambda s: 2 / (2 - s) ** 2,
     lambda s: 4 / (2 - s) ** 3),
    ("-(3*s1**2 - 2*s1**3)",
     lambda s: -(3 * s**2 - 2 * s**3),
     lambda s: -(6 * s - 6 * s**2),
     lambda s: -(6 - 12 * s)),
]


@pytest.mark.parametrize(("text", "f", "df", "ddf"), HAND, ids=[h[0] for h in HAND])
def test_derivatives_match_hand_derivatives(text, f, df, ddf):
    out = parse_expression(text).evaluate(X)
    np.testing.assert_allclose(out.value, f(X), rtol=1e-13)
    np.testing.assert_allclose(out.first, df(X), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out.second, ddf(X), rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize("text", [h[0] for h in HAND])
def test_derivatives_match_finite_differences(text):
    expr, h = parse_expression(text), 1e-5
    out = expr.evaluate(X)
    fd1 = (expr(X + h) - expr(X - h)) / (2 * h)
    fd2 = (expr(X + h) - 2 * expr(X) + expr(X - h)) / h**2
    scale = 1 + np.abs(out.value) + np.abs(out.first) + np.abs(out.second)
    np.testing.assert_allclose(out.first, fd1, rtol=0, atol=1e-8 * scale.max())
    np.testing.assert_allclose(out.second, fd2, rtol=0, atol=1e-4 * scale.max())


@pytest.mark.parametrize(
    ("text", "at", "expected"),
    [
        ("s1 + sqrt(0)", 0.5, (0.5, 1.0, 0.0)),  # constant sub-tree: no nan
        ("s1*log(1) + s1", 0.5, (0.5, 1.0, 0.0)),
        ("s1**0", 0.0, (1.0, 0.0, 0.0)),
        ("s1**1", 0.0, (0.0, 1.0, 0.0)),
        ("s1**2", 0.0, (0.0, 0.0, 2.0)),
        ("s1**3", 0.0, (0.0, 0.0, 0.0)),
        ("2/s1", 2.0, (1.0, -0.5, 0.5)),
        ("(2*3)**s1", 1.0, (6.0, 6 * math.log(6), 6 * math.log(6) ** 2)),
    ],
)
def test_special_points(text, at, expected):
    out = parse_expression(text).evaluate(at)
    assert (out.value, out.first, out.second) == pytest.approx(expected, rel=1e-15, abs=0)


# ------------------------------------------------------------ random trees (hypothesis)
OPS = ("+", "-", "*", "/", "**")
FUNCS = ("sqrt", "sin", "cos", "tan", "exp", "log")
PRECEDENCE = {"+": 1, "-": 1, "*": 2, "/": 2}  # unary 3, ** 4, atoms 5

def extend(children):
    return (children.map(Unary)
            | st.tuples(st.sampled_from(OPS), children, children).map(lambda t: Binary(*t))
            | st.tuples(st.sampled_from(FUNCS), children).map(lambda t: Call(*t)))


def tree_strategy(numbers, max_leaves):
    return st.recursive(st.just(Variable()) | numbers.map(Number), extend, max_leaves=max_leaves)


# any numbers for values; tamer ones for derivatives, where huge intermediate values would
# make any two ways of computing a derivative disagree by rounding alone
trees = tree_strategy(
    st.sampled_from([0.0, 0.5, 1.0, 2.0, 3.0, 1e-3, 250.0, 1e20]) | st.floats(0, 1e3).map(abs),
    max_leaves=10)
tame_trees = tree_strategy(st.sampled_from([0.5, 1.0, 2.0, 3.0]) | st.floats(0.1, 5), 8)


def precedence(node):
    if isinstance(node, Binary):
        return 4 if node.op == "**" else PRECEDENCE[node.op]
    return 3 if isinstance(node, Unary) else 5


def render_full(node):
    """Every operation in parentheses."""
    if isinstance(node, Number):
        return repr(node.value)
    if isinstance(node, Variable):
        return "s1"
    if isinstance(node, Unary):
        return f"(-{render_full(node.operand)})"
    if isinstance(node, Call):
        return f"{node.function}({render_full(node.argument)})"
    return f"({render_full(node.left)} {node.op} {render_full(node.right)})"


def render_minimal(node):
    """Only the parentheses Python's precedence needs."""
    def wrap(child, needed):
        text = render_minimal(child)
        return f"({text})" if needed else text

    if isinstance(node, Number):
        return repr(node.value)
    if isinstance(node, Variable):
        return "s1"
    if isinstance(node, Unary):
        return "-" + wrap(node.operand, precedence(node.operand) < 3)
    if isinstance(node, Call):
        return f"{node.function}({render_minimal(node.argument)})"
    p, pl, pr = precedence(node), precedence(node.left), precedence(node.right)
    if node.op == "**":  # right-associative; a signed exponent needs no parentheses
        return f"{wrap(node.left, pl <= 4)}**{wrap(node.right, pr < 3)}"
    return f"{wrap(node.left, pl < p)} {node.op} {wrap(node.right, pr <= p)}"


FUNCTIONS = {"sqrt": np.sqrt, "sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp,
             "log": np.log}


def power(a, b):
    """a**b; for complex a and an integer b, (-a)**b with a sign, off numpy's branch cut."""
    if np.iscomplexobj(a) and np.ndim(b) == 0 and np.isrealobj(b) and float(b).is_integer():
        negative = a.real < 0
        return np.where(negative, (-1.0) ** float(b), 1.0) * np.power(np.where(negative, -a, a), b)
    return np.power(a, b)


def direct(node, x):
    """Evaluate a tree with numpy directly (works for complex x too)."""
    if isinstance(node, Number):
        return np.float64(node.value)
    if isinstance(node, Variable):
        return x
    if isinstance(node, Unary):
        return -direct(node.operand, x)
    if isinstance(node, Call):
        return FUNCTIONS[node.function](direct(node.argument, x))
    a, b = direct(node.left, x), direct(node.right, x)
    return {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.divide,
            "**": power}[node.op](a, b)


def height(node):
    kids = {Unary: lambda n: [n.operand], Call: lambda n: [n.argument],
            Binary: lambda n: [n.left, n.right]}.get(type(node), lambda n: [])(node)
    return 1 + max((height(k) for k in kids), default=0)


@settings(max_examples=300, deadline=None)
@given(trees)
def test_random_trees_round_trip_and_evaluate(tree):
    assume(height(tree) <= 15)
    with np.errstate(all="ignore"):
        expected = direct(tree, X)
    for text in (render_full(tree), render_minimal(tree)):
        expr = parse_expression(text)
        assert expr.tree == tree, text
        np.testing.assert_allclose(expr.evaluate(X).value, expected, rtol=1e-13,
                                   equal_nan=True, err_msg=text)


@settings(max_examples=200, deadline=None)
@given(tame_trees)
def test_random_trees_derivatives_match_complex_step(tree):
    assume(height(tree) <= 15)
    out = parse_expression(render_minimal(tree)).evaluate(X)

    def slope(x):  # complex step: f'(x) = Im f(x + ih) / h, free of cancellation
        with np.errstate(all="ignore"):
            return np.broadcast_to(direct(tree, x + 1e-30j).imag / 1e-30, x.shape)

    d1 = slope(X)
    tame = (np.isfinite(out.value) & np.isfinite(out.first) & np.isfinite(d1)
            & (np.abs(out.value) < 1e4) & (np.abs(d1) < 1e4))
    np.testing.assert_allclose(out.first[tame], d1[tame], rtol=1e-8, atol=1e-8)
    # f'' by central differences of the complex-step slope, at two steps; where the two
    # agree (the function is smooth at that scale), ours must agree with them
    h = 1e-4
    with np.errstate(all="ignore"):
        coarse = (slope(X + h) - slope(X - h)) / (2 * h)
        fine = (slope(X + h / 2) - slope(X - h / 2)) / h
        fine = fine + (fine - coarse) / 3  # Richardson
        agree = np.abs(fine - coarse) < 1e-4 * (1 + np.abs(fine))
    tame &= np.isfinite(out.second) & np.isfinite(fine) & agree
    np.testing.assert_allclose(out.second[tame], fine[tame], rtol=1e-5, atol=1e-5)


# ------------------------------------------------------------------------ errors
@pytest.mark.parametrize(
    ("text", "column", "fragment"),
    [
        ("s1**2)", 6, "unexpected ')' at column 6 in \"s1**2)\"; expected an operator"),
        ("x**2", 1, "unknown name 'x' at column 1 in \"x**2\"; the variable is s1"),
        ("s1 + y", 6, "unknown name 'y' at column 6"),
        ("__import__('os')", 1, "unknown name '__import__' at column 1"),
        ("os.system('ls')", 1, "unknown name 'os' at column 1"),
        ("lambda: 0", 1, "unknown name 'lambda' at column 1"),
        ("S1**2", 1, "unknown name 'S1'"),
        ("s1^2", 3, "unexpected character '^' at column 3 in \"s1^2\"; use ** for powers"),
        ("s1 = 2", 4, "unexpected character '=' at column 4"),
        ("sqrt(s1, 2)", 8, "unexpected character ',' at column 8"),
        ("s1**2 # c", 7, "unexpected character '#' at column 7"),
        ("[s1]", 1, "unexpected character '['"),
        ("2s1", 1, "malformed number '2s1' at column 1"),
        ("1.2.3", 1, "malformed number '1.2.3'"),
        ("s1 + 1e", 6, "malformed number '1e' at column 6"),
        ("1e999", 1, "number 1e999 is too large at column 1"),
        ("sin s1", 5, "unexpected name 's1' at column 5 in \"sin s1\"; expected '(' after sin"),
        ("sin", 4, "unexpected end of expression at column 4 in \"sin\"; expected '(' after sin"),
        ("(s1", 4, "unexpected end of expression at column 4 in \"(s1\"; expected an operator "
                   "or ')' to close the '(' at column 1"),
        ("2*(s1 + (1)", 12, "to close the '(' at column 3"),
        ("s1 +", 5, "unexpected end of expression at column 5 in \"s1 +\"; expected a number"),
        ("s1 s1", 4, "unexpected name 's1' at column 4"),
        ("s1 2", 4, "unexpected number 2 at column 4"),
        ("*s1", 1, "unexpected '*' at column 1"),
        ("s1 ** ** 2", 7, "unexpected '**' at column 7"),
        ("sqrt()", 6, "unexpected ')' at column 6"),
        ("()", 2, "unexpected ')' at column 2"),
        ("  s1)", 3, "unexpected ')' at column 3 in \"s1)\""),  # columns of the stripped text
        ("(" * 60 + "s1" + ")" * 60, 51, "nesting too deep at column 51"),
        ("-" * 60 + "s1", 51, "at most 50 parentheses, signs, calls and powers"),
    ],
)
def test_syntax_errors_say_where_and_what(text, column, fragment):
    with pytest.raises(CurveError) as info:
        parse_expression(text)
    err = info.value
    assert isinstance(err, CoordspaceError) and isinstance(err, ValueError)
    assert err.column == column
    assert err.field == "coordination.curve"
    assert err.value == text.strip()
    assert str(err).startswith("coordination.curve: ")
    assert fragment in str(err)


def test_unknown_name_lists_what_is_known():
    with pytest.raises(CurveError, match=r"the variable is s1, the constant is pi, functions "
                                         r"are sqrt, sin, cos, tan, exp, log$"):
        parse_expression("x")


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("", "the expression is empty"),
        ("  \t\n", "the expression is empty"),
        ("s1+" * 200 + "s1", f"the expression has 602 characters, at most {MAX_LENGTH}"),
        ("+".join(["s1"] * 150), "nests 150 levels of operations, at most 100"),
        (None, "must be a string"),
        (0.5, "must be a string"),
    ],
)
def test_input_errors(text, fragment):
    with pytest.raises(CurveError, match=r"^coordination\.curve: ") as info:
        parse_expression(text)
    assert fragment in str(info.value)
    assert info.value.column is None


def test_field_name_is_used():
    with pytest.raises(CurveError, match=r"^robots\[0\]\.curve: unknown name 'x'"):
        parse_expression("x", field="robots[0].curve")


def test_longest_accepted_text():
    text = "s1" + "+0" * ((MAX_LENGTH - 2) // 2)
    assert len(text) == MAX_LENGTH
    with pytest.raises(CurveError, match="nests"):  # a sum this long is too deep instead
        parse_expression(text)
    text = "s1" + " " * (MAX_LENGTH - 2)
    assert parse_expression(text).tree == Variable()


def test_never_calls_python_eval(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("eval, exec or compile called")

    for name in ("eval", "exec", "compile", "__import__"):
        monkeypatch.setattr(builtins, name, refuse)
    expr = parse_expression("2*s1**3 - sin(s1)/3 + s1**s1")
    out = expr.evaluate(X)
    assert np.all(np.isfinite(out.second))
    monkeypatch.undo()
    with pytest.raises(CurveError, match="unknown name '__import__'"):
        parse_expression("__import__('os').system('echo hacked')")


# ------------------------------------------------------------ indeterminate forms: limits
@pytest.mark.parametrize(
    ("text", "x", "expected"),
    [
        # f' = sqrt(s1) + s1/(2 sqrt(s1)) is 0 + 0·∞ at 0: its limit is 0; f'' = 3/(4 sqrt(s1))
        ("s1*sqrt(s1)", 0.0, (0.0, 0.0, math.inf)),
        ("-s1*sqrt(s1)", 0.0, (0.0, 0.0, -math.inf)),
        ("s1**2*sqrt(s1)", 0.0, (0.0, 0.0, 0.0)),  # s1^2.5: C² at 0
        ("sqrt(s1)*sqrt(s1)", 0.0, (0.0, 1.0, 0.0)),
        ("(s1*sqrt(s1) + s1)/2", 0.0, (0.0, 0.5, math.inf)),
        ("sqrt(s1**3)", 0.0, (0.0, 0.0, math.inf)),
        ("1 + s1*sqrt(1 - s1)", 1.0, (1.0, -math.inf, -math.inf)),
        ("(s1 - 0.5)**2*sqrt((s1 - 0.5)**2)", 0.5, (0.0, 0.0, 0.0)),  # |u|³, both sides
    ],
)
def test_indeterminate_derivatives_are_their_limits(text, x, expected):
    got = parse_expression(text).evaluate(x)
    for g, e in zip((got.value, got.first, got.second), expected, strict=True):
        assert g == pytest.approx(e, abs=1e-9), (text, got)
        assert type(g) is float
    arrays = parse_expression(text).evaluate(np.array([x, 0.25]))
    assert arrays.first[0] == got.first and arrays.second[0] == got.second


def test_a_kink_has_no_slope():
    # sqrt(u²) = |u|: the slope is −1 on the left of 0.5 and +1 on the right
    got = parse_expression("sqrt((s1 - 0.5)**2)").evaluate(0.5)
    assert got.value == 0.0 and math.isnan(got.first)


def test_finite_points_are_untouched_by_limits():
    expr = parse_expression("s1*sqrt(s1)")
    x = np.linspace(0.0, 1.0, 9)
    got = expr.evaluate(x)
    np.testing.assert_allclose(got.first[1:], 1.5 * np.sqrt(x[1:]), rtol=1e-15)
    np.testing.assert_allclose(got.second[1:], 0.75 / np.sqrt(x[1:]), rtol=1e-15)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("s1*sqrt(s1)", "its second derivative d²s2/ds1² is not finite at s1 = 0 (got inf)"),
        ("sqrt(s1)", "its slope ds2/ds1 is not finite at s1 = 0 (got inf)"),
        ("sqrt((s1 - 0.5)**2)*2*s1", "its slope ds2/ds1 is not finite at s1 = 0.5 (got nan)"),
    ],
)
def test_curve_check_names_the_derivative_that_is_not_finite(text, fragment):
    from coordspace.curves import CoordinationCurve

    with pytest.raises(CurveError) as info:
        CoordinationCurve.from_expression(text)
    assert fragment in str(info.value)


def test_a_curve_with_finite_second_derivative_at_a_singular_point_is_accepted():
    from coordspace.curves import CoordinationCurve

    curve = CoordinationCurve.from_expression("s1**2*sqrt(s1)")  # s1^2.5
    sample = curve.evaluate(np.array([0.0, 1.0]))
    assert sample.ds2[0] == pytest.approx(0.0, abs=1e-12)
    assert sample.dds2[0] == pytest.approx(0.0, abs=1e-9)
    assert sample.ds2[1] == pytest.approx(2.5) and sample.dds2[1] == pytest.approx(3.75)


# ------------------------------------------------------------ error messages stay short
def test_a_long_expression_is_quoted_around_the_error():
    text = "s1 + " * 60 + "s1 ^ 2 + " + "s1 + " * 30 + "s1"
    assert len(text) <= MAX_LENGTH
    with pytest.raises(CurveError) as info:
        parse_expression(text)
    message = str(info.value)
    column = text.index("^") + 1
    assert info.value.column == column
    assert f"unexpected character '^' at column {column} in \"…" in message
    assert "s1 ^ 2" in message and "…\"; use ** for powers" in message
    assert len(message) < 200


def test_a_deep_expression_is_quoted_short():
    with pytest.raises(CurveError, match="nests 150 levels") as info:
        parse_expression("+".join(["s1"] * 150))
    assert len(str(info.value)) < 200
