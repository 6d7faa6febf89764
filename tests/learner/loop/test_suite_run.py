"""The loop over the whole behaviour suite in one run (short profile: 12 demonstrations per
behaviour, tiny budgets): every behaviour is watched with everything learned before it, only
its new modules are trained, and it is integrated (with the behaviours before it whose result
its demonstrations entered as options) and reported. What is checked is the repertoire's
growth, not success, so the budgets are below even `--quick`'s (231 s -> 119 s alone, the
same modules discovered)."""

from __future__ import annotations

import json

import numpy as np

from learner.act.observed_kicks import kick_options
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
    module_threshold = RunConfig().hierarchy.module_options
    modules_left_out = kickless = 0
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
        used = found["modules_entered"]  # the modules learned before, as the behaviours
        assert list(used) == learned, behavior
        modules = found["new"] + [name for name in learned if used[name] >= module_threshold]
        assert sorted(entry["module_options"]) == sorted(modules), behavior
        assert [o for o in stored["options"] if o in learned + found["new"]] == [
            name for name in learned + found["new"] if name in modules
        ], behavior
        modules_left_out += len(learned) - (len(modules) - len(found["new"]))
        seen = RunFolder(out).discovery(behavior)["kick_powers_seen"]
        kicks = kick_options(np.asarray(seen), RunConfig().hierarchy.kick_powers)
        assert entry["kick_options"] == list(kicks), behavior
        assert [o for o in stored["options"] if o.startswith("kick@")] == [
            f"kick@{p:.2f}" for p in kicks
        ], behavior
        kickless += not kicks
        gave_up = stored["stats"]["never_reached"]  # no attempt reached its result
        assert ("hierarchy_stopped_because" in entry) == gave_up, behavior
        stopped_early += gave_up
        learned += found["new"]
    assert modules_left_out > 0  # the rule did leave modules out of some hierarchy
    assert 0 < kickless < len(SUITE)  # some behaviours kick, some (avoid, mark) never do
    report = (out / "report.md").read_text()
    assert report.count("module options of this hierarchy") == len(SUITE) - 1
    assert report.count("kick options of this hierarchy") == len(SUITE)
    assert all(f"## {behavior}" in report for behavior in SUITE)
    assert report.count("The hierarchy stopped early") == stopped_early
