"""Frozen margins over time and simultaneous disk margins (harness.analysis.margins_time,
harness.analysis.disk_margins, harness.report.margins_time, the disk_margin criterion)."""

from __future__ import annotations

import math
from pathlib import Path

import control as ct
import numpy as np
import pytest

from harness.analysis import (
    adaptation,
    disk_margins,
    law_linear,
    loops,
    margins,
    margins_store,
    margins_time,
    operating_point,
)
from harness.cards import find_card
from harness.cards.schema import frozen_instants_s
from harness.core.cards import load_card
from harness.properties import AXES, CONTROLLED_SURFACES
from harness.report import margins_time as margins_time_report


def test_frozen_instants_span_the_window_both_ends_included() -> None:
    assert frozen_instants_s(10.0, 30.0, 5.0) == (10.0, 15.0, 20.0, 25.0, 30.0)
    assert frozen_instants_s(10.0, 12.5, 1.0) == (10.0, 11.0, 12.0)
    assert frozen_instants_s(3.0, 3.0, 1.0) == (3.0,)
    assert frozen_instants_s(31.0, 30.0, 1.0) == ()


def test_margin_window_without_an_instant_is_one_line_exit_2_before_flying(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from harness.cli import main

    card = tmp_path / "late.yaml"
    card.write_text("name: late\nduration_s: 30\ncriteria:\n"
                    "  - {name: pm, kind: min_phase_margin_deg, window: {start_s: 40}}\n")
    out = tmp_path / "out"
    assert main(["run", str(card), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "no instant to freeze them at" in err
    assert not out.exists()


def _discrete(sys_c: ct.StateSpace, dt_s: float = 0.01) -> ct.StateSpace:
    return ct.c2d(ct.ss(sys_c), dt_s, method="zoh")


def test_disk_margins_of_decoupled_loops_are_the_worst_loop_and_below_classical() -> None:
    """The simultaneous disk margin of two decoupled loops is the smaller of their own (mu of
    a diagonal matrix under diagonal uncertainty), and a disk's gain and phase margins never
    exceed the classical ones (python-control stability_margins)."""
    s = ct.tf("s")
    first = _discrete(4.0 / (s * (s + 2.0)))
    second = _discrete(2.0 / (s + 1.0) ** 3)
    omega = loops.frequency_grid(0.01)
    singles = [disk_margins.disk_margins(loop, "single", omega) for loop in (first, second)]
    both = disk_margins.disk_margins(ct.append(first, second), "both", omega)
    assert both.alpha == pytest.approx(min(m.alpha for m in singles), rel=1e-3)
    for loop, disk in zip((first, second), singles, strict=True):
        classical = margins.loop_margins(loop, "single", omega)
        assert disk.gain_margin_db <= classical.gain_margin_db + 1e-6
        assert disk.phase_margin_deg <= classical.phase_margin_deg + 1e-6
        # the balanced disk ties gain and phase: (1 + a/2) / (1 - a/2) and 2 atan(a/2)
        assert disk.phase_margin_deg == pytest.approx(math.degrees(2 * math.atan(disk.alpha / 2)))
        assert disk_margins.disk_gain_margin_db(disk.phase_margin_deg) == pytest.approx(
            disk.gain_margin_db)


#: A disk margin: alpha, gain margin (dB), phase margin (deg), its frequency (rad/s).
Margin = tuple[float, float, float, float]


def _full_grid(loop: ct.StateSpace, omega: np.ndarray) -> tuple[Margin, np.ndarray]:
    """python-control's disk margins at every frequency, the smallest (what the screening in
    harness.analysis.disk_margins must reproduce), and the disk margin at each frequency."""
    alpha, gain_db, phase_deg = ct.disk_margins(loop, omega, skew=0.0, returnall=True)
    i = int(np.argmin(alpha))
    return (float(alpha[i]), float(gain_db[i]), float(phase_deg[i]), float(omega[i])), alpha


@pytest.mark.parametrize("channels", [1, 3, pytest.param(6, marks=pytest.mark.slow(
    reason="ab13md at every one of 2,000 frequencies of three random 6-channel loops, about "
           "30 s of CPU; -m 'not slow' keeps the 1- and 3-channel loops"))])
def test_screened_disk_margins_are_those_over_every_frequency(channels: int) -> None:
    """The ab13md bound is computed only where the screening bound allows it to be the
    largest; the margin is still the one over the whole grid, to the bit, and the screening
    bound is above ab13md's wherever it is computed."""
    omega = loops.frequency_grid(0.01)
    rng = np.random.default_rng(channels)
    for _ in range(3):  # random stable loops of eight states (spectral radius 0.95 to 0.999)
        a = rng.normal(size=(8, 8))
        a *= rng.uniform(0.95, 0.999) / np.max(np.abs(np.linalg.eigvals(a)))
        loop = ct.ss(a, rng.normal(size=(8, channels)) * rng.uniform(0.2, 3.0),
                     rng.normal(size=(channels, 8)), rng.normal(size=(channels, channels)), 0.01)
        disk = disk_margins.disk_margins(loop, "x", omega)
        smallest, alpha = _full_grid(loop, omega)
        assert (disk.alpha, disk.gain_margin_db, disk.phase_margin_deg,
                disk.frequency_radps) == smallest
        bound = disk_margins.screening_bound(loop, omega)
        assert np.all(1.0 / alpha <= bound * (1.0 + disk_margins.SCREEN_SLACK))


@pytest.mark.slow
def test_screened_disk_margins_of_a_law_and_the_plant_are_those_over_every_frequency() -> None:
    card = load_card(find_card("hq_margins"))
    point = operating_point.operating_point(card, networks="zero")
    law = law_linear.linearize_law(point.law, point.u0, 0.01)
    plant = loops.loop_plant(loops.trim_linearization(card), sim_rate_hz=card.sim_rate_hz,
                             controller_rate_hz=card.controller_rate_hz)
    omega = loops.frequency_grid(0.01)
    for side in loops.DISK_SIDES:
        loop = loops.multi_loop(law.sys, plant, side)
        disk = disk_margins.disk_margins(loop, side, omega)
        assert (disk.alpha, disk.gain_margin_db, disk.phase_margin_deg,
                disk.frequency_radps) == _full_grid(loop, omega)[0]


def test_disk_margin_limit_is_the_disk_that_holds_both() -> None:
    # 45 deg of disk phase margin needs alpha = 2 tan(22.5 deg): 7.66 dB, above 6 dB
    assert disk_margins.disk_gain_margin_db(45.0) == pytest.approx(7.66, abs=0.01)
    assert disk_margins.disk_gain_margin_db(0.0) == 0.0


@pytest.mark.slow
def test_margins_frozen_at_two_instants_of_a_run() -> None:
    card = load_card(find_card("hq_margins"))
    history = margins_time.analyze_over_time(card, (20.0, 30.0))
    assert history.instants_s == (20.0, 30.0)
    assert all(r is not None and r.stable for r in history.results), history.errors
    for r in history.results:
        # every loop perturbed at once tolerates no more than one loop perturbed alone
        surfaces = min(r.loop(n).gain_margin_db for n in CONTROLLED_SURFACES)
        axes = min(r.loop(n).gain_margin_db for n in AXES)
        assert r.disk_at("input").gain_margin_db <= surfaces + 1e-6
        assert r.disk_at("output").gain_margin_db <= axes + 1e-6
    pitch = history.series("pitch", "phase_margin_deg")
    summary = history.summary(pitch)
    assert summary.minimum == pytest.approx(float(np.min(pitch)))
    assert summary.at_s == history.instants_s[int(np.argmin(pitch))]
    assert summary.minimum <= summary.median
    html = "".join(margins_time_report.report_section([("run", history)]))
    assert "Frozen margins" in html and "<img" in html and "disk" in html
    # the criterion judges the smallest over the instants
    crit = next(c for c in card.criteria if c.kind == "min_phase_margin_deg")
    value, limit, unit, at_s = margins_time.evaluate_criterion(crit, card, (20.0, 30.0))
    assert value == pytest.approx(history.worst(AXES, "phase_margin_deg").value)
    assert (limit, unit) == (45.0, "deg") and at_s in history.instants_s


def test_a_kept_history_reads_back_as_computed(tmp_path: Path) -> None:
    card = load_card(find_card("hq_margins"))
    history = margins_time.analyze_over_time(card, (20.0, 30.0))  # the test above's, cached
    path = margins_store.save_histories(tmp_path / margins_store.MARGINS_FILE, [history])
    (kept,) = margins_store.load_histories(path)
    assert (kept.card, kept.controller, kept.networks, kept.instants_s, kept.errors) == (
        history.card, history.controller, history.networks, history.instants_s,
        history.errors)
    for loop in (*loops.LOOPS, "disk:input", "disk:output"):
        for metric in ("gain_margin_db", "phase_margin_deg"):
            np.testing.assert_array_equal(kept.series(loop, metric),
                                          history.series(loop, metric))
    for a, b in zip(kept.results, history.results, strict=True):
        assert a is not None and b is not None
        # repr: equal floats, nan (no crossover) included, round-trip exactly through JSON
        assert repr((a.loops, a.disk, a.locked, a.rates_dps, a.stable)) == repr(
            (b.loops, b.disk, b.locked, b.rates_dps, b.stable))
        np.testing.assert_array_equal(a.omega_radps, b.omega_radps)
        assert a.response.keys() == b.response.keys()
        for name in a.response:
            np.testing.assert_array_equal(a.response[name], b.response[name])
    assert margins_store.find_history([kept], (20.0, 30.0), "frozen") is kept
    assert margins_store.find_history([kept], (20.0,), "frozen") is None
    assert margins_store.find_history([kept], (20.0, 30.0), "zero") is None
    assert margins_store.load_histories(tmp_path / "none.npz") == []


@pytest.mark.slow
def test_a_run_keeps_its_margins_and_the_report_reads_them_without_flying(
        tmp_path: Path) -> None:
    from harness.cli import main

    out = tmp_path / "run"
    assert main(["run", "hq_margins", "--out", str(out), "--no-plots", "--quiet",
                 "--set", "duration_s=15"]) in (0, 1)
    kept = margins_store.load_histories(out / margins_store.MARGINS_FILE)
    assert kept and all(r is not None for h in kept for r in h.results)
    margins_time._history_cached.cache_clear()  # a fresh process, as the report's
    analysis = adaptation.analyze_run({"id": "run", "out_dir": "run", "status": "PASS"},
                                      tmp_path)
    assert analysis is not None and analysis.error is None
    assert margins_time._history_cached.cache_info().misses == 0  # nothing flown again
    assert analysis.history is not None
    assert analysis.history.instants_s == kept[0].instants_s
