"""``harness bench``: throughput of bare JSBSim stepping of the NF-15B and of the closed loop.

Both figures are measured in one process on the same aircraft at the same JSBSim rate, so
their ratio is the cost of the harness around JSBSim. Each measurement is a function
``(seconds) -> steps_per_s`` registered in :data:`MEASUREMENTS`; the closed loop joins by
defining :func:`closed_loop_steps_per_s` (until ``harness.loop`` exists it reports ``None``).
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

from harness.sim import Simulation

#: JSBSim rate of the benchmark (the harness default).
RATE_HZ = 200.0


def bare_steps_per_s(seconds: float) -> float:
    """JSBSim steps per wall-clock second of the trimmed NF-15B, nothing else in the loop.

    Parameters
    ----------
    seconds : float
        Wall-clock time to measure for (after a short warm-up).
    """
    sim = Simulation(dt_s=1.0 / RATE_HZ)
    sim.initialize()
    sim.trim()
    sim.step(200)  # warm-up
    chunk = 1000
    steps = 0
    start = time.perf_counter()
    while True:
        sim.step(chunk)
        steps += chunk
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def closed_loop_steps_per_s(seconds: float) -> float | None:
    """JSBSim steps per second of the full closed loop; None until ``harness.loop`` exists.

    The lead replaces this with a measurement of ``harness.loop.ClosedLoop`` flying a card
    for ``seconds`` of wall-clock time, counting JSBSim steps (not controller frames).
    """
    del seconds
    return None


#: name -> measurement; `measure` runs them in this order.
MEASUREMENTS: dict[str, Callable[[float], float | None]] = {
    "bare_steps_per_s": bare_steps_per_s,
    "closed_loop_steps_per_s": closed_loop_steps_per_s,
}


def measure(seconds: float = 2.0) -> dict[str, float | None]:
    """Run every measurement and derive ``ratio`` and ``realtime_factor``.

    Returns
    -------
    dict
        ``bare_steps_per_s``, ``closed_loop_steps_per_s`` (None if not available),
        ``ratio`` (closed loop / bare) and ``realtime_factor`` (simulated seconds per
        wall-clock second of the closed loop), both None while the closed loop is missing;
        plus ``bare_realtime_factor``, ``bare_us_per_step`` and ``rate_hz``.
    """
    result: dict[str, float | None] = {name: fn(seconds) for name, fn in MEASUREMENTS.items()}
    bare = result["bare_steps_per_s"]
    loop = result["closed_loop_steps_per_s"]
    assert bare is not None
    result["ratio"] = None if loop is None else loop / bare
    result["realtime_factor"] = None if loop is None else loop / RATE_HZ
    result["bare_realtime_factor"] = bare / RATE_HZ
    result["bare_us_per_step"] = 1e6 / bare
    result["rate_hz"] = RATE_HZ
    return result


def configure(parser: argparse.ArgumentParser) -> None:
    """Declare the ``harness bench`` arguments."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--seconds", type=float, default=2.0,
                        help="wall-clock seconds per measurement (default 2)")


def main(args: argparse.Namespace) -> int:
    """Run the benchmark and print it."""
    from harness.cli import UserError

    if not args.seconds > 0.0:
        raise UserError(f"--seconds must be positive, got {args.seconds}")
    result = measure(args.seconds)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"bare JSBSim NF-15B at {RATE_HZ:.0f} Hz: {result['bare_steps_per_s']:.0f} steps/s "
          f"({result['bare_us_per_step']:.2f} us/step, "
          f"{result['bare_steps_per_s'] / RATE_HZ:.0f}x real time)")
    if result["closed_loop_steps_per_s"] is None:
        print("closed loop: not available yet (harness.loop does not exist); ratio: n/a")
    else:
        print(f"closed loop: {result['closed_loop_steps_per_s']:.0f} steps/s, "
              f"ratio {result['ratio']:.3f}, {result['realtime_factor']:.1f}x real time")
    return 0
