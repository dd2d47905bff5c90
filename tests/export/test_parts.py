"""The export's parts on small inputs: statistics aggregation and file rolling."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from vrdemo.export.files import RollingParquet
from vrdemo.export.frames import continuous_quaternions
from vrdemo.export.stats import StatsAggregate, feature_stats


def test_aggregate_equals_the_stats_of_all_frames() -> None:
    rng = np.random.default_rng(3)
    episodes = [rng.normal(i, 1 + i, size=(n, 4)) for i, n in enumerate((30, 5, 120))]
    aggregate = StatsAggregate()
    for values in episodes:
        aggregate.add(feature_stats(values))
    every = np.concatenate(episodes)
    whole = aggregate.result()
    assert whole["count"].tolist() == [len(every)]
    assert whole["min"] == pytest.approx(every.min(axis=0))
    assert whole["max"] == pytest.approx(every.max(axis=0))
    assert whole["mean"] == pytest.approx(every.mean(axis=0))
    assert whole["std"] == pytest.approx(every.std(axis=0))
    weights = np.array([30, 5, 120])[:, None]
    q50 = sum(np.quantile(v, 0.5, axis=0) * w for v, w in zip(episodes, weights, strict=True))
    assert whole["q50"] == pytest.approx(q50 / weights.sum())


def test_scalar_and_boolean_features_have_one_dimension() -> None:
    stats = feature_stats(np.array([True, False, False, True]))
    assert {k: v.shape for k, v in stats.items()} == dict.fromkeys(stats, (1,))
    assert stats["mean"].tolist() == [0.5]


def test_min_and_max_keep_the_feature_dtype_as_lerobot_writes_them() -> None:
    """bool and int64 features' extremes stay bool and int64 (LeRobot's merge will not mix
    them with doubles); float features' and every other stat are doubles."""
    for values, extreme in (
        (np.array([True, False]), np.bool_),
        (np.arange(5, dtype=np.int64), np.int64),
        (np.ones((3, 2), dtype=np.float32), np.float64),
    ):
        stats = feature_stats(values)
        assert stats["min"].dtype == extreme and stats["max"].dtype == extreme
        assert stats["count"].dtype == np.int64
        assert {stats[k].dtype for k in ("mean", "std", "q01", "q50", "q99")} == {
            np.dtype(np.float64)
        }
        aggregate = StatsAggregate()
        aggregate.add(stats)
        aggregate.add(stats)
        assert aggregate.result()["min"].dtype == extreme


def test_quaternion_signs_follow_the_previous_frame() -> None:
    rng = np.random.default_rng(5)
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    flipped = q * rng.choice([-1.0, 1.0], size=(200, 1))
    fixed = continuous_quaternions(flipped)
    assert np.allclose(np.abs(fixed), np.abs(q))  # the same rotations, signs only
    assert (np.einsum("ij,ij->i", fixed[1:], fixed[:-1]) >= 0).all()
    assert fixed[0, 3] >= 0
    reference = -fixed[0]
    assert continuous_quaternions(fixed, reference=reference)[0] @ reference >= 0


def test_files_roll_over_by_size_and_chunk(tmp_path: Path) -> None:
    schema = pa.schema([("x", pa.float64())])
    files = RollingParquet(tmp_path, schema, limit_mb=0.05, chunks_size=2)
    rng = np.random.default_rng(0)
    placed = [files.write(pa.table({"x": rng.random(4000)})) for _ in range(5)]
    files.close()
    assert placed[0] == (0, 0)
    assert placed == sorted(placed) and len(set(placed)) > 2
    assert any(chunk == 1 for chunk, _ in placed)
    assert all(file < 2 for _, file in placed)
    total = sum(pq.read_metadata(p).num_rows for p in tmp_path.rglob("*.parquet"))
    assert total == 5 * 4000
    assert (tmp_path / "chunk-000/file-001.parquet").is_file()
