"""Each error message, with its exact text: where (file:line:col), what, the source line and
a caret under the column. No user mistake ends in a Python traceback: everything is a
RuleError."""

from __future__ import annotations

import pytest

from vrdemo.logic import Program, RuleError
from vrdemo.logic.parser import Parser
from vrdemo.logic.terms import Var
from vrdemo.logic.writer import quote_atom


def load_error(text: str, name: str = "rules/x.dl") -> RuleError:
    with pytest.raises(RuleError) as info:
        Program.from_text(text, name)
    return info.value


def query_error(query: str, text: str = "", name: str = "rules/x.dl") -> RuleError:
    program = Program.from_text(text, name)
    with pytest.raises(RuleError) as info:
        program.ask(query)
    return info.value


# -- syntax errors: FILE:LINE:COL, the line and a caret ------------------------------------
@pytest.mark.parametrize(
    ("text", "rendered"),
    [
        (
            "p(a).\np(X) :- q(X.\n",
            "rules/x.dl:2:12: syntax error: expected ')', found end of clause\n"
            "p(X) :- q(X.\n"
            "           ^",
        ),
        (
            "p(a).\np(b) :- .\n",
            "rules/x.dl:2:9: syntax error: unexpected end of clause\np(b) :- .\n        ^",
        ),
        (
            "p(a). 'unterminated.\n",
            "rules/x.dl:1:7: syntax error: unterminated quoted text\np(a). 'unterminated.\n      ^",
        ),
        (
            'p("abc).\n',
            'rules/x.dl:1:3: syntax error: unterminated quoted text\np("abc).\n  ^',
        ),
        (
            "p(a).\n/* no end\np(b).\n",
            "rules/x.dl:2:1: syntax error: unterminated block comment\n/* no end\n^",
        ),
        (
            "p(X) :- X = foo:bar.\n",
            "rules/x.dl:1:13: syntax error: unknown prefix 'foo'\n"
            "p(X) :- X = foo:bar.\n"
            "            ^",
        ),
        (
            "p :- a + .\n",
            "rules/x.dl:1:10: syntax error: unexpected end of clause\np :- a + .\n         ^",
        ),
        (
            "p(X) :- X = 'a\\qb'.\n",
            "rules/x.dl:1:15: syntax error: unknown escape \\q\n"
            "p(X) :- X = 'a\\qb'.\n"
            "              ^",
        ),
        (
            "p(a) q(b).\n",
            "rules/x.dl:1:6: syntax error: operator expected, found 'q'\np(a) q(b).\n     ^",
        ),
        (
            "X :- true.\n",
            "rules/x.dl:1:1: syntax error: a clause head must be an atom or a compound\n"
            "X :- true.\n"
            "^",
        ),
        (
            ":- foo(bar).\n",
            "rules/x.dl:1:4: syntax error: unknown directive foo/1\n:- foo(bar).\n   ^",
        ),
        (
            ":- table p.\n",
            "rules/x.dl:1:4: syntax error: table: expected Name/Arity\n:- table p.\n   ^",
        ),
        (
            "p(a) :- X = a+.\n",
            "rules/x.dl:1:15: syntax error: put a space between an operator and the end '.'\n"
            "p(a) :- X = a+.\n"
            "              ^",
        ),
        (
            "p(a).\np(X) :- X = \\+a.\n",
            "rules/x.dl:2:13: syntax error: operator priority clash: '\\+' (fy 900) cannot be"
            " the right argument of '=' (at most 699); add parentheses\n"
            "p(X) :- X = \\+a.\n"
            "            ^",
        ),
        (
            "p(X) :- X = a = b.\n",
            "rules/x.dl:1:15: syntax error: operator priority clash: '=' (xfx 700) cannot take"
            " a left argument of priority 700; add parentheses\n"
            "p(X) :- X = a = b.\n"
            "              ^",
        ),
        (
            "p :- a :- b.\n",
            "rules/x.dl:1:8: syntax error: operator priority clash: ':-' (xfx 1200) cannot take"
            " a left argument of priority 1200; add parentheses\n"
            "p :- a :- b.\n"
            "       ^",
        ),
        (
            "p(X) :- X is 2 ** - 1.\n",
            "rules/x.dl:1:19: syntax error: operator priority clash: '-' (fy 200) cannot be"
            " the right argument of '**' (at most 199); add parentheses\n"
            "p(X) :- X is 2 ** - 1.\n"
            "                  ^",
        ),
        (
            "p(X) :- X = - :- a.\n",
            "rules/x.dl:1:15: syntax error: operator priority clash: ':-' (fx 1200) cannot be"
            " the argument of '-' (at most 200); add parentheses\n"
            "p(X) :- X = - :- a.\n"
            "              ^",
        ),
    ],
)
def test_syntax_errors(text: str, rendered: str) -> None:
    error = load_error(text)
    assert str(error) == rendered
    assert error.kind == "syntax error"
    assert (error.file, error.line) == ("rules/x.dl", int(rendered.split(":")[1]))


def test_syntax_error_carries_file_line_and_column() -> None:
    error = load_error("ok(1).\nok(2).\n  bad(( .\n")
    assert (error.file, error.line, error.column) == ("rules/x.dl", 3, 9)
    assert error.message == "unexpected end of clause"


def test_missing_final_period_is_reported_at_the_end() -> None:
    error = load_error("p(a)\n")
    assert error.headline() == "rules/x.dl:1:5: syntax error: operator expected, found end of file"
    # where SWI-Prolog reports it, right after the last token, with the line and a caret
    assert str(load_error("p(a).\np(b)\n\n")) == (
        "rules/x.dl:2:5: syntax error: operator expected, found end of file\np(b)\n    ^"
    )


@pytest.mark.parametrize(
    ("text", "canonical"),
    [
        ("X = (\\+a)", "=(X,\\+(a))"),
        ("\\+a = X", "\\+(=(a,X))"),
        ("X = (a, b)", "=(X,','(a,b))"),
        ("X = a, b", "','(=(X,a),b)"),
        ("X = a :- b", ":-(=(X,a),b)"),
        ("f(X = a :- b)", "f(:-(=(X,a),b))"),
        ("[a :- b|c]", "'[|]'(:-(a,b),c)"),
        ("X = - a ** b", "=(X,-(**(a,b)))"),
        ("X = 1 - - 1", "=(X,-(1,-(1)))"),
        ("\\+ \\+ a", "\\+(\\+(a))"),
    ],
)
def test_operator_priorities_that_are_not_clashes(text: str, canonical: str) -> None:
    node = Parser(text, "<query>", {}).parse_query()
    assert canonical_text(Program().term(node, {})) == canonical


def canonical_text(term: object) -> str:
    """The term in prefix notation, variables by name (as ``write_canonical`` would)."""
    if isinstance(term, Var):
        return term.name
    if isinstance(term, tuple):
        return f"{quote_atom(term[0])}({','.join(canonical_text(a) for a in term[1:])})"
    return quote_atom(term) if isinstance(term, str) else str(term)


def test_syntax_error_in_a_query() -> None:
    error = query_error("p(X", "p(1).")
    assert str(error) == "<query>:1:4: syntax error: expected ')', found end of file\np(X\n   ^"


# -- unknown predicates: named, at the caller's place, before anything runs -----------------
@pytest.mark.parametrize(
    ("text", "rendered"),
    [
        (
            "p(a) :- q(a).\n",
            "rules/x.dl:1:9: existence error: unknown predicate q/1\np(a) :- q(a).\n        ^",
        ),
        (
            "p(a) :-\n    true,\n    \\+ r(a).\n",
            "rules/x.dl:3:8: existence error: unknown predicate r/1\n    \\+ r(a).\n       ^",
        ),
        (
            "p(a) :- findall(X, s(X, _), L), length(L, _).\n",
            "rules/x.dl:1:20: existence error: unknown predicate s/2\n"
            "p(a) :- findall(X, s(X, _), L), length(L, _).\n"
            "                   ^",
        ),
        (
            "p(a) :- ( t -> true ; true ).\n",
            "rules/x.dl:1:11: existence error: unknown predicate t/0\n"
            "p(a) :- ( t -> true ; true ).\n"
            "          ^",
        ),
    ],
)
def test_unknown_predicate_names_itself_and_its_caller(text: str, rendered: str) -> None:
    assert str(query_error("p(X)", text)) == rendered


def test_unknown_predicate_is_reported_even_if_the_call_would_not_be_reached() -> None:
    # Deliberate difference from SWI-Prolog, which only fails at run time on the call.
    text = "p(1).\np(2) :- typo(2).\n"
    error = query_error("p(1)", text)
    assert error.headline() == "rules/x.dl:2:9: existence error: unknown predicate typo/1"


def test_an_unknown_predicate_found_before_the_query_runs_has_its_iso_term() -> None:
    with pytest.raises(RuleError) as info:
        Program.from_text("p :- foo.").ask("p")
    assert info.value.formal == ("existence_error", "procedure", ("/", "foo", 0))


def test_unknown_predicate_in_the_query() -> None:
    error = query_error("p(X), zz(X)", "p(1).")
    assert str(error) == (
        "<query>:1:7: existence error: unknown predicate zz/1\np(X), zz(X)\n      ^"
    )


def test_wrong_arity_is_an_unknown_predicate() -> None:
    error = query_error("p(X, Y)", "p(1).")
    assert error.headline() == "<query>:1:1: existence error: unknown predicate p/2"


def test_unknown_predicate_called_at_run_time() -> None:
    error = query_error("p(nope)", "p(G) :- call(G).\n")
    assert error.headline() == "rules/x.dl:1:9: existence error: unknown predicate nope/0"


# -- instantiation, type, evaluation and domain errors, at the goal that raised them ----------
@pytest.mark.parametrize(
    ("text", "query", "headline"),
    [
        (
            "p(X) :- Y is X + 1, Y > 0.\n",
            "p(_)",
            "rules/x.dl:1:11: instantiation error: an arithmetic operand must be bound",
        ),
        (
            "p(X) :- Y is X + 1, Y > 0.\n",
            "p(a)",
            "rules/x.dl:1:11: type error: a/0 is not an arithmetic function",
        ),
        (
            "p(X) :- X < 1.\n",
            "p(foo)",
            "rules/x.dl:1:11: type error: foo/0 is not an arithmetic function",
        ),
        (
            "p(X) :- Y is X / 0, Y > 0.\n",
            "p(1)",
            "rules/x.dl:1:11: evaluation error: division by zero",
        ),
        (
            "p(G) :- call(G).\n",
            "p(_)",
            "rules/x.dl:1:9: instantiation error: a goal to call must be bound",
        ),
        (
            "p(G) :- call(G).\n",
            "p(1)",
            "rules/x.dl:1:9: type error: a goal must be callable, found 1",
        ),
        (
            "p(I) :- nth0(I, [a], _).\n",
            "p(a)",
            "rules/x.dl:1:9: type error: expected integer, found a",
        ),
        (
            "v(a).\np(S) :-\n    aggregate_all(sum(X), v(X), S).\n",
            "p(_)",
            "rules/x.dl:3:5: type error: a/0 is not an arithmetic function",
        ),
    ],
)
def test_run_time_errors_in_rules(text: str, query: str, headline: str) -> None:
    assert query_error(query, text).headline() == headline


@pytest.mark.parametrize(
    ("query", "headline"),
    [
        ("X is Y + 1", "instantiation error: an arithmetic operand must be bound"),
        ("X is foo + 1", "type error: foo/0 is not an arithmetic function"),
        ("X is f(1)", "type error: f/1 is not an arithmetic function"),
        ('X is "abc" + 1', 'type error: expected a number, found "abc"'),
        ("X is 2.5 mod 2", "type error: mod: expected an integer, found 2.5"),
        ("X is 1 / 0", "evaluation error: division by zero"),
        ("X is 5 mod 0", "evaluation error: division by zero"),
        ("X = rdf:type, Y is X + 1", "type error: expected a number, found rdf:type"),
        ("length(L, -1)", "domain error: length/2: the length must not be negative"),
        ("length(L, a)", "type error: length/2: expected an integer, found a"),
        ("length(L, f(x))", "type error: length/2: expected an integer, found f(x)"),
        ("between(X, 3, Y)", "instantiation error: between/3: the lower bound must be bound"),
        ("between(1, X, Y)", "instantiation error: between/3: the upper bound must be bound"),
        ("between(a, 3, Y)", "type error: between/3: expected an integer, found a"),
        ("msort(X, Y)", "instantiation error: msort/2: the list must be bound"),
        ("msort([a|T], Y)", "instantiation error: msort/2: the list must be bound"),
        ("msort(f(x), Y)", "type error: msort/2: expected a list, found f(x)"),
        ("aggregate_all(foo, true, Y)", "domain error: aggregate_all/3: unknown specification foo"),
        (
            "aggregate_all(X, true, Y)",
            "instantiation error: aggregate_all/3: the specification must be bound",
        ),
        ("atom_length(X, Y)", "instantiation error: atom_length/2: the text must be bound"),
        (
            "X = 1, call((true, X))",
            "type error: a goal must be callable, found 1 in (true,1)",
        ),
        (  # a place-marked goal inside \+ crashed the message (the long fuzz run found it)
            "call((\\+ a = a, 0))",
            "type error: a goal must be callable, found 0 in (\\+a=a,0)",
        ),
    ],
)
def test_run_time_errors_in_queries(query: str, headline: str) -> None:
    error = query_error(query)
    column = error.column
    assert error.headline() == f"<query>:1:{column}: {headline}"
    assert str(error).splitlines()[1:] == [query, " " * (column - 1) + "^"]  # type: ignore[operator]


def test_error_columns_point_at_the_goal_of_a_rule_body() -> None:
    text = "p(Y) :- true,\n    Y > 0, X is foo + 1,\n    X > 0.\n"
    error = query_error("p(1)", text)
    assert (error.line, error.column) == (2, 14)
    assert query_error("length(L, a)").column == 1


# A goal inside a control construct is reported at its own place, not at the construct's
# operator: each case gives the clause and the caret line under it.
@pytest.mark.parametrize(
    ("clause", "caret", "what"),
    [
        (
            "p :- ( true -> X is foo + 1 ; true ).",
            "                 ^",
            "type error: foo/0 is not an arithmetic function",
        ),
        (
            "p :- ( fail -> true ; X is foo + 1 ).",
            "                        ^",
            "type error: foo/0 is not an arithmetic function",
        ),
        (
            "p :- ( X is foo -> true ; true ).",
            "         ^",
            "type error: foo/0 is not an arithmetic function",
        ),
        (
            "p :- ( fail ; true, atom_length(X, N) ).",
            "                    ^",
            "instantiation error: atom_length/2: the text must be bound",
        ),
        (
            "p :- \\+ X is foo.",
            "          ^",
            "type error: foo/0 is not an arithmetic function",
        ),
        (
            "p :- \\+ ( true, \\+ length(L, a) ).",
            "                   ^",
            "type error: length/2: expected an integer, found a",
        ),
        (
            "p :- findall(X, (member(X, [1]), Y is X + z), L).",
            "                                   ^",
            "type error: z/0 is not an arithmetic function",
        ),
        (
            "p :- aggregate_all(count, ( true ; between(a, 2, _) ), N).",
            "                                   ^",
            "type error: between/3: expected an integer, found a",
        ),
        (
            "p :- forall(member(X, [1]), Y is X + z).",
            "                              ^",
            "type error: z/0 is not an arithmetic function",
        ),
        (
            "p :- call(( true, X is foo )).",
            "                    ^",
            "type error: foo/0 is not an arithmetic function",
        ),
        (
            "p :- G = 1, ( fail ; G ).",
            "                     ^",
            "type error: a goal must be callable, found 1",
        ),
        (
            "p :- ( fail ; G ).",
            "              ^",
            "instantiation error: a goal to call must be bound",
        ),
        (
            "p :- G = nope, ( fail ; G ).",
            "                        ^",
            "existence error: unknown predicate nope/0",
        ),
    ],
)
def test_errors_inside_control_constructs_point_at_the_goal(
    clause: str, caret: str, what: str
) -> None:
    error = query_error("p", clause + "\n")
    assert str(error) == f"rules/x.dl:1:{len(caret)}: {what}\n{clause}\n{caret}"


def test_errors_inside_control_constructs_of_a_query_point_at_the_goal() -> None:
    query = "( fail ; X is foo ), true"
    assert str(query_error(query)) == (
        f"<query>:1:12: type error: foo/0 is not an arithmetic function\n{query}\n" + " " * 11 + "^"
    )
    assert query_error("true, length(L, a)").column == 7  # the goal, not the ','


def test_a_goal_inside_a_construct_on_another_line() -> None:
    text = "p(X) :-\n    (   X > 0\n    ->  Y is X + foo\n    ;   Y = 0\n    ).\n"
    assert query_error("p(1)", text).headline() == (
        "rules/x.dl:3:11: type error: foo/0 is not an arithmetic function"
    )


# -- permission errors -----------------------------------------------------------------------
def test_redefining_a_built_in_is_an_error() -> None:
    assert str(load_error("append(a, b, c).\n")) == (
        "rules/x.dl:1:1: permission error: cannot redefine built-in predicate append/3\n"
        "append(a, b, c).\n"
        "^"
    )
    assert load_error("p(a).\nX is Y :- true.\n").headline() == (
        "rules/x.dl:2:3: permission error: cannot redefine built-in predicate is/2"
    )


def test_tabling_a_built_in_is_an_error() -> None:
    assert load_error(":- table member/2.\n").headline() == (
        "rules/x.dl:1:4: permission error: cannot table built-in predicate member/2"
    )


def test_adding_facts_to_a_built_in_is_an_error() -> None:
    program = Program.from_text("")
    with pytest.raises(RuleError) as info:
        program.add_fact("member", 1, 2)
    assert str(info.value) == "permission error: cannot add facts to built-in member/2"


def test_reading_a_missing_file() -> None:
    with pytest.raises(RuleError) as info:
        Program.from_file("/nonexistent/rules.dl")
    assert str(info.value) == "error: cannot read /nonexistent/rules.dl: No such file or directory"


def test_errors_are_rule_errors_not_python_exceptions() -> None:
    program = Program.from_text("deep(X) :- deep(f(X)).\n")
    for query in ["X is 1 +", "X = f(", "'unclosed", "p(X) :- q", "X is 10.0 ** 400"]:
        with pytest.raises(RuleError):
            program.ask(query)


# -- the reader, as SWI-Prolog reads (issue 13) ---------------------------------------------
@pytest.mark.parametrize(
    ("query", "value"),
    [
        ("X = '\\x41\\'", "A"),  # ISO's hexadecimal escape, closed by a backslash
        ("X = '\\141\\'", "a"),  # octal
        ("X = 'a\\x41b'", "a\u041b"),  # the closing backslash is optional
        ('X = "\\x41\\"', "A"),
        ("X = 0'\\\n", 10),  # 0' then a backslash and a newline: the newline's code
        ("X = " + "7" * 5000 + ", Y is X mod 10", None),  # past Python's 4,300-digit guard
    ],
)
def test_escapes_and_literals(query: str, value: object) -> None:
    (answer,) = Program.from_text("").ask(query)
    if value is not None:
        assert answer["X"] == value
    else:
        assert answer["Y"] == 7


def test_univ_parses() -> None:
    assert Program.from_text("").ask("f(a) =.. L") == [{"L": ["f", "a"]}]


@pytest.mark.parametrize(
    ("text", "headline"),
    [
        ("p('\\x110000\\').", "1:4: syntax error: \\x110000\\ is not the code of a character"),
        ("p('\\xD800\\').", "1:4: syntax error: \\xD800\\ is not the code of a character"),
        ("?- .", "1:1: syntax error: a query needs a goal after '?-'"),
        (":- .", "1:1: syntax error: a directive needs a goal after ':-'"),
        (":- table foo/(-1).", "1:4: syntax error: table: the arity must be 0 or more, not -1"),
        (
            "p(" + "1" * 100_001 + ").",
            "1:3: syntax error: an integer of 100001 digits, more than 100000",
        ),
        ("p(0'ab).", "1:6: syntax error: expected ')', found 'b'"),
    ],
)
def test_reader_errors(text: str, headline: str) -> None:
    assert load_error(text, "x.dl").headline() == "x.dl:" + headline


def test_a_file_that_is_not_utf8_is_a_located_error(tmp_path: pytest.TempPathFactory) -> None:
    from pathlib import Path

    folder = Path(str(tmp_path))
    (folder / "latin1.dl").write_bytes(b"p(a).\np('caf\xe9').\n")
    (folder / "main.dl").write_text(":- include('latin1.dl').\n")
    (folder / "bom.dl").write_bytes(b"\xff\xfe")
    for name, where in (
        ("latin1.dl", "latin1.dl:2:7"),
        ("main.dl", "latin1.dl:2:7"),
        ("bom.dl", "bom.dl:1:1"),
    ):
        with pytest.raises(RuleError) as info:
            Program.from_file(folder / name)
        assert info.value.headline().endswith(
            f"{where}: syntax error: the file is not UTF-8 text"
            f" (byte 0x{'e9' if 'latin' in where else 'ff'})"
        )
