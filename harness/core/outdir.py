"""Output folders and files: checked before anything is flown, created only when written,
written atomically, and written by one process at a time.

A command that refuses its input creates nothing, so the checks here look at the file system
without changing it: the nearest existing parent must be a folder the user can write in.

Every result file is written whole or not at all (:func:`atomic_write`, :func:`atomic_path`):
into a temporary file in the same folder, flushed and ``fsync``-ed, then renamed over the
target (``os.replace``, atomic on POSIX within one file system) and the folder ``fsync``-ed,
so a crash at any instant leaves the old file or the new one, never half of one. An index
line is appended with one ``write`` of the complete line and ``fsync``-ed; a short or failed
write is cut back off (:func:`append_line`), and readers skip a line that is not whole.

A result folder has one writer (:class:`FolderLock`): campaigns, suites, the benchmark and
``harness run --out`` hold an exclusive ``flock`` on ``.harness.lock`` in the folder, which
records the holder's pid, host and command for the one-line refusal a second writer gets.
``fcntl.flock`` rather than the ``filelock`` package: it is the standard library, the
kernel releases it when its holder dies however it dies (so a lock left by a killed process
is simply taken over: no pid guessing, no race), and the holder's pid and host can live in
the locked file itself, which ``filelock`` keeps empty. The lock is advisory and per host
(on NFS Linux maps it to a POSIX lock held by the server).
"""

from __future__ import annotations

import contextlib
import datetime as dt
import errno
import fcntl
import json
import os
import re
import socket
import tempfile
from collections.abc import Iterator
from pathlib import Path

from harness.errors import FolderBusyError, HostError, OutputFolderError, is_host_error

#: The lock file of a result folder (:class:`FolderLock`).
LOCK_FILE = ".harness.lock"
#: Suffix of the temporary files of :func:`atomic_write` (left only by a killed process;
#: :func:`remove_stale_temporaries` removes them).
TEMP_SUFFIX = ".part"


def _nearest_existing(path: Path) -> Path:
    probe = path
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    return probe


def check_out_dir(path: str | Path, option: str = "") -> Path:
    """Check that ``path`` is, or can be created as, a folder one can write in.

    Nothing is created (see :func:`make_out_dir`).

    Parameters
    ----------
    path : str or pathlib.Path
        The folder.
    option : str
        The command-line option that named it, put before the message (``--telemetry``).

    Returns
    -------
    pathlib.Path
        The folder.

    Raises
    ------
    OutputFolderError
        When a file is in the way or the nearest existing folder is not writable.
    """
    path = Path(path)
    where = f"{option} {path}" if option else str(path)
    probe = _nearest_existing(path)
    if probe.exists() and not probe.is_dir():
        what = "it is a file" if probe == path else f"{probe} is a file"
        raise OutputFolderError(f"{where}: cannot create the output folder: {what}")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputFolderError(f"{where}: cannot create the output folder: {probe} is not "
                                "writable")
    return path


def check_new_file(path: str | Path, option: str = "") -> Path:
    """Check that the file ``path`` can be created (or overwritten); nothing is created.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    option : str
        The command-line option that named it (``--tlog``).

    Returns
    -------
    pathlib.Path
        The file.

    Raises
    ------
    OutputFolderError
        When it is a folder, its folder cannot be created, or it cannot be written.
    """
    path = Path(path)
    where = f"{option} {path}" if option else str(path)
    if path.is_dir():
        raise OutputFolderError(f"{where}: cannot create the file: it is a folder")
    if path.exists():
        if not os.access(path, os.W_OK):
            raise OutputFolderError(f"{where}: cannot create the file: not writable")
        return path
    probe = _nearest_existing(path.parent)
    if not probe.is_dir():
        raise OutputFolderError(f"{where}: cannot create the file: {probe} is a file")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputFolderError(f"{where}: cannot create the file: {probe} is not writable")
    return path


def make_out_dir(path: str | Path) -> list[Path]:
    """Create a folder and its missing parents.

    Parameters
    ----------
    path : str or pathlib.Path
        The folder (an existing one is fine).

    Returns
    -------
    list of pathlib.Path
        The folders created, outermost first (for :func:`remove_made_dirs`).

    Raises
    ------
    OutputFolderError
        When it cannot be created.
    """
    path = Path(path)
    missing = []
    probe = path
    while not probe.exists() and probe.parent != probe:
        missing.append(probe)
        probe = probe.parent
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        if is_host_error(exc):
            raise HostError(f"{path}: cannot create the output folder: {exc.strerror}"
                            ) from exc
        raise OutputFolderError(f"{path}: cannot create the output folder: {exc}") from None
    return missing[::-1]


def remove_made_dirs(made: list[Path]) -> None:
    """Remove the folders :func:`make_out_dir` created, innermost first, if still empty.

    Parameters
    ----------
    made : list of pathlib.Path
        What :func:`make_out_dir` returned.
    """
    for folder in reversed(made):
        try:
            folder.rmdir()
        except OSError:
            return


# --- atomic files ---------------------------------------------------------------------------
def _fsync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    except OSError as exc:  # some file systems cannot sync a folder; the rename stands
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP):
            raise
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | Path, *, sync_folder: bool = True) -> Iterator[Path]:
    """A temporary path beside ``path`` to write into; renamed over ``path`` on success.

    For writers that want a file name (Parquet, ``savefig``, ``numpy.savez``): the file
    written there is ``fsync``-ed and renamed over ``path`` when the block ends without an
    exception, and removed when it raises. The folder is then ``fsync``-ed too, so that the
    rename survives a crash of the machine.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to produce (its folder must exist).
    sync_folder : bool
        Sync the folder after the rename. False for a file another file written after it
        into the same folder syncs (the folder's sync makes every rename in it before it
        durable): a run's files before its ``metrics.json``, a few ms each saved.

    Yields
    ------
    pathlib.Path
        The temporary file (in the same folder, named ``.NAME.XXXX.part``; created empty).
    """
    path = Path(path)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=TEMP_SUFFIX)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    if sync_folder:
        _fsync_dir(path.parent)


def atomic_write(path: str | Path, data: str | bytes, encoding: str = "utf-8", *,
                 sync_folder: bool = True) -> Path:
    """Write a file whole or not at all: temporary file, flush, ``fsync``, rename.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (its folder must exist).
    data : str or bytes
        The content (text is encoded with ``encoding``).
    encoding : str
        Text encoding.
    sync_folder : bool
        Sync the folder after the rename (see :func:`atomic_path`).

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    OSError
        When it cannot be written; the old file, if any, is left as it was.
    """
    raw = data.encode(encoding) if isinstance(data, str) else data
    with atomic_path(path, sync_folder=sync_folder) as tmp, open(tmp, "wb") as f:
        f.write(raw)
        f.flush()
    return Path(path)


def append_line(path: str | Path, line: str) -> None:
    """Append one line to a log whole or not at all: one ``write``, then ``fsync``.

    A write that is short or fails (a full disk) is cut back off, so the log never ends in
    half a line written by this call (a reader still skips one a killed process left).
    The folder must have one writer (:class:`FolderLock`).

    Parameters
    ----------
    path : str or pathlib.Path
        The log file (created if missing).
    line : str
        The line, without its newline (it must not contain one).

    Raises
    ------
    OSError
        When the line cannot be written; the file is as it was.
    """
    if "\n" in line:
        raise ValueError("an index line must not contain a newline")
    raw = (line + "\n").encode("utf-8")
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        size = os.fstat(fd).st_size
        try:
            written = os.write(fd, raw)
            if written != len(raw):
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
            os.fsync(fd)
        except BaseException:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, size)
            raise
    finally:
        os.close(fd)


def remove_stale_temporaries(folder: str | Path) -> None:
    """Remove the temporary files a killed writer left in ``folder`` (:data:`TEMP_SUFFIX`).

    Parameters
    ----------
    folder : str or pathlib.Path
        A result folder whose writer holds its :class:`FolderLock` (or a run folder).
    """
    for tmp in Path(folder).glob(f".*{TEMP_SUFFIX}"):
        with contextlib.suppress(OSError):
            tmp.unlink()


# --- one writer per folder --------------------------------------------------------------------
class FolderLock:
    """An exclusive lock on a result folder, held while one command writes into it.

    Use it as a context manager (or :meth:`acquire` / :meth:`release`). The lock file
    :data:`LOCK_FILE` holds the holder's pid, host, command and start time as JSON; the lock
    itself is ``fcntl.flock`` on that file, which the kernel drops when the holder exits or
    is killed, so a lock file left behind is taken over by the next writer. The file is
    removed on release.

    Parameters
    ----------
    folder : str or pathlib.Path
        The result folder (created, with its parents, when the lock is taken).
    command : str
        What holds it, for the refusal message (``"harness campaign"``).

    Raises
    ------
    FolderBusyError
        From :meth:`acquire`: another process holds the lock (the message names it).
    """

    def __init__(self, folder: str | Path, command: str) -> None:
        self.folder = Path(folder)
        self.command = command
        self.path = self.folder / LOCK_FILE
        self._fd: int | None = None
        self._made: list[Path] = []

    def acquire(self) -> FolderLock:
        """Take the lock, or refuse with one line naming its holder.

        Returns
        -------
        FolderLock
            ``self``.

        Raises
        ------
        FolderBusyError
            When another process holds it.
        OutputFolderError, HostError
            When the folder or the lock file cannot be created.
        """
        made = make_out_dir(self.folder)
        try:
            self._fd = self._lock()
        except BaseException:
            remove_made_dirs(made)
            raise
        self._made = made
        return self

    def _lock(self) -> int:
        """The descriptor of the locked lock file, its record written."""
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _holder_text(fd)
                os.close(fd)
                raise FolderBusyError(
                    f"{self.folder} is being written by {holder}; wait for it to finish or "
                    "use another output folder") from None
            except BaseException:
                os.close(fd)
                raise
            # the holder before us may have removed the file between our open and our lock:
            # then we hold a lock on a file nobody else sees; open the one at the path again
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        try:
            record = json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                 "command": self.command,
                                 "since_utc": dt.datetime.now(dt.UTC).strftime(
                                     "%Y-%m-%dT%H:%M:%SZ")}).encode()
            os.ftruncate(fd, 0)
            os.pwrite(fd, record + b"\n", 0)
            os.fsync(fd)
        except BaseException:
            os.close(fd)
            raise
        return fd

    def release(self) -> None:
        """Remove the lock file and drop the lock (nothing happens when it is not held);
        the folders :meth:`acquire` created are removed again if they stayed empty."""
        if self._fd is None:
            return
        with contextlib.suppress(OSError):
            self.path.unlink()
        os.close(self._fd)  # closing the last descriptor drops the flock
        self._fd = None
        remove_made_dirs(self._made)
        self._made = []

    @property
    def held(self) -> bool:
        """Whether this object holds the lock."""
        return self._fd is not None

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        self.release()


def _holder_text(fd: int) -> str:
    """Who holds a lock, from its file: ``harness campaign (pid 123 on host, since ...)``."""
    try:
        info = json.loads(os.pread(fd, 4096, 0).decode() or "{}")
    except (OSError, ValueError):
        info = {}
    if not isinstance(info, dict) or "pid" not in info:
        return "another process (its lock file names none)"
    return (f"{info.get('command', 'another process')} (pid {info['pid']} on "
            f"{info.get('host', '?')}, since {info.get('since_utc', '?')})")


def lock_folder(folder: str | Path, command: str) -> FolderLock:
    """Take the one-writer lock of a result folder (for commands that write one).

    Parameters
    ----------
    folder : str or pathlib.Path
        The result folder (created when missing).
    command : str
        The command taking it, named in a second writer's refusal (``"harness benchmark"``).

    Returns
    -------
    FolderLock
        The held lock; release it with :meth:`FolderLock.release` or use it in ``with``.

    Raises
    ------
    FolderBusyError
        When another process writes into the folder (exit code 2: nothing was done).
    """
    return FolderLock(folder, command).acquire()


def run_dir_name(run_id: str) -> str:
    """Folder name of a run under ``runs/`` (``stab_lock/di+rbf`` -> ``stab_lock__di+rbf``).

    Parameters
    ----------
    run_id : str
        The run's id in the suite.

    Returns
    -------
    str
        ``/`` becomes ``__``; any character but letters, digits and ``._+-`` becomes ``_``.
    """
    return re.sub(r"[^A-Za-z0-9._+\-]", "_", run_id.replace("/", "__"))
