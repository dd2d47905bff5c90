"""aggregate_all/3: the specifications count, sum(E), max(E), min(E), max(E, W), min(E, W),
bag(T) and set(T), as in SWI-Prolog's library(aggregate).

The engine collects a copy of the template for every solution of the goal; the finishing
function turns the copies into the result (or None, to fail: max and min of no solutions).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cmp_to_key

from vrdemo.logic.arith import evaluate
from vrdemo.logic.errors import PrologError
from vrdemo.logic.order import compare, sort_key, sorted_unique
from vrdemo.logic.terms import CONS, NIL, Term, Var, is_ground, variables_in
from vrdemo.logic.unify import unify
from vrdemo.logic.variants import variant_key
from vrdemo.logic.writer import format_term

Finish = Callable[[list[Term]], Term | None]


def to_list(items: list[Term]) -> Term:
    result: Term = NIL
    for item in reversed(items):
        result = (CONS, item, result)
    return result


def extreme(pick_larger: bool) -> Finish:
    def finish(items: list[Term]) -> Term | None:
        best: Term | None = None
        best_value = 0.0
        for item in items:
            value = evaluate(item)
            if best is None or (value > best_value if pick_larger else value < best_value):
                best, best_value = value, value
        return best

    return finish


def extreme_witness(name: str, pick_larger: bool) -> Finish:
    def finish(items: list[Term]) -> Term | None:
        best: Term | None = None
        best_value = 0.0
        for item in items:
            value = evaluate(item[1])
            if best is None or (value > best_value if pick_larger else value < best_value):
                best, best_value = (name, value, item[2]), value
        return best

    return finish


def aggregate_spec(spec: Term) -> tuple[Term, Finish]:
    """The template to collect and how to finish, for an aggregate_all/3 specification."""
    while type(spec) is Var:
        if spec.ref is None:
            raise PrologError(
                "instantiation error", "aggregate_all/3: the specification must be bound"
            )
        spec = spec.ref
    if spec == "count":
        return "x", len
    if type(spec) is tuple and len(spec) == 2:
        name, template = spec
        if name == "count":
            return template, len
        if name == "sum":
            return template, lambda items: sum_of(items)
        if name == "max":
            return template, extreme(True)
        if name == "min":
            return template, extreme(False)
        if name == "bag":
            return template, to_list
        if name == "set":
            return template, lambda items: to_list(sorted_unique(items))
    if type(spec) is tuple and len(spec) == 3 and spec[0] in ("max", "min"):
        return spec, extreme_witness(spec[0], spec[0] == "max")
    raise PrologError("domain error", f"aggregate_all/3: unknown specification {format_term(spec)}")


def sum_of(items: list[Term]) -> Term:
    total: int | float = 0
    for item in items:
        total = total + evaluate(item)
    return total


def bags(as_set: bool) -> Finish:
    """The finish of bagof/3 (``as_set`` False) and setof/3 over ``Witness-Template``
    pairs: the list of ``Witness-Templates`` groups, one per distinct witness (up to
    variable renaming), in the standard order of the witnesses, as SWI-Prolog gives them;
    a group's templates in the order found, or sorted without duplicates for setof/3.
    No solutions: no group, and bagof/setof fail."""

    def finish(items: list[Term]) -> Term | None:
        if not items:
            return None
        if all(is_ground(pair[1]) for pair in items):
            return ground_groups(items, as_set)
        return sorted_groups(items, as_set)

    return finish


def sorted_groups(items: list[Term], as_set: bool) -> Term:
    """:func:`bags` by a stable sort of every pair by its witness: the order found is kept
    among equal witnesses, and a witness's variables sort by age (order of appearance), as
    SWI-Prolog's keysort sorts them; a group is a run of variant witnesses."""
    ages: dict[Var, int] = {}
    for pair in items:
        for var in variables_in(pair[1]):
            ages.setdefault(var, len(ages))

    def by_witness(x: Term, y: Term) -> int:
        return compare(x[1], y[1], ages)

    ordered = sorted(items, key=cmp_to_key(by_witness))
    groups: list[tuple[Term, list[Term]]] = []
    last_key: object = None
    for _, witness, template in ordered:
        key = variant_key(witness)
        if not groups or key != last_key:
            groups.append((witness, []))
            last_key = key
        else:  # one group, one witness: its free variables are the same variables
            unify(groups[-1][0], witness, [])
        groups[-1][1].append(template)
    return to_list(
        [("-", w, to_list(sorted_unique(ts, ages) if as_set else ts)) for w, ts in groups]
    )


def ground_groups(items: list[Term], as_set: bool) -> Term:
    """:func:`bags` of ground witnesses: each distinct witness's templates gathered in the
    order found (a witness equals another exactly when their keys are equal), then the
    distinct witnesses sorted: the groups the stable sort of every pair gives, with one
    comparison per pair of groups rather than per pair of solutions."""
    groups: dict[object, tuple[Term, list[Term]]] = {}
    for _, witness, template in items:
        key = variant_key(witness)
        group = groups.get(key)
        if group is None:
            groups[key] = (witness, [template])
        else:
            group[1].append(template)
    ordered = sorted(groups.values(), key=lambda group: sort_key(group[0]))
    return to_list([("-", w, to_list(sorted_unique(ts) if as_set else ts)) for w, ts in ordered])
