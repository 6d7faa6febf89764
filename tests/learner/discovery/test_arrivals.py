"""Tests of where a label counts for a candidate space (`learner.discovery.arrivals`): the entry
and settle tests of an arrival, the samples counted while the demonstrator acts, the surrogate
labels rotated over them, and bad labels."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from learner.discovery.arrivals import EpisodeBins, WatchedSamples, entered, settling
from learner.discovery.binning import CandidateSpaces
from learner.discovery.selection import surrogate_labels
from learner.observe.attention import AttentionConfig
from learner.observe.features import ANGULAR, FEATURES
from learner.observe.watcher import EpisodeTrace, WatchConfig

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


def test_surrogates_rotate_each_episode_over_its_counted_samples_only() -> None:
    """An episode whose demonstrator stands still for its last 40 of 100 samples: its
    surrogate labels keep the number of labels and their runs (a roll of the counted samples,
    as `np.roll` of them), and none falls on an uncounted sample."""
    trace = random_trace(np.random.default_rng(5), 100, still=40)
    episode = EpisodeBins(trace, SPACES, WATCH)
    counted = episode.counted
    labels = np.zeros(100, bool)
    labels[[3, 4, 5, 30, 50]] = True
    shifts = np.array([0, 7, 31])
    got = surrogate_labels(episode, labels, shifts)
    assert got.shape == (3, 100) and not got[:, ~counted].any()
    for row, shift in zip(got, shifts, strict=True):
        assert np.array_equal(row[counted], np.roll(labels[counted], shift))
        assert row.sum() == labels.sum()


def test_a_bin_counts_as_entered_only_when_the_demonstrator_arrives_and_stays() -> None:
    """Window 4 (half window 2): the arrival in bin 1 counts at the samples that differ from 4
    samples earlier and are still the bin 2 samples later; passing through bin 2 does not, nor
    an unobserved sample, nor bin 3 at 14 (2 samples later is unobserved); an entry one sample
    before the episode ends counts (it stays to the end), the last sample never does; a
    (rows, T) array is the same row by row."""
    joint = np.array([0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 2, 3, 3, 3, 3, -1, 3, 3])
    got = entered(joint, 4)
    assert np.flatnonzero(got).tolist() == [5, 6, 7, 8, 12, 13, 15]
    assert not got[11]  # bin 2, left one sample later
    stacked = entered(np.stack([joint, joint[::-1]]), 4)
    assert np.array_equal(stacked[0], got)
    assert np.array_equal(stacked[1], entered(joint[::-1], 4))
    assert not entered(joint[:5], 4).any()  # nothing after the window to tell
    assert np.flatnonzero(entered(np.array([0] * 8 + [1, 1]), 4)).tolist() == [8]


def test_without_achievement_a_label_counts_wherever_the_space_is_observed(episodes) -> None:
    """Without a `WatchConfig` a label counts at every observed sample; with one, only at
    arrivals, and `either` counts the union of the `entry` and the `settle` arrivals."""
    traces, labels = episodes
    plain = EpisodeBins(traces[0], SPACES)
    assert np.array_equal(plain.countable, plain.joint >= 0)
    assert np.array_equal(plain.observed, plain.joint >= 0)
    arrivals = {
        test: EpisodeBins(traces[0], SPACES, WATCH, labels[0], test).countable
        for test in ("entry", "settle", "either")
    }
    assert np.array_equal(arrivals["either"], arrivals["entry"] | arrivals["settle"])
    assert (arrivals["either"] <= plain.countable).all()
    assert 0 < arrivals["either"].sum() < plain.countable.sum()
    assert (arrivals["entry"] != arrivals["settle"]).any()


def test_labels_of_the_wrong_length_or_type_and_empty_episodes_are_refused(episodes) -> None:
    """Labels of another episode's length, 0/1 integers (they would index, not mask) and an
    episode without samples each fail with a message naming the value."""
    traces, labels = episodes
    episode = EpisodeBins(traces[0], SPACES, WATCH)
    shifts = np.zeros(2, dtype=int)
    with pytest.raises(ValueError, match=r"bool of shape \(60,\), got bool of shape \(120,\)"):
        surrogate_labels(episode, labels[1], shifts)
    with pytest.raises(ValueError, match=r"got int64 of shape \(60,\)"):
        surrogate_labels(episode, labels[0].astype(np.int64), shifts)
    empty = random_trace(np.random.default_rng(0), 10)
    empty.features = empty.features[:0]
    with pytest.raises(ValueError, match="at least one sample, got an empty one"):
        EpisodeBins(empty, SPACES, WATCH)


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


def test_only_the_samples_in_which_the_demonstrator_acts_are_counted(episodes) -> None:
    """An episode whose demonstrator stands still for its last 40 of 100 samples: those samples
    (beyond the acting mask's dilation of one motion window) are not counted; the watched
    samples concatenate every episode's masks in order."""
    trace = random_trace(np.random.default_rng(5), 100, still=40)
    episode = EpisodeBins(trace, SPACES, WATCH)
    counted = episode.counted
    assert counted[:60].all() and not counted[60 + WATCH.motion.window + 1 :].any()
    other = EpisodeBins(episodes[0][0], SPACES, WATCH)
    data = WatchedSamples([episode, other], SPACES)
    assert np.array_equal(data.counted, np.concatenate([counted, other.counted]))
    assert np.array_equal(data.countable, np.concatenate([episode.countable, other.countable], 1))
    assert data.episode.tolist() == [0] * 100 + [1] * len(other)
    space = SPACES.spaces[5]
    assert np.array_equal(data.reached(space), data.countable[5])


def test_settling_flags_a_variable_that_moved_a_resolution_and_then_holds() -> None:
    """One distance walks from 3 m to 1.5 m over 30 samples, then holds (noise-free): it has
    moved by more than its resolution (0.5 m at 1.5 m) since the episode began and settles
    for half a window from the end of the walk, and up to the episode's end (a demonstration
    may end as its goal is reached) but for its last sample, which has nothing after it; before
    the walk it neither moved nor settled for a state it would hold (it changes within half a
    window)."""
    length = 60
    features = np.full((length, len(FEATURES)), 1.0)
    col = FEATURES.index("receiver_distance")
    features[:, col] = np.concatenate([np.linspace(3.0, 1.5, 30), np.full(30, 1.5)])
    zeros = np.zeros(length)
    trace = EpisodeTrace(features, np.full_like(features, 0.01), np.full_like(features, 0.03),
                         zeros, np.ones(length, bool), zeros.astype(bool))  # fmt: skip
    moved, settled = settling(trace, WATCH, zeros.astype(bool))
    assert not moved[:5, col].any() and moved[40:50, col].all()
    assert settled[35 : length - 1, col].all() and not settled[5:25, col].any()
    assert not settled[length - 1, col]


def test_the_ball_alone_arrives_only_where_the_demonstrator_has_it() -> None:
    """A teammate's pass (noise-free): the ball's distance to the teammate grows from 0.5 m to
    4 m over 30 samples and holds while the demonstrator stands 2 m from the ball; then the
    demonstrator walks onto the ball and dribbles it 2 m back. The ball's distance to the
    teammate settles after the roll, but it has not moved by the demonstrator's doing (not even
    once the ball is at the demonstrator's kicker) and its space takes no arrival while the ball
    is out of reach; the dribble moves it and arrives; the walk onto the ball arrives in the
    demonstrator's own distance to it."""
    length = 90
    features = np.full((length, len(FEATURES)), 1.0)
    roll = FEATURES.index("ball_receiver_distance")
    features[:, roll] = np.concatenate([np.linspace(0.5, 4.0, 30), np.full(40, 4.0),
                                        np.linspace(4.0, 2.0, 10), np.full(10, 2.0)])  # fmt: skip
    features[:, FEATURES.index("ball_distance")] = np.concatenate(
        [np.full(60, 2.0), np.linspace(2.0, 0.05, 10), np.full(20, 0.05)]
    )
    zeros = np.zeros(length)
    trace = EpisodeTrace(features, np.full_like(features, 0.01), np.full_like(features, 0.03),
                         zeros, np.ones(length, bool), zeros.astype(bool))  # fmt: skip
    spaces = CandidateSpaces(("ball_distance", "ball_receiver_distance"), 2)
    episode = EpisodeBins(trace, spaces, WATCH, np.zeros(length, bool), "settle")
    moved, settled = settling(trace, WATCH, np.zeros(length, bool))
    assert settled[35:60, roll].all() and not moved[:70, roll].any()
    assert np.array_equal(episode.moved, moved)
    ball_alone = episode.countable[spaces.index(("ball_receiver_distance",))]
    assert not ball_alone[:70].any() and ball_alone[80:].any()
    assert episode.countable[spaces.index(("ball_distance",))][68:80].any()
