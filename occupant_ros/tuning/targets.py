"""Calibration targets (config/calibration_targets.yaml): published figures and trace corridors.

A figure is one published number the model can produce (a peak, a steady-state
reduction, a ratio), with the manoeuvre and occupant that produce it, its unit,
its source, the study it belongs to (held out together in cross-validation) and
a weight. Loading refuses unknown keys, a missing source, a wrong unit and a
non-positive weight with a one-line :class:`TargetsError` naming the key.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..bodies import backrest_overrides, preset_overrides
from ..config import check_value
from ..errors import ConfigError, quote
from ..loading import read_yaml
from ..paths import config_dir

G = 9.81  # [m/s^2], S footnote 4 (severities in the file are in g)
GENERATORS = ("braking", "lane_change")
OCCUPANTS = ("passenger", "driver")
POINTS = ("head", "chest", "t1")
QUANTITIES = ("peak_x", "peak_abs_y", "steady_x", "reduction", "ratio")
MEASURES = ("steady_x", "peak_abs_y")
STUDIES = ("safer_longitudinal", "safer_lateral", "graz", "m11")
TOP_KEYS = {"version", "steady_window", "manoeuvres", "figures", "traces"}
# numeric leaves of a manoeuvre: {value, unit, source}
MANOEUVRE_NUMBERS = {
    "braking": {"severity": "g", "rise": "s", "hold": "s"},
    "lane_change": {"severity": "g", "duration": "s"},
}
ERR_NUMBERS = {"force": "N", "lead": "s"}


class TargetsError(ConfigError):
    """The calibration-targets file is malformed (the message names the key)."""


@dataclass(frozen=True)
class Manoeuvre:
    """A built-in manoeuvre: generator arguments in SI, occupant, optional ERR (force [N], lead [s])."""

    name: str
    generator: str
    severity_g: float
    occupant: str
    rise: float = 0.0  # braking [s]
    hold: float = 0.0  # braking [s]
    duration: float = 0.0  # lane change [s]
    left_first: bool = True
    err_force: float | None = None
    err_lead: float | None = None
    back_angle: float | None = None  # the study's seat back [deg from +X]; None: model.yaml's
    body: str | None = None  # a preset of config/bodies.yaml standing for the study's volunteers; None: model.yaml's

    @property
    def belt(self) -> str:
        return "standard" if self.err_force is None else "err"

    def occupant_overrides(self) -> dict[str, Any]:
        """The model.yaml overrides of the manoeuvre's seat back and body (none when it names neither)."""
        over: dict[str, Any] = {}
        if self.back_angle is not None:
            over.update(backrest_overrides(self.back_angle))
        if self.body is not None:
            over.update(preset_overrides(self.body))
        return over


@dataclass(frozen=True)
class Figure:
    """One published figure and how the model computes it."""

    name: str
    quantity: str
    value: float
    unit: str
    source: str
    study: str
    weight: float
    fit: bool = True
    point: str | None = None
    manoeuvre: str | None = None
    baseline: str | None = None
    measure: str | None = None
    numerator: str | None = None
    denominator: str | None = None


TRACE_CHANNELS = ("head_x", "head_y", "t1_x", "t1_y")


@dataclass(frozen=True)
class TraceTarget:
    """A recording whose corridor the family follows (inner bound: set A, outer: set G).

    magnitudes_from: channel -> the other studies whose published figures set that channel's
    reconstructed magnitude (tools/reconstruction.yaml); excluded: channels left out of the fit
    because such a study is held out (a fold that kept them would not be independent).
    """

    name: str
    file: Path
    study: str
    weight: float
    magnitudes_from: dict[str, tuple[str, ...]] = field(default_factory=dict)
    excluded: frozenset[str] = frozenset()


@dataclass(frozen=True)
class Targets:
    steady_window: float  # [s]
    manoeuvres: dict[str, Manoeuvre]
    figures: dict[str, Figure]
    traces: dict[str, TraceTarget]
    path: Path | None = field(default=None, compare=False)

    @property
    def studies(self) -> tuple[str, ...]:
        found = {f.study for f in self.figures.values()} | {t.study for t in self.traces.values()}
        return tuple(s for s in STUDIES if s in found)

    def without_study(self, study: str) -> Targets:
        """The targets of every other study (for leave-one-study-out cross-validation)."""
        figs = {k: f for k, f in self.figures.items() if f.study != study}
        for f in figs.values():
            if f.quantity == "ratio" and (f.numerator not in figs or f.denominator not in figs):
                raise TargetsError(f"figures.{quote(f.name, bare=True)}: refers to a figure of the held-out study {study}")
        traces = {}
        for k, t in self.traces.items():
            if t.study == study:
                continue
            derived = frozenset(ch for ch, studies in t.magnitudes_from.items() if study in studies)
            traces[k] = replace(t, excluded=t.excluded | derived)
        return Targets(self.steady_window, self.manoeuvres, figs, traces, self.path)

    def only_study(self, study: str) -> Targets:
        return Targets(self.steady_window, self.manoeuvres,
                       {k: f for k, f in self.figures.items() if f.study == study},
                       {k: t for k, t in self.traces.items() if t.study == study}, self.path)


def _mapping(where: str, node: Any) -> Mapping[str, Any]:
    if not isinstance(node, Mapping):
        raise TargetsError(f"{where}: expected a mapping, got {type(node).__name__}")
    return node


def _keys(where: str, node: Mapping[str, Any], required: set[str], optional: set[str] = frozenset()) -> None:
    for key in node:
        if key not in required and key not in optional:
            raise TargetsError(f"{where}.{quote(key, bare=True)}: unknown key")
    for key in sorted(required):
        if key not in node:
            raise TargetsError(f"{where}.{key}: missing")


def _number(where: str, v: Any, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise TargetsError(f"{where}: expected a finite number, got {quote(v)}")
    if positive and not v > 0:
        raise TargetsError(f"{where}: must be positive, got {quote(v)}")
    return float(v)


def _source(where: str, v: Any) -> str:
    if not isinstance(v, str) or not v.strip():
        raise TargetsError(f"{where}: a source is required (seed section, reference or 'assumed')")
    return v


def _choice(where: str, v: Any, options: tuple[str, ...]) -> str:
    if v not in options:
        raise TargetsError(f"{where}: {quote(v)} is not one of {', '.join(options)}")
    return v


def _leaf(where: str, node: Any, unit: str) -> float:
    """A {value, unit, source} leaf with a positive value in `unit`."""
    node = _mapping(where, node)
    _keys(where, node, {"value", "unit", "source"})
    if node["unit"] != unit:
        raise TargetsError(f"{where}.unit: must be {quote(unit)}, got {quote(node['unit'])}")
    _source(f"{where}.source", node["source"])
    return _number(f"{where}.value", node["value"], positive=True)


def _manoeuvre(name: str, node: Any) -> Manoeuvre:
    where = f"manoeuvres.{quote(name, bare=True)}"
    node = _mapping(where, node)
    gen = _choice(f"{where}.generator", node.get("generator"), GENERATORS)
    numbers = MANOEUVRE_NUMBERS[gen]
    optional = {"err", "back_angle", "body"} | ({"left_first"} if gen == "lane_change" else set())
    _keys(where, node, {"generator", "occupant"} | set(numbers), optional)
    occupant = _choice(f"{where}.occupant", node["occupant"], OCCUPANTS)
    vals = {k: _leaf(f"{where}.{k}", node[k], u) for k, u in numbers.items()}
    left_first = node.get("left_first", True)
    if not isinstance(left_first, bool):
        raise TargetsError(f"{where}.left_first: expected true or false, got {quote(left_first)}")
    err_force = err_lead = None
    if "err" in node:
        err = _mapping(f"{where}.err", node["err"])
        _keys(f"{where}.err", err, set(ERR_NUMBERS))
        err_force = _leaf(f"{where}.err.force", err["force"], "N")
        err_lead = _leaf(f"{where}.err.lead", err["lead"], "s")
    back_angle = _leaf(f"{where}.back_angle", node["back_angle"], "deg") if "back_angle" in node else None
    body = None
    if "body" in node:
        leaf = _mapping(f"{where}.body", node["body"])
        _keys(f"{where}.body", leaf, {"value", "unit", "source"})
        if leaf["unit"] != "-":
            raise TargetsError(f"{where}.body.unit: must be '-', got {quote(leaf['unit'])}")
        _source(f"{where}.body.source", leaf["source"])
        body = leaf["value"]
        try:
            preset_overrides(body)  # the presets' own rule, a non-str value included
        except ConfigError as exc:
            raise TargetsError(f"{where}.{exc}") from None
    m = Manoeuvre(
        name=name, generator=gen, severity_g=vals["severity"], occupant=occupant,
        rise=vals.get("rise", 0.0), hold=vals.get("hold", 0.0), duration=vals.get("duration", 0.0),
        left_first=left_first, err_force=err_force, err_lead=err_lead, back_angle=back_angle, body=body,
    )
    _check_occupant(where, m)
    return m


def _check_occupant(where: str, m: Manoeuvre) -> None:
    """A seat back and body the model accepts (model.yaml's kinds and ranges), else TargetsError."""
    for key, value in m.occupant_overrides().items():
        try:
            check_value(key, value)
        except ConfigError as exc:
            raise TargetsError(f"{where}: {exc}") from None


_FIGURE_KEYS = {
    "peak_x": {"point", "manoeuvre"},
    "peak_abs_y": {"point", "manoeuvre"},
    "steady_x": {"point", "manoeuvre"},
    "reduction": {"point", "manoeuvre", "baseline", "measure"},
    "ratio": {"numerator", "denominator"},
}
_COMMON = {"quantity", "value", "unit", "source", "study", "weight"}


def _figure(name: str, node: Any, manoeuvres: Mapping[str, Manoeuvre]) -> Figure:
    where = f"figures.{quote(name, bare=True)}"
    node = _mapping(where, node)
    q = _choice(f"{where}.quantity", node.get("quantity"), QUANTITIES)
    _keys(where, node, _COMMON | _FIGURE_KEYS[q], {"fit"})
    units = {"peak_x": ("m",), "peak_abs_y": ("m",), "steady_x": ("m",), "reduction": ("m", "1"), "ratio": ("1",)}[q]
    unit = node["unit"]
    if unit not in units:
        raise TargetsError(f"{where}.unit: must be {' or '.join(repr(u) for u in units)} for {q}, got {quote(unit)}")
    fit = node.get("fit", True)
    if not isinstance(fit, bool):
        raise TargetsError(f"{where}.fit: expected true or false, got {quote(fit)}")
    kw: dict[str, Any] = {}
    if "point" in _FIGURE_KEYS[q]:
        kw["point"] = _choice(f"{where}.point", node["point"], POINTS)
    for key in ("manoeuvre", "baseline"):
        if key in _FIGURE_KEYS[q]:
            if node[key] not in manoeuvres:
                raise TargetsError(f"{where}.{key}: {quote(node[key])} is not a manoeuvre of this file")
            kw[key] = node[key]
    if q == "reduction":
        kw["measure"] = _choice(f"{where}.measure", node["measure"], MEASURES)
        m, b = manoeuvres[kw["manoeuvre"]], manoeuvres[kw["baseline"]]
        if m.occupant != b.occupant or m.generator != b.generator:
            raise TargetsError(f"{where}.baseline: must be the same manoeuvre and occupant as {quote(m.name, bare=True)}")
    if q == "ratio":
        kw["numerator"], kw["denominator"] = str(node["numerator"]), str(node["denominator"])
    return Figure(
        name=name, quantity=q, value=_number(f"{where}.value", node["value"], positive=True), unit=unit,
        source=_source(f"{where}.source", node["source"]),
        study=_choice(f"{where}.study", node["study"], STUDIES),
        weight=_number(f"{where}.weight", node["weight"], positive=True), fit=fit, **kw,
    )


def _trace(name: str, node: Any, root: Path) -> TraceTarget:
    where = f"traces.{quote(name, bare=True)}"
    node = _mapping(where, node)
    _keys(where, node, {"file", "study", "weight"}, {"magnitudes_from"})
    if not isinstance(node["file"], str) or not node["file"].endswith(".mcap"):
        raise TargetsError(f"{where}.file: expected a path to an .mcap recording, got {quote(node['file'])}")
    rel = Path(node["file"])
    if rel.is_absolute() or ".." in rel.parts:
        raise TargetsError(f"{where}.file: must be relative to the repository root, got {quote(node['file'])}")
    study = _choice(f"{where}.study", node["study"], STUDIES)
    derived: dict[str, tuple[str, ...]] = {}
    for ch, studies in _mapping(f"{where}.magnitudes_from", node.get("magnitudes_from", {})).items():
        _choice(f"{where}.magnitudes_from", ch, TRACE_CHANNELS)
        if not isinstance(studies, list) or not studies:
            raise TargetsError(f"{where}.magnitudes_from.{ch}: expected a list of studies")
        derived[ch] = tuple(_choice(f"{where}.magnitudes_from.{ch}", s, STUDIES) for s in studies)
        if study in derived[ch]:
            raise TargetsError(f"{where}.magnitudes_from.{ch}: names the recording's own study {study}")
    return TraceTarget(name=name, file=root / rel, study=study,
                       weight=_number(f"{where}.weight", node["weight"], positive=True), magnitudes_from=derived)


def parse_targets(tree: Any, root: Path, path: Path | None = None) -> Targets:
    """Validate a targets tree; trace files are resolved against `root` (not opened here)."""
    tree = _mapping("calibration targets", tree)
    _keys("calibration targets", tree, TOP_KEYS)
    if tree["version"] != 1:
        raise TargetsError(f"version: only version 1 is understood, got {quote(tree['version'])}")
    window = _leaf("steady_window", tree["steady_window"], "s")
    mans = {str(k): _manoeuvre(str(k), v) for k, v in _mapping("manoeuvres", tree["manoeuvres"]).items()}
    figs = {str(k): _figure(str(k), v, mans) for k, v in _mapping("figures", tree["figures"]).items()}
    for f in figs.values():
        if f.quantity == "ratio":
            for key in ("numerator", "denominator"):
                other = getattr(f, key)
                if other not in figs or figs[other].quantity == "ratio":
                    raise TargetsError(f"figures.{quote(f.name, bare=True)}.{key}: {quote(other)} "
                                       "is not a non-ratio figure of this file")
    for m in mans.values():
        if m.generator == "braking" and window > m.hold:
            raise TargetsError(f"steady_window: {window} s is longer than the hold of manoeuvres.{quote(m.name, bare=True)}")
    traces = {str(k): _trace(str(k), v, root) for k, v in _mapping("traces", tree["traces"]).items()}
    if not any(f.fit for f in figs.values()) and not traces:
        raise TargetsError("figures: nothing to fit (no fitted figure and no trace)")
    return Targets(window, mans, figs, traces, path)


def default_targets_path() -> Path:
    return config_dir() / "calibration_targets.yaml"


def load_targets(path: Path | None = None, root: Path | None = None) -> Targets:
    """Read and validate a targets file; trace files relative to `root` (default: the config dir's parent)."""
    path = Path(path) if path is not None else default_targets_path()
    tree = read_yaml(path, error=TargetsError)
    return parse_targets(tree, root if root is not None else path.resolve().parent.parent, path)
