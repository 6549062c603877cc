"""Result tables of the documentation, generated from saved results.

A table in a page of ``docs/`` sits between two markers::

    <!-- table: paper-runs -->
    ...
    <!-- end table -->

``python -m harness.report.doctables INPUT.json [INPUT.json ...] PAGE.md [PAGE.md ...]``
rewrites every such block of the pages from saved results, each input recognised by its
content (:func:`figures_of`): suites' ``summary.json`` files (``harness regress --suite
paper``, ``--suite robustness`` and ``--suite sensitivity``), an ``adaptation.json``
(``harness adaptation``) and a benchmark's ``results.json`` (``harness benchmark``); their
figures are merged. ``... INPUT.json [...] --figures OUT.json`` writes the merged figures
instead: that is how the golden files are written.

The tables are drawn from the key figures (:func:`key_figures`, :func:`adaptation_figures`,
:func:`harness.report.doctables_benchmark.benchmark_figures`), the same figures the golden
files of ``tests/harness/data/`` keep: ``paper_golden.json`` (the paper suite's single runs
and claims), ``groups_golden.json`` (the seeded groups of the paper and robustness suites),
``sensitivity_golden.json``, ``adaptation_golden.json`` and ``benchmark_golden.json``. Slow
tests keep the golden files equal, within stated tolerances, to fresh flights, and
``tests/test_docs.py`` keeps the pages' tables equal to what the golden files render, so a
figure the documentation cites that the runs no longer produce fails a test.
"""

from __future__ import annotations

import json
import re
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from harness.analysis import hq
from harness.properties import AXES
from harness.report import doctables_benchmark as benchmark_tables
from harness.verdict.metrics import run_row_values

#: A generated block: its name and the lines between the markers.
_BLOCK = re.compile(r"(<!-- table: ([a-z0-9-]+) -->\n)(.*?)(<!-- end table -->)", re.S)


def key_figures(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The figures of a suite summary that the golden file and the documentation keep.

    Parameters
    ----------
    summary : mapping
        A ``summary.json`` of ``harness regress``.

    Returns
    -------
    dict
        ``runs`` by id, single runs only (``status``, ``abort_reason``, ``criteria`` values
        by name, ``errors`` per measure, ``paper`` and ``flight_test``, by axis: the run's
        table values, :func:`harness.verdict.metrics.run_row_values`, over the windows the
        card's criteria on the paper's measure judge; ``nodes_max`` by axis,
        ``time_saturated_s``), ``claims`` (``text``, ``status``) and ``groups`` by id (the
        seeded groups: ``passed`` and ``of`` per measure, ``nodes_median`` by axis).
    """
    runs = {}
    for run in summary["runs"]:
        if run.get("seeded_group"):  # a seeded group's run: its group's figures keep it
            continue
        metrics = run.get("metrics") or {}
        row = run_row_values(metrics)
        runs[run["id"]] = {
            "status": run["status"],
            "abort_reason": metrics.get("abort_reason"),
            "criteria": {c["name"]: c.get("value") for c in metrics.get("criteria") or []},
            "errors": {measure: {axis: row[f"{prefix}{axis}_dps"] for axis in AXES}
                       for measure, prefix in (("paper", "paper_err_"), ("flight_test", "err_"))},
            "nodes_max": {axis: (counts or {}).get("max")
                          for axis, counts in (metrics.get("node_count") or {}).items()},
            "time_saturated_s": metrics.get("time_saturated_s"),
        }
    claims = [{"text": c["text"], "status": c["status"]} for c in summary["claims"]]
    return {"runs": runs, "claims": claims, "groups": group_figures(summary)}


def group_figures(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The seeded groups of a suite summary: passes per measure and median node counts.

    Parameters
    ----------
    summary : mapping
        A ``summary.json`` of ``harness regress``.

    Returns
    -------
    dict
        Group id -> ``passed`` (measure -> runs that passed it), ``of`` (the group's runs)
        and ``nodes_median`` (axis -> the median over the seeds of each run's largest count).
    """
    groups = {}
    for group in summary.get("robustness") or []:
        rates = group["pass_rate"]
        groups[group["id"]] = {
            "passed": {measure: rate["passed"] for measure, rate in rates.items()},
            "of": max(rate["of"] for rate in rates.values()),
            "nodes_median": {axis: counts["median"]
                             for axis, counts in (group.get("nodes") or {}).items()},
        }
    return groups


def merge_figures(parts: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Key figures of several inputs as one: mappings joined, lists (claims) in order.

    Parameters
    ----------
    parts : sequence of mapping
        What :func:`figures_of` returns for each input (or a golden file holds).

    Returns
    -------
    dict
        ``runs``, ``claims`` and ``groups`` (the paper and robustness suites'), and whatever
        other key the parts have (``sensitivity``, ``adaptation``, ``benchmark``).
    """
    merged: dict[str, Any] = {"runs": {}, "claims": [], "groups": {}}
    for part in parts:
        for key, value in part.items():
            if isinstance(value, list):
                merged.setdefault(key, []).extend(value)
            elif isinstance(value, Mapping):
                merged.setdefault(key, {}).update(value)
            else:
                merged[key] = value
    return merged


def _largest(criteria: Mapping[str, Any], keep: Callable[[str], bool]) -> float | None:
    values = [v for name, v in criteria.items() if keep(name) and v is not None]
    return max(values) if values else None


def _cell(value: float | None, digits: int = 2) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def paper_runs_table(figures: Mapping[str, Any]) -> str:
    """The paper suite's single runs: verdict, both measures, transients and node counts.

    Each measure is the largest value, deg/s, of the card's criteria of that axis and
    measure: ``AXIS_error_paper*`` (the paper's: sensed rates against the hedged reference),
    ``AXIS_error*`` without ``paper`` (the flight-test one: true rates against the desired
    response), ``AXIS_transient_*`` (the excursion from the pre-event trend in the 2 s after
    a fault's onset or removal) and ``nz_transient_*`` (g, at the pilot's station).

    Parameters
    ----------
    figures : mapping
        What :func:`key_figures` returns.

    Returns
    -------
    str
        A Markdown table, one row a run.
    """
    lines = ["| run | verdict | paper's measure r / p / y | flight-test measure r / p / y | "
             "transient r / p / y, nz (g) | nodes r / p / y |",
             "|---|---|---|---|---|---|"]
    for run_id in sorted(figures["runs"]):
        run = figures["runs"][run_id]
        crit = run["criteria"]

        def axis_values(axis: str, kind: str, crit: Mapping[str, Any] = crit) -> float | None:
            if kind == "paper":
                return _largest(crit, lambda n: n.startswith(f"{axis}_error_paper"))
            if kind == "flight":
                return _largest(crit, lambda n: (n == f"{axis}_error"
                                                 or n.startswith(f"{axis}_error_"))
                                and "paper" not in n)
            return _largest(crit, lambda n: n.startswith(f"{axis}_transient_"))

        def three(kind: str) -> str:
            return " / ".join(_cell(axis_values(a, kind)) for a in AXES)

        nz = _largest(crit, lambda n: n.startswith("nz_transient_"))
        nodes = run["nodes_max"]
        node_text = " / ".join(str(nodes[a]) for a in AXES) if nodes else "–"
        lines.append(f"| {run_id} | {run['status']} | {three('paper')} | {three('flight')} | "
                     f"{three('transient')}, {_cell(nz)} | {node_text} |")
    return "\n".join(lines) + "\n"


def claims_table(figures: Mapping[str, Any]) -> str:
    """The paper suite's claims and whether each holds.

    Parameters
    ----------
    figures : mapping
        What :func:`key_figures` returns.

    Returns
    -------
    str
        A Markdown table, one row a claim.
    """
    lines = ["| claim | status |", "|---|---|"]
    for claim in figures["claims"]:
        text = " ".join(str(claim["text"]).split()).replace("|", "\\|")
        lines.append(f"| {text} | {claim['status']} |")
    return "\n".join(lines) + "\n"


def _number(value: float) -> str:
    return f"{value:g}"


def groups_table(figures: Mapping[str, Any]) -> str:
    """The seeded groups: passes out of the seeds on each measure, and median node counts.

    One row per scenario and law, one column per variant (``noise_0.02`` flown at 100 Hz in
    the paper suite, ``noise_0.02_200hz`` in the robustness suite). A cell is the runs that
    passed the paper's measure / the flight-test measure / the card's verdict, of the
    group's runs.

    Parameters
    ----------
    figures : mapping
        What :func:`key_figures` (or :func:`merge_figures`) returns.

    Returns
    -------
    str
        A Markdown table.
    """
    groups = figures.get("groups") or {}
    variants = sorted({group_id.rsplit("/", 1)[1] for group_id in groups})
    rows = sorted({tuple(group_id.rsplit("/", 1)[0].split("/", 1)) for group_id in groups})
    head = " | ".join(f"{v}: paper / flight test / verdict" for v in variants)
    nodes_head = " / ".join(variants)
    lines = [f"| scenario | law | {head} | nodes r/p/y, median: {nodes_head} |",
             "|---|---|" + "---|" * len(variants) + "---|"]
    for scenario, law in rows:
        cells, nodes = [], []
        for variant in variants:
            group = groups.get(f"{scenario}/{law}/{variant}")
            if group is None:
                cells.append("–")
                nodes.append("–")
                continue
            passed = group["passed"]
            cells.append(" / ".join(str(passed.get(m, "–"))
                                    for m in ("paper", "flight_test", "verdict"))
                         + f" of {group['of']}")
            counts = group["nodes_median"]
            nodes.append("/".join(_number(counts[a]) for a in AXES) if counts else "–")
        lines.append(f"| {scenario} | {law} | {' | '.join(cells)} | {' ; '.join(nodes)} |")
    return "\n".join(lines) + "\n"


#: The effects of the sensitivity suite (``harness/suites/sensitivity.yaml``: its run ids are
#: ``SCENARIO_EFFECT/LAW``), with their column headers, in the table's order.
SENSITIVITY_EFFECTS: tuple[tuple[str, str], ...] = (
    ("sensors", "sensors"), ("turbulence", "light turbulence"),
    ("actuators", "2nd-order actuators"))

#: The paper's scenarios, in the order of its Sec. VI (and of the suites).
SCENARIOS: tuple[str, ...] = ("stab_lock", "disturbance", "clp_error")


def _errors_cell(run: Mapping[str, Any] | None, measure: str) -> str:
    """A run's largest error per axis on ``measure`` (roll / pitch / yaw), or its abort."""
    if run is None:
        return "–"
    if run["status"] == "ABORTED":  # the limit that ended it: "alpha", "sideslip", ...
        reason = str(run.get("abort_reason") or "").split()
        return f"ABORTED ({reason[0]})" if reason else "ABORTED"
    errors = (run.get("errors") or {}).get(measure) or {}
    return " / ".join(_cell(errors.get(axis)) for axis in AXES)


def _sensitivity_table(figures: Mapping[str, Any], measure: str) -> str:
    """Scenario x law: the paper suite's run and the sensitivity suite's, per effect."""
    paper = figures.get("runs") or {}
    runs = (figures.get("sensitivity") or {}).get("runs") or {}
    laws = sorted({run_id.split("/", 1)[1] for run_id in runs})
    head = " | ".join(header for _, header in SENSITIVITY_EFFECTS)
    lines = [f"| scenario | controller | paper suite | {head} |",
             "|---|---|---|" + "---|" * len(SENSITIVITY_EFFECTS)]
    for scenario in SCENARIOS:
        for law in laws:
            cells = [_errors_cell(paper.get(f"{scenario}/{law}"), measure)]
            cells += [_errors_cell(runs.get(f"{scenario}_{effect}/{law}"), measure)
                      for effect, _ in SENSITIVITY_EFFECTS]
            lines.append(f"| {scenario} | {law} | {' | '.join(cells)} |")
    return "\n".join(lines) + "\n"


def sensitivity_paper_table(figures: Mapping[str, Any]) -> str:
    """The sensitivity suite on the paper's measure, beside the paper suite's runs.

    A cell is the run's largest error per axis, deg/s, roll / pitch / yaw, on the paper's
    measure (sensed rates against the hedged reference) over the windows of the card's
    criteria on that measure (the runs' ``errors``, :func:`key_figures`), or ``ABORTED``
    with the limit that ended the run.

    Parameters
    ----------
    figures : mapping
        The paper suite's key figures merged with ``sensitivity``: the sensitivity suite's
        (:func:`figures_of`).

    Returns
    -------
    str
        A Markdown table, one row a scenario and law.
    """
    return _sensitivity_table(figures, "paper")


def sensitivity_flight_test_table(figures: Mapping[str, Any]) -> str:
    """The sensitivity suite on the flight-test measure, beside the paper suite's runs.

    As :func:`sensitivity_paper_table`, on the flight-test measure (true rates against the
    desired response) over the same windows.

    Parameters
    ----------
    figures : mapping
        As for :func:`sensitivity_paper_table`.

    Returns
    -------
    str
        A Markdown table, one row a scenario and law.
    """
    return _sensitivity_table(figures, "flight_test")


def sensitivity_claims_table(figures: Mapping[str, Any]) -> str:
    """The sensitivity suite's claims and whether each holds.

    Parameters
    ----------
    figures : mapping
        Figures with ``sensitivity`` (:func:`figures_of`).

    Returns
    -------
    str
        A Markdown table, one row a claim.
    """
    return claims_table(figures.get("sensitivity") or {"claims": []})


def adaptation_figures(adaptation: Mapping[str, Any]) -> dict[str, Any]:
    """The rows of an ``adaptation.json`` (``harness adaptation --out DIR``), by condition
    and controller.

    Parameters
    ----------
    adaptation : mapping
        ``columns`` and ``rows`` (:func:`harness.analysis.adaptation.table_rows`).

    Returns
    -------
    dict
        ``CONDITION/CONTROLLER`` -> the row's columns (None where not measured).
    """
    return {f"{row['condition']}/{row['controller']}":
            {key: row.get(key) for key in adaptation["columns"]}
            for row in adaptation["rows"]}


def _sig(value: Any) -> str:
    """A value to three significant figures, ``–`` where not measured."""
    if value is None:
        return "–"
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _bw_level(row: Mapping[str, Any], axis: str) -> str:
    """The bandwidth level, or "no level" where the sweep was measured against no sourced
    boundaries (:data:`harness.analysis.hq.BANDWIDTH_BOUNDARIES`)."""
    level = row.get(f"{axis}_bw_level")
    if level is None and row.get(f"{axis}_bw_radps") is not None \
            and hq.BANDWIDTH_BOUNDARIES.get(axis) is None:
        return hq.NO_LEVEL
    return _sig(level)


#: The adaptation table's columns: header and the row keys it shows, joined by " / " or ", ".
ADAPTATION_COLUMNS: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("axes GM / PM [dB, deg]", ("axis_gm_db", "axis_pm_deg"), " / "),
    ("axes PM, median [deg]", ("axis_pm_median_deg",), ""),
    ("surfaces GM / PM", ("surface_gm_db", "surface_pm_deg"), " / "),
    ("input disk GM / PM", ("input_disk_gm_db", "input_disk_pm_deg"), " / "),
    ("T_R [s] (level)", ("tau_r_s", "tau_r_level"), " "),
    ("w_sp [rad/s], zeta_sp, CAP (level)", ("wsp_radps", "zeta_sp", "cap", "sp_level"), ", "),
    ("roll rise [s], overshoot [%]", ("roll_rise_s", "roll_overshoot_pct"), ", "),
    ("pitch rise, overshoot", ("pitch_rise_s", "pitch_overshoot_pct"), ", "),
)


def adaptation_table(figures: Mapping[str, Any]) -> str:
    """Adaptive on versus off: margins and handling qualities per condition and controller.

    The margins are the smallest over the frozen instants (axis loops, surface loops, the
    simultaneous input disk margin; not measured when the law frozen at one of the instants
    gives none) and the median over the instants of the axes' smallest phase margin;
    bandwidth and phase delay from the sweeps with their level (MIL-STD-1797A's pitch
    boundaries; "no level" in roll, which has no sourced boundaries); roll mode and short
    period from the steps, with their MIL-F-8785C levels in parentheses; rise time and
    overshoot; the runs that aborted (their handling qualities are left out). "–": not
    measured.

    Parameters
    ----------
    figures : mapping
        Figures with ``adaptation`` (:func:`adaptation_figures`).

    Returns
    -------
    str
        A Markdown table, nominal rows first.
    """
    rows = figures.get("adaptation") or {}
    heads = [head for head, _, _ in ADAPTATION_COLUMNS]
    margins = heads.index("T_R [s] (level)")  # the margins' columns, then the sweeps'
    lines = ["| condition | controller | " + " | ".join(heads[:margins])
             + " | roll w_BW [rad/s], tau_p [s], level | pitch w_BW, tau_p, level | "
             + " | ".join(heads[margins:]) + " | runs aborted |",
             "|---|---|" + "---|" * (len(heads) + 3)]
    order = {"nominal": 0, "failure": 1}
    for key in sorted(rows, key=lambda k: (order.get(k.split("/", 1)[0], 2), k)):
        row = rows[key]
        condition, controller = key.split("/", 1)
        cells = []
        for _, keys, sep in ADAPTATION_COLUMNS:
            values = [_sig(row.get(k)) for k in keys]
            if keys[-1].endswith("_level"):  # the level in parentheses
                values = [sep.join(values[:-1]) + f" ({values[-1]})"]
            cells.append(sep.join(values))
        sweeps = [f"{_sig(row.get(f'{a}_bw_radps'))}, {_sig(row.get(f'{a}_tau_p_s'))}, "
                  f"{_bw_level(row, a)}" for a in ("roll", "pitch")]
        cells[margins:margins] = sweeps
        lines.append(f"| {condition} | {controller} | {' | '.join(cells)} | "
                     f"{_sig(row.get('aborted'))} |")
    return "\n".join(lines) + "\n"


#: The tables a page may hold, by block name.
TABLES: dict[str, Callable[[Mapping[str, Any]], str]] = {
    "paper-runs": paper_runs_table,
    "paper-claims": claims_table,
    "seeded-groups": groups_table,
    "sensitivity-paper": sensitivity_paper_table,
    "sensitivity-flight-test": sensitivity_flight_test_table,
    "sensitivity-claims": sensitivity_claims_table,
    "adaptation": adaptation_table,
    **benchmark_tables.TABLES,
}


def render_page(text: str, figures: Mapping[str, Any]) -> str:
    """``text`` with every generated block drawn anew from ``figures``.

    Parameters
    ----------
    text : str
        A Markdown page.
    figures : mapping
        What :func:`key_figures` returns.

    Returns
    -------
    str
        The page; blocks of an unknown name raise.

    Raises
    ------
    KeyError
        A block names a table that :data:`TABLES` does not have.
    """
    return _BLOCK.sub(lambda m: m.group(1) + TABLES[m.group(2)](figures) + m.group(4), text)


def blocks(text: str) -> dict[str, str]:
    """The generated blocks of a page, by name.

    Parameters
    ----------
    text : str
        A Markdown page.

    Returns
    -------
    dict of str to str
        Block name -> its lines.
    """
    return {m.group(2): m.group(3) for m in _BLOCK.finditer(text)}


def figures_of(data: Mapping[str, Any]) -> dict[str, Any]:
    """The key figures of one input, by its content.

    Parameters
    ----------
    data : mapping
        A suite's ``summary.json`` (``harness regress``; the ``sensitivity`` suite's figures
        go under ``sensitivity``), an ``adaptation.json`` (``harness adaptation``: under
        ``adaptation``), a benchmark's ``results.json`` (``harness benchmark``: a quick
        run's under ``benchmark``, a full run's under ``benchmark_full``) or key figures
        already (a golden file).

    Returns
    -------
    dict
        What :func:`merge_figures` joins.

    Raises
    ------
    ValueError
        When ``data`` is none of these.
    """
    if not isinstance(data, Mapping):
        raise ValueError("not a summary.json, adaptation.json, results.json or golden file")
    if "suite" in data and "runs" in data:
        figures = key_figures(data)
        if (data["suite"] or {}).get("name") == "sensitivity":
            return {"sensitivity": {"runs": figures["runs"], "claims": figures["claims"]}}
        return figures
    if "columns" in data and "rows" in data:
        return {"adaptation": adaptation_figures(data)}
    if "case_set" in data and "aggregates" in data:
        return {benchmark_tables.figures_key(data): benchmark_tables.benchmark_figures(data)}
    if data and set(data) <= {*TABLE_INPUTS, "runs", "claims", "groups"}:
        return dict(data)
    raise ValueError("not a summary.json, adaptation.json, results.json or golden file")


#: The keys of the inputs other than the paper and robustness suites' (:func:`figures_of`).
TABLE_INPUTS: tuple[str, ...] = ("sensitivity", "adaptation", benchmark_tables.QUICK_KEY,
                                 benchmark_tables.FULL_KEY)

_USAGE = ("usage: python -m harness.report.doctables INPUT.json [INPUT.json ...] "
          "(PAGE.md [PAGE.md ...] | --figures OUT.json)")


def read_figures(paths: Sequence[str]) -> dict[str, Any]:
    """The merged key figures of input files (:func:`figures_of` of each).

    Parameters
    ----------
    paths : sequence of str
        ``summary.json``, ``adaptation.json``, ``results.json`` or golden files.

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        A file that cannot be read, is not JSON or is none of the inputs, with its name.
    """
    parts = []
    for name in paths:
        try:
            parts.append(figures_of(json.loads(Path(name).read_text(encoding="utf-8"))))
        except (OSError, ValueError) as exc:
            raise ValueError(f"{name}: {exc}") from None
    return merge_figures(parts)


def main(argv: list[str]) -> int:
    """``python -m harness.report.doctables INPUT.json [...] (PAGE.md [...] | --figures F)``.

    Rewrites the pages' generated blocks from the inputs' figures, or writes the figures
    (a golden file) to ``F``.

    Parameters
    ----------
    argv : list of str
        The inputs (``.json``), then the pages to rewrite (``.md``) or ``--figures F``.

    Returns
    -------
    int
        0, or 2 (one line on stderr, nothing written) when inputs or pages are missing or
        an input cannot be read.
    """
    out = None
    if "--figures" in argv:
        at = argv.index("--figures")
        out, argv = (argv[at + 1] if at + 1 < len(argv) else None), argv[:at] + argv[at + 2:]
        if out is None:
            argv = []
    inputs = [arg for arg in argv if arg.endswith(".json")]
    pages = [arg for arg in argv if arg.endswith(".md")]
    if not inputs or (not pages) == (out is None) or len(inputs) + len(pages) != len(argv):
        print(_USAGE, file=sys.stderr)
        return 2
    try:
        figures = read_figures(inputs)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if out is not None:
        kept = {k: v for k, v in figures.items() if v or k in TABLE_INPUTS}
        Path(out).write_text(json.dumps(kept, indent=1, sort_keys=True) + "\n",
                             encoding="utf-8")
    for page in pages:
        path = Path(page)
        path.write_text(render_page(path.read_text(encoding="utf-8"), figures),
                        encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
