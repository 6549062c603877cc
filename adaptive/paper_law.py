"""The paper's law (:class:`adaptive.controller.Controller`) behind the control-law interface.

:func:`paper_law` is the factory a card names by default (``controller.law: paper``). Its
parameters are the fields of :class:`~adaptive.controller.ControllerConfig` (``mode`` among
them: ``di``, ``di+rbf``, ``di+sorbfn``), each declared here with its range; the onboard model
the factory receives already carries the card's model errors, so ``onboard_scales`` is not a
parameter.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from typing import Any

from adaptive.allocation import SolverChoices
from adaptive.controller import MODES, Controller, ControllerConfig, validate_config
from adaptive.law import (
    LawOutput,
    Parameter,
    Signal,
    check_parameters,
)
from adaptive.types import (
    AXES,
    CONTROLLED_SURFACES,
    GYROS,
    Measurements,
    OnboardModel,
    RateCommand,
)

#: Largest magnitude of any real-valued parameter: far above every sensible value, so a
#: typo (an exponent too many) is refused instead of flown.
_BIG = 1e6

#: Field -> one-line description (unit in the text); the reasons are in ControllerConfig.
_DESCRIPTIONS: dict[str, str] = {
    "mode": "di (no network), di+rbf (fixed 36-node network) or di+sorbfn (self-organizing)",
    "kp_1ps": "PI proportional gain per axis (roll, pitch, yaw), 1/s",
    "ki_1ps2": "PI integral gain per axis, 1/s^2",
    "integral_limit_rad": "clamp on each integral of the rate error, rad",
    "roll_tau_s": "roll reference time constant, s",
    "pitch_wn_radps": "pitch reference natural frequency, rad/s",
    "pitch_zeta": "pitch reference damping ratio",
    "yaw_wn_radps": "yaw reference natural frequency, rad/s",
    "yaw_zeta": "yaw reference damping ratio",
    "sigma_radps": "SORBFN Gaussian width, rad/s",
    "gamma": "SORBFN learning-rate denominator",
    "add_time_s": "Na: time the state must move away from every node before one is added, s",
    "prune_time_s": "Nd: time a node's activation must decay before it is pruned, s",
    "decision_filter_s": "time constant of the filter of the node growth and pruning tests, s",
    "prune_floor": "activation counting as about zero for pruning",
    "error_bound_radps": "adaptation dead zone epsilon on |[e1, e2]|",
    "max_nodes": "node cap per axis",
    "init_weight_gain_1ps": "new-node weight per unit tracking error, 1/s",
    "fixed_half_range_radps": "fixed-grid half range in (p, q, r), rad/s",
    "fixed_grid_shape": "fixed-grid points in (p, q, r)",
    "fixed_sigma_radps": "fixed-grid Gaussian width, rad/s",
    "fixed_gamma": "fixed-grid learning-rate denominator",
    "effort_gain": "allocation effort weight lambda",
    "effort_weights": "per-surface allocation effort weights (controlled-surface order)",
    "qp_solver": "QP solver of the allocation",
    "qp_via_qpsolvers": "route the QP through qpsolvers.solve_qp (slower, for cross-checks)",
}
#: Fields that are not parameters: the frame length comes from the card's controller rate and
#: the model errors are already in the onboard model the factory receives.
_NOT_PARAMETERS = ("dt_s", "onboard_scales")


def _declare(name: str, default: Any) -> Parameter:
    text = _DESCRIPTIONS[name]
    if name == "mode":
        return Parameter(name, default, description=text, choices=MODES)
    if name == "qp_solver":
        return Parameter(name, default, description=text, choices=SolverChoices(default))
    if isinstance(default, bool):
        return Parameter(name, default, description=text)
    if name == "max_nodes":
        return Parameter(name, default, 1, 500, text, integer=True)
    if name == "fixed_grid_shape":
        return Parameter(name, default, 1, 10, text, integer=True)
    if isinstance(default, int):
        return Parameter(name, default, 1, _BIG, text, integer=True)
    if name == "prune_floor":
        return Parameter(name, default, 0.0, 0.999, text)
    if name in ("error_bound_radps", "decision_filter_s"):
        return Parameter(name, default, 0.0, _BIG, text)
    if name == "init_weight_gain_1ps":
        return Parameter(name, default, -_BIG, _BIG, text)
    return Parameter(name, default, 0.0, _BIG, text, open_minimum=True)


#: The paper law's parameters, in ControllerConfig field order, defaults from ControllerConfig.
PARAMETERS: tuple[Parameter, ...] = tuple(
    _declare(f.name, getattr(ControllerConfig(), f.name))
    for f in dataclasses.fields(ControllerConfig)
    if f.name not in _NOT_PARAMETERS
)

#: The internals the paper law reports every frame, in LawOutput.internals order.
INTERNALS: tuple[Signal, ...] = (
    *(Signal(f"{g}_ref_radps", "rad/s", f"{a} hedged reference rate")
      for g, a in zip(GYROS, AXES, strict=True)),
    *(Signal(f"{g}_err_radps", "rad/s", f"{a} tracking error the law sees (sensed - hedged)")
      for g, a in zip(GYROS, AXES, strict=True)),
    *(Signal(f"{a}_hedge_radps2", "rad/s^2", f"{a} pseudo-control hedge") for a in AXES),
    *(Signal(f"{a}_net_out_radps2", "rad/s^2", f"{a} network output") for a in AXES),
    *(Signal(f"{a}_node_count", "1", f"{a} network nodes", integer=True) for a in AXES),
    Signal("alloc_saturated", "1", "allocation at a position or rate limit", integer=True),
    Signal("node_cap_hit", "1", "a network wanted a node but was at its cap", integer=True),
    Signal("alloc_fallback", "1", "the QP gave no answer; the fallback was used", integer=True),
)  # fmt: skip


#: Surface commands at the start of :meth:`adaptive.controller.Controller.frame`'s list.
_COMMANDS = len(CONTROLLED_SURFACES)


class PaperLaw:
    """The paper's controller as a :class:`adaptive.law.ControlLaw`.

    Parameters
    ----------
    model : OnboardModel
        Onboard model (with any model errors already applied).
    config : ControllerConfig
        Configuration (validated by :func:`paper_law`).
    """

    internals = INTERNALS

    def __init__(self, model: OnboardModel, config: ControllerConfig) -> None:
        self.controller = Controller(model, config)

    def parameters(self) -> tuple[Parameter, ...]:
        """The declared parameters, defaults set to the values of the next step (the last
        ones given)."""
        config = self.controller.next_config
        return tuple(dataclasses.replace(p, default=getattr(config, p.name)) for p in PARAMETERS)

    def reset(self, *, keep_networks: bool = False) -> None:
        """Forget references, integrators, networks and the actuator model.

        Parameters
        ----------
        keep_networks : bool
            Keep the networks' nodes and weights (a law whose learning is carried to another
            operating point, as :class:`harness.analysis.law_linear.FrozenLaw` does).
        """
        self.controller.reset(keep_networks=keep_networks)

    def set_parameters(self, values: Mapping[str, Any]) -> None:
        """Change parameters from the next step on (networks as in
        :meth:`adaptive.controller.Controller.reconfigure`).

        Parameters
        ----------
        values : mapping of str to object
            Parameter name -> new value.

        Raises
        ------
        ValueError
            When a name is unknown or a value is refused (nothing changes then).
        """
        checked = check_parameters(PARAMETERS, values)
        self.controller.reconfigure(self.controller.next_config.replace(**checked))

    def step(self, meas: Measurements, cmd: RateCommand) -> LawOutput:
        """One frame of :meth:`adaptive.controller.Controller.step`.

        Parameters
        ----------
        meas : Measurements
            Sensors and surface positions.
        cmd : RateCommand
            Pilot rate command.

        Returns
        -------
        LawOutput
            Surface commands and :data:`INTERNALS`.
        """
        values = self.controller.frame(meas, cmd)  # commands, then INTERNALS in order
        return LawOutput(tuple(values[:_COMMANDS]), tuple(values[_COMMANDS:]))

    @property
    def step_values(self) -> Callable[..., list[float]]:
        """:meth:`step` on plain values (:class:`adaptive.law.ValuesLaw`): the controller's
        :meth:`~adaptive.controller.Controller.frame_values` itself, so that a frame calls
        no method of the law in between.

        Returns
        -------
        callable
            ``step_values(p_radps, q_radps, r_radps, alpha_rad, beta_rad, vtrue_fps,
            qbar_psf, mach, surface_pos_rad, p_cmd_radps, q_cmd_radps, r_cmd_radps)``: the
            surface commands, then :data:`INTERNALS` in order, in one list.
        """
        return self.controller.frame_values


def paper_config(dt_s: float, params: Mapping[str, Any]) -> ControllerConfig:
    """The ControllerConfig of a card's parameter values (checked, not yet validated
    against an onboard model).

    Parameters
    ----------
    dt_s : float
        Frame length, s.
    params : mapping of str to object
        Parameter name -> value (``mode`` among them).

    Returns
    -------
    ControllerConfig

    Raises
    ------
    ValueError
        For an unknown parameter or a refused value.
    """
    if not (math.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"frame length must be positive, got {dt_s}")
    return ControllerConfig(dt_s=dt_s, **check_parameters(PARAMETERS, params))


def paper_law(model: OnboardModel, dt_s: float, params: Mapping[str, Any]) -> PaperLaw:
    """Factory of the paper's law (the harness's default law).

    Parameters
    ----------
    model : OnboardModel
        Onboard model, model errors applied.
    dt_s : float
        Frame length, s.
    params : mapping of str to object
        Parameter values (see :data:`PARAMETERS`); omitted ones keep their defaults.

    Returns
    -------
    PaperLaw

    Raises
    ------
    ValueError
        One line naming the parameter, for the first problem found.
    """
    config = paper_config(dt_s, params)
    validate_config(model, config)
    return PaperLaw(model, config)


__all__ = ["INTERNALS", "PARAMETERS", "PaperLaw", "paper_config", "paper_law"]
