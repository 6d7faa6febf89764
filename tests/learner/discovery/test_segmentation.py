"""Tests of remarkable points and their scoring (`learner.discovery.segmentation`): matching on
hand-made cases, merged true boundaries, one attention peak per window, and the headline: remarkable
points on the passer's phase boundaries over 41 passes and 41 shots."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from demonstrators import record
from learner.discovery.segmentation import (
    SegmentationScore,
    attention_peaks,
    remarkable_points,
    score,
    true_boundaries,
)
from learner.observe.feature_noise import CameraNoise
from learner.observe.watcher import WatchConfig, watch_set
from msl_env import SensorConfig


def counts(s: SegmentationScore) -> tuple[int, int, int]:
    return s.true_positives, s.false_positives, s.false_negatives


# --- score -----------------------------------------------------------------------------------


def test_exact_matches_score_one() -> None:
    s = score([10, 50, 90], [10, 50, 90], margin=10)
    assert counts(s) == (3, 0, 0)
    assert s.precision == s.recall == s.f1 == 1.0


def test_matches_within_the_margin_and_its_edges() -> None:
    """|point - boundary| <= margin matches: 10 from 20 at margin 10 does, 9 from 20 does not."""
    assert counts(score([10], [20], margin=10)) == (1, 0, 0)
    assert counts(score([30], [20], margin=10)) == (1, 0, 0)
    assert counts(score([9], [20], margin=10)) == (0, 1, 1)
    assert counts(score([31], [20], margin=10)) == (0, 1, 1)


def test_matching_is_one_to_one() -> None:
    """Two points near one boundary: one true positive, one false positive; one point between
    two boundaries matches only the nearer one (the other is missed)."""
    assert counts(score([18, 21], [20], margin=5)) == (1, 1, 0)
    s = score([22], [20, 26], margin=5)
    assert counts(s) == (1, 0, 1)
    assert s.precision == 1.0 and s.recall == 0.5 and s.f1 == pytest.approx(2 / 3)


def test_nearest_pairs_are_matched_first() -> None:
    """Points 12 and 19, boundaries 10 and 20 (margin 10): the nearest pairs 12-10 and 19-20
    are matched (2 true positives) ..."""
    assert counts(score([12, 19], [10, 20], margin=10)) == (2, 0, 0)
    # ... and with only boundary 20 the nearer point 19 takes it, 12 is the false positive
    assert counts(score([12, 19], [20], margin=10)) == (1, 1, 0)


def test_empty_inputs_give_zero_scores_not_errors() -> None:
    assert counts(score([], [5, 9], margin=3)) == (0, 0, 2)
    assert counts(score([5], [], margin=3)) == (0, 1, 0)
    s = score([], [], margin=3)
    assert (s.precision, s.recall, s.f1) == (0.0, 0.0, 0.0)


def test_scores_add_up_over_episodes() -> None:
    total = score([10, 40], [12], margin=5) + score([7], [7, 30], margin=5)
    assert counts(total) == (2, 1, 1)
    assert total.f1 == pytest.approx(2 / 3)


# --- true boundaries -------------------------------------------------------------------------


def test_true_boundaries_are_the_phase_changes() -> None:
    phases = np.array([0] * 5 + [1] * 20 + [2] * 30 + [4] * 10)
    assert true_boundaries(phases, margin=10) == [5, 25, 55]


def test_boundaries_within_the_margin_merge_into_the_first() -> None:
    """Kick at 50 and after at 51 are one event at margin 10; a chain 10, 14, 18 merges against
    the first kept boundary (18 - 10 = 8 <= 10), so it is one boundary at 10; 40 stays."""
    phases = np.array([0] * 50 + [4] + [5] * 20)
    assert true_boundaries(phases, margin=10) == [50]
    assert true_boundaries(phases, margin=0) == [50, 51]
    chain = np.array([0] * 10 + [1] * 4 + [2] * 4 + [3] * 22 + [4] * 5)
    assert true_boundaries(chain, margin=10) == [10, 40]
    assert true_boundaries(chain, margin=3) == [10, 14, 18, 40]


# --- attention peaks -------------------------------------------------------------------------


def test_attention_peaks_keep_the_highest_peak_per_window() -> None:
    """Peaks 0.9 at 20, 0.5 at 25 (within 10 of 20: dropped), 0.6 at 40; a peak exactly 10
    from a higher one is dropped, 11 away it is kept; non-remarkable maxima are ignored."""
    a = np.zeros(80)
    a[[20, 25, 40, 60]] = [0.9, 0.5, 0.6, 0.95]
    remarkable = a > 0.2
    assert attention_peaks(a, remarkable, window=10) == [20, 40, 60]
    a2 = np.zeros(60)
    a2[[20, 30]] = [0.9, 0.5]
    assert attention_peaks(a2, a2 > 0.2, window=10) == [20]
    a2[[30, 31]] = [0.0, 0.5]
    assert attention_peaks(a2, a2 > 0.2, window=10) == [20, 31]
    not_remarkable = np.zeros(80, dtype=bool)
    not_remarkable[40] = True
    assert attention_peaks(a, not_remarkable, window=10) == [40]


@settings(max_examples=100, deadline=None)
@given(
    values=st.lists(st.floats(0, 1), min_size=3, max_size=120),
    window=st.integers(1, 15),
    threshold=st.floats(0, 0.9),
)
def test_attention_peaks_are_separated_remarkable_local_maxima(values, window, threshold):
    """Every kept peak is a remarkable local maximum, kept peaks are > window apart, and every
    remarkable local maximum lies within one window of a kept peak at least as high."""
    a = np.array(values)
    remarkable = a > threshold
    peaks = attention_peaks(a, remarkable, window)
    assert peaks == sorted(peaks)
    assert all(q - p > window for p, q in itertools.pairwise(peaks))
    for p in peaks:
        assert 0 < p < len(a) - 1 and remarkable[p]
        assert a[p] >= a[p - 1] and a[p] >= a[p + 1]
    for t in range(1, len(a) - 1):
        if remarkable[t] and a[t] >= a[t - 1] and a[t] >= a[t + 1]:
            assert any(abs(t - p) <= window and a[p] >= a[t] for p in peaks), t


# --- the headline ----------------------------------------------------------------------------


MARGIN = 10  # samples: 0.5 s at 20 Hz


@pytest.fixture(scope="module")
def headline() -> dict[str, SegmentationScore]:
    camera = CameraNoise.from_sensor(SensorConfig())
    config = WatchConfig()
    out = {}
    for behavior in ("pass", "shoot"):
        data = record(behavior, 41, seed=0)
        traces = watch_set([e.observations for e in data.episodes()], config, camera)
        total = SegmentationScore(0, 0, 0)
        for k, trace in enumerate(traces):
            points = remarkable_points(trace, [], config)
            truth = true_boundaries(data.episode(k).phases["passer"], MARGIN)
            total = total + score(points, truth, MARGIN)
        out[behavior] = total
    return out


def test_remarkable_points_find_the_phase_boundaries(headline) -> None:
    """Within 0.5 s of the passer's phase boundaries, 41 passes and 41 shots (seed 0): F1 >= 0.8
    for each and together, recall >= 0.9 (measured: passes F1 0.872 (P 0.81, R 0.94), shots
    0.824 (P 0.73, R 0.94), together 0.850 over 269 boundaries)."""
    together = headline["pass"] + headline["shoot"]
    assert headline["pass"].f1 >= 0.8
    assert headline["shoot"].f1 >= 0.8
    assert together.f1 >= 0.8
    assert together.recall >= 0.9
    assert together.true_positives + together.false_negatives >= 3 * 82  # >= 3 per episode
