"""pytest-benchmark: what a user waits for, with a committed baseline.

- ``harness run`` of a 60 s card with its plots, as a user starts it (a fresh process);
- the main job's cost per run: one seeded run of the paper suite as a worker flies it
  (``harness regress --suite paper``'s default ``--keep-telemetry failed``);
- one controller step, saturated and not: ``tests/adaptive/test_bench_controller.py``.

Compare with the committed baseline (``docs/speed.md`` says how it was measured)::

    pytest tests/benchmarks tests/adaptive/test_bench_controller.py -k bench -m '' \
        --benchmark-enable --benchmark-storage=file://tests/benchmarks \
        --benchmark-compare=0004 --benchmark-compare-fail=median:25%

Without ``--benchmark-enable`` each benchmark runs once, as a check that it still works;
the two here fly whole 60 s cards, so they are also marked slow.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from harness.batch.baseline import DEFAULT_TOLERANCES
from harness.batch.executors import execute_run
from harness.batch.regress import _spec, telemetry_policies
from harness.batch.suite import resolve_suite
from harness.core.record import RUN_PLOT_FILES, TELEMETRY_FILE, TRACE_ROWS, read_telemetry

ROUNDS = 3


@pytest.mark.slow
@pytest.mark.benchmark(group="harness run")
def test_bench_harness_run_of_a_60s_card_with_plots(benchmark: Any, tmp_path: Path) -> None:
    out = tmp_path / "run"
    command = [sys.executable, "-m", "harness", "run", "paper_stab_lock", "--out", str(out),
               "--quiet"]

    def run() -> subprocess.CompletedProcess[str]:
        return subprocess.run(command, capture_output=True, text=True, timeout=900)

    proc = benchmark.pedantic(run, rounds=ROUNDS, iterations=1)
    assert proc.returncode in (0, 1), proc.stderr  # PASS or FAIL: a verdict, no error
    assert json.loads((out / "metrics.json").read_text())["duration_s"] == pytest.approx(60.0)
    assert all((out / name).stat().st_size > 10_000 for name in RUN_PLOT_FILES)


@pytest.mark.slow
@pytest.mark.benchmark(group="main job per run")
def test_bench_main_job_per_seeded_run(benchmark: Any, tmp_path: Path) -> None:
    suite = resolve_suite(None, "paper")
    policies = telemetry_policies(suite, DEFAULT_TOLERANCES, "failed")
    run = next(r for r in suite.runs if r.run_id == "disturbance/di+sorbfn/noise_0.02/s00")
    spec = _spec(run, tmp_path, False, policies)
    metrics = benchmark.pedantic(execute_run, args=(spec,), rounds=ROUNDS, iterations=1)
    assert metrics["verdict"] == "PASS" and metrics["telemetry"]["kept"] == "trace"
    rows = len(read_telemetry(Path(spec.out_dir) / TELEMETRY_FILE)["time_s"])
    assert rows <= TRACE_ROWS + 1
