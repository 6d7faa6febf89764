"""Helpers of the start distributions: points around a centre, headings, clear lanes."""

from __future__ import annotations

import math

import numpy as np

from msl_env.config import SoccerConfig


def uniform_around(
    rng: np.random.Generator, centre: np.ndarray, r_min: float, r_max: float
) -> tuple[np.ndarray, float]:
    """A point `r_min`..`r_max` from `centre` in a uniform direction, and that direction."""
    direction = rng.uniform(-math.pi, math.pi)
    radius = rng.uniform(r_min, r_max)
    return centre + radius * np.array([math.cos(direction), math.sin(direction)]), direction


def facing(src: np.ndarray, dst: np.ndarray) -> float:
    """The heading at `src` that faces `dst`."""
    d = dst - src
    return math.atan2(d[1], d[0])


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from point `p` to the segment from `a` to `b`."""
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def inside(xy: np.ndarray, config: SoccerConfig, margin: float = 0.5) -> bool:
    """Whether `xy` lies at least `margin` inside the field lines."""
    f = config.field
    return abs(xy[0]) <= f.half_length - margin and abs(xy[1]) <= f.half_width - margin
