"""Learning soccer behaviours by watching other robots (Nishi, Takahashi, Asada).

The data flow, one package each: `learner.observe` (features, attention, suppression: eqs. 1-9)
-> `learner.discovery` (state space and goal selection: III-E) -> `learner.act` (modules and the
options hierarchy, by torchrl DQN) -> `learner.loop` (the loop and its run folder) ->
`learner.report`. `learner.cli` is the ``msl-learn`` command line over them.

The handful a user needs::

    from learner import watch, discover, train_module, Hierarchy, run, write_report
"""

from learner.act import (
    BehaviorModule,
    Hierarchy,
    HierarchyConfig,
    OptionsTask,
    Repertoire,
    evaluate,
    load_modules,
    train_module,
)
from learner.discovery import DiscoveryConfig, ModuleSpec, discover, infer_result, watch
from learner.loop import RunConfig, run
from learner.observe import CameraNoise, WatchConfig, watch_set
from learner.report import write_report

__all__ = [
    "BehaviorModule",
    "CameraNoise",
    "DiscoveryConfig",
    "Hierarchy",
    "HierarchyConfig",
    "ModuleSpec",
    "OptionsTask",
    "Repertoire",
    "RunConfig",
    "WatchConfig",
    "discover",
    "evaluate",
    "infer_result",
    "load_modules",
    "run",
    "train_module",
    "watch",
    "watch_set",
    "write_report",
]
