"""Errors of the machine are not flight results; one writer per folder; atomic files; workers
die with their parent (issue 24). Real files, real processes, a real full file system."""

from __future__ import annotations

import contextlib
import errno
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from harness.batch.campaign.store import INDEX_FILE, load_results, read_index
from harness.cli import COMMANDS, main
from harness.core.outdir import LOCK_FILE, FolderLock, append_line, atomic_write
from harness.errors import (
    EXIT_BAD_INPUT,
    EXIT_HOST_ERROR,
    EXIT_MEANINGS,
    FolderBusyError,
    HostError,
    is_host_error,
)

NOMINAL_SHORT = ["--set", "duration_s=3"]
#: Bound of every wait on another process (s); the waits end on an event, this only stops a
#: hung test.
WAIT_S = 300.0


# --- a small real file system -----------------------------------------------------------------
@dataclass
class SmallDisk:
    """A folder on a file system of a few hundred KiB: a tmpfs (root with mount), else a
    file-size limit (RLIMIT_FSIZE) on the processes started in it."""

    path: Path
    preexec: Callable[[], None] | None
    grow: Callable[[], None]


def _can_mount() -> bool:
    return os.geteuid() == 0 and shutil.which("mount") is not None


@contextlib.contextmanager
def small_disk(size_kib: int) -> Iterator[SmallDisk]:
    """A small real file system (see :class:`SmallDisk`); ``grow()`` gives it room."""
    root = Path(tempfile.mkdtemp(prefix="harness-small-disk-"))
    mounted = False
    if _can_mount():
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_kib}k", "tmpfs",
                                  str(root)], capture_output=True).returncode == 0
    if mounted:
        def grow() -> None:
            subprocess.run(["mount", "-o", "remount,size=512m", str(root)], check=True)
        disk = SmallDisk(root, None, grow)
    else:  # no mount here: the kernel's file-size limit, a real EFBIG on every write past it
        import resource

        state = {"limit": True}

        def limit() -> None:
            if state["limit"]:
                signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
                resource.setrlimit(resource.RLIMIT_FSIZE, (size_kib * 1024, size_kib * 1024))

        def grow() -> None:
            state["limit"] = False
        disk = SmallDisk(root, limit, grow)
    try:
        yield disk
    finally:
        if mounted:
            subprocess.run(["umount", "-l", str(root)], check=False)
        shutil.rmtree(root, ignore_errors=True)


def _harness(args: list[str], disk: SmallDisk | None = None, **kw: Any
             ) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "harness", *args], capture_output=True,
                          text=True, timeout=WAIT_S,
                          preexec_fn=disk.preexec if disk else None, **kw)


# --- the exit code and the classification ---------------------------------------------------
def test_host_error_code_is_distinct_and_in_every_writing_command_help() -> None:
    assert EXIT_HOST_ERROR not in (0, 1, 2, 3, 4, 130)
    assert "host error" in EXIT_MEANINGS[EXIT_HOST_ERROR]
    for name in ("run", "fly", "regress", "campaign", "adaptation", "linearize", "bench"):
        assert EXIT_HOST_ERROR in COMMANDS[name].exit_codes, name


def test_which_errors_are_the_machines() -> None:
    assert is_host_error(OSError(errno.ENOSPC, "No space left on device"))
    assert is_host_error(OSError(errno.EROFS, "Read-only file system"))
    assert is_host_error(MemoryError())
    assert is_host_error(HostError("x"))
    assert not is_host_error(FileNotFoundError(errno.ENOENT, "No such file"))
    assert not is_host_error(PermissionError(errno.EACCES, "Permission denied"))
    assert not is_host_error(ValueError("a bug"))


# --- atomic files -----------------------------------------------------------------------------
def test_a_file_on_a_full_disk_keeps_its_old_content_and_leaves_no_temporary() -> None:
    with small_disk(64) as disk:
        if disk.preexec is not None:
            pytest.skip("needs a tmpfs (root with mount) to fill in this process")
        target = disk.path / "summary.json"
        atomic_write(target, "old\n")
        with pytest.raises(OSError) as err:
            atomic_write(target, "x" * (256 * 1024))
        assert is_host_error(err.value)
        assert target.read_text() == "old\n"
        assert sorted(p.name for p in disk.path.iterdir()) == ["summary.json"]
        index = disk.path / INDEX_FILE
        append_line(index, '{"k": 0}')
        filler = disk.path / "filler"
        with contextlib.suppress(OSError), open(filler, "wb") as f:  # fill the disk
            while True:
                f.write(b"\0" * 4096)
                f.flush()
        before = index.read_bytes()
        with pytest.raises(OSError):
            append_line(index, json.dumps({"k": 1, "pad": "y" * 8192}))
        assert index.read_bytes() == before  # appended whole or not at all


_REWRITER = """
import sys
from harness.core.outdir import atomic_write
path, n = sys.argv[1], int(sys.argv[2])
print("ready", flush=True)
i = 0
while True:
    atomic_write(path, str(i % 2) * n)
    i += 1
"""


def test_a_writer_killed_at_any_instant_leaves_the_old_file_or_the_new_one(tmp_path: Path
                                                                            ) -> None:
    target = tmp_path / "metrics.json"
    n = 200_000
    rng = random.Random(24)
    for _ in range(5):
        proc = subprocess.Popen([sys.executable, "-c", _REWRITER, str(target), str(n)],
                                stdout=subprocess.PIPE, text=True)
        assert proc.stdout is not None and proc.stdout.readline() == "ready\n"
        deadline = time.monotonic() + WAIT_S
        while not target.exists() and time.monotonic() < deadline:
            time.sleep(0.001)
        time.sleep(rng.uniform(0.0, 0.05))  # a random instant, not an assertion's wait
        proc.kill()
        proc.wait(timeout=WAIT_S)
        proc.stdout.close()
        text = target.read_text()
        assert text in ("0" * n, "1" * n)


def test_a_truncated_last_index_line_is_skipped_on_read(tmp_path: Path) -> None:
    (tmp_path / INDEX_FILE).write_text('{"k": 0, "status": "PASS"}\n{"k": 1, "sta')
    assert read_index(tmp_path) == [{"k": 0, "status": "PASS"}]


# --- one writer per folder --------------------------------------------------------------------
_HOLDER = """
import sys, time
from harness.core.outdir import FolderLock
lock = FolderLock(sys.argv[1], "harness campaign").acquire()
print("locked", flush=True)
sys.stdin.read()
"""


def _hold(folder: Path) -> subprocess.Popen[str]:
    proc = subprocess.Popen([sys.executable, "-c", _HOLDER, str(folder)], text=True,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    assert proc.stdout is not None and proc.stdout.readline() == "locked\n"
    return proc


def test_a_second_writer_is_refused_naming_the_holder_and_a_dead_holder_is_taken_over(
        tmp_path: Path) -> None:
    folder = tmp_path / "out"
    holder = _hold(folder)
    try:
        with pytest.raises(FolderBusyError) as err:
            FolderLock(folder, "harness regress").acquire()
        message = str(err.value)
        assert f"pid {holder.pid}" in message and "harness campaign" in message
        assert "\n" not in message
    finally:
        holder.kill()  # SIGKILL: no clean-up, the lock file stays behind
        holder.wait(timeout=WAIT_S)
    assert json.loads((folder / LOCK_FILE).read_text())["pid"] == holder.pid  # stale file
    with FolderLock(folder, "harness regress") as lock:
        assert json.loads(lock.path.read_text())["pid"] == os.getpid()
    assert not (folder / LOCK_FILE).exists()


def test_a_lock_file_with_garbage_and_no_holder_is_taken_over(tmp_path: Path) -> None:
    (tmp_path / LOCK_FILE).write_text("not json")
    with FolderLock(tmp_path, "harness run"):
        assert json.loads((tmp_path / LOCK_FILE).read_text())["command"] == "harness run"


_RACER = """
import sys
from harness.errors import FolderBusyError
from harness.core.outdir import FolderLock
sys.stdin.readline()
try:
    lock = FolderLock(sys.argv[1], "racer").acquire()
except FolderBusyError:
    print("refused", flush=True)
    sys.exit(0)
print("locked", flush=True)
sys.stdin.readline()
"""


def test_of_racing_writers_exactly_one_gets_the_folder(tmp_path: Path) -> None:
    racers = [subprocess.Popen([sys.executable, "-c", _RACER, str(tmp_path / "f")], text=True,
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE)
              for _ in range(6)]
    for r in racers:  # start them together
        assert r.stdin is not None
        r.stdin.write("go\n")
        r.stdin.flush()
    answers = []
    for r in racers:
        assert r.stdout is not None
        answers.append(r.stdout.readline().strip())
    for r in racers:
        assert r.stdin is not None
        r.stdin.close()
        r.wait(timeout=WAIT_S)
        assert r.stdout is not None
        r.stdout.close()
    assert sorted(answers) == ["locked"] + ["refused"] * 5


def test_run_on_a_busy_folder_is_refused_with_one_line(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    holder = _hold(tmp_path / "r")
    try:
        assert main(["run", "nominal", "--out", str(tmp_path / "r"), "--quiet"]) \
            == EXIT_BAD_INPUT
    finally:
        holder.kill()
        holder.wait(timeout=WAIT_S)
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"pid {holder.pid}" in err
    assert not (tmp_path / "r" / "metrics.json").exists()


@pytest.mark.parametrize("args", [
    ["fly", "nominal", "--connect", "udpout:127.0.0.1:9", "--timeout", "1", "--out"],
    ["serve", "nominal", "--duration", "0.1", "--out", "udpout:127.0.0.1:9",
     "--telemetry"],
], ids=["fly --out", "serve --telemetry"])
def test_fly_and_serve_on_a_busy_folder_are_refused_with_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str]) -> None:
    holder = _hold(tmp_path / "r")
    try:
        assert main([*args, str(tmp_path / "r")]) == EXIT_BAD_INPUT
    finally:
        holder.kill()
        holder.wait(timeout=WAIT_S)
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"pid {holder.pid}" in err, err
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == [LOCK_FILE]  # nothing else


# --- a full disk ------------------------------------------------------------------------------
@pytest.mark.slow
def test_run_on_a_full_disk_exits_with_the_host_error_code_and_leaves_nothing() -> None:
    with small_disk(100) as disk:
        out = disk.path / "r"
        proc = _harness(["run", "nominal", "--out", str(out), "--quiet", "--no-plots",
                         *NOMINAL_SHORT], disk)
        assert proc.returncode == EXIT_HOST_ERROR, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("harness run: host error:")
        assert not out.exists() or not any(out.iterdir())
        disk.grow()
        again = _harness(["run", "nominal", "--out", str(out), "--quiet", "--no-plots",
                          *NOMINAL_SHORT], disk)
        assert again.returncode == 0, again.stderr
        assert json.loads((out / "metrics.json").read_text())["verdict"] == "PASS"


def _flown_once(out: Path, runs: int) -> None:
    """Every run 0..runs-1 has exactly one index line and a PASS result; nothing else."""
    ks = [int(e["k"]) for e in read_index(out)]
    assert sorted(ks) == list(range(runs)), ks  # each run once, none twice
    assert {e["status"] for e in read_index(out)} == {"PASS"}
    results = load_results(out)
    assert sorted(results) == list(range(runs))
    assert {r["status"] for r in results.values()} == {"PASS"}


@pytest.mark.slow
def test_campaign_on_a_full_disk_stores_no_host_error_as_a_flight_and_resumes_to_8_of_8(
        ) -> None:
    args = ["campaign", "nominal", "--runs", "8", "--workers", "2", "--no-progress",
            *NOMINAL_SHORT]
    with small_disk(600) as disk:
        out = disk.path / "c"
        proc = _harness([*args, "--out", str(out)], disk)
        assert proc.returncode == EXIT_HOST_ERROR, proc.stdout + proc.stderr
        # nothing the machine stopped is a flight: every indexed run PASSed, no ABORTED
        # and no FAIL anywhere, and the index never names an ERROR
        entries = read_index(out)
        assert {e["status"] for e in entries} <= {"PASS"}
        assert len(entries) < 8
        results = load_results(out)
        assert {r["status"] for r in results.values()} <= {"PASS", "ERROR"}
        for r in results.values():
            if r["status"] == "ERROR":
                assert "No space left" in (r["reason"] or "") or "EFBIG" in (r["reason"] or "") \
                    or "too large" in (r["reason"] or ""), r["reason"]
        disk.grow()
        resumed = _harness([*args, "--out", str(out)], disk)
        assert resumed.returncode == 0, resumed.stdout + resumed.stderr
        _flown_once(out, 8)
        agg = json.loads((out / "campaign.json").read_text())
        assert agg["pass_rate"]["passed"] == agg["pass_rate"]["of"] == 8
        assert agg["counts"]["ERROR"] == 0 and agg["errors"] == []


# --- two campaigns, killed workers, a killed parent --------------------------------------------
def _children(pid: int) -> list[tuple[int, str]]:
    """(pid, command line) of the live children of ``pid`` (from /proc)."""
    kids = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            after = (d / "stat").read_text().rsplit(")", 1)[1].split()
            if int(after[1]) == pid and after[0] != "Z":
                kids.append((int(d.name), (d / "cmdline").read_bytes().replace(b"\0", b" ")
                             .decode(errors="replace")))
        except (OSError, IndexError, ValueError):
            continue
    return kids


def _workers(pid: int) -> list[int]:
    return [k for k, cmd in _children(pid) if "popen_loky_posix" in cmd]


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"  # a zombie has exited (nobody may reap it in a container)


def _wait_for(condition: Callable[[], bool], bound_s: float = WAIT_S, poll_s: float = 0.05
              ) -> bool:
    """Poll ``condition`` until it holds or ``bound_s`` passed; whether it held."""
    deadline = time.monotonic() + bound_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(poll_s)
    return condition()


def _campaign(out: Path, runs: int, *extra: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "harness", "campaign", "nominal", "--runs", str(runs),
         "--out", str(out), "--workers", "2", "--no-progress", *NOMINAL_SHORT, *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_a_second_campaign_on_a_busy_folder_is_refused_and_no_run_is_indexed_twice(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "c"
    first = _campaign(out, 6)
    assert _wait_for(lambda: len(_workers(first.pid)) == 2)  # the first one is flying
    assert first.poll() is None
    # the second campaign in this process: another process than the first's
    assert main(["campaign", "nominal", "--runs", "6", "--out", str(out), "--workers", "2",
                 "--no-progress", *NOMINAL_SHORT]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"pid {first.pid}" in lines[0], err
    first.communicate(timeout=WAIT_S)
    assert first.returncode == 0
    _flown_once(out, 6)


@pytest.mark.slow
def test_workers_die_with_a_killed_campaign_and_the_resume_flies_each_run_once(
        tmp_path: Path) -> None:
    out = tmp_path / "c"
    parent = _campaign(out, 6)
    assert _wait_for(lambda: len(_workers(parent.pid)) == 2)
    workers = _workers(parent.pid)
    parent.kill()
    parent.communicate(timeout=WAIT_S)
    # the workers watch their parent: gone within a few poll periods (0.5 s each), far
    # below the 5 minutes an orphan used to fly on
    assert _wait_for(lambda: not any(_alive(w) for w in workers), bound_s=10.0)
    resumed = _campaign(out, 6)
    resumed.communicate(timeout=WAIT_S)
    assert resumed.returncode == 0
    _flown_once(out, 6)


def _soak(out: Path, runs: int, kills: int, seed: int) -> None:
    """Fly a campaign while SIGKILLing random workers; resume until it exits 0."""
    rng = random.Random(seed)
    killed = 0
    for _ in range(kills + 3):  # a call ends ERROR only when a killed run was isolated
        proc = _campaign(out, runs)
        while proc.poll() is None and killed < kills:
            if not _wait_for(lambda p=proc: p.poll() is not None or bool(_workers(p.pid))):
                break
            time.sleep(rng.uniform(0.5, 3.0))  # a random instant to strike, not a wait
            workers = _workers(proc.pid)
            if workers:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(rng.choice(workers), signal.SIGKILL)
                    killed += 1
        proc.communicate(timeout=WAIT_S)
        assert proc.returncode in (0, EXIT_HOST_ERROR), proc.stderr
        if proc.returncode == 0:
            break
    assert killed >= 1
    _flown_once(out, runs)


@pytest.mark.slow
def test_a_campaign_whose_workers_are_killed_flies_every_run_once(tmp_path: Path) -> None:
    _soak(tmp_path / "c", runs=6, kills=2, seed=1)


@pytest.mark.slow
@pytest.mark.soak
@pytest.mark.skipif(not os.environ.get("HARNESS_SOAK_RUNS"),
                    reason="the long soak: set HARNESS_SOAK_RUNS (docs/reliability.md)")
def test_soak_a_campaign_whose_workers_are_killed_at_random(tmp_path: Path) -> None:
    _soak(tmp_path / "c", runs=int(os.environ.get("HARNESS_SOAK_RUNS", "40")),
          kills=int(os.environ.get("HARNESS_SOAK_KILLS", "15")), seed=24)


def test_an_error_run_gives_a_suite_the_host_error_code_not_a_failure() -> None:
    from harness.batch.regress import exit_code_for
    from harness.batch.robustness import measure_outcome, pass_rate
    from harness.errors import EXIT_FAILED

    error = {"id": "a", "status": "ERROR", "as_expected": False, "metrics": None}
    failed = {"id": "b", "status": "FAIL", "as_expected": False, "metrics": {}}
    assert exit_code_for([error, failed], None) == EXIT_HOST_ERROR
    assert exit_code_for([failed], None) == EXIT_FAILED
    for measure in ("paper", "flight_test", "verdict"):  # in no seeded group's pass rate
        rate = pass_rate(["pass", measure_outcome(error, measure, [])], 0.5)
        assert rate is not None and (rate["passed"], rate["of"]) == (1, 1)
