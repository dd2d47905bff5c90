"""Explanations as JSON (``vrdemo why --format json``, the studio's explanation panel).

Every goal is its text (variables under their rule names), every place ``{"file", "line",
"column"}``; IRIs are full (``entities`` maps each one an explanation names to what the
knowledge base says of it, with its CURIE as ``name``); each node lists the IRIs its goal and
bindings mention (``iris``), so that a viewer can link an event to its moment.
"""

from __future__ import annotations

from typing import Any

from vrdemo.logic.errors import Location
from vrdemo.logic.explain import BodyFailure, Explanation, Failure, Proof, Stop, term_text
from vrdemo.logic.terms import IRI, Term, deref
from vrdemo.logic.values import plain


def explanation_json(explanation: Explanation) -> dict[str, Any]:
    return {
        "query": explanation.query,
        "holds": explanation.holds,
        "answers": [{k: plain(v) for k, v in a.items()} for a in explanation.answers],
        "more": explanation.more,
        "depth": explanation.depth,
        "proofs": [proof_json(p) for p in explanation.proofs],
        "failure": None if explanation.failure is None else failure_json(explanation.failure),
        "path": [stop_json(s, deep=False) for s in explanation.path],
        "entities": {
            iri.full: {"name": str(iri), **{k: plain(v) for k, v in info.items()}}
            for iri, info in explanation.entities.items()
        },
    }


def proof_json(proof: Proof) -> dict[str, Any]:
    return {
        "goal": proof.goal_text,
        "how": proof.how,
        "at": place(proof.at),
        "clause": place(proof.clause),
        "bindings": {k: term_text(v) for k, v in proof.bindings.items()},
        "iris": iris(proof.goal, *proof.bindings.values()),
        "children": [proof_json(c) for c in proof.children],
        "detail": detail_json(proof.detail),
    }


def failure_json(failure: Failure) -> dict[str, Any]:
    return {
        "goal": failure.goal_text,
        "how": failure.how,
        "at": place(failure.at),
        "iris": iris(failure.goal),
        "bodies": [body_json(b) for b in failure.bodies],
        "unmatched": failure.unmatched,
        "detail": detail_json(failure.detail),
    }


def body_json(body: BodyFailure) -> dict[str, Any]:
    return {
        "clause": place(body.clause),
        "goals": body.goals,
        "furthest": body.furthest,
        "attempts": body.attempts,
        "elsewhere": {str(i): n for i, n in body.elsewhere.items()},
        "cut": body.cut,
        "stops": [stop_json(s) for s in body.stops],
    }


def stop_json(stop: Stop, deep: bool = True) -> dict[str, Any]:
    out: dict[str, Any] = {
        "goal": stop.goal_text,
        "index": stop.index,
        "at": place(stop.at),
        "owner": stop.owner,
        "bindings": {k: term_text(v) for k, v in stop.bindings.items()},
        "iris": iris(stop.goal, *stop.bindings.values()),
    }
    if deep:
        out["before"] = [proof_json(p) for p in stop.before]
        out["why"] = None if stop.why is None else failure_json(stop.why)
    return out


def detail_json(detail: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in detail.items():
        if isinstance(value, Proof):
            out[key] = proof_json(value)
        elif isinstance(value, Failure):
            out[key] = failure_json(value)
        elif key == "branches":
            out[key] = [failure_json(b) for b in value if isinstance(b, Failure)]
        elif key == "result":
            out[key] = None if value is None else term_text(value)
        elif key == "returned":
            out[key] = (
                [{k: plain(v) for k, v in r.items()} for r in value]
                if isinstance(value, list)
                else {k: plain(v) for k, v in value.items()}
            )
        else:
            out[key] = plain(value)
    return out


def place(loc: Location | None) -> dict[str, Any] | None:
    if loc is None:
        return None
    return {"file": loc.file, "line": loc.line, "column": loc.column}


def iris(*terms: Term) -> list[str]:
    found: dict[str, None] = {}
    stack = list(reversed(terms))
    while stack:
        t = deref(stack.pop())
        if type(t) is IRI:
            found.setdefault(t.full)
        elif type(t) is tuple:
            stack.extend(reversed(t[1:]))
    return list(found)
