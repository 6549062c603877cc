"""The control-law interface: what the harness needs from a rate-command law, nothing more.

A law is built by a *factory* ``factory(model, dt_s, params) -> ControlLaw`` (a card names it
as ``controller.law: "module:factory"``) and then, once per control frame, turns the
measurements and the pilot's rate command into surface commands::

    law.reset()                              # before the first frame, and on a reload
    out = law.step(measurements, command)    # every frame
    out.surface_cmd_rad                      # CONTROLLED_SURFACES order, absolute, rad
    out.internals                            # values of law.internals, in that order

``internals`` are the law's named signals (references, errors, network outputs, node
counts, saturation flags, units in the names); the harness writes each into the property
tree and records it as a telemetry column of the same name. A few names have a meaning the
harness relies on when a law provides them (:data:`REFERENCE_SIGNALS`, ``alloc_saturated``,
``<axis>_node_count``): criteria that need them say so when a law lacks them.

Stepped on plain values (optional): a law may also define ``step_values`` (:class:`ValuesLaw`),
the same frame with the measurements and command as plain numbers and the commands and
internals returned in one list; the closed loop then calls it instead of ``step`` (the
paper's law does: it spares a frame three objects).

Told about the failure (optional): a law may also define ``on_fault(notice)``
(:class:`InformedLaw`). The harness calls it only when the card says
``controller.informed: true`` (the benchmark's informed track, ``harness benchmark --track
informed``), once in the frame a fault, gyro fault, plant fault or disturbance of the card
starts and once in the frame it ends, before that frame's ``step``, with a
:class:`FaultNotice`. On the passive track (the default, the benchmark's main one) it is
never called: the law is not told about the failure. A law without ``on_fault`` is flown
the same on both tracks.

``parameters()`` declares the law's tunables with their ranges; the harness checks card
values against them before flying, and the MAVLink bridge exposes them to ground stations.
``set_parameters`` changes them from the next frame on.

This module holds only the interface (plain dataclasses and a :class:`typing.Protocol`); the
shipped laws are :mod:`adaptive.controller` (the paper's DI + networks, three modes) and
:mod:`adaptive.indi` (incremental nonlinear dynamic inversion).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from adaptive.types import AXES, Measurements, OnboardModel, RateCommand

#: Internals a law may provide that criteria use: its own reference rate per axis (for the
#: paper's law the hedged reference), rad/s.
REFERENCE_SIGNALS: tuple[str, ...] = ("p_ref_radps", "q_ref_radps", "r_ref_radps")
#: Node-count internals the node criteria read, one per axis.
NODE_COUNT_SIGNALS: tuple[str, ...] = tuple(f"{axis}_node_count" for axis in AXES)
#: The allocation-saturated flag the saturation criteria read.
SATURATED_SIGNAL = "alloc_saturated"


@dataclass(frozen=True)
class Signal:
    """One named internal of a law (a telemetry column and a property of the tree).

    Attributes
    ----------
    name : str
        Name with its unit as a suffix (``p_ref_radps``, ``roll_hedge_radps2``); counts end
        in ``_count``, flags carry no unit.
    unit : str
        Unit (``rad/s``, ``rad/s^2``, ``1``).
    description : str
        What the value means.
    integer : bool
        Whole-valued (a count or a 0/1 flag): recorded as an integer column.
    """

    name: str
    unit: str
    description: str
    integer: bool = False


@dataclass(frozen=True)
class Parameter:
    """One tunable of a law, with its range.

    Attributes
    ----------
    name : str
        Name as cards and ground stations use it (units in the name).
    default : float, int, bool, str or tuple of float
        Default value; a tuple holds one value per axis (roll, pitch, yaw) or per surface.
    minimum, maximum : float
        Range of every numeric value, inclusive (ignored for ``choices``).
    open_minimum : bool
        The minimum itself is excluded (a value must be above it: gains, time constants).
    description : str
        What it sets, with its unit.
    integer : bool
        Whole numbers only.
    choices : sequence of str
        For a named setting (such as a mode), the allowed values (a tuple, or a sequence
        that finds them when first listed, :class:`adaptive.allocation.SolverChoices`);
        empty otherwise.
    """

    name: str
    default: Any
    minimum: float = -math.inf
    maximum: float = math.inf
    description: str = ""
    open_minimum: bool = False
    integer: bool = False
    choices: Sequence[str] = ()

    @property
    def size(self) -> int:
        """Number of values (1 for a scalar, the tuple length otherwise)."""
        return len(self.default) if isinstance(self.default, tuple) else 1

    def check(self, value: Any) -> Any:
        """The value in this parameter's type, or ValueError naming the parameter.

        Whole-number floats become ints for an integer parameter, 0/1 become bools for a
        boolean one, lists become tuples.

        Parameters
        ----------
        value : object
            A value from a card or a ground station.

        Returns
        -------
        object
            The checked value.

        Raises
        ------
        ValueError
            When the value has the wrong type or length or lies outside the range.
        """
        if self.choices:
            if value not in self.choices:
                raise ValueError(f"{self.name} must be one of {self.choices}, got {value!r}")
            return value
        if isinstance(self.default, bool):
            if isinstance(value, bool) or value in (0, 1):
                return bool(value)
            raise ValueError(f"{self.name} must be true or false, got {value!r}")
        if isinstance(self.default, tuple):
            if not isinstance(value, list | tuple) or len(value) != len(self.default):
                raise ValueError(
                    f"{self.name} needs a list of {len(self.default)} numbers, got {value!r}"
                )
            return tuple(self._number(v) for v in value)
        return self._number(value)

    def _number(self, value: Any) -> float | int:
        if not isinstance(value, numbers.Real) or isinstance(value, bool):
            raise ValueError(f"{self.name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ValueError(f"{self.name} must be finite, got {value!r}")
        if self.integer:
            if float(value) != int(value):
                raise ValueError(f"{self.name} must be a whole number, got {value!r}")
            value = int(value)
        below = value <= self.minimum if self.open_minimum else value < self.minimum
        if below or value > self.maximum:
            raise ValueError(f"{self.name} must be in {self.range_text}, got {value!r}")
        return value

    @property
    def range_text(self) -> str:
        """The range in interval notation, e.g. ``(0, 1e+06]``."""
        if self.choices:
            return " | ".join(self.choices)
        return f"{'(' if self.open_minimum else '['}{self.minimum:g}, {self.maximum:g}]"


@dataclass(frozen=True, init=False)
class LawOutput:
    """What a law returns for one frame (made every frame: filled as
    :class:`adaptive.types.Measurements` is).

    Attributes
    ----------
    surface_cmd_rad : tuple of float
        Commands of the controlled surfaces (``CONTROLLED_SURFACES`` order), absolute, rad.
    internals : tuple of float
        Values of the law's :attr:`ControlLaw.internals`, in that order.
    """

    surface_cmd_rad: tuple[float, ...]
    internals: tuple[float, ...]

    def __init__(self, surface_cmd_rad: tuple[float, ...], internals: tuple[float, ...]) -> None:
        self.__dict__.update(surface_cmd_rad=surface_cmd_rad, internals=internals)


@runtime_checkable
class ControlLaw(Protocol):
    """A rate-command control law the harness can fly (see the module notes)."""

    #: The law's named internals, in the order of :attr:`LawOutput.internals`.
    internals: tuple[Signal, ...]

    def parameters(self) -> tuple[Parameter, ...]:
        """The law's tunables with their ranges and current defaults."""
        ...

    def reset(self) -> None:
        """Forget all state (the next step starts from the measured state)."""
        ...

    def step(self, meas: Measurements, cmd: RateCommand) -> LawOutput:
        """One control frame from the measurements ``meas`` and the pilot's rate command
        ``cmd``: surface commands and internals."""
        ...

    def set_parameters(self, values: Mapping[str, Any]) -> None:
        """Use these parameter values from the next step on (ValueError if one is bad)."""
        ...


@dataclass(frozen=True)
class FaultNotice:
    """What an informed law is told of one entry of the card's timeline (the informed track).

    Attributes
    ----------
    time_s : float
        The frame's time, s (the entry's start or end).
    fault_id : str
        The entry's ``id`` in the card.
    category : {"surface", "gyro", "plant", "disturbance"}
        Which list of the card it comes from (``faults``, ``gyro_faults``, ``plant_faults``,
        ``disturbances``).
    active : bool
        True at the onset, False at the removal.
    spec : mapping
        The entry as the card gives it, without ``id`` and times (e.g. ``{"surface":
        "stab_left", "kind": "loss", "effectiveness": 0.0}``), plain data; the magnitudes
        are the flown ones (a benchmark run's jittered values).
    """

    time_s: float
    fault_id: str
    category: str
    active: bool
    spec: Mapping[str, Any]


@runtime_checkable
class InformedLaw(Protocol):
    """A law that accepts being told about the failure (see the module notes)."""

    def on_fault(self, notice: FaultNotice) -> None:
        """Take note of a fault's onset or removal (called before that frame's step).

        Parameters
        ----------
        notice : FaultNotice
            The entry, its onset or removal, and its time.
        """
        ...


@runtime_checkable
class ValuesLaw(Protocol):
    """A law that also steps on plain values (optional): the harness's closed loop then
    calls :meth:`step_values` instead of :meth:`ControlLaw.step`, with no per-frame objects.
    """

    def step_values(self, p_radps: float, q_radps: float, r_radps: float, alpha_rad: float,
                    beta_rad: float, vtrue_fps: float, qbar_psf: float, mach: float,
                    surface_pos_rad: Sequence[float], p_cmd_radps: float, q_cmd_radps: float,
                    r_cmd_radps: float) -> list[float]:
        """One frame, as :meth:`ControlLaw.step` of the same :class:`Measurements` (the
        time aside) and :class:`RateCommand` computes it.

        Parameters
        ----------
        p_radps, q_radps, r_radps : float
            Measured body rates, rad/s.
        alpha_rad, beta_rad : float
            Angle of attack and sideslip, rad.
        vtrue_fps : float
            True airspeed, ft/s.
        qbar_psf : float
            Dynamic pressure, lbf/ft^2.
        mach : float
            Mach number.
        surface_pos_rad : sequence of float
            Positions of all surfaces, in the order of :class:`Measurements`, rad.
        p_cmd_radps, q_cmd_radps, r_cmd_radps : float
            The pilot's rate commands, rad/s.

        Returns
        -------
        list of float
            The surface commands, then the internals, in one list.
        """
        ...


#: The signature of a law factory: onboard model (with the card's model errors applied),
#: frame length in seconds, and the card's parameter values.
LawFactory = Callable[[OnboardModel, float, Mapping[str, Any]], ControlLaw]


def check_parameters(
    declared: tuple[Parameter, ...], values: Mapping[str, Any]
) -> dict[str, Any]:
    """Card or ground-station values checked against a law's declared parameters.

    Parameters
    ----------
    declared : tuple of Parameter
        What the law declares.
    values : mapping of str to object
        Name -> value.

    Returns
    -------
    dict of str to object
        Name -> checked value (see :meth:`Parameter.check`).

    Raises
    ------
    ValueError
        Naming the first unknown parameter (with the known ones) or bad value.
    """
    by_name = {p.name: p for p in declared}
    out: dict[str, Any] = {}
    for name, value in values.items():
        if name not in by_name:
            known = ", ".join(sorted(by_name))
            raise ValueError(f"unknown parameter '{name}' (known: {known})")
        out[name] = by_name[name].check(value)
    return out


__all__ = [
    "NODE_COUNT_SIGNALS",
    "REFERENCE_SIGNALS",
    "SATURATED_SIGNAL",
    "ControlLaw",
    "FaultNotice",
    "InformedLaw",
    "LawFactory",
    "LawOutput",
    "Parameter",
    "Signal",
    "ValuesLaw",
    "check_parameters",
]
