"""A node on an empty numba cache: it says it compiles, answers its parameters meanwhile, and a Ctrl-C
then ends it cleanly; `occupant warmup` fills the cache a later node finds.

Each process here gets a NUMBA_CACHE_DIR of its own, empty, so the compile really happens.
"""

from __future__ import annotations

import io
import subprocess
import sys
import time
from contextlib import redirect_stdout
from pathlib import Path

import pytest
from rcl_interfaces.srv import GetParameters
from ros_helpers import spinning_node, stop_process, wait_for
from test_node_process import node_env
from test_sweep import quiet, small_plan

from occupant_ros.cli import main as occupant
from occupant_ros.node._occupant_node import COMPILING
from occupant_ros.sweep import execute


def _env(cache: Path) -> dict[str, str]:
    return {**node_env(), "NUMBA_CACHE_DIR": str(cache)}


def _is_cold(cache: Path) -> bool:
    code = "from occupant_ros.node import warmup; print(warmup.is_cold())"
    out = subprocess.run([sys.executable, "-c", code], env=_env(cache), capture_output=True, text=True, check=True)
    return out.stdout.strip() == "True"


@pytest.mark.ros
def test_a_cold_node_says_it_compiles_answers_parameters_and_exits_0_on_ctrl_c(tmp_path: Path) -> None:
    p = subprocess.Popen([sys.executable, "-m", "occupant_ros.node", "--ros-args", "-r", "__ns:=/cold"],
                         env=_env(tmp_path / "numba"), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = p.stderr.readline()  # the node's first line, before any compile
        assert COMPILING in first, first
        with spinning_node("cold_tester") as tester:
            client = tester.create_client(GetParameters, "/cold/occupant_node/get_parameters")
            assert client.wait_for_service(timeout_sec=120.0), f"no parameter service: {p.poll()}"
            fut = client.call_async(GetParameters.Request(names=["model", "frame_id"]))
            assert wait_for(fut.done)
            assert [v.string_value for v in fut.result().values] == ["double", "base_link"]
            # still compiling: the model's topics are not up yet (the compile takes tens of seconds)
            assert tester.count_publishers("/cold/head_displacement") == 0
        err = first + stop_process(p)  # Ctrl-C during the compile: exit 0, no traceback
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert "model double" not in err  # it never got as far as building the model


def test_warm_node_kernels_are_found_by_a_later_process(tmp_path: Path) -> None:
    cache = tmp_path / "numba"
    assert _is_cold(cache)
    code = "from occupant_ros.node import warmup; warmup.warm()"
    subprocess.run([sys.executable, "-c", code], env=_env(cache), capture_output=True, check=True)
    assert not _is_cold(cache)


def test_occupant_warmup_compiles_every_part() -> None:
    out = io.StringIO()
    with redirect_stdout(out):
        assert occupant(["warmup"]) == 0
    line = out.getvalue()
    assert line.startswith("occupant warmup: compiled model ") and all(
        f" {part} " in line for part in ("sweep", "rating", "node")), line


def test_the_sweeps_wall_time_counts_from_the_commands_start(tmp_path: Path) -> None:
    plan = small_plan()
    started = time.perf_counter() - 100.0  # as if building the plan (and compiling) had taken 100 s
    outcome = execute(plan, tmp_path / "out", progress=quiet(plan.n_cases), started=started)
    assert outcome.elapsed >= 100.0
    assert f"wall time of this run: {outcome.elapsed:.1f} s" in outcome.summary
