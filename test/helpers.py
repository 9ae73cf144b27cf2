"""Helpers shared by the tests (imported as a plain module: test/ is on sys.path)."""

from __future__ import annotations

import contextlib
import errno
import io
from pathlib import Path

import numpy as np

from occupant_ros import cli
from occupant_ros.recording import DatasetMetadata, Provenance, Subjects

REPO = Path(__file__).resolve().parents[1]  # the repository root
# shipped sets that do not return within 15 mm 2 s after 1.1 g braking (docs/validation/calibration.md): the
# family's stiff end has an overdamped neck (DA c_theta2 / k_theta2 = 2.7 s, DB 1.5 s), its head creeps back;
# the calibration does not weigh the return
SLOW_TO_RETURN = {("double", "DA"), ("double", "DB")}


def run_cli(argv: list[str]) -> tuple[int, str]:
    """`occupant ARGV...` in-process: (exit code, what it wrote to stderr)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as exc:  # argparse errors
            code = int(exc.code)
    return code, err.getvalue()


def dataset_metadata(belt: str = "standard", onset: float = 1.0, **changes: object) -> DatasetMetadata:
    """A reconstructed braking recording's metadata, every value marked assumed or test-sourced."""
    prov = {key: Provenance("assumed", "assumed", "test") for key in
            ("seat_back_angle_deg", "sensor_to_hip_m", "onset_s", "subjects")}
    prov["reference.head.x.peak_m"] = Provenance("assumed", "assumed", "test shape")
    prov["reference.t1.x.peak_m"] = Provenance("published", "S test", "")
    fields: dict[str, object] = dict(
        study="test", dataset_no=None, manoeuvre="braking", occupant="passenger", belt=belt, err_settings=None,
        seat_back_angle_deg=112.0, sensor_to_hip_m=(0.0, 0.0, 0.0), subjects=Subjects(1, 0),
        corridor_definition="mean_sd", onset_s=onset, sources=("test",), provenance=prov, reconstruction=True,
        generator="test",
    )
    fields.update(changes)
    return DatasetMetadata(**fields)


def braking_signal(n: int, dt: float = 0.001) -> np.ndarray:
    """(n, 4): t, ax, ay, yaw rate of 10.8 m/s² (1.1 g) braking (0.2 s ramp from 0.1 s) with a little steering:
    hard enough that the shipped sets take up the belt's film-spool slack and load it."""
    t = np.arange(n) * dt
    ax = -10.8 * np.clip((t - 0.1) / 0.2, 0.0, 1.0)
    return np.column_stack([t, ax, 0.5 * np.sin(4 * t), 0.05 * np.sin(3 * t)])


class FullDiskAfter:
    """Stands in for AtomicFile (mock.patch it where a writer imports it): the stream fails with ENOSPC
    once `budget` bytes are written, as a disk filling up would."""

    def __init__(self, budget: int) -> None:
        self.budget = budget

    def __call__(self, *args, **kwargs):
        from occupant_ros.outputs import AtomicFile

        out = AtomicFile(*args, **kwargs)
        stream, left = out.stream, [self.budget]

        class Stream:
            def write(self, data: bytes) -> int:
                if len(data) > left[0]:
                    raise OSError(errno.ENOSPC, "No space left on device")
                left[0] -= len(data)
                return stream.write(data)

            def __getattr__(self, name: str):
                return getattr(stream, name)

        out.stream = Stream()
        return out
