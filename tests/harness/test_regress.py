"""``harness regress`` end to end: real cards, real process pool, real files."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

from harness.cli import main

SUITE = """
name: e2e
defaults:
  overrides: {{duration_s: 3, stick.lateral.0.amplitude: {amplitude}}}
runs:
  - card: nominal
    controllers: [di, di+sorbfn]
{extra}
claims:
  - text: the SORBFN tracks roll at least as well as DI
    checks: ["nominal/di+sorbfn: err_roll_dps <= nominal/di: err_roll_dps"]
  - text: an impossible claim, to show DOES NOT HOLD
    checks: ["nominal/di: err_roll_dps < 0"]
    expect: does not hold
    note: Not reproduced, by construction (an error below zero).
"""


def write_suite(tmp_path: Path, name: str = "suite.yaml", amplitude: float = 0.2,
                extra: str = "") -> Path:
    path = tmp_path / name
    path.write_text(SUITE.format(amplitude=amplitude, extra=extra), encoding="utf-8")
    return path


def regress(*args: object) -> int:
    workers = [] if "--workers" in args else ["--workers", "2"]
    return main(["regress", *map(str, args), *workers, "--no-progress"])


def junit_cases(out: Path, suite: str = "e2e") -> dict[str, list[str]]:
    root = ET.parse(out / "junit.xml").getroot()
    cases = root.find(f"testsuite[@name='{suite}']").iter("testcase")
    return {c.get("name"): [e.tag for e in c if e.tag != "system-out"] for c in cases}


@pytest.mark.slow
def test_passing_suite_writes_summary_junit_report_and_exits_0(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert regress(write_suite(tmp_path), "--out", out) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [r["id"] for r in summary["runs"]] == ["nominal/di", "nominal/di+sorbfn"]
    for run in summary["runs"]:
        assert run["status"] == "PASS" and run["as_expected"]
        assert run["metrics"]["controller"] == run["id"].split("/")[1]
        assert (out / run["out_dir"] / "telemetry.parquet").exists()
    assert [c["status"] for c in summary["claims"]] == ["HOLDS", "DOES NOT HOLD"]
    assert all(c["as_expected"] for c in summary["claims"])
    assert junit_cases(out) == {"nominal/di": [], "nominal/di+sorbfn": []}
    assert list(junit_cases(out, "e2e.claims").values()) == [[], ["skipped"]]
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 4  # the group's overlaid figures
    assert "DOES NOT HOLD" in html and "http" not in html


@pytest.mark.slow
def test_failed_and_crashed_runs_are_reported_and_the_rest_complete(tmp_path: Path) -> None:
    extra = """
  - card: nominal
    id: too_strict
    overrides: {criteria.0.limit_dps: 0.001}
  - card: nominal
    id: crashes
"""
    out = tmp_path / "out"
    # The crashing run's output folder cannot be created: a file is in its way.
    (out / "runs").mkdir(parents=True)
    (out / "runs" / "crashes").write_text("in the way")
    assert regress(write_suite(tmp_path, extra=extra), "--out", out) == 1
    summary = json.loads((out / "summary.json").read_text())
    status = {r["id"]: (r["status"], r["as_expected"]) for r in summary["runs"]}
    assert status == {"nominal/di": ("PASS", True), "nominal/di+sorbfn": ("PASS", True),
                      "too_strict": ("FAIL", False), "crashes": ("ABORTED", False)}
    crashed = next(r for r in summary["runs"] if r["id"] == "crashes")
    assert crashed["crashed"] and crashed["reason"].startswith("crash")
    assert junit_cases(out) == {"nominal/di": [], "nominal/di+sorbfn": [],
                                "too_strict": ["failure"], "crashes": ["error"]}
    assert summary["exit_code"] == 1


@pytest.mark.slow
def test_baseline_update_compare_and_regression_exit_3(tmp_path: Path) -> None:
    """The baseline round trip end to end; tolerances and comparisons themselves are unit
    tests (test_regress_units.py), so three suite runs do: write, regress, accept."""
    out, baseline = tmp_path / "out", tmp_path / "baseline.json"
    gentle = write_suite(tmp_path, "gentle.yaml", amplitude=0.1)
    harder = write_suite(tmp_path, "harder.yaml", amplitude=0.25)
    assert regress(gentle, "--out", out, "--baseline", baseline, "--update-baseline") == 0
    stored = json.loads(baseline.read_text())
    assert set(stored["runs"]) == {"nominal/di", "nominal/di+sorbfn"}
    # larger stick inputs: larger tracking errors, still passing -> regression, exit 3
    assert regress(harder, "--out", out, "--baseline", baseline) == 3
    summary = json.loads((out / "summary.json").read_text())
    assert all(r["status"] == "PASS" for r in summary["runs"])
    regressed = {(d["run_id"], d["metric"]) for d in summary["baseline"]["regressions"]}
    key = "max_error_dps.roll_error.roll"
    assert ("nominal/di", key) in regressed
    assert junit_cases(out)["nominal/di"] == ["failure"]
    root = ET.parse(out / "junit.xml").getroot()
    assert root.find(".//testcase/failure").get("type") == "regression"
    assert key in (out / "report.html").read_text()
    # a new baseline accepts the change: the deltas are shown, not gated, the file rewritten
    assert regress(harder, "--out", out, "--baseline", baseline, "--update-baseline") == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["baseline"]["regressions"] and "written" in summary["baseline"]["updated"]
    assert junit_cases(out)["nominal/di"] == []
    after = json.loads(baseline.read_text())["runs"]["nominal/di"]["metrics"]
    assert after[key] > stored["runs"]["nominal/di"]["metrics"][key]


@pytest.mark.slow
def test_shipped_suite_by_name(tmp_path: Path) -> None:
    assert regress("--suite", "smoke", "--out", tmp_path / "out") == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert [r["controller"] for r in summary["runs"]] == ["di", "di+rbf", "di+sorbfn", "indi"]
    assert all(c["status"] == "HOLDS" for c in summary["claims"])


def test_bad_input_exits_2_and_runs_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                            ) -> None:
    out = tmp_path / "out"
    suite = write_suite(tmp_path)
    bad_override = write_suite(tmp_path, "bad.yaml", extra="""
  - card: nominal
    id: bad
    overrides: {initial.mach: -1}
""")
    cases = [
        ("--out", out),                                          # no suite
        (suite, "--suite", "smoke", "--out", out),               # both
        (tmp_path / "nope.yaml", "--out", out),                  # missing
        (bad_override, "--out", out),                            # card override invalid
        (suite, "--out", out, "--baseline", tmp_path / "none.json"),  # missing baseline
        (suite, "--out", out, "--update-baseline"),              # nowhere to write
        (suite, "--out", out, "--tolerance", "max_error_dps.*"),  # bad tolerance
        (suite, "--out", out, "--workers", "0"),
    ]
    for args in cases:
        assert regress(*args) == 2, args
        err = capsys.readouterr().err
        assert err.startswith("harness regress: error:") and err.count("\n") == 1, err
    assert not out.exists()


SEEDED_SUITE = """
name: seeded
defaults:
  overrides: {duration_s: 2.5}
runs:
  - card: nominal
    controllers: [di]
  - card: nominal
    id: noise
    controllers: [di]
    seeds: 3
    variants:
      quiet: {}
      loud: {sensors.gyro_noise_dps.p: 2.0}
    expect_pass_rate: {di: {paper: 1.0}}
"""


@pytest.mark.slow
def test_seeded_groups_on_the_process_pool(tmp_path: Path) -> None:
    """A tiny seeded suite: the quiet group meets its rate, the loud one (2 deg/s of roll-gyro
    noise against a 1 deg/s paper criterion) does not: exit 1, one junit failure, and the
    worst seed's command flies that very run again."""
    import shlex

    from harness.verdict.metrics import run_row_values

    suite = tmp_path / "seeded.yaml"
    suite.write_text(SEEDED_SUITE, encoding="utf-8")
    out = tmp_path / "out"
    assert regress(suite, "--out", out, "--run-plots") == 1
    summary = json.loads((out / "summary.json").read_text())
    runs = {r["id"]: r for r in summary["runs"]}
    assert len(runs) == 7 and runs["nominal/di"]["status"] == "PASS"
    seeded = [r for r in runs.values() if r["seeded_group"]]
    assert all(r["as_expected"] for r in summary["runs"])  # no seeded run fails on its own
    assert sorted({r["seed"] for r in seeded}) == [0, 1, 2]
    # with --run-plots the single run writes its plots, the seeded runs still none
    assert all(not list((out / r["out_dir"]).glob("*.png")) for r in seeded)
    assert list((out / runs["nominal/di"]["out_dir"]).glob("*.png"))
    # the seed changes the noise, so the loud runs differ; the quiet ones are the same run
    def paper_errors(variant: str) -> list[float]:
        return [run_row_values(runs[f"noise/di/{variant}/s0{k}"]["metrics"])["paper_err_max_dps"]
                for k in range(3)]

    loud, quiet = paper_errors("loud"), paper_errors("quiet")
    assert len(set(loud)) == 3 and len(set(quiet)) == 1
    groups = {g["id"]: g for g in summary["robustness"]}
    assert list(groups) == ["noise/di/quiet", "noise/di/loud"]
    quiet_rate = groups["noise/di/quiet"]["pass_rate"]["paper"]
    loud_rate = groups["noise/di/loud"]["pass_rate"]["paper"]
    assert (quiet_rate["passed"], quiet_rate["of"]) == (3, 3) and groups["noise/di/quiet"][
        "as_expected"]
    assert loud_rate["passed"] == 0 and loud_rate["status"] == "BELOW"
    assert loud_rate["ci95"] == pytest.approx([0.0, 0.5615], abs=1e-4)
    assert not groups["noise/di/loud"]["as_expected"]
    assert summary["counts"]["groups_unexpected"] == 1
    assert junit_cases(out, "seeded") == {"nominal/di": []}
    assert junit_cases(out, "seeded.robustness") == {"noise/di/quiet": [],
                                                     "noise/di/loud": ["failure"]}
    html = (out / "report.html").read_text()
    worst = groups["noise/di/loud"]["worst"]["paper"]
    assert worst["id"] in html and "Robustness" in html
    assert worst["error_dps"] == max(loud)
    # the worst seed's command, run from the suite's folder, reproduces that run exactly
    args = shlex.split(worst["rerun"])
    assert args[:2] == ["harness", "run"]
    rerun_out = tmp_path / "rerun"
    args[args.index("--out") + 1] = str(rerun_out)
    assert main([*args[1:], "--quiet", "--no-plots"]) == 1
    again = json.loads((rerun_out / "metrics.json").read_text())
    before = runs[worst["id"]]["metrics"]
    assert again["criteria"] == before["criteria"] and again["seed"] == worst["seed"]


@pytest.mark.slow
def test_passing_seeded_runs_keep_a_trace_and_the_others_every_frame(tmp_path: Path) -> None:
    """``--keep-telemetry failed`` (the default): the single run and the failing seeds keep
    every frame, the passing seeds their metrics and a decimated trace; ``all`` keeps every
    frame of every run, with the same metrics."""
    from harness.core.record import read_telemetry, read_telemetry_metadata

    suite = tmp_path / "seeded.yaml"
    # the nominal card's two criteria with a zero limit are marginal whenever they hold
    # (0 s within 0.05 s of 0 s), which keeps every frame; here they allow 0.5 s
    loose = "duration_s: 7, criteria.3.limit_s: 0.5, criteria.8.limit_s: 0.5"
    suite.write_text(SEEDED_SUITE.replace("duration_s: 2.5", loose)
                     .replace("seeds: 3", "seeds: 2"), encoding="utf-8")
    runs_of: dict[str, dict[str, dict]] = {}
    for keep in ("failed", "all"):
        out = tmp_path / keep
        assert regress(suite, "--out", out, "--keep-telemetry", keep) == 1  # the loud group
        summary = json.loads((out / "summary.json").read_text())
        runs_of[keep] = {r["id"]: r for r in summary["runs"]}
        for run_id, run in runs_of[keep].items():
            folder = out / run["out_dir"]
            rows = len(read_telemetry(folder / "telemetry.parquet")["time_s"])
            traced = keep == "failed" and "/quiet/" in run_id
            assert rows == (351 if traced else 700), (keep, run_id)
            kept = read_telemetry_metadata(folder / "telemetry.parquet").get("telemetry")
            assert kept == run["metrics"].get("telemetry")
            assert (kept == {"kept": "trace", "every_n_rows": 2, "rows_flown": 700}) is traced
    for run_id, run in runs_of["all"].items():
        trimmed = {k: v for k, v in runs_of["failed"][run_id]["metrics"].items()
                   if k not in ("telemetry", "wall_time_s", "realtime_factor")}
        assert trimmed == {k: v for k, v in run["metrics"].items()
                           if k not in ("wall_time_s", "realtime_factor")}


@pytest.mark.slow
def test_the_reports_figures_are_drawn_while_the_runs_fly(tmp_path: Path) -> None:
    from harness.batch.baseline import DEFAULT_TOLERANCES
    from harness.batch.executors import Pool, run_specs
    from harness.batch.regress import FlownRuns, _spec
    from harness.batch.suite import resolve_suite
    from harness.report.suite import figure_jobs

    suite = resolve_suite(str(write_suite(tmp_path, extra="  - card: nominal\n    id: alone")),
                          None)
    out = tmp_path / "out"
    with Pool(workers=2) as pool:
        flown = FlownRuns(pool, suite, out, None, DEFAULT_TOLERANCES)
        run_specs([_spec(r, out, False) for r in suite.runs], pool, on_outcome=flown.add,
                  progress=False)

        def not_here(job: Any) -> list[str]:
            raise AssertionError(f"{job[0]} is drawn after the runs")

        jobs = figure_jobs(flown.records(), out)
        figures = flown.map_groups(not_here, jobs)
    assert [job[0] for job in jobs] == ["nominal", "alone"]
    assert [sum(f.startswith("<img") for f in group) for group in figures] == [4, 4]
