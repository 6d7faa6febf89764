"""Shared fixtures of the tests (and headless settings for every test).

pygame and matplotlib read their backend from the environment when first imported, so the two
variables are set before anything else is imported.
"""

import os

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ["MPLBACKEND"] = "Agg"

import numpy as np
import pytest

from msl_env import soccer_v0


@pytest.fixture
def make_env():
    """Factory of parallel envs for controlled experiments: defaults to the `free` scenario (it
    never terminates), noise off and no practical truncation; every env is closed afterwards."""
    made = []

    def make(scenario: str = "free", noise: bool = False, max_cycles: int = 100_000, **kwargs):
        env = soccer_v0.parallel_env(
            scenario=scenario, noise=noise, max_cycles=max_cycles, **kwargs
        )
        made.append(env)
        return env

    yield make
    for env in made:
        env.close()


@pytest.fixture
def still():
    """`still(env, **overrides)`: zero actions for every live agent, with some replaced."""

    def actions(env, **overrides):
        step = {agent: np.zeros(4, dtype=np.float32) for agent in env.agents}
        step.update({a: np.asarray(v, dtype=np.float32) for a, v in overrides.items()})
        return step

    return actions


@pytest.fixture(scope="session")
def watched():
    """`watched(behavior, seed)`: 41 recorded demonstrations and their watched traces (default
    watch configuration and camera noise), each computed once per test session."""
    from functools import cache

    from demonstrators import record
    from learner.observe.feature_noise import CameraNoise
    from learner.observe.watcher import WatchConfig, watch_set

    @cache
    def watch(behavior: str, seed: int):
        data = record(behavior, 41, seed=seed)
        episodes = [ep.observations for ep in data.episodes()]
        return data, watch_set(episodes, WatchConfig(), CameraNoise())

    return watch


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory):
    """`msl-learn run --quick` (12 demonstrations per behaviour, tiny budgets, no GIFs), made
    once per test session; tests only read it."""
    from learner.cli import main

    out = tmp_path_factory.mktemp("runs") / "quick"
    assert main(["run", "--quick", "--out", str(out)]) == 0
    return out
