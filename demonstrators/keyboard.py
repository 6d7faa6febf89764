"""A person at the keyboard drives the passer: a `Policy`, and the recorder's `Director`.

`msl-learn teach` records what a person plays in the env's pygame window
(``render_mode="human"``) exactly as the recorder records a scripted demonstrator. The keys
(`CONTROLS`; `msl-learn teach` prints them, the window sums them up) move the robot in its own
frame, forward being where it faces (W/A/S/D or the arrows, Q/E to turn, Shift for half speed),
kick at a chosen power (Space; 1-9 and 0 set the power), and start (Enter), end and keep
(Enter), discard (Backspace) an episode, or stop (Esc, or closing the window: the episode being
played is discarded, the kept ones stay).

The env also ends an episode by itself, on its result or when the ball leaves play; that
episode is kept, as a scripted one that fails is. A person's sub-goals are unknown, so the
policy reports the phase ``unknown``: the recorded set says its phases were not reported, and
segmentation scores skip it.

Held keys are tracked from the key-down and key-up events rather than from pygame's key state,
so synthetic events drive it exactly as a real keyboard does, under any video driver.
"""

from __future__ import annotations

import numpy as np
import pygame

from demonstrators.policy import UNKNOWN_PHASE
from demonstrators.recorder import Verdict

SPEED = 0.8
"""Full-key velocity command (a fraction of the robot's top speed, 2 m/s)."""
TURN = 0.4
"""Full-key turn command (a fraction of the top turn rate, 2.4 rad/s)."""
MOVES: dict[int, tuple[float, float, float]] = {
    pygame.K_w: (1.0, 0.0, 0.0),
    pygame.K_UP: (1.0, 0.0, 0.0),
    pygame.K_s: (-1.0, 0.0, 0.0),
    pygame.K_DOWN: (-1.0, 0.0, 0.0),
    pygame.K_a: (0.0, 1.0, 0.0),
    pygame.K_d: (0.0, -1.0, 0.0),
    pygame.K_q: (0.0, 0.0, 1.0),
    pygame.K_LEFT: (0.0, 0.0, 1.0),
    pygame.K_e: (0.0, 0.0, -1.0),
    pygame.K_RIGHT: (0.0, 0.0, -1.0),
}
"""Key -> (forward, left, counter-clockwise turn) it adds while held."""
POWERS: dict[int, float] = {
    **{getattr(pygame, f"K_{d}"): d / 10 for d in range(1, 10)},
    pygame.K_0: 1.0,
}
SLOW = frozenset({pygame.K_LSHIFT, pygame.K_RSHIFT})
ENTER = frozenset({pygame.K_RETURN, pygame.K_KP_ENTER})
CONTROLS: tuple[tuple[str, str], ...] = (
    ("W or Up, S or Down", "forward, backward (in the robot's own frame)"),
    ("A, D", "sideways left, right"),
    ("Q or Left, E or Right", "turn left, right"),
    ("Shift (held)", "half speed"),
    ("Space", "kick at the chosen power; 1-9 and 0 set it to 10-90 % and 100 %"),
    ("Enter", "start an episode; while it plays: end it here and keep it"),
    ("Backspace", "discard the episode being played"),
    ("Esc", "stop (the kept episodes are written)"),
)
"""Every key and what it does, for a help text."""
KEYS = (
    "W/A/S/D or arrows move, Q/E turn, Shift slow, Space kick, 1-9/0 power\n"
    "Enter: end and keep, Backspace: discard, Esc: stop"
)
"""The keys, as the window's note shows them."""
CLOSED = -1
"""What `KeyboardPolicy._poll` reports for a closed window (no key has this code)."""


class KeyboardPolicy:
    """The passer played by a person; also the `Director` that starts and ends its episodes."""

    name = "keyboard"
    person = True
    phases: tuple[str, ...] = (UNKNOWN_PHASE,)
    phase = UNKNOWN_PHASE

    def __init__(self, episodes: int, power: float = 0.6):
        if not 0.0 < power <= 1.0:
            raise ValueError(f"kick power must be in (0, 1], got {power!r}")
        self.episodes = episodes
        self.power = power
        self.held: set[int] = set()
        self._kick = False
        self._index = 0
        self._env = None

    # ------------------------------------------------------------------------------ Policy
    def reset(self, seed: int | None = None) -> None:
        self._kick = False

    def act(self, observation: np.ndarray) -> np.ndarray:
        """The held keys' command in the robot's frame; a pending Space press kicks once."""
        move = np.zeros(3)
        for key in self.held & MOVES.keys():
            move += MOVES[key]
        move = np.clip(move, -1.0, 1.0) * (0.5 if self.held & SLOW else 1.0)
        kick = self.power if self._kick else 0.0
        self._kick = False
        return np.array([SPEED * move[0], SPEED * move[1], TURN * move[2], kick], np.float32)

    # ---------------------------------------------------------------------------- Director
    def ready(self, env, index: int) -> bool:
        """Show the start of episode `index` until the person presses Enter (True) or stops."""
        self._env, self._index = env, index
        while True:
            env.render_note = (
                f"episode {index + 1} of {self.episodes}: Enter starts it (you drive the red "
                f"robot), Esc stops\n{KEYS}"
            )
            env.render()
            for key in self._poll():
                if key in ENTER:
                    self._show_playing()
                    return True
                if key in (pygame.K_ESCAPE, CLOSED):
                    return False

    def verdict(self) -> Verdict:
        for key in self._poll():
            if key in (pygame.K_ESCAPE, CLOSED):
                return Verdict.QUIT
            if key == pygame.K_BACKSPACE:
                return Verdict.DISCARD
            if key in ENTER:
                return Verdict.KEEP
        self._show_playing()
        return Verdict.PLAY

    def _show_playing(self) -> None:
        self._env.render_note = (
            f"episode {self._index + 1} of {self.episodes}: you drive the red robot, kick power "
            f"{round(100 * self.power)} %\n{KEYS}"
        )

    def _poll(self) -> list[int]:
        """Take the window's events: held keys and kick power updated; returns the keys pressed
        (and `CLOSED` when the window is closed), in order."""
        pressed = []
        for event in pygame.event.get():
            if event.type == pygame.QUIT:
                pressed.append(CLOSED)
            elif event.type == pygame.KEYDOWN:
                self.held.add(event.key)
                self._kick |= event.key == pygame.K_SPACE
                self.power = POWERS.get(event.key, self.power)
                pressed.append(event.key)
            elif event.type == pygame.KEYUP:
                self.held.discard(event.key)
            elif event.type == pygame.WINDOWFOCUSLOST:  # its key-ups go to another window
                self.held.clear()
        return pressed
