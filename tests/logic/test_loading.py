"""Reading facts: the parser's fast paths for ground facts (plain constants, and lists and
compounds of them) must read every fact exactly as the general tokenizer and operator parser
read it, and leave anything else (escapes, other number notations, operators, variables,
comments inside a fact, mistakes) to the general path."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vrdemo.logic import Program, RuleError
from vrdemo.logic.parser import GroundFact, Parser
from vrdemo.logic.terms import BUILTIN_PREFIXES, IRI, String


def read_both_ways(text: str) -> tuple[object, object]:
    """The fact as the fast path reads it (None if it does not take it) and as the general
    parser reads the same text as a query."""
    prefixes = dict(BUILTIN_PREFIXES)
    items = [item for item, _, _ in Parser(text, "f.dl", prefixes).clauses()]
    assert len(items) == 1
    fast = items[0].args if isinstance(items[0], GroundFact) else None
    node = Parser(text, "f.dl", prefixes).parse_query()
    general = Program().term(node, {})
    return fast, general[1:] if isinstance(general, tuple) else ()


PLAIN_ARGUMENTS = [
    "0",
    "-0",
    "123",
    "-45",
    "1.5",
    "-0.0",
    "2.5e3",
    "1.0E-7",
    "a",
    "e12",
    "is",
    "mod",
    "table",
    "aB_9",
    "'A b, c'",
    "''",
    "'%not a comment'",
    '"str, with comma"',
    '""',
    "rdf:type",
    "knowrob:'Pouring'",
    "knowrob:'with space'",
]


@pytest.mark.parametrize("arg", PLAIN_ARGUMENTS)
def test_the_fast_path_reads_a_constant_as_the_general_parser_does(arg: str) -> None:
    fast, general = read_both_ways(f"f(x, {arg}).")
    assert fast is not None, "expected the fast path"
    assert fast == general
    assert [type(a) for a in fast] == [type(a) for a in general]  # type: ignore[union-attr]


@pytest.mark.parametrize(
    "text",
    [
        "f(0x1F).",
        "f(0'a).",
        "f(1e10).",
        "f('it''s').",
        "f('a\\nb').",
        "f(- 1).",
        "f(a-1).",
        "f(X).",
        "f([a|T]).",
        "f(g(1, % note\n 2)).",
        "f('q'(1)).",
        "f({a}).",
        "f(g(-(1))).",
        "f(g(1), [a]) :- true.",
    ],
)
def test_other_facts_take_the_general_path(text: str) -> None:
    fast, general = read_both_ways(text)
    assert fast is None
    assert general is not None


@pytest.mark.parametrize(
    ("text", "headline"),
    [
        ("f(g (1)).", "f.dl:1:5: syntax error: expected ')', found '('"),
        ("f([a, b|c, d]).", "f.dl:1:10: syntax error: expected ']', found ','"),
        ("f(a, ).", "f.dl:1:6: syntax error: unexpected ')'"),
        ("f(g(1).", "f.dl:1:7: syntax error: expected ')', found end of clause"),
        ("f([1, 2).", "f.dl:1:8: syntax error: expected ']', found ')'"),
    ],
)
def test_mistakes_in_facts_get_the_general_parser_s_message(text: str, headline: str) -> None:
    with pytest.raises(RuleError) as info:
        Program.from_text(text, "f.dl")
    assert info.value.headline() == headline


CONSTANT = st.one_of(
    st.integers(-(10**20), 10**20).map(str),
    st.floats(allow_nan=False, allow_infinity=False).map(repr).filter(lambda s: "e" not in s),
    st.from_regex(r"[a-z][A-Za-z0-9_]{0,6}", fullmatch=True),
    st.from_regex(r"'[^'\\\n]{0,6}'", fullmatch=True),
    st.from_regex(r'"[^"\\\n]{0,6}"', fullmatch=True),
    st.from_regex(r"(rdf|owl|knowrob):('[A-Za-z ]{0,5}'|[a-z][a-z0-9]{0,4})", fullmatch=True),
)


@settings(max_examples=300, deadline=None)
@given(st.lists(CONSTANT, min_size=1, max_size=5), st.sampled_from([",", ", ", " ,\n  "]))
def test_generated_facts_read_the_same_both_ways(args: list[str], comma: str) -> None:
    fast, general = read_both_ways(f"p({comma.join(args)}).")
    assert fast is not None
    assert fast == general
    assert [type(a) for a in fast] == [type(a) for a in general]  # type: ignore[union-attr]


TERM = st.recursive(
    CONSTANT,
    lambda inner: st.one_of(
        st.tuples(
            st.from_regex(r"[a-z][a-z0-9_]{0,3}", fullmatch=True), st.lists(inner, min_size=1)
        ).map(lambda t: f"{t[0]}({', '.join(t[1])})"),
        st.lists(inner).map(lambda items: f"[{', '.join(items)}]"),
        st.tuples(st.lists(inner, min_size=1), inner).map(
            lambda t: f"[{', '.join(t[0])} | {t[1]}]"
        ),
    ),
    max_leaves=12,
)


@settings(max_examples=300, deadline=None)
@given(st.lists(TERM, min_size=1, max_size=4))
def test_generated_nested_facts_read_the_same_both_ways(args: list[str]) -> None:
    fast, general = read_both_ways(f"p({', '.join(args)}).")
    assert fast is not None
    assert fast == general
    assert types_of(fast) == types_of(general)


def types_of(term: object) -> object:
    if isinstance(term, tuple):
        return tuple(types_of(t) for t in term)
    return type(term)


def test_nested_fast_path_facts() -> None:
    text = "g(1, [a, 2.5 | T0], p(q(\"s\"), [])).\ng(2, [[]|[x]], knowrob:'Cup').\n"
    text = text.replace("T0", "[]")
    program = Program.from_text(text, "g.dl")
    assert program.ask("g(N, L, _)") == [{"N": 1, "L": ["a", 2.5]}, {"N": 2, "L": [[], "x"]}]
    assert program.ask("g(1, _, p(q(S), E))") == [{"S": "s", "E": []}]


def test_fast_path_facts_load_in_order_with_their_locations() -> None:
    text = "% facts\nf(1, a).\nf(2, 'B c').   f(3, \"s\").\n/* x */ f(4, knowrob:'Cup').\n"
    program = Program.from_text(text, "facts.dl")
    assert program.ask("f(N, X)") == [
        {"N": 1, "X": "a"},
        {"N": 2, "X": "B c"},
        {"N": 3, "X": "s"},
        {"N": 4, "X": "http://knowrob.org/kb/knowrob.owl#Cup"},
    ]
    assert isinstance(program.ask("f(3, X)")[0]["X"], str)
    assert isinstance(program.ask("f(4, X)")[0]["X"], IRI)
    assert not isinstance(program.ask("f(2, X)")[0]["X"], String)
    predicate = program.db.find("f", 2)
    assert predicate is not None and str(predicate.defined_at) == "facts.dl:2:1"


def test_fast_path_errors_name_their_place() -> None:
    with pytest.raises(RuleError) as info:
        Program.from_text("f(1).\n  member(1, [1]).\n", "facts.dl")
    assert info.value.headline() == (
        "facts.dl:2:3: permission error: cannot redefine built-in predicate member/2"
    )
    with pytest.raises(RuleError) as info:
        Program.from_text("f(a).\nf(b, ex:'Thing').\n", "facts.dl")
    assert str(info.value) == (
        "facts.dl:2:6: syntax error: unknown prefix 'ex'\nf(b, ex:'Thing').\n     ^"
    )


def test_a_declared_prefix_serves_the_fast_path() -> None:
    text = ":- prefix(ex, 'http://example.org/#').\nf(ex:'Thing', ex:plain).\n"
    assert Program.from_text(text).ask("f(X, Y)") == [
        {"X": "http://example.org/#Thing", "Y": "http://example.org/#plain"}
    ]


def test_a_text_ending_in_long_layout_loads() -> None:
    # The tokenizer's layout is possessive: a backtracking one takes exponential time on the
    # failing match at the end of such a text (minutes for 30 trailing spaces).
    text = "f(a).\np :- f(X), X == a.\n" + " " * 5000 + "% the end\n" + "\n" * 5000
    assert Program.from_text(text).ask("p") == [{}]
    assert Program.from_text("f(a).").ask("f(X)  " + " " * 1000) == [{"X": "a"}]
