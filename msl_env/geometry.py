"""Planar-geometry helpers shared by the world, the sensors and (without pymunk) the learner."""

from __future__ import annotations

import math

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angles to (-pi, pi], the convention of every bearing and heading in the package."""
    # pi - ((pi - a) mod 2 pi) lies in (-pi, pi] exactly, with two vectorised operations.
    return np.pi - np.remainder(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


def wrap_float(angle: float) -> float:
    """`wrap_angle` for one Python float, without numpy's per-call overhead (same formula, the
    same result to the bit): for the per-step hot paths of the world and the camera."""
    return math.pi - (math.pi - angle) % (2.0 * math.pi)


def polar_to_xy(distance: np.ndarray, bearing: np.ndarray) -> np.ndarray:
    """Points at `distance` and `bearing` as (..., 2) Cartesian coordinates in the same frame."""
    distance = np.asarray(distance, dtype=float)
    bearing = np.asarray(bearing, dtype=float)
    return np.stack([distance * np.cos(bearing), distance * np.sin(bearing)], axis=-1)
