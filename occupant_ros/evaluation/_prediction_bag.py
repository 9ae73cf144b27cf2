"""`occupant replay --output-bag`: the input's topics and the prediction on the node's topics and types.

The prediction is written as the node publishes it in the namespace /occupant (occupant_ros.topics:
the same names and types, the same markers at the node's default marker rate, joint_states with
every sample for one set; for several sets the node's family mode: each set's displacements and belt
force under `<set>/` and the envelope). /diagnostics is not a prediction and is not written.
Frames are the node's defaults (topics.FRAME_ID for the vectors, topics.POSITION_FRAME_ID for the
positions and markers), and /tf_static places the one in the other (`sensor_frame`), so that a 3-D
view resolves the markers from the bag alone.
"""

from __future__ import annotations

import math
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import occupant_ros.topics as topics

from ..model import ModelConfig, SimulationResult, Stepper, belt_pulls, body_points, envelope, restraint_points
from ..recording import DatasetMetadata, RecordingWriter, SizeLimits, open_recording
from ..recording import convention as cv

NAMESPACE = "/occupant"


@dataclass(frozen=True)
class _Lane:
    """One lane's fixed points and pre-manoeuvre body points [m] (vehicle axes, sensor point at the origin)."""

    name: str
    config: ModelConfig
    hip: np.ndarray
    d_ring: np.ndarray
    buckle: np.ndarray
    head0: np.ndarray
    t1_0: np.ndarray
    sternum0: np.ndarray


def _lanes(names: list[str], stepper: Stepper) -> list[_Lane]:
    out = []
    for name, cfg, q0 in zip(names, stepper.configs, stepper.initial_q):
        fixed = restraint_points(cfg)
        body = body_points(cfg, np.asarray(q0, dtype=float))
        out.append(_Lane(name, cfg, body.hip, fixed.d_ring, fixed.buckle, body.head, body.t1, body.sternum))
    return out


def _xyz(v: Any) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _marker(header: dict[str, Any], ns: str, style: tuple[Any, ...], points: list[np.ndarray] | None = None,
            position: np.ndarray | None = None) -> dict[str, Any]:
    marker_id, kind, scale, (r, g, b, a) = style
    sphere = kind == topics.MARKER_SPHERE
    return {"header": header, "ns": ns, "id": marker_id, "type": kind, "action": topics.MARKER_ADD,
            "pose": {"position": _xyz(position if position is not None else (0.0, 0.0, 0.0)),
                     "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "scale": {"x": scale, "y": scale if sphere else 0.0, "z": scale if sphere else 0.0},
            "color": {"r": r, "g": g, "b": b, "a": a}, "points": [_xyz(p) for p in points or []]}


def sensor_frame(t0: float) -> dict[str, Any]:
    """/tf_static's message: the node's position_frame_id placed in its frame_id at the sensor point.

    As the launch file's static transform with its default sensor_x, sensor_y, sensor_z (0): the recording
    convention mounts the IMU in base_link with identity rotation and gives it no offset (sensor_to_hip_m
    runs from the IMU). Stamped at the first IMU stamp t0 [s]; tf2 keeps a static transform for all time.
    """
    ns = max(round(t0 * 1e9), 0)
    header = {"stamp": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}, "frame_id": topics.FRAME_ID}
    return {"transforms": [{"header": header, "child_frame_id": topics.POSITION_FRAME_ID,
                            "transform": {"translation": _xyz((0.0, 0.0, 0.0)),
                                          "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}]}


class PredictionBag:
    """Writes an output MCAP in one pass: the input's vehicle and reference topics, then the prediction,
    chunk by chunk.

    The input topics are read through a second handle on the recording and copied up to the time of
    each model chunk, so the file stays roughly in time order without holding the stream in memory.
    """

    def __init__(self, stack: ExitStack, source: Path, out: Path, meta: DatasetMetadata,
                 names: list[str], t0: float, limits: SizeLimits, stepper: Stepper) -> None:
        self._rec = stack.enter_context(open_recording(source, limits))
        self._types = self._rec.topics()
        copied = [topic for topic, type_name in self._types.items()
                  if type_name in cv.MESSAGE_DEFINITIONS and (topic.startswith("/vehicle/") or cv.is_reference_topic(topic))]
        self._source = self._rec.messages(sorted(copied))
        self._pending: tuple[str, int, Any] | None = next(self._source, None)
        self._writer = RecordingWriter(out, meta, inputs=(source,))
        stack.callback(self._writer.abort)  # no-op after a successful finish()
        self._t0 = t0
        first = round(t0 * 1e9) if self._pending is None else min(self._pending[1], round(t0 * 1e9))
        self._writer.write_message(topics.TF_STATIC_TOPIC, topics.TF_MESSAGE, max(first, 0) / 1e9, sensor_frame(t0))
        self._lanes = _lanes(names, stepper)
        self.topics = {f"{NAMESPACE}/{name}": type_name for name, type_name in topics.prediction_topics(names).items()}
        self._last_marker_ns: int | None = None

    def write_chunk(self, res: SimulationResult) -> None:
        """One chunk of the model's run: res.t relative to the first IMU stamp."""
        t_abs = res.t + self._t0
        self._copy_until(round(float(t_abs[-1]) * 1e9))
        clean = {k: np.where(np.isinf(v), np.nan, v) for k, v in  # a diverged lane: NaN = no value
                 (("head", res.head), ("t1", res.t1), ("chest", res.chest), ("belt", res.belt_force))}
        pulls = [belt_pulls(lane.sternum0 + clean["chest"][i], lane.d_ring, clean["belt"][i])
                 for i, lane in enumerate(self._lanes)]
        for k, t in enumerate(t_abs):
            ns = round(float(t) * 1e9)
            stamp = {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}
            header = {"stamp": stamp, "frame_id": topics.FRAME_ID}  # vectors
            at_sensor = {"stamp": stamp, "frame_id": topics.POSITION_FRAME_ID}  # positions and markers
            rows = {key: v[:, k] for key, v in clean.items()}
            if len(self._lanes) == 1:
                self._single(float(t), header, at_sensor, rows, pulls[0][k], res.q[0, k])
            else:
                self._family(float(t), header, rows, [p[k] for p in pulls])
            if topics.due(topics.DEFAULT_MARKER_RATE, self._last_marker_ns, ns):
                self._last_marker_ns = ns
                self._markers(float(t), at_sensor, res.q[:, k])

    def _vector(self, topic: str, t: float, header: dict[str, Any], v: Any) -> None:
        self._writer.write_message(f"{NAMESPACE}/{topic}", topics.VECTOR3_STAMPED, t,
                                   {"header": header, "vector": _xyz(v)})

    def _lane(self, prefix: str, t: float, header: dict[str, Any], rows: dict[str, Any], lane: int, pull: np.ndarray) -> None:
        self._vector(f"{prefix}head_displacement", t, header, rows["head"][lane])
        self._vector(f"{prefix}t1_displacement", t, header, rows["t1"][lane])
        self._writer.write_message(f"{NAMESPACE}/{prefix}belt_force", topics.WRENCH_STAMPED, t,
                                   {"header": header, "wrench": {"force": _xyz(pull), "torque": _xyz((0, 0, 0))}})

    def _single(self, t: float, header: dict[str, Any], at_sensor: dict[str, Any], rows: dict[str, Any],
                pull: np.ndarray, q: np.ndarray) -> None:
        w, lane = self._writer, self._lanes[0]
        self._lane("", t, header, rows, 0, pull)
        self._vector("chest_displacement", t, header, rows["chest"][0])
        for topic, start, key in (("head_position", lane.head0, "head"), ("t1_position", lane.t1_0, "t1")):
            w.write_message(f"{NAMESPACE}/{topic}", topics.POINT_STAMPED, t,
                            {"header": at_sensor, "point": _xyz(start + rows[key][0])})
        joint_topic = topics.JOINT_STATES_TOPIC.replace("~", topics.NODE_NAME, 1)
        w.write_message(f"{NAMESPACE}/{joint_topic}", topics.JOINT_STATE, t,
                        {"header": header, "name": list(topics.JOINT_NAMES), "position": [float(x) for x in q]})

    def _family(self, t: float, header: dict[str, Any], rows: dict[str, Any], pulls: list[np.ndarray]) -> None:
        for i, lane in enumerate(self._lanes):
            self._lane(f"{lane.name}/", t, header, rows, i, pulls[i])
        for (body, bound), topic in topics.ENVELOPE_TOPICS.items():
            self._vector(topic, t, header, envelope(rows[body], 0, bound == "max"))

    def _markers(self, t: float, header: dict[str, Any], q: np.ndarray) -> None:
        markers = []
        for lane, qi in zip(self._lanes, q):
            if not np.all(np.isfinite(qi)):
                continue  # a diverged lane is not drawn
            body = body_points(lane.config, qi)
            markers += [_marker(header, lane.name, topics.MARKER_RODS, [lane.hip, body.t1, body.head]),
                        _marker(header, lane.name, topics.MARKER_HEAD, position=body.head),
                        _marker(header, lane.name, topics.MARKER_BELT, [lane.d_ring, body.sternum, lane.buckle])]
        self._writer.write_message(f"{NAMESPACE}/{topics.MARKERS_TOPIC}", topics.MARKER_ARRAY, t, {"markers": markers})

    def _copy_until(self, limit_ns: float) -> None:
        while True:
            if self._pending is None:
                self._pending = next(self._source, None)
                if self._pending is None:
                    return
            topic, log_time, msg = self._pending
            if log_time > limit_ns:
                return
            self._writer.write_copy(topic, self._types[topic], log_time, msg)
            self._pending = None

    def finish(self) -> None:
        self._copy_until(math.inf)
        self._writer.close()


__all__ = ["NAMESPACE", "PredictionBag", "sensor_frame"]
