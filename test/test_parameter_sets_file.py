"""--parameter-sets FILE on simulate, replay and tune, and the node's parameter_sets_file."""

from __future__ import annotations

import json
import os
import socket
import threading
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import REPO, run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from occupant_ros.config import ConfigError, choose_parameter_sets, load_model_config, parse_parameter_sets
from occupant_ros.paths import config_dir
from occupant_ros.recording import open_recording

BAG = REPO / "bags" / "safer_longitudinal_braking_standard.mcap"
TUNING_BAG = REPO / "bags" / "safer_lateral_combined_standard.mcap"


def sets_file(path: Path, rename: dict[str, str] | None = None, scale_k_phi: float = 1.0,
              scale_k_theta1: float = 1.0) -> Path:
    """A copy of the bundled file with double sets renamed and k_phi, k_theta1 scaled (inside the bounds)."""
    tree = yaml.safe_load((config_dir() / "parameter_sets.yaml").read_text())
    tree.pop("provenance", None)
    out = {}
    for name, values in tree["double"].items():
        v = dict(values)
        v["k_phi"] = min(v["k_phi"] * scale_k_phi, tree["bounds"]["double"]["k_phi"][1])
        v["k_theta1"] = min(v["k_theta1"] * scale_k_theta1, tree["bounds"]["double"]["k_theta1"][1])
        out[(rename or {}).get(name, name)] = v
    tree["double"] = out
    path.write_text(yaml.safe_dump(tree, sort_keys=False))
    return path


# --------------------------------------------------------------------------- choosing sets
def test_one_file_keeps_the_names_and_its_default(tmp_path: Path) -> None:
    f = sets_file(tmp_path / "tuned.yaml", rename={n: "T" + n[1] for n in "DA DB DC DD DE DF DG".split()})
    family = choose_parameter_sets("double", [f], family=True)
    assert [c.label for c in family] == ["TA", "TB", "TC", "TD", "TE", "TF", "TG"]
    assert all(c.file == f and c.label == c.name for c in family)
    # no DD in this file: the middle set of its family is the default
    assert [c.label for c in choose_parameter_sets("double", [f])] == ["TD"]


def test_several_files_label_clashing_names_by_file_stem(tmp_path: Path) -> None:
    a = sets_file(tmp_path / "shipped.yaml")
    b = sets_file(tmp_path / "tuned.yaml", scale_k_phi=0.9)
    labels = [c.label for c in choose_parameter_sets("double", [a, b], family=True)]
    assert labels[:2] == ["shipped:DA", "shipped:DB"] and labels[7:9] == ["tuned:DA", "tuned:DB"]
    assert len(set(labels)) == 14
    (one,) = choose_parameter_sets("double", [a, b], parameter_set="tuned:DC")
    assert (one.name, one.file) == ("DC", b)
    with pytest.raises(ConfigError, match="several files"):
        choose_parameter_sets("double", [a, b], parameter_set="DC")
    # distinct names stay as they are
    c = sets_file(tmp_path / "t2.yaml", rename={"DA": "XA"})
    labels = [x.label for x in choose_parameter_sets("double", [a, c], family=True)]
    assert "XA" in labels and "shipped:DB" in labels and "t2:DB" in labels


def test_the_same_file_twice_or_two_files_of_one_stem_are_refused(tmp_path: Path) -> None:
    a = sets_file(tmp_path / "sets.yaml")
    with pytest.raises(ConfigError, match="given twice"):
        choose_parameter_sets("double", [a, a])
    (tmp_path / "other").mkdir()
    b = sets_file(tmp_path / "other" / "sets.yaml")
    with pytest.raises(ConfigError, match="rename"):
        choose_parameter_sets("double", [a, b], family=True)


# --------------------------------------------------------------------------- simulate
def test_simulate_runs_the_sets_of_the_given_file(tmp_path: Path) -> None:
    f = sets_file(tmp_path / "soft.yaml", scale_k_phi=0.5)
    outs = []
    for extra in ([], ["--parameter-sets", str(f)]):
        out = tmp_path / f"out{len(outs)}.csv"
        code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(out), *extra])
        assert code == 0, err
        outs.append(np.genfromtxt(out, delimiter=",", names=True))
    assert not np.allclose(outs[0]["head_x"], outs[1]["head_x"])
    # the file's DD, not the bundled one
    cfg = load_model_config(parameter_set="DD", parameter_sets_yaml=f)
    assert cfg.parameters.stiffness[1] == pytest.approx(
        0.5 * load_model_config(parameter_set="DD").parameters.stiffness[1])


@settings(max_examples=25)
@given(text=st.text(max_size=200))
def test_an_unreadable_sets_file_is_one_line_naming_it_and_writes_nothing(tmp_path_factory, text: str) -> None:
    tmp = tmp_path_factory.mktemp("bad")
    bad = tmp / "bad.yaml"
    bad.write_text(text, encoding="utf-8")
    for argv in (["simulate", "--manoeuvre", "braking", "--output", str(tmp / "o.csv")],
                 ["replay", str(BAG), "--report", str(tmp / "r")]):
        code, err = run_cli([*argv, "--parameter-sets", str(bad)])
        assert code == 2, err
        assert len(err.strip().splitlines()) == 1 and str(bad) in err and "Traceback" not in err
    assert not (tmp / "o.csv").exists() and not (tmp / "r").exists()


def test_a_missing_sets_file_is_refused(tmp_path: Path) -> None:
    code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(tmp_path / "o.csv"),
                         "--parameter-sets", str(tmp_path / "none.yaml")])
    assert code == 2 and "none.yaml" in err and "cannot read" in err


# --------------------------------------------------------------------------- replay
@pytest.mark.slow
def test_replay_compares_two_files_in_one_run(tmp_path: Path) -> None:
    a = sets_file(tmp_path / "shipped.yaml")
    b = sets_file(tmp_path / "tuned.yaml", scale_k_theta1=0.8)  # a braking recording: the forward stiffness
    out = tmp_path / "r" / "pred.mcap"
    code, err = run_cli(["replay", str(BAG), "--report", str(tmp_path / "r"), "--parameter-sets", str(a),
                         "--parameter-sets", str(b), "--parameter-set", "shipped:DD", "--output-bag", str(out)])
    assert code == 0, err  # one set named
    code, err = run_cli(["replay", str(BAG), "--report", str(tmp_path / "r2"), "--parameter-sets", str(a),
                         "--parameter-sets", str(b), "--output-bag", str(out.with_name("two.mcap"))])
    assert code == 0, err  # default: each file's default set
    doc = json.loads((tmp_path / "r2" / "metrics.json").read_text())
    entries = {(e["parameter_set"], e["channel"]): e["metrics"] for e in doc["results"]}
    assert {s for s, _ in entries} == {"shipped:DD", "tuned:DD"}
    assert entries[("shipped:DD", "head_x")]["rmse"] != entries[("tuned:DD", "head_x")]["rmse"]
    with open_recording(out.with_name("two.mcap")) as rec:
        assert {"/occupant/shipped_DD/head_displacement", "/occupant/tuned_DD/head_displacement"} <= set(rec.topics())


# --------------------------------------------------------------------------- tune
@pytest.mark.slow
def test_tune_reads_bounds_from_the_file_and_names_sets_with_the_prefix(tmp_path: Path) -> None:
    base = tmp_path / "narrow.yaml"
    tree = yaml.safe_load(sets_file(tmp_path / "tmp.yaml").read_text())
    tree["bounds"]["double"]["k_phi"] = [900.0, 1300.0]
    for v in tree["double"].values():
        v["k_phi"] = 1000.0
    base.write_text(yaml.safe_dump(tree, sort_keys=False))
    out = tmp_path / "tuned.yaml"
    code, err = run_cli(["tune", str(TUNING_BAG), "--model", "double", "--particles", "4", "--iterations", "2",
                         "--target", "mean", "--parameter-sets", str(base), "--prefix", "T", "--output", str(out)])
    assert code == 0, err
    sets = parse_parameter_sets(yaml.safe_load(out.read_text()))["double"]
    assert "TM" in sets and "DD" in sets  # the base's sets are kept beside the tuned one
    assert 900.0 <= sets["TM"].stiffness[1] <= 1300.0
    # the tuned file replays beside the shipped one, without name clashes
    code, err = run_cli(["replay", str(BAG), "--report", str(tmp_path / "r"), "--parameter-sets", str(out),
                         "--parameter-set", "TM"])
    assert code == 0, err


@pytest.mark.parametrize("prefix", ["", "1T", "T-", "T" * 17, "T/"])
def test_tune_refuses_a_bad_prefix(tmp_path: Path, prefix: str) -> None:
    code, err = run_cli(["tune", str(TUNING_BAG), "--model", "double", "--prefix", prefix,
                         "--output", str(tmp_path / "o.yaml")])
    assert code == 2 and "--prefix" in err and not (tmp_path / "o.yaml").exists()


# --------------------------------------------------------------------------- node
def test_node_parameter_points_at_a_sets_file(tmp_path: Path) -> None:
    from occupant_ros.node import _parameters as P

    f = sets_file(tmp_path / "soft.yaml", scale_k_phi=0.5)
    s = P.settings_from_values({"parameter_sets_file": str(f)})
    assert "parameter_sets_file" in P.STRUCTURAL
    cfg = P.build_configs(s)[0]
    assert cfg.parameters.stiffness[1] == pytest.approx(load_model_config(parameter_sets_yaml=f).parameters.stiffness[1])
    bad = tmp_path / "bad.yaml"
    bad.write_text("double: [")
    with pytest.raises(ConfigError, match="bad.yaml"):
        P.build_configs(P.settings_from_values({"parameter_sets_file": str(bad)}))


# --------------------------------------------------------------------------- not a regular file
def _special(kind: str, where: Path) -> Path:
    """A path under `where` that is a `kind` (fifo, directory, socket, link to a fifo) or a device."""
    if kind == "device":
        return Path(os.devnull)
    path = where / kind
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "directory":
        path.mkdir()
    elif kind == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(path))
        sock.close()
    else:
        os.mkfifo(where / "target")
        path.symlink_to(where / "target")
    return path


def _in_thread(call) -> threading.Thread:
    """call() in a daemon thread: a read that blocks (a FIFO with no writer) must fail the test, not hang it."""
    t = threading.Thread(target=call, daemon=True)
    t.start()
    t.join(timeout=60.0)  # bounds a hang only: the refusal comes before any read
    return t


@pytest.mark.parametrize("kind", ["fifo", "directory", "socket", "link to a fifo", "device"])
def test_a_sets_file_that_is_not_a_regular_file_is_refused_before_it_is_read(tmp_path: Path, kind: str) -> None:
    from occupant_ros.node import _parameters as P

    path = _special(kind, tmp_path)
    outcomes: list[str] = []

    def load() -> None:
        for load_one in (lambda: load_model_config(parameter_sets_yaml=path),
                         lambda: P.build_configs(P.settings_from_values({"parameter_sets_file": str(path)}))):
            try:
                load_one()
            except ConfigError as exc:
                outcomes.append(str(exc))
        code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(tmp_path / "o.csv"),
                             "--parameter-sets", str(path)])
        outcomes.append(f"{code} {err.strip()}")

    assert not _in_thread(load).is_alive(), f"reading {kind} {path} blocked"
    # a socket cannot even be opened (ENXIO); the rest are opened without blocking, then refused
    reason = f"{path}: cannot read (" + ("No such device or address)" if kind == "socket" else "not a regular file)")
    assert outcomes[:2] == [reason] * 2
    code, err = outcomes[2].split(" ", 1)
    assert code == "2" and "\n" not in err and reason in err
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.slow
@pytest.mark.ros
def test_the_managed_node_refuses_a_fifo_and_keeps_answering(tmp_path: Path) -> None:
    from lifecycle_msgs.msg import State, Transition
    from ros_helpers import stop_process
    from test_lifecycle_node import managed

    fifo, other = tmp_path / "sets.fifo", tmp_path / "other.fifo"
    os.mkfifo(fifo)
    os.mkfifo(other)
    with managed("model:=double", f"parameter_sets_file:={fifo}") as (p, orch):
        assert not orch.transition(Transition.TRANSITION_CONFIGURE)  # answered: the file was not opened
        assert orch.state() == State.PRIMARY_STATE_UNCONFIGURED
        (refused,) = orch.set(parameter_sets_file=str(other))
        assert not refused.successful and refused.reason == f"{other}: cannot read (not a regular file)"
        (ok,) = orch.set(parameter_sets_file="")
        assert ok.successful, ok.reason
        assert orch.transition(Transition.TRANSITION_CONFIGURE)
        (refused,) = orch.set(parameter_sets_file=str(fifo))  # configured: the same refusal
        assert not refused.successful and "not a regular file" in refused.reason
        assert orch.state() == State.PRIMARY_STATE_INACTIVE
        err = stop_process(p)  # SIGINT: exit 0, no traceback
    assert f"configure refused: {fifo}: cannot read (not a regular file)" in err


@pytest.mark.ros
def test_the_node_started_on_a_fifo_exits_2_with_one_line(tmp_path: Path) -> None:
    import subprocess
    import sys

    from test_node_process import node_env

    fifo = tmp_path / "sets.fifo"
    os.mkfifo(fifo)
    run = subprocess.run([sys.executable, "-m", "occupant_ros.node", "--ros-args", "-p",
                          f"parameter_sets_file:={fifo}"], env=node_env(), capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 2, run.stderr
    assert run.stderr.strip() == f"occupant_node: error: {fifo}: cannot read (not a regular file)"


# --------------------------------------------------------------------------- hostile files and values
@given(kind=st.sampled_from(["bytes", "flow", "block"]), data=st.binary(min_size=1, max_size=300),
       depth=st.integers(65, 20_000), command=st.sampled_from(["simulate", "replay"]))
def test_a_binary_or_deep_parameter_sets_file_exits_2_in_one_line(tmp_path_factory: pytest.TempPathFactory,
                                                                  kind: str, data: bytes, depth: int,
                                                                  command: str) -> None:
    tmp = tmp_path_factory.mktemp("hostile")
    bad = tmp / "sets.yaml"
    if kind == "bytes":
        bad.write_bytes(b"\x00" + data)  # a NUL: never a YAML document
    else:
        bad.write_text("double:\n  DA: " + ("[" * depth + "]" * depth if kind == "flow"
                                            else "\n  " + "- " * depth + "1"), encoding="utf-8")
    argv = (["simulate", "--manoeuvre", "braking", "--output", str(tmp / "o.csv")] if command == "simulate"
            else ["replay", str(BAG), "--report", str(tmp / "r")])
    code, err = run_cli([*argv, "--parameter-sets", str(bad)])
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith(f"occupant {command}: error:"), err
    assert "sets.yaml" in lines[0]
    assert not (tmp / "o.csv").exists() and not (tmp / "r").exists()


@given(depth=st.integers(65, 20_000), flow=st.booleans(), key=st.sampled_from(["seat.stiffness", "a\nb", "x y"]))
def test_a_deeply_nested_set_value_exits_2_in_one_line(tmp_path_factory: pytest.TempPathFactory, depth: int,
                                                       flow: bool, key: str) -> None:
    out = tmp_path_factory.mktemp("set") / "o.csv"
    value = "[" * depth + "]" * depth if flow else "- " * depth + "1"
    code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(out), "--set", f"{key}={value}"])
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("occupant simulate: error: --set "), err
    assert "nest" in lines[0] and not out.exists()
