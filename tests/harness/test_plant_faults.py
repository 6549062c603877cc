"""Plant faults (mass, CG and inertia; derivative scales) at their onset: real JSBSim."""

from __future__ import annotations

import pytest

from aircraft.table import load_table
from harness import properties as props
from harness.analysis import operating_point
from harness.batch.benchmark.caseset import compose_card, load_case_set
from harness.cards import CardError
from harness.core.cards import parse_card
from harness.core.loop import ClosedLoop
from harness.errors import UserError
from harness.mavlink.fly import check_flyable
from harness.mavlink.vehicle import strip_timeline

#: JSBSim's pound-mass to slug (FGJSBBase::lbtoslug = 1 / 32.174049).
LB_TO_SLUG = 1.0 / 32.174049
ONSET_S = 1.0
END_S = 2.0
#: Two point masses lost from the left wing (a D5-like damage), lbf and structural inches.
MASSES = [{"weight_lbs": -300.0, "x_in": 10.0, "y_in": -220.0, "z_in": 5.0},
          {"weight_lbs": -225.0, "x_in": -20.0, "y_in": -150.0, "z_in": 0.0}]


def _card(**fields):
    data = {"name": "plant_faults", "duration_s": 3.0,
            "rate_commands": {"p_dps": [{"kind": "step", "start_s": 0.0, "amplitude": 0.0}]}}
    data.update(fields)
    return parse_card(data)


def _mass_state(loop: ClosedLoop) -> dict[str, float]:
    paths = (props.weight_lbs, props.cg_x_in, props.cg_y_in, props.cg_z_in,
             props.ixx_slugft2, props.iyy_slugft2, props.izz_slugft2)
    return {p.path: loop.read(p) for p in paths}


def _expected(base: dict[str, float]) -> dict[str, float]:
    """Weight, CG (weighted mean of the masses) and inertia about the new CG (parallel axes),
    from the table's mass at its CG and the card's point masses."""
    table = load_table()
    items = [(table.weight_lbs, (table.cg_x_in, 0.0, 0.0))]
    items += [(m["weight_lbs"], (m["x_in"], m["y_in"], m["z_in"])) for m in MASSES]
    weight = sum(w for w, _ in items)
    cg = [sum(w * r[i] for w, r in items) / weight for i in range(3)]

    def arm_ft2(r: tuple[float, ...], i: int, j: int) -> float:
        return ((r[i] - cg[i]) ** 2 + (r[j] - cg[j]) ** 2) / 144.0

    def inertia(i: int, j: int) -> float:
        return sum(LB_TO_SLUG * w * arm_ft2(r, i, j) for w, r in items)

    return {props.weight_lbs.path: weight, props.cg_x_in.path: cg[0],
            props.cg_y_in.path: cg[1], props.cg_z_in.path: cg[2],
            props.ixx_slugft2.path: base[props.ixx_slugft2.path] + inertia(1, 2),
            props.iyy_slugft2.path: base[props.iyy_slugft2.path] + inertia(0, 2),
            props.izz_slugft2.path: base[props.izz_slugft2.path] + inertia(0, 1)}


def _fly_to(loop: ClosedLoop, t_s: float) -> None:
    while loop.time_s < t_s - 1e-9:
        loop.step_frame()


def test_mass_fault_moves_cg_and_inertia_at_its_onset_as_the_masses_imply() -> None:
    fault = {"id": "wing_off", "kind": "mass", "point_masses": MASSES, "start_s": ONSET_S,
             "end_s": END_S}
    loop = ClosedLoop.from_card(_card(plant_faults=[fault]))
    table = load_table()
    baseline = {props.weight_lbs.path: table.weight_lbs, props.cg_x_in.path: table.cg_x_in,
                props.cg_y_in.path: 0.0, props.cg_z_in.path: 0.0,
                props.ixx_slugft2.path: table.ixx_slugft2,
                props.iyy_slugft2.path: table.iyy_slugft2,
                props.izz_slugft2.path: table.izz_slugft2}
    # the trim and every frame before the onset fly the table's mass
    assert _mass_state(loop) == pytest.approx(baseline, rel=1e-12, abs=1e-9)
    _fly_to(loop, ONSET_S)
    assert _mass_state(loop) == pytest.approx(baseline, rel=1e-12, abs=1e-9)
    _fly_to(loop, ONSET_S + 0.05)
    moved = _mass_state(loop)
    expected = _expected(baseline)
    assert moved == pytest.approx(expected, rel=1e-6)
    assert moved[props.cg_y_in.path] > 1.0  # the left wing's mass lost: CG to the right
    assert moved[props.ixx_slugft2.path] < 0.9 * table.ixx_slugft2  # 525 lb 12 to 18 ft out
    assert any("fault wing_off on: mass -525 lbf" in text for _, text in loop.events)
    _fly_to(loop, END_S + 0.05)
    assert _mass_state(loop) == pytest.approx(baseline, rel=1e-9, abs=1e-6)


def test_plant_faults_leave_the_trim_as_it_is() -> None:
    plain = ClosedLoop.from_card(_card())
    faults = [{"id": "mass", "kind": "mass", "point_masses": MASSES, "start_s": ONSET_S},
              {"id": "aero", "kind": "aero", "derivative_scales": {"Cma": 0.3, "Clp": 0.5},
               "start_s": ONSET_S}]
    damaged = ClosedLoop.from_card(_card(plant_faults=faults))
    assert damaged.trim == plain.trim


def test_aero_fault_scales_derivatives_from_its_onset_to_its_end() -> None:
    fault = {"id": "clp", "kind": "aero", "derivative_scales": {"Clp": 0.5, "Cnb": 0.3},
             "start_s": ONSET_S, "end_s": END_S}
    loop = ClosedLoop.from_card(_card(plant={"derivative_scales": {"Clp": 0.8}},
                                      plant_faults=[fault]))
    clp, cnb = props.derivative_scale("Clp"), props.derivative_scale("Cnb")
    _fly_to(loop, ONSET_S - 0.01)
    assert (loop.read(clp), loop.read(cnb)) == (0.8, 1.0)
    _fly_to(loop, ONSET_S + 0.01)
    assert (loop.read(clp), loop.read(cnb)) == pytest.approx((0.4, 0.3))
    _fly_to(loop, END_S + 0.01)
    assert (loop.read(clp), loop.read(cnb)) == (0.8, 1.0)


@pytest.mark.parametrize(("faults", "where"), [
    ([{"id": "m", "kind": "mass", "start_s": 1,
       "point_masses": [{"weight_lbs": -1, "x_in": 0}] * (props.MASS_SLOTS + 1)}],
     "plant_faults.0.point_masses"),
    ([{"id": "m", "kind": "mass", "start_s": 1,
       "point_masses": [{"weight_lbs": -1, "x_in": 0}] * 3},
      {"id": "n", "kind": "mass", "start_s": 1,
       "point_masses": [{"weight_lbs": -1, "x_in": 0}] * 2}], "plant_faults"),
    ([{"id": "m", "kind": "mass", "start_s": 1,
       "point_masses": [{"weight_lbs": -6000, "x_in": 0}]}], "weight_lbs"),
    ([{"id": "a", "kind": "aero", "start_s": 1, "derivative_scales": {"Clp": 0.5}},
      {"id": "b", "kind": "aero", "start_s": 2, "derivative_scales": {"Clp": 0.4}}],
     "plant_faults.1.derivative_scales.Clp"),
    ([{"id": "a", "kind": "aero", "start_s": 1, "derivative_scales": {"Clx": 0.5}}],
     "Clx"),
])
def test_bad_plant_faults_are_refused_with_their_field(faults, where) -> None:
    with pytest.raises(CardError, match=where.replace(".", r"\.")):
        _card(plant_faults=faults)


def test_benchmark_d5_moves_cg_and_roll_inertia_from_its_onset_on_real_jsbsim() -> None:
    cases = load_case_set()
    plan = compose_card(cases, cases.case("D5"), "FC1", "T1", 0)
    card = parse_card(plan.card)
    masses = next(f for f in card.plant_faults if f.kind == "mass").point_masses
    onset_s = plan.draw.onset_s
    loop = ClosedLoop.from_card(card)
    table = load_table()
    _fly_to(loop, onset_s)
    assert loop.read(props.cg_y_in) == 0.0
    assert loop.read(props.ixx_slugft2) == pytest.approx(table.ixx_slugft2, rel=1e-12)
    _fly_to(loop, onset_s + 0.05)
    lost_lbs = sum(pm.weight_lbs for pm in masses)
    cg_y_in = sum(pm.weight_lbs * pm.y_in for pm in masses) / (table.weight_lbs + lost_lbs)
    assert loop.read(props.weight_lbs) == pytest.approx(table.weight_lbs + lost_lbs)
    assert loop.read(props.cg_y_in) == pytest.approx(cg_y_in, rel=1e-9)
    ixx = table.ixx_slugft2 + LB_TO_SLUG * (
        table.weight_lbs * cg_y_in**2 + sum(pm.weight_lbs * (pm.y_in - cg_y_in) ** 2
                                            for pm in masses)) / 144.0
    assert loop.read(props.ixx_slugft2) == pytest.approx(ixx, rel=1e-9)
    # the case card's claim: about a quarter of the roll inertia goes with the panel
    assert loop.read(props.ixx_slugft2) / table.ixx_slugft2 == pytest.approx(0.77, abs=0.01)


def test_the_margins_operating_point_is_the_damaged_aircraft_after_the_onset() -> None:
    # K8 freezes the law at instants of W_ss, after a damage's onset: the operating point it
    # trims and settles at is the aircraft as it is then (the full benchmark's first seeds of
    # C2 and D1-D5 were once refused there: a damage starting after the settling's end)
    cases = load_case_set()
    plan = compose_card(cases, cases.case("D5"), "FC1", "T1", 0)
    card = parse_card(plan.card)
    onset_s = plan.draw.onset_s
    table = load_table()
    masses = next(f for f in card.plant_faults if f.kind == "mass").point_masses
    lost_lbs = sum(pm.weight_lbs for pm in masses)
    cg_y_in = sum(pm.weight_lbs * pm.y_in for pm in masses) / (table.weight_lbs + lost_lbs)
    assert lost_lbs < 0 and cg_y_in > 0  # left-wing masses lost: the CG moves right
    damaged = operating_point.trim_card(card, onset_s + 20.0)
    assert [f.kind for f in damaged.plant_faults] == [f.kind for f in card.plant_faults]
    assert all(f.start_s == 0.0 and f.end_s is None for f in damaged.plant_faults)
    assert damaged.criteria == [] and damaged.duration_s == operating_point.SETTLE_S
    assert operating_point.trim_card(card, onset_s - 1.0).plant_faults == []
    point = operating_point.operating_point(card, at_s=onset_s + 20.0)
    assert point.loop.read(props.weight_lbs) == pytest.approx(table.weight_lbs + lost_lbs)
    assert point.loop.read(props.cg_y_in) == pytest.approx(cg_y_in, rel=1e-9)
    intact = operating_point.operating_point(card, at_s=onset_s - 1.0)
    assert intact.loop.read(props.weight_lbs) == pytest.approx(table.weight_lbs)
    assert intact.loop.read(props.cg_y_in) == 0.0


def test_mavlink_refuses_plant_faults_and_its_serve_strips_them() -> None:
    card = _card(plant_faults=[{"id": "aero", "kind": "aero", "start_s": ONSET_S,
                                "derivative_scales": {"Clp": 0.5}}])
    with pytest.raises(UserError, match="plant faults"):
        check_flyable(card)
    assert strip_timeline(card).plant_faults == []
    check_flyable(strip_timeline(card))
