"""How much a candidate space explains the labels: on its goal region, or on the paper's bins.

The paper (III-E) scores a space by the mutual information between "attention is high" and "in
bin x" over fixed bins (H1, H2). A goal at a bin's edge splits in two, and one deep inside a wide
bin (a stand-off 2 m from a teammate, in a bin 1.6-3.2 m wide) is entered long before the
arrival, so the bins' information misses exactly the goals away from contact. Modules are
therefore scored on *their goal* (`score_goals`): the box most demonstrations arrive in
(`learner.discovery.goal_search.locate_spaces`, from the labelled arrivals), and the information
between "labelled arrival" (Y) and "inside the box" (X, two bins), over the samples in which the
demonstrator acts and the space is observed: the paper's H1 and H2 with two bins per space.

A behaviour's result (`learner.discovery.outcome`) is scored on the paper's bins
(`score_bins`): its labels are the demonstrations' last samples, not arrivals, and a box a third
of the value wide would favour a wide box far away that the ball rolls through on its way (the
ball 4-9 m ahead of the shooter) over the narrow result it rolls into (the goal mouth); the
result's region itself is then fitted to the final states. Docs/method.md, section 6, measures
both.

Both are chance-corrected alike (`learner.discovery.information.corrected_information`): the
surrogates' labels, every episode's rotated over its counted samples, scored on the same
partition. All spaces are scored together, with one matrix product or bincount per labelling.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from learner.discovery.arrivals import WatchedSamples
from learner.discovery.goal_search import GoalRegion, locate_spaces, regions_contain
from learner.discovery.information import corrected_information
from learner.observe.features import feature_index


@dataclass(frozen=True)
class SpaceScore:
    """A candidate space's goal region and its corrected, raw and chance information."""

    space: tuple[str, ...]
    corrected: float
    raw: float
    chance: float
    goal: GoalRegion

    @property
    def recurrence(self) -> float:
        """Share of the demonstrations that arrived in the goal."""
        return self.goal.recurrence


class LocatedGoals:
    """The goals the last decision located, by space and arrival samples. A goal located from
    the same arrivals is the same box, and after one more watched episode many spaces have the
    same arrivals as before (their samples keep their indices as episodes are appended), so an
    online decision reuses them; the recurrence is recounted over the episodes watched by then.
    Only what the last decision used is kept."""

    def __init__(self) -> None:
        self._kept: dict[tuple[int, bytes], GoalRegion] = {}
        self._used: dict[tuple[int, bytes], GoalRegion] = {}

    def goals(
        self, data: WatchedSamples, arrivals: np.ndarray, rows: np.ndarray
    ) -> list[GoalRegion]:
        """The goals of spaces `rows` from their arrival samples (`arrivals`, (S, N) bool)."""
        keys = [(int(s), np.flatnonzero(arrivals[s]).tobytes()) for s in rows]
        for key in keys:
            if key not in self._used and key in self._kept:
                self._used[key] = self._kept[key]
        missing = [i for i, key in enumerate(keys) if key not in self._used]
        for i, goal in zip(missing, _located(data, arrivals, rows[missing]), strict=True):
            self._used[keys[i]] = goal
        return [
            replace(self._used[key], recurrence=self._used[key].episodes / data.n_episodes)
            for key in keys
        ]

    def decision_done(self) -> None:
        """Keep what this decision used, for the next one."""
        self._kept, self._used = self._used, {}


def _located(data: WatchedSamples, arrivals: np.ndarray, rows: np.ndarray) -> list[GoalRegion]:
    """The goals of spaces `rows` (`learner.discovery.goal_search.locate_spaces`, all at once)
    from the points where any of them arrived."""
    if len(rows) == 0:
        return []
    names = data.spaces.variables
    column = {name: c for c, name in enumerate(names)}
    slots = np.full((len(rows), data.spaces.max_size), -1)
    for r, s in enumerate(rows):
        space = data.spaces.spaces[s]
        slots[r, : len(space)] = [column[name] for name in space]
    points = np.flatnonzero(arrivals[rows].any(axis=0))
    features = [feature_index(name) for name in names]
    return locate_spaces(
        names,
        data.features[np.ix_(points, features)],
        data.noise[np.ix_(points, features)],
        data.episode[points],
        data.n_episodes,
        slots,
        arrivals[np.ix_(rows, points)],
    )


def _arrival_goals(
    data: WatchedSamples, labels: np.ndarray, located: LocatedGoals | None = None
) -> tuple[np.ndarray, list[GoalRegion]]:
    """The candidate spaces with a labelled arrival (their indices) and the region most of
    those arrivals share (`learner.discovery.goal_search.locate_spaces`; through `located`
    when given)."""
    arrivals = data.countable & labels
    rows = np.flatnonzero(arrivals.any(axis=1))
    if located is None:
        return rows, _located(data, arrivals, rows)
    return rows, located.goals(data, arrivals, rows)


def score_goals(
    data: WatchedSamples,
    labels: np.ndarray,
    surrogates: np.ndarray,
    spread: float,
    located: LocatedGoals | None = None,
) -> list[SpaceScore]:
    """Every candidate space of `data` with a labelled arrival, best corrected information
    first; `labels` (N,) and every row of `surrogates` (R, N) are bool over `data`'s samples;
    goals already `located` by an earlier decision are reused."""
    rows, goals = _arrival_goals(data, labels & data.counted, located)
    if not goals:
        return []
    # only the samples while the demonstrator acts count, the others are left out early
    acting = np.flatnonzero(data.counted)
    labels, surrogates = labels[acting], surrogates[:, acting]
    seen = data.observed[np.ix_(rows, acting)]
    inside = regions_contain(goals, data.features[acting]) & seen  # (F, N)
    outside = seen & ~inside
    counts = np.stack([inside.sum(axis=1), outside.sum(axis=1)], axis=1).ravel()
    arrived = data.countable[np.ix_(rows, acting)]
    hits = np.stack(
        [(inside & arrived & labels).sum(axis=1), (outside & arrived & labels).sum(axis=1)], axis=1
    ).ravel()
    chance = np.stack(
        [_counts(surrogates, inside & arrived), _counts(surrogates, outside & arrived)], axis=2
    ).reshape(len(surrogates), -1)
    offsets = np.arange(0, 2 * len(goals) + 1, 2)
    corrected, raw, baseline = corrected_information(counts, hits, chance, offsets, spread)
    scores = [
        SpaceScore(
            data.spaces.spaces[s], float(corrected[k]), float(raw[k]), float(baseline[k]), goal
        )
        for k, (s, goal) in enumerate(zip(rows, goals, strict=True))
    ]
    scores.sort(key=lambda score: -score.corrected)
    return scores


def score_bins(
    data: WatchedSamples, labels: np.ndarray, surrogates: np.ndarray, spread: float
) -> list[SpaceScore]:
    """Every candidate space of `data` with a labelled arrival, scored on its fixed bins (the
    paper's H1 and H2), best first; the goal is the region most labelled arrivals share, as
    in `score_goals`."""
    labels = labels & data.counted
    surrogates = surrogates & data.counted
    spaces = data.spaces
    sizes = [spaces.size(space) for space in spaces.spaces]
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    seen = data.observed & data.counted
    flat = (data.joint + offsets[:-1, None])[seen]
    arrived = data.countable[seen]
    h1 = np.bincount(flat, minlength=offsets[-1])
    rows = np.nonzero(seen)[1]
    h2 = np.bincount(flat[arrived & labels[rows]], minlength=offsets[-1])
    chance = np.stack(
        [np.bincount(flat[arrived & r[rows]], minlength=offsets[-1]) for r in surrogates]
    )
    corrected, raw, baseline = corrected_information(h1, h2, chance, offsets, spread)
    scores = [
        SpaceScore(spaces.spaces[s], float(corrected[s]), float(raw[s]), float(baseline[s]), goal)
        for s, goal in zip(*_arrival_goals(data, labels), strict=True)
    ]
    scores.sort(key=lambda score: -score.corrected)
    return scores


def _counts(labels: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """(R, F) labelled samples of every labelling (R, N) inside every mask (F, N)."""
    return (labels.astype(np.float32) @ masks.T.astype(np.float32)).round().astype(np.int64)
