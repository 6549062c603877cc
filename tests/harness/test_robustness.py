"""Seeded suite entries without flying: the YAML form, pass rates and their intervals, the
expectations on rates, junit and the report's robustness section."""

from __future__ import annotations

import shlex
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
import yaml

from harness.analysis.stats import wilson_interval
from harness.batch.baseline import DEFAULT_TOLERANCES
from harness.batch.regress import exit_code_for, junit_xml
from harness.batch.robustness import evaluate_group, measure_outcome, pass_rate, rate_text
from harness.batch.suite import SeededGroup, SuiteError, load_suite_file
from harness.cards.loader import parse_set_options
from harness.core.cards import apply_overrides, load_card
from harness.report.suite import render_suite_report


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


SEEDED = """
name: s
defaults: {overrides: {duration_s: 5}}
runs:
  - card: nominal
    controllers: [di, di+sorbfn]
  - card: nominal
    id: noisy
    controllers: [di, di+sorbfn]
    seeds: 3
    seed: 4
    variants:
      quiet: {}
      gyro: {sensors.gyro_noise_dps.p: 0.02, duration_s: 6}
    controller_overrides: {di+sorbfn: {duration_s: 7}}
    expect_pass_rate:
      "*": {paper: 0.5, flight_test: 0.25}
      di: 0.75
      "*/gyro": {flight_test: 0.1}
      di+sorbfn/gyro: {paper: 0.2}
  - card: nominal
    id: listed
    seeds: [3, 120]
  - card: nominal
    id: rate
    controllers: [di]
    variants: {rate_200hz: {controller_rate_hz: 200, sim_rate_hz: 400}}
    expect: FAIL
"""


# --- the YAML form --------------------------------------------------------------------------
def test_seeded_entries_expand_to_groups_of_runs_with_ids_overrides_and_expectations(
        tmp_path: Path) -> None:
    suite = load_suite_file(_write(tmp_path / "s.yaml", SEEDED))
    single = [r.run_id for r in suite.runs if r.seeded_group is None]
    assert single == ["nominal/di", "nominal/di+sorbfn", "rate/di/rate_200hz"]
    assert [g.group_id for g in suite.groups] == [
        "noisy/di/quiet", "noisy/di/gyro", "noisy/di+sorbfn/quiet", "noisy/di+sorbfn/gyro",
        "listed"]
    by_id = {g.group_id: g for g in suite.groups}
    gyro = by_id["noisy/di+sorbfn/gyro"]
    assert gyro.seeds == (4, 5, 6)  # a count starts at 'seed'
    assert gyro.run_ids == ("noisy/di+sorbfn/gyro/s04", "noisy/di+sorbfn/gyro/s05",
                            "noisy/di+sorbfn/gyro/s06")
    # defaults, then the entry, then the variant, then the controller and its overrides
    assert dict(gyro.overrides) == {"duration_s": 7, "sensors.gyro_noise_dps.p": 0.02,
                                    "controller.mode": "di+sorbfn"}
    assert dict(by_id["noisy/di/gyro"].overrides)["duration_s"] == 6
    assert dict(gyro.variant_overrides) == {"sensors.gyro_noise_dps.p": 0.02, "duration_s": 6}
    assert gyro.scenario == "noisy" and gyro.variant == "gyro" and gyro.controller == "di+sorbfn"
    # per measure, the most specific key stating it: C/V, then C, then */V, then *
    assert dict(by_id["noisy/di/quiet"].expect_pass_rate) == {"paper": 0.75,
                                                              "flight_test": 0.25}
    assert dict(by_id["noisy/di/gyro"].expect_pass_rate) == {"paper": 0.75, "flight_test": 0.1}
    assert dict(gyro.expect_pass_rate) == {"paper": 0.2, "flight_test": 0.1}
    assert dict(by_id["noisy/di+sorbfn/quiet"].expect_pass_rate) == {"paper": 0.5,
                                                                     "flight_test": 0.25}
    assert by_id["listed"].run_ids == ("listed/s003", "listed/s120")
    assert by_id["listed"].expect_pass_rate == ()
    runs = {r.run_id: r for r in suite.runs}
    seeded = runs["noisy/di+sorbfn/gyro/s05"]
    assert (seeded.seed, seeded.expect, seeded.seeded_group) == (5, "ANY", gyro.group_id)
    assert seeded.overrides == gyro.overrides
    variant_run = runs["rate/di/rate_200hz"]
    assert variant_run.expect == "FAIL" and variant_run.variant == "rate_200hz"
    assert dict(variant_run.overrides) == {"duration_s": 5, "controller_rate_hz": 200,
                                           "sim_rate_hz": 400, "controller.mode": "di"}
    assert variant_run.group == "rate/rate_200hz"


def test_the_format_example_of_the_suite_module_is_a_valid_suite() -> None:
    import yaml

    import harness.batch.suite

    doc = harness.batch.suite.__doc__ or ""
    example = doc[doc.index("    name: paper"):doc.index("\nAn entry flies")]
    data = yaml.safe_load("\n".join(line[4:] for line in example.splitlines()))
    suite = harness.batch.suite.parse_suite(data, "example", Path("."))
    rates = {g.group_id: dict(g.expect_pass_rate) for g in suite.groups}
    assert rates["stab_lock/di+sorbfn/noise_0.02_200hz"] == {"paper": 0.85, "flight_test": 0.5}
    assert len(suite.groups) == 4 and all(len(g.seeds) == 20 for g in suite.groups)


def test_an_extra_law_flies_every_variant_and_seeded_group_without_an_expected_rate(
        tmp_path: Path) -> None:
    from harness.batch.suite import parse_suite

    data = yaml.safe_load(SEEDED)
    suite = parse_suite(data, "s.yaml", tmp_path, laws=["indi"])
    groups = {g.group_id: g for g in suite.groups}
    assert {"noisy/indi/quiet", "noisy/indi/gyro", "listed/indi"} <= set(groups)
    indi = groups["noisy/indi/gyro"]
    assert indi.expect_pass_rate == () and indi.seeds == (4, 5, 6)
    assert dict(indi.overrides) == {"duration_s": 6, "sensors.gyro_noise_dps.p": 0.02,
                                    "controller.law": "indi"}
    assert indi.run_ids[0] == "noisy/indi/gyro/s04" and indi.controller == "indi"
    single = {r.run_id: r for r in suite.runs if r.seeded_group is None}
    assert single["rate/indi/rate_200hz"].expect == "FAIL"  # the entry's expect
    assert dict(single["rate/indi/rate_200hz"].overrides)["controller_rate_hz"] == 200
    assert "nominal/indi" in single


def test_seeded_runs_write_no_plots() -> None:
    from harness.batch.regress import _spec
    from harness.batch.suite import resolve_suite

    suite = resolve_suite(None, "paper")
    specs = {r.run_id: _spec(r, Path("/tmp/x"), plots=True) for r in suite.runs}  # --run-plots
    assert specs["stab_lock/di+sorbfn"].plots
    assert not specs["stab_lock/di+sorbfn/noise_0.02/s07"].plots
    assert specs["stab_lock/di+sorbfn/noise_0.02/s07"].seed == 7
    # by default no run writes plots: the report's figures show the single runs
    assert not any(_spec(r, Path("/tmp/x"), plots=False).plots for r in suite.runs)


_BAD = [
    ("seeds: 1", "at least 2 seeds"),
    ("seeds: [1, 1]", "2 distinct seeds"),
    ("seeds: [1, -2]", "from 0 to 4294967295"),
    ("seeds: 3\n    seed: 4294967294", "go beyond 4294967295"),
    ("seeds: many", "count of seeds"),
    ("seeds: [1, 2]\n    seed: 3", "list of seeds"),
    ("seeds: 4\n    expect: PASS", "judged by its pass rate"),
    ("expect_pass_rate: {di: 0.9}", "needs seeds"),
    ("seeds: 4\n    expect_pass_rate: {di+rbf: 0.9}", r"'di\+rbf' is not"),
    ("seeds: 4\n    expect_pass_rate: {di/noisy: 0.9}", "'di/noisy' is not"),
    ("seeds: 4\n    expect_pass_rate: {di: 1.5}", "not a pass rate within 0..1"),
    ("seeds: 4\n    expect_pass_rate: {di: true}", "not a pass rate"),
    ("seeds: 4\n    expect_pass_rate: {di: {papers: 0.9}}", "the measures are"),
    ("seeds: 4\n    expect_pass_rate: 0.9", "a mapping of CONTROLLER"),
    ("variants: {a/b: {}}", "letters, digits"),
    ("variants: {a: {controller.mode: di+rbf}}", "chosen by 'controllers'"),
    ("variants: {a: 3}", "a mapping of card overrides"),
    ("variants: []", "a mapping of variant names"),
]


@pytest.mark.parametrize("fields, message", _BAD)
def test_bad_seeded_entries_are_one_clear_error(tmp_path: Path, fields: str,
                                                message: str) -> None:
    text = f"name: s\nruns:\n  - card: nominal\n    controllers: [di]\n    {fields}\n"
    path = _write(tmp_path / "bad.yaml", text)
    with pytest.raises(SuiteError, match=message) as info:
        load_suite_file(path)
    assert str(info.value).startswith(f"{path}: ") and "\n" not in str(info.value)


def test_a_group_id_may_not_repeat_a_run_id(tmp_path: Path) -> None:
    path = _write(tmp_path / "dup.yaml", """
name: s
runs:
  - {card: nominal, id: x/di/v}
  - {card: nominal, id: x, controllers: [di], seeds: 2, variants: {v: {}}}
""")
    with pytest.raises(SuiteError, match="'x/di/v' appears twice"):
        load_suite_file(path)


# --- one run on a measure ---------------------------------------------------------------
def _criterion(name: str, value: float, limit: float, *, measure: str | None,
               gate: bool) -> dict[str, Any]:
    return {"name": name, "kind": "max_abs_error" if measure else "max_time_saturated",
            "value": value, "limit": limit, "passed": value <= limit, "gate": gate,
            "measure": measure, "unit": "deg/s" if measure else "s",
            "axis": "roll" if measure else None}


def paper_record(run_id: str = "g/s00", *, paper: float = 0.5, flight: float = 2.0,
                 saturated: float = 1.0, release: float = 0.5, status: str | None = None,
                 nodes: int = 9, crashed: bool = False) -> dict[str, Any]:
    """A run record shaped as a paper card's: the paper's measure gates, the flight-test
    measure is reported (gate false), a saturation criterion gates, and a release transient
    on the paper's measure is reported (gate false)."""
    criteria = [
        _criterion("roll_error_paper", paper, 1.0, measure="sensed-hedged", gate=True),
        _criterion("roll_error", flight, 3.0, measure="true-model", gate=False),
        _criterion("saturated", saturated, 5.0, measure=None, gate=True),
        _criterion("roll_error_paper_release", release, 1.0, measure="sensed-hedged",
                   gate=False),
    ]
    verdict = "PASS" if paper <= 1.0 and saturated <= 5.0 else "FAIL"
    status = status or verdict
    metrics = None if crashed else {
        "verdict": status, "criteria": criteria,
        "failed": [c["name"] for c in criteria if c["gate"] and not c["passed"]],
        "max_error_dps": {c["name"]: {"roll": flight} for c in criteria[:2]},
        "max_error_paper_dps": {c["name"]: {"roll": paper} for c in criteria[:2]},
        "node_count": {"roll": {"max": nodes, "final": nodes}, "pitch": {"max": 2, "final": 2},
                       "yaw": {"max": 0, "final": 0}},
    }
    return {"id": run_id, "status": "ERROR" if crashed else status, "metrics": metrics,
            "crashed": crashed, "as_expected": not crashed, "seeded_group": "g"}


@pytest.mark.parametrize("fields, paper, flight, verdict", [
    ({}, "pass", "pass", "pass"),
    ({"paper": 1.3}, "fail", "pass", "fail"),     # a gating criterion of the paper's measure
    ({"flight": 6.0}, "pass", "fail", "pass"),    # a reported one of the flight-test measure
    ({"release": 1.4}, "fail", "pass", "pass"),   # a reported one of the paper's measure
    ({"saturated": 9.0}, "fail", "fail", "fail"),  # a gating criterion of no measure: all
    ({"paper": 1.03}, "marginal fail", "pass", "marginal fail"),  # within 0.05 of the limit
    ({"paper": 0.97, "flight": 2.98}, "marginal pass", "marginal pass", "marginal pass"),
    ({"status": "ABORTED"}, "fail", "fail", "fail"),
    ({"crashed": True}, "no result", "no result", "no result"),
])
def test_a_run_passes_a_measure_on_its_criteria_and_the_other_gating_ones(
        fields: dict[str, Any], paper: str, flight: str, verdict: str) -> None:
    record = paper_record(**fields)
    assert measure_outcome(record, "paper", DEFAULT_TOLERANCES) == paper
    assert measure_outcome(record, "flight_test", DEFAULT_TOLERANCES) == flight
    assert measure_outcome(record, "verdict", DEFAULT_TOLERANCES) == verdict


def test_a_card_without_criteria_of_a_measure_has_no_rate_on_it() -> None:
    record = paper_record()
    record["metrics"]["criteria"] = record["metrics"]["criteria"][1:3]  # no paper criterion
    assert measure_outcome(record, "paper", DEFAULT_TOLERANCES) is None
    record["metrics"]["criteria"] = record["metrics"]["criteria"][:1]  # no gating criterion
    assert measure_outcome(record, "verdict", DEFAULT_TOLERANCES) is None
    assert pass_rate([None, None], None) is None
    assert pass_rate([None, None], 0.9)["status"] == "CANNOT BE EVALUATED"


# --- pass rates, intervals, expectations ---------------------------------------------------
def test_wilson_interval_of_twenty_seeds() -> None:
    # Wilson score intervals, 95 %: 19/20 -> (0.7639, 0.9911); 20/20 -> (0.8389, 1)
    assert wilson_interval(19, 20) == pytest.approx((0.76387, 0.99112), abs=1e-5)
    assert wilson_interval(20, 20) == pytest.approx((0.83887, 1.0), abs=1e-5)
    assert wilson_interval(0, 20)[0] == 0.0 and wilson_interval(20, 20)[1] == 1.0


def test_the_point_estimate_meets_the_minimum_with_the_interval_beside_it() -> None:
    rate = pass_rate(["pass"] * 19 + ["fail"], 0.95)
    assert (rate["passed"], rate["of"], rate["rate"]) == (19, 20, 0.95)
    assert rate["status"] == "MEETS"  # although the interval reaches down to 0.76
    assert rate["ci95"] == pytest.approx(list(wilson_interval(19, 20)))
    assert rate_text(rate) == "19/20 = 0.95 [0.76, 0.99]"
    assert pass_rate(["pass"] * 18 + ["fail"] * 2, 0.95)["status"] == "BELOW"
    assert pass_rate(["pass"] * 7 + ["fail"] * 13, 0.35)["status"] == "MEETS"  # 0.35 * 20
    assert pass_rate(["pass"] * 6 + ["fail"] * 14, 0.35)["status"] == "BELOW"
    assert pass_rate(["fail"] * 20, 0.0)["status"] == "MEETS"
    assert pass_rate(["pass"] * 3, None)["status"] == "NOT STATED"


def test_a_rate_decided_by_marginal_runs_is_marginal_and_meets_its_expectation() -> None:
    # 18 clear passes and a failure within tolerance: 19/20 if it passed -> marginal
    rate = pass_rate(["pass"] * 18 + ["marginal fail", "fail"], 0.95)
    assert (rate["passed"], rate["marginal"], rate["status"]) == (18, 1, "MARGINAL")
    # 19/20 of which one passes only within tolerance: 18/20 if it failed -> marginal
    rate = pass_rate(["pass"] * 18 + ["marginal pass", "fail"], 0.95)
    assert (rate["passed"], rate["status"]) == (19, "MARGINAL")
    # one marginal run cannot lift 17/20 to 0.95
    assert pass_rate(["pass"] * 17 + ["marginal fail", "fail", "fail"], 0.95)["status"] == (
        "BELOW")
    # crashed runs have no result: left out of the count
    rate = pass_rate(["pass"] * 4 + ["no result"], 1.0)
    assert (rate["passed"], rate["of"], rate["status"]) == (4, 4, "MEETS")
    assert pass_rate(["no result"] * 2, 0.5)["status"] == "CANNOT BE EVALUATED"


def _group(expect: tuple[tuple[str, float], ...] = (("paper", 0.5),), n: int = 4
           ) -> SeededGroup:
    from harness.cards.loader import find_card

    overrides = (("sensors.gyro_noise_dps.p", 0.02), ("sensors.gyro_noise_dps.q", 0.05),
                 ("controller.mode", "di+sorbfn"))
    return SeededGroup(
        group_id="lock/di+sorbfn/noisy", scenario="lock",
        card_path=find_card("paper_stab_lock").resolve(), controller="di+sorbfn",
        variant="noisy", overrides=overrides, seeds=tuple(range(n)),
        run_ids=tuple(f"lock/di+sorbfn/noisy/s{k:02d}" for k in range(n)),
        expect_pass_rate=expect, variant_overrides=overrides[:1],
    )


def _records(*records: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {f"lock/di+sorbfn/noisy/s{k:02d}": {**r, "id": f"lock/di+sorbfn/noisy/s{k:02d}"}
            for k, r in enumerate(records)}


def test_a_group_has_rates_errors_node_counts_and_its_worst_seeds() -> None:
    records = _records(paper_record(paper=0.5, flight=4.0, nodes=9),
                       paper_record(paper=1.4, flight=2.0, nodes=11),
                       paper_record(paper=0.9, flight=2.5, nodes=13),
                       paper_record(paper=1.2, flight=7.0, nodes=14))
    result = evaluate_group(_group(), records, DEFAULT_TOLERANCES)
    paper, flight = result["pass_rate"]["paper"], result["pass_rate"]["flight_test"]
    assert (paper["passed"], paper["of"], paper["status"]) == (2, 4, "MEETS")
    assert (flight["passed"], flight["status"]) == (2, "NOT STATED")
    assert result["pass_rate"]["verdict"]["passed"] == 2
    assert set(result["worst"]) == set(result["error_dps"]) == {"paper", "flight_test"}
    assert result["status"] == "MEETS" and result["as_expected"]
    assert result["nodes"]["roll"] == {"median": 12.0, "max": 14.0}
    assert result["nodes"]["yaw"] == {"median": 0.0, "max": 0.0}
    assert result["error_dps"]["paper"] == {"median": pytest.approx(1.05), "max": 1.4}
    # worst: failing first, then the largest error on the measure
    assert result["worst"]["paper"]["id"] == "lock/di+sorbfn/noisy/s01"
    assert result["worst"]["paper"]["error_dps"] == 1.4
    assert result["worst"]["flight_test"]["id"] == "lock/di+sorbfn/noisy/s03"
    assert [r["paper"] for r in result["runs"]] == ["pass", "fail", "pass", "fail"]
    below = evaluate_group(_group((("paper", 0.75),)), records, DEFAULT_TOLERANCES)
    assert below["status"] == "BELOW" and not below["as_expected"]


def test_an_aborted_seed_is_worst_and_a_crashed_one_puts_the_group_in_error() -> None:
    records = _records(paper_record(paper=3.0), paper_record(paper=0.4, status="ABORTED"),
                       paper_record(), paper_record())
    result = evaluate_group(_group(), records, DEFAULT_TOLERANCES)
    assert result["worst"]["paper"]["id"] == "lock/di+sorbfn/noisy/s01"
    assert result["pass_rate"]["paper"]["passed"] == 2 and result["as_expected"]
    records = _records(paper_record(), paper_record(crashed=True), paper_record(),
                       paper_record())
    result = evaluate_group(_group(), records, DEFAULT_TOLERANCES)
    assert result["crashed"] == ["lock/di+sorbfn/noisy/s01"]
    assert result["pass_rate"]["paper"]["of"] == 3
    assert result["status"] == "ERROR" and not result["as_expected"]


def test_the_worst_seeds_command_flies_that_run() -> None:
    records = _records(paper_record(), paper_record(paper=1.5), paper_record(), paper_record())
    worst = evaluate_group(_group(), records, DEFAULT_TOLERANCES)["worst"]["paper"]
    args = shlex.split(worst["rerun"])
    assert args[:3] == ["harness", "run", "paper_stab_lock"]
    assert args[args.index("--seed") + 1] == "1"
    assert args[args.index("--out") + 1] == "rerun/lock__di+sorbfn__noisy__s01"
    sets = [args[k + 1] for k, a in enumerate(args) if a == "--set"]
    # the --set values, parsed as `harness run` parses them, give the group's card
    from harness.cards.loader import find_card

    card = load_card(find_card("paper_stab_lock"))
    flown = apply_overrides(card, parse_set_options(sets))
    assert flown.sensors.gyro_noise_dps.p == 0.02 and flown.sensors.gyro_noise_dps.q == 0.05
    assert flown.controller.mode == "di+sorbfn"


# --- junit, exit codes, the report -------------------------------------------------------
def _summary(groups: list[dict[str, Any]], runs: list[dict[str, Any]]) -> dict[str, Any]:
    return {"suite": {"name": "t", "source": "t.yaml", "description": ""},
            "created_utc": "", "executor": "pool", "wall_time_s": 1.0, "counts": {},
            "exit_code": 1, "exit_meaning": "", "runs": runs, "claims": [], "baseline": None,
            "robustness": groups}


def _evaluated(expect: float, *records: dict[str, Any]) -> dict[str, Any]:
    return evaluate_group(_group((("paper", expect),)), _records(*records), DEFAULT_TOLERANCES)


def test_junit_has_one_case_per_group_not_per_seeded_run() -> None:
    meets = _evaluated(0.5, paper_record(), paper_record(paper=2.0), paper_record(),
                       paper_record())
    below = {**_evaluated(1.0, paper_record(), paper_record(paper=2.0), paper_record(),
                          paper_record()), "id": "lock/di+sorbfn/other"}
    crashed = {**_evaluated(0.5, paper_record(), paper_record(crashed=True), paper_record(),
                            paper_record()), "id": "lock/di+sorbfn/crashed"}
    unstated = {**evaluate_group(_group(()), _records(*[paper_record()] * 4),
                                 DEFAULT_TOLERANCES), "id": "lock/di+sorbfn/unstated"}
    single = {**paper_record("single"), "seeded_group": None, "expect": "PASS",
              "wall_time_s": 1.0}
    seeded = [{**paper_record(f"lock/di+sorbfn/noisy/s{k:02d}"), "expect": "ANY",
               "wall_time_s": 1.0} for k in range(4)]
    root = ET.fromstring(junit_xml(_summary([meets, below, crashed, unstated],
                                            [single, *seeded])))
    runs = root.find("testsuite[@name='t']")
    assert [c.get("name") for c in runs.iter("testcase")] == ["single"]
    groups = root.find("testsuite[@name='t.robustness']")
    outcome = {c.get("name"): [e.tag for e in c if e.tag != "system-out"]
               for c in groups.iter("testcase")}
    assert outcome == {"lock/di+sorbfn/noisy": [], "lock/di+sorbfn/other": ["failure"],
                       "lock/di+sorbfn/crashed": ["error"],
                       "lock/di+sorbfn/unstated": ["skipped"]}
    failure = groups.find("testcase[@name='lock/di+sorbfn/other']/failure")
    assert "3/4 = 0.75" in failure.get("message") and "BELOW" in failure.get("message")
    assert "harness run paper_stab_lock" in failure.text
    assert (groups.get("tests"), groups.get("failures"), groups.get("errors"),
            groups.get("skipped")) == ("4", "1", "1", "1")
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("5", "1", "1")
    assert exit_code_for([single, *seeded], None, (), [meets, unstated]) == 0
    assert exit_code_for([single, *seeded], None, (), [meets, below]) == 1


def test_report_has_a_robustness_table_per_scenario_with_worst_seeds(tmp_path: Path) -> None:
    group = _evaluated(0.75, paper_record(), paper_record(paper=1.5), paper_record(),
                       paper_record())
    other = {**group, "scenario": "clp", "id": "clp/di+sorbfn/noisy"}
    seeded = [{**r, "expect": "ANY", "wall_time_s": 1.0, "out_dir": f"runs/{k}"}
              for k, r in enumerate(_records(*[paper_record()] * 4).values())]
    html = render_suite_report(_summary([group, other], seeded), tmp_path)
    section = html[html.index("id='robustness'"):html.index("id='findings'")]
    assert section.count("<table>") == 3  # lock, clp, and every seeded run
    assert "3/4 = 0.75 [0.30, 0.95]" in section and "&ge; 0.75: MEETS" in section
    assert "lock/di+sorbfn/noisy/s01" in section
    assert "harness run paper_stab_lock --out rerun/lock__di+sorbfn__noisy__s01 --seed 1" in (
        section)
    assert "sensors.gyro_noise_dps.p=0.02" in section  # the variant's overrides
    runs_table = html[html.index("id='runs'"):html.index("id='robustness'")]
    assert "s01" not in runs_table  # seeded runs only in the robustness section
    assert "<img" not in html


# --- which seeded runs keep their full telemetry ----------------------------------------
@pytest.mark.parametrize("fields, measures, full", [
    ({}, ("paper", "verdict"), False),               # passes cleanly: a trace is enough
    ({"paper": 1.3}, (), True),                      # the card's verdict fails
    ({"status": "ABORTED"}, (), True),
    ({"release": 1.4}, ("paper",), True),            # fails a measure its group gates
    ({"release": 1.4}, ("verdict",), False),         # ... one its group does not gate
    ({"flight": 6.0}, ("flight_test",), True),
    ({"flight": 2.98}, (), True),                    # within tolerance of a limit: marginal
])
def test_a_seeded_run_keeps_its_full_telemetry_when_it_fails_or_is_marginal(
        fields: dict[str, Any], measures: tuple[str, ...], full: bool) -> None:
    from harness.batch.outcomes import FullTelemetry

    keep = FullTelemetry(measures, tuple(DEFAULT_TOLERANCES))
    assert keep(paper_record(**fields)["metrics"]) is full


def test_the_policy_goes_to_seeded_runs_only_and_all_keeps_everything() -> None:
    import pickle

    from harness.batch.regress import _spec, telemetry_policies
    from harness.batch.suite import resolve_suite

    suite = resolve_suite(None, "paper")
    policies = telemetry_policies(suite, DEFAULT_TOLERANCES, "failed")
    specs = {r.run_id: _spec(r, Path("/tmp/x"), False, policies) for r in suite.runs}
    assert specs["stab_lock/di+sorbfn"].full_telemetry is None
    # the measures each group is gated on (paper.yaml): the stabilator-lock groups on the
    # paper's measure alone (their flight-test verdicts fail by design), the others on all three
    assert set(specs["stab_lock/di+sorbfn/noise_0.02/s07"].full_telemetry.measures) == {"paper"}
    seeded = specs["disturbance/di+sorbfn/noise_0.02/s07"]
    assert set(seeded.full_telemetry.measures) == {"verdict", "paper", "flight_test"}
    assert pickle.loads(pickle.dumps(seeded)) == seeded  # it travels to the worker
    assert telemetry_policies(suite, DEFAULT_TOLERANCES, "all") == {}


def test_a_worker_judges_its_seeded_runs_without_the_parents_statistics() -> None:
    """The policy a seeded run carries to its worker unpickles there without importing
    ``scipy.stats`` (the groups' intervals, which only the parent computes)."""
    import pickle
    import subprocess
    import sys

    from harness.batch.outcomes import FullTelemetry

    policy = pickle.dumps(FullTelemetry(("paper",), tuple(DEFAULT_TOLERANCES)))
    probe = ("import pickle, sys; pickle.loads(sys.stdin.buffer.read()); "
             "print(sorted(m for m in ('scipy.stats', 'harness.batch.robustness') "
             "if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", probe], input=policy, capture_output=True,
                          check=True)
    assert done.stdout.decode().strip() == "[]"
