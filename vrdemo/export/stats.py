"""Feature statistics as LeRobot v3.0 writes them (lerobot/datasets/compute_stats.py).

Per episode and feature: ``min``, ``max``, ``mean``, ``std`` (population), ``count`` (frames)
and the quantiles ``q01 q10 q50 q90 q99``, each an array over the feature's dimensions (shape
``(1,)`` for a scalar feature). The dataset's stats aggregate the episodes' as LeRobot's
``aggregate_stats`` does: min of mins, max of maxes, count-weighted mean, the pooled variance,
and count-weighted means of the quantiles (an approximation LeRobot makes too). Episode
quantiles here are exact (``numpy.quantile``), where LeRobot estimates them from histograms.

The types are LeRobot's: ``min`` and ``max`` keep the feature's own dtype (a bool feature's
are booleans, an int64 feature's integers, a float feature's doubles), ``count`` is an
integer and the rest are doubles (booleans count as 0 and 1), so that LeRobot's tools can
concatenate these stats with those of a dataset LeRobot wrote itself (its merge refuses to
mix a double ``min`` with a boolean one).
"""

from __future__ import annotations

from typing import Any

import numpy as np

QUANTILES = {"q01": 0.01, "q10": 0.10, "q50": 0.50, "q90": 0.90, "q99": 0.99}
STAT_NAMES = ("min", "max", "mean", "std", "count", *QUANTILES)

Stats = dict[str, np.ndarray]


def extreme_dtype(values: np.ndarray) -> np.dtype:
    """The dtype of a feature's ``min`` and ``max``: bool, int64 or float64, as LeRobot's."""
    if values.dtype == np.bool_:
        return np.dtype(np.bool_)
    if np.issubdtype(values.dtype, np.integer):
        return np.dtype(np.int64)
    return np.dtype(np.float64)


def feature_stats(values: np.ndarray) -> Stats:
    """The stats of one feature over one episode's frames (first axis: frames)."""
    raw = np.asarray(values).reshape(len(values), -1)
    x = raw.astype(np.float64)
    extreme = extreme_dtype(raw)
    stats: Stats = {
        "min": raw.min(axis=0).astype(extreme),
        "max": raw.max(axis=0).astype(extreme),
        "mean": x.mean(axis=0),
        "std": x.std(axis=0),
        "count": np.array([len(x)], dtype=np.int64),
    }
    for key, q in zip(QUANTILES, np.quantile(x, list(QUANTILES.values()), axis=0), strict=True):
        stats[key] = q
    return stats


class StatsAggregate:
    """The running aggregate of one feature's episode stats (bounded memory: a few arrays)."""

    def __init__(self) -> None:
        self.count = 0
        self.sums: dict[str, np.ndarray] = {}

    def add(self, stats: Stats) -> None:
        n = int(stats["count"][0])
        weighted = {
            "mean": stats["mean"] * n,
            "square": (stats["std"] ** 2 + stats["mean"] ** 2) * n,
            **{q: stats[q] * n for q in QUANTILES},
        }
        if not self.sums:
            self.sums = {"min": stats["min"].copy(), "max": stats["max"].copy(), **weighted}
        else:
            self.sums["min"] = np.minimum(self.sums["min"], stats["min"])
            self.sums["max"] = np.maximum(self.sums["max"], stats["max"])
            for key, value in weighted.items():
                self.sums[key] = self.sums[key] + value
        self.count += n

    def result(self) -> Stats:
        mean = self.sums["mean"] / self.count
        variance = np.maximum(self.sums["square"] / self.count - mean**2, 0.0)
        return {
            "min": self.sums["min"],
            "max": self.sums["max"],
            "mean": mean,
            "std": np.sqrt(variance),
            "count": np.array([self.count], dtype=np.int64),
            **{q: self.sums[q] / self.count for q in QUANTILES},
        }


def as_json(stats: dict[str, Stats]) -> dict[str, dict[str, list[Any]]]:
    return {
        feature: {name: values.tolist() for name, values in per_stat.items()}
        for feature, per_stat in stats.items()
    }
