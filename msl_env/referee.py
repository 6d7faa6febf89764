"""Each scenario's result and end, judged from the events of every step.

The rules are documented in the table of `msl_env.scenarios`. A result that must be *held*
(``receive``, ``avoid``, ``mark``) counts consecutive steps, so a ball that only touches the
kicker in passing, or a robot that crosses the marking position, is not a success. The referee
knows who kicked last and who the actor is (the passer, or the observer in its place).
"""

from __future__ import annotations

import math

from msl_env.config import SoccerConfig
from msl_env.layout import AGENTS

HOLD_TIME = 0.5
"""Seconds a held result (ball under control, marking position) must last."""
_RECEIVER = AGENTS.index("receiver")
_HELD = {"receive": "ball_controlled", "avoid": "ball_controlled", "mark": "marking"}
_ENDS_PLAY = ("ball_out", "goal", "own_goal")


def actor_row(present: tuple[bool, ...]) -> int:
    """The row (in AGENTS) of the demonstrating robot: the passer, else the observer."""
    return AGENTS.index("passer" if present[AGENTS.index("passer")] else "observer")


class Referee:
    """Success and termination of one episode of `scenario`."""

    def __init__(self, scenario: str, actor: int, ball_start_y: float, config: SoccerConfig):
        self.scenario = scenario
        self.actor = actor
        self.side = math.copysign(1.0, ball_start_y)
        self.hold_steps = max(1, round(HOLD_TIME * config.control_hz))
        self.held = 0
        self.last_kicker: int | None = None

    def judge(
        self, shared: dict[str, bool], kicked_by: list[int], ball_y: float
    ) -> tuple[bool, bool]:
        """(success, over) after a step with the shared events `shared`, the robots that kicked
        in it, and the ball's y after it."""
        if kicked_by:
            self.last_kicker = kicked_by[-1]
        success = self._success(shared, ball_y)
        if self.scenario == "free":
            return success, False
        over = success or any(shared[e] for e in _ENDS_PLAY)
        if self.scenario == "avoid":
            over = over or shared["actor_bumped"]
        return success, over

    def _success(self, shared: dict[str, bool], ball_y: float) -> bool:
        s = self.scenario
        if s == "pass":
            return shared["ball_received"] and self.last_kicker not in (None, _RECEIVER)
        if s == "shoot":
            return shared["goal"]
        if s in _HELD:
            self.held = self.held + 1 if shared[_HELD[s]] else 0
            return self.held >= self.hold_steps
        if s == "clear":
            on_side = ball_y * self.side > 0.0  # the flank on the side the ball started
            return shared["ball_at_flank"] and self.last_kicker == self.actor and on_side
        return False
