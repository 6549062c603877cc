"""The operating point of a margin analysis: the card trimmed by JSBSim and flown in closed
loop with zero commands, its law frozen (:class:`harness.analysis.law_linear.FrozenLaw`) as it
was at an instant of the card's own run, or with its networks at zero.

The card's flight condition and plant settings, the surface faults the card has active at the
chosen time (applied from the start), trimmed by JSBSim and then flown for :data:`SETTLE_S`
seconds, so the law's integrators take up any fault moment. The law is used only through the
control-law interface (:mod:`adaptive.law`: reset, step, parameters).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from adaptive.types import Measurements, RateCommand
from harness import properties as P
from harness.analysis.law_linear import FrozenLaw, MarginsError, measurement_vector
from harness.cards.schema import Card
from harness.core.laws import build_law
from harness.core.loop import ClosedLoop
from harness.properties import SURFACES

#: Seconds of closed-loop flight with zero command that settle the operating point.
SETTLE_S = 8.0
#: Largest body rate at the end of the settling flight, deg/s (else there is no trim).
SETTLED_DPS = 0.5
#: Fault kinds that keep a surface from following its command.
_NOT_COMMANDED = ("lock", "stuck", "float", "hardover")


@dataclass
class OperatingPoint:
    """A settled closed loop: the simulation, the frozen law in its settled state, and the
    law's inputs there.

    Attributes
    ----------
    loop : harness.core.loop.ClosedLoop
        The closed loop after settling (its simulation is at the operating point).
    law : object
        The frozen law in its settled state.
    u0 : numpy.ndarray
        The law's inputs at the operating point (:data:`harness.analysis.law_linear.LAW_INPUTS`
        order).
    locked : tuple of str
        Surfaces that do not follow their commands (faults active at the chosen time).
    rates_dps : tuple of float
        Body rates at the end of the settling, deg/s (how well it settled).
    """

    loop: Any
    law: Any
    u0: np.ndarray
    locked: tuple[str, ...]
    rates_dps: tuple[float, float, float]


def _active(faults: Sequence[Any], at_s: float) -> list[Any]:
    return [f for f in faults if f.start_s <= at_s and (f.end_s is None or at_s < f.end_s)]


def _from_start(faults: Sequence[Any]) -> list[dict[str, Any]]:
    return [{**f.model_dump(mode="json", by_alias=True), "start_s": 0.0, "end_s": None}
            for f in faults]


def active_surface_faults(card: Card, at_s: float) -> list[Any]:
    """The card's surface faults active at ``at_s``.

    Parameters
    ----------
    card : Card
        The card.
    at_s : float
        Time of the run, s.

    Returns
    -------
    list
        The fault entries (schema objects).
    """
    return _active(card.faults, at_s)


def trim_card(card: Card, at_s: float | None, settle_s: float = SETTLE_S) -> Card:
    """The card reduced to its operating point: no stick input, no disturbance, no gyro
    fault, no noise, no criteria; the surface faults and the plant's damage (mass and
    aerodynamic changes) active at ``at_s`` from the start, so the trim is that of the
    aircraft as it is at ``at_s``. A compensatory pilot (``pilot``) stays: it holds the
    attitude it finds, its attitude shapes starting after the settling.

    Parameters
    ----------
    card : Card
        The card.
    at_s : float or None
        Time whose faults to keep (None: no fault).
    settle_s : float
        Duration of the reduced card, s.

    Returns
    -------
    Card
    """

    faults = [] if at_s is None else active_surface_faults(card, at_s)
    damage = [] if at_s is None else _active(card.plant_faults, at_s)
    data = card.model_dump(mode="json", by_alias=True)
    data.update(
        duration_s=settle_s, stick=None, rate_commands=None, gyro_faults=[], disturbances=[],
        criteria=[], dispersions=[],
        faults=_from_start(faults), plant_faults=_from_start(damage),
    )  # fmt: skip
    data["sensors"] = {}
    return Card.model_validate(data)


def operating_point(card: Card, *, at_s: float | None = None, networks: str = "frozen",
                    settle_s: float = SETTLE_S) -> OperatingPoint:
    """Trim at the card's condition and settle the closed loop with the law frozen.

    Parameters
    ----------
    card : Card
        The card: flight condition, plant settings, controller, faults.
    at_s : float, optional
        Time of the card's run whose networks and active surface faults to take; None: the
        start (no fault; networks empty).
    networks : {"frozen", "zero"}
        Networks as they are at ``at_s`` of the card's run, or at zero (DI + PI).
    settle_s : float
        Closed-loop flight with zero command before linearizing, s.

    Returns
    -------
    OperatingPoint

    Raises
    ------
    MarginsError
        When the run to ``at_s`` or the settling aborts, or the aircraft does not settle
        (a body rate above :data:`SETTLED_DPS` at the end).
    ValueError
        For an unknown ``networks`` value.
    """
    if networks not in ("frozen", "zero"):
        raise ValueError(f"networks must be 'frozen' or 'zero', got {networks!r}")
    if networks == "frozen" and at_s is not None and at_s > 0.0:
        law = frozen_laws(card, (at_s,))[0]
    else:
        law = FrozenLaw(build_law(card))
    return settle(card, law, at_s, settle_s)


def frozen_laws(card: Card, instants_s: Sequence[float]) -> list[FrozenLaw]:
    """The card's law frozen at each of ``instants_s``, from one flight of the card.

    Parameters
    ----------
    card : Card
        The card.
    instants_s : sequence of float
        Times of the run, s, ascending.

    Returns
    -------
    list of FrozenLaw

    Raises
    ------
    MarginsError
        When the run aborts before the last instant.
    """
    source = ClosedLoop.from_card(card)
    laws = []
    for at_s in instants_s:
        frames = int(round(min(at_s, card.duration_s) * card.controller_rate_hz))
        while source.frame < frames and not source.done:
            source.step_frame()
        if source.abort_reason is not None:
            raise MarginsError(f"{card.name} aborted before {at_s:g} s: {source.abort_reason}")
        laws.append(FrozenLaw(source.law))
    return laws


def settle(card: Card, law: FrozenLaw, at_s: float | None,
           settle_s: float = SETTLE_S) -> OperatingPoint:
    """Settle a frozen law at the card's trim with the surface faults active at ``at_s``.

    Parameters
    ----------
    card : Card
        The card.
    law : FrozenLaw
        The law, frozen (left untouched: the loop flies a reset of it).
    at_s : float or None
        Time whose surface faults apply (None: none).
    settle_s : float
        Closed-loop flight with zero command, s.

    Returns
    -------
    OperatingPoint

    Raises
    ------
    MarginsError
        As :func:`operating_point`.
    """
    loop = ClosedLoop.from_card(trim_card(card, at_s, settle_s), law=law)
    if loop.abort_reason is not None:
        raise MarginsError(f"{card.name}: {loop.abort_reason}")
    loop.run()
    if loop.abort_reason is not None:
        raise MarginsError(f"{card.name}: the settling flight aborted: {loop.abort_reason}")
    sim = loop.sim
    meas = Measurements(
        loop.time_s, *(sim.get(P.sensor[k]) for k in ("p", "q", "r", "alpha", "beta")),
        sim.get(P.vtrue_fps), sim.get(P.qbar_psf), sim.get(P.mach),
        tuple(sim.get(P.surface[s].pos_rad) for s in SURFACES),
    )  # fmt: skip
    faults = [] if at_s is None else active_surface_faults(card, at_s)
    locked = tuple(sorted({s for f in faults if f.kind in _NOT_COMMANDED
                           for s in (SURFACES if f.surface == "all" else (f.surface,))}))
    rates = tuple(math.degrees(sim.get(p)) for p in (P.p_radps, P.q_radps, P.r_radps))
    if max(abs(r) for r in rates) > SETTLED_DPS:
        raise MarginsError(f"{card.name} ({card.controller.label}) does not settle to a trim: "
                           f"body rates {', '.join(f'{r:.2g}' for r in rates)} deg/s after "
                           f"{settle_s:g} s with zero command")
    return OperatingPoint(loop, law, measurement_vector(meas, RateCommand(0.0, 0.0, 0.0)),
                          locked, rates)
