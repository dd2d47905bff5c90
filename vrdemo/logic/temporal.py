"""Allen's thirteen interval relations, on ``[Start, End]`` lists and on events.

Each relation is a test on two intervals A = [a1, a2] and B = [b1, b2]. An argument is either
a list ``[Start, End]`` of numbers or an event term, which the program's *interval resolver*
maps to its start and end (the knowledge base plugs in ``knowrob:startTime`` and
``knowrob:endTime``). Times compare as numbers: ``1`` and ``1.0`` are the same instant.

Two families of names, the same tests:

==================  =======================  ==================================
short name          paper's name (KnowRob)   holds when
==================  =======================  ==================================
before(A, B)        comp_beforeI             a2 < b1
after(A, B)         comp_afterI              b2 < a1
meets(A, B)         comp_meetsI              a2 = b1
met_by(A, B)        comp_metByI              b2 = a1
overlaps(A, B)      comp_overlapsI           a1 < b1, b1 < a2, a2 < b2
overlapped_by(A,B)  comp_overlappedByI       b1 < a1, a1 < b2, b2 < a2
starts(A, B)        comp_startsI             a1 = b1, a2 < b2
started_by(A, B)    comp_startedByI          a1 = b1, b2 < a2
during(A, B)        comp_duringI             b1 < a1, a2 < b2
contains(A, B)      comp_containsI           a1 < b1, b2 < a2
finishes(A, B)      comp_finishesI           a2 = b2, b1 < a1
finished_by(A, B)   comp_finishedByI         a2 = b2, a1 < b1
equals(A, B)        comp_equalI              a1 = b1, a2 = b2
==================  =======================  ==================================

All inequalities are strict, as in the paper's knowledge base: an event that starts when the
other starts is not *during* it (it *starts* it). Exactly one relation holds between any two
proper intervals (start < end).

Both arguments must be bound: an unbound one is an instantiation error, an event the
resolver does not know makes the relation fail.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, NamedTuple

from vrdemo.logic.errors import PrologError, instantiation_error
from vrdemo.logic.terms import CONS, NIL, Term, Var, deref
from vrdemo.logic.writer import format_term

Interval = tuple[float, float]
Resolver = Callable[[Term], Interval | None]


class DenseIntervals(NamedTuple):
    """Intervals by the positions of a store's tables (see
    :class:`~vrdemo.logic.relation.DenseIndex`): a value of ``types`` has its interval at
    ``at = positions.get(value, -1)``, ``(starts[at], ends[at])``, NaN for none (as at the
    last entry, which a value of another type reads). Two arrays of doubles, not a tuple per
    event: nothing to make for each event, nor for Python's collector to walk."""

    positions: Mapping[Any, int]
    starts: Sequence[float]
    ends: Sequence[float]
    types: frozenset[type]


IntervalTable = Mapping[Term, Interval] | DenseIntervals
"""A resolver's table of intervals: event → interval (exact for atoms and IRIs), or by the
positions of a store's tables (a value without one has no interval)."""
Test = Callable[[float, float, float, float], bool]

RELATIONS: dict[str, tuple[str, Test]] = {
    "before": ("comp_beforeI", lambda a1, a2, b1, b2: a2 < b1),
    "after": ("comp_afterI", lambda a1, a2, b1, b2: b2 < a1),
    "meets": ("comp_meetsI", lambda a1, a2, b1, b2: a2 == b1),
    "met_by": ("comp_metByI", lambda a1, a2, b1, b2: b2 == a1),
    "overlaps": ("comp_overlapsI", lambda a1, a2, b1, b2: a1 < b1 < a2 < b2),
    "overlapped_by": ("comp_overlappedByI", lambda a1, a2, b1, b2: b1 < a1 < b2 < a2),
    "starts": ("comp_startsI", lambda a1, a2, b1, b2: a1 == b1 and a2 < b2),
    "started_by": ("comp_startedByI", lambda a1, a2, b1, b2: a1 == b1 and b2 < a2),
    "during": ("comp_duringI", lambda a1, a2, b1, b2: b1 < a1 and a2 < b2),
    "contains": ("comp_containsI", lambda a1, a2, b1, b2: a1 < b1 and b2 < a2),
    "finishes": ("comp_finishesI", lambda a1, a2, b1, b2: a2 == b2 and b1 < a1),
    "finished_by": ("comp_finishedByI", lambda a1, a2, b1, b2: a2 == b2 and a1 < b1),
    "equals": ("comp_equalI", lambda a1, a2, b1, b2: a1 == b1 and a2 == b2),
}


def interval_of(term: Term, resolve: Resolver, where: str) -> Interval | None:
    """``[Start, End]`` as numbers, or the resolver's interval of an event term."""
    term = deref(term)
    if type(term) is Var:
        raise instantiation_error(f"{where}: the interval")
    if type(term) is tuple and len(term) == 3 and term[0] == CONS:
        start, rest = deref(term[1]), deref(term[2])
        if type(rest) is tuple and len(rest) == 3 and rest[0] == CONS and deref(rest[2]) == NIL:
            end = deref(rest[1])
            for value in (start, end):
                if type(value) is Var:
                    raise instantiation_error(f"{where}: the interval's start and end")
                if type(value) is not int and type(value) is not float:
                    raise PrologError(
                        "type error",
                        f"{where}: an interval's bounds must be numbers,"
                        f" found {format_term(value)}",
                    )
            return start, end
        raise PrologError("type error", f"{where}: expected [Start, End], found a longer list")
    return resolve(term)


def relation(name: str, test: Test, resolver: Callable[[], Resolver]) -> Callable[[Any, Any], bool]:
    """A deterministic built-in testing ``test`` on its two arguments' intervals."""
    where = f"{name}/2"

    def holds(goal: Any, trail: Any) -> bool:
        resolve = resolver()
        a = interval_of(goal[1], resolve, where)
        if a is None:
            return False
        b = interval_of(goal[2], resolve, where)
        if b is None:
            return False
        return test(a[0], a[1], b[0], b[1])

    return holds


def no_events(term: Term) -> Interval | None:
    """The resolver of a program without a knowledge base: events have no times."""
    return None
