"""The options hierarchy: a higher-level value learner sequencing the modules and the kick.

The higher level chooses among the options of `learner.act.options.OptionsTask` (every module
of the repertoire and the kicks) with the package's one DQN learner (`learner.act.dqn.DQNLearner`:
torchrl's `DQNLoss`, double DQN, Huber loss, gradient clipping, soft target updates, a replay
buffer) over the SMDP: an option that ran k decisions returns the discounted sum of its rewards
and bootstraps with gamma^k (torchrl's TD(0) estimator reads ``steps_to_next_obs``), and the
initiation sets are torchrl's action masks. As for modules, the weights kept are those of the
best learning-curve evaluation (every `eval_every` attempts and after the last; each point on
seeds of its own, pooled with its stop confirmation where one ran, ties to the later), or, when
training stops early, the confirmed weights it stopped at. The network is initialised from the
training seed, so a hierarchy does not depend on what ran before it in the process.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import NamedTuple

import numpy as np
import torch

from learner import seeds
from learner.act.cores import run_attempts
from learner.act.dqn import BestWeights, DQNLearner, confirmed_stop, out_of_reach
from learner.act.modules import BehaviorModule
from learner.act.option_set import LearnedBehavior, OptionSet
from learner.act.options import HierarchyConfig, OptionsTask
from learner.act.repertoire import Repertoire, RepertoireError
from learner.discovery.spec import ModuleSpec
from msl_env import SoccerConfig


@dataclass
class HierarchyStats:
    episodes: int = 0
    env_steps: int = 0
    updates: int = 0
    curve: list[dict] = field(default_factory=list)
    stopped: bool = False
    """Training stopped before `HierarchyConfig.episodes`: a curve point and its confirmation
    reached `HierarchyConfig.stop_at`."""
    never_reached: bool = False
    """Training stopped at the end of its exploration because no attempt, explored or greedy,
    had reached the result: without one reward there is nothing for the values to learn."""


class Hierarchy:
    """The higher-level Q-network over options, with its training and evaluation."""

    def __init__(self, task: OptionsTask, network: torch.nn.Module | None = None, seed: int = 0):
        """A fresh network is initialised from `seed` (the training seed, by convention)."""
        from torchrl.modules import MLP

        self.task = task
        if network is None:
            with torch.random.fork_rng():
                torch.manual_seed(seed)
                network = MLP(
                    in_features=task.state_size(),
                    out_features=task.n_options,
                    num_cells=list(task.config.hidden),
                )
        self.network = network
        self.stats = HierarchyStats()

    def choose(self, state: np.ndarray, available: np.ndarray | None = None) -> int:
        """The greedy option among the available ones (default: the task's current mask)."""
        mask = self.task.available() if available is None else available
        with torch.no_grad():
            q = self.network(torch.from_numpy(state[None]))[0].numpy()
        return int(np.argmax(np.where(mask, q, -np.inf)))

    def evaluate(
        self, episodes: int = 100, seed: int = 20_000, give_up_below: float | None = None
    ) -> dict:
        """Greedy attempts: the env's true success and the inferred result, with trial counts;
        with `give_up_below`, over the attempts run until that success rate is out of reach
        (`learner.act.dqn.out_of_reach`). Shared with the second core inside
        `learner.act.cores.two_cores`."""
        outcomes = run_attempts(partial(_attempts, self), seed, episodes, give_up_below)
        successes = sum(success for success, _ in outcomes)
        return {
            "episodes": len(outcomes),
            "successes": successes,
            "success_rate": successes / len(outcomes),
            "result_reached": sum(reached for _, reached in outcomes),
        }

    def train(self, seed: int = 0, on_episode=None) -> HierarchyStats:
        """At most `config.episodes` epsilon-greedy attempts, each followed by
        `updates_per_episode` gradient steps; a learning-curve point (`eval_episodes` greedy
        attempts) every `eval_every` attempts and after the last, whose best weights are kept;
        with `HierarchyConfig.stop_at`, training ends at the first point that reaches it and
        whose confirmation on further attempts reaches it too. Training also ends when the
        exploration is over (`eps_fraction` of the attempts) and no attempt has reached the
        result (`HierarchyStats.never_reached`)."""
        from torchrl.data import Categorical, LazyTensorStorage, ReplayBuffer

        c = self.task.config
        torch.manual_seed(seed)
        rng = np.random.default_rng(seed)
        dqn = c.learner()
        learner = DQNLearner.build(
            self.network, Categorical(self.task.n_options), dqn, c.gamma, 1, "action_mask"
        )
        buffer = ReplayBuffer(storage=LazyTensorStorage(20_000), batch_size=c.batch_size)
        anneal = max(1, int(c.eps_fraction * c.episodes))
        best = BestWeights()
        reached = False
        for episode in range(c.episodes):
            eps = c.eps_start + (c.eps_end - c.eps_start) * min(1.0, episode / anneal)
            transitions = self._attempt(rng, eps)
            reached = reached or self.task.reached
            self.stats.env_steps += self.task.env_steps
            buffer.extend(_batch(transitions))
            if len(buffer) >= c.batch_size:
                learner.gradient_steps(buffer, dqn)
                self.stats.updates += dqn.updates_per_batch
            self.stats.episodes += 1
            last = episode + 1 == c.episodes
            if c.eval_every and ((episode + 1) % c.eval_every == 0 or last):
                point = self.evaluate(c.eval_episodes, seed=seeds.HIERARCHY_CURVE + episode)
                entry = {**point, "attempts": episode + 1, "env_steps": self.stats.env_steps}
                self.stats.curve.append(entry)
                confirm = partial(  # called with the target, `give_up_below`
                    self.evaluate, c.confirm_episodes, seeds.STOP_CONFIRMATION + episode
                )
                self.stats.stopped = confirmed_stop(entry, c.stop_at, confirm)
                best.offer(entry, self.network)
                reached = reached or entry["result_reached"] > 0
            if on_episode is not None:
                on_episode(episode)
            self.stats.never_reached = episode + 1 >= anneal and not reached
            if self.stats.stopped or self.stats.never_reached:
                break
        if not self.stats.stopped:  # a stop keeps the confirmed weights it stopped at
            best.restore(self.network)  # else the best evaluated ones
        return self.stats

    def _attempt(self, rng: np.random.Generator, eps: float) -> list[OptionTransition]:
        """One epsilon-greedy attempt from a fresh scenario start, as SMDP transitions."""
        state, done, transitions = self.task.reset(int(rng.integers(2**31))), False, []
        mask = self.task.available()
        while not done:
            explore = rng.random() < eps
            option = int(rng.choice(np.flatnonzero(mask))) if explore else self.choose(state, mask)
            nxt, reward, terminated, truncated, k = self.task.step(option)
            next_mask = self.task.available()
            transitions.append(
                OptionTransition(
                    state, option, reward, nxt, terminated, truncated, k, mask, next_mask
                )
            )
            state, mask, done = nxt, next_mask, terminated or truncated
        return transitions


def _attempts(
    hierarchy: Hierarchy, seeds: Sequence[int], episodes: int, give_up_below: float | None
) -> list[tuple[bool, bool]]:
    """(true success, result reached) of greedy attempts from `seeds`, until `give_up_below`
    is out of reach for an evaluation of `episodes` (`learner.act.cores.Attempts`)."""
    task, outcomes, successes = hierarchy.task, [], 0
    for k, seed in enumerate(seeds):
        if out_of_reach(successes, k, episodes, give_up_below):
            break
        state, done = task.reset(seed), False
        while not done:
            state, _, terminated, truncated, _ = task.step(hierarchy.choose(state))
            done = terminated or truncated
        successes += int(task.success)
        outcomes.append((bool(task.success), bool(task.reached)))
    return outcomes


class OptionTransition(NamedTuple):
    """One decision of the higher level: an option ran `decisions` module decisions from
    `observation` and returned the discounted `reward`; `mask` and `next_mask` are the
    initiation sets then and after."""

    observation: np.ndarray
    option: int
    reward: float
    next_observation: np.ndarray
    terminated: bool
    truncated: bool
    decisions: int
    mask: np.ndarray
    next_mask: np.ndarray


def _batch(transitions: list[OptionTransition]):
    """The SMDP transitions of one attempt as a torchrl batch (``steps_to_next_obs`` = the
    option's decisions; the initiation sets as ``action_mask`` now and next, so targets
    maximise over available options only)."""
    from tensordict import TensorDict

    def column(name: str) -> list:
        return [getattr(t, name) for t in transitions]

    terminated = torch.as_tensor([[v] for v in column("terminated")])
    truncated = torch.as_tensor([[v] for v in column("truncated")])
    return TensorDict(
        {
            "observation": torch.as_tensor(np.stack(column("observation"))),
            "action": torch.as_tensor(column("option"), dtype=torch.long),
            "action_mask": torch.as_tensor(np.stack(column("mask"))),
            "steps_to_next_obs": torch.as_tensor([[float(k)] for k in column("decisions")]),
            "next": {
                "observation": torch.as_tensor(np.stack(column("next_observation"))),
                "action_mask": torch.as_tensor(np.stack(column("next_mask"))),
                "reward": torch.as_tensor([[r] for r in column("reward")], dtype=torch.float32),
                "terminated": terminated,
                "truncated": truncated,
                "done": terminated | truncated,
            },
        },
        batch_size=[len(transitions)],
    )


def save_hierarchy(
    repertoire: Repertoire,
    name: str,
    hierarchy: Hierarchy,
    result: ModuleSpec,
    evaluation: dict,
    partners: dict[str, str],
) -> dict:
    """Store `hierarchy` in `repertoire` as module `name` (its spec is the result it reproduces,
    `partners` the policy names the other robots played); returns the stored network info."""
    spec = dataclasses.replace(
        result, name=name, provenance={**result.provenance, "kind": "hierarchy"}
    )
    info = {
        "kind": "hierarchy",
        "options": hierarchy.task.option_names,
        "behaviors": [b.name for b in hierarchy.task.behaviors],
        "kick_powers": list(hierarchy.task.config.kick_powers),
        "state_size": hierarchy.task.state_size(),
        "hidden": list(hierarchy.task.config.hidden),
        "scenario": hierarchy.task.scenario,
        "partners": partners,
    }
    stats = {**dataclasses.asdict(hierarchy.stats), "evaluation": evaluation}
    repertoire.save(spec, hierarchy.network, info, stats)
    return info


def load_hierarchy(
    repertoire: Repertoire,
    name: str,
    modules: list[BehaviorModule],
    config: HierarchyConfig,
    env_config: SoccerConfig | None = None,
    render_mode: str | None = None,
) -> Hierarchy:
    """Rebuild the stored hierarchy `name` over `modules` (the ones it was trained with) and
    the behaviours it had as options (stored in `repertoire` beside it)."""
    info, options, network = _stored(repertoire, name, modules)
    config = dataclasses.replace(
        config, kick_powers=options.kick_powers, hidden=tuple(info["hidden"])
    )
    task = OptionsTask(
        list(options.modules),
        options.result,
        info["scenario"],
        config,
        env_config,
        render_mode,
        partners=info.get("partners", {}),
        behaviors=options.behaviors,
    )
    return Hierarchy(task, network)


def load_behavior(
    repertoire: Repertoire, name: str, modules: list[BehaviorModule], within: tuple[str, ...] = ()
) -> LearnedBehavior:
    """The stored hierarchy `name` as an option of a later behaviour (`within`: the stored
    hierarchies that have it as an option, outermost first)."""
    _, options, network = _stored(repertoire, name, modules, within)
    return LearnedBehavior(name, network, options)


def _stored(
    repertoire: Repertoire, name: str, modules: list[BehaviorModule], within: tuple[str, ...] = ()
) -> tuple[dict, OptionSet, torch.nn.Module]:
    """The stored hierarchy `name`: its checked info, its options (behaviour options rebuilt
    from `repertoire` in turn) and its network with the stored weights."""
    from torchrl.modules import MLP

    info = _hierarchy_info(repertoire, name)
    behavior_names = info.get("behaviors", [])
    looped = [b for b in behavior_names if b in (*within, name)]
    if looped:
        raise RepertoireError(
            f"{repertoire.folder(name) / 'network.json'} is damaged: {name!r} has {looped} as "
            f"options, which have {name!r} as an option (a behaviour's options are earlier ones)"
        )
    by_name = {m.name: m for m in modules}
    names = [o for o in info["options"] if not o.startswith("kick@") and o not in behavior_names]
    missing = [n for n in names if n not in by_name]
    if missing:
        raise ValueError(f"hierarchy {name!r} needs modules {missing}, which are not given")
    options = OptionSet(
        tuple(by_name[n] for n in names),
        tuple(load_behavior(repertoire, b, modules, (*within, name)) for b in behavior_names),
        repertoire.spec(name),
        tuple(info["kick_powers"]),
    )
    if options.state_size() != info["state_size"] or len(options) != len(info["options"]):
        raise RepertoireError(
            f"{repertoire.folder(name) / 'network.json'} is damaged: its options "
            f"{info['options']} make a state of {options.state_size()} values, not "
            f"{info['state_size']}"
        )
    network = MLP(
        in_features=info["state_size"], out_features=len(options), num_cells=list(info["hidden"])
    )
    repertoire.load_weights(name, network)
    return info, options, network


_INFO_FIELDS = {
    "kind": str,
    "options": list,
    "kick_powers": list,
    "state_size": int,
    "hidden": list,
    "scenario": str,
}


def _hierarchy_info(repertoire: Repertoire, name: str) -> dict:
    """The stored hierarchy's ``network.json``, checked field by field."""
    info = repertoire.network_info(name)
    path = repertoire.folder(name) / "network.json"
    for field_name, kind in _INFO_FIELDS.items():
        if not isinstance(info.get(field_name), kind):
            raise RepertoireError(
                f"{path} is damaged: {field_name!r} should be a {kind.__name__}, "
                f"got {info.get(field_name)!r}"
            )
    if not isinstance(info.get("behaviors", []), list):
        raise RepertoireError(
            f"{path} is damaged: 'behaviors' should be a list, got {info['behaviors']!r}"
        )
    if info["kind"] != "hierarchy":
        raise RepertoireError(
            f"{name!r} in {repertoire.root} is a {info['kind']!r}, not a hierarchy"
        )
    return info
