import numpy as np
import pytest

from sphimpact import lattice


def test_rectangle_is_cell_centred_and_fills_the_area():
    p = lattice.rectangle(0.0, 0.2, -0.01, 0.01, 0.002)
    assert p.shape == (100 * 10, 2)
    assert np.isclose(p[:, 0].min(), 0.001) and np.isclose(p[:, 1].max(), 0.009)


def test_box():
    p = lattice.box(0, 1, 0, 2, 0, 3, 0.5)
    assert p.shape == (2 * 4 * 6, 3)


def test_extent_must_be_whole_number_of_dx():
    with pytest.raises(ValueError, match="whole number"):
        lattice.rectangle(0, 0.21, 0, 0.02, 0.002 * 1.03)
    with pytest.raises(ValueError, match="dx"):
        lattice.rectangle(0, 1, 0, 1, 0.0)
