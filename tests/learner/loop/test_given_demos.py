"""``msl-learn run --demos``: given demonstrations are copied into the run folder and watched
instead of recorded; a wrong file is refused by name before anything is written or learned."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from demonstrators import record
from learner.cli import main


@pytest.fixture(scope="module")
def sets(tmp_path_factory) -> dict[str, Path]:
    """Four passes and three shots, recorded with seeds the run would not use."""
    root = tmp_path_factory.mktemp("given")
    return {
        "pass": record("pass", 4, seed=11).save(root / "pass.npz"),
        "shoot": record("shoot", 3, seed=12).save(root / "shoot.npz"),
    }


def _error(capsys) -> str:
    lines = [x for x in capsys.readouterr().err.splitlines() if x.strip()]
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize("as_folder", [True, False], ids=["folder", "files"])
def test_the_given_sets_are_copied_and_watched(sets, tmp_path, as_folder) -> None:
    """A folder or a list of files: each behaviour's set is in the run folder byte for byte
    (not the 41 that recording would make), and the discovery watched all its episodes."""
    demos = str(sets["pass"].parent) if as_folder else f"{sets['shoot']},{sets['pass']}"
    out = tmp_path / "run"
    argv = ["run", "--quick", "--out", str(out), "--demos", demos, "--stop-after", "discover"]
    assert main(argv) == 0
    for behavior, given in sets.items():
        assert (out / "demos" / f"{behavior}.npz").read_bytes() == given.read_bytes()
    online = json.loads((out / "discovery" / "pass.json").read_text())["online"]
    assert [d["episode"] for d in online] == [1, 2, 3, 4]
    assert json.loads((out / "config.json").read_text())["demos"] == demos


def _refused(argv: list[str], out: Path, capsys) -> str:
    assert main(["run", "--quick", "--out", str(out), *argv]) == 2
    assert not out.exists()
    return _error(capsys)


def test_a_file_named_after_another_behaviour_is_refused_by_name(sets, tmp_path, capsys) -> None:
    folder = tmp_path / "demos"
    folder.mkdir()
    shutil.copy(sets["pass"], folder / "shoot.npz")
    shutil.copy(sets["pass"], folder / "pass.npz")
    line = _refused(["--demos", str(folder)], tmp_path / "run", capsys)
    assert f"{folder / 'shoot.npz'} shows 'pass', not the 'shoot' its name says" in line


def test_a_set_of_a_behaviour_the_run_does_not_watch_is_refused(sets, tmp_path, capsys) -> None:
    argv = ["--demos", f"{sets['pass']},{sets['shoot']}", "--behaviors", "pass"]
    line = _refused(argv, tmp_path / "run", capsys)
    assert f"{sets['shoot']} shows 'shoot', which this run does not watch" in line


def test_a_behaviour_without_a_set_is_refused(sets, tmp_path, capsys) -> None:
    line = _refused(["--demos", str(sets["pass"])], tmp_path / "run", capsys)
    assert "hold no 'shoot' demonstrations" in line


def test_a_file_that_is_not_a_data_set_is_refused_by_name(sets, tmp_path, capsys) -> None:
    bad = tmp_path / "shoot.npz"
    bad.write_bytes(b"not a zip")
    line = _refused(["--demos", f"{sets['pass']},{bad}"], tmp_path / "run", capsys)
    assert str(bad) in line and "not a readable .npz file" in line


def test_demos_and_a_demonstrator_exclude_each_other(sets, tmp_path, capsys) -> None:
    argv = ["--demos", str(sets["pass"]), "--demonstrator", "pass", "--behaviors", "pass"]
    assert "exclude each other" in _refused(argv, tmp_path / "run", capsys)
