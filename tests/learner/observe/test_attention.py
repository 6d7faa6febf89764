"""Tests of the degree of attention (paper eqs. 1-5): batch, online and a direct fit agree, and the
measure behaves at kinks, occlusion gaps, +-pi crossings and scale changes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from learner.observe.attention import (
    AttentionConfig,
    OnlineAttention,
    degree_of_attention,
    reliability,
    window_sigma2,
)
from learner.observe.noise_scale import normalisation_scale, robust_noise_std

N = 10


def wrap(a: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * a))


def run_online(
    x: np.ndarray,
    config: AttentionConfig,
    scale: np.ndarray,
    angular: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Feed x row by row; scale may be (M,) or (T, M) (then set before each sample)."""
    scale = np.asarray(scale, dtype=float)
    online = OnlineAttention(x.shape[1], config, scale if scale.ndim == 1 else scale[0], angular)
    a, s2, r = [], [], []
    for t, row in enumerate(x):
        if scale.ndim == 2:
            online.set_scale(scale[t])
        a.append(online.update(row))
        s2.append(online.sigma2_raw.copy())
        r.append(online.R)
    return np.array(a), np.array(s2), np.array(r)


def lstsq_sigma2(x: np.ndarray, config: AttentionConfig) -> np.ndarray:
    """sigma^2 of eq. 4 by an explicit least-squares fit of every window (NaN if incomplete)."""
    n = config.window
    t = (np.arange(n) - (n - 1)) * config.time_step
    design = np.column_stack([t, np.ones(n)])
    xtx_inv = np.linalg.inv(design.T @ design)
    out = np.full(x.shape, np.nan)
    for end in range(n - 1, x.shape[0]):
        for m in range(x.shape[1]):
            w = x[end - n + 1 : end + 1, m]
            if np.isnan(w).any():
                continue
            # an offset changes neither residuals nor covariance; removing w[0] keeps lstsq's
            # round-off relative to the window's spread instead of to a large offset
            w = w - w[0]
            coef, *_ = np.linalg.lstsq(design, w, rcond=None)
            sigma0_2 = np.sum((w - design @ coef) ** 2) / (n - 2)
            cov = sigma0_2 * xtx_inv
            out[end, m] = np.hypot(cov[0, 0], cov[1, 1])
    return out


def random_stream(seed: int, n_steps: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Five variables: two random walks, a steep low-noise ramp with an offset, two wrapped
    angles turning at different speeds; NaN gaps of lengths 1, 3, 12 and a few scattered NaN."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_steps)
    x = np.empty((n_steps, 5))
    x[:, 0] = np.cumsum(rng.normal(0, 0.3, n_steps)) + rng.normal(0, 0.1, n_steps)
    x[:, 1] = 50.0 + np.cumsum(rng.normal(0, 0.1, n_steps))
    x[:, 2] = 1000.0 + 0.5 * t + rng.normal(0, 0.01, n_steps)
    x[:, 3] = wrap(0.2 * t + rng.normal(0, 0.05, n_steps))
    x[:, 4] = wrap(-0.6 * t + np.cumsum(rng.normal(0, 0.05, n_steps)))
    x[100, 0] = np.nan
    x[50:62, 1] = np.nan
    x[200:203, 3] = np.nan
    x[rng.integers(0, n_steps, 8), 4] = np.nan
    angular = np.array([False, False, False, True, True])
    return x, angular


# --- agreement: batch, online, direct fit -------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1])
def test_online_equals_batch_with_gaps_and_angles(seed: int) -> None:
    x, angular = random_stream(seed)
    config = AttentionConfig()
    scale = np.array([0.3, 0.3, 0.03, 0.15, 0.15])
    trace = degree_of_attention(x, config, scale, angular)
    a, s2, r = run_online(x, config, scale, angular)
    assert np.array_equal(np.isnan(s2), np.isnan(trace.sigma2_raw))
    np.testing.assert_allclose(s2, trace.sigma2_raw, rtol=1e-10, atol=0)
    np.testing.assert_allclose(r, trace.R, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a, trace.A, rtol=0, atol=1e-12)
    assert trace.A.max() > 0.3  # the comparison is not between two near-zero traces


def test_online_equals_batch_with_time_varying_scale() -> None:
    x, angular = random_stream(2)
    config = AttentionConfig(window=7, time_step=0.05)
    rng = np.random.default_rng(3)
    scale = np.array([0.3, 0.3, 0.03, 0.15, 0.15]) * rng.uniform(0.5, 2.0, size=(x.shape[0], 1))
    trace = degree_of_attention(x, config, scale, angular)
    a, _, _ = run_online(x, config, scale, angular)
    np.testing.assert_allclose(a, trace.A, rtol=0, atol=1e-12)


@pytest.mark.parametrize(("window", "time_step"), [(3, 1.0), (10, 1.0), (10, 0.05), (25, 0.2)])
def test_batch_and_online_match_direct_least_squares(window: int, time_step: float) -> None:
    x, angular = random_stream(4, n_steps=150)
    config = AttentionConfig(window=window, time_step=time_step)
    unwrapped = x.copy()
    unwrapped[:, angular] = np.nan  # the direct fit gets angles unwrapped per run by np.unwrap
    for m in np.flatnonzero(angular):
        col = x[:, m]
        valid = ~np.isnan(col)
        edges = np.flatnonzero(np.diff(np.r_[0, valid.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            unwrapped[start:stop, m] = np.unwrap(col[start:stop])
    expected = lstsq_sigma2(unwrapped, config)
    batch = window_sigma2(x, config, angular)
    _, online, _ = run_online(x, config, np.ones(x.shape[1]), angular)
    assert np.isfinite(expected).sum() > 0.8 * expected.size - 5 * window * 5
    for got in (batch, online):
        assert np.array_equal(np.isnan(got), np.isnan(expected))
    np.testing.assert_allclose(batch, expected, rtol=1e-9, atol=0)
    # running sums have absolute round-off (~1e-16 of the window sums), so a window that happens
    # to be almost exactly collinear (N = 3: sigma^2 1e-6 of the variable's median) is compared
    # relative to the variable's typical sigma^2 rather than its own
    typical = np.maximum(np.abs(expected), np.nanmedian(expected, axis=0))
    assert np.nanmax(np.abs(online - expected) / typical) < 1e-9


def test_warm_up_and_short_input() -> None:
    config = AttentionConfig(window=5)
    x = np.arange(12.0)[:, None] ** 3  # a quadratic would give the same residual every window
    trace = degree_of_attention(x, config, np.full(1, 1e3))
    assert np.isnan(trace.sigma2_raw[:4]).all() and np.isfinite(trace.sigma2_raw[4:]).all()
    assert (trace.A[:5] == 0).all() and (trace.A[5:] > 0).all()
    short = degree_of_attention(x[:4], config, np.ones(1))
    assert np.isnan(short.sigma2_raw).all() and (short.A == 0).all()


def test_reliability_clips_and_keeps_nan() -> None:
    s2 = np.array([[0.0, 0.25, 4.0, np.nan]])
    np.testing.assert_array_equal(
        reliability(s2, np.array([1.0, 1.0, 1.0, 1.0])), [[1, 0.75, 0, np.nan]]
    )
    # a (T, M) scale, and a NaN scale marks a variable that cannot be normalised
    np.testing.assert_array_equal(
        reliability(s2, np.array([[1.0, 2.0, 4.0, 1.0]])), [[1, 15 / 16, 0.75, np.nan]]
    )
    np.testing.assert_array_equal(
        reliability(s2[0], np.array([1.0, np.nan, 1.0, 1.0])), [1, np.nan, 0, np.nan]
    )


# --- behaviour ------------------------------------------------------------------------------------


def test_kink_gets_the_attention_peak() -> None:
    """Slope change of 0.5 per sample (10 noise std) at sample 150 in variable 0; variable 1 is a
    plain noisy line. Seed 7 gives: peak 0.66 at sample 158, max 0.081 away from the kink."""
    rng = np.random.default_rng(7)
    t = np.arange(300)
    k0 = 150
    x = np.column_stack([np.where(t <= k0, 1.0, 1.0 + 0.5 * (t - k0)), 2.0 - 0.03 * t])
    x += rng.normal(0, 0.05, x.shape)
    config = AttentionConfig()
    a = degree_of_attention(x, config, normalisation_scale(robust_noise_std(x))).A
    peak = int(a.argmax())
    far = np.r_[a[:k0], a[k0 + 2 * N + 1 :]]
    assert k0 < peak <= k0 + N
    assert a[peak] > 0.5
    assert far.max() < 0.15 * a[peak]


def test_occlusion_gap_creates_no_attention() -> None:
    """A 15-sample NaN gap (samples 140-154) in a noisy line: max A is 0.0706 with and without
    the gap; over samples 140-164 it is 0.0377 with the gap, 0.0587 without. Every A with the gap
    is either 0 (a window touches the gap) or exactly the no-gap value."""
    rng = np.random.default_rng(1)
    t = np.arange(300)
    x = np.column_stack([0.5 + 0.02 * t, 3.0 - 0.01 * t]) + rng.normal(0, 0.05, (300, 2))
    config = AttentionConfig()
    scale = normalisation_scale(robust_noise_std(x))
    baseline = degree_of_attention(x, config, scale).A
    gapped = x.copy()
    gapped[140:155, 0] = np.nan
    for a in (degree_of_attention(gapped, config, scale).A, run_online(gapped, config, scale)[0]):
        assert a.max() <= baseline.max()
        assert a[140:165].max() <= baseline.max()
        np.testing.assert_allclose(a[:140], baseline[:140], rtol=0, atol=1e-12)
        np.testing.assert_allclose(a[165:], baseline[165:], rtol=0, atol=1e-12)
    # during the gap only the observed variable contributes
    batch = degree_of_attention(gapped, config, scale)
    assert np.isnan(batch.R[140:164, 0]).all() and np.isfinite(batch.R[140:164, 1]).all()


def test_wrapped_angle_crossing_pi() -> None:
    """Constant angular velocity 0.1 rad/sample crossing +-pi 5 times: max A is 0.054 with the
    angular mask and 0.99 without it (every crossing drops R to 0 for a whole window)."""
    rng = np.random.default_rng(1)
    t = np.arange(300)
    raw = wrap(np.pi - 2 + 0.1 * t + rng.normal(0, 0.02, 300))[:, None]
    assert (np.abs(np.diff(raw[:, 0])) > np.pi).sum() == 5
    angular = np.array([True])
    config = AttentionConfig()
    scale = normalisation_scale(robust_noise_std(raw, angular))
    with_mask = degree_of_attention(raw, config, scale, angular).A
    without = degree_of_attention(raw, config, scale).A
    assert with_mask.max() < 0.1
    assert without.max() > 0.9
    np.testing.assert_allclose(run_online(raw, config, scale, angular)[0], with_mask, atol=1e-12)


def test_batch_unwrap_equals_np_unwrap_per_run() -> None:
    x, angular = random_stream(5)
    config = AttentionConfig()
    # sigma^2 is invariant to the 2 pi n offsets only if they are constant on each window, so
    # compare the fits of the two unwrappings rather than the offsets
    reference = x.copy()
    for m in np.flatnonzero(angular):
        col = x[:, m]
        valid = ~np.isnan(col)
        edges = np.flatnonzero(np.diff(np.r_[0, valid.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            reference[start:stop, m] = np.unwrap(col[start:stop])
    np.testing.assert_allclose(
        window_sigma2(x, config, angular), window_sigma2(reference, config), rtol=1e-9
    )


def test_scale_change_mid_stream_creates_no_spike() -> None:
    """Doubling the scale of all 3 variables at sample 150 divides sigma^2 / scale^2 by 4.
    Comparing both windows at the new scale gives A = 0.0037 there (stream median 0.0073, max
    0.060); comparing the new R with the old one, as a naive implementation would, gives 0.138."""
    rng = np.random.default_rng(2)
    t = np.arange(300)
    x = np.column_stack([0.02 * t, 1 - 0.05 * t, 0.01 * t]) + rng.normal(0, 0.05, (300, 3))
    config = AttentionConfig(change="absolute")
    scale = np.tile(normalisation_scale(robust_noise_std(x)), (300, 1))
    scale[150:] *= 2
    trace = degree_of_attention(x, config, scale)
    np.testing.assert_allclose(run_online(x, config, scale)[0], trace.A, atol=1e-12)
    rest = np.r_[trace.A[N:150], trace.A[151:]]
    naive = np.abs(trace.R[150] - trace.R[149]).sum()  # R[149] is at the old scale
    assert trace.A[150] < np.median(rest)
    assert naive > 2 * rest.max()


def test_reset_starts_a_new_episode_and_keeps_scale() -> None:
    x, angular = random_stream(6, n_steps=120)
    config = AttentionConfig()
    scale = np.full(5, 0.2)
    online = OnlineAttention(5, config, scale, angular)
    for row in x[:70]:
        online.update(row)
    online.set_scale(scale * 2)
    online.reset()
    np.testing.assert_array_equal(online.scale, scale * 2)
    assert np.isnan(online.sigma2_raw).all()
    a = [online.update(row) for row in x[70:]]
    expected = degree_of_attention(x[70:], config, scale * 2, angular).A
    np.testing.assert_allclose(a, expected, atol=1e-12)


# --- validation -----------------------------------------------------------------------------------


@pytest.mark.parametrize("window", [2, 0, -4])
def test_bad_window_raises(window: int) -> None:
    with pytest.raises(ValueError, match=f"window must be >= 3.*{window}"):
        AttentionConfig(window=window)


def test_non_int_window_raises() -> None:
    with pytest.raises(TypeError, match=r"2\.5"):
        AttentionConfig(window=2.5)  # type: ignore[arg-type]


@pytest.mark.parametrize("time_step", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_time_step_raises(time_step: float) -> None:
    with pytest.raises(ValueError, match=f"time_step .*{time_step}"):
        AttentionConfig(time_step=time_step)


def test_bad_shapes_and_values_raise() -> None:
    config = AttentionConfig()
    online = OnlineAttention(3, config, np.ones(3))
    with pytest.raises(ValueError, match=r"\(4,\)"):
        online.update(np.zeros(4))
    with pytest.raises(ValueError, match=r"\(3, 1\)"):
        online.update(np.zeros((3, 1)))
    with pytest.raises(ValueError, match="inf"):
        online.update(np.array([0.0, np.inf, 0.0]))
    with pytest.raises(ValueError, match=r"\(2,\)"):
        OnlineAttention(3, config, np.ones(2))
    with pytest.raises(ValueError, match="scale must be finite and > 0"):
        online.set_scale(np.array([1.0, 0.0, 1.0]))
    with pytest.raises(ValueError, match=r"\(3,\)"):
        OnlineAttention(3, config, np.ones(3), angular=np.array([True, False]))
    with pytest.raises(TypeError, match="bool"):
        OnlineAttention(3, config, np.ones(3), angular=np.array([1, 0, 0]))
    with pytest.raises(ValueError, match=r"\(30,\)"):
        window_sigma2(np.zeros(30), config)
    with pytest.raises(ValueError, match=r"\(30, 3\)"):
        degree_of_attention(np.zeros((30, 2)), config, np.ones((30, 3)))


# --- properties -----------------------------------------------------------------------------------

windows = st.integers(3, 12)
finite = st.floats(-10, 10, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    window=windows,
    time_step=st.sampled_from([1.0, 0.05, 0.3]),
    seed=st.integers(0, 2**32 - 1),
    offset=st.floats(-1e3, 1e3),
    trend=finite,
)
def test_sigma0_invariant_to_offset_and_trend(
    window: int, time_step: float, seed: int, offset: float, trend: float
) -> None:
    """A line is what the model explains: adding one changes sigma^2 (and so sigma_0^2) by
    < 1e-9, in the batch and the online fit."""
    rng = np.random.default_rng(seed)
    x = rng.normal(0, 1, (3 * window, 2))
    shifted = x + offset + trend * np.arange(3 * window)[:, None]
    config = AttentionConfig(window=window, time_step=time_step)
    base = window_sigma2(x, config)
    gain = config.sigma2_gain
    for got in (window_sigma2(shifted, config), run_online(shifted, config, np.ones(2))[1]):
        np.testing.assert_allclose(got[window - 1 :] / gain, base[window - 1 :] / gain, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(window=windows, seed=st.integers(0, 2**32 - 1), c=st.floats(1e-3, 1e3))
def test_reliability_invariant_to_units(window: int, seed: int, c: float) -> None:
    """Scaling x by c and the scale by c leaves R (and so A) unchanged."""
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.normal(0, 1, (4 * window, 3)), axis=0)
    config = AttentionConfig(window=window)
    scale = rng.uniform(0.5, 5, 3)
    a = degree_of_attention(x, config, scale)
    b = degree_of_attention(c * x, config, c * scale)
    np.testing.assert_allclose(b.R, a.R, atol=1e-12)
    np.testing.assert_allclose(b.A, a.A, atol=1e-12)


def test_drop_counts_one_response_per_break_absolute_counts_two() -> None:
    """A slope change at sample 150 (slope 0 -> 0.05 per sample, noise std 0.05: a clear kink):
    eq. 5 as printed (|dR|) responds when the window enters the kink *and* again when it leaves it
    about N samples later; counting only drops of R keeps the first response alone."""
    rng = np.random.default_rng(5)
    t = np.arange(300)
    x = (np.where(t < 150, 0.0, 0.05 * (t - 150)) + rng.normal(0, 0.05, 300))[:, None]
    scale = normalisation_scale(robust_noise_std(x))
    drop = degree_of_attention(x, AttentionConfig(change="drop"), scale).A
    both = degree_of_attention(x, AttentionConfig(change="absolute"), scale).A
    entering, leaving = slice(150, 150 + N // 2 + 1), slice(150 + N // 2 + 1, 150 + N + 3)
    assert both[leaving].max() > 0.5 * both[entering].max()  # the recovery peak
    assert drop[leaving].max() < 0.1 * drop[entering].max()
    assert np.allclose(drop[entering].max(), both[entering].max())
    np.testing.assert_allclose(
        run_online(x, AttentionConfig(change="drop"), scale)[0], drop, atol=1e-12
    )
