"""bench/synthetic_raw.py: raw data in the recorder's format, which the computed predicates
read as the episodes were drawn (batched and one call at a time alike)."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import pyarrow.parquet as pq
import pytest

from vrdemo.dataset.tables import SCHEMAS
from vrdemo.kb import KnowledgeBase

BENCH = Path(__file__).resolve().parents[2] / "bench"
GOAL = (
    "episode(Ep), episode_end(Ep, End), "
    "check_model_flip(Ep, knowrob:'LiquidTangibleThing', 0.0, End, Flip), "
    "pancake_roundness(Ep, knowrob:'LiquidTangibleThing', End, Roundness)"
)


@pytest.fixture
def synthetic_raw(monkeypatch: pytest.MonkeyPatch) -> ModuleType:
    monkeypatch.syspath_prepend(str(BENCH))  # it imports bench/synthetic.py as a sibling
    import synthetic_raw

    return synthetic_raw


def test_files_have_the_recorder_schemas(tmp_path: Path, synthetic_raw: ModuleType) -> None:
    [folder] = synthetic_raw.write_raw_dataset(tmp_path / "d", 1, particles=20, steps=12)
    frames = pq.read_table(folder / "frames.parquet")
    particles = pq.read_table(folder / "particles.parquet")
    assert frames.schema.equals(SCHEMAS["frames.parquet"])
    assert particles.schema.equals(SCHEMAS["particles.parquet"])
    assert particles.num_rows == 20 * 12 and frames.num_rows == 12 * (4 + 3)  # hand: 3 links
    assert particles["step"].to_pylist() == sorted(particles["step"].to_pylist())


def test_flip_and_roundness_as_drawn(tmp_path: Path, synthetic_raw: ModuleType) -> None:
    synthetic_raw.write_raw_dataset(tmp_path / "d", 8, particles=400, steps=20, seed=3)
    kb = KnowledgeBase.open(tmp_path / "d")
    kb.consult(BENCH.parent / "rules" / "pancake.dl")
    answers = kb.ask(GOAL)
    assert answers == list(kb.solve(GOAL))
    assert len(answers) == 8
    flips = set()
    for row in answers:
        expected = kb.episodes[row["Ep"].full].meta.model_extra["expected"]
        assert row["Flip"] is expected["flipped"]
        assert row["Roundness"] == pytest.approx(expected["axis_ratio"] ** 2, abs=0.08)
        flips.add(row["Flip"])
    assert flips == {True, False}


def test_meta_names_the_batter_group(tmp_path: Path, synthetic_raw: ModuleType) -> None:
    [folder] = synthetic_raw.write_raw_dataset(tmp_path / "d", 1, particles=10, steps=5)
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["particle_groups"] == {
        "batter": {"class": "knowrob:LiquidTangibleThing", "count": 10}
    }
    assert "batter" not in meta["models"] and "spatula" in meta["models"]
