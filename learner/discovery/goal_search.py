"""Where a goal lies: the region that the most demonstrations arrive in, wherever it is.

A candidate space's goal is not one of its fixed bins (a goal at a bin's edge splits in two, and
one deep inside a bin is entered long before the arrival): it is searched among the arrival
points themselves, the remarkable samples at which the demonstrator had just settled in that
space (`learner.discovery.arrivals`). Around every arrival point the
search opens a box one *resolution* wide in each variable, counts the distinct demonstrations
that arrive inside it, keeps the box that most demonstrations share (ties: the most arrivals),
and re-centres it on the median of its arrivals (the circular mean for
angles). The share of demonstrations arriving in the re-centred box is the goal's recurrence.
An online decision locates the goals of hundreds of spaces after every watched episode, so
`locate_spaces` does them all at once, from the union of their arrivals, with the boxes as
packed bits (one byte holds eight points' "inside", each episode's points in whole bytes): the
result is `locate`'s for each space alone, to the bit.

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
        return regions_contain([self], features)[0]

    def variable_contains(self, name: str, values: np.ndarray) -> np.ndarray:
        """(T,) bool: `values` of one variable of the space lie within its half-width."""
        k = self.space.index(name)
        with np.errstate(invalid="ignore"):
            return np.abs(difference(name, values, self.centre[k])) <= self.half_width[k]


def regions_contain(regions: list[GoalRegion], features: np.ndarray) -> np.ndarray:
    """(R, T) bool: each row of `features` (T, len(FEATURES)) lies in each region's box (False
    where a variable is unobserved); one array operation per variable, not per region."""
    f = np.atleast_2d(features)
    inside = np.ones((len(regions), len(f)), dtype=bool)
    by_name: dict[str, tuple[list[int], list[float], list[float]]] = {}
    for r, region in enumerate(regions):
        for name, c, w in zip(region.space, region.centre, region.half_width, strict=True):
            rows, centres, widths = by_name.setdefault(name, ([], [], []))
            rows.append(r)
            centres.append(c)
            widths.append(w)
    for name, (rows, centres, widths) in by_name.items():
        values = f[None, :, feature_index(name)]
        with np.errstate(invalid="ignore"):
            distance = np.abs(difference(name, values, np.array(centres)[:, None]))
            inside[rows] &= distance <= np.array(widths)[:, None]
    return inside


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
    slots = np.arange(len(space))[None, :]
    members = np.ones((1, len(values)), dtype=bool)
    return locate_spaces(space, values, noise, episodes, n_episodes, slots, members)[0]


def locate_spaces(
    names: tuple[str, ...],
    values: np.ndarray,
    noise: np.ndarray,
    episodes: np.ndarray,
    n_episodes: int,
    slots: np.ndarray,
    members: np.ndarray,
) -> list[GoalRegion]:
    """The goals of many spaces at once (what `locate` does for each, in one pass of array
    operations: an online decision locates hundreds). The points are the union of every
    space's arrivals: `values` and `noise` (P, len(names)), their `episodes` (P,); space r is
    made of the columns ``slots[r]`` (R, K; -1 pads a smaller space) and arrived at the points
    ``members[r]`` (R, P bool, at least one each)."""
    columns = _EpisodeColumns(np.asarray(episodes))
    used = np.unique(slots[slots >= 0])
    box = _best_boxes(names, values, noise, columns, slots, members, used)
    centre = np.zeros(slots.shape)
    half = np.zeros(slots.shape)
    arrived = members.copy()
    for c in used:
        r, k = np.nonzero(slots == c)
        centre[r, k] = _masked_centre(names[c], values[:, c], box[r])
        known = box[r] & np.isfinite(noise[None, :, c])
        typical = np.nan_to_num(_masked_median(noise[:, c], known), nan=0.0)
        half[r, k] = resolution(names[c], centre[r, k], typical)
        distance = np.abs(difference(names[c], values[None, :, c], centre[r, k, None]))
        arrived[r] &= distance <= half[r, k, None]
    found = columns.distinct(arrived)
    out = []
    for r, row in enumerate(slots):
        k = row >= 0
        space = tuple(names[c] for c in row[k])
        out.append(
            GoalRegion(
                space,
                tuple(map(float, centre[r, k])),
                tuple(map(float, half[r, k])),
                int(found[r]) / n_episodes,
                int(found[r]),
            )
        )
    return out


def _best_boxes(
    names: tuple[str, ...],
    values: np.ndarray,
    noise: np.ndarray,
    columns: _EpisodeColumns,
    slots: np.ndarray,
    members: np.ndarray,
    used: np.ndarray,
) -> np.ndarray:
    """(R, P) bool: the points inside each space's best box (`locate_spaces`'s arguments;
    `used`, the columns any space has)."""
    # per column, the points j in the one-resolution box around point i, as packed bits; the
    # last entry (slot -1) holds every point
    near = np.zeros((len(names) + 1, len(values), columns.n_bytes), dtype=np.uint8)
    near[-1] = 0xFF
    for c in used:
        width = resolution(names[c], values[:, c], noise[:, c])[:, None]
        near[c] = columns.pack(
            np.abs(difference(names[c], values[None, :, c], values[:, c, None])) <= width
        )
    held = columns.pack(members)
    box = np.zeros(members.shape, dtype=bool)
    step = max(1, _CHUNK // max(1, len(values) * columns.n_bytes))
    for lo in range(0, len(slots), step):
        rows = np.arange(lo, min(lo + step, len(slots)))
        inside = held[rows, None, :]
        for k in range(slots.shape[1]):
            inside = inside & near[slots[rows, k]]
        count = np.bitwise_count(inside).sum(axis=2, dtype=np.int64)
        distinct = columns.distinct_packed(inside)
        # most demonstrations, then most arrivals, then the first point
        key = np.where(members[rows], distinct * (len(values) + 1) + count, -1)
        box[rows] = columns.unpack(inside[np.arange(len(rows)), key.argmax(axis=1)])
    return box


_CHUNK = 1 << 23
"""Bytes of packed boxes one chunk of spaces holds (memory stays flat on long recordings)."""


class _EpisodeColumns:
    """The points as bit columns grouped by episode, each episode's group padded to whole
    bytes, so that "in how many distinct demonstrations" is a reduction over bytes."""

    def __init__(self, episodes: np.ndarray):
        order = np.argsort(episodes, kind="stable")
        sorted_episodes = episodes[order]
        first = np.flatnonzero(np.r_[True, sorted_episodes[1:] != sorted_episodes[:-1]])
        sizes = np.diff(np.append(first, len(episodes)))
        padded = -(-sizes // 8) * 8
        group_start = np.concatenate([[0], np.cumsum(padded)[:-1]]).astype(np.int64)
        group = np.repeat(np.arange(len(first)), sizes)
        self.position = np.empty(len(episodes), dtype=np.int64)
        self.position[order] = group_start[group] + np.arange(len(episodes)) - first[group]
        self.n_bits = int(padded.sum())
        self.n_bytes = self.n_bits // 8
        self.starts = group_start // 8

    def pack(self, mask: np.ndarray) -> np.ndarray:
        """(..., P) bool -> (..., n_bytes) packed bits."""
        bits = np.zeros((*mask.shape[:-1], self.n_bits), dtype=bool)
        bits[..., self.position] = mask
        return np.packbits(bits, axis=-1)

    def unpack(self, packed: np.ndarray) -> np.ndarray:
        """(..., n_bytes) packed bits -> (..., P) bool."""
        return np.unpackbits(packed, axis=-1)[..., self.position].astype(bool)

    def distinct_packed(self, packed: np.ndarray) -> np.ndarray:
        """(...,) the number of episodes with a set bit."""
        if self.n_bytes == 0:
            return np.zeros(packed.shape[:-1], dtype=np.int64)
        return (np.bitwise_or.reduceat(packed, self.starts, axis=-1) != 0).sum(axis=-1)

    def distinct(self, mask: np.ndarray) -> np.ndarray:
        """(...,) the number of episodes with a point in `mask` (..., P)."""
        return self.distinct_packed(self.pack(mask))


def _masked_median(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(M,) the median of `x` (P,) over each row of `mask` (M, P) (NaN for an empty row), as
    `np.median` computes it."""
    n = mask.sum(axis=1)
    ordered = np.sort(np.where(mask, x[None, :], np.inf), axis=1)
    rows = np.arange(len(mask))
    lo = ordered[rows, np.maximum(n - 1, 0) // 2]
    hi = ordered[rows, n // 2]
    return np.where(n > 0, (lo + hi) / 2, np.nan)


def _masked_centre(name: str, x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """`centre_of` over each row of `mask` (M, P) of the values `x` (P,). An angle's unit
    vectors are summed in order (a running sum, to which the other points add exact zeros), so
    a box's centre does not depend on which other spaces' points were located with it."""
    if name in ANGULAR:
        total = np.cumsum(np.where(mask, np.exp(1j * x)[None, :], 0), axis=1)[:, -1]
        return np.angle(total / mask.sum(axis=1))
    return _masked_median(x, mask)


def centre_of(name: str, values: np.ndarray) -> float:
    """Median of finite `values`, their circular mean for an angle."""
    if name in ANGULAR:
        return float(np.angle(np.mean(np.exp(1j * values))))
    return float(np.median(values))
