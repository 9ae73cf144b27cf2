"""Output files that replace their target atomically and never clobber what they must not.

Every file occupant_ros writes (simulate's CSV, the replay report, the
parameter-set file, MCAP recordings) goes through `AtomicFile`:

- the output path must be a regular file or not exist yet: a directory, symbolic
  link, FIFO, socket or device node is refused (as root, `--output /dev/null`
  must not replace /dev/null), and so is a path that is one of the run's inputs;
- the data go to a temporary file in the target directory, created with
  O_CREAT | O_EXCL | O_NOFOLLOW under an unpredictable name, so a symbolic link
  planted under any name is never followed;
- the finished file gets the mode a new file gets from the umask
  (0666 & ~umask), or the mode of the file it replaces, and is renamed over the
  target in one step: readers see the old file or the new one, never half;
- on an exception, and on SIGTERM, SIGHUP or SIGINT, the temporary is removed
  (its name is registered for that before the file exists, so no moment is
  left uncovered);
  Temporaries are named `.occupant-tmp-<pid>-<random>.tmp`; opening an output
  removes those of its directory whose process no longer exists (SIGKILL cannot
  be caught, so the next run cleans up after it).
"""

from __future__ import annotations

import os
import re
import secrets
import signal
import stat
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import IO, Any

from .errors import OutputError

TEMP_PREFIX = ".occupant-tmp-"
TEMP_SUFFIX = ".tmp"
_TEMP_NAME = re.compile(r"^" + re.escape(TEMP_PREFIX) + r"(\d+)-[A-Za-z0-9_]+" + re.escape(TEMP_SUFFIX) + r"$")
CLEANUP_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP", "SIGINT") if hasattr(signal, n))

_KINDS = (
    (stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
)


def check_output_path(path: str | os.PathLike[str], inputs: Iterable[str | os.PathLike[str]] = ()) -> Path:
    """`path` if it may be written: absent or a regular file, not one of `inputs`, in an existing directory.

    Raises OutputError (one line) otherwise.
    """
    path = Path(path)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise OutputError(f"{path}: cannot write ({exc.strerror})") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        kind = next((name for test, name in _KINDS if test(st.st_mode)), "not a regular file")
        raise OutputError(f"{path}: is {kind}; an output must be a regular file or a new name")
    parent = _parent(path)
    if not parent.is_dir():
        raise OutputError(f"{path}: directory {parent} does not exist")
    if st is not None:
        for source in inputs:
            try:
                same = os.path.samefile(path, source)
            except OSError:
                continue
            if same:
                raise OutputError(f"{path}: is also an input ({source}); the output would overwrite it")
    return path


def remove_stale_temporaries(directory: str | os.PathLike[str]) -> list[Path]:
    """Remove our temporaries in `directory` whose process is gone; returns what was removed."""
    removed: list[Path] = []
    uid = os.geteuid() if hasattr(os, "geteuid") else None
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMP_NAME.match(entry.name)
        if m is None:
            continue
        pid = int(m.group(1))
        if pid == os.getpid() or _process_exists(pid):
            continue
        try:
            st = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        if uid is not None and st.st_uid != uid:
            continue  # someone else's: not ours to judge
        try:
            os.unlink(entry.path)
        except OSError:
            continue
        removed.append(Path(entry.path))
    return removed


class AtomicFile:
    """A temporary file beside `path` that becomes `path` on commit() and vanishes on discard().

    `stream` is the open file (text with `newline=""` and UTF-8, or binary).
    """

    def __init__(self, path: str | os.PathLike[str], binary: bool = False,
                 inputs: Iterable[str | os.PathLike[str]] = ()) -> None:
        self.path = check_output_path(path, inputs)
        directory = _parent(self.path)
        remove_stale_temporaries(directory)
        try:
            fd, tmp = _create_temporary(directory)
        except OSError as exc:
            raise OutputError(f"{self.path}: cannot write ({exc.strerror or exc})") from None
        self.temporary = Path(tmp)
        self._done = False
        try:
            os.fchmod(fd, _mode_for(self.path))
            self.stream: IO[Any] = (os.fdopen(fd, "wb") if binary
                                    else os.fdopen(fd, "w", newline="", encoding="utf-8"))
        except BaseException:
            os.close(fd)
            self.discard()
            raise

    def commit(self) -> Path:
        """Flush, fsync and rename the temporary over `path`."""
        if self._done:
            raise OutputError(f"{self.path}: already committed or discarded")
        try:
            self.stream.flush()
            os.fsync(self.stream.fileno())
            self.stream.close()
            check_output_path(self.path)  # a special file planted meanwhile is still refused
            os.replace(self.temporary, self.path)
        except OSError as exc:
            self.discard()
            raise OutputError(f"{self.path}: cannot write ({exc.strerror or exc})") from None
        except BaseException:
            self.discard()
            raise
        self._done = True
        _unregister(str(self.temporary))
        return self.path

    def discard(self) -> None:
        """Close and remove the temporary; an existing `path` stays as it was."""
        if self._done:
            return
        self._done = True
        try:
            self.stream.close()
        except (AttributeError, OSError):
            pass
        try:
            os.unlink(self.temporary)
        except OSError:
            pass
        _unregister(str(self.temporary))


@contextmanager
def atomic_output(path: str | os.PathLike[str], binary: bool = False,
                  inputs: Iterable[str | os.PathLike[str]] = ()) -> Iterator[IO[Any]]:
    """`with atomic_output(p) as fh:` write fh; `p` is replaced only if the block finishes.

    An OSError inside the block is taken as a failed write and becomes an OutputError.
    """
    out = AtomicFile(path, binary=binary, inputs=inputs)
    try:
        yield out.stream
    except OSError as exc:  # the block's writes failed (disk full, I/O error): one line, nothing replaced
        out.discard()
        raise OutputError(f"{out.path}: cannot write ({exc.strerror or exc})") from None
    except BaseException:
        out.discard()
        raise
    out.commit()


def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    """Replace `path` with `text` (UTF-8) atomically."""
    with atomic_output(path) as fh:
        fh.write(text)
    return Path(path)


# --------------------------------------------------------------------------- internals
def _parent(path: Path) -> Path:
    return path.parent if str(path.parent) else Path(".")


def _process_exists(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # alive under another user, or not a pid we can judge
    return True


def _current_umask() -> int:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _lock:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def _mode_for(path: Path) -> int:
    """Mode of the file being replaced, else what a new file gets (0666 & ~umask)."""
    try:
        st = os.stat(path, follow_symlinks=False)
        if stat.S_ISREG(st.st_mode):
            return stat.S_IMODE(st.st_mode)
    except OSError:
        pass
    return 0o666 & ~_current_umask()


# Temporaries of this process that a signal must remove, and the handlers we replaced.
_lock = threading.RLock()
_live: set[str] = set()
_previous: dict[int, Any] = {}


def _create_temporary(directory: Path) -> tuple[int, str]:
    """A new, exclusive temporary in `directory`, registered for the signal cleanup: (fd, path).

    Its name is registered, and the handlers installed, before the file exists: a signal
    at any moment finds every temporary this process has made (mkstemp would leave a
    window between creating the file and registering it). A name that exists already
    carries this process's pid, so it can only be a dead process's leftover.
    """
    flags = os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0)
    for _ in range(100):
        tmp = str(directory / f"{TEMP_PREFIX}{os.getpid()}-{secrets.token_hex(6)}{TEMP_SUFFIX}")
        with _lock:
            _register(tmp)
        try:
            return os.open(tmp, flags, 0o600), tmp
        except FileExistsError:
            _unregister(tmp)
        except BaseException:
            _unregister(tmp)
            raise
    raise FileExistsError(f"no free temporary name in {directory}")


def _register(tmp: str) -> None:
    with _lock:
        _live.add(tmp)
        if len(_live) == 1:
            _install_handlers()


def _unregister(tmp: str) -> None:
    with _lock:
        _live.discard(tmp)
        if not _live:
            _restore_handlers()


def _install_handlers() -> None:
    if threading.current_thread() is not threading.main_thread():
        return  # signal handlers can only be set from the main thread
    for signum in CLEANUP_SIGNALS:
        current = signal.getsignal(signum)
        # Only where the signal would end the process without cleanup: an ignored
        # signal (nohup) stays ignored, and a handler someone else set stays theirs.
        if current in (signal.SIG_DFL, signal.default_int_handler):
            _previous[signum] = current
            signal.signal(signum, _on_signal)


def _restore_handlers() -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    for signum, previous in list(_previous.items()):
        if signal.getsignal(signum) is _on_signal:
            signal.signal(signum, previous)
        del _previous[signum]


def _on_signal(signum: int, frame: FrameType | None) -> None:
    for tmp in list(_live):
        try:
            os.unlink(tmp)
        except OSError:
            pass
    _live.clear()
    previous = _previous.get(signum, signal.SIG_DFL)
    _restore_handlers()
    if callable(previous):
        previous(signum, frame)  # default_int_handler: KeyboardInterrupt
        return
    # The default action, so the exit status still says which signal ended the process.
    signal.signal(signum, signal.SIG_DFL)
    os.kill(os.getpid(), signum)


__all__ = ["TEMP_PREFIX", "AtomicFile", "atomic_output", "check_output_path", "remove_stale_temporaries",
           "write_text_atomic"]
