"""The options a hierarchy chooses among, and a behaviour learned before as one of them.

An `OptionSet` is, in index order, the learned modules, the behaviours learned before
(`LearnedBehavior`), and the kicks at their powers. It says what the higher level sees of its own
situation (`OptionSet.state`) and which options may start (`OptionSet.mask`); running an option is
the task's (`learner.act.options.OptionsTask`).

A `LearnedBehavior` is a stored hierarchy used as an option of a later behaviour (Sutton, Precup
& Singh's options are closed under this: a policy over options is an option): it follows its own
greedy choice among its own options until its result region holds, a kick commits, or the
attempt's time runs out. Its value in the later hierarchy's state is its own best option value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from learner.act.modules import BehaviorModule
from learner.act.practice import encode, input_size
from learner.discovery.spec import ModuleSpec


@dataclass(frozen=True)
class OptionSet:
    """Modules, then behaviours learned before, then kicks; and the result they aim at."""

    modules: tuple[BehaviorModule, ...]
    behaviors: tuple[LearnedBehavior, ...]
    result: ModuleSpec
    kick_powers: tuple[float, ...]

    @property
    def names(self) -> list[str]:
        return (
            [m.name for m in self.modules]
            + [b.name for b in self.behaviors]
            + [f"kick@{p:.2f}" for p in self.kick_powers]
        )

    def __len__(self) -> int:
        return len(self.modules) + len(self.behaviors) + len(self.kick_powers)

    def kind(self, option: int) -> tuple[str, BehaviorModule | LearnedBehavior | float]:
        """``("module", m)``, ``("behavior", b)`` or ``("kick", power)`` of option `option`."""
        if not 0 <= option < len(self):
            raise ValueError(f"option {option} out of range 0..{len(self) - 1} ({self.names})")
        if option < len(self.modules):
            return "module", self.modules[option]
        option -= len(self.modules)
        if option < len(self.behaviors):
            return "behavior", self.behaviors[option]
        return "kick", self.kick_powers[option - len(self.behaviors)]

    def state_size(self) -> int:
        return (
            2 * (len(self.modules) + len(self.behaviors))
            + sum(input_size(m.spec) for m in self.modules)
            + sum(input_size(b.result) for b in self.behaviors)
            + input_size(self.result)
        )

    def state(
        self, features: np.ndarray, kick_available: bool, shared: Evaluations | None = None
    ) -> np.ndarray:
        """Every module's value (squashed by tanh) and goal flag, every behaviour's best option
        value and result flag, then the encoded variables of every module, of every behaviour's
        result and of this result. `features` are the observer's own (F,) variables. `shared`
        holds what was computed at these features already (`Evaluations`)."""
        f = features[None]
        shared = Evaluations() if shared is None else shared
        parts = []
        for m in self.modules:
            v = shared.value(m, f)
            parts += [math.tanh(0.0 if np.isnan(v) else v), float(shared.in_goal(m, f))]
        for b in self.behaviors:
            value = b.value(features, kick_available, shared)
            parts += [math.tanh(value), float(shared.holds(b.result, f))]
        parts += [x for m in self.modules for x in shared.encoded(m.spec, f)]
        parts += [x for b in self.behaviors for x in shared.encoded(b.result, f)]
        parts += list(shared.encoded(self.result, f))
        return np.asarray(parts, dtype=np.float32)

    def mask(
        self, features: np.ndarray, kick_available: bool, shared: Evaluations | None = None
    ) -> np.ndarray:
        """(len,) bool initiation sets: a module unless its goal holds, a behaviour unless its
        result holds, a kick when `kick_available`; every option when none of them may start."""
        f = features[None]
        shared = Evaluations() if shared is None else shared
        mask = np.array(
            [not shared.in_goal(m, f) for m in self.modules]
            + [not shared.holds(b.result, f) for b in self.behaviors]
            + [kick_available] * len(self.kick_powers)
        )
        return mask if mask.any() else np.ones_like(mask)


class Evaluations(dict):
    """What one feature vector's state is made of, each computed once: a behaviour's options
    are modules and earlier behaviours, whose options are the same modules and earlier
    behaviours again, so without sharing a state over k nested behaviours evaluates every module
    up to 2^k times. A module is the key of its value and goal test (a repertoire's hierarchies
    share its module objects), a spec's variables the key of what depends on them alone (its
    encoding, a result's test), and a behaviour's name the key of its option values (a
    behaviour loaded as an option of two others is two equal objects; names are unique in a
    repertoire)."""

    def value(self, module: BehaviorModule, f: np.ndarray) -> float:
        """`module`'s value at the (1, F) features `f`."""
        key = ("value", module)
        if key not in self:
            self[key] = float(module.value(f)[0])
        return self[key]

    def in_goal(self, module: BehaviorModule, f: np.ndarray) -> bool:
        """Whether `module`'s goal holds at the (1, F) features `f`."""
        key = ("in_goal", module)
        if key not in self:
            self[key] = bool(module.in_goal(f)[0])
        return self[key]

    def holds(self, result: ModuleSpec, f: np.ndarray) -> bool:
        """Whether a behaviour's `result` region holds at the (1, F) features `f`."""
        key = ("holds", result.variables)
        if key not in self:
            self[key] = bool(result.in_goal(f)[0])
        return self[key]

    def encoded(self, spec: ModuleSpec, f: np.ndarray) -> np.ndarray:
        """`encode` of `spec`'s variables at the (1, F) features `f`."""
        key = ("encoded", spec.variables)
        if key not in self:
            self[key] = encode(spec, f)[0]
        return self[key]


@dataclass(frozen=True, eq=False)
class LearnedBehavior:
    """A stored hierarchy (`network` over `options`) run as one option of a later behaviour."""

    name: str
    network: torch.nn.Module
    options: OptionSet

    @property
    def result(self) -> ModuleSpec:
        return self.options.result

    def in_goal(self, features: np.ndarray) -> bool:
        """Its result region holds: the behaviour is done."""
        return bool(self.options.result.in_goal(features[None])[0])

    def _q(
        self, features: np.ndarray, kick_available: bool, shared: Evaluations | None = None
    ) -> np.ndarray:
        shared = Evaluations() if shared is None else shared
        key = ("behavior", self.name, kick_available)
        if key not in shared:
            state = self.options.state(features, kick_available, shared)
            with torch.no_grad():
                q = self.network(torch.from_numpy(state[None]))[0].numpy()
            shared[key] = np.where(self.options.mask(features, kick_available, shared), q, -np.inf)
        return shared[key]

    def choose(
        self, features: np.ndarray, kick_available: bool, shared: Evaluations | None = None
    ) -> int:
        """Its greedy option among those that may start."""
        return int(np.argmax(self._q(features, kick_available, shared)))

    def value(
        self, features: np.ndarray, kick_available: bool, shared: Evaluations | None = None
    ) -> float:
        """Its best option value (the return it expects from here)."""
        return float(np.max(self._q(features, kick_available, shared)))
