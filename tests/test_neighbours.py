"""neighbour_pairs (the solver's cell list) against brute force."""
import numpy as np
import pytest
from scipy.spatial.distance import pdist, squareform

import sphimpact as si


def brute(points, radius):
    d = squareform(pdist(points))
    i, j = np.nonzero(np.triu(d < radius, k=1))
    return set(zip(i.tolist(), j.tolist()))


def clustered(rng, n, dim):
    centres = rng.random((5, dim))
    return centres[rng.integers(0, 5, n)] + 0.01 * rng.standard_normal((n, dim))


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("layout", ["random", "clustered", "lattice"])
def test_equals_brute_force(dim, layout):
    rng = np.random.default_rng(dim * 10 + len(layout))
    if layout == "random":
        pts = rng.random((700, dim))
    elif layout == "clustered":
        pts = clustered(rng, 700, dim)
    else:
        pts = np.stack(np.meshgrid(*[np.arange(9 if dim == 3 else 25) * 0.1] * dim), -1).reshape(-1, dim)
    radius = {1: 0.01, 2: 0.05, 3: 0.12}[dim] if layout != "lattice" else 0.1000001 * 1.5
    got = si.neighbour_pairs(pts, radius)
    assert got.shape[1] == 2 and np.all(got[:, 0] < got[:, 1])
    assert set(map(tuple, got.tolist())) == brute(pts, radius)


def test_bad_input():
    with pytest.raises(ValueError, match="radius"):
        si.neighbour_pairs(np.zeros((3, 2)), -1.0)
    with pytest.raises(ValueError, match="shape"):
        si.neighbour_pairs(np.zeros((3, 4)), 1.0)
    with pytest.raises(ValueError, match="finite"):
        si.neighbour_pairs(np.array([[0.0, np.nan]]), 1.0)
