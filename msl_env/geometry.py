"""Planar-geometry helpers shared by the world, the sensors and (without pymunk) the learner."""

from __future__ import annotations

import math

import numpy as np

_TAU = 2.0 * np.pi
_FAST_FROM = 4096
"""Array size from which `wrap_angle` tries its fast path (below it, one call is cheaper)."""


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angles to (-pi, pi], the convention of every bearing and heading in the package."""
    a = np.asarray(angle, dtype=float)
    if a.size < _FAST_FROM or (np.abs(a) > _TAU).any():
        # pi - ((pi - a) mod 2 pi) lies in (-pi, pi] exactly, with two vectorised operations.
        return np.pi - np.remainder(np.pi - a, _TAU)
    # Within +-2 pi (a difference of two bearings) the modulo is one conditional add or
    # subtract of 2 pi, to the same bits (numpy's remainder adds the divisor to a negative
    # fmod, and fmod of [2 pi, 3 pi] is the exact difference) at a third of the cost: the goal
    # tests of discovery wrap millions of differences per decision. NaN stays NaN.
    y = np.pi - a
    np.add(y, _TAU, out=y, where=y < 0)
    np.subtract(y, _TAU, out=y, where=y >= _TAU)
    return np.subtract(np.pi, y, out=y)


def wrap_float(angle: float) -> float:
    """`wrap_angle` for one Python float, without numpy's per-call overhead (same formula, the
    same result to the bit): for the per-step hot paths of the world and the camera."""
    return math.pi - (math.pi - angle) % (2.0 * math.pi)


def polar_to_xy(distance: np.ndarray, bearing: np.ndarray) -> np.ndarray:
    """Points at `distance` and `bearing` as (..., 2) Cartesian coordinates in the same frame."""
    distance = np.asarray(distance, dtype=float)
    bearing = np.asarray(bearing, dtype=float)
    return np.stack([distance * np.cos(bearing), distance * np.sin(bearing)], axis=-1)
