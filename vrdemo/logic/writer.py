"""Writing terms as text, quoted where needed so that the text reads back as the same term
(as SWI-Prolog's ``writeq/1``): used for answers in tables and in the differential tests."""

from __future__ import annotations

import math
import re

from vrdemo.logic.errors import RuleError
from vrdemo.logic.parser import INFIX, PREFIX
from vrdemo.logic.terms import CONS, IRI, NIL, String, Term, Var, deref

PLAIN_ATOM = re.compile(r"[a-z][A-Za-z0-9_]*\Z")
SYMBOL_ATOM = re.compile(r"[+\-*/\\^<>=~:.?@#&$]+\Z")
SOLO = {"[]", "!", ";", "{}", ","}
SYMBOL_CHARS = "+-*/\\^<>=~:.?@#&$"
OPERATOR_ATOMS = (set(INFIX) | set(PREFIX)) - {"@"}  # '@' is vrdemo's, not SWI's, operator


def quote_atom(name: str) -> str:
    if PLAIN_ATOM.match(name) or (SYMBOL_ATOM.match(name) and name != ".") or name in SOLO:
        return name if name != "," else "','"
    body = name.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n").replace("\t", "\\t")
    return f"'{body}'"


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


def format_term(term: Term, names: dict[Var, str] | None = None) -> str:
    """The term as text, with operators in operator notation and atoms quoted as needed."""
    try:
        return Writer(names or {}).write(term, 1200)
    except RecursionError:  # the writer recurses on arguments (lists are written in a loop)
        raise RuleError("resource error", "a term is nested too deeply to write") from None


class Writer:
    def __init__(self, names: dict[Var, str]) -> None:
        self.names = names

    def write(self, t: Term, max_priority: int) -> str:
        t = deref(t)
        tt = type(t)
        if tt is Var:
            return self.names.get(t) or f"_G{id(t) % 100000}"
        if tt is int:
            return str(t)
        if tt is float:
            return format_float(t)
        if tt is String:
            body = str.__str__(t).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
            return f'"{body}"'
        if tt is IRI:
            curie = t.curie()
            if curie is not None:
                prefix, local = curie.split(":", 1)
                return f"{prefix}:{quote_atom(local)}"
            return quote_atom(t.full)
        if tt is str:
            return quote_atom(t)
        return self.compound(t, max_priority)

    def compound(self, t: tuple, max_priority: int) -> str:
        name, args = t[0], t[1:]
        if name == CONS and len(args) == 2:
            return self.list(t)
        if name == "{}" and len(args) == 1:
            return "{" + self.write(args[0], 1200) + "}"
        if len(args) == 2 and name in INFIX:
            priority, kind = INFIX[name]
            left_max = priority if kind == "yfx" else priority - 1
            right_max = priority if kind == "xfy" else priority - 1
            left = self.operand(args[0], left_max)
            right = self.operand(args[1], right_max)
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
            arg = self.operand(args[0], arg_max)
            # A space where the two would read back as one token or as name(args).
            first = arg[:1]
            glued = first != "" and (first in SYMBOL_CHARS or first == "(" or first.isdigit())
            sep = " " if glued or name.isalpha() else ""
            if name == "-" and isinstance(deref(args[0]), (int, float)):
                sep = " "
            text = f"{quote_atom(name)}{sep}{arg}"
            return f"({text})" if priority > max_priority else text
        inner = ",".join(self.write(a, 999) for a in args)
        return f"{quote_atom(name)}({inner})"

    def operand(self, t: Term, max_priority: int) -> str:
        """An operator's argument: an atom that is itself an operator goes in parentheses, as
        SWI-Prolog writes it (``- (-)``, ``a=(\\+)``), so that it reads back as an atom."""
        t = deref(t)
        if type(t) is str and t in OPERATOR_ATOMS:
            return f"({quote_atom(t)})"
        return self.write(t, max_priority)

    def list(self, t: Term) -> str:
        items: list[str] = []
        while True:
            t = deref(t)
            if type(t) is tuple and len(t) == 3 and t[0] == CONS:
                items.append(self.write(t[1], 999))
                t = t[2]
                continue
            break
        tail = "" if (type(t) is str and t == NIL) else "|" + self.write(t, 999)
        return "[" + ",".join(items) + tail + "]"
