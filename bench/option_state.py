"""The higher level's state over a growing repertoire: shared evaluations against none.

A behaviour learned before is an option of a later one, and its value in the later state is its
own best option value, computed over its own options: the same modules and the earlier
behaviours again. `learner.act.option_set.Evaluations` computes each module, encoding and
behaviour once per feature vector; the peer, measured in the same run, shares nothing (what the
state cost before: a behaviour nested k deep evaluated every module up to 2^k times). Both give
the same state to the bit, which the script checks.

Untrained networks of the real sizes (the cost does not depend on the weights): seven modules,
the paper's LM1-LM3 and four more over the suite's variables, and a chain of behaviours, each
having every earlier one as an option, as a run over six behaviours builds.

Run::

    python bench/option_state.py
"""

from __future__ import annotations

import numpy as np
import torch
from timing import best_of
from torchrl.modules import MLP

from learner.act.dqn import DQNConfig
from learner.act.modules import BehaviorModule
from learner.act.option_set import Evaluations, LearnedBehavior, OptionSet
from learner.act.practice import module_input_size
from learner.act.primitives import PRIMITIVE_NAMES
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import FEATURES

KICKS = (0.3, 0.45, 0.6, 0.75, 0.9, 1.0)
GOALS = {
    "LM1": {"ball_distance": 0.05, "ball_angle": 0.0},
    "LM2": {"ball_distance": 0.05, "ball_angle": 0.0, "ball_receiver_angle": 0.0},
    "LM3": {"ball_distance": 0.05, "ball_angle": 0.0, "ball_goal_angle": 0.0},
    "LM4": {"ball_distance": 0.75, "ball_angle": 0.0, "receiver_angle": 0.0},
    "LM5": {"ball_distance": 1.75, "ball_angle": 0.0, "ball_own_goal_angle": 3.1},
    "LM6": {"ball_distance": 0.05, "ball_angle": 0.0, "own_goal_angle": 3.1},
    "LM7": {"ball_distance": 0.05, "ball_angle": 0.0, "ball_own_goal_angle": 1.5},
}
RESULTS = ["ball_receiver_distance", "ball_goal_distance", "ball_speed", "ball_distance"]


class _Unshared(Evaluations):
    """The peer: every lookup misses, so every nested behaviour evaluates everything again."""

    def __contains__(self, key: object) -> bool:
        return False


def _spec(name: str, goal: dict[str, float]) -> ModuleSpec:
    return ModuleSpec(name, tuple(VariableGoal(v, "reach", c, 0.1, 1.0) for v, c in goal.items()))


def _behaviors(depth: int, modules: tuple[BehaviorModule, ...]) -> list[LearnedBehavior]:
    """A chain of `depth` behaviours, each with every earlier one as an option."""
    chain: list[LearnedBehavior] = []
    for k in range(depth):
        result = _spec(f"B{k}", {RESULTS[k % len(RESULTS)]: 0.1})
        options = OptionSet(modules, tuple(chain), result, KICKS)
        network = MLP(in_features=options.state_size(), out_features=len(options), num_cells=[64])
        chain.append(LearnedBehavior(f"B{k}", network, options))
    return chain


def main() -> None:
    torch.manual_seed(0)
    hidden = list(DQNConfig().hidden)
    specs = [_spec(n, g) for n, g in GOALS.items()]
    modules = tuple(
        BehaviorModule(s, MLP(module_input_size(s), len(PRIMITIVE_NAMES), num_cells=hidden))
        for s in specs
    )
    rng = np.random.default_rng(0)
    features = [rng.uniform(-2.0, 4.0, len(FEATURES)) for _ in range(50)]
    print("| behaviours nested | shared (ms per state) | unshared (ms per state) | ratio |")
    print("|---|---|---|---|")
    for depth in range(6):
        chain = _behaviors(depth + 1, modules)
        top = chain[-1].options

        def states(make, top=top):
            return [top.state(f, True, make()) for f in features]

        shared_s, shared = best_of(5, lambda: states(Evaluations))
        unshared_s, unshared = best_of(5, lambda: states(_Unshared))
        if not all(np.array_equal(a, b) for a, b in zip(shared, unshared, strict=True)):
            raise SystemExit(f"depth {depth}: the shared state differs from the unshared one")
        per = 1e3 / len(features)
        print(
            f"| {depth} | {shared_s * per:.2f} | {unshared_s * per:.2f} | "
            f"{unshared_s / shared_s:.1f}x |"
        )


if __name__ == "__main__":
    main()
