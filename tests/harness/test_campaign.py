"""Monte Carlo campaigns: reproducible draws, resume, aggregation, exit codes."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from harness.analysis.campaign import aggregate, percentiles
from harness.analysis.stats import wilson_interval
from harness.batch.campaign import run_campaign
from harness.batch.campaign.cases import draw_case, run_name
from harness.batch.campaign.store import INDEX_FILE, load_results, read_index
from harness.cards.loader import shipped_cards
from harness.cli import main
from harness.core.cards import load_card
from harness.verdict.metrics import without_timing as comparable

CARD = Path(__file__).parent / "data" / "dispersed_short.yaml"  # uniform, normal and choice
SHORT = {"duration_s": "2.5"}


# --- draws and statistics (no flying) -----------------------------------------------------
def test_case_k_depends_only_on_seed_and_k() -> None:
    card = load_card(CARD)
    three = [draw_case(card, 7, k) for k in range(3)]
    five = [draw_case(card, 7, k) for k in range(5)]
    assert three == five[:3]
    assert list(five[4].params) == [d.path for d in card.dispersions]
    assert len({c.params["plant.derivative_scales.Clp"] for c in five}) == 5
    assert len({c.run_seed for c in five}) == 5
    assert draw_case(card, 8, 0) != draw_case(card, 7, 0)
    for case in five:
        assert 0.8 <= case.params["plant.derivative_scales.Clp"] < 1.2
        assert case.params["faults.0.surface"] in ("stab_right", "aileron_left")
    many = [draw_case(card, 7, k).params["faults.0.surface"] for k in range(40)]
    assert set(many) == {"stab_right", "aileron_left"}


def test_wilson_interval_known_values() -> None:
    # reference values of the Wilson score interval at 95 %
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.27753), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.72247, 1.0), abs=1e-4)
    assert wilson_interval(5, 10) == pytest.approx((0.23659, 0.76341), abs=1e-4)
    assert wilson_interval(81, 100) == pytest.approx((0.72229, 0.87495), abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def _result(k: int, status: str, err: float, clp: float) -> dict[str, Any]:
    return {"k": k, "status": status, "run_seed": k, "reason": None,
            "params": {"plant.derivative_scales.Clp": clp},
            "metrics": {"verdict": status,
                        "criteria": [{"name": "roll_error", "value": err, "limit": 1.0,
                                      "passed": err <= 1.0, "unit": "deg/s"}],
                        "max_error_dps": {"roll_error": {"roll": err, "pitch": 0.1, "yaw": 0.0}},
                        "node_count": {"roll": {"max": k, "final": k}},
                        "time_saturated_s": 0.0}}


def test_aggregate_pass_rate_percentiles_and_worst_cases() -> None:
    results = [_result(k, "PASS" if k < 8 else "FAIL", 0.1 * (k + 1), 1.0 + 0.01 * k)
               for k in range(10)]
    results.append({"k": 10, "status": "ERROR", "run_seed": 0, "params": {}, "metrics": None,
                    "reason": "worker process died"})
    agg = aggregate(results, worst=3)
    assert agg["counts"] == {"PASS": 8, "FAIL": 2, "ABORTED": 0, "UNCHECKED": 0, "ERROR": 1}
    rate = agg["pass_rate"]
    assert (rate["passed"], rate["of"], rate["value"]) == (8, 10, 0.8)
    assert rate["ci95"] == pytest.approx(list(wilson_interval(8, 10)))
    roll = agg["percentiles"]["err_roll_dps"]
    assert roll["count"] == 10 and roll["p0"] == pytest.approx(0.1)
    assert roll["p100"] == pytest.approx(1.0) and roll["p50"] == pytest.approx(0.55)
    # failures first; the ERROR run (no result) is listed apart, in no statistic
    assert [w["k"] for w in agg["worst"]] == [9, 8, 7]
    assert agg["worst"][0]["params"] == {"plant.derivative_scales.Clp": 1.09}
    assert agg["errors"] == [{"k": 10, "reason": "worker process died"}]


def test_percentiles_ignore_non_finite() -> None:
    stats = percentiles([1.0, 2.0, math.nan, 3.0])
    assert stats["count"] == 3 and stats["non_finite"] == 1 and stats["p50"] == 2.0


# --- real campaigns ----------------------------------------------------------------------
def _by_k(folder: Path) -> dict[int, dict[str, Any]]:
    return load_results(folder)


def _same_run(a: dict[str, Any], b: dict[str, Any]) -> None:
    assert a["params"] == b["params"] and a["run_seed"] == b["run_seed"]
    assert comparable(a["metrics"]) == comparable(b["metrics"])


@pytest.mark.slow
def test_run_k_is_identical_for_3_and_5_runs_and_resume_skips_finished(tmp_path: Path) -> None:
    grown, fresh = tmp_path / "grown", tmp_path / "fresh"
    first = run_campaign(CARD, grown, runs=3, seed=5, overrides=SHORT, workers=2,
                         progress=False)
    assert first.executed == 3 and first.exit_code == 0
    resumed = run_campaign(CARD, grown, runs=5, seed=5, overrides=SHORT, workers=2,
                           progress=False)
    assert resumed.executed == 2  # runs 0..2 were finished and are not redone
    assert resumed.aggregate["runs"] == 5
    full = run_campaign(CARD, fresh, runs=5, seed=5, overrides=SHORT, workers=2,
                        progress=False)
    assert full.executed == 5
    a, b = _by_k(grown), _by_k(fresh)
    assert sorted(a) == sorted(b) == [0, 1, 2, 3, 4]
    for k in range(5):
        _same_run(a[k], b[k])
    assert a[0]["params"] != a[1]["params"]
    assert comparable(a[0]["metrics"]) != comparable(a[1]["metrics"])

    # nothing left to do
    assert run_campaign(CARD, grown, runs=5, seed=5, overrides=SHORT, workers=1,
                        progress=False).executed == 0

    # an interruption: run 4's result never written, the index line cut halfway
    (grown / "runs" / f"{run_name(4)}.json").unlink()
    with (grown / INDEX_FILE).open("a") as index:
        index.write('{"k": 4, "sta')
    again = run_campaign(CARD, grown, runs=5, seed=5, overrides=SHORT, workers=1,
                         progress=False)
    assert again.executed == 1
    _same_run(_by_k(grown)[4], b[4])

    # one case alone, by its index
    assert main(["campaign", str(CARD), "--only", "2", "--seed", "5", "--out", str(grown),
                 "--set", "duration_s=2.5", "--workers", "1", "--no-progress"]) == 0
    _same_run(_by_k(grown)[2], b[2])

    agg = json.loads((grown / "campaign.json").read_text())
    assert agg["counts"]["PASS"] == 5 and agg["pass_rate"]["ci95"][1] == 1.0
    assert agg["parameters"] == [d.path for d in load_card(CARD).dispersions]
    assert len(agg["worst"]) == 5 and "err_max_dps" in agg["percentiles"]
    html = (grown / "campaign.html").read_text()
    assert html.count("data:image/png;base64,") == 2 and "Wilson" in html
    # append-only, one line per finished run (and the cut line, ignored)
    assert len((grown / INDEX_FILE).read_text().splitlines()) == 3 + 2 + 1 + 1 + 1
    entries = read_index(grown)
    assert sorted(e["k"] for e in entries[:5]) == [0, 1, 2, 3, 4]
    assert [e["k"] for e in entries[5:]] == [4, 2]


@pytest.mark.slow
def test_failing_campaign_exits_1_with_its_pass_rate(tmp_path: Path) -> None:
    out = tmp_path / "strict"
    code = main(["campaign", str(CARD), "--runs", "2", "--out", str(out),
                 "--set", "duration_s=2.5", "--set", "criteria.0.limit_dps=0.001",
                 "--workers", "2", "--no-progress", "--no-telemetry"])
    assert code == 1
    assert (out / "runs" / f"{run_name(1)}.json").exists()
    assert not (out / "runs" / run_name(1)).exists()  # --no-telemetry: no run folder
    agg = json.loads((out / "campaign.json").read_text())
    assert agg["counts"]["FAIL"] == 2 and agg["pass_rate"]["value"] == 0.0
    assert agg["pass_rate"]["ci95"][0] == 0.0 and agg["pass_rate"]["ci95"][1] < 1.0


def test_bad_campaign_input_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                    ) -> None:
    no_dispersions = shipped_cards()["roll_sweep"]
    assert not load_card(no_dispersions).dispersions
    base = ["campaign", "--out", str(tmp_path / "c"), "--no-progress"]
    assert main([*base, str(no_dispersions), "--runs", "2"]) == 2
    assert "no dispersions" in capsys.readouterr().err
    assert main([*base, str(CARD)]) == 2  # neither --runs nor --only
    assert main([*base, str(CARD), "--runs", "0"]) == 2
    assert main([*base, str(CARD), "--runs", "1", "--set", "initial.mach=-3"]) == 2
    assert main([*base, str(tmp_path / "missing.yaml"), "--runs", "1"]) == 2
    capsys.readouterr()
    # a folder that holds another campaign is refused
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "campaign.spec.json").write_text(json.dumps(
        {"card_sha256": "x", "seed": 1, "overrides": {}}))
    assert main([*base, str(CARD), "--runs", "1"]) == 2
    assert "another card content" in capsys.readouterr().err


@pytest.mark.slow
def test_interrupted_campaign_resumes_without_redoing_finished_runs(tmp_path: Path) -> None:
    """A real Ctrl-C (SIGINT to the campaign process) while runs are in flight."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "c"
    args = [sys.executable, "-m", "harness", "campaign", str(CARD), "--runs", "30",
            "--seed", "4", "--out", str(out), "--set", "duration_s=2.5", "--workers", "2",
            "--no-progress"]
    # SIGINT at its default in the child: a job a non-interactive shell starts in the
    # background inherits SIGINT ignored (POSIX), and Python then never raises Ctrl-C
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    # no wall-clock deadline: on a loaded machine the workers' start alone can take minutes
    while len(read_index(out)) < 2:
        assert proc.poll() is None, "the campaign ended before two runs were in its index"
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=120)
    assert proc.returncode == 130
    finished = {e["k"] for e in read_index(out)}
    assert 2 <= len(finished) < 30
    # a result file is written before its index line: at most one can be ahead of the index
    assert finished <= set(load_results(out)) and len(load_results(out)) - len(finished) <= 1
    resumed = run_campaign(CARD, out, runs=30, seed=4, overrides=SHORT, workers=2,
                           progress=False)
    assert resumed.executed == 30 - len(finished)
    assert sorted(load_results(out)) == list(range(30))
    assert resumed.exit_code == 0
