"""Kernel moments through the public API: integral of W = 1, of grad W = 0, of x (x) grad W = -I,
zero beyond the support, for every kernel in 1D, 2D and 3D (numerical quadrature on a lattice)."""
import itertools

import numpy as np
import pytest

import sphimpact as si


def lattice(dim, support, dq):
    n = int(np.ceil(support / dq)) + 1
    axis = (np.arange(-n, n + 1) + 0.31) * dq  # off-centre so symmetry does not hide errors
    grids = np.meshgrid(*([axis] * dim), indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


@pytest.mark.parametrize("name,dim", list(itertools.product(si.kernels.KERNEL_NAMES, (1, 2, 3))))
def test_moments(name, dim):
    k = si.kernel(name, dim)
    h = 0.7
    dq = (0.01 if dim < 3 else 0.04) * h
    x = lattice(dim, k.support * h, dq)
    r = np.linalg.norm(x, axis=1)
    vol = dq**dim
    W = k.W(r, h)
    g = np.where(r > 0, k.dW(r, h) / np.where(r > 0, r, 1), 0.0)
    grad = g[:, None] * x
    tol = 2e-4 if dim < 3 else 3e-3
    assert abs(W.sum() * vol - 1.0) < tol
    np.testing.assert_allclose(grad.sum(axis=0) * vol, 0.0, atol=tol / h)
    second = np.einsum("ia,ib->ab", x, grad) * vol
    np.testing.assert_allclose(second, -np.eye(dim), atol=tol)


@pytest.mark.parametrize("name", si.kernels.KERNEL_NAMES)
def test_compact_support_and_derivative(name):
    k = si.kernel(name, 2)
    h = 0.01
    r = np.array([k.support * h, 1.01 * k.support * h, 10 * h])
    assert np.all(k.W(r, h) == 0) and np.all(k.dW(r, h) == 0)
    q = np.linspace(0.05, k.support - 0.05, 40) * h
    eps = 1e-9
    np.testing.assert_allclose(k.dW(q, h), (k.W(q + eps, h) - k.W(q - eps, h)) / (2 * eps), rtol=1e-5, atol=1e-2)


def test_bad_kernel_input():
    with pytest.raises(ValueError, match="unknown name"):
        si.kernel("gaussian", 2)
    with pytest.raises(ValueError, match="dim"):
        si.kernel("cubic_spline", 4)
