"""The set-at-a-time evaluator over the store's tables by position (TripleStore.positions,
subject_table, members_table; RdfHas.index gives them as DenseIndex): the same answers as the
top-down engine, whatever the type of the key, and a subject's position found once for all
the predicates a join probes it in."""

from __future__ import annotations

import linecache
import math
import re
from pathlib import Path

import pytest
from top_down import top_down

from vrdemo.kb import KnowledgeBase
from vrdemo.logic.relation import DenseIndex
from vrdemo.logic.terms import IRI

GRAPH = """\
@prefix : <http://x.org/#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
:ep1 :sub :e1 , :e2 , :e3 .
:ep2 :sub :e4 , "http://x.org/#e5" , 7 .
:e1 a :Grasp ; :start 1 ; :end 4 ; :on :bottle .
:e2 a :Touch ; :start 2 ; :end 3 ; :on :maker , :bottle .
:e3 a :Grasp ; :start 5 ; :end 9 .
:e4 a :Grasp ; :start 1 ; :end 2 ; :on :spatula .
:bottle a :Bottle . :maker a :Maker .
:e1 knowrob:startTime 1.0 ; knowrob:endTime 4.0 . :e2 knowrob:startTime 2.0 ; knowrob:endTime 3.0 .
:e3 knowrob:startTime 5.0 ; knowrob:endTime 9.0 . :e4 knowrob:startTime 1.0 .
"""

RULES = """\
:- prefix(x, 'http://x.org/#').
grasped(Ep, Ev, Obj, S, E) :-
    rdf_has(Ep, x:sub, Ev), rdf_has(Ev, rdf:type, x:'Grasp'),
    rdf_has(Ev, x:start, S), rdf_has(Ev, x:end, E), rdf_has(Ev, x:on, Obj).
touching(Ep, Ev, N) :-
    rdf_has(Ep, x:sub, Ev), rdf_has(Ev, rdf:type, x:'Touch'),
    aggregate_all(count, rdf_has(Ev, x:on, _), N).
plain(Ep, Ev) :- rdf_has(Ep, x:sub, Ev), \\+ rdf_has(Ev, rdf:type, _).
key_of(iri, x:ep1).
key_of(atom, 'http://x.org/#ep1').
key_of(string, "http://x.org/#ep1").
key_of(number, 1).
key_of(compound, f(x:ep1)).
by_key(K, Ev) :- key_of(K, Ep), rdf_has(Ep, x:sub, Ev).
member_by_key(K) :- key_of(K, Ev0), rdf_has(x:ep1, x:sub, Ev0).
typed_by_key(K) :- key_of(K, Ep), rdf_has(Ep, x:sub, Ev), rdf_has(Ev, rdf:type, x:'Grasp').
inside(A, B) :- rdf_has(x:ep1, x:sub, A), rdf_has(x:ep1, x:sub, B), comp_duringI(A, B).
event_key(iri, x:e1).
event_key(atom, 'http://x.org/#e1').
event_key(string, "http://x.org/#e1").
after_by_key(K, B) :- event_key(K, A), rdf_has(_, x:sub, B), comp_beforeI(A, B).
grasp_after_plain(Ep, Ev, S) :-
    key_of(iri, Ep), rdf_has(Ep, x:sub, Ev), \\+ plain(Ep, Ev),
    rdf_has(Ev, rdf:type, x:'Grasp'), rdf_has(Ev, x:start, S), comp_duringI(Ev, [0.0, 10.0]).
"""

QUERIES = [
    "grasped(Ep, Ev, Obj, S, E)",
    "touching(Ep, Ev, N)",
    "plain(Ep, Ev)",
    "by_key(K, Ev)",
    "member_by_key(K)",
    "typed_by_key(K)",
    "findall(Ev-S, (rdf_has(x:ep1, x:sub, Ev), rdf_has(Ev, x:start, S)), L)",
    "inside(A, B)",
    "rdf_has(x:ep2, x:sub, A), rdf_has(_, x:sub, B), comp_overlapsI(A, B)",
    "aggregate_all(count, rdf_has(Ev, x:on, _), N)",
    "after_by_key(K, B)",
    "rdf_has(x:ep1, x:sub, A), comp_beforeI(A, [10.0, 11.0])",
    "rdf_has(x:ep1, x:sub, A), comp_duringI([2.5, 2.6], A)",
    "grasp_after_plain(Ep, Ev, S)",
    "rdf_has(x:ep2, x:sub, V), rdf_has(V, rdf:type, T)",
]


@pytest.fixture(scope="module")
def kb(tmp_path_factory: pytest.TempPathFactory) -> KnowledgeBase:
    path = tmp_path_factory.mktemp("tables") / "graph.ttl"
    path.write_text(GRAPH)
    kb = KnowledgeBase()
    kb.load_experiments(path)
    kb.program.consult_text(RULES, "tables.dl")
    return kb


@pytest.mark.parametrize("query", QUERIES)
def test_tables_by_position_answer_as_the_top_down_engine(kb: KnowledgeBase, query: str) -> None:
    assert "set-at-a-time" in kb.program.explain(query).splitlines()[0]
    assert kb.program.ask(query) == top_down(kb.program, query)


def test_a_key_of_another_type_than_a_name_has_no_triples(kb: KnowledgeBase) -> None:
    """An atom spelling an IRI is that IRI (as everywhere in the engine); a string with its
    text, a number or a compound is no subject."""
    assert {a["K"] for a in kb.program.ask("by_key(K, _)")} == {"iri", "atom"}
    assert {a["K"] for a in kb.program.ask("member_by_key(K)")} == set()
    assert {a["K"] for a in kb.program.ask("typed_by_key(K)")} == {"iri", "atom"}


def test_counts_and_intervals_by_position(kb: KnowledgeBase) -> None:
    """The count table of a predicate and the intervals' table are read at the positions of
    the answers' tables: each subject's number of triples, each event's interval."""
    store = kb.store
    positions = store.positions()
    for p in store.predicates():
        counts = store.count_table(p)
        assert len(counts) == len(positions) + 1 and counts[-1] == 0
        assert {t: counts[at] for t, at in positions.items() if counts[at]} == {
            s: len(store.objects(s, p)) for s, _, _ in store.match(None, p, None)
        }
    index = store.interval_index()
    assert index.positions is positions and math.isnan(index.starts[-1] + index.ends[-1])
    by_position = {t: (index.starts[at], index.ends[at]) for t, at in positions.items()}
    assert {t: span for t, span in by_position.items() if not math.isnan(span[0])} == (
        store.intervals()
    )
    assert all(math.isnan(start) == math.isnan(end) for start, end in by_position.values())
    assert store.intervals()[IRI("http://x.org/#e3")] == (5.0, 9.0)
    assert IRI("http://x.org/#e4") not in store.intervals()  # no end
    e3 = IRI("http://x.org/#e3")
    assert kb.program.ask("after_by_key(K, B)") == [{"K": "iri", "B": e3}, {"K": "atom", "B": e3}]


def test_a_subject_s_position_is_found_once_for_every_table(kb: KnowledgeBase) -> None:
    """Ev is probed in four predicates (its type, start, end, object): one dict probe for
    its position, then four reads of tables at it."""
    kb.program.ask("grasped(Ep, Ev, Obj, S, E)")
    sources = [
        "".join(lines)
        for name, (_, _, lines, _) in list(linecache.cache.items())
        if name.startswith("<setwise") and "grasped(" in name
    ]
    assert sources
    source = sources[-1]
    found = re.findall(r"(q\d+) = K\d+\.get\((\w+), -1\)", source)
    assert len({key for _, key in found}) == len(found)  # each key's position once
    reads = re.findall(r"K\d+\[(q\d+)\]", source)
    assert max(reads.count(q) for q, _ in found) == 4
    assert source.count(".get(") == len(found)  # no other dict probe


def generated(name: str) -> str:
    """The source of the last plan generated for a predicate called ``name``."""
    sources = [
        "".join(lines)
        for key, (_, _, lines, _) in list(linecache.cache.items())
        if key.startswith("<setwise") and f"{name}(" in key
    ]
    assert sources
    return sources[-1]


def test_a_join_reads_the_positions_its_loops_carry(kb: KnowledgeBase) -> None:
    """A loop over a table by position gives each value with its own position, and the
    rows a stage hands to the next (past the negation's batch) carry it on: Ep's position
    is found once, and Ev's never (it is read in three tables and the intervals' one)."""
    expected = top_down(kb.program, "grasp_after_plain(Ep, Ev, S)")
    assert kb.program.ask("grasp_after_plain(Ep, Ev, S)") == expected
    assert [a["Ev"] for a in expected] == [IRI("http://x.org/#e1"), IRI("http://x.org/#e3")]
    source = generated("grasp_after_plain")
    assert source.count(".get(") == 1  # Ep's position, from a fact
    assert re.search(r"for \(a\d+, q\d+\) in K\d+\[q\d+\]:", source)
    stage = re.search(r"for i, v\d+, v\d+, (q\d+),  in R\d+:", source)
    assert stage, source  # Ev's position goes on (Ep's is read no more)
    assert source.count(f"[{stage.group(1)}]") == 2  # read in two tables after the break
    assert re.search(r"for \(a\d+, q\d+\) in K\d+\[q\d+\]:\n.*comp_duringI", source)
    # S (read by nothing but the answer) comes from the paired table all the same


def test_paired_tables_give_each_object_its_position(kb: KnowledgeBase) -> None:
    """subject_table(p, paired=True): subject_table(p)'s answers in the same order, each
    object beside the position positions() gives it (-1 for a literal: a string spelling an
    IRI, a number)."""
    store = kb.store
    positions = store.positions()
    for p in store.predicates():
        plain, paired = store.subject_table(p), store.subject_table(p, paired=True)
        assert len(paired) == len(plain) and paired[-1] == ()
        for answers, pairs in zip(plain, paired, strict=True):
            expected = [(o, positions.get(o, -1) if type(o) is IRI else -1) for (o,) in answers]
            assert list(pairs) == expected
    sub = store.subject_table(IRI("http://x.org/#sub"), paired=True)[
        positions[IRI("http://x.org/#ep2")]
    ]
    assert [at for _, at in sub] == [positions[IRI("http://x.org/#e4")], -1, -1]


def test_the_relation_gives_tables_of_one_set_of_positions(kb: KnowledgeBase) -> None:
    relation = next(r for r in kb.rdf_relations if r.name == "rdf_has")
    x = "http://x.org/#"
    by_subject = relation.index((True, True, False), {1: IRI(x + "start")})
    members = relation.index(
        (True, True, True),
        {1: IRI("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"), 2: IRI(x + "Grasp")},
    )
    assert isinstance(by_subject, DenseIndex) and isinstance(members, DenseIndex)
    assert by_subject.positions is members.positions is kb.store.positions()
    at = kb.store.positions()[IRI(x + "e3")]
    assert by_subject.table[at] == ((5,),) and members.table[at] == ((),)
    assert by_subject.table[-1] == () and members.table[-1] == ()
    flags = relation.count_index(
        (True, True, True),
        {1: IRI("http://www.w3.org/1999/02/22-rdf-syntax-ns#type"), 2: IRI(x + "Grasp")},
    )
    assert isinstance(flags, DenseIndex) and flags.positions is kb.store.positions()
    grasps = {kb.store.positions()[IRI(x + e)] for e in ("e1", "e3", "e4")}
    assert {at for at in range(len(flags.table)) if flags.table[at]} == grasps
    assert flags.table[-1] == 0


def test_a_store_loaded_again_gets_new_tables(tmp_path: Path) -> None:
    """More files loaded: the relations answer from the new store's positions."""
    first = tmp_path / "a.ttl"
    first.write_text("@prefix : <http://x.org/#> .\n:a :p :b .\n")
    kb = KnowledgeBase()
    kb.load_experiments(first)
    kb.program.consult_text(":- prefix(x, 'http://x.org/#').\nr(X, Y) :- rdf_has(X, x:p, Y).\n")
    assert len(kb.program.ask("r(x:a, Y)")) == 1
    second = tmp_path / "more"
    second.mkdir()
    (second / "b.ttl").write_text("@prefix : <http://x.org/#> .\n:c :p :d . :a :p :e .\n")
    kb.load_experiments(second)
    assert len(kb.program.ask("r(x:c, Y)")) == 1


def test_an_atom_subject_leaves_the_entry_of_no_position_empty() -> None:
    """A store made by hand may have an atom subject (the parsers give IRIs): it has no
    position, and its triples must not land in the last entry of a table, which every key
    without a position (a string, a number) reads."""
    import numpy as np

    from vrdemo.kb.rdf import RdfStore

    x = "http://x.org/#"
    knowrob = "http://knowrob.org/kb/knowrob.owl#"
    terms = [
        "loose",
        IRI(x + "p"),
        IRI(x + "o"),
        IRI(knowrob + "startTime"),
        IRI(knowrob + "endTime"),
        1.0,
        2.0,
        IRI(x + "e"),
    ]
    rows = [[0, 1, 2], [0, 3, 5], [0, 4, 6], [7, 1, 2]]
    store = RdfStore.of(terms, np.array(rows, dtype=np.int32), aliases=False)
    p, o = IRI(x + "p"), IRI(x + "o")
    assert store.subject_table(p)[-1] == () and store.subject_table(p, paired=True)[-1] == ()
    assert store.count_table(p)[-1] == 0 and store.member_flags(p, o)[-1] == 0
    assert store.members_table(p, o)[-1] == ()
    index = store.interval_index()
    assert math.isnan(index.starts[-1]) and math.isnan(index.ends[-1])
    at = store.positions()[IRI(x + "e")]
    assert store.subject_table(p)[at] == ((o,),) and store.member_flags(p, o)[at] == 1
