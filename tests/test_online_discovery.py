"""Tests of discovery while watching (`learner.discovery.OnlineDiscovery`): after every episode
it says what `discover` says on the episodes so far, also when an earlier choice changes."""

from __future__ import annotations

import pytest

from demonstrators import record
from learner.discovery import DiscoveryConfig, OnlineDiscovery, discover
from learner.feature_noise import CameraNoise
from learner.loop import CANDIDATES
from learner.watcher import WatchConfig, watch_set

WATCH = WatchConfig()
DISCOVERY = DiscoveryConfig(variables=CANDIDATES)


@pytest.fixture(scope="module")
def traces():
    data = record("pass", 12, seed=0)
    return watch_set([e.observations for e in data.episodes()], WATCH, CameraNoise())


def test_each_online_decision_equals_discovery_on_the_episodes_so_far(traces) -> None:
    """12 passes added one at a time: after each, every round (scores, choice, spec, remarkable
    share) equals `discover` on the same prefix run from scratch. Over the sequence the first
    round's choice changes (measured: 3 different spaces) and so does the number of modules (2
    after 1-2 episodes, 1 from the 3rd to the 8th, 2 from the 9th), so kept and recounted later
    rounds are both exercised (a variant that never recounts differs at 10 of 12 decisions)."""
    online = OnlineDiscovery(WATCH, DISCOVERY, [], "pass")
    first_choices, counts = [], []
    for n, trace in enumerate(traces, start=1):
        online.add(trace)
        got = online.result()
        expected = discover(traces[:n], WATCH, DISCOVERY, [], "pass")
        assert len(got.rounds) == len(expected.rounds)
        for a, b in zip(got.rounds, expected.rounds, strict=True):
            assert a.scores == b.scores
            assert a.chosen == b.chosen and a.spec == b.spec
            assert a.remarkable_share == b.remarkable_share
        first_choices.append(got.rounds[0].chosen and got.rounds[0].chosen.space)
        counts.append(len(got.specs))
    assert len(online) == 12
    assert len(set(first_choices)) >= 2
    assert counts[-1] == 2 and min(counts) < 2


def test_a_decision_before_any_episode_is_refused() -> None:
    with pytest.raises(ValueError, match="at least one watched episode"):
        OnlineDiscovery(WATCH, DISCOVERY).result()
