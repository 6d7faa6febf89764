"""Tests of the fixed bins (`learner.discovery.binning`): 16 angle sectors with one centred on 0 and
one on +-pi, the doubling distance and speed bins, NaN -> -1, joint indices and bin centres."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from learner.discovery.binning import (
    ANGLE_BINS,
    EDGES,
    CandidateSpaces,
    bin_indices,
    n_bins,
)
from learner.observe.features import FEATURES, KIND

ANGLES = [n for n in FEATURES if KIND[n] == "angle"]
DISTANCES = [n for n in FEATURES if KIND[n] == "distance"]


def bins_of(name: str, values) -> np.ndarray:
    """Bins of `values` of one feature, through the full-matrix interface."""
    values = np.asarray(values, dtype=float)
    features = np.zeros((len(values), len(FEATURES)))
    features[:, FEATURES.index(name)] = values
    return bin_indices(features)[:, FEATURES.index(name)]


def test_bin_counts_per_kind() -> None:
    """16 angle bins, 8 distance bins, 6 speed bins."""
    assert ANGLE_BINS == 16
    assert {n_bins(n) for n in ANGLES} == {16}
    assert {n_bins(n) for n in DISTANCES} == {8}
    assert n_bins("ball_speed") == 6


def test_every_angle_falls_in_one_of_16_equal_sectors() -> None:
    """160,000 angles evenly spaced over (-pi, pi]: bins 0..15, each holding 1/16 of them
    (+-1 sample), each sector 22.5 degrees wide."""
    x = np.linspace(-np.pi, np.pi, 160_001)[1:]  # (-pi, pi]
    b = bins_of("ball_angle", x)
    assert b.min() == 0 and b.max() == 15
    counts = np.bincount(b, minlength=16)
    assert np.all(np.abs(counts - 10_000) <= 1)


def test_bin_8_is_centred_on_zero_and_bin_0_holds_plus_minus_pi() -> None:
    """Bin 8 is [-pi/16, pi/16): |x| < pi/16 is bin 8; +-pi (and 3 degrees either side) is bin 0;
    bin k is centred on (k - 8) pi / 8."""
    eps = 1e-9
    inner = np.array([0.0, pi16 := np.pi / 16 - eps, -pi16, 0.1, -0.1])
    assert bins_of("ball_receiver_angle", inner).tolist() == [8] * 5
    assert bins_of("ball_receiver_angle", [np.pi / 16 + eps, -np.pi / 16 - eps]).tolist() == [9, 7]
    back = [np.pi, -np.pi, np.pi - 0.05, -np.pi + 0.05]
    assert bins_of("goal_angle", back).tolist() == [0, 0, 0, 0]
    for k in range(16):
        centre = (k - 8) * np.pi / 8
        assert bins_of("ball_angle", [centre]).tolist() == [k]
        assert bins_of("ball_angle", [centre + np.pi / 16 - eps]).tolist() == [k]


def test_distance_bins_follow_the_documented_edges() -> None:
    """[<0.1, 0.1-0.2, 0.2-0.4, 0.4-0.8, 0.8-1.6, 1.6-3.2, 3.2-6.4, >=6.4] m: lower edges
    belong to the bin above them; negative distances (contact) are bin 0."""
    assert EDGES["distance"].tolist() == [0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4]
    values = [-0.2, 0.0, 0.0999, 0.1, 0.15, 0.2, 0.39, 0.4, 0.8, 1.6, 3.1, 3.2, 6.39, 6.4, 30.0]
    expected = [0, 0, 0, 1, 1, 2, 2, 3, 4, 5, 5, 6, 6, 7, 7]
    assert bins_of("ball_distance", values).tolist() == expected


def test_speed_bins_follow_the_documented_edges() -> None:
    """Doubling from 0.25 m/s: [<0.25, 0.25-0.5, 0.5-1, 1-2, 2-4, >=4]."""
    values = [0.0, 0.24, 0.25, 0.7, 1.0, 1.99, 2.0, 3.9, 4.0, 12.0]
    assert bins_of("ball_speed", values).tolist() == [0, 0, 1, 2, 3, 3, 4, 4, 5, 5]


def test_nan_is_bin_minus_one_for_every_kind() -> None:
    features = np.full((2, len(FEATURES)), np.nan)
    features[1] = 0.3
    b = bin_indices(features)
    assert b.dtype == np.int16
    assert b[0].tolist() == [-1] * len(FEATURES)
    assert (b[1] >= 0).all()


def test_candidate_spaces_enumerate_every_subset_up_to_three() -> None:
    """10 variables: 10 + 45 + 120 = 175 spaces, no duplicates, sizes 1..3."""
    names = FEATURES[:10]
    spaces = CandidateSpaces(names).spaces
    assert len(spaces) == 175 == len(set(spaces))
    assert {len(s) for s in spaces} == {1, 2, 3}
    assert len(CandidateSpaces(names, max_size=1).spaces) == 10


def test_candidate_spaces_reject_bad_arguments() -> None:
    with pytest.raises(ValueError, match="ball_height"):
        CandidateSpaces(("ball_distance", "ball_height"))
    with pytest.raises(ValueError, match="max_size"):
        CandidateSpaces(("ball_distance",), max_size=4)


spaces = st.lists(st.sampled_from(FEATURES), min_size=1, max_size=3, unique=True).map(tuple)


@settings(max_examples=100, deadline=None)
@given(space=spaces, seed=st.integers(0, 2**32 - 1))
def test_joint_index_round_trips_through_unravel(space, seed) -> None:
    """For random spaces of 1-3 features and random per-feature bins (some -1): the joint index
    lies in [0, prod(bins)) and unravels back to the bins; it is -1 where any bin is -1."""
    rng = np.random.default_rng(seed)
    t = 50
    bins = np.stack([rng.integers(0, n_bins(n), t) for n in FEATURES], axis=1).astype(np.int16)
    bins[rng.random((t, len(FEATURES))) < 0.1] = -1
    joint, size = CandidateSpaces(tuple(FEATURES)).joint(bins, space)
    assert size == math.prod(n_bins(n) for n in space)
    cols = [FEATURES.index(n) for n in space]
    missing = (bins[:, cols] < 0).any(axis=1)
    assert np.array_equal(joint < 0, missing)
    assert ((joint[~missing] >= 0) & (joint[~missing] < size)).all()
    for j, row in zip(joint[~missing], bins[~missing][:, cols], strict=True):
        assert CandidateSpaces.unravel(space, int(j)) == tuple(row.tolist())


def test_unravel_covers_every_joint_bin_once() -> None:
    space = ("ball_distance", "ball_angle")
    cells = {CandidateSpaces.unravel(space, j) for j in range(8 * 16)}
    assert len(cells) == 128
    assert CandidateSpaces.unravel(space, 0) == (0, 0)
    assert CandidateSpaces.unravel(space, 8 * 3 + 5) == (5, 3)  # the first variable varies fastest
