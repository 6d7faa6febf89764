"""The user's path to a module, end to end: `msl-learn observe`, `msl-learn discover`, then
`msl-learn train-module` on each spec (random starts only, no observed starts, default budget),
over the recording seeds of `tests/acceptance/test_learning.py` (its own file so that the test
suite's workers run it beside that file's full loop)."""

from __future__ import annotations

import pytest

from learner.act.repertoire import Repertoire
from learner.cli import main

from .test_learning import SEEDS


@pytest.mark.parametrize("seed", SEEDS, ids=lambda s: f"seed{s}")
def test_the_users_path_trains_every_discovered_pass_module_to_90(seed, tmp_path) -> None:
    """`msl-learn observe` + `msl-learn discover` + `msl-learn train-module` (random starts
    only, no observed starts, default budget): each module the passes yield reaches its goal in
    at least 90 of 100 seeded random starts."""
    demos, found, repertoire = tmp_path / "pass.npz", tmp_path / "found", tmp_path / "rep"
    observe = ["observe", "--behavior", "pass", "--seed", str(seed), "--out", str(demos)]
    assert main(observe) == 0
    assert main(["discover", str(demos), "--out", str(found)]) == 0
    specs = sorted(found.glob("LM*.json"))
    assert len(specs) == 2, specs
    for k, spec in enumerate(specs):
        train = ["train-module", str(spec), "--repertoire", str(repertoire), "--seed", str(k)]
        assert main(train) == 0
    for name in Repertoire(repertoire).module_names():
        evaluation = Repertoire(repertoire).stats(name)["evaluation"]
        assert evaluation["episodes"] == 100
        assert evaluation["successes"] >= 90, (name, evaluation)
