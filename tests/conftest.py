"""Shared fixtures: the paper's arm and seeded random states."""

import numpy as np
import pytest

from cartesian_smc import paper_arm


@pytest.fixture(scope="session")
def arm():
    """The Table 1 arm, gravity normal to the plane (the default)."""
    return paper_arm()


def random_states(n, count=50, seed=0, scale=2.0):
    """Seeded random (q, v, a) triples, each of shape (n,)."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield (
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(-scale, scale, n),
            rng.uniform(-scale, scale, n),
        )
