"""Backstepping kernels: boundary conditions, kernel PDEs, convergence, inverse transform."""

from __future__ import annotations

import numpy as np
import pytest

from estimators.reconstruction.kernels import delay_kernels, section_kernels
from scenario_helpers import paper_well

PIPE = paper_well().sections[0]


def _kernels(cells: int = 200, damping: float = PIPE.damping):
    return section_kernels(PIPE.length, PIPE.wave_speed, damping, cells)


def _pq(kernels) -> tuple[np.ndarray, np.ndarray]:
    rate = kernels.damping / kernels.wave_speed
    y = kernels.step * np.arange(kernels.cells + 1)
    return 0.5 * rate * np.exp(-rate * y), 0.5 * rate * np.exp(rate * y)


def test_boundary_conditions_hold_exactly() -> None:
    k = _kernels()
    p, q = _pq(k)
    np.testing.assert_array_equal(k.kuu[:, 0], 0.0)
    np.testing.assert_array_equal(k.kzz[:, 0], 0.0)
    np.testing.assert_allclose(np.diag(k.kuz), q / 2, rtol=1e-14)
    np.testing.assert_allclose(np.diag(k.kzu), -p / 2, rtol=1e-14)


def test_kernel_pdes_hold_to_second_order() -> None:
    """Central differences along the characteristics: residuals < 1e-4 of the source terms."""
    k = _kernels()
    p, q = _pq(k)
    dy = k.step
    i, j = np.meshgrid(np.arange(1, k.cells), np.arange(1, k.cells), indexing="ij")
    inside = j + 1 <= i - 1  # all four neighbours in the triangle
    i, j = i[inside], j[inside]

    def along_diagonal(a):  # a_x + a_y
        return (a[i + 1, j + 1] - a[i - 1, j - 1]) / (2 * dy)

    def along_antidiagonal(a):  # a_x - a_y
        return (a[i + 1, j - 1] - a[i - 1, j + 1]) / (2 * dy)

    residuals = {
        "Kuu": along_diagonal(k.kuu) - p[j] * k.kuz[i, j],
        "Kuz": along_antidiagonal(k.kuz) - q[j] * k.kuu[i, j],
        "Kzu": along_antidiagonal(k.kzu) + p[j] * k.kzz[i, j],
        "Kzz": along_diagonal(k.kzz) + q[j] * k.kzu[i, j],
    }
    scale = np.max(p) * np.max(np.abs(k.kuz))
    for name, residual in residuals.items():
        assert np.max(np.abs(residual)) < 1e-4 * scale, name


def test_kernels_converge_at_second_order() -> None:
    """Successive differences at (Delta, 0.4 Delta) shrink by 4 per halving of the grid."""
    grids = [_kernels(cells, damping=5.0) for cells in (50, 100, 200, 400)]
    for name in ("kuu", "kuz", "kzu", "kzz"):
        values = [getattr(k, name)[-1, 2 * k.cells // 5] for k in grids]
        errors = np.abs(np.diff(values))
        np.testing.assert_allclose(errors[:-1] / errors[1:], 4.0, rtol=0.02, err_msg=name)


def test_fixed_point_converges_in_a_few_sweeps() -> None:
    for section in paper_well().sections:
        k = section_kernels(section.length, section.wave_speed, section.damping, 100)
        assert k.iterations <= 20


def test_undamped_kernels_vanish() -> None:
    k = _kernels(damping=0.0)
    for kernel in (k.kuu, k.kuz, k.kzu, k.kzz, k.inverse_row):
        np.testing.assert_array_equal(kernel, 0.0)
    delayed, advanced = delay_kernels(k)
    np.testing.assert_array_equal(delayed, 0.0)
    np.testing.assert_array_equal(advanced, 0.0)


def test_inverse_row_inverts_the_discrete_transform() -> None:
    """[u; z](Delta) = Gamma(Delta) + int L(Delta, y) Gamma(y) dy after Gamma = (I + K) [u; z], trapezoid rule."""
    k = _kernels(cells=60, damping=5.0)  # strong damping so that the kernels matter
    n, dy = k.cells, k.step
    weights = np.full(n + 1, dy)
    weights[[0, -1]] = 0.5 * dy
    kernel = np.array([[k.kuu, k.kuz], [k.kzu, k.kzz]])
    state = np.random.default_rng(0).normal(size=(2, n + 1))
    gamma = state.copy()
    for i in range(1, n + 1):
        w = weights[: i + 1].copy()
        w[-1] = 0.5 * dy
        gamma[:, i] += np.einsum("abj,bj,j->a", kernel[:, :, i, : i + 1], state[:, : i + 1], w)
    recovered = gamma[:, n] + np.einsum("abj,bj,j->a", k.inverse_row, gamma, weights)
    np.testing.assert_allclose(recovered, state[:, n], rtol=1e-12)


def test_too_coarse_grid_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"cells = 1 is out of range: allowed an integer >= 2"):
        _kernels(cells=1)
