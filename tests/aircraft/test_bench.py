"""`harness bench` and the per-step benchmark of the bare NF-15B model."""

from __future__ import annotations

import json

import pytest

from harness.cli import main


def test_bench_json_has_the_contract_keys(capsys) -> None:
    assert main(["bench", "--json", "--seconds", "0.2"]) == 0
    result = json.loads(capsys.readouterr().out)
    for key in ("bare_steps_per_s", "closed_loop_steps_per_s", "ratio", "realtime_factor"):
        assert key in result
    assert result["bare_steps_per_s"] > 0.0  # how fast is for benchmarks, not for tests
    assert result["closed_loop_steps_per_s"] > 0.0
    assert result["ratio"] == pytest.approx(
        result["closed_loop_steps_per_s"] / result["bare_steps_per_s"]
    )
    assert result["realtime_factor"] == pytest.approx(result["closed_loop_steps_per_s"] / 200.0)
    # both cards, each flown whole at least three times in turns with bare stepping
    assert set(result["cards"]) == {"nominal", "paper_stab_lock"} and result["cycles"] >= 3
    for row in result["cards"].values():
        assert row["ratio"] == pytest.approx(row["closed_loop_steps_per_s"]
                                             / result["bare_steps_per_s"])
    assert result["cards"]["nominal"]["ratio"] == result["ratio"]


def test_bench_rejects_bad_seconds(capsys) -> None:
    assert main(["bench", "--seconds", "0"]) == 2
    assert "--seconds" in capsys.readouterr().err


def test_model_command_prints_the_comparison(capsys) -> None:
    assert main(["model"]) == 0
    out = capsys.readouterr().out
    assert "dL/dp" in out and "error %" in out
    assert "short period" in out and "Dutch roll" in out and "roll subsidence" in out


@pytest.mark.benchmark
def test_benchmark_one_jsbsim_step(benchmark, trimmed_sim) -> None:
    sim, _ = trimmed_sim()
    benchmark(sim.step)
    assert sim.time_s > 0.0


@pytest.mark.slow
def test_bench_campaign_reports_runs_per_minute_per_worker_count(capsys) -> None:
    assert main(["bench", "--campaign", "--runs", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result["per_workers"]) == {"1", "2"}
    for row in result["per_workers"].values():
        assert row["executed"] == 1.0 and row["runs_per_min"] > 0.0
        assert row["worker_start_s"] >= 0.0
    assert result["scaling"]["1"] == 1.0


@pytest.mark.slow
def test_bench_campaign_repeats_and_reports_the_median_scaling(capsys) -> None:
    assert main(["bench", "--campaign", "--runs", "1", "--repeat", "3", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert len(result["repeats"]) == 3
    each = sorted(r["scaling"]["2"] for r in result["repeats"])
    assert result["median_scaling"]["2"] == each[1]
    assert result["median_scaling"]["1"] == 1.0


@pytest.mark.parametrize("argv", [["bench", "--campaign", "--repeat", "0"],
                                  ["bench", "--repeat", "3"]])
def test_bench_rejects_a_repeat_it_cannot_use(argv, capsys) -> None:
    assert main(argv) == 2
    assert "--repeat" in capsys.readouterr().err
