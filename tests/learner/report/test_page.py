"""``report.html`` without a browser: one self-contained file whose data are the run folder's own
(the recorded true states, the watched attention), compact, and linking only to files the run
holds. A discovery-only quick run (12 passes, 12 shots) is enough: nothing here needs training."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from demonstrators import DemonstrationSet
from learner.cli import main
from learner.report.page_data import CENTI, MILLI, STATE_STRIDE


@pytest.fixture(scope="module")
def seen(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("runs") / "seen"
    assert main(["run", "--quick", "--out", str(out), "--stop-after", "discover"]) == 0
    return out


def page_json(html: str) -> dict:
    """The data block of a report page."""
    match = re.search(r'<script type="application/json" id="run-data">(.*?)</script>', html, re.S)
    assert match, "no data block"
    return json.loads(match.group(1))


def test_the_page_is_one_file_that_asks_for_nothing_outside_the_run(seen: Path) -> None:
    """No address of any host, no external script or style sheet; every image it links to is a
    file of the run folder; 12 + 12 episodes make less than 200 kB."""
    html = (seen / "report.html").read_text()
    assert not re.search(r"(https?:)?//[a-z0-9.-]+\.[a-z]{2,}/", html, re.I)
    assert not re.search(r"<(script|link|img)[^>]+(src|href)=[\"'](?!data:)", html)
    data = page_json(html)
    links = [p for b in data["behaviors"] for p in b["media"] + b["figures"]]
    assert links and all((seen / p).is_file() for p in links)
    assert len(html.encode()) < 200_000


def test_the_player_gets_the_recorded_states_and_the_watched_attention(seen: Path) -> None:
    """Every episode of each behaviour is there with its length; its stored states are the true
    states every STATE_STRIDE samples to the centimetre; A, A_hat and the remarkable samples are
    those of watch/<behavior>.npz (A to a thousandth); the passer's phase boundaries are its
    recorded ones."""
    data = page_json((seen / "report.html").read_text())
    assert [b["name"] for b in data["behaviors"]] == ["pass", "shoot"]
    for behavior in data["behaviors"]:
        name = behavior["name"]
        demos = DemonstrationSet.load(seen / "demos" / f"{name}.npz")
        assert len(behavior["episodes"]) == demos.n_episodes == 12
        fields = demos.metadata["state_fields"]
        columns = [
            fields.index(f"{a}.{k}")
            for a in ("passer", "receiver", "observer")
            for k in ("x", "y", "heading")
        ] + [fields.index("ball.x"), fields.index("ball.y")]
        with np.load(seen / "watch" / f"{name}.npz") as watched:
            for i, ep in enumerate(behavior["episodes"]):
                truth = demos.episode(i)
                assert ep["samples"] == len(truth)
                states = np.array(ep["states"]).reshape(-1, 11) / CENTI
                assert np.allclose(states, truth.states[::STATE_STRIDE, columns], atol=0.005)
                assert np.allclose(np.array(ep["A"]) / MILLI, watched[f"A_{i}"], atol=5e-4)
                assert np.allclose(np.array(ep["A_hat"]) / MILLI, watched[f"A_hat_{i}"], atol=5e-4)
                assert ep["remarkable"] == np.flatnonzero(watched[f"remarkable_{i}"]).tolist()
                assert ep["kicks"] == np.flatnonzero(watched[f"kicks_{i}"]).tolist()
                labels = demos.phase_labels("passer", i)
                changes = [t for t in range(1, len(labels)) if labels[t] != labels[t - 1]]
                assert [t for t, _ in ep["phases"]] == [0, *changes]
