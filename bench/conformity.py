"""ISO conformity of the rule language on the INRIA suite's cases, beside SWI-Prolog's.

    python bench/conformity.py --inria PATH/inriasuite.pl

The suite is not part of vrdemo (it is third-party code): give the path of a copy of
J.P.E. Hodgson's inriasuite.pl in the form that lists its cases as
``fileContents(Bip, [Goal, Expected])`` facts (Yield Prolog's ``isoTestSuite.P`` is one).
Only the files of the built-ins vrdemo documents are run (not assert, clause, flags,
streams). Each case runs through the same harness in both systems (a Prolog text, below):
the goal's solutions are collected with findall/3 inside catch/3, and compared with what
the suite expects: success, failure, an error term (the caught one must unify with it),
or a list of substitutions (each solution a variant of the goal with one of them applied,
``X <-- V`` read as ``X = V``). The script prints, per built-in, how many cases each
system passes, and the cases where they differ.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from vrdemo.logic import Program, RuleError
from vrdemo.logic.engine import Budget

DOCUMENTED = [
    "and", "arg", "arith_diff", "arith_eq", "arith_gt", "arith_gt=", "arith_lt", "arith_lt=",
    "atom", "atom_chars", "atom_codes", "atom_concat", "atom_length", "atomic", "bagof",
    "call", "catch-and-throw", "char_code", "compound", "copy_term", "cut", "fail",
    "findall", "float", "functor", "if-then", "if-then-else", "integer", "is", "nonvar",
    "not_provable", "not_unify", "number", "number_chars", "number_codes", "once", "or",
    "setof", "sub_atom", "term_diff", "term_eq", "term_gt", "term_gt=", "term_lt",
    "term_lt=", "true", "unify",
]  # fmt: skip

HARNESS = r"""
outcome(G, O) :-
    catch(findall(G, G, Sols), B, true),
    (   var(B) -> O = sols(Sols)
    ;   B = error(F, _) -> O = error(F)
    ;   O = ball(B)
    ).

verdict(G, E, pass) :- outcome(G, O), agrees(G, O, E), !.
verdict(G, _, fail(O)) :- outcome(G, O).

agrees(_, sols([_|_]), success).
agrees(_, sols([]), failure).
agrees(_, error(F), E) :-
    E \== success, E \== failure, \+ E = [_|_], copy_term(E, E1), F = E1.
agrees(G, sols(Sols), Substs) :-
    Substs = [_|_], same_length(Sols, Substs), all_matched(Substs, G, Sols).

same_length([], []).
same_length([_|A], [_|B]) :- same_length(A, B).

all_matched([], _, []).
all_matched([Subst|Rest], G, Sols) :-
    copy_term(G-Subst, G1-Subst1),
    bind_all(Subst1),
    take(S, Sols, Others), S =@= G1, !,
    all_matched(Rest, G, Others).

bind_all([]).
bind_all([X = V|Rest]) :- X = V, bind_all(Rest).

take(X, [X|T], T).
take(X, [H|T], [H|R]) :- take(X, T, R).

intAndFloatAreDifferent :- 1.0 \== 1.
"""

SWI_MAIN = r"""
:- initialization(main).
main :-
    forall(c(N, _, [G, E]),
           (   verdict(G, E, V) -> format("~w ~q~n", [N, V])
           ;   format("~w broken~n", [N])
           )),
    halt.
"""


def cases(path: Path) -> list[tuple[int, str, str]]:
    """(number, built-in, clause text) of each case of a documented built-in, its
    ``fileContents`` renamed ``c(N, …)`` and ``<--`` read as ``=``."""
    text = re.sub(r"/\*.*?\*/", "", path.read_text(), flags=re.S)
    found = []
    for match in re.finditer(r"^fileContents\('([^']*)',(.*?)\.\s*$", text, flags=re.M | re.S):
        bip, rest = match.group(1), match.group(2)
        if bip not in DOCUMENTED:
            continue
        n = len(found)
        clause = f"c({n}, '{bip}',{rest.replace('<--', '=')}."
        found.append((n, bip, clause))
    return found


def vrdemo_verdicts(found: list[tuple[int, str, str]]) -> dict[int, str]:
    program = Program.from_text(HARNESS, "harness.pl")
    verdicts: dict[int, str] = {}
    for n, _, clause in found:
        try:
            program.consult_text(clause, f"case {n}")
        except RuleError as error:
            verdicts[n] = f"not read: {error.headline()}"
            continue
        try:
            answers = program.ask(f"c({n}, _, [G, E]), verdict(G, E, V)", budget=Budget(50_000))
            verdicts[n] = str(answers[0]["V"]) if answers else "broken"
        except RuleError as error:
            verdicts[n] = f"error: {error.headline()}"
    return verdicts


def swi_verdicts(found: list[tuple[int, str, str]]) -> dict[int, str]:
    text = HARNESS + "\n".join(clause for _, _, clause in found) + "\n" + SWI_MAIN
    return swi_lines(text)


def swi_lines(program: str) -> dict[int, str]:
    """Run a Prolog program in SWI-Prolog; its ``N rest`` output lines, by N (none without
    swipl). Also bench/syntax.py's."""
    swipl = shutil.which("swipl")
    if swipl is None:
        return {}
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "cases.pl"
        path.write_text(program)
        done = subprocess.run([swipl, "-q", str(path)], capture_output=True, text=True, timeout=600)
    found: dict[int, str] = {}
    for line in done.stdout.splitlines():
        number, _, rest = line.partition(" ")
        if number.isdigit():
            found[int(number)] = rest
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--inria", type=Path, required=True, help="the suite's inriasuite.pl")
    parser.add_argument("--show", action="store_true", help="list every case vrdemo fails")
    args = parser.parse_args()
    found = cases(args.inria)
    ours, swi = vrdemo_verdicts(found), swi_verdicts(found)
    by_bip: dict[str, list[int]] = {}
    for n, bip, _ in found:
        by_bip.setdefault(bip, []).append(n)
    print(f"{'built-in':<18} {'cases':>5} {'vrdemo':>7} {'SWI':>5}")
    for bip, numbers in by_bip.items():
        mine = sum(ours.get(n) == "pass" for n in numbers)
        theirs = sum(swi.get(n) == "pass" for n in numbers)
        print(f"{bip:<18} {len(numbers):>5} {mine:>7} {theirs:>5}")
    total = len(found)
    mine = sum(v == "pass" for v in ours.values())
    theirs = sum(v == "pass" for v in swi.values())
    print(f"{'total':<18} {total:>5} {mine:>7} {theirs:>5}")
    for n, bip, clause in found:
        if ours.get(n) != "pass" and (args.show or swi.get(n) == "pass"):
            print(f"\n{bip}: {clause}\n  vrdemo: {ours.get(n)}\n  SWI:    {swi.get(n)}")


if __name__ == "__main__":
    main()
