"""The second core (`learner.act.cores`): evaluations shared with a worker process give the same
outcomes, attempt for attempt, as in one process, and the same verdict when they give up;
independent tasks run two at a time, in order."""

from __future__ import annotations

import os
from collections.abc import Sequence
from functools import partial

import pytest
import torch

from learner.act.cores import attempts_later, in_turn, run_attempts, two_cores
from learner.act.dqn import DQNConfig, out_of_reach
from learner.act.hierarchy import Hierarchy
from learner.act.modules import BehaviorModule, _mlp, evaluate
from learner.act.options import HierarchyConfig, OptionsTask
from learner.act.training import train_module
from learner.discovery.spec import ModuleSpec, VariableGoal

torch.set_num_threads(1)
NEAR = ModuleSpec(
    "LM1",
    (
        VariableGoal("ball_distance", "reach", 0.04, 0.05, 1.0),
        VariableGoal("ball_angle", "reach", 0.0, 0.17, 0.6),
    ),
)
RESULT = ModuleSpec("result", (VariableGoal("ball_goal_distance", "reach", 0.4, 0.4, 3.0),))


def where_each_ran(seeds: Sequence[int], episodes: int, give_up_below: float | None) -> list:
    return [(seed, os.getpid()) for seed in seeds]


def every_third_fails(seeds: Sequence[int], episodes: int, give_up_below: float | None) -> list:
    outcomes, successes = [], 0
    for k, seed in enumerate(seeds):
        if out_of_reach(successes, k, episodes, give_up_below):
            break
        outcomes.append((seed % 3 != 0, seed))
        successes += outcomes[-1][0]
    return outcomes


def test_the_second_half_runs_in_another_process_and_comes_back_in_seed_order() -> None:
    alone = run_attempts(where_each_ran, 10, 9)
    with two_cores():
        shared = run_attempts(where_each_ran, 10, 9)
    assert [s for s, _ in alone] == [s for s, _ in shared] == list(range(10, 19))
    assert {pid for _, pid in alone} == {os.getpid()}
    assert {pid for _, pid in shared[:5]} == {os.getpid()}
    assert len({pid for _, pid in shared[5:]} - {os.getpid()}) == 1


def test_attempts_asked_for_later_ran_whole_in_the_worker_meanwhile() -> None:
    """Inside `two_cores` the attempts run in the worker, all of them, while this process goes
    on; outside, here when asked for: the same seeds in order either way."""
    later = attempts_later(where_each_ran, 10, 6)
    here = later()
    with two_cores():
        later = attempts_later(where_each_ran, 10, 6)
        there = later()
    assert [s for s, _ in here] == [s for s, _ in there] == list(range(10, 16))
    assert {pid for _, pid in here} == {os.getpid()}
    assert len({pid for _, pid in there}) == 1 and there[0][1] != os.getpid()
    with pytest.raises(ValueError, match="at least one attempt, got episodes=0"):
        attempts_later(where_each_ran, 0, 0)


def test_an_evaluation_without_attempts_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="at least one attempt, got episodes=0"):
        run_attempts(where_each_ran, 0, 0)


def test_a_shared_evaluation_that_gives_up_runs_the_attempts_of_one_process() -> None:
    """A third of the attempts fail: 60 attempts at 0.9 may lose 6. Alone it stops at the
    seventh failure (attempt 19); shared, each half runs to its own seventh (19 of 30), and the
    joined outcomes are cut where one process stopped: the same 19 attempts."""
    alone = run_attempts(every_third_fails, 0, 60, give_up_below=0.9)
    with two_cores():
        shared = run_attempts(every_third_fails, 0, 60, give_up_below=0.9)
    assert [seed for _, seed in alone] == list(range(19))
    assert [success for success, _ in alone].count(False) == 7
    assert shared == alone
    with two_cores():
        assert run_attempts(every_third_fails, 0, 60, give_up_below=0.6) == [
            (s % 3 != 0, s) for s in range(60)
        ]  # within reach: every attempt runs, as alone


def test_training_and_evaluations_on_two_cores_repeat_one_core_exactly() -> None:
    """A module's whole learning curve (greedy points every 512 frames) and a hierarchy's
    evaluation (its options task rebuilt in the worker) are the same inside `two_cores`."""
    config = DQNConfig(
        frames=2_048, init_random_frames=256, eval_every=512, eval_episodes=10, stop_at=None
    )
    alone = train_module(NEAR, config, seed=3)
    torch.manual_seed(0)
    task = OptionsTask([BehaviorModule(NEAR, _mlp(NEAR, (8,)))], RESULT, "shoot", HierarchyConfig())
    hierarchy = Hierarchy(task, seed=0)
    alone_h = hierarchy.evaluate(8, seed=5)
    with two_cores():
        shared = train_module(NEAR, config, seed=3)
        shared_h = hierarchy.evaluate(8, seed=5)
        shared_final = evaluate(shared, 12, seed=9)
    assert [p["successes"] for p in alone.stats.curve] == [
        p["successes"] for p in shared.stats.curve
    ]
    assert [p["mean_return"] for p in alone.stats.curve] == [
        p["mean_return"] for p in shared.stats.curve
    ]
    assert shared_final == evaluate(alone, 12, seed=9)
    assert shared_h == alone_h and shared_h["episodes"] == 8
    task.soccer.close()


def which_process(k: int) -> tuple[int, int]:
    return k, os.getpid()


def test_independent_tasks_run_in_turn_with_every_second_in_the_worker() -> None:
    tasks = [partial(which_process, k) for k in range(5)]
    assert [k for k, _ in in_turn(tasks)] == list(range(5))
    with two_cores():
        ran = list(in_turn(tasks))
        assert [k for k, _ in ran] == list(range(5))
        assert {pid for k, pid in ran if k % 2 == 0} == {os.getpid()}
        assert os.getpid() not in {pid for k, pid in ran if k % 2}
        # the worker is free again: evaluations share it once more
        assert len({pid for _, pid in run_attempts(where_each_ran, 0, 4)}) == 2
