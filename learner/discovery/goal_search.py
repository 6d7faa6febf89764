"""Where a goal lies: the region that the most demonstrations arrive in, wherever it is.

A candidate space's goal is not one of its fixed bins (a goal at a bin's edge splits in two, and
one deep inside a bin is entered long before the arrival): it is searched among the arrival
points themselves, the remarkable samples at which the demonstrator had just settled in that
space (`learner.discovery.arrivals`). Around every arrival point the
search opens a box one *resolution* wide in each variable, counts the distinct demonstrations
that arrive inside it, keeps the box that most demonstrations share (ties: the most arrivals),
and re-centres it on the median of its arrivals (the circular mean for
angles). The share of demonstrations arriving in the re-centred box is the goal's recurrence.

The resolution is the one the fixed bins already use (`learner.discovery.binning`): half a
sector (0.2 rad) for an angle, a third of the value for a distance or a speed (the half-width of
a doubling bin centred there: fine at contact, coarse far away, as a camera's resolution is),
never below half the first bin, and never below `NOISE_WIDTH` times the observer's predicted
noise there: values the camera cannot tell apart are one state (the ball at a receiver 4 m
from the observer is seen within +- 0.08 m, wider than the 0.05 m half of the first bin).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learner.discovery.binning import ANGLE_BINS, EDGES
from learner.observe.features import ANGULAR, KIND, feature_index
from msl_env import wrap_angle

NOISE_WIDTH = 2.0
"""A state is at least this many predicted noise standard deviations wide on either side."""


def resolution(
    name: str, centre: np.ndarray | float, noise: np.ndarray | float = 0.0
) -> np.ndarray:
    """Half-width of one state of variable `name` around `centre`, seen with predicted noise
    std `noise` (NaN: unknown, ignored): what counts as the same value when goals are compared
    across demonstrations."""
    centre = np.asarray(centre, dtype=float)
    kind = KIND[name]
    if kind == "angle":
        width = np.full(centre.shape, np.pi / ANGLE_BINS)
    else:
        width = np.maximum(np.abs(centre) / 3.0, EDGES[kind][0] / 2)
    return np.fmax(width, NOISE_WIDTH * np.asarray(noise, dtype=float))


def difference(name: str, values: np.ndarray, centre: np.ndarray | float) -> np.ndarray:
    """`values` minus `centre`, wrapped for an angle."""
    d = np.asarray(values, dtype=float) - centre
    return wrap_angle(d) if name in ANGULAR else d


@dataclass(frozen=True)
class GoalRegion:
    """A box in a candidate space: per variable a centre and a half-width, and the share of
    the watched demonstrations that arrived inside it."""

    space: tuple[str, ...]
    centre: tuple[float, ...]
    half_width: tuple[float, ...]
    recurrence: float
    episodes: int
    """Demonstrations that arrived inside."""

    def contains(self, features: np.ndarray) -> np.ndarray:
        """(T,) bool: each row of `features` (T, len(FEATURES)) lies in the box (False where a
        variable is unobserved)."""
        f = np.atleast_2d(features)
        inside = np.ones(len(f), dtype=bool)
        for name, c, w in zip(self.space, self.centre, self.half_width, strict=True):
            with np.errstate(invalid="ignore"):
                inside &= np.abs(difference(name, f[:, feature_index(name)], c)) <= w
        return inside

    def variable_contains(self, name: str, values: np.ndarray) -> np.ndarray:
        """(T,) bool: `values` of one variable of the space lie within its half-width."""
        k = self.space.index(name)
        with np.errstate(invalid="ignore"):
            return np.abs(difference(name, values, self.centre[k])) <= self.half_width[k]


def locate(
    space: tuple[str, ...],
    values: np.ndarray,
    episodes: np.ndarray,
    n_episodes: int,
    noise: np.ndarray | None = None,
) -> GoalRegion | None:
    """The goal of `space` from its arrival points: `values` (N, len(space)), the episode of
    each (N,) and optionally the predicted noise std of each value (N, len(space)); None when
    there is no arrival point."""
    values = np.asarray(values, dtype=float)
    if len(values) == 0:
        return None
    noise = np.zeros_like(values) if noise is None else np.asarray(noise, dtype=float)
    # (N, N) bool: point j lies in the box around point i, in every variable of the space
    inside = np.ones((len(values), len(values)), dtype=bool)
    for k, name in enumerate(space):
        width = resolution(name, values[:, k], noise[:, k])[:, None]
        inside &= np.abs(difference(name, values[None, :, k], values[:, k, None])) <= width
    episode_of = np.asarray(episodes)
    member = np.zeros((len(values), n_episodes), dtype=bool)
    rows, cols = np.nonzero(inside)
    member[rows, episode_of[cols]] = True
    distinct = member.sum(axis=1)
    count = inside.sum(axis=1)
    best = int(np.lexsort((-count, -distinct))[0])
    centre = tuple(centre_of(name, values[inside[best], k]) for k, name in enumerate(space))
    typical = _median_noise(noise[inside[best]])
    half = tuple(
        float(resolution(name, c, n)) for name, c, n in zip(space, centre, typical, strict=True)
    )
    region = GoalRegion(space, centre, half, 0.0, 0)
    arrived = region_of_points(region, values)
    found = len(np.unique(episode_of[arrived]))
    return GoalRegion(space, centre, half, found / n_episodes, found)


def _median_noise(noise: np.ndarray) -> np.ndarray:
    """Per column the median of the known (finite) noise values, 0 where none is known."""
    out = np.zeros(noise.shape[1])
    for k in range(noise.shape[1]):
        known = noise[:, k][np.isfinite(noise[:, k])]
        if known.size:
            out[k] = float(np.median(known))
    return out


def region_of_points(region: GoalRegion, values: np.ndarray) -> np.ndarray:
    """(N,) bool: the rows of `values` (N, len(space)) inside `region`."""
    inside = np.ones(len(values), dtype=bool)
    for k, name in enumerate(region.space):
        inside &= region.variable_contains(name, values[:, k])
    return inside


def centre_of(name: str, values: np.ndarray) -> float:
    """Median of finite `values`, their circular mean for an angle."""
    if name in ANGULAR:
        return float(np.angle(np.mean(np.exp(1j * values))))
    return float(np.median(values))
