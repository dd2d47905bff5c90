"""vrdemo.sim.portable: numpy's results without its BLAS, summed in a fixed order."""

from __future__ import annotations

import numpy as np
import pytest

from vrdemo.sim import portable


def test_dot_sums_from_first_to_last() -> None:
    # In this order 1e16 + 1 rounds back to 1e16; a kernel that adds pairs first gets 2.
    assert portable.dot([1e16, 1.0, -1e16, 1.0], [1.0, 1.0, 1.0, 1.0]) == 1.0
    assert portable.norm(np.array([3.0, 4.0])) == 5.0
    with pytest.raises(ValueError):
        portable.dot([1.0, 2.0], [1.0])


def test_products_agree_with_numpy() -> None:
    rng = np.random.default_rng(3)
    for _ in range(200):
        matrix, v, points = rng.normal(size=(3, 3)), rng.normal(size=3), rng.normal(size=(40, 3))
        assert np.allclose(portable.matrix_vector(matrix, v), matrix @ v, rtol=0, atol=1e-15)
        assert np.allclose(portable.rows_times(points, matrix), points @ matrix, atol=1e-15)
        assert abs(portable.dot(v, points[0]) - float(v @ points[0])) <= 1e-15


def test_covariance_and_eigenvalues_agree_with_lapack() -> None:
    rng = np.random.default_rng(4)
    for _ in range(200):
        points = rng.normal(size=(30, 3)) * rng.uniform(0.001, 1.0, size=3)
        cov = portable.covariance(points)
        assert np.allclose(cov, np.cov(points.T), rtol=1e-12, atol=0)
        ours, lapack = np.array(portable.symmetric_eigenvalues(cov)), np.linalg.eigvalsh(cov)
        assert np.allclose(ours, lapack, rtol=0, atol=1e-12 * lapack[-1])


@pytest.mark.parametrize(
    ("matrix", "expected"),
    [
        (np.diag([3.0, 1.0, 2.0]), (1.0, 2.0, 3.0)),
        (np.eye(3) * 2.0, (2.0, 2.0, 2.0)),
        (np.array([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 1.0]]), (1.0, 1.0, 3.0)),
    ],
)
def test_eigenvalues_of_repeated_and_diagonal_cases_stay_ordered(
    matrix: np.ndarray, expected: tuple[float, float, float]
) -> None:
    values = portable.symmetric_eigenvalues(matrix)
    assert list(values) == sorted(values)
    assert np.allclose(values, expected, atol=1e-12)
