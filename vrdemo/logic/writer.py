"""Writing terms as text, quoted where needed so that the text reads back as the same term
(as SWI-Prolog's ``writeq/1``): used for answers in tables and in the differential tests."""

from __future__ import annotations

import math
import re
from collections.abc import Generator
from typing import Any

from vrdemo.logic.parser import INFIX, PREFIX
from vrdemo.logic.terms import CONS, IRI, NIL, String, Term, Var, deref, integer_text
from vrdemo.logic.variants import factorized, is_cyclic

PLAIN_ATOM = re.compile(r"[a-z][A-Za-z0-9_]*\Z")
SYMBOL_ATOM = re.compile(r"[+\-*/\\^<>=~:.?@#&$]+\Z")
SOLO = {"[]", "!", ";", "{}", ","}
SYMBOL_CHARS = "+-*/\\^<>=~:.?@#&$"
OPERATOR_ATOMS = (set(INFIX) | set(PREFIX)) - {"@"}  # '@' is vrdemo's, not SWI's, operator


def quote_atom(name: str) -> str:
    if (
        PLAIN_ATOM.match(name)
        or (SYMBOL_ATOM.match(name) and name != "." and not name.startswith("/*"))
        or name in SOLO
    ):
        return name if name != "," else "','"
    return quote_text(name, "'")


ESCAPED = {
    "\\": "\\\\",
    "\n": "\\n",
    "\t": "\\t",
    "\r": "\\r",
    "\a": "\\a",
    "\b": "\\b",
    "\f": "\\f",
    "\v": "\\v",
}
NEEDS_ESCAPE = re.compile(r"[\\'\"\x00-\x1f\x7f\ud800-\udfff]")


def quote_text(text: str, quote: str) -> str:
    """``text`` in quotes, escaped as SWI-Prolog's writeq escapes it: the quote, the
    backslash, control characters (``\\n``, or ``\\x1B\\``) and lone surrogates, which
    no output encoding takes (``\\xD800\\``), so that the text reads back as it is."""
    if not NEEDS_ESCAPE.search(text):
        return f"{quote}{text}{quote}"
    out = []
    for ch in text:
        if ch == quote:
            out.append("\\" + ch)
        elif ch in ESCAPED:
            out.append(ESCAPED[ch])
        elif ch < " " or ch == "\x7f" or "\ud800" <= ch <= "\udfff":
            out.append(f"\\x{ord(ch):X}\\")
        else:
            out.append(ch)
    return quote + "".join(out) + quote


def format_float(x: float) -> str:
    """The shortest text that reads back as ``x``, laid out as SWI-Prolog writes floats:
    positional from 1.0e-4 up to 1.0e15, otherwise ``1.5e-7`` or ``1.0e+15``."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if math.isnan(x):
        return "nan"
    sign = "-" if math.copysign(1.0, x) < 0 else ""
    digits, point = shortest_digits(abs(x))
    if point <= -4 or (point > 15 and len(digits) <= point):
        mantissa = digits[0] + "." + (digits[1:] or "0")
        exponent = point - 1
        return f"{sign}{mantissa}e{'+' if exponent > 0 else ''}{exponent}"
    if point <= 0:
        return f"{sign}0.{'0' * -point}{digits}"
    if len(digits) > point:
        return f"{sign}{digits[:point]}.{digits[point:]}"
    return f"{sign}{digits}{'0' * (point - len(digits))}.0"


def shortest_digits(x: float) -> tuple[str, int]:
    """The shortest round-tripping digits of ``x >= 0`` and the decimal point's position
    (``x == 0.d1d2… * 10**point``), as C's dtoa gives them."""
    if x == 0:
        return "0", 1
    mantissa, _, exponent = repr(x).partition("e")
    whole, _, fraction = mantissa.partition(".")
    digits = (whole + fraction).lstrip("0")
    point = len(whole) + int(exponent or 0) - (len(whole + fraction) - len(digits))
    return digits.rstrip("0") or "0", point


def format_term(
    term: Term, names: dict[Var, str] | None = None, namespaces: dict[str, str] | None = None
) -> str:
    """The term as text, with operators in operator notation and atoms quoted as needed;
    ``names`` for variables, ``namespaces`` (namespace → prefix) a program's prefixes.

    Any term: a deep one is written by an explicit stack (each compound a generator that
    asks for its arguments' text), and a cyclic one the way SWI-Prolog writes it,
    ``@(S_1,[S_1=[a|S_1]])`` for ``X = [a|X]`` (:func:`vrdemo.logic.variants.factorized`).
    """
    try:
        return Writer(names or {}, namespaces).text(term)
    except Cyclic:
        pass
    template, knots = factorized(term)
    bindings: Term = NIL
    for name, value in reversed(knots):
        bindings = (CONS, ("=", name, value), bindings)
    return Writer(names or {}, namespaces).text(("@", template, bindings))


class Cyclic(Exception):
    """The writer met a term too big to be sure it is acyclic, and it is not."""


CHECK_CYCLES_AFTER = 100_000
"""Compounds written before the writer checks that the term is not cyclic (a cyclic term
would be written for ever)."""

Request = tuple[Term, int]


class Writer:
    def __init__(self, names: dict[Var, str], namespaces: dict[str, str] | None = None) -> None:
        self.names = dict(names)  # and the names given here to the other variables
        self.unnamed = 0
        self.namespaces = namespaces
        self.compounds = 0
        self.root: Term = None

    def count(self) -> None:
        """One more compound written; past :data:`CHECK_CYCLES_AFTER`, make sure once that
        the term is not cyclic."""
        self.compounds += 1
        if self.compounds == CHECK_CYCLES_AFTER and is_cyclic(self.root):
            raise Cyclic

    def text(self, term: Term) -> str:
        """``term`` written at priority 1200: each compound is a generator that yields a
        request (subterm, priority) for each argument's text and is sent the text back."""
        self.root = term
        first = self.write(term, 1200)
        if isinstance(first, str):
            return first
        stack: list[Generator[Request, str, str]] = [first]
        value: Any = None
        while True:
            try:
                request = stack[-1].send(value)
            except StopIteration as done:
                stack.pop()
                if not stack:
                    return str(done.value)
                value = done.value
                continue
            sub = self.write(*request)
            if isinstance(sub, str):
                value = sub
                continue
            self.count()
            stack.append(sub)
            value = None

    def write(self, t: Term, max_priority: int) -> str | Generator[Request, str, str]:
        """The text of a constant or a variable, or the generator that writes a compound."""
        t = deref(t)
        tt = type(t)
        if tt is Var:
            name = self.names.get(t)
            if name is None:  # _G1, _G2, … in order: the same for the same variable, only
                self.unnamed += 1
                name = self.names[t] = f"_G{self.unnamed}"
            return name
        if tt is int:
            return integer_text(t)
        if tt is float:
            return format_float(t)
        if tt is String:
            return quote_text(str.__str__(t), '"')
        if tt is IRI:
            curie = t.curie(self.namespaces)
            if curie is not None:
                prefix, local = curie.split(":", 1)
                return f"{prefix}:{quote_atom(local)}"
            return quote_atom(t.full)
        if tt is str:
            return quote_atom(t)
        if t[0] == "$VAR" and len(t) == 2 and is_variable_number(n := deref(t[1])):
            return variable_name(n)
        return self.compound(t, max_priority)

    def compound(self, t: tuple, max_priority: int) -> Generator[Request, str, str]:
        name, args = t[0], t[1:]
        if name == CONS and len(args) == 2:
            return (yield from self.list(t))
        if name == "{}" and len(args) == 1:
            return "{" + (yield (args[0], 1200)) + "}"
        if len(args) == 2 and name in INFIX:
            priority, kind = INFIX[name]
            left_max = priority if kind == "yfx" else priority - 1
            right_max = priority if kind == "xfy" else priority - 1
            left = yield from self.operand(args[0], left_max)
            right = yield from self.operand(args[1], right_max)
            op = quote_atom(name) if name != "," else ","
            if name.isalpha():
                text = f"{left} {op} {right}"
            else:
                gap = " " if right[:1] in SYMBOL_CHARS and right[:1] != "(" else ""
                text = f"{left}{op}{gap}{right}"
            return f"({text})" if priority > max_priority else text
        if len(args) == 1 and name in PREFIX and name not in ("table",):
            priority, kind = PREFIX[name]
            arg_max = priority if kind == "fy" else priority - 1
            arg = yield from self.operand(args[0], arg_max)
            # A space where the two would read back as one token or as name(args).
            first = arg[:1]
            glued = first != "" and (first in SYMBOL_CHARS or first == "(" or first.isdigit())
            sep = " " if glued or name.isalpha() else ""
            if name == "-" and isinstance(deref(args[0]), (int, float)):
                sep = " "
            text = f"{quote_atom(name)}{sep}{arg}"
            return f"({text})" if priority > max_priority else text
        parts = []
        for a in args:
            parts.append((yield (a, 999)))
        return f"{quote_atom(name)}({','.join(parts)})"

    def operand(self, t: Term, max_priority: int) -> Generator[Request, str, str]:
        """An operator's argument: an atom that is itself an operator goes in parentheses, as
        SWI-Prolog writes it (``- (-)``, ``a=(\\+)``), so that it reads back as an atom."""
        t = deref(t)
        if type(t) is str and t in OPERATOR_ATOMS:
            return f"({quote_atom(t)})"
        return (yield (t, max_priority))

    def list(self, t: Term) -> Generator[Request, str, str]:
        items: list[str] = []
        while True:
            t = deref(t)
            if type(t) is tuple and len(t) == 3 and t[0] == CONS:
                items.append((yield (t[1], 999)))
                t = t[2]
                self.count()
                continue
            break
        tail = "" if (type(t) is str and t == NIL) else "|" + (yield (t, 999))
        return "[" + ",".join(items) + tail + "]"


VARIABLE_NAME = re.compile(r"[A-Z_][A-Za-z0-9_]*\Z")


def is_variable_number(n: Term) -> bool:
    """Whether ``'$VAR'(N)`` is written as a variable: N a natural number (ISO), or an atom
    that is a variable's name (SWI-Prolog's); ``'$VAR'(x)`` and ``'$VAR'(-1)`` are not."""
    return (type(n) is int and n >= 0) or (type(n) is str and VARIABLE_NAME.match(n) is not None)


def variable_name(n: int | str) -> str:
    """The name ``'$VAR'(N)`` is written as (SWI-Prolog's numbervars): A, …, Z, A1, …"""
    if type(n) is str:
        return n
    return chr(ord("A") + n % 26) + (str(n // 26) if n >= 26 else "")  # type: ignore[operator]
