"""match/objects/subjects/pairs against a brute-force scan of the rdflib graphs."""

from __future__ import annotations

import random
from pathlib import Path

import numpy as np
import pytest
from rdflib import BNode, Graph
from rdflib_keys import node_key

from vrdemo.kb.encoding import KIND_ATOM, KIND_FLOAT, KIND_INT, KIND_IRI, KIND_STRING
from vrdemo.kb.rdf import RdfStore
from vrdemo.logic.terms import IRI, String, Term

KNOWROB_FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "knowrob"
RDFLIB_FORMATS = {".ttl": "turtle", ".nt": "nt", ".owl": "xml"}
DECODE = {KIND_IRI: IRI, KIND_STRING: String, KIND_ATOM: str, KIND_INT: int, KIND_FLOAT: float}


def typed(triple: tuple[Term, ...]) -> tuple[tuple[type, Term], ...]:
    """A triple with each value's type, so that IRI 'x' and String 'x' stay apart in a set."""
    return tuple((type(value), value) for value in triple)


def brute_force(files: list[Path]) -> list[tuple[Term, Term, Term]]:
    """Every triple of the files, decoded independently of the store (blank nodes excluded:
    their names are the store's own)."""
    triples = []
    for path in files:
        graph = Graph()
        graph.parse(path, format=RDFLIB_FORMATS[path.suffix])
        for triple in graph:
            if any(isinstance(node, BNode) for node in triple):
                continue
            decoded = []
            for node in triple:
                kind, value = node_key(node, {}, "")
                decoded.append(DECODE[kind](value))
            triples.append((decoded[0], decoded[1], decoded[2]))
    return triples


@pytest.fixture(scope="module")
def reference() -> tuple[RdfStore, list[tuple[Term, Term, Term]]]:
    files = sorted(KNOWROB_FIXTURES.rglob("*.owl"))
    return RdfStore.open(KNOWROB_FIXTURES, aliases=False), brute_force(files)


def scan(triples: list, s: Term, p: Term, o: Term) -> set:
    def same(a: Term, b: Term) -> bool:
        return b is None or (type(a) is type(b) and a == b)

    return {typed(t) for t in triples if same(t[0], s) and same(t[1], p) and same(t[2], o)}


PATTERNS = [(s, p, o) for s in (0, 1) for p in (0, 1) for o in (0, 1)]


@pytest.mark.parametrize(("bind_s", "bind_p", "bind_o"), PATTERNS)
def test_match_agrees_with_a_scan_for_every_binding_pattern(
    reference: tuple[RdfStore, list], bind_s: int, bind_p: int, bind_o: int
) -> None:
    store, triples = reference
    rng = random.Random(bind_s * 4 + bind_p * 2 + bind_o)
    for s, p, o in rng.sample(triples, 40):
        pattern = (s if bind_s else None, p if bind_p else None, o if bind_o else None)
        got = [typed(t) for t in store.match(*pattern)]
        expected = scan(triples, *pattern)
        assert len(got) == len(set(got)), pattern  # no duplicates
        named = {t for t in got if not any(str(v).startswith("_:") for _, v in t)}
        assert named == expected, pattern


def test_store_holds_exactly_the_distinct_triples(reference: tuple[RdfStore, list]) -> None:
    store, triples = reference
    assert {typed(t) for t in store.match()} == {typed(t) for t in triples}
    assert len(store) == len({typed(t) for t in triples})


def test_fast_paths_agree_with_match(reference: tuple[RdfStore, list]) -> None:
    store, triples = reference
    for s, p, o in random.Random(5).sample(triples, 60):
        assert store.objects(s, p) == tuple(t[2] for t in store.match(s, p, None))
        assert store.subjects(p, o) == tuple(t[0] for t in store.match(None, p, o))
        assert store.contains(s, p, o)
    for p in store.predicates():
        assert store.pairs(p) == tuple((t[0], t[2]) for t in store.match(None, p, None))


def test_every_index_agrees_with_match(reference: tuple[RdfStore, list]) -> None:
    """Each predicate's indexes (by subject, by object; values and 1-tuple rows) hold every
    key's values in load order, for keys with one value and keys with several alike."""
    from vrdemo.kb.triples import object_key

    store, _ = reference
    several = 0
    for p in store.predicates():
        by_subject: dict[Term, list[Term]] = {}
        by_object: dict[object, list[Term]] = {}
        for s, _, o in store.match(None, p, None):
            by_subject.setdefault(s, []).append(o)
            by_object.setdefault(object_key(o), []).append(s)
        several += sum(len(v) > 1 for v in by_subject.values())
        assert store.subject_index(p) == {k: tuple(v) for k, v in by_subject.items()}
        assert store.object_index(p) == {k: tuple(v) for k, v in by_object.items()}
        assert table_as_dict(store, store.subject_table(p)) == {
            k: tuple(zip(v)) for k, v in by_subject.items()
        }
        assert store.object_rows(p) == {k: tuple(zip(v)) for k, v in by_object.items()}
        assert store.distinct(p) == len(by_subject)
        assert store.distinct(p, objects=True) == len(by_object)
    assert several > 0
    assert store.subject_index(IRI("http://x.org/#nothing")) == {}
    assert store.distinct(IRI("http://x.org/#nothing")) == 0


def table_as_dict(store: RdfStore, table: list) -> dict[Term, tuple]:
    """A table by position (TripleStore.subject_table) as subject → answers, for the
    positions that have some; its last entry, what a key without a position reads, is none."""
    assert len(table) == len(store.positions()) + 1 and table[-1] == ()
    return {term: table[at] for term, at in store.positions().items() if table[at]}


def test_positions_number_every_iri_in_term_order(reference: tuple[RdfStore, list]) -> None:
    store, _ = reference
    positions = store.positions()
    iris = [term for term in store._terms if type(term) is IRI]
    assert list(positions) == iris and list(positions.values()) == list(range(len(iris)))
    assert store.positions() is positions  # made once


def test_members_tables_hold_the_subjects_of_each_object(
    reference: tuple[RdfStore, list],
) -> None:
    """A membership table marks exactly the subjects of (_, p, o), for IRI and literal
    objects alike; an object the store does not have marks none."""
    store, _ = reference
    for p in store.predicates():
        objects = {(type(t[2]), t[2]) for t in store.match(None, p, None)}
        for _, o in sorted(objects, key=repr)[:25]:
            members = table_as_dict(store, store.members_table(p, o))
            assert members == dict.fromkeys(store.subjects(p, o), ((),))
        assert table_as_dict(store, store.members_table(p, IRI("http://x.org/#no"))) == {}
    nothing = IRI("http://x.org/#nothing")
    assert table_as_dict(store, store.members_table(nothing, nothing)) == {}
    assert table_as_dict(store, store.subject_table(nothing)) == {}


def test_indexes_share_the_rows_of_a_value(tmp_path: Path) -> None:
    """A value's answer row, and the group of a key whose one value it is, are one object
    in every index (fewer objects to make and for the collector to walk)."""
    path = tmp_path / "shared.ttl"
    path.write_text("@prefix : <http://x.org/#> .\n:a :p :v . :b :p :v . :c :q :v , :w .\n")
    store = RdfStore.open(path)
    x = "http://x.org/#"
    p, q = IRI(x + "p"), IRI(x + "q")
    rows_p, rows_q = (table_as_dict(store, store.subject_table(r)) for r in (p, q))
    assert rows_p[IRI(x + "a")] == ((IRI(x + "v"),),)
    assert rows_p[IRI(x + "a")] is rows_p[IRI(x + "b")]
    assert rows_q[IRI(x + "c")] == ((IRI(x + "v"),), (IRI(x + "w"),))
    assert rows_q[IRI(x + "c")][0] is rows_p[IRI(x + "a")][0]
    assert store.subject_index(p)[IRI(x + "a")] is rows_p[IRI(x + "a")][0]


def test_values_of_different_types_stay_apart(tmp_path: Path) -> None:
    path = tmp_path / "types.ttl"
    path.write_text(
        """\
@prefix : <http://x.org/#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
:a :p <http://x.org/#v> . :b :p "http://x.org/#v" .
:c :p 1 . :d :p 1.0e0 . :e :p "1"^^xsd:int . :f :p true . :g :p "true" . :h :p "x"@en .
"""
    )
    store = RdfStore.open(path)
    x = "http://x.org/#"
    p = IRI(x + "p")
    assert store.subjects(p, IRI(x + "v")) == (IRI(x + "a"),)
    assert store.subjects(p, String(x + "v")) == (IRI(x + "b"),)
    assert store.subjects(p, 1) == (IRI(x + "c"), IRI(x + "e"))  # xsd:integer and xsd:int
    assert store.subjects(p, 1.0) == (IRI(x + "d"),)
    assert store.subjects(p, "true") == (IRI(x + "f"),)  # xsd:boolean is an atom
    assert store.subjects(p, String("true")) == (IRI(x + "g"),)
    assert store.objects(IRI(x + "h"), p) == (String("x"),)
    assert [type(v) for v in store.objects(IRI(x + "c"), p)] == [int]
    # a subject given as a string is not the IRI
    assert store.objects(String(x + "a"), p) == ()
    assert list(store.match(String(x + "a"), None, None)) == []
    assert store.objects(IRI(x + "a"), String(x + "p")) == ()


def test_answers_come_in_load_order(tmp_path: Path) -> None:
    path = tmp_path / "order.ttl"
    path.write_text(
        """\
@prefix : <http://x.org/#> .
:e :c :z . :e :c :a . :e :c :m .
:q :k :o . :b :k :o . :m :k :o .
"""
    )
    store = RdfStore.open(path)
    x = "http://x.org/#"
    assert store.objects(IRI(x + "e"), IRI(x + "c")) == tuple(IRI(x + n) for n in "zam")
    assert store.subjects(IRI(x + "k"), IRI(x + "o")) == tuple(IRI(x + n) for n in "qbm")


def test_blank_nodes_become_stable_names(tmp_path: Path) -> None:
    path = tmp_path / "blank.ttl"
    path.write_text("@prefix : <http://x.org/#> .\n:a :p [ :q 1 ] .\n")
    first = list(RdfStore.open(path).match())
    again = list(RdfStore.open(path).match())
    assert first == again
    (blank,) = {v for t in first for v in t if isinstance(v, str) and v.startswith("_:")}
    assert type(blank) is IRI


def test_rdf_has_probers_agree_with_match(reference: tuple[RdfStore, list]) -> None:
    """rdf_has/3's prepared look-ups (a written object, a written predicate with the object
    or the subject probed, the lookup) give match's answers, in its order."""
    from vrdemo.kb.relations import RdfHas

    store, _ = reference
    relation = RdfHas(store)
    rng = random.Random(5)
    for s, p, o in rng.sample(list(store.match()), 60):
        subjects = tuple((t[0],) for t in store.match(None, p, o))
        objects = tuple((t[2],) for t in store.match(s, p, None))
        assert relation.prober((False, True, True), {1: p, 2: o})(None) == subjects
        assert relation.prober((False, True, True), {1: p})(o) == subjects
        assert relation.lookup((False, True, True), (p, o)) == subjects
        assert relation.prober((True, True, False), {1: p})(s) == objects
        assert relation.lookup((True, True, False), (s, p)) == objects
        member = relation.prober((True, True, True), {1: p, 2: o})
        assert member(s) == ((),) and member(str.__str__(s)) == ((),)
        assert member(String(s)) == () and member(1) == ()  # a string is no subject
    nothing = IRI("http://x.org/#nothing")
    assert relation.prober((False, True, True), {1: nothing, 2: nothing})(None) == ()


def test_rdf_has_counts_are_its_look_ups_lengths(reference: tuple[RdfStore, list]) -> None:
    """rdf_has/3's counts by subject and by object (the store's sorted columns, no answers
    made) are the lengths of its look-ups, values of every type apart; a pattern without
    such a column counts the lookup's answers."""
    from vrdemo.kb.relations import RdfHas

    store, _ = reference
    relation = RdfHas(store)
    by_object = {p: relation.counter((False, True, True), {1: p}) for p in store.predicates()}
    by_subject = {p: relation.counter((True, True, False), {1: p}) for p in store.predicates()}
    for s, p, o in random.Random(6).sample(list(store.match()), 80):
        assert by_object[p](o) == len(store.subjects(p, o)) > 0
        assert by_subject[p](s) == len(store.objects(s, p)) > 0
        assert relation.counter((True, True, True), {1: p})((s, o)) == 1
        assert by_subject[p](String(s.full)) == 0  # a string is not the IRI of its text
    for p in store.predicates():  # keys with one triple each, or some with several
        counts = store.object_counts(p)
        assert sum(counts.values()) == store.count(p)
        assert len(counts) == store.distinct(p, objects=True)
        table = store.count_table(p)
        assert sum(table) == store.count(p)
        assert sum(1 for n in table if n) == store.distinct(p)
    nothing = IRI("http://x.org/#nothing")
    assert relation.counter((False, True, True), {1: nothing})(nothing) == 0


@pytest.mark.parametrize("wide_ids", [False, True])
def test_repeated_triples_keep_their_first_statement(wide_ids: bool) -> None:
    """arrange's de-duplication, with ids packed in one int64 and with ids too wide for it."""
    from vrdemo.kb.triples import _unique_rows_in_order

    rng = np.random.default_rng(1)
    for _ in range(200):
        triples = rng.integers(0, 4, size=(int(rng.integers(0, 60)), 3)).astype(np.int32)
        if wide_ids:
            triples[:, 2] += 1 << 22
        first: dict[tuple[int, ...], int] = {}
        for i, row in enumerate(triples.tolist()):
            first.setdefault(tuple(row), i)
        expected = [triples[i].tolist() for i in sorted(first.values())]
        assert _unique_rows_in_order(triples).tolist() == expected


def test_a_look_up_by_subject_or_object_alone_answers_in_load_order(tmp_path: Path) -> None:
    path = tmp_path / "order.ttl"
    path.write_text(
        """\
@prefix : <http://x.org/#> .
:e :c :z . :q :k :o . :e :a 2 . :b :k :o . :e :c :a . :m :a :o .
"""
    )
    store = RdfStore.open(path)
    x = "http://x.org/#"
    iri = {n: IRI(x + n) for n in "abcekmoqz"}
    assert list(store.match(iri["e"], None, None)) == [
        (iri["e"], iri["c"], iri["z"]),
        (iri["e"], iri["a"], 2),
        (iri["e"], iri["c"], iri["a"]),
    ]
    assert [t[0] for t in store.match(None, None, iri["o"])] == [iri["q"], iri["b"], iri["m"]]


def test_an_iri_and_an_atom_of_one_text_are_one_object_key_in_load_order() -> None:
    from vrdemo.kb.triples import TripleStore

    s1, s2, p, true = (
        IRI("http://x.org/#s1"),
        IRI("http://x.org/#s2"),
        IRI("http://x.org/#p"),
        IRI("true"),
    )
    store = TripleStore.of([s1, p, true, "true", s2], np.array([[0, 1, 2], [4, 1, 3], [0, 1, 3]]))
    assert [t[0] for t in store.match(None, None, "true")] == [s1, s2, s1]
    assert list(store.match(s1, None, None)) == [(s1, p, true), (s1, p, "true")]


def test_a_look_up_by_subject_or_object_alone_agrees_with_a_scan_in_load_order() -> None:
    """subject_pairs and object_pairs (the look-ups without a predicate, which read the
    store's rows grouped by one column) against a scan of the distinct triples in load order,
    over random stores whose keys have twins: an IRI and an atom of one text, 0.0 and -0.0."""
    from vrdemo.kb.triples import TripleStore, object_key

    x = "http://x.org/#"
    terms: list[Term] = [IRI(x + "a"), IRI(x + "b"), IRI(x + "p"), IRI(x + "q"), x + "a"]
    terms += [IRI("v"), "v", String("v"), 0.0, -0.0, 1, 1.0]
    subjects, predicates = [0, 1, 4], [2, 3]
    rng = np.random.default_rng(11)
    for _ in range(100):
        n = int(rng.integers(0, 40))
        rows = np.stack(
            [
                rng.choice(subjects, n),
                rng.choice(predicates, n),
                rng.integers(0, len(terms), n),
            ],
            axis=1,
        ).astype(np.int32)
        store = TripleStore.of(terms, rows)
        distinct = list(dict.fromkeys(map(tuple, rows.tolist())))
        decoded = [(terms[s], terms[p], terms[o]) for s, p, o in distinct]
        for value in terms:
            key = object_key(value)
            by_subject = [(p, o) for s, p, o in decoded if object_key(s) == key]
            by_object = [(s, p) for s, p, o in decoded if object_key(o) == key]
            if type(value) not in (IRI, str):
                by_subject = []  # a literal is no subject
            assert [typed(t) for t in store.subject_pairs(value)] == [typed(t) for t in by_subject]
            assert [typed(t) for t in store.object_pairs(value)] == [typed(t) for t in by_object]


def test_twin_objects_answer_every_look_up_with_the_rows_of_both() -> None:
    """An IRI and an atom of one text, 0.0 and -0.0: one value to unification, two terms to
    the store. Every look-up by object (the subjects, their answer rows, the counts, the
    membership tables, the look-up without a predicate) answers the rows of both, in load
    order."""
    from vrdemo.kb.relations import RdfHas
    from vrdemo.kb.triples import TripleStore, object_key

    x = "http://x.org/#"
    s1, s2, p = IRI(x + "s1"), IRI(x + "s2"), IRI(x + "p")
    terms: list[Term] = [s1, p, IRI("true"), "true", s2, 0.0, -0.0, String("true")]
    rows = [[0, 1, 2], [4, 1, 3], [0, 1, 3], [0, 1, 5], [4, 1, 6], [4, 1, 7], [4, 1, 2]]
    store = TripleStore.of(terms, np.array(rows, dtype=np.int32))
    relation = RdfHas(store)  # type: ignore[arg-type]
    counts = store.object_counts(p)
    positions = store.positions()
    for o in terms[2:]:
        expected = tuple(terms[s] for s, _, oid in rows if object_key(terms[oid]) == object_key(o))
        assert store.subjects(p, o) == expected, o
        assert [t[0] for t in store.match(None, p, o)] == list(expected)
        assert store.object_rows(p).get(object_key(o), ()) == tuple((s,) for s in expected)
        assert counts.get(object_key(o), 0) == len(expected)
        members = store.members_table(p, o)
        assert [bool(members[positions[s]]) for s in (s1, s2)] == [s in expected for s in (s1, s2)]
        flags = store.member_flags(p, o)
        assert [flags[positions[s]] for s in (s1, s2)] == [int(s in expected) for s in (s1, s2)]
        assert relation.counter((False, True, True), {1: p})(o) == len(expected)
