"""Every loader and option answers in one line: bad files, bad settings and bugs alike.

Each case goes through `learner.cli.main` as a user's shell would: exit status 2 and one stderr
line naming the file or value for what the user can mend, exit status 1 and one line saying
how to see the traceback for a bug, and nothing written that was not asked for.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch

from learner import cli
from learner.act.hierarchy import Hierarchy, save_hierarchy
from learner.act.modules import BehaviorModule, _mlp
from learner.act.options import HierarchyConfig, OptionsTask
from learner.act.repertoire import Repertoire
from learner.discovery.spec import ModuleSpec, VariableGoal

APPROACH = ModuleSpec(
    "LM1",
    (
        VariableGoal("ball_distance", "reach", 0.04, 0.05, 1.0),
        VariableGoal("ball_angle", "reach", 0.0, 0.17, 0.6),
    ),
    behavior="pass",
)
RESULT = ModuleSpec("result", (VariableGoal("ball_goal_distance", "reach", 0.4, 0.4, 3.0),))


def one_line(capsys, command: str, kind: str = "error") -> str:
    """The one line of stderr (a progress bar aside)."""
    lines = capsys.readouterr().err.replace("\r", "\n").strip().splitlines()
    (line,) = [x for x in lines if x.strip() and "it/s]" not in x and "?it/s" not in x]
    assert line.startswith(f"msl-learn {command}: {kind}: "), line
    return line


@pytest.fixture
def repertoire_with_hierarchy(tmp_path: Path) -> Path:
    """A repertoire holding one (untrained) module and a hierarchy over it."""
    torch.manual_seed(0)
    module = BehaviorModule(APPROACH, _mlp(APPROACH, (8,)))
    repertoire = Repertoire(tmp_path / "rep")
    from learner.act.modules import save_module

    save_module(repertoire, module)
    task = OptionsTask([module], RESULT, "shoot", HierarchyConfig())
    save_hierarchy(repertoire, "SHOOT", Hierarchy(task), RESULT, {}, {})
    task.soccer.close()
    return repertoire.root


def test_a_corrupt_training_checkpoint_is_named(tmp_path: Path, capsys) -> None:
    spec = tmp_path / "LM1.json"
    spec.write_text(APPROACH.to_json())
    checkpoint = tmp_path / "LM1.pt"
    checkpoint.write_bytes(b"\x00 not a torch file")
    argv = ["train-module", str(spec), "--repertoire", str(tmp_path / "rep")]
    assert cli.main([*argv, "--checkpoint", str(checkpoint), "--frames", "64"]) == 2
    assert str(checkpoint) in one_line(capsys, "train-module")
    assert not (tmp_path / "rep" / "repertoire.json").exists()


@pytest.mark.parametrize(
    "damage",
    [lambda info: {k: v for k, v in info.items() if k != "options"}, lambda info: "[1, 2"],
    ids=["field-missing", "not-json"],
)
def test_a_damaged_hierarchy_network_json_is_named(
    damage, repertoire_with_hierarchy: Path, tmp_path: Path, capsys
) -> None:
    folder = Repertoire(repertoire_with_hierarchy).folder("SHOOT")
    info = json.loads((folder / "network.json").read_text())
    damaged = damage(info)
    (folder / "network.json").write_text(
        damaged if isinstance(damaged, str) else json.dumps(damaged)
    )
    out = tmp_path / "shoot.gif"
    assert (
        cli.main(["render-module", str(repertoire_with_hierarchy), "SHOOT", "--out", str(out)]) == 2
    )
    assert "network.json" in one_line(capsys, "render-module")
    assert not out.exists()


def test_resuming_a_folder_that_holds_no_run_is_one_line(tmp_path: Path, capsys) -> None:
    assert cli.main(["run", "--resume", str(tmp_path / "nowhere")]) == 2
    assert "config.json is missing" in one_line(capsys, "run")


@pytest.mark.parametrize("name", ["config.json", "state.json", "summary.json"])
def test_resuming_a_run_with_a_damaged_json_names_it(name: str, tmp_path: Path, capsys) -> None:
    from learner.loop import RunConfig

    run = tmp_path / "run"
    run.mkdir()
    (run / "config.json").write_text(json.dumps(RunConfig.quick().to_dict()))
    (run / "state.json").write_text(json.dumps({"done": []}))
    (run / "summary.json").write_text(json.dumps({"behaviors": {}}))
    (run / name).write_text('{"truncated": ')
    assert cli.main(["run", "--resume", str(run)]) == 2
    assert f"{run / name} is damaged" in one_line(capsys, "run")
    assert not (run / "demos").exists()


def test_a_malformed_toml_names_the_file(tmp_path: Path, capsys) -> None:
    toml = tmp_path / "run.toml"
    toml.write_text("[dqn]\nframes = = 3\n")
    assert cli.main(["run", "--config", str(toml), "--out", str(tmp_path / "run")]) == 2
    assert f"{toml} is not valid TOML" in one_line(capsys, "run")
    assert not (tmp_path / "run").exists()


def test_an_unknown_setting_in_a_toml_is_named(tmp_path: Path, capsys) -> None:
    toml = tmp_path / "run.toml"
    toml.write_text("[dqn]\nfraems = 3\n")
    assert cli.main(["run", "--config", str(toml), "--out", str(tmp_path / "run")]) == 2
    assert "'dqn.fraems'" in one_line(capsys, "run")


@pytest.mark.parametrize("behaviors", ["dribbel", "pass,dribbel"])
def test_an_unknown_behaviour_is_refused_before_anything_is_learned(
    behaviors: str, tmp_path: Path, capsys
) -> None:
    out = tmp_path / "run"
    assert cli.main(["run", "--quick", "--behaviors", behaviors, "--out", str(out)]) == 2
    assert "unknown behaviour 'dribbel'" in one_line(capsys, "run")
    assert not out.exists()


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--set", "dqn.frames=abc"], "dqn.frames must be an integer, got 'abc'"),
        (["--set", "seed=-3"], "seed must be a non-negative int, got -3"),
    ],
    ids=["wrong-kind", "negative-seed"],
)
def test_a_bad_value_is_named_before_anything_is_recorded(
    argv: list[str], named: str, tmp_path: Path, capsys
) -> None:
    """A value of the wrong kind says which and what was given, instead of failing deep inside
    (a comparison of a string with an int; numpy's "expected non-negative integer")."""
    out = tmp_path / "run"
    assert cli.main(["run", "--quick", *argv, "--out", str(out)]) == 2
    assert named in one_line(capsys, "run")
    assert not out.exists()


@pytest.mark.parametrize("command", ["run", "observe", "train-module", "env", "teach"])
def test_a_negative_seed_flag_is_named_by_the_parser(command: str, capsys) -> None:
    with pytest.raises(SystemExit) as exit_:
        cli.main([command, "--seed", "-3"])
    assert exit_.value.code == 2
    assert "a seed is a non-negative integer, got '-3'" in capsys.readouterr().err


def test_discover_refuses_an_episode_out_of_range_before_writing(tmp_path: Path, capsys) -> None:
    from demonstrators import record

    demos = tmp_path / "pass.npz"
    record("pass", 2, seed=0, max_cycles=30).save(demos)
    out = tmp_path / "found"
    assert cli.main(["discover", str(demos), "--out", str(out), "--episode", "2"]) == 2
    assert "--episode 2 out of range 0..1" in one_line(capsys, "discover")
    assert not out.exists()


def test_a_bug_inside_the_library_is_one_line_and_debug_shows_it(
    tmp_path: Path, capsys, monkeypatch
) -> None:
    """An exception the CLI cannot explain (here a TypeError from deep inside `show`) is one
    line saying how to see it; ``--debug`` lets it through with its traceback."""
    (tmp_path / "repertoire.json").write_text("{}")

    def broken(self):
        raise TypeError("unsupported operand type(s) for +: 'int' and 'str'")

    monkeypatch.setattr(Repertoire, "names", broken)
    assert cli.main(["show", str(tmp_path)]) == 1
    line = one_line(capsys, "show", "internal error")
    assert "TypeError: unsupported operand" in line and "--debug" in line
    with pytest.raises(TypeError, match="unsupported operand"):
        cli.main(["--debug", "show", str(tmp_path)])
