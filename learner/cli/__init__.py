"""``msl-learn``: the command line of the package.

Sub-commands (``msl-learn COMMAND --help`` for each):

=================  ==============================================================================
``run``            the whole online learning loop: watch, discover, train, integrate, report
``sweep``          many runs over recording seeds x settings on Ray, and their aggregate
``env``            a short demo episode of the environment (optionally saved as a GIF)
``observe``        record demonstrations to a ``.npz`` data set
``teach``          a person drives the passer with the keyboard; recorded like ``observe``
``render-demo``    render one recorded episode to a GIF
``plot-demo``      the sensor values of one recorded episode (paper Fig. 3(b))
``discover``       attention, segmentation and module discovery on a recorded data set
``score``          discovery's recall and precision against the demonstrators' sub-goals
``train-module``   train one module spec into a repertoire
``show``           list the modules of a repertoire
``render-module``  record a trained module acting (paper Figs. 5-6)
=================  ==============================================================================

Every handler is a module of this package (parse its flags, call the library, print); this file
only dispatches, so errors reach the user as one line naming the bad value.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
import warnings

# command -> (module with `add_arguments(parser)` and `main(args)`, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "run": ("learner.cli.run", "run the whole online learning loop into a run folder"),
    "sweep": ("learner.cli.sweep", "run the loop over seeds x settings on Ray"),
    "env": ("learner.cli.env", "play a short demo episode of the environment"),
    "observe": ("learner.cli.observe", "record demonstrations to a .npz data set"),
    "teach": ("learner.cli.teach", "drive the passer with the keyboard, recorded as a data set"),
    "render-demo": ("learner.cli.render_demo", "render one recorded episode to a GIF"),
    "plot-demo": ("learner.cli.plot_demo", "plot one recorded episode's sensor values"),
    "discover": ("learner.cli.discover", "discover modules in a recorded data set"),
    "score": ("learner.cli.score", "score discovery against the demonstrators' sub-goals"),
    "train-module": ("learner.cli.train_module", "train one module spec into a repertoire"),
    "show": ("learner.cli.show", "list the modules of a repertoire"),
    "render-module": ("learner.cli.render_module", "record a trained module acting"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="msl-learn", description="Learn soccer behaviours by watching other robots."
    )
    parser.add_argument("--debug", action="store_true", help="show the full traceback of any error")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text)
        importlib.import_module(module).add_arguments(command)
    return parser


def main(argv: list[str] | None = None) -> int:
    import torch

    # the package's networks have 64-unit layers: one intra-op thread beats two, and on a
    # shared 2-core machine OpenMP's spinning threads make every tiny op ~100x slower
    torch.set_num_threads(1)
    logging.getLogger("torchrl").setLevel(logging.WARNING)  # no INFO line per replay buffer
    warnings.filterwarnings("ignore", message=".*total_frames.*divisible", category=UserWarning)
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = importlib.import_module(COMMANDS[args.command][0])
    try:
        return int(handler.main(args) or 0)
    except KeyboardInterrupt:
        print(f"msl-learn {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError) as err:  # bad input, or a file that cannot be read or written
        if args.debug:
            raise
        print(f"msl-learn {args.command}: error: {_one_line(err)}", file=sys.stderr)
        return 2
    except Exception as err:  # a bug: say so in one line, the traceback behind --debug
        if args.debug:
            raise
        print(
            f"msl-learn {args.command}: internal error: {type(err).__name__}: {_one_line(err)} "
            f"(run `msl-learn --debug {args.command} ...` for the traceback, and report it)",
            file=sys.stderr,
        )
        return 1


def _one_line(err: BaseException) -> str:
    """The error's message on one line (some libraries' messages span several)."""
    return " ".join(str(err).split()) or type(err).__name__
