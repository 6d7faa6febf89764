"""Fixed bins of every feature and the candidate state spaces built from them.

Bins are fixed in advance (not fitted to the data) so an episode's bins are final when it ends
(the ``entry`` arrival test, `learner.discovery.arrivals`), and so the same state falls in the
same bin in every demonstration; the same widths set the resolution at which goals are compared
(`learner.discovery.goal_search.resolution`):

- angles: 16 sectors of 22.5 degrees, one centred on 0 (``ball and receiver line up`` is a bin);
- distances: doubling widths from 0.1 m (``[<0.1, 0.1-0.2, 0.2-0.4, ..., 3.2-6.4, >6.4]``), fine
  where contact matters and coarse far away, as a camera's resolution is;
- speeds: doubling widths from 0.25 m/s.

A candidate state space is a tuple of 1 to 3 feature names; its joint bin index is the mixed-radix
number of the per-feature bins (-1 where a feature is unobserved).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from learner.observe.features import FEATURES, KIND, feature_index

ANGLE_BINS = 16
EDGES: dict[str, np.ndarray] = {
    "angle": np.pi / ANGLE_BINS * np.arange(-ANGLE_BINS + 1, ANGLE_BINS, 2),
    "distance": np.array([0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4]),
    "speed": np.array([0.25, 0.5, 1.0, 2.0, 4.0]),
}
"""Inner bin edges per kind of feature; the outer bins are open (angles wrap into the first)."""


def n_bins(name: str) -> int:
    edges = EDGES[KIND[name]]
    return len(edges) if KIND[name] == "angle" else len(edges) + 1


def bin_indices(features: np.ndarray, names: tuple[str, ...] = FEATURES) -> np.ndarray:
    """(T, len(names)) int16 bin of every value; -1 where the value is NaN."""
    out = np.empty(features.shape, dtype=np.int16)
    for m, name in enumerate(names):
        col = features[:, m]
        idx = np.digitize(col, EDGES[KIND[name]])
        if KIND[name] == "angle":
            idx = idx % ANGLE_BINS  # the sector around +-pi is one bin
        out[:, m] = np.where(np.isnan(col), -1, idx)
    return out


@dataclass(frozen=True)
class CandidateSpaces:
    """All subsets of 1..max_size of `variables`, with the mixed-radix layout of their bins."""

    variables: tuple[str, ...]
    max_size: int = 3

    def __post_init__(self) -> None:
        for name in self.variables:
            feature_index(name)
        if not 1 <= self.max_size <= 3:
            raise ValueError(f"max_size must be 1, 2 or 3, got {self.max_size}")

    @cached_property
    def spaces(self) -> list[tuple[str, ...]]:
        return [
            combo
            for size in range(1, self.max_size + 1)
            for combo in itertools.combinations(self.variables, size)
        ]

    def index(self, space: tuple[str, ...]) -> int:
        """Position of `space` in `spaces` (its row in `joints`)."""
        try:
            return self._positions[space]
        except KeyError:
            raise ValueError(f"{space} is not a candidate space of {self.variables}") from None

    @cached_property
    def _positions(self) -> dict[tuple[str, ...], int]:
        return {space: s for s, space in enumerate(self.spaces)}

    @cached_property
    def _strides(self) -> np.ndarray:
        """(len(FEATURES), len(spaces)) mixed-radix weight of each feature in each space."""
        return _strides(self.spaces)

    @cached_property
    def membership(self) -> np.ndarray:
        """(len(FEATURES), len(spaces)) int: 1 where the feature belongs to the space."""
        return (self._strides > 0).astype(np.int64)

    def size(self, space: tuple[str, ...]) -> int:
        """Number of joint bins of `space`."""
        return int(np.prod([n_bins(n) for n in space]))

    def joints(self, bins: np.ndarray, spaces: list[tuple[str, ...]] | None = None) -> np.ndarray:
        """(len(spaces), T) joint bin index of every space (all by default) from per-feature
        bins (T, len(FEATURES)): the mixed-radix number of its features' bins (the first
        feature varies fastest), -1 where any of them is unobserved. One integer matrix
        product for all spaces."""
        strides = self._strides if spaces is None else _strides(spaces)
        sub = bins.astype(np.int64)
        joint = sub @ strides
        unobserved = (sub < 0).astype(np.int64) @ (strides > 0).astype(np.int64)
        joint[unobserved > 0] = -1
        return joint.T

    def joint(self, bins: np.ndarray, space: tuple[str, ...]) -> tuple[np.ndarray, int]:
        """Joint bin index (T,) of one `space` (see `joints`) and its number of joint bins."""
        return self.joints(bins, [space])[0], self.size(space)

    @staticmethod
    def unravel(space: tuple[str, ...], index: int) -> tuple[int, ...]:
        """Per-feature bins of joint bin `index` of `space`."""
        out = []
        for name in space:
            index, b = divmod(index, n_bins(name))
            out.append(b)
        return tuple(out)


def _strides(spaces: list[tuple[str, ...]]) -> np.ndarray:
    strides = np.zeros((len(FEATURES), len(spaces)), dtype=np.int64)
    for s, space in enumerate(spaces):
        stride = 1
        for name in space:
            strides[feature_index(name), s] = stride
            stride *= n_bins(name)
    return strides
