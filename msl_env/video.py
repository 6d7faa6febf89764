"""Animated GIFs of episodes: replay stored world states through the renderer, write the frames.

GIF through Pillow, not MP4: Pillow is already installed as a dependency of matplotlib (which
the package needs for its figures), so GIFs add no dependency, and browsers, GitHub and Markdown
viewers play them inline. MP4 would need an ffmpeg binary on the machine. A GIF stores frame
durations in hundredths of a second, so a frame lasts ``round(100 / fps)`` centiseconds (20 fps
plays exactly), and browsers slow frames shorter than 20 ms down to 100 ms, hence ``fps <= 50``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from msl_env.config import SoccerConfig
from msl_env.events import EVENT_NAMES
from msl_env.files import atomic_open
from msl_env.render import FieldRenderer

MAX_FPS = 50.0
"""The fastest frame rate browsers play as written (20 ms per frame)."""


def replay(
    states: np.ndarray,
    config: SoccerConfig,
    events: np.ndarray | None = None,
    event_names: Sequence[str] = EVENT_NAMES,
    labels: Mapping[str, Sequence[str]] | None = None,
    title: str = "",
    every: int = 1,
) -> Iterator[np.ndarray]:
    """Frames (H, W, 3) uint8 of every `every`-th sample of a recorded episode, drawn from its
    true `states` (T, S); `events` (T, E) bool and `labels` (agent -> T texts) are drawn with
    them. Lazy, so a long episode never holds all its frames in memory."""
    if not isinstance(every, int) or every < 1:
        raise ValueError(f"every must be an int >= 1, got {every!r}")
    return _draw(states, config, events, list(event_names), labels, title, every)


def _draw(states, config, events, event_names, labels, title, every) -> Iterator[np.ndarray]:
    renderer = FieldRenderer(config, human=False)
    try:
        for t in range(0, len(states), every):
            happened = (
                {} if events is None else dict(zip(event_names, events[t].tolist(), strict=True))
            )
            text = None if labels is None else {a: seq[t] for a, seq in labels.items()}
            yield renderer.draw(states[t], happened, t * config.dt, title, labels=text)
    finally:
        renderer.close()


def save_gif(
    frames: Iterable[np.ndarray], path: str | os.PathLike, fps: float, scale: float = 1.0
) -> Path:
    """Write `frames` ((H, W, 3) uint8, all the same size) as a looping GIF at `path`, atomically
    (a temporary file renamed into place, so a failure never leaves a partial GIF); `scale`
    resizes every frame. Pillow merges a frame identical to the previous one into it (longer
    duration, same playback). Returns the path."""
    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"a GIF path must end in .gif, got {str(path)!r}")
    if not (isinstance(fps, int | float) and 0 < fps <= MAX_FPS):
        raise ValueError(f"fps must be in (0, {MAX_FPS:g}], got {fps!r}")
    if not (isinstance(scale, int | float) and math.isfinite(scale) and scale > 0):
        raise ValueError(f"scale must be a finite number > 0, got {scale!r}")
    images = _images(iter(frames), scale)
    first = next(images, None)
    if first is None:
        raise ValueError(f"no frames to write to {path}")
    with atomic_open(path) as fh:
        first.save(
            fh,
            format="GIF",
            save_all=True,
            append_images=images,
            duration=10 * max(1, round(100 / fps)),
            loop=0,
        )
    return path


def _images(frames: Iterator[np.ndarray], scale: float) -> Iterator[Image.Image]:
    """PIL images of `frames`, checked and resized one at a time as the GIF writer asks."""
    shape = None
    for k, frame in enumerate(frames):
        frame = np.asarray(frame)
        if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
            raise ValueError(
                f"frame {k} must be an (H, W, 3) uint8 array, got {frame.dtype} {frame.shape}"
            )
        if shape is None:
            shape = frame.shape
        elif frame.shape != shape:
            raise ValueError(f"frame {k} has shape {frame.shape}, the first frame {shape}")
        image = Image.fromarray(frame)
        if scale != 1.0:
            size = (max(1, round(shape[1] * scale)), max(1, round(shape[0] * scale)))
            image = image.resize(size, Image.Resampling.LANCZOS)
        yield image
