"""A goal practice cannot reach (`learner.act.narrowing`): the joined variables a module's failures
leave unmet are found, and the loop trains it again without them, keeping the better."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from learner.act.dqn import DQNConfig
from learner.act.modules import BehaviorModule, _mlp, evaluate
from learner.act.narrowing import ClosestApproach, narrowed, unreachable_joins
from learner.act.practice import PracticeConfig
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.loop import RunConfig
from learner.loop.stages import trained_module
from learner.observe.features import FEATURES, feature_index
from msl_env import SoccerConfig

torch.set_num_threads(1)
BALL = (
    VariableGoal("ball_distance", "reach", 0.04, 0.05, 1.0),
    VariableGoal("ball_angle", "reach", 0.0, 0.17, 0.6),
)
FAR_FROM_THE_GOAL = VariableGoal("goal_distance", "reach", 0.3, 0.05, 2.0)
"""Half a metre from the opponent goal: where no practice start near a random ball can end."""
JOINED = ModuleSpec(
    "LM1", (*BALL, FAR_FROM_THE_GOAL), provenance={"space": ["ball_distance", "ball_angle"]}
)
ANYWHERE = VariableGoal("ball_angle", "reach", 0.0, 3.2, 0.6)
"""The ball in any direction: a space every attempt meets whenever it sees the ball."""
BALL_ANYWHERE_BY_THE_GOAL = ModuleSpec(
    "LM1", (ANYWHERE, FAR_FROM_THE_GOAL), provenance={"space": ["ball_angle"]}
)


def _features(**values: float) -> np.ndarray:
    f = np.full(len(FEATURES), np.nan)
    for name, value in values.items():
        f[feature_index(name)] = value
    return f


def test_the_closest_approach_names_what_was_still_unmet_there() -> None:
    closest = ClosestApproach(JOINED)
    assert closest.unmet() == ("ball_distance", "ball_angle", "goal_distance")  # never seen
    closest.update(_features(ball_distance=2.0, ball_angle=1.0, goal_distance=6.0))
    closest.update(_features(ball_distance=0.05, ball_angle=0.1, goal_distance=5.0))
    closest.update(_features(ball_distance=np.nan, ball_angle=0.0, goal_distance=0.3))  # unseen
    closest.update(_features(ball_distance=1.5, ball_angle=0.0, goal_distance=5.5))  # farther
    assert closest.unmet() == ("goal_distance",)


def _failures(*unmet: tuple[str, ...]) -> dict:
    return {"failures": len(unmet), "unmet_by_failure": [list(u) for u in unmet]}


def test_only_joins_that_most_failures_left_unmet_on_the_space_are_unreachable() -> None:
    """A join is unreachable when most failures came as close as the space's goal and no
    closer: the space met, the join not."""
    evaluation = _failures(*[("goal_distance",)] * 6, *[("ball_angle",)] * 4)
    assert unreachable_joins(JOINED, evaluation) == ["goal_distance"]  # the space's stay
    assert unreachable_joins(JOINED, _failures(*[("goal_distance",)] * 4, *[()] * 6)) == []
    assert unreachable_joins(JOINED, _failures()) == []
    unknown_space = ModuleSpec("LM1", JOINED.variables)  # a user's spec: nothing is known
    assert unreachable_joins(unknown_space, evaluation) == []
    only_joins_reach = ModuleSpec(
        "LM1",
        (VariableGoal("ball_distance", "keep", 0.04, 0.05, 1.0), FAR_FROM_THE_GOAL),
        provenance={"space": ["ball_distance"]},
    )
    assert unreachable_joins(only_joins_reach, _failures(*[("goal_distance",)] * 5)) == []


def test_failures_short_of_the_space_say_nothing_about_a_join() -> None:
    """Recording seed 2376: the shot's turn reached its goal from 89 of 100 starts, and all 11
    failures left its own space unmet (the goal's direction), the joins too; dropping the
    joins made a goal without the ball-goal line-up, and the shot fell to 11 of 100."""
    short = _failures(*[("ball_angle", "goal_distance")] * 9, ("goal_distance",))
    assert unreachable_joins(JOINED, short) == []  # 1 of 10 met the space: too few to tell
    assert unreachable_joins(JOINED, _failures(*[("ball_angle", "goal_distance")] * 4)) == []


def test_a_join_is_judged_on_the_failures_that_met_the_space() -> None:
    """Recording seed 1553 (the counts of its turn's evaluation): 27 of 76 failures met the
    space; the own goal's direction was unmet in 26 of them, the ball-goal line-up in 10."""
    space = ("ball_distance", "goal_angle")
    turn = ModuleSpec(
        "LM3",
        tuple(
            VariableGoal(name, "reach", 0.0, 0.2, 1.0)
            for name in (*space, "ball_goal_angle", "own_goal_angle")
        ),
        provenance={"space": list(space)},
    )
    met = [("own_goal_angle", "ball_goal_angle")] * 10 + [("own_goal_angle",)] * 16 + [()]
    short = [("goal_angle", "own_goal_angle", "ball_goal_angle")] * 49
    assert unreachable_joins(turn, _failures(*met, *short)) == ["own_goal_angle"]


def test_a_narrowed_spec_records_what_it_dropped() -> None:
    spec = narrowed(JOINED, ["goal_distance"])
    assert spec.variables == BALL and spec.provenance["dropped"] == ["goal_distance"]
    assert spec.provenance["space"] == ["ball_distance", "ball_angle"]


def test_an_evaluation_counts_the_unmet_variables_of_its_failures() -> None:
    torch.manual_seed(0)
    module = BehaviorModule(JOINED, _mlp(JOINED, (16,)))
    evaluation = evaluate(module, 4, seed=7, unmet=True)
    assert evaluation["failures"] == 4 - evaluation["successes"]
    assert evaluation["unmet"]["goal_distance"] == evaluation["failures"]
    assert len(evaluation["unmet_by_failure"]) == evaluation["failures"]
    assert all("goal_distance" in unmet for unmet in evaluation["unmet_by_failure"])
    assert all(0 <= n <= evaluation["failures"] for n in evaluation["unmet"].values())
    json.dumps(evaluation)  # stored in the run folder as it is
    assert "unmet" not in evaluate(module, 2, seed=7)  # the learning curve's points skip it


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> object:
    config = RunConfig(
        dqn=DQNConfig(
            frames=256, init_random_frames=64, eval_every=10**6, stop_at=None, checkpoint_every=128
        ),
        practice=PracticeConfig(observed_share=0.0),
        eval_trials=4,
    )
    checkpoint = tmp_path_factory.mktemp("narrowing") / "LM1.pt"
    spec = BALL_ANYWHERE_BY_THE_GOAL
    return trained_module(spec, config, SoccerConfig(), 3, checkpoint, 30_000), checkpoint


def test_a_module_below_its_floor_is_trained_again_without_the_unreachable_join(trained) -> None:
    """Half a metre from the goal is never reached: every failure meets the space (the ball
    seen) and leaves it unmet, so the module is trained once more on the ball alone (its own
    checkpoint beside the first), both trainings' env steps count, and the better evaluation is
    the one kept."""
    result, checkpoint = trained
    how = result.narrowed
    assert how["dropped"] == ["goal_distance"] and how["failures"] == 4
    assert how["unmet"]["goal_distance"] == 4 and how["success_before"] == 0.0
    assert result.env_steps == 2 * 256 * 2  # two trainings of 256 decisions, 2 steps each
    assert checkpoint.exists() and checkpoint.with_name("LM1-narrowed.pt").exists()
    kept_narrowed = how["kept"] == "narrowed"
    assert kept_narrowed == (how["success_narrowed"] > how["success_before"])
    assert (result.module.spec.variables == (ANYWHERE,)) == kept_narrowed
    assert result.evaluation["success_rate"] == max(how["success_before"], how["success_narrowed"])


def test_no_second_training_without_a_floor(tmp_path) -> None:
    config = RunConfig(
        dqn=DQNConfig(frames=128, init_random_frames=64, eval_every=10**6, stop_at=None),
        practice=PracticeConfig(observed_share=0.0, narrow_below=None),
        eval_trials=2,
    )
    result = trained_module(JOINED, config, SoccerConfig(), 3, tmp_path / "LM1.pt", 30_000)
    assert result.narrowed is None and result.env_steps == 128 * 2


def test_train_module_narrows_too_unless_told_to_keep_the_goal(tmp_path, capsys) -> None:
    from learner import cli
    from learner.act.repertoire import Repertoire

    spec = tmp_path / "LM1.json"
    spec.write_text(BALL_ANYWHERE_BY_THE_GOAL.to_json())
    tiny = ["--frames", "128", "--trials", "2", "--one-core"]
    assert cli.main(["train-module", str(spec), "--repertoire", str(tmp_path / "a"), *tiny]) == 0
    assert "without goal_distance (joined variables its failures left unmet)" in (
        capsys.readouterr().out
    )
    kept = ["--keep-goal", *tiny]
    assert cli.main(["train-module", str(spec), "--repertoire", str(tmp_path / "b"), *kept]) == 0
    assert "without" not in capsys.readouterr().out
    assert Repertoire(tmp_path / "b").spec("LM1").variables == BALL_ANYWHERE_BY_THE_GOAL.variables
