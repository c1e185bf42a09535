"""The syntax of coordination-curve expressions: tree nodes, tokenizer and parser.

The language (see :mod:`coordspace.curves.expression`, which evaluates the trees) with
Python's precedence, lowest first::

    expression := term (("+" | "-") term)*
    term       := factor (("*" | "/") factor)*
    factor     := ("+" | "-") factor | power
    power      := atom ["**" factor]                (right-associative: 2**3**2 = 2**9)
    atom       := number | "s1" | "pi" | function "(" expression ")" | "(" expression ")"

The text is user input: it is never handed to Python (no ``eval``, ``exec``, ``compile`` or
``ast``); a tokenizer and a recursive-descent parser build a small immutable tree, and every
error is a :class:`~coordspace.exceptions.CurveError` that gives the column.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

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
    "Node",
    "Number",
    "Unary",
    "Variable",
    "parse_tree",
]

#: The only variable.
VARIABLE = "s1"
#: Functions of one argument, in the order error messages list them.
FUNCTIONS = ("sqrt", "sin", "cos", "tan", "exp", "log")
#: Named constants.
CONSTANTS = {"pi": math.pi}
#: Longest accepted text [characters].
MAX_LENGTH = 500
#: Deepest accepted nesting of parentheses, signs, calls and powers inside one another.
MAX_NESTING = 50
#: Deepest accepted expression tree (operations applied to results of operations).
MAX_DEPTH = 100
#: Characters of the text that an error message quotes at most (around the column).
_QUOTE = 70

_NAMES_HINT = (f"the variable is {VARIABLE}, the constant is pi, functions are "
               + ", ".join(FUNCTIONS))
_OPERAND = f"a number, {VARIABLE}, pi, a function such as sin(...) or '('"
_TOKEN = re.compile(
    r"(?P<space>\s+)"
    r"|(?P<number>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_]\w*)"
    r"|(?P<op>\*\*|[-+*/()])",
    re.ASCII,
)
_NUMBER_TAIL = re.compile(r"[\w.]*", re.ASCII)
_CHARACTER_HINTS = {
    "^": "use ** for powers",
    "=": "give only the right-hand side f(s1), without 's2 ='",
    ",": "functions take one argument",
}


# ------------------------------------------------------------------------ the tree
@dataclass(frozen=True)
class Number:
    """A constant.

    Attributes:
        value: Its value.
    """

    value: float


@dataclass(frozen=True)
class Variable:
    """The variable s1."""


@dataclass(frozen=True)
class Unary:
    """Negation, -operand (a unary plus leaves no node).

    Attributes:
        operand: The negated expression.
    """

    operand: Node


@dataclass(frozen=True)
class Binary:
    """A binary operation.

    Attributes:
        op: One of ``+ - * / **``.
        left: Left operand.
        right: Right operand.
    """

    op: str
    left: Node
    right: Node


@dataclass(frozen=True)
class Call:
    """A function applied to one argument.

    Attributes:
        function: One of :data:`FUNCTIONS`.
        argument: The argument.
    """

    function: str
    argument: Node


Node = Number | Variable | Unary | Binary | Call


# ------------------------------------------------------------------------ parsing
@dataclass(frozen=True)
class _Token:
    kind: str  # "number", "variable", "constant", "function", "op" or "end"
    text: str
    column: int  # 1-based

    def describe(self) -> str:
        if self.kind == "end":
            return "end of expression"
        if self.kind == "number":
            return f"number {self.text}"
        return f"'{self.text}'" if self.kind == "op" else f"name '{self.text}'"


class _Parser:
    def __init__(self, text: str, field_name: str):
        self.text = text
        self.field = field_name
        self.tokens = self._tokenize()
        self.pos = 0
        self.nesting = 0

    # --------------------------------------------------------------- errors
    def _error(self, what: str, column: int, expected: str, hint: str | None = None):
        return CurveError(
            self.field, self.text, expected,
            message=f'{what} at column {column} in {_quote(self.text, column)}; '
                    f'{hint or "expected " + expected}',
            column=column,
        )

    def _unexpected(self, token: _Token, expected: str) -> CurveError:
        return self._error(f"unexpected {token.describe()}", token.column, expected)

    # --------------------------------------------------------------- tokens
    def _tokenize(self) -> list[_Token]:
        text, tokens, i = self.text, [], 0
        while i < len(text):
            m = _TOKEN.match(text, i)
            column = i + 1
            if m is None:
                char = text[i]
                raise self._error(f"unexpected character {char!r}", column,
                                  f"{_OPERAND}, an operator (+ - * / **) or ')'",
                                  _CHARACTER_HINTS.get(char))
            kind, word = m.lastgroup, m.group()
            if kind == "number":
                tail = _NUMBER_TAIL.match(text, m.end()).group()
                if tail:
                    raise self._error(
                        f"malformed number '{word + tail}'", column,
                        "digits with an optional '.' and exponent, e.g. 2, 0.5, 1e-3",
                        "expected digits with an optional '.' and exponent, e.g. 2, 0.5, "
                        "1e-3 (write products with *, e.g. 2*s1)")
                if not math.isfinite(float(word)):
                    raise self._error(f"number {word} is too large", column,
                                      f"a finite number, at most {np.finfo(float).max:.6g}")
            elif kind == "name":
                if word == VARIABLE:
                    kind = "variable"
                elif word in FUNCTIONS:
                    kind = "function"
                elif word in CONSTANTS:
                    kind = "constant"
                else:
                    raise self._error(f"unknown name '{word}'", column, _NAMES_HINT, _NAMES_HINT)
            if kind != "space":
                tokens.append(_Token(kind, word, column))
            i = m.end()
        tokens.append(_Token("end", "", len(text) + 1))
        return tokens

    @property
    def token(self) -> _Token:
        return self.tokens[self.pos]

    def _take(self) -> _Token:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def _is_op(self, *ops: str) -> bool:
        return self.token.kind == "op" and self.token.text in ops

    # --------------------------------------------------------------- grammar
    def parse(self) -> Node:
        node = self._expression()
        if self.token.kind != "end":
            raise self._unexpected(self.token, "an operator (+ - * / **) or the end")
        return node

    def _expression(self) -> Node:
        node = self._term()
        while self._is_op("+", "-"):
            op = self._take().text
            node = Binary(op, node, self._term())
        return node

    def _term(self) -> Node:
        node = self._factor()
        while self._is_op("*", "/"):
            op = self._take().text
            node = Binary(op, node, self._factor())
        return node

    def _factor(self) -> Node:
        self.nesting += 1
        if self.nesting > MAX_NESTING:
            raise self._error("nesting too deep", self.token.column,
                              f"at most {MAX_NESTING} parentheses, signs, calls and powers "
                              "inside one another")
        if self._is_op("-", "+"):
            negate = self._take().text == "-"
            operand = self._factor()
            node = Unary(operand) if negate else operand
        else:
            node = self._atom()
            if self._is_op("**"):
                self._take()
                node = Binary("**", node, self._factor())
        self.nesting -= 1
        return node

    def _atom(self) -> Node:
        token = self._take()
        if token.kind == "number":
            return Number(float(token.text))
        if token.kind == "variable":
            return Variable()
        if token.kind == "constant":
            return Number(CONSTANTS[token.text])
        if token.kind == "function":
            if not self._is_op("("):
                raise self._unexpected(self.token, f"'(' after {token.text}")
            argument = self._group(self._take())
            return Call(token.text, argument)
        if token.kind == "op" and token.text == "(":
            return self._group(token)
        raise self._unexpected(token, _OPERAND)

    def _group(self, opening: _Token) -> Node:
        node = self._expression()
        if not self._is_op(")"):
            raise self._unexpected(
                self.token, f"an operator or ')' to close the '(' at column {opening.column}")
        self._take()
        return node


def _quote(text: str, column: int | None = None) -> str:
    """``"text"``, or a part of at most about :data:`_QUOTE` characters around ``column``."""
    if len(text) <= _QUOTE:
        return f'"{text}"'
    start = 0 if column is None else min(max(column - 1 - _QUOTE // 2, 0), len(text) - _QUOTE)
    head = "…" if start > 0 else ""
    tail = "…" if start + _QUOTE < len(text) else ""
    return f'"{head}{text[start:start + _QUOTE]}{tail}"'


def _depth(tree: Node) -> int:
    deepest, stack = 0, [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        if isinstance(node, Unary):
            stack.append((node.operand, depth + 1))
        elif isinstance(node, Binary):
            stack.extend(((node.left, depth + 1), (node.right, depth + 1)))
        elif isinstance(node, Call):
            stack.append((node.argument, depth + 1))
    return deepest


def parse_tree(text: str, field: str) -> Node:
    """The expression tree of ``text`` (stripped, non-empty, at most :data:`MAX_LENGTH`).

    Args:
        text: The expression without surrounding whitespace.
        field: Name of the input, used in error messages.

    Raises:
        CurveError: ``text`` is not a valid expression or nests more than
            :data:`MAX_NESTING` or :data:`MAX_DEPTH` levels; the message gives the column.
    """
    tree = _Parser(text, field).parse()
    depth = _depth(tree)
    if depth > MAX_DEPTH:
        raise CurveError(field, text, f"at most {MAX_DEPTH} levels of operations",
                         message=f"the expression {_quote(text)} nests {depth} levels of "
                                 f"operations, at most {MAX_DEPTH} are accepted; simplify it")
    return tree
