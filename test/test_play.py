"""`occupant play`: every message delivered in order over real DDS, /clock, remaps, bad input.

conftest.py keeps DDS on loopback in a pid-derived domain.
"""

from __future__ import annotations

import contextlib
import io
import time
from pathlib import Path

import pytest
from ros_helpers import ExecutorThread

from occupant_ros import cli
from occupant_ros.cli.play import PlayError, message_class, parse_remap
from occupant_ros.errors import RecordingError
from occupant_ros.recording import DatasetMetadata, Provenance, RecordingWriter, Subjects

N_IMU = 300
RATE_HZ = 200.0


def _metadata() -> DatasetMetadata:
    prov = {k: Provenance("assumed", "assumed", "test") for k in ("seat_back_angle_deg", "sensor_to_hip_m",
                                                                  "onset_s", "subjects")}
    return DatasetMetadata(
        study="test", dataset_no=None, manoeuvre="braking", occupant="passenger", belt="standard",
        err_settings=None, seat_back_angle_deg=104.0, sensor_to_hip_m=(0.0, 0.0, 0.0), subjects=Subjects(1, 0),
        corridor_definition="mean_sd", onset_s=0.5, sources=("test",), provenance=prov,
    )


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("play") / "play.mcap"
    with RecordingWriter(path, _metadata()) as w:
        for i in range(N_IMU):
            t = 50.0 + i / RATE_HZ
            w.write_imu(t, -0.01 * i, 0.0, 0.0)
            if i % 100 == 50:
                w.write_err(t, i % 200 == 50)
    return path


def test_parse_remap_and_message_class() -> None:
    assert parse_remap("/vehicle/imu:=/imu") == ("/vehicle/imu", "/imu")
    with pytest.raises(PlayError):
        parse_remap("/vehicle/imu=/imu")
    assert message_class("sensor_msgs/msg/Imu").__name__ == "Imu"
    with pytest.raises(PlayError, match="not installed"):
        message_class("no_such_pkg/msg/Thing")
    assert issubclass(PlayError, RecordingError)


def _run_cli(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as exc:
            code = int(exc.code)
    return code, err.getvalue()


@pytest.mark.ros
def test_play_refuses_garbage_and_unknown_topics(bag: Path, tmp_path: Path) -> None:
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 50)
    code, stderr = _run_cli(["play", str(garbage)])
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and "garbage.mcap" in stderr
    code, stderr = _run_cli(["play", str(bag), "--topics", "/nope"])
    assert code == 2
    (line,) = stderr.strip().splitlines()
    assert "/nope" in line and "/vehicle/imu" in line  # lists the topics that are there
    code, stderr = _run_cli(["play", str(bag), "--rate", "0"])
    assert code == 2 and "rate" in stderr


@pytest.mark.ros
def test_play_delivers_every_message_in_order_with_clock(bag: Path) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Bool

    from occupant_ros.cli.play import RecordingPlayer

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        sub_node = rclpy.create_node("play_test_subscriber", context=context)
        player_node = rclpy.create_node("play_test_player", context=context)
        qos = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE)
        got_imu: list[tuple[float, float]] = []
        got_err: list[bool] = []
        got_clock: list[float] = []
        sub_node.create_subscription(
            Imu, "/imu", lambda m: got_imu.append((m.header.stamp.sec + m.header.stamp.nanosec * 1e-9,
                                                   m.linear_acceleration.x)), qos)
        sub_node.create_subscription(Bool, "/vehicle/err_command", lambda m: got_err.append(m.data), qos)
        sub_node.create_subscription(Clock, "/clock", lambda m: got_clock.append(m.clock.sec + m.clock.nanosec * 1e-9),
                                     qos)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(sub_node)
        spinner = ExecutorThread(executor)

        player = RecordingPlayer(player_node, bag, rate=4.0, remaps={"/vehicle/imu": "/imu"},
                                 delay_s=0.2, wait_for_subscribers=["/imu", "/vehicle/err_command"])
        started = time.monotonic()
        count = player.play()
        elapsed = time.monotonic() - started
        deadline = time.monotonic() + 5.0
        while len(got_imu) < N_IMU and time.monotonic() < deadline:
            time.sleep(0.05)
        spinner.stop()
    finally:
        rclpy.shutdown(context=context)

    expected = [(50.0 + i / RATE_HZ, -0.01 * i) for i in range(N_IMU)]
    assert count == N_IMU + len(got_err) and len(got_err) == 3
    assert [round(t, 6) for t, _ in got_imu] == [round(t, 6) for t, _ in expected]
    assert [x for _, x in got_imu] == pytest.approx([x for _, x in expected])
    assert got_err == [True, False, True]
    # timing: 1.5 s of recording at 4x = 0.37 s after the delay, not as fast as possible
    span = (N_IMU - 1) / RATE_HZ / 4.0
    assert span <= elapsed < span + 3.0
    assert got_clock and got_clock == sorted(got_clock)
    assert got_clock[0] == pytest.approx(50.0) and got_clock[-1] <= 50.0 + (N_IMU - 1) / RATE_HZ + 1e-9
    assert len(got_clock) > 100  # ~100 Hz of recording time over 1.5 s
