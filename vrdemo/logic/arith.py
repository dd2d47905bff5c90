"""Arithmetic: evaluating expressions for ``is/2`` and the comparison built-ins.

Integers are unbounded, as in SWI-Prolog; ``/`` of two integers is an integer when exact and
a float otherwise; ``//`` truncates toward zero; ``mod`` takes the sign of the divisor and
``rem`` that of the dividend. Errors are ISO's: an unbound operand is an instantiation error,
an atom that is not a known constant is ``type_error(evaluable, Name/0)``, division by zero
is an evaluation error.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from vrdemo.logic.errors import PrologError, evaluation_error, instantiation_error
from vrdemo.logic.terms import Term, Var
from vrdemo.logic.writer import format_term

Number = int | float


def int_div(a: Number, b: Number) -> int:
    check_ints("//", a, b)
    if b == 0:
        raise evaluation_error("division by zero")
    q = abs(a) // abs(b)
    return int(q if (a >= 0) == (b >= 0) else -q)


def divide(a: Number, b: Number) -> Number:
    if b == 0:
        if type(a) is int and type(b) is int:
            raise evaluation_error("division by zero")
        if type(b) is int or b == 0:
            raise evaluation_error("division by zero")
    if type(a) is int and type(b) is int:
        q, r = divmod(a, b)
        return q if r == 0 else a / b
    return a / b


def modulo(a: Number, b: Number) -> int:
    check_ints("mod", a, b)
    if b == 0:
        raise evaluation_error("division by zero")
    return int(a % b)


def remainder(a: Number, b: Number) -> int:
    check_ints("rem", a, b)
    if b == 0:
        raise evaluation_error("division by zero")
    return int(a - b * int_div(a, b))


def power(a: Number, b: Number) -> Number:
    if type(a) is int and type(b) is int:
        if b >= 0:
            return a**b
        if a in (1, -1):
            return a**b
        if a == 0:
            raise evaluation_error("zero to a negative power")
        return float(a) ** b
    try:
        result = float(a) ** b
    except ZeroDivisionError:
        raise evaluation_error("zero to a negative power") from None
    if isinstance(result, complex):
        raise evaluation_error("undefined: negative base to a fractional power")
    return result


def check_ints(op: str, *values: Number) -> None:
    for v in values:
        if type(v) is not int:
            raise PrologError("type error", f"{op}: expected integer, found {format_term(v)}")


def checked(name: str, f: Callable[[float], float]) -> Callable[[Number], float]:
    def g(x: Number) -> float:
        try:
            return f(x)
        except (ValueError, OverflowError):
            raise evaluation_error(f"{name}({format_term(x)}) is undefined") from None

    return g


def to_int(name: str, f: Callable[[float], Any]) -> Callable[[Number], int]:
    def g(x: Number) -> int:
        if type(x) is int:
            return x
        if math.isinf(x) or math.isnan(x):
            raise evaluation_error(f"{name}({format_term(x)}) is undefined")
        return int(f(x))

    return g


def sign(x: Number) -> Number:
    if type(x) is int:
        return (x > 0) - (x < 0)
    return math.copysign(1.0, x) if x != 0 else 0.0


def shift(op: str, f: Callable[[int, int], int]) -> Callable[[Number, Number], int]:
    def g(a: Number, b: Number) -> int:
        check_ints(op, a, b)
        return f(a, b)  # type: ignore[arg-type]

    return g


BINARY: dict[str, Callable[[Any, Any], Number]] = {
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
    "*": lambda a, b: a * b,
    "/": divide,
    "//": int_div,
    "mod": modulo,
    "rem": remainder,
    "min": lambda a, b: b if b < a else a,
    "max": lambda a, b: b if b > a else a,
    "**": power,
    "^": power,
    "atan2": lambda a, b: math.atan2(a, b),
    "atan": lambda a, b: math.atan2(a, b),
    ">>": shift(">>", lambda a, b: a >> b),
    "<<": shift("<<", lambda a, b: a << b),
    "/\\": shift("/\\", lambda a, b: a & b),
    "\\/": shift("\\/", lambda a, b: a | b),
    "xor": shift("xor", lambda a, b: a ^ b),
    "copysign": lambda a, b: math.copysign(a, b),
}
UNARY: dict[str, Callable[[Any], Number]] = {
    "-": lambda a: -a,
    "+": lambda a: a,
    "abs": abs,
    "sign": sign,
    "sqrt": checked("sqrt", math.sqrt),
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "asin": checked("asin", math.asin),
    "acos": checked("acos", math.acos),
    "atan": math.atan,
    "exp": checked("exp", math.exp),
    "log": checked("log", math.log),
    "log2": checked("log2", math.log2),
    "float": float,
    "integer": to_int(
        "integer", lambda x: math.floor(x + 0.5) if x >= 0 else -math.floor(-x + 0.5)
    ),
    "float_integer_part": lambda a: float(math.trunc(a)),
    "float_fractional_part": lambda a: a - math.trunc(a),
    "truncate": to_int("truncate", math.trunc),
    "round": to_int("round", lambda x: math.floor(x + 0.5) if x >= 0 else -math.floor(-x + 0.5)),
    "ceiling": to_int("ceiling", math.ceil),
    "floor": to_int("floor", math.floor),
    "\\": lambda a: ~a,
    "msb": lambda a: a.bit_length() - 1,
}
CONSTANTS: dict[str, Number] = {
    "pi": math.pi,
    "e": math.e,
    "inf": math.inf,
    "infinite": math.inf,
    "nan": math.nan,
    "epsilon": 2.220446049250313e-16,
    "max_tagged_integer": (1 << 60) - 1,
}


def evaluate(term: Term) -> Number:
    """The value of an arithmetic expression."""
    while type(term) is Var:
        if term.ref is None:
            raise instantiation_error("an arithmetic operand")
        term = term.ref
    tt = type(term)
    if tt is int or tt is float:
        return term
    if tt is tuple:
        name = term[0]
        if len(term) == 3:
            f2 = BINARY.get(name)
            if f2 is not None:
                return guard(name, f2, evaluate(term[1]), evaluate(term[2]))
        elif len(term) == 2:
            f1 = UNARY.get(name)
            if f1 is not None:
                return guard1(name, f1, evaluate(term[1]))
        raise PrologError("type error", f"{name}/{len(term) - 1} is not an arithmetic function")
    if tt is str:
        value = CONSTANTS.get(term)
        if value is not None:
            return value
        if term == "[]":
            raise PrologError("type error", "[] is not an arithmetic function")
        raise PrologError("type error", f"{term}/0 is not an arithmetic function")
    raise PrologError("type error", f"expected a number, found {format_term(term)}")


def guard(name: str, f: Callable[[Any, Any], Number], a: Number, b: Number) -> Number:
    try:
        return f(a, b)
    except ZeroDivisionError:
        raise evaluation_error("division by zero") from None
    except OverflowError:
        raise evaluation_error(f"{name}: float overflow") from None
    except TypeError:
        raise PrologError("type error", f"{name}: expected integer operands") from None


def guard1(name: str, f: Callable[[Any], Number], a: Number) -> Number:
    if name in ("\\", "msb") and type(a) is not int:
        raise PrologError("type error", f"{name}: expected integer, found {format_term(a)}")
    try:
        return f(a)
    except OverflowError:
        raise evaluation_error(f"{name}: float overflow") from None
