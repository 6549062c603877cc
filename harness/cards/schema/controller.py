"""The card's controller: which law, its settings and the desired response."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    Field,
    SerializerFunctionWrapHandler,
    model_serializer,
    model_validator,
)

from adaptive.config import MODES, ControllerConfig
from harness.cards.errors import FieldProblem
from harness.cards.schema.common import DEFAULT_LAW, DerivativeScales, _Strict


def law_label(law: str) -> str:
    """Short name of a ``controller.law`` value: a law file without its folder
    (``/home/me/laws/mylaw.py:make`` -> ``mylaw.py:make``), anything else as it is.

    Parameters
    ----------
    law : str
        A shipped law's name, ``module:function`` or ``file.py:function``.

    Returns
    -------
    str
    """
    target, sep, name = law.rpartition(":")
    if sep and target.endswith(".py"):
        return f"{target.replace(chr(92), '/').rsplit('/', 1)[-1]}:{name}"
    return law


class ControllerSettings(_Strict):
    """The control law, its parameters and the onboard-model errors.

    ``law`` is a shipped law's name (``paper``: the paper's DI + networks; ``indi``:
    incremental nonlinear dynamic inversion) or a factory ``"module:function"`` (a module on
    the Python path, or ``file.py:function`` relative to the card's folder); see
    :mod:`adaptive.law`. ``mode`` selects the paper law's mode and belongs to it only.
    ``params`` are the law's declared parameters, checked against their ranges before
    flying. ``onboard_model_scales`` multiplies derivatives of the onboard model the law is
    given (not the plant), e.g. ``{Clp: 0.5}``. ``delay_frames`` holds the law's commands back
    by whole control frames (a computational delay the law does not know about).
    ``informed`` tells the law about the card's faults: a law that defines ``on_fault`` is
    called at each fault's onset and removal (:class:`adaptive.law.FaultNotice`); false, the
    default, is the passive case where the law is not told.
    """

    law: str = DEFAULT_LAW
    mode: Literal[MODES] = "di+sorbfn"  # type: ignore[valid-type]
    params: dict[str, float | str | list[float]] = Field(default_factory=dict)
    onboard_model_scales: DerivativeScales = Field(default_factory=dict)
    #: Computational delay: the law's commands reach the actuators this many control frames
    #: after the measurements they were computed from (0, as in the paper; at most 10).
    delay_frames: Annotated[int, Field(ge=0, le=10)] = 0
    #: The informed track: the law's ``on_fault`` is told each fault's onset and removal.
    informed: bool = False

    @model_validator(mode="after")
    def _mode_of_the_paper_law(self) -> ControllerSettings:
        if self.law != DEFAULT_LAW and "mode" in self.model_fields_set:
            raise FieldProblem("mode", f"is a setting of the paper law, not of '{self.law}'")
        return self

    @model_serializer(mode="wrap")
    def _without_foreign_mode(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # another law has no mode: dumped and validated again, the card stays valid
        data = handler(self)
        if self.law != DEFAULT_LAW:
            data.pop("mode", None)
        return data

    @property
    def label(self) -> str:
        """Short name of the controller in reports: the paper law's mode, else the law
        (:func:`law_label`)."""
        return self.mode if self.law == DEFAULT_LAW else law_label(self.law)


_PAPER_REFERENCE = ControllerConfig()


class ResponseSettings(_Strict):
    """The desired response to the pilot's rate command (:mod:`harness.core.response`).

    Roll first order, pitch and yaw second order; the defaults are the paper law's reference
    models (Level 1 targets; reasons in ``adaptive.ControllerConfig``). Bounds: a time
    constant from one frame to 10 s, natural frequencies up to 50 rad/s (about the actuators'
    bandwidth twice over; the models are integrated at the controller rate, and beyond that
    the Euler step would be unstable at 100 Hz), damping up to 5 (far overdamped).
    """

    roll_tau_s: Annotated[float, Field(ge=0.01, le=10.0)] = _PAPER_REFERENCE.roll_tau_s
    pitch_wn_radps: Annotated[float, Field(gt=0.0, le=50.0)] = _PAPER_REFERENCE.pitch_wn_radps
    pitch_zeta: Annotated[float, Field(gt=0.0, le=5.0)] = _PAPER_REFERENCE.pitch_zeta
    yaw_wn_radps: Annotated[float, Field(gt=0.0, le=50.0)] = _PAPER_REFERENCE.yaw_wn_radps
    yaw_zeta: Annotated[float, Field(gt=0.0, le=5.0)] = _PAPER_REFERENCE.yaw_zeta
