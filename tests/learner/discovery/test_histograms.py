"""Tests of the per-episode accumulation of every candidate space's histograms
(`learner.discovery.histograms`): the sums over episodes equal one count over all of them, the
achievement test, and bad labels."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from learner.discovery.binning import CandidateSpaces
from learner.discovery.histograms import EpisodeBins, SpaceHistograms, entered, settling
from learner.discovery.information import surrogate_shifts
from learner.observe.attention import AttentionConfig
from learner.observe.features import ANGULAR, FEATURES
from learner.observe.watcher import EpisodeTrace, WatchConfig
from tests.learner.discovery.reference_counts import circular_surrogates, histograms

SPACES = CandidateSpaces(("ball_distance", "ball_angle", "goal_angle", "receiver_distance"), 3)
WINDOW = 6
WATCH = WatchConfig(attention=AttentionConfig(window=WINDOW))


def random_trace(rng: np.random.Generator, length: int, still: int = 0) -> EpisodeTrace:
    """Random walks of every feature (angles wrapped, distances positive) with unseen gaps; the
    demonstrator moves throughout but for its last `still` samples."""
    steps = rng.normal(0.0, 0.15, (length, len(FEATURES)))
    features = np.abs(np.cumsum(steps, axis=0) + rng.uniform(0.0, 3.0, len(FEATURES)))
    for col, name in enumerate(FEATURES):
        if name in ANGULAR:
            features[:, col] = np.angle(np.exp(1j * (features[:, col] - 1.5)))
    gap = int(rng.integers(0, length - 5))
    features[gap : gap + 5, : len(FEATURES) // 2] = np.nan
    zeros = np.zeros(length)
    moving = np.arange(length) < length - still
    return EpisodeTrace(features, np.full_like(features, 0.02), np.ones_like(features), zeros,
                        moving, zeros.astype(bool))  # fmt: skip


@pytest.fixture(scope="module")
def episodes():
    """Eight random episodes of 30-120 samples (one shorter than the achievement window) with
    labels on a tenth of the samples."""
    rng = np.random.default_rng(7)
    lengths = [60, 120, 30, 8, 90, 45, 100, 75]
    traces = [random_trace(rng, n) for n in lengths]
    labels = [rng.random(n) < 0.1 for n in lengths]
    return traces, labels


def test_histograms_summed_over_episodes_equal_one_count_over_all(episodes) -> None:
    """H1, H2 and every surrogate's H2 of all 14 spaces, added one episode at a time, equal one
    bincount over the concatenated samples, with surrogates rolled per episode
    (`reference_counts`, the same generator), exactly; the counts are not trivially empty."""
    traces, labels = episodes
    surrogates = 5
    acc = SpaceHistograms(SPACES, surrogates)
    rng = np.random.default_rng(3)
    bins = [EpisodeBins(t, SPACES, WATCH) for t in traces]
    assert all(e.counted.all() for e in bins)  # the demonstrators act throughout
    for episode, y in zip(bins, labels, strict=True):
        acc.add(episode, y, surrogate_shifts(len(episode), surrogates, rng))
    starts = np.concatenate([[0], np.cumsum([len(t) for t in traces])])
    all_labels = np.concatenate(labels)
    shifted = circular_surrogates(all_labels, starts, surrogates, np.random.default_rng(3))
    assert len(SPACES.spaces) == 4 + 6 + 4
    for s, space in enumerate(SPACES.spaces):
        a, b = acc.offsets[s], acc.offsets[s + 1]
        size = SPACES.size(space)
        joint = np.concatenate([e.joint[s] for e in bins])
        countable = np.concatenate([e.countable[s] for e in bins])
        h1, h2 = histograms(joint, all_labels & countable, size)
        assert np.array_equal(acc.h1[a:b], h1)
        assert np.array_equal(acc.h2[a:b], h2)
        for k in range(surrogates):
            assert np.array_equal(
                acc.chance_h2[k, a:b], histograms(joint, shifted[k] & countable, size)[1]
            )
    assert acc.h2.sum() > 20 and acc.chance_h2.sum() > 100
    assert acc.episodes == len(traces)


def test_a_bin_counts_as_entered_only_when_the_demonstrator_arrives_and_stays() -> None:
    """Window 4 (half window 2): the arrival in bin 1 counts at the samples that differ from 4
    samples earlier and are still the bin 2 samples later; passing through bin 2 does not, nor
    an unobserved sample, nor bin 3 at 14 (2 samples later is unobserved); a (rows, T) array is
    the same row by row."""
    joint = np.array([0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 2, 3, 3, 3, 3, -1, 3, 3])
    got = entered(joint, 4)
    assert np.flatnonzero(got).tolist() == [5, 6, 7, 8, 12, 13, 15]
    assert not got[11]  # bin 2, left one sample later
    stacked = entered(np.stack([joint, joint[::-1]]), 4)
    assert np.array_equal(stacked[0], got)
    assert np.array_equal(stacked[1], entered(joint[::-1], 4))
    assert not entered(joint[:5], 4).any()  # shorter than window + half window


def test_without_achievement_a_label_counts_wherever_the_space_is_observed(episodes) -> None:
    traces, _ = episodes
    plain = EpisodeBins(traces[0], SPACES)
    strict = EpisodeBins(traces[0], SPACES, WATCH)
    assert np.array_equal(plain.countable, plain.joint >= 0)
    assert (
        strict.countable <= plain.countable
    ).all() and strict.countable.sum() < plain.countable.sum()


def test_labels_of_the_wrong_length_or_type_and_empty_episodes_are_refused(episodes) -> None:
    """Labels of another episode's length, 0/1 integers (they would index, not mask) and an
    episode without samples each fail with a message naming the value."""
    traces, labels = episodes
    acc = SpaceHistograms(SPACES, 2)
    episode = EpisodeBins(traces[0], SPACES, WATCH)
    shifts = np.zeros(2, dtype=int)
    with pytest.raises(ValueError, match=r"bool of shape \(60,\), got bool of shape \(120,\)"):
        acc.add(episode, labels[1], shifts)
    with pytest.raises(ValueError, match=r"got int64 of shape \(60,\)"):
        acc.add(episode, labels[0].astype(np.int64), shifts)
    empty = random_trace(np.random.default_rng(0), 10)
    empty.features = empty.features[:0]
    with pytest.raises(ValueError, match="at least one sample, got an empty one"):
        EpisodeBins(empty, SPACES, WATCH)
    assert acc.episodes == 0


def test_joints_of_all_spaces_equal_the_mixed_radix_number_per_space(episodes) -> None:
    """The one matrix product of `CandidateSpaces.joints` equals, per space, bins[:, first] +
    n_first * bins[:, second] + ..., with -1 where any of its features is unseen."""
    from learner.discovery.binning import bin_indices, n_bins
    from learner.observe.features import feature_index

    bins = bin_indices(episodes[0][1].features)
    joints = SPACES.joints(bins)
    for s, space in enumerate(SPACES.spaces):
        expected = np.zeros(len(bins), dtype=np.int64)
        for name, stride in zip(
            space,
            itertools.accumulate([1] + [n_bins(n) for n in space[:-1]], lambda a, b: a * b),
            strict=True,
        ):
            expected += stride * bins[:, feature_index(name)]
        expected[(bins[:, [feature_index(n) for n in space]] < 0).any(axis=1)] = -1
        assert np.array_equal(joints[s], expected)
    assert (joints == -1).any() and (joints > 0).any()


def test_only_the_samples_in_which_the_demonstrator_acts_are_counted() -> None:
    """An episode whose demonstrator stands still for its last 40 of 100 samples: those samples
    (beyond the acting mask's dilation of one motion window) add nothing to H1, wherever they
    lie; the counted ones add one visit each to every space."""
    trace = random_trace(np.random.default_rng(5), 100, still=40)
    episode = EpisodeBins(trace, SPACES, WATCH)
    counted = episode.counted
    assert counted[:60].all() and not counted[60 + WATCH.motion.window + 1 :].any()
    acc = SpaceHistograms(SPACES, 2)
    acc.add(episode, np.zeros(100, bool), np.zeros(2, dtype=int))
    for s in range(len(SPACES.spaces)):
        observed = episode.joint[s][counted] >= 0
        assert acc.h1[acc.offsets[s] : acc.offsets[s + 1]].sum() == observed.sum()


def test_settling_flags_a_variable_that_moved_a_resolution_and_then_holds() -> None:
    """One distance walks from 3 m to 1.5 m over 30 samples, then holds (noise-free): it has
    moved by more than its resolution (0.5 m at 1.5 m) since the episode began and settles
    for half a window from the end of the walk; before the walk it neither moved nor settled
    for a state it would hold (it changes within half a window)."""
    length = 60
    features = np.full((length, len(FEATURES)), 1.0)
    col = FEATURES.index("receiver_distance")
    features[:, col] = np.concatenate([np.linspace(3.0, 1.5, 30), np.full(30, 1.5)])
    zeros = np.zeros(length)
    trace = EpisodeTrace(features, np.full_like(features, 0.01), np.full_like(features, 0.03),
                         zeros, np.ones(length, bool), zeros.astype(bool))  # fmt: skip
    moved, settled = settling(trace, WINDOW, 0, zeros.astype(bool))
    assert not moved[:5, col].any() and moved[40:50, col].all()
    half = WINDOW // 2
    assert settled[35 : length - half, col].all() and not settled[5:25, col].any()
    assert not settled[length - half :, col].any()  # too late to see the state held
