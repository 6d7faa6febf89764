"""A flat learner against the options hierarchy on the pass, at the same env-step budget.

Both learn on the same torchrl stack and are scored by the same test:

- hierarchy: as in ``tests/acceptance/test_learning.py``: ``record("pass", 41, seed=0)``, watched
  (`learner.observe.watcher.watch_set`), the modules discovered with an empty repertoire, given
  their observed starts (`learner.discovery.with_observed_starts`), each trained by
  `learner.act.training.train_module` (``DQNConfig()``, seed k), the result inferred
  (`learner.discovery.outcome.infer_result`), the hierarchy (`learner.act.hierarchy`,
  ``HierarchyConfig()``, receiver ``receive``) trained with seed 0. Its env steps: every module's
  practice decisions x `DECISION_REPEAT` plus the hierarchy's own (``HierarchyStats.env_steps``), as
  ``learner.loop.stages.BehaviorStages`` counts them. With ``--from-run RUN`` the hierarchy's
  numbers, result region and evaluation seeds are read from a finished ``msl-learn run`` folder
  instead (``summary.json``: ``behaviors.pass.training_env_steps`` and its evaluation).
- flat: one DQN from the observer's full observation to one action per decision, trained for the
  hierarchy's env steps (``--budget-factor`` times them). The state: every entry of the observer's
  ``soccer_v0`` observation, normalised (distances / 5 m, each bearing and heading as its sine and
  cosine, odometry over the top speed and turn rate, flags as they are); 28 inputs. The actions:
  the 14 motion primitives of `learner.act.primitives` (one decision, two control steps) and the
  hierarchy's kick options (`HierarchyConfig.kick_powers`, with the same line-up and watching the
  ball afterwards). It *is* `OptionsTask` with every primitive as an option that lasts one
  decision and no modules: the same starts (the observer in the passer's place, the receiver
  playing ``receive``), the same kick initiation set (passed as the action mask, as to the
  hierarchy), the same reward (the inferred result reproduced: +1 at the end, minus
  `HierarchyConfig.step_cost` per decision), the same 20 s limit. Learner: torchrl's `Collector`
  over a `GymWrapper`, `QValueActor` on an `MLP` (64, 64), `EGreedyModule` (annealed over
  `DQNConfig.eps_fraction` of the budget's env steps), the modules' replay buffer
  (`learner.act.dqn.replay_buffer`: n-step transitions), `DQNLoss` (double DQN, smooth L1,
  `HierarchyConfig.gamma` per decision as the hierarchy's), `SoftUpdate`: ``DQNConfig()``'s batch,
  learning rate, updates per collected frame, buffer and gradient clipping, as `train_module` uses
  them.

Both keep the weights of their best learning-curve point (20 greedy attempts on seeds of their
own; the flat learner evaluates every tenth of its budget), both are tested on the same 100
seeded attempts (seeds 7000-7099, or the run's own with ``--from-run``). Success is the env's
true scenario success (the receiver has the ball under control after the kick); the inferred
result reached is printed too. The flat learner "reaches" the hierarchy's success at the first
curve point whose 20-attempt rate is at least the hierarchy's and whose 100 test attempts confirm
it. Learning-curve evaluations are not counted as env steps (the hierarchy's are not either).

The aim: the hierarchy needs at least 5x fewer env steps. Run it (about 10 minutes: 614 s
on a shared 2-core machine; ``--quick`` is a smoke test of a minute or two)::

    .venv/bin/python bench/flat_baseline.py [--from-run RUN] [--quick]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path
from typing import ClassVar

import gymnasium
import numpy as np
import torch
from gymnasium import spaces

from demonstrators import record
from learner import seeds
from learner.act import Hierarchy, HierarchyConfig, OptionsTask, train_module
from learner.act.dqn import BestWeights, DQNConfig, DQNLearner, replay_buffer
from learner.act.primitives import DECISION_REPEAT, PRIMITIVE_NAMES
from learner.act.repertoire import Repertoire
from learner.discovery import CANDIDATES, DiscoveryConfig, discover, with_observed_starts
from learner.discovery.outcome import infer_result
from learner.discovery.spec import ModuleSpec
from learner.observe.feature_noise import CameraNoise
from learner.observe.watcher import WatchConfig, watch_set
from msl_env import SoccerConfig, observation_layout

WATCH = WatchConfig()
DISCOVERY = DiscoveryConfig(variables=CANDIDATES)
DISTANCE_SCALE = 5.0
"""Metres per unit of a normalised distance."""


# ------------------------------------------------------------------------------- the flat task
class _NoSpec:
    """What `OptionsTask` reads of a module's spec, for a primitive: no input columns and no
    variable to keep (so none can be lost)."""

    columns: ClassVar[list[int]] = []  # a list: an empty tuple would index every column

    def kept(self, features: np.ndarray) -> np.ndarray:
        return np.zeros(0, dtype=bool)

    def lost(self, features: np.ndarray, held: np.ndarray) -> bool:
        return False


class _Primitive:
    """A motion primitive as an option of one decision: what `OptionsTask.step` asks of a module
    (a name, a goal that never holds, a spec with nothing to keep, a greedy action)."""

    spec = _NoSpec()

    def __init__(self, index: int):
        self.index = index
        self.name = PRIMITIVE_NAMES[index]

    def in_goal(self, features: np.ndarray) -> np.ndarray:
        return np.zeros(len(features), dtype=bool)

    def reached(self, features: np.ndarray, odometry: np.ndarray) -> bool:
        return False

    def act(self, features: np.ndarray) -> int:
        return self.index


def normalise(obs: np.ndarray, env_config: SoccerConfig) -> np.ndarray:
    """The observer's observation as network inputs (see the module docstring)."""
    robot = env_config.robot
    out = []
    for name, x in zip(observation_layout("observer").names, obs, strict=True):
        field = name.split(".")[1]
        if field == "distance":
            out.append(x / DISTANCE_SCALE)
        elif field in ("bearing", "heading"):
            out += [math.sin(x), math.cos(x)]
        elif field in ("vx", "vy"):
            out.append(x / robot.max_speed)
        elif field == "turn_rate":
            out.append(x / robot.max_turn_rate)
        else:  # visibility flags, kicker readiness
            out.append(x)
    return np.asarray(out, dtype=np.float32)


class FlatTask(OptionsTask):
    """`OptionsTask` with the primitives as one-decision options and the normalised observation
    as its state: a flat learner's MDP with everything else (starts, partners, kick, reward,
    limits) the hierarchy's."""

    def __init__(
        self,
        result: ModuleSpec,
        scenario: str,
        config: HierarchyConfig,
        env_config: SoccerConfig,
        partners: dict[str, str],
    ):
        one_decision = env_config.dt * DECISION_REPEAT
        config = dataclasses.replace(config, option_time_limit=one_decision)
        primitives = [_Primitive(i) for i in range(len(PRIMITIVE_NAMES))]
        super().__init__(primitives, result, scenario, config, env_config, partners=partners)
        self.env_config = env_config

    def state_size(self) -> int:
        return len(normalise(np.zeros(len(observation_layout("observer").names)), self.env_config))

    def state(self) -> np.ndarray:
        return normalise(self._obs, self.env_config)


class FlatEnv(gymnasium.Env):
    """`FlatTask` as a gymnasium env (for torchrl's `GymWrapper` and `Collector`); counts the
    env steps it takes."""

    def __init__(self, task: FlatTask):
        self.task = task
        n = task.state_size()
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(-np.inf, np.inf, (n,), np.float32),
                "action_mask": spaces.Box(0, 1, (task.n_options,), bool),
            }
        )
        self.action_space = spaces.Discrete(task.n_options)
        self.env_steps = 0

    def _obs(self, state: np.ndarray) -> dict:
        return {"observation": state, "action_mask": self.task.available()}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        return self._obs(self.task.reset(int(self.np_random.integers(2**31)))), {}

    def step(self, action):
        before = self.task.env_steps
        state, reward, terminated, truncated, _ = self.task.step(int(action))
        self.env_steps += self.task.env_steps - before
        info = {"success": self.task.success, "reached": self.task.reached}
        return self._obs(state), reward, terminated, truncated, info


# ---------------------------------------------------------------------------- the flat learner
def train_flat(
    make_task,
    budget: int,
    hierarchy_rate: float,
    test: tuple[int, int],
    dqn: DQNConfig,
    gamma: float,
    curve_points: int = 10,
    curve_episodes: int = 20,
    seed: int = 0,
) -> dict:
    """DQN on `FlatEnv` for `budget` env steps; returns the learning curve, the steps at which
    it first reached `hierarchy_rate` on the `test` attempts (episodes, first seed) and the
    test of its best curve point."""
    from torchrl.collectors import Collector
    from torchrl.envs import GymWrapper
    from torchrl.modules import MLP

    torch.manual_seed(seed)
    gym_env = FlatEnv(make_task())
    env = GymWrapper(gym_env)
    env.set_seed(seed)
    network = MLP(
        in_features=gym_env.task.state_size(),
        out_features=gym_env.task.n_options,
        num_cells=list(dqn.hidden),
    )
    learner = DQNLearner.build(
        network,
        env.action_spec,
        dqn,
        gamma,
        max(1, int(dqn.eps_fraction * budget)),  # in env steps
        action_mask_key="action_mask",
    )
    greedy = learner.greedy
    buffer = replay_buffer(dqn, gamma)  # n-step transitions, as the modules' practice
    collector = Collector(
        env,
        learner.policy,
        frames_per_batch=dqn.frames_per_batch,
        total_frames=-1,
        init_random_frames=dqn.init_random_frames,
        auto_register_policy_transforms=False,  # as `train_module` runs it (no InitTracker)
    )
    evaluator = Hierarchy(make_task(), network)  # greedy attempts on a task of its own
    curve, best, reached = [], BestWeights(), None
    frames = updates = 0
    next_point = budget / curve_points
    for batch in collector:
        buffer.extend(batch.reshape(-1))
        frames += batch.numel()
        anneal = min(1.0, gym_env.env_steps / greedy.annealing_num_steps)
        greedy.eps.fill_(dqn.eps_start + (dqn.eps_end - dqn.eps_start) * anneal)
        if len(buffer) >= dqn.batch_size and frames > dqn.init_random_frames:
            learner.gradient_steps(buffer, dqn)
            updates += dqn.updates_per_batch
        if gym_env.env_steps >= next_point or gym_env.env_steps >= budget:
            curve_seed = seeds.HIERARCHY_CURVE + len(curve) * 1_000
            point = evaluator.evaluate(curve_episodes, seed=curve_seed)
            entry = {"env_steps": gym_env.env_steps, "decisions": frames, **point}
            if reached is None and point["success_rate"] >= hierarchy_rate:
                confirm = evaluator.evaluate(*test)
                entry["test"] = confirm
                if confirm["success_rate"] >= hierarchy_rate:
                    reached = gym_env.env_steps
            curve.append(entry)
            print(
                f"  flat {gym_env.env_steps:>7} env steps ({frames} decisions): "
                f"{point['successes']}/{point['episodes']} curve attempts succeed, "
                f"eps {greedy.eps.item():.2f}",
                flush=True,
            )
            best.offer(point, network)
            next_point += budget / curve_points
        if gym_env.env_steps >= budget:
            break
    collector.shutdown()
    used = gym_env.env_steps
    best.restore(network)
    return {
        "env_steps": used,
        "decisions": frames,
        "updates": updates,
        "curve": curve,
        "reached_at": reached,
        "test": evaluator.evaluate(*test),
    }


# ------------------------------------------------------------------------------ the hierarchy
def train_hierarchy(
    episodes: int, dqn: DQNConfig, hierarchy: HierarchyConfig, test: tuple[int, int]
) -> dict:
    """The pass acquired as in ``tests/acceptance/test_learning.py``; its test and env steps."""
    data = record("pass", episodes, seed=0)
    traces = watch_set([ep.observations for ep in data.episodes()], WATCH, CameraNoise())
    specs = with_observed_starts(
        traces, discover(traces, WATCH, DISCOVERY, [], "pass").specs, WATCH
    )
    result = infer_result(traces, DISCOVERY, "pass")
    partners = {
        a: p for a, p in data.metadata["policies"].items() if a not in ("passer", "observer")
    }
    modules = []
    for k, spec in enumerate(specs):
        modules.append(train_module(spec, dqn, seed=k))
        print(f"  module {spec.name} {spec.variable_names}: {modules[-1].stats.frames} decisions")
    task = OptionsTask(modules, result, "pass", hierarchy, partners=partners)
    learner = Hierarchy(task)
    learner.train(seed=0)
    module_steps = sum(m.stats.frames * DECISION_REPEAT for m in modules)
    return {
        "modules": [m.name for m in modules],
        "module_env_steps": module_steps,
        "hierarchy_env_steps": learner.stats.env_steps,
        "env_steps": module_steps + learner.stats.env_steps,
        "test": learner.evaluate(*test),
        "result": result,
        "partners": partners,
    }


def from_run(root: Path) -> tuple[dict, tuple[int, int]]:
    """The pass hierarchy of a finished loop run: its numbers, result and test seeds."""
    config = json.loads((root / "config.json").read_text())
    index = config["behaviors"].index("pass")
    summary = json.loads((root / "summary.json").read_text())["behaviors"]["pass"]
    result = ModuleSpec.from_json((root / "specs" / "result_pass.json").read_text())
    hierarchy = json.loads((root / "hierarchy" / "pass.json").read_text())
    behavior_seed = config["seed"] + seeds.BEHAVIOR_STRIDE * index
    test = (summary["hierarchy"]["episodes"], seeds.HIERARCHY_EVALUATION + behavior_seed)
    return {
        "modules": summary["discovery"]["new"],
        "module_env_steps": summary["training_env_steps"] - hierarchy["stats"]["env_steps"],
        "hierarchy_env_steps": hierarchy["stats"]["env_steps"],
        "env_steps": summary["training_env_steps"],
        "test": summary["hierarchy"],
        "result": result,
        "partners": Repertoire(root / "repertoire").network_info("PASS")["partners"],
    }, test


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="smoke test: tiny budgets")
    parser.add_argument("--from-run", type=Path, help="read the hierarchy from this run folder")
    parser.add_argument("--gamma", type=float, default=HierarchyConfig().gamma)
    parser.add_argument("--seed", type=int, default=0, help="seed of the flat learner")
    parser.add_argument(
        "--budget-factor",
        type=float,
        default=1.0,
        help="flat budget as a multiple of the hierarchy's env steps (5 tests the aim directly)",
    )
    args = parser.parse_args()
    torch.set_num_threads(1)
    started = time.perf_counter()
    if args.quick:
        episodes, trials = 12, 20
        dqn = DQNConfig(frames=3_000, init_random_frames=500, eval_every=10**9)
        hierarchy_config = HierarchyConfig(episodes=40)
    else:
        episodes, trials = 41, 100
        dqn, hierarchy_config = DQNConfig(), HierarchyConfig()
    test = (trials, 7_000)
    if args.from_run:
        print(f"hierarchy: from {args.from_run}")
        h, test = from_run(args.from_run)
    else:
        print(f"hierarchy: {episodes} passes watched, modules DQNConfig(frames={dqn.frames})")
        h = train_hierarchy(episodes, dqn, hierarchy_config, test)
    hierarchy_seconds = time.perf_counter() - started
    rate = h["test"]["success_rate"]
    print(
        f"hierarchy over {h['modules']} and the kick: {h['test']['successes']}/"
        f"{h['test']['episodes']} succeed (result reached {h['test']['result_reached']}), "
        f"env steps {h['env_steps']} = modules {h['module_env_steps']} + hierarchy "
        f"{h['hierarchy_env_steps']}  [{hierarchy_seconds:.0f} s]",
        flush=True,
    )

    def make_task() -> FlatTask:
        return FlatTask(h["result"], "pass", hierarchy_config, SoccerConfig(), h["partners"])

    flat = train_flat(
        make_task,
        round(args.budget_factor * h["env_steps"]),
        rate,
        test,
        dqn,
        args.gamma,
        curve_points=4 if args.quick else 10,
        seed=args.seed,
    )
    print(
        f"flat DQN ({make_task().state_size()} inputs, {make_task().n_options} actions), "
        f"{flat['env_steps']} env steps ({flat['decisions']} decisions, {flat['updates']} "
        f"updates): {flat['test']['successes']}/{flat['test']['episodes']} succeed "
        f"(result reached {flat['test']['result_reached']})"
    )
    if flat["reached_at"] is not None:
        ratio = flat["reached_at"] / h["env_steps"]
        print(
            f"flat reached the hierarchy's {rate:.0%} at {flat['reached_at']} env steps: "
            f"the hierarchy needs {ratio:.1f}x fewer (aim >= 5x)"
        )
    else:
        ratio = flat["env_steps"] / h["env_steps"]
        print(
            f"flat did not reach the hierarchy's {rate:.0%} within the budget: the hierarchy "
            f"needs > {ratio:.1f}x fewer env steps (budget / hierarchy; aim >= 5x)"
        )
    print(f"total {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
