"""Tests of the repertoire (`learner.act.repertoire`,
`learner.act.modules.save_module/load_module`): exact round trips, errors that name the file and
touch nothing, crash-safe saves, and weights that load without unpickling arbitrary objects."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from learner.act.modules import BehaviorModule, TrainingStats, _mlp, load_module, save_module
from learner.act.repertoire import FORMAT_VERSION, INDEX, Repertoire, RepertoireError
from learner.discovery.spec import ModuleSpec, VariableGoal
from learner.observe.features import FEATURES

torch.set_num_threads(1)


def make_spec(name: str = "LM1", tolerance: float = 0.05) -> ModuleSpec:
    return ModuleSpec(
        name=name,
        variables=(
            VariableGoal("ball_distance", "reach", 0.04, tolerance, 0.8),
            VariableGoal("ball_angle", "reach", 0.0, 0.12, 0.3),
        ),
        behavior="pass",
        information=0.02,
        episodes=41,
    )


def make_module(
    name: str = "LM1", hidden: tuple[int, ...] = (8,), seed: int = 0, tolerance: float = 0.05
) -> BehaviorModule:
    torch.manual_seed(seed)
    spec = make_spec(name, tolerance)
    stats = TrainingStats(frames=256, updates=12, seconds=1.5, value_range=(-0.25, 0.75))
    return BehaviorModule(spec, _mlp(spec, hidden), stats)


def snapshot(root: Path) -> dict[str, bytes]:
    """Every file under `root` (hidden ones too) and its bytes."""
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


def probe_features() -> np.ndarray:
    rng = np.random.default_rng(0)
    f = rng.uniform(-2, 2, (20, len(FEATURES)))
    f[:, 0] = rng.uniform(0, 4, 20)
    return f


@pytest.fixture
def saved(tmp_path) -> tuple[Repertoire, BehaviorModule]:
    repertoire = Repertoire(tmp_path / "rep")
    module = make_module()
    save_module(repertoire, module, {"successes": 7, "episodes": 10})
    return repertoire, module


# --- round trip ------------------------------------------------------------------------------


def test_save_load_round_trip_is_exact(saved) -> None:
    """Spec equal, every weight tensor bit-identical, Q-values and values equal, statistics
    (frames 256, updates 12, value_range (-0.25, 0.75)) restored, the evaluation stored."""
    repertoire, module = saved
    loaded = load_module(repertoire, "LM1")
    assert repertoire.names() == ["LM1"]
    assert loaded.spec == module.spec
    original, again = module.network.state_dict(), loaded.network.state_dict()
    assert list(original) == list(again)
    for key in original:
        assert torch.equal(original[key], again[key]), key
    f = probe_features()
    assert np.array_equal(loaded.q_values(f), module.q_values(f))
    assert np.array_equal(loaded.value(f), module.value(f))
    assert loaded.stats.frames == 256 and loaded.stats.updates == 12
    assert loaded.stats.value_range == (-0.25, 0.75)
    assert repertoire.stats("LM1")["evaluation"] == {"successes": 7, "episodes": 10}
    assert repertoire.network_info("LM1") == {"kind": "mlp", "hidden": [8], "inputs": 5}


def test_saving_a_second_module_lists_both_and_replacing_keeps_one_entry(saved) -> None:
    repertoire, _ = saved
    save_module(repertoire, make_module("LM2", seed=1))
    save_module(repertoire, make_module("LM1", seed=2))  # replaces LM1
    assert repertoire.names() == ["LM1", "LM2"]
    again = load_module(repertoire, "LM1").network.state_dict()
    expected = make_module("LM1", seed=2).network.state_dict()
    assert all(torch.equal(again[k], expected[k]) for k in expected)


def test_an_empty_folder_is_an_empty_repertoire(tmp_path) -> None:
    assert Repertoire(tmp_path / "none").names() == []


# --- errors name the file and touch nothing --------------------------------------------------


def corrupt_weights(root: Path) -> Path:
    path = Repertoire(root).folder("LM1") / "weights.pt"
    path.write_bytes(b"\x80\x02 not a torch file at all" * 3)
    return path


def foreign_index(root: Path) -> Path:
    path = root / INDEX
    path.write_text(json.dumps({"format": "someone-else", "modules": ["LM1"]}))
    return path


def newer_index(root: Path) -> Path:
    path = root / INDEX
    data = json.loads(path.read_text())
    path.write_text(json.dumps({**data, "format_version": FORMAT_VERSION + 1}))
    return path


def garbage_index(root: Path) -> Path:
    path = root / INDEX
    path.write_text("{ modules: ")
    return path


def missing_stats(root: Path) -> Path:
    path = Repertoire(root).folder("LM1") / "stats.json"
    path.unlink()
    return path


def missing_weights(root: Path) -> Path:
    path = Repertoire(root).folder("LM1") / "weights.pt"
    path.unlink()
    return path


def corrupt_spec(root: Path) -> Path:
    path = Repertoire(root).folder("LM1") / "spec.json"
    data = json.loads(path.read_text())
    data["spec_version"] = 99
    path.write_text(json.dumps(data))
    return path


def other_network(root: Path) -> Path:
    """A valid state_dict of a network of another shape (32 hidden units instead of 8)."""
    path = Repertoire(root).folder("LM1") / "weights.pt"
    torch.save(make_module(hidden=(32,)).network.state_dict(), path)
    return path


def older_inputs(root: Path) -> Path:
    """A module stored by a version that gave it fewer inputs (before the bodies' bearings)."""
    path = Repertoire(root).folder("LM1") / "network.json"
    data = json.loads(path.read_text())
    path.write_text(json.dumps({**data, "inputs": data["inputs"] - 1}))
    return path


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (older_inputs, "was stored with .* inputs, and this version gives it"),
        (corrupt_weights, "does not hold this module's weights"),
        (other_network, "does not hold this module's weights"),
        (foreign_index, "is not a 'msl-repertoire' index"),
        (newer_index, f"format version {FORMAT_VERSION + 1}"),
        (garbage_index, "is not valid JSON"),
        (missing_stats, "is missing"),
        (missing_weights, "is missing"),
        (corrupt_spec, "version 99"),
    ],
)
def test_a_damaged_repertoire_raises_naming_the_file_and_touches_nothing(
    saved, damage, message
) -> None:
    repertoire, _ = saved
    path = damage(repertoire.root)
    before = snapshot(repertoire.root)
    with pytest.raises(RepertoireError, match=message) as info:
        load_module(repertoire, "LM1")
    assert str(path) in str(info.value)
    assert snapshot(repertoire.root) == before  # byte-identical, nothing added or removed


def test_an_unknown_module_is_named_with_the_known_ones(saved) -> None:
    repertoire, _ = saved
    with pytest.raises(RepertoireError, match=r"no module 'LM9'.*\['LM1'\]"):
        load_module(repertoire, "LM9")


def test_weights_load_without_unpickling_arbitrary_objects(saved, tmp_path) -> None:
    """A weights file holding a pickled custom object (whose unpickling would call a function)
    is refused as RepertoireError naming the file, and the function is never called."""
    repertoire, _ = saved
    path = repertoire.folder("LM1") / "weights.pt"
    torch.save({"weight": Payload()}, path)
    CALLS.clear()
    with pytest.raises(RepertoireError, match="does not hold this module's weights") as info:
        load_module(repertoire, "LM1")
    assert str(path) in str(info.value)
    assert CALLS == []
    # the same file does run code when loaded without weights_only: the refusal is meaningful
    torch.load(path, weights_only=False)
    assert CALLS == ["unpickled"]


CALLS: list[str] = []


def _record_call(what: str) -> str:
    CALLS.append(what)
    return what


class Payload:
    def __reduce__(self):
        return (_record_call, ("unpickled",))


# --- crash safety ----------------------------------------------------------------------------


def fail_torch_save(monkeypatch) -> None:
    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(torch, "save", boom)


def test_a_crash_while_saving_a_new_module_leaves_it_unlisted(saved, monkeypatch) -> None:
    """torch.save fails while LM2 is written: the index still lists only LM1, LM1 loads with
    its old weights, and no temporary file is left anywhere."""
    repertoire, module = saved
    index_before = (repertoire.root / INDEX).read_bytes()
    lm1_before = {k: v for k, v in snapshot(repertoire.root).items() if k.startswith("LM1")}
    fail_torch_save(monkeypatch)
    with pytest.raises(OSError, match="disk full"):
        save_module(repertoire, make_module("LM2", seed=1))
    monkeypatch.undo()
    assert (repertoire.root / INDEX).read_bytes() == index_before
    assert repertoire.names() == ["LM1"]
    after = snapshot(repertoire.root)
    assert {k: v for k, v in after.items() if k.startswith("LM1")} == lm1_before
    assert [k for k in after if Path(k).name.startswith(".")] == []
    loaded = load_module(repertoire, "LM1")
    assert loaded.spec == module.spec


def test_a_crash_while_replacing_a_module_keeps_the_previous_one(saved, monkeypatch) -> None:
    """Replacing LM1 by a module with another tolerance and 16 hidden units fails in torch.save:
    every file of LM1 and the index are byte-identical, LM1 still loads as it was."""
    repertoire, module = saved
    before = snapshot(repertoire.root)
    fail_torch_save(monkeypatch)
    with pytest.raises(OSError, match="disk full"):
        save_module(repertoire, make_module("LM1", hidden=(16,), seed=3, tolerance=0.2))
    monkeypatch.undo()
    assert snapshot(repertoire.root) == before
    assert load_module(repertoire, "LM1").spec == module.spec
