"""Shared fixtures: the repository root, the JVRC-1 URDF of the model cache, seeded random states."""

from pathlib import Path

import numpy as np
import pytest

import mrqp

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def jvrc1_path():
    return str(mrqp.Model.cached_urdf_path("jvrc1"))


def random_state(model, rng):
    """A configuration (seeded through mrqp.seed), a velocity and an acceleration from `rng`."""
    mrqp.seed(int(rng.integers(0, 2**63)))
    q = mrqp.randomConfiguration(model)
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv)
