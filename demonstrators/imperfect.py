"""Imperfect demonstrators: a scripted behaviour acted out as a person or a learned policy would.

A script does the same thing the same way every time; a person does not. `Imperfect(policy,
strength)` wraps any scripted passer-role policy (one that names its `overshoot` fields) and
keeps its phases and sub-goals: the script still decides *what* to do from its own
observation, the model below changes *how* it is done. With strength s in [0, 1] (default 0.5):

- **Noisy commands**: Gaussian noise, fresh every control step, on the velocity and turn
  commands, its std growing with the command (signal-dependent, as human motor noise is:
  Harris & Wolpert 1998): ``s (0.25 |c| + 0.01)`` for a command c normalised by its top value
  (at s = 1 and full speed 0.65 m/s; 0.025 m/s while creeping onto the ball); the drive's
  acceleration limits smooth it into a wobble.
- **Uneven speed**: the velocity command is scaled by a factor that drifts slowly around 1 (an
  Ornstein-Uhlenbeck process, time constant 1 s, std ``0.3 s``, clipped to [0.4, 1.6]).
- **Hesitations**: pauses of 0.2-0.8 s (uniform) standing still, starting at random at a rate
  of ``0.3 s`` per second. A kick command always passes through (a pause never swallows it).
  The script keeps reading its observations during a pause, so its trackers stay current and
  its timed phases (wait, dribble) run on.
- **Overshoot**: at every reset the style fields the policy names in its `overshoot` mapping
  (field -> (low, high) at strength 1) are shifted by ``s * uniform(low, high)``: the passer
  stops at another gap and accepts a rougher alignment, the marker stops less precisely, the
  receiver holds the ball farther out and gives way less.

The perturbations draw from their own random stream (seeded from the episode's policy seed),
never from the script's, so at s = 0 every perturbation is exactly zero and the episodes are
the scripted ones, sample for sample.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from demonstrators.subgoals import SubGoal
from msl_env import SoccerConfig

COMMAND_NOISE = (0.25, 0.01)
"""Std of the command noise at strength 1: this fraction of the command plus this fraction of
its top value (velocity components and turn rate alike)."""
SPEED_DRIFT = 0.3
"""Std of the slowly drifting speed factor at strength 1."""
SPEED_TIME = 1.0
"""Time constant of the speed factor's drift, s."""
PAUSE_RATE = 0.3
"""Hesitations per second at strength 1."""
PAUSE_TIME = (0.2, 0.8)
"""Range of a hesitation's duration, s."""
_STREAM = 0x1A7E
"""Tags the imperfection's random stream apart from the script's."""


class Imperfect:
    """`policy` acted out imperfectly at `strength` (see the module docstring)."""

    def __init__(self, policy: Any, strength: float = 0.5, config: SoccerConfig | None = None):
        if isinstance(strength, bool) or not isinstance(strength, (int, float)):
            raise ValueError(f"strength must be a number in [0, 1], got {strength!r}")
        if not 0.0 <= strength <= 1.0:
            raise ValueError(f"strength must be in [0, 1], got {strength!r}")
        if not isinstance(getattr(policy, "overshoot", None), dict):
            name = getattr(policy, "name", None) or type(policy).__qualname__
            raise ValueError(
                f"{name} is not a scripted passer-role policy (it names no "
                "overshoot fields); the imperfect style wraps the package's scripted behaviours"
            )
        self.policy = policy
        self.strength = float(strength)
        self.dt = (config or SoccerConfig()).dt
        self.phases: tuple[str, ...] = policy.phases
        self.subgoals: tuple[SubGoal, ...] = policy.subgoals
        self.reset()

    @property
    def phase(self) -> str:
        return self.policy.phase

    def reset(self, seed: int | None = None) -> None:
        self.policy.reset(seed)
        entropy = None if seed is None else [int(seed), _STREAM]
        self.rng = np.random.default_rng(np.random.SeedSequence(entropy))
        s = self.strength
        style = self.policy.style
        shifted = {
            name: getattr(style, name) + s * self.rng.uniform(low, high)
            for name, (low, high) in self.policy.overshoot.items()
        }
        self.policy.style = dataclasses.replace(style, **shifted)
        self.speed_factor = 1.0 + s * SPEED_DRIFT * self.rng.standard_normal()
        self.pause_left = 0.0

    def act(self, observation: np.ndarray) -> np.ndarray:
        action = self.policy.act(observation)
        s = self.strength
        keep = math.exp(-self.dt / SPEED_TIME)
        drift = s * SPEED_DRIFT * math.sqrt(1.0 - keep**2) * self.rng.standard_normal()
        self.speed_factor = 1.0 + (self.speed_factor - 1.0) * keep + drift
        if action[3] > 0.0:
            return action  # a kick passes through
        if self.pause_left <= 0.0 and self.rng.random() < s * PAUSE_RATE * self.dt:
            self.pause_left = self.rng.uniform(*PAUSE_TIME)
        if self.pause_left > 0.0:
            self.pause_left -= self.dt
            return np.zeros(4, dtype=np.float32)
        out = action.astype(float)
        out[:2] = out[:2] * float(np.clip(self.speed_factor, 0.4, 1.6))
        relative, floor = COMMAND_NOISE
        out[:3] += self.rng.normal(0.0, s * (relative * np.abs(out[:3]) + floor))
        return np.clip(out, -1.0, 1.0).astype(np.float32)
