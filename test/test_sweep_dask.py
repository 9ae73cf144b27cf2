"""occupant sweep on Dask: a local cluster, an existing scheduler, a worker killed mid-sweep.

Every cluster here listens on loopback only. Waits are for conditions, never for times.
"""

from __future__ import annotations

import io
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from occupant_ros.sweep import DesignSource, Plan, Progress, execute, make_settings, parse_design

distributed = pytest.importorskip("distributed")
cloudpickle = pytest.importorskip("cloudpickle")

sys.path.insert(0, str(Path(__file__).parent))
from ros_helpers import wait_for  # noqa: E402
from test_sweep import SMALL, same_bits  # noqa: E402

# the workers unpickle this module's gated source by value: they need not import the tests
cloudpickle.register_pickle_by_value(sys.modules[__name__])


def settings():
    return make_settings("double", None, False, ["passenger"], ["standard", "err"], ["lhd"], {})


def plan(partition: int = 2) -> Plan:
    return Plan(DesignSource(parse_design(SMALL)), settings(), partition)


def quiet(n: int) -> Progress:
    return Progress(n, io.StringIO())


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as c:
        yield c


@pytest.fixture(scope="module")
def embedded(tmp_path_factory):
    out = tmp_path_factory.mktemp("embedded")
    execute(plan(), out, progress=quiet(8))
    return pq.read_table(out / "results.parquet")


def test_local_cluster_gives_the_embedded_results_bit_for_bit(tmp_path, embedded):
    out = tmp_path / "out"
    outcome = execute(plan(), out, workers=2, progress=quiet(8))
    assert outcome.computed == 4
    same_bits(embedded, pq.read_table(out / "results.parquet"))


def test_an_existing_scheduler_gives_the_same_results(tmp_path, embedded, cluster):
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    out = tmp_path / "out"
    execute(Plan(DesignSource(parse_design(SMALL)), settings(), 3), out, scheduler=cluster.scheduler_address,
            progress=quiet(8))
    same_bits(embedded, pq.read_table(out / "results.parquet"))


def test_an_unreachable_scheduler_is_a_one_line_error(tmp_path, capsys):
    from occupant_ros.cli import main

    d = tmp_path / "design.yaml"
    import yaml

    d.write_text(yaml.safe_dump(SMALL), encoding="utf-8")
    # a port nobody listens on: bind one, close it, use it
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    rc = main(["sweep", "--design", str(d), "--output", str(tmp_path / "out"), "--scheduler",
               f"tcp://127.0.0.1:{port}"])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot connect" in err[0]


@dataclass(frozen=True)
class _GatedBatch:
    inner: object
    index: int
    gate: str

    def _wait(self) -> None:
        # partitions after the first wait for the gate: the sweep is surely mid-way when a worker dies
        if self.index > 0:
            while not os.path.exists(self.gate):
                time.sleep(0.01)

    def load(self):
        self._wait()
        return self.inner.load()

    def load_block(self):
        self._wait()
        return self.inner.load_block()


class GatedSource:
    def __init__(self, inner: DesignSource, gate: Path) -> None:
        self.inner = inner
        self.gate = str(gate)
        self.description = inner.description
        self.meta_columns = inner.meta_columns
        self.size = 2

    def __len__(self) -> int:
        return len(self.inner)

    def case_id(self, i: int) -> str:
        return self.inner.case_id(i)

    def batch(self, start: int, stop: int) -> _GatedBatch:
        return _GatedBatch(self.inner.batch(start, stop), start // self.size, self.gate)

    def fingerprint(self) -> str:
        return self.inner.fingerprint()


def test_a_worker_killed_mid_sweep_loses_and_duplicates_nothing(tmp_path, embedded):
    from distributed import Client, LocalCluster

    gate = tmp_path / "gate"
    out = tmp_path / "out"
    p = Plan(GatedSource(DesignSource(parse_design(SMALL)), gate), settings(), 2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
        result: dict = {}

        def run() -> None:
            try:
                result["outcome"] = execute(p, out, client=client, progress=quiet(8))
            except BaseException as exc:  # reported by the assertion below
                result["error"] = exc

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        first = out / "partitions" / "part-00000.parquet"
        assert wait_for(first.exists, timeout=120.0)

        def busy_worker():
            # a worker that is running a (gated) partition right now
            for addr, keys in client.processing().items():
                if any("occupant-sweep" in str(k) for k in keys):
                    return addr
            return None

        assert wait_for(lambda: busy_worker() is not None, timeout=120.0)
        victim = busy_worker()
        pids = client.run(os.getpid)
        os.kill(pids[victim], signal.SIGKILL)
        assert wait_for(lambda: victim not in client.scheduler_info()["workers"], timeout=120.0)
        gate.touch()
        thread.join(timeout=600.0)
        assert not thread.is_alive()
    assert "error" not in result, result.get("error")
    assert result["outcome"].computed == 4
    files = sorted(p.name for p in (out / "partitions").iterdir())
    assert files == [f"part-{k:05d}.parquet" for k in range(4)]  # no temporary left, none twice
    same_bits(embedded, pq.read_table(out / "results.parquet"))


def test_csv_cases_on_a_cluster_are_read_by_the_workers_with_the_same_results(tmp_path, cluster):
    from test_sweep import _cases, _csv

    from occupant_ros.cli._csvio import read_samples
    from occupant_ros.sweep import open_cases

    d = tmp_path / "cases"
    d.mkdir()
    for name, s in _cases().items():
        _csv(d / f"{name}.csv", s)
    (d / "broken.csv").write_text("t,ax\n0,0\n", encoding="utf-8")
    tables = []
    for where in ("embedded", "cluster"):
        out = tmp_path / where
        source = open_cases(d, read_samples)
        p = Plan(source, settings(), 2)
        kw = {"scheduler": cluster.scheduler_address} if where == "cluster" else {}
        outcome = execute(p, out, progress=quiet(4), **kw)
        assert outcome.failed == 1
        tables.append(pq.read_table(out / "results.parquet"))
    same_bits(tables[0], tables[1])
    broken = [r for r in tables[1].to_pylist() if r["case_id"] == "broken"]
    assert broken and all("missing column 'ay'" in r["error"] for r in broken)
