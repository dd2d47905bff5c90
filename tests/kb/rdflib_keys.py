"""rdflib's reading of RDF terms as the store's keys: the reference the tests compare the
store and its pyoxigraph parser with (vrdemo.kb.encoding decodes the same way)."""

from __future__ import annotations

from rdflib import BNode, Literal, URIRef
from rdflib.term import Node

from vrdemo.kb.encoding import KIND_IRI, Key, lexical_key


def literal_key(literal: Literal) -> Key:
    """The key of an rdflib literal, decoded as the module docstring says."""
    datatype = literal.datatype
    return lexical_key(str(literal), None if datatype is None else str(datatype))


def node_key(node: Node, blank_names: dict[BNode, str], blank_tag: str) -> Key:
    """The key of any rdflib node; blank nodes are named ``_:<blank_tag>_<n>`` in order of
    first appearance, so the same file always gives the same names."""
    if type(node) is URIRef:
        return (KIND_IRI, str(node))
    if isinstance(node, Literal):
        return literal_key(node)
    if isinstance(node, BNode):
        name = blank_names.get(node)
        if name is None:
            name = blank_names[node] = f"_:{blank_tag}_{len(blank_names)}"
        return (KIND_IRI, name)
    if isinstance(node, URIRef):
        return (KIND_IRI, str(node))
    raise TypeError(f"unsupported RDF node {node!r}")
