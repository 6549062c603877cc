"""Regression suites without flying: baselines, junit, suite files, claims, report."""

from __future__ import annotations

import copy
import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from harness.batch.baseline import (
    DEFAULT_TOLERANCES,
    BaselineError,
    Tolerance,
    compare,
    flatten_metrics,
    load_baseline,
    make_baseline,
    parse_tolerance,
    tolerance_for,
    write_baseline,
)
from harness.batch.regress import exit_code_for, junit_xml
from harness.batch.suite import (
    SuiteError,
    evaluate_claims,
    load_suite_file,
    parse_check,
    resolve_suite,
)
from harness.core.record import TELEMETRY_FILE, write_telemetry
from harness.report.suite import render_suite_report


def metrics(roll_err: float = 0.5, nodes: int = 7, passed: bool = True,
            verdict: str = "PASS") -> dict[str, Any]:
    """Metrics shaped as harness.flight.run writes them."""
    return {
        "card": "roll_doublet_stab_lock", "controller": "di+sorbfn", "seed": 0,
        "verdict": verdict, "abort_reason": None,
        "criteria": [
            {"name": "roll_error", "value": roll_err, "limit": 1.0, "passed": passed,
             "unit": "deg/s"},
            {"name": "roll_nodes", "value": float(nodes), "limit": 15.0, "passed": nodes <= 15,
             "unit": "nodes"},
        ],
        "max_error_dps": {"roll_error": {"roll": roll_err, "pitch": 0.2, "yaw": 0.1}},
        "node_count": {"roll": {"max": nodes, "final": nodes - 2},
                       "pitch": {"max": 3, "final": 3}, "yaw": {"max": 1, "final": 1}},
        "time_saturated_s": 0.4, "duration_s": 60.0, "wall_time_s": 0.8,
        "realtime_factor": 75.0, "trim": {"alpha_deg": 2.4},
    }


# --- baselines ------------------------------------------------------------------------------
def test_flatten_metrics_names() -> None:
    flat = flatten_metrics(metrics())
    assert flat["max_error_dps.roll_error.roll"] == 0.5
    assert flat["node_count.roll.max"] == 7.0
    assert flat["criteria.roll_error.value"] == 0.5
    assert flat["criteria.roll_error.passed"] is True
    assert "wall_time_s" not in flat and "verdict" not in flat and "seed" not in flat


def _baseline_of(**kwargs: Any) -> dict[str, Any]:
    return make_baseline({"run": ("PASS", metrics(**kwargs))}, suite="t")


def test_worsened_metric_beyond_tolerance_is_a_regression_even_when_passing() -> None:
    base = _baseline_of(roll_err=0.50)
    # 0.50 -> 0.60 deg/s: worse by 0.10 > max(0.05, 5 % of 0.5); the run still passes
    result = compare(base, {"run": ("PASS", metrics(roll_err=0.60))}, DEFAULT_TOLERANCES)
    regressed = {d.metric for d in result.regressions}
    assert "max_error_dps.roll_error.roll" in regressed
    assert "criteria.roll_error.value" in regressed
    assert result.regressed_runs() == {"run"}


def test_worsening_within_tolerance_is_not_a_regression() -> None:
    base = _baseline_of(roll_err=0.50)
    result = compare(base, {"run": ("PASS", metrics(roll_err=0.54))}, DEFAULT_TOLERANCES)
    assert result.regressions == ()
    delta = next(d for d in result.deltas if d.metric == "max_error_dps.roll_error.roll")
    assert delta.status == "ok"
    assert delta.delta == pytest.approx(0.04)
    assert delta.allowed == pytest.approx(0.05)


def test_improvement_and_node_count_tolerance() -> None:
    base = _baseline_of(roll_err=0.50, nodes=7)
    result = compare(base, {"run": ("PASS", metrics(roll_err=0.20, nodes=9))},
                     DEFAULT_TOLERANCES)
    status = {d.metric: d.status for d in result.deltas}
    assert status["max_error_dps.roll_error.roll"] == "improved"
    assert status["node_count.roll.max"] == "ok"  # +2 nodes is within abs 2
    result = compare(base, {"run": ("PASS", metrics(nodes=10))}, DEFAULT_TOLERANCES)
    assert {d.metric for d in result.regressions} >= {"node_count.roll.max"}


def test_lost_pass_within_tolerance_is_marginal_and_beyond_it_a_regression() -> None:
    base = _baseline_of(roll_err=0.99)
    # 0.99 -> 1.01 crosses the 1.0 limit by a rounding-level change: marginal
    result = compare(base, {"run": ("FAIL", metrics(roll_err=1.01, passed=False,
                                                    verdict="FAIL"))}, DEFAULT_TOLERANCES)
    assert result.regressions == ()
    status = {d.metric: d.status for d in result.deltas}
    assert status["verdict"] == status["criteria.roll_error.passed"] == "marginal"
    # 0.99 -> 1.3 is a real loss
    result = compare(base, {"run": ("FAIL", metrics(roll_err=1.3, passed=False,
                                                    verdict="FAIL"))}, DEFAULT_TOLERANCES)
    regressed = {d.metric for d in result.regressions}
    assert {"verdict", "criteria.roll_error.passed"} <= regressed


def test_missing_run_and_metric() -> None:
    base = _baseline_of()
    result = compare(base, {"run": ("ERROR", None), "new": ("PASS", metrics())},
                     DEFAULT_TOLERANCES)
    assert result.new_runs == ("new",)
    assert any(d.status == "missing" for d in result.regressions)


def test_tolerance_parsing_and_precedence() -> None:
    pattern, tol = parse_tolerance("max_error_dps.*=abs:0.2,rel:0.1")
    assert (pattern, tol) == ("max_error_dps.*", Tolerance(abs=0.2, rel=0.1))
    tolerances = (*DEFAULT_TOLERANCES, (pattern, tol))
    assert tolerance_for("max_error_dps.x.roll", tolerances) == tol
    assert tolerance_for("node_count.roll.max", tolerances) == Tolerance(abs=2.0)
    assert tol.allowed(5.0) == pytest.approx(0.5)
    for bad in ("max_error_dps.*", "x=abs:-1", "x=abs:one", "x=big:1", "=abs:1"):
        with pytest.raises(BaselineError):
            parse_tolerance(bad)


def test_baseline_file_round_trip_and_bad_files(tmp_path: Path) -> None:
    path = tmp_path / "b" / "baseline.json"
    write_baseline(path, _baseline_of())
    loaded = load_baseline(path)
    assert loaded["runs"]["run"]["metrics"]["node_count.roll.max"] == 7.0
    with pytest.raises(BaselineError, match="not found"):
        load_baseline(tmp_path / "nope.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(BaselineError, match="JSON"):
        load_baseline(tmp_path / "bad.json")
    (tmp_path / "other.json").write_text(json.dumps({"format": "x", "version": 1}))
    with pytest.raises(BaselineError, match="format"):
        load_baseline(tmp_path / "other.json")


# --- summaries, junit, exit codes -------------------------------------------------------
def record(run_id: str, status: str, expect: str = "PASS", *, crashed: bool = False,
           regressed: bool = False) -> dict[str, Any]:
    m = None if status == "ERROR" else metrics(verdict=status, passed=status == "PASS")
    as_expected = status != "ERROR" and not crashed and expect in ("ANY", status)
    return {
        "id": run_id, "card": "/c.yaml", "card_name": "c", "controller": "di", "seed": 0,
        "overrides": {}, "group": run_id.split("/")[0], "expect": expect, "status": status,
        "as_expected": as_expected, "crashed": crashed or status == "ERROR",
        "reason": "crash: RuntimeError: boom" if crashed else None,
        "error": "Traceback\nRuntimeError: boom" if status == "ERROR" else None,
        "out_dir": f"runs/{run_id.replace('/', '__')}", "wall_time_s": 1.0, "metrics": m,
        "regressed": regressed,
        "regressions": [{"metric": "node_count.roll.max", "baseline": 3, "current": 9,
                         "allowed": 1, "tolerance": "abs 1"}] if regressed else [],
    }


def summary_of(records: list[dict[str, Any]]) -> dict[str, Any]:
    return {"suite": {"name": "t", "source": "t.yaml", "description": "d"},
            "created_utc": "2026-12-14T00:00:00Z", "executor": "pool", "wall_time_s": 3.0,
            "counts": {}, "exit_code": 1, "exit_meaning": "x", "runs": records, "claims": [],
            "baseline": None}


def test_junit_has_one_testcase_per_run_with_failures_and_errors_marked() -> None:
    records = [
        record("a/di", "PASS"),
        record("a/di+rbf", "FAIL"),                   # expected PASS: failure
        record("a/di+sorbfn", "FAIL", expect="FAIL"),  # as expected: passes
        record("b", "ABORTED"),                      # aborted: failure
        record("c", "ABORTED", crashed=True),        # crash: error
        record("d", "ERROR"),                        # worker died: error
        record("e", "PASS", regressed=True),         # regression: failure
    ]
    root = ET.fromstring(junit_xml(summary_of(records)))
    cases = root.findall("./testsuite/testcase")
    assert [c.get("name") for c in cases] == [r["id"] for r in records]
    outcome = {c.get("name"): [child.tag for child in c if child.tag != "system-out"]
               for c in cases}
    assert outcome == {"a/di": [], "a/di+rbf": ["failure"], "a/di+sorbfn": [],
                       "b": ["failure"], "c": ["error"], "d": ["error"], "e": ["failure"]}
    assert cases[6].find("failure").get("type") == "regression"
    suite = root.find("testsuite")
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("7", "3", "2")


def test_exit_code_failure_outranks_regression() -> None:
    class Cmp:
        regressions = ("x",)

    ok = [record("a", "PASS"), record("b", "FAIL", expect="FAIL")]
    assert exit_code_for(ok, None) == 0
    assert exit_code_for(ok, Cmp()) == 3
    assert exit_code_for([*ok, record("c", "ABORTED")], Cmp()) == 1


# --- suite files and claims ------------------------------------------------------------
def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def test_suite_file_expands_controllers_and_expectations(tmp_path: Path) -> None:
    suite = load_suite_file(_write(tmp_path / "s.yaml", """
name: s
defaults: {overrides: {duration_s: 5}, seed: 2}
tolerances: {"node_count.*": {abs: 3}}
runs:
  - card: nominal
    controllers: [di, di+rbf, di+sorbfn]
    expect: {di: fail}
    controller_overrides: {di+rbf: {duration_s: 4}}
  - card: nominal
    id: nominal_long
    overrides: {duration_s: 8}
    expect: any
  - card: nominal
    id: separate_di
    overrides: {controller.mode: di}
  - card: nominal
    id: separate_rbf
    overrides: {controller.mode: di+rbf}
claims:
  - text: fewer nodes
    checks: ["nominal/di+sorbfn: nodes_max < 0.5 * nominal/di+rbf: nodes_max"]
"""))
    ids = [r.run_id for r in suite.runs]
    assert ids == ["nominal/di", "nominal/di+rbf", "nominal/di+sorbfn", "nominal_long",
                   "separate_di", "separate_rbf"]
    assert [r.expect for r in suite.runs] == ["FAIL", "PASS", "PASS", "ANY", "PASS", "PASS"]
    assert suite.runs[3].group == "nominal_long"
    assert suite.runs[4].group == suite.runs[5].group == "nominal duration_s=5"
    assert dict(suite.runs[0].overrides) == {"duration_s": 5, "controller.mode": "di"}
    assert dict(suite.runs[1].overrides) == {"duration_s": 4, "controller.mode": "di+rbf"}
    assert dict(suite.runs[3].overrides) == {"duration_s": 8}
    assert {r.seed for r in suite.runs} == {2}
    assert suite.runs[4].controller == "di" and suite.runs[3].controller is None
    assert suite.runs[0].group == suite.runs[2].group == "nominal"
    assert suite.tolerances == (("node_count.*", Tolerance(abs=3.0)),)
    assert suite.runs[0].card_path.name == "nominal.yaml"


@pytest.mark.parametrize("text, message", [
    ("name: s\nruns: []\n", "runs"),
    ("name: s\nruns: [{card: no_such_card}]\n", "no shipped card"),
    ("name: s\nruns: [{card: nominal}, {card: nominal}]\n", "appears twice"),
    ("name: s\nruns: [{card: nominal, expect: maybe}]\n", "expect"),
    ("name: s\nruns: [{card: nominal, controllers: [pid]}]\n", "controllers"),
    ("name: s\nruns: [{card: nominal}]\nclaims: [{text: t, checks: ['nominal: x < y: z']}]\n",
     "no run 'y'"),
    ("name: s\nruns: [{card: nominal}]\nclaims: [{text: t, checks: ['nominal: x << 3']}]\n",
     "LEFT OP RIGHT"),
    ("name: s\nruns: [{card: nominal}]\nclaims: [{text: t, checks: ['nominal: x < PASS']}]\n",
     "== or !="),
    ("[1, 2]\n", "mapping"),
    ("name: s\nruns: [{card: nominal, bogus: 1}]\n", "bogus"),
    ("name: s\nruns: [{card: nominal, controllers: [di], controller_overrides: {di+rbf: {}}}]\n",
     "controller_overrides"),
])
def test_bad_suite_files_are_one_clear_error(tmp_path: Path, text: str, message: str) -> None:
    path = _write(tmp_path / "bad.yaml", text)
    with pytest.raises(SuiteError, match=message) as info:
        load_suite_file(path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_resolve_suite_needs_exactly_one_source(tmp_path: Path) -> None:
    with pytest.raises(SuiteError, match="either"):
        resolve_suite(None, None)
    with pytest.raises(SuiteError, match="no shipped suite"):
        resolve_suite(None, "no_such_suite")
    with pytest.raises(SuiteError, match="no such suite"):
        resolve_suite(str(tmp_path / "missing"), None)
    with pytest.raises(SuiteError, match="no \\*.yaml cards"):
        resolve_suite(str(tmp_path), None)


def test_claims_hold_fail_or_cannot_be_evaluated_by_the_numbers() -> None:
    records = {
        "s/di+rbf": {"status": "PASS", "metrics": metrics(roll_err=4.0, nodes=36)},
        "s/di+sorbfn": {"status": "PASS", "metrics": metrics(roll_err=0.6, nodes=9)},
        "s/di": {"status": "ERROR", "metrics": None},
    }

    from harness.batch.suite import Claim

    def claim(*checks: str) -> Claim:
        return Claim(text="t", checks=tuple(parse_check(c) for c in checks))

    results = evaluate_claims([
        claim("s/di+sorbfn: err_roll_dps < s/di+rbf: err_roll_dps",
              "s/di+sorbfn: nodes_max < 15",
              "s/di+sorbfn: node_count.roll.final <= 0.25 * s/di+rbf: node_count.roll.max"),
        claim("s/di+rbf: err_roll_dps < 1", "s/di+sorbfn: err_roll_dps < 1"),
        claim("s/di: err_roll_dps > 1"),
        claim("s/di: verdict == ERROR", "s/di+rbf: verdict != FAIL"),
    ], records)
    assert [r["status"] for r in results] == ["HOLDS", "DOES NOT HOLD", "CANNOT BE EVALUATED",
                                              "HOLDS"]
    first = results[0]["checks"]
    assert first[0]["left"] == 0.6 and first[0]["right"] == 4.0
    assert "0.6 < " in first[0]["text"] and "4 : holds" not in first[0]["text"]
    assert first[2]["right"] == pytest.approx(9.0)  # 0.25 * 36
    assert results[1]["checks"][0]["holds"] is False
    assert "(missing)" in results[2]["checks"][0]["text"]


def test_a_claim_decided_within_tolerance_is_marginal_and_meets_either_expectation() -> None:
    from harness.batch.suite import Claim

    records = {"a": {"status": "PASS", "metrics": metrics(roll_err=1.03)},
               "b": {"status": "PASS", "metrics": metrics(roll_err=0.5)}}

    def claim(check: str, expect: str = "holds") -> Claim:
        return Claim("t", (parse_check(check),), note="n", expect=expect)

    near, clear, near_not = evaluate_claims(
        [claim("a: err_roll_dps < 1"), claim("b: err_roll_dps > 1"),
         claim("a: err_roll_dps > 1", expect="does not hold")], records)
    assert near["status"] == "MARGINAL" and near["as_expected"]
    assert near["checks"][0]["marginal"] and "(marginal)" in near["checks"][0]["text"]
    assert clear["status"] == "DOES NOT HOLD" and not clear["as_expected"]
    assert near_not["status"] == "MARGINAL" and near_not["as_expected"]


# --- the report from constructed summaries and telemetry --------------------------------
def _telemetry(n: int, gain: float) -> dict[str, np.ndarray]:
    t = np.arange(n) / 100.0
    cols: dict[str, np.ndarray] = {"time_s": t}
    for letter, axis in (("p", "roll"), ("q", "pitch"), ("r", "yaw")):
        cmd = 0.3 * np.sign(np.sin(t))
        cols[f"{letter}_cmd_radps"] = cmd
        cols[f"{letter}_ref_radps"] = cmd * 0.9
        cols[f"{letter}_radps"] = cmd * gain
        cols[f"{letter}_err_radps"] = cmd * (gain - 0.9)
        cols[f"{axis}_net_out_radps2"] = np.sin(t) * gain
        cols[f"{axis}_node_count"] = np.minimum(t // 1.0, 9)
    for s in ("aileron_left", "aileron_right", "stab_left", "stab_right", "rudder_left",
              "rudder_right"):
        cols[f"{s}_pos_rad"] = 0.01 * np.cos(t)
    return cols


def test_report_is_self_contained_with_tables_figures_claims_and_deltas(tmp_path: Path) -> None:
    records = [record("s/di", "FAIL", expect="FAIL"), record("s/di+sorbfn", "PASS"),
               record("other", "ERROR")]
    for i, r in enumerate(records[:2]):
        write_telemetry(tmp_path / r["out_dir"] / TELEMETRY_FILE, _telemetry(600, 0.8 + 0.1 * i))
    summary = summary_of(records)
    summary["claims"] = evaluate_claims(
        [__import__("harness.batch.suite", fromlist=["Claim"]).Claim(
            "SORBFN has fewer nodes", (parse_check("s/di+sorbfn: nodes_max < 15"),))],
        {r["id"]: r for r in records})
    base = make_baseline({"s/di+sorbfn": ("PASS", metrics(nodes=3))})
    cmp_ = compare(base, {"s/di+sorbfn": ("PASS", metrics(nodes=9))}, DEFAULT_TOLERANCES)
    from dataclasses import asdict
    summary["baseline"] = {
        "path": "b.json", "created_utc": "x", "tolerances": [["node_count.*", "abs 1"]],
        "regressions": [asdict(d) for d in cmp_.regressions],
        "regressed_runs": sorted(cmp_.regressed_runs()), "new_runs": [], "missing_runs": [],
        "deltas": [asdict(d) for d in cmp_.deltas],
    }
    html = render_suite_report(summary, tmp_path)
    assert html.count("<img ") == 4  # one group with telemetry: four overlaid figures
    assert html.count("data:image/png;base64,") == 4
    for external in ("http://", "https://", "<script", "<link"):
        assert external not in html
    assert "HOLDS" in html and "SORBFN has fewer nodes" in html
    assert "node_count.roll.max" in html and "regressed" in html
    assert "No telemetry for: other" in html and "RuntimeError: boom" in html
    ET.fromstring(html.replace("<!DOCTYPE html>", "").replace("<br>", ""))  # well formed


def test_a_reused_figure_draws_what_a_new_one_draws(tmp_path: Path) -> None:
    import re

    from harness.report import suite as report

    jobs = []
    for i, gain in enumerate((0.8, 1.3)):  # two groups, different lines and limits
        r = record(f"g{i}/di", "PASS")
        r["group"] = f"g{i}"
        write_telemetry(tmp_path / r["out_dir"] / TELEMETRY_FILE, _telemetry(700 + 100 * i, gain))
        jobs.append((f"g{i}", [r], tmp_path, None))

    def pngs(job) -> list[str]:
        return re.findall(r"base64,([^']+)'", "".join(report.group_figures(job)))

    first, _, again = pngs(jobs[0]), pngs(jobs[1]), pngs(jobs[0])
    report._FIGURES.clear()
    assert len(first) == 4 and first == again == pngs(jobs[0])


def test_a_reused_figure_keeps_nothing_of_the_last_in_a_panel_left_empty(
        tmp_path: Path) -> None:
    import re

    from harness.report import suite as report

    jobs = []
    for i, extra in enumerate((True, False)):  # the second has no error to draw
        r = record(f"e{i}/di", "PASS")
        r["group"] = f"e{i}"
        tel = _telemetry(700, 1.3)
        if extra:
            for letter in "pqr":
                tel[f"{letter}_model_radps"] = 5.0 * tel[f"{letter}_cmd_radps"]
                tel[f"{letter}_sensed_radps"] = tel[f"{letter}_radps"]
        write_telemetry(tmp_path / r["out_dir"] / TELEMETRY_FILE, tel)
        jobs.append((f"e{i}", [r], tmp_path, None))

    def pngs(job) -> list[str]:
        return re.findall(r"base64,([^']+)'", "".join(report.group_figures(job)))

    pngs(jobs[0])
    after = pngs(jobs[1])
    report._FIGURES.clear()
    assert after == pngs(jobs[1])


def test_a_thinned_line_keeps_its_extremes_in_order() -> None:
    from harness.report.figures import envelope

    t = np.arange(100_000) / 100.0
    y = np.sin(t)
    y[12_345] = 7.0  # one sample's spike
    y[54_321] = np.nan
    x_thin, y_thin = envelope(t, y, points=2000)
    assert len(y_thin) <= 2100 and np.all(np.diff(x_thin) > 0)
    assert np.nanmax(y_thin) == 7.0 and np.nanmin(y_thin) == pytest.approx(-1.0, abs=1e-6)
    head = y[:500]
    assert envelope(t[:500], head, points=2000)[1] is head  # short lines are drawn as they are


def test_report_survives_missing_and_truncated_telemetry(tmp_path: Path) -> None:
    records = [record("a", "PASS")]
    (tmp_path / "runs" / "a").mkdir(parents=True)
    (tmp_path / "runs" / "a" / TELEMETRY_FILE).write_bytes(b"PAR1 truncated")
    html = render_suite_report(summary_of(copy.deepcopy(records)), tmp_path)
    assert "No telemetry for: a" in html


def test_marginal_criteria_are_those_within_tolerance_of_their_limit() -> None:
    from harness.batch.baseline import marginal_criteria

    near = metrics(roll_err=1.03, passed=False, verdict="FAIL")
    assert marginal_criteria(near, DEFAULT_TOLERANCES) == ["roll_error"]
    assert marginal_criteria(metrics(roll_err=0.97), DEFAULT_TOLERANCES) == ["roll_error"]
    assert marginal_criteria(metrics(roll_err=1.2, passed=False), DEFAULT_TOLERANCES) == []
    ungated = metrics(roll_err=1.0)
    ungated["criteria"][0]["gate"] = False
    assert marginal_criteria(ungated, DEFAULT_TOLERANCES) == []


# --- a card without criteria, and the output folder -------------------------------------------
def test_an_unchecked_run_is_not_a_pass_in_a_suite(tmp_path: Path) -> None:
    from harness.batch.executors import RunOutcome, RunSpec
    from harness.batch.regress import _counts, _record
    from harness.batch.suite import SuiteRun

    def outcome(run_id: str, verdict: str) -> RunOutcome:
        spec = RunSpec(run_id=run_id, card_path="c.yaml", out_dir=str(tmp_path / run_id))
        return RunOutcome(spec, {**metrics(), "verdict": verdict, "criteria": []})

    runs = [SuiteRun(f"r{i}", Path("c.yaml"), (), 0, expect, f"r{i}", None)
            for i, expect in enumerate(("PASS", "UNCHECKED", "ANY"))]
    records = [_record(run, outcome(run.run_id, "UNCHECKED"), tmp_path, DEFAULT_TOLERANCES)
               for run in runs]
    assert [r["status"] for r in records] == ["UNCHECKED"] * 3
    assert [r["as_expected"] for r in records] == [False, True, True]
    assert _counts(records)["UNCHECKED"] == 3
    assert exit_code_for(records, None) == 1
    html = render_suite_report(summary_of(records), tmp_path)
    assert "UNCHECKED" in html


def test_an_unchecked_campaign_run_is_not_counted_as_passed() -> None:
    from harness.analysis.campaign import aggregate

    results = [{"k": k, "status": status, "run_seed": k, "params": {}, "metrics": metrics()}
               for k, status in enumerate(("PASS", "UNCHECKED"))]
    agg = aggregate(results, worst=2)
    assert agg["counts"]["UNCHECKED"] == 1 and agg["counts"]["PASS"] == 1
    assert agg["pass_rate"]["passed"] == 1 and agg["pass_rate"]["of"] == 2


def test_stale_run_folders_of_an_earlier_suite_are_removed(tmp_path: Path) -> None:
    from harness.batch.executors import RunSpec
    from harness.batch.regress import remove_stale_runs

    runs = tmp_path / "runs"
    for name in ("kept", "stale"):
        (runs / name).mkdir(parents=True)
        (runs / name / "metrics.json").write_text("{}")
    (runs / "not_a_run").mkdir()           # no metrics.json: not ours to remove
    (runs / "a_file").write_text("left alone")
    spec = RunSpec(run_id="kept", card_path="c.yaml", out_dir=str(runs / "kept"))
    assert remove_stale_runs(tmp_path, [spec]) == [runs / "stale"]
    assert sorted(p.name for p in runs.iterdir()) == ["a_file", "kept", "not_a_run"]


def test_a_related_suite_is_linked_when_its_results_are_beside_else_its_command_given(
        tmp_path: Path) -> None:
    from harness.report.sections import related_section

    related = [{"suite": "robustness", "text": "The 200 Hz groups."}]
    here = tmp_path / "paper"
    here.mkdir()
    missing = "".join(related_section(related, here))
    assert "harness regress --suite robustness --out" in missing and "href" not in missing
    other = tmp_path / "robustness"
    other.mkdir()
    (other / "report.html").write_text("<html></html>")
    (other / "summary.json").write_text(json.dumps(
        {"created_utc": "2026-01-01T00:00:00Z", "exit_code": 0, "exit_meaning": "ok"}))
    linked = "".join(related_section(related, here))
    assert "href='../robustness/report.html'" in linked and "2026-01-01T00:00:00Z" in linked
    assert related_section([], here) == []


def test_a_decimated_trace_keeps_every_nth_row_and_the_last() -> None:
    from harness.core.record import TRACE_ROWS, decimated, trace_step

    tel = _telemetry(6001, 0.8)
    step = trace_step(6001)
    assert step == 11 and trace_step(TRACE_ROWS) == 1
    trace = decimated(tel, step)
    assert len(trace["time_s"]) <= TRACE_ROWS + 1
    assert trace["time_s"][-1] == tel["time_s"][-1]
    np.testing.assert_array_equal(trace["p_radps"][:3], tel["p_radps"][[0, 11, 22]])
    assert set(trace) == set(tel)


def test_an_unknown_keep_telemetry_is_one_line_and_exit_2(tmp_path: Path, capsys) -> None:
    from harness.cli import main

    code = main(["regress", "--suite", "smoke", "--out", str(tmp_path / "o"),
                 "--keep-telemetry", "some"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--keep-telemetry" in err and "failed" in err
    assert not (tmp_path / "o").exists()


def test_run_plots_drawn_in_two_processes_are_those_drawn_in_one(tmp_path: Path) -> None:
    import matplotlib.image

    from harness.report import figures as report
    from harness.report.plots import RUN_PLOT_FILES, surface_limits_deg, write_run_plots

    tel = _telemetry(900, 1.1)
    args = (tel, surface_limits_deg(), {"fault": (2.0, 5.0)}, "t", None)
    (tmp_path / "two").mkdir()
    forked = write_run_plots(tmp_path / "two", *args)  # a forked child draws two of four
    assert [p.name for p in forked] == list(RUN_PLOT_FILES)
    (tmp_path / "one").mkdir()
    runs, windows = [("t", tel)], {"fault": (2.0, 5.0)}
    figures = [report.rate_tracking_figure(runs, "t", windows),
               report.tracking_error_figure(runs, "t", windows, None),
               report.surfaces_figure(runs, "t", windows, args[1]),
               report.network_figure(runs, "t", windows)]
    for name, fig in zip(RUN_PLOT_FILES, figures, strict=True):
        fig.savefig(tmp_path / "one" / name, dpi=90)
        np.testing.assert_array_equal(matplotlib.image.imread(tmp_path / "one" / name),
                                      matplotlib.image.imread(tmp_path / "two" / name))


_PLOTTER_SCRIPT = """
import os, signal, sys
from pathlib import Path
import numpy as np
from harness.report.plots import RunPlotter, surface_limits_deg, write_run_plots

out = Path(sys.argv[1])
tel = dict(np.load(out / "tel.npz"))
args = (tel, surface_limits_deg(), {"fault": (2.0, 5.0)}, "t", {"true-model": {"roll": 1.0}},
        [{"start_s": 3.0, "end_s": 4.0}])
with RunPlotter.start() as plotter:
    assert plotter._pid is not None  # two processors, fork, one thread: it runs
    write_run_plots(out / "plotter", *args, plotter=plotter)
with RunPlotter.start() as plotter:  # a plotter that died: this process draws
    os.kill(plotter._pid, signal.SIGKILL)
    write_run_plots(out / "killed", *args, plotter=plotter)
with RunPlotter.start() as plotter:  # sent nothing: it is ended, having written nothing
    pid = plotter._pid
try:
    os.waitpid(pid, 0)
except ChildProcessError:  # reaped when the plotter was left
    print("reaped")
"""


def test_run_plots_drawn_by_a_plotter_started_before_the_flight_are_those_drawn_here(
        tmp_path: Path) -> None:
    import subprocess
    import sys

    import matplotlib.image

    from harness.report.plots import RUN_PLOT_FILES, surface_limits_deg, write_run_plots

    tel = _telemetry(900, 1.1)
    args = (tel, surface_limits_deg(), {"fault": (2.0, 5.0)}, "t", {"true-model": {"roll": 1.0}},
            [{"start_s": 3.0, "end_s": 4.0}])
    for name in ("here", "plotter", "killed"):
        (tmp_path / name).mkdir()
    write_run_plots(tmp_path / "here", *args)
    np.savez(tmp_path / "tel.npz", **tel)
    # the plotter forks only in a process of one thread; a fresh one, whatever ran before
    proc = subprocess.run([sys.executable, "-c", _PLOTTER_SCRIPT, str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert (proc.returncode, proc.stdout.strip()) == (0, "reaped"), proc.stderr[-2000:]
    for name in RUN_PLOT_FILES:
        here = matplotlib.image.imread(tmp_path / "here" / name)
        for other in ("plotter", "killed"):
            np.testing.assert_array_equal(here, matplotlib.image.imread(tmp_path / other / name))


def _paper_run(run_id: str, paper_passed: bool, verdict: str) -> dict[str, Any]:
    rec = record(run_id, verdict, expect=verdict)
    rec["metrics"]["criteria"] = [
        {"name": "roll_error_paper", "kind": "max_abs_error", "value": 0.56, "limit": 1.0,
         "passed": paper_passed, "gate": False, "unit": "deg/s", "measure": "sensed-hedged",
         "flight_test_value": 4.8, "paper_value": 0.56},
        {"name": "roll_error", "kind": "max_abs_error", "value": 4.8, "limit": 3.0,
         "passed": verdict == "PASS", "gate": True, "unit": "deg/s", "measure": "true-model",
         "flight_test_value": 4.8, "paper_value": 0.56},
        {"name": "nz_transient_release", "kind": "transient_load_factor", "value": 1.15,
         "limit": 0.5, "passed": False, "gate": True, "unit": "g",
         "note": "limit as commonly quoted, unverified against the spec text"},
        {"name": "pitch_transient_release", "kind": "transient_rate", "value": 7.2,
         "limit": None, "passed": True, "gate": False, "unit": "deg/s",
         "note": "no limit: no sourced value"},
    ]
    rec["metrics"]["failed"] = [] if verdict == "PASS" else ["roll_error", "nz_transient_release"]
    return rec


def test_report_puts_the_papers_claim_beside_the_flight_test_verdict(tmp_path: Path) -> None:
    from harness.verdict.metrics import paper_claim

    holds = _paper_run("stab_lock/di+sorbfn", True, "FAIL")
    misses = _paper_run("stab_lock/di", False, "FAIL")
    assert paper_claim(holds["metrics"]).text == "holds"
    assert paper_claim(misses["metrics"]).text == "does not hold"
    assert paper_claim(holds["metrics"]).failed_transients == ("nz_transient_release",)
    assert paper_claim(metrics()) is None  # no paper-measure criterion
    html = render_suite_report(summary_of([holds, misses]), tmp_path)
    assert "The paper&#x27;s claim and the flight-test verdict" in html or \
        "The paper's claim and the flight-test verdict" in html
    assert "the paper&#x27;s claim holds on its measure and the flight-test verdict is FAIL" \
        in html or "the paper's claim holds on its measure and the flight-test verdict is FAIL" \
        in html
    assert "nz_transient_release" in html and "no limit" in html
    root = ET.fromstring(junit_xml(summary_of([holds])))
    text = root.find("./testsuite/testcase/system-out").text
    assert "[flight-test 4.8, paper 0.56; gating measure true-model]" in text
    assert "info pitch_transient_release" in text
