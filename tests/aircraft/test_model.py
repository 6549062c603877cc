"""The JSBSim model against its table: trim, derivatives, modes, scales, catalog (real JSBSim)."""

from __future__ import annotations

import math

import pytest

from aircraft.table import load_table
from harness import properties as P
from harness.modelcheck import (
    compare_derivatives,
    jsbsim_modes,
    measure_derivatives,
    table_modes,
)
from harness.sim import Simulation


def test_every_catalog_custom_property_exists_after_load() -> None:
    sim = Simulation()
    pm = sim.fdm.get_property_manager()
    missing = [p.path for p in P.custom_properties() if not pm.hasNode(p.path)]
    assert not missing
    table = load_table()
    scales = [P.derivative_scale(k).path for k in table.derivative_keys()]
    assert all(sim.get(path) == 1.0 for path in scales)
    assert all(sim.get(P.surface[s].fault_effectiveness) == 1.0 for s in P.SURFACES)


def test_trim_is_level_flight_at_the_design_point(trimmed_sim) -> None:
    sim, trim = trimmed_sim()
    assert trim.mach == pytest.approx(0.9, abs=1e-4)
    assert trim.alt_ft == pytest.approx(25000.0, abs=1.0)
    assert 0.0 < math.degrees(trim.alpha_rad) < 6.0
    stab = P.surface["stab_left"]
    table = load_table()
    assert table.actuators["stab_left"].min_rad < trim.stab_rad < 0.0  # trailing edge up
    assert 0.0 < trim.throttle_norm < 1.0
    # trim folded into the commands and trim-rad, JSBSim's trim inputs zeroed
    assert sim.get(stab.cmd_rad) == pytest.approx(trim.stab_rad)
    assert sim.get(stab.trim_rad) == pytest.approx(trim.stab_rad)
    assert sim.get(P.trim_pitch_norm) == 0.0
    sim.step(1000)  # 5 s: stays trimmed with the autothrottle engaged
    assert sim.get(P.alt_ft) == pytest.approx(25000.0, abs=5.0)
    assert abs(sim.get(P.q_radps)) < 1e-3
    assert abs(sim.get(P.p_radps)) < 1e-6
    assert sim.get(P.mach) == pytest.approx(0.9, abs=1e-3)
    assert sim.get(stab.pos_rad) == pytest.approx(trim.stab_rad, abs=1e-9)


def test_derivatives_match_the_table_within_2_percent(trimmed_sim) -> None:
    sim, trim = trimmed_sim()
    checks = compare_derivatives(load_table(), trim, measure_derivatives(sim))
    assert len(checks) == 6 * 13
    bad = [(c.name, c.table, c.measured) for c in checks if not c.passed]
    assert not bad
    nonzero = [c for c in checks if c.table != 0.0]
    assert len(nonzero) > 40


def test_modes_match_the_table_prediction(trimmed_sim) -> None:
    sim, trim = trimmed_sim()
    predicted = table_modes(load_table(), trim)
    measured = jsbsim_modes(sim)
    assert measured.short_period_wn_radps == pytest.approx(predicted.short_period_wn_radps,
                                                           rel=0.02)
    assert measured.short_period_zeta == pytest.approx(predicted.short_period_zeta, abs=0.01)
    assert measured.dutch_roll_wn_radps == pytest.approx(predicted.dutch_roll_wn_radps, rel=0.02)
    assert measured.dutch_roll_zeta == pytest.approx(predicted.dutch_roll_zeta, abs=0.01)
    assert measured.roll_tau_s == pytest.approx(predicted.roll_tau_s, rel=0.02)
    # physically sensible F-15 numbers, not only self-consistent
    assert 1.0 < measured.short_period_wn_radps < 8.0
    assert 0.3 < measured.short_period_zeta < 1.0
    assert 0.0 < measured.dutch_roll_zeta < 0.5
    assert 0.1 < measured.roll_tau_s < 2.0


def test_derivative_scale_changes_the_measured_derivative(trimmed_sim) -> None:
    sim, trim = trimmed_sim()
    base = measure_derivatives(sim)
    sim2, trim2 = trimmed_sim()
    sim2.set(P.derivative_scale("Clp"), 0.5)
    sim2.set(P.derivative_scale("Cm_stab_right"), 0.0)
    scaled = measure_derivatives(sim2)
    assert scaled[("L", "p")] == pytest.approx(0.5 * base[("L", "p")], rel=1e-6)
    assert abs(scaled[("M", "stab_right")]) < 1e-6 * abs(base[("M", "stab_right")])
    assert scaled[("L", "stab_right")] == pytest.approx(base[("L", "stab_right")], rel=1e-6)
    checks = {c.name: c for c in compare_derivatives(load_table(), trim2, scaled)}
    assert not checks["dL/dp"].passed  # the comparison can fail


def test_effectiveness_scales_every_effect_of_one_surface(trimmed_sim) -> None:
    sim, _ = trimmed_sim()
    base = measure_derivatives(sim)
    sim2, _ = trimmed_sim()
    sim2.set(P.surface["stab_right"].fault_effectiveness, 0.25)
    lossy = measure_derivatives(sim2)
    for out in ("Z", "L", "M", "N"):
        assert lossy[(out, "stab_right")] == pytest.approx(0.25 * base[(out, "stab_right")],
                                                           rel=1e-6)
    assert lossy[("M", "stab_left")] == pytest.approx(base[("M", "stab_left")], rel=1e-6)
