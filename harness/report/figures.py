"""The report's figures of runs: rates against references, errors, surfaces, networks."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
from matplotlib.figure import Figure
from PIL import Image

from harness.core.record import TELEMETRY_FILE
from harness.properties import AXES, SURFACES
from harness.report.html import (
    MAX_PLOT_POINTS,
    RAD_TO_DEG,
    RATE_LETTER,
    figure,
)


def envelope(x: np.ndarray, y: np.ndarray,
             points: int = MAX_PLOT_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """A line thinned to at most about ``points`` points without losing what shows.

    The samples are cut into ``points / 2`` consecutive buckets and each keeps its lowest
    and highest sample, in time order: at the width of a report figure a bucket is less
    than a pixel column, and the line drawn through both extremes covers the same pixels as
    the full line (a spike or a chatter band stays as tall), which a plain stride would not.

    Parameters
    ----------
    x, y : numpy.ndarray
        Abscissae (increasing) and values.
    points : int
        Most points wanted.

    Returns
    -------
    tuple of numpy.ndarray
        The thinned ``x`` and ``y`` (the arrays themselves when short enough).
    """
    n = len(y)
    size = math.ceil(n / max(1, points // 2))
    if size <= 2:
        return x, y
    whole = n // size * size
    buckets = y[:whole].reshape(-1, size)
    start = np.arange(0, whole, size)
    low = start + np.argmin(np.where(np.isnan(buckets), np.inf, buckets), axis=1)
    high = start + np.argmax(np.where(np.isnan(buckets), -np.inf, buckets), axis=1)
    keep = np.sort(np.concatenate([low, high, np.arange(whole, n)]))
    return x[keep], y[keep]


#: Telemetry columns the suite figures draw (per axis and per surface), read alone.
PLOT_COLUMNS: tuple[str, ...] = (
    "time_s",
    *(f"{RATE_LETTER[a]}{suffix}" for a in AXES
      for suffix in ("_radps", "_sensed_radps", "_model_radps", "_cmd_radps", "_ref_radps")),
    *(f"{a}_{what}" for a in AXES for what in ("net_out_radps2", "node_count")),
    *(f"{s}_{what}" for s in SURFACES for what in ("pos_rad", "cmd_rad")),
)  # fmt: skip


def load_run_telemetry(run_dir: Path,
                       columns: Sequence[str] = PLOT_COLUMNS) -> dict[str, np.ndarray] | None:
    """The columns of a run's telemetry the figures draw, or None when the file is absent
    or unreadable.

    Parameters
    ----------
    run_dir : Path
        The run's output folder (holds ``telemetry.parquet``).
    columns : sequence of str
        The columns to read (those the file lacks are left out: a law records its own
        internals).

    Returns
    -------
    dict of str to numpy.ndarray or None
        Full resolution (the figures thin each line, :func:`envelope`); None also when the
        file has no rows.
    """
    path = Path(run_dir) / TELEMETRY_FILE
    try:
        present = set(pq.read_schema(path).names)
        table = pq.read_table(path, columns=[c for c in columns if c in present])
        arrays = {name: table.column(name).to_numpy() for name in table.column_names}
    except Exception:  # noqa: BLE001 - a missing or truncated file is shown as "no telemetry"
        return None
    if "time_s" not in arrays or len(arrays["time_s"]) == 0:
        return None
    return arrays


Runs = Sequence[tuple[str, Mapping[str, np.ndarray]]]
Windows = Mapping[str, tuple[float, float]]
#: Tracking-error limits to draw, deg/s: {measure: {axis: limit}} (measure as in
#: :class:`harness.verdict.criteria.CriterionResult`, ``"true-model"`` or ``"sensed-hedged"``).
ErrorLimits = Mapping[str, Mapping[str, float]]

#: Line colors of the runs overlaid in one figure: the default cycle without red (C3, the
#: limits) and grey (C7, the desired response and the fault bands), so any number of laws
#: stays distinguishable from the lines every figure has.
_RUN_COLORS = ("C0", "C1", "C2", "C4", "C5", "C6", "C8", "C9")
#: Line dashes of the runs (with 8 colors and 5 dashes, 40 runs differ in both).
_RUN_DASHES = (None, (7, 2), (3, 1.5), (9, 2, 2, 2), (1, 1))


def _plot_runs(ax: Any, runs: Runs, column: str, scale: float, *, suffix: str = "",
               width: float = 1.3, dotted: bool = False) -> bool:
    """One line per run that has ``column``: color per run, dashes per run (or dotted)."""
    drew = False
    for i, (name, data) in enumerate(runs):
        if column not in data:
            continue
        (line,) = ax.plot(*envelope(data["time_s"], data[column] * scale),
                          color=_RUN_COLORS[i % len(_RUN_COLORS)], lw=width,
                          label=f"{name}{suffix}")
        dashes = (1, 1.6) if dotted else _RUN_DASHES[i % len(_RUN_DASHES)]
        if dashes is not None:
            line.set_dashes(dashes)
        drew = True
    return drew


def _shade(ax: Any, windows: Windows | None, *, label: bool = False) -> None:
    for k, (start_s, end_s) in enumerate((windows or {}).values()):
        ax.axvspan(start_s, end_s, color="0.9", zorder=0,
                   label="fault / disturbance" if label and k == 0 else None)


#: The suite figures of this process, one per kind, drawn again for every group and run: a
#: figure's axes, ticks and labels cost more to make than its lines to draw (a figure is
#: therefore only valid until the next one of its kind is asked for).
_FIGURES: dict[str, tuple[Figure, np.ndarray]] = {}


#: Each kind of figure: width and height (in), rows and columns of axes.
_SHAPES: dict[str, tuple[float, float, int, int]] = {
    "rates": (11, 7.5, 3, 1),
    "errors": (11, 6.5, 3, 2),
    "surfaces": (11, 8.5, 4, 2),
    "networks": (11, 7, 3, 2),
}


def _blank_figure(kind: str) -> tuple[Figure, np.ndarray]:
    """The figure of a kind with its axes (:data:`_SHAPES`, x shared), emptied of what the
    last one drew (lines, bands, texts, legend, limits)."""
    if kind not in _FIGURES:
        width_in, height_in, rows, cols = _SHAPES[kind]
        fig = figure(width_in, height_in, constrained=False)
        _FIGURES[kind] = (fig, fig.subplots(rows, cols, sharex=True, squeeze=False))
        return _FIGURES[kind]
    fig, axes = _FIGURES[kind]
    fig.legends.clear()
    for ax in axes.flat:
        for artist in [*ax.lines, *ax.patches, *ax.collections, *ax.texts]:
            artist.remove()
        if ax.get_legend() is not None:  # an axes' own legend (mark_excursions adds one)
            ax.get_legend().remove()
        ax.set_title("")
        ax.relim()
        ax.set_xlim(0.0, 1.0)  # a new axes' view: what a panel with nothing to draw shows
        ax.set_ylim(0.0, 1.0)
    for ax in axes.flat:  # after every limit is set: one sets its shared siblings' too
        ax.set_autoscale_on(True)
    return fig, axes


def _finish(fig: Figure, axes: Any, title: str, *, ncol: int = 4) -> None:
    """Title, one legend below the plots of every labelled line of ``axes``, and margins
    that leave room for both (fixed sizes in inches, so no layout engine runs)."""
    handles, labels = [], []
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    width_in, height_in = fig.get_size_inches()
    legend_in = 0.2 * math.ceil(len(labels) / ncol) + 0.1 if labels else 0.0
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=8, frameon=False,
                   bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(title, y=1.0 - 0.08 / height_in, va="top")
    fig.subplots_adjust(left=0.8 / width_in, right=1.0 - 0.2 / width_in,
                        bottom=(legend_in + 0.5) / height_in, top=1.0 - 0.45 / height_in,
                        hspace=0.15, wspace=0.25)


def rate_tracking_figure(runs: Runs, title: str, windows: Windows | None = None) -> Figure:
    """Body rates per axis: command, desired response, and each run's true rate and its
    law's (hedged) reference.

    The command (black dashed) and the desired response (thick grey: the reference models
    driven by the command, no hedge) are the first run's (the same command in every run of
    a group); each run has its own color, its true rate solid or dashed, its law's
    reference dotted in the same color.

    Parameters
    ----------
    runs : sequence of (label, telemetry)
        The runs to overlay.
    title : str
        Figure title.
    windows : mapping of str to (start_s, end_s), optional
        Fault windows to shade.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _blank_figure("rates")
    axes = axes[:, 0]
    first = runs[0][1]
    for ax, axis in zip(axes, AXES, strict=True):
        g = RATE_LETTER[axis]
        _shade(ax, windows, label=True)
        if f"{g}_model_radps" in first:
            ax.plot(*envelope(first["time_s"], first[f"{g}_model_radps"] * RAD_TO_DEG),
                    color="0.6", lw=3.2, alpha=0.6, label="desired response")
        if f"{g}_cmd_radps" in first:
            ax.plot(*envelope(first["time_s"], first[f"{g}_cmd_radps"] * RAD_TO_DEG), "--",
                    color="k", lw=0.9, label="command")
        _plot_runs(ax, runs, f"{g}_radps", RAD_TO_DEG, suffix=" true rate")
        _plot_runs(ax, runs, f"{g}_ref_radps", RAD_TO_DEG, suffix=" law reference",
                   width=1.0, dotted=True)
        ax.set_ylabel(f"{g} [deg/s]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    _finish(fig, axes, f"{title}: rate tracking")
    return fig


def tracking_error_figure(runs: Runs, title: str, windows: Windows | None = None,
                          limits: ErrorLimits | None = None,
                          aborted: Iterable[str] = ()) -> Figure:
    """Tracking error per axis under both measures, runs overlaid, deg/s.

    Left: the flight-test measure (true rate minus desired response); right: the paper's
    (sensed rate minus the law's hedged reference). Dashed lines: the card's limits of
    each measure, where it has criteria on them. The runs named in ``aborted`` do not set
    the vertical range when others are shown (a departing run would flatten every other
    line); their lines are clipped, and the panel says so.

    Parameters
    ----------
    runs : sequence of (label, telemetry)
        The runs to overlay.
    title : str
        Figure title.
    windows : mapping of str to (start_s, end_s), optional
        Fault windows to shade.
    limits : mapping, optional
        Limits to draw, {measure: {axis: deg/s}} (``"true-model"``, ``"sensed-hedged"``).
    aborted : iterable of str
        Labels of runs that aborted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    aborted = set(aborted)
    fig, axes = _blank_figure("errors")
    measures = (("true-model", "_radps", "_model_radps", "flight test: true - desired"),
                ("sensed-hedged", "_sensed_radps", "_ref_radps",
                 "paper: sensed - law reference"))  # fmt: skip
    for row, axis in enumerate(AXES):
        g = RATE_LETTER[axis]
        for col, (measure, rates, ref, heading) in enumerate(measures):
            ax = axes[row, col]
            _shade(ax, windows, label=True)
            derived = [(name, {"time_s": d["time_s"], "e": d[g + rates] - d[g + ref]})
                       for name, d in runs if g + rates in d and g + ref in d]
            _plot_runs(ax, derived, "e", RAD_TO_DEG)
            limit = ((limits or {}).get(measure) or {}).get(axis)
            if limit is not None:
                for sign in (-1.0, 1.0):
                    ax.axhline(sign * limit, color="C3", lw=0.9, ls="--",
                               label="criterion limit" if sign > 0 else None)
            kept = [np.nanmax(np.abs(d["e"])) for name, d in derived
                    if name not in aborted and len(d["e"])]
            if aborted & {name for name, _ in derived} and kept:
                reach = 1.15 * RAD_TO_DEG * max(max(kept), math.radians(limit or 0.0))
                if reach > 0.0:
                    ax.set_ylim(-reach, reach)
                    ax.text(0.01, 0.97, "aborted runs clipped", transform=ax.transAxes,
                            fontsize=7, va="top", color="0.35")
            ax.set_ylabel(f"{g} error [deg/s]", fontsize=8)
            ax.grid(True, alpha=0.3)
            if row == 0:
                ax.set_title(heading, fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    _finish(fig, axes, f"{title}: tracking error")
    return fig


def surfaces_figure(
    runs: Runs,
    title: str,
    windows: Windows | None = None,
    limits_deg: Mapping[str, tuple[float, float]] | None = None,
) -> Figure:
    """Position of every surface, runs overlaid, deg.

    For a single run also its command (dotted); the position limits (dashed red) when
    given.

    Parameters
    ----------
    runs : sequence of (label, telemetry)
        The runs to overlay.
    title : str
        Figure title.
    windows : mapping of str to (start_s, end_s), optional
        Fault windows to shade.
    limits_deg : mapping of str to (min_deg, max_deg), optional
        Position limits per surface, deg.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _blank_figure("surfaces")
    axes = axes.ravel()
    for ax, surface in zip(axes, SURFACES, strict=True):
        _shade(ax, windows, label=True)
        if len(runs) == 1 and f"{surface}_cmd_rad" in runs[0][1]:
            tel = runs[0][1]
            ax.plot(*envelope(tel["time_s"], tel[f"{surface}_cmd_rad"] * RAD_TO_DEG), ":",
                    color="0.4", lw=0.9, label="command")
        _plot_runs(ax, runs, f"{surface}_pos_rad", RAD_TO_DEG, suffix=" position")
        for k, bound in enumerate((limits_deg or {}).get(surface, ())):
            ax.axhline(bound, color="C3", lw=0.8, ls="--",
                       label="position limit" if k == 0 else None)
        ax.set_ylabel(f"{surface} [deg]", fontsize=8)
        ax.grid(True, alpha=0.3)
    for ax in axes[-2:]:
        ax.set_xlabel("time [s]")
    _finish(fig, axes, f"{title}: surface positions")
    return fig


def network_figure(runs: Runs, title: str, windows: Windows | None = None) -> Figure:
    """Network contribution (deg/s²) and node count per axis, runs overlaid.

    Parameters
    ----------
    runs : sequence of (label, telemetry)
        The runs to overlay.
    title : str
        Figure title.
    windows : mapping of str to (start_s, end_s), optional
        Fault windows to shade.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _blank_figure("networks")
    for row, axis in enumerate(AXES):
        for ax in axes[row]:
            _shade(ax, windows, label=True)
        _plot_runs(axes[row, 0], runs, f"{axis}_net_out_radps2", RAD_TO_DEG)
        axes[row, 0].set_ylabel(f"{axis} net out [deg/s²]", fontsize=8)
        _plot_runs(axes[row, 1], runs, f"{axis}_node_count", 1.0)
        axes[row, 1].set_ylabel(f"{axis} nodes", fontsize=8)
        for ax in axes[row]:
            ax.grid(True, alpha=0.3)
    axes[0, 0].set_title("network contribution", fontsize=9)
    axes[0, 1].set_title("node count", fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    _finish(fig, axes, f"{title}: networks")
    return fig


def mark_excursions(fig: Figure, excursions: Sequence[Mapping[str, Any]]) -> None:
    """Hatch the stretches a run spent outside the model's envelope on every axis of a
    time-history figure (red, labelled "outside the envelope" in the first axis' legend).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure whose axes share time as x.
    excursions : sequence of mapping
        ``metrics.json`` ``envelope.excursions`` (``start_s``, ``end_s``).
    """
    for k, ax in enumerate(fig.axes):
        for j, e in enumerate(excursions):
            ax.axvspan(float(e["start_s"]), float(e["end_s"]), facecolor="none",
                       edgecolor="tab:red", hatch="///", lw=0.0, zorder=0,
                       label="outside the envelope" if k == 0 and j == 0 else None)
        if k == 0 and excursions and ax.get_legend() is not None:
            ax.legend(fontsize="x-small", loc="upper right")


def _excursions(runs: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    return [e for r in runs
            for e in (((r.get("metrics") or {}).get("envelope") or {}).get("excursions") or [])]


#: Major ticks made ahead on the time axis and on the value axis of each axes of a run's
#: figure (:func:`ready_figures`): the time axis of a card of 5 to 300 s draws 7 to 11 (9
#: for 60 s), a value axis of ``paper_stab_lock``'s figures 4 to 8. A draw makes any more it
#: needs; one made ahead and not needed is not drawn.
TICKS_AHEAD = (9, 5)


def ready_figures(wanted: Callable[[], bool] = lambda: False) -> None:
    """Make every kind of figure of a run, with its axes and their ticks, empty.

    A process that draws a run's plots later (:class:`harness.report.plots.RunPlotter`,
    while the run flies) makes them here first, and the figure functions then reuse them (a
    reused figure draws what a new one draws, tested). Each axis is given the ticks a draw
    would otherwise make first (:data:`TICKS_AHEAD`, and its one minor tick), and the PNG
    writer's image plugins are loaded (``PIL.Image.preinit``, else loaded by the first
    save of each process): making the ticks was about a quarter of the time the four plots
    of ``paper_stab_lock`` took to draw and save. The figures are not drawn empty: that
    would make their tick labels and load their fonts ahead too, for about 0.3 s more CPU
    (measured with ``time.process_time``), which a machine with no idle processor pays in
    full.

    Parameters
    ----------
    wanted : callable, optional
        ``wanted()`` is true once the plots are wanted: the ticks not made by then are left
        to the draw (made ahead only while nothing waits for them).
    """
    Image.preinit()
    for kind in _SHAPES:
        _blank_figure(kind)
    major_x, major_y = TICKS_AHEAD
    for _, axes in _FIGURES.values():
        for ax in axes.flat:
            if wanted():
                return
            for axis, major in ((ax.xaxis, major_x), (ax.yaxis, major_y)):
                axis.get_major_ticks(major)
                axis.get_minor_ticks(1)
