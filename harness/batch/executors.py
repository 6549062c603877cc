"""Where runs execute: a local process pool or a Dask cluster, behind one code path.

Regression suites and Monte Carlo campaigns hand this module a list of :class:`RunSpec`
(a card path, an output folder, a seed and overrides: plain strings and numbers, so nothing
unpicklable crosses a process or network boundary). Each worker builds its own simulation
from the card and the seed through :func:`harness.flight.run.run_card_file`.

Both back ends are :class:`concurrent.futures.Executor` objects:

- by default loky's reusable process pool (``--workers N``; workers are started fresh, never
  forked, so a worker never inherits the parent's threads or JSBSim state). Its workers stay
  warm between suites and campaigns of one process (they import the harness once, when they
  start) and exit on their own after :data:`IDLE_TIMEOUT_S` without work;
- with ``--scheduler tcp://HOST:PORT`` the executor of a :class:`dask.distributed.Client`
  connected to that scheduler. Run folders are written by the workers, so ``--out`` must be
  on a file system every worker sees (it is, for a cluster on one machine); the metrics
  always come back through the result.

A run that raises is reported as an error and the others go on. A local worker watches its
parent and exits within :data:`PARENT_POLL_S` of the parent's death (:func:`watch_parent`),
so a killed campaign leaves no orphan flying. A worker process that dies
(a segfault, ``os._exit``, the out-of-memory killer) breaks a process pool; the pool is
restarted and the runs that were in flight are re-run one at a time to find the one that
killed it, which is reported as an error, so one crash never stops a suite.

Why loky and not :class:`concurrent.futures.ProcessPoolExecutor`: on Python 3.11 the standard
pool, once a dying worker has broken it, marks itself broken and fails its futures before its
manager thread has terminated the workers, without the lock that ``submit`` takes
(``terminate_broken`` in CPython's ``concurrent/futures/process.py``); replacing such a pool
and shutting it down with ``wait=False`` is the family of exit deadlocks reported upstream
(CPython issues 83386 and 132969). Here it showed as a test session that printed its result
and then hung at exit joining an idle worker (:mod:`multiprocessing` joins every live
non-daemon child). loky (the executor behind joblib) detects a dead worker, kills what is left
of the broken pool itself and hands out a fresh pool, and its shutdown does not depend on the
caller's timing; ``tests/harness/test_executors.py`` checks that a process whose pool lost
workers exits.
"""

from __future__ import annotations

import argparse
import atexit
import concurrent.futures as cf
import gc
import os
import sys
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any

import loky
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from harness.errors import EXIT_HOST_ERROR, STATUSES, UserError
from harness.flight.compiled import compile_law_saying

#: Seconds a local worker stays alive without work before it exits (a later suite or
#: campaign in the same process then starts a new one).
IDLE_TIMEOUT_S = 300.0

# One simulation at a time per process: a Dask worker may run several threads, and the
# runs are CPU-bound Python, so threads would only contend for the GIL and share JSBSim.
_RUN_LOCK = threading.Lock()


@dataclass(frozen=True)
class RunSpec:
    """One run to execute: everything a worker needs to build it from scratch.

    Parameters
    ----------
    run_id : str
        Name of the run in reports (unique within a suite or campaign).
    card_path : str
        Path of the test card (absolute, so a worker in any folder finds it).
    out_dir : str or None
        Folder the run writes its telemetry, metrics and plots into (None: no files, the
        metrics come back through the result only).
    seed : int
        Seed of the run.
    overrides : tuple of (str, value)
        Card overrides as ``(dotted.path, value)`` pairs, applied in order (values are
        strings, parsed as YAML, or plain numbers).
    plots : bool
        Write the run's PNG plots (campaigns skip them: the telemetry is kept).
    full_telemetry : callable, optional
        A picklable ``full_telemetry(metrics) -> bool``: whether the run keeps its full
        telemetry or a decimated trace (see :func:`harness.flight.run.run_card`); None: full.
    """

    run_id: str
    card_path: str
    out_dir: str | None
    seed: int = 0
    overrides: tuple[tuple[str, Any], ...] = ()
    plots: bool = True
    full_telemetry: Callable[[Mapping[str, Any]], bool] | None = None


@dataclass(frozen=True)
class RunOutcome:
    """How one run ended, as the parent process sees it.

    Parameters
    ----------
    spec : RunSpec
        The run.
    metrics : dict or None
        What ``metrics.json`` holds, or None when the run produced none.
    error : str or None
        Why the run produced no metrics (exception text and traceback, or the death of
        its worker process); None otherwise.
    wall_time_s : float
        Time from submission to completion as seen by the parent (queueing included).
    """

    spec: RunSpec
    metrics: dict[str, Any] | None
    error: str | None = None
    wall_time_s: float = 0.0

    @property
    def status(self) -> str:
        """A verdict (``PASS``, ``FAIL``, ``ABORTED``, ``UNCHECKED``) or ``ERROR`` (no metrics)."""
        if self.metrics is None:
            return "ERROR"
        verdict = str(self.metrics.get("verdict", "ERROR")).upper()
        return verdict if verdict in STATUSES else "ERROR"

    @property
    def reason(self) -> str | None:
        """One line saying why the run did not pass cleanly, or None."""
        if self.error is not None:
            return self.error.strip().splitlines()[-1] if self.error.strip() else "error"
        if self.metrics is not None and self.metrics.get("error"):
            return str(self.metrics["error"])
        if self.metrics is not None and self.metrics.get("abort_reason"):
            return str(self.metrics["abort_reason"])
        return None


#: Seconds between two looks of a local worker at its parent process (a worker whose parent
#: died exits within about this long: :func:`watch_parent`).
PARENT_POLL_S = 0.5


def watch_parent(parent_pid: int, poll_s: float = PARENT_POLL_S) -> threading.Thread:
    """End this process as soon as ``parent_pid`` is no longer its parent.

    A daemon thread compares :func:`os.getppid` with ``parent_pid`` every ``poll_s``; when
    the parent has died (the process was re-parented to init or a subreaper), it ends this
    process with ``os._exit``, so a killed campaign leaves no worker flying. Polling rather
    than Linux's ``PR_SET_PDEATHSIG``: that signal fires when the *thread* that forked the
    worker exits, not its process (prctl(2)), so a pool used from a short-lived thread would
    lose its workers early; and it exists on Linux only. The run in flight is lost; it has
    written no index line, so a resume flies it.

    Parameters
    ----------
    parent_pid : int
        The pid of the process that started this one.
    poll_s : float
        Seconds between two looks.

    Returns
    -------
    threading.Thread
        The started watcher.
    """
    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(poll_s)
        os._exit(EXIT_HOST_ERROR)

    thread = threading.Thread(target=watch, name="harness-parent-watch", daemon=True)
    thread.start()
    return thread


def exit_without_collecting() -> None:
    """Let this process end without the interpreter's last garbage collections: at exit,
    freeze every object (:func:`gc.freeze`) before the interpreter tears its modules down.

    At exit CPython collects every generation while it clears its modules, and so visits
    every object a process holds (a worker that flew runs holds the flight layer, numba's
    compiled law, JSBSim, pyarrow): 0.6 to 1.1 s of a process that flew four runs, against
    0.1 to 0.2 s frozen (on a shared 2-core machine, each process's exit timed from outside,
    four exits). A suite's parent waits for its workers' exit before its own. Frozen objects
    are still freed when their last reference goes; only reference cycles left at exit are
    not, and the operating system reclaims a finished process's memory anyway.
    """
    atexit.unregister(gc.freeze)  # once, however often it is asked for
    atexit.register(gc.freeze)


def _warm_worker(parent_pid: int | None = None, flights: bool = True) -> None:
    """Watch the parent (:func:`watch_parent`), end without the last garbage collections
    (:func:`exit_without_collecting`) and, for a pool that flies runs, import what a run
    needs when a local worker starts, not in its first run, with the garbage collector off
    and what it made frozen (:func:`gc.freeze`), as the command line does for the parent's
    imports (``harness.cli._import_quietly``); the first run's loads are frozen after it
    (:func:`_freeze_after_first_run`)."""
    global _freeze_pending  # noqa: PLW0603 - once per worker process
    if parent_pid is not None:
        watch_parent(parent_pid)
    exit_without_collecting()
    if flights:
        gc.disable()
        try:
            # start-up time: a worker loads the flight layer (JSBSim, the laws) before its
            # first run; the parent never needs it
            import harness.flight.run  # noqa: F401, PLC0415
        finally:
            gc.freeze()
            gc.enable()
        _freeze_pending = True


def compile_for_workers(pool: Pool) -> None:
    """Compile the shipped laws in this process before a local pool's workers get runs, so
    that they only load them (:func:`harness.flight.compiled.compile_law`, once per version
    and cache), with one line on standard error when it compiles. A Dask cluster's workers
    compile on their own machines.

    Parameters
    ----------
    pool : Pool
        The pool the runs go to.
    """
    if pool.scheduler is None:
        compile_law_saying("the runs", sys.stderr)


def _held_for(seconds: float) -> int:
    """A task that keeps its worker busy for ``seconds`` (so each of a pool's workers takes
    one of :func:`start_workers`' tasks); returns the worker's process id."""
    time.sleep(seconds)
    return os.getpid()


def start_workers(pool: Pool, hold_s: float = 0.1, rounds: int = 100) -> float:
    """Start every worker of an open pool (spawned, its initializer run) and return how long
    that took, s (about 0 when they are warm already).

    Rounds of one short task per slot run until every slot's worker has answered (a worker
    that is up takes the tasks of one still starting).

    Parameters
    ----------
    pool : Pool
        An open pool.
    hold_s : float
        How long each task holds its worker (the last round's is not counted).
    rounds : int
        Most rounds.

    Returns
    -------
    float
        Wall-clock seconds until the last worker had answered, less one ``hold_s``.
    """
    start = time.perf_counter()
    seen: set[int] = set()
    for _ in range(rounds):
        futures = [pool.submit(_held_for, hold_s) for _ in range(pool.slots)]
        seen.update(f.result() for f in futures)
        if len(seen) >= pool.slots:
            break
    return max(0.0, time.perf_counter() - start - hold_s)


def execute_run(spec: RunSpec) -> dict[str, Any]:
    """Worker entry point: build and fly one run, return its metrics.

    Parameters
    ----------
    spec : RunSpec
        The run to fly.

    Returns
    -------
    dict
        The run's metrics (the content of its ``metrics.json``).
    """
    # start-up time: imported in the worker, not where the pool is made
    from harness.flight.run import run_card_file  # noqa: PLC0415

    with _RUN_LOCK:
        try:
            return run_card_file(
                spec.card_path, spec.out_dir, spec.seed, dict(spec.overrides) or None,
                plots=spec.plots, full_telemetry=spec.full_telemetry,
            )
        finally:
            if _freeze_pending:
                _freeze_after_first_run()


#: Whether this process is a local pool's worker that has not flown its first run yet
#: (set by :func:`_warm_worker`, cleared by :func:`_freeze_after_first_run`).
_freeze_pending = False


def _freeze_after_first_run() -> None:
    """After a worker's first run, collect once and leave what is left out of later
    collections (:func:`gc.freeze`): the modules and compiled code the first run loaded.

    A worker holds some 200,000 objects that live as long as it does (the flight layer,
    numba's compiled law, JSBSim, pyarrow), and Python's full collections, set off every few
    runs by the objects a run leaves for a while, walk all of them: 50 to 110 ms each, about
    every third run, in a worker flying the paper suite's seeded runs one after another
    (``gc.callbacks``), against under 1 ms once they are frozen. Frozen objects are still
    freed when their last reference goes; a cycle among them is not collected, and the one
    collection before freezing leaves none of the first run's.
    """
    global _freeze_pending  # noqa: PLW0603 - once per worker process
    _freeze_pending = False
    gc.collect()
    gc.freeze()


@dataclass(frozen=True)
class Completed:
    """One finished call of :func:`map_unordered`: the item's index and value or error."""

    index: int
    value: Any = None
    error: str | None = None
    wall_time_s: float = 0.0


def _worker_count(workers: int | None) -> int:
    if workers is None:
        return max(1, os.cpu_count() or 1)
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    return workers


def workers_for(workers: int | None, n_runs: int) -> int:
    """Local worker processes for ``n_runs`` runs.

    Parameters
    ----------
    workers : int or None
        Worker processes asked for; None for one per CPU.
    n_runs : int
        Runs to execute.

    Returns
    -------
    int
        As asked, never more than there are runs and never fewer than 1.

    Raises
    ------
    ValueError
        When ``workers`` is below 1.
    """
    return max(1, min(_worker_count(workers), n_runs))


@dataclass
class Pool:
    """An executor with a known number of slots: a local process pool or a Dask cluster.

    Use it as a context manager. Exactly one of the two back ends is used: a Dask
    scheduler when ``scheduler`` is given, otherwise a local process pool.

    Parameters
    ----------
    workers : int or None
        Worker processes of the local pool (default: one per CPU). Ignored with a
        scheduler, whose cluster decides.
    scheduler : str or None
        Address of a Dask scheduler, e.g. ``tcp://127.0.0.1:8786``.
    connect_timeout_s : float
        How long to try reaching the scheduler before giving up.
    flights : bool
        Whether the calls fly runs (:func:`execute_run`): each local worker then loads the
        flight layer when it starts (about a second of imports), before its first call.
        False for a pool of other work, whose workers start without it.
    """

    workers: int | None = None
    scheduler: str | None = None
    connect_timeout_s: float = 10.0
    flights: bool = True
    _executor: cf.Executor | None = field(default=None, init=False, repr=False)
    _client: Any = field(default=None, init=False, repr=False)
    slots: int = field(default=1, init=False)

    def open(self) -> Pool:
        """Start the local pool or connect to the scheduler (once; later calls do nothing).

        Raises
        ------
        ValueError
            A worker count below 1.
        ConnectionError
            The scheduler cannot be reached.
        """
        if self._executor is None:
            if self.scheduler:
                self._connect()
            else:
                self.slots = _worker_count(self.workers)
                self._executor = self._new_process_pool()
        return self

    def __enter__(self) -> Pool:
        return self.open()

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        self.close(cancel=exc_type is not None)

    @property
    def description(self) -> str:
        """One line saying where the runs execute."""
        if self.scheduler:
            return f"Dask cluster at {self.scheduler} ({self.slots} worker threads)"
        return f"local process pool ({self.slots} worker{'s' if self.slots != 1 else ''})"

    def _connect(self) -> None:
        # start-up time: Dask only for --scheduler
        from dask.distributed import Client  # noqa: PLC0415
        from distributed.comm.addressing import parse_address, parse_host_port  # noqa: PLC0415
        from distributed.comm.registry import get_backend  # noqa: PLC0415

        try:  # a malformed address fails here at once, not inside Client after its timeout
            scheme, location = parse_address(self.scheduler, strict=True)
            get_backend(scheme)
            parse_host_port(location)
        except (ValueError, TypeError) as exc:
            raise ConnectionError(f"--scheduler {self.scheduler}: not a scheduler address "
                                  f"such as tcp://HOST:PORT ({exc})") from None
        try:
            self._client = Client(self.scheduler, timeout=f"{self.connect_timeout_s}s",
                                  set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ConnectionError(
                f"cannot reach the Dask scheduler at {self.scheduler}: {exc}"
            ) from exc
        self.slots = max(1, sum(self._client.nthreads().values()))
        # pure=False: two identical specs are two runs, never one cached result.
        self._executor = self._client.get_executor(pure=False)

    def _new_process_pool(self) -> cf.Executor:
        # loky hands out the same warm pool while it works and a fresh one once it broke
        return loky.get_reusable_executor(
            max_workers=self.slots, timeout=IDLE_TIMEOUT_S, initializer=_warm_worker,
            initargs=(os.getpid(), self.flights),
        )

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        """Submit ``fn(*args)``; see :meth:`concurrent.futures.Executor.submit`.

        Parameters
        ----------
        fn : callable
            A picklable function (it runs in another process or on a Dask worker).
        *args
            Its picklable arguments.

        Returns
        -------
        concurrent.futures.Future
            The call's future.

        Raises
        ------
        RuntimeError
            When the pool is not open (not entered as a context manager, or closed).
        """
        if self._executor is None:
            raise RuntimeError("the pool is not open; use it as a context manager")
        return self._executor.submit(fn, *args)

    def restart(self) -> None:
        """Replace a broken local process pool by a fresh one (loky has already killed
        what was left of the broken one)."""
        if self._client is None:
            self._executor = self._new_process_pool()

    def close(self, *, cancel: bool = False) -> None:
        """Stop using the executor and close the Dask client, if any.

        Parameters
        ----------
        cancel : bool
            Do not wait for the calls in flight (used when the ``with`` block raised, e.g.
            on Ctrl-C). A local pool then kills its workers; otherwise its workers stay warm
            for the next pool of this process (see :data:`IDLE_TIMEOUT_S`). A Dask executor
            is shut down with ``wait=not cancel``.
        """
        if self._client is None and self._executor is not None:
            if cancel:
                self._executor.shutdown(wait=False, kill_workers=True)
        elif self._executor is not None:
            self._executor.shutdown(wait=not cancel)
        self._executor = None
        if self._client is not None:
            self._client.close()
            self._client = None


_DIED = (
    "worker process died (terminated abruptly: a crash in native code, os._exit, "
    "or the out-of-memory killer)"
)


def _error_text(exc: BaseException) -> str:
    return "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)).rstrip()


def _isolate(
    pool: Pool, fn: Callable[..., Any], suspects: list[tuple[int, Any, float]]
) -> Iterator[Completed]:
    """Re-run, one at a time, the calls that were in flight when the pool broke."""
    for index, item, _ in suspects:
        start = time.perf_counter()
        future = pool.submit(fn, item)
        try:
            value = future.result()
        except BrokenProcessPool:
            pool.restart()
            yield Completed(index, error=_DIED, wall_time_s=time.perf_counter() - start)
        except Exception as exc:  # reported as that run's error
            yield Completed(index, error=_error_text(exc), wall_time_s=time.perf_counter() - start)
        else:
            yield Completed(index, value=value, wall_time_s=time.perf_counter() - start)


def map_unordered(
    pool: Pool, fn: Callable[[Any], Any], items: Sequence[Any]
) -> Iterator[Completed]:
    """Call ``fn(item)`` for every item on the pool; yield each result as it completes.

    At most ``pool.slots`` calls are in flight at a time. An exception raised by a call is
    yielded as that item's error; a worker that dies is isolated (see the module notes).

    Parameters
    ----------
    pool : Pool
        An open pool.
    fn : callable
        A picklable function of one argument (module-level).
    items : sequence
        Picklable arguments.

    Yields
    ------
    Completed
        One per item, in completion order.
    """
    pending = deque(enumerate(items))
    in_flight: dict[cf.Future, tuple[int, Any, float]] = {}
    while pending or in_flight:
        while pending and len(in_flight) < pool.slots:
            index, item = pending[0]
            try:
                future = pool.submit(fn, item)
            except BrokenProcessPool:
                # A worker died since the last wait: the calls in flight report it below;
                # with none in flight there is nobody to blame, so start afresh.
                if not in_flight:
                    pool.restart()
                    continue
                break
            pending.popleft()
            in_flight[future] = (index, item, time.perf_counter())
        done, _ = cf.wait(in_flight, return_when=cf.FIRST_COMPLETED)
        suspects: list[tuple[int, Any, float]] = []
        for future in done:
            index, item, start = in_flight.pop(future)
            elapsed = time.perf_counter() - start
            try:
                value = future.result()
            except BrokenProcessPool:
                suspects.append((index, item, start))
            except Exception as exc:  # reported as that run's error
                yield Completed(index, error=_error_text(exc), wall_time_s=elapsed)
            else:
                yield Completed(index, value=value, wall_time_s=elapsed)
        if suspects:
            # Every call still in flight went down with the pool.
            for future, entry in in_flight.items():
                if future.done() and future.exception() is None:
                    yield Completed(entry[0], value=future.result(),
                                    wall_time_s=time.perf_counter() - entry[2])
                else:
                    suspects.append(entry)
            in_flight.clear()
            pool.restart()
            if len(suspects) == 1:
                index, _, start = suspects[0]
                yield Completed(index, error=_DIED, wall_time_s=time.perf_counter() - start)
            else:
                yield from _isolate(pool, fn, sorted(suspects, key=lambda s: s[0]))


def _progress(label: str, enabled: bool) -> Progress:
    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[tally]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=not enabled,
        transient=False,
    )


def run_specs(
    specs: Sequence[RunSpec],
    pool: Pool,
    *,
    on_outcome: Callable[[RunOutcome], None] | None = None,
    label: str = "runs",
    progress: bool = True,
) -> list[RunOutcome]:
    """Execute runs on a pool with a progress bar; return their outcomes in spec order.

    Parameters
    ----------
    specs : sequence of RunSpec
        The runs.
    pool : Pool
        An open pool.
    on_outcome : callable, optional
        Called in this process with each outcome as soon as its run finishes (campaigns
        write their results there, so an interruption loses nothing finished).
    label : str
        Text in front of the progress bar.
    progress : bool
        Show a progress bar with an ETA on stderr.

    Returns
    -------
    list of RunOutcome
        One per spec, in the order of ``specs``.
    """
    if specs:
        compile_for_workers(pool)
    outcomes: list[RunOutcome | None] = [None] * len(specs)
    tally = dict.fromkeys(STATUSES, 0)
    with _progress(label, progress) as bar:
        task = bar.add_task(label, total=len(specs), tally="")
        for done in map_unordered(pool, execute_run, specs):
            outcome = RunOutcome(
                spec=specs[done.index],
                metrics=done.value if done.error is None else None,
                error=done.error,
                wall_time_s=done.wall_time_s,
            )
            outcomes[done.index] = outcome
            tally[outcome.status] += 1
            if on_outcome is not None:
                on_outcome(outcome)
            text = " ".join(f"{k.lower()} {v}" for k, v in tally.items() if v)
            bar.update(task, advance=1, tally=text)
    return [o for o in outcomes if o is not None]


def add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare ``--workers N`` and ``--scheduler URL`` (mutually exclusive).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    """
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="local worker processes (default: one per CPU)")
    where.add_argument("--scheduler", metavar="URL",
                       help="Dask scheduler address, e.g. tcp://127.0.0.1:8786")


def check_executor_arguments(args: argparse.Namespace) -> None:
    """Reject a ``--workers`` below 1 with one clear line (exit 2).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with a ``workers`` attribute (None when not given).

    Raises
    ------
    UserError
        When ``--workers`` is below 1.
    """
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers must be at least 1, got {args.workers}")
