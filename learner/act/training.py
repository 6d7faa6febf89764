"""Training a behaviour module by DQN in the observer's own body (torchrl).

`train_module(spec)` practises the spec's goal in `learner.act.practice.PracticeEnv` with
torchrl's pieces: a `QValueActor` over an `MLP`, `EGreedyModule` exploration, a `Collector`, a
`ReplayBuffer` on `LazyTensorStorage`, `DQNLoss` with double DQN and a TD(0) value estimator, and
a `SoftUpdate` target network (`learner.act.dqn.DQNLearner`). The same code trains every module
a demonstration yields: only the spec differs.

The weights kept are those of the best learning-curve evaluation (`eval_episodes` greedy
attempts every `eval_every` frames and at the end, each point on starts of its own, so a start
that no policy reaches in time cannot hold every point below a target; a point pooled with its
stop confirmation where one ran, ties to the later; `learner.act.dqn.BestWeights`). With
`DQNConfig.stop_at`, training ends as soon as a curve point reaches it and a confirmation on
further starts reaches it plus `DQNConfig.confirm_margin`: the budget is a cap, not a target,
and the weights kept are the confirmed ones it stopped at (not an earlier lucky point's).
A curve point's greedy attempts run on the second core while training goes on for
`DQNConfig.eval_lag` frames, with a copy of the point's weights kept aside: the decisions on it
are then taken as if training had waited (`learner.act.cores.attempts_later`).
With `DQNConfig.n_steps` > 1 the replay buffer stores n-step transitions (torchrl's
`MultiStepTransform`; the TD(0) estimator discounts by gamma to the power of the steps).

Training checkpoints every `DQNConfig.checkpoint_every` frames (weights, target, optimiser,
exploration state, learning curve, best weights so far, a pending point's weights, RNG states;
written atomically). A run killed at any moment resumes from its last checkpoint with a fresh
replay buffer, which the next batches refill.
"""

from __future__ import annotations

import copy
import json
import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path

import numpy as np
import torch

from learner import seeds
from learner.act.dqn import BestWeights, DQNConfig, DQNLearner, confirmed_stop, replay_buffer
from learner.act.modules import BehaviorModule, TrainingStats, _mlp, evaluate, evaluate_later
from learner.act.practice import PracticeConfig, PracticeEnv
from learner.act.repertoire import atomic_torch_save
from learner.discovery.spec import ModuleSpec
from msl_env import SoccerConfig


@contextmanager
def one_thread() -> Iterator[None]:
    """Torch on one intra-op thread for the block: a 64-unit MLP runs faster on one than on
    two, and OpenMP's spinning threads slow every small op on a shared 2-core machine."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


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
    from torchrl.envs import GymWrapper

    config = config or DQNConfig()
    practice = practice or PracticeConfig()
    with one_thread():
        torch.manual_seed(seed)
        env = GymWrapper(PracticeEnv(spec, practice, env_config))
        try:
            env.set_seed(seed)
            network = _mlp(spec, config.hidden)
            anneal = max(1, int(config.eps_fraction * config.frames))
            learner = DQNLearner.build(network, env.action_spec, config, practice.gamma, anneal)
            session = _Practice(spec, network, learner, config, practice, env_config, seed)
            session.resume(Path(checkpoint) if checkpoint is not None else None)
            session.run(env, on_progress)
            if not session.stats.stopped:  # a stop keeps the confirmed weights it stopped at
                session.best.restore(network)  # else the best evaluated ones
            stats = session.finish()
            module = BehaviorModule(spec, network, stats)
            stats.value_range = _value_range(module, practice, env_config, seed + seeds.VALUE_RANGE)
            return module
        finally:
            env.close()


class _Practice:
    """One module's practice: collection, updates, learning curve, checkpoints."""

    def __init__(
        self,
        spec: ModuleSpec,
        network: torch.nn.Module,
        learner: DQNLearner,
        config: DQNConfig,
        practice: PracticeConfig,
        env_config: SoccerConfig | None,
        seed: int,
    ):
        self.spec, self.network, self.learner = spec, network, learner
        self.config, self.practice, self.env_config, self.seed = config, practice, env_config, seed
        self.stats, self.best = TrainingStats(), BestWeights()
        self.pending: _PendingPoint | None = None
        self.lag = min(config.eval_lag, config.eval_every)
        self.path: Path | None = None

    def resume(self, path: Path | None) -> None:
        """Continue from the checkpoint at `path` if there is one."""
        self.path = path
        if path is not None and path.exists():
            self.stats, self.best, pending = _restore(path, self.learner, self.network)
            self.stats.resumed_from.append(self.stats.frames)
            if pending is not None:
                self._evaluate_later(*pending)
        self._started = time.perf_counter() - self.stats.seconds

    def run(self, env, on_progress: Callable[[int], None] | None) -> None:
        """Collect and learn until the budget is spent."""
        from torchrl.collectors import Collector

        config, stats = self.config, self.stats
        buffer = replay_buffer(config, self.practice.gamma)
        remaining = config.frames - stats.frames
        if remaining <= 0 or stats.stopped:
            return
        per_batch = config.frames_per_batch
        random_frames = max(0, config.init_random_frames - stats.frames)
        collector = Collector(
            env,
            self.learner.policy,
            frames_per_batch=per_batch,
            total_frames=_whole_batches(remaining, per_batch),
            # rounded as the collector would round them itself, with a warning
            init_random_frames=_whole_batches(random_frames, per_batch) or None,
            auto_register_policy_transforms=False,  # a feed-forward Q-network needs no InitTracker
        )
        try:
            next_checkpoint = _next_multiple(stats.frames, config.checkpoint_every)
            next_eval = _next_multiple(stats.frames, config.eval_every)
            for batch in collector:
                buffer.extend(batch.reshape(-1))
                frames = batch.numel()
                stats.frames += frames
                self.learner.greedy.step(frames)
                if len(buffer) >= config.batch_size and stats.frames > config.init_random_frames:
                    self.learner.gradient_steps(buffer, config)
                    stats.updates += config.updates_per_batch
                end = stats.frames >= config.frames
                if self.pending is not None and (
                    end or stats.frames >= self.pending.frames + self.lag
                ):
                    stats.stopped = self._decide()
                if not stats.stopped and (stats.frames >= next_eval or end):
                    self._evaluate_later(stats.frames, copy.deepcopy(self.network))
                    next_eval += config.eval_every
                    if end or self.lag == 0:
                        stats.stopped = self._decide()
                stats.seconds = time.perf_counter() - self._started
                if self.path is not None and (stats.frames >= next_checkpoint or stats.stopped):
                    _save_checkpoint(self.path, self.learner, stats, self.best, self.pending)
                    next_checkpoint += config.checkpoint_every
                if on_progress is not None:
                    on_progress(frames)
                if stats.stopped:
                    break
        finally:  # an exception from `on_progress` must not leak workers
            collector.shutdown()

    def _evaluate_later(self, frames: int, weights: torch.nn.Module) -> None:
        """Start the learning-curve point of `weights` (a copy of the network's at `frames`),
        on starts of its own, on the second core when it is free; its decisions wait for
        `_decide`."""
        evaluation = (  # no statistics: the worker pickles the module while training goes on
            BehaviorModule(self.spec, weights),
            self.config.eval_episodes,
            self.seed + seeds.LEARNING_CURVE + frames,
            self.practice,
            self.env_config,
        )
        # without a lag the decisions come at once: the attempts are better split in two then
        point = evaluate_later(*evaluation) if self.lag else partial(evaluate, *evaluation)
        self.pending = _PendingPoint(frames, weights, point)

    def _decide(self) -> bool:
        """Record the pending curve point, remember its weights if they are the best, and
        whether a confirmation on further starts lets training stop there (the network then
        goes back to the point's weights)."""
        pending, self.pending = self.pending, None
        entry = {"frames": pending.frames, **pending.point()}
        self.stats.curve.append(entry)
        module = BehaviorModule(self.spec, pending.network, self.stats)
        stop = confirmed_stop(
            entry,
            self.config.stop_at,
            lambda target: evaluate(
                module,
                self.config.confirm_episodes,
                self.seed + seeds.STOP_CONFIRMATION + pending.frames,
                self.practice,
                self.env_config,
                give_up_below=target,
            ),
            self.config.confirm_margin,
        )
        self.best.offer(entry, pending.network)
        if stop:
            self.network.load_state_dict(pending.network.state_dict())
        return stop

    def finish(self) -> TrainingStats:
        self.stats.seconds = time.perf_counter() - self._started
        self.stats.shaping = self.practice.shaping
        return self.stats


@dataclass(frozen=True)
class _PendingPoint:
    """A learning-curve point under evaluation: the frames and a copy of the weights it was
    taken at, and ``point()``, its evaluation."""

    frames: int
    network: torch.nn.Module
    point: Callable[[], dict]


def _next_multiple(frames: int, every: int) -> int:
    return (frames // every + 1) * every


def _whole_batches(frames: int, per_batch: int) -> int:
    """`frames` rounded up to whole batches."""
    return -(-frames // per_batch) * per_batch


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
    path: Path,
    learner: DQNLearner,
    stats: TrainingStats,
    best: BestWeights,
    pending: _PendingPoint | None,
) -> None:
    atomic_torch_save(
        {
            "best": best.state_dict(),
            "pending": {}
            if pending is None
            else {"frames": pending.frames, "weights": pending.network.state_dict()},
            "loss": learner.loss.state_dict(),
            "optimiser": learner.optimiser.state_dict(),
            "greedy": learner.greedy.state_dict(),
            "stats": json.dumps(asdict(stats)),
            "torch_rng": torch.get_rng_state(),
        },
        path,
    )


def _restore(
    path: Path, learner: DQNLearner, network: torch.nn.Module
) -> tuple[TrainingStats, BestWeights, tuple[int, torch.nn.Module] | None]:
    """Statistics, best weights and the pending curve point (its frames and a copy of `network`
    with its weights; None when none was pending) of the checkpoint at `path`, whose learner
    state goes into `learner`."""
    try:
        state = torch.load(path, weights_only=True)
    except Exception as err:  # torch raises many kinds for a file that is not its own
        raise ValueError(
            f"checkpoint {path} is not a training checkpoint (torch cannot read it: "
            f"{type(err).__name__}); delete it to train from the start"
        ) from err
    try:
        learner.loss.load_state_dict(state["loss"])
        learner.optimiser.load_state_dict(state["optimiser"])
        learner.greedy.load_state_dict(state["greedy"])
        torch.set_rng_state(state["torch_rng"])
        best = BestWeights.from_state(state.get("best"))  # absent in the oldest checkpoints
        pending = None
        if state.get("pending"):  # absent before curve points were evaluated later
            weights = copy.deepcopy(network)
            weights.load_state_dict(state["pending"]["weights"])
            pending = (int(state["pending"]["frames"]), weights)
        return TrainingStats(**json.loads(state["stats"])), best, pending
    except (KeyError, RuntimeError, ValueError, TypeError, EOFError) as err:
        raise ValueError(f"checkpoint {path} is corrupt or from another module: {err}") from err
