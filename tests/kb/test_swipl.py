"""Differential: the store holds the same triples as SWI-Prolog's rdf_db after rdf_load."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from types import ModuleType

import pytest
from rdflib import Literal, URIRef

from vrdemo.kb.encoding import KIND_ATOM, KIND_FLOAT, KIND_INT, KIND_IRI, KIND_STRING, literal_key
from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.sources import discover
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
