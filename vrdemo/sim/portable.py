"""Geometry that gives the same bits on every machine: float64 arithmetic in a fixed order.

numpy hands `@`, `np.dot`, `np.linalg.norm` of a vector, `np.cov` and `np.linalg.eigvalsh` to
the BLAS and LAPACK it was built with (OpenBLAS), which chooses its kernels for the CPU when it
loads; the kernels of two CPUs round the same sum differently (docs/reproducibility.md: the
AVX-512 kernel of a four-element dot product fuses its multiply-adds, the AVX2 kernel does not,
and that one bit in a quaternion's norm is why data/sample's episode 000000 was not
reproducible here). Everything the simulation loop computes, and every number written into an
episode, uses these functions instead: Python float operations, and numpy's element-wise
`+ - * /` and `sqrt`, each rounded once as IEEE 754 prescribes whatever the vector width of the
CPU, and numpy's sums (`sum`, `mean`), whose pairwise order is plain C in every build.

What stays machine-dependent is the C math library (`math.sin`, `math.acos`, ..., and
PyBullet's own calls of the same functions): see docs/reproducibility.md for that limit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def dot(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray) -> float:
    """a · b, summed from the first element to the last."""
    total = 0.0
    for x, y in zip(a, b, strict=True):
        total += float(x) * float(y)
    return total


def norm(a: Sequence[float] | np.ndarray) -> float:
    """The Euclidean length of a short vector."""
    return math.sqrt(dot(a, a))


def matrix_vector(matrix: np.ndarray, v: Sequence[float] | np.ndarray) -> np.ndarray:
    """matrix (3, 3) @ v (3,): the columns scaled and added left to right."""
    return matrix[:, 0] * float(v[0]) + matrix[:, 1] * float(v[1]) + matrix[:, 2] * float(v[2])


def rows_times(points: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """points (N, 3) @ matrix (3, 3): each row's three products added left to right."""
    return points[:, 0:1] * matrix[0] + points[:, 1:2] * matrix[1] + points[:, 2:3] * matrix[2]


def covariance(points: np.ndarray) -> np.ndarray:
    """The (3, 3) sample covariance of (N, 3) points (N >= 2), as `np.cov(points.T)`."""
    centred = points - points.mean(axis=0)
    scale = 1.0 / (len(points) - 1)
    cov = np.empty((3, 3))
    for i in range(3):
        for j in range(i, 3):
            cov[i, j] = cov[j, i] = float(np.sum(centred[:, i] * centred[:, j])) * scale
    return cov


def symmetric_eigenvalues(m: np.ndarray) -> tuple[float, float, float]:
    """The eigenvalues of a symmetric (3, 3) matrix, ascending (the trigonometric closed form:
    O. K. Smith, "Eigenvalues of a symmetric 3 × 3 matrix", CACM 4(4), 1961)."""
    off = float(m[0, 1]) ** 2 + float(m[0, 2]) ** 2 + float(m[1, 2]) ** 2
    diagonal = (float(m[0, 0]), float(m[1, 1]), float(m[2, 2]))
    if off == 0.0:
        low, mid, high = sorted(diagonal)
        return low, mid, high
    mean = (diagonal[0] + diagonal[1] + diagonal[2]) / 3.0
    spread = math.sqrt(((diagonal[0] - mean) ** 2 + (diagonal[1] - mean) ** 2
                        + (diagonal[2] - mean) ** 2 + 2.0 * off) / 6.0)  # fmt: skip
    b = (m - mean * np.eye(3)) / spread
    det = (
        float(b[0, 0]) * (float(b[1, 1]) * float(b[2, 2]) - float(b[1, 2]) * float(b[2, 1]))
        - float(b[0, 1]) * (float(b[1, 0]) * float(b[2, 2]) - float(b[1, 2]) * float(b[2, 0]))
        + float(b[0, 2]) * (float(b[1, 0]) * float(b[2, 1]) - float(b[1, 1]) * float(b[2, 0]))
    )
    angle = math.acos(min(1.0, max(-1.0, det / 2.0))) / 3.0
    high = mean + 2.0 * spread * math.cos(angle)
    low = mean + 2.0 * spread * math.cos(angle + 2.0 * math.pi / 3.0)
    # Sorted again: with two equal eigenvalues, rounding can put `low` a hair above the middle.
    low, middle, high = sorted((low, 3.0 * mean - high - low, high))
    return low, middle, high
