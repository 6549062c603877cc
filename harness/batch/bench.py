"""``harness bench``: throughput of bare JSBSim stepping of the NF-15B and of the closed loop.

Both figures are measured in one process on the same aircraft at the same JSBSim rate, so
their ratio is the cost of the harness around JSBSim. The closed loop flies shipped cards
(:data:`BENCH_CARDS`: ``nominal``, unsaturated, and ``paper_stab_lock``, whose locked
stabilator saturates the allocation) through :class:`harness.core.loop.ClosedLoop`, each card
from its start to its end, again and again; bare stepping and the cards' flights take turns,
so a machine whose load changes during the measurement slows them alike. Each figure is the
best round's throughput (the least disturbed one on a shared machine): the ratio of two
best rounds measured in turns is what the code costs, not what the neighbours do.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from harness import options
from harness.core.sim import trimmed
from harness.errors import UserError

#: JSBSim rate of the benchmark (the harness default).
RATE_HZ = 200.0
#: Shipped cards the closed loop flies; the first is the one the top-level figures are of.
BENCH_CARDS: tuple[str, ...] = ("nominal", "paper_stab_lock")
#: Shipped card of the top-level figures (and of ``--campaign``).
BENCH_CARD = BENCH_CARDS[0]


def bare_round() -> Callable[[int], float]:
    """Rounds of bare stepping of the trimmed NF-15B, nothing else in the loop.

    Returns
    -------
    callable
        ``one(steps)`` steps JSBSim ``steps`` times and returns the steps per wall-clock
        second.
    """
    sim, _ = trimmed(dt_s=1.0 / RATE_HZ)
    sim.step(200)  # warm-up

    def one(steps: int) -> float:
        start = time.perf_counter()
        sim.step(steps)
        return steps / (time.perf_counter() - start)

    return one


def card_round(name: str) -> tuple[Callable[[], float], int]:
    """Rounds of the closed loop: flights of a shipped card, from its start to its end.

    Everything a run does per frame is in the measurement: sensors, the card's law (for the
    paper's ``di+sorbfn``: inversion, networks, allocation and its QP, hedging), the fault
    timeline, writing the internals into the tree and recording telemetry; building and
    trimming the loop is not. Steps are JSBSim steps, not frames.

    Parameters
    ----------
    name : str
        A shipped card.

    Returns
    -------
    tuple of (callable, int)
        ``one()`` flies the card once and returns JSBSim steps per wall-clock second; the
        JSBSim steps of a flight.
    """
    # start-up time: `harness bench --help` loads neither the card schema nor JSBSim
    from harness.cards import shipped_cards  # noqa: PLC0415
    from harness.core.cards import apply_overrides, load_card  # noqa: PLC0415

    # start-up time: the closed loop (the laws) only when a card is flown
    from harness.core.loop import ClosedLoop  # noqa: PLC0415

    card = apply_overrides(load_card(shipped_cards()[name]), {"sim_rate_hz": int(RATE_HZ)})
    warm = ClosedLoop.from_card(card)  # the first frames of a process load the compiled law
    for _ in range(100):
        warm.step_frame()

    def one() -> float:
        loop = ClosedLoop.from_card(card)
        start = time.perf_counter()
        loop.run()
        return loop.frame * loop.steps_per_frame / (time.perf_counter() - start)

    return one, warm.frame_count * warm.steps_per_frame


def measure(seconds: float = 2.0, cards: tuple[str, ...] = BENCH_CARDS) -> dict:
    """Bare stepping and every card's closed loop in turns; their best rounds and ratios.

    A cycle is, for each card, a round of bare stepping as long (in JSBSim steps) as a
    flight of the card, then a flight of the card; cycles repeat until every card has flown
    for ``seconds``, at least three times.

    Parameters
    ----------
    seconds : float
        Wall-clock time of each card's flights, s.
    cards : tuple of str
        Shipped cards to fly (the first gives the top-level figures).

    Returns
    -------
    dict
        For the first card: ``bare_steps_per_s``, ``closed_loop_steps_per_s``, ``ratio``
        (closed loop / bare) and ``realtime_factor`` (simulated seconds per wall-clock
        second of the closed loop); ``bare_realtime_factor``, ``bare_us_per_step``,
        ``rate_hz``, ``cycles``; and ``cards``: per card ``closed_loop_steps_per_s``,
        ``ratio``, ``realtime_factor``, ``flights``.
    """
    bare_one = bare_round()
    flights = {name: card_round(name) for name in cards}
    bare = 0.0
    best = dict.fromkeys(cards, 0.0)
    spent = dict.fromkeys(cards, 0.0)
    cycles = 0
    while cycles < 3 or min(spent.values()) < seconds:
        for name, (one, steps) in flights.items():
            bare = max(bare, bare_one(steps))
            start = time.perf_counter()
            best[name] = max(best[name], one())
            spent[name] += time.perf_counter() - start
        cycles += 1
    per_card = {name: {"closed_loop_steps_per_s": best[name], "ratio": best[name] / bare,
                       "realtime_factor": best[name] / RATE_HZ, "flights": cycles}
                for name in cards}
    first = per_card[cards[0]]
    return {
        "bare_steps_per_s": bare,
        "closed_loop_steps_per_s": first["closed_loop_steps_per_s"],
        "ratio": first["ratio"],
        "realtime_factor": first["realtime_factor"],
        "bare_realtime_factor": bare / RATE_HZ,
        "bare_us_per_step": 1e6 / bare,
        "rate_hz": RATE_HZ,
        "cycles": cycles,
        "cards": per_card,
    }


#: Longest measurement asked for with ``--seconds``: an hour (a few seconds are enough).
MAX_SECONDS = 3600.0


def configure(parser: argparse.ArgumentParser) -> None:
    """Declare the ``harness bench`` arguments on the subcommand's ``parser``."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--campaign", action="store_true",
                        help="measure campaign throughput (runs/min) with 1 and 2 workers instead")
    parser.add_argument("--runs", type=int, default=12,
                        help="campaign runs per worker count, with --campaign (default 12)")
    parser.add_argument("--repeat", type=int, default=1,
                        help="with --campaign: measure this many times and report each "
                             "scaling and their median (default 1)")

    parser.add_argument("--seconds", type=options.positive, default=2.0,
                        help=f"wall-clock seconds per measurement, at most {MAX_SECONDS:g} "
                             "(default 2)")


def main(args: argparse.Namespace) -> int:
    """Run the benchmark the parsed ``args`` ask for and print it."""

    if args.seconds > MAX_SECONDS:
        raise UserError(f"--seconds {args.seconds:g}: at most {MAX_SECONDS:g} per measurement")
    if args.repeat != 1 and not args.campaign:
        raise UserError(f"--repeat {args.repeat}: only with --campaign")
    if args.campaign:
        return _campaign(args.runs, args.json, args.repeat)
    result = measure(args.seconds)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"bare JSBSim NF-15B at {RATE_HZ:.0f} Hz: {result['bare_steps_per_s']:.0f} steps/s "
          f"({result['bare_us_per_step']:.2f} us/step, "
          f"{result['bare_steps_per_s'] / RATE_HZ:.0f}x real time), best of "
          f"{result['cycles']} turns with each card")
    for name, row in result["cards"].items():
        print(f"closed loop ({name} card): {row['closed_loop_steps_per_s']:.0f} steps/s, "
              f"ratio {row['ratio']:.3f}, {row['realtime_factor']:.1f}x real time")
    return 0


def measure_throughput(card_path: Path, work_dir: Path, *, runs: int = 4,
                       workers: Sequence[int] = (1, 2), seed: int = 0) -> dict[str, Any]:
    """Campaign throughput, runs per minute, for each worker count (``harness bench --campaign``).

    For each worker count the local pool's workers are started first and timed
    (``worker_start_s``: spawn, imports, to the first task; each worker pays it once per
    process, see :data:`harness.batch.executors.IDLE_TIMEOUT_S`), then a fresh campaign of ``runs``
    cases of the card runs on them into its own folder under ``work_dir``.
    ``runs_per_min`` is the campaign end to end, as a user sees it with warm workers (runs,
    aggregation and ``campaign.html``); ``runs_per_min_executing`` counts only from the
    campaign's start to its last result, where the workers' scaling shows.

    Parameters
    ----------
    card_path : Path
        A card with dispersions.
    work_dir : Path
        Folder for the campaigns (``bench_w<n>`` each).
    runs : int
        Runs per campaign.
    workers : sequence of int
        Worker counts to measure; the first is the scaling reference.
    seed : int
        Campaign seed.

    Returns
    -------
    dict
        ``{"card", "runs", "per_workers": {"1": {"worker_start_s", "wall_s", "runs_per_min",
        "executing_s", "runs_per_min_executing"}, ...}, "scaling": {"2": ratio, ...}}`` with
        the scaling of ``runs_per_min_executing`` against the first worker count.
    """
    # start-up time: the campaign and its pool only for --campaign
    from harness.batch.campaign import run_campaign  # noqa: PLC0415

    # start-up time: the campaign and its pool only for --campaign
    from harness.batch.executors import Pool, start_workers, workers_for  # noqa: PLC0415

    per: dict[str, dict[str, float]] = {}
    for n in workers:
        with Pool(workers=workers_for(n, runs)) as pool:
            worker_start = start_workers(pool)
        out = work_dir / f"bench_w{n}"
        start = time.perf_counter()
        result = run_campaign(card_path, out, runs=runs, seed=seed, workers=n, progress=False)
        wall = time.perf_counter() - start
        executing = float(result.aggregate["wall_time_s"])
        per[str(n)] = {"worker_start_s": worker_start, "wall_s": wall,
                       "runs_per_min": 60.0 * result.executed / wall, "executing_s": executing,
                       "runs_per_min_executing": 60.0 * result.executed / executing,
                       "executed": float(result.executed)}
    base = per[str(workers[0])]["runs_per_min_executing"]
    return {"card": str(card_path), "runs": runs, "per_workers": per,
            "scaling": {k: v["runs_per_min_executing"] / base for k, v in per.items()}}


def _campaign(runs: int, as_json: bool, repeat: int = 1) -> int:
    """Campaign throughput of the :data:`BENCH_CARD` card with 1 and 2 workers, ``repeat``
    times in a row; the scaling reported is the median of the repeats'."""
    # start-up time: the card schema only for --campaign
    from harness.cards import shipped_cards  # noqa: PLC0415

    if runs < 1:
        raise UserError(f"--runs must be at least 1, got {runs}")
    if repeat < 1:
        raise UserError(f"--repeat must be at least 1, got {repeat}")
    results = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory(prefix="harness-bench-") as work:
            results.append(measure_throughput(shipped_cards()[BENCH_CARD], Path(work),
                                              runs=runs))
    median = {k: statistics.median(r["scaling"][k] for r in results)
              for k in results[0]["scaling"]}
    if as_json:
        print(json.dumps(results[0] if repeat == 1 else
                         {"repeats": results, "median_scaling": median}))
        return 0
    for i, result in enumerate(results, 1):
        label = f"repeat {i} of {repeat}: " if repeat > 1 else ""
        for workers, row in result["per_workers"].items():
            print(f"{label}{workers} worker(s): started in {row['worker_start_s']:.2f} s; "
                  f"{row['runs_per_min_executing']:.0f} runs/min executing, "
                  f"{row['runs_per_min']:.0f} runs/min end to end ({runs} runs of "
                  f"{BENCH_CARD})")
    for workers, ratio in median.items():
        each = ", ".join(f"{r['scaling'][workers]:.2f}" for r in results)
        print(f"scaling at {workers} worker(s): {ratio:.2f}"
              + (f" (median of {repeat}: {each})" if repeat > 1 else ""))
    return 0
