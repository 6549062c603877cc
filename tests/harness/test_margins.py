"""Broken-loop margins (harness.analysis.margins): the method checked on an ideal DI + PI, the law's
realization, and the whole chain against the JSBSim closed loop."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from adaptive.controller import ControllerConfig
from adaptive.inversion import Inversion
from adaptive.law import LawOutput
from adaptive.paper_law import PaperLaw
from adaptive.types import (
    BASE_DERIVATIVES,
    CONTROLLED_SURFACES,
    OnboardModel,
    SurfaceLimits,
)
from harness.analysis import law_linear, loops, margins, margins_time, operating_point
from harness.analysis.linear import sampled
from harness.cards import find_card
from harness.core.cards import apply_overrides, load_card, parse_card
from harness.core.loop import ClosedLoop
from harness.core.onboard import onboard_model

# pytest-xdist's --dist loadgroup: this module's tests on one worker, its module fixture made once
pytestmark = pytest.mark.xdist_group("test_margins")

QBAR_PSF = 445.0
FAST_LAG_RADPS = 1e4


def _ideal_model() -> OnboardModel:
    """The onboard model without aerodynamic damping, actuators far faster than the frame."""
    real = onboard_model()
    limits = {s: SurfaceLimits(-0.5, 0.5, 100.0, FAST_LAG_RADPS) for s in CONTROLLED_SURFACES}
    return OnboardModel(real.ixx_slugft2, real.iyy_slugft2, real.izz_slugft2,
                        real.ixz_slugft2, real.wing_area_ft2, real.span_ft, real.chord_ft,
                        {k: 0.0 for k in BASE_DERIVATIVES}, real.effectiveness, limits)


def _ideal_plant() -> ct.StateSpace:
    """The continuous plant the ideal DI + PI's inversion cancels: w' = I^-1 G(qbar) delta."""
    b = Inversion(_ideal_model(), CONTROLLED_SURFACES).effectiveness_radps2(QBAR_PSF)
    n, m = 3, len(CONTROLLED_SURFACES)
    a = np.zeros((n + m, n + m))
    a[:n, n:] = b
    a[n:, n:] = -FAST_LAG_RADPS * np.eye(m)
    bb = np.vstack([np.zeros((n, m)), FAST_LAG_RADPS * np.eye(m)])
    outputs = list(law_linear.MEASUREMENTS)
    c = np.zeros((len(outputs), n + m))
    for i, name in enumerate(("p_radps", "q_radps", "r_radps")):
        c[outputs.index(name), i] = 1.0
    for j, s in enumerate(CONTROLLED_SURFACES):
        c[outputs.index(f"{s}_pos_rad"), n + j] = 1.0
    return ct.ss(a, bb, c, 0, inputs=list(law_linear.LAW_OUTPUTS), outputs=outputs)


def _ideal() -> tuple[ControllerConfig, ct.StateSpace, law_linear.LawLinearization]:
    """DI + PI on a plant its inversion cancels exactly (:func:`_ideal_plant`), sampled at
    5 ms JSBSim steps, two per frame."""
    config = ControllerConfig(mode="di", kp_1ps=(6.0, 4.0, 3.0), ki_1ps2=(9.0, 4.0, 2.0))
    u0 = np.zeros(len(law_linear.LAW_INPUTS))
    u0[law_linear.LAW_INPUTS.index("vtrue_fps")] = 914.0
    u0[law_linear.LAW_INPUTS.index("qbar_psf")] = QBAR_PSF
    u0[law_linear.LAW_INPUTS.index("mach")] = 0.9
    law = law_linear.linearize_law(PaperLaw(_ideal_model(), config), u0, config.dt_s, frames=200)
    return config, sampled(_ideal_plant(), sim_dt_s=0.005, steps_per_frame=2), law


@pytest.fixture(scope="module")
def ideal():
    return _ideal()


def test_ideal_di_pi_broken_at_an_axis_is_pi_over_s_squared(ideal) -> None:
    config, plant, law = ideal
    # delay: half a frame of sample and hold plus the JSBSim step of input delay
    delay_s = 0.5 * config.dt_s + 0.005
    w = np.array([0.3, 1.0, 3.0, 6.0, 10.0, 20.0])
    for i, axis in enumerate(("roll", "pitch", "yaw")):
        kp, ki = config.kp_1ps[i], config.ki_1ps2[i]
        loop = loops.broken_loop(law.sys, plant, axis)
        measured = ct.frequency_response(loop, w).complex
        s = 1j * w
        expected = (kp * s + ki) / s**2 * np.exp(-s * delay_s)
        ratio = measured / expected
        # the hedge of the law's actuator model (the mean position over a frame) takes a few
        # per cent of gain; nothing else differs
        assert np.all(np.abs(np.abs(ratio) - 1.0) < 0.04), (axis, np.abs(ratio))
        assert np.all(np.abs(np.angle(ratio, deg=True)) < 1.0), (axis, np.angle(ratio, deg=True))
        m = margins.loop_margins(loop, axis)
        wc = math.sqrt((kp**2 + math.sqrt(kp**4 + 4.0 * ki**2)) / 2.0)
        pm = math.degrees(math.atan(kp * wc / ki)) - math.degrees(wc * delay_s)
        assert m.crossover_radps == pytest.approx(wc, rel=0.04)
        assert m.phase_margin_deg == pytest.approx(pm, abs=1.5)
        assert m.delay_margin_s == pytest.approx(math.radians(m.phase_margin_deg)
                                                 / m.crossover_radps, rel=1e-9)
        assert m.gain_reduction_db == math.inf  # no low-frequency phase crossover


def test_law_realization_reproduces_its_measured_response(ideal) -> None:
    _, _, law = ideal
    assert law.fit_error < 1e-8
    assert law.sys.nstates <= 20
    assert list(law.sys.input_labels) == list(law_linear.LAW_INPUTS)


class _Rectifier:
    """A 'law' whose aileron command is |p|: not linear about p = 0."""

    def step(self, meas, cmd):  # noqa: ARG002 - the law's signature
        value = abs(meas.p_radps)
        return LawOutput((value,) + (0.0,) * 5, ())


def test_a_law_that_is_not_linear_is_refused() -> None:
    with pytest.raises(law_linear.MarginsError, match="not linear"):
        law_linear.linearize_law(_Rectifier(), np.zeros(len(law_linear.LAW_INPUTS)), 0.01,
                              frames=50, warmup_frames=0)


def test_margin_criteria_are_checked_by_the_card_schema() -> None:
    data = {"name": "m", "duration_s": 5.0,
            "criteria": [{"name": "gm", "kind": "min_gain_margin_db", "loops": ["wing"]}]}
    with pytest.raises(Exception, match="criteria.0"):
        parse_card(data)
    data["criteria"][0]["loops"] = "axes"
    assert parse_card(data).criteria[0].limit_db == margins.GUIDELINE_GAIN_MARGIN_DB


@pytest.mark.slow
def test_margins_at_trim_and_networks_at_zero_are_the_same_for_every_mode() -> None:
    card = load_card(find_card("hq_margins"))
    results = {mode: margins.analyze(apply_overrides(card, {"controller.mode": mode}),
                                     networks="zero")
               for mode in ("di", "di+sorbfn")}
    for result in results.values():
        assert result.stable and result.locked == ()
        for axis in ("roll", "pitch", "yaw"):
            m = result.loop(axis)
            assert m.gain_margin_db > margins.GUIDELINE_GAIN_MARGIN_DB
            assert m.phase_margin_deg > margins.GUIDELINE_PHASE_MARGIN_DEG
            assert 0.5 < m.crossover_radps < 20.0
    for a, b in zip(results["di"].loops, results["di+sorbfn"].loops, strict=True):
        assert a.gain_margin_db == pytest.approx(b.gain_margin_db, rel=1e-6)
        assert a.phase_margin_deg == pytest.approx(b.phase_margin_deg, abs=1e-4)


@pytest.mark.slow
def test_linear_closed_loop_predicts_the_jsbsim_closed_loop() -> None:
    settle_s, step_dps = 8.0, 1.0
    card = parse_card({
        "name": "small_step", "duration_s": settle_s + 4.0, "controller": {"mode": "di"},
        "rate_commands": {"p_dps": [{"kind": "step", "start_s": settle_s,
                                     "amplitude": step_dps, "rise_s": 0.2}]},
    })
    loop = ClosedLoop.from_card(card)
    loop.run()
    tel = loop.recorder.arrays()
    point = operating_point.operating_point(card, settle_s=settle_s)
    law = law_linear.linearize_law(point.law, point.u0, 0.01)
    plant = loops.loop_plant(loops.trim_linearization(card), sim_rate_hz=200,
                               controller_rate_hz=100)
    closed = loops.closed_loop(law.sys, plant)
    after = tel["time_s"] >= settle_s - 1e-9
    command = np.vstack([tel["p_cmd_radps"][after], np.zeros((2, np.count_nonzero(after)))])
    predicted = ct.forced_response(closed, U=command).outputs
    p_linear = predicted[list(closed.output_labels).index("p_radps")]
    p_jsbsim = tel["p_radps"][after] - tel["p_radps"][after][0]
    error = np.max(np.abs(p_linear - p_jsbsim)) / math.radians(step_dps)
    assert error < 0.05, error
    assert np.max(p_jsbsim) > 0.8 * math.radians(step_dps)  # the step was flown


@pytest.mark.slow
def test_no_trim_gives_no_margin_and_a_failed_criterion() -> None:
    card = apply_overrides(load_card(find_card("hq_margins_stab_lock")),
                           {"controller.mode": "di"})
    # DI alone either departs before 45 s or keeps rolling at trim: no trim either way
    with pytest.raises(law_linear.MarginsError, match="does not settle|aborted before"):
        margins.analyze(card, at_s=45.0)
    crit = card.criteria[0]
    value, limit, unit, at_s = margins_time.evaluate_criterion(crit, card, (45.0,))
    assert math.isnan(value) and unit == "dB" and limit == 6.0 and math.isnan(at_s)
