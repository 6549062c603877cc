"""Campaign throughput (runs per minute) with 1 and 2 workers, as a benchmark.

Run with ``pytest tests/harness/test_campaign_bench.py --benchmark-enable``; without it a
campaign of :data:`CHECK_RUNS` runs once, untimed, as a check that the benchmark still
works. The same figures come from :func:`harness.batch.bench.measure_throughput` (for
``harness bench``).
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import pytest

from harness.batch.campaign import run_campaign
from harness.cards.loader import shipped_cards

NOMINAL = shipped_cards()["nominal"]
#: Runs of a timed campaign.
RUNS = 12
#: Runs of the untimed check (one for each worker of the larger pool): what it checks, the
#: campaign flown to its end on that many workers, needs no more.
CHECK_RUNS = 2


@pytest.mark.slow
@pytest.mark.benchmark(group="campaign throughput")
@pytest.mark.parametrize("workers", [1, 2])
def test_campaign_throughput(benchmark: Any, tmp_path: Path, workers: int) -> None:
    folders = (tmp_path / f"round{i}" for i in itertools.count())
    runs = CHECK_RUNS if benchmark.disabled else RUNS

    def setup() -> tuple[tuple[Any, ...], dict[str, Any]]:
        return (NOMINAL, next(folders)), {"runs": runs, "seed": 0, "workers": workers,
                                          "progress": False}

    result = benchmark.pedantic(run_campaign, setup=setup, rounds=1, iterations=1)
    assert result.executed == runs and result.exit_code == 0
    stats = getattr(benchmark, "stats", None)
    if stats is not None:
        seconds = stats.stats.mean
        benchmark.extra_info["runs_per_min"] = 60.0 * runs / seconds
        benchmark.extra_info["workers"] = workers
