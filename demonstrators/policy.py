"""The one small interface every actor in a demonstration implements, and the registry of them.

A policy drives one agent from that agent's own observation (as `soccer_v0` gives it) and reports
the phase it is in. Anything with this shape can stand in for a scripted demonstrator: a learned
policy, a user's script, a keyboard controller. Register a factory under a name, or pass a
``"package.module:Class"`` import path wherever a policy name is accepted.

A user's policy needs only `act(observation)`. Everything else is optional: the constructor may
take the agent's name or nothing; `reset(seed)` (or `reset()`) is called at every episode's start
if it exists; `phase` names what it is doing now (``"unknown"`` if absent: the recorder then
knows that its phases were not reported); `phases` lists the phases in their documented order
(absent: the recorder collects the phases as they are reported). Every call into a user's code goes
through `UserPolicy`, so anything it raises, or an action that is not 4 finite numbers, reaches
the user as one `PolicyError` naming the class and the method.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np

from msl_env import AGENTS

UNKNOWN_PHASE = "unknown"
"""The phase of a policy that reports none."""


class PolicyError(ValueError):
    """A policy that cannot be made or that failed while acting; names the class and method."""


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


class UserPolicy:
    """A user's policy behind the full `Policy` protocol, every call into it guarded."""

    def __init__(self, policy: Any, source: str):
        self.policy = policy
        self.source = source
        self.name = type(policy).__qualname__
        if not callable(getattr(policy, "act", None)):
            raise PolicyError(f"{source!r} made {self.name}, which has no act(observation) method")
        reset = getattr(policy, "reset", None)
        self._reset = reset if callable(reset) else None
        self._reset_takes_seed = self._reset is not None and _takes_argument(self._reset)
        declared = getattr(policy, "phases", None) or ()
        if isinstance(declared, str) or not all(isinstance(p, str) for p in declared):
            raise PolicyError(f"{self.name}.phases must be a sequence of names, got {declared!r}")
        self.phases = tuple(declared)

    @property
    def phase(self) -> str:
        phase = getattr(self.policy, "phase", UNKNOWN_PHASE)
        if not isinstance(phase, str):
            raise PolicyError(f"{self.name}.phase must be a str, got {phase!r}")
        return phase

    def reset(self, seed: int | None = None) -> None:
        if self._reset is not None:
            self._call("reset", *((seed,) if self._reset_takes_seed else ()))

    def act(self, observation: np.ndarray) -> np.ndarray:
        action = self._call("act", observation)
        try:
            arr = np.asarray(action, dtype=np.float32)
        except (TypeError, ValueError):
            arr = None
        if arr is None or arr.shape != (4,) or not np.isfinite(arr).all():
            raise PolicyError(
                f"{self.name}.act returned {action!r}; an action is 4 finite numbers "
                "(vx, vy, turn, kick) in [-1, 1]"
            )
        return arr

    def _call(self, method: str, *args: Any) -> Any:
        try:
            return getattr(self.policy, method)(*args)
        except PolicyError:
            raise
        except Exception as err:
            raise PolicyError(f"{self.name}.{method} raised {type(err).__name__}: {err}") from err


PolicyFactory = Callable[[str], Policy]
_REGISTRY: dict[str, PolicyFactory] = {}


def register_policy(name: str, factory: PolicyFactory) -> None:
    """Make `factory(agent) -> Policy` available as `name`."""
    _REGISTRY[name] = factory


def registered_policies() -> tuple[str, ...]:
    return tuple(sorted(_REGISTRY))


def make_policy(name: str, agent: str) -> Policy:
    """The policy registered as `name` (or found at import path ``module:Class``) for `agent`;
    anything not of this package is wrapped in `UserPolicy`."""
    if agent not in AGENTS:
        raise ValueError(f"unknown agent {agent!r}; agents are {AGENTS}")
    if name in _REGISTRY:
        factory = _REGISTRY[name]
    elif ":" in name:
        factory = _import(name)
    else:
        raise ValueError(
            f"unknown policy {name!r}; registered: {registered_policies()}, "
            "or give an import path 'package.module:Class'"
        )
    policy = _construct(factory, agent, name)
    if type(policy).__module__.partition(".")[0] == __name__.partition(".")[0]:
        return policy  # one of this package's scripted policies: trusted, no per-step checks
    return UserPolicy(policy, name)


def _construct(factory: Callable, agent: str, name: str) -> Any:
    """Call `factory` with the agent's name if it takes an argument, else with none."""
    takes_agent = _takes_argument(factory)
    try:
        return factory(agent) if takes_agent else factory()
    except Exception as err:
        called = f"{getattr(factory, '__qualname__', name)}({repr(agent) if takes_agent else ''})"
        raise PolicyError(f"{name!r}: {called} raised {type(err).__name__}: {err}") from err


def _takes_argument(function: Callable) -> bool:
    """Whether `function` (or a class's constructor) accepts one positional argument."""
    try:
        parameters = inspect.signature(function).parameters.values()
    except (TypeError, ValueError):  # a builtin without a signature: assume it does
        return True
    positional = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    return any(
        p.kind == inspect.Parameter.VAR_POSITIONAL or p.kind in positional for p in parameters
    )


def _import(path: str) -> PolicyFactory:
    module_name, _, attr = path.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise ValueError(
            f"cannot import policy module {module_name!r} from {path!r}: {err}"
        ) from err
    except Exception as err:  # the user's module itself failed while importing
        raise PolicyError(
            f"importing {module_name!r} (from {path!r}) raised {type(err).__name__}: {err}"
        ) from err
    try:
        return getattr(module, attr)
    except AttributeError:
        raise ValueError(
            f"module {module_name!r} has no attribute {attr!r} (from {path!r})"
        ) from None
