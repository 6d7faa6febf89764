"""A behaviour learned before as an option of a later one: it runs its own greedy choices until
its result holds, discounts as one SMDP step, drops out of the initiation set once its result
holds, travels to the second core, and is stored and rebuilt with the hierarchy that uses it; a
state over nested behaviours evaluates each module once."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest
import torch

from learner.act.hierarchy import Hierarchy, load_behavior, load_hierarchy, save_hierarchy
from learner.act.modules import BehaviorModule, _mlp
from learner.act.option_set import Evaluations, LearnedBehavior, OptionSet
from learner.act.options import HierarchyConfig, OptionsTask
from learner.act.primitives import PRIMITIVE_NAMES
from learner.act.repertoire import Repertoire, RepertoireError
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import FEATURES
from tests.learner.act.option_specs import APPROACH
from tests.learner.act.option_specs import RESULT as SHOT

AT_BALL = ModuleSpec("REACH", (VariableGoal("ball_distance", "reach", 0.04, 0.08, 1.0),))
KICKS = HierarchyConfig(kick_powers=(0.5, 1.0))


class Forward(BehaviorModule):
    """A module that always drives straight ahead (onto a ball straight ahead)."""

    def act(self, features: np.ndarray) -> int:
        return PRIMITIVE_NAMES.index("forward")


def _forward() -> Forward:
    torch.manual_seed(0)
    return Forward(APPROACH, _mlp(APPROACH, (8,)))


def _preferring_the_module(options: OptionSet) -> torch.nn.Module:
    """A higher level that always prefers its first option (the module) where it may start."""
    network = torch.nn.Linear(options.state_size(), len(options))
    with torch.no_grad():
        network.weight.zero_()
        network.bias.copy_(torch.tensor([1.0] + [0.0] * (len(options) - 1)))
    return network


def _ball_one_metre_ahead(task: OptionsTask) -> None:
    task.reset(seed=0)
    task._obs = task.soccer.reset(
        seed=0,
        options={
            "scenario": "shoot",
            "poses": {"observer": (-2.0, 0.0, 0.0)},
            "ball": (-2.0 + 0.25 + 0.11 + 1.0, 0.0),
            "absent": ["passer"],
        },
    )[0]["observer"]


def test_a_behaviour_option_runs_its_own_choices_until_its_result_holds() -> None:
    module = _forward()
    inner = OptionSet((module,), (), AT_BALL, KICKS.kick_powers)
    reach = LearnedBehavior("REACH", _preferring_the_module(inner), inner)
    task = OptionsTask([module], SHOT, "shoot", KICKS, behaviors=[reach])
    assert task.option_names == ["LM1", "REACH", "kick@0.50", "kick@1.00"]
    _ball_one_metre_ahead(task)
    assert task.state_size() == len(task.state())
    assert task.available().tolist() == [True, True, False, False]
    _, reward, terminated, truncated, decisions = task.step(1)
    assert reach.in_goal(task._features()) and not (terminated or truncated)
    assert 5 <= decisions < round(KICKS.option_time_limit / task.decision_dt)
    gamma = KICKS.gamma  # one SMDP step: the module's decisions, discounted in turn
    assert reward == pytest.approx(-KICKS.step_cost * sum(gamma**i for i in range(decisions)))
    assert not task.available()[1]  # its result holds: it may not start
    task.soccer.close()


def test_a_task_with_a_behaviour_option_travels_to_the_second_core_whole() -> None:
    module = _forward()
    inner = OptionSet((module,), (), AT_BALL, KICKS.kick_powers)
    reach = LearnedBehavior("REACH", _preferring_the_module(inner), inner)
    task = OptionsTask([module], SHOT, "shoot", KICKS, behaviors=[reach])
    copy = pickle.loads(pickle.dumps(task))
    assert copy.option_names == task.option_names
    np.testing.assert_array_equal(copy.reset(seed=4), task.reset(seed=4))
    assert copy.behaviors[0].choose(copy._features(), False) == 0
    task.soccer.close()
    copy.soccer.close()


@pytest.fixture
def stored(tmp_path) -> tuple[Repertoire, OptionsTask, Hierarchy]:
    """REACH (over the module) stored, then SHOOT over the module and REACH as an option."""
    module = _forward()
    repertoire = Repertoire(tmp_path / "rep")
    inner_task = OptionsTask([module], AT_BALL, "shoot", KICKS)
    save_hierarchy(repertoire, "REACH", Hierarchy(inner_task, seed=1), AT_BALL, {}, {})
    inner_task.soccer.close()
    reach = load_behavior(repertoire, "REACH", [module])
    task = OptionsTask([module], SHOT, "shoot", KICKS, behaviors=[reach])
    outer = Hierarchy(task, seed=2)
    save_hierarchy(repertoire, "SHOOT", outer, SHOT, {}, {})
    yield repertoire, task, outer
    task.soccer.close()


def test_a_stored_hierarchy_rebuilds_the_behaviours_it_ran_as_options(stored) -> None:
    repertoire, task, outer = stored
    assert repertoire.behavior_names() == ["REACH", "SHOOT"]
    loaded = load_hierarchy(repertoire, "SHOOT", list(task.modules), HierarchyConfig())
    assert loaded.task.option_names == ["LM1", "REACH", "kick@0.50", "kick@1.00"]
    state = task.reset(seed=5)
    np.testing.assert_array_equal(loaded.task.reset(seed=5), state)
    with torch.no_grad():
        assert torch.equal(
            loaded.network(torch.from_numpy(state[None])),
            outer.network(torch.from_numpy(state[None])),
        )
    f = task._features()
    assert loaded.task.behaviors[0].value(f, False) == task.behaviors[0].value(f, False)
    loaded.task.soccer.close()


def test_a_damaged_record_of_behaviour_options_is_named(stored) -> None:
    repertoire, task, _ = stored
    path = repertoire.folder("SHOOT") / "network.json"
    info = json.loads(path.read_text())
    path.write_text(json.dumps({**info, "behaviors": "REACH"}))
    with pytest.raises(RepertoireError, match="'behaviors' should be a list"):
        load_hierarchy(repertoire, "SHOOT", list(task.modules), HierarchyConfig())
    path.write_text(json.dumps({**info, "behaviors": []}))  # REACH then read as a module
    with pytest.raises(ValueError, match=r"needs modules \['REACH'\]"):
        load_hierarchy(repertoire, "SHOOT", list(task.modules), HierarchyConfig())
    reach = repertoire.folder("REACH") / "network.json"  # REACH, an option of SHOOT, has SHOOT
    reach_info = json.loads(reach.read_text())
    reach.write_text(json.dumps({**reach_info, "behaviors": ["SHOOT"]}))
    path.write_text(json.dumps(info))
    with pytest.raises(RepertoireError, match=r"'REACH' has \['SHOOT'\] as options"):
        load_hierarchy(repertoire, "SHOOT", list(task.modules), HierarchyConfig())
    reach.write_text(json.dumps(reach_info))
    path.write_text(json.dumps({**info, "state_size": info["state_size"] + 1}))
    with pytest.raises(RepertoireError, match="damaged"):
        load_hierarchy(repertoire, "SHOOT", list(task.modules), HierarchyConfig())


class Counted(BehaviorModule):
    """A module that counts its value evaluations."""

    calls = 0

    def value(self, features: np.ndarray) -> np.ndarray:
        Counted.calls += 1
        return super().value(features)


class Unshared(Evaluations):
    """What the state cost before sharing: every lookup misses."""

    def __contains__(self, key: object) -> bool:
        return False


def _chain(depth: int) -> tuple[Counted, list[LearnedBehavior]]:
    """`depth` behaviours, each with the module and every earlier behaviour as options."""
    torch.manual_seed(0)
    module = Counted(APPROACH, _mlp(APPROACH, (8,)))
    chain: list[LearnedBehavior] = []
    for k in range(depth):
        options = OptionSet((module,), tuple(chain), AT_BALL, KICKS.kick_powers)
        network = torch.nn.Linear(options.state_size(), len(options))
        chain.append(LearnedBehavior(f"B{k}", network, options))
    return module, chain


def test_nested_behaviours_share_one_evaluation_of_each_module_per_state() -> None:
    """Four behaviours deep, the state evaluates the module once (unshared: 2^4 = 16 times)
    and is the unshared state to the bit."""
    _, chain = _chain(5)
    top = chain[-1].options
    features = np.random.default_rng(0).uniform(-1.0, 2.0, len(FEATURES))
    Counted.calls = 0
    shared = top.state(features, True)
    assert Counted.calls == 1
    Counted.calls = 0
    unshared = top.state(features, True, Unshared())
    assert Counted.calls == 2**4
    assert np.array_equal(shared, unshared)


def test_a_task_evaluates_afresh_after_every_control_step() -> None:
    """The task keeps one evaluation per observation: after a step its state is the state
    computed from nothing at the new features."""
    module, chain = _chain(2)
    task = OptionsTask([module], SHOT, "shoot", KICKS, behaviors=chain)
    _ball_one_metre_ahead(task)
    before = task.state()
    after, *_ = task.step(0)
    fresh = task.options.state(task._features(), task._kick_available(), Evaluations())
    assert np.array_equal(after, fresh) and not np.array_equal(before, after)
    task.soccer.close()
