"""Imperfect demonstrators: still successful, still true to their sub-goals, exact at strength 0.

Measured on 100 seeded episodes per behaviour at the default strength 0.5
(``record(b, 100, seed=0, style="imperfect")``); (held, ended) per declared phase:

=========  =======  ===========================================
behaviour  success  sub-goals held at the phase's end
=========  =======  ===========================================
pass       100      approach 95/100, turn 90/100
shoot      90       approach 93/100, turn 93/100
receive    100      intercept 98/100, control 99/100
avoid      100      detour 99/100, approach 89/96
mark       100      position 87/87
clear      100      approach 93/100, turn 88/100
=========  =======  ===========================================
"""

import numpy as np
import pytest

from demonstrators import make_policy, record
from demonstrators.imperfect import Imperfect
from tests.demonstrators.subgoal_rates import hold_rates

BEHAVIORS = ("pass", "shoot", "receive", "avoid", "mark", "clear")
StandStill = "tests.demonstrators.test_demonstrators:StandStill"


@pytest.mark.parametrize("behavior", BEHAVIORS)
def test_at_the_default_strength_each_behaviour_still_succeeds_and_keeps_its_subgoals(behavior):
    """>= 80 of 100 episodes succeed and every declared sub-goal holds in >= 85 % of the
    episodes that reach its phase's end (measured: the table above); the data set says how it
    was played."""
    data = record(behavior, 100, seed=0, style="imperfect")
    assert (data.metadata["style"], data.metadata["strength"]) == ("imperfect", 0.5)
    assert data.success.sum() >= 80
    for phase, (held, ended) in hold_rates(data).items():
        assert ended >= 80, (phase, ended)
        assert held >= 0.85 * ended, (phase, held, ended)


@pytest.mark.parametrize("behavior", BEHAVIORS)
def test_strength_0_gives_exactly_the_scripted_episodes(behavior):
    """Same seed, strength 0: every observation, state, event and phase label of 10 episodes
    is the scripted one, bit for bit; at strength 0.5 the states differ."""
    scripted = record(behavior, 10, seed=3)
    exact = record(behavior, 10, seed=3, style="imperfect", strength=0.0)
    for name in ("observations", "states", "events", "starts"):
        assert np.array_equal(getattr(scripted, name), getattr(exact, name)), name
    assert all(np.array_equal(scripted.phases[a], exact.phases[a]) for a in scripted.phases)
    assert scripted.metadata["style"] == "scripted"
    sloppy = record(behavior, 10, seed=3, style="imperfect", strength=0.5)
    n = min(len(sloppy.states), len(scripted.states))
    assert not np.array_equal(sloppy.states[:n], scripted.states[:n])


def test_the_wrapper_keeps_the_scripts_phases_and_subgoals():
    script = make_policy("clear", "passer")
    wrapped = Imperfect(script, 0.7)
    assert wrapped.phases == script.phases and wrapped.subgoals == script.subgoals
    assert wrapped.phase == script.phase == "wait"


def test_overshoot_shifts_the_named_style_fields_within_their_ranges():
    """Over 50 resets at strength 1 the pass's stopping gap moves by -2..+2 cm and its
    alignment tolerance by 0..+0.03 rad, each reset anew; the other fields stay."""
    script = make_policy("pass", "passer")
    wrapped = Imperfect(script, 1.0)
    for seed in range(50):
        script.reset(seed)
        plain = script.style
        wrapped.reset(seed)
        assert -0.02 <= wrapped.policy.style.gap - plain.gap <= 0.02
        assert 0.0 <= wrapped.policy.style.tolerance - plain.tolerance <= 0.03
        assert wrapped.policy.style.approach_speed == plain.approach_speed


@pytest.mark.parametrize("strength", [-0.1, 1.5, float("nan"), "0.5", True])
def test_a_bad_strength_is_refused_by_value(strength):
    with pytest.raises(ValueError, match="strength"):
        record("pass", 1, seed=0, style="imperfect", strength=strength)


def test_an_unknown_style_and_a_users_policy_are_refused_by_name():
    with pytest.raises(ValueError, match="'sloppy'"):
        record("pass", 1, seed=0, style="sloppy")
    with pytest.raises(ValueError, match="StandStill is not a scripted passer-role"):
        record("pass", 1, seed=0, style="imperfect", demonstrator=StandStill)
