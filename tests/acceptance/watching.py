"""The acceptance files' shared watching: recorded demonstrations watched online, through the
path that ``msl-learn run`` and ``msl-learn discover`` take (the `Watcher` per sample, a
decision after every episode: `learner.discovery.watch`)."""

from __future__ import annotations

from functools import cache

from demonstrators import DemonstrationSet, record
from learner.discovery import DiscoveryConfig, watch
from learner.observe import CameraNoise, WatchConfig

WATCH = WatchConfig()
DISCOVERY = DiscoveryConfig()


@cache
def recorded(behavior: str, seed: int) -> DemonstrationSet:
    """41 demonstrations of `behavior` recorded at `seed` (once per test process)."""
    return record(behavior, 41, seed=seed)


def watched_online(behavior: str, seed: int):
    """41 demonstrations of `behavior` recorded at `seed`, watched with an empty repertoire."""
    return watch(recorded(behavior, seed), [], WATCH, DISCOVERY, CameraNoise())
