"""The learner's commands through `learner.cli.main`: ``discover`` on a small recorded set,
``train-module`` into a repertoire, ``show``, ``render-module``, and bad input as exit status 2
with one stderr line naming the problem."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from PIL import Image

from demonstrators import record
from learner import cli
from learner.act.repertoire import Repertoire
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.loop.config import RunConfig
from learner.observe.features import FEATURES

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def passes(tmp_path_factory):
    """Six passes (seed 0) saved as a data set."""
    path = tmp_path_factory.mktemp("demos") / "pass.npz"
    record("pass", 6, seed=0).save(path)
    return path


@pytest.fixture(scope="module")
def discovered(passes, tmp_path_factory):
    out = tmp_path_factory.mktemp("discover")
    code = cli.main(["discover", str(passes), "--out", str(out)])
    return code, out


def test_discover_writes_specs_result_report_and_figures(discovered) -> None:
    """Exit 0; at least one module spec LM<k>.json and the result, both valid specs of the
    'pass' behaviour made from 6 demonstrations, each module saying whether its goal is one to
    rest in (as the loop's do, so `train-module` practises the same goal); discovery.json logs
    the online decision after each of the 6 episodes; the two figures are PNG images of at least
    400 x 200 pixels."""
    code, out = discovered
    assert code == 0
    specs = sorted(out.glob("LM*.json"))
    assert specs, sorted(p.name for p in out.iterdir())
    for path in [*specs, out / "result.json"]:
        spec = ModuleSpec.from_json(path.read_text())
        assert spec.behavior == "pass" and spec.episodes == 6
        if path in specs:
            assert spec.provenance["rest_speed"] in (None, RunConfig().watch.motion.speed)
    report = json.loads((out / "discovery.json").read_text())
    assert [d["episode"] for d in report["online"]] == [1, 2, 3, 4, 5, 6]
    assert len(report["rounds"]) >= len(specs)
    assert 1 <= report["stable_since_episode"] <= 6
    assert "ball_speed" not in report["candidates"]
    for name in ("attention.png", "information.png"):
        with Image.open(out / name) as image:
            assert image.format == "PNG"
            assert image.size[0] >= 400 and image.size[1] >= 200


def test_score_of_a_discover_folder_equals_the_score_discover_wrote(discovered, capsys) -> None:
    """`score DIR` on the discover folder: the data set it names, the same recall and precision
    as discovery.json's score, one printed line, score.json written."""
    _, out = discovered
    capsys.readouterr()
    assert cli.main(["score", str(out)]) == 0
    printed = capsys.readouterr().out.strip().splitlines()
    written = json.loads((out / "score.json").read_text())["discovery"]
    report = json.loads((out / "discovery.json").read_text())["score"]
    assert written == report and 0 <= written["recall"] <= 1
    assert len(printed) == 1 and printed[0].startswith(f"recall {written['recall']:.2f}")
    assert {g["phase"] for g in written["subgoals"]} == {"approach", "turn"}


def test_score_of_a_run_folder_scores_every_watched_behaviour(discovered, passes, tmp_path) -> None:
    """A run folder's layout (demos/, specs/, discovery/): each watched behaviour's new modules
    against its demonstrations; the modules it names as existing count for recall."""
    _, out = discovered
    run = tmp_path / "run"
    (run / "demos").mkdir(parents=True)
    (run / "specs").mkdir()
    (run / "discovery").mkdir()
    (run / "demos" / "pass.npz").write_bytes(passes.read_bytes())
    names = [p.stem for p in sorted(out.glob("LM*.json"))]
    for name in names:
        (run / "specs" / f"{name}.json").write_text((out / f"{name}.json").read_text())
    watched = {"new": names[1:], "existing": names[:1]}
    (run / "discovery" / "pass.json").write_text(json.dumps(watched))
    assert cli.main(["score", str(run)]) == 0
    score = json.loads((run / "score.json").read_text())["pass"]
    assert [m["module"] for m in score["modules"]] == names[1:]
    whole = json.loads((out / "discovery.json").read_text())["score"]
    assert score["recall"] == whole["recall"]  # the reused module still recovers its sub-goal


def test_score_of_a_folder_that_is_neither_is_one_line(tmp_path, capsys) -> None:
    assert cli.main(["score", str(tmp_path)]) == 2
    assert "neither a run folder" in one_error_line(capsys, "score")


def approach_spec() -> ModuleSpec:
    """Reach the ball from one observed start 1.5 m away (a render shows a real attempt)."""
    start = np.full(len(FEATURES), np.nan)
    start[FEATURES.index("ball_distance")] = 1.5
    start[FEATURES.index("ball_angle")] = 0.4
    return ModuleSpec(
        "LM1",
        (
            VariableGoal("ball_distance", "reach", 0.05, 0.1, 1.0),
            VariableGoal("ball_angle", "reach", 0.0, 0.2, 0.5),
        ),
        behavior="pass",
        provenance={"starts": [start.tolist()]},
    )


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """`train-module` with 256 frames and 2 evaluation trials into a fresh repertoire."""
    root = tmp_path_factory.mktemp("run")
    spec_path = root / "LM1.json"
    spec_path.write_text(approach_spec().to_json())
    repertoire = root / "repertoire"
    code = cli.main(
        [
            *("train-module", str(spec_path), "--repertoire", str(repertoire)),
            *("--frames", "256", "--trials", "2"),
        ]
    )
    return code, repertoire


def test_train_module_writes_a_module_into_the_repertoire(trained) -> None:
    """Exit 0; the repertoire lists LM1 with the spec as given, 256 frames of practice and a
    2-trial evaluation."""
    code, root = trained
    assert code == 0
    repertoire = Repertoire(root)
    assert repertoire.names() == ["LM1"]
    assert repertoire.spec("LM1").to_json() == approach_spec().to_json()  # NaN starts: by text
    stats = repertoire.stats("LM1")
    assert stats["frames"] == 256
    assert stats["evaluation"]["episodes"] == 2
    assert 0 <= stats["evaluation"]["successes"] <= 2
    assert repertoire.network_info("LM1")["kind"] == "mlp"


def test_show_lists_the_module(trained, capsys) -> None:
    """`show` prints a header and one line for LM1: kind, behaviour, successes k/2, goal."""
    _, root = trained
    capsys.readouterr()
    assert cli.main(["show", str(root)]) == 0
    header, line = capsys.readouterr().out.strip().splitlines()
    assert header.split()[:4] == ["module", "kind", "behaviour", "success"]
    fields = line.split()
    assert fields[:3] == ["LM1", "mlp", "pass"]
    assert fields[3].endswith("/2")
    assert "ball_distance" in line and "ball_angle" in line


def test_show_finds_the_repertoire_inside_a_run_folder(trained, capsys) -> None:
    _, root = trained
    capsys.readouterr()
    assert cli.main(["show", str(root.parent)]) == 0
    assert "LM1" in capsys.readouterr().out


def test_render_module_writes_an_animated_gif(trained, tmp_path, capsys) -> None:
    """A GIF of more than one frame (an attempt from the observed start), reported on stdout
    with its frame count."""
    _, root = trained
    out = tmp_path / "lm1.gif"
    capsys.readouterr()
    assert cli.main(["render-module", str(root), "LM1", "--out", str(out)]) == 0
    with Image.open(out) as gif:
        frames = gif.n_frames
        assert gif.format == "GIF"
    assert frames > 1
    assert f"({frames} frames)" in capsys.readouterr().out


# --- bad input -------------------------------------------------------------------------------


def one_error_line(capsys, command: str) -> str:
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"msl-learn {command}: error: ")
    return line


def test_discover_on_a_missing_file_is_one_line(tmp_path, capsys) -> None:
    missing = tmp_path / "missing.npz"
    assert cli.main(["discover", str(missing), "--out", str(tmp_path / "o")]) == 2
    assert str(missing) in one_error_line(capsys, "discover")


def test_discover_on_a_file_that_is_not_a_data_set_is_one_line(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file")
    assert cli.main(["discover", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert str(bad) in one_error_line(capsys, "discover")


def test_train_module_on_a_missing_or_broken_spec_is_one_line(tmp_path, capsys) -> None:
    missing = tmp_path / "LM7.json"
    rep = str(tmp_path / "rep")
    assert cli.main(["train-module", str(missing), "--repertoire", rep, "--frames", "64"]) == 2
    assert str(missing) in one_error_line(capsys, "train-module")
    broken = tmp_path / "broken.json"
    broken.write_text('{"spec_version": 7}')
    assert cli.main(["train-module", str(broken), "--repertoire", rep, "--frames", "64"]) == 2
    assert "version 7" in one_error_line(capsys, "train-module")
    assert not (tmp_path / "rep" / "repertoire.json").exists()


def test_render_module_of_an_unknown_module_is_one_line(trained, tmp_path, capsys) -> None:
    _, root = trained
    out = tmp_path / "x.gif"
    assert cli.main(["render-module", str(root), "LM9", "--out", str(out)]) == 2
    line = one_error_line(capsys, "render-module")
    assert "'LM9'" in line and "LM1" in line
    assert not out.exists()


def test_show_of_a_folder_without_a_repertoire_is_one_line(tmp_path, capsys) -> None:
    assert cli.main(["show", str(tmp_path)]) == 2
    assert str(tmp_path) in one_error_line(capsys, "show")
