"""Top-down pygame rendering of the field, for `render()` and for videos of episodes.

pygame is imported and initialised only here, when something is first rendered, so training and
testing without rendering never touch SDL. `rgb_array` works headless (`SDL_VIDEODRIVER=dummy`);
`human` opens a window. Works with either `pygame` or `pygame-ce` (same module name).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from msl_env.config import SoccerConfig
from msl_env.layout import AGENTS, state_layout

PIXELS_PER_METRE = 40
AGENT_COLOURS = {"passer": (220, 40, 40), "receiver": (40, 90, 220), "observer": (240, 200, 30)}
_GRASS = (30, 120, 50)
_LINE = (235, 235, 235)
_BALL = (255, 140, 0)
CENTRE_CIRCLE_RADIUS = 2.0
"""m, the centre circle's radius (drawn only)."""
GOAL_AREA = (0.75, 1.75)
"""m, the goal area's depth and half width (drawn only)."""


class FieldRenderer:
    """Draws world states; owns the pygame surface (and the window in human mode)."""

    def __init__(self, config: SoccerConfig, human: bool = False, overlay: bool = True):
        import pygame

        self._pg = pygame
        self.config = config
        self.human = human
        self.overlay = overlay
        f = config.field
        self.half_x = f.half_length + f.margin
        self.half_y = f.half_width + f.margin
        self.size = (
            int(2 * self.half_x * PIXELS_PER_METRE),
            int(2 * self.half_y * PIXELS_PER_METRE),
        )
        if human:
            pygame.display.init()
        pygame.font.init()
        self.font = pygame.font.Font(None, 22)
        if human:
            self.screen = pygame.display.set_mode(self.size)
            pygame.display.set_caption("msl_env soccer_v0")
        self.surface = pygame.Surface(self.size)
        self.clock = pygame.time.Clock()
        self._layout = state_layout()

    def _px(self, x: float, y: float) -> tuple[int, int]:
        return (
            round((x + self.half_x) * PIXELS_PER_METRE),
            round((self.half_y - y) * PIXELS_PER_METRE),
        )

    def _draw_field(self) -> None:
        pg, s, f = self._pg, self.surface, self.config.field
        s.fill(_GRASS)
        hl, hw, m = f.half_length, f.half_width, PIXELS_PER_METRE
        top_left = self._px(-hl, hw)
        pg.draw.rect(s, _LINE, (*top_left, int(f.length * m), int(f.width * m)), 2)
        pg.draw.line(s, _LINE, self._px(0, hw), self._px(0, -hw), 2)
        pg.draw.circle(s, _LINE, self._px(0, 0), int(CENTRE_CIRCLE_RADIUS * m), 2)
        for side in (-1, 1):
            gx, gy = side * hl, f.goal_width / 2
            back = gx + side * f.goal_depth
            pg.draw.lines(
                s,
                (200, 200, 200),
                False,
                [self._px(gx, gy), self._px(back, gy), self._px(back, -gy), self._px(gx, -gy)],
                3,
            )
            for py in (-gy, gy):
                pg.draw.circle(s, (250, 250, 250), self._px(gx, py), max(2, int(f.post_radius * m)))
            depth, half = GOAL_AREA
            area_x = gx - side * depth
            pg.draw.lines(
                s,
                _LINE,
                False,
                [
                    self._px(gx, half),
                    self._px(area_x, half),
                    self._px(area_x, -half),
                    self._px(gx, -half),
                ],
                2,
            )

    def draw(
        self,
        state: np.ndarray,
        events: Mapping[str, bool] | None = None,
        time_s: float = 0.0,
        title: str = "",
        labels: Mapping[str, str] | None = None,
        note: str = "",
    ) -> np.ndarray:
        """Draw one world state; returns the frame as an (H, W, 3) uint8 array.

        `labels` adds a text line per agent (for example the phase a demonstrator is in); `note`
        (lines separated by newlines) is written along the bottom edge on a translucent band
        (for example the keys of a person at the keyboard)."""
        pg, s = self._pg, self.surface
        self._draw_field()
        named = self._layout.decode(np.asarray(state, dtype=float))
        r = self.config.robot.radius * PIXELS_PER_METRE
        for agent in AGENTS:
            if named[f"{agent}.present"] < 0.5:
                continue
            x, y, h = (float(named[f"{agent}.{k}"]) for k in ("x", "y", "heading"))
            centre = self._px(x, y)
            pg.draw.circle(s, AGENT_COLOURS[agent], centre, int(r))
            pg.draw.circle(s, (20, 20, 20), centre, int(r), 2)
            nose = self._px(x + 0.25 * math.cos(h), y + 0.25 * math.sin(h))
            pg.draw.line(s, (20, 20, 20), centre, nose, 3)
            half = self.config.robot.kick_zone_half_angle
            kicker = [
                self._px(x + 0.27 * math.cos(h + a), y + 0.27 * math.sin(h + a))
                for a in (-half, half)
            ]
            pg.draw.line(s, (250, 250, 250), kicker[0], kicker[1], 4)
            if labels and agent in labels:
                text = self.font.render(labels[agent], True, (255, 255, 255))
                s.blit(text, (centre[0] + int(r) + 2, centre[1] - int(r)))
        bx, by = float(named["ball.x"]), float(named["ball.y"])
        pg.draw.circle(
            s, _BALL, self._px(bx, by), max(3, int(self.config.ball.radius * PIXELS_PER_METRE))
        )
        if self.overlay:
            active = [k for k, v in (events or {}).items() if v]
            line = f"{title}  t={time_s:5.2f}s  {' '.join(active)}"
            s.blit(self.font.render(line, True, (255, 255, 255)), (8, 6))
        if note:
            self._draw_note(note.splitlines())
        if self.human:
            self.screen.blit(s, (0, 0))
            pg.event.pump()
            pg.display.flip()
            self.clock.tick(self.config.control_hz)
        return np.transpose(pg.surfarray.array3d(s), (1, 0, 2)).copy()

    def _draw_note(self, lines: list[str]) -> None:
        """`lines` on a translucent band along the bottom (the field shows through)."""
        height = self.font.get_linesize()
        top = self.size[1] - height * len(lines) - 6
        band = self._pg.Surface((self.size[0], self.size[1] - top + 3), self._pg.SRCALPHA)
        band.fill((10, 30, 15, 170))
        self.surface.blit(band, (0, top - 3))
        for k, line in enumerate(lines):
            text = self.font.render(line, True, (255, 255, 255))
            self.surface.blit(text, (8, top + k * height))

    def close(self) -> None:
        if self.human:
            self._pg.display.quit()
