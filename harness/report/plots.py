"""Paper-style plots of one run: rate tracking, tracking error, surfaces, network.

The figures are the suite report's (:mod:`harness.report`) drawn for a single run, with its
fault windows shaded and the surfaces' position limits; degrees in the plots, radians in
the telemetry.
"""

from __future__ import annotations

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
        (this process draws what it did not deliver). Without one, a forked child draws two
        of the four while this process draws the other two.

    Returns
    -------
    list of Path
        The files written (none when the telemetry has no rows).
    """
    if len(tel.get("time_s", ())) == 0:
        return []
    job = _PlotJob(Path(out_dir), dict(tel),
                   dict(limits_deg), dict(windows), title, error_limits, tuple(excursions))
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


@dataclass(frozen=True)
class _PlotJob:
    """What a run's plots are drawn from (all of it plain data, so it can be sent to
    another process)."""

    out_dir: Path
    tel: dict[str, np.ndarray]
    limits_deg: dict[str, tuple[float, float]]
    windows: dict[str, tuple[float, float]]
    title: str
    error_limits: ErrorLimits | None
    excursions: tuple[Mapping[str, Any], ...]

    def paths(self) -> dict[str, Path]:
        """Plot file -> its path."""
        return {name: self.out_dir / name for name in RUN_PLOT_FILES}

    def drawers(self) -> dict[str, Callable[[], Figure]]:
        """Plot file -> a function that draws its figure."""
        # start-up time: matplotlib only when plotting
        from harness.report.figures import (  # noqa: PLC0415
            mark_excursions,
            network_figure,
            rate_tracking_figure,
            surfaces_figure,
            tracking_error_figure,
        )

        runs, title, windows = [(self.title, self.tel)], self.title, self.windows
        rates, errors, surfaces, network = RUN_PLOT_FILES

        def marked(fig: Figure) -> Figure:
            mark_excursions(fig, self.excursions)
            return fig

        return {
            rates: lambda: marked(rate_tracking_figure(runs, title, windows)),
            errors: lambda: marked(tracking_error_figure(runs, title, windows,
                                                         self.error_limits)),
            surfaces: lambda: marked(surfaces_figure(runs, title, windows, self.limits_deg)),
            network: lambda: marked(network_figure(runs, title, windows)),
        }


def _save(fig: Figure, path: Path) -> None:
    # start-up time: the report's HTML helpers (matplotlib) only where a plot is saved
    from harness.report.html import PNG_COMPRESSION_LEVEL  # noqa: PLC0415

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
    process reads and flies the card (the ticks only until the run's data comes).
    :func:`write_run_plots` sends it the run's data (:meth:`draw`); it forks once more and
    the two processes draw two figures each, from the figures made ready. What it does not
    deliver this process draws. Without ``fork``, a second processor, or with another thread
    running, :meth:`start` starts nothing and the plots are drawn as without a plotter.

    Use it as a context manager: leaving it ends the process (killed when it was sent
    nothing: it has written nothing then) and waits for it.
    """

    def __init__(self, pid: int | None, pipe: BinaryIO | None) -> None:
        self._pid, self._pipe = pid, pipe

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
        try:
            pid = os.fork()
        except OSError:
            os.close(read_fd)
            os.close(write_fd)
            return cls(None, None)
        if pid == 0:  # the plotter: leave without running any of the parent's code
            code = 1
            try:
                os.close(write_fd)
                signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent says when to stop
                code = _plotter_main(read_fd)
            finally:
                os._exit(code)
        os.close(read_fd)
        return cls(pid, os.fdopen(write_fd, "wb"))

    def draw(self, job: _PlotJob) -> set[str]:
        """Send the plotter a run's plots and wait for them.

        Parameters
        ----------
        job : _PlotJob
            The run's plots.

        Returns
        -------
        set of str
            The plot files it delivered: all of them, or none (it failed, or none runs).
        """
        if self._pipe is None or self._pid is None:
            return set()
        try:
            with self._pipe:
                pickle.dump(job, self._pipe, protocol=pickle.HIGHEST_PROTOCOL)
        except OSError:  # the plotter is gone (a broken pipe): this process draws
            return set()
        finally:
            self._pipe = None
        names = frozenset(RUN_PLOT_FILES)
        delivered = _Child(self._pid, names, job.paths())()
        self._pid = None
        return delivered

    def close(self) -> None:
        """End the plotter and wait for it: one never sent a run is killed (it has written
        nothing), so a run refused before its flight does not wait for matplotlib."""
        if self._pipe is not None:
            self._pipe.close()
            self._pipe = None
            if self._pid is not None:
                os.kill(self._pid, signal.SIGKILL)
        if self._pid is not None:
            os.waitpid(self._pid, 0)
            self._pid = None

    def __enter__(self) -> RunPlotter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _plotter_main(read_fd: int) -> int:
    """The plotter process: ready the figures, wait for a run's plots, draw them (half in a
    child of its own); 0 when every file was written."""
    gc.disable()  # matplotlib's imports and the empty figures: no garbage, as the CLI's
    try:          # imports (harness.cli), and left out of later collections
        # start-up time: matplotlib only in the process that plots
        from harness.report.figures import ready_figures  # noqa: PLC0415

        ready_figures(wanted=lambda: bool(select.select([read_fd], [], [], 0.0)[0]))
    finally:
        gc.freeze()
        gc.enable()
    with os.fdopen(read_fd, "rb") as pipe:
        try:
            job = pickle.load(pipe)  # noqa: S301 - from the parent process, through a pipe
        except EOFError:  # sent nothing: no plots wanted
            return 0
    draw, paths = job.drawers(), job.paths()
    child = _draw_in_child({n: draw[n] for n in _CHILD_FIGURES}, paths)
    for name in RUN_PLOT_FILES:
        if name not in child.names:
            _save(draw[name](), paths[name])
    for name in child.names - child():  # what its child did not deliver
        _save(draw[name](), paths[name])
    return 0
