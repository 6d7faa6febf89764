"""Tests of discovery while watching (`learner.discovery.selection.OnlineDiscovery`): after every
episode it says what `discover` says on the episodes so far, also when an earlier choice changes."""

from __future__ import annotations

import numpy as np
import pytest

from demonstrators import record
from learner.discovery import CANDIDATES, DiscoveryConfig, OnlineDiscovery, discover
from learner.discovery.arrivals import EpisodeBins
from learner.discovery.binning import CandidateSpaces
from learner.discovery.goal_search import locate
from learner.observe.feature_noise import CameraNoise
from learner.observe.features import feature_index
from learner.observe.watcher import WatchConfig, watch_set
from tests.learner.discovery.reference_counts import (
    circular_surrogates,
    histograms,
    mi_by_entropies,
)

WATCH = WatchConfig()
DISCOVERY = DiscoveryConfig(variables=CANDIDATES)


@pytest.fixture(scope="module")
def traces():
    data = record("pass", 12, seed=0)
    return watch_set([e.observations for e in data.episodes()], WATCH, CameraNoise())


def test_each_online_decision_equals_discovery_on_the_episodes_so_far(traces) -> None:
    """12 passes added one at a time: after each, every round (scores, choice, spec, remarkable
    share) equals `discover` on the same prefix run from scratch. Over the sequence the first
    round's choice changes (measured: 5 different spaces) and so does the number of modules
    (measured: 2 to 4), so kept and recomputed later rounds are both exercised."""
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
    assert len(set(counts)) >= 2


def test_the_first_round_scores_equal_the_per_space_definition(traces) -> None:
    """Round 1 over the 12 passes: every space's goal, raw, chance and corrected information
    equals a direct computation space by space over the concatenated counted samples (those in
    which the demonstrator acts): the goal located from the labelled arrivals
    (`learner.discovery.goal_search.locate`, tested there), the 2-bin table "in the goal or
    not" x "labelled arrival" by one bincount, the entropy formula, surrogates rolled per
    episode, to 1e-12 nats; spaces without a labelled arrival are left out, the rest sorted
    best first."""
    online = OnlineDiscovery(WATCH, DISCOVERY)
    for trace in traces:
        online.add(trace)
    scores = online.result().rounds[0].scores
    got = {s.space: s for s in scores}
    spaces = CandidateSpaces(DISCOVERY.variables, DISCOVERY.max_size)
    episodes = [EpisodeBins(t, spaces, WATCH, t.remarkable([], WATCH)) for t in traces]
    labels = np.concatenate(
        [t.remarkable([], WATCH)[e.counted] for t, e in zip(traces, episodes, strict=True)]
    )
    starts = np.concatenate([[0], np.cumsum([e.counted.sum() for e in episodes])])
    rng = np.random.default_rng(DISCOVERY.seed)
    shifted = circular_surrogates(labels, starts, DISCOVERY.surrogates, rng)
    features = np.concatenate([e.features[e.counted] for e in episodes])
    noise = np.concatenate([e.noise[e.counted] for e in episodes])
    episode = np.concatenate([np.full(e.counted.sum(), i) for i, e in enumerate(episodes)])
    for s, space in enumerate(spaces.spaces):
        observed = np.concatenate([e.observed[s][e.counted] for e in episodes])
        countable = np.concatenate([e.countable[s][e.counted] for e in episodes])
        y = labels & countable
        if not y.any():
            assert space not in got
            continue
        cols = [feature_index(n) for n in space]
        goal = locate(space, features[y][:, cols], episode[y], len(traces), noise[y][:, cols])
        joint = np.where(observed, np.where(goal.contains(features), 0, 1), -1)
        h1, h2 = histograms(joint, y, 2)
        raw = mi_by_entropies(h1, h2)
        chance = [mi_by_entropies(h1, histograms(joint, r & countable, 2)[1]) for r in shifted]
        baseline = np.mean(chance) + DISCOVERY.spread * np.std(chance)
        score = got[space]
        assert score.goal == goal
        assert score.raw == pytest.approx(raw, abs=1e-12)
        assert score.chance == pytest.approx(baseline, abs=1e-12)
        assert score.corrected == pytest.approx(raw - baseline, abs=1e-12)
    assert [s.corrected for s in scores] == sorted((s.corrected for s in scores), reverse=True)
    assert len(scores) > 100 and scores[0].corrected > 0.01


def test_a_decision_before_any_episode_is_refused() -> None:
    with pytest.raises(ValueError, match="at least one watched episode"):
        OnlineDiscovery(WATCH, DISCOVERY).result()


def test_a_later_decision_reuses_the_goals_located_from_unchanged_arrivals(
    traces, monkeypatch
) -> None:
    """After one more pass that changes no round's choice, many spaces have the arrivals they
    had: the decision locates only the goals of spaces whose arrivals changed (measured: 464,
    against 1,263 for the decision before it) and says what `discover` says (above). A pass
    that changes an earlier round's choice recounts the later rounds (the 12th here: 984 of
    1,260)."""
    from learner.discovery import space_scores

    calls = []
    real = space_scores._located
    monkeypatch.setattr(
        space_scores, "_located", lambda *args: calls.append(len(args[2])) or real(*args)
    )
    online = OnlineDiscovery(WATCH, DISCOVERY, [], "pass")
    for trace in traces[:9]:
        online.add(trace)
    before = online.result()
    first = sum(calls)
    online.add(traces[9])
    after = online.result()
    spaces = [[s.provenance["space"] for s in r.specs] for r in (before, after)]
    assert spaces[0] == spaces[1]
    assert 0 < sum(calls) - first < 0.75 * first
