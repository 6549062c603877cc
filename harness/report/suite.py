"""Self-contained HTML reports of regression suites.

:func:`write_suite_report` turns a suite summary (what ``summary.json`` holds, see
:mod:`harness.batch.regress`) and the runs' ``telemetry.parquet`` files into one ``report.html``:
every figure is a PNG embedded as base64, the style sheet is inline, there is no script and
no external asset, so the file opens in any browser, offline, and can be attached to a
ticket. Sections: the table of single runs, the robustness tables (per scenario, the seeded
groups' pass rates with their 95 % intervals, errors and node counts over the seeds, the worst
seeds and the commands that fly them again; see :mod:`harness.batch.robustness`), the findings
(claims checked against the numbers), the baseline deltas, the figures (for runs of the same
card under different controllers, the paper's figures overlaid; none for seeded runs), and
the errors.

The page is assembled here from its parts: :mod:`harness.report.html` (escaping, tables,
embedded PNGs), :mod:`harness.report.figures` (the figures of runs), :mod:`harness.report.groups`
(the figures of a group of runs), :mod:`harness.report.sections` (the tables and sections) and
:mod:`harness.report.adaptation` (handling qualities and margins, when a run asks for them).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from harness.core.outdir import atomic_write
from harness.errors import VERDICTS
from harness.report.figures import (
    _FIGURES as _FIGURES,  # the figure cache, cleared by a test
)
from harness.report.groups import FigureJob, group_figures
from harness.report.html import esc, fmt, page
from harness.report.sections import (
    _analysis_sections,
    _baseline_section,
    _claims_section,
    _criteria_tables,
    _errors_section,
    _paper_vs_flight_test_section,
    _robustness_section,
    _runs_table,
    related_section,
)
from harness.report.summary import check_summary


def render_suite_report(summary: Mapping[str, Any], base_dir: Path,
                        svg_dir: Path | None = None,
                        map_groups: MapGroups | None = None) -> str:
    """The HTML text of a suite report.

    Parameters
    ----------
    summary : mapping
        A suite summary (the content of ``summary.json``).
    base_dir : Path
        The folder run ``out_dir`` entries are relative to (where ``summary.json`` is).
    svg_dir : Path, optional
        Folder next to the report to write each figure as SVG too (linked from the report).
    map_groups : callable, optional
        ``map_groups(group_figures, jobs)`` returns :func:`group_figures` of every job, in
        order (``harness regress`` draws them on its workers, each as soon as its runs
        have flown); in this process by default.

    Returns
    -------
    str
        A complete self-contained HTML page.

    Raises
    ------
    SummaryError
        When the summary lacks a field a section draws (:func:`check_summary`).
    """
    check_summary(summary)
    suite = summary.get("suite", {})
    runs = summary.get("runs", [])
    single = [r for r in runs if not r.get("seeded_group")]
    counts = summary.get("counts", {})
    title = f"Suite report: {suite.get('name', '')}"
    body = [f"<h1>{esc(title)}</h1>"]
    if suite.get("description"):
        body.append(f"<p>{esc(suite['description'])}</p>")
    body.append(
        "<p class='muted'>"
        f"source <code>{esc(suite.get('source', ''))}</code> · created "
        f"{esc(summary.get('created_utc', ''))} · {esc(summary.get('executor', ''))} · "
        f"suite wall time {fmt(summary.get('wall_time_s'))} s</p>"
    )
    env = summary.get("environment") or {}
    if env:
        blas = "; ".join(f"{b.get('internal_api')} {b.get('version')} ({b.get('architecture')})"
                         for b in env.get("blas") or [])
        cpu = env.get("cpu") or {}
        versions = ", ".join(f"{k} {v}" for k, v in (env.get("packages") or {}).items())
        body.append(f"<p class='muted small'>{esc(versions)} · CPU {esc(cpu.get('machine'))}, "
                    f"numpy dispatch {esc(' '.join(cpu.get('dispatched') or []) or 'baseline')}"
                    f" · BLAS {esc(blas or 'none found')}</p>")
    tally = ", ".join(f"{counts.get(k, 0)} {k}" for k in (*VERDICTS, "ERROR"))
    groups = summary.get("robustness") or []
    seeded_text = (f" ({len(runs) - len(single)} of them in {len(groups)} seeded groups, "
                   f"{counts.get('groups_unexpected', 0)} group(s) not as expected)"
                   if groups else "")
    body.append(f"<p><b>{len(runs)} runs</b>{seeded_text}: {tally}. "
                f"Not as expected: {counts.get('unexpected', 0)}. "
                f"Exit code {esc(summary.get('exit_code', ''))}: "
                f"{esc(summary.get('exit_meaning', ''))}.</p>")
    body.append("<h2 id='runs'>Runs</h2>")
    body.append("<p class='muted'>flight test: largest error of the aircraft's true rate "
                "against the desired response (the reference models driven by the pilot's "
                "command, without hedging), over the card's criteria windows; paper: the "
                "same for the paper's measure (sensed rate against the law's hedged "
                "reference); nodes: network nodes of the axis, maximum and final; "
                "saturated: time the allocation was at a limit; at rate limit: the longest "
                "any surface spent moving at its rate limit; expected: the verdict the suite "
                "file expects (✗ when the run did not end so; marginal when it differs only "
                "by criteria within their tolerance of the limit).</p>")
    body.append(_runs_table(single))
    body += _paper_vs_flight_test_section(single)
    body += _criteria_tables(single)
    body += _robustness_section(groups, runs)
    body += related_section(suite.get("related") or [], base_dir)
    body += _claims_section(summary.get("claims", []), suite.get("findings") or "")
    body += _baseline_section(summary.get("baseline"))
    body.append("<h2 id='figures'>Figures</h2>")
    jobs = figure_jobs(single, base_dir, svg_dir)
    for fragments in (map_groups or _in_process)(group_figures, jobs):
        body += fragments
    body += _analysis_sections(runs, base_dir)
    body += _errors_section(runs)
    return page(title, body)


def figure_jobs(runs: Sequence[Mapping[str, Any]], base_dir: Path,
                svg_dir: Path | None = None) -> list[FigureJob]:
    """The report's figure groups: the single runs of each group (a run without a group
    alone), in the order of their first run.

    Parameters
    ----------
    runs : sequence of mapping
        Single runs' records (entries of ``summary.json``'s ``runs``), in the suite's order.
    base_dir : Path
        The folder run ``out_dir`` entries are relative to.
    svg_dir : Path, optional
        Folder to write each figure as SVG too.

    Returns
    -------
    list of FigureJob
        One per group, for :func:`harness.report.groups.group_figures`.
    """
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for run in runs:
        groups.setdefault(run.get("group") or run["id"], []).append(run)
    return [(name, members, base_dir, svg_dir) for name, members in groups.items()]


#: How a report's groups are drawn: ``(group_figures, jobs) -> [html of each job]``.
MapGroups = Callable[[Callable[[FigureJob], list[str]], Sequence[FigureJob]], list[list[str]]]


def _in_process(draw: Callable[[FigureJob], list[str]],
                jobs: Sequence[FigureJob]) -> list[list[str]]:
    return [draw(job) for job in jobs]


#: Folder of the report's SVG figures, next to it.
SVG_FOLDER = "figures"


def write_suite_report(summary: Mapping[str, Any], out_dir: Path, *, svg: bool = False,
                       map_groups: MapGroups | None = None) -> Path:
    """Write ``out_dir/report.html`` from a suite summary and return its path.

    Written atomically (temp file, then rename). SVG files in ``out_dir/figures`` that the
    report does not link to (an earlier report's) are removed, so the folder holds this
    report's only (its figures may have been drawn before, while the suite's runs flew).

    Parameters
    ----------
    summary : mapping
        The suite summary (``summary.json``).
    out_dir : Path
        The suite's output folder: ``report.html`` goes there, and run ``out_dir``
        entries of the summary are relative to it.
    svg : bool
        Also write every figure as SVG into ``out_dir/figures`` (linked from the report;
        drawing them costs about as much again as the report's PNGs).
    map_groups : callable, optional
        How the groups' figures are drawn (see :func:`render_suite_report`).

    Returns
    -------
    Path
        The report file.
    """
    path = Path(out_dir) / "report.html"
    svg_dir = Path(out_dir) / SVG_FOLDER
    text = render_suite_report(summary, Path(out_dir), svg_dir if svg else None, map_groups)
    for old in svg_dir.glob("run-*.svg") if svg_dir.is_dir() else ():
        if f"'{SVG_FOLDER}/{old.name}'" not in text:  # each figure's link, groups.py
            old.unlink()
    return atomic_write(path, text)
