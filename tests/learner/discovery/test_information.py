"""Tests of the mutual information between "remarkable" and "in bin x"
(`learner.discovery.information`) and of its chance correction: agreement with independent formulas,
the Miller bias of independent labels, irrelevant vs relevant variables, the smaller space winning,
surrogates."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from learner.discovery.config import DiscoveryConfig
from learner.discovery.goal_search import GoalRegion
from learner.discovery.information import (
    corrected_information,
    rotate,
    segment_information,
    surrogate_shifts,
)
from learner.discovery.selection import choose
from learner.discovery.space_scores import SpaceScore
from tests.learner.discovery.reference_counts import (
    circular_surrogates,
    histograms,
    mi_by_entropies,
)


def mutual_information(h1, h2) -> float:
    """The information of one table: `segment_information` with a single segment and row."""
    h1 = np.asarray(h1)
    return float(segment_information(h1, np.asarray(h2)[None], np.array([0, h1.size]))[0, 0])


def mi_by_samples(x: np.ndarray, y: np.ndarray) -> float:
    """(1/n) sum over samples of log p(x, y) / (p(x) p(y)), with plug-in probabilities."""
    n = len(x)
    total = 0.0
    for xi, yi in zip(x.tolist(), y.tolist(), strict=True):
        pxy = np.sum((x == xi) & (y == yi)) / n
        px = np.sum(x == xi) / n
        py = np.sum(y == yi) / n
        total += math.log(pxy / (px * py))
    return total / n


tables = st.integers(1, 40).flatmap(
    lambda k: st.tuples(
        st.lists(st.integers(0, 60), min_size=k, max_size=k),
        st.lists(st.floats(0, 1), min_size=k, max_size=k),
    )
)


@settings(max_examples=200, deadline=None)
@given(table=tables)
def test_mutual_information_equals_the_entropy_formula(table) -> None:
    """On random (H1, H2) tables of 1-40 bins, I = H(X) + H(Y) - H(X, Y) to 1e-12 nats."""
    visits, shares = table
    h1 = np.array(visits)
    h2 = np.floor(h1 * np.array(shares)).astype(int)
    expected = mi_by_entropies(h1, h2)
    assert mutual_information(h1, h2) == pytest.approx(expected, abs=1e-12)
    assert mutual_information(h1, h2) >= -1e-15


@settings(max_examples=100, deadline=None)
@given(
    segments=st.lists(tables, min_size=1, max_size=6),
    rows=st.integers(1, 4),
    seed=st.integers(0, 2**16),
)
def test_every_segment_and_labelling_equals_the_entropy_formula(segments, rows, seed) -> None:
    """`segment_information` over 1-6 segments of 1-40 bins (one per candidate space) and 1-4
    labellings: each (labelling, segment) equals the entropy formula of that segment's table
    alone to 1e-12 nats (bins of other segments and unoccupied bins change nothing)."""
    rng = np.random.default_rng(seed)
    h1 = np.concatenate([np.array(visits) for visits, _ in segments])
    h2 = np.stack([np.floor(h1 * rng.random(h1.size)).astype(int) for _ in range(rows)])
    offsets = np.concatenate([[0], np.cumsum([len(visits) for visits, _ in segments])])
    got = segment_information(h1, h2, offsets)
    assert got.shape == (rows, len(segments))
    for r in range(rows):
        for s, (a, b) in enumerate(itertools.pairwise(offsets)):
            expected = mi_by_entropies(h1[a:b], h2[r, a:b])
            assert got[r, s] == pytest.approx(expected, abs=1e-12)


def test_mutual_information_equals_a_direct_sum_over_samples() -> None:
    """Five random data sets of 300 samples in 12 bins: histograms + I agree with the per-sample
    sum to 1e-12, and the values are not trivially 0 (> 0.001 nats)."""
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = rng.integers(0, 12, 300)
        y = rng.random(300) < np.where(x < 3, 0.5, 0.1)  # labels depend on the bin
        h1, h2 = histograms(x, y, 12)
        got = mutual_information(h1, h2)
        assert got == pytest.approx(mi_by_samples(x, y), abs=1e-12)
        assert got > 1e-3


def test_degenerate_tables_have_zero_information() -> None:
    """No visits, no label, every sample labelled, or a single occupied bin: exactly 0."""
    assert mutual_information(np.zeros(5), np.zeros(5)) == 0.0
    assert mutual_information(np.array([3, 4]), np.array([0, 0])) == 0.0
    assert mutual_information(np.array([3, 4]), np.array([3, 4])) == 0.0
    assert mutual_information(np.array([0, 7, 0]), np.array([0, 2, 0])) == pytest.approx(0.0)
    # labels that are exactly the bin: I = H(Y) = ln 2 for two equally visited bins
    assert mutual_information(np.array([5, 5]), np.array([5, 0])) == pytest.approx(math.log(2))


def corrected_for_one_space(joint, labels, size, surrogates, spread):
    """`corrected_information` of one space from its joint bins, labels and surrogate labels."""
    h1, h2 = histograms(joint, labels, size)
    chance = np.stack([histograms(joint, s, size)[1] for s in surrogates])
    corrected, raw, baseline = corrected_information(h1, h2, chance, np.array([0, size]), spread)
    return float(corrected[0]), float(raw[0]), float(baseline[0])


def test_independent_labels_score_the_miller_bias_and_correct_to_zero() -> None:
    """300 draws of 4000 samples in 32 uniform bins with labels independent of them (rate 0.1):
    the plug-in I averages the Miller bias (K - 1) / 2n = 0.003875 nats (within 10 %); minus
    the surrogates' mean, it averages 0 (within 3e-4, a twelfth of the bias)."""
    rng = np.random.default_rng(0)
    k, n = 32, 4000
    raws, corrected = [], []
    for _ in range(300):
        x = rng.integers(0, k, n)
        y = rng.random(n) < 0.1
        surrogates = circular_surrogates(y, np.array([0, n]), 10, rng)
        c, raw, _ = corrected_for_one_space(x, y, k, surrogates, spread=0.0)
        raws.append(raw)
        corrected.append(c)
    miller = (k - 1) / (2 * n)
    assert np.mean(raws) == pytest.approx(miller, rel=0.10)
    assert abs(np.mean(corrected)) < 3e-4


# --- relevant and irrelevant variables ------------------------------------------------------


def synthetic_episodes(seed: int = 0, episodes: int = 40, length: int = 120):
    """Per episode: a *relevant* variable (8 bins) that falls from bin 7 to bin 0, where the
    first 5 samples after arrival are remarkable, stays 10-24 samples and leaves to a random
    bin; an *irrelevant* one, a random walk over 64 bins. Returns joints, labels, starts."""
    rng = np.random.default_rng(seed)
    n = episodes * length
    labels = np.zeros(n, dtype=bool)
    relevant = np.zeros(n, dtype=np.int64)
    irrelevant = np.zeros(n, dtype=np.int64)
    for e in range(episodes):
        a = e * length
        arrive = int(rng.integers(40, 90))
        leave = arrive + int(rng.integers(10, 25))
        relevant[a : a + arrive] = np.linspace(7.99, 0, arrive).astype(int)
        relevant[a + leave : a + length] = rng.integers(1, 8)
        labels[a + arrive : a + arrive + 5] = True
        walk = np.cumsum(rng.integers(-1, 2, length)) + rng.integers(0, 64)
        irrelevant[a : a + length] = np.clip(walk, 0, 63)
    starts = np.arange(episodes + 1) * length
    return relevant, irrelevant, labels, starts


@pytest.fixture(scope="module")
def scored():
    relevant, irrelevant, labels, starts = synthetic_episodes()
    surrogates = circular_surrogates(labels, starts, 20, np.random.default_rng(1))
    spaces = {
        ("relevant",): (relevant, 8),
        ("irrelevant",): (irrelevant, 64),
        ("relevant", "irrelevant"): (relevant + 8 * irrelevant, 512),
    }
    return {
        space: corrected_for_one_space(joint, labels, size, surrogates, spread=2.0)
        for space, (joint, size) in spaces.items()
    }


def test_irrelevant_variable_with_many_bins_is_corrected_below_zero(scored) -> None:
    """A 64-bin random walk: raw I 0.011 nats (> 0.005, the discovery threshold), corrected
    <= 0 (measured -0.0057)."""
    corrected, raw, chance = scored[("irrelevant",)]
    assert raw > 0.005
    assert corrected <= 0.0
    assert chance > raw


def test_relevant_variable_keeps_a_clearly_positive_score(scored) -> None:
    """The variable whose arrival bin carries the labels: corrected 0.061 nats (> 0.04)."""
    corrected, raw, chance = scored[("relevant",)]
    assert corrected > 0.04
    assert raw - chance == pytest.approx(corrected)


def test_adding_an_irrelevant_variable_does_not_win(scored) -> None:
    """relevant + irrelevant (512 bins) gains raw information (0.076 vs 0.069 nats) but far more
    chance information, so its corrected score (0.008) stays below the relevant one's (0.061);
    discovery's `choose` picks the one-variable space."""
    alone, both = scored[("relevant",)], scored[("relevant", "irrelevant")]
    assert both[1] > alone[1]  # raw: more bins always explain "more"
    assert both[0] < alone[0]
    scores = [
        SpaceScore(space, c, raw, chance, goal=_everywhere(space))
        for space, (c, raw, chance) in scored.items()
    ]
    config = DiscoveryConfig(min_information=0.005, smaller_within=0.1)
    assert choose(scores, config).space == ("relevant",)


def test_choose_prefers_the_smaller_space_within_the_margin() -> None:
    """Best 0.100 with three variables, 0.091 with one: within 10 % the one-variable space
    wins; at 0.089 (beyond 10 %) the best one does."""
    config = DiscoveryConfig(min_information=0.005, smaller_within=0.1)

    def s(space, corrected):
        return SpaceScore(space, corrected, corrected, 0.0, goal=_everywhere(space))

    big = s(("ball_distance", "ball_angle", "goal_angle"), 0.100)
    assert choose([big, s(("ball_distance",), 0.091)], config).space == ("ball_distance",)
    assert choose([big, s(("ball_distance",), 0.089)], config) is big
    assert choose([s(("ball_distance",), 0.004)], config) is None  # below min_information


# --- surrogates ------------------------------------------------------------------------------


def circular_runs(x: np.ndarray) -> list[int]:
    """Sorted lengths of the True runs of x read as a circle."""
    if x.all():
        return [len(x)]
    shift = int(np.flatnonzero(~x)[0])  # start the circle at a False sample
    runs, n = [], 0
    for v in np.roll(x, -shift).tolist():
        if v:
            n += 1
        elif n:
            runs.append(n)
            n = 0
    if n:
        runs.append(n)
    return sorted(runs)


def test_each_surrogate_is_a_rotation_of_its_episode() -> None:
    """Episodes of 7, 30 and 12 samples, 50 surrogates each (`surrogate_shifts` + `rotate`):
    every surrogate is `np.roll` of the episode by its shift (same label count, same circular
    run lengths), and the offsets vary between surrogates."""
    rng = np.random.default_rng(5)
    for length in (7, 30, 12):
        labels = rng.random(length) < 0.3
        labels[2:6] = True  # one long run
        shifts = surrogate_shifts(length, 50, rng)
        out = rotate(labels, shifts)
        assert out.shape == (50, length) and out.dtype == bool
        for row, shift in zip(out, shifts, strict=True):
            assert np.array_equal(row, np.roll(labels, shift))
            assert circular_runs(row) == circular_runs(labels)
        assert len(set(shifts.tolist())) > min(length, 10) // 2


def test_surrogates_are_reproducible_from_the_generator_and_skip_empty_episodes() -> None:
    """The same generator gives the same shifts; an empty episode draws none (so it does not
    change the later episodes' shifts)."""
    a = [surrogate_shifts(n, 5, np.random.default_rng(3)) for n in (25, 15)]
    b = [surrogate_shifts(n, 5, np.random.default_rng(3)) for n in (25, 15)]
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    rng, skipped = np.random.default_rng(3), np.random.default_rng(3)
    surrogate_shifts(0, 5, skipped)
    assert np.array_equal(surrogate_shifts(25, 5, rng), surrogate_shifts(25, 5, skipped))


# --- errors ----------------------------------------------------------------------------------


def test_h2_above_h1_or_negative_raises() -> None:
    with pytest.raises(ValueError, match="H2"):
        mutual_information(np.array([3, 1]), np.array([2, 2]))
    with pytest.raises(ValueError, match="H2"):
        mutual_information(np.array([3, 1]), np.array([-1, 0]))
    with pytest.raises(ValueError, match="H2"):  # a labelled visit in a bin never visited
        mutual_information(np.array([3, 0]), np.array([1, 1]))
    with pytest.raises(ValueError, match=r"shape \(rows, 2\)"):
        segment_information(np.array([3, 1]), np.array([1, 0]), np.array([0, 2]))


def test_histograms_of_different_sizes_or_bad_segments_raise() -> None:
    with pytest.raises(ValueError, match=r"H2 must have shape \(rows, 4\), got \(1, 5\)"):
        mutual_information(np.ones(4), np.zeros(5))
    with pytest.raises(ValueError, match="H2 must have shape"):
        mutual_information(np.ones((2, 3)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"offsets must rise from 0 to 4, got \[0, 3\]"):
        segment_information(np.ones(4), np.zeros((1, 4)), np.array([0, 3]))


def _everywhere(space: tuple[str, ...]) -> GoalRegion:
    """A goal every demonstration reached (recurrence 1), for tests of the choice alone."""
    return GoalRegion(space, (0.0,) * len(space), (1.0,) * len(space), 1.0, 1)
