"""Transient criteria and event-anchored windows on telemetry whose answer is known."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from adaptive.paper_law import INTERNALS
from harness.cards import TELEMETRY_COLUMNS
from harness.core.cards import parse_card
from harness.errors import CardError
from harness.verdict.criteria import (
    NO_LIMIT_NOTE,
    UNVERIFIED_LIMIT_NOTE,
    CriterionResult,
    evaluate_criteria,
)
from harness.verdict.transients import max_excursion

RATE_HZ = 100
DURATION_S = 20.0


def telemetry() -> dict[str, np.ndarray]:
    """Level flight, every column of a paper-law run, on a 100 Hz grid over 20 s."""
    t = np.arange(int(DURATION_S * RATE_HZ)) / RATE_HZ
    data = {name: np.zeros_like(t) for name in (*TELEMETRY_COLUMNS, *(s.name for s in INTERNALS))}
    data["time_s"] = t
    data["n_pilot_z_g"] = np.full_like(t, -1.0)  # JSBSim's sign: -1 g in level flight
    return data


def card(criteria: list[dict], **extra: object) -> object:
    return parse_card({
        "name": "c", "duration_s": DURATION_S,
        "faults": [{"id": "lock", "surface": "stab_right", "kind": "lock", "angle_deg": -10,
                    "start_s": 5, "end_s": 15}],
        "criteria": criteria, **extra,
    })  # fmt: skip


def by_name(results: list[CriterionResult]) -> dict[str, CriterionResult]:
    return {r.name: r for r in results}


def bump(t: np.ndarray, start_s: float, peak: float) -> np.ndarray:
    """A half-sine of ``peak`` over the second after ``start_s``."""
    inside = (t >= start_s) & (t < start_s + 1.0)
    return np.where(inside, peak * np.sin(np.pi * (t - start_s)), 0.0)


def test_excursion_is_measured_from_the_pre_event_trend() -> None:
    t = np.arange(0.0, 10.0, 0.01)
    ramp = 2.0 * t  # a trend the event does not cause
    values = ramp + bump(t, 5.0, 3.0)
    assert max_excursion(t, values, 5.0, 7.0, 1.0) == pytest.approx(3.0, abs=1e-3)
    assert max_excursion(t, values, 8.0, 10.0, 1.0) == pytest.approx(0.0, abs=1e-9)
    assert np.isnan(max_excursion(t, values, 20.0, 22.0, 1.0))


def test_load_factor_transients_at_the_pilots_station() -> None:
    tel = telemetry()
    t = tel["time_s"]
    tel["n_pilot_z_g"] = tel["n_pilot_z_g"] - bump(t, 5.0, 0.7)  # 0.7 g up after the lock
    tel["n_pilot_y_g"] = bump(t, 15.0, 0.2)  # 0.2 g sideways after the release
    c = card([
        {"name": "nz_lock", "kind": "transient_load_factor", "direction": "normal",
         "window": {"at": "fault:lock"}},
        {"name": "nz_release", "kind": "transient_load_factor", "direction": "normal",
         "window": {"at": "fault:lock:end"}},
        {"name": "ny_release", "kind": "transient_load_factor", "direction": "lateral",
         "window": {"at": "fault:lock:end"}},
    ])  # fmt: skip
    r = by_name(evaluate_criteria(c, tel))
    assert r["nz_lock"].value == pytest.approx(0.7, abs=1e-3) and not r["nz_lock"].passed
    assert r["nz_lock"].limit == 0.5 and r["nz_lock"].gate and r["nz_lock"].unit == "g"
    assert r["nz_lock"].window_s == (5.0, 7.0)  # 2 s after the event by default
    assert r["nz_lock"].note == UNVERIFIED_LIMIT_NOTE
    assert r["nz_release"].value == pytest.approx(0.0, abs=1e-9) and r["nz_release"].passed
    assert r["ny_release"].value == pytest.approx(0.2, abs=1e-3) and r["ny_release"].passed
    assert r["ny_release"].window_s == (15.0, 17.0)


def test_rate_transients_off_the_trend_or_the_desired_response() -> None:
    tel = telemetry()
    t = tel["time_s"]
    # the pilot commands a roll-rate ramp through the lock; the aircraft follows it and
    # departs from it by 12 deg/s for a second
    tel["p_model_radps"] = np.deg2rad(np.where(t >= 4.0, 10.0 * (t - 4.0), 0.0))
    tel["p_radps"] = tel["p_model_radps"] + np.deg2rad(bump(t, 5.0, 12.0))
    tel["q_radps"] = np.deg2rad(bump(t, 5.0, 4.0))
    c = card([
        {"name": "p_trend", "kind": "transient_rate", "axis": "roll",
         "window": {"at": "fault:lock"}},
        {"name": "p_response", "kind": "transient_rate", "axis": "roll",
         "relative_to": "response", "window": {"at": "fault:lock", "length_s": 1.5}},
        {"name": "q", "kind": "transient_rate", "axis": "pitch", "window": {"at": "fault:lock"}},
        {"name": "q_limited", "kind": "transient_rate", "axis": "pitch", "limit_dps": 3.0,
         "window": {"at": "fault:lock"}},
    ])  # fmt: skip
    r = by_name(evaluate_criteria(c, tel))
    # the ramp started 1 s before the lock: its trend (10 deg/s^2) is taken out either way
    assert r["p_trend"].value == pytest.approx(12.0, abs=0.05)
    assert r["p_response"].value == pytest.approx(12.0, abs=0.05)
    assert r["p_response"].window_s == (5.0, 6.5)
    assert not r["p_trend"].passed and r["p_trend"].limit == 10.0
    # no sourced limit for pitch: reported, not gating, no limit
    assert r["q"].value == pytest.approx(4.0, abs=1e-3)
    assert np.isnan(r["q"].limit) and not r["q"].gate and r["q"].note == NO_LIMIT_NOTE
    # the card's own limit gates
    assert r["q_limited"].gate and not r["q_limited"].passed and r["q_limited"].note is None


def test_sideslip_transient_is_the_largest_sideslip() -> None:
    tel = telemetry()
    t = tel["time_s"]
    tel["beta_rad"] = np.deg2rad(-bump(t, 15.0, 3.0))
    c = card([{"name": "beta", "kind": "transient_sideslip", "window": {"at": "fault:lock:end"},
               "limit_deg": 2.0}])
    (res,) = evaluate_criteria(c, tel)
    assert res.value == pytest.approx(3.0, abs=1e-3) and not res.passed and res.unit == "deg"


def test_windows_follow_the_fault_times_the_run_applied() -> None:
    tel = telemetry()
    t = tel["time_s"]
    tel["n_pilot_z_g"] = tel["n_pilot_z_g"] - bump(t, 7.0, 0.3)
    c = card([{"name": "nz", "kind": "transient_load_factor", "direction": "normal",
               "window": {"at": "fault:lock"}},
              {"name": "later", "kind": "max_abs_error", "axis": "roll", "limit_dps": 1,
               "window": {"at": {"from": "fault:lock:end", "offset_s": 1}, "length_s": 3}}])
    moved = by_name(evaluate_criteria(c, tel, {"lock": (7.0, 16.0)}))
    assert moved["nz"].window_s == (7.0, 9.0)
    assert moved["nz"].value == pytest.approx(0.3, abs=1e-3)
    assert moved["later"].window_s == (17.0, 20.0)


def test_input_anchor_is_a_manoeuvres_start() -> None:
    c = parse_card({"name": "c", "duration_s": 10.0, "stick": {"lateral": [
        {"kind": "doublet", "start_s": 1.0, "half_period_s": 1.0, "amplitude": 0.2},
        {"kind": "step", "start_s": 6.0, "amplitude": 0.1}]},
        "criteria": [{"name": "step_roll", "kind": "transient_rate", "axis": "roll",
                      "relative_to": "response", "window": {"at": "input:lateral:1"}}]})
    tel = {k: v[:1000] for k, v in telemetry().items()}
    (res,) = evaluate_criteria(c, tel)
    assert res.window_s == (6.0, 8.0)


@pytest.mark.parametrize(("criteria", "message"), [
    ([{"name": "x", "kind": "transient_rate", "axis": "roll", "window": {"at": "fault:lok"}}],
     "criteria.0.window.at: no fault with id 'lok' (did you mean 'lock'?)"),
    ([{"name": "x", "kind": "transient_rate", "axis": "roll",
       "window": {"at": {"from": "fault:lock:end", "offset_s": 4}}}],
     "criteria.0.window: ends at 21 s, after the run's end (duration_s 20)"),
    ([{"name": "x", "kind": "max_abs_error", "axis": "roll", "limit_dps": 1,
       "window": {"start_s": 5, "end_s": 25}}],
     "criteria.0.window: ends at 25 s, after the run's end"),
    ([{"name": "x", "kind": "transient_rate", "axis": "roll", "window": {"start_s": 5}}],
     "a transient criterion is windowed at an event"),
    ([{"name": "x", "kind": "max_abs_error", "axis": "roll", "limit_dps": 1,
       "window": {"at": "fault:lock"}}], "criteria.0.window.length_s: needed with window.at"),
    ([{"name": "x", "kind": "transient_rate", "axis": "pitch", "gate": True,
       "window": {"at": "fault:lock"}}], "criteria.0.gate: no sourced default limit"),
    ([{"name": "x", "kind": "transient_rate", "axis": "roll",
       "window": {"at": "input:lateral:0"}}], "no input shape 'input:lateral:0'"),
])  # fmt: skip
def test_bad_windows_are_one_clear_error(criteria: list[dict], message: str) -> None:
    with pytest.raises(CardError, match=re.escape(message)):
        card(criteria)


def test_check_and_run_refuse_a_window_past_the_end_before_flying(tmp_path, capsys) -> None:
    from harness.cli import main

    path = tmp_path / "late.yaml"
    path.write_text(
        "name: late\nduration_s: 20\n"
        "faults: [{id: lock, surface: stab_right, kind: lock, angle_deg: -5, start_s: 5,"
        " end_s: 19}]\n"
        "criteria: [{name: t, kind: transient_load_factor, direction: normal,"
        " window: {at: 'fault:lock:end'}}]\n"
    )
    for command in (["check", str(path)], ["run", str(path), "--out", str(tmp_path / "o")]):
        assert main(command) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and "ends at 21 s, after the run's end" in lines[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_paper_stab_lock_shows_transients_and_both_measures(tmp_path) -> None:
    proc = subprocess.run([sys.executable, "-m", "harness", "run", "paper_stab_lock", "--out",
                           str(tmp_path), "--no-plots"], capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 1, proc.stderr  # FAIL: the flight-test verdict
    out = proc.stdout
    assert "nz_transient_lock:" in out and "window 10-12 s" in out
    assert "nz_transient_release:" in out and "window 50-52 s" in out
    m = json.loads((tmp_path / "metrics.json").read_text())
    crit = {c["name"]: c for c in m["criteria"]}
    paper = crit["roll_error_paper"]
    assert paper["paper_value"] < 1.0 and paper["flight_test_value"] > paper["paper_value"]
    assert not paper["gate"]
    # the release: the paper's measure holds, the flight test does not
    assert crit["roll_error_paper_release"]["passed"]
    assert not crit["roll_error_release"]["passed"] and "roll_error_release" in m["failed"]
    assert crit["nz_transient_release"]["window_s"] == [50.0, 52.0]
    assert "flight-test" in out and "paper" in out


def test_a_dispersed_onset_moves_the_window_with_it() -> None:
    from harness.core.cards import apply_overrides
    from harness.verdict.criteria import criterion_windows_s

    c = card([{"name": "nz", "kind": "transient_load_factor", "direction": "normal",
               "window": {"at": "fault:lock:end"}}])
    moved = apply_overrides(c, {"faults.0.start_s": "6.5", "faults.0.end_s": "12.25"})
    assert criterion_windows_s(c)["nz"] == (15.0, 17.0)
    assert criterion_windows_s(moved)["nz"] == (12.25, 14.25)
