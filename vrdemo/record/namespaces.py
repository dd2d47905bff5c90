"""The RDF namespaces of event graphs (DESIGN.md §5 and the sim-record contract)."""

from __future__ import annotations

from rdflib import Namespace, URIRef

KNOWROB = Namespace("http://knowrob.org/kb/knowrob.owl#")
KNOWROB_SIM = Namespace("http://knowrob.org/kb/knowrob_sim.owl#")
VRDEMO = Namespace("http://vrdemo.org/kb/vrdemo.owl#")
VRLOG = Namespace("http://vrdemo.org/kb/log#")

PREFIXES = {"knowrob": KNOWROB, "knowrob_sim": KNOWROB_SIM, "vrdemo": VRDEMO, "vrlog": VRLOG}


def expand(curie: str) -> URIRef:
    """`knowrob:Spatula` -> the full IRI; a CURIE with an unknown prefix is a ValueError."""
    prefix, sep, local = curie.partition(":")
    if not sep or prefix not in PREFIXES:
        raise ValueError(f"{curie!r} is not a CURIE with one of the prefixes {sorted(PREFIXES)}")
    return PREFIXES[prefix][local]
