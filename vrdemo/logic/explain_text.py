"""Explanations as text, for a terminal (``vrdemo why``, ``print(kb.explain(...))``).

A proof prints as a tree of the goals proved, each with where its clause is written;
built-in tests that only guard (``true``, ``X \\== Y``) are left out, and control constructs
show their parts in their place. A failure prints the condition that failed first (the end
of the near miss, :attr:`Explanation.path`, with the values behind it), then, clause by
clause, where the attempts stopped.
"""

from __future__ import annotations

from typing import Any

from vrdemo.logic.errors import Location
from vrdemo.logic.explain import BodyFailure, Explanation, Failure, Proof, Stop, term_text

WIDTH = 150
"""Longest goal text shown (a trajectory's list of points is cut)."""

QUIET = {"true", "==", "\\==", "=", "\\=", "@<", "@>", "@=<", "@>=", "var", "nonvar"}
"""Built-ins left out of printed proofs when they held (they only guard)."""


def render_text(explanation: Explanation) -> str:
    lines = [f"?- {explanation.query}"]
    if explanation.holds:
        count = len(explanation.answers)
        more = " (and more, not explained)" if explanation.more else ""
        lines.append(f"holds: {count} answer{'s' if count != 1 else ''}{more}.")
        for i, (answer, proof) in enumerate(
            zip(explanation.answers, explanation.proofs, strict=True), start=1
        ):
            values = ", ".join(f"{k} = {shown_value(v)}" for k, v in answer.items())
            lines.append("")
            lines.append(f"Answer {i}" + (f": {values}" if values else "") + ", because")
            lines.extend(proof_lines(proof, ""))
    else:
        lines.append("does not hold.")
        if explanation.path:
            lines.append("")
            lines.extend(culprit_lines(explanation))
        if explanation.failure is not None:
            lines.append("")
            lines.append("Why not, clause by clause (nearest misses first):")
            lines.extend(failure_lines(explanation.failure, ""))
    entities = entity_lines(explanation)
    if entities:
        lines.append("")
        lines.append("Where:")
        lines.extend(entities)
    return "\n".join(lines) + "\n"


# -- the condition that failed --------------------------------------------------------------
def culprit_lines(explanation: Explanation) -> list[str]:
    near_miss = explanation.near_miss
    body, stop = near_miss[-1]
    lines = [f"It fails at {cut(stop.goal_text)}{place(stop.at)}"]
    owners = [s.owner for _, s in reversed(near_miss) if s.owner is not None]
    if owners:
        lines.append("  in " + " < ".join(owners))
    values = bindings_text(stop.bindings)
    if values:
        lines.append(f"  with {values}")
    if body is not None and body.attempts > 1:
        others = "; ".join(bindings_text(s.bindings) for s in body.stops[1:])
        lines.append(
            f"  (one of {body.attempts} attempts that stopped there"
            + (f"; also with {others})" if others else ")")
        )
    computed = [p for p in stop.before if p.how in ("foreign", "allen")]
    lines.extend(f"  after {proof_label(p)}" for p in computed)
    failure = stop.why
    if failure is None:
        return lines
    if failure.how == "not":
        proof: Proof = failure.detail["proof"]
        lines.append(f"  because {cut(proof.goal_text)} holds:")
        lines.extend(f"    {proof_label(child)}" for child in shown_children(proof))
        return lines
    reason = leaf_reason(failure)
    if reason:
        lines.append(f"  {reason}")
    elif failure.how == "aggregate" and "failure" in failure.detail:
        lines.append("  its goal has no solution")
    elif failure.bodies or failure.unmatched:
        lines.append(f"  no clause of it holds ({summary(failure)})")
    return lines


def predicate_name(goal: Any) -> str:
    if type(goal) is tuple:
        return f"{goal[0]}/{len(goal) - 1}"
    return str(goal)


# -- proofs ---------------------------------------------------------------------------------
def proof_lines(proof: Proof, indent: str) -> list[str]:
    """The proof as an indented tree."""
    lines = [indent + proof_label(proof, tree=True)]
    children = shown_children(proof)
    for i, child in enumerate(children):
        last = i == len(children) - 1
        sub = proof_lines(child, indent + ("   " if last else "│  "))
        sub[0] = indent + ("└─ " if last else "├─ ") + sub[0][len(indent) + 3 :]
        lines.extend(sub)
    return lines


def shown_children(proof: Proof) -> list[Proof]:
    """The children worth a line: control constructs (but aggregates and negations) show
    their parts in their place, guarding built-ins are left out."""
    out: list[Proof] = []
    for child in proof.children:
        if child.how in ("and", "or", "if", "call") or (child.how == "catch" and not child.detail):
            out.extend(shown_children(child))
        elif not quiet(child):
            out.append(child)
    return out


def quiet(proof: Proof) -> bool:
    goal = proof.goal
    name = goal[0] if type(goal) is tuple else goal
    return proof.how == "builtin" and name in QUIET


def proof_label(proof: Proof, tree: bool = False) -> str:
    """One proved goal: its instance, and what it rests on that its children do not say."""
    detail = proof.detail
    how = proof.how
    if how == "aggregate":
        goal = proof.goal
        n = detail.get("solutions", 0)
        kept = len(proof.children)
        also = f", the first {kept} below" if tree and 0 < kept < n else ""
        result = cut(term_text(goal[3]), 60)
        count = f"{n} solution{'s' if n != 1 else ''}{also}"
        return f"{goal[0]}({term_text(goal[1])}, …, {result})   ({count})"
    text = cut(proof.goal_text)
    if how == "clause":
        return text + place(proof.clause)
    if how == "foreign":
        return f"{text}   (computed: {named(detail.get('returned', {}))})"
    if how == "allen":
        return f"{text}   ({allen_text(detail)})"
    if how == "builtin" and "values" in detail:
        left, right = detail["values"]
        return f"{text}   ({shown_value(left)} {operator(proof)} {shown_value(right)})"
    if how == "not":
        inner = detail.get("failure")
        why = f": {summary(inner)}" if isinstance(inner, Failure) else ""
        return f"{text}   (no proof of it{why})"
    if how == "forall":
        return f"{text}   (holds for all {detail.get('solutions', 0)})"
    if how == "catch" and "raised" in detail:
        return f"{text}   (its goal raised {cut(detail['raised'], 80)}, then recovered)"
    if how == "engine" and tree:
        return f"{text}   (not expanded)"
    return text


# -- failures -------------------------------------------------------------------------------
def failure_lines(failure: Failure, indent: str) -> list[str]:
    lines = [f"{indent}✗ {cut(failure.goal_text)}{place(failure.at)}"]
    lines.extend(failure_body(failure, indent + "  "))
    return lines


def failure_body(failure: Failure, indent: str) -> list[str]:
    """What follows a failed goal's line: its clauses' stops, or why a built-in or a
    control construct failed."""
    detail = failure.detail
    how = failure.how
    lines: list[str] = []
    if how in ("clause", "and"):
        for body in failure.bodies:
            lines.extend(body_lines(body, indent))
        if failure.unmatched:
            n = failure.unmatched
            lines.append(f"{indent}{n} clause{'s' if n != 1 else ''}: the head does not match")
        if detail.get("cut off"):
            n = detail["cut off"]
            lines.append(f"{indent}{n} clause{'s' if n != 1 else ''} after it not tried: cut")
        if how == "clause" and not failure.bodies and not failure.unmatched:
            lines.append(f"{indent}no clauses")
        return lines
    if how == "not":
        return titled(indent, "fails because this holds:", detail["proof"])
    if how == "if":
        condition = detail.get("condition")
        if isinstance(condition, Proof):
            return titled(indent, "the condition holds:", condition) + titled(
                indent, "and then fails:", detail.get("then")
            )
        return titled(indent, "the condition fails:", condition) + titled(
            indent, "and the else branch fails:", detail.get("else")
        )
    if how == "or":
        for branch in detail.get("branches", []):
            if isinstance(branch, Failure):
                lines.extend(failure_lines(branch, indent))
        return lines
    if how == "aggregate":
        if isinstance(detail.get("failure"), Failure):
            return titled(indent, "its goal has no solution:", detail["failure"])
        n = detail.get("solutions", 0)
        result = detail.get("result")
        value = "no result" if result is None else term_text(result)
        return [f"{indent}{n} solution{'s' if n != 1 else ''} give {cut(value)}"]
    if how == "forall":
        return titled(indent, "for this one:", detail.get("counterexample")) + titled(
            indent, "it fails:", detail.get("failure")
        )
    if how == "catch":
        if "raised" in detail:
            return [f"{indent}its goal raised {cut(detail['raised'], 80)}: the recovery fails"]
        return titled(indent, "its goal fails:", detail.get("failure"))
    reason = leaf_reason(failure)
    if reason:
        lines.append(indent + reason)
    return lines


def titled(indent: str, title: str, part: Any) -> list[str]:
    """A part of a failure (a proof or a failure), under a line that says what it is; none
    when the part is missing."""
    if isinstance(part, Proof):
        return [f"{indent}{title}", *proof_lines(part, indent + "  ")]
    if isinstance(part, Failure):
        return [f"{indent}{title}", *failure_lines(part, indent + "  ")]
    return []


def body_lines(body: BodyFailure, indent: str) -> list[str]:
    where = f"clause {short_place(body.clause)}: " if body.clause is not None else ""
    if body.goals == 0:
        return [f"{indent}{where}a fact"]
    n = body.attempts
    head = (
        f"{indent}{where}stopped at goal {body.furthest + 1} of {body.goals}"
        f" ({n} attempt{'s' if n != 1 else ''}"
    )
    if body.elsewhere:
        earlier = ", ".join(f"{c} at goal {i + 1}" for i, c in body.elsewhere.items())
        head += f"; earlier: {earlier}"
    if body.cut:
        head += "; after its cut"
    lines = [head + ")"]
    for k, stop in enumerate(body.stops):
        if k == 0:
            lines.extend(stop_lines(stop, indent + "  "))
        else:
            values = bindings_text(stop.bindings)
            also = f"also with {values}" if values else "also"
            lines.append(f"{indent}  {also}: ✗ {cut(stop.goal_text)}")
    return lines


def stop_lines(stop: Stop, indent: str) -> list[str]:
    lines = []
    values = bindings_text(stop.bindings)
    if values:
        lines.append(f"{indent}with {values}")
    for proof in stop.before:
        if not quiet(proof):
            lines.append(f"{indent}✓ {proof_label(proof)}")
    if stop.why is None:
        lines.append(f"{indent}✗ {cut(stop.goal_text)}{place(stop.at)}")
    else:
        sub = failure_lines(stop.why, indent)
        sub[0] = f"{indent}✗ {cut(stop.goal_text)}{place(stop.at)}"
        lines.extend(sub)
    return lines


def leaf_reason(failure: Failure) -> str:
    """Why a built-in, a foreign predicate or an Allen relation failed, in its values."""
    detail = failure.detail
    if failure.how == "allen":
        return allen_text(detail)
    if failure.how == "foreign":
        returned = detail.get("returned") or []
        if not returned:
            return "nothing computed"
        return "computed " + "; ".join(named(r) for r in returned)
    if failure.how == "builtin" and "values" in detail:
        left, right = detail["values"]
        goal = failure.goal
        return f"{shown_value(left)} {goal[0]} {shown_value(right)} is false"
    if failure.how == "engine" and detail.get("holds alone"):
        return "(holds when run alone: it depends on how bound it is)"
    if failure.how == "engine":
        return "(fails; not expanded below this depth)"
    return ""


def summary(failure: Failure) -> str:
    """One line: the first stop of a failure, or why a leaf failed."""
    if failure.bodies and failure.bodies[0].stops:
        stop = failure.bodies[0].stops[0]
        reason = leaf_reason(stop.why) if stop.why is not None else ""
        return f"stops at {cut(stop.goal_text, 80)}" + (f": {reason}" if reason else "")
    if failure.unmatched and not failure.bodies:
        return "no clause matches"
    return leaf_reason(failure) or f"{cut(failure.goal_text, 80)} fails"


# -- pieces ---------------------------------------------------------------------------------
def allen_text(detail: dict[str, Any]) -> str:
    intervals = detail.get("intervals")
    if not intervals or None in intervals:
        return "an event without known times"
    a, b = intervals
    holding = detail.get("holds") or []
    relation = " / ".join(holding) if holding else "none"
    return f"[{a[0]:.2f}, {a[1]:.2f}] and [{b[0]:.2f}, {b[1]:.2f}]: {relation}"


def operator(proof: Proof) -> str:
    goal = proof.goal
    return str(goal[0]) if type(goal) is tuple else ""


def named(values: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {cut(shown_value(v), 60)}" for k, v in values.items())


def bindings_text(bindings: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {cut(term_text(v), 60)}" for k, v in bindings.items())


def shown_value(value: Any) -> str:
    """A Python value (an answer's, a computed one) as a table shows it."""
    if isinstance(value, bool):
        return "@true" if value else "@false"
    if isinstance(value, float):
        return f"{value:.4g}"
    if value is None:
        return "_"
    if isinstance(value, list):
        return cut("[" + ", ".join(shown_value(v) for v in value) + "]", 60)
    if isinstance(value, tuple):
        return term_text(value)
    return str(value)


def cut(text: str, width: int = WIDTH) -> str:
    return text if len(text) <= width else text[: width - 1] + "…"


def place(loc: Location | None) -> str:
    if loc is None or loc.file.startswith("<"):
        return ""
    return f"   [{short_place(loc)}]"


def short_place(loc: Location | None) -> str:
    return "?" if loc is None else f"{loc.file}:{loc.line}"


def entity_lines(explanation: Explanation) -> list[str]:
    return [f"  {iri}: {entity_text(info)}" for iri, info in explanation.entities.items()]


def entity_text(info: dict[str, Any]) -> str:
    classes = ", ".join(str(c) for c in info.get("classes", []))
    if "start" in info and "end" in info:
        return f"{classes}, {info['start']:.2f}–{info['end']:.2f} s"
    return classes
