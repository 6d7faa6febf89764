"""Module training's budget options (`learner.act.training`): stopping early once a confirmed
learning-curve point reaches `DQNConfig.stop_at`, and n-step returns on the replay buffer."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from learner import seeds
from learner.act.cores import two_cores
from learner.act.dqn import BestWeights, DQNConfig, confirmed_stop, estimated_rate, out_of_reach
from learner.act.modules import BehaviorModule, _mlp, evaluate
from learner.act.training import train_module
from learner.discovery.spec import ModuleSpec, VariableGoal

torch.set_num_threads(1)
NEAR = ModuleSpec(
    "LM1",
    (
        VariableGoal("ball_distance", "reach", 0.04, 0.05, 1.0),
        VariableGoal("ball_angle", "reach", 0.0, 0.17, 0.6),
    ),
    behavior="pass",
)
BUDGET = DQNConfig(
    frames=6_144, init_random_frames=256, eval_every=512, eval_episodes=10, confirm_episodes=10
)


def test_training_stops_once_a_confirmed_curve_point_reaches_the_target(tmp_path) -> None:
    """With `stop_at` 0.3 the approach stops at the first curve point whose 10 attempts and 10
    confirming ones each reach 30 %, before the budget, once the point's evaluation has run
    alongside `eval_lag` more frames (capped at `eval_every`); the stop is recorded (the
    confirmation's own rate on the point), the weights kept are the ones it stopped at, and a
    resumed training from its checkpoint does not train on."""
    checkpoint = tmp_path / "LM1.pt"
    config = DQNConfig(
        **{**BUDGET.__dict__, "stop_at": 0.3, "confirm_margin": 0.0, "checkpoint_every": 10**6}
    )
    module = train_module(NEAR, config, seed=1, checkpoint=checkpoint)
    stats = module.stats
    assert stats.stopped and stats.frames < config.frames
    last = stats.curve[-1]
    lag = min(config.eval_lag, config.eval_every)
    assert lag == 512 and last["frames"] + lag == stats.frames and last["success_rate"] >= 0.3
    assert last["confirmed"] >= 0.3
    assert all("confirmed" not in p or p["confirmed"] < 0.3 for p in stats.curve[:-1])
    # the weights kept are those it stopped at: they replay the point's own greedy attempts
    replay = evaluate(module, 10, seed=1 + seeds.LEARNING_CURVE + last["frames"])
    assert replay["successes"] == last["successes"]
    again = train_module(NEAR, config, seed=1, checkpoint=checkpoint)
    assert again.stats.frames == stats.frames and again.stats.curve == stats.curve


def test_a_point_decided_later_on_the_second_core_decides_as_one_decided_at_once() -> None:
    """The same training with the curve points evaluated in the worker while 256 more frames
    are practised, and with every point evaluated and decided at once: the same curve, the same
    stop, the same weights kept; the lagged one spent the 256 frames more."""
    config = DQNConfig(**{**BUDGET.__dict__, "stop_at": 0.3, "confirm_margin": 0.0})
    at_once = train_module(NEAR, dataclasses.replace(config, eval_lag=0), seed=1)
    with two_cores():
        later = train_module(NEAR, dataclasses.replace(config, eval_lag=256), seed=1)
    assert at_once.stats.stopped and later.stats.stopped
    assert later.stats.curve == at_once.stats.curve
    assert later.stats.frames == at_once.stats.frames + 256
    weights, expected = later.network.state_dict(), at_once.network.state_dict()
    assert all(torch.equal(weights[k], expected[k]) for k in expected)
    with pytest.raises(ValueError, match="eval_lag must be >= 0, got -1"):
        DQNConfig(eval_lag=-1)


def test_a_bad_checkpoint_is_refused_by_name(tmp_path) -> None:
    """A file torch cannot read, and a checkpoint whose pending curve point holds weights of
    another network, are refused with the checkpoint's path, nothing trained over them."""
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match=r"garbage.pt is not a training checkpoint"):
        train_module(NEAR, BUDGET, seed=1, checkpoint=garbage)
    checkpoint = tmp_path / "LM1.pt"
    short = dataclasses.replace(BUDGET, frames=512, stop_at=None, checkpoint_every=512)
    train_module(NEAR, short, checkpoint=checkpoint)
    state = torch.load(checkpoint, weights_only=True)
    state["pending"] = {"frames": 512, "weights": {"0.weight": torch.zeros(3)}}
    torch.save(state, checkpoint)
    with pytest.raises(ValueError, match=r"LM1.pt is corrupt or from another module"):
        train_module(NEAR, BUDGET, seed=1, checkpoint=checkpoint)


def test_without_a_target_the_whole_budget_is_spent() -> None:
    module = train_module(NEAR, DQNConfig(**{**BUDGET.__dict__, "frames": 1_024}), seed=1)
    assert not module.stats.stopped and module.stats.frames == 1_024


def test_n_step_returns_train_and_bad_budgets_are_refused() -> None:
    """Three-step transitions from torchrl's `MultiStepTransform` train a module (its greedy
    attempts are evaluated on the curve); n_steps 0 and a target outside (0, 1] are refused."""
    module = train_module(NEAR, DQNConfig(**{**BUDGET.__dict__, "frames": 1_024, "n_steps": 3}))
    assert module.stats.frames == 1_024 and module.stats.updates > 0
    with pytest.raises(ValueError, match="n_steps must be >= 1, got 0"):
        DQNConfig(n_steps=0)
    with pytest.raises(ValueError, match=r"stop_at must be in \(0, 1\] or None, got 1.5"):
        DQNConfig(stop_at=1.5)
    with pytest.raises(ValueError, match=r"confirm_margin must be in \[0, 1\), got -0.1"):
        DQNConfig(confirm_margin=-0.1)


@pytest.mark.parametrize(
    ("point", "confirmation", "stops"),
    [(30, 94, False), (29, 95, True), (28, 100, None)],
)
def test_the_confirmation_alone_must_reach_the_target(point, confirmation, stops) -> None:
    """A 30/30 curve point with a 94/100 confirmation does not stop at 0.95 (pooled, 124/130 =
    0.954, it would); 29/30 and 95/100 does; a 28/30 point is below the target and runs no
    confirmation."""
    calls = []

    def confirm(target: float) -> dict:
        calls.append(target)
        return {"episodes": 100, "successes": confirmation, "success_rate": confirmation / 100}

    entry = {"episodes": 30, "successes": point, "success_rate": point / 30}
    assert confirmed_stop(entry, 0.95, confirm) is bool(stops)
    assert calls == ([] if stops is None else [0.95])
    assert entry.get("confirmed") == (None if stops is None else confirmation / 100)


@pytest.mark.parametrize(("confirmation", "stops"), [(96, False), (97, True)])
def test_a_confirmation_may_demand_more_than_the_point_that_triggers_it(
    confirmation, stops
) -> None:
    """With a margin of 0.02 a 29/30 point (past `stop_at` 0.95) runs a confirmation with
    the target 0.97: 96/100 does not stop, 97/100 does."""
    calls = []

    def confirm(target: float) -> dict:
        calls.append(target)
        return {"episodes": 100, "successes": confirmation, "success_rate": confirmation / 100}

    entry = {"episodes": 30, "successes": 29, "success_rate": 29 / 30}
    assert confirmed_stop(entry, 0.95, confirm, margin=0.02) is stops
    assert calls == [0.97]


@pytest.mark.parametrize(
    ("successes", "attempted", "out"),
    [(94, 99, False), (94, 100, True), (89, 94, False), (88, 94, True), (0, 0, False)],
)
def test_a_confirmation_gives_up_only_when_its_target_is_out_of_reach(
    successes, attempted, out
) -> None:
    """At 0.95 over 100 attempts: 94 of 99 can still end at 95 (the last succeeding); 94 of 100
    cannot; 89 of 94 can (six attempts left), 88 of 94 cannot; no target never gives up."""
    assert out_of_reach(successes, attempted, 100, 0.95) is out
    assert not out_of_reach(successes, attempted, 100, None)


def test_an_evaluation_that_gives_up_ran_its_first_attempts_unchanged() -> None:
    """An untrained approach (random weights) evaluated with `give_up_below` 0.95 over 100
    starts ends at its sixth failure; its successes are those of the same first starts
    evaluated in full, so the rate below the target is the whole evaluation's verdict too."""
    torch.manual_seed(0)
    module = BehaviorModule(NEAR, _mlp(NEAR, (8,)))
    partial = evaluate(module, 100, seed=7, give_up_below=0.95)
    assert partial["episodes"] - partial["successes"] == 6 and partial["episodes"] < 100
    assert partial["success_rate"] < 0.95
    full = evaluate(module, partial["episodes"], seed=7)
    assert full["successes"] == partial["successes"]


def test_the_best_weights_are_chosen_by_a_point_pooled_with_its_confirmation() -> None:
    """A 19/20 point whose confirmation failed at 45 of 56 (pooled with a uniform prior, 65 /
    78 = 0.83) loses to a later 18/20 confirmed at 83 of 94 (102 / 116 = 0.88); an unconfirmed
    17/20 (18 / 22 = 0.82) beats neither; ties go to the later point."""
    lucky = {"episodes": 20, "successes": 19, "confirmed": 45 / 56, "confirm_attempts": 56}
    steady = {"episodes": 20, "successes": 18, "confirmed": 83 / 94, "confirm_attempts": 94}
    plain = {"episodes": 20, "successes": 17}
    assert estimated_rate(lucky) == pytest.approx(65 / 78)
    assert estimated_rate(steady) == pytest.approx(102 / 116)
    assert estimated_rate(plain) == pytest.approx(18 / 22)
    networks = [torch.nn.Linear(1, 1) for _ in range(4)]
    best = BestWeights()
    for point, network in zip([lucky, steady, plain, dict(steady)], networks, strict=True):
        best.offer(point, network)
    kept = torch.nn.Linear(1, 1)
    best.restore(kept)
    assert torch.equal(kept.weight, networks[3].weight)
