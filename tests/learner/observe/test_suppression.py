"""Tests of attention suppression by learned modules (paper eqs. 6-9), with hand-written value
functions: what each engineering choice (clamp/freeze, evidence only, termination) changes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from learner.observe.suppression import (
    OnlineSuppression,
    SuppressionConfig,
    suppress,
    value_traces,
)

SEG1_END = 100  # segment 1 is samples 0..99, segment 2 is 100..199
SEG2_END = 200
PEAK1, PEAK2 = SEG1_END + 4, SEG2_END + 4  # attention lags a boundary by a few samples


def two_segment_trace() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A with peaks after the end of segments 1 and 2; one module ("approach") whose value rises
    linearly along segment 1, whose goal is reached at its end, and which stays there."""
    t = np.arange(240)
    a = 0.02 + np.exp(-0.5 * ((t - PEAK1) / 2.0) ** 2) + np.exp(-0.5 * ((t - PEAK2) / 2.0) ** 2)
    value = np.minimum(t / (SEG1_END - 1), 1.0)
    in_goal = t >= SEG1_END - 1
    return a, value[None, :], in_goal[None, :]


def test_termination_suppresses_only_the_explained_segment() -> None:
    """Eq. 7 without a leak: the segment-1 peak drops to 1.3 % (e = k2 = 0.5, evidence
    tanh(2.5)); the option terminates 10 samples after reaching the goal, so the segment-2 peak is
    untouched."""
    a, values, in_goal = two_segment_trace()
    out = suppress(a, values, in_goal, SuppressionConfig(k1=10.0, leak=1.0))
    assert out.A_hat[PEAK1] < 0.2 * a[PEAK1]
    assert out.A_hat[PEAK1] == pytest.approx((1 - np.tanh(2.5)) * a[PEAK1])
    assert out.A_hat[PEAK2] == pytest.approx(a[PEAK2], rel=0.05)
    assert out.A_hat[PEAK2] == a[PEAK2]  # e is held at exactly 0 while the goal holds
    assert (out.e[0, SEG1_END - 1 + 9 :] == 0).all() and out.e[0, SEG1_END - 1 + 8] == 0.5


def test_without_termination_the_next_segment_is_hidden_too() -> None:
    """The documented failure mode: with clamping and no termination, e stays at k2 while the
    demonstrator does something new inside the module's goal, and the segment-2 peak is
    suppressed to 1.3 % as well."""
    a, values, in_goal = two_segment_trace()
    out = suppress(a, values, in_goal, SuppressionConfig(terminate=False, k1=10.0, leak=1.0))
    assert out.A_hat[PEAK1] < 0.2 * a[PEAK1]
    assert out.A_hat[PEAK2] < 0.2 * a[PEAK2]
    assert out.A_hat[PEAK2] == pytest.approx((1 - np.tanh(2.5)) * a[PEAK2])


def test_hold_keeps_the_arrival_suppressed() -> None:
    """Terminating as soon as the goal is reached (hold = 1) would leave the segment-1 peak,
    which the module explains, unsuppressed: the window of attention has not moved past it."""
    a, values, in_goal = two_segment_trace()
    out = suppress(a, values, in_goal, SuppressionConfig(hold=1))
    assert out.A_hat[PEAK1] == a[PEAK1]


def test_flat_value_explains_nothing() -> None:
    """A module whose value is flat has e = 0: no suppression with evidence_only; the paper's
    literal R = 0.5 halves attention everywhere."""
    rng = np.random.default_rng(0)
    a = rng.uniform(0, 1, 100)
    values = np.full((1, 100), 0.3)
    in_goal = np.zeros((1, 100), dtype=bool)
    out = suppress(a, values, in_goal, SuppressionConfig())
    np.testing.assert_array_equal(out.A_hat, a)
    np.testing.assert_array_equal(out.R_paper, 0.5)
    literal = suppress(a, values, in_goal, SuppressionConfig(evidence_only=False))
    np.testing.assert_array_equal(literal.A_hat, 0.5 * a)


def test_freeze_and_clamp_differ_after_an_overshoot() -> None:
    """V rises by 0.25 three times (past k2 = 0.5) then falls back: eq. 8 literally freezes e at
    0.75 (R = 0.9994), clamping follows the fall to e = -0.25 (R = 0.076)."""
    values = np.array([[0.0, 0.25, 0.5, 0.75, 0.5, 0.25, 0.0]])
    a = np.ones(7)
    in_goal = np.zeros((1, 7), dtype=bool)
    freeze = suppress(a, values, in_goal, SuppressionConfig(bound="freeze", k1=10.0, leak=1.0))
    clamp = suppress(a, values, in_goal, SuppressionConfig(bound="clamp", k1=10.0, leak=1.0))
    np.testing.assert_array_equal(freeze.e[0], [0, 0.25, 0.5, 0.75, 0.75, 0.75, 0.75])
    np.testing.assert_array_equal(clamp.e[0], [0, 0.25, 0.5, 0.5, 0.25, 0, -0.25])
    assert freeze.R_paper[0, -1] == pytest.approx(1 / (1 + np.exp(-7.5)))
    assert clamp.R_paper[0, -1] == pytest.approx(1 / (1 + np.exp(2.5)))
    assert freeze.A_hat[-1] == pytest.approx(1 - np.tanh(3.75))
    assert clamp.A_hat[-1] == 1.0


def test_missing_values_hold_e_and_difference_across_the_gap() -> None:
    values = np.array([[0.0, 0.1, np.nan, np.nan, 0.4, 0.3]])
    out = suppress(
        np.ones(6),
        values,
        np.zeros((1, 6), dtype=bool),
        SuppressionConfig(k1=10.0, k2=1.0, leak=1.0),
    )
    np.testing.assert_allclose(out.e[0], [0, 0.1, 0.1, 0.1, 0.4, 0.3], atol=1e-15)


def test_strongest_module_wins() -> None:
    values = np.array([[0.0, 0.1], [0.0, 0.3], [0.0, -0.5]])
    out = suppress(np.ones(2), values, np.zeros((3, 2), dtype=bool), SuppressionConfig())
    assert out.factor[1] == pytest.approx(1 - np.tanh(0.5 * SuppressionConfig().k1 * 0.3))


def test_no_modules_leave_attention_unchanged() -> None:
    a = np.random.default_rng(1).uniform(0, 1, 50)
    out = suppress(a, np.empty((0, 50)), np.empty((0, 50), dtype=bool), SuppressionConfig())
    np.testing.assert_array_equal(out.A_hat, a)
    np.testing.assert_array_equal(out.factor, 1.0)
    online = OnlineSuppression(0, SuppressionConfig())
    assert online.update(0.7, np.empty(0), np.empty(0, dtype=bool)) == 0.7


@pytest.mark.parametrize(
    "config",
    [
        SuppressionConfig(),
        SuppressionConfig(bound="freeze", evidence_only=False),
        SuppressionConfig(terminate=False, k1=3.0, k2=0.2),
        SuppressionConfig(hold=3),
    ],
)
def test_online_equals_batch_exactly(config: SuppressionConfig) -> None:
    rng = np.random.default_rng(2)
    n_modules, n_steps = 3, 500
    a = rng.uniform(0, 1, n_steps)
    values = np.cumsum(rng.normal(0.01, 0.05, (n_modules, n_steps)), axis=1)
    values[rng.uniform(size=values.shape) < 0.05] = np.nan
    in_goal = np.repeat(rng.uniform(size=(n_modules, n_steps // 20)) < 0.4, 20, axis=1)
    batch = suppress(a, values, in_goal, config)
    online = OnlineSuppression(n_modules, config)
    for episode in range(2):  # reset() must bring back the initial state
        online.reset()
        got = []
        for t in range(n_steps):
            got.append(online.update(a[t], values[:, t], in_goal[:, t]))
            np.testing.assert_array_equal(online.e, batch.e[:, t])
            np.testing.assert_array_equal(online.R_paper, batch.R_paper[:, t])
        np.testing.assert_array_equal(got, batch.A_hat, err_msg=f"episode {episode}")
    assert in_goal.any() and (batch.factor < 0.9).any()  # the modules do suppress


class Approach:
    """Hand-written module: value rises as feature 0 (distance to ball) falls."""

    def value(self, features: np.ndarray) -> np.ndarray:
        return 1.0 - features[:, 0] / 5.0

    def in_goal(self, features: np.ndarray) -> np.ndarray:
        return features[:, 0] < 0.1


class BadShape(Approach):
    def value(self, features: np.ndarray) -> np.ndarray:
        return np.zeros(len(features) + 1)


def test_value_traces_evaluates_modules() -> None:
    features = np.column_stack([np.linspace(5, 0, 11), np.zeros(11)])
    values, in_goal = value_traces([Approach(), Approach()], features)
    assert values.shape == (2, 11) and in_goal.dtype == np.bool_
    np.testing.assert_allclose(values[0], np.linspace(0, 1, 11))
    np.testing.assert_array_equal(in_goal[1], features[:, 0] < 0.1)
    empty_v, empty_g = value_traces([], features)
    assert empty_v.shape == (0, 11) and empty_g.shape == (0, 11)
    with pytest.raises(TypeError, match="module 1"):
        value_traces([Approach(), object()], features)  # type: ignore[list-item]
    with pytest.raises(ValueError, match=r"module 0.*\(12,\)"):
        value_traces([BadShape()], features)


@pytest.mark.parametrize(
    ("field", "value", "error"),
    [
        ("k1", 0.0, ValueError),
        ("k1", float("nan"), ValueError),
        ("k2", -0.5, ValueError),
        ("bound", "clip", ValueError),
        ("hold", 0, ValueError),
        ("hold", 2.5, TypeError),
        ("terminate", 1, TypeError),
    ],
)
def test_bad_config_names_the_value(field: str, value: object, error: type) -> None:
    with pytest.raises(error, match=f"{field} .*{value}"):
        dataclasses.replace(SuppressionConfig(), **{field: value})


def test_bad_shapes_raise() -> None:
    config = SuppressionConfig()
    with pytest.raises(ValueError, match=r"\(L, 10\), got \(2, 9\)"):
        suppress(np.ones(10), np.ones((2, 9)), np.zeros((2, 9), dtype=bool), config)
    with pytest.raises(ValueError, match="bool"):
        suppress(np.ones(10), np.ones((2, 10)), np.zeros((2, 10)), config)
    with pytest.raises(ValueError, match=r"\(10, 1\)"):
        suppress(np.ones((10, 1)), np.ones((2, 10)), np.zeros((2, 10), dtype=bool), config)
    with pytest.raises(ValueError, match=r"finite.*\[3\]"):
        suppress(np.r_[1.0, 1, 1, np.nan], np.ones((1, 4)), np.zeros((1, 4), dtype=bool), config)
    online = OnlineSuppression(2, config)
    with pytest.raises(ValueError, match="A must be finite, got nan"):
        online.update(float("nan"), np.ones(2), np.zeros(2, dtype=bool))
    with pytest.raises(ValueError, match=r"\(3,\)"):
        online.update(1.0, np.ones(3), np.zeros(2, dtype=bool))
    with pytest.raises(ValueError, match="-1"):
        OnlineSuppression(-1, config)


def test_leak_ends_the_evidence_of_a_stalled_module_without_termination() -> None:
    """A value that rises along segment 1 and then stays flat, with termination off: with the
    default leak (0.9 per sample) and k1 = 20, e settles at 0.1 along the 100-sample rise
    (evidence tanh(1) = 0.76: the peak keeps < 50 %), then decays by 0.9^k: 30 samples after the
    stall the evidence is below 5 % and the segment-2 peak keeps > 95 % of its attention; eq. 7
    as printed (leak = 1, k1 = 10) keeps e at k2 and hides the peak (1.3 %)."""
    a, values, in_goal = two_segment_trace()
    never = np.zeros_like(in_goal)
    leaky = suppress(a, values, never, SuppressionConfig(terminate=False))
    literal = suppress(a, values, never, SuppressionConfig(terminate=False, k1=10.0, leak=1.0))
    assert leaky.A_hat[PEAK1] < 0.5 * a[PEAK1]  # still explains its own segment
    assert leaky.factor[SEG1_END + 30] > 0.95
    assert leaky.A_hat[PEAK2] > 0.95 * a[PEAK2]
    assert literal.A_hat[PEAK2] == pytest.approx((1 - np.tanh(2.5)) * a[PEAK2])
