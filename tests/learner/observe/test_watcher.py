"""Tests of watching demonstrations (`learner.observe.watcher`): the online `Watcher` gives the
numbers of `watch_set`, occlusion gaps never create remarkable samples, and the kick is recognised
once per pass, next to the true kick."""

from __future__ import annotations

import numpy as np
import pytest

from demonstrators import record
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.attention import AttentionConfig, degree_of_attention
from learner.observe.feature_noise import CameraNoise
from learner.observe.features import FEATURES, angular_mask
from learner.observe.suppression import suppress, value_traces
from learner.observe.watcher import UNATTENDED, WatchConfig, Watcher, watch_set
from msl_env import SensorConfig, observation_layout
from msl_env.events import EVENT_NAMES

CONFIG = WatchConfig()
CAMERA = CameraNoise.from_sensor(SensorConfig())
N = CONFIG.attention.window
LAYOUT = observation_layout("observer")
BALL = np.array([n.startswith("ball_") for n in FEATURES])
SPEED = FEATURES.index("ball_speed")
NOT_SPEED = np.arange(len(FEATURES)) != SPEED


@pytest.fixture(scope="module")
def four():
    """Four passes (seed 1): two with a recognised kick, two without (the ball was hidden)."""
    data = record("pass", 4, seed=1)
    return data, [e.observations for e in data.episodes()]


def watch_online(observations, modules=None):
    watcher = Watcher(CONFIG, CAMERA, modules)
    returned = []
    for obs in observations:
        returned.append(np.array([watcher.observe(row) for row in obs]))
        watcher.end_episode()
    return watcher.traces, returned


def test_online_watcher_equals_watch_set(four) -> None:
    """Per episode: A and the ball speed to 1e-12 (the batch ball velocity is a parallel scan,
    the online one a running sum), NaN in the same places; every other feature, the noise, the
    scale, moving and kicks identical; both kinds of episode occur (kick recognised and not)."""
    _, observations = four
    batch = watch_set(observations, CONFIG, CAMERA)
    online, _ = watch_online(observations)
    assert len(online) == len(batch) == 4
    for b, o in zip(batch, online, strict=True):
        np.testing.assert_allclose(o.A, b.A, rtol=0, atol=1e-12)
        np.testing.assert_allclose(o.features[:, SPEED], b.features[:, SPEED], rtol=0, atol=1e-12)
        assert np.array_equal(o.features[:, NOT_SPEED], b.features[:, NOT_SPEED], equal_nan=True)
        for name in ("noise", "scale", "moving", "kicks"):
            assert np.array_equal(getattr(o, name), getattr(b, name), equal_nan=True), name
    assert sorted(int(t.kicks.sum()) for t in batch) == [0, 1, 1, 1]
    assert max(t.A.max() for t in batch) > 0.5  # the attention compared is not all zero


def approach_module() -> ModuleSpec:
    return ModuleSpec(
        "LM1",
        (
            VariableGoal("ball_distance", "reach", 0.04, 0.06, 1.0),
            VariableGoal("ball_angle", "reach", 0.0, 0.15, 0.3),
        ),
    )


def test_online_suppression_equals_the_batch_until_the_kick(four) -> None:
    """With a module watching, `observe` returns A_hat sample by sample; up to the kick's gap
    (which needs the ball's later samples) it equals the batch suppression of the trace's A to
    1e-12, and the suppression is active (A_hat < A somewhere)."""
    _, observations = four
    module = approach_module()
    traces, returned = watch_online(observations, [module])
    suppressed_somewhere = False
    for trace, a_hat in zip(traces, returned, strict=True):
        kicks = np.flatnonzero(trace.kicks)
        end = kicks[0] - CONFIG.kick_gap if kicks.size else len(trace)
        values, in_goal = value_traces([module], trace.features)
        expected = suppress(trace.A, values, in_goal, CONFIG.suppression).A_hat
        np.testing.assert_allclose(a_hat[:end], expected[:end], rtol=0, atol=1e-12)
        suppressed_somewhere |= bool(np.any(expected[:end] < trace.A[:end] - 1e-3))
    assert suppressed_somewhere


def test_online_watcher_rejects_the_empirical_normalisation() -> None:
    with pytest.raises(ValueError, match="sensor model"):
        Watcher(WatchConfig(normalisation="empirical"), CAMERA)


# --- occlusion -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def six():
    data = record("pass", 6, seed=2)
    return data, [e.observations for e in data.episodes()]


def blind(obs: np.ndarray, start: int, stop: int, objects: tuple[str, ...]) -> np.ndarray:
    """The observations with `objects` unseen on samples start:stop (fill values, visible 0)."""
    out = obs.copy()
    for name in objects:
        out[start:stop, LAYOUT.index(f"{name}.visible")] = 0.0
        out[start:stop, LAYOUT.index(f"{name}.distance")] = -1.0
        out[start:stop, LAYOUT.index(f"{name}.bearing")] = 0.0
        if f"{name}.heading" in LAYOUT.names:
            out[start:stop, LAYOUT.index(f"{name}.heading")] = 0.0
    return out


def gap_in_approach(data, k: int) -> tuple[int, int]:
    """15 samples starting 10 samples into episode k's approach (before the turn and kick)."""
    names = data.metadata["phase_names"]["passer"]
    phases = data.episode(k).phases["passer"]
    start = int(np.flatnonzero(phases == names.index("approach"))[0]) + 10
    assert phases[start + 15] == names.index("approach")
    return start, start + 15


def watched_last(observations: list[np.ndarray]):
    """The last episode's trace; earlier ones only calibrate (the same in both compared runs)."""
    return watch_set(observations, CONFIG, CAMERA)[-1]


@pytest.mark.parametrize("objects", [("ball",), ("ball", "passer")])
def test_an_occlusion_gap_creates_no_remarkable_sample(six, objects) -> None:
    """Six passes, each with the ball (or ball and passer) hidden for 15 samples in its
    approach: no sample from the gap to the episode's end is remarkable unless it was without
    the gap (measured: 0 new in 12 cases)."""
    data, observations = six
    for k in range(6):
        start, stop = gap_in_approach(data, k)
        before = watched_last(observations[: k + 1])
        after = watched_last([*observations[:k], blind(observations[k], start, stop, objects)])
        assert np.isnan(after.features[start:stop][:, BALL]).all()
        new = after.remarkable([], CONFIG) & ~before.remarkable([], CONFIG)
        assert not new[start:].any(), (k, np.flatnonzero(new))


def test_a_ball_gap_contributes_exactly_nothing_to_attention(six) -> None:
    """Ball hidden for 15 samples: until every ball variable has two complete windows again
    (N samples after the gap), A equals the attention of the attended variables without the
    ball alone (1e-12), which is below or equal to the A without the gap."""
    data, observations = six
    other = ~BALL & ~UNATTENDED
    for k in range(6):
        start, stop = gap_in_approach(data, k)
        before = watched_last(observations[: k + 1])
        after = watched_last([*observations[:k], blind(observations[k], start, stop, ("ball",))])
        alone = degree_of_attention(
            after.features[:, other],
            AttentionConfig(),
            after.scale[:, other],
            angular_mask()[other],
        ).A
        span = slice(start, stop + N)
        np.testing.assert_allclose(after.A[span], alone[span], rtol=0, atol=1e-12)
        assert np.all(after.A[span] <= before.A[span] + 1e-12)


def test_attention_is_zero_where_no_variable_has_two_complete_windows(six) -> None:
    """A = 0 on the first N samples of every episode and, with ball and passer both hidden for
    15 samples (every variable NaN), from the gap's start until N samples after it."""
    data, observations = six
    for trace in watch_set(observations, CONFIG, CAMERA):
        assert np.all(trace.A[:N] == 0.0)
    for k in range(6):
        start, stop = gap_in_approach(data, k)
        after = watched_last(
            [*observations[:k], blind(observations[k], start, stop, ("ball", "passer"))]
        )
        assert np.isnan(after.features[start:stop]).all()
        assert np.all(after.A[start : stop + N] == 0.0)
        assert after.A[stop + N : stop + 3 * N].max() > 0.0  # it does come back


# --- the kick --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def twenty():
    data = record("pass", 20, seed=0)
    return data, watch_set([e.observations for e in data.episodes()], CONFIG, CAMERA)


def kick_phase(data, k: int) -> np.ndarray:
    names = data.metadata["phase_names"]["passer"]
    return np.flatnonzero(data.episode(k).phases["passer"] == names.index("kick"))


def once_near_the_kick(data, traces) -> int:
    """Episodes with exactly one recognised kick, within 5 samples of the passer's kick phase."""
    count = 0
    for k, trace in enumerate(traces):
        kicks = np.flatnonzero(trace.kicks)
        phase = kick_phase(data, k)
        count += len(kicks) == 1 and np.min(np.abs(phase - kicks[0])) <= 5
    return count


def test_the_kick_is_recognised_once_per_pass(twenty) -> None:
    """Exactly one kick, within 5 samples of the passer's kick phase, in 18 of 20 passes (seed
    0, measured; >= 17 asserted). The misses are kicks the passer's own body hides from the
    observer for the samples after the launch (the observer stands behind the kicker)."""
    data, traces = twenty
    assert once_near_the_kick(data, traces) >= 17


def test_every_clearly_seen_kick_is_recognised_right_after_the_kick_phase(twenty) -> None:
    """Of the 20 passes, those where the observer saw the ball from 5 samples before to 5 after
    the kick event (16 of them, seed 0) all have a recognised kick 1 to 5 samples after the
    passer's kick phase."""
    data, traces = twenty
    kicked = EVENT_NAMES.index("ball_kicked")
    clear = 0
    for k, trace in enumerate(traces):
        episode = data.episode(k)
        event = int(np.flatnonzero(episode.events[:, kicked])[0])
        if not episode.observations[event - 5 : event + 6, LAYOUT.index("ball.visible")].all():
            continue
        clear += 1
        phase = int(kick_phase(data, k)[0])
        lags = np.flatnonzero(trace.kicks) - phase
        assert np.any((lags >= 1) & (lags <= 5)), (k, lags)
    assert clear >= 15


def test_the_take_off_is_the_kick_command_and_ends_the_segment_before_it(twenty) -> None:
    """Each recognised kick's take-off (the last sample with the ball at the kicker) lies 0 to 3
    samples after the passer's kick command (seed 0, measured: 0-3, most 1), is remarkable
    (the turn before it ended there, though the kick's restart hides its attention) and is
    the last sample before the after-kick window."""
    data, traces = twenty
    for k, trace in enumerate(traces):
        take_offs = np.flatnonzero(trace.take_offs(CONFIG))
        assert len(take_offs) == trace.kicks.sum()
        for t in take_offs:
            assert 0 <= t - kick_phase(data, k)[0] <= 3
            assert trace.remarkable([], CONFIG)[t]
            assert not trace.after_kick(CONFIG)[t] and trace.after_kick(CONFIG)[t + 1]


def test_goal_entries_need_a_whole_hold_outside_before() -> None:
    """A module's goal held from the first sample is no entry (no evidence it was ever left);
    entering after a hold outside is; flickering back in within a hold is not a new entry. The
    arrival window follows each entry for one hold."""
    from learner.observe.watcher import EpisodeTrace

    hold = WatchConfig().suppression.hold
    n = 6 * hold
    distance = np.full(n, 1.0)
    distance[: hold // 2] = 0.0  # in the goal at the start
    distance[3 * hold :] = 0.0  # entered after a long stretch outside
    distance[3 * hold + 2] = 1.0  # one noisy sample out, back in at once
    features = np.full((n, len(FEATURES)), np.nan)
    features[:, FEATURES.index("ball_distance")] = distance
    zeros = np.zeros(n)
    trace = EpisodeTrace(features, features, features, zeros, zeros > 0, zeros > 0)
    spec = ModuleSpec("LM1", (VariableGoal("ball_distance", "reach", 0.0, 0.1, 1.0),))
    entries = trace.goal_entries([spec], WatchConfig())
    assert np.flatnonzero(entries).tolist() == [3 * hold]
    arrivals = trace.arrivals([spec], WatchConfig())
    assert np.flatnonzero(arrivals).tolist() == list(range(3 * hold, 4 * hold + 1))


def test_the_after_kick_window_lasts_until_the_kicker_moves_again() -> None:
    """From the take-off, at least one attention window after the kick, and on until the kicker's
    motion cue fires over a motion window wholly after the take-off (the trailing cue that still
    reports the approach does not end it); a kicker that never stops keeps the attention
    window alone."""
    from learner.observe.watcher import EpisodeTrace

    n, kick, k = 120, 40, CONFIG.motion.window
    features = np.full((n, len(FEATURES)), np.nan)
    distance = np.full(n, 2.0)
    distance[:kick] = 0.05  # the ball at the kicker until the kick launches it
    features[:, FEATURES.index("ball_distance")] = distance
    kicks = np.zeros(n, dtype=bool)
    kicks[kick] = True
    zeros = np.zeros(n)
    take_off = kick - 1
    stands = np.zeros(n, dtype=bool)
    stands[: kick + k - 2] = True  # the trailing cue still reports the approach
    stands[90:] = True  # moves again
    trace = EpisodeTrace(features, features, features, zeros, stands, kicks)
    assert np.flatnonzero(trace.after_kick(CONFIG)).tolist() == list(range(take_off + 1, 90))
    runs_on = EpisodeTrace(features, features, features, zeros, np.ones(n, dtype=bool), kicks)
    window = list(range(take_off + 1, kick + CONFIG.attention.window + 1))
    assert np.flatnonzero(runs_on.after_kick(CONFIG)).tolist() == window


def test_the_ball_stays_released_until_the_kicker_has_it_within_reach_again() -> None:
    """From just after the take-off to the last sample before the ball (last seen, so a ball
    hidden meanwhile counts as where it was) is within kick reach again; a ball never regained
    stays released to the episode's end."""
    from learner.observe.watcher import EpisodeTrace

    n, kick = 100, 30
    features = np.full((n, len(FEATURES)), np.nan)
    distance = np.full(n, 2.0)
    distance[:kick] = 0.05  # at the kicker until the kick
    distance[60:65] = np.nan  # hidden on the way back
    distance[70:] = 0.1  # regained
    features[:, FEATURES.index("ball_distance")] = distance
    kicks = np.zeros(n, dtype=bool)
    kicks[kick] = True
    zeros = np.zeros(n)
    trace = EpisodeTrace(features, features, features, zeros, zeros > 0, kicks)
    take_off = kick - 1
    assert np.flatnonzero(trace.ball_released(CONFIG)).tolist() == list(range(take_off + 1, 70))
    features[70:, FEATURES.index("ball_distance")] = 2.0
    never = EpisodeTrace(features, features, features, zeros, zeros > 0, kicks)
    assert np.flatnonzero(never.ball_released(CONFIG)).tolist() == list(range(take_off + 1, n))
