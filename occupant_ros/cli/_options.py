"""Command-line options shared by the subcommands that build a model."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..bodies import preset_overrides
from ..config import (
    BELTS,
    DEFAULT_BELT,
    DEFAULT_DRIVE,
    DEFAULT_MODEL,
    DEFAULT_OCCUPANT,
    DRIVES,
    MODELS,
    OCCUPANTS,
    load_model_config,
    parse_override,
)
from ..model import ModelConfig
from ..recording import CHUNK_BYTES, MESSAGE_BYTES, SizeLimits


def add_model_option(parser: argparse.ArgumentParser, required: bool = False) -> None:
    """--model; required (no default) where the choice must be deliberate, as for tuning."""
    if required:
        parser.add_argument("--model", choices=MODELS, required=True, help="pendulum model")
    else:
        parser.add_argument("--model", choices=MODELS, default=DEFAULT_MODEL,
                            help="pendulum model (default: %(default)s)")


def add_parameter_sets_option(parser: argparse.ArgumentParser, several: bool = False, note: str = "") -> None:
    """--parameter-sets FILE (a file `occupant tune` writes); with `several` repeatable."""
    if several:
        parser.add_argument("--parameter-sets", type=Path, metavar="FILE", action="append", default=None,
                            help="parameter-set file (default: the bundled config/parameter_sets.yaml); "
                                 "repeat to compare files in one run: a set name found in several files "
                                 "is labelled FILE-STEM:NAME" + note)
    else:
        parser.add_argument("--parameter-sets", type=Path, metavar="FILE", default=None,
                            help="parameter-set file (default: the bundled config/parameter_sets.yaml)" + note)


def add_set_options(parser: argparse.ArgumentParser, family: bool = False) -> None:
    """--parameter-set NAME, and with `family` the exclusive --family (all sets of the model)."""
    group = parser.add_mutually_exclusive_group() if family else parser
    group.add_argument("--parameter-set", metavar="NAME", default=None,
                       help="parameter set, e.g. DD or SD (default: the middle set of the model's family)")
    if family:
        group.add_argument("--family", action="store_true",
                           help="all parameter sets of the model (SA-SG or DA-DG) in one batched run")


def add_drive_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--drive", choices=DRIVES, default=DEFAULT_DRIVE,
                        help="left- or right-hand drive; with the occupant it decides the seat side "
                             "(default: %(default)s)")


def add_body_option(parser: argparse.ArgumentParser,
                    note: str = "; --set body.stature=... body.mass=... for another body") -> None:
    """--body NAME: an occupant preset of config/bodies.yaml (body_overrides reads it)."""
    parser.add_argument("--body", metavar="NAME", default=None,
                        help="occupant size preset of config/bodies.yaml: AF05, AF50, AM50 (the reference body, "
                             "the default), AM95" + note)


def body_overrides(args: argparse.Namespace) -> dict:
    """The model.yaml keys of --body's preset ({} without --body; ConfigError for an unknown preset)."""
    return preset_overrides(args.body) if getattr(args, "body", None) is not None else {}


def add_override_option(parser: argparse.ArgumentParser, note: str = "") -> None:
    """--set KEY=VALUE and --body NAME (a preset of config/bodies.yaml, applied before --set)."""
    add_body_option(parser)
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="overrides",
                        help="override a config/model.yaml value in its file unit (e.g. seat.stiffness=20000) "
                             "or a parameter (parameters.k_theta1=500); repeatable" + note)


def add_model_options(parser: argparse.ArgumentParser) -> None:
    """Everything `simulate` needs: model, set, occupant, drive, belt, overrides."""
    g = parser.add_argument_group("model")
    add_model_option(g)
    add_parameter_sets_option(g)
    add_set_options(g)
    g.add_argument("--occupant", choices=OCCUPANTS, default=DEFAULT_OCCUPANT, help="(default: %(default)s)")
    add_drive_option(g)
    g.add_argument("--belt", choices=BELTS, default=DEFAULT_BELT, help="(default: %(default)s)")
    add_override_option(g)


def overrides_from_args(args: argparse.Namespace) -> dict:
    """--body's preset keys, then every --set (a --set of the same key wins)."""
    return {**body_overrides(args), **dict(parse_override(text) for text in args.overrides)}


def config_from_args(args: argparse.Namespace) -> ModelConfig:
    """The ModelConfig that add_model_options' options describe."""
    return load_model_config(
        model=args.model, parameter_set=args.parameter_set, occupant=args.occupant,
        belt=args.belt, drive=args.drive, overrides=overrides_from_args(args),
        parameter_sets_yaml=args.parameter_sets,
    )


def _byte_count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 1")
    return value


def add_size_limit_options(parser: argparse.ArgumentParser) -> None:
    """--max-chunk-bytes and --max-message-bytes: what one recording may make the reader hold."""
    parser.add_argument("--max-chunk-bytes", type=_byte_count, default=CHUNK_BYTES, metavar="N",
                        help="refuse a recording with an MCAP chunk that decompresses to more than N bytes "
                             "(default: %(default)s)")
    parser.add_argument("--max-message-bytes", type=_byte_count, default=MESSAGE_BYTES, metavar="N",
                        help="refuse a recording with a message of more than N bytes (default: %(default)s)")


def size_limits_from_args(args: argparse.Namespace) -> SizeLimits:
    return SizeLimits(chunk_bytes=args.max_chunk_bytes, message_bytes=args.max_message_bytes)
