"""Fuzzing the rule language: mutated shipped rule files, generated term text and generated
goals, through the parser, the engine and the CLI's printers. The property: every input
ends in answers or a clean RuleError (or DatasetError), never another exception, within a
step budget.

The default run keeps a few hundred cases; ``pytest -m fuzz`` runs the long one (thousands).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vrdemo.cli.output import OutputFormat, render
from vrdemo.logic import Program, RuleError
from vrdemo.logic.engine import Budget

RULES = sorted((Path(__file__).resolve().parents[2] / "rules").glob("*.dl"))
TEXTS = {path.name: path.read_text() for path in RULES}

BUDGET_STEPS = 5_000
SHORT = settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
LONG = settings(
    max_examples=2_000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# -- generated text ---------------------------------------------------------------------------
ATOMS = ["a", "b", "foo", "[]", "'A b'", "'it''s'", "'\\x41\\'", "'\\n'", "'[/x]'", "{}", "!"]
OPERATORS = [
    ",",
    ";",
    "->",
    "=",
    "\\=",
    "==",
    "@<",
    "is",
    "=:=",
    "<",
    "+",
    "-",
    "*",
    "/",
    "//",
    "mod",
    "**",
    "^",
    ":-",
    "=..",
    "|",
    "\\+",
    "-->",
    ":",
]
PREFIXES = ["-", "+", "\\+", "\\", ":-", "?-", "@", "table"]
NUMBERS = [
    "0",
    "1",
    "-1",
    "42",
    "1.5",
    "-0.0",
    "1.0e308",
    "1.0e-7",
    "0x1F",
    "0'a",
    "0'\\n",
    "123456789012345678901234567890",
    "0b101",
    "0o17",
]
VARIABLES = ["X", "Y", "_", "_Z", "L"]
STRINGS = ['"abc"', '""', '"a\\"b"', '"\\x41\\"']
NOISE = [*list("()[]{},|.'\"\\%/*!;:-+=<>@#&$^~`?0aZ_ \n\t"), "/*", "*/", "0'", "\\x", "é"]


def terms(depth: int = 3) -> st.SearchStrategy[str]:
    """Text of terms, mostly well formed: constants, variables, compounds, lists, operators."""
    leaf = st.sampled_from(ATOMS + NUMBERS + VARIABLES + STRINGS)
    if depth == 0:
        return leaf
    inner = terms(depth - 1)
    return st.one_of(
        leaf,
        st.builds(
            lambda f, args: f"{f}({', '.join(args)})",
            st.sampled_from(["f", "g", "'q r'", "-", "call"]),
            st.lists(inner, min_size=1, max_size=3),
        ),
        st.builds(
            lambda items, tail: "[" + ", ".join(items) + (f" | {tail}" if tail else "") + "]",
            st.lists(inner, max_size=3),
            st.one_of(st.just(""), inner),
        ),
        st.builds(lambda a, op, b: f"{a} {op} {b}", inner, st.sampled_from(OPERATORS), inner),
        st.builds(lambda op, a: f"{op} {a}", st.sampled_from(PREFIXES), inner),
        st.builds(lambda a: f"({a})", inner),
        st.builds(lambda a: f"{{{a}}}", inner),
    )


def noisy(text: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    """Text with random characters inserted, deleted or replaced."""
    return st.tuples(
        text, st.lists(st.tuples(st.integers(0, 400), st.sampled_from([*NOISE, ""])), max_size=4)
    ).map(mutate_at)


def mutate_at(case: tuple[str, list[tuple[int, str]]]) -> str:
    text, edits = case
    for at, piece in edits:
        at = at % (len(text) + 1)
        text = text[:at] + piece + text[at + (1 if piece == "" else 0) :]
    return text


BUILTIN_GOALS = [
    ("atom_length", 2),
    ("atom_codes", 2),
    ("atom_chars", 2),
    ("char_code", 2),
    ("number_codes", 2),
    ("sub_atom", 5),
    ("atom_number", 2),
    ("atomic_list_concat", 3),
    ("atomic_list_concat", 2),
    ("atom_concat", 3),
    ("functor", 3),
    ("arg", 3),
    ("=..", 2),
    ("copy_term", 2),
    ("sort", 4),
    ("msort", 2),
    ("sort", 2),
    ("succ", 2),
    ("length", 2),
    ("between", 3),
    ("compare", 3),
    ("is", 2),
    ("<", 2),
    ("=:=", 2),
    ("==", 2),
    ("=", 2),
    ("member", 2),
    ("append", 3),
    ("nth0", 3),
    ("last", 2),
    ("reverse", 2),
    ("sum_list", 2),
    ("atom_string", 2),
    ("throw", 1),
    ("call", 1),
    ("once", 1),
    ("\\+", 1),
]


@st.composite
def goals(draw: st.DrawFn, depth: int = 2) -> str:
    """A goal: a built-in on generated arguments, or a control construct over goals."""
    if depth == 0 or draw(st.integers(0, 3)) > 0:
        name, arity = draw(st.sampled_from(BUILTIN_GOALS))
        args = [draw(terms(2)) for _ in range(arity)]
        if name in ("=", "==", "is", "<", "=:=", "=.."):
            return f"({args[0]}) {name} ({args[1]})"
        return (
            f"'{name}'({', '.join(f'({a})' for a in args)})"
            if name[0] in "\\=<"
            else (f"{name}({', '.join(f'({a})' for a in args)})")
        )
    inner = goals(depth - 1)
    shape = draw(st.integers(0, 6))
    a, b = draw(inner), draw(inner)
    return [
        f"({a}, {b})",
        f"({a} ; {b})",
        f"({a} -> {b} ; true)",
        f"catch({a}, E, true)",
        f"findall(X, {a}, _L)",
        f"bagof(X, {a}, _L)",
        f"({a}, !, {b})",
    ][shape]


# -- the property -----------------------------------------------------------------------------
def clean(run: Callable[[], object]) -> None:
    """``run`` ends in a value or a RuleError, nothing else (a DatasetError has no place in
    the rule language alone)."""
    try:
        run()
    except RuleError as error:
        assert error.message  # it says what
        str(error)  # and renders


def ask_and_print(program: Program, goal: str) -> None:
    answers = program.ask(goal, budget=Budget(steps=BUDGET_STEPS, seconds=10))
    results = [(goal, answers[:20])]
    for output in OutputFormat:
        render(results, output).encode("utf-8")


def consult_and_run(text: str) -> None:
    program = Program.from_text(text, "fuzz.dl")
    for query in program.queries[:3]:
        clean(
            lambda q=query: program.run_goal(q.goal, q.location, budget=Budget(steps=BUDGET_STEPS))
        )


@st.composite
def mutated_rules(draw: st.DrawFn) -> str:
    text = TEXTS[draw(st.sampled_from(sorted(TEXTS)))]
    kind = draw(st.integers(0, 3))
    at = draw(st.integers(0, len(text)))
    if kind == 0:  # delete a span
        return text[:at] + text[at + draw(st.integers(1, 40)) :]
    if kind == 1:  # insert noise
        return text[:at] + draw(st.sampled_from(NOISE)) + text[at:]
    if kind == 2:  # duplicate a span
        span = text[at : at + draw(st.integers(1, 60))]
        return text[:at] + span + span + text[at:]
    other = draw(st.integers(0, len(text)))  # swap two spans
    lo, hi = sorted((at, other))
    return (
        text[:lo] + text[hi : hi + 20] + text[lo + 20 : hi] + text[lo : lo + 20] + text[hi + 20 :]
    )


def check_rules(text: str) -> None:
    clean(lambda: consult_and_run(text))


def check_term(text: str) -> None:
    program = Program.from_text("p(a). p(b).\n")
    clean(lambda: Program.from_text(f"t({text}).\nu :- {text}.\n?- {text}.\n", "fuzz.dl"))
    clean(lambda: ask_and_print(program, f"X = ({text})"))
    clean(lambda: ask_and_print(program, text))


def check_goal(goal: str) -> None:
    program = Program.from_text("p(a). p(b).\nq(X) :- p(X), !.\n")
    clean(lambda: ask_and_print(program, goal))


@SHORT
@given(mutated_rules())
def test_mutated_rule_files(text: str) -> None:
    check_rules(text)


@SHORT
@given(noisy(terms()))
def test_generated_term_text(text: str) -> None:
    check_term(text)


@SHORT
@given(goals())
def test_generated_goals(goal: str) -> None:
    check_goal(goal)


@pytest.mark.fuzz
@LONG
@given(mutated_rules())
def test_mutated_rule_files_long(text: str) -> None:
    check_rules(text)


@pytest.mark.fuzz
@LONG
@given(noisy(terms(4)))
def test_generated_term_text_long(text: str) -> None:
    check_term(text)


@pytest.mark.fuzz
@LONG
@given(goals(3))
def test_generated_goals_long(goal: str) -> None:
    check_goal(goal)
