"""``msl-learn teach`` driven by a scripted person: synthetic key events go through pygame's real
event queue into the window (SDL's dummy video driver), and the recorded set is a data set like
any other: it loads, says a person played the passer with unknown phases, and ``discover`` runs
on it."""

from __future__ import annotations

import json

import numpy as np
import pygame
import pytest

from demonstrators import DemonstrationSet
from learner import cli
from msl_env import state_layout
from tests.keys import KeyScript


def _displacement(states: np.ndarray) -> tuple[float, float, float]:
    """The passer's (forward, left, turn) from the episode's first to its last state, in the
    frame of its first pose."""
    x = state_layout().decode(states)
    h = float(x["passer.heading"][0])
    dx = float(x["passer.x"][-1] - x["passer.x"][0])
    dy = float(x["passer.y"][-1] - x["passer.y"][0])
    turn = float(x["passer.heading"][-1]) - h
    return dx * np.cos(h) + dy * np.sin(h), -dx * np.sin(h) + dy * np.cos(h), turn


@pytest.fixture(scope="module")
def taught(tmp_path_factory):
    """Three attempts: forward then a left turn (kept), sideways (discarded), backward (kept)."""
    script = (
        KeyScript()
        .tap(pygame.K_RETURN)
        .hold(pygame.K_w, 25)
        .hold(pygame.K_q, 10)
        .tap(pygame.K_SPACE)
        .tap(pygame.K_RETURN)
        .tap(pygame.K_RETURN)
        .hold(pygame.K_d, 10)
        .tap(pygame.K_BACKSPACE)
        .tap(pygame.K_RETURN)
        .hold(pygame.K_s, 8)
        .tap(pygame.K_RETURN)
    )
    path = tmp_path_factory.mktemp("teach") / "pass.npz"
    with pytest.MonkeyPatch.context() as monkeypatch:
        script.install(monkeypatch)
        code = cli.main(["teach", "--episodes", "2", "--out", str(path)])
    return code, path


def test_the_kept_episodes_are_recorded_as_played_by_a_person(taught) -> None:
    """Exit 0; two episodes (the discarded one left no row); the passer is the person's, its
    phases unknown; the stored seeds are the first and third attempts' (the discarded attempt's
    start is skipped, so every kept episode replays from its seeds)."""
    code, path = taught
    assert code == 0
    data = DemonstrationSet.load(path)
    assert data.n_episodes == 2
    assert data.metadata["people"] == ["passer"]
    assert data.metadata["policies"]["passer"] == "keyboard"
    assert data.metadata["policies"]["receiver"] == "receive"
    assert not data.phases_known("passer") and data.phases_known("receiver")
    assert set(data.phase_labels("passer", 0)) == {"unknown"}
    children = np.random.SeedSequence(0).spawn(3)
    attempts = [int(c.generate_state(2, np.uint32)[0]) for c in children]
    assert data.env_seeds.tolist() == [attempts[0], attempts[2]]


def test_the_keys_drive_the_passer_in_its_own_frame(taught) -> None:
    """Episode 0: 25 frames of W then 10 of Q: at least 1.5 m forward, under 0.2 m sideways,
    turned left by more than 0.8 rad; episode 1: 8 frames of S: backwards. Each episode has one
    sample per frame played plus the reset sample."""
    data = DemonstrationSet.load(taught[1])
    forward, left, turn = _displacement(data.episode(0).states)
    assert forward > 1.5 and abs(left) < 0.2 and turn > 0.8
    assert len(data.episode(0)) == 1 + 25 + 1 + 10 + 1 + 1  # W held, released, Q, released, Space
    forward, left, turn = _displacement(data.episode(1).states)
    assert forward < -0.1 and abs(left) < 0.05 and abs(turn) < 0.05
    assert len(data.episode(1)) == 1 + 8 + 1


def test_discover_runs_on_the_taught_set_without_a_segmentation_score(taught, tmp_path) -> None:
    code = cli.main(["discover", str(taught[1]), "--out", str(tmp_path)])
    assert code == 0
    report = json.loads((tmp_path / "discovery.json").read_text())
    assert [d["episode"] for d in report["online"]] == [1, 2]
    assert report["segmentation"] is None


def test_stopping_before_any_episode_is_kept_writes_nothing(tmp_path, monkeypatch, capsys) -> None:
    KeyScript().tap(pygame.K_ESCAPE).install(monkeypatch)
    path = tmp_path / "pass.npz"
    assert cli.main(["teach", "--episodes", "3", "--out", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        "msl-learn teach: error: no pass episode was kept: there is no demonstration to record"
    )
    assert not path.exists()


def test_a_run_watches_the_taught_set_instead_of_recording(taught, tmp_path) -> None:
    """``run --demos`` on the taught file: both episodes watched, no segmentation score, and
    the report says who demonstrated."""
    out = tmp_path / "run"
    argv = ["run", "--quick", "--out", str(out), "--demos", str(taught[1]), "--behaviors", "pass"]
    assert cli.main([*argv, "--stop-after", "discover"]) == 0
    discovery = json.loads((out / "discovery" / "pass.json").read_text())
    assert [d["episode"] for d in discovery["online"]] == [1, 2]
    assert discovery["segmentation"] is None
    assert "2 demonstrations, taught by a person (passer)." in (out / "report.md").read_text()
