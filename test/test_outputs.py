"""Every file occupant_ros writes: never onto a link, device, FIFO, directory or an input; atomic; no leftovers."""

from __future__ import annotations

import os
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import REPO, dataset_metadata, run_cli

from occupant_ros.cli import _report as report
from occupant_ros.errors import OutputError, RecordingError
from occupant_ros.outputs import TEMP_PREFIX, AtomicFile, atomic_output, check_output_path, remove_stale_temporaries
from occupant_ros.paths import bags_dir
from occupant_ros.recording import RecordingWriter

GOOD_CSV = "t,ax,ay,yaw_rate\n" + "".join(f"{i / 1000:.3f},{-5.0 if i > 20 else 0.0},0,0\n" for i in range(60))


def one_error_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "error" in lines[0] and "Traceback" not in stderr, stderr
    return lines[0]


def temporaries(directory: Path) -> list[Path]:
    return sorted(p for p in directory.iterdir() if p.name.startswith(TEMP_PREFIX))


@pytest.fixture
def csv_in(tmp_path: Path) -> Path:
    path = tmp_path / "in.csv"
    path.write_text(GOOD_CSV)
    return path


# --------------------------------------------------------------------------- special files
def test_simulate_refuses_a_fifo_and_leaves_it_a_fifo(tmp_path: Path, csv_in: Path) -> None:
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    code, err = run_cli(["simulate", "--input", str(csv_in), "--output", str(fifo)])
    assert code == 2 and "is a FIFO" in one_error_line(err)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert not temporaries(tmp_path)


def test_simulate_refuses_a_device_node(tmp_path: Path, csv_in: Path) -> None:
    node = tmp_path / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # what /dev/null is, under tmp
    except (PermissionError, OSError) as exc:
        pytest.skip(f"cannot make a character device here ({exc})")
    code, err = run_cli(["simulate", "--input", str(csv_in), "--output", str(node)])
    assert code == 2 and "character device" in one_error_line(err)
    assert stat.S_ISCHR(os.lstat(node).st_mode)


def test_simulate_refuses_a_socket(tmp_path: Path, csv_in: Path) -> None:
    import socket

    path = tmp_path / "s.sock"
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind(str(path))
        code, err = run_cli(["simulate", "--input", str(csv_in), "--output", str(path)])
    assert code == 2 and "socket" in one_error_line(err)


def test_simulate_output_directory_is_one_line(tmp_path: Path, csv_in: Path) -> None:
    code, err = run_cli(["simulate", "--input", str(csv_in), "--output", str(tmp_path)])
    assert code == 2 and "is a directory" in one_error_line(err)
    code, err = run_cli(["simulate", "--input", str(csv_in), "--output", str(tmp_path / "nowhere" / "o.csv")])
    assert code == 2 and "does not exist" in one_error_line(err)


def test_simulate_refuses_a_symlink_at_the_output_and_keeps_its_target(tmp_path: Path, csv_in: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me\n")
    link = tmp_path / "out.csv"
    link.symlink_to(victim)
    code, err = run_cli(["simulate", "--input", str(csv_in), "--output", str(link)])
    assert code == 2 and "symbolic link" in one_error_line(err)
    assert link.is_symlink() and victim.read_text() == "keep me\n"


def test_report_and_bag_never_write_through_links_at_the_old_temporary_names(tmp_path: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me\n")
    rdir = tmp_path / "report"
    rdir.mkdir()
    for name in ("metrics.json.partial", "report.md.partial"):
        (rdir / name).symlink_to(victim)
    report.write_report(rdir, [], [(Path("x.mcap"), "unreadable")])
    assert victim.read_text() == "keep me\n"
    assert (rdir / "metrics.json").is_file() and not (rdir / "metrics.json").is_symlink()
    assert "x.mcap" in (rdir / "report.md").read_text()
    (tmp_path / "out.mcap.partial").symlink_to(victim)
    with RecordingWriter(tmp_path / "out.mcap", dataset_metadata()) as writer:
        writer.write_imu(0.0, 0.0, 0.0, 0.0)
    assert victim.read_text() == "keep me\n"
    assert (tmp_path / "out.mcap").read_bytes()[:8] == b"\x89MCAP0\r\n"


def test_report_refuses_a_link_at_its_final_names_before_writing_anything(tmp_path: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me\n")
    rdir = tmp_path / "report"
    rdir.mkdir()
    (rdir / "report.md").symlink_to(victim)
    with pytest.raises(OutputError, match="symbolic link"):
        report.write_report(rdir, [], [])
    assert sorted(p.name for p in rdir.iterdir()) == ["report.md"]
    assert victim.read_text() == "keep me\n"


def test_recording_writer_refuses_a_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "o.mcap"
    os.mkfifo(fifo)
    with pytest.raises(RecordingError, match="FIFO"):
        RecordingWriter(fifo, dataset_metadata())


def test_tune_refuses_a_bad_output_before_the_search(tmp_path: Path) -> None:
    bag = bags_dir() / "safer_longitudinal_braking_standard.mcap"
    code, err = run_cli(["tune", str(bag), "--model", "single", "--output", str(tmp_path)])
    assert code == 2 and "is a directory" in one_error_line(err)
    code, err = run_cli(["tune", str(bag), "--model", "single", "--output", str(bag)])
    assert code == 2 and "is also an input" in one_error_line(err)


# --------------------------------------------------------------------------- output == input
def test_simulate_refuses_its_input_as_output_under_any_spelling(tmp_path: Path, csv_in: Path) -> None:
    os.link(csv_in, tmp_path / "hard.csv")
    for spelling in (csv_in, tmp_path / "." / "in.csv", tmp_path / "hard.csv"):
        code, err = run_cli(["simulate", "--input", str(csv_in), "--output", str(spelling)])
        assert code == 2 and "is also an input" in one_error_line(err)
    assert csv_in.read_text() == GOOD_CSV


def test_replay_refuses_an_output_bag_naming_an_input(tmp_path: Path) -> None:
    bag = tmp_path / "in.mcap"
    shutil.copy(bags_dir() / "safer_longitudinal_braking_standard.mcap", bag)
    before = bag.read_bytes()
    code, err = run_cli(["replay", str(bag), "--report", str(tmp_path / "r"), "--output-bag", str(bag)])
    assert code == 2 and "is also an input" in one_error_line(err)
    assert bag.read_bytes() == before and not (tmp_path / "r").exists()
    # with several recordings the names are derived: OUT_<stem>.mcap must not be an input either
    other = tmp_path / "out_in.mcap"
    shutil.copy(bag, other)
    code, err = run_cli(["replay", str(bag), str(other), "--report", str(tmp_path / "r"),
                         "--output-bag", str(tmp_path / "out.mcap")])
    assert code == 2 and "is also an input" in one_error_line(err)
    assert other.read_bytes() == before


# --------------------------------------------------------------------------- modes
def test_new_outputs_get_the_umask_mode_and_existing_ones_keep_theirs(tmp_path: Path, csv_in: Path) -> None:
    old = os.umask(0o027)
    try:
        new = tmp_path / "new.csv"
        assert run_cli(["simulate", "--input", str(csv_in), "--output", str(new)])[0] == 0
        assert stat.S_IMODE(os.stat(new).st_mode) == 0o640
        os.umask(0o022)
        kept = tmp_path / "kept.csv"
        kept.write_text("old\n")
        os.chmod(kept, 0o604)
        assert run_cli(["simulate", "--input", str(csv_in), "--output", str(kept)])[0] == 0
        assert stat.S_IMODE(os.stat(kept).st_mode) == 0o604 and kept.read_text().startswith("t,head_x")
        write_here = tmp_path / "plain.txt"
        with atomic_output(write_here) as fh:
            fh.write("x")
        assert stat.S_IMODE(os.stat(write_here).st_mode) == 0o644
    finally:
        os.umask(old)


# --------------------------------------------------------------------------- temporaries
def test_temporaries_are_unpredictable_exclusive_and_gone_after_an_error(tmp_path: Path) -> None:
    a, b = AtomicFile(tmp_path / "o.txt"), AtomicFile(tmp_path / "o.txt")
    assert a.temporary != b.temporary
    assert a.temporary.name.startswith(f"{TEMP_PREFIX}{os.getpid()}-")
    a.discard()
    b.discard()
    with pytest.raises(ZeroDivisionError):
        with atomic_output(tmp_path / "o.txt") as fh:
            fh.write("half")
            1 / 0  # noqa: B018 - the failure inside the block
    assert not list(tmp_path.iterdir())


def test_a_later_run_removes_stale_temporaries_of_dead_processes_only(tmp_path: Path) -> None:
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    alive = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"], stdin=subprocess.PIPE)
    try:
        stale = tmp_path / f"{TEMP_PREFIX}{dead.pid}-abc123.tmp"
        stale.write_text("left by a SIGKILL")
        busy = tmp_path / f"{TEMP_PREFIX}{alive.pid}-def456.tmp"
        busy.write_text("still being written")
        unrelated = tmp_path / ".occupant-tmp-notes.txt"
        unrelated.write_text("not ours")
        with atomic_output(tmp_path / "o.txt") as fh:
            fh.write("x")
        assert not stale.exists() and busy.exists() and unrelated.exists()
        assert remove_stale_temporaries(tmp_path) == []
    finally:
        alive.communicate(b"")


def _default_signals() -> None:
    # A job started in the background of a shell inherits SIGINT ignored; the test needs what a user gets.
    for signum in (signal.SIGTERM, signal.SIGHUP, signal.SIGINT):
        signal.signal(signum, signal.SIG_DFL)


def _start_blocked_simulate(tmp_path: Path) -> tuple[subprocess.Popen, Path]:
    """`occupant simulate` reading a FIFO nobody writes: it has its temporary and waits for input forever."""
    fifo = tmp_path / "endless.csv"
    os.mkfifo(fifo)
    out = tmp_path / "out.csv"
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen([sys.executable, "-m", "occupant_ros.cli", "simulate", "--input", str(fifo),
                             "--output", str(out)], env=env, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_signals)
    while not temporaries(tmp_path):  # a condition, not a time: the temporary exists
        if proc.poll() is not None:
            raise AssertionError(f"simulate ended early: {proc.stderr.read()}")
        time.sleep(0.05)
    return proc, out


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_a_signalled_simulate_leaves_no_temporary(tmp_path: Path, signum: int) -> None:
    proc, out = _start_blocked_simulate(tmp_path)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    assert "Traceback" not in err, err
    if signum == signal.SIGINT:
        assert proc.returncode == 130 and "interrupted" in err
    else:
        assert proc.returncode == -signum  # still ended by the signal, as its sender expects
    assert not temporaries(tmp_path) and not out.exists()


def test_check_output_path_accepts_new_and_regular_files(tmp_path: Path) -> None:
    assert check_output_path(tmp_path / "new.csv") == tmp_path / "new.csv"
    (tmp_path / "old.csv").write_text("x")
    assert check_output_path(tmp_path / "old.csv", inputs=[tmp_path / "other.csv"]) == tmp_path / "old.csv"


def test_a_full_disk_is_one_line_and_keeps_the_old_output(tmp_path: Path, csv_in: Path, monkeypatch) -> None:
    import errno

    from occupant_ros.cli import _simulate as simulate

    def full(*_args, **_kw):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(simulate, "write_rows", full)
    out = tmp_path / "out.csv"
    out.write_text("previous result\n")
    code, err = run_cli(["simulate", "--input", str(csv_in), "--output", str(out)])
    assert code == 2 and "cannot write (No space left on device)" in one_error_line(err)
    assert out.read_text() == "previous result\n" and not temporaries(tmp_path)


# --------------------------------------------------------------------------- generated output paths
KINDS = ("new", "regular", "directory", "fifo", "link_to_file", "dangling_link", "missing_dir", "the_input")


def _make(kind: str, where: Path, source: Path) -> Path:
    path = where / "out"
    if kind == "regular":
        path.write_text("previous\n")
    elif kind == "directory":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "link_to_file":
        (where / "victim").write_text("victim\n")
        path.symlink_to(where / "victim")
    elif kind == "dangling_link":
        path.symlink_to(where / "nothing-here")
    elif kind == "missing_dir":
        path = where / "no" / "out"
    elif kind == "the_input":
        path = source
    return path


def _snapshot(where: Path) -> dict[str, tuple[int, bytes | str | None]]:
    out: dict[str, tuple[int, bytes | str | None]] = {}
    for p in sorted(where.rglob("*")):
        st = os.lstat(p)
        body = os.readlink(p) if p.is_symlink() else p.read_bytes() if stat.S_ISREG(st.st_mode) else None
        out[str(p)] = (stat.S_IFMT(st.st_mode), body)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("command", ["simulate", "replay"])
def test_every_kind_of_output_path(tmp_path: Path, kind: str, command: str) -> None:
    if command == "simulate":
        source = tmp_path / "in.csv"
        source.write_text(GOOD_CSV)
    else:
        source = tmp_path / "in.mcap"
        shutil.copy(bags_dir() / "safer_longitudinal_braking_standard.mcap", source)
    out = _make(kind, tmp_path, source)
    before = _snapshot(tmp_path)
    if command == "simulate":
        argv = ["simulate", "--input", str(source), "--output", str(out)]
    else:
        argv = ["replay", str(source), "--report", str(tmp_path / "report"), "--output-bag", str(out)]
    code, err = run_cli(argv)
    assert "Traceback" not in err
    # replay creates a missing folder for its bag, as it creates --report; simulate does not
    if kind in ("new", "regular") or (command, kind) == ("replay", "missing_dir"):
        assert code == 0, err
        assert out.is_file() and not out.is_symlink() and out.read_bytes() != b"previous\n"
    else:
        assert code == 2
        one_error_line(err)
        assert _snapshot(tmp_path) == before  # nothing written, nothing replaced, no temporary


def test_the_temporary_of_a_killed_simulate_is_removed_by_the_next_run(tmp_path: Path, csv_in: Path) -> None:
    proc, out = _start_blocked_simulate(tmp_path)
    left = temporaries(tmp_path)
    proc.kill()  # SIGKILL cannot be caught: the temporary stays for now
    proc.communicate(timeout=120)
    assert temporaries(tmp_path) == left and len(left) == 1
    assert run_cli(["simulate", "--input", str(csv_in), "--output", str(out)])[0] == 0
    assert not temporaries(tmp_path) and out.is_file()
