"""The sweep file: what a sweep writes is what the report reads, and repeats (runs differing
only in their seed) are pooled with each metric's count, mean, spread and range."""

from __future__ import annotations

import json
import math

import pytest

from learner.loop.sweep import Sweep, SweepRun, aggregate, read_sweep, write_sweep

RUNS = [
    SweepRun("t0.2-s0", {"seed": 0, "watch.threshold": 0.2}, {"pass.integrated": 0.8, "x": 1}),
    SweepRun("t0.2-s1", {"seed": 1, "watch.threshold": 0.2}, {"pass.integrated": 0.9, "x": None}),
    SweepRun("t0.2-s2", {"seed": 2, "watch.threshold": 0.2}, {"pass.integrated": 1.0, "x": 3}),
    SweepRun("t0.3-s0", {"seed": 0, "watch.threshold": 0.3}, {"pass.integrated": 0.5}),
]


def test_a_written_sweep_reads_back_and_pools_its_repeats(tmp_path) -> None:
    path = tmp_path / "sweep.json"
    write_sweep(path, Sweep(RUNS, "thresholds"))
    sweep = read_sweep(path)
    assert sweep.runs == RUNS and sweep.description == "thresholds"
    assert sweep.varied == ["seed", "watch.threshold"]
    assert sweep.metric_names == ["pass.integrated", "x"]
    first, second = aggregate(sweep)
    assert first.settings == {"watch.threshold": 0.2}
    assert first.runs == ["t0.2-s0", "t0.2-s1", "t0.2-s2"]
    rate = first.metrics["pass.integrated"]
    assert (rate.n, rate.low, rate.high) == (3, 0.8, 1.0)
    assert math.isclose(rate.mean, 0.9) and math.isclose(rate.sd, 0.1)
    assert first.metrics["x"].n == 2 and first.metrics["x"].mean == 2  # None: not measured
    assert second.settings == {"watch.threshold": 0.3} and second.metrics["pass.integrated"].n == 1
    assert second.metrics["pass.integrated"].sd == 0.0 and "x" not in second.metrics


@pytest.mark.parametrize(
    ("content", "fault"),
    [
        ("{", "not JSON"),
        (json.dumps({"format": "other"}), "is not a 'msl-sweep' file"),
        (json.dumps({"format": "msl-sweep", "format_version": 9, "runs": []}), "version 9"),
        (json.dumps({"format": "msl-sweep", "format_version": 1, "runs": []}), "lists no runs"),
        (
            json.dumps(
                {
                    "format": "msl-sweep",
                    "format_version": 1,
                    "runs": [{"folder": "a", "settings": {}, "metrics": {"m": "high"}}],
                }
            ),
            "run 0 (a) has a metric that is not a number: ['m']",
        ),
    ],
    ids=["not-json", "foreign", "version", "empty", "bad-metric"],
)
def test_a_file_that_is_not_a_sweep_is_named(tmp_path, content: str, fault: str) -> None:
    path = tmp_path / "sweep.json"
    path.write_text(content)
    with pytest.raises(ValueError, match=r"sweep\.json") as err:
        read_sweep(path)
    assert fault in str(err.value)
