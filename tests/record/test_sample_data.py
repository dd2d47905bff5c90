"""Properties every recorded episode of the shipped sample must have (data/sample)."""

from __future__ import annotations

from pathlib import Path

from vrdemo.kb import KnowledgeBase

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sample"

TRANSLATION = """rdf_has(Ev, rdf:type, knowrob_sim:'ParticleTranslation'),
    rdf_has(Ev, knowrob:particleType, Group), rdf_has(Ev, vrdemo:particleCount, N),
    rdf_has(Group, vrdemo:particleCount, Size)"""


def test_a_translation_counts_each_particle_once() -> None:
    translations = KnowledgeBase.open(SAMPLE).ask(TRANSLATION)
    assert len(translations) > 20  # every episode pours; pizza ones also scoop
    assert all(0 < row["N"] <= row["Size"] for row in translations)
