"""Differential: the store holds the same triples as SWI-Prolog's rdf_db after rdf_load."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from types import ModuleType

import pytest
from rdflib import Literal, URIRef
from rdflib_keys import literal_key

from vrdemo.kb.encoding import KIND_ATOM, KIND_FLOAT, KIND_INT, KIND_IRI, KIND_STRING
from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.sources import discover
from vrdemo.kb.vocabulary import KNOWROB, KNOWROB_SIM, RDF_TYPE, XSD
from vrdemo.logic.terms import IRI, String, Term

pytestmark = [
    pytest.mark.swipl,
    pytest.mark.skipif(shutil.which("swipl") is None, reason="swipl is not installed"),
]

KNOWROB_FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "knowrob"
DECODE = {KIND_IRI: IRI, KIND_STRING: String, KIND_ATOM: str, KIND_INT: int, KIND_FLOAT: float}

# One line per triple: S, P, then the object as iri/typed/lang/plain and its text, tab-separated.
DUMP = r"""
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/turtle)).
:- use_module(library(semweb/rdf_cache)).
:- initialization(main, main).
main :-
    current_prolog_flag(argv, Files),
    rdf_set_cache_options([enabled(false)]),
    forall(member(F, Files), rdf_load(F, [silent(true)])),
    forall(rdf(S, P, O), (object(O, Kind, Text), format("~w\t~w\t~w\t~w~n", [S, P, Kind, Text]))).
object(literal(type(T, V)), typed(T), V) :- !.
object(literal(lang(_, V)), plain, V) :- !.
object(literal(V), plain, V) :- !.
object(O, iri, O).
"""


# For each pattern line "S P O" ("_" unbound), the rdf_has/3 answers in SWI-Prolog's order.
ORDER = r"""
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/turtle)).
:- use_module(library(semweb/rdf_cache)).
:- initialization(main, main).
main :-
    current_prolog_flag(argv, [PatternFile | Files]),
    rdf_set_cache_options([enabled(false)]),
    forall(member(F, Files), rdf_load(F, [silent(true)])),
    read_file_to_string(PatternFile, Text, []),
    split_string(Text, "\n", "", Lines),
    forall((member(Line, Lines), Line \== ""),
           ( split_string(Line, " ", "", [S0, P0, O0]),
             maplist(bind, [S0, P0, O0], [S, P, O]),
             forall(rdf_has(S, P, O), format("~w ~w ~w~n", [S, P, O])),
             format("#~n") )).
bind("_", _) :- !.
bind(X, A) :- atom_string(A, X).
"""


def swipl_triples(files: list[Path], work: Path) -> set[tuple]:
    script = work / "dump.pl"
    script.write_text(DUMP)
    out = subprocess.run(
        ["swipl", str(script), *map(str, files)], check=True, capture_output=True, text=True
    ).stdout
    triples = set()
    for line in out.splitlines():
        s, p, kind, text = line.split("\t")
        if kind == "iri":
            o: Term = IRI(text)
        elif kind == "plain":
            o = String(text)
        else:
            key = literal_key(Literal(text, datatype=URIRef(kind[len("typed(") : -1])))
            o = DECODE[key[0]](key[1])
        triples.add(((IRI, s), (IRI, p), (type(o), o)))
    return triples


def store_triples(store: RdfStore) -> set[tuple]:
    return {tuple((type(v), v) for v in t) for t in store.match()}


def test_knowrob_logs_load_to_the_same_triples(tmp_path: Path) -> None:
    files = discover(KNOWROB_FIXTURES)
    assert store_triples(RdfStore.open(KNOWROB_FIXTURES, aliases=False)) == swipl_triples(
        files, tmp_path
    )


def test_synthetic_episodes_load_to_the_same_triples(tmp_path: Path, synthetic: ModuleType) -> None:
    dataset = tmp_path / "data"
    synthetic.write_dataset(dataset, 3, seed=5)
    store = RdfStore.open(dataset, aliases=False)
    assert store_triples(store) == swipl_triples(discover(dataset), tmp_path)


def test_answers_come_in_swi_prologs_order(tmp_path: Path, synthetic: ModuleType) -> None:
    dataset = tmp_path / "data"
    synthetic.write_dataset(dataset, 4, seed=5)
    files = [*discover(dataset), *discover(KNOWROB_FIXTURES)]
    store = RdfStore.open(dataset, extra=[KNOWROB_FIXTURES], aliases=False)
    k, sim, rdf_type = KNOWROB, KNOWROB_SIM, RDF_TYPE.full
    episode = "http://vrdemo.org/kb/log#pancake_000002"
    pf_experiment = store.subjects(RDF_TYPE, IRI(k + "RobotExperiment"))[-1]
    patterns = [
        (episode, k + "subAction", None),
        (pf_experiment, k + "subAction", None),
        (None, rdf_type, sim + "TouchingSituation"),
        (None, rdf_type, k + "GraspingSomething"),
        (None, sim + "inContact", "http://vrdemo.org/kb/log#pancake_000001_batter"),
        (None, k + "startTime", None),
        (None, sim + "inContact", None),
        (episode + "_GraspingSomething_1", None, None),
        (None, None, "http://vrdemo.org/kb/log#pancake_000001_batter"),
    ]
    (tmp_path / "patterns.txt").write_text(
        "".join(" ".join("_" if x is None else x for x in pattern) + "\n" for pattern in patterns)
    )
    script = tmp_path / "order.pl"
    script.write_text(ORDER)
    out = subprocess.run(
        ["swipl", str(script), str(tmp_path / "patterns.txt"), *map(str, files)],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    answers = out.split("#\n")[: len(patterns)]
    for (s, p, o), theirs in zip(patterns, answers, strict=True):
        expected = [line.split(" ")[0 if o is not None else 2] for line in theirs.splitlines()]
        if p is None:
            triples = list(
                store.match(None if s is None else IRI(s), None, None if o is None else IRI(o))
            )
            lines = [
                " ".join(str.__str__(x) if type(x) is IRI else _literal(x) for x in t)
                for t in triples
            ]
            # with P unbound, rdf_has/3 also answers P = inverse_of(Q) (rdf_db's inverse
            # handling); rules do not ask that, the store does not answer it
            direct = [line for line in theirs.splitlines() if " inverse_of(" not in line]
            assert lines == direct, (s, p, o)
            continue
        if s is not None:
            ours = list(store.objects(IRI(s), IRI(p)))
        elif o is not None:
            ours = list(store.subjects(IRI(p), IRI(o)))
        else:
            ours = [value for _, value in store.pairs(IRI(p))]
        assert [str.__str__(x) if isinstance(x, str) else x for x in ours] == [
            _number(x) for x in expected
        ], (s, p, o)
        assert ours, (s, p, o)


def _literal(value: Term) -> str:
    """A value as the order script prints a literal."""
    if type(value) is float:
        return f"literal(type({XSD}double,{value!r}))"
    return f"literal({value})"


def _number(text: str) -> Term:
    """A value as the order script prints it: an IRI, or literal(type(T,V)) of a double."""
    if text.startswith("literal(type("):
        return float(text.rsplit(",", 1)[1].rstrip(")"))
    return text
