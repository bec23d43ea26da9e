"""Shared fixtures of the reward tests: tasks' specs and sampled reward-input states.

Sampling a state builds a real task and steps it (~0.1 s); it is done once per session.
"""

from __future__ import annotations

import pytest

from roska.envs import make_task
from roska.reward.pipeline import sample_reward_state

NUM_ENVS = 16


@pytest.fixture(scope="session")
def humanoid_state():
    return sample_reward_state("humanoid", num_envs=NUM_ENVS, steps=20, seed=0)


@pytest.fixture(scope="session")
def ant_state():
    return sample_reward_state("ant", num_envs=NUM_ENVS, steps=20, seed=0)


@pytest.fixture(scope="session")
def humanoid_spec():
    task = make_task("humanoid", num_envs=1)
    yield task.reward_state_spec
    task.close()


@pytest.fixture(scope="session")
def ant_spec():
    task = make_task("ant", num_envs=1)
    yield task.reward_state_spec
    task.close()


@pytest.fixture(scope="session")
def states(humanoid_state, ant_state):
    return {"humanoid": humanoid_state, "ant": ant_state}


@pytest.fixture(scope="session")
def specs(humanoid_spec, ant_spec):
    return {"humanoid": humanoid_spec, "ant": ant_spec}
