"""Shared fixtures: the SRS parameter set and its packed kernels' parameters."""

from __future__ import annotations

import pytest

from hydrohex.parameters import load_parameters, pack_mechanics


@pytest.fixture(scope="session")
def srs():
    return load_parameters("srs")


@pytest.fixture(scope="session")
def mech(srs):
    return pack_mechanics(srs)


@pytest.fixture(scope="session")
def legless(srs):
    return pack_mechanics(srs, legless=True)


def random_poses(mech, stroke, n, rng, scale=1.0):
    """Random poses inside the stroke (the library's rejection sampler)."""
    from hydrohex.mechanics import random_workspace_poses

    return random_workspace_poses(mech, stroke, n, rng, scale)
