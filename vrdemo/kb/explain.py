"""Explanations over a knowledge base: the logic layer's proofs and failures
(vrdemo.logic.explain), with what the event graphs say of the IRIs in them.

    kb.explain("pancake_success(vrlog:pancake_000004)")   # an Explanation; print() it

The logic layer cannot know that ``vrlog:pancake_000004_GraspingSomething_1`` is a grasp from
1.6 s to 7.9 s of an episode; :func:`describe` adds that for every IRI an explanation names.
"""

from __future__ import annotations

from typing import Any

from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.vocabulary import KNOWROB, OWL, RDF, RDF_TYPE, RDFS
from vrdemo.logic.terms import IRI

SUB_ACTION = IRI(KNOWROB + "subAction")
SCHEMA = (OWL, RDF, RDFS)
MODEL_NAME = IRI("http://vrdemo.org/kb/vrdemo.owl#modelName")


def describe(store: RdfStore, iri: IRI) -> dict[str, Any] | None:
    """What an IRI of an explanation stands for: its classes; for an event (or an
    episode), its interval in seconds and its episode; for an object, its name in the raw
    data. None for an IRI the graphs say nothing of (a class, a property)."""
    classes = list(store.objects(iri, RDF_TYPE))
    if any(c.startswith(SCHEMA) for c in classes):
        return None  # a class or a property, not an individual
    interval = store.interval_of(iri)
    if not classes and interval is None:
        return None
    info: dict[str, Any] = {"classes": classes}
    if interval is not None:
        info["start"], info["end"] = interval
        episodes = store.subjects(SUB_ACTION, iri)
        if episodes:
            info["episode"] = episodes[0]
    names = store.objects(iri, MODEL_NAME)
    if names:
        info["model"] = str.__str__(names[0])
    return info
