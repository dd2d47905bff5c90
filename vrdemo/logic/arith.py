"""Arithmetic: evaluating expressions for ``is/2`` and the comparison built-ins.

Integers are unbounded, as in SWI-Prolog, up to a size limit (below); ``/`` of two integers
is an integer when exact and a float otherwise; ``//`` truncates toward zero; ``mod`` takes
the sign of the divisor and ``rem`` that of the dividend; ``[X]`` and a one-character
string evaluate as the character's code, as in SWI-Prolog.

Errors are ISO's, with SWI-Prolog's terms: an unbound operand is an instantiation error; an
atom or a compound that is no function is ``type_error(evaluable, Name/Arity)``; an integer
operation on a float is ``type_error(integer, F)``; division by zero is
``evaluation_error(zero_divisor)``; a float result that overflows (or is infinite) is
``evaluation_error(float_overflow)``, one that is undefined (NaN, ``sqrt(-1)``, ``asin(2)``)
``evaluation_error(undefined)``; ``msb(0)`` is ``domain_error(not_less_than_one, 0)``.

Size: an integer result of more decimal digits than the running query allows (100,000 by
default; ``Budget(digits=…)``) is ``resource_error(integer_size)``, raised before the result
is computed, so that ``2 ** (2 ** 40)`` stops at once instead of taking hours and all the
memory. :func:`enter` sets the limit while a query runs (the engine does it around each run
of its loop). Expressions are evaluated by an explicit stack: ``1 + 1 + … + 1`` 100,000
terms long does not use Python's stack.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from vrdemo.logic.errors import (
    PrologError,
    domain_error,
    evaluation_error,
    instantiation_error,
    resource_error,
    type_error,
)
from vrdemo.logic.terms import CONS, NIL, String, Term, Var

Number = int | float

BITS_PER_DIGIT = math.log2(10)


class IntegerLimit:
    """The integer size a query allows: ``digits`` decimal digits (None: no limit) and the
    hint that says how to raise it, for the error."""

    __slots__ = ("bits", "digits", "hint")

    def __init__(self, digits: int | None, hint: str = "") -> None:
        self.digits = digits
        self.bits = math.inf if digits is None else int(digits * BITS_PER_DIGIT) + 1
        self.hint = hint

    def check(self, op: str, bits: float) -> None:
        """Raise the resource error when a result of about ``bits`` bits is too big."""
        if bits > self.bits:
            digits = int(bits / BITS_PER_DIGIT)
            hint = f" ({self.hint})" if self.hint else ""
            raise resource_error(
                "integer_size",
                f"{op}: the result would have about {digits} digits, more than the limit of"
                f" {self.digits}{hint}",
            )


LIMIT = IntegerLimit(100_000)
"""The integer size limit of the running query (the default outside one)."""


def enter(limit: IntegerLimit) -> IntegerLimit:
    """Make ``limit`` the running one; returns the one it replaces (to enter again after)."""
    global LIMIT
    outer, LIMIT = LIMIT, limit
    return outer


def int_div(a: Number, b: Number) -> int:
    check_ints("//", a, b)
    if b == 0:
        raise zero_divisor()
    q = abs(a) // abs(b)
    return int(q if (a >= 0) == (b >= 0) else -q)


def divide(a: Number, b: Number) -> Number:
    if b == 0:
        if a == 0 and (type(a) is float or type(b) is float):
            raise evaluation_error("0/0 is undefined", "undefined")
        raise zero_divisor()
    if type(a) is int and type(b) is int:
        q, r = divmod(a, b)
        return q if r == 0 else a / b
    return a / b


def modulo(a: Number, b: Number) -> int:
    check_ints("mod", a, b)
    if b == 0:
        raise zero_divisor()
    return int(a % b)


def remainder(a: Number, b: Number) -> int:
    check_ints("rem", a, b)
    if b == 0:
        raise zero_divisor()
    return int(a - b * int_div(a, b))


def multiply(a: Number, b: Number) -> Number:
    # Checked after: the operands are within the limit, so their product costs little to
    # compute (unlike a power or a shift, checked before).
    product = a * b
    if (product > BIG or product < -BIG) and type(product) is int:
        LIMIT.check("*", product.bit_length())
    return product


def power(a: Number, b: Number) -> Number:
    if type(a) is int and type(b) is int:
        if b >= 0:
            if a in (0, 1, -1):
                return a**b
            LIMIT.check("**", (a.bit_length() - 1) * b + 1)
            return a**b
        if a in (1, -1):
            return a**b
        if a == 0:
            raise zero_divisor()
        return float(a) ** b
    if a == 0 and b < 0:
        raise zero_divisor()
    result = float(a) ** b
    if isinstance(result, complex):
        raise evaluation_error(f"{a} ** {b} is undefined", "undefined")
    return result


def shift_left(a: Number, b: Number) -> int:
    check_ints("<<", a, b)
    if b < 0:
        return a >> -b  # type: ignore[operator]
    if a != 0:
        LIMIT.check("<<", a.bit_length() + b)  # type: ignore[union-attr]
    return a << b  # type: ignore[operator]


def shift_right(a: Number, b: Number) -> int:
    check_ints(">>", a, b)
    if b < 0:
        return shift_left(a, -b)
    return a >> b  # type: ignore[operator]


def check_ints(op: str, *values: Number) -> None:
    for v in values:
        if type(v) is not int:
            raise type_error("integer", v, op)


def zero_divisor() -> PrologError:
    return evaluation_error("division by zero", "zero_divisor")


def checked(name: str, f: Callable[[float], float]) -> Callable[[Number], float]:
    """A float function whose domain errors are ISO's: an infinite argument (``sin(inf)``)
    or a pole (``log(0)``) overflows, anything else outside the domain is undefined."""

    def g(x: Number) -> float:
        try:
            return f(x)
        except ValueError:
            if x == 0 or (type(x) is float and math.isinf(x)):
                raise evaluation_error(f"{name}({x}) overflows", "float_overflow") from None
            raise evaluation_error(f"{name}({x}) is undefined", "undefined") from None

    return g


def to_int(name: str, f: Callable[[float], Any]) -> Callable[[Number], int]:
    def g(x: Number) -> int:
        if type(x) is int:
            return x
        if math.isinf(x) or math.isnan(x):
            raise evaluation_error(f"{name}({x}) is undefined", "undefined")
        return int(f(x))

    return g


def sign(x: Number) -> Number:
    if type(x) is int:
        return (x > 0) - (x < 0)
    return math.copysign(1.0, x) if x != 0 else 0.0


def bitwise(op: str, f: Callable[[int, int], int]) -> Callable[[Number, Number], int]:
    def g(a: Number, b: Number) -> int:
        check_ints(op, a, b)
        return f(a, b)  # type: ignore[arg-type]

    return g


def msb(x: Number) -> int:
    check_ints("msb", x)
    if x < 1:
        raise domain_error("not_less_than_one", x, f"msb({x}): the argument must be at least 1")
    return int(x).bit_length() - 1


def complement(x: Number) -> int:
    check_ints("\\", x)
    return ~x  # type: ignore[operator]


def to_float(x: Number) -> float:
    return float(x)


BINARY: dict[str, Callable[[Any, Any], Number]] = {
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
    "*": multiply,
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
    ">>": shift_right,
    "<<": shift_left,
    "/\\": bitwise("/\\", lambda a, b: a & b),
    "\\/": bitwise("\\/", lambda a, b: a | b),
    "xor": bitwise("xor", lambda a, b: a ^ b),
    "copysign": lambda a, b: math.copysign(a, b),
}
UNARY: dict[str, Callable[[Any], Number]] = {
    "-": lambda a: -a,
    "+": lambda a: a,
    "abs": abs,
    "sign": sign,
    "sqrt": checked("sqrt", math.sqrt),
    "sin": checked("sin", math.sin),
    "cos": checked("cos", math.cos),
    "tan": checked("tan", math.tan),
    "asin": checked("asin", math.asin),
    "acos": checked("acos", math.acos),
    "atan": math.atan,
    "exp": checked("exp", math.exp),
    "log": checked("log", math.log),
    "log2": checked("log2", math.log2),
    "float": to_float,
    "integer": to_int(
        "integer", lambda x: math.floor(x + 0.5) if x >= 0 else -math.floor(-x + 0.5)
    ),
    "float_integer_part": lambda a: float(math.trunc(a)),
    "float_fractional_part": lambda a: a - math.trunc(a),
    "truncate": to_int("truncate", math.trunc),
    "round": to_int("round", lambda x: math.floor(x + 0.5) if x >= 0 else -math.floor(-x + 0.5)),
    "ceiling": to_int("ceiling", math.ceil),
    "floor": to_int("floor", math.floor),
    "\\": complement,
    "msb": msb,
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
    """The value of an arithmetic expression: shallow ones (nearly all) by a plain
    recursion (:func:`evaluate_shallow`), deeper ones by :func:`evaluate_tree`, which uses
    no Python stack. The most frequent, an operator over numbers, here at once."""
    while type(term) is Var and term.ref is not None:
        term = term.ref
    tt = type(term)
    if tt is int or tt is float:
        return term
    try:
        if tt is tuple and len(term) == 3:
            f2 = BINARY.get(term[0])
            if f2 is not None:
                a, b = term[1], term[2]
                while type(a) is Var and a.ref is not None:
                    a = a.ref
                if type(a) is not int and type(a) is not float:
                    a = evaluate_shallow(a, SHALLOW)
                while type(b) is Var and b.ref is not None:
                    b = b.ref
                if type(b) is not int and type(b) is not float:
                    b = evaluate_shallow(b, SHALLOW)
                return apply2(term[0], f2, a, b)
        return evaluate_shallow(term, SHALLOW)
    except TooDeep:
        return evaluate_tree(term)


SHALLOW = 64  # the nesting :func:`evaluate_shallow` takes before it hands over


class TooDeep(Exception):
    """An expression nested past :data:`SHALLOW`: evaluated again by explicit stack."""


def evaluate_shallow(t: Term, room: int) -> Number:
    while type(t) is Var:
        if t.ref is None:
            raise instantiation_error("an arithmetic operand")
        t = t.ref
    tt = type(t)
    if tt is int or tt is float:
        return t
    if tt is tuple:
        if room == 0:
            raise TooDeep
        n = len(t)
        if n == 3:
            f2 = BINARY.get(t[0])
            if f2 is not None:
                a, b = t[1], t[2]  # numbers are evaluated here, without a call
                while type(a) is Var and a.ref is not None:
                    a = a.ref
                if type(a) is not int and type(a) is not float:
                    a = evaluate_shallow(a, room - 1)
                while type(b) is Var and b.ref is not None:
                    b = b.ref
                if type(b) is not int and type(b) is not float:
                    b = evaluate_shallow(b, room - 1)
                return apply2(t[0], f2, a, b)
        elif n == 2:
            f1 = UNARY.get(t[0])
            if f1 is not None:
                return apply1(t[0], f1, evaluate_shallow(t[1], room - 1))
    return evaluate_tree(t)  # a constant, a list, a string, or the error it is


def evaluate_tree(term: Term) -> Number:
    """:func:`evaluate` of any expression, by an explicit stack (post order)."""
    values: list[Number] = []
    tasks: list[tuple[bool, Any]] = [(False, term)]
    while tasks:
        ready, t = tasks.pop()
        if ready:  # t is (name, function, arity): its operands are on the value stack
            name, f, arity = t
            if arity == 2:
                b = values.pop()
                values.append(apply2(name, f, values.pop(), b))
            else:
                values.append(apply1(name, f, values.pop()))
            continue
        while type(t) is Var:
            if t.ref is None:
                raise instantiation_error("an arithmetic operand")
            t = t.ref
        tt = type(t)
        if tt is int or tt is float:
            values.append(t)
        elif tt is tuple:
            name, arity = t[0], len(t) - 1
            if name == CONS and arity == 2 and t[2] == NIL and type(t[2]) is str:
                tasks.append((False, t[1]))  # [X] evaluates as X
                continue
            table = BINARY if arity == 2 else UNARY if arity == 1 else None
            f = table.get(name) if table is not None else None
            if f is None:
                raise not_evaluable(name, arity)
            tasks.append((True, (name, f, arity)))
            for i in range(arity, 0, -1):
                tasks.append((False, t[i]))
        elif tt is String and len(t) == 1:
            values.append(ord(t))
        elif tt is str:
            value = CONSTANTS.get(t)
            if value is None:
                raise not_evaluable(t, 0)
            values.append(value)
        else:
            from vrdemo.logic.writer import format_term

            raise PrologError(
                "type error",
                f"expected a number, found {format_term(t)}",
                ("type_error", "evaluable", t),
            )
    return values[0]


def not_evaluable(name: str, arity: int) -> PrologError:
    shown = "[]" if name == NIL else name
    return PrologError(
        "type error",
        f"{shown}/{arity} is not an arithmetic function",
        ("type_error", "evaluable", ("/", name, arity)),
    )


BIG = 1 << 4096  # operands past this one have the size of their product checked


def apply2(name: str, f: Callable[[Any, Any], Number], a: Number, b: Number) -> Number:
    """``f(a, b)`` with Python's errors made ISO's (:func:`iso_error`), a float result
    checked to be finite (:func:`not_finite`). Integer results are not checked here: ``**``,
    ``^`` and ``<<``, which can make one far larger than their operands, check its size
    before they compute it, ``*`` after; ``+`` and ``-`` add at most a bit a step."""
    try:
        result = f(a, b)
    except (ZeroDivisionError, OverflowError, ValueError) as error:
        raise iso_error(name, error) from None
    if type(result) is float and result - result != 0:  # inf or nan: x - x is 0.0 else
        raise not_finite(name, result)
    return result


def apply1(name: str, f: Callable[[Any], Number], a: Number) -> Number:
    """:func:`apply2` of a function of one argument."""
    try:
        result = f(a)
    except (ZeroDivisionError, OverflowError, ValueError) as error:
        raise iso_error(name, error) from None
    if type(result) is float and result - result != 0:
        raise not_finite(name, result)
    return result


def iso_error(name: str, error: Exception) -> PrologError:
    if isinstance(error, ZeroDivisionError):
        return zero_divisor()
    if isinstance(error, OverflowError):
        return evaluation_error(f"{name}: float overflow", "float_overflow")
    return evaluation_error(f"{name} is undefined here", "undefined")


def not_finite(name: str, result: float) -> PrologError:
    """An infinite float result is an overflow, NaN undefined (the constants ``inf`` and
    ``nan`` are not results)."""
    if math.isnan(result):
        return evaluation_error(f"{name}: the result is undefined", "undefined")
    return evaluation_error(f"{name}: float overflow", "float_overflow")
