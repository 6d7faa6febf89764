"""The scripted demonstrators do what they are for, and the policy registry finds policies.

Behaviour facts are measured on 100 seeded episodes per behaviour (``record(..., seed=0)``, the
default sensor noise, no goalkeeper) and state the documented targets: passes stopped at the
receiver in >= 95 of 100, shots in the goal in >= 90 of 100, phases in the order documented in
`demonstrators.kicking`, and 41 demonstrations that are 41 different trajectories.
"""

import itertools
import re

import numpy as np
import pytest

import demonstrators.policy as policy_module
from demonstrators import (
    IdlePolicy,
    PassPolicy,
    Policy,
    PolicyError,
    ReceivePolicy,
    ShootPolicy,
    UserPolicy,
    WatchPolicy,
    make_policy,
    record,
    register_policy,
    registered_policies,
)
from msl_env import state_layout

TRIALS = 100
FALLBACKS = {("turn", "approach"), ("kick", "approach")}
"""The documented re-entries: turn and kick go back to approach when the ball got away."""
FORWARD = {
    "pass": {("wait", "approach"), ("approach", "turn"), ("turn", "dribble")}
    | {("dribble", "kick"), ("kick", "after")},
    "shoot": {("wait", "approach"), ("approach", "turn"), ("turn", "kick"), ("kick", "after")},
}


class StandStill:
    """The smallest policy: one phase, never moves (found as ``<this module>:StandStill``)."""

    phases = ("still",)

    def __init__(self, agent: str):
        self.agent = agent
        self.phase = "still"

    def reset(self, seed=None):
        self.phase = "still"

    def act(self, observation):
        return np.zeros(4, dtype=np.float32)


class Mute:
    """Has a phase and reset but no act: not a policy."""

    phases = ("mute",)

    def __init__(self, agent: str):
        self.phase = "mute"

    def reset(self, seed=None):
        pass


@pytest.fixture(scope="module")
def passes():
    return record("pass", TRIALS, seed=0)


@pytest.fixture(scope="module")
def shots():
    return record("shoot", TRIALS, seed=0)


def _runs(labels: list[str]) -> list[str]:
    """The phases in the order they were entered (consecutive repeats collapsed)."""
    return [p for k, p in enumerate(labels) if k == 0 or p != labels[k - 1]]


# ------------------------------------------------------------------------------- behaviours
def test_passes_are_stopped_at_the_receiver(passes):
    """>= 95 of 100 passes end with the receiver controlling the ball after the passer's kick
    (the env's pass `success`; measured: 100 of 100), the receiver then in its `control` phase."""
    assert passes.n_episodes == TRIALS
    assert passes.success.sum() >= 95
    for i in np.flatnonzero(passes.success):
        assert passes.phase_labels("receiver", int(i))[-1] == "control"


def test_shots_enter_the_goal(shots):
    """>= 90 of 100 shots cross the goal line between the posts (measured: 93 of 100; the misses
    hit a post)."""
    goal = shots.metadata["event_names"].index("goal")
    assert shots.success.sum() >= 90
    assert np.array_equal(shots.success, [e.events[-1, goal] for e in shots.episodes()])


@pytest.mark.parametrize("behavior", ["pass", "shoot"])
def test_phases_follow_the_documented_order(behavior, passes, shots):
    """Every one of 100 episodes starts in `wait` and moves only forward through the documented
    phases (pass: wait, approach, turn, dribble, kick, after; shoot without dribble), except the
    documented fall-backs to approach, which happen in <= 5 of 100 (measured: 0); an episode
    without a fall-back visits every phase exactly once."""
    data = passes if behavior == "pass" else shots
    phases = list((PassPolicy if behavior == "pass" else ShootPolicy).phases)
    assert data.metadata["phase_names"]["passer"] == phases
    fallbacks = 0
    for i in range(data.n_episodes):
        runs = _runs(data.phase_labels("passer", i))
        steps = set(itertools.pairwise(runs))
        assert runs[0] == "wait", (i, runs)
        assert steps <= FORWARD[behavior] | FALLBACKS, (i, runs)
        fallbacks += len(steps & FALLBACKS)
        if not steps & FALLBACKS:
            assert runs == phases, (i, runs)
    assert fallbacks <= 5


@pytest.mark.parametrize("behavior", ["pass", "shoot"])
def test_one_kick_per_episode_from_the_kick_phase(behavior, passes, shots):
    """In each of 100 episodes the ball is kicked exactly once, by a step the passer took in its
    `kick` phase (sample t's events come from the step taken at sample t - 1)."""
    data = passes if behavior == "pass" else shots
    kicked = data.metadata["event_names"].index("ball_kicked")
    for i, episode in enumerate(data.episodes()):
        kicks = np.flatnonzero(episode.events[:, kicked])
        assert len(kicks) == 1, (i, kicks)
        assert data.phase_labels("passer", i)[kicks[0] - 1] == "kick"


def test_41_demonstrations_are_41_different_trajectories(passes):
    """The first 41 passes (the set `msl-learn observe` records by default) differ pairwise by
    >= 1 m somewhere in their true states (measured: >= 2.68 m), have 25 or more different
    lengths spanning >= 50 samples (measured: 30 lengths, 105-167 samples), and reach peak
    approach speeds spread over >= 0.6 m/s (measured: 1.23-1.99 m/s; styles draw 1.2-2.0 m/s)."""
    episodes = [passes.episode(i) for i in range(41)]
    for a, b in itertools.combinations(episodes, 2):
        n = min(len(a), len(b))
        assert np.abs(a.states[:n] - b.states[:n]).max() >= 1.0
    lengths = np.array([len(e) for e in episodes])
    assert len(set(lengths.tolist())) >= 25
    assert lengths.max() - lengths.min() >= 50
    named = state_layout()
    approach = passes.metadata["phase_names"]["passer"].index("approach")
    peaks = []
    for e in episodes:
        speed = np.hypot(named.get(e.states, "passer.vx"), named.get(e.states, "passer.vy"))
        peaks.append(speed[e.phases["passer"] == approach].max())
    assert max(peaks) - min(peaks) >= 0.6


# ------------------------------------------------------------------------------- registry
@pytest.mark.parametrize(
    ("name", "agent", "cls"),
    [
        ("pass", "passer", PassPolicy),
        ("shoot", "passer", ShootPolicy),
        ("receive", "receiver", ReceivePolicy),
        ("watch", "observer", WatchPolicy),
        ("idle", "receiver", IdlePolicy),
    ],
)
def test_registered_names_make_their_policies(name, agent, cls):
    """The five documented names are registered and make policies whose phase is one of their
    phases."""
    assert name in registered_policies()
    policy = make_policy(name, agent)
    assert type(policy) is cls
    assert isinstance(policy, Policy)
    assert policy.phase in policy.phases


def test_an_import_path_makes_a_users_policy():
    """``module:Class`` imports the class and calls it with the agent; the user's object is
    wrapped so that every call into it is guarded."""
    policy = make_policy(f"{__name__}:StandStill", "passer")
    assert isinstance(policy, UserPolicy) and isinstance(policy, Policy)
    assert isinstance(policy.policy, StandStill)
    assert policy.policy.agent == "passer"


def test_a_registered_factory_is_found_by_name(monkeypatch):
    """`register_policy` makes a new name usable (on a copy of the registry, left as found)."""
    monkeypatch.setattr(policy_module, "_REGISTRY", dict(policy_module._REGISTRY))
    register_policy("stand-still", StandStill)
    assert "stand-still" in registered_policies()
    assert isinstance(make_policy("stand-still", "observer").policy, StandStill)


@pytest.mark.parametrize(
    "name",
    ["dribble", "no_such_module_xyz:Policy", f"{__name__}:NoSuchClass", "json:"],
    ids=["unknown-name", "missing-module", "missing-class", "empty-class"],
)
def test_bad_policy_names_raise_value_error_naming_them(name):
    with pytest.raises(ValueError, match=re.escape(repr(name))):
        make_policy(name, "passer")


def test_unknown_agent_raises_value_error():
    with pytest.raises(ValueError, match="'goalkeeper'"):
        make_policy("pass", "goalkeeper")


@pytest.mark.parametrize("name", [f"{__name__}:Mute", "stand-in"])
def test_an_object_lacking_the_protocol_raises_a_policy_error(name, monkeypatch):
    """A class without `act` (by import path) or a factory returning a plain object."""
    monkeypatch.setattr(policy_module, "_REGISTRY", dict(policy_module._REGISTRY))
    register_policy("stand-in", lambda agent: object())
    with pytest.raises(PolicyError, match=re.escape(repr(name)) + ".*no act"):
        make_policy(name, "passer")
