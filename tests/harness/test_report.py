"""The suite report and the single-run plots built from saved results, without flying.

The results are those of tests/harness/data/report/suite.yaml, flown by ``harness regress``
and kept, compacted, in tests/harness/data/report/results (regenerate.py there writes them
again): single runs on both measures, a run outside the model's envelope, a seeded group,
handling qualities, frozen margins, a run that aborts and one that is an error of the
machine, claims, a related suite and a baseline. Each section is rendered from them and its
numbers checked against the saved data; the whole page is opened in headless chromium.
"""

from __future__ import annotations

import copy
import json
import re
import shutil
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import matplotlib.image
import numpy as np
import pytest

from harness.analysis import margins_time
from harness.analysis.margins_store import MARGINS_FILE, load_histories, save_histories
from harness.analysis.stats import rate_text
from harness.core.record import RUN_PLOT_FILES, TELEMETRY_FILE, read_telemetry
from harness.properties import AXES
from harness.report.groups import error_limits, group_figures, surface_limits_deg
from harness.report.html import fmt
from harness.report.plots import write_run_plots
from harness.report.sections import (
    _analysis_sections,
    _baseline_section,
    _claims_section,
    _criteria_tables,
    _errors_section,
    _paper_vs_flight_test_section,
    _robustness_section,
    _runs_table,
    envelope_note,
    related_section,
)
from harness.report.suite import (
    SVG_FOLDER,
    figure_jobs,
    render_suite_report,
    write_suite_report,
)
from harness.report.summary import SummaryError
from harness.verdict.metrics import paper_claim, run_row_values

# pytest-xdist's --dist loadgroup: this module's tests on one worker, its module fixture made once
pytestmark = pytest.mark.xdist_group("test_report")

RESULTS = Path(__file__).resolve().parent / "data" / "report" / "results"

#: The sections of the report of the saved results, by element id, in the page's order.
SECTION_IDS = ("runs", "paper-vs-flight-test", "robustness", "related", "findings",
               "baseline", "figures", "adaptation", "handling-qualities", "margins-over-time",
               "margins", "errors")


class _Tables(HTMLParser):
    """The tables of an HTML text: per table, its rows, each a list of cell texts."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: list[list[list[str]]] = []
        self._cell: list[str] | None = None

    def handle_starttag(self, tag: str, attrs: Any) -> None:
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag: str) -> None:
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append(" ".join("".join(self._cell).split()))
            self._cell = None

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)


def tables(fragments: list[str] | str) -> list[list[list[str]]]:
    """The tables of report HTML (fragments or a page), cell texts unescaped."""
    parser = _Tables()
    parser.feed("".join(fragments))
    return parser.tables


def column(table: list[list[str]], header: str) -> list[str]:
    """One column of a table (header row first) without its header."""
    i = table[0].index(header)
    return [row[i] for row in table[1:]]


def text(fragments: list[str] | str) -> str:
    """The text of report HTML, tags dropped, entities unescaped, spaces collapsed."""
    out: list[str] = []
    parser = HTMLParser()
    parser.handle_data = out.append  # type: ignore[method-assign]
    parser.feed("".join(fragments))
    return " ".join(" ".join(out).split())


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the saved results (the report is written into it)."""
    folder = tmp_path_factory.mktemp("report") / "report_sections"
    shutil.copytree(RESULTS, folder)
    return folder


@pytest.fixture(scope="module")
def summary(saved: Path) -> dict[str, Any]:
    return json.loads((saved / "summary.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def report(saved: Path, summary: dict[str, Any]) -> dict[str, Any]:
    """``report.html`` written from the saved results, and how many margin histories were
    computed while it was (the analysis' cache misses: each one a flight)."""
    misses = margins_time._history_cached.cache_info().misses
    path = write_suite_report(summary, saved)
    return {"path": path, "html": path.read_text(encoding="utf-8"),
            "histories_computed": margins_time._history_cached.cache_info().misses - misses}


def single_runs(summary: dict[str, Any]) -> list[dict[str, Any]]:
    return [r for r in summary["runs"] if not r.get("seeded_group")]


def run_of(summary: dict[str, Any], run_id: str) -> dict[str, Any]:
    return next(r for r in summary["runs"] if r["id"] == run_id)


def criterion(run: dict[str, Any], name: str) -> dict[str, Any]:
    return next(c for c in run["metrics"]["criteria"] if c["name"] == name)


def test_the_saved_results_hold_every_kind_of_run_and_entry(summary: dict[str, Any]) -> None:
    statuses = {r["status"] for r in summary["runs"]}
    assert {"PASS", "FAIL", "ABORTED", "ERROR"} <= statuses
    assert summary["robustness"] and summary["claims"] and summary["baseline"]["deltas"]
    assert summary["suite"]["related"] and summary["suite"]["findings"]
    assert (RESULTS / run_of(summary, "hq_margins/di+sorbfn")["out_dir"] / MARGINS_FILE).is_file()
    size = sum(p.stat().st_size for p in RESULTS.rglob("*") if p.is_file())
    assert size < 1_000_000, f"the saved results grew to {size} bytes"


def test_the_runs_table_shows_each_runs_errors_nodes_and_verdict(
        summary: dict[str, Any]) -> None:
    single = single_runs(summary)
    (table,) = tables(_runs_table(single))
    assert column(table, "run") == [r["id"] for r in single]
    assert column(table, "verdict") == [r["status"] for r in single]
    for run, row in zip(single, table[1:], strict=True):
        values = run_row_values(run["metrics"])
        cells = dict(zip(table[0], row, strict=True))
        for axis in AXES:
            assert cells[f"flight test {axis} [deg/s]"] == fmt(values[f"err_{axis}_dps"])
            assert cells[f"paper {axis} [deg/s]"] == fmt(values[f"paper_err_{axis}_dps"])
            assert cells[f"nodes {axis} max / final"] == (
                f"{fmt(values[f'nodes_{axis}_max'])} / {fmt(values[f'nodes_{axis}_final'])}")
    # the claims computed the same largest error from the same metrics
    check = summary["claims"][1]["checks"][0]
    assert check["expr"].startswith("nominal/di: err_max_dps")
    row = dict(zip(table[0], table[1], strict=True))
    assert max(float(row[f"flight test {a} [deg/s]"]) for a in AXES) == pytest.approx(
        check["left"], rel=2e-3)


def test_a_run_outside_the_envelope_is_flagged_in_its_row(summary: dict[str, Any]) -> None:
    run = run_of(summary, "outside_envelope/di+sorbfn")
    note = envelope_note(run["metrics"])
    assert note.startswith("OUTSIDE THE MODEL'S ENVELOPE") and "40000" in note.replace(",", "")
    (table,) = tables(_runs_table([run]))
    assert column(table, "reason")[0].startswith(note)
    assert envelope_note(run_of(summary, "nominal/di")["metrics"]) == ""


def test_the_papers_claim_stands_beside_the_flight_test_verdict(
        summary: dict[str, Any]) -> None:
    single = single_runs(summary)
    (table,) = tables(_paper_vs_flight_test_section(single))
    with_paper = [r for r in single if paper_claim(r["metrics"]) is not None]
    assert column(table, "run") == [r["id"] for r in with_paper]
    assert {r["id"] for r in with_paper} >= {"nominal/di", "outside_envelope/di+sorbfn"}
    for run, cell, verdict in zip(with_paper, column(table, "paper's claim, on its measure"),
                                  column(table, "flight-test verdict"), strict=True):
        paper = [c["value"] for c in run["metrics"]["criteria"]
                 if c.get("measure") == "sensed-hedged"]
        holds = all(c["passed"] for c in run["metrics"]["criteria"]
                    if c.get("measure") == "sensed-hedged")
        assert cell == f"{'holds' if holds else 'does not hold'} (largest {fmt(max(paper))} deg/s)"
        assert verdict == run["status"]


def test_every_criterion_of_every_run_is_tabled_with_its_value_and_limit(
        summary: dict[str, Any]) -> None:
    single = single_runs(summary)
    html = _criteria_tables(single)
    judged = [r for r in single if (r.get("metrics") or {}).get("criteria")]
    criteria_tables = [t for t in tables(html) if t[0][0] == "criterion"]
    assert len(criteria_tables) == len(judged)
    for run, table in zip(judged, criteria_tables, strict=True):
        assert f"<h4>{run['id']}</h4>" in "".join(html)
        assert column(table, "criterion") == [c["name"] for c in run["metrics"]["criteria"]]
        assert column(table, "value") == [fmt(c["value"]) for c in run["metrics"]["criteria"]]
        assert column(table, "limit") == [
            "no limit" if c.get("limit") is None else fmt(c["limit"])
            for c in run["metrics"]["criteria"]]


def test_the_robustness_section_gives_rates_worst_seeds_and_their_commands(
        summary: dict[str, Any]) -> None:
    (group,) = summary["robustness"]
    html = _robustness_section(summary["robustness"], summary["runs"])
    groups_table, seeded_table = tables(html)
    assert column(groups_table, "seeds") == [str(len(group["seeds"]))]
    assert column(groups_table, "paper: pass rate [95 % CI]")[0].startswith(
        rate_text(group["pass_rate"]["paper"]))
    assert column(groups_table, "verdict: pass rate [95 % CI]")[0].startswith(
        rate_text(group["pass_rate"]["verdict"]))
    body = text(html)
    for worst in group["worst"].values():
        assert worst["rerun"] in body and worst["id"] in body
    assert column(seeded_table, "run") == [r["id"] for r in summary["runs"]
                                           if r.get("seeded_group") == group["id"]]


def test_the_findings_and_claims_are_checked_against_the_numbers(
        summary: dict[str, Any]) -> None:
    body = text(_claims_section(summary["claims"], summary["suite"]["findings"]))
    assert "These results exist to be rendered" in body
    for claim in summary["claims"]:
        assert claim["status"] in body and claim["text"] in body
        for check in claim["checks"]:
            assert check["text"] in body
    assert "documented non-reproduction" in body  # the claim stated not to hold


def test_the_baseline_section_lists_every_compared_metric(summary: dict[str, Any]) -> None:
    baseline = summary["baseline"]
    html = _baseline_section(baseline)
    body = text(html)
    n = len(baseline["regressions"])
    assert f"Compared with {baseline['path']}" in body
    assert f"{n} regression{'s' if n != 1 else ''}" in body
    every = tables(html)[-1]
    assert len(every) - 1 == len(baseline["deltas"])
    assert column(every, "metric")[:3] == [d["metric"] for d in baseline["deltas"][:3]]


def test_the_errors_section_shows_the_machines_error_with_its_text(
        summary: dict[str, Any]) -> None:
    erred = [r for r in summary["runs"] if r.get("error")]
    assert [r["id"] for r in erred] == ["erring/laws.py:dying"]
    body = text(_errors_section(summary["runs"]))
    assert body.startswith("Errors erring/laws.py:dying")
    assert "worker process died" in body


def test_a_related_suite_without_results_gets_the_command_that_writes_them(
        saved: Path, summary: dict[str, Any]) -> None:
    body = text(related_section(summary["suite"]["related"], saved))
    assert body.startswith("Related suites smoke") and "The nominal card with every" in body
    assert f"harness regress --suite smoke --out {saved.parent / 'smoke'}" in body


def group_html(html: str, name: str) -> str:
    """The figures of one group in a report: from its heading to the next heading."""
    start = html.index(f"<h3>{name}</h3>")
    return html[start:html.index("<h", start + 4)]


def test_the_figures_of_a_group_overlay_its_runs_and_name_those_without_telemetry(
        summary: dict[str, Any], report: dict[str, Any]) -> None:
    nominal = group_html(report["html"], "nominal")
    assert nominal.count("<img ") == 4 and "No telemetry" not in nominal
    for title in ("rate tracking", "tracking error", "surface deflections",
                  "network contribution and node count"):
        assert f"alt='nominal: {title}'" in nominal
    erring = group_html(report["html"], "erring")
    assert "No telemetry for: erring/laws.py:raising, erring/laws.py:dying" in erring
    assert "<img " not in erring
    # the run outside the envelope: its stretch outside is hatched and named under them
    outside = group_html(report["html"], "outside_envelope")
    metrics = run_of(summary, "outside_envelope/di+sorbfn")["metrics"]
    excursion = metrics["envelope"]["excursions"][0]
    assert outside.count("<img ") == 4
    assert f"{fmt(excursion['start_s'])}–{fmt(excursion['end_s'])} s alt_ft &gt; 35000" in outside


def test_the_report_has_every_section_in_order_without_flying(
        report: dict[str, Any]) -> None:
    html = report["html"]
    at = [html.find(f"id='{section}'") for section in SECTION_IDS]
    assert -1 not in at, [s for s, i in zip(SECTION_IDS, at, strict=True) if i < 0]
    assert at == sorted(at)
    assert report["histories_computed"] == 0  # the margins were read, not flown again
    assert "Analyses that could not be done" not in html
    for external in ("http://", "https://", "<script", "<link"):
        assert external not in html


def test_the_analysis_sections_give_the_numbers_the_verdict_judged(
        summary: dict[str, Any], report: dict[str, Any]) -> None:
    hq_run, margins_run = run_of(summary, "hq_steps/di"), run_of(summary, "hq_margins/di+sorbfn")
    page = tables(report["html"])
    hq_table = next(t for t in page if t[0][:2] == ["run", "controller"] and "T_R [s]" in t[0])
    assert column(hq_table, "run") == ["hq_steps/di"]
    assert column(hq_table, "T_R [s]") == [fmt(criterion(hq_run, "roll_mode_tau")["value"])]
    assert column(hq_table, "roll overshoot [%]") == [
        fmt(criterion(hq_run, "roll_overshoot")["value"])]
    over_time = next(t for t in page if t[0][0] == "loop" and "frozen PM min [deg]" in t[0])
    axes_pm = [float(v) for v in column(over_time, "frozen PM min [deg]")[:len(AXES)]]
    assert fmt(min(axes_pm)) == fmt(criterion(margins_run, "axis_phase_margin")["value"])
    axes_gm = [float(v) for v in column(over_time, "frozen GM min [dB]")[:len(AXES)]]
    assert fmt(min(axes_gm)) == fmt(criterion(margins_run, "axis_gain_margin")["value"])
    on_off = next(t for t in page if t[0][:2] == ["condition", "controller"])
    rows = {(r[0], r[1]): dict(zip(on_off[0], r, strict=True)) for r in on_off[1:]}
    assert rows[("nominal", "di+sorbfn")]["axes PM [deg]"] == fmt(
        criterion(margins_run, "axis_phase_margin")["value"])
    assert rows[("nominal", "di+sorbfn")]["input disk GM [dB]"] == fmt(
        criterion(margins_run, "input_disk_margin")["value"])
    assert rows[("nominal", "di")]["T_R [s]"] == fmt(criterion(hq_run, "roll_mode_tau")["value"])


def test_the_saved_margins_read_back_as_written_and_are_the_verdicts(
        saved: Path, summary: dict[str, Any], tmp_path: Path) -> None:
    run = run_of(summary, "hq_margins/di+sorbfn")
    (history,) = load_histories(saved / run["out_dir"] / MARGINS_FILE)
    assert history.instants_s == (10.0,)
    worst = history.worst(AXES, "phase_margin_deg")
    assert worst.value == pytest.approx(criterion(run, "axis_phase_margin")["value"], rel=1e-12)
    (again,) = load_histories(save_histories(tmp_path / MARGINS_FILE, [history]))
    for first, second in zip(history.results, again.results, strict=True):
        assert first is not None and second is not None
        assert first.loops == second.loops and first.disk == second.disk
        np.testing.assert_array_equal(first.omega_radps, second.omega_radps)
        for loop, response in first.response.items():
            np.testing.assert_array_equal(response, second.response[loop])
    assert not (saved / run_of(summary, "nominal/di")["out_dir"] / MARGINS_FILE).exists()


@pytest.mark.parametrize(("spoil", "says"), [
    (lambda s: s["runs"][1].pop("status"), "runs[1] (nominal/di+sorbfn) has no 'status'"),
    (lambda s: s["robustness"][0]["worst"]["paper"].pop("rerun"),
     "robustness[0] (seeded/di+sorbfn/noise).worst.paper has no 'rerun'"),
    (lambda s: s["claims"][0]["checks"][0].pop("expr"), "claims[0].checks[0] has no 'expr'"),
    (lambda s: s["baseline"]["deltas"][0].pop("metric"), "baseline.deltas[0] has no 'metric'"),
    (lambda s: s.update(runs={"nominal/di": {}}), "'runs' is dict, not a list"),
])
def test_a_summary_missing_a_field_is_refused_in_one_line_naming_it(
        summary: dict[str, Any], saved: Path, spoil: Any, says: str) -> None:
    broken = copy.deepcopy(summary)
    spoil(broken)
    with pytest.raises(SummaryError) as caught:
        render_suite_report(broken, saved)
    assert str(caught.value) == f"summary.json: {says}"


def test_an_unreadable_margins_file_is_named_in_the_report_not_a_crash(
        summary: dict[str, Any], tmp_path: Path) -> None:
    run = run_of(summary, "hq_margins/di+sorbfn")
    shutil.copytree(RESULTS / run["out_dir"], tmp_path / run["out_dir"])
    (tmp_path / run["out_dir"] / MARGINS_FILE).write_bytes(b"not a zip archive")
    body = text(_analysis_sections([run], tmp_path))
    assert "Analyses that could not be done hq_margins/di+sorbfn ValueError" in body
    assert f"{MARGINS_FILE}: not a margins file" in body


def test_the_single_run_plots_are_drawn_from_saved_telemetry(
        saved: Path, summary: dict[str, Any], tmp_path: Path) -> None:
    run = run_of(summary, "nominal/di+sorbfn")
    tel = read_telemetry(saved / run["out_dir"] / TELEMETRY_FILE)
    written = write_run_plots(tmp_path, tel, surface_limits_deg(),
                              run["metrics"].get("fault_windows_s") or {}, run["id"],
                              error_limits(run["metrics"]["criteria"]))
    assert [p.name for p in written] == list(RUN_PLOT_FILES)
    for path in written:
        image = matplotlib.image.imread(path)
        assert image.shape[0] > 200 and image.shape[1] > 400
        assert np.ptp(image[..., :3]) > 0.5  # drawn, not blank


# --- the page in a browser ---------------------------------------------------------------------
def test_the_report_renders_in_headless_chromium_with_every_section_and_image(
        report: dict[str, Any], chromium: Any, tmp_path: Path) -> None:
    page = chromium.open(report["path"])
    assert page.console == []
    ids = set(page.ids)
    assert set(SECTION_IDS) <= ids, set(SECTION_IDS) - ids
    headings = {text for tag, _, text in page.headings if tag == "h2"}
    assert {"Runs", "Robustness: pass rates over seeds", "Findings", "Baseline", "Figures",
            "Handling qualities", "Stability margins", "Errors"} <= headings
    assert page.images == report["html"].count("<img ") >= 3 * 4  # three groups' figures

    assert page.broken_images == []
    # the checks can fail: a broken image and a script error are seen
    bad = tmp_path / "bad.html"
    bad.write_text("<html><body><h2 id='x'>x</h2><img alt='broken' "
                   "src='data:image/png;base64,AAAA'><script>undefinedFunction();</script>"
                   "</body></html>")
    opened = chromium.open(bad)
    assert opened.broken_images == ["broken"] and opened.ids == ["x"]
    assert any("undefinedFunction" in line for line in opened.console)


def test_the_svg_folder_holds_the_figures_the_report_links_to(tmp_path: Path,
                                                                summary: dict[str, Any]) -> None:
    # a suite draws its report's figures (and writes their SVGs) while its runs fly, before
    # the report is written: what the report removes is what it does not link to
    folder = tmp_path / "suite"
    shutil.copytree(RESULTS, folder)
    nominal = copy.deepcopy(summary)
    nominal["runs"] = [r for r in nominal["runs"] if (r.get("group") or r["id"]) == "nominal"]
    figures = folder / SVG_FOLDER
    figures.mkdir()
    (figures / "run-an-earlier-group-1.svg").write_text("<svg/>", encoding="utf-8")
    drawn = [group_figures(job) for job in figure_jobs(nominal["runs"], folder, figures)]
    html = write_suite_report(nominal, folder, svg=True,
                              map_groups=lambda draw, jobs: drawn).read_text(encoding="utf-8")
    linked = sorted(re.findall(rf"href='{SVG_FOLDER}/(run-[^']+\.svg)'", html))
    assert linked == [f"run-nominal-{k}.svg" for k in (1, 2, 3, 4)]
    assert sorted(p.name for p in figures.iterdir()) == linked
    write_suite_report(nominal, folder)  # without --svg: none
    assert list(figures.iterdir()) == []
