import pytest


@pytest.fixture
def rubber():
    import sphimpact as si
    return si.ElasticMaterial(density=1000.0, youngs_modulus=2e6, poisson_ratio=0.3975)
