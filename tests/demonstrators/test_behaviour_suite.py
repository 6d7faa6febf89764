"""The behaviour suite beyond the paper: receive, avoid, mark and clear, scripted.

Measured on 100 seeded episodes per behaviour (``record(b, 100, seed=0)``, default noise): each
succeeds by its scenario's rule (`msl_env.scenarios`) in >= 90 of 100 (measured: 100 of 100
each), moves through its documented phases in order, starts with a 0.5-1 s wait, and its 41
demonstrations are 41 different trajectories.
"""

import itertools

import numpy as np
import pytest

from demonstrators import (
    AvoidPolicy,
    ClearPolicy,
    InterceptPolicy,
    MarkPolicy,
    Policy,
    make_policy,
    record,
    registered_policies,
)
from demonstrators.recorder import DEFAULT_CAST
from msl_env import state_layout

TRIALS = 100
BEHAVIORS = {
    "receive": InterceptPolicy,
    "avoid": AvoidPolicy,
    "mark": MarkPolicy,
    "clear": ClearPolicy,
}
FALLBACKS = {"clear": {("turn", "approach"), ("kick", "approach")}}
"""The documented re-entries (the clear's turn and kick go back to approach if the ball got
away); the other behaviours never go back."""


@pytest.fixture(scope="module", params=sorted(BEHAVIORS))
def recorded(request):
    return request.param, record(request.param, TRIALS, seed=0)


def _runs(labels: list[str]) -> list[str]:
    return [p for k, p in enumerate(labels) if k == 0 or p != labels[k - 1]]


def test_each_behaviour_succeeds_in_90_of_100(recorded):
    """>= 90 of 100 episodes end with the scenario's success event (measured: 100 of 100 for
    each of receive, avoid, mark and clear)."""
    behavior, data = recorded
    success = data.metadata["event_names"].index("success")
    assert data.success.sum() >= 90, behavior
    assert np.array_equal(data.success, [e.events[-1, success] for e in data.episodes()])


def test_phases_follow_the_documented_order(recorded):
    """Every episode starts in ``wait`` and only moves forward through the documented phases
    (plus the clear's documented fall-backs, in <= 5 of 100, measured 0); a successful
    episode without a fall-back has visited every phase, or all but the last (the 0.5 s hold
    of the scenario's success may come before the policy's own hold: mark 8 of 100, receive
    1)."""
    behavior, data = recorded
    phases = list(BEHAVIORS[behavior].phases)
    assert data.metadata["phase_names"]["passer"] == phases
    forward = set(itertools.pairwise(phases))
    allowed = forward | FALLBACKS.get(behavior, set())
    fallbacks = 0
    for i in range(data.n_episodes):
        runs = _runs(data.phase_labels("passer", i))
        steps = set(itertools.pairwise(runs))
        assert runs[0] == "wait", (i, runs)
        assert steps <= allowed, (i, runs)
        fallbacks += len(steps - forward)
        if data.success[i] and not steps - forward:
            assert runs in (phases, phases[:-1]), (i, runs)
    assert fallbacks <= 5


def test_every_demonstration_starts_by_standing_still_for_half_a_second_to_one(recorded):
    """The ``wait`` phase lasts 0.5-1 s (10-21 samples at 20 Hz; measured 11-20) and the
    passer does not move in it (speed < 0.05 m/s)."""
    behavior, data = recorded
    named = state_layout()
    wait = data.metadata["phase_names"]["passer"].index("wait")
    for e in data.episodes():
        waiting = e.phases["passer"] == wait
        assert 10 <= waiting.sum() <= 21, behavior
        speed = np.hypot(named.get(e.states, "passer.vx"), named.get(e.states, "passer.vy"))
        assert speed[waiting].max() < 0.05


def test_41_demonstrations_are_41_different_trajectories(recorded):
    """The first 41 episodes differ pairwise by >= 0.5 m somewhere in their true states
    (measured: >= 1.3 m, mark) and have >= 15 different lengths (measured: receive 22, avoid
    23, mark 26, clear 33)."""
    behavior, data = recorded
    episodes = [data.episode(i) for i in range(41)]
    for a, b in itertools.combinations(episodes, 2):
        n = min(len(a), len(b))
        assert np.abs(a.states[:n] - b.states[:n]).max() >= 0.5
    assert len({len(e) for e in episodes}) >= 15, behavior


def test_the_avoiding_passer_never_touches_the_obstacle():
    """In none of 100 avoid episodes do the passer's and the receiver's bumpers come within
    1 cm (``actor_bumped``, which would end the episode as a failure)."""
    data = record("avoid", TRIALS, seed=0)
    bumped = data.metadata["event_names"].index("actor_bumped")
    assert not data.events[:, bumped].any()


def test_the_clearing_kick_goes_to_the_left_flank():
    """Each of 100 clears is one kick by the passer; the ball then reaches y >= 4.5 m."""
    data = record("clear", TRIALS, seed=0)
    names = data.metadata["event_names"]
    named = state_layout()
    for i, e in enumerate(data.episodes()):
        assert e.events[:, names.index("ball_kicked")].sum() == 1, i
        if e.success:
            assert named.get(e.states, "ball.y")[-1] >= 4.5


@pytest.mark.parametrize(
    ("name", "cls"),
    [
        ("intercept", InterceptPolicy),
        ("avoid", AvoidPolicy),
        ("mark", MarkPolicy),
        ("clear", ClearPolicy),
    ],
)
def test_the_new_policies_are_registered_and_cast(name, cls):
    """Each policy is registered by name and plays the passer in its behaviour's cast (the
    pass receiver keeps the name ``receive``); the other robots play registered parts."""
    assert name in registered_policies()
    policy = make_policy(name, "passer")
    assert type(policy) is cls and isinstance(policy, Policy)
    behavior = "receive" if name == "intercept" else name
    cast = DEFAULT_CAST[behavior]
    assert cast["passer"] == name
    assert all(cast[a] in registered_policies() for a in ("receiver", "observer"))
    assert make_policy("receive", "receiver").phases == ("wait", "intercept", "control")


@pytest.mark.parametrize("behavior", sorted(BEHAVIORS))
def test_the_observer_in_the_passers_place_succeeds_as_the_actor(behavior):
    """As the learner practises (`learner.act.options.OptionsTask.reset`): a scenario start
    with the passer absent and the observer at the passer's start pose, the ball where it was
    (a receive ball rolled towards the observer), the receiver idle. The behaviour's own policy
    playing the observer succeeds in >= 18 of 20 seeded episodes (measured: 20 of 20 each),
    so every result is judged for the actor, not for the passer."""
    from msl_env import AGENTS, soccer_v0
    from msl_env.scenarios import resolve_options

    env = soccer_v0.parallel_env(scenario=behavior)
    policy = make_policy(DEFAULT_CAST[behavior]["passer"], "observer")
    successes = 0
    for seed in range(20):
        start = resolve_options({}, behavior, env.config, np.random.default_rng(seed))
        poses = {a: tuple(start.poses[AGENTS.index(a)]) for a in AGENTS}
        poses["observer"] = poses.pop("passer")
        options = {"poses": poses, "ball": tuple(start.ball[:2]), "absent": ["passer"]}
        observations, _ = env.reset(seed=seed, options=options)
        policy.reset(seed)
        infos = {}
        while env.agents:
            actions = {a: np.zeros(4, np.float32) for a in env.agents}
            actions["observer"] = policy.act(observations["observer"])
            observations, _, _, _, infos = env.step(actions)
        successes += infos["observer"]["success"]
    assert successes >= 18
