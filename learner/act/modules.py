"""Behaviour modules: a discovered spec plus the Q-network learned for it in the observer's body.

A module acts greedily on the observer's *own* variables (`BehaviorModule.act`), and its state
value (max over actions of Q, mapped to 0..1 by `TrainingStats.value_range`) evaluated on the
*demonstrator's* variables is what the suppression of attention (eqs. 6-9) uses once the module
is learned. `evaluate` measures a module's greedy success from seeded starts; `save_module` and
`load_module` store it in a repertoire. Training is `learner.act.training`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from functools import partial

import numpy as np
import torch

from learner.act.cores import attempts_later, run_attempts
from learner.act.dqn import DQNConfig, out_of_reach
from learner.act.narrowing import ClosestApproach
from learner.act.practice import (
    PracticeConfig,
    PracticeEnv,
    module_input_size,
    module_inputs,
    potential,
    reached,
)
from learner.act.primitives import PRIMITIVE_NAMES
from learner.act.repertoire import Repertoire, RepertoireError
from learner.discovery.spec import ModuleSpec
from msl_env import RobotConfig, SoccerConfig


@dataclass
class TrainingStats:
    frames: int = 0
    updates: int = 0
    curve: list[dict] = field(default_factory=list)
    """Learning-curve points: frames, success rate, mean return."""
    seconds: float = 0.0
    value_range: tuple[float, float] = (0.0, 1.0)
    """5th and 95th percentile of the unshaped value over states of greedy practice: `value`
    maps them to 0 and 1, so every module's value has the scale the suppression assumes."""
    resumed_from: list[int] = field(default_factory=list)
    """Frames at which training resumed from a checkpoint (one entry per resume)."""
    shaping: float = 0.0
    """Weight of the practice's potential; the learned Q includes the potential's future gains,
    so the value of reaching the goal is Q + phi (Ng et al. 1999)."""
    stopped: bool = False
    """Training stopped before its budget: a curve point and its confirmation reached
    `DQNConfig.stop_at` (a resumed run does not train on)."""


def _mlp(spec: ModuleSpec, hidden: tuple[int, ...]) -> torch.nn.Module:
    from torchrl.modules import MLP

    return MLP(
        in_features=module_input_size(spec),
        out_features=len(PRIMITIVE_NAMES),
        num_cells=list(hidden),
    )


class BehaviorModule:
    """A spec and its learned Q-network; acts on the observer's own variables."""

    def __init__(
        self, spec: ModuleSpec, network: torch.nn.Module, stats: TrainingStats | None = None
    ):
        self.spec = spec
        self.network = network
        self.stats = stats or TrainingStats()

    @property
    def name(self) -> str:
        return self.spec.name

    def q_values(self, features: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self.network(torch.from_numpy(module_inputs(self.spec, features))).numpy()

    def unshaped_value(self, features: np.ndarray) -> np.ndarray:
        """(T,) max_a Q + phi: with potential-based shaping the learned Q(s) is the task's value
        minus phi(s), which is *higher* far from the goal; adding phi back gives the value of
        reaching the goal, which rises as the demonstrator approaches it."""
        q = self.q_values(features).max(axis=1)
        return q + potential(self.spec, features, RobotConfig(), self.stats.shaping)

    def value(self, features: np.ndarray) -> np.ndarray:
        """(T,) `unshaped_value` mapped so its practice range `value_range` is 0..1; NaN where a
        goal variable is unobserved. This is what the suppression of attention uses."""
        lo, hi = self.stats.value_range
        v = (self.unshaped_value(features) - lo) / max(hi - lo, 1e-6)
        observed = ~np.isnan(np.atleast_2d(features)[:, self.spec.columns]).any(axis=1)
        return np.where(observed, v, np.nan)

    def in_goal(self, features: np.ndarray) -> np.ndarray:
        return self.spec.in_goal(features)

    def reached(self, features: np.ndarray, odometry: np.ndarray) -> bool:
        """Whether the observer with its own (F,) `features` and `odometry` has reached the goal
        as practice judged it (`learner.act.practice.reached`): where the option ends."""
        return reached(self.spec, features, odometry)

    def act(self, features: np.ndarray) -> int:
        """Greedy motion primitive for one feature vector."""
        return int(np.argmax(self.q_values(features)[0]))

    def act_encoded(self, inputs: np.ndarray) -> int:
        """Greedy motion primitive for already encoded inputs (a practice env's observation)."""
        with torch.no_grad():
            return int(
                self.network(torch.from_numpy(np.asarray(inputs, dtype=np.float32)[None])).argmax()
            )


def evaluate(
    module: BehaviorModule,
    episodes: int = 100,
    seed: int = 10_000,
    practice: PracticeConfig | None = None,
    env_config: SoccerConfig | None = None,
    start: str = "random",
    give_up_below: float | None = None,
    unmet: bool = False,
) -> dict:
    """Greedy success rate over `episodes` seeded attempts from `start` ("random"/"observed");
    with `give_up_below`, over the attempts run until that rate is out of reach
    (`learner.act.dqn.out_of_reach`). Shared with the second core inside
    `learner.act.cores.two_cores`. With `unmet`, the result's ``unmet`` counts, per goal
    variable, the failed attempts that left it unmet where they came closest to the goal, and
    ``unmet_by_failure`` lists each failure's (`learner.act.narrowing`; a per-step cost the
    learning-curve points do without)."""
    attempts = partial(_attempts, module, practice, env_config, start, unmet)
    return _summary(run_attempts(attempts, seed, episodes, give_up_below), unmet)


def evaluate_later(
    module: BehaviorModule,
    episodes: int,
    seed: int,
    practice: PracticeConfig | None = None,
    env_config: SoccerConfig | None = None,
) -> Callable[[], dict]:
    """``later()`` gives ``evaluate(module, episodes, seed, practice, env_config)``, computed
    meanwhile on the second core when it is free (`learner.act.cores.attempts_later`): `module`
    must not be trained until then."""
    attempts = partial(_attempts, module, practice, env_config, "random", False)
    outcomes = attempts_later(attempts, seed, episodes)
    return lambda: _summary(outcomes(), unmet=False)


def _summary(outcomes: list, unmet: bool) -> dict:
    """`evaluate`'s result from the attempts' outcomes."""
    successes, returns, seconds, left = zip(*outcomes, strict=True)
    successes, returns, seconds = np.array(successes), np.array(returns), np.array(seconds)
    counts = {}
    if unmet:
        failed = [
            list(names) for names, success in zip(left, successes, strict=True) if not success
        ]
        counts = {
            "unmet": dict(Counter(name for names in failed for name in names)),
            "unmet_by_failure": failed,
        }
    return {
        "episodes": len(outcomes),
        "successes": int(successes.sum()),
        "success_rate": float(successes.mean()),
        "mean_return": float(returns.mean()),
        "mean_seconds": float(seconds.mean()),
        "failures": int((~successes).sum()),
        **counts,
    }


def _attempts(
    module: BehaviorModule,
    practice: PracticeConfig | None,
    env_config: SoccerConfig | None,
    start: str,
    track_unmet: bool,
    seeds: Sequence[int],
    episodes: int,
    give_up_below: float | None,
) -> list[tuple[bool, float, float, tuple[str, ...]]]:
    """(success, return, seconds, the goal variables a failure left unmet at its closest
    approach when `track_unmet`: `learner.act.narrowing.ClosestApproach`, else none) of greedy
    attempts from `seeds`, until `give_up_below` is out of reach for an evaluation of
    `episodes` (`learner.act.cores.Attempts`)."""
    env = PracticeEnv(module.spec, practice, env_config)
    outcomes, successes = [], 0
    for k, seed in enumerate(seeds):
        if out_of_reach(successes, k, episodes, give_up_below):
            break
        obs, _ = env.reset(seed=seed, options={"start": start})
        total, steps, done = 0.0, 0, False
        closest = ClosestApproach(module.spec) if track_unmet else None
        while not done:
            obs, reward, terminated, truncated, info = env.step(module.act_encoded(obs))
            if closest is not None:
                closest.update(env.features)
            total += reward
            steps += 1
            done = terminated or truncated
        successes += int(info["success"])
        unmet = () if info["success"] or closest is None else closest.unmet()
        outcomes.append((bool(info["success"]), total, steps * env.dt, unmet))
    env.close()
    return outcomes


def save_module(
    repertoire: Repertoire, module: BehaviorModule, evaluation: dict | None = None
) -> None:
    """Store `module` (spec, weights, statistics) in `repertoire`."""
    info = {
        "kind": "mlp",
        "hidden": list(_hidden(module.network)),
        "inputs": module_input_size(module.spec),
    }
    stats = {**asdict(module.stats), "evaluation": evaluation or {}}
    repertoire.save(module.spec, module.network, info, stats)


def load_module(repertoire: Repertoire, name: str) -> BehaviorModule:
    """Rebuild module `name` from `repertoire` (weights loaded with ``weights_only=True``)."""
    spec = repertoire.spec(name)
    info = repertoire.network_info(name)
    if info.get("inputs", module_input_size(spec)) != module_input_size(spec):
        raise RepertoireError(
            f"{repertoire.folder(name) / 'network.json'}: module {name!r} was stored with "
            f"{info['inputs']} inputs, and this version gives it {module_input_size(spec)} (its "
            "variables, then where the bodies they are about lie): retrain it"
        )
    network = _mlp(spec, tuple(info.get("hidden", DQNConfig().hidden)))
    repertoire.load_weights(name, network)
    stats = repertoire.stats(name)
    fields = ("frames", "updates", "curve", "seconds", "resumed_from", "stopped")
    known = {k: stats[k] for k in fields if k in stats}
    if "value_range" in stats:
        known["value_range"] = tuple(stats["value_range"])
    known["shaping"] = stats.get("shaping", 0.0)
    return BehaviorModule(spec, network, TrainingStats(**known))


def load_modules(repertoire: Repertoire) -> list[BehaviorModule]:
    """Every learned behaviour module of `repertoire`, in the order they were added (the
    hierarchies stored beside them are not modules)."""
    return [load_module(repertoire, name) for name in repertoire.module_names()]


def _hidden(network: torch.nn.Module) -> tuple[int, ...]:
    linear = [m for m in network.modules() if isinstance(m, torch.nn.Linear)]
    return tuple(m.out_features for m in linear[:-1])
