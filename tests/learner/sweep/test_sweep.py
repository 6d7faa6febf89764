"""``msl-learn sweep`` on a local Ray cluster of 2 CPUs: a tiny discovery-only sweep (2 seeds x 2
demonstration counts of 2 passes or 3), its aggregate checked against the runs' own files, a
re-run that skips every finished run, and the refusals (a bad grid, a folder of other
settings, Ray missing)."""

from __future__ import annotations

import json
import math

import pytest

from learner import cli
from learner.loop.storage import RunFolder
from learner.loop.sweep import aggregate, read_sweep
from learner.report.table_one import recovered

pytest.importorskip("ray")

ARGS = ["--quick", "--stop-after", "discover", "--behaviors", "pass", "--cpus", "2"]


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    argv = ["sweep", "--out", str(out), "--seeds", "0-1", "--grid", "episodes=2,3", *ARGS]
    assert cli.main(argv) == 0
    return out


def test_every_run_has_its_folder_and_the_aggregate_pools_the_seeds(swept) -> None:
    """Four run folders named by their settings, each a complete discovery-only run; sweep.json
    holds their metrics exactly as each run's metrics.json; the aggregate has one group per
    demonstration count, whose means are the two seeds' means."""
    sweep = read_sweep(swept / "sweep.json")
    folders = [r.folder for r in sweep.runs]
    assert folders == [f"episodes-{n}__seed-{s}" for n in (2, 3) for s in (0, 1)]
    for run in sweep.runs:
        assert run.metrics == json.loads((swept / run.folder / "metrics.json").read_text())
        assert run.settings == {"episodes": int(run.folder[9]), "seed": int(run.folder[-1])}
    groups = aggregate(sweep)
    assert [g.settings for g in groups] == [{"episodes": 2}, {"episodes": 3}]
    for group in groups:
        members = [r for r in sweep.runs if r.folder in group.runs]
        for name, stat in group.metrics.items():
            values = [r.metrics[name] for r in members]
            assert stat.n == 2 and math.isclose(stat.mean, sum(values) / 2)
    for name in ("sweep.md", "sweep_episodes.png", "report.html"):
        assert (swept / name).stat().st_size > 100


def test_the_metrics_are_the_runs_own_numbers(swept) -> None:
    """Per run: the wall time of its summary, the segmentation F1 and discovery score of its
    discovery file, Table I from its specs; nothing trained (discovery only)."""
    for run in read_sweep(swept / "sweep.json").runs:
        folder = RunFolder(swept / run.folder)
        summary, disc = folder.read_json("summary.json"), folder.discovery("pass")
        assert run.metrics["wall"] == round(summary["seconds"], 1)
        assert run.metrics["pass.segmentation_f1"] == disc["segmentation"]["f1"]
        assert run.metrics["pass.recall"] == disc["score"]["recall"]
        specs = [folder.read_spec(n) for n in disc["new"]]
        assert run.metrics["pass.table_one"] == float(recovered("pass", specs, []))
        assert run.metrics["pass.integrated"] is None and run.metrics["pass.env_steps"] is None
        assert summary["behaviors"]["pass"]["stopped_after"] == "discover"


def test_a_re_run_skips_every_finished_run(swept, capsys) -> None:
    """The same sweep again: the same metrics, no run folder touched (their metrics files keep
    their modification times)."""
    stamps = {p: p.stat().st_mtime_ns for p in swept.glob("*/metrics.json")}
    before = read_sweep(swept / "sweep.json").runs
    argv = ["sweep", "--out", str(swept), "--seeds", "0-1", "--grid", "episodes=2,3", *ARGS]
    assert cli.main(argv) == 0
    assert read_sweep(swept / "sweep.json").runs == before
    assert {p: p.stat().st_mtime_ns for p in swept.glob("*/metrics.json")} == stamps


def test_refusals_are_one_line_before_anything_runs(swept, tmp_path, capsys, monkeypatch) -> None:
    """An unknown grid field and a malformed grid fail naming them; the sweep folder of another
    profile (no --quick) is refused naming the run folder; without Ray, one line says how to
    install it. Nothing is written in any case."""
    for grid, fault in (("dqn.framez=1,2", "framez"), ("episodes", "KEY=V1,V2")):
        argv = ["sweep", "--out", str(tmp_path / "x"), "--grid", grid, *ARGS]
        assert cli.main(argv) == 2
        assert fault in capsys.readouterr().err
    other = ["sweep", "--out", str(swept), "--seeds", "0", "--grid", "episodes=3"]
    assert cli.main([*other, "--stop-after", "discover", "--behaviors", "pass"]) == 2
    assert "episodes-3__seed-0 holds a run of other settings" in capsys.readouterr().err
    monkeypatch.setattr("importlib.util.find_spec", lambda name: None)
    assert cli.main(["sweep", "--out", str(tmp_path / "y"), *ARGS]) == 2
    assert 'pip install -e ".[distributed]"' in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()
