"""``harness regress``: run a regression suite in parallel and write its report.

::

    harness regress SUITE --out DIR [--workers N | --scheduler tcp://HOST:PORT]
                    [--baseline FILE [--update-baseline]] [--tolerance PATTERN=abs:X,rel:Y ...]
                    [--law SPEC ...] [--run-plots] [--svg]
    harness regress --suite paper --out DIR

SUITE is a folder of cards (each flown once, expected to pass) or a suite file (see
:mod:`harness.batch.suite` for its format: runs with overrides and controllers, expected verdicts,
claims to check); ``--suite NAME`` names a suite shipped in ``harness/suites/NAME.yaml``.
``--law SPEC`` (repeatable) adds a law as an extra controller of every entry: each entry also
flies its card with ``controller.law: SPEC`` (run id ``ENTRY/LABEL``, in the entry's group,
expected as the entry's default; see :func:`harness.batch.suite.extra_law_runs`; with variants one
per variant, ``ENTRY/LABEL/VARIANT``; a seeded entry gets a seeded group per variant, with no
expected pass rate); a law file
``file.py:function`` is found relative to the current folder. Every card, override and law is
validated (the laws built) before anything runs. The runs execute on a local
process pool (``--workers``, default one per CPU) or a Dask cluster (``--scheduler``), with a
progress bar and an ETA. A run that crashes or aborts is reported as such and the others go on.

Writes into DIR:

- ``runs/<run id>/``: each run's telemetry and metrics (as ``harness run``; its PNG plots
  only with ``--run-plots``, and never for a seeded group's runs: the report's figures show
  every run). With ``--keep-telemetry failed`` (the default) a seeded run that passes cleanly
  (see :class:`harness.batch.outcomes.FullTelemetry`) keeps a decimated trace
  (:data:`harness.core.record.TRACE_ROWS` rows, said so under ``telemetry`` in its metrics)
  instead of every frame; ``--keep-telemetry all`` keeps every frame of every run;
- ``summary.json``: one entry per run with its status and metrics, the claims, the seeded
  groups' pass rates (``robustness``, see :mod:`harness.batch.robustness`), the baseline
  comparison (format ``nf15b-harness-summary`` version 1);
- ``junit.xml``: one test case per single run; a run that did not end as expected is a
  ``<failure>``, a run that crashed an ``<error>``, a baseline regression a ``<failure
  type="regression">``; one per seeded group (test suite ``NAME.robustness``): a pass rate
  below its expected minimum is a ``<failure>``, a crashed run of the group an ``<error>``,
  a group without an expectation ``<skipped>``; and one per claim: a claim expected to hold
  that does not is a ``<failure>``, a documented non-reproduction (expected not to hold)
  ``<skipped>`` with its note, a claim that cannot be evaluated an ``<error>``;
- ``report.html``: self-contained report (tables, findings, baseline deltas, figures); with
  ``--svg`` every figure also as SVG in ``figures/``. Its figures are drawn on the workers,
  each group's as soon as its runs have flown, between the other runs (:class:`FlownRuns`).

Expectations are met within tolerance: a run expected to PASS that FAILs only on criteria whose
values are within their tolerance of the limit (``criteria.<name>.value``, default 0.05 or 5 %)
is *marginal* and as expected, and so is a run expected to FAIL that passes with such a
criterion; ``summary.json`` lists each run's marginal criteria. A rounding-level change (another
CPU's SIMD paths, another BLAS core) is thereby not a failure, and a real loss still is.

The runs of a seeded group are judged together, by the group's pass rate against its
``expect_pass_rate``; one failing seed is not a failure on its own (a crash still is). Seeded
runs write telemetry and metrics but no plots (the report gives the worst seed's ``harness
run`` command, which draws them), and baselines hold the single runs only: a group's gate is
its rate.

Exit codes: 0 every run, group and claim ended as expected and nothing regressed; 1 a run
failed, aborted or crashed, a seeded group's pass rate fell below its minimum, or a claim
ended, against its expectation; 3 a metric regressed against the
baseline (every run as expected otherwise); 2 bad input (suite, card, override, baseline or
tolerance), or DIR being written by another process, nothing run; 5 a host error: a run is
``ERROR`` (its worker died, a full disk, no memory), which counts in no verdict, pass rate or
baseline (``--update-baseline`` writes none then); 130 interrupted (Ctrl-C). DIR is locked
while the suite writes into it (:class:`harness.core.outdir.FolderLock`).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import contextlib
import copy
import datetime as dt
import os
import shutil
import sys
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from harness.batch.baseline import (
    DEFAULT_TOLERANCES,
    BaselineError,
    Comparison,
    Tolerance,
    compare,
    load_baseline,
    make_baseline,
    marginal_criteria,
    parse_tolerance,
    tolerance_table,
    write_baseline,
)
from harness.batch.executors import (
    Pool,
    RunOutcome,
    RunSpec,
    add_executor_arguments,
    check_executor_arguments,
    exit_without_collecting,
    map_unordered,
    run_specs,
    workers_for,
)
from harness.batch.outcomes import FullTelemetry
from harness.batch.robustness import MEASURE_TEXT, evaluate_groups, group_message
from harness.batch.suite import Suite, SuiteRun, evaluate_claims, resolve_suite
from harness.core.cards import apply_overrides, load_card
from harness.core.environment import environment
from harness.core.laws import ConfigError, build_law, law_spec_from
from harness.core.outdir import FolderLock, atomic_write, check_out_dir, run_dir_name
from harness.core.record import METRICS_FILE, write_json
from harness.errors import (
    EXIT_FAILED,
    EXIT_HOST_ERROR,
    EXIT_INTERRUPTED,
    EXIT_MEANINGS,
    EXIT_OK,
    EXIT_REGRESSION,
    STATUSES,
    UserError,
)
from harness.report.groups import group_figures
from harness.report.sections import envelope_note
from harness.report.suite import SVG_FOLDER, FigureJob, MapGroups, write_suite_report

SUMMARY_FORMAT = "nf15b-harness-summary"


def configure(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``harness regress`` on the subcommand's ``parser``."""
    parser.add_argument("suite_path", nargs="?", metavar="SUITE",
                        help="folder of cards, or a suite YAML file")
    parser.add_argument("--suite", dest="suite_name", metavar="NAME",
                        help="a shipped suite (harness/suites/NAME.yaml), e.g. paper")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR",
                        help="output folder (summary.json, junit.xml, report.html, runs/)")
    add_executor_arguments(parser)
    parser.add_argument("--baseline", type=Path, metavar="FILE",
                        help="compare each run's metrics with this baseline file")
    parser.add_argument("--update-baseline", action="store_true",
                        help="write the baseline FILE from this run of the suite")
    parser.add_argument("--tolerance", action="append", default=[], metavar="PATTERN=SPEC",
                        help="tolerance of metrics matching a glob, e.g. "
                             "'max_error_dps.*=abs:0.1,rel:0.05' (repeatable; last match wins)")
    parser.add_argument("--law", action="append", default=[], metavar="SPEC",
                        help="also fly every entry with this law: a shipped law (indi), "
                             "module:function or file.py:function (relative to the current "
                             "folder); repeatable")
    parser.add_argument("--run-plots", action="store_true",
                        help="also write each run's PNG plots into its folder (the report's "
                             "figures show every run already)")
    parser.add_argument("--svg", action="store_true",
                        help="also write every report figure as SVG into DIR/figures")
    parser.add_argument("--keep-telemetry", choices=KEEP_TELEMETRY, default="failed",
                        help="failed (default): full telemetry for every single run and every "
                             "seeded run that fails or is marginal, a decimated trace for the "
                             "other seeded runs; all: full telemetry for every run")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


@dataclass(frozen=True)
class SuiteResult:
    """What a suite run produced: its summary (as written to ``summary.json``), exit code."""

    summary: dict[str, Any]
    exit_code: int
    out_dir: Path


def validate_cards(suite: Suite) -> None:
    """Load every card of the suite with its overrides and build its law, before anything
    runs.

    Parameters
    ----------
    suite : Suite
        The suite; each card file is loaded once, then each run's overrides are applied,
        once per card and overrides (a seeded group's runs differ in their seed only, which
        no card or law check reads: 148 runs of the paper suite are 34 checks).

    Raises
    ------
    UserError
        The first card or override that does not validate (file, field, reason), or the
        first law that cannot be built (run id, reason).
    """

    cards: dict[Path, Any] = {}
    checked: set[tuple[Path, str]] = set()
    for run in suite.runs:
        key = (run.card_path, repr(run.overrides))  # override values may be lists
        if key in checked:
            continue
        checked.add(key)
        if run.card_path not in cards:
            cards[run.card_path] = load_card(run.card_path)
        card = cards[run.card_path]
        if run.overrides:
            card = apply_overrides(card, dict(run.overrides), source=str(run.card_path))
        try:
            build_law(card, run.card_path.parent)
        except ConfigError as exc:
            raise UserError(f"{run.run_id}: {exc}") from None


def remove_stale_runs(out_dir: Path, specs: Sequence[RunSpec]) -> list[Path]:
    """Remove run folders of an earlier suite from ``out_dir/runs``, so the folder holds this
    suite's files only.

    Only folders a run wrote (they hold ``metrics.json``) and this suite does not write are
    removed; anything else under ``runs/`` is left alone.

    Parameters
    ----------
    out_dir : Path
        The suite's output folder.
    specs : sequence of RunSpec
        This suite's runs.

    Returns
    -------
    list of Path
        The folders removed.
    """
    runs_dir = out_dir / "runs"
    if not runs_dir.is_dir():
        return []
    keep = {Path(s.out_dir).resolve() for s in specs if s.out_dir}
    stale = [d for d in sorted(runs_dir.iterdir()) if d.is_dir() and not d.is_symlink()
             and (d / METRICS_FILE).is_file() and d.resolve() not in keep]
    for folder in stale:
        shutil.rmtree(folder, ignore_errors=True)
    return stale


#: ``--keep-telemetry``: ``failed`` (full telemetry for every single run and every seeded run
#: that fails or is marginal, a decimated trace for the other seeded runs) or ``all``.
KEEP_TELEMETRY: tuple[str, ...] = ("failed", "all")


def telemetry_policies(suite: Suite, tolerances: Sequence[tuple[str, Tolerance]],
                       keep: str) -> dict[str, FullTelemetry]:
    """Per seeded group id, which of its runs keep their full telemetry (see
    :class:`harness.batch.outcomes.FullTelemetry`); empty with ``keep="all"``.

    Parameters
    ----------
    suite : Suite
        The suite.
    tolerances : sequence of (pattern, Tolerance)
        The suite run's tolerances (marginal criteria keep their run's telemetry).
    keep : {"failed", "all"}
        The ``--keep-telemetry`` choice.

    Returns
    -------
    dict of str to FullTelemetry
    """
    if keep == "all":
        return {}
    return {g.group_id: FullTelemetry(tuple(m for m, _ in g.expect_pass_rate),
                                      tuple(tolerances)) for g in suite.groups}


def _spec(run: SuiteRun, out_dir: Path, plots: bool,
          policies: Mapping[str, FullTelemetry] | None = None) -> RunSpec:
    return RunSpec(
        run_id=run.run_id,
        card_path=str(run.card_path),
        out_dir=str((out_dir / "runs" / run_dir_name(run.run_id)).resolve()),
        seed=run.seed,
        overrides=tuple((k, v) for k, v in run.overrides),
        plots=plots and run.seeded_group is None,
        full_telemetry=(policies or {}).get(run.seeded_group or ""),
    )


class FlownRuns:
    """A suite's runs as they end: their records, and the report's figure groups drawn
    while the other runs fly.

    Given each run's outcome as it ends (:meth:`add`, ``on_outcome`` of
    :func:`harness.batch.executors.run_specs`), it makes the run's record and, once the last
    run of a figure group (:func:`harness.report.suite.figure_jobs`) has ended, sends the
    group's figures to the pool, where they are drawn between runs: the report then only
    collects them (:meth:`map_groups`) and does not wait for the last run to start drawing
    (the same work; a processor left idle between the runs and the figures, or at the end of
    the figures, is what it saves, docs/speed.md). A group whose task fails is drawn again
    here, so its error is the one drawing it in this process gives; a group not drawn yet
    is drawn on the pool then. A worker that dies drawing (a crash in native code) breaks
    the pool as a run's death does: the runs in flight are flown again one at a time to
    find the one that killed it (:func:`harness.batch.executors.map_unordered`), so a run
    alone in flight then is reported as the one that died (``ERROR``, a host error, never a
    verdict).

    Parameters
    ----------
    pool : Pool
        The open pool the runs fly on.
    suite : Suite
        The suite.
    out_dir : Path
        The suite's output folder.
    svg_dir : Path or None
        Folder of the report's SVG figures (``--svg``), or None.
    tolerances : sequence of (pattern, Tolerance)
        The suite run's tolerances (each record's marginal criteria).
    """

    def __init__(self, pool: Pool, suite: Suite, out_dir: Path, svg_dir: Path | None,
                 tolerances: Sequence[tuple[str, Tolerance]]) -> None:
        self._pool, self._out_dir, self._svg_dir = pool, out_dir, svg_dir
        self._tolerances = tolerances
        self._runs = {run.run_id: (i, run) for i, run in enumerate(suite.runs)}
        self._records: list[dict[str, Any] | None] = [None] * len(suite.runs)
        self._members: dict[str, list[int]] = {}
        for i, run in enumerate(suite.runs):
            if run.seeded_group is None:
                self._members.setdefault(run.group or run.run_id, []).append(i)
        self._drawing: dict[tuple[str, tuple[str, ...]], cf.Future] = {}

    def add(self, outcome: RunOutcome) -> None:
        """Record a run that ended; send its figure group to the pool when it is complete.

        Parameters
        ----------
        outcome : RunOutcome
            How the run ended.
        """
        index, run = self._runs[outcome.spec.run_id]
        self._records[index] = _record(run, outcome, self._out_dir, self._tolerances)
        if run.seeded_group is not None:
            return
        name = run.group or run.run_id
        members = [self._records[i] for i in self._members[name]]
        if all(r is not None for r in members):
            # a copy: the pool may pickle the job after the records gain their baseline
            job: FigureJob = (name, copy.deepcopy(members), self._out_dir, self._svg_dir)
            self._drawing[_job_key(job)] = self._pool.submit(group_figures, job)

    def records(self) -> list[dict[str, Any]]:
        """Every run's record, in the suite's order (once every run has ended).

        Returns
        -------
        list of dict
        """
        return [r for r in self._records if r is not None]

    def map_groups(self, fn: Callable[[FigureJob], list[str]],
                   jobs: Sequence[FigureJob]) -> list[list[str]]:
        """The figures of every job, in order (a :data:`harness.report.suite.MapGroups`).

        Parameters
        ----------
        fn : callable
            :func:`harness.report.groups.group_figures`.
        jobs : sequence of FigureJob
            The report's figure groups.

        Returns
        -------
        list of list of str
            Each job's HTML fragments.
        """
        later = [job for job in jobs if _job_key(job) not in self._drawing]
        drawn = dict(zip(map(_job_key, later), _draw_on(self._pool)(fn, later), strict=True))
        for job in jobs:
            key = _job_key(job)
            if key not in drawn:
                future = self._drawing[key]
                drawn[key] = future.result() if future.exception() is None else fn(job)
        return [drawn[_job_key(job)] for job in jobs]


def _job_key(job: FigureJob) -> tuple[str, tuple[str, ...]]:
    """A figure job's group name and run ids."""
    return job[0], tuple(r["id"] for r in job[1])


def _draw_on(pool: Pool) -> MapGroups:
    """Draw a report's groups on the pool's workers (a group whose task fails is drawn
    again here, so its error is the one drawing it in this process gives)."""

    def draw(fn: Callable[[FigureJob], list[str]], jobs: Sequence[FigureJob]) -> list[list[str]]:
        results: dict[int, list[str]] = {}
        for done in map_unordered(pool, fn, jobs):
            results[done.index] = done.value if done.error is None else fn(jobs[done.index])
        return [results[i] for i in range(len(jobs))]

    return draw


def _is_crash(outcome: RunOutcome) -> bool:
    reason = outcome.reason or ""
    return outcome.status == "ERROR" or reason.startswith("crash")


def _within_tolerance(expect: str, status: str, metrics: Mapping[str, Any] | None,
                      marginal: Sequence[str]) -> bool:
    """Whether a PASS/FAIL mismatch is only marginal criteria crossing their limits."""
    if (expect, status) == ("PASS", "FAIL"):
        failed = (metrics or {}).get("failed") or []
        return bool(failed) and set(failed) <= set(marginal)
    if (expect, status) == ("FAIL", "PASS"):
        return bool(marginal)
    return False


def _record(run: SuiteRun, outcome: RunOutcome, out_dir: Path,
            tolerances: Sequence[tuple[str, Tolerance]]) -> dict[str, Any]:
    metrics = outcome.metrics
    status = outcome.status
    marginal = marginal_criteria(metrics, tolerances)
    exact = run.expect in ("ANY", status)
    as_expected = status != "ERROR" and not (_is_crash(outcome) and run.expect != "ABORTED") and (
        exact or _within_tolerance(run.expect, status, metrics, marginal))
    return {
        "id": run.run_id,
        "card": str(run.card_path),
        "card_name": (metrics or {}).get("card") or run.card_path.stem,
        "controller": (metrics or {}).get("controller") or run.controller,
        "seed": run.seed,
        "overrides": dict(run.overrides),
        "group": run.group,
        "variant": run.variant,
        "seeded_group": run.seeded_group,
        "expect": run.expect,
        "status": status,
        "as_expected": as_expected,
        "marginal": marginal,
        "crashed": _is_crash(outcome),
        "reason": outcome.reason,
        "error": outcome.error,
        "out_dir": os.path.relpath(outcome.spec.out_dir, out_dir.resolve()),
        "wall_time_s": outcome.wall_time_s,
        "metrics": metrics,
    }


def _baseline_section(comparison: Comparison | None, created_utc: str) -> dict[str, Any] | None:
    if comparison is None:
        return None
    return {
        "path": comparison.baseline_path,
        "created_utc": created_utc,
        "tolerances": tolerance_table(comparison.tolerances),
        "regressions": [asdict(d) for d in comparison.regressions],
        "regressed_runs": sorted(comparison.regressed_runs()),
        "new_runs": list(comparison.new_runs),
        "missing_runs": list(comparison.missing_runs),
        "deltas": [asdict(d) for d in comparison.deltas],
    }


def exit_code_for(records: Sequence[Mapping[str, Any]], comparison: Comparison | None,
                  claims: Sequence[Mapping[str, Any]] = (),
                  groups: Sequence[Mapping[str, Any]] = ()) -> int:
    """0, 1, 3 or 5 as documented in the module notes (a host error outranks failure, which
    outranks regression: a suite with an ``ERROR`` run has no verdict).

    Parameters
    ----------
    records : sequence of mapping
        The run records, each with an ``as_expected`` flag.
    comparison : Comparison or None
        The baseline comparison, None when no baseline was compared.
    claims : sequence of mapping
        The evaluated claims, each with an ``as_expected`` flag.
    groups : sequence of mapping
        The evaluated seeded groups (:func:`harness.batch.robustness.evaluate_groups`), each with
        an ``as_expected`` flag.

    Returns
    -------
    int
        ``EXIT_HOST_ERROR`` when a run is ``ERROR``, else ``EXIT_FAILED`` when a run, a group
        or a claim did not end as expected, else ``EXIT_REGRESSION`` when a metric
        regressed, else ``EXIT_OK``.
    """
    if any(r.get("status") == "ERROR" for r in records):
        return EXIT_HOST_ERROR
    if any(not x["as_expected"] for x in (*records, *claims, *groups)):
        return EXIT_FAILED
    if comparison is not None and comparison.regressions:
        return EXIT_REGRESSION
    return EXIT_OK


def run_suite(
    suite: Suite,
    out_dir: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    baseline_path: Path | None = None,
    update_baseline: bool = False,
    extra_tolerances: Sequence[tuple[str, Tolerance]] = (),
    progress: bool = True,
    run_plots: bool = False,
    svg: bool = False,
    keep_telemetry: str = "failed",
    lock: bool = True,
) -> SuiteResult:
    """Run a suite and write ``summary.json``, ``junit.xml`` and ``report.html``.

    Parameters
    ----------
    suite : Suite
        The resolved suite (see :func:`harness.batch.suite.resolve_suite`).
    out_dir : Path
        Output folder (created).
    workers, scheduler
        Where the runs execute (see :class:`harness.batch.executors.Pool`).
    baseline_path : Path, optional
        Baseline to compare with (and to write with ``update_baseline``).
    update_baseline : bool
        Write the baseline from this suite run (runs without metrics are left out).
    extra_tolerances : sequence of (pattern, Tolerance)
        Applied after the defaults and the suite file's (last match wins).
    progress : bool
        Show a progress bar.
    run_plots : bool
        Also write each run's PNG plots into its folder. Off by default: the report's group
        figures show every run, each of its groups overlaid, and drawing the same figures
        again per run cost more than flying the run.
    svg : bool
        Also write every report figure as SVG (see
        :func:`harness.report.suite.write_suite_report`).
    keep_telemetry : {"failed", "all"}
        ``failed``: full telemetry for every single run and every seeded run that fails or
        is marginal, metrics and a decimated trace for the other seeded runs; ``all``:
        full telemetry for every run.
    lock : bool
        Hold ``out_dir``'s one-writer lock while writing (:class:`harness.core.outdir.FolderLock`);
        False when the caller holds it already (``harness adaptation``).

    Returns
    -------
    SuiteResult

    Raises
    ------
    UserError
        Bad cards, overrides or baseline; raised before anything runs.
    """
    if update_baseline and baseline_path is None:
        raise UserError("--update-baseline needs --baseline FILE (where to write it)")
    validate_cards(suite)
    baseline = None
    if baseline_path is not None and (not update_baseline or baseline_path.exists()):
        try:
            baseline = load_baseline(baseline_path)
        except BaselineError as exc:
            raise UserError(str(exc)) from None
    tolerances = (*DEFAULT_TOLERANCES, *suite.tolerances, *extra_tolerances)
    check_out_dir(out_dir)
    with FolderLock(out_dir, "harness regress") if lock else contextlib.nullcontext():
        return _run_locked(suite, out_dir, baseline, baseline_path, tolerances, workers=workers,
                           scheduler=scheduler, update_baseline=update_baseline,
                           progress=progress, run_plots=run_plots, svg=svg,
                           keep_telemetry=keep_telemetry)


def _run_locked(suite: Suite, out_dir: Path, baseline: Mapping[str, Any] | None,
                baseline_path: Path | None, tolerances: Sequence[tuple[str, Tolerance]], *,
                workers: int | None, scheduler: str | None, update_baseline: bool,
                progress: bool, run_plots: bool, svg: bool, keep_telemetry: str
                ) -> SuiteResult:
    """:func:`run_suite` once its arguments are checked and ``out_dir`` is locked."""
    policies = telemetry_policies(suite, tolerances, keep_telemetry)
    specs = [_spec(run, out_dir, run_plots, policies) for run in suite.runs]
    start = time.perf_counter()
    try:
        pool = Pool(workers=workers_for(workers, len(specs)), scheduler=scheduler).open()
    except (ConnectionError, ValueError) as exc:
        raise UserError(str(exc)) from None
    with pool:
        remove_stale_runs(out_dir, specs)
        executor_text = pool.description
        svg_dir = out_dir / SVG_FOLDER if svg else None
        flown = FlownRuns(pool, suite, out_dir, svg_dir, tolerances)
        run_specs(specs, pool, on_outcome=flown.add, label=f"suite {suite.name}",
                  progress=progress)
        wall_time_s = time.perf_counter() - start
        return _write_results(suite, out_dir, flown, baseline, baseline_path, tolerances,
                              wall_time_s=wall_time_s, executor_text=executor_text,
                              update_baseline=update_baseline, svg=svg)


def _write_results(suite: Suite, out_dir: Path, flown: FlownRuns,
                   baseline: Mapping[str, Any] | None, baseline_path: Path | None,
                   tolerances: Sequence[tuple[str, Tolerance]], *, wall_time_s: float,
                   executor_text: str, update_baseline: bool, svg: bool) -> SuiteResult:
    """Judge a flown suite (claims, groups, baseline) and write its summary, junit and report
    (its figures collected from ``flown``, on the pool still open)."""
    records = flown.records()
    by_id = {r["id"]: r for r in records}
    claims = evaluate_claims(suite.claims, by_id)
    groups = evaluate_groups(suite.groups, by_id, tolerances)
    results = {r["id"]: (r["status"], r["metrics"]) for r in records if not r["seeded_group"]}
    comparison = None
    if baseline is not None:
        comparison = compare(baseline, results, tolerances, baseline_path=str(baseline_path))
        # With --update-baseline the new baseline accepts the changes: shown, not gated.
        regressed = set() if update_baseline else comparison.regressed_runs()
        for record in (r for r in records if not r["seeded_group"]):
            record["regressions"] = [asdict(d) for d in comparison.for_run(record["id"])
                                     if d.status in ("regressed", "missing")]
            record["regressed"] = record["id"] in regressed
    code = exit_code_for(records, None if update_baseline else comparison, claims, groups)
    summary: dict[str, Any] = {
        "format": SUMMARY_FORMAT,
        "version": 1,
        "suite": {"name": suite.name, "source": suite.source, "description": suite.description,
                  "findings": suite.findings,
                  "related": [{"suite": name, "text": text} for name, text in suite.related]},
        "created_utc": dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "executor": executor_text,
        "environment": environment(),
        "wall_time_s": wall_time_s,
        "counts": _counts(records, groups),
        "exit_code": code,
        "exit_meaning": EXIT_MEANINGS[code],
        "runs": records,
        "claims": claims,
        "robustness": groups,
        "baseline": _baseline_section(comparison, baseline["created_utc"] if baseline else ""),
    }
    host_errors = sum(r["status"] == "ERROR" for r in records)
    if update_baseline and baseline_path is not None:
        if not host_errors:
            write_baseline(baseline_path, make_baseline(results, suite=suite.name))
        if summary["baseline"] is None:
            summary["baseline"] = {
                "path": str(baseline_path), "created_utc": "", "deltas": [], "regressions": [],
                "regressed_runs": [], "new_runs": [], "missing_runs": [],
                "tolerances": tolerance_table(tolerances),
            }
        written = sum(1 for _, metrics in results.values() if metrics is not None)
        summary["baseline"]["updated"] = (
            f"{written} run(s) written to {baseline_path}" if not host_errors else
            f"not written: {host_errors} run(s) ERROR (a host error); run the suite again")
    write_json(out_dir / "summary.json", summary)
    atomic_write(out_dir / "junit.xml", junit_xml(summary))
    write_suite_report(summary, out_dir, svg=svg, map_groups=flown.map_groups)
    return SuiteResult(summary=summary, exit_code=code, out_dir=out_dir)


def _counts(records: Sequence[Mapping[str, Any]], groups: Sequence[Mapping[str, Any]] = ()
            ) -> dict[str, int]:
    counts = {k: 0 for k in STATUSES}
    for r in records:
        counts[r["status"]] += 1
    counts["unexpected"] = sum(not r["as_expected"] for r in records)
    counts["regressed"] = sum(bool(r.get("regressed")) for r in records)
    counts["seeded_runs"] = sum(bool(r.get("seeded_group")) for r in records)
    counts["groups"] = len(groups)
    counts["groups_unexpected"] = sum(not g["as_expected"] for g in groups)
    return counts


def _failed_criteria(metrics: Mapping[str, Any] | None) -> str:
    lines = []
    for c in (metrics or {}).get("criteria") or []:
        mark = "pass" if c.get("passed") else "FAIL"
        if c.get("limit") is None:
            mark = "info"
        elif not c.get("gate", True):
            mark += " (not gating)"
        line = f"{mark} {c.get('name')}: {c.get('value')} (limit {c.get('limit')} " \
               f"{c.get('unit', '')})"
        if c.get("kind") in ("max_abs_error", "rms_error"):
            line += (f" [flight-test {c.get('flight_test_value')}, paper "
                     f"{c.get('paper_value')}; gating measure {c.get('measure')}]")
        lines.append(line)
    return "\n".join(lines)


def junit_xml(summary: Mapping[str, Any]) -> str:
    """JUnit XML of a suite summary: one ``<testcase>`` per single run, seeded group, claim.

    A run that did not end as expected is a ``<failure>`` (type ``FAIL`` or ``ABORTED``, or
    the unexpected verdict), a crash (no metrics, or an abort reason starting ``crash``) an
    ``<error>``, a baseline regression a ``<failure type="regression">`` listing the metrics.
    The runs of a seeded group have no test case of their own: the group's (test suite
    ``NAME.robustness``) is a ``<failure>`` when a pass rate is below its minimum, an
    ``<error>`` when a run crashed or a rate cannot be evaluated, ``<skipped>`` when no
    minimum is stated.

    Parameters
    ----------
    summary : mapping
        The suite summary (``summary.json``): ``suite``, ``runs`` and timing fields.

    Returns
    -------
    str
        The XML document.
    """
    name = summary["suite"]["name"]
    runs = [r for r in summary["runs"] if not r.get("seeded_group")]
    root = ET.Element("testsuites", name=f"harness regress {name}")
    suite_el = ET.SubElement(root, "testsuite", name=name,
                             timestamp=summary.get("created_utc", ""),
                             time=f"{summary.get('wall_time_s', 0.0):.3f}")
    props = ET.SubElement(suite_el, "properties")
    ET.SubElement(props, "property", name="executor", value=str(summary.get("executor", "")))
    ET.SubElement(props, "property", name="source", value=str(summary["suite"]["source"]))
    failures = errors = 0
    for run in runs:
        metrics = run.get("metrics") or {}
        case = ET.SubElement(
            suite_el, "testcase", classname=f"{name}.{run.get('group') or run['id']}",
            name=run["id"], time=f"{float(metrics.get('wall_time_s', run['wall_time_s'])):.3f}",
        )
        detail = _failed_criteria(metrics)
        if not run["as_expected"]:
            message = f"{run['status']} (expected {run['expect']})"
            if run.get("reason"):
                message += f": {run['reason']}"
            if run.get("crashed"):
                errors += 1
                el = ET.SubElement(case, "error", message=message, type=run["status"])
                el.text = run.get("error") or run.get("reason") or ""
            else:
                failures += 1
                el = ET.SubElement(case, "failure", message=message, type=run["status"])
                el.text = detail
        elif run.get("regressed"):
            failures += 1
            lines = [f"{d['metric']}: {d['baseline']} -> {d['current']} "
                     f"(allowed worsening {d['allowed']}, {d['tolerance']})"
                     for d in run.get("regressions", [])]
            el = ET.SubElement(case, "failure", type="regression",
                               message=f"regression against the baseline: {len(lines)} metric(s)")
            el.text = "\n".join(lines)
        out = ET.SubElement(case, "system-out")
        marginal = ", ".join(run.get("marginal") or [])
        out.text = (f"verdict {run['status']} (expected {run['expect']})"
                    + (f"; marginal: {marginal}" if marginal else "") + f"\n{detail}")
    suite_el.set("tests", str(len(runs)))
    suite_el.set("failures", str(failures))
    suite_el.set("errors", str(errors))
    suite_el.set("skipped", "0")
    group_counts = _groups_testsuite(root, name, summary.get("robustness") or [])
    claim_counts = _claims_testsuite(root, name, summary.get("claims") or [])
    totals = [len(runs), failures, errors, 0]
    for counts in (group_counts, claim_counts):
        totals = [a + b for a, b in zip(totals, counts, strict=True)]
    for key, value in zip(("tests", "failures", "errors", "skipped"), totals, strict=True):
        root.set(key, str(value))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def _groups_testsuite(root: ET.Element, name: str,
                      groups: Sequence[Mapping[str, Any]]) -> tuple[int, int, int, int]:
    """One ``<testcase>`` per seeded group under ``<testsuite name="NAME.robustness">``;
    returns the counts (tests, failures, errors, skipped)."""
    if not groups:
        return 0, 0, 0, 0
    suite_el = ET.SubElement(root, "testsuite", name=f"{name}.robustness")
    failures = errors = skipped = 0
    for group in groups:
        case = ET.SubElement(suite_el, "testcase", name=group["id"],
                             classname=f"{name}.robustness.{group['scenario']}")
        message = group_message(group)
        worst = [f"worst seed on the {MEASURE_TEXT[m]}: {w['id']} ({w['outcome']}): {w['rerun']}"
                 for m, w in group["worst"].items() if w is not None]
        if group["status"] in ("ERROR", "CANNOT BE EVALUATED"):
            errors += 1
            ET.SubElement(case, "error", message=message, type=group["status"]).text = (
                "\n".join(worst))
        elif not group["as_expected"]:
            failures += 1
            ET.SubElement(case, "failure", message=message, type="pass rate").text = (
                "\n".join(worst))
        elif group["status"] == "NOT STATED":
            skipped += 1
            ET.SubElement(case, "skipped", message=f"no expected pass rate: {message}")
        ET.SubElement(case, "system-out").text = "\n".join([f"{group['status']}: {message}",
                                                            *worst])
    suite_el.set("tests", str(len(groups)))
    suite_el.set("failures", str(failures))
    suite_el.set("errors", str(errors))
    suite_el.set("skipped", str(skipped))
    return len(groups), failures, errors, skipped


def _claims_testsuite(root: ET.Element, name: str,
                      claims: Sequence[Mapping[str, Any]]) -> tuple[int, int, int, int]:
    """One ``<testcase>`` per claim under ``<testsuite name="NAME.claims">``; returns the
    counts (tests, failures, errors, skipped)."""
    suite_el = ET.SubElement(root, "testsuite", name=f"{name}.claims")
    failures = errors = skipped = 0
    for i, claim in enumerate(claims):
        case = ET.SubElement(suite_el, "testcase", classname=f"{name}.claims",
                             name=f"claim {i + 1}: {claim['text']}")
        numbers = "\n".join(c["text"] for c in claim.get("checks") or [])
        if claim["status"] == "CANNOT BE EVALUATED":
            errors += 1
            ET.SubElement(case, "error", message="cannot be evaluated").text = numbers
        elif not claim["as_expected"]:
            failures += 1
            message = f"{claim['status']} (expected: {claim['expect']})"
            ET.SubElement(case, "failure", message=message, type="claim").text = numbers
        elif claim["expect"] != "holds":
            skipped += 1
            note = claim.get("note") or ""
            ET.SubElement(case, "skipped", message=f"not reproduced: {note}"[:1000]).text = numbers
        out = ET.SubElement(case, "system-out")
        out.text = f"{claim['status']} (expected: {claim['expect']})\n{numbers}"
    suite_el.set("tests", str(len(claims)))
    suite_el.set("failures", str(failures))
    suite_el.set("errors", str(errors))
    suite_el.set("skipped", str(skipped))
    return len(claims), failures, errors, skipped


def _print_result(result: SuiteResult) -> None:
    summary = result.summary
    console = Console()
    table = Table(title=f"suite {summary['suite']['name']}")
    for column in ("run", "verdict", "expected", "reason"):
        table.add_column(column)
    colors = {"PASS": "green", "FAIL": "red", "ABORTED": "yellow", "UNCHECKED": "cyan",
              "ERROR": "magenta"}
    for run in summary["runs"]:
        if run.get("seeded_group") and run["as_expected"]:
            continue  # shown through its group
        verdict = f"[{colors[run['status']]}]{run['status']}[/]"
        expect = run["expect"] + ("" if run["as_expected"] else " [red]✗[/]")
        if run.get("regressed"):
            expect += " [red]regressed[/]"
        reason = run.get("reason") or ""
        if envelope_note(run.get("metrics")):
            reason = f"[bold]outside the envelope[/] {reason}".strip()
        table.add_row(run["id"], verdict, expect, reason[:100])
    console.print(table)
    for group in summary.get("robustness") or []:
        mark = "" if group["as_expected"] else " [red]✗[/]"
        console.print(f"group {group['id']} ({len(group['seeds'])} seeds): "
                      f"{group_message(group)}{mark}")
    for claim in summary["claims"]:
        mark = "" if claim["as_expected"] else f" [red]✗ expected: {claim['expect']}[/]"
        console.print(f"claim {claim['status']}: {claim['text']}{mark}")
    console.print(f"wall time {summary['wall_time_s']:.1f} s on {summary['executor']}; "
                  f"report {result.out_dir / 'report.html'}")
    console.print(f"exit {result.exit_code}: {summary['exit_meaning']}")


def main(args: argparse.Namespace) -> int:
    """Run ``harness regress`` with the parsed ``args``."""
    try:
        extra = [parse_tolerance(t) for t in args.tolerance]
    except BaselineError as exc:
        raise UserError(str(exc)) from None

    check_executor_arguments(args)
    exit_without_collecting()  # the command's process ends when it returns
    laws = [law_spec_from(spec, Path.cwd()) for spec in args.law]
    suite = resolve_suite(args.suite_path, args.suite_name, laws)
    try:
        result = run_suite(
            suite, args.out, workers=args.workers, scheduler=args.scheduler,
            baseline_path=args.baseline, update_baseline=args.update_baseline,
            extra_tolerances=extra, progress=not args.no_progress, run_plots=args.run_plots,
            svg=args.svg, keep_telemetry=args.keep_telemetry,
        )
    except KeyboardInterrupt:
        print("harness regress: interrupted; no summary written (each finished run's folder "
              f"under {args.out / 'runs'} is complete)", file=sys.stderr)
        return EXIT_INTERRUPTED
    _print_result(result)
    return result.exit_code
