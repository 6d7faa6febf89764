"""A recorded set of demonstrations, saved as one `.npz` file without pickle.

Per episode and per sample t = 0..T (t = 0 is the reset observation, sample t+1 follows step t):
- ``observations``: the observer's observation vectors (what the learner may use);
- ``states``: the true world state (evaluation only);
- ``phases``: every agent's phase label as an index into ``phase_names[agent]``: the phase whose
  action was taken from sample t (the last sample repeats the final phase);
- ``events``: the env's events of the step that led to sample t (all False at t = 0);
plus per-episode seeds and outcomes, and JSON metadata (format version, behaviour, policies,
how the demonstrator acted (``style``, ``strength``), the declared sub-goals (``subgoals``,
`demonstrators.subgoals`; ground truth for scoring), environment configuration, names of every
column) stored inside the same file as a UTF-8 byte array. Episodes are concatenated;
``starts[i]:starts[i+1]`` are episode i's samples.

Writes are atomic (temporary file, then rename). Loading checks the format and every shape, and a
corrupt or foreign file raises `DatasetError` naming the file and the problem.
"""

from __future__ import annotations

import json
import os
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from demonstrators.subgoals import SubGoal
from msl_env.files import atomic_open

FORMAT = "msl-demonstrations"
FORMAT_VERSION = 1
_ARRAYS = ("observations", "states", "events", "starts", "env_seeds", "policy_seeds", "success")


class DatasetError(ValueError):
    """A demonstration file that cannot be read as one."""


@dataclass(frozen=True)
class Episode:
    """A view of one episode of a `DemonstrationSet`."""

    observations: np.ndarray
    states: np.ndarray
    phases: dict[str, np.ndarray]
    events: np.ndarray
    success: bool
    env_seed: int

    def __len__(self) -> int:
        return self.observations.shape[0]


@dataclass(frozen=True)
class DemonstrationSet:
    observations: np.ndarray
    """(N, D) float32: the observer's observations, all episodes concatenated."""
    states: np.ndarray
    """(N, S) float32: the true world states (ground truth, never given to the learner)."""
    phases: dict[str, np.ndarray]
    """agent -> (N,) int16 phase indices into `metadata['phase_names'][agent]`."""
    events: np.ndarray
    """(N, E) bool: the env's events, columns named by `metadata['event_names']`."""
    starts: np.ndarray
    """(n_episodes + 1,) int64 offsets of the episodes."""
    env_seeds: np.ndarray
    policy_seeds: np.ndarray
    success: np.ndarray
    """(n_episodes,) bool: the scenario's result was reached."""
    metadata: dict[str, Any]

    def __post_init__(self) -> None:
        if self.starts.size == 0:
            raise DatasetError("no episode offsets")
        for name, fields_key in (("observations", "observer_fields"), ("states", "state_fields")):
            array, names = getattr(self, name), self.metadata[fields_key]
            if array.ndim != 2 or array.shape[1] != len(names):
                raise DatasetError(
                    f"{name} has shape {array.shape}, expected (N, {len(names)}) for {fields_key}"
                )
        n = self.observations.shape[0]
        if self.starts[0] != 0 or self.starts[-1] != n or np.any(np.diff(self.starts) < 1):
            raise DatasetError(f"episode offsets {self.starts[:5]}... do not partition {n} samples")
        for name in ("states", "events"):
            if getattr(self, name).shape[0] != n:
                raise DatasetError(f"{name} has {getattr(self, name).shape[0]} rows, expected {n}")
        for agent, codes in self.phases.items():
            names = self.metadata["phase_names"].get(agent)
            if (
                names is None
                or codes.shape != (n,)
                or (n and (codes.min() < 0 or codes.max() >= len(names)))
            ):
                raise DatasetError(
                    f"phase codes of {agent!r} do not match its {len(names or [])} names"
                )
        episodes = len(self.starts) - 1
        for name in ("env_seeds", "policy_seeds", "success"):
            if getattr(self, name).shape[0] != episodes:
                raise DatasetError(
                    f"{name} has {getattr(self, name).shape[0]} entries, expected {episodes}"
                )

    # ----------------------------------------------------------------------------------- access
    @property
    def behavior(self) -> str:
        return self.metadata["behavior"]

    @property
    def n_episodes(self) -> int:
        return len(self.starts) - 1

    def episode(self, index: int) -> Episode:
        if not -self.n_episodes <= index < self.n_episodes:
            raise IndexError(f"episode {index} out of range for {self.n_episodes} episodes")
        index %= self.n_episodes
        sl = slice(int(self.starts[index]), int(self.starts[index + 1]))
        return Episode(
            observations=self.observations[sl],
            states=self.states[sl],
            phases={a: c[sl] for a, c in self.phases.items()},
            events=self.events[sl],
            success=bool(self.success[index]),
            env_seed=int(self.env_seeds[index]),
        )

    def episodes(self):
        for i in range(self.n_episodes):
            yield self.episode(i)

    def phases_known(self, agent: str) -> bool:
        """Whether `agent`'s policy reported its phases (a person or a user's class may not:
        then there is no ground truth to score a segmentation against)."""
        return bool(self.metadata.get("phases_reported", {}).get(agent, True))

    def subgoals(self, agent: str) -> list[SubGoal]:
        """The sub-goals `agent`'s policy declared (`demonstrators.subgoals`; [] when none):
        ground truth for scoring a discovery, never an input to it."""
        try:
            return [SubGoal.from_json(g) for g in self.metadata.get("subgoals", {}).get(agent, [])]
        except (ValueError, AttributeError) as err:
            raise DatasetError(f"the sub-goals of {agent!r} are malformed: {err}") from err

    def phase_labels(self, agent: str, index: int) -> list[str]:
        """Episode `index`'s phase names of `agent`, one per sample."""
        names = self.metadata["phase_names"][agent]
        return [names[c] for c in self.episode(index).phases[agent]]

    # ------------------------------------------------------------------------------- save/load
    def save(self, path: str | os.PathLike) -> Path:
        """Write atomically to `path` (a `.npz`); returns the path."""
        path = Path(path)
        meta = json.dumps({"format": FORMAT, "format_version": FORMAT_VERSION, **self.metadata})
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        arrays.update({f"phases.{a}": c for a, c in self.phases.items()})
        arrays["metadata"] = np.frombuffer(meta.encode("utf-8"), dtype=np.uint8)
        with atomic_open(path) as fh:
            np.savez_compressed(fh, **arrays)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> DemonstrationSet:
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                contents = {k: data[k] for k in data.files}
        except FileNotFoundError:
            raise
        except (zipfile.BadZipFile, zlib.error, ValueError, OSError, EOFError) as err:
            raise DatasetError(f"{path} is not a readable .npz file: {err}") from err
        if "metadata" not in contents:
            raise DatasetError(f"{path} has no metadata: not a demonstration set")
        try:
            meta = json.loads(contents.pop("metadata").tobytes().decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as err:
            raise DatasetError(f"{path} has corrupt metadata: {err}") from err
        if not isinstance(meta, dict):
            raise DatasetError(f"{path} has corrupt metadata: not a JSON object")
        if meta.get("format") != FORMAT:
            raise DatasetError(f"{path} is a {meta.get('format')!r} file, not {FORMAT!r}")
        if meta.get("format_version") != FORMAT_VERSION:
            raise DatasetError(
                f"{path} has format version {meta.get('format_version')}, "
                f"this package reads {FORMAT_VERSION}"
            )
        missing = [k for k in _ARRAYS if k not in contents]
        if missing:
            raise DatasetError(f"{path} lacks arrays {missing}")
        phases = {k.split(".", 1)[1]: v for k, v in contents.items() if k.startswith("phases.")}
        meta = {k: v for k, v in meta.items() if k not in ("format", "format_version")}
        try:
            return cls(**{k: contents[k] for k in _ARRAYS}, phases=phases, metadata=meta)
        except (DatasetError, KeyError, IndexError) as err:
            raise DatasetError(f"{path}: {err}") from err
