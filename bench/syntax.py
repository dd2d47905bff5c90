"""The rule language's reader and writer on Neumerkel's ISO syntax conformity table, beside
SWI-Prolog's.

    python bench/syntax.py --table PATH/interpreter_test.go

The table (www.complang.tuwien.ac.at/ulrich/iso-prolog/conformity_testing) is not part of
vrdemo: give the path of a copy of ichiban/prolog's interpreter_test.go, whose
``TestNew_conformity`` lists its cases as ``{name: "N", input: `...`, output: `...`}``
(MIT licence; ``git show HEAD:interpreter_test.go`` in a clone). Cases that need op/3 first
(a ``premise``) are left out: the rule language has no op/3. Each case's text is read as a
query, by vrdemo and by SWI-Prolog (its default flags), and its outcome compared with the
table's: a syntax error, the text that ``writeq/1`` or ``write_canonical/1`` prints, an
error term, failure, or (no output given) success. vrdemo has no writeq/1: its writer
(the one that prints answers) stands in for it. The script prints the counts per kind of
case and the cases where vrdemo and SWI differ.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

from conformity import swi_lines  # bench scripts are not a package

from vrdemo.logic import Program, RuleError
from vrdemo.logic.engine import Budget
from vrdemo.logic.writer import format_term

FIELD = re.compile(r'\s*(\w+):\s*(`[^`]*`|"(?:[^"\\]|\\.)*")\s*,?')
GO_ESCAPES = {"n": "\n", "t": "\t", "\\": "\\", '"': '"', "'": "'", "r": "\r", "a": "\a"}
WRITERS = ("writeq", "write_canonical")


def go_string(literal: str) -> str:
    """The text of a Go string literal: raw (backquoted) or interpreted (escapes)."""
    if literal.startswith("`"):
        return literal[1:-1]
    return re.sub(r"\\(.)", lambda m: GO_ESCAPES.get(m.group(1), m.group(0)), literal[1:-1])


def cases(path: Path) -> list[dict[str, str]]:
    """The cases of ``TestNew_conformity`` that need no op/3: name, input, expected output
    ("" for success)."""
    text = path.read_text()
    start = text.index("func TestNew_conformity")
    body = text[start : text.index("for _, tt := range tests", start)]
    found = []
    for entry in re.finditer(r"\{name:", body):
        fields: dict[str, str] = {}
        at = entry.start() + 1
        while (match := FIELD.match(body, at)) is not None:
            fields[match.group(1)] = go_string(match.group(2))
            at = match.end()
        if "premise" in fields or "input" not in fields or not body[at:].lstrip().startswith("}"):
            continue  # needs op/3 first, or checks its output with code
        found.append(
            {"n": fields["name"], "input": fields["input"], "expected": fields.get("output", "")}
        )
    return found


def verdict(case: dict[str, str], outcome: str) -> bool:
    """Whether an outcome (``syntax``, ``output:TEXT``, ``error:FORMAL``, ``fails``,
    ``success``) is the table's."""
    expected = case["expected"]
    if expected == "syntax err.":
        return outcome == "syntax"
    if expected == "fails":
        return outcome == "fails"
    if outcome.startswith("output:"):
        return outcome[len("output:") :] == expected
    if expected == "":
        return outcome == "success"
    return outcome == f"error:{expected}"


def vrdemo_outcome(text: str) -> str:
    try:
        program = Program.from_text("?- " + text, "case.dl")
    except RuleError as error:
        return "syntax" if error.kind == "syntax error" else f"not read: {error.headline()}"
    if len(program.queries) != 1:
        return "syntax"  # more than one term
    query = program.queries[0]
    term = program.goal(query.goal, {})
    if type(term) is tuple and len(term) == 2 and term[0] in WRITERS:
        if term[0] == "write_canonical":
            return "no write_canonical"
        return "output:" + format_term(term[1])
    try:
        answers = program.run_goal(query.goal, query.location, budget=Budget(100_000))
    except RuleError as error:
        formal = error.formal
        return f"error:{format_term(formal)}" if formal is not None else f"error:{error.kind}"
    return "success" if answers else "fails"


SWI_DRIVER = r"""
:- initialization(main).
main :-
    forall(case(N, Text), (outcome(Text, O), format("~w ~q~n", [N, O]))),
    halt.
outcome(Text, O) :-
    open_string(Text, In),
    catch(read_term(In, G, []), E, true),
    (   nonvar(E) -> ( E = error(syntax_error(_), _) -> O = syntax ; O = unread )
    ;   G == end_of_file -> O = syntax
    ;   catch(read_term(In, Next, []), _, Next = bad), Next \== end_of_file -> O = syntax
    ;   G =.. [W, _], memberchk(W, [writeq, write_canonical]) ->
        with_output_to(string(S), G), string_concat("output:", S, O0), atom_string(O, O0)
    ;   catch(call_with_time_limit(5, G), E2, true) ->
        (   var(E2) -> O = success
        ;   E2 = error(F, _) -> format(atom(O), "error:~q", [F])
        ;   O = ball
        )
    ;   O = fails
    ).
"""


def swi_outcomes(found: list[dict[str, str]]) -> dict[str, str]:
    facts = "".join(f"case({i}, {json.dumps(c['input'])}).\n" for i, c in enumerate(found))
    lines = swi_lines(":- use_module(library(time)).\n" + SWI_DRIVER + facts)
    return {found[i]["n"]: unquoted(outcome) for i, outcome in lines.items()}


def unquoted(written: str) -> str:
    """An outcome as SWI's ``~q`` wrote it, read back ('output:a b' → output:a b)."""
    if written.startswith("'") and written.endswith("'"):
        escaped = re.compile(r"\\(.)|''")
        return escaped.sub(lambda m: GO_ESCAPES.get(m.group(1) or "'", m.group(0)), written[1:-1])
    return written


def kind(case: dict[str, str]) -> str:
    expected = case["expected"]
    if expected == "syntax err.":
        return "syntax error"
    if case["input"].lstrip().startswith(WRITERS):
        return "written text"
    if expected in ("", "fails"):
        return "success/failure"
    return "error term"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--table", type=Path, required=True, help="interpreter_test.go")
    parser.add_argument("--show", action="store_true", help="list every case vrdemo fails")
    args = parser.parse_args()
    found = cases(args.table)
    ours = {c["n"]: vrdemo_outcome(c["input"]) for c in found}
    swi = swi_outcomes(found)
    kinds: dict[str, list[dict[str, str]]] = {}
    for case in found:
        kinds.setdefault(kind(case), []).append(case)
    print(f"{'expected':<18} {'cases':>5} {'vrdemo':>7} {'SWI':>5}")
    for name, group in [*kinds.items(), ("total", found)]:
        mine = sum(verdict(c, ours[c["n"]]) for c in group)
        theirs = sum(verdict(c, swi.get(c["n"], "")) for c in group)
        print(f"{name:<18} {len(group):>5} {mine:>7} {theirs:>5}")
    for case in found:
        good, peer = verdict(case, ours[case["n"]]), verdict(case, swi.get(case["n"], ""))
        if not good and (args.show or peer):
            print(f"\n#{case['n']}: {case['input']!r}  expected {case['expected']!r}")
            print(f"  vrdemo: {ours[case['n']]}\n  SWI:    {swi.get(case['n'])}")


if __name__ == "__main__":
    main()
