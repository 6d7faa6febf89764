"""The repertoire: a directory holding every learned module, persistent across behaviours and runs.

Layout (format version `FORMAT_VERSION`)::

    repertoire.json          {"format": "msl-repertoire", "format_version": 2,
                              "modules": [...], "folders": {name: folder}}
    <name>.<n>/spec.json     the module spec (`learner.discovery.spec.ModuleSpec`, plain JSON)
    <name>.<n>/weights.pt    the Q-network's state_dict, loaded with ``weights_only=True``
    <name>.<n>/stats.json    training statistics and evaluation results
    <name>.<n>/network.json  how to rebuild the network (kind, layer widths)

A save writes a new folder ``<name>.<n+1>`` completely, then atomically rewrites the index to
point at it, and only then deletes the old folder: a crash at any moment leaves the index
pointing at a complete module (the previous version, or the new one), never at a mixture.
Loading checks the index, the format and version, and every file of every module, and raises
`RepertoireError` naming the file and the problem without touching anything.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import torch

from learner.discovery.spec import ModuleSpec
from msl_env.files import atomic_open, atomic_write_text

FORMAT = "msl-repertoire"
FORMAT_VERSION = 2
INDEX = "repertoire.json"


class RepertoireError(ValueError):
    """A repertoire directory or module that cannot be read."""


def atomic_torch_save(obj: Any, path: Path) -> None:
    """`torch.save` to `path` atomically (`msl_env.files`)."""
    with atomic_open(path) as fh:
        torch.save(obj, fh)


class Repertoire:
    """Read and grow a repertoire directory."""

    def __init__(self, root: str | os.PathLike):
        self.root = Path(root)

    # --------------------------------------------------------------------------------- index
    def names(self) -> list[str]:
        """Every stored name: the behaviour modules and the hierarchies that sequence them."""
        return list(self._index()["modules"])

    def module_names(self) -> list[str]:
        """The learned behaviour modules only (a hierarchy's network kind is not ``mlp``)."""
        return [n for n in self.names() if self.network_info(n).get("kind") == "mlp"]

    def behavior_names(self) -> list[str]:
        """The integrated behaviours (hierarchies), in the order they were added."""
        return [n for n in self.names() if self.network_info(n).get("kind") == "hierarchy"]

    def _index(self) -> dict[str, Any]:
        index = self.root / INDEX
        if not index.exists():
            return {"modules": [], "folders": {}}
        try:
            data = json.loads(index.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise RepertoireError(f"{index} is not valid JSON: {err}") from err
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise RepertoireError(f"{index} is not a {FORMAT!r} index")
        if data.get("format_version") != FORMAT_VERSION:
            raise RepertoireError(
                f"{index} has format version {data.get('format_version')!r}; "
                f"this package reads version {FORMAT_VERSION}"
            )
        names, folders = data.get("modules"), data.get("folders")
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise RepertoireError(f"{index} lists no module names")
        if not isinstance(folders, dict) or set(folders) != set(names):
            raise RepertoireError(f"{index} does not name a folder for every module")
        return {"modules": names, "folders": folders}

    def _write_index(self, names: list[str], folders: dict[str, str]) -> None:
        index = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "modules": names,
            "folders": folders,
        }
        atomic_write_text(self.root / INDEX, json.dumps(index, indent=2))

    # ------------------------------------------------------------------------------ modules
    def save(
        self,
        spec: ModuleSpec,
        network: torch.nn.Module,
        network_info: dict[str, Any],
        stats: dict[str, Any],
    ) -> Path:
        """Write one module (replacing a module of the same name) and list it."""
        index = self._index()
        old = index["folders"].get(spec.name)
        version = int(old.rsplit(".", 1)[1]) + 1 if old else 1
        folder = self.root / f"{spec.name}.{version}"
        if folder.exists():  # left over by a crash before the index pointed at it
            shutil.rmtree(folder)
        try:
            atomic_write_text(folder / "spec.json", spec.to_json())
            atomic_write_text(folder / "network.json", json.dumps(network_info, indent=2))
            atomic_write_text(folder / "stats.json", json.dumps(stats, indent=2, default=float))
            atomic_torch_save(network.state_dict(), folder / "weights.pt")
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)  # the index never pointed at it
            raise
        names = (
            index["modules"] if spec.name in index["modules"] else [*index["modules"], spec.name]
        )
        self._write_index(names, {**index["folders"], spec.name: folder.name})
        if old:
            shutil.rmtree(self.root / old, ignore_errors=True)
        return folder

    def spec(self, name: str) -> ModuleSpec:
        path = self._module_file(name, "spec.json")
        try:
            return ModuleSpec.from_json(path.read_text())
        except (ValueError, UnicodeDecodeError) as err:
            raise RepertoireError(f"{path}: {err}") from err

    def stats(self, name: str) -> dict[str, Any]:
        return self._read_json(name, "stats.json")

    def network_info(self, name: str) -> dict[str, Any]:
        return self._read_json(name, "network.json")

    def _read_json(self, name: str, filename: str) -> dict[str, Any]:
        path = self._module_file(name, filename)
        try:
            return json.loads(path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise RepertoireError(f"{path} is not valid JSON: {err}") from err

    def load_weights(self, name: str, network: torch.nn.Module) -> torch.nn.Module:
        path = self._module_file(name, "weights.pt")
        try:
            state = torch.load(path, weights_only=True)
            network.load_state_dict(state)
        except Exception as err:  # torch raises many kinds for a corrupt or foreign file
            raise RepertoireError(
                f"{path} does not hold this module's weights ({type(err).__name__}: "
                f"{str(err).strip().splitlines()[0] if str(err).strip() else 'unreadable'})"
            ) from err
        return network

    def folder(self, name: str) -> Path:
        """The folder holding the current version of module `name`."""
        index = self._index()
        if name not in index["modules"]:
            raise RepertoireError(f"no module {name!r} in {self.root}; modules: {index['modules']}")
        return self.root / index["folders"][name]

    def _module_file(self, name: str, filename: str) -> Path:
        path = self.folder(name) / filename
        if not path.exists():
            raise RepertoireError(f"{path} is missing")
        return path
