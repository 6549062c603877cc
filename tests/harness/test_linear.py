"""`harness linearize` and harness.analysis.linear: the JSBSim plant as python-control systems.

The export is checked against what `harness model` reports (FGLinearization's modes and the
table's prediction), its surface columns against independent JSBSim measurements, and the
sampled plant against JSBSim's own pulse response.
"""

from __future__ import annotations

import math

import control as ct
import jsbsim
import numpy as np
import pytest

from aircraft.build import TRIM_GAIN_RAD
from aircraft.table import load_table
from harness import properties as P
from harness.analysis import linear, modelcheck
from harness.cli import main
from harness.core.sim import trimmed
from harness.properties import CONTROLLED_SURFACES, SURFACES

# pytest-xdist's --dist loadgroup: this module's tests on one worker, its module fixture made once
pytestmark = pytest.mark.xdist_group("test_linear")


@pytest.fixture(scope="module")
def export(tmp_path_factory):
    out = tmp_path_factory.mktemp("linearize")
    assert main(["linearize", "--at", "25000,0.9", "--out", str(out)]) == 0
    return out / linear.NPZ_FILE


def _eigen_modes(a: np.ndarray, states: list[str]) -> dict[str, float]:
    """Short period and Dutch roll from the eigenvalues, with numpy alone."""
    def sub(names):
        index = [states.index(n) for n in names]
        return np.linalg.eigvals(a[np.ix_(index, index)])

    def pair(eigs):
        return max((e for e in eigs if e.imag > 1e-6), key=abs)

    sp = pair(sub(["vtrue_fps", "alpha_rad", "theta_rad", "q_radps"]))
    lat = sub(["beta_rad", "phi_rad", "p_radps", "r_radps"])
    dr = pair(lat)
    roll = max((e.real for e in lat if abs(e.imag) <= 1e-6), key=abs)
    return {"sp_wn": abs(sp), "sp_zeta": -sp.real / abs(sp), "dr_wn": abs(dr),
            "dr_zeta": -dr.real / abs(dr), "roll_tau": -1.0 / roll}


def test_export_rebuilds_the_modes_harness_model_reports(export) -> None:
    data = np.load(export)
    sys = ct.ss(data["A"], data["B"], data["C"], data["D"], states=list(data["states"]),
                inputs=list(data["inputs"]), outputs=list(data["outputs"]))
    states = list(sys.state_labels)
    held = _eigen_modes(sys.A, states)
    sim, trim = trimmed()
    reported = modelcheck.jsbsim_modes(sim)  # the JSBSim column of `harness model`
    assert held["sp_wn"] == pytest.approx(reported.short_period_wn_radps, rel=1e-3)
    assert held["sp_zeta"] == pytest.approx(reported.short_period_zeta, abs=2e-3)
    assert held["dr_wn"] == pytest.approx(reported.dutch_roll_wn_radps, rel=1e-3)
    assert held["dr_zeta"] == pytest.approx(reported.dutch_roll_zeta, abs=2e-3)
    assert held["roll_tau"] == pytest.approx(reported.roll_tau_s, rel=1e-2)
    # with the canard schedule acting at once: the "table+canard sched." column
    a = sys.A.copy()
    alpha = states.index("alpha_rad")
    for i, name in enumerate(sys.input_labels):
        if name.startswith("canard"):
            a[:, alpha] += sys.B[:, i] * float(data["canard_gain"])
    scheduled = _eigen_modes(a, states)
    predicted = modelcheck.table_modes(load_table(), trim, canard_schedule=True)
    assert scheduled["sp_wn"] == pytest.approx(predicted.short_period_wn_radps, rel=0.02)
    assert scheduled["sp_zeta"] == pytest.approx(predicted.short_period_zeta, abs=0.01)
    # the module's own mode extraction agrees with the numpy one
    own = linear.modes(linear.read_npz(export), canards="scheduled")
    assert own.short_period_wn_radps == pytest.approx(scheduled["sp_wn"], rel=1e-9)


def test_plant_file_loads_with_named_signals_and_units(export) -> None:
    rigid = linear.load_plant(export)
    assert list(rigid.input_labels) == [f"{s}_pos_rad" for s in SURFACES]
    assert list(rigid.state_labels) == list(linear.STATES)
    units = ("_fps", "_rad", "_radps", "_ft", "_psf")
    assert all(name.endswith(units) or name == "mach" for name in rigid.output_labels)
    actuated = linear.load_plant(export, actuators=True)
    assert list(actuated.input_labels) == [f"{s}_cmd_rad" for s in CONTROLLED_SURFACES]
    assert {f"{s}_pos_rad" for s in SURFACES} <= set(actuated.output_labels)
    lags = load_table().actuators
    poles = actuated.poles()
    for s in ("aileron_left", "rudder_left"):
        assert np.min(np.abs(poles + lags[s].lag_radps)) < 1e-6


def test_surface_columns_agree_with_jsbsim_measurements(export) -> None:
    lin = linear.read_npz(export)
    # roll and yaw acceleration per aileron: FGLinearization's own aileron input with every
    # other surface held (the model feeds it to each aileron with the trim gain)
    sim, _ = trimmed()
    for s in SURFACES:
        sim.set(P.surface[s].fault_stuck, 0.0 if s == "aileron_left" else 1.0)
    fg = jsbsim.FGLinearization(sim.fdm)
    names = list(fg.x_names)
    column = np.asarray(fg.input_matrix)[:, list(fg.u_names).index("DaCmd")]
    column = column / TRIM_GAIN_RAD["aileron_left"][1]
    ours = lin.b[:, SURFACES.index("aileron_left")]
    for state, fg_name in (("p_radps", "P"), ("r_radps", "R")):
        assert ours[linear.STATES.index(state)] == pytest.approx(
            column[names.index(fg_name)], rel=1e-3)
    # alpha-dot per stabilator: Z-force derivative / (m V), from harness model's measurement
    sim, trim = trimmed()
    dz = modelcheck.measure_derivatives(sim)[("Z", "stab_left")]
    mass_slug = load_table().weight_lbs / modelcheck.G_FPS2
    expected = dz / (mass_slug * trim.vtrue_fps) * math.cos(trim.alpha_rad)
    measured = lin.b[linear.STATES.index("alpha_rad"), SURFACES.index("stab_left")]
    assert measured == pytest.approx(expected, rel=0.02)


def test_sampled_plant_reproduces_jsbsim_pulse_response() -> None:
    lin = linear.linearize_at(25000.0, 0.9)
    eps, frames = 0.002, 40
    sim, trim = trimmed()
    cmd = P.surface["aileron_left"].cmd_rad
    measured = []
    for k in range(frames):
        sim.set(cmd, trim.surface_pos_rad["aileron_left"] + (eps if k == 0 else 0.0))
        sim.step(2)
        measured.append(sim.get(P.sensor["p"]))
    measured = np.array(measured)
    u = np.zeros((len(CONTROLLED_SURFACES), frames))
    u[0, 0] = eps
    errors = {}
    for delay in (1, 0):
        plant = linear.sampled(linear.actuated(lin), sim_dt_s=0.005, steps_per_frame=2,
                               input_delay_steps=delay)
        response = ct.forced_response(plant, U=u)
        p = response.outputs[list(plant.output_labels).index("p_radps")]
        # outputs are sampled at the start of a frame, JSBSim's after it: one frame apart
        errors[delay] = np.max(np.abs(p[1:] - measured[:-1])) / np.max(np.abs(measured))
    assert errors[1] < 0.02
    assert errors[0] > 5.0 * errors[1]  # JSBSim's step order is a real delay


def test_bad_plant_files_and_arguments_are_one_line_errors(tmp_path, capsys) -> None:
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a plant")
    with pytest.raises(linear.PlantFileError, match="junk.npz"):
        linear.read_npz(junk)
    other = tmp_path / "other.npz"
    np.savez(other, A=np.eye(2))
    with pytest.raises(linear.PlantFileError, match="not a nf15b-harness-plant"):
        linear.read_npz(other)
    assert main(["linearize", "--out", str(tmp_path)]) == 2
    assert "give either a CARD or --at" in capsys.readouterr().err
    assert main(["linearize", "--at", "25000", "--out", str(tmp_path)]) == 2
    assert "give ALT_FT,MACH" in capsys.readouterr().err
    assert main(["linearize", "no_such_card", "--out", str(tmp_path)]) == 2


def test_linearize_from_a_card_uses_its_condition(tmp_path, export) -> None:
    assert main(["linearize", "nominal", "--out", str(tmp_path)]) == 0
    from_card = linear.read_npz(tmp_path / linear.NPZ_FILE)
    at = linear.read_npz(export)
    assert from_card.mach == pytest.approx(at.mach, abs=1e-6)
    np.testing.assert_allclose(from_card.a, at.a, rtol=1e-6, atol=1e-9)


def test_optional_actuator_and_gyro_dynamics_reproduce_jsbsim() -> None:
    from harness.core.cards import parse_card
    from harness.core.faults import apply_writes

    card = parse_card({
        "name": "dynamics", "duration_s": 1.0,
        "plant": {"actuators": {"order": 2, "damping": 0.7}},
        "sensors": {"gyro_dynamics": {"natural_frequency_hz": 20.0, "damping": 0.7},
                    "gyro_delay_s": 0.01},
    })
    before, after = linear.card_writes(card)
    lin = linear.linearize_at(25000.0, 0.9, writes=before, post_writes=after)
    assert lin.second_order_actuators and lin.gyro_delay_steps == 2
    assert lin.gyro_wn_radps["p"] == pytest.approx(2 * math.pi * 20.0)
    eps, frames = 0.002, 40
    sim = linear.Simulation()  # built as linearize_at builds it: writes, trim, post-trim writes
    sim.initialize(alt_ft=25000.0, mach=0.9)
    apply_writes([w for w in _writes(before)], sim.set)
    trim = sim.trim()
    apply_writes([w for w in _writes(after)], sim.set)
    # JSBSim's second-order filters start from their first input: fly a little at trim first
    sim.step(20)
    start = sim.get(P.sensor["p"])
    cmd = P.surface["aileron_left"].cmd_rad
    measured = []
    for k in range(frames):
        sim.set(cmd, trim.surface_pos_rad["aileron_left"] + (eps if k == 0 else 0.0))
        sim.step(2)
        measured.append(sim.get(P.sensor["p"]) - start)
    measured = np.array(measured)
    u = np.zeros((len(CONTROLLED_SURFACES), frames))
    u[0, 0] = eps
    plant = linear.sampled(linear.actuated(lin), sim_dt_s=0.005, steps_per_frame=2,
                           output_delay_steps={"p_radps": lin.gyro_delay_steps})
    p = ct.forced_response(plant, U=u).outputs[list(plant.output_labels).index("p_radps")]
    error = np.max(np.abs(p[1:] - measured[:-1])) / np.max(np.abs(measured))
    assert error < 0.02, error


def _writes(pairs):
    from harness.core.faults import PropertyWrite

    return [PropertyWrite(prop, value) for prop, value in pairs]
