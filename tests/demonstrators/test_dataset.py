"""Recorded demonstration sets: deterministic, saved and loaded exactly without pickle, corrupt or
foreign files refused with a `DatasetError` naming the file, atomic writes, episode views that
match the offsets, and a user's own demonstrator recorded like a scripted one."""

import io
import json
import re
import sys
import textwrap
import zipfile

import numpy as np
import pytest

from demonstrators import DatasetError, DemonstrationSet, record
from demonstrators.dataset import FORMAT_VERSION
from msl_env import state_layout

ARRAYS = ("observations", "states", "events", "starts", "env_seeds", "policy_seeds", "success")


@pytest.fixture(scope="module")
def demos():
    return record("pass", 3, seed=7)


@pytest.fixture
def saved(demos, tmp_path):
    """`demos` saved to a file, and the file's bytes."""
    path = demos.save(tmp_path / "demos.npz")
    return path, path.read_bytes()


def _assert_same(a: DemonstrationSet, b: DemonstrationSet) -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and np.array_equal(x, y), name
    assert a.phases.keys() == b.phases.keys()
    for agent in a.phases:
        assert a.phases[agent].dtype == b.phases[agent].dtype
        assert np.array_equal(a.phases[agent], b.phases[agent]), agent
    assert a.metadata == b.metadata


def _contents(raw: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(raw), allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def _metadata_bytes(meta: dict) -> np.ndarray:
    return np.frombuffer(json.dumps(meta).encode("utf-8"), dtype=np.uint8)


# --------------------------------------------------------------------------- determinism
def test_same_seed_gives_identical_sets(demos):
    """Recording seed 7 twice gives equal arrays (every one, bit for bit) and metadata; seed 8
    gives other episodes (so the comparison can tell sets apart)."""
    _assert_same(demos, record("pass", 3, seed=7))
    other = record("pass", 3, seed=8)
    assert not np.array_equal(other.env_seeds, demos.env_seeds)
    assert other.observations.shape != demos.observations.shape or not np.array_equal(
        other.observations, demos.observations
    )


# ------------------------------------------------------------------------------ save/load
def test_save_load_round_trips_exactly_without_pickle(demos, saved):
    """Loading gives back every array with its dtype and the metadata; every array in the file
    is plain numeric (it loads with allow_pickle=False and none is an object array)."""
    path, raw = saved
    _assert_same(demos, DemonstrationSet.load(path))
    assert all(a.dtype != object for a in _contents(raw).values())


@pytest.mark.parametrize(
    "corrupt",
    [
        lambda raw: raw[: len(raw) // 2],
        lambda raw: raw[:-1],
        lambda raw: b"",
        lambda raw: np.random.default_rng(0).bytes(len(raw)),
    ],
    ids=["truncated-half", "truncated-last-byte", "empty", "random-bytes"],
)
def test_corrupt_files_raise_dataset_error_naming_the_file(corrupt, saved, tmp_path):
    _, raw = saved
    path = tmp_path / "corrupt.npz"
    path.write_bytes(corrupt(raw))
    with pytest.raises(DatasetError, match=re.escape(str(path))):
        DemonstrationSet.load(path)


def test_a_damaged_compressed_member_raises_dataset_error(saved, tmp_path):
    """Intact zip structure, but the first deflate block of `observations.npy` has the reserved
    block type 3: reading it fails inside zlib, which should still be a DatasetError."""
    _, raw = saved
    with zipfile.ZipFile(io.BytesIO(raw)) as zf:
        info = zf.getinfo("observations.npy")
    header = raw[info.header_offset : info.header_offset + 30]
    start = info.header_offset + 30 + int.from_bytes(header[26:28], "little")
    start += int.from_bytes(header[28:30], "little")
    damaged = bytearray(raw)
    damaged[start] = 0b111  # BFINAL = 1, BTYPE = 11 (reserved)
    path = tmp_path / "damaged.npz"
    path.write_bytes(bytes(damaged))
    with pytest.raises(DatasetError, match=re.escape(str(path))):
        DemonstrationSet.load(path)


def test_a_foreign_npz_raises_dataset_error(tmp_path):
    """An .npz of unrelated arrays, and one whose metadata names another format."""
    plain = tmp_path / "plain.npz"
    np.savez(plain, weights=np.arange(3.0))
    with pytest.raises(DatasetError, match=re.escape(f"{plain} has no metadata")):
        DemonstrationSet.load(plain)
    other = tmp_path / "other.npz"
    np.savez(other, metadata=_metadata_bytes({"format": "someone-elses", "format_version": 1}))
    with pytest.raises(DatasetError, match=re.escape(f"{other} is a 'someone-elses' file")):
        DemonstrationSet.load(other)


def test_a_newer_format_version_raises_dataset_error(saved, tmp_path):
    """The same data with format_version + 1 is refused, naming the file and both versions."""
    _, raw = saved
    contents = _contents(raw)
    meta = json.loads(contents["metadata"].tobytes().decode("utf-8"))
    meta["format_version"] = FORMAT_VERSION + 1
    contents["metadata"] = _metadata_bytes(meta)
    path = tmp_path / "newer.npz"
    np.savez_compressed(path, **contents)
    message = f"{path} has format version {FORMAT_VERSION + 1}, this package reads {FORMAT_VERSION}"
    with pytest.raises(DatasetError, match=re.escape(message)):
        DemonstrationSet.load(path)


def test_a_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        DemonstrationSet.load(tmp_path / "nowhere.npz")


# ------------------------------------------------------------------------------- atomicity
def _failing_savez(fh, **arrays):
    fh.write(b"PK\x03\x04 half a zip")
    raise OSError("disk full")


def test_a_failed_save_leaves_no_file(demos, tmp_path, monkeypatch):
    """A write that fails halfway leaves neither the target nor a temporary file behind."""
    monkeypatch.setattr(np, "savez_compressed", _failing_savez)
    with pytest.raises(OSError, match="disk full"):
        demos.save(tmp_path / "demos.npz")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_save_keeps_the_previous_file(demos, saved, monkeypatch):
    """Overwriting fails halfway: the file still holds the previous, complete set."""
    path, raw = saved
    monkeypatch.setattr(np, "savez_compressed", _failing_savez)
    with pytest.raises(OSError, match="disk full"):
        demos.save(path)
    assert path.read_bytes() == raw
    assert [p.name for p in path.parent.iterdir()] == [path.name]


# --------------------------------------------------------------------------- episode views
def test_episode_views_match_the_offsets(demos):
    """Episode i is rows starts[i]:starts[i+1] of every array; the 3 episodes cover all rows;
    each starts with no events (the reset sample) and ends with its stored success; negative
    indices count from the end and index 3 of 3 raises IndexError."""
    assert demos.n_episodes == 3
    assert sum(len(e) for e in demos.episodes()) == len(demos.observations)
    success = demos.metadata["event_names"].index("success")
    for i, episode in enumerate(demos.episodes()):
        rows = slice(int(demos.starts[i]), int(demos.starts[i + 1]))
        assert len(episode) == rows.stop - rows.start
        assert np.array_equal(episode.observations, demos.observations[rows])
        assert np.array_equal(episode.states, demos.states[rows])
        assert np.array_equal(episode.events, demos.events[rows])
        for agent, codes in episode.phases.items():
            assert np.array_equal(codes, demos.phases[agent][rows])
        assert episode.env_seed == demos.env_seeds[i]
        assert not episode.events[0].any()
        assert episode.success == demos.success[i] == episode.events[-1, success]
    assert np.array_equal(demos.episode(-1).states, demos.episode(2).states)
    with pytest.raises(IndexError, match="episode 3 out of range for 3 episodes"):
        demos.episode(3)


# ------------------------------------------------------------------------ user demonstrator
USER_MODULE = '''
import numpy as np


class Creep:
    """Drives forward at a quarter of top speed for 10 steps, then stops."""

    phases = ("creep", "stop")

    def __init__(self, agent):
        self.reset()

    def reset(self, seed=None):
        self.phase, self.steps = "creep", 0

    def act(self, observation):
        self.steps += 1
        if self.steps > 10:
            self.phase = "stop"
        return np.array([0.25 if self.phase == "creep" else 0.0, 0, 0, 0], np.float32)
'''


@pytest.fixture
def user_module(tmp_path, monkeypatch):
    """A module of the user's own, importable as `user_demo` for this test only."""
    (tmp_path / "user_demo.py").write_text(textwrap.dedent(USER_MODULE))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "user_demo"
    sys.modules.pop("user_demo", None)


def test_a_users_demonstrator_is_recorded(user_module, tmp_path):
    """``demonstrator="user_demo:Creep"`` plays the passer: its phase names and labels are
    stored (10 samples `creep`, then `stop`), the metadata names it, and the passer really moved
    0.3125 m straight ahead (0.625 m/s for 0.5 s with 3 m/s^2 ramps up and down); with no kick
    and 30 cycles no pass succeeds. It survives a save/load round trip."""
    data = record("pass", 2, seed=0, demonstrator=f"{user_module}:Creep", max_cycles=30)
    assert data.metadata["policies"]["passer"] == "user_demo:Creep"
    assert data.metadata["phase_names"]["passer"] == ["creep", "stop"]
    assert np.diff(data.starts).tolist() == [31, 31]
    assert not data.success.any()
    named = state_layout()
    for i, episode in enumerate(data.episodes()):
        assert data.phase_labels("passer", i) == ["creep"] * 10 + ["stop"] * 21
        x, y = named.get(episode.states, "passer.x"), named.get(episode.states, "passer.y")
        heading = named.get(episode.states, "passer.heading")[0]
        moved = complex(x[-1] - x[0], y[-1] - y[0])
        assert abs(moved) == pytest.approx(0.3125, abs=0.005)
        assert abs(np.angle(moved * np.exp(-1j * heading))) < 0.02
    _assert_same(data, DemonstrationSet.load(data.save(tmp_path / "user.npz")))
