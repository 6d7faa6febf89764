"""The options hierarchy: SMDP transitions as torchrl reads them, initiation sets, the kick, and
the stored hierarchy (no training here; `tests/acceptance/test_learning.py` trains one)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from learner.act.hierarchy import (
    Hierarchy,
    OptionTransition,
    _batch,
    load_hierarchy,
    save_hierarchy,
)
from learner.act.modules import BehaviorModule, _mlp
from learner.act.options import HierarchyConfig, OptionsTask
from learner.act.primitives import PRIMITIVE_NAMES
from learner.act.repertoire import Repertoire
from learner.discovery.spec import ModuleSpec, VariableGoal
from msl_env import state_layout
from tests.learner.act.option_specs import APPROACH, RESULT

EVERYWHERE = ModuleSpec("LM9", (VariableGoal("ball_distance", "reach", 0.0, 100.0, 1.0),))


def untrained(spec: ModuleSpec) -> BehaviorModule:
    torch.manual_seed(0)
    return BehaviorModule(spec, _mlp(spec, (8,)))


@pytest.fixture
def task():
    task = OptionsTask(
        [untrained(APPROACH), untrained(EVERYWHERE)], RESULT, "shoot", HierarchyConfig()
    )
    yield task
    task.soccer.close()


def test_transitions_discount_an_option_by_its_length_in_torchrl_td0() -> None:
    """An option that ran k = 1 and k = 7 decisions: torchrl's TD(0) estimator reads our
    ``steps_to_next_obs`` and bootstraps with gamma^k; a terminal transition does not bootstrap."""
    from torchrl.objectives.value import TD0Estimator

    state = np.zeros(3, np.float32)
    mask = np.ones(4, bool)
    rows = [
        OptionTransition(state, 0, -0.1, state, False, False, 1, mask, mask),
        OptionTransition(state, 1, -0.5, state, False, False, 7, mask, mask),
        OptionTransition(state, 2, 1.0, state, True, False, 30, mask, mask),
    ]
    batch = _batch(rows)
    assert batch["steps_to_next_obs"].flatten().tolist() == [1.0, 7.0, 30.0]
    gamma = 0.9
    next_value = torch.full((3, 1), 2.0)
    target = TD0Estimator(gamma=gamma, value_network=None).value_estimate(
        batch, next_value=next_value
    )
    expected = [-0.1 + gamma * 2.0, -0.5 + gamma**7 * 2.0, 1.0]
    np.testing.assert_allclose(target.flatten().numpy(), expected, rtol=1e-6)


def test_initiation_sets_mask_kicks_far_from_the_ball_and_modules_at_their_goal(task) -> None:
    """At a shot's start the passer's place is 1.5-3.5 m from the ball: no kick is available;
    the approach is; a module whose goal already holds (a goal spanning the field) is not."""
    task.reset(seed=3)
    mask = task.available()
    names = task.option_names
    assert mask[names.index("LM1")] and not mask[names.index("LM9")]
    assert not mask[[n.startswith("kick@") for n in names]].any()


def test_a_kick_outside_its_initiation_set_wastes_one_decision(task) -> None:
    task.reset(seed=3)
    kick = task.option_names.index("kick@1.00")
    _, reward, terminated, truncated, decisions = task.step(kick)
    assert (reward, terminated, truncated, decisions) == (-task.config.step_cost, False, False, 1)
    assert not task.kicked and task.env_steps == 2


def test_a_kick_with_the_ball_ahead_fires_and_ends_the_attempt() -> None:
    """Ball 0.1 m straight ahead of the observer, facing the goal 4 m away: the kick option
    lines up, fires at full power and watches until the ball is in the goal; the attempt ends,
    scored both by the env and by the result region."""
    task = OptionsTask([untrained(APPROACH)], RESULT, "shoot", HierarchyConfig())
    task.reset(seed=0)
    ball_x = 9.0 - 4.0
    task._obs = task.soccer.reset(
        seed=0,
        options={
            "scenario": "shoot",
            "poses": {"observer": (ball_x - 0.46, 0.0, 0.0)},
            "ball": (ball_x, 0.0),
            "absent": ["passer"],
        },
    )[0]["observer"]
    assert task.available()[task.option_names.index("kick@1.00")]
    _, reward, terminated, _, decisions = task.step(task.option_names.index("kick@1.00"))
    assert terminated and task.success and task.reached
    assert reward == pytest.approx(1.0 - task.config.step_cost)
    assert decisions > 1  # the wait for the ball counts as the option's duration
    task.soccer.close()


def one_module_task(kind: type[BehaviorModule], spec: ModuleSpec, ball_ahead: float) -> OptionsTask:
    """A shot task whose one option is a `kind` module over `spec`, the observer at the centre
    spot facing along x and the ball `ball_ahead` m from its front (radii 0.25 and 0.11)."""
    torch.manual_seed(0)
    task = OptionsTask([kind(spec, _mlp(spec, (8,)))], RESULT, "shoot", HierarchyConfig())
    task.reset(seed=0)
    task._obs = task.soccer.reset(
        seed=0,
        options={
            "scenario": "shoot",
            "poses": {"observer": (0.0, 0.0, 0.0)},
            "ball": (0.36 + ball_ahead, 0.0),
            "absent": ["passer"],
        },
    )[0]["observer"]
    return task


class Backing(BehaviorModule):
    """A module that always backs away (what a module does outside its practice, for all the
    option knows)."""

    def act(self, features: np.ndarray) -> int:
        return PRIMITIVE_NAMES.index("back")


def test_a_module_option_ends_when_it_loses_what_it_keeps() -> None:
    """A turn that keeps the ball at the kicker (0.05 +- 0.05 m), started with the ball there,
    ends once the ball is beyond twice that (its practice ended there as a failure), long
    before the option's time limit, rather than running on without the ball."""
    turn = ModuleSpec(
        "turn",
        (
            VariableGoal("ball_distance", "keep", 0.05, 0.05, 0.3),
            VariableGoal("goal_angle", "reach", np.pi, 0.01, 1.0),  # behind: never reached
        ),
    )
    task = one_module_task(Backing, turn, ball_ahead=0.05)
    assert turn.kept(task._features()).tolist() == [True]
    _, _, terminated, truncated, decisions = task.step(0)
    limit = round(task.config.option_time_limit / task.decision_dt)
    assert not (terminated or truncated) and 1 <= decisions < limit / 4
    assert turn.lost(task._features(), np.array([True]))
    task.soccer.close()


class Driving(BehaviorModule):
    """A module that always drives forward at its top primitive speed (1.5 m/s)."""

    def act(self, features: np.ndarray) -> int:
        return PRIMITIVE_NAMES.index("forward")


@pytest.mark.parametrize("rest_speed", [None, 0.3])
def test_a_module_option_to_rest_in_its_goal_does_not_end_on_driving_through(rest_speed) -> None:
    """A goal 1 +- 0.1 m short of the ball, the ball 1.3 m ahead, the module driving on: an
    option only to reach its goal ends as it enters it; one whose goal the demonstrations came
    to rest in (``rest_speed``) ends there only at rest, as its practice succeeded, so it is
    still running when the robot, at speed, has crossed the goal."""
    short = ModuleSpec(
        "short",
        (
            VariableGoal("ball_distance", "reach", 1.0, 0.1, 1.0),
            VariableGoal("ball_angle", "reach", 0.0, 0.5, 1.0),
        ),
        provenance={"rest_speed": rest_speed},
    )
    task = one_module_task(Driving, short, ball_ahead=1.3)
    task.step(0)
    ended_at = task._features()[0]  # the ball's distance when the option ended
    if rest_speed is None:
        assert abs(ended_at - 1.0) <= 0.1
    else:
        assert ended_at < 0.9
    task.soccer.close()


def test_a_stored_hierarchy_loads_with_the_same_options_and_values(tmp_path, task) -> None:
    hierarchy = Hierarchy(task)
    repertoire = Repertoire(tmp_path / "rep")
    save_hierarchy(repertoire, "SHOOT", hierarchy, RESULT, {"successes": 0}, {})
    loaded = load_hierarchy(repertoire, "SHOOT", task.modules, HierarchyConfig())
    assert loaded.task.option_names == task.option_names
    state = task.reset(seed=5)
    with torch.no_grad():
        assert torch.equal(
            loaded.network(torch.from_numpy(state[None])),
            hierarchy.network(torch.from_numpy(state[None])),
        )
    with pytest.raises(ValueError, match="needs modules"):
        load_hierarchy(repertoire, "SHOOT", task.modules[:1], HierarchyConfig())
    loaded.task.soccer.close()


def test_a_fresh_network_depends_on_its_seed_not_on_what_ran_before(task) -> None:
    """Two hierarchies of seed 3, one built after other draws of torch's global generator, have
    the same initial weights (a hierarchy trained late in a process is the one trained alone);
    seed 4 gives others; building one leaves the global generator where it was."""
    first = Hierarchy(task, seed=3)
    torch.rand(1000)
    state = torch.get_rng_state()
    again = Hierarchy(task, seed=3)
    assert torch.equal(state, torch.get_rng_state())
    other = Hierarchy(task, seed=4)
    weights = [next(iter(h.network.parameters())) for h in (first, again, other)]
    assert torch.equal(weights[0], weights[1]) and not torch.equal(weights[0], weights[2])


def test_the_higher_level_learns_with_the_modules_dqn_settings() -> None:
    """The hierarchy's learner is the modules' `DQNConfig` with its own rate, batch, updates,
    target rate, Huber loss and gradient clipping."""
    config = HierarchyConfig(lr=2e-3, batch_size=32, updates_per_episode=4, tau=0.05)
    learner = config.learner()
    assert (learner.lr, learner.batch_size, learner.updates_per_batch, learner.tau) == (
        2e-3, 32, 4, 0.05,
    )  # fmt: skip
    assert learner.loss_function == "smooth_l1" and learner.grad_clip == config.grad_clip


def test_a_hierarchy_evaluation_gives_up_once_its_target_is_out_of_reach(task) -> None:
    """Untrained options at 0.95 over 100 starts: the evaluation ends at its sixth failure, and
    its successes are those of the same first starts evaluated in full."""
    hierarchy = Hierarchy(task, seed=0)
    partial = hierarchy.evaluate(100, seed=5, give_up_below=0.95)
    assert partial["episodes"] - partial["successes"] == 6 and partial["episodes"] < 100
    assert hierarchy.evaluate(partial["episodes"], seed=5)["successes"] == partial["successes"]


@pytest.mark.parametrize(("centre", "tolerance", "attempts"), [(50.0, 0.01, 10), (0.0, 100.0, 20)])
def test_training_stops_after_its_exploration_when_no_attempt_reached_the_result(
    centre: float, tolerance: float, attempts: int
) -> None:
    """A result no attempt reaches (the ball 50 m away) gives no reward to learn from: training
    ends when the exploration does (half of 20 attempts here); one every attempt reaches trains
    on to its budget."""
    result = ModuleSpec("RESULT", (VariableGoal("ball_distance", "reach", centre, tolerance, 1.0),))
    config = HierarchyConfig(
        episodes=20, eps_fraction=0.5, eval_every=5, eval_episodes=2, stop_at=None,
        episode_time_limit=1.0, batch_size=8,
    )  # fmt: skip
    task = OptionsTask([untrained(APPROACH)], result, "shoot", config)
    stats = Hierarchy(task, seed=0).train(seed=0)
    task.soccer.close()
    assert stats.episodes == attempts and stats.never_reached == (attempts == 10)


def test_a_module_whose_ball_is_hidden_looks_past_the_robot_hiding_it() -> None:
    """The obstacle of ``avoid`` hides the ball from the passer's place at every start: the
    approach has nothing to act on, so its option steps sideways (one decision) instead of
    standing still, and within a few the ball is in view and the approach runs."""
    torch.manual_seed(0)
    task = OptionsTask(
        [Driving(APPROACH, _mlp(APPROACH, (8,)))], RESULT, "avoid", HierarchyConfig()
    )
    task.reset(seed=4)
    assert np.isnan(task._features()[0])  # the ball is hidden
    steps = 0
    while np.isnan(task._features()[0]) and steps < 10:
        _, _, terminated, _, decisions = task.step(0)
        assert decisions == 1 and not terminated
        steps += 1
    assert 1 <= steps < 10
    task.soccer.close()


def test_a_module_driving_into_a_robot_slides_past_it() -> None:
    """A module that only drives forward, a robot on its way to the ball 1.5 m ahead (0.3 m
    off the line: the two would touch): the observer's motion layer (`learner.act.steering`)
    takes it around the robot, which in ``avoid`` would end the attempt."""
    torch.manual_seed(0)
    task = OptionsTask(
        [Driving(APPROACH, _mlp(APPROACH, (8,)))], RESULT, "avoid", HierarchyConfig()
    )
    task.reset(seed=0)
    task._obs = task.soccer.reset(
        seed=0,
        options={
            "scenario": "avoid",
            "poses": {"observer": (0.0, 0.0, 0.0), "receiver": (1.5, 0.3, np.pi)},
            "ball": (3.5, 0.0),
            "absent": ["passer"],
        },
    )[0]["observer"]
    _, _, terminated, _, _ = task.step(0)
    assert not terminated  # no touch
    assert task.soccer.state()[state_layout().index("observer.x")] > 2.5  # past the robot
    task.soccer.close()
