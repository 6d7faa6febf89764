"""``msl-learn train-module SPEC.json --repertoire DIR``: learn one module by DQN in the
observer's body, with a progress bar, checkpoints (``--checkpoint``; an interrupted run resumes
from it) and an evaluation over seeded random starts, into the repertoire; a module below 90 %
there is trained once more without the joined variables its failures left unmet, as in the
loop (`learner.act.narrowing`; ``--keep-goal``: never)."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from learner.act.cores import two_cores
from learner.act.dqn import DQNConfig
from learner.act.modules import save_module
from learner.act.practice import PracticeConfig
from learner.act.repertoire import Repertoire
from learner.cli.arguments import seed
from learner.cli.run import add_one_core_argument
from learner.discovery.spec import ModuleSpec
from learner.loop import RunConfig
from learner.loop.stages import trained_module
from msl_env import SoccerConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", help="a module spec JSON (from `msl-learn discover`)")
    parser.add_argument("--repertoire", required=True, help="repertoire folder to add it to")
    parser.add_argument("--frames", type=int, default=DQNConfig().frames, help="practice decisions")
    parser.add_argument("--seed", type=seed, default=0)
    parser.add_argument(
        "--checkpoint", help="checkpoint file (default: REPERTOIRE/.checkpoints/NAME.pt)"
    )
    parser.add_argument("--trials", type=int, default=100, help="evaluation attempts")
    add_one_core_argument(parser)
    parser.add_argument(
        "--checkpoint-every",
        type=int,
        default=DQNConfig().checkpoint_every,
        help="frames between checkpoints",
    )
    parser.add_argument(
        "--keep-goal",
        action="store_true",
        help="train the spec's goal as given, never again on a narrowed one",
    )
    parser.add_argument(
        "--stop-at",
        type=_stop_at,
        default=DQNConfig().stop_at,
        help="stop early once the learning curve reaches this success rate, confirmed "
        "(default %(default)s; 'none' spends the whole budget)",
    )


def _stop_at(text: str) -> float | None:
    if text.lower() == "none":
        return None
    value = float(text)
    if not 0 < value <= 1:
        raise argparse.ArgumentTypeError(f"--stop-at must be in (0, 1] or 'none', got {text}")
    return value


def main(args: argparse.Namespace) -> int:
    spec = ModuleSpec.from_json(Path(args.spec).read_text())
    repertoire = Repertoire(args.repertoire)
    checkpoint = (
        Path(args.checkpoint)
        if args.checkpoint
        else Path(args.repertoire) / ".checkpoints" / f"{spec.name}.pt"
    )
    checkpoint.parent.mkdir(parents=True, exist_ok=True)
    config = dataclasses.replace(
        DQNConfig(),
        frames=args.frames,
        checkpoint_every=args.checkpoint_every,
        stop_at=args.stop_at,
    )
    with two_cores(not args.one_core):
        trained = trained_module(
            spec,
            RunConfig(
                dqn=config,
                eval_trials=args.trials,
                practice=PracticeConfig(narrow_below=None) if args.keep_goal else PracticeConfig(),
            ),
            SoccerConfig(),
            args.seed,
            checkpoint,
            evaluation_seed=EVALUATION_SEED,
        )
    save_module(repertoire, trained.module, trained.evaluation)
    if trained.narrowed:
        how = trained.narrowed
        print(
            f"{spec.name}: {how['success_before']:.0%} from random starts with the discovered "
            f"goal, {how['success_narrowed']:.0%} without {', '.join(how['dropped'])} (joined "
            f"variables its failures left unmet): the {how['kept']} goal kept"
        )
    ok, n = trained.evaluation["successes"], trained.evaluation["episodes"]
    print(f"{spec.name}: {ok}/{n} successes from random starts")
    return 0


EVALUATION_SEED = 10_000
"""First seed of the evaluation's random starts (`learner.act.modules.evaluate`'s default)."""
