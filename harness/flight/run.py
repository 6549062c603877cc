"""``harness run``: fly a test card in-process, faster than real time, and judge it.

A run writes, into its output folder:

- ``telemetry.parquet``: every recorded signal, units in the column names;
- ``metrics.json``: verdict, abort reason, criteria and summary metrics
  (:func:`harness.verdict.judge.summary_metrics`);
- ``card.yaml``: the card as flown (overrides applied);
- ``faults.json``: the fault log, the faults, gyro faults and disturbances as the run applied
  them (``fault_windows_s``) and the flight's events;
- ``rates.png``, ``errors.png``, ``surfaces.png``, ``network.png``: paper-style plots;
- ``margins.npz``: the margins over time the card's margin criteria were judged on
  (:mod:`harness.analysis.margins_store`), read by reports instead of computing them again;
- ``error.txt``: the traceback, when the run crashed or its judging did.

The folder holds one run's files: these names are removed before a run writes, so nothing of
an earlier run into the same folder survives. It is created only when the run writes (a
refused command creates nothing); whether it can be is checked before anything is flown.

A run that stops halfway (abort, exception, Ctrl-C) still writes a readable telemetry file
and a metrics file that says how it ended. The flight (telemetry, card, fault log) is written
before its criteria are judged: an exception while judging or reporting it gives verdict
``ERROR`` (``error`` says why, the traceback is in ``error.txt``), never a lost flight
(:func:`keep_and_judge`). A suite's seeded run, which keeps a decimated trace when it passes,
writes its telemetry once judged instead, so once: the trace, or every frame when it did not
pass or judging raised. A trim that cannot be found is an ``ABORTED`` run
whose reason names the condition and the closest trim residuals. A card without criteria
checks nothing: its verdict is ``UNCHECKED``, not PASS (exit code 4).

``ABORTED`` is what the aircraft did (a limit, a departure, the closed loop's decision). A run
the machine stopped is ``ERROR``, with the reason in ``error`` and no criteria judged: an
interruption (Ctrl-C, exit code 130) or a host error (out of memory, a full or read-only
disk: :func:`harness.errors.is_host_error`, exit code 5). A run whose results cannot be
written leaves no half of them: its files are removed and :class:`HostError` is raised.
``harness run --out`` holds the folder's lock (:class:`harness.core.outdir.FolderLock`) while it
writes.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import traceback
from collections.abc import Callable, Mapping
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import harness.analysis.criteria  # noqa: F401 - registers the margin and HQ criterion kinds
import harness.verdict.delay  # noqa: F401 - registers the delay-margin criterion kind
from adaptive.law import ControlLaw
from harness import options
from harness.cards import Card
from harness.cards.schema import MARGIN_KINDS
from harness.core.cards import apply_overrides, load_card, load_named_card
from harness.core.environment import package_versions
from harness.core.laws import SHIPPED_LAWS, ConfigError, build_law
from harness.core.loop import ClosedLoop
from harness.core.outdir import (
    FolderLock,
    atomic_write,
    check_out_dir,
    make_out_dir,
    remove_stale_temporaries,
)
from harness.core.record import (
    CARD_FILE,
    MARGINS_FILE,
    METRICS_FILE,
    RUN_PLOT_FILES,
    TELEMETRY_FILE,
    decimated,
    trace_step,
    write_json,
    write_telemetry,
)
from harness.core.sim import TrimError
from harness.errors import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    HostError,
    OutputFolderError,
    UserError,
    exit_code_for_verdict,
    host_error_text,
    is_host_error,
    one_line,
)
from harness.flight.compiled import compile_law_saying
from harness.report.plots import (
    RunPlotter,
    error_limits,
    surface_limits_deg,
    write_run_plots,
)
from harness.verdict.judge import NO_SUMMARY, judge, run_metrics
from harness.yamlfile import dump_yaml

#: ``error`` of a run stopped by Ctrl-C (verdict ``ERROR``, exit code 130).
INTERRUPTED = "interrupted (Ctrl-C)"
#: Start of the ``error`` of a run stopped by a host error (verdict ``ERROR``, exit code 5).
HOST_ERROR_PREFIX = "host error: "
ERROR_FILE = "error.txt"
FAULT_LOG_FILE = "faults.json"
#: Every file a run writes into its folder (removed before a run writes there).
RUN_FILES: tuple[str, ...] = (TELEMETRY_FILE, CARD_FILE, FAULT_LOG_FILE, ERROR_FILE,
                              METRICS_FILE, MARGINS_FILE, *RUN_PLOT_FILES)
#: Verdict of a run whose judging or reporting raised (harness.errors.STATUSES).
ERROR_VERDICT = "ERROR"


@dataclass(frozen=True)
class RunResult:
    """Outcome of one run; ``metrics`` is exactly what ``metrics.json`` holds."""

    card: str
    controller: str
    verdict: str
    abort_reason: str | None
    metrics: dict[str, Any]
    out_dir: Path | None


def prepare_out_dir(out_dir: Path) -> Path:
    """Create the output folder and remove the files of an earlier run from it.

    Parameters
    ----------
    out_dir : Path
        The folder; parents are created as needed, an existing folder is fine.

    Returns
    -------
    Path
        The folder, holding none of :data:`RUN_FILES`.

    Raises
    ------
    OutputFolderError
        When the folder cannot be created (a file in the way, no permission).
    """
    out_dir = Path(out_dir)
    make_out_dir(out_dir)
    remove_stale_temporaries(out_dir)
    for name in RUN_FILES:
        try:
            (out_dir / name).unlink(missing_ok=True)
        except OSError as exc:
            if is_host_error(exc):
                raise
            raise OutputFolderError(f"{out_dir}: cannot remove {name} of an earlier run: "
                                    f"{exc}") from None
    return out_dir


def write_flight(
    out_dir: Path,
    card: Card,
    tel: Mapping[str, np.ndarray] | None,
    fault_log: Mapping[str, Any],
    *,
    error_text: str | None = None,
    metadata: Mapping[str, Any] | None = None,
) -> Path:
    """Write what was flown, before it is judged: telemetry, the card as flown, the fault log.

    Each file is written whole or not at all; the folder is not synced after them: the
    ``metrics.json`` a run writes next syncs it, and with it their renames (see
    :func:`harness.core.outdir.atomic_path`).

    Parameters
    ----------
    out_dir : Path
        Output folder (created if needed; an earlier run's files are removed).
    card : Card
        The card as flown.
    tel : mapping of str to numpy.ndarray or None
        Recorded telemetry; None when nothing was flown.
    fault_log : mapping
        ``fault_windows_s`` and ``events`` of the flight (:data:`FAULT_LOG_FILE`).
    error_text : str, optional
        A traceback of the flight to keep as ``error.txt``.
    metadata : mapping, optional
        Run metadata stored in the telemetry file (:func:`run_metadata`).

    Returns
    -------
    Path
        The folder.

    Raises
    ------
    OutputFolderError
        When the folder cannot be created or cleared of an earlier run's files.
    OSError
        When a file cannot be written (each file is written whole or not at all).
    """
    out_dir = prepare_out_dir(out_dir)
    if tel is not None:
        write_telemetry(out_dir / TELEMETRY_FILE, tel, metadata, sync_folder=False)
    card_yaml = card.model_dump(mode="json", by_alias=True, exclude_defaults=True)
    atomic_write(out_dir / CARD_FILE, dump_yaml(card_yaml), sync_folder=False)
    write_json(out_dir / FAULT_LOG_FILE, fault_log, sync_folder=False)
    if error_text is not None:
        atomic_write(out_dir / ERROR_FILE, error_text, sync_folder=False)
    return out_dir


def _write_verdict(
    out_dir: Path,
    card: Card,
    tel: Mapping[str, np.ndarray] | None,
    metrics: Mapping[str, Any],
    plots: bool,
    title: str | None,
    plotter: RunPlotter | None = None,
) -> None:
    write_json(out_dir / METRICS_FILE, metrics)
    if plots and tel is not None and len(tel.get("time_s", ())):
        title = title or f"{card.name} ({card.controller.label})"
        write_run_plots(out_dir, tel, surface_limits_deg(), card.timeline_windows_s(), title,
                        error_limits(metrics.get("criteria") or []),
                        (metrics.get("envelope") or {}).get("excursions") or (), plotter)


def _write_margins(out_dir: Path, card: Card, metrics: Mapping[str, Any]) -> None:
    """Keep the margins over time the card's margin criteria were judged on
    (:data:`harness.analysis.margins_store.MARGINS_FILE`), so that a report reads them
    rather than flying the card again; nothing when the card has no margin criterion or
    judging did not evaluate them."""
    judged = {c["name"] for c in metrics.get("criteria") or [] if c.get("kind") in MARGIN_KINDS}
    criteria = [c for c in card.criteria if c.kind in MARGIN_KINDS and c.name in judged]
    if not criteria:
        return
    # start-up time: python-control (seconds of imports) only for a card with margin criteria
    from harness.analysis.margins_store import save_histories  # noqa: PLC0415
    from harness.analysis.margins_time import (  # noqa: PLC0415
        analyze_over_time,
        criterion_instants_s,
    )

    requests: dict[tuple[tuple[float, ...], str], None] = {}
    for crit in criteria:
        instants = criterion_instants_s(crit, card)
        if instants:
            requests[(instants, crit.networks)] = None
    if requests:  # judging computed these: analyze_over_time returns them from its cache
        save_histories(out_dir / MARGINS_FILE,
                       [analyze_over_time(card, instants, networks=networks)
                        for instants, networks in requests])


def error_metrics(card: Card, reason: str, **fields: Any) -> dict[str, Any]:
    """The ``metrics.json`` of a flight whose judging or reporting raised.

    Parameters
    ----------
    card : Card
        The card flown.
    reason : str
        One line: what raised (``judging failed: ValueError: ...``).
    **fields
        The flight's fields of :func:`judge` (``seed``, ``abort_reason``, ``flown_s``,
        ``wall_s``) and its extras (``trim``, ``events``, ...).

    Returns
    -------
    dict
        Verdict :data:`ERROR_VERDICT`, ``error`` the reason, ``error_file`` the traceback's
        file; no criteria and empty summaries.
    """
    seed, abort_reason = fields.pop("seed", None), fields.pop("abort_reason", None)
    flown_s, wall_s = fields.pop("flown_s", 0.0), fields.pop("wall_s", 0.0)
    extra = {"law": card.controller.law, "fault_windows_s": card.timeline_windows_s(),
             **fields, "error": reason, "error_file": ERROR_FILE}
    metrics = run_metrics(card.name, card.controller.label, seed, abort_reason, [],
                         dict(NO_SUMMARY), flown_s, wall_s, extra)  # fmt: skip
    metrics["verdict"] = ERROR_VERDICT
    return metrics


def _keep_traceback(out_dir: Path | None, what: str) -> None:
    """Append the current exception's traceback to ``error.txt`` (when there is a folder)."""
    if out_dir is None:
        return
    with (Path(out_dir) / ERROR_FILE).open("a", encoding="utf-8") as log:
        log.write(f"--- {what}\n{traceback.format_exc()}")


def keep_and_judge(
    out_dir: Path | None,
    card: Card,
    tel: Mapping[str, np.ndarray] | None,
    *,
    plots: bool = True,
    title: str | None = None,
    error_text: str | None = None,
    metadata: Mapping[str, Any] | None = None,
    full_telemetry: Callable[[Mapping[str, Any]], bool] | None = None,
    plotter: RunPlotter | None = None,
    **flight: Any,
) -> dict[str, Any]:
    """Write the flight, then judge it and write the verdict; a crash in judging or
    reporting is an ``ERROR`` verdict, the flight is kept.

    ``harness run`` and ``harness fly`` end through here, so one card gives one kind of run
    folder however it was flown.

    Parameters
    ----------
    out_dir : Path or None
        Output folder; nothing is written when None.
    card : Card
        The card flown.
    tel : mapping of str to numpy.ndarray or None
        Recorded telemetry; None when nothing was flown.
    plots : bool
        Write the PNG plots.
    title : str, optional
        Plot title (default: card name and controller).
    error_text : str, optional
        The flight's traceback, kept as ``error.txt``.
    metadata : mapping, optional
        Run metadata stored in the telemetry file (:func:`run_metadata`).
    full_telemetry : callable, optional
        ``full_telemetry(metrics)``: whether the run keeps its full telemetry; when it says
        no, a decimated trace (:func:`_trace_unless_full`). The telemetry is then written
        once the run is judged (whole when judging raised), not with the rest of the
        flight. None: always the full telemetry, written before judging.
    plotter : RunPlotter, optional
        A plotter started before the flight, to draw the plots
        (:class:`harness.report.plots.RunPlotter`).
    **flight
        The arguments of :func:`judge` after the telemetry: ``seed``, ``abort_reason``,
        ``flown_s``, ``wall_s`` and extras (``trim``, ``events``, ``mavlink``).

    Returns
    -------
    dict
        The metrics, as written to ``metrics.json``: :func:`judge`'s, or
        :func:`error_metrics` with the reason when judging or reporting raised.

    Raises
    ------
    OutputFolderError
        When the folder cannot be created or cleared of an earlier run's files.
    """
    if out_dir is not None:
        fault_log = {"fault_windows_s": card.timeline_windows_s(),
                     "events": flight.get("events") or []}
        # a run that may keep a trace writes its telemetry once judged, and so only once
        out_dir = write_flight(out_dir, card, tel if full_telemetry is None else None,
                               fault_log, error_text=error_text, metadata=metadata)
    try:
        metrics = judge(card, tel if tel is not None else {}, **flight)
    except Exception as exc:  # a defect in judging: the flight is kept, the run says ERROR
        if is_host_error(exc):
            raise
        _keep_traceback(out_dir, "judging")
        metrics = error_metrics(card, f"judging failed: {type(exc).__name__}: {exc}", **flight)
        if full_telemetry is not None:  # kept whole, whatever the run's policy says
            full_telemetry = _whole
    if out_dir is None:
        return metrics
    if tel is not None and full_telemetry is not None:  # whole, or a trace if it passed
        tel, metrics, kept_metadata = _trace_unless_full(tel, metrics, metadata, full_telemetry)
        write_telemetry(out_dir / TELEMETRY_FILE, tel, kept_metadata, sync_folder=False)
    try:
        _write_verdict(out_dir, card, tel, metrics, plots, title, plotter)
        _write_margins(out_dir, card, metrics)
    except Exception as exc:  # a defect in reporting (plots): the verdict says so
        if is_host_error(exc):
            raise
        _keep_traceback(out_dir, "reporting")
        metrics = error_metrics(card, f"reporting failed: {type(exc).__name__}: {exc}",
                                **flight)  # fmt: skip
        write_json(out_dir / METRICS_FILE, metrics)
    return metrics


def run_metadata(card: Card, law: ControlLaw | None, seed: int) -> dict[str, Any]:
    """What a telemetry file records about its run: the card as flown, the law and its
    parameter values, the seed and the package versions.

    Parameters
    ----------
    card : Card
        The card as flown.
    law : ControlLaw or None
        The law flown (None when it could not be built).
    seed : int
        The run seed.

    Returns
    -------
    dict
        ``card`` (the card, as JSON), ``law``, ``controller`` (label), ``parameters``
        (name -> value in force), ``seed``, ``versions``.
    """
    parameters = {p.name: p.default for p in law.parameters()} if law is not None else {}
    return {
        "card": card.model_dump(mode="json", by_alias=True, exclude_defaults=True),
        "law": card.controller.law,
        "controller": card.controller.label,
        "parameters": parameters,
        "seed": seed,
        "versions": package_versions(),
    }


def run_card(
    card: Card,
    *,
    seed: int | None = None,
    out_dir: Path | None = None,
    progress: bool = False,
    plots: bool = True,
    card_dir: Path | None = None,
    full_telemetry: Callable[[Mapping[str, Any]], bool] | None = None,
    plotter: RunPlotter | None = None,
) -> RunResult:
    """Fly a card in-process and judge it (``duration_s`` counts the completed frames).

    Parameters
    ----------
    card : Card
        The test card.
    seed : int, optional
        Run seed; the card's seed when omitted.
    out_dir : Path, optional
        Folder for telemetry, metrics, the card copy and plots; nothing is written if None.
    progress : bool
        Show a progress bar.
    plots : bool
        Write the PNG plots (when ``out_dir`` is given).
    card_dir : Path, optional
        The card's folder (for a law given as a file next to the card).
    full_telemetry : callable, optional
        ``full_telemetry(metrics)``: whether the run keeps its full telemetry; when it says
        no, ``out_dir`` gets a decimated trace (:func:`harness.core.record.decimated`, at most
        :data:`harness.core.record.TRACE_ROWS` rows) and the metrics say so under
        ``telemetry``. None: always the full telemetry.
    plotter : RunPlotter, optional
        A plotter started before the flight, to draw the plots while this process judges
        (:class:`harness.report.plots.RunPlotter`).

    Returns
    -------
    RunResult
        Verdict, abort reason and metrics; a crash inside the flight is an ``ABORTED``
        verdict with reason ``crash: ...``, not an exception, and a trim that cannot be
        found one with reason ``no level-flight trim at ...``. A run the machine stopped
        (Ctrl-C, out of memory, an I/O error) is ``ERROR``, its reason in
        ``metrics["error"]``.

    Raises
    ------
    HostError
        When the run's files cannot be written (a full or read-only disk): what it wrote of
        them is removed, so the folder holds no half of a run.
    UserError
        When the card's law cannot be built or refuses a parameter (a card read through
        :mod:`harness.core.cards` was checked so already), or the output folder cannot be
        created (checked before anything is flown; nothing is created then).
    """
    try:
        law = build_law(card, card_dir)  # checked before anything is flown; the loop builds
    except ConfigError as exc:  # it again with the onboard model at the card's trim
        raise UserError(f"{card.name}: {exc}") from None
    if out_dir is not None:
        check_out_dir(out_dir)
    run_seed = card.seed if seed is None else seed
    started = time.perf_counter()
    loop: ClosedLoop | None = None
    abort_reason: str | None = None
    error_text: str | None = None
    error: str | None = None
    try:
        loop = ClosedLoop.from_card(card, seed=run_seed, card_dir=card_dir)
        _fly(loop, progress, card.name)
        abort_reason = loop.abort_reason
    except KeyboardInterrupt:
        error = INTERRUPTED
    except TrimError as exc:  # the card's condition cannot be flown: an outcome, no crash
        scales = card.plant.derivative_scales
        abort_reason = str(exc) + (f" (plant derivative scales {dict(scales)})" if scales else "")
    except Exception as exc:  # a crash ends the run, never loses what was recorded
        if is_host_error(exc):  # the machine's, not the aircraft's
            error = f"{HOST_ERROR_PREFIX}{host_error_text(exc)}"
        else:
            abort_reason = f"crash: {type(exc).__name__}: {exc}"
        error_text = traceback.format_exc()
    wall_s = time.perf_counter() - started

    metadata = run_metadata(card, loop.law if loop is not None else law, run_seed)
    try:
        metrics = keep_and_judge(
            out_dir, card, loop.recorder.arrays() if loop is not None else None, plots=plots,
            error_text=error_text, metadata=metadata,
            full_telemetry=full_telemetry if loop is not None else None, plotter=plotter,
            seed=run_seed, abort_reason=abort_reason, error=error,
            flown_s=loop.time_s if loop is not None else 0.0, wall_s=wall_s,
            trim=_trim_summary(loop),
            events=[{"time_s": t, "text": text} for t, text in (loop.events if loop else [])],
        )  # fmt: skip
    except (OSError, MemoryError) as exc:
        if not is_host_error(exc):
            raise
        if out_dir is not None:
            _remove_run_files(Path(out_dir))
        raise HostError(f"cannot write the results of {card.name}: "
                        f"{host_error_text(exc)}") from exc
    return RunResult(
        card=card.name,
        controller=card.controller.label,
        verdict=metrics["verdict"],
        abort_reason=abort_reason,
        metrics=metrics,
        out_dir=Path(out_dir) if out_dir is not None else None,
    )


def _remove_run_files(out_dir: Path) -> None:
    """Remove what a run wrote of its files (when it could not write them all)."""
    for name in RUN_FILES:
        try:
            (out_dir / name).unlink(missing_ok=True)
        except OSError:
            pass
    remove_stale_temporaries(out_dir)


def _whole(metrics: Mapping[str, Any]) -> bool:
    """The telemetry policy of a run whose judging raised: every frame kept."""
    return True


def _trace_unless_full(
    tel: Mapping[str, np.ndarray], metrics: dict[str, Any], metadata: Mapping[str, Any] | None,
    full_telemetry: Callable[[Mapping[str, Any]], bool],
) -> tuple[Mapping[str, np.ndarray], dict[str, Any], Mapping[str, Any] | None]:
    """The telemetry, metrics and metadata to write: as they are when the run keeps its
    full telemetry, else a decimated trace, said so in the metrics and the metadata."""
    rows = len(tel.get("time_s", ()))
    step = trace_step(rows)
    if full_telemetry(metrics) or step == 1:
        return tel, metrics, metadata
    kept = {"kept": "trace", "every_n_rows": step, "rows_flown": rows}
    return (decimated(tel, step), {**metrics, "telemetry": kept},
            {**(metadata or {}), "telemetry": kept})


def _trim_summary(loop: ClosedLoop | None) -> dict[str, float] | None:
    if loop is None:
        return None
    trim = loop.trim
    return {
        "alpha_deg": math.degrees(trim.alpha_rad),
        "stab_deg": math.degrees(trim.stab_rad),
        "throttle_norm": trim.throttle_norm,
    }


def _fly(loop: ClosedLoop, progress: bool, name: str) -> None:
    if not progress:
        loop.run()
        return
    # start-up time: rich only for a progress bar on a terminal
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn  # noqa: PLC0415

    duration_s = loop.timing.duration_s
    print(f"flying {name} for {duration_s:g} s", flush=True)
    if not sys.stdout.isatty():  # a log, not a terminal: a plain line every tenth of the card
        tenth = max(loop.frame_count // 10, 1)
        while not loop.done:
            for _ in range(tenth):
                loop.step_frame()
            print(f"  {loop.time_s:.1f} s of {duration_s:g} s flown", flush=True)
        return

    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[t]:6.1f} s"),
               TimeRemainingColumn())  # fmt: skip
    with Progress(*columns, transient=True) as bar:
        task = bar.add_task(name, total=loop.frame_count, t=0.0)
        chunk = max(loop.frame_count // 100, 1)
        while not loop.done:
            for _ in range(chunk):
                loop.step_frame()
            bar.update(task, completed=loop.frame, t=loop.time_s)


def run_card_file(
    card_path: str,
    out_dir: str | None,
    seed: int | None = None,
    overrides: dict[str, str] | None = None,
    plots: bool = True,
    full_telemetry: Callable[[Mapping[str, Any]], bool] | None = None,
) -> dict[str, Any]:
    """Load, override and fly a card; the picklable entry point of process and Dask workers.

    Never raises for a problem inside the run: a bad card or a crash comes back as metrics
    with verdict ``ABORTED`` and the reason; a host error (a full or read-only disk, no
    memory: :func:`harness.errors.is_host_error`) as metrics with verdict ``ERROR`` and the
    reason in ``error``, written nowhere.

    Parameters
    ----------
    card_path : str
        The card file.
    out_dir : str or None
        Output folder; nothing is written when None or empty.
    seed : int, optional
        Run seed; the card's seed when omitted.
    overrides : dict of str to str, optional
        Dotted-path overrides, as for ``--set`` (see :func:`harness.core.cards.apply_overrides`).
    plots : bool
        Write the PNG plots.
    full_telemetry : callable, optional
        Whether the run keeps its full telemetry (see :func:`run_card`); None: always.

    Returns
    -------
    dict
        The run's metrics (what ``metrics.json`` holds).
    """
    try:
        card = load_card(card_path)
        if overrides:
            card = apply_overrides(card, overrides, source=str(card_path))
        result = run_card(card, seed=seed, out_dir=Path(out_dir) if out_dir else None,
                          plots=plots, card_dir=Path(card_path).parent,
                          full_telemetry=full_telemetry)
        return result.metrics
    except OutputFolderError as exc:  # the worker cannot deliver (a file in the way): the
        reason = f"crash: {exc}"      # folder's, not the input's (a full disk is HostError)
    except UserError as exc:
        reason = f"bad input: {exc}"
    except Exception as exc:
        if is_host_error(exc):
            return _error_metrics(card_path, seed, f"{HOST_ERROR_PREFIX}{host_error_text(exc)}")
        reason = f"crash: {type(exc).__name__}: {exc}"
    metrics = run_metrics(
        Path(card_path).stem, None, seed, reason, [], dict(NO_SUMMARY), 0.0, 0.0, {}
    )
    if out_dir:
        try:
            write_json(prepare_out_dir(Path(out_dir)) / METRICS_FILE, metrics)
        except (UserError, OSError):
            pass  # the folder itself is the problem: the metrics still go back to the caller
    return metrics


def _error_metrics(card_path: str, seed: int | None, error: str) -> dict[str, Any]:
    """Metrics of a run the machine stopped before it had any (verdict ``ERROR``)."""
    return run_metrics(Path(card_path).stem, None, seed, None, [], dict(NO_SUMMARY), 0.0, 0.0,
                    {}, error)


# --- command line ----------------------------------------------------------------------
def configure(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``harness run`` on the subcommand's ``parser``."""
    parser.add_argument("card", help="card file, or the name of a shipped card")
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
        help="override a card field by dotted path, e.g. controller.mode=di (repeatable)",
    )  # fmt: skip
    parser.add_argument("--seed", type=options.seed, default=None,
                        help="run seed, 0..2^32-1 (default: the card's)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")


def _compile_shipped_law(card: Card, *, quiet: bool) -> None:
    """A shipped law whose compiled code this version has not compiled yet: compile the
    shipped laws before the flight (:func:`harness.flight.compiled.compile_law`, once per
    version and cache), saying so unless ``quiet``, so that the flight's progress and its
    wall time are the flight's."""
    # nothing when compiled, or when the cache cannot be written (each process compiles in
    # memory then)
    if card.controller.law in SHIPPED_LAWS:
        compile_law_saying("the flight", None if quiet else sys.stdout)


def main(args: argparse.Namespace) -> int:
    """Run ``harness run`` with the parsed ``args``: exit 0 PASS, 1 FAIL, ABORTED or a crash
    in judging (ERROR, the flight kept), 2 bad input, 4 UNCHECKED, 5 a host error (ERROR),
    130 interrupted (ERROR)."""
    # the plots' figures are made on the second processor while the card is read and flown
    # (a card refused ends the plotter, which has written nothing)
    with RunPlotter.start() if not args.no_plots else nullcontext() as plotter:
        path, card = load_named_card(args.card, args.overrides)  # CardError: one line, exit 2
        check_out_dir(args.out, "--out")
        _compile_shipped_law(card, quiet=args.quiet)
        with FolderLock(args.out, "harness run"):
            result = run_card(
                card, seed=args.seed, out_dir=args.out, progress=not args.quiet,
                plots=not args.no_plots, card_dir=Path(path).parent, plotter=plotter,
            )
    if not args.quiet:
        _print_summary(result)
    if result.metrics.get("error") == INTERRUPTED:
        return EXIT_INTERRUPTED
    error = str(result.metrics.get("error") or "")
    if result.verdict == ERROR_VERDICT and not error.startswith(HOST_ERROR_PREFIX):
        # judging or reporting raised (a defect, not the machine's): one line, whatever
        # --quiet says, and the exit code of a run that did not pass
        print(one_line(f"harness run: error: {result.card}: {error} "
                       f"(the flight is kept; traceback in {Path(args.out) / ERROR_FILE})"),
              file=sys.stderr)
        return EXIT_FAILED
    return exit_code_for_verdict(result.verdict)


def _number(value: float | None) -> str:
    return "nan" if value is None else f"{value:.3g}"


def criterion_line(c: Mapping[str, Any]) -> str:
    """One line of a criterion's result, as ``harness run`` prints it.

    ``ok``/``FAIL`` for a gating criterion, ``(ok)``/``(FAIL)`` for a reported one, ``--``
    for one without a limit; a tracking criterion shows both measures, a qualified limit
    its note.

    Parameters
    ----------
    c : mapping
        A criterion of ``metrics.json``.

    Returns
    -------
    str
    """
    unit = f" {c['unit']}" if c["unit"] else ""
    if c["limit"] is None:  # reported with no limit (or no level): the note says why
        mark, limit = "--  ", c.get("note") or "no limit"
    else:
        mark = ("ok  " if c["passed"] else "FAIL") if c["gate"] else \
            ("(ok)" if c["passed"] else "(FAIL)")
        limit = f"limit {c['limit']:.3g}"
    text = f"{mark} {c['name']}: {_number(c['value'])}{unit} ({limit}"
    if c.get("kind") in ("max_abs_error", "rms_error"):
        text += (f"; flight-test {_number(c.get('flight_test_value'))}, "
                 f"paper {_number(c.get('paper_value'))} deg/s; gate on {c['measure']}")
    window = c.get("window_s")
    if c.get("origin", "card") == "card" and window:
        text += f"; window {window[0]:g}-{window[1]:g} s"
    if c.get("note") and c["limit"] is not None:
        text += f"; {c['note']}"
    return text + ")" + _detail(c)


def _detail(criterion: Mapping[str, Any]) -> str:
    """What a margin criterion's console line adds: the frozen instant of its value, or the
    delay margin's resolution."""
    if criterion.get("resolution") is not None:
        found = ("no failure up to the largest delay tried; " if criterion["value"] is None
                 else "")
        return f" ({found}bisection over flights, resolution {criterion['resolution']:.3g} s)"
    if criterion.get("at_s") is not None:
        return f" (frozen margins, smallest at {criterion['at_s']:g} s)"
    if criterion.get("kind") in MARGIN_KINDS:
        return " (frozen margins: none at one of the instants)"
    return ""


def _print_summary(result: RunResult) -> None:
    m = result.metrics
    print(f"{result.card} [{result.controller}]: {result.verdict}", end="")
    reason = result.abort_reason or m.get("error")
    print(f" ({reason})" if reason else "")
    for c in m["criteria"]:
        print("  " + criterion_line(c))
    if any("transient" in (c.get("kind") or "") for c in m["criteria"]):
        print("  transient limits: Level 1 values as commonly quoted (MIL-F-9490D, MIL-STD-1797A "
              "4.1.11.4), unverified against the text; see docs/cards.md")
    excursions = (m.get("envelope") or {}).get("excursions") or []
    if excursions:
        print(f"  left the model's envelope for {m['envelope']['time_outside_s']:.2f} s:")
        for e in excursions:
            w = e["worst"]
            print(f"    {e['start_s']:.2f} to {e['end_s']:.2f} s: {', '.join(e['bounds'])} "
                  f"(worst {w['signal']} {w['value']:.4g} at {w['time_s']:.2f} s)")
    rtf = m["realtime_factor"]
    print(
        f"  {m['duration_s']:.1f} s flown in {m['wall_time_s']:.2f} s"
        + (f" ({rtf:.0f}x real time)" if rtf else "")
    )
    if result.verdict == "UNCHECKED":
        print("  the card has no criteria: nothing was checked")
    if result.out_dir is not None:
        print(f"  results in {result.out_dir}")
