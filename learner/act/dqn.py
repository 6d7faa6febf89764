"""The one DQN learner of the package: torchrl's pieces for a Q-network, and the best weights.

`DQNLearner` holds what a double-DQN learner needs (a `QValueActor`, `EGreedyModule`
exploration, `DQNLoss` with a TD(0) estimator, a `SoftUpdate` target network and Adam), built
as `DQNConfig` says; module training (`learner.act.training`), the options hierarchy
(`learner.act.hierarchy`, exploring per attempt with its own schedule) and the flat baseline
(`bench/flat_baseline.py`) all use it.

`BestWeights` keeps the weights of the best learning-curve evaluation: DQN's greedy success
swings from one evaluation to the next (docs/method.md, section 7), so a learner keeps its best
evaluated weights rather than its last.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import torch
from tensordict.nn import TensorDictSequential


@dataclass(frozen=True)
class DQNConfig:
    """Hyperparameters of a module's value learner."""

    frames: int = 40_000
    """Decisions of practice (each two control steps) at most: the budget's cap (training
    stops earlier at `stop_at`)."""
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
    eps_fraction: float = 0.1
    """Share of the budget over which exploration anneals linearly (0.6 took twice the env
    steps to 90 % on the pass turns as 0.25, and 0.25 twice the shot turn's as 0.1:
    docs/method.md section 7)."""
    tau: float = 0.01
    """Soft target-network update rate per gradient step."""
    loss_function: str = "smooth_l1"
    """TD-error loss of `DQNLoss` ("l2", "l1" or "smooth_l1": Huber, bounded gradients for the
    +-1 ends of an attempt)."""
    grad_clip: float = 10.0
    """Maximum gradient norm per update."""
    checkpoint_every: int = 4_096
    """Frames between checkpoints (when a checkpoint path is given)."""
    eval_every: int = 1_024
    """Frames between learning-curve evaluations."""
    eval_episodes: int = 30
    """Greedy episodes per learning-curve point (each point on starts of its own)."""
    eval_lag: int = 768
    """Frames trained on while a learning-curve point's evaluation runs on the second core:
    its decisions (best weights, stop) are taken this many frames after the weights it
    evaluates, which are kept aside meanwhile. The weights kept and the curve are those of
    ``eval_lag=0`` (decisions at the point itself), on one core or two; a stop costs these
    frames more. At most `eval_every`: a point is decided on before the next is taken."""
    n_steps: int = 5
    """Multi-step returns: a transition's target sums this many rewards before bootstrapping
    (torchrl's `MultiStepTransform` on the replay buffer; 1 is TD(0), which left the pass turns
    below 90 % on some recordings, docs/method.md section 7)."""
    stop_at: float | None = 0.95
    """Training stops before the budget once a learning-curve point reaches this success and
    `confirm_episodes` further greedy attempts on starts of their own reach it too (None:
    always spend the whole budget)."""
    confirm_episodes: int = 100
    """Attempts of the confirmation that a curve point high enough to stop is no fluke."""
    confirm_margin: float = 0.02
    """The confirmation must reach `stop_at` plus this (at most 1): the curve point that
    triggers it was picked for being high, and a module's floor is judged on another 100
    attempts. With no margin, modules succeeding 90-92 % stopped (a 95/100 confirmation
    happens with probability 0.06-0.18 at each try) and then scored 88-90; at 97/100 a 92 %
    module passes with probability 0.04, a 97 % one with 0.65."""

    def __post_init__(self) -> None:
        if self.frames < self.frames_per_batch or self.frames_per_batch < 1:
            raise ValueError(
                f"frames ({self.frames}) must be >= frames_per_batch ({self.frames_per_batch}) >= 1"
            )
        if self.eval_lag < 0:
            raise ValueError(f"eval_lag must be >= 0, got {self.eval_lag}")
        if self.n_steps < 1:
            raise ValueError(f"n_steps must be >= 1, got {self.n_steps}")
        if self.stop_at is not None and not 0 < self.stop_at <= 1:
            raise ValueError(f"stop_at must be in (0, 1] or None, got {self.stop_at}")
        if not 0 <= self.confirm_margin < 1:
            raise ValueError(f"confirm_margin must be in [0, 1), got {self.confirm_margin}")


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


def replay_buffer(config: DQNConfig, gamma: float):
    """The replay buffer `config` asks for: `buffer_size` transitions sampled in batches of
    `batch_size`, stored as `n_steps`-step transitions (torchrl's `MultiStepTransform`)."""
    from torchrl.data import LazyTensorStorage, ReplayBuffer
    from torchrl.envs import MultiStepTransform

    return ReplayBuffer(
        storage=LazyTensorStorage(config.buffer_size),
        batch_size=config.batch_size,
        transform=MultiStepTransform(config.n_steps, gamma) if config.n_steps > 1 else None,
    )


def confirmed_stop(
    point: dict,
    stop_at: float | None,
    confirm: Callable[[float], dict],
    margin: float = 0.0,
) -> bool:
    """Whether training may stop at the learning-curve `point` (an evaluation's
    ``success_rate``): it reaches `stop_at`, and the further evaluation ``confirm(target)``
    runs (only then) on its own reaches the target, `stop_at` + `margin` (at most 1),
    recorded in `point` as ``confirmed`` (its rate over the ``confirm_attempts`` it ran: it
    may give up once the target is out of reach, `out_of_reach`, which leaves the decision as
    the whole evaluation's). The point is not pooled into it: among many curve points the one that
    reaches `stop_at` is picked for being high, and pooling it let an 88 % module stop on a
    29/30 point and a 48/50 confirmation."""
    if stop_at is None or point["success_rate"] < stop_at:
        return False
    target = round(min(1.0, stop_at + margin), 6)
    confirmation = confirm(target)
    point["confirmed"] = confirmation["success_rate"]
    point["confirm_attempts"] = confirmation["episodes"]
    return point["confirmed"] >= target


def out_of_reach(successes: int, attempted: int, episodes: int, target: float | None) -> bool:
    """Whether an evaluation of `episodes` attempts, `successes` in its first `attempted`, can
    no longer end at a success rate of `target` even if every remaining attempt succeeds; its
    rate over the attempts run is then below `target` too, so stopping it there changes no
    decision taken on ``rate >= target`` (at 0.95, a confirmation of an 85 % policy ends after
    about 40 of its 100 attempts)."""
    return target is not None and (successes + episodes - attempted) / episodes < target


def estimated_rate(point: dict) -> float:
    """A learning-curve point's success rate as the best weights are chosen by: its own
    attempts pooled with its stop confirmation's, if one ran, under a uniform prior ((s + 1) /
    (n + 2)). The point alone is picked for being high among many: a shot hierarchy kept a
    19/20 point whose confirmation had failed at 45 of 56 over an 18/20 one confirmed at 83
    of 94, and scored 76 of 100."""
    attempts = point["episodes"] + point.get("confirm_attempts", 0)
    successes = point["successes"] + round(
        point.get("confirmed", 0.0) * point.get("confirm_attempts", 0)
    )
    return (successes + 1) / (attempts + 2)


class BestWeights:
    """The network weights of the best learning-curve point so far by `estimated_rate` (ties go
    to the later)."""

    def __init__(self, rate: float | None = None, weights: dict | None = None):
        self.rate, self.weights = rate, weights

    def offer(self, point: dict, network: torch.nn.Module) -> None:
        """Keep `network`'s weights if the curve `point`'s `estimated_rate` is at least the best
        so far."""
        rate = estimated_rate(point)
        if self.rate is None or rate >= self.rate:
            self.rate, self.weights = rate, copy.deepcopy(network.state_dict())

    def restore(self, network: torch.nn.Module) -> None:
        """Load the kept weights into `network` (nothing kept: nothing changes)."""
        if self.weights is not None:
            network.load_state_dict(self.weights)

    def state_dict(self) -> dict[str, Any]:
        """For a checkpoint: empty when nothing was kept."""
        return {} if self.rate is None else {"rate": self.rate, "weights": self.weights}

    @classmethod
    def from_state(cls, state: dict[str, Any] | None) -> BestWeights:
        return cls(state["rate"], state["weights"]) if state else cls()
