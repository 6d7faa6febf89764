"""Module training survives SIGKILL: it resumes from its last checkpoint and still learns."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import torch

from learner.act.modules import evaluate, load_module
from learner.act.repertoire import Repertoire
from learner.discovery.spec import ModuleSpec, VariableGoal

ROOT = Path(__file__).resolve().parents[3]
APPROACH = ModuleSpec(
    "LM1",
    (
        VariableGoal("ball_distance", "reach", 0.04, 0.05, 1.0),
        VariableGoal("ball_angle", "reach", 0.0, 0.17, 0.6),
    ),
    behavior="pass",
)


def test_a_killed_training_resumes_from_its_checkpoint_and_reaches_the_goal(tmp_path: Path) -> None:
    """`msl-learn train-module` (12,288 decisions, no early stop, a checkpoint every 1,024) is
    SIGKILLed after its third checkpoint; the same command then resumes from the checkpoint (the
    frames already counted are not practised again: the final count is the budget) and the
    module reaches the approach goal in >= 27 of 30 seeded random starts, as an uninterrupted
    run of this budget does (30 of 30 measured)."""
    spec_path = tmp_path / "LM1.json"
    spec_path.write_text(APPROACH.to_json())
    repertoire, checkpoint = tmp_path / "rep", tmp_path / "LM1.pt"
    command = [
        sys.executable, "-m", "learner.cli", "train-module", str(spec_path),
        "--repertoire", str(repertoire), "--frames", "12288", "--checkpoint-every", "1024",
        "--checkpoint", str(checkpoint), "--trials", "10", "--stop-at", "none",
    ]  # fmt: skip
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}
    process = subprocess.Popen(
        command, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.monotonic() + 180
    frames_at_kill = 0
    while time.monotonic() < deadline and process.poll() is None:
        if checkpoint.exists():
            try:
                state = torch.load(checkpoint, weights_only=True)
                frames_at_kill = int(json.loads(state["stats"])["frames"])
            except (RuntimeError, EOFError, KeyError):
                frames_at_kill = 0  # mid-rename: read again
            if frames_at_kill >= 3 * 1024:
                break
        time.sleep(0.2)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert 3 * 1024 <= frames_at_kill < 12288
    assert not (repertoire / "repertoire.json").exists()  # killed before it finished
    finished = subprocess.run(
        command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300
    )
    assert finished.returncode == 0, finished.stderr[-2000:]
    module = load_module(Repertoire(repertoire), "LM1")
    assert module.stats.frames == 12288
    (resumed_at,) = module.stats.resumed_from  # a restart from scratch would record none
    assert 3 * 1024 <= resumed_at <= frames_at_kill + 1024 and resumed_at % 1024 == 0
    # the curve from before the kill survived, and the point pending at the checkpoint (its
    # evaluation runs alongside later frames) was evaluated after the resume: each point once
    assert [p["frames"] for p in module.stats.curve] == list(range(1024, 12289, 1024))
    assert evaluate(module, 30, seed=4_000)["successes"] >= 27
