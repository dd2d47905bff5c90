"""The constructs of the rule language (docs/rules.md): what a program can say and what it means."""

from __future__ import annotations

from pathlib import Path

import pytest
from answers import shown

from vrdemo.logic import IRI, Compound, Program, RuleError
from vrdemo.logic.terms import String, iris_of

RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"


def ask(text: str, query: str) -> list[dict[str, object]]:
    """The answers, compound values as their text."""
    return [shown(answer) for answer in Program.from_text(text).ask(query)]


def values(text: str, query: str, var: str = "X") -> list[object]:
    return [answer[var] for answer in ask(text, query)]


# -- clauses ------------------------------------------------------------------------------
def test_facts_answer_in_order() -> None:
    assert values("p(b). p(a). p(c). p(a).", "p(X)") == ["b", "a", "c", "a"]


def test_facts_with_several_arguments_and_bound_arguments() -> None:
    text = "e(1, a). e(2, b). e(1, c)."
    assert ask(text, "e(1, Y)") == [{"Y": "a"}, {"Y": "c"}]
    assert ask(text, "e(X, b)") == [{"X": 2}]
    assert ask(text, "e(3, Y)") == []


def test_rules_chain_and_share_variables() -> None:
    text = """
    parent(tom, bob). parent(bob, ann). parent(bob, pat).
    grandparent(X, Z) :- parent(X, Y), parent(Y, Z).
    sibling(X, Y) :- parent(P, X), parent(P, Y), X \\== Y.
    """
    assert ask(text, "grandparent(tom, Z)") == [{"Z": "ann"}, {"Z": "pat"}]
    assert ask(text, "sibling(ann, S)") == [{"S": "pat"}]


def test_zero_arity_predicates() -> None:
    text = "raining. wet :- raining. dry :- \\+ raining."
    assert ask(text, "wet") == [{}]
    assert ask(text, "dry") == []


def test_clauses_of_a_predicate_are_tried_in_order_facts_and_rules_mixed() -> None:
    text = "p(1). p(X) :- q(X). p(3). q(2). q(4)."
    assert values(text, "p(X)") == [1, 2, 4, 3]


def test_first_argument_index_keeps_clause_order_with_variable_heads() -> None:
    text = "p(a, 1). p(X, 2) :- X = a. p(b, 3). p(a, 4). p(_, 5)."
    assert values(text, "p(a, X)") == [1, 2, 4, 5]
    assert values(text, "p(b, X)") == [3, 5]
    assert values(text, "p(c, X)") == [5]


def test_repeated_head_variables_unify() -> None:
    text = "same(X, X). pair(f(X, Y), X, Y)."
    assert ask(text, "same(a, a)") == [{}]
    assert ask(text, "same(a, b)") == []
    assert ask(text, "same(f(Y), f(1))") == [{"Y": 1}]
    assert ask(text, "pair(P, 1, 2)") == [{"P": "f(1,2)"}]


def test_anonymous_variables_are_distinct_and_hidden() -> None:
    text = "p(1, 2). p(3, 3)."
    assert ask(text, "p(_, _)") == [{}, {}]
    assert ask(text, "p(X, _Y)") == [{"X": 1}, {"X": 3}]


# -- control ------------------------------------------------------------------------------
def test_conjunction_disjunction_and_their_order() -> None:
    text = "a(1). a(2). b(2). b(3)."
    assert values(text, "a(X), b(X)") == [2]
    assert values(text, "a(X) ; b(X)") == [1, 2, 2, 3]
    assert values(text, "(a(X) ; X = 9), X > 1") == [2, 9]


def test_if_then_else_commits_to_the_first_solution_of_the_condition() -> None:
    text = "a(1). a(2)."
    assert values(text, "( a(X) -> true ; X = none )") == [1]
    assert values(text, "( a(3) -> X = yes ; X = no )") == ["no"]
    assert values(text, "( a(X), X > 1 -> Y = X ; Y = 0 )", "Y") == [2]
    assert values(text, "( a(3) -> X = yes )") == []
    assert ask(text, "( fail -> true ; true )") == [{}]


def test_nested_if_then_else_chains() -> None:
    text = """
    size(N, S) :- ( N < 10 -> S = small ; N < 100 -> S = medium ; S = large ).
    """
    assert [values(text, f"size({n}, X)") for n in (5, 50, 500)] == [
        ["small"],
        ["medium"],
        ["large"],
    ]


def test_negation_as_failure() -> None:
    text = "bird(a). bird(b). penguin(b). flies(X) :- bird(X), \\+ penguin(X)."
    assert values(text, "flies(X)") == ["a"]
    assert ask(text, "\\+ flies(b)") == [{}]
    assert ask(text, "\\+ \\+ X = 1") == [{"X": None}]  # double negation binds nothing
    assert values(text, "not(penguin(a)), X = z") == ["z"]


def test_call_with_a_goal_built_at_run_time() -> None:
    text = "p(1). p(2). run(G) :- call(G)."
    assert values(text, "G = p(X), call(G)") == [1, 2]
    assert values(text, "run((p(X), X > 1))") == [2]


def test_true_and_fail() -> None:
    assert ask("", "true") == [{}]
    assert ask("", "fail") == []
    assert ask("", "false") == []
    assert ask("", "true, true") == [{}]


# -- terms --------------------------------------------------------------------------------
def test_lists_and_their_syntax() -> None:
    text = "l([1, 2, 3]). h([H|T], H, T). e([])."
    assert values(text, "l(X)") == [[1, 2, 3]]
    assert ask(text, "l(L), h(L, H, T)") == [{"L": [1, 2, 3], "H": 1, "T": [2, 3]}]
    assert values(text, "e(X)") == [[]]
    assert values(text, "X = [a|[b|[c|[]]]]") == [["a", "b", "c"]]
    (partial,) = values(text, "X = [a, b|T]")
    assert partial == "[a,b|T]"  # not a proper list: its text, the tail named as the query names it
    (compound,) = Program.from_text(text).ask("X = [a|T]")
    assert compound["X"].name == "[|]"  # a partial list is a compound value
    assert values(text, "X = [[1], [], [a, [b]]]") == [[[1], [], ["a", ["b"]]]]


def test_strings_and_atoms_are_different() -> None:
    text = 'name("ann"). name(ann).'
    assert ask(text, 'name("ann")') == [{}]
    assert ask(text, "name(ann)") == [{}]
    assert len(ask(text, "name(X)")) == 2
    assert ask(text, 'X = "ann", X == ann') == []
    assert ask(text, 'string("ann"), atom(ann)') == [{}]


def test_numbers_integers_floats_and_their_notations() -> None:
    text = "n(42). n(-7). n(3.25). n(1.5e3). n(2.0E-2). n(0'a). n(0x1F). n(0o17). n(0b101)."
    assert values(text, "n(X)") == [42, -7, 3.25, 1500.0, 0.02, 97, 31, 15, 5]
    assert [type(v) for v in values(text, "n(X)")][:3] == [int, int, float]
    assert values("", "X is 2 ** 100") == [2**100]  # unbounded integers
    assert ask("n(1).", "n(1.0)") == []  # 1 and 1.0 do not unify


def test_quoted_atoms_with_escapes() -> None:
    text = "q('Hello World'). q('it''s'). q('a\\nb'). q('tab\\t'). q('\\\\'). q('')."
    assert values(text, "q(X)") == ["Hello World", "it's", "a\nb", "tab\t", "\\", ""]
    assert ask("p('abc').", "p(abc)") == [{}]  # a quoted atom is the same atom


def test_compound_terms_as_data() -> None:
    text = "shape(circle(1.5)). shape(rect(2, 3)). shape(point)."
    assert values(text, "shape(X)") == ["circle(1.5)", "rect(2,3)", "point"]
    assert values(text, "shape(rect(W, _)), X is W * 2") == [4]
    assert values("", "X = f(a - b, 'Q', [1])") == ["f(a-b,'Q',[1])"]


def test_operators_build_terms_with_standard_priorities() -> None:
    assert values("", "X = 1 + 2 * 3") == ["1+2*3"]
    assert values("", "X = (1 + 2) * 3") == ["(1+2)*3"]
    assert values("", "X = a - b - c") == ["a-b-c"]
    assert values("", "X = a - (b - c)") == ["a-(b-c)"]
    assert values("", "X = -1") == [-1]
    assert values("", "X = - 1") == ["- 1"]  # with a space: the operator, as in SWI-Prolog
    assert values("", "X = -(1)") == ["- 1"]
    assert values("", "X = 2 ^ 3 ^ 4") == ["2^3^4"]


# -- IRIs and prefixes --------------------------------------------------------------------
def test_iris_with_built_in_prefixes() -> None:
    text = "t(rdf:type). t(knowrob:'Pancake'). t(knowrob:spatula)."
    answers = values(text, "t(X)")
    assert answers == [RDF + "type", KNOWROB + "Pancake", KNOWROB + "spatula"]
    assert all(type(a) is IRI for a in answers)
    assert [str(a) for a in answers] == ["rdf:type", "knowrob:Pancake", "knowrob:spatula"]


@pytest.mark.parametrize("prefix", ["rdf", "rdfs", "owl", "xsd", "knowrob", "knowrob_sim"])
def test_every_built_in_prefix_is_known(prefix: str) -> None:
    assert len(values(f"t({prefix}:'X').", "t(X)")) == 1


def test_declared_prefix() -> None:
    text = ":- prefix(ex, 'http://example.org/kitchen#').\nthing(ex:'Bowl'). thing(ex:pan)."
    answers = values(text, "thing(X)")
    assert answers == ["http://example.org/kitchen#Bowl", "http://example.org/kitchen#pan"]
    assert ask(text, "thing(ex:'Bowl')") == [{}]  # the prefix is known in queries too
    # The program's own: its printers use it, and no other program sees it.
    program = Program.from_text(text)
    assert [a.curie(program.namespaces) for a in answers] == ["ex:Bowl", "ex:pan"]
    assert [str(a) for a in answers] == [
        "http://example.org/kitchen#Bowl",
        "http://example.org/kitchen#pan",
    ]
    other = Program.from_text(":- prefix(ex, 'http://example.org/other#').\nt(ex:a).")
    assert other.ask("t(X)")[0]["X"].curie(other.namespaces) == "ex:a"
    assert answers[0].curie(other.namespaces) is None


def test_an_iri_is_the_atom_of_its_full_text() -> None:
    # As in SWI-Prolog's semweb libraries: knowrob:'Spatula' is the atom of the full IRI.
    text = "t(rdf:type)."
    assert ask(text, f"t('{RDF}type')") == [{}]
    assert ask(text, "t(X), atom(X)") == [{"X": RDF + "type"}]
    assert ask(text, "t(type)") == []


def test_an_iri_made_from_an_iri_keeps_its_full_text() -> None:
    # str() of an IRI is its CURIE, which str's constructor used to take.
    spatula = values("t(knowrob:'Spatula').", "t(X)")[0]
    for made in (IRI(spatula), IRI(String(KNOWROB + "Spatula")), *iris_of([KNOWROB + "Spatula"])):
        assert type(made) is IRI and made.full == KNOWROB + "Spatula" and made == spatula
        assert str(made) == "knowrob:Spatula"


def test_unnamed_variables_are_written_in_order_and_apart() -> None:
    from vrdemo.logic.terms import Var
    from vrdemo.logic.writer import format_term

    # Named _G<id mod 100000> before: two variables could print as one.
    x, y = Var(), Var()
    assert format_term(("f", x, y, x)) == "f(_G1,_G2,_G1)"
    answer = Program.from_text("").ask("C = f(X, Y, X), copy_term(C, D)")[0]
    c, d = answer["C"], answer["D"]
    assert c.args[0] is c.args[2] and c.args[0] is not c.args[1]
    assert c == Compound("f", (None, None, None))  # any unbound variable equals any other
    assert (str(c), str(d)) == ("f(X,Y,X)", "f(_G1,_G2,_G1)")


def test_only_a_natural_number_or_a_variable_name_writes_var_terms_as_variables() -> None:
    from vrdemo.logic.writer import format_term

    assert format_term(("f", ("$VAR", 0), ("$VAR", 27), ("$VAR", "Foo"))) == "f(A,B1,Foo)"
    assert format_term(("f", ("$VAR", -1), ("$VAR", "x"))) == "f('$VAR'(-1),'$VAR'(x))"


def test_iris_written_plain_and_quoted_are_equal() -> None:
    assert ask("t(knowrob:'spatula').", "t(knowrob:spatula)") == [{}]


def test_prefix_used_before_its_declaration_is_an_error() -> None:
    with pytest.raises(RuleError) as info:
        Program.from_text("t(ex:a).\n:- prefix(ex, 'http://e.org/#').\n", "p.dl")
    assert info.value.headline() == "p.dl:1:3: syntax error: unknown prefix 'ex'"


# -- comments -----------------------------------------------------------------------------
def test_line_and_block_comments() -> None:
    text = """
    % a line comment
    p(1). % after a clause
    /* a block
       comment over lines */ p(2).
    p(/* inside a term */ 3).
    p('% not a comment').
    """
    assert values(text, "p(X)") == [1, 2, 3, "% not a comment"]


# -- directives and queries ---------------------------------------------------------------
def test_table_directive_forms() -> None:
    text = """
    :- table a/1, b/2.
    :- table c/0.
    a(1). b(1, 2). c.
    """
    program = Program.from_text(text)
    assert program.ask("a(X), b(X, Y), c") == [{"X": 1, "Y": 2}]


def test_include_loads_a_file_relative_to_the_including_file(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "facts.dl").write_text("edge(a, b).\nedge(b, c).\n")
    (tmp_path / "main.dl").write_text(
        ":- include('sub/facts.dl').\npath(X, Y) :- edge(X, Y).\n?- path(a, Y).\n"
    )
    program = Program.from_file(tmp_path / "main.dl")
    assert program.ask("path(X, Y)") == [{"X": "a", "Y": "b"}, {"X": "b", "Y": "c"}]


def test_a_file_consulted_is_not_included_again(tmp_path: Path) -> None:
    (tmp_path / "common.dl").write_text("base(1).\n")
    (tmp_path / "task.dl").write_text(":- include('common.dl').\ntwice(X) :- base(X).\n")
    program = Program()
    program.consult(tmp_path / "common.dl")
    program.consult(tmp_path / "task.dl")
    assert program.ask("twice(X)") == [{"X": 1}]


def test_include_of_a_missing_file_names_it(tmp_path: Path) -> None:
    (tmp_path / "main.dl").write_text("p(1).\n:- include('gone.dl').\n")
    with pytest.raises(RuleError) as info:
        Program.from_file(tmp_path / "main.dl")
    assert info.value.headline() == (
        f"{tmp_path / 'main.dl'}:2:4: error: include/1: cannot read gone.dl: "
        "No such file or directory"
    )


def test_include_of_itself_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "loop.dl").write_text(":- include('loop.dl').\n")
    with pytest.raises(RuleError) as info:
        Program.from_file(tmp_path / "loop.dl")
    assert info.value.message == "include/1: loop.dl includes itself"


def test_queries_of_a_file_are_kept_in_order_and_run() -> None:
    text = "p(1). p(2).\n?- p(X).\n?- p(X), X > 1.\n"
    program = Program.from_text(text, "q.dl")
    assert [q.text for q in program.queries] == ["p(X)", "p(X), X > 1"]
    assert [(q.location.line, q.location.column) for q in program.queries] == [(2, 1), (3, 1)]
    results = [program.run_goal(q.goal, q.location) for q in program.queries]
    assert results == [[{"X": 1}, {"X": 2}], [{"X": 2}]]


def test_ask_takes_any_query_text() -> None:
    program = Program.from_text("p(1). p(2).")
    assert program.ask("p(X), Y is X * 10.") == [{"X": 1, "Y": 10}, {"X": 2, "Y": 20}]
    assert program.ask("  p(2)  ") == [{}]


def test_solve_is_lazy() -> None:
    program = Program.from_text("nat(0). nat(N) :- nat(M), N is M + 1.")
    answers = program.solve("nat(X)")
    assert [next(answers)["X"] for _ in range(5)] == [0, 1, 2, 3, 4]


def test_add_facts_from_python() -> None:
    program = Program.from_text("big(X) :- size(X, S), S > 10.")
    program.add_facts("size", [("a", 5), ("b", 20), ("c", 11.5)])
    program.add_fact("size", "d", 100)
    assert values_of(program, "big(X)") == ["b", "c", "d"]


def values_of(program: Program, query: str, var: str = "X") -> list[object]:
    return [answer[var] for answer in program.ask(query)]


# -- @true / @false -------------------------------------------------------------------------
def test_flip_compared_with_at_true() -> None:
    text = """
    check_flip(e1, @true). check_flip(e2, @false). check_flip(e3, true).
    flipped(E) :- check_flip(E, Flip), Flip == @true.
    not_flipped(E) :- check_flip(E, Flip), Flip == @false.
    """
    assert values(text, "flipped(E)", "E") == ["e1"]
    assert values(text, "not_flipped(E)", "E") == ["e2"]
    assert values(text, "check_flip(E, F), F == true", "E") == ["e3"]
    assert values(text, "check_flip(E, F)", "F") == [True, False, "true"]
    assert ask(text, "@true \\== true") == [{}]
