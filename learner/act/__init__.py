"""The observer acting: learning each module in its own body and sequencing them (torchrl).

=================  ============================================================================
`primitives`       the innate motion primitives and the kick
`practice`         the gym env a module practises its goal in
`dqn`              the one DQN learner's torchrl pieces; the best evaluated weights
`modules`          a spec plus its learned Q-network; evaluation, storage
`training`         a module's DQN training, checkpointed and resumable
`repertoire`       the directory of every learned module
`options`          the observer attempting a behaviour with modules and kicks as options
`hierarchy`        the higher-level learner over the options (SMDP DQN)
`recording`        learned behaviours acting, as frames
=================  ============================================================================
"""

from learner.act.dqn import DQNConfig
from learner.act.hierarchy import Hierarchy, load_hierarchy, save_hierarchy
from learner.act.modules import BehaviorModule, evaluate, load_module, load_modules, save_module
from learner.act.options import HierarchyConfig, OptionsTask
from learner.act.practice import PracticeConfig, PracticeEnv
from learner.act.repertoire import Repertoire, RepertoireError
from learner.act.training import train_module

__all__ = [
    "BehaviorModule",
    "DQNConfig",
    "Hierarchy",
    "HierarchyConfig",
    "OptionsTask",
    "PracticeConfig",
    "PracticeEnv",
    "Repertoire",
    "RepertoireError",
    "evaluate",
    "load_hierarchy",
    "load_module",
    "load_modules",
    "save_hierarchy",
    "save_module",
    "train_module",
]
