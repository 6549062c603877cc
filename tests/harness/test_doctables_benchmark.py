"""The benchmark pages' severity-sweep figures and their table cell
(:mod:`harness.report.doctables_benchmark`), on runs made up here: a full run flies several
seeds per level, so each level is counted, not listed once per passing run."""

from __future__ import annotations

from harness.report.doctables_benchmark import FULL_KEY, _sweeps, sweeps_table


def _run(severity: float | None, passed: bool, survived: bool = True) -> dict:
    return {"case": "D3", "severity": severity, "passed": passed, "survived": survived}


def test_a_sweep_counts_each_levels_passed_runs_of_its_seeds() -> None:
    runs = [_run(1.0, True), _run(1.0, True), _run(1.0, False),
            _run(0.5, True), _run(0.5, False, survived=False), _run(None, True)]
    cases = {"D3": {"severity": {"worst_passing": 1.0}}}
    sweep = _sweeps(runs, cases)["D3"]
    assert sweep["levels"] == 5 and sweep["survived"] == 4
    assert sweep["rates"] == [[0.5, 1, 2], [1.0, 2, 3]]
    assert sweep["passed"] == [0.5, 1.0, 1.0]
    assert sweep["worst_passing"] == 1.0


def test_the_sweeps_table_prints_each_level_once_with_its_count() -> None:
    runs = [_run(1.0, True), _run(1.0, False), _run(0.0, False)]
    sweep = _sweeps(runs, {"D3": {"severity": {"worst_passing": None}}})
    figures = {FULL_KEY: {"sweeps": {"di": sweep}, "aborted_by_all": [], "runs": 3}}
    row = sweeps_table(figures, FULL_KEY).splitlines()[2]
    assert row == "| di | 3 of 3; 0: 0/1, 1: 1/2; none |"
