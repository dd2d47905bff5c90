"""Questions to the shipped ontology that detection needs (which models are tools)."""

from __future__ import annotations

from functools import lru_cache

from rdflib import RDFS, Graph, URIRef

from vrdemo.dataset.vocabulary import KNOWROB, expand
from vrdemo.ontology import ONTOLOGY_PATH
from vrdemo.record.world_api import WorldLike

TOOL = URIRef(KNOWROB + "Tool")


@lru_cache(maxsize=1)
def _ontology() -> Graph:
    return Graph().parse(ONTOLOGY_PATH)


def is_subclass(cls: URIRef, ancestor: URIRef) -> bool:
    """cls ⊑ ancestor through rdfs:subClassOf in the shipped ontology (reflexive)."""
    return ancestor in _ontology().transitive_objects(cls, RDFS.subClassOf)


def tool_models(world: WorldLike) -> list[str]:
    """Models whose class is a knowrob:Tool: particles falling off them are translations."""
    return sorted(
        name for name, m in world.models.items() if is_subclass(URIRef(expand(m.cls)), TOOL)
    )
