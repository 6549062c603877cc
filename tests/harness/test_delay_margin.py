"""Time-delay margin (harness.verdict.delay, the ``delay_margin`` criterion): the bisection,
the sub-frame delay of the closed loop, and the margin found by flights against the linear
closed loop of the same law and plant."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from harness.analysis import law_linear, loops, margins, operating_point
from harness.analysis.linear import sampled
from harness.core.cards import load_card, parse_card
from harness.core.loop import ClosedLoop
from harness.properties import AXES
from harness.verdict.delay import bisect_delay, delay_card

DATA = Path(__file__).parent / "data"
DELAY_CARD = DATA / "delay_margin_di.yaml"


@pytest.mark.parametrize("threshold", [0, 1, 37, 99, 100])
def test_bisection_finds_the_first_failing_delay(threshold: int) -> None:
    search = bisect_delay(lambda steps: steps >= threshold, 100)
    assert search.margin_steps == threshold
    assert len(search.flights) <= 2 + math.ceil(math.log2(100))
    assert all(failed == (steps >= threshold) for steps, failed in search.flights)


def test_bisection_without_failure_says_so() -> None:
    search = bisect_delay(lambda steps: False, 10)
    assert search.margin_steps is None
    assert search.flights == ((0, False), (10, False))


def test_added_steps_of_one_frame_are_the_card_delay_frame() -> None:
    """Two JSBSim steps added at 200 Hz / 100 Hz fly exactly as ``delay_frames: 1``; one step
    flies neither as none nor as one frame."""
    text = DELAY_CARD.read_text().replace("duration_s: 30", "duration_s: 21")
    card = parse_card(yaml.safe_load(text))
    framed = parse_card(yaml.safe_load(text.replace("mode: di\n",
                                                    "mode: di\n  delay_frames: 1\n")))

    def fly(c, steps: int) -> np.ndarray:
        loop = ClosedLoop.from_card(c, added_delay_steps=steps)
        loop.run()
        return loop.recorder.arrays()["p_radps"]

    two_steps, one_frame = fly(card, 2), fly(framed, 0)
    np.testing.assert_array_equal(two_steps, one_frame)
    one_step, none = fly(card, 1), fly(card, 0)
    assert not np.array_equal(one_step, none)
    assert not np.array_equal(one_step, two_steps)


def test_delay_flights_keep_the_deciding_criteria_only() -> None:
    card = load_card(DELAY_CARD)
    crit = next(c for c in card.criteria if c.kind == "delay_margin")
    flight = delay_card(crit, card)
    assert [c.name for c in flight.criteria] == ["roll_rate", "pitch_rate", "yaw_rate"]


def test_unknown_deciding_criterion_is_one_line_exit_2(tmp_path: Path, capsys) -> None:
    from harness.cli import main

    text = DELAY_CARD.read_text().replace("max_s: 0.4}", "max_s: 0.4, criteria: [nope]}")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "nope" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_ideal_loop_common_delay_margin_is_the_smallest_axis_delay_margin() -> None:
    """On DI + PI over a plant its inversion cancels (the axes decoupled), one delay on every
    command destabilizes the loop with the smallest phase margin / crossover (python-control's
    ``stability_margins``), to one JSBSim step."""
    from tests.harness.test_margins import _ideal, _ideal_plant

    _, plant, law = _ideal()
    predicted_s = min(margins.loop_margins(loops.broken_loop(law.sys, plant, axis),
                                           axis).delay_margin_s for axis in AXES)
    continuous = _ideal_plant()

    def plant_with_delay(steps: int):
        return sampled(continuous, sim_dt_s=0.005, steps_per_frame=2,
                       input_delay_steps=1 + steps)

    steps = loops.common_delay_margin_steps(law.sys, plant_with_delay, max_steps=60)
    assert steps is not None
    # the first delay counted unstable (a mode doubling within a minute) lies at most two
    # steps above the margin of the frequency grid's crossover
    assert predicted_s - 1e-9 <= steps * 0.005 <= predicted_s + 0.010 + 1e-9


@pytest.mark.slow
def test_delay_margin_by_flights_matches_the_linear_closed_loop(tmp_path: Path, capsys) -> None:
    """`harness run` of a card with a delay_margin criterion reports the delay found and its
    resolution; the delay is the linear closed loop's (the same law, JSBSim's linearization)
    to within two JSBSim steps."""
    from harness.cli import main

    code = main(["run", str(DELAY_CARD), "--out", str(tmp_path / "out")])
    printed = capsys.readouterr()
    assert code == 0, printed.out + printed.err
    assert "resolution 0.005 s" in printed.out
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    found = next(c for c in metrics["criteria"] if c["kind"] == "delay_margin")
    assert found["resolution"] == pytest.approx(0.005)
    card = load_card(DELAY_CARD)
    point = operating_point.operating_point(card, at_s=None, networks="zero")
    law = law_linear.linearize_law(point.law, point.u0, 1.0 / card.controller_rate_hz)
    lin = loops.trim_linearization(card)

    def plant_with_delay(steps: int):
        return loops.loop_plant(lin, sim_rate_hz=card.sim_rate_hz,
                                  controller_rate_hz=card.controller_rate_hz,
                                  added_delay_steps=steps)

    # the linear loop's first unstable delay is within two JSBSim steps of the flights': with
    # the loop stable below its first unstable delay (as loops.common_delay_margin_steps,
    # which searches for it, assumes), stable just below that band and unstable at its top
    found_steps = found["value"] * card.sim_rate_hz
    below = math.ceil(found_steps - 2.0 - 1e-9 * card.sim_rate_hz) - 1
    above = math.floor(found_steps + 2.0 + 1e-9 * card.sim_rate_hz)
    assert below < 0 or loops.is_stable(law.sys, plant_with_delay(below))
    assert not loops.is_stable(law.sys, plant_with_delay(above))


def test_schema_lists_the_delay_and_disk_margin_kinds() -> None:
    # a fresh process: the schema as `harness schema` loads it, nothing else imported
    proc = subprocess.run([sys.executable, "-m", "harness", "schema"], capture_output=True,
                          text=True, check=True)
    assert '"delay_margin"' in proc.stdout and '"disk_margin"' in proc.stdout
