"""Learning from watching, end to end, with the package's targets (slow: about six
minutes; `make test` runs it on one core while the rest of the suite runs on the other).

Everything here is seeded; the pass modules and the shot's new module are trained once with
the default budget (`DQNConfig()`: 40,000 decisions) and shared by the tests that need them.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from learner.act import Hierarchy, HierarchyConfig, OptionsTask, evaluate, train_module
from learner.discovery import CANDIDATES, DiscoveryConfig, discover, with_observed_starts
from learner.discovery.outcome import infer_result
from learner.discovery.spec import ModuleSpec
from learner.observe.watcher import WatchConfig
from learner.report.table_one import matches

torch.set_num_threads(1)
WATCH = WatchConfig()
DISCOVERY = DiscoveryConfig(variables=CANDIDATES)


@pytest.fixture(scope="module")
def passes(watched):
    """41 passes (recording seed 0), watched."""
    return watched("pass", 0)


@pytest.fixture(scope="module")
def shots(watched):
    return watched("shoot", 0)


@pytest.fixture(scope="module")
def pass_modules(passes):
    """The modules discovered in the seed-0 passes, with their observed starts, trained by DQN
    (default budget), as the loop does."""
    _, traces = passes
    specs = with_observed_starts(
        traces, discover(traces, WATCH, DISCOVERY, [], "pass").specs, WATCH
    )
    return [train_module(spec, seed=k) for k, spec in enumerate(specs)]


def test_every_discovered_module_reaches_its_goal_in_90_of_100_random_starts(pass_modules) -> None:
    """After the default budget (40,000 decisions, 80,000 env steps), each pass module reaches
    its goal from 100 seeded random starts (within its initiation set) within the 8 s time
    limit at least 90 times. Measured: see docs/results.md."""
    for module in pass_modules:
        assert evaluate(module, 100, seed=123_000)["successes"] >= 90, module.spec


@pytest.fixture(scope="module")
def shot_modules(shots, pass_modules):
    """The modules the shots add to the learned pass modules, trained as the loop does."""
    _, traces = shots
    found = discover(traces, WATCH, DISCOVERY, pass_modules, "shoot", first_index=3).specs
    specs = with_observed_starts(traces, found, WATCH)
    return [train_module(spec, seed=2 + k) for k, spec in enumerate(specs)]


def test_the_shots_new_module_reaches_its_goal_in_90_of_100_random_starts(shot_modules) -> None:
    """LM3, learned after watching the shots, with the default budget: >= 90 of 100 seeded
    random starts within 8 s. Measured: see docs/results.md."""
    assert [matches(m.spec, "LM3") for m in shot_modules] == [True]
    assert evaluate(shot_modules[0], 100, seed=123_000)["successes"] >= 90


def test_a_learned_approach_explains_the_shots_approach_so_only_lm3_is_new(
    shots, pass_modules
) -> None:
    """Watching 41 shots with the pass modules learned: exactly one new module, the paper's LM3
    (ball and goal lined up, ball straight ahead), and no second approach module. With an empty
    repertoire the same shots yield both the approach and LM3."""
    _, traces = shots
    with_repertoire = discover(traces, WATCH, DISCOVERY, pass_modules, "shoot", first_index=3).specs
    assert len(with_repertoire) == 1
    assert matches(with_repertoire[0], "LM3")
    assert not any(matches(s, "LM1") for s in with_repertoire)
    empty = discover(traces, WATCH, DISCOVERY, [], "shoot").specs
    assert any(matches(s, "LM1") for s in empty)
    assert any(
        s.variable_names != ("ball_distance", "ball_angle") and "goal_angle" in s.variable_names
        for s in empty
    )


def test_the_integrated_pass_reaches_the_receiver(passes, pass_modules) -> None:
    """The options hierarchy over the learned pass modules and the kick, trained for 600
    attempts on the inferred result, gets the ball to the receiver (under its control) in at
    least 85 of 100 seeded attempts. Measured: see docs/results.md."""
    _, traces = passes
    result = infer_result(traces, DISCOVERY, "pass")
    task = OptionsTask(
        pass_modules, result, "pass", HierarchyConfig(), partners={"receiver": "receive"}
    )
    hierarchy = Hierarchy(task)
    hierarchy.train(seed=0)
    assert hierarchy.evaluate(100, seed=7_000)["successes"] >= 85


def test_module_specs_round_trip_through_json(pass_modules) -> None:
    for module in pass_modules:
        text = module.spec.to_json()  # starts hold NaN (unseen variables), != itself
        again = ModuleSpec.from_json(text)
        assert again.to_json() == text
        assert (again.variables, again.name, again.behavior) == (
            module.spec.variables,
            module.spec.name,
            module.spec.behavior,
        )
        assert np.isfinite(module.stats.value_range).all()
