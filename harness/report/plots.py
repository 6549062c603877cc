"""Paper-style plots of one run: rate tracking, tracking error, surfaces, network.

The figures are the suite report's (:mod:`harness.report`) drawn for a single run, with its
fault windows shaded and the surfaces' position limits; degrees in the plots, radians in
the telemetry.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import math
import os
import pickle
import select
import signal
import threading
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from aircraft.table import shipped_table  # the shipped table, read once per process
from harness.core.outdir import atomic_path
from harness.core.record import RUN_PLOT_FILES

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from harness.report.figures import ErrorLimits

Telemetry = Mapping[str, np.ndarray]
Windows = Mapping[str, tuple[float, float]]

#: Resolution of a run's PNG plots, dots per inch.
RUN_PLOT_DPI = 90
#: zlib level of every PNG the harness writes (a run's plots, the report's figures): 1 encodes
#: several times faster than PIL's default 6, for files about a tenth larger, the same pixels
#: (measured on ``paper_stab_lock``'s plots; the paper suite report's 40 figures encode in
#: 3.3 s against 5.2 s on a shared 2-core machine, 4.7 MB against 4.4 MB).
PNG_COMPRESSION_LEVEL = 1


def error_limits(criteria: Iterable[Mapping[str, Any]]) -> dict[str, dict[str, float]]:
    """{measure: {axis: limit}} of a run's max_abs_error criteria (the tightest of each).

    Parameters
    ----------
    criteria : iterable of mapping
        A run's criteria (``metrics.json``).

    Returns
    -------
    dict
        Measure (``"true-model"``, ``"sensed-hedged"``, ...) -> axis -> limit, deg/s.
    """
    limits: dict[str, dict[str, float]] = {}
    for c in criteria:
        if c.get("kind") == "max_abs_error" and c.get("axis") and c.get("measure"):
            per_axis = limits.setdefault(c["measure"], {})
            per_axis[c["axis"]] = min(per_axis.get(c["axis"], math.inf), float(c["limit"]))
    return limits


def surface_limits_deg() -> dict[str, tuple[float, float]]:
    """Position limits of every surface, deg (the derivative table's actuators).

    Returns
    -------
    dict of str to (float, float)
        Surface -> (min, max), deg.
    """
    return dict(_surface_limits_deg())


@functools.cache
def _surface_limits_deg() -> tuple[tuple[str, tuple[float, float]], ...]:
    return tuple((name, (math.degrees(a.min_rad), math.degrees(a.max_rad)))
                 for name, a in shipped_table().actuators.items())


def write_run_plots(
    out_dir: Path,
    tel: Telemetry,
    limits_deg: Mapping[str, tuple[float, float]],
    windows: Windows,
    title: str,
    error_limits: ErrorLimits | None = None,
    excursions: Sequence[Mapping[str, Any]] = (),
    plotter: RunPlotter | None = None,
) -> list[Path]:
    """Write ``rates.png``, ``errors.png``, ``surfaces.png`` and ``network.png`` of one run.

    Parameters
    ----------
    out_dir : Path
        Folder to write into.
    tel : mapping of str to numpy.ndarray
        The run's telemetry.
    limits_deg : mapping of str to (min_deg, max_deg)
        Position limits per surface.
    windows : mapping of str to (start_s, end_s)
        Fault and disturbance windows, shaded.
    title : str
        Title (card and controller).
    error_limits : mapping, optional
        Tracking-error limits to draw, {measure: {axis: deg/s}}.
    excursions : sequence of mapping
        Where the run left the model's envelope (``metrics.json`` ``envelope.excursions``),
        hatched in red.
    plotter : RunPlotter, optional
        A plotter started before the flight (:meth:`RunPlotter.start`): it draws the plots
        (this process draws what it did not deliver), from the flight it was sent ahead
        (:meth:`RunPlotter.send_flight`) when that is this one. Without one, a forked child
        draws two of the four while this process draws the other two.

    Returns
    -------
    list of Path
        The files written (none when the telemetry has no rows).
    """
    if len(tel.get("time_s", ())) == 0:
        return []
    job = _PlotJob(_PlotFlight(Path(out_dir), dict(tel), dict(limits_deg), dict(windows), title),
                   _PlotVerdict(error_limits, tuple(excursions)))
    paths = job.paths()
    drawn = plotter.draw(job) if plotter is not None else set()
    if drawn != set(RUN_PLOT_FILES):
        drawn = set()
        draw = job.drawers()
        # about half of the drawing on each of two processors: a forked child draws these two
        wait_for_child = _draw_in_child({n: draw[n] for n in _CHILD_FIGURES}, paths)
        for name in RUN_PLOT_FILES:
            if name not in wait_for_child.names:
                _save(draw[name](), paths[name])
                drawn.add(name)
        drawn |= wait_for_child()
        for name in RUN_PLOT_FILES:  # what the child did not deliver, drawn here
            if name not in drawn:
                _save(draw[name](), paths[name])
    return [paths[name] for name in RUN_PLOT_FILES]


#: The two figures a second process draws (about half of the drawing: 11 of 23 axes).
_CHILD_FIGURES = (RUN_PLOT_FILES[2], RUN_PLOT_FILES[0])  # surfaces, rates
#: The figures made from the flight alone: only ``errors.png`` draws the verdict's limits
#: (every figure is hatched with the excursions the verdict found, after it is made).
_FLIGHT_FIGURES = frozenset({RUN_PLOT_FILES[0], RUN_PLOT_FILES[2], RUN_PLOT_FILES[3]})


@dataclass(frozen=True)
class _PlotFlight:
    """What a run's plots are drawn from that the flight gives, before it is judged (all of
    it plain data, so it can be sent to another process)."""

    out_dir: Path
    tel: dict[str, np.ndarray]
    limits_deg: dict[str, tuple[float, float]]
    windows: dict[str, tuple[float, float]]
    title: str

    def same_as(self, other: _PlotFlight) -> bool:
        """Whether ``other`` is this flight: the same folder, title, limits and windows and
        the same telemetry arrays (the objects, not copies)."""
        return ((self.out_dir, self.title, self.limits_deg, self.windows)
                == (other.out_dir, other.title, other.limits_deg, other.windows)
                and self.tel.keys() == other.tel.keys()
                and all(self.tel[k] is other.tel[k] for k in self.tel))


@dataclass(frozen=True)
class _PlotVerdict:
    """What a run's plots draw of its verdict: the tracking-error limits and the envelope's
    excursions."""

    error_limits: ErrorLimits | None
    excursions: tuple[Mapping[str, Any], ...]


#: No verdict yet: what the figures of :data:`_FLIGHT_FIGURES` are made with ahead of it.
_NO_VERDICT = _PlotVerdict(None, ())


@dataclass(frozen=True)
class _PlotJob:
    """What a run's plots are drawn from: the flight and its verdict."""

    flight: _PlotFlight
    verdict: _PlotVerdict

    def paths(self) -> dict[str, Path]:
        """Plot file -> its path."""
        return {name: self.flight.out_dir / name for name in RUN_PLOT_FILES}

    def figures(self) -> dict[str, Callable[[], Figure]]:
        """Plot file -> a function that makes its figure, not yet hatched (:meth:`mark`)."""
        # start-up time: matplotlib only when plotting
        from harness.report.figures import (  # noqa: PLC0415
            network_figure,
            rate_tracking_figure,
            surfaces_figure,
            tracking_error_figure,
        )

        flight = self.flight
        runs, title, windows = [(flight.title, flight.tel)], flight.title, flight.windows
        rates, errors, surfaces, network = RUN_PLOT_FILES
        return {
            rates: lambda: rate_tracking_figure(runs, title, windows),
            errors: lambda: tracking_error_figure(runs, title, windows,
                                                  self.verdict.error_limits),
            surfaces: lambda: surfaces_figure(runs, title, windows, flight.limits_deg),
            network: lambda: network_figure(runs, title, windows),
        }

    def mark(self, fig: Figure) -> Figure:
        """``fig`` hatched where the run left the model's envelope."""
        # start-up time: matplotlib only when plotting
        from harness.report.figures import mark_excursions  # noqa: PLC0415

        mark_excursions(fig, self.verdict.excursions)
        return fig

    def drawers(self) -> dict[str, Callable[[], Figure]]:
        """Plot file -> a function that draws its figure, hatched."""
        return {name: functools.partial(_made_and_marked, self, make)
                for name, make in self.figures().items()}


def _made_and_marked(job: _PlotJob, make: Callable[[], Figure]) -> Figure:
    return job.mark(make())


def _save(fig: Figure, path: Path) -> None:
    with atomic_path(path) as tmp:  # whole or not at all (harness.core.outdir)
        fig.savefig(tmp, format="png", dpi=RUN_PLOT_DPI,
                    pil_kwargs={"compress_level": PNG_COMPRESSION_LEVEL})


def _can_fork() -> bool:
    """Whether drawing in forked processes can help and is safe: ``fork``, a second
    processor, and no other thread in this process (a thread could hold a lock the child
    needs)."""
    return (hasattr(os, "fork") and len(os.sched_getaffinity(0)) >= 2
            and threading.active_count() == 1)


@dataclass(frozen=True)
class _Child:
    """A forked child drawing ``names``; calling it waits for the child and returns the
    names it delivered (all when it ended well and their files are there, else none)."""

    pid: int | None
    names: frozenset[str]
    paths: Mapping[str, Path]

    def __call__(self) -> set[str]:
        if self.pid is None:
            return set()
        _, status = os.waitpid(self.pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            return set()
        return {n for n in self.names if self.paths[n].is_file()}


def _draw_in_child(draw: Mapping[str, Callable[[], Figure]],
                   paths: Mapping[str, Path]) -> _Child:
    """Draw ``draw``'s figures into ``paths`` in a forked child process when
    :func:`_can_fork`; otherwise a child of no names (the caller draws everything)."""
    nothing = _Child(None, frozenset(), paths)
    if not _can_fork():
        return nothing
    try:
        pid = os.fork()
    except OSError:
        return nothing
    if pid == 0:  # the child: draw, and leave without running any of the parent's code
        code = 1
        try:
            for name, make in draw.items():
                _save(make(), paths[name])
            code = 0
        finally:
            os._exit(code)
    return _Child(pid, frozenset(draw), paths)


class RunPlotter:
    """A forked process that readies a run's plots while the run flies, then draws them.

    :meth:`start` forks it before the card is read and flown: it imports matplotlib and
    makes the four figures with their axes and ticks
    (:func:`harness.report.figures.ready_figures`) on the second processor while this
    process reads and flies the card (the ticks only until the run's data comes). The
    flight can be sent as soon as it has flown (:meth:`send_flight`): the plotter forks
    once more and each of the two processes makes a figure that needs no verdict while this
    process writes and judges the flight. :func:`write_run_plots` sends it the rest
    (:meth:`draw`), and the two processes draw two figures each, from the figures made
    ready. What it does not deliver this process draws. Without ``fork``, a second
    processor, or with another thread running, :meth:`start` starts nothing and the plots
    are drawn as without a plotter.

    Use it as a context manager: leaving it ends the process (killed when it was sent
    nothing to draw: it has written nothing then) and waits for it.
    """

    def __init__(self, pid: int | None, pipe: BinaryIO | None,
                 ready_fd: int | None = None) -> None:
        self._pid, self._pipe, self._ready_fd = pid, pipe, ready_fd
        self._flight: _PlotFlight | None = None

    @classmethod
    def start(cls) -> RunPlotter:
        """Fork the plotter (or start nothing, see the class).

        Returns
        -------
        RunPlotter
        """
        if not _can_fork():
            return cls(None, None)
        read_fd, write_fd = os.pipe()
        ready_read_fd, ready_write_fd = os.pipe()
        try:
            pid = os.fork()
        except OSError:
            for fd in (read_fd, write_fd, ready_read_fd, ready_write_fd):
                os.close(fd)
            return cls(None, None)
        if pid == 0:  # the plotter: leave without running any of the parent's code
            code = 1
            try:
                os.close(write_fd)
                os.close(ready_read_fd)
                signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent says when to stop
                code = _plotter_main(read_fd, ready_write_fd)
            finally:
                os._exit(code)
        os.close(read_fd)
        os.close(ready_write_fd)
        return cls(pid, os.fdopen(write_fd, "wb"), ready_read_fd)

    def _ready(self) -> bool:
        """Whether the plotter has made its figures and reads what it is sent (it says so
        once through a pipe of its own)."""
        if self._ready_fd is None:
            return False
        return bool(select.select([self._ready_fd], [], [], 0.0)[0])

    def send_flight(self, out_dir: Path, tel: Telemetry,
                    limits_deg: Mapping[str, tuple[float, float]], windows: Windows,
                    title: str) -> None:
        """Send the plotter a run's flight before it is judged, so that it starts on the
        figures the verdict does not change (:meth:`draw` sends the rest); nothing when it
        is not ready yet (still importing, it would hold this process up).

        Parameters
        ----------
        out_dir, tel, limits_deg, windows, title
            As for :func:`write_run_plots`.
        """
        if (self._pipe is None or self._flight is not None or len(tel.get("time_s", ())) == 0
                or not self._ready()):
            return
        flight = _PlotFlight(Path(out_dir), dict(tel), dict(limits_deg), dict(windows), title)
        try:
            pickle.dump(flight, self._pipe, protocol=pickle.HIGHEST_PROTOCOL)
            self._pipe.flush()
        except OSError:  # the plotter is gone: draw() finds so
            return
        self._flight = flight

    def draw(self, job: _PlotJob) -> set[str]:
        """Send the plotter a run's plots and wait for them.

        Parameters
        ----------
        job : _PlotJob
            The run's plots.

        Returns
        -------
        set of str
            The plot files it delivered: all of them, or none (it failed, none runs, or it
            was sent another flight ahead).
        """
        if self._pipe is None or self._pid is None:
            return set()
        ahead = self._flight
        if ahead is not None and not ahead.same_as(job.flight):
            return set()  # it readies another flight: ended on leaving, this process draws
        try:
            with self._pipe:
                message = job.verdict if ahead is not None else job
                pickle.dump(message, self._pipe, protocol=pickle.HIGHEST_PROTOCOL)
        except OSError:  # the plotter is gone (a broken pipe): this process draws
            return set()
        finally:
            self._pipe = None
        names = frozenset(RUN_PLOT_FILES)
        delivered = _Child(self._pid, names, job.paths())()
        self._pid = None
        return delivered

    def close(self) -> None:
        """End the plotter and wait for it: one never sent a run's plots is killed (it has
        written nothing), so a run refused before its flight does not wait for matplotlib."""
        if self._pipe is not None:
            with contextlib.suppress(OSError):  # a plotter gone already: a broken pipe
                self._pipe.close()
            self._pipe = None
            if self._pid is not None:
                os.kill(self._pid, signal.SIGKILL)
        if self._pid is not None:
            os.waitpid(self._pid, 0)
            self._pid = None
        if self._ready_fd is not None:
            os.close(self._ready_fd)
            self._ready_fd = None

    def __enter__(self) -> RunPlotter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _Wanted:
    """``ready_figures``'s question whether the plots are wanted (something to read on
    ``read_fd``); its first call, once the figures are made, also tells the parent that this
    process reads what it is sent (one byte on ``ready_fd``, then closed)."""

    def __init__(self, read_fd: int, ready_fd: int) -> None:
        self._read_fd, self._ready_fd = read_fd, ready_fd

    def __call__(self) -> bool:
        self.tell_ready()
        return bool(select.select([self._read_fd], [], [], 0.0)[0])

    def tell_ready(self) -> None:
        """Tell the parent, once, that this process reads what it is sent."""
        if self._ready_fd < 0:
            return
        with contextlib.suppress(OSError):  # a parent gone: nothing to tell
            os.write(self._ready_fd, b"r")
        os.close(self._ready_fd)
        self._ready_fd = -1


def _plotter_main(read_fd: int, ready_fd: int) -> int:
    """The plotter process: ready the figures, wait for a run's plots, draw them (half in a
    child of its own); 0 when every file was written or none was asked for."""
    wanted = _Wanted(read_fd, ready_fd)
    gc.disable()  # matplotlib's imports and the empty figures: no garbage, as the CLI's
    try:          # imports (harness.cli), and left out of later collections
        # start-up time: matplotlib only in the process that plots
        from harness.report.figures import ready_figures  # noqa: PLC0415

        ready_figures(wanted=wanted)
    finally:
        gc.freeze()
        gc.enable()
    wanted.tell_ready()  # the figures and their ticks made, and no axis asked
    with os.fdopen(read_fd, "rb") as pipe:
        try:
            message = pickle.load(pipe)  # noqa: S301 - from the parent process, through a pipe
            if isinstance(message, _PlotJob):
                return _draw_job(message)
            return _draw_flight(message, pipe)
        except EOFError:  # sent nothing (more): no plots wanted
            return 0


def _draw_job(job: _PlotJob) -> int:
    """Draw a run's plots sent whole: half here, half in a forked child."""
    draw, paths = job.drawers(), job.paths()
    child = _draw_in_child({n: draw[n] for n in _CHILD_FIGURES}, paths)
    for name in RUN_PLOT_FILES:
        if name not in child.names:
            _save(draw[name](), paths[name])
    for name in child.names - child():  # what its child did not deliver
        _save(draw[name](), paths[name])
    return 0


def _draw_flight(flight: _PlotFlight, pipe: BinaryIO) -> int:
    """Draw a run's plots sent ahead of its verdict: fork a child for half of them, make
    the first figure of each half that needs no verdict, then, once the verdict comes
    (through ``pipe``, passed on to the child), hatch and save them and draw the rest.

    Raises
    ------
    EOFError
        When the verdict never comes (the parent wants no plots): the child ends too,
        having written nothing.
    """
    paths = _PlotJob(flight, _NO_VERDICT).paths()
    mine = tuple(n for n in RUN_PLOT_FILES if n not in _CHILD_FIGURES)
    child, to_child = _draw_ahead_in_child(flight, _CHILD_FIGURES, paths)
    try:
        ahead = _made_ahead(flight, mine)
        verdict = pickle.load(pipe)  # noqa: S301 - from the parent process, through a pipe
        if to_child is not None:
            with contextlib.suppress(OSError):  # a child gone: drawn here below
                to_child.write(pickle.dumps(verdict, protocol=pickle.HIGHEST_PROTOCOL))
    finally:
        if to_child is not None:
            with contextlib.suppress(OSError):
                to_child.close()
    job = _PlotJob(flight, verdict)
    _draw_in_order(job, mine, ahead)
    draw = job.drawers()
    for name in child.names - child():  # what its child did not deliver
        _save(draw[name](), paths[name])
    return 0


def _made_ahead(flight: _PlotFlight, names: Sequence[str]) -> tuple[str, Figure] | None:
    """The first of ``names`` whose figure needs no verdict, made (not yet hatched)."""
    first = next((n for n in names if n in _FLIGHT_FIGURES), None)
    if first is None:
        return None
    return first, _PlotJob(flight, _NO_VERDICT).figures()[first]()


def _draw_in_order(job: _PlotJob, names: Sequence[str],
                   ahead: tuple[str, Figure] | None) -> None:
    """Save the figure made ahead, hatched, then draw and save the rest of ``names``."""
    paths, draw = job.paths(), job.drawers()
    if ahead is not None:
        _save(job.mark(ahead[1]), paths[ahead[0]])
    for name in names:
        if ahead is None or name != ahead[0]:
            _save(draw[name](), paths[name])


def _draw_ahead_in_child(flight: _PlotFlight, names: Sequence[str],
                         paths: Mapping[str, Path]) -> tuple[_Child, BinaryIO | None]:
    """Fork a child that makes the first of ``names`` that needs no verdict, reads the
    verdict from a pipe, and draws ``names``; the child (of no names when it cannot be
    forked, :func:`_can_fork`) and the pipe's end to write the verdict into."""
    nothing = _Child(None, frozenset(), paths), None
    if not _can_fork():
        return nothing
    read_fd, write_fd = os.pipe()
    try:
        pid = os.fork()
    except OSError:
        os.close(read_fd)
        os.close(write_fd)
        return nothing
    if pid == 0:  # the child: draw, and leave without running any of the parent's code
        code = 1
        try:
            os.close(write_fd)
            ahead = _made_ahead(flight, names)
            with os.fdopen(read_fd, "rb") as pipe:
                verdict = pickle.load(pipe)  # noqa: S301 - from its parent, through a pipe
            _draw_in_order(_PlotJob(flight, verdict), names, ahead)
            code = 0
        finally:
            os._exit(code)
    os.close(read_fd)
    return _Child(pid, frozenset(names), paths), os.fdopen(write_fd, "wb")
