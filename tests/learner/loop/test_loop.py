"""The whole loop as one command: the quick profile end to end, resuming, configuration."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from demonstrators import record
from learner.cli import main
from learner.discovery import with_observed_starts
from learner.discovery.selection import discover
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.loop import RunConfig, run
from learner.observe.feature_noise import CameraNoise
from learner.observe.features import FEATURES, feature_index
from learner.observe.watcher import WatchConfig, watch_set

ROOT = Path(__file__).resolve().parents[3]


def test_the_quick_profile_runs_every_stage_and_writes_the_run_folder(quick_run: Path) -> None:
    """Both behaviours pass through record, discover, (train), hierarchy; the folder holds the
    configuration, the summary with evaluations and trial counts, the inferred result and the
    attention the known modules explain (the shots, watched with the pass modules), the
    repertoire with the hierarchies, the figures and the report with Table I; the wall of
    every stage."""
    done = set(json.loads((quick_run / "state.json").read_text())["done"])
    for behavior in ("pass", "shoot"):
        assert {f"{behavior}:record", f"{behavior}:discover", f"{behavior}:hierarchy"} <= done
    summary = json.loads((quick_run / "summary.json").read_text())
    for entry in summary["behaviors"].values():
        assert entry["hierarchy"]["episodes"] == RunConfig.quick().eval_trials
        assert entry["training_env_steps"] > 0
        trained = {f"train:{name}" for name in entry["modules"]}
        stages = {"record", "discover", "hierarchy", *trained}
        assert set(entry["stage_seconds"]) == stages  # the wall of each, as the ledger has it
        assert all(seconds > 0 for seconds in entry["stage_seconds"].values())
    assert summary["behaviors"]["pass"]["discovery"]["attention_share"] is None  # nothing known
    share = summary["behaviors"]["shoot"]["discovery"]["attention_share"]
    assert share["samples"] > 0 and 0 <= share["after"] <= share["before"] <= 1
    assert summary["behaviors"]["pass"]["result"] == ["ball_receiver_distance"]
    index = json.loads((quick_run / "repertoire" / "repertoire.json").read_text())
    assert {"PASS", "SHOOT"} <= set(index["modules"])
    report = (quick_run / "report.md").read_text()
    assert "Table I" in report and "| integrated pass (env success) |" in report
    assert "Wall per stage: record" in report
    assert (quick_run / "report.html").exists()
    assert {p.name for p in (quick_run / "figures").glob("*.png")} >= {
        "sensors_pass.png",
        "attention_pass.png",
        "information_pass.png",
        "curves_pass.png",
        "sensors_shoot.png",
    }
    assert (
        RunConfig.from_dict(json.loads((quick_run / "config.json").read_text()))
        == RunConfig.quick()
    )


def test_an_existing_run_folder_is_not_overwritten(quick_run: Path) -> None:
    with pytest.raises(ValueError, match="already holds a run"):
        run(quick_run, RunConfig.quick())


def test_a_run_killed_mid_way_resumes_without_redoing_finished_stages(tmp_path: Path) -> None:
    """SIGKILL the quick profile (pass only) once its demonstrations are recorded and watched,
    then `--resume`: the recorded data set is not rewritten (same bytes, same mtime) and the
    run completes; the run's evaluation worker died with it."""
    out = tmp_path / "killed"
    command = [
        sys.executable,
        "-m",
        "learner.cli",
        "run",
        "--quick",
        "--behaviors",
        "pass",
        "--out",
        str(out),
    ]
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}
    process = subprocess.Popen(
        command, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    ledger = out / "state.json"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if ledger.exists() and "pass:discover" in ledger.read_text():
            break
        time.sleep(0.2)
    children = Path(f"/proc/{process.pid}/task/{process.pid}/children").read_text().split()
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert len(children) == 1  # the second core's worker, by now training the second module
    deadline = time.monotonic() + 3
    while Path(f"/proc/{children[0]}").exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not Path(f"/proc/{children[0]}").exists()
    assert "pass:discover" in ledger.read_text()
    assert "pass:hierarchy" not in ledger.read_text()
    demos = out / "demos" / "pass.npz"
    before = (demos.read_bytes(), demos.stat().st_mtime_ns)
    assert main(["run", "--resume", str(out)]) == 0
    assert (demos.read_bytes(), demos.stat().st_mtime_ns) == before
    assert "pass:hierarchy" in ledger.read_text()


def test_configuration_comes_from_toml_and_set_flags(tmp_path: Path) -> None:
    """A TOML section and a --set flag override the profile; unknown names are refused."""
    import argparse

    from learner.cli.run import add_arguments, build_config

    toml = tmp_path / "run.toml"
    toml.write_text("episodes = 7\n[dqn]\nframes = 1234\n")
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    config = build_config(
        parser.parse_args(["--config", str(toml), "--set", "hierarchy.episodes=9"])
    )
    assert (config.episodes, config.dqn.frames, config.hierarchy.episodes) == (7, 1234, 9)
    with pytest.raises(ValueError, match="unknown setting"):
        build_config(parser.parse_args(["--set", "dqn.nonsense=1"]))


@pytest.fixture(scope="module")
def six_passes() -> list:
    """Six recorded passes (seed 3), watched."""
    data = record("pass", 6, seed=3)
    return watch_set([ep.observations for ep in data.episodes()], WatchConfig(), CameraNoise())


def test_observed_starts_are_where_the_segments_that_reached_the_goal_began(six_passes) -> None:
    """An approach spec (ball in contact, straight ahead) over 6 watched passes: every pass
    reaches it, so each episode gives one start, taken before the arrival with the ball seen
    and outside the goal (a pass that was still in it at the segment's first sample counts from
    its first sample outside)."""
    spec = ModuleSpec(
        "LM1",
        (
            VariableGoal("ball_distance", "reach", 0.04, 0.08, 1.0),
            VariableGoal("ball_angle", "reach", 0.0, 0.2, 0.6),
        ),
    )
    (with_starts,) = with_observed_starts(six_passes, [spec], WatchConfig())
    starts = np.asarray(with_starts.provenance["starts"])
    assert with_starts.variables == spec.variables
    assert starts.shape == (6, len(FEATURES))
    assert np.isfinite(
        starts[:, [feature_index("ball_distance"), feature_index("ball_angle")]]
    ).all()
    assert np.median(starts[:, feature_index("ball_distance")]) > 1.0
    assert not spec.in_goal(starts).any()


def test_stable_since_is_the_first_episode_after_which_the_choice_never_changed() -> None:
    from learner.discovery.watching import stable_since

    spaces = [[], [["ball_distance"]], [["ball_angle"]], [["ball_angle"]], [["ball_angle"]]]
    decisions = [{"episode": i + 1, "spaces": s} for i, s in enumerate(spaces)]
    assert stable_since(decisions) == 3
    assert stable_since(decisions[:2]) == 2
    assert stable_since([]) is None


def test_watching_online_decides_after_every_episode_whether_a_module_is_warranted() -> None:
    """12 passes (seed 0, the loop's first 12) watched one sample at a time: one decision per
    episode; by the end the approach is warranted (measured: 2 modules from the 9th pass on;
    with 41 passes of seed 0 the choice is stable from the 30th)."""
    from learner.discovery.watching import watch

    data = record("pass", 12, seed=0)
    config = RunConfig.quick()
    watched = watch(data, [], config.watch, config.discovery, CameraNoise())
    traces, decisions, found = watched.traces, watched.decisions, watched.found
    assert found.specs == discover(traces, config.watch, config.discovery, [], "pass").specs
    assert len(traces) == 12
    assert [d["episode"] for d in decisions] == list(range(1, 13))
    assert all(d["warranted"] == len(d["spaces"]) for d in decisions)
    assert decisions[-1]["warranted"] >= 1
    assert any({"ball_distance", "ball_angle"} <= set(s) for s in decisions[-1]["spaces"])


def test_a_users_demonstrator_that_cannot_be_imported_stops_the_run_with_its_name(
    tmp_path: Path, capsys
) -> None:
    """`--demonstrator` reaches the recorder: an unknown module:Class fails before anything is
    learned, with a one-line error naming it."""
    out = tmp_path / "user"
    code = main(
        ["run", "--quick", "--demonstrator", "no_such_module_xyz:Policy", "--out", str(out)]
    )
    assert code != 0
    assert "no_such_module_xyz" in capsys.readouterr().err
    assert not (out / "demos" / "pass.npz").exists()
    assert not (out / "repertoire" / "repertoire.json").exists()
