"""Synthetic key presses for `msl-learn teach`, frame by frame, through pygame's real event queue.

`msl-learn teach` takes the window's events once per frame (`pygame.event.get`: once per step
while an episode plays, once per redraw while it waits for Enter). `KeyScript.install` wraps that
function so that each call first posts the script's next frame of key events into the queue;
when the script runs out it posts Esc, so a test that goes wrong stops instead of waiting for a
person. Used by the teach test and by ``docs/screenshots.py`` (the same window the test drives).
"""

from __future__ import annotations

from collections.abc import Callable

import pygame


class KeyScript:
    """Frames of key events, built with `tap`, `hold` and `idle` (each returns the script)."""

    def __init__(self) -> None:
        self.frames: list[list[pygame.event.Event]] = []
        self.on_frame: Callable[[int], None] | None = None
        """Called with the frame's number before its events are posted (screenshots)."""

    def _key(self, kind: int, key: int) -> pygame.event.Event:
        return pygame.event.Event(kind, key=key, mod=0, unicode="", scancode=0)

    def tap(self, key: int) -> KeyScript:
        """Press and release `key` within one frame."""
        self.frames.append([self._key(pygame.KEYDOWN, key), self._key(pygame.KEYUP, key)])
        return self

    def hold(self, key: int, frames: int) -> KeyScript:
        """Hold `key` down for `frames` frames (released in the frame after them)."""
        self.frames.append([self._key(pygame.KEYDOWN, key)])
        self.idle(frames - 1)
        self.frames.append([self._key(pygame.KEYUP, key)])
        return self

    def idle(self, frames: int) -> KeyScript:
        self.frames += [[] for _ in range(frames)]
        return self

    def install(self, monkeypatch) -> None:
        """Feed the script to every `pygame.event.get` from now on (undone by `monkeypatch`)."""
        real = pygame.event.get
        frames = iter(enumerate(self.frames))

        def get(*args, **kwargs):
            number, events = next(frames, (None, [self._key(pygame.KEYDOWN, pygame.K_ESCAPE)]))
            if number is not None and self.on_frame is not None:
                self.on_frame(number)
            for event in events:
                pygame.event.post(event)
            return real(*args, **kwargs)

        monkeypatch.setattr(pygame.event, "get", get)
