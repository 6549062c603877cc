"""The closed loop's frame (harness.core.loop): the paper law stepped on plain values gives
what its ``step`` gives, the abort limits' box decides as the full check, and the columns the
recorder derives in blocks are what a frame at a time would record (real JSBSim, the shipped
law)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aircraft.table import shipped_table
from harness import columns
from harness.cards import shipped_cards
from harness.core.cards import apply_overrides, load_card
from harness.core.loop import ClosedLoop, _AbortLimits, _inside_rad
from harness.properties import SURFACES


def _card(name: str, **overrides: object):
    return apply_overrides(load_card(shipped_cards()[name]), overrides)


def _fly(loop: ClosedLoop) -> dict[str, np.ndarray]:
    loop.run()
    return loop.recorder.arrays()


@pytest.mark.parametrize("name", ["nominal", "paper_stab_lock"])
def test_the_paper_law_on_plain_values_flies_as_its_step(name: str) -> None:
    card = _card(name)
    values = ClosedLoop.from_card(card)
    assert values._step_values is not None  # the paper law is a ValuesLaw
    stepped = ClosedLoop.from_card(card)
    stepped._step_values = None  # law.step with Measurements and RateCommand
    a, b = _fly(values), _fly(stepped)
    assert list(a) == list(b)
    for column in a:
        assert np.array_equal(a[column], b[column], equal_nan=True), column
    if name == "paper_stab_lock":
        assert a["alloc_saturated"].any()  # the QP at a limit: the whole frame was exercised


def test_the_abort_box_in_rad_decides_as_the_limits_in_degrees() -> None:
    low_deg, high_deg = -6.0, 3.5
    low, high = _inside_rad(low_deg, high_deg)
    assert math.degrees(low) >= low_deg and math.degrees(high) <= high_deg
    for edge in (low, high, math.radians(low_deg), math.radians(high_deg)):
        angle = edge
        for _ in range(4):  # a few ulps either side of each bound
            angle = math.nextafter(angle, -math.inf)
        for _ in range(9):
            if low <= angle <= high:
                assert low_deg <= math.degrees(angle) <= high_deg
            angle = math.nextafter(angle, math.inf)


def test_a_frame_inside_the_box_has_no_violation_and_one_outside_is_checked_in_full() -> None:
    card = _card("nominal")
    limits = _AbortLimits.of(card.abort.with_envelope(shipped_table().envelope))
    a_lo, a_hi, b_hi, nz_lo, nz_hi, w_hi, alt_lo, alt_hi, vt_lo = limits.inside
    trimmed = [0.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.05, 0.0, 25000.0, 0.9, 900.0, 500.0, 1.0,
               0.0, 1.0]
    assert limits.violation(trimmed) is None
    inside = (a_lo <= trimmed[3] <= a_hi and -b_hi <= trimmed[4] <= b_hi
              and nz_lo <= trimmed[12] <= nz_hi and alt_lo <= trimmed[8] <= alt_hi)
    assert inside
    beyond = {3: a_hi + 0.01, 4: -b_hi - 0.01, 12: nz_hi + 1e-9, 0: -w_hi * 1.001,
              8: alt_lo - 1.0, 10: vt_lo - 1.0, 5: math.nan, 6: math.inf}
    for index, value in beyond.items():
        truth = list(trimmed)
        truth[index] = value
        assert limits.violation(truth) is not None, index


def test_the_derived_columns_are_the_frames_values() -> None:
    loop = ClosedLoop.from_card(_card("nominal", duration_s=5.0))
    start_rad = list(loop._motion.previous)
    telemetry = _fly(loop)
    rows = len(telemetry["time_s"])
    assert rows == loop.frame_count
    assert np.array_equal(telemetry["time_s"], np.arange(rows) * loop.frame_dt_s)
    commands, desired = loop._planned
    for i, column in enumerate(columns.COMMAND):
        assert np.array_equal(telemetry[column.name], commands[:rows, i])
    for i, column in enumerate(columns.MODEL):
        assert np.array_equal(telemetry[column.name], desired[:rows, i])
    for surface, start in zip(SURFACES, start_rad, strict=True):
        position = telemetry[f"{surface}_pos_rad"]
        previous = np.concatenate([[start], position[:-1]])
        assert np.array_equal(telemetry[f"{surface}_rate_radps"],
                              (position - previous) * (1.0 / loop.frame_dt_s)), surface


def test_recording_every_other_frame_records_the_previous_positions() -> None:
    every = ClosedLoop.from_card(_card("nominal", duration_s=4.0))
    other = ClosedLoop.from_card(_card("nominal", duration_s=4.0, **{"record.rate_hz": 50}))
    assert other.record_every == 2 and not other._motion.derive_previous
    a, b = _fly(every), _fly(other)
    for column in b:  # the same flight: every other row of the full recording
        assert np.array_equal(b[column], a[column][::2], equal_nan=True), column


def test_an_infinite_state_is_outside_the_box_even_under_infinite_limits() -> None:
    abort = _card("nominal").abort.with_envelope(shipped_table().envelope)
    # limits a card cannot give (the schema wants finite numbers), built around it
    limits = _AbortLimits.of(abort.model_copy(update={"nz_max_g": math.inf,
                                                      "alt_max_ft": math.inf}))
    assert all(math.isfinite(bound) for bound in limits.inside)
    _, _, _, _, nz_hi, _, _, alt_hi, _ = limits.inside
    assert math.inf > nz_hi and math.inf > alt_hi  # an infinite nz or altitude: full check
