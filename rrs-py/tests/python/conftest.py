"""Shared fixtures: seeded reward streams, random and recorded from a real Hopper-v5."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(scope="session")
def hopper_rewards():
    """1,000 rewards of Hopper-v5 under a seeded uniform random policy (episodes restart)."""
    gym = pytest.importorskip("gymnasium")
    env = gym.make("Hopper-v5")
    env.action_space.seed(7)
    env.reset(seed=7)
    rewards = []
    for _ in range(1000):
        _, r, terminated, truncated, _ = env.step(env.action_space.sample())
        rewards.append(r)
        if terminated or truncated:
            env.reset()
    env.close()
    return np.array(rewards)


@pytest.fixture(scope="session")
def random_rewards():
    """Seeded random rewards: a normal stream with an offset, spikes and a regime shift."""
    rng = np.random.default_rng(20261217)
    r = rng.normal(2.0, 1.5, 600)
    r[::97] *= 25.0
    r[400:] -= 8.0
    return r
