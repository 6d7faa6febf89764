"""Watching and discovery take whatever a user brings, and the online path agrees with the batch.

Hypothesis generates demonstrator policies (random waypoints, stops, turns in place, kicks, in
every scenario, from a single sample per episode to a few seconds) and recorded-looking data
sets the env could never produce (objects that are never seen or flicker in and out of view,
robots that never move, one-sample episodes). On each, the online path that ``msl-learn run``
and ``msl-learn discover`` take (`learner.discovery.watch`: the `Watcher` per sample, a decision
after every episode) and the batch path (`watch_set` then `discover`) must both finish, give the
same specs, and say why when nothing is warranted; the result inference and the segmentation
score must finish too.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from demonstrators import DemonstrationSet, record, register_policy
from learner.discovery import DiscoveryConfig, discover, infer_result, score_set, watch
from learner.observe import CameraNoise, WatchConfig, watch_set
from msl_env import observation_layout

WATCH, DISCOVERY = WatchConfig(), DiscoveryConfig()
SEGMENTS = st.tuples(
    st.sampled_from(["move", "stop", "turn", "kick"]),
    st.integers(1, 40),
    st.tuples(*[st.floats(-1, 1)] * 3),
)


class Scripted:
    """A demonstrator that plays a fixed list of segments, then stands still."""

    phases = ("move", "stop", "turn", "kick", "done")
    script: tuple = ()

    def __init__(self, agent: str):
        self.reset()

    def reset(self, seed=None):
        self.t, self.phase = 0, "done"

    def act(self, observation):
        self.t += 1
        end = 0
        for kind, length, (vx, vy, turn) in self.script:
            end += length
            if self.t <= end:
                self.phase = kind
                return {
                    "move": np.array([vx, vy, 0.3 * turn, -1.0], np.float32),
                    "stop": np.zeros(4, np.float32),
                    "turn": np.array([0.0, 0.0, turn, -1.0], np.float32),
                    "kick": np.array([0.2, 0.0, 0.0, 1.0], np.float32),
                }[kind]
        self.phase = "done"
        return np.zeros(4, np.float32)


def check(data: DemonstrationSet) -> None:
    """Both paths finish and agree; every other step of discovery finishes."""
    online = watch(data, [], WATCH, DISCOVERY, CameraNoise())
    assert len(online.decisions) == data.n_episodes
    traces = watch_set([e.observations for e in data.episodes()], WATCH, CameraNoise())
    batch = discover(traces, WATCH, DISCOVERY, [], data.behavior)
    assert [s.to_json() for s in online.found.specs] == [s.to_json() for s in batch.specs]
    assert online.found.reason == batch.reason
    assert online.found.specs or online.found.reason
    for a, b in zip(online.traces, traces, strict=True):
        np.testing.assert_allclose(a.A, b.A, atol=1e-9)
    infer_result(online.traces, DISCOVERY, data.behavior)
    score_set(data, online.traces, [], WATCH)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    script=st.lists(SEGMENTS, min_size=1, max_size=5),
    scenario=st.sampled_from(["pass", "shoot", "free"]),
    episodes=st.integers(1, 3),
    cycles=st.integers(1, 120),
    seed=st.integers(0, 2**16),
)
def test_any_scripted_demonstrator(script, scenario, episodes, cycles, seed) -> None:
    Scripted.script = tuple(script)
    register_policy("scripted-by-hypothesis", Scripted)
    data = record(
        "any",
        episodes,
        seed=seed,
        demonstrator="scripted-by-hypothesis",
        scenario=scenario,
        max_cycles=cycles,
    )
    check(data)


LAYOUT = observation_layout("observer")
TEMPLATE = record("pass", 1, seed=0, max_cycles=2)


@settings(max_examples=40, deadline=None)
@given(
    lengths=st.lists(st.integers(1, 60), min_size=1, max_size=4),
    seen=st.floats(0, 1),
    still=st.booleans(),
    seed=st.integers(0, 2**16),
)
def test_any_recorded_looking_data(lengths, seen, still, seed) -> None:
    """Random camera readings: every object seen with probability `seen` per sample (0: never),
    distances and bearings anywhere, or one frozen reading throughout (`still`)."""
    rng = np.random.default_rng(seed)
    n = int(sum(lengths))
    obs = np.empty((n, LAYOUT.size), np.float32)
    for i, name in enumerate(LAYOUT.names):
        if name.endswith("visible"):
            obs[:, i] = rng.random(n) < seen
        elif name.endswith("distance"):
            obs[:, i] = rng.uniform(0, 10, n)
        elif name.endswith(("bearing", "heading")):
            obs[:, i] = rng.uniform(-np.pi, np.pi, n)
        else:
            obs[:, i] = rng.normal(0, 1, n)
    if still:
        obs[:] = obs[0]
    data = DemonstrationSet(
        observations=obs,
        states=np.zeros((n, TEMPLATE.states.shape[1]), np.float32),
        phases={a: np.zeros(n, np.int16) for a in TEMPLATE.phases},
        events=np.zeros((n, TEMPLATE.events.shape[1]), bool),
        starts=np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
        env_seeds=np.zeros(len(lengths), np.int64),
        policy_seeds=np.zeros(len(lengths), np.int64),
        success=np.zeros(len(lengths), bool),
        metadata={**TEMPLATE.metadata, "behavior": "any"},
    )
    check(data)
