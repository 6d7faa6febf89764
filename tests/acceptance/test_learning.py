"""Learning from watching, end to end, with the package's targets, over recording seeds.

Each recording seed runs the main job as a user types it, ``msl-learn run --seed S --no-media``
(41 passes then 41 shots watched, default budgets), once per module; the tests read its run
folder. The default suite runs recording seed 3 (one of the seeds the learning defaults were
tuned on: 3, 7, 11). The slow-marked seeds 201, 203-205 and 986 were never used while tuning
(202, a report seed before, is a diagnosis seed since it exposed the result region's failure,
docs/method.md section 7; 986 was drawn at random to replace it); they are the report of
docs/results.md (``pytest -m slow tests/acceptance/test_learning.py``, about 20 minutes on 2
cores).

The floors are the package's targets (modules >= 90 of 100 random starts, integrated pass >= 85
of 100, shot >= 80 of 100); the measured numbers, and so the margins, are in docs/results.md.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from learner.act.modules import load_modules
from learner.act.repertoire import Repertoire
from learner.cli import main
from learner.discovery.spec import ModuleSpec
from learner.report.table_one import matches, recovered

TUNED = [3]
REPORTED = [201, 203, 204, 205, 986]
SEEDS = [*TUNED, *(pytest.param(s, marks=pytest.mark.slow) for s in REPORTED)]


@pytest.fixture(scope="module", params=SEEDS, ids=lambda s: f"seed{s}")
def run(request, tmp_path_factory) -> tuple[dict, Path]:
    """`msl-learn run --seed S --no-media`: its summary and its folder."""
    out = tmp_path_factory.mktemp("learning") / f"seed-{request.param}"
    assert main(["run", "--seed", str(request.param), "--no-media", "--out", str(out)]) == 0
    return json.loads((out / "summary.json").read_text()), out


def _specs(folder: Path, names: list[str]) -> list[ModuleSpec]:
    return [ModuleSpec.from_json((folder / "specs" / f"{n}.json").read_text()) for n in names]


def test_watching_passes_then_shots_finds_the_paper_modules(run) -> None:
    """Table I: the passes yield the paper's LM1 and LM2; the shots, watched with them learned,
    add only LM3 (no second approach)."""
    summary, folder = run
    for behavior in ("pass", "shoot"):
        found = summary["behaviors"][behavior]["discovery"]
        new, reused = _specs(folder, found["new"]), _specs(folder, found["existing"])
        assert recovered(behavior, new, reused), (behavior, found)
    (lm3,) = _specs(folder, summary["behaviors"]["shoot"]["discovery"]["new"])
    assert matches(lm3, "LM3")


def test_every_new_module_reaches_its_goal_in_90_of_100_random_starts(run) -> None:
    """Each module, after its training (stopped early at a confirmed 95 % curve point, or the
    budget's cap of 40,000 decisions), reaches its goal from 100 seeded random starts within
    its initiation set, within 8 s, at least 90 times."""
    summary, _ = run
    for behavior, part in summary["behaviors"].items():
        for name, evaluation in part["modules"].items():
            assert evaluation["episodes"] == 100
            assert evaluation["successes"] >= 90, (behavior, name, evaluation)


def test_the_integrated_pass_reaches_the_receiver_in_85_of_100(run) -> None:
    """The options hierarchy over the pass modules and the kicks gets the ball to the receiver
    (under its control) in at least 85 of 100 seeded scenario starts."""
    hierarchy = run[0]["behaviors"]["pass"]["hierarchy"]
    assert hierarchy["episodes"] == 100
    assert hierarchy["successes"] >= 85, hierarchy


def test_the_integrated_shot_scores_in_80_of_100(run) -> None:
    """The shot's hierarchy, over the pass modules it reuses, LM3 and the kicks, scores in at
    least 80 of 100 seeded scenario starts."""
    hierarchy = run[0]["behaviors"]["shoot"]["hierarchy"]
    assert hierarchy["episodes"] == 100
    assert hierarchy["successes"] >= 80, hierarchy


def test_learned_modules_round_trip_through_the_repertoire(run) -> None:
    """Every stored module reloads with its spec unchanged and a finite value range."""
    _, folder = run
    modules = load_modules(Repertoire(folder / "repertoire"))
    assert [m.spec.name for m in modules] == ["LM1", "LM2", "LM3"]
    for module in modules:
        text = module.spec.to_json()  # starts hold NaN (unseen variables), != itself
        assert ModuleSpec.from_json(text).to_json() == text
        assert np.isfinite(module.stats.value_range).all()
