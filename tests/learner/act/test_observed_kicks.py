"""The kick options come from the kicks the observer saw: the power of each recognised kick read
from the ball's tracked speed, against the powers the scripted demonstrators really kicked with,
and the nearest of the hierarchy's powers, a far-out reading left out."""

from __future__ import annotations

import numpy as np
import pytest

from demonstrators import record
from learner.act.observed_kicks import kick_options, kick_powers_seen
from learner.act.options import HierarchyConfig
from learner.discovery import DiscoveryConfig, watch
from learner.observe import CameraNoise, WatchConfig
from msl_env import SoccerConfig

POWERS = HierarchyConfig().kick_powers
FULL_SPEED = SoccerConfig().robot.max_kick_speed


@pytest.fixture(scope="module")
def seen() -> dict[str, np.ndarray]:
    """The kick powers seen in 12 shots and 12 passes (recording seed 3917)."""
    out = {}
    for behavior in ("shoot", "pass"):
        watched = watch(
            record(behavior, 12, seed=3917), [], WatchConfig(), DiscoveryConfig(), CameraNoise()
        )
        out[behavior] = kick_powers_seen(watched.traces, FULL_SPEED)
    return out


def test_the_powers_seen_are_those_the_demonstrators_kicked_with(seen) -> None:
    """The scripted shooter kicks at 0.75-1.0 of the full speed; the passer at what brings the
    ball to the receiver at 0.6-1.2 m/s (under half of it over these distances). Most of the
    12 kicks of each are seen, and 9 in 10 of those read within 0.1 of their powers."""
    shots, passes = seen["shoot"], seen["pass"]
    assert len(shots) >= 8 and len(passes) >= 8, (len(shots), len(passes))
    assert np.mean((shots >= 0.65) & (shots <= 1.1)) >= 0.9, np.round(shots, 2)
    assert np.mean(passes <= 0.6) >= 0.9, np.round(passes, 2)
    assert np.median(shots) > np.median(passes) + 0.3


def test_the_options_are_the_powers_nearest_to_those_seen(seen) -> None:
    shots, passes = kick_options(seen["shoot"], POWERS), kick_options(seen["pass"], POWERS)
    assert set(shots) <= {0.65, 0.8, 1.0} and 1.0 in shots, shots
    assert set(passes) <= {0.3, 0.4, 0.5, 0.65} and passes, passes


def test_a_reading_far_out_from_the_others_offers_no_power() -> None:
    """A dribble touch read as a kick (0.34 among shots at 0.73-1.04, recording seed 3) is
    beyond Tukey's outer fence; the order of the powers is kept."""
    shots = np.array([0.34, 0.73, 0.77, 0.8, 0.82, 0.85, 0.88, 0.9, 0.92, 0.95, 1.04])
    assert kick_options(shots, POWERS) == (0.8, 1.0)
    assert kick_options(shots[1:][::-1], (1.0, 0.8, 0.3)) == (1.0, 0.8)


def test_no_kick_seen_offers_no_kick() -> None:
    assert kick_options(np.array([]), POWERS) == ()
