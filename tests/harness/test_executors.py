"""Executors: one code path over concurrent.futures, local process pool and Dask.

The mechanics tests call standard-library functions (picklable by reference in a spawned
worker: ``math.factorial``, ``eval``) on pools that fly nothing (``flights=False``: a worker
that starts, or restarts after a crash, does not load the flight layer); the run tests fly
real cards.
"""

from __future__ import annotations

import math
import os
import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from harness.batch.executors import (
    Pool,
    RunOutcome,
    RunSpec,
    execute_run,
    map_unordered,
    run_specs,
)
from harness.cards.loader import shipped_cards
from harness.core.record import TELEMETRY_FILE
from harness.verdict.metrics import without_timing as comparable

NOMINAL = shipped_cards()["nominal"]


def test_map_unordered_returns_every_value_and_reports_exceptions() -> None:
    items = [3, 4, -1, 5, 6, 0]
    with Pool(workers=2, flights=False) as pool:
        done = {c.index: c for c in map_unordered(pool, math.factorial, items)}
    assert sorted(done) == list(range(len(items)))
    for index, item in enumerate(items):
        if item < 0:
            assert done[index].value is None
            assert "ValueError" in (done[index].error or "")
        else:
            assert done[index].error is None
            assert done[index].value == math.factorial(item)


def test_a_worker_that_dies_is_reported_and_the_others_complete() -> None:
    # eval is a picklable builtin; one item kills its worker process outright.
    die = "__import__('os')._exit(3)"
    items = ["6 * 7", "2 ** 10", die, "1 + 1", "sum(range(10))", die, "3 * 3"]
    with Pool(workers=2, flights=False) as pool:
        done = {c.index: c for c in map_unordered(pool, eval, items)}
        # the pool is usable again after the crash
        again = [c.value for c in map_unordered(pool, eval, ["40 + 2"])]
    assert sorted(done) == list(range(len(items)))
    for i in (2, 5):
        assert "worker process died" in (done[i].error or "")
    assert [done[i].value for i in (0, 1, 3, 4, 6)] == [42, 1024, 2, 45, 9]
    assert all(done[i].error is None for i in (0, 1, 3, 4, 6))
    assert again == [42]


_CRASH_THEN_EXIT = textwrap.dedent("""
    from harness.batch.executors import Pool, map_unordered
    die = "__import__('os')._exit(3)"
    if __name__ == "__main__":
        for _ in range(3):
            with Pool(workers=2, flights=False) as pool:
                done = [c for c in map_unordered(pool, eval, ["1", die, "2", die, "3", "4"])]
            assert sum(c.error is not None for c in done) == 2
        print("exiting")
""")


def test_a_process_whose_pool_lost_workers_exits() -> None:
    # Python 3.11's own process pool could leave an idle worker behind after a crash and
    # hang the interpreter at exit; the deadline is generous, the run takes seconds.
    proc = subprocess.run([sys.executable, "-c", _CRASH_THEN_EXIT], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "exiting"


def test_a_pool_of_other_work_starts_its_workers_without_the_flight_layer() -> None:
    probe = "'harness.flight.run' in __import__('sys').modules"
    with Pool(workers=1, flights=False) as pool:
        (done,) = map_unordered(pool, eval, [probe])
    assert (done.value, done.error) == (False, None)


_FREEZE_AT_EXIT = textwrap.dedent("""
    import atexit, gc
    atexit.register(lambda: print(gc.get_freeze_count() > 0))  # runs after those below
    from harness.batch.executors import exit_without_collecting
    exit_without_collecting()
    exit_without_collecting()
    print(gc.get_freeze_count())
""")


def test_a_process_that_asks_for_it_exits_with_its_objects_frozen() -> None:
    # a worker's exit (and then its suite's) waits for no last collection of its objects
    proc = subprocess.run([sys.executable, "-c", _FREEZE_AT_EXIT], capture_output=True,
                          text=True, check=True)
    assert proc.stdout.split() == ["0", "True"]


def test_pool_rejects_zero_workers() -> None:
    with pytest.raises(ValueError, match="at least 1"):
        Pool(workers=0).__enter__()


def test_unreachable_scheduler_is_a_clear_error() -> None:
    with pytest.raises(ConnectionError, match="cannot reach the Dask scheduler"):
        with Pool(scheduler="tcp://127.0.0.1:9", connect_timeout_s=1.0):
            pass


def test_run_spec_is_plain_and_picklable() -> None:
    spec = RunSpec("a/b", str(NOMINAL), "/tmp/x", 3, (("duration_s", 2.0),))
    assert pickle.loads(pickle.dumps(spec)) == spec


def test_outcome_status_and_reason() -> None:
    spec = RunSpec("r", "c", "o")
    assert RunOutcome(spec, None, "Traceback...\nKeyError: 'x'").status == "ERROR"
    assert RunOutcome(spec, None, "Traceback...\nKeyError: 'x'").reason == "KeyError: 'x'"
    aborted = RunOutcome(spec, {"verdict": "ABORTED", "abort_reason": "alpha above 30 deg"})
    assert (aborted.status, aborted.reason) == ("ABORTED", "alpha above 30 deg")
    assert RunOutcome(spec, {"verdict": "PASS"}).reason is None


@pytest.mark.slow
def test_run_specs_flies_real_cards_in_spec_order(tmp_path: Path) -> None:
    specs = [
        RunSpec(f"n{i}", str(NOMINAL), str(tmp_path / f"n{i}"), seed=i,
                overrides=(("duration_s", 3.0),), plots=False)
        for i in range(3)
    ]
    seen: list[str] = []
    with Pool(workers=2) as pool:
        outcomes = run_specs(specs, pool, on_outcome=lambda o: seen.append(o.spec.run_id),
                             progress=False)
    assert [o.spec.run_id for o in outcomes] == ["n0", "n1", "n2"]
    assert sorted(seen) == ["n0", "n1", "n2"]
    for outcome in outcomes:
        assert outcome.status == "PASS", outcome.reason
        assert outcome.metrics is not None and outcome.metrics["duration_s"] == pytest.approx(3.0)
        assert (Path(outcome.spec.out_dir) / TELEMETRY_FILE).exists()
    # the same card and seed in this process gives the same metrics as in the workers
    local = execute_run(RunSpec("again", str(NOMINAL), str(tmp_path / "again"), seed=1,
                                overrides=(("duration_s", 3.0),), plots=False))
    assert comparable(local) == comparable(outcomes[1].metrics)


def test_a_local_pool_says_it_compiles_the_law_once_before_its_workers(unmarked_cache) -> None:
    """A cache the shipped laws were not compiled into (a copy of this process's without its
    marker, so the compile loads instead of taking 20 s): the parent of a local pool
    (``harness regress``, campaigns, ``harness benchmark``) compiles them, saying so in one
    line on standard error, and marks the cache; then it has nothing to compile or say."""
    from adaptive import kernels
    from harness.flight.compiled import MARKER

    cache_dir, copy = unmarked_cache()
    script = ("from harness.batch.executors import Pool, compile_for_workers\n"
              "compile_for_workers(Pool(workers=2))\n")

    def parent() -> str:
        proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                              timeout=600, env={**os.environ,
                                                kernels.CACHE_DIR_VARIABLE: str(cache_dir)})
        assert proc.returncode == 0, proc.stderr
        return proc.stderr

    (line,) = parent().splitlines()
    assert line.startswith("compiling the shipped control laws before the runs")
    assert (copy / MARKER).exists()
    assert parent() == ""


@pytest.mark.slow
def test_workers_load_the_law_the_parent_compiled_and_compile_nothing(tmp_path: Path) -> None:
    """A fresh cache folder: the pool's parent compiles the shipped laws before its workers
    get runs; the workers' runs add nothing to the cache and change none of its files."""
    env = {**os.environ, "NF15B_HARNESS_CACHE_DIR": str(tmp_path / "cache")}
    compiled = subprocess.run(
        [sys.executable, "-c", "from harness.flight.compiled import compile_law; "
         "print(compile_law() > 0)"], env=env, capture_output=True, text=True, timeout=900)
    assert compiled.stdout.split() == ["True"], compiled.stderr
    files = {p: p.stat().st_mtime_ns for p in (tmp_path / "cache").rglob("*")}
    suite = tmp_path / "s.yaml"
    suite.write_text("name: s\ndefaults: {overrides: {duration_s: 3}}\nruns:\n"
                     "  - card: nominal\n    controllers: [di, di+rbf, di+sorbfn, indi]\n"
                     "    expect: ANY\n", encoding="utf-8")
    flown = subprocess.run(
        [sys.executable, "-m", "harness", "regress", str(suite), "--out", str(tmp_path / "o"),
         "--workers", "2", "--no-progress"], env=env, capture_output=True, text=True,
        timeout=900)
    assert flown.returncode == 0, flown.stdout[-2000:] + flown.stderr[-2000:]
    assert {p: p.stat().st_mtime_ns for p in (tmp_path / "cache").rglob("*")} == files
