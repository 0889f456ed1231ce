"""Shared fixtures: the catalogue's 25 cm motor (App. B's 9 pole pairs) and its sensor chain."""
from __future__ import annotations

import estimator_synthetic as synthetic
import pytest

from ddarm_description.motors import load_catalogue


@pytest.fixture(scope="session")
def catalogue():
    return load_catalogue()


@pytest.fixture(scope="session")
def motor(catalogue):
    return catalogue.motor("bl25")


@pytest.fixture(scope="session")
def sensors(catalogue):
    return catalogue.sensors


@pytest.fixture(scope="session")
def chain(motor, sensors):
    return synthetic.Chain(motor, sensors)
