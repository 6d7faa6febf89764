"""A user's own demonstrator needs only `act`: the rest of the protocol is optional, and any
failure inside the user's code reaches the user as one line naming the class and the method."""

from __future__ import annotations

import json
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from demonstrators import PolicyError, UserPolicy, make_policy, record
from learner import cli

USER_MODULE = '''
import numpy as np


class Approach:
    """No constructor argument, no `phases`, no `phase`, a `reset` without a seed: drives to
    the ball and stops next to it."""

    def reset(self):
        self.steps = 0

    def act(self, observation):
        distance, bearing, visible = observation[0], observation[1], observation[2]
        if visible < 0.5 or distance < 0.05:
            return np.zeros(4, np.float32)
        speed = min(1.0, 0.8 * distance)
        return np.array([speed * np.cos(bearing), speed * np.sin(bearing), 2 * bearing, -1])


class Talker:
    """Reports a `phase` it never declared."""

    def __init__(self, agent):
        self.steps = 0

    def reset(self, seed=None):
        self.steps = 0

    def act(self, observation):
        self.steps += 1
        self.phase = "start" if self.steps <= 2 else "go"
        return [0.1, 0.0, 0.0, 0.0]


class Broken:
    def act(self, observation):
        return {"x": 1}["y"]


class Wrong:
    def act(self, observation):
        return np.array([0.0, float("nan"), 0.0, 0.0])


class Refuses:
    def __init__(self):
        raise RuntimeError("no licence")

    def act(self, observation):
        return np.zeros(4)
'''


@pytest.fixture
def user(tmp_path, monkeypatch):
    """The module above, importable as `user_policies` for this test only."""
    (tmp_path / "user_policies.py").write_text(textwrap.dedent(USER_MODULE))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "user_policies"
    sys.modules.pop("user_policies", None)


def test_a_class_with_only_act_is_recorded_with_unknown_phases(user) -> None:
    data = record("approach", 2, seed=3, demonstrator=f"{user}:Approach", max_cycles=60)
    assert data.metadata["phase_names"]["passer"] == ["unknown"]
    assert not data.phases_known("passer") and data.phases_known("receiver")
    assert set(data.phase_labels("passer", 0)) == {"unknown"}
    assert data.metadata["scenario"] == "free"


def test_phases_that_were_never_declared_are_collected(user) -> None:
    data = record("talk", 1, seed=0, demonstrator=f"{user}:Talker", max_cycles=5)
    assert data.metadata["phase_names"]["passer"] == ["start", "go"]
    assert data.phase_labels("passer", 0) == ["start", "start", "go", "go", "go", "go"]
    assert data.phases_known("passer")


@pytest.mark.parametrize(
    ("cls", "named"),
    [
        ("Broken", "Broken.act raised KeyError: 'y'"),
        ("Wrong", "Wrong.act returned array([ 0., nan,  0.,  0.])"),
        ("Refuses", "Refuses() raised RuntimeError: no licence"),
    ],
)
def test_a_failure_in_the_users_code_names_the_class_and_method(user, cls, named) -> None:
    with pytest.raises(PolicyError) as raised:
        record("x", 1, seed=0, demonstrator=f"{user}:{cls}", max_cycles=5)
    assert named in str(raised.value)


def test_the_users_class_is_guarded_but_ours_are_not(user) -> None:
    assert isinstance(make_policy(f"{user}:Approach", "passer"), UserPolicy)
    assert not isinstance(make_policy("pass", "passer"), UserPolicy)


def test_observe_then_discover_learn_from_such_a_class_end_to_end(
    user, tmp_path: Path, capsys
) -> None:
    """`msl-learn observe --demonstrator user_policies:Approach` then `msl-learn discover`:
    both succeed; the discovery log has one decision per episode and, with no phases reported,
    no segmentation score (nothing to score against) instead of a misleading one."""
    demos = tmp_path / "approach.npz"
    argv = ["observe", "--behavior", "approach", "--demonstrator", f"{user}:Approach"]
    assert cli.main([*argv, "--episodes", "6", "--seed", "11", "--out", str(demos)]) == 0
    assert cli.main(["discover", str(demos), "--out", str(tmp_path / "found")]) == 0
    report = json.loads((tmp_path / "found" / "discovery.json").read_text())
    assert [d["episode"] for d in report["online"]] == [1, 2, 3, 4, 5, 6]
    assert report["segmentation"] is None
    out = capsys.readouterr().out
    assert "LM1:" in out or "nothing warranted yet:" in out


def test_observe_reports_a_failing_class_in_one_line(user, tmp_path: Path, capsys) -> None:
    argv = ["observe", "--behavior", "x", "--demonstrator", f"{user}:Broken"]
    assert cli.main([*argv, "--episodes", "1", "--out", str(tmp_path / "x.npz")]) == 2
    lines = [
        line
        for line in capsys.readouterr().err.replace("\r", "\n").splitlines()
        if line.strip() and "episode/s" not in line and "s/episode" not in line
    ]
    assert len(lines) == 1 and "Broken.act raised KeyError" in lines[0], lines
    assert not (tmp_path / "x.npz").exists()


def test_an_action_check_accepts_lists_and_numpy(user) -> None:
    policy = make_policy(f"{user}:Talker", "passer")
    assert policy.act(np.zeros(21)).dtype == np.float32
