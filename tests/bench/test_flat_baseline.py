"""The flat baseline of `bench/flat_baseline.py` still runs against the package it compares
with: its primitives stand in for modules inside `learner.act.options.OptionsTask`, whose
module interface grows (a module's kept variables, `ModuleSpec.kept` and `lost`, broke it
once unnoticed), and it keeps its best weights by `learner.act.dqn.BestWeights`."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from learner.act import HierarchyConfig
from learner.act.dqn import DQNConfig
from learner.discovery.spec import ModuleSpec, VariableGoal
from msl_env import SoccerConfig

BENCH = Path(__file__).resolve().parents[2] / "bench" / "flat_baseline.py"
RESULT = ModuleSpec("result", (VariableGoal("ball_receiver_distance", "reach", 0.02, 0.08, 1.75),))


@pytest.fixture(scope="module")
def flat():
    spec = importlib.util.spec_from_file_location("flat_baseline", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _task(flat):
    return flat.FlatTask(RESULT, "pass", HierarchyConfig(), SoccerConfig(), {"receiver": "receive"})


def test_every_primitive_runs_one_decision_as_an_option(flat) -> None:
    task = _task(flat)
    state = task.reset(3)
    assert state.shape == (task.state_size(),) and np.isfinite(state).all()
    for option in range(len(flat.PRIMITIVE_NAMES)):
        before = task.env_steps
        _, _, terminated, _, decisions = task.step(option)
        assert decisions == 1 and task.env_steps == before + flat.DECISION_REPEAT
        assert not terminated


def test_a_tiny_flat_training_reports_its_budget_curve_and_test(flat) -> None:
    dqn = DQNConfig(frames=256, init_random_frames=64, batch_size=32, eval_every=10**9)
    out = flat.train_flat(
        lambda: _task(flat), 256, 0.9, (2, 7_000), dqn, 0.995, curve_points=1, curve_episodes=2
    )
    assert out["env_steps"] >= 256 and out["decisions"] > 0 and out["updates"] > 0
    assert len(out["curve"]) == 1 and out["curve"][0]["episodes"] == 2
    assert out["test"]["episodes"] == 2
