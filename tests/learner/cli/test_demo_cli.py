"""The demonstration commands: ``observe``, ``render-demo``, ``plot-demo`` and ``env``.

Each handler is driven as the dispatcher drives it (its module from `learner.cli.COMMANDS`, a
parser filled by its `add_arguments`, then `main`), so a test sees the exception itself and does
not depend on the other sub-commands' modules, which `learner.cli.build_parser()` imports. Bad
input must raise `ValueError` or `FileNotFoundError` whose message names the bad value; one test
goes through `learner.cli.main`, which prints those as one line and returns 2.
"""

import argparse
import importlib
import math
import re

import numpy as np
import pytest
from PIL import Image

from demonstrators import DatasetError, DemonstrationSet, record
from learner import cli
from learner.cli import COMMANDS
from learner.report.demo_figure import phase_boundaries, sensor_series
from msl_env.video import save_gif


class StandStill:
    """A user's own demonstrator for ``--demonstrator <this module>:StandStill``."""

    phases = ("still",)

    def __init__(self, agent: str):
        self.phase = "still"

    def reset(self, seed=None):
        pass

    def act(self, observation):
        return np.zeros(4, dtype=np.float32)


def run(command: str, *argv: str) -> int:
    """`msl-learn COMMAND ARGV...` without the dispatcher's error printing."""
    module = importlib.import_module(COMMANDS[command][0])
    parser = argparse.ArgumentParser(prog=f"msl-learn {command}")
    module.add_arguments(parser)
    return module.main(parser.parse_args(list(argv)))


@pytest.fixture(scope="module")
def pass_file(tmp_path_factory):
    """3 passes recorded by ``msl-learn observe`` (seed 0)."""
    path = tmp_path_factory.mktemp("demos") / "pass.npz"
    assert run("observe", "--episodes", "3", "--seed", "0", "--out", str(path)) == 0
    return path


# --------------------------------------------------------------------------------- observe
def test_observe_writes_the_requested_episodes(pass_file):
    """The file holds the 3 requested passes, equal to ``record("pass", 3, seed=0)``."""
    data = DemonstrationSet.load(pass_file)
    assert (data.n_episodes, data.behavior, data.metadata["seed"]) == (3, "pass", 0)
    assert np.array_equal(data.observations, record("pass", 3, seed=0).observations)


def test_observe_shows_progress_on_stderr(tmp_path, capsys):
    """A tqdm bar counts the 2 episodes on stderr; stdout names the file and the successes."""
    out = tmp_path / "shoot.npz"
    assert run("observe", "--behavior", "shoot", "--episodes", "2", "--out", str(out)) == 0
    captured = capsys.readouterr()
    assert "2/2" in captured.err
    assert str(out) in captured.out and "2 shoot demonstrations" in captured.out


def test_observe_records_a_users_demonstrator(tmp_path):
    """``--demonstrator module:Class --max-cycles 20``: 2 episodes of 21 samples, phase `still`,
    recorded under the user's behaviour name in the `free` scenario."""
    out = tmp_path / "still.npz"
    argv = ["--behavior", "stand", "--episodes", "2", "--max-cycles", "20", "--out", str(out)]
    assert run("observe", *argv, "--demonstrator", f"{__name__}:StandStill") == 0
    data = DemonstrationSet.load(out)
    assert np.diff(data.starts).tolist() == [21, 21]
    assert data.metadata["phase_names"]["passer"] == ["still"]
    assert (data.behavior, data.metadata["scenario"]) == ("stand", "free")


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--behavior", "dance"], "'dance'"),
        (["--demonstrator", "dribbler"], "'dribbler'"),
        (["--demonstrator", "no_such_module_xyz:Policy"], "'no_such_module_xyz"),
        (["--episodes", "0"], "episodes must be a positive int, got 0"),
    ],
    ids=["unknown-behaviour", "unknown-policy", "bad-import-path", "no-episodes"],
)
def test_observe_rejects_bad_input_by_name(argv, named, tmp_path):
    out = tmp_path / "x.npz"
    with pytest.raises(ValueError, match=re.escape(named)):
        run("observe", *argv, "--out", str(out))
    assert not out.exists()


def test_observe_records_an_imperfect_demonstrator(tmp_path, capsys):
    """``--behavior mark --style imperfect --strength 0.3``: the data set says so and equals
    ``record`` with the same arguments; the summary line says how it was played."""
    out = tmp_path / "mark.npz"
    argv = ["--behavior", "mark", "--episodes", "2", "--style", "imperfect", "--strength", "0.3"]
    assert run("observe", *argv, "--out", str(out)) == 0
    data = DemonstrationSet.load(out)
    assert (data.metadata["style"], data.metadata["strength"]) == ("imperfect", 0.3)
    expected = record("mark", 2, seed=0, style="imperfect", strength=0.3)
    assert np.array_equal(data.states, expected.states)
    assert "2 imperfect (0.3) mark demonstrations" in capsys.readouterr().out


def test_observe_rejects_a_strength_outside_0_1(tmp_path):
    out = tmp_path / "x.npz"
    with pytest.raises(ValueError, match=re.escape("strength must be in [0, 1], got 1.5")):
        run("observe", "--style", "imperfect", "--strength", "1.5", "--out", str(out))
    assert not out.exists()


def test_observe_wants_an_npz_path(tmp_path):
    out = tmp_path / "demos.zip"
    with pytest.raises(ValueError, match=re.escape(f"--out must be a .npz file, got '{out}'")):
        run("observe", "--out", str(out))


# ----------------------------------------------------------------------------- render-demo
def test_render_demo_writes_every_nth_frame_at_the_scale(pass_file, tmp_path):
    """``--every 10 --scale 0.5``: ceil(T / 10) frames of 400 x 280 px (the 800 x 560 field
    view halved), each shown 500 ms (real time: 10 steps of 50 ms)."""
    out = tmp_path / "pass1.gif"
    argv = ["--episode", "1", "--every", "10", "--scale", "0.5", "--out", str(out)]
    assert run("render-demo", str(pass_file), *argv) == 0
    samples = len(DemonstrationSet.load(pass_file).episode(1))
    with Image.open(out) as gif:
        assert gif.n_frames == math.ceil(samples / 10)
        assert gif.size == (400, 280)
        assert gif.info["duration"] == 500


def test_render_demo_fps_sets_the_frame_duration(pass_file, tmp_path):
    """``--every 20 --fps 25``: 40 ms frames at the default full size, 800 x 560 px."""
    out = tmp_path / "pass0.gif"
    assert (
        run("render-demo", str(pass_file), "--every", "20", "--fps", "25", "--out", str(out)) == 0
    )
    samples = len(DemonstrationSet.load(pass_file).episode(0))
    with Image.open(out) as gif:
        assert gif.info["duration"] == 40
        assert gif.size == (800, 560)
        assert gif.n_frames == math.ceil(samples / 20)


@pytest.mark.parametrize("command", ["render-demo", "plot-demo"])
def test_an_episode_out_of_range_is_named(command, pass_file, tmp_path):
    out = tmp_path / ("x.gif" if command == "render-demo" else "x.png")
    with pytest.raises(ValueError, match=re.escape(f"{pass_file}: episode 3 out of range")):
        run(command, str(pass_file), "--episode", "3", "--out", str(out))
    assert not out.exists()


@pytest.mark.parametrize("command", ["render-demo", "plot-demo"])
def test_a_missing_or_corrupt_data_set_is_named(command, tmp_path):
    """A missing file raises FileNotFoundError naming it; a corrupt one DatasetError."""
    missing, corrupt = tmp_path / "missing.npz", tmp_path / "corrupt.npz"
    corrupt.write_bytes(b"not a zip")
    out = str(tmp_path / ("x.gif" if command == "render-demo" else "x.png"))
    with pytest.raises(FileNotFoundError, match=re.escape(str(missing))):
        run(command, str(missing), "--out", out)
    with pytest.raises(DatasetError, match=re.escape(str(corrupt))):
        run(command, str(corrupt), "--out", out)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--out", "{tmp}/x.mp4"], "a GIF path must end in .gif, got '{tmp}/x.mp4'"),
        (["--out", "{tmp}/x.gif", "--every", "0"], "--every must be >= 1, got 0"),
        (["--out", "{tmp}/x.gif", "--fps", "100"], "fps must be in (0, 50], got 100.0"),
        (["--out", "{tmp}/x.gif", "--scale", "-1"], "scale must be a finite number > 0, got -1.0"),
    ],
    ids=["not-gif", "every-0", "fps-too-high", "negative-scale"],
)
def test_render_demo_rejects_bad_options_by_name(argv, message, pass_file, tmp_path):
    argv = [a.format(tmp=tmp_path) for a in argv]
    with pytest.raises(ValueError, match=re.escape(message.format(tmp=tmp_path))):
        run("render-demo", str(pass_file), *argv)
    assert list(tmp_path.iterdir()) == []


def test_save_gif_refuses_no_frames_and_mixed_sizes(tmp_path):
    with pytest.raises(ValueError, match="no frames"):
        save_gif([], tmp_path / "empty.gif", fps=20)
    frames = [np.zeros((4, 6, 3), np.uint8), np.zeros((4, 5, 3), np.uint8)]
    with pytest.raises(ValueError, match=re.escape("frame 1 has shape (4, 5, 3)")):
        save_gif(frames, tmp_path / "mixed.gif", fps=20)
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------------- plot-demo
def test_plot_demo_writes_a_png(pass_file, tmp_path, capsys):
    out = tmp_path / "fig3b.png"
    assert run("plot-demo", str(pass_file), "--episode", "0", "--out", str(out)) == 0
    with Image.open(out) as png:
        assert png.format == "PNG"
        assert png.size[0] > 600 and png.size[1] > 300
    assert str(out) in capsys.readouterr().out


def test_plot_demo_rejects_an_unknown_figure_format(pass_file, tmp_path):
    out = tmp_path / "fig.docx"
    with pytest.raises(ValueError, match=re.escape(f"cannot write a figure to '{out}'")):
        run("plot-demo", str(pass_file), "--out", str(out))


def test_the_figure_shows_observed_values_normalised_to_0_1(pass_file):
    """The pass figure's three variables span exactly [0, 1] over the episode; they come from
    the observer's observations only (zeroing the true states changes nothing, nudging one
    observation of the ball changes the ball variables there); the phase boundaries are the
    passer's phase entries, in the documented order."""
    data = DemonstrationSet.load(pass_file)
    series = sensor_series(data, 0)
    assert list(series) == ["ball_receiver_distance", "ball_receiver_angle", "ball_distance"]
    for values in series.values():
        assert (np.nanmin(values), np.nanmax(values)) == (0.0, 1.0)

    def variant(observations, states):
        fields = dict(vars(data), observations=observations, states=states)
        return sensor_series(DemonstrationSet(**fields), 0)

    blind = variant(data.observations, np.zeros_like(data.states))
    assert all(np.array_equal(series[k], blind[k], equal_nan=True) for k in series)
    nudged = data.observations.copy()
    nudged[5, data.metadata["observer_fields"].index("ball.distance")] += 0.5
    moved = variant(nudged, data.states)
    assert not np.array_equal(series["ball_distance"], moved["ball_distance"], equal_nan=True)
    phases = [p for _, p in phase_boundaries(data, 0)]
    assert phases == ["wait", "approach", "turn", "dribble", "kick", "after"]


# ------------------------------------------------------------------------------------- env
def test_env_demo_tells_a_successful_pass(capsys):
    """Seed 0: the passer kicks once and the pass is stopped at the receiver."""
    assert run("env", "--scenario", "pass", "--seed", "0") == 0
    out = capsys.readouterr().out
    assert out.count("ball_kicked by passer") == 1
    assert "ball_received" in out
    assert out.splitlines()[-1].startswith("success after")


@pytest.mark.parametrize("scenario", ["receive", "avoid", "mark", "clear"])
def test_env_demo_tells_each_suite_behaviour(scenario, capsys):
    """Seed 0 of each suite scenario ends in success, told in words."""
    assert run("env", "--scenario", scenario, "--seed", "0") == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith("success after")


def test_env_demo_gif_has_one_frame_per_state(tmp_path, capsys):
    """``--max-cycles 20 --gif``: the truncation is the outcome; the GIF has the 21 states."""
    out = tmp_path / "env.gif"
    assert run("env", "--scenario", "shoot", "--max-cycles", "20", "--gif", str(out)) == 0
    assert "no result after 1.00 s (20 steps)" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert gif.n_frames == 21


# ------------------------------------------------------------------------------ dispatcher
def test_msl_learn_prints_bad_input_as_one_line(tmp_path, capsys):
    """Through `learner.cli.main`: a missing data set gives exit status 2 and one stderr line
    naming the command and the file."""
    missing = tmp_path / "missing.npz"
    assert cli.main(["plot-demo", str(missing), "--out", str(tmp_path / "x.png")]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("msl-learn plot-demo: error: ") and str(missing) in line
