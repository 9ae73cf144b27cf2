"""Command-line options shared by every subcommand that builds a model."""

from __future__ import annotations

import argparse

from .config import (
    BELTS, DEFAULT_BELT, DEFAULT_DRIVE, DEFAULT_MODEL, DEFAULT_OCCUPANT, DRIVES, MODELS, OCCUPANTS,
    load_model_config, parse_override,
)
from .model.params import ModelConfig


def add_model_options(parser: argparse.ArgumentParser, parameter_set: bool = True) -> None:
    g = parser.add_argument_group("model")
    g.add_argument("--model", choices=MODELS, default=DEFAULT_MODEL, help="pendulum model (default: %(default)s)")
    if parameter_set:
        g.add_argument("--parameter-set", metavar="NAME", default=None,
                       help="parameter set, e.g. DD or SD (default: the middle set of the model's family)")
    g.add_argument("--occupant", choices=OCCUPANTS, default=DEFAULT_OCCUPANT, help="(default: %(default)s)")
    g.add_argument("--drive", choices=DRIVES, default=DEFAULT_DRIVE,
                   help="left- or right-hand drive; with --occupant it decides the seat side (default: %(default)s)")
    g.add_argument("--belt", choices=BELTS, default=DEFAULT_BELT, help="(default: %(default)s)")
    g.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="overrides",
                   help="override a config/model.yaml value in its file unit (e.g. seat.stiffness=20000) "
                        "or a parameter (parameters.k_theta1=500); repeatable")


def overrides_from_args(args: argparse.Namespace) -> dict:
    return dict(parse_override(text) for text in args.overrides)


def config_from_args(args: argparse.Namespace, **changes: object) -> ModelConfig:
    """The ModelConfig the options describe (keyword changes win, e.g. belt='err')."""
    kw = dict(
        model=args.model, parameter_set=getattr(args, "parameter_set", None), occupant=args.occupant,
        belt=args.belt, drive=args.drive, overrides=overrides_from_args(args),
    )
    kw.update(changes)
    return load_model_config(**kw)  # type: ignore[arg-type]
