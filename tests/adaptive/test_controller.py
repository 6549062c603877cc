"""The composed controller on a linear rigid-body F-15-like plant written in the tests."""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import adaptive
from adaptive.controller import Controller, ControllerConfig
from adaptive.types import CONTROLLED_SURFACES, SURFACES, RateCommand

DEG = math.pi / 180.0


def first_order_response(cmd: np.ndarray, tau_s: float, dt_s: float) -> np.ndarray:
    out = np.zeros_like(cmd)
    for i in range(1, len(cmd)):
        out[i] = out[i - 1] + dt_s * (cmd[i - 1] - out[i - 1]) / tau_s
    return out


def test_exact_model_rates_follow_the_reference_models(model, plant_factory, flight) -> None:
    config = ControllerConfig(mode="di")
    data = flight.fly(Controller(model, config), plant_factory(), flight.roll_doublets, 10.0)
    for axis in "pqr":
        assert np.abs(data[f"{axis}_err"]).max() < 0.5 * DEG, axis
    # the roll rate follows the unhedged first-order model of the command, delayed by
    # the actuator lag the hedge accounts for (1 / 26.7 rad/s, about 4 frames)
    model_p = first_order_response(data["p_cmd"], config.roll_tau_s, config.dt_s)
    shift = 4
    deviation = data["p"][shift:] - model_p[:-shift]
    assert np.abs(deviation).max() < 3.0 * DEG  # 5 % of the 60 deg/s command
    assert np.sqrt(np.mean(deviation**2)) < 1.2 * DEG
    assert np.abs(data["p"]).max() > 55 * DEG  # it really rolled
    assert data["saturated"].max() == 0.0


def test_wrong_clp_di_leaves_error_that_sorbfn_removes(model, plant_factory, flight) -> None:
    def repeated(t: float) -> RateCommand:
        return flight.roll_doublets(t % 10.0)

    results = {}
    for mode in ("di", "di+sorbfn"):
        config = ControllerConfig(mode=mode, onboard_scales={"Clp": 0.5})
        data = flight.fly(Controller(model, config), plant_factory(), repeated, 30.0)
        last = data["time_s"] >= 20.0
        results[mode] = np.abs(data["p_err"][last]).max()
        if mode == "di+sorbfn":
            assert 0 < data["nodes_p"].max() <= config.max_nodes
    assert results["di"] > 5.0 * DEG
    assert results["di+sorbfn"] < 1.0 * DEG
    assert results["di+sorbfn"] < results["di"] / 10.0


def test_fixed_rbf_mode_runs_36_nodes(model, plant_factory, flight) -> None:
    config = ControllerConfig(mode="di+rbf", onboard_scales={"Clp": 0.5})
    data = flight.fly(Controller(model, config), plant_factory(), flight.roll_doublets, 10.0)
    assert set(data["nodes_p"]) == {36.0}
    assert np.abs(data["net_p"]).max() > 0.1


def test_saturation_is_hedged_not_seen_as_error(model, plant_factory, flight) -> None:
    def huge(t: float) -> RateCommand:
        return RateCommand(400 * DEG * flight.smooth_step(t, 0.5, 0.2), 0.0, 0.0)

    controller = Controller(model, ControllerConfig(mode="di+sorbfn"))
    data = flight.fly(controller, plant_factory(), huge, 4.0)
    assert data["saturated"].mean() > 0.2
    assert np.abs(data["hedge_p"]).max() > 1.0
    # the reference is held back to what the aircraft can do: small error, no growth
    assert np.abs(data["p_err"]).max() < 2.0 * DEG
    assert data["p_ref"].max() < 0.8 * 400 * DEG
    # neither the integrator nor the network winds up on 3 s of saturation
    assert abs(controller._pi.integral_rad[0]) < 0.01
    assert data["nodes_p"].max() <= 3


def test_same_inputs_same_outputs(model, plant_factory, flight) -> None:
    runs = []
    for _ in range(2):
        config = ControllerConfig(mode="di+sorbfn", onboard_scales={"Clp": 0.5})
        data = flight.fly(Controller(model, config), plant_factory(), flight.roll_doublets, 5.0)
        runs.append(np.column_stack(list(data.values())))
    np.testing.assert_array_equal(runs[0], runs[1])
    # reset gives the same answers again
    controller = Controller(model, ControllerConfig())
    plant = plant_factory()
    meas, cmd = plant.measurements(), RateCommand(0.3, 0.0, 0.0)
    first = [controller.step(meas, cmd) for _ in range(20)]
    controller.reset()
    again = [controller.step(meas, cmd) for _ in range(20)]
    assert first == again


def test_the_frame_is_called_without_the_dispatcher_after_the_first_one(
        model, plant_factory, flight) -> None:
    """After its first frame a controller calls the compiled frame's machine code straight
    (kernels.undispatched), and flies exactly as through numba's dispatcher."""
    from numba import config as numba_config

    from adaptive import kernels

    config = ControllerConfig(mode="di+sorbfn", onboard_scales={"Clp": 0.5})
    straight, dispatched = Controller(model, config), Controller(model, config)
    runs = []
    for controller in (straight, dispatched):
        controller.step(plant_factory().measurements(), RateCommand(0.0, 0.0, 0.0))
        if controller is dispatched:
            controller._frame_call = kernels.paper_frame_packed
        data = flight.fly(controller, plant_factory(), flight.roll_doublets, 5.0)
        runs.append(np.column_stack(list(data.values())))
    np.testing.assert_array_equal(runs[0], runs[1])
    if not numba_config.DISABLE_JIT:
        assert straight._frame_call is not kernels.paper_frame_packed
        assert type(straight._frame_call).__name__ == "builtin_function_or_method"
    # arguments of types it compiled nothing for: the dispatcher itself
    frame = straight._frame_arguments[0]
    other = (straight._inputs.astype(np.float32), *frame)
    assert kernels.undispatched(kernels.paper_frame_packed, other) is kernels.paper_frame_packed


def test_a_surface_the_model_does_not_allocate_is_held_at_its_measured_position(
        model, plant_factory) -> None:
    import dataclasses

    without = dataclasses.replace(model, surfaces=tuple(s for s in CONTROLLED_SURFACES
                                                        if s != "stab_right"))
    controller = Controller(without, ControllerConfig(mode="di"))
    plant = plant_factory(locked={"stab_right": -0.1}, lock_time_s=0.0)
    index = CONTROLLED_SURFACES.index("stab_right")
    for _ in range(300):
        meas = plant.measurements()
        out = controller.step(meas, RateCommand(0.5, 0.0, 0.0))
        assert out.surface_cmd_rad[index] == meas.surface_pos_rad[index]
        plant.command(out.surface_cmd_rad)
        plant.advance(0.01)
    assert abs(out.error_radps[0]) < 0.5 * DEG
    assert abs(plant.omega[0] - 0.5) < 0.02


def test_non_finite_measurements_hold_commands(model, plant_factory) -> None:
    controller = Controller(model, ControllerConfig())
    plant = plant_factory()
    good = controller.step(plant.measurements(), RateCommand(0.1, 0.0, 0.0))
    meas = plant.measurements()
    positions = list(meas.surface_pos_rad)
    positions[7] = float("nan")  # a canard: it enters the base moments
    for bad_meas in (
        dataclasses.replace(meas, p_radps=float("nan")),
        dataclasses.replace(meas, qbar_psf=float("nan")),
        dataclasses.replace(meas, vtrue_fps=float("inf")),
        dataclasses.replace(meas, surface_pos_rad=tuple(positions)),
    ):
        bad = controller.step(bad_meas, RateCommand(0.1, 0.0, 0.0))
        assert bad.alloc_fallback
        assert bad.surface_cmd_rad == good.surface_cmd_rad
    # the control law does not use Mach: a bad Mach is no reason to hold
    assert not controller.step(dataclasses.replace(meas, mach=float("nan")),
                               RateCommand(0.1, 0.0, 0.0)).alloc_fallback  # fmt: skip
    bad = controller.step(plant.measurements(), RateCommand(float("inf"), 0.0, 0.0))
    assert bad.alloc_fallback and all(math.isfinite(x) for x in bad.surface_cmd_rad)


def test_reconfigure_takes_effect_next_step(model, plant_factory) -> None:
    controller = Controller(model, ControllerConfig(mode="di+sorbfn"))
    plant = plant_factory()
    for _ in range(5):
        controller.step(plant.measurements(), RateCommand(0.5, 0.0, 0.0))
    controller.reconfigure(ControllerConfig(mode="di"))
    assert controller.config.mode == "di+sorbfn"
    out = controller.step(plant.measurements(), RateCommand(0.5, 0.0, 0.0))
    assert controller.config.mode == "di"
    assert controller.networks is None and out.node_count == (0, 0, 0)
    assert out.ref_radps[0] > 0.0  # the reference carried over


def test_config_validation() -> None:
    with pytest.raises(ValueError, match="mode"):
        ControllerConfig(mode="pid")
    with pytest.raises(ValueError, match="Na"):
        ControllerConfig(add_time_s=5.0, prune_time_s=1.0)
    with pytest.raises(ValueError, match="same number of frames"):
        ControllerConfig(add_time_s=0.011, prune_time_s=0.012)
    with pytest.raises(ValueError, match="unknown derivative keys"):
        Controller(_model_for_validation(), ControllerConfig(onboard_scales={"Clpp": 0.5}))


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"max_nodes": 40.5}, "max_nodes"),
        ({"max_nodes": 40.0}, "max_nodes"),
        ({"max_nodes": 0}, "max_nodes"),
        ({"add_time_s": True}, "add_time_s"),
        ({"decision_filter_s": -1e-4}, "decision_filter_s"),
        ({"kp_1ps": (6.0, 6.0)}, "kp_1ps"),
        ({"kp_1ps": [6.0, 6.0, 6.0]}, "kp_1ps"),
        ({"ki_1ps2": (9.0, -9.0, 9.0)}, "ki_1ps2"),
        ({"effort_weights": (1.0,) * 5}, "effort_weights"),
        ({"fixed_grid_shape": (4, 3.5, 3)}, "fixed_grid_shape"),
        ({"fixed_grid_shape": (4, 0, 3)}, "fixed_grid_shape"),
        ({"sigma_radps": 0.0}, "sigma_radps"),
        ({"gamma": "fast"}, "gamma"),
        ({"roll_tau_s": float("nan")}, "roll_tau_s"),
        ({"dt_s": -0.01}, "dt_s"),
        ({"error_bound_radps": -1.0}, "error_bound_radps"),
        ({"prune_floor": 1.0}, "prune_floor"),
        ({"qp_via_qpsolvers": 1.0}, "qp_via_qpsolvers"),
        ({"onboard_scales": {"Clp": float("inf")}}, "onboard_scales"),
    ],
)
def test_bad_fields_are_rejected_naming_the_field(changes, field: str) -> None:
    with pytest.raises(ValueError, match=rf"ControllerConfig\.{field}\b") as info:
        ControllerConfig(**changes)
    assert "\n" not in str(info.value)


def test_validate_config_rejects_what_the_controller_rejects(model) -> None:
    from adaptive.controller import validate_config

    validate_config(model, ControllerConfig())
    for mode in ("di", "di+rbf"):
        validate_config(model, ControllerConfig(mode=mode))
    bad = {
        "qp_solver": ControllerConfig(qp_solver="nosuch"),
        "onboard_scales": ControllerConfig(onboard_scales={"Clpp": 0.5}),
    }
    for field, config in bad.items():
        with pytest.raises(ValueError, match=field) as checked:
            validate_config(model, config)
        with pytest.raises(ValueError) as built:
            Controller(model, config)
        assert str(checked.value) == str(built.value)
        assert "\n" not in str(checked.value)


def _model_for_validation():
    from adaptive.types import OnboardModel, SurfaceLimits

    lim = SurfaceLimits(-0.3, 0.3, 1.0, 20.0)
    return OnboardModel(
        ixx_slugft2=1.0, iyy_slugft2=1.0, izz_slugft2=1.0, ixz_slugft2=0.0,
        wing_area_ft2=1.0, span_ft=1.0, chord_ft=1.0, base={},
        effectiveness={s: (0.01, 0.01, 0.01) for s in SURFACES},
        limits={s: lim for s in SURFACES},
    )  # fmt: skip


def test_output_shapes(model, plant_factory) -> None:
    out = Controller(model, ControllerConfig()).step(
        plant_factory().measurements(), RateCommand(0.0, 0.0, 0.0)
    )
    assert len(out.surface_cmd_rad) == 6
    assert isinstance(out.node_count[0], int)
    assert isinstance(out.saturated, bool)


def test_adaptive_imports_neither_jsbsim_nor_harness() -> None:
    package = Path(adaptive.__file__).parent
    modules = sorted(package.glob("*.py"))
    assert len(modules) >= 8
    for path in modules:
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            elif isinstance(node, ast.Call) and getattr(node.func, "id", "") == "__import__":
                names = [getattr(node.args[0], "value", "")]
            for name in names:
                root = name.split(".")[0]
                assert root not in {"jsbsim", "harness"}, f"{path.name} imports {name}"




def test_reconfigure_keeps_learnt_nodes_when_only_learning_parameters_change(
    model, plant_factory, flight
) -> None:
    config = ControllerConfig(mode="di+sorbfn", onboard_scales={"Clp": 0.5})
    controller = Controller(model, config)
    flight.fly(controller, plant_factory(), flight.roll_doublets, 3.0)
    counts = controller.networks.node_counts()
    assert counts[0] > 0
    networks = controller.networks
    controller.reconfigure(config.replace(gamma=1e-3, error_bound_radps=0.01, kp_1ps=(5.0,) * 3))
    controller.step(plant_factory().measurements(), RateCommand(0.0, 0.0, 0.0))
    assert controller.networks is networks and networks.gamma == 1e-3
    assert networks.node_counts()[0] >= counts[0] - 1
    controller.reconfigure(config.replace(sigma_radps=0.2))
    controller.step(plant_factory().measurements(), RateCommand(0.0, 0.0, 0.0))
    assert controller.networks is not networks


def test_locked_stabilator_adaptation_recovers_tracking(model, plant_factory, flight) -> None:
    """Paper Sec. VI.A: right stabilator locked 10 deg below trim, unknown to the allocator."""
    trim = plant_factory().trim_stab_rad()

    def repeated(t: float) -> RateCommand:
        return flight.roll_doublets(t % 10.0)

    worst = {}
    for mode in ("di", "di+sorbfn"):
        plant = plant_factory(locked={"stab_right": trim - 10 * DEG}, lock_time_s=2.0)
        data = flight.fly(Controller(model, ControllerConfig(mode=mode)), plant, repeated, 20.0)
        late = data["time_s"] >= 10.0
        worst[mode] = max(np.abs(data[f"{a}_err"][late]).max() for a in "pq")
    assert worst["di"] > 2.0 * DEG
    assert worst["di+sorbfn"] < worst["di"] / 2.0


def test_onboard_model_from_a_flat_derivative_table(model) -> None:
    from adaptive.types import OnboardModel, derivative_keys

    table = {key: 0.0 for key in derivative_keys()}
    table.update(model.base)
    for name, (cl, cm, cn) in model.effectiveness.items():
        table.update({f"Cl_{name}": cl, f"Cm_{name}": cm, f"Cn_{name}": cn})
    geometry = {
        k: getattr(model, k)
        for k in ("ixx_slugft2", "iyy_slugft2", "izz_slugft2", "ixz_slugft2",
                  "wing_area_ft2", "span_ft", "chord_ft")
    }  # fmt: skip
    rebuilt = OnboardModel.from_table(table, limits=model.limits, **geometry)
    assert rebuilt == model
    del table["Cn_rudder_left"]
    with pytest.raises(ValueError, match="Cn_rudder_left"):
        OnboardModel.from_table(table, limits=model.limits, **geometry)


def test_bad_reconfiguration_is_rejected_at_once(model) -> None:
    controller = Controller(model, ControllerConfig())
    with pytest.raises(ValueError, match="unknown derivative keys"):
        controller.reconfigure(ControllerConfig(onboard_scales={"Clq": 2.0}))
    with pytest.raises(ValueError, match="not available"):
        controller.reconfigure(ControllerConfig(qp_solver="nope"))
    assert controller.config == ControllerConfig()
