"""Running the same program and queries through SWI-Prolog and through vrdemo, printing each
solution's bindings the same way, so that the two outputs can be compared line by line.

SWI-Prolog runs as one long-lived process for the whole test session (starting one per query
would dominate the suite's time): it reads ``case(File, Module, Queries)`` terms from its
standard input, consults the file into a fresh module, runs each query and prints, for each
query, a header line, one ``writeq`` line per solution (the list of the query's named
variables, numbered with ``numbervars``) and, if the query raised an error, a last line
``error(Kind)``. vrdemo's side prints the same lines with :func:`format_term`.
"""

from __future__ import annotations

import itertools
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

from vrdemo.logic import BudgetExceeded, Program, RuleError
from vrdemo.logic.engine import Budget
from vrdemo.logic.terms import CONS, NIL, Term, Var, deref
from vrdemo.logic.writer import format_term

SWIPL = shutil.which("swipl")
TIME_LIMIT = 10  # seconds per query inside SWI-Prolog: a runaway query fails the test, not CI
MAX_SOLUTIONS = 300  # solutions printed per query (a generated program can have millions)
STEPS = 300_000  # vrdemo's step budget per query; past it, only the lines so far are compared

DRIVER = r"""
:- use_module(library(lists)).
:- use_module(library(aggregate)).
:- use_module(library(time)).
:- use_module(library(solution_sequences)).

main :-
    repeat,
    read_term(user_input, Case, []),
    (   Case == end_of_file -> !
    ;   run_case(Case), fail
    ).

run_case(case(File, Module, Queries)) :-
    catch(load_files(Module:File, [silent(true)]), E,
          (print_message(error, E), format("load error~n"))),
    forall(member(Q, Queries), run_query(Module, Q)),
    format("=== done~n"),
    flush_output.

run_query(Module, Text) :-
    format("=== ~w~n", [Text]),
    catch(( term_string(Goal, Text, [variable_names(Bindings)]),
            binding_values(Bindings, Values),
            call_with_time_limit(__LIMIT__,
                forall(limit(__MAX__, Module:Goal), print_values(Values)))
          ),
          Error,
          print_error(Error)).

binding_values([], []).
binding_values([_=V|Bs], [V|Vs]) :- binding_values(Bs, Vs).

print_values(Values) :-
    copy_term(Values, Copy),
    numbervars(Copy, 0, _),
    writeq(Copy), nl.

print_error(error(Formal, _)) :- !,
    functor(Formal, Kind, _),
    format("error(~w)~n", [Kind]).
print_error(time_limit_exceeded) :- !, format("time limit exceeded~n").
print_error(Other) :- format("error(~q)~n", [Other]).
"""


class SwiPeer:
    """One SWI-Prolog process answering many cases, each in its own module."""

    def __init__(self) -> None:
        assert SWIPL is not None
        self.dir = Path(tempfile.mkdtemp(prefix="vrdemo-peer-"))
        driver = self.dir / "driver.pl"
        driver.write_text(
            DRIVER.replace("__LIMIT__", str(TIME_LIMIT)).replace("__MAX__", str(MAX_SOLUTIONS))
        )
        self.process = subprocess.Popen(
            [SWIPL, "-q", "-g", "main", "-t", "halt", str(driver)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            bufsize=1,
        )
        self.counter = itertools.count()

    def run(self, program: str, queries: list[str]) -> dict[str, list[str]]:
        """The output lines of each query, by query text."""
        n = next(self.counter)
        path = self.dir / f"case{n}.pl"
        path.write_text(program)
        listed = ", ".join(quote(q) for q in queries)
        assert self.process.stdin is not None and self.process.stdout is not None
        self.process.stdin.write(f"case({quote(str(path))}, case{n}, [{listed}]).\n")
        self.process.stdin.flush()
        out: dict[str, list[str]] = {}
        current: list[str] = []
        for raw in self.process.stdout:
            line = raw.rstrip("\n")
            if line == "=== done":
                return out
            if line.startswith("=== "):
                current = out.setdefault(line[4:], [])
            else:
                current.append(line)
        raise RuntimeError("swipl exited while answering a case")

    def close(self) -> None:
        if self.process.stdin is not None:
            self.process.stdin.close()
        self.process.wait(timeout=10)
        shutil.rmtree(self.dir, ignore_errors=True)


def quote(text: str) -> str:
    """``text`` as a quoted Prolog atom."""
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def vrdemo_run(program: str, queries: list[str]) -> dict[str, list[str]]:
    """The same lines as :meth:`SwiPeer.run`, from vrdemo."""
    try:
        p = Program.from_text(program, "case.pl")
    except RuleError as error:
        return {q: [f"load error: {error}"] for q in queries}
    return {q: list(vrdemo_lines(p, q)) for q in queries}


def vrdemo_lines(program: Program, query: str) -> Iterator[str]:
    try:
        goal, variables, loc = program.prepare(query)
        values = list(variables.values())
        solutions = program.engine.solve(goal, loc, Budget(steps=STEPS, seconds=TIME_LIMIT))
        for count, _ in enumerate(solutions, start=1):
            yield numbered(values)
            if count == MAX_SOLUTIONS:
                solutions.close()
                return
    except BudgetExceeded:
        yield "budget exceeded"
    except RuleError as error:
        if error.ball is not None and error.formal is None:  # throw/1 of a term not error/2
            yield f"error({format_term(error.ball)})"
        else:
            yield f"error({error.kind.replace(' ', '_')})"


def numbered(values: list[Term]) -> str:
    """``writeq`` of the list of values after ``numbervars``: variables named A, B, … Z, A1, …
    in order of first appearance, depth first, left to right."""
    names: dict[Var, str] = {}
    stack = list(reversed(values))
    while stack:
        t = deref(stack.pop())
        if type(t) is Var and t not in names:
            i = len(names)
            names[t] = chr(ord("A") + i % 26) + (str(i // 26) if i >= 26 else "")
        elif type(t) is tuple:
            stack.extend(reversed(t[1:]))
    as_list: Term = NIL
    for value in reversed(values):
        as_list = (CONS, value, as_list)
    return format_term(as_list, names)
