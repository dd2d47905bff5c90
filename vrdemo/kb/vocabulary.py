"""The IRIs the knowledge base reasons with, and how it reconciles KnowRob's generations.

The same class or property appears under different namespaces across KnowRob exporters
(docs/knowrob-files.md lists what each reference file uses): ``TouchingSituation`` and
``inContact`` under ``knowrob_sim:`` (the CRAM/pancake logs, the paper's rules), under
``knowrob:`` (RobCoG/Ameva) or ``knowrob_u:`` (RobCoG's Unreal ontology). On load, for every
triple that uses an alias, the store adds the same triple with the canonical IRI beside it
(nothing is removed): a property alias in predicate position, a class alias as the object of
``rdf:type``. The canonical IRIs are those the paper's rules ask for.
"""

from __future__ import annotations

from typing import Final

from vrdemo.logic.terms import BUILTIN_PREFIXES, IRI

RDF: Final = BUILTIN_PREFIXES["rdf"]
RDFS: Final = BUILTIN_PREFIXES["rdfs"]
OWL: Final = BUILTIN_PREFIXES["owl"]
XSD: Final = BUILTIN_PREFIXES["xsd"]
KNOWROB: Final = BUILTIN_PREFIXES["knowrob"]
KNOWROB_SIM: Final = BUILTIN_PREFIXES["knowrob_sim"]
KNOWROB_U: Final = "http://knowrob.org/kb/knowrob_u.owl#"

RDF_TYPE: Final = IRI(RDF + "type")
RDFS_SUBCLASS_OF: Final = IRI(RDFS + "subClassOf")
OWL_EQUIVALENT_CLASS: Final = IRI(OWL + "equivalentClass")
OWL_SAME_AS: Final = IRI(OWL + "sameAs")
START_TIME: Final = IRI(KNOWROB + "startTime")
END_TIME: Final = IRI(KNOWROB + "endTime")
TIME_VALUE: Final = IRI(KNOWROB + "timeValue")
# The CRAM exporter's experiment individuals carry their interval as strings under these.
TIME_START: Final = IRI(KNOWROB + "timeStart")
TIME_END: Final = IRI(KNOWROB + "timeEnd")


def _same_name(local: str, canonical_ns: str, *alias_ns: str) -> dict[IRI, IRI]:
    return {IRI(ns + local): IRI(canonical_ns + local) for ns in alias_ns}


CLASS_ALIASES: Final[dict[IRI, IRI]] = {
    **_same_name("TouchingSituation", KNOWROB_SIM, KNOWROB, KNOWROB_U),
    **_same_name("SupportingSituation", KNOWROB_SIM, KNOWROB, KNOWROB_U),
    **_same_name("ParticleTranslation", KNOWROB_SIM, KNOWROB, KNOWROB_U),
    **_same_name("GraspingSomething", KNOWROB, KNOWROB_U),
    # knowrob_sim.owl declares the batter bottle as knowrob_sim:Mondamin; the paper's rules and
    # vrdemo's recorder say knowrob:Mondamin.
    **_same_name("Mondamin", KNOWROB, KNOWROB_SIM, KNOWROB_U),
    IRI(KNOWROB + "Timepoint"): IRI(KNOWROB + "TimePoint"),
    # The 2015 CRAM pancake logs (pf_*.owl) call the pouring event knowrob:FluidFlow-Translation;
    # the paper's rules over the same experiment ask for knowrob_sim:ParticleTranslation.
    IRI(KNOWROB + "FluidFlow-Translation"): IRI(KNOWROB_SIM + "ParticleTranslation"),
}
"""Class alias → canonical class: individuals typed with the alias also get the canonical type."""

PROPERTY_ALIASES: Final[dict[IRI, IRI]] = {
    **_same_name("inContact", KNOWROB_SIM, KNOWROB, KNOWROB_U),
}
"""Property alias → canonical property: each alias triple is also stated with the canonical one."""
