"""A robot that stands still: the default for robots a scenario does not involve."""

from __future__ import annotations

import numpy as np


class IdlePolicy:
    phases: tuple[str, ...] = ("idle",)

    def __init__(self, agent: str = "receiver"):
        self.agent = agent
        self.phase = "idle"

    def reset(self, seed: int | None = None) -> None:
        self.phase = "idle"

    def act(self, observation: np.ndarray) -> np.ndarray:
        return np.zeros(4, dtype=np.float32)
