"""Properties every recorded episode of the shipped sample must have (data/sample)."""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from vrdemo.kb import KnowledgeBase

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sample"

TRANSLATION = """rdf_has(Ev, rdf:type, knowrob_sim:'ParticleTranslation'),
    rdf_has(Ev, knowrob:particleType, Group), rdf_has(Ev, vrdemo:particleCount, N),
    rdf_has(Group, vrdemo:particleCount, Size)"""


def test_a_translation_counts_each_particle_once() -> None:
    translations = KnowledgeBase.open(SAMPLE).ask(TRANSLATION)
    assert len(translations) > 20  # every episode pours; pizza ones also scoop
    assert all(0 < row["N"] <= row["Size"] for row in translations)


SUPPORTS = {"pancake": ("pancake_maker", 0.13), "pizza": ("pizza_dough", 0.15)}


def test_grids_and_support_faces_of_every_episode() -> None:
    episodes = sorted(SAMPLE.glob("scenario=*/episode=*"))
    assert len(episodes) >= 20
    for folder in episodes:
        meta = json.loads((folder / "meta.json").read_text())
        physics = meta["physics"]
        # Frames at 30 Hz, particles at 10 Hz on the detection grid (one read serves both).
        assert physics["log_rate_hz"] == pytest.approx(30)
        assert physics["particle_log_every_steps"] == physics["detect_every_steps"]
        steps = pq.read_table(folder / "particles.parquet", columns=["step"]).column("step")
        every = physics["particle_log_every_steps"]
        # Step 0, every `every`-th step, and the final step (once, if it is on the grid).
        expected = sorted({*range(0, meta["steps"], every), meta["steps"]})
        assert sorted(set(steps.to_pylist())) == expected
        support, radius = SUPPORTS[meta["scenario"]]
        face = meta["surfaces"][support]
        assert face["shape"] == "disc" and face["radius"] == pytest.approx(radius)
