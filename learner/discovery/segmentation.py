"""Remarkable points, the segments between them, and how well they match the true phases.

A remarkable point is where the suppressed attention peaks above the threshold while the
demonstrator acts (`learner.observe.watcher.EpisodeTrace.remarkable`), one point per peak, or one of
the two events the observer recognises directly: the demonstrator starting to move, and a kick.
Segments run between consecutive points.

Scoring against the demonstrators' ground truth (phase labels the learner never sees): a true
boundary is a sample where the demonstrator's phase changes; boundaries closer together than
the margin count as one (a kick and the after-phase one step later are one event); a point
matches a boundary within the margin (inclusive), each at most once (greedy, nearest pairs
first), and precision, recall and F1 follow. `ruptures.metrics.precision_recall` counts a
match only strictly inside the margin; `bench/segmentation.py` scores both ways.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from demonstrators import DemonstrationSet
from learner.observe.motion import onsets
from learner.observe.suppression import ValueModule
from learner.observe.watcher import EpisodeTrace, WatchConfig


def attention_peaks(a_hat: np.ndarray, remarkable: np.ndarray, window: int) -> list[int]:
    """Local maxima of A_hat among the remarkable samples, highest first, each suppressing the
    others within one attention window (one break raises a window's worth of attention)."""
    t = np.arange(1, len(a_hat) - 1)
    local = remarkable[1:-1] & (a_hat[1:-1] >= a_hat[:-2]) & (a_hat[1:-1] >= a_hat[2:])
    kept: list[int] = []
    for i in t[local][np.argsort(-a_hat[1:-1][local], kind="stable")]:
        if all(abs(int(i) - k) > window for k in kept):
            kept.append(int(i))
    return sorted(kept)


def remarkable_points(trace: EpisodeTrace, modules: list, config: WatchConfig) -> list[int]:
    """The episode's remarkable points: attention peaks, plus the events the observer recognises
    without attention: the demonstrator starting to move (`learner.observe.motion.onsets`; attention
    needs a full window of motion), a kick (the innate primitive, whose own attention the
    watcher removes) and the end of a behaviour of `modules` (its goal entered, where the
    module's suppression hides the attention). Points within one window are one point."""
    window = config.attention.window
    peaks = attention_peaks(
        trace.suppressed(modules, config), trace.remarkable(modules, config), window
    )
    recognised = (
        onsets(trace.moving)
        | trace.rests(config)
        | trace.kicks
        | trace.goal_entries(modules, config)
    )
    events = np.flatnonzero(recognised).tolist()
    merged: list[int] = []
    for p in sorted(peaks + events):
        if not merged or p - merged[-1] > window:
            merged.append(p)
    return merged


def true_boundaries(phases: np.ndarray, margin: int) -> list[int]:
    """Samples where the phase label changes, with changes within `margin` merged (first kept)."""
    changes = np.flatnonzero(np.diff(np.asarray(phases)) != 0) + 1
    merged: list[int] = []
    for b in changes.tolist():
        if not merged or b - merged[-1] > margin:
            merged.append(b)
    return merged


@dataclass(frozen=True)
class SegmentationScore:
    true_positives: int
    false_positives: int
    false_negatives: int

    @property
    def precision(self) -> float:
        found = self.true_positives + self.false_positives
        return self.true_positives / found if found else 0.0

    @property
    def recall(self) -> float:
        real = self.true_positives + self.false_negatives
        return self.true_positives / real if real else 0.0

    @property
    def f1(self) -> float:
        p, r = self.precision, self.recall
        return 2 * p * r / (p + r) if p + r else 0.0

    def __add__(self, other: SegmentationScore) -> SegmentationScore:
        return SegmentationScore(
            self.true_positives + other.true_positives,
            self.false_positives + other.false_positives,
            self.false_negatives + other.false_negatives,
        )


def score(points: list[int], boundaries: list[int], margin: int) -> SegmentationScore:
    """Match points to boundaries within `margin`, each used once, nearest pairs first."""
    pairs = sorted(
        (abs(p - b), i, j)
        for i, p in enumerate(points)
        for j, b in enumerate(boundaries)
        if abs(p - b) <= margin
    )
    used_p, used_b = set(), set()
    for _, i, j in pairs:
        if i not in used_p and j not in used_b:
            used_p.add(i)
            used_b.add(j)
    tp = len(used_p)
    return SegmentationScore(tp, len(points) - tp, len(boundaries) - tp)


def score_set(
    dataset: DemonstrationSet,
    traces: list[EpisodeTrace],
    existing: list[ValueModule],
    watch: WatchConfig,
    margin: int = 10,
) -> dict | None:
    """The remarkable points of every watched episode against the demonstrator's true phase
    boundaries (ground truth the learner never used), within `margin` samples; None when the
    demonstrator reported no phases (a person, or a user's class without `phase`)."""
    if not dataset.phases_known("passer"):
        return None
    total = SegmentationScore(0, 0, 0)
    for i, trace in enumerate(traces):
        points = remarkable_points(trace, existing, watch)
        total = total + score(
            points, true_boundaries(dataset.episode(i).phases["passer"], margin), margin
        )
    return {
        "precision": total.precision,
        "recall": total.recall,
        "f1": total.f1,
        "boundaries": total.true_positives + total.false_negatives,
        "margin_s": margin * dataset.metadata["dt"],
    }
