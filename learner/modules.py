"""Behaviour modules: a discovered spec plus a torchrl value learner trained in the observer's body.

`train_module(spec)` practises the spec's goal in `learner.practice.PracticeEnv` with torchrl's
pieces: a `QValueActor` over an `MLP`, `EGreedyModule` exploration, a `Collector`, a
`ReplayBuffer` on `LazyTensorStorage`, `DQNLoss` with double DQN and a TD(0) value estimator, and
a `SoftUpdate` target network. The same code trains every module a demonstration yields: only
the spec differs.

The weights kept are those of the best learning-curve evaluation (`eval_episodes` greedy
attempts every `eval_every` frames and at the end, on seeds of their own, ties to the later):
DQN's greedy policy swings from one evaluation to the next (the turn to the receiver went
100 %, 70 %, 23 %, 80 % over its last 8,000 decisions in one measured run).

Training checkpoints every `DQNConfig.checkpoint_every` frames (weights, target, optimiser,
exploration state, learning curve, best weights so far, RNG states; written atomically). A run
killed at any moment resumes from its last checkpoint with a fresh replay buffer, which the
next batches refill.

`BehaviorModule.value(features)` (max over actions of Q) evaluated on the *demonstrator's*
variables is what the suppression of attention (eqs. 6-9) uses once the module is learned.
"""

from __future__ import annotations

import copy
import json
import os
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict.nn import TensorDictSequential

from learner.practice import PracticeConfig, PracticeEnv, encode, input_size, potential
from learner.primitives import PRIMITIVE_NAMES
from learner.repertoire import Repertoire, atomic_torch_save
from learner.spec import ModuleSpec
from msl_env import RobotConfig, SoccerConfig


@dataclass(frozen=True)
class DQNConfig:
    """Hyperparameters of a module's value learner."""

    frames: int = 40_000
    """Decisions of practice (each two control steps) in the training budget."""
    hidden: tuple[int, ...] = (64, 64)
    """Hidden layer widths of the Q-network."""
    lr: float = 3e-4
    """Adam learning rate."""
    batch_size: int = 128
    """Transitions per gradient update."""
    buffer_size: int = 50_000
    """Replay buffer capacity (transitions)."""
    frames_per_batch: int = 64
    """Decisions the collector gathers between rounds of updates."""
    updates_per_batch: int = 16
    """Gradient updates per collected batch (0.25 updates per decision)."""
    init_random_frames: int = 1_000
    """Uniformly random decisions before learning starts."""
    eps_start: float = 1.0
    """Initial exploration rate."""
    eps_end: float = 0.05
    """Final exploration rate."""
    eps_fraction: float = 0.6
    """Share of the budget over which exploration anneals linearly."""
    tau: float = 0.01
    """Soft target-network update rate per gradient step."""
    loss_function: str = "smooth_l1"
    """TD-error loss of `DQNLoss` ("l2", "l1" or "smooth_l1": Huber, bounded gradients for the
    +-1 ends of an attempt)."""
    grad_clip: float = 10.0
    """Maximum gradient norm per update."""
    checkpoint_every: int = 4_096
    """Frames between checkpoints (when a checkpoint path is given)."""
    eval_every: int = 2_048
    """Frames between learning-curve evaluations."""
    eval_episodes: int = 30
    """Greedy episodes per learning-curve point (the same seeded starts at every point)."""

    def __post_init__(self) -> None:
        if self.frames < self.frames_per_batch or self.frames_per_batch < 1:
            raise ValueError(
                f"frames ({self.frames}) must be >= frames_per_batch ({self.frames_per_batch}) >= 1"
            )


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


@dataclass
class DQNLearner:
    """torchrl's pieces of one double-DQN learner over a Q-network, as `DQNConfig` sets them:
    a `QValueActor`, `EGreedyModule` exploration (the collector's policy is both), `DQNLoss`
    with a TD(0) estimator, a `SoftUpdate` target and Adam."""

    actor: Any
    greedy: Any
    policy: Any
    loss: Any
    updater: Any
    optimiser: torch.optim.Optimizer

    @classmethod
    def build(
        cls,
        network: torch.nn.Module,
        action_spec,
        config: DQNConfig,
        gamma: float,
        anneal_steps: int,
        action_mask_key: str | None = None,
    ) -> DQNLearner:
        """`anneal_steps`: frames over which exploration falls from `eps_start` to `eps_end`;
        `action_mask_key`: where the actions' availability is read, if anywhere."""
        from torchrl.modules import EGreedyModule, QValueActor
        from torchrl.objectives import DQNLoss, SoftUpdate, ValueEstimators

        actor = QValueActor(
            network, in_keys=["observation"], spec=action_spec, action_mask_key=action_mask_key
        )
        greedy = EGreedyModule(
            action_spec,
            eps_init=config.eps_start,
            eps_end=config.eps_end,
            annealing_num_steps=anneal_steps,
            action_mask_key=action_mask_key,
        )
        loss = DQNLoss(
            actor,
            action_space=action_spec,
            loss_function=config.loss_function,
            delay_value=True,
            double_dqn=True,
        )
        loss.make_value_estimator(ValueEstimators.TD0, gamma=gamma)
        updater = SoftUpdate(loss, tau=config.tau)
        optimiser = torch.optim.Adam(loss.parameters(), lr=config.lr)
        return cls(actor, greedy, TensorDictSequential(actor, greedy), loss, updater, optimiser)

    def gradient_steps(self, buffer, config: DQNConfig) -> None:
        """`config.updates_per_batch` updates on replayed batches, each followed by the soft
        target update."""
        for _ in range(config.updates_per_batch):
            losses = self.loss(buffer.sample())
            self.optimiser.zero_grad()
            losses["loss"].backward()
            torch.nn.utils.clip_grad_norm_(self.loss.parameters(), config.grad_clip)
            self.optimiser.step()
            self.updater.step()


def _mlp(spec: ModuleSpec, hidden: tuple[int, ...]) -> torch.nn.Module:
    from torchrl.modules import MLP

    return MLP(
        in_features=input_size(spec), out_features=len(PRIMITIVE_NAMES), num_cells=list(hidden)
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
            return self.network(torch.from_numpy(encode(self.spec, features))).numpy()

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
) -> dict:
    """Greedy success rate over `episodes` seeded attempts from `start` ("random"/"observed")."""
    env = PracticeEnv(module.spec, practice, env_config)
    successes, returns, lengths = 0, [], []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k, options={"start": start})
        total, steps, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(module.act_encoded(obs))
            total += reward
            steps += 1
            done = terminated or truncated
        successes += int(info["success"])
        returns.append(total)
        lengths.append(steps)
    env.close()
    return {
        "episodes": episodes,
        "successes": successes,
        "success_rate": successes / episodes,
        "mean_return": float(np.mean(returns)),
        "mean_seconds": float(np.mean(lengths)) * env.dt,
    }


def train_module(
    spec: ModuleSpec,
    config: DQNConfig | None = None,
    practice: PracticeConfig | None = None,
    env_config: SoccerConfig | None = None,
    seed: int = 0,
    checkpoint: str | os.PathLike | None = None,
    on_progress: Callable[[int], None] | None = None,
) -> BehaviorModule:
    """Learn `spec` by DQN; resumes from `checkpoint` when the file exists."""
    import time

    from torchrl.collectors import Collector
    from torchrl.data import LazyTensorStorage, ReplayBuffer
    from torchrl.envs import GymWrapper

    config = config or DQNConfig()
    practice = practice or PracticeConfig()
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # a 64-unit MLP: one thread is faster than two
    env = None
    try:
        torch.manual_seed(seed)
        env = GymWrapper(PracticeEnv(spec, practice, env_config))
        env.set_seed(seed)
        network = _mlp(spec, config.hidden)
        anneal = max(1, int(config.eps_fraction * config.frames))
        learner = DQNLearner.build(network, env.action_spec, config, practice.gamma, anneal)
        stats, best = TrainingStats(), None  # best: (success rate, weights) of the curve
        path = Path(checkpoint) if checkpoint is not None else None
        if path is not None and path.exists():
            stats, best = _restore(path, learner)
            stats.resumed_from.append(stats.frames)
        buffer = ReplayBuffer(
            storage=LazyTensorStorage(config.buffer_size), batch_size=config.batch_size
        )
        remaining = config.frames - stats.frames
        random_frames = max(0, config.init_random_frames - stats.frames)
        started = time.perf_counter() - stats.seconds
        if remaining > 0:
            collector = Collector(
                env,
                learner.policy,
                frames_per_batch=config.frames_per_batch,
                total_frames=-(-remaining // config.frames_per_batch) * config.frames_per_batch,
                init_random_frames=random_frames or None,
            )
            try:
                module = BehaviorModule(spec, network, stats)
                next_checkpoint = (
                    stats.frames // config.checkpoint_every + 1
                ) * config.checkpoint_every
                next_eval = (stats.frames // config.eval_every + 1) * config.eval_every
                for batch in collector:
                    buffer.extend(batch.reshape(-1))
                    frames = batch.numel()
                    stats.frames += frames
                    learner.greedy.step(frames)
                    if (
                        len(buffer) >= config.batch_size
                        and stats.frames > config.init_random_frames
                    ):
                        learner.gradient_steps(buffer, config)
                        stats.updates += config.updates_per_batch
                    if stats.frames >= next_eval or stats.frames >= config.frames:
                        point = evaluate(
                            module,
                            config.eval_episodes,
                            seed + 50_000,  # the same starts at every point: fair comparisons
                            practice,
                            env_config,
                        )
                        stats.curve.append({"frames": stats.frames, **point})
                        if best is None or point["success_rate"] >= best[0]:
                            best = (point["success_rate"], copy.deepcopy(network.state_dict()))
                        next_eval += config.eval_every
                    stats.seconds = time.perf_counter() - started
                    if path is not None and stats.frames >= next_checkpoint:
                        _save_checkpoint(path, learner, stats, best)
                        next_checkpoint += config.checkpoint_every
                    if on_progress is not None:
                        on_progress(frames)
            finally:  # an exception from `on_progress` must not leak workers
                collector.shutdown()
        if best is not None:
            network.load_state_dict(best[1])  # keep the best evaluated weights
        stats.seconds = time.perf_counter() - started
        stats.shaping = practice.shaping
        module = BehaviorModule(spec, network, stats)
        stats.value_range = _value_range(module, practice, env_config, seed + 70_000)
        return module
    finally:
        if env is not None:
            env.close()
        torch.set_num_threads(threads)


def _value_range(
    module: BehaviorModule,
    practice: PracticeConfig,
    env_config: SoccerConfig | None,
    seed: int,
    episodes: int = 10,
) -> tuple[float, float]:
    """5th/95th percentile of max_a Q over the states of `episodes` greedy attempts."""
    env = PracticeEnv(module.spec, practice, env_config)
    features = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        done = False
        while not done:
            features.append(env.features)
            obs, _, terminated, truncated, _ = env.step(module.act_encoded(obs))
            done = terminated or truncated
    env.close()
    lo, hi = np.percentile(module.unshaped_value(np.asarray(features)), [5, 95])
    return float(lo), float(hi)


def _save_checkpoint(
    path: Path, learner: DQNLearner, stats: TrainingStats, best: tuple | None
) -> None:
    atomic_torch_save(
        {
            "best": {} if best is None else {"rate": best[0], "weights": best[1]},
            "loss": learner.loss.state_dict(),
            "optimiser": learner.optimiser.state_dict(),
            "greedy": learner.greedy.state_dict(),
            "stats": json.dumps(asdict(stats)),
            "torch_rng": torch.get_rng_state(),
        },
        path,
    )


def _restore(path: Path, learner: DQNLearner) -> tuple[TrainingStats, tuple | None]:
    try:
        state = torch.load(path, weights_only=True)
        learner.loss.load_state_dict(state["loss"])
        learner.optimiser.load_state_dict(state["optimiser"])
        learner.greedy.load_state_dict(state["greedy"])
        torch.set_rng_state(state["torch_rng"])
        kept = state.get("best")  # absent in checkpoints written before best weights were kept
        best = (kept["rate"], kept["weights"]) if kept else None
        return TrainingStats(**json.loads(state["stats"])), best
    except (KeyError, RuntimeError, ValueError, TypeError, EOFError) as err:
        raise ValueError(f"checkpoint {path} is corrupt or from another module: {err}") from err


def save_module(
    repertoire: Repertoire, module: BehaviorModule, evaluation: dict | None = None
) -> None:
    """Store `module` (spec, weights, statistics) in `repertoire`."""
    info = {
        "kind": "mlp",
        "hidden": list(_hidden(module.network)),
        "inputs": input_size(module.spec),
    }
    stats = {**asdict(module.stats), "evaluation": evaluation or {}}
    repertoire.save(module.spec, module.network, info, stats)


def load_module(repertoire: Repertoire, name: str) -> BehaviorModule:
    """Rebuild module `name` from `repertoire` (weights loaded with ``weights_only=True``)."""
    spec = repertoire.spec(name)
    info = repertoire.network_info(name)
    network = _mlp(spec, tuple(info.get("hidden", DQNConfig().hidden)))
    repertoire.load_weights(name, network)
    stats = repertoire.stats(name)
    fields = ("frames", "updates", "curve", "seconds", "resumed_from")
    known = {k: stats[k] for k in fields if k in stats}
    if "value_range" in stats:
        known["value_range"] = tuple(stats["value_range"])
    known["shaping"] = stats.get("shaping", 0.0)
    return BehaviorModule(spec, network, TrainingStats(**known))


def _hidden(network: torch.nn.Module) -> tuple[int, ...]:
    linear = [m for m in network.modules() if isinstance(m, torch.nn.Linear)]
    return tuple(m.out_features for m in linear[:-1])
