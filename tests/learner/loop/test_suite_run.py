"""The loop over the whole behaviour suite in one run (short profile: 12 demonstrations per
behaviour, tiny budgets): every behaviour is watched with everything learned before it, only
its new modules are trained, and it is integrated (with the behaviours before it whose result
its demonstrations entered as options) and reported. What is checked is the repertoire's
growth, not success, so the budgets are below even `--quick`'s (231 s -> 119 s alone, the
same modules discovered)."""

from __future__ import annotations

import json

from learner.cli import main
from learner.loop import RunConfig, RunFolder

SUITE = ("pass", "shoot", "receive", "avoid", "mark", "clear")
TRIALS = 5
TINY = {
    "eval_trials": TRIALS,
    "dqn.frames": 1000,
    "hierarchy.episodes": 8,
    "hierarchy.episode_time_limit": 8,
}


def test_six_behaviours_in_one_run_grow_one_repertoire(tmp_path) -> None:
    out = tmp_path / "suite"
    argv = ["run", "--quick", "--no-media", "--behaviors", ",".join(SUITE), "--out", str(out)]
    argv += [arg for key, value in TINY.items() for arg in ("--set", f"{key}={value}")]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary["behaviors"]) == list(SUITE)
    learned: list[str] = []
    stopped_early = 0
    threshold = RunConfig().hierarchy.behavior_options
    for index, (behavior, entry) in enumerate(summary["behaviors"].items()):
        found = entry["discovery"]
        assert found["existing"] == learned, behavior  # everything learned before it
        assert not set(found["new"]) & set(learned)  # nothing learned twice
        assert set(entry["modules"]) == set(found["new"])  # only the new ones trained
        if learned:
            share = found["attention_share"]
            assert share is None or 0 <= share["after"] <= share["before"] <= 1
        assert entry["hierarchy"]["episodes"] == TRIALS, behavior
        assert entry["training_env_steps"] > 0
        entered = found["behaviors_entered"]
        assert list(entered) == [b.upper() for b in SUITE[:index]], behavior
        offered = [name for name, s in entered.items() if s >= threshold]
        assert entry["behavior_options"] == offered, behavior
        stored = RunFolder(out).hierarchy(behavior)
        assert [o for o in stored["options"] if o in entered] == offered, behavior
        gave_up = stored["stats"]["never_reached"]  # no attempt reached its result
        assert ("hierarchy_stopped_because" in entry) == gave_up, behavior
        stopped_early += gave_up
        learned += found["new"]
    report = (out / "report.md").read_text()
    assert all(f"## {behavior}" in report for behavior in SUITE)
    assert report.count("The hierarchy stopped early") == stopped_early
