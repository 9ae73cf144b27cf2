"""The `occupant` command: simulate | replay | play | tune | calibrate | corridor | sweep | forecast | warmup.

Each subcommand lives in its own module (``add_arguments`` + ``run``), imported
only when used, so `occupant simulate` never loads rclpy.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import LINE_LIMIT, OccupantError, one_line, shorten

__all__ = ["COMMANDS", "main"]

COMMANDS = {
    "simulate": ("occupant_ros.cli._simulate", "simulate a CSV manoeuvre"),
    "replay": ("occupant_ros.cli._replay", "replay MCAP volunteer recordings and score the model"),
    "play": ("occupant_ros.cli._play", "publish a recording on live ROS topics"),
    "tune": ("occupant_ros.cli._tune", "tune parameter sets by particle swarm optimisation"),
    "calibrate": ("occupant_ros.cli._calibrate", "calibrate both families and the restraint against published figures"),
    "sweep": ("occupant_ros.cli._sweep", "screen many cases: summaries, flags, on this machine or a Dask cluster"),
    "corridor": ("occupant_ros.cli._corridor", "build a reference recording (corridors) from a lab's own runs"),
    "forecast": ("occupant_ros.cli._forecast", "forecast the head excursion at impact at every decision time, "
                 "against the full run, and the ERR decision table"),
    "warmup": ("occupant_ros.cli._warmup", "compile the model's kernels into numba's cache (images, Dask workers)"),
}


class _Parser(argparse.ArgumentParser):
    # argparse exits with 2 and one usage line: keep that, drop the usage dump
    def error(self, message: str) -> None:
        self.exit(2, f"{self.prog}: error: {shorten(' '.join(message.split()), LINE_LIMIT)}\n")


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = _Parser(prog="occupant", description="Occupant kinematics in evasive manoeuvres.")
    parser.add_argument("--version", action="version", version=f"occupant_ros {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    chosen = next((a for a in argv if a in COMMANDS), None)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == chosen:
            _load(module).add_arguments(p)
    args = parser.parse_args(argv)
    args.argv = argv  # the command line as given, for the records a command writes
    prog = f"occupant {args.command}"
    try:
        return int(_load(COMMANDS[args.command][0]).run(args))
    except OccupantError as exc:
        print(f"{prog}: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


def _load(module: str):
    return importlib.import_module(module)

