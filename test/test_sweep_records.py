"""occupant sweep off the happy path: what it records (manifest, Parquet metadata, summary, flags), the
ERR without a trigger, a parameter-set file, and the workers' package version."""

from __future__ import annotations

import hashlib
import importlib
import json
import threading
from pathlib import Path

import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import pytest
import yaml
from helpers import run_cli

from occupant_ros import __version__
from occupant_ros.errors import InputError
from occupant_ros.model import Sample
from occupant_ros.model.manoeuvres import braking
from occupant_ros.paths import config_dir
from occupant_ros.sweep._results import METADATA_KEY

ex = importlib.import_module("occupant_ros.sweep._execute")  # the module (the package exports a function of that name)
DESIGN = {"seed": 2, "length": 0.6, "rate": 200.0,
          "fixed": {"manoeuvre": "combined", "onset": 0.1, "duration": 0.4, "occupant": "driver"},
          "grid": {"severity_g": [0.6, 1.2]},
          "random": {"draws": 2, "lateral_share": {"uniform": [0.0, 1.0]}}}


def _design(tmp_path: Path, tree: dict = DESIGN) -> Path:
    path = tmp_path / "design.yaml"
    path.write_text(yaml.safe_dump(tree), encoding="utf-8")
    return path


def test_the_manifest_and_the_parquet_metadata_say_what_ran_with_which_code_and_units(tmp_path):
    design = _design(tmp_path)
    out = tmp_path / "out"
    argv = ["sweep", "--design", str(design), "--output", str(out), "--threshold", "0.0"]
    code, err = run_cli(argv)
    assert code == 0, err
    manifest = json.loads((out / "sweep.json").read_text())
    meta = json.loads(pq.read_schema(out / "results.parquet").metadata[METADATA_KEY])
    for record in (manifest, meta):
        assert record["version"] == __version__
        assert record["command"] == ["occupant", *argv]
        assert record["design_sha256"] == hashlib.sha256(design.read_bytes()).hexdigest()
        assert record["units"]["head_excursion"] == "m" and record["units"]["crash_time"] == "s"
        assert record["units"]["belt_force_peak"] == "N" and record["units"]["severity_g"] == "g"
        assert record["fingerprint"] == manifest["fingerprint"]
    table = pq.read_table(out / "results.parquet")
    assert set(meta["units"]) == set(table.column_names)
    # the summary names what ran (the design's driver, not the --occupant default) and what was swept
    summary = (out / "summary.txt").read_text()
    assert "occupants: driver," in summary and "passenger" not in summary
    assert "swept: grid severity_g [0.6, 1.2]; random (2 draws, seed 2) lateral_share uniform [0, 1]" in summary
    # flagged.csv carries the design's factors
    flagged = pacsv.read_csv(out / "flagged.csv")
    assert flagged.num_rows == table.num_rows == 4
    for name in ("severity_g", "lateral_share", "manoeuvre", "onset", "occupant", "belt", "drive"):
        assert name in flagged.column_names
    assert flagged.column("lateral_share").to_pylist() == table.column("lateral_share").to_pylist()


def test_a_design_whose_err_belt_has_no_trigger_is_refused_before_any_work(tmp_path):
    out = tmp_path / "out"
    code, err = run_cli(["sweep", "--design", str(_design(tmp_path)), "--output", str(out), "--belt", "standard",
                         "err"])
    assert code == 2 and err.count("\n") == 1 and "the ERR would never fire" in err
    assert not out.exists()
    # a trigger in the design, or a time trigger, makes it a sweep
    tree = {**DESIGN, "fixed": {**DESIGN["fixed"], "err_time": 0.05}}
    code, err = run_cli(["sweep", "--design", str(_design(tmp_path, tree)), "--output", str(out), "--belt", "err"])
    assert code == 0, err
    assert set(pq.read_table(out / "results.parquet").column("err_trigger").to_pylist()) == {"signal"}
    code, err = run_cli(["sweep", "--design", str(_design(tmp_path)), "--output", str(tmp_path / "timed"),
                         "--belt", "err", "--set", "err.activation_time=0.1"])
    assert code == 0, err
    assert set(pq.read_table(tmp_path / "timed" / "results.parquet").column("err_trigger").to_pylist()) == {"time"}


def test_cases_whose_err_belt_has_no_trigger_are_counted_and_warned(tmp_path):
    cases = tmp_path / "cases"
    cases.mkdir()
    s = braking(length=0.5, rate=200.0)
    rows = ["t,ax,ay,yaw_rate"] + [",".join(repr(float(v)) for v in r[:4]) for r in s]
    (cases / "plain.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    rows = ["t,ax,ay,yaw_rate,err"] + [",".join(repr(float(v)) for v in (*r[:4], float(r[Sample.T] >= 0.1)))
                                       for r in s]
    (cases / "signal.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    out = tmp_path / "out"
    code, err = run_cli(["sweep", "--cases", str(cases), "--output", str(out), "--belt", "standard", "err"])
    assert code == 0, err
    assert "warning: 1 belt=err rows had no ERR trigger" in err and "warning: 1 belt=err" in (out / "summary.txt").read_text()
    got = {(r["case_id"], r["belt"]): r["err_trigger"] for r in pq.read_table(out / "results.parquet").to_pylist()}
    assert got == {("plain", "err"): "none", ("plain", "standard"): None, ("signal", "err"): "signal",
                   ("signal", "standard"): None}


def test_a_parameter_set_file_is_what_the_sweep_runs(tmp_path):
    tree = yaml.safe_load((config_dir() / "parameter_sets.yaml").read_text(encoding="utf-8"))
    design = _design(tmp_path)
    same = tmp_path / "same.yaml"
    same.write_text(yaml.safe_dump(tree), encoding="utf-8")
    code, err = run_cli(["sweep", "--design", str(design), "--output", str(tmp_path / "bundled")])
    assert code == 0, err
    code, err = run_cli(["sweep", "--design", str(design), "--output", str(tmp_path / "same"),
                         "--parameter-sets", str(same)])
    assert code == 0, err
    a, b = (pq.read_table(tmp_path / d / "results.parquet") for d in ("bundled", "same"))
    assert a.column("head_xy_peak").to_pylist() == b.column("head_xy_peak").to_pylist()
    manifest = json.loads((tmp_path / "same" / "sweep.json").read_text())
    assert manifest["parameter_sets_sha256"] == hashlib.sha256(same.read_bytes()).hexdigest()
    # a file with other values for DD is another sweep: other numbers, and the first output refuses it
    tree["double"]["DD"] = {**tree["double"]["DD"], "k_theta1": 0.5 * tree["double"]["DD"]["k_theta1"]}
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump(tree), encoding="utf-8")
    code, err = run_cli(["sweep", "--design", str(design), "--output", str(tmp_path / "other"),
                         "--parameter-sets", str(other)])
    assert code == 0, err
    c = pq.read_table(tmp_path / "other" / "results.parquet")
    assert c.column("head_xy_peak").to_pylist() != a.column("head_xy_peak").to_pylist()
    code, err = run_cli(["sweep", "--design", str(design), "--output", str(tmp_path / "same"),
                         "--parameter-sets", str(other)])
    assert code == 2 and "holds a different sweep" in err
    code, err = run_cli(["sweep", "--design", str(design), "--output", str(tmp_path / "bad"),
                         "--parameter-sets", str(same), "--parameter-set", "NOPE"])
    assert code == 2 and err.count("\n") == 1 and str(same) in err and "NOPE" in err


def test_the_worker_version_check_names_the_first_worker_that_differs():
    ex.check_worker_versions({"tcp://a:1": __version__, "tcp://b:2": __version__})
    with pytest.raises(InputError, match=r"1 of 2 Dask worker\(s\) import no occupant_ros \(first: tcp://b:2\)"):
        ex.check_worker_versions({"tcp://a:1": __version__, "tcp://b:2": None})
    with pytest.raises(InputError, match="import occupant_ros 0.0.1 .*this client " + __version__):
        ex.check_worker_versions({"tcp://a:1": "0.0.1"})
    with pytest.raises(InputError, match="no workers"):
        ex.check_worker_versions({})


def test_the_version_probe_runs_where_the_package_is_missing():
    # the probe travels by value: a process that cannot import occupant_ros loads it and answers None
    import subprocess
    import sys

    import cloudpickle

    data = cloudpickle.dumps(ex._worker_version_probe())
    code = ("import pickle, sys; sys.modules['occupant_ros'] = None; "
            "print(repr(pickle.loads(sys.stdin.buffer.read())()))")
    done = subprocess.run([sys.executable, "-c", code], input=data, capture_output=True, check=True)
    assert done.stdout.strip() == b"None"
    assert ex._worker_version_probe()() == __version__


class _SilentClient:
    """A client whose cluster never answers."""

    def __init__(self) -> None:
        self.release = threading.Event()

    def wait_for_workers(self, n, timeout=None):
        self.release.wait()

    def run(self, fn, on_error="raise"):
        return {}


class _Client:
    def __init__(self, answers) -> None:
        self.answers = answers

    def wait_for_workers(self, n, timeout=None):
        return None

    def run(self, fn, on_error="raise"):
        return {w: (a if a is not _PROBE else fn()) for w, a in self.answers.items()}


_PROBE = object()


def test_a_cluster_that_does_not_answer_is_an_error_within_the_timeout():
    client = _SilentClient()
    try:
        with pytest.raises(InputError, match="did not report their occupant_ros version within 0.2 s"):
            ex.worker_versions(client, timeout=0.2)
    finally:
        client.release.set()


def test_worker_answers_are_versions_or_a_one_line_error():
    assert ex.worker_versions(_Client({"tcp://a:1": _PROBE})) == {"tcp://a:1": __version__}
    with pytest.raises(InputError, match="Dask worker tcp://b:2 cannot run the version check .*ModuleNotFoundError"):
        ex.worker_versions(_Client({"tcp://a:1": _PROBE, "tcp://b:2": ModuleNotFoundError("no module x\nmore")}))
