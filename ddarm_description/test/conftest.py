import numpy as np
import pytest

from ddarm_description import list_arms, load_arm


@pytest.fixture(params=list_arms())
def arm(request):
    return load_arm(request.param)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
