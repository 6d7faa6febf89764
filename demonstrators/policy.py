"""The one small interface every actor in a demonstration implements, and the registry of them.

A policy drives one agent from that agent's own observation (as `soccer_v0` gives it) and reports
the phase it is in. Anything with this shape can stand in for a scripted demonstrator: a learned
policy, a user's script, a keyboard controller. Register a factory under a name, or pass a
``"package.module:Class"`` import path wherever a policy name is accepted.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np

from msl_env import AGENTS


@runtime_checkable
class Policy(Protocol):
    """Acts for one agent. `phase` names what it is doing now (ground truth for evaluation)."""

    phase: str
    phases: tuple[str, ...]
    """Every phase it can report, in the documented order."""

    def reset(self, seed: int | None = None) -> None:
        """Start a new episode; `seed` fixes the policy's own randomness."""

    def act(self, observation: np.ndarray) -> np.ndarray:
        """The action (4,) in [-1, 1] for this observation."""


PolicyFactory = Callable[[str], Policy]
_REGISTRY: dict[str, PolicyFactory] = {}


def register_policy(name: str, factory: PolicyFactory) -> None:
    """Make `factory(agent) -> Policy` available as `name`."""
    _REGISTRY[name] = factory


def registered_policies() -> tuple[str, ...]:
    return tuple(sorted(_REGISTRY))


def make_policy(name: str, agent: str) -> Policy:
    """The policy registered as `name` (or found at import path ``module:Class``) for `agent`."""
    if agent not in AGENTS:
        raise ValueError(f"unknown agent {agent!r}; agents are {AGENTS}")
    if name in _REGISTRY:
        policy = _REGISTRY[name](agent)
    elif ":" in name:
        factory = _import(name)
        try:
            policy = factory(agent)
        except TypeError as err:
            raise TypeError(
                f"{name!r} must be callable as {name.split(':')[1]}(agent): {err}"
            ) from err
    else:
        raise ValueError(
            f"unknown policy {name!r}; registered: {registered_policies()}, "
            "or give an import path 'package.module:Class'"
        )
    if not isinstance(policy, Policy):
        raise TypeError(
            f"{name!r} made {type(policy).__name__}, which lacks reset/act/phase/phases"
        )
    return policy


def _import(path: str) -> PolicyFactory:
    module_name, _, attr = path.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise ValueError(
            f"cannot import policy module {module_name!r} from {path!r}: {err}"
        ) from err
    try:
        return getattr(module, attr)
    except AttributeError:
        raise ValueError(
            f"module {module_name!r} has no attribute {attr!r} (from {path!r})"
        ) from None
