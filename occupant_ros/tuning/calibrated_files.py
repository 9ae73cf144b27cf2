"""The files `occupant calibrate` writes: restraint values into model.yaml, sets into parameter_sets.yaml.

model.yaml is hand-written and commented, so the calibrated leaves are edited
in place (one line per leaf, `{value: ..., unit: ..., source: ...}`): the
value and the source change, every other byte stays. Both texts are validated
with the loaders before anything is written, then each file is replaced
atomically (temporary file in the same directory + rename): an interrupted or
failed run leaves both files as they were.
"""

from __future__ import annotations

import copy
import datetime as _dt
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from .. import __version__
from ..config import MODELS, parse_model_yaml, parse_parameter_sets
from ..errors import OccupantError
from ..loading import parse_yaml
from ..outputs import AtomicFile
from ._sets_file import render_parameter_sets


class CalibratedFilesError(OccupantError):
    """A calibrated file cannot be rendered or written."""


def _leaf_pattern(section: str, key: str) -> re.Pattern[str]:
    # the leaf line inside `section:` (two-space indent per level)
    return re.compile(rf"^(?P<indent>\s+){re.escape(key)}: \{{value: (?P<value>.*?), unit: (?P<unit>[^,]+), "
                      rf"source: (?P<source>\".*\"|'.*'|[^}}]*)\}}\s*$")


def _format(value: Any) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_format(v) for v in value) + "]"
    return f"{float(value):.6g}" if not float(value).is_integer() else f"{float(value):.1f}"


def edit_model_yaml(text: str, leaves: Mapping[str, tuple[Any, str]]) -> str:
    """model.yaml text with each dotted leaf (e.g. ``belt.film_spool_slack``) set to (value, source)."""
    lines = text.splitlines(keepends=True)
    done: set[str] = set()
    stack: list[tuple[int, str]] = []
    for i, line in enumerate(lines):
        stripped = line.lstrip(" ")
        if not stripped.strip() or stripped.startswith("#"):
            continue
        indent = len(line) - len(stripped)
        key = stripped.split(":", 1)[0].strip()
        while stack and stack[-1][0] >= indent:
            stack.pop()
        path = ".".join([k for _, k in stack] + [key])
        if path in leaves:
            m = _leaf_pattern("", key).match(line.rstrip("\n"))
            if m is None:
                raise CalibratedFilesError(f"model.yaml: {path}: not a one-line {{value, unit, source}} leaf")
            value, source = leaves[path]
            src = source.replace('"', "'")
            lines[i] = f"{m['indent']}{key}: {{value: {_format(value)}, unit: {m['unit']}, source: \"{src}\"}}\n"
            done.add(path)
        elif stripped.rstrip().endswith(":"):
            stack.append((indent, key))
    missing = sorted(set(leaves) - done)
    if missing:
        raise CalibratedFilesError(f"model.yaml: {missing[0]}: no such leaf to calibrate")
    out = "".join(lines)
    parse_model_yaml(parse_yaml(out, "model.yaml"))  # the file we write must load (ConfigError naming the key otherwise)
    return out


def calibrated_sets_tree(base: dict[str, Any], sets: Mapping[str, Mapping[str, Mapping[str, float]]],
                         provenance: Mapping[str, Any]) -> dict[str, Any]:
    """Base parameter-set tree with the families replaced ({model: {name: values}}) and their provenance."""
    tree = copy.deepcopy(base)
    prov = copy.deepcopy(tree.get("provenance")) if isinstance(tree.get("provenance"), dict) else {}
    for model, family in sets.items():
        tree[model] = {name: dict(v) for name, v in family.items()}
        prov[model] = copy.deepcopy(dict(provenance[model]))
    tree["provenance"] = prov
    tree["status"] = "calibrated" if all(m in sets for m in MODELS) else tree.get("status", "tuned")
    tree["source"] = ("occupant calibrate: PSO [thesis §2.6] of each family's muscle parameters and the shared "
                      "restraint characteristics against config/calibration_targets.yaml; see provenance")
    return tree


def run_stamp() -> dict[str, str]:
    date = _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    return {"tool": f"occupant calibrate (occupant_ros {__version__})", "date_utc": date}


def _atomic_texts(files: Mapping[Path, str], inputs: Iterable[Path]) -> None:
    """Write every file to its temporary first, then rename them all: a failed write replaces none."""
    outs: list[AtomicFile] = []
    try:
        for path, text in files.items():
            outs.append(AtomicFile(path, inputs=inputs))
            outs[-1].stream.write(text)
        for out in outs:
            out.commit()
    except OSError as exc:
        raise CalibratedFilesError(f"cannot write {exc.filename or ''}: {exc.strerror}") from None
    finally:
        for out in outs:
            out.discard()  # nothing for a committed one


def write_calibrated(model_yaml: Path, model_text: str, sets_yaml: Path, sets_tree: dict[str, Any],
                     inputs: Iterable[Path] = ()) -> None:
    """Validate both texts, then replace both files (each atomically); one that is an input is refused."""
    sets_text = render_parameter_sets(sets_tree)
    parse_parameter_sets(parse_yaml(sets_text, str(sets_yaml)))
    parse_model_yaml(parse_yaml(model_text, str(model_yaml)))
    _atomic_texts({Path(model_yaml): model_text, Path(sets_yaml): sets_text}, list(inputs))
