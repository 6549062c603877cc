"""The adaptive control law of Shankar, Yedavalli and Burken: dynamic inversion with a
self-organizing RBF network per axis. numpy, scipy, qpsolvers and numba only (the per-frame
arithmetic is compiled, :mod:`adaptive.kernels`): no I/O, no JSBSim.

Public API: :class:`Controller`, :class:`ControllerConfig` (mode ``"di"``, ``"di+rbf"`` or
``"di+sorbfn"``, :data:`MODES`), :func:`validate_config` and the frame dataclasses
:class:`Measurements`, :class:`RateCommand`, :class:`ControlOutput`, :class:`OnboardModel`,
:class:`SurfaceLimits`.

:class:`Controller` and :func:`validate_config` (:mod:`adaptive.controller`, the compiled
law) are loaded when first used, so that importing a part of the package that needs no
compiled code (the settings, :mod:`adaptive.config`, which a card's schema reads) does not
load numba.
"""

from adaptive.config import MODES, ControllerConfig
from adaptive.types import (
    AXES,
    CONTROLLED_SURFACES,
    SURFACES,
    ControlOutput,
    Measurements,
    OnboardModel,
    RateCommand,
    SurfaceLimits,
    derivative_keys,
)

#: The names of :mod:`adaptive.controller` loaded on first use.
_COMPILED = ("Controller", "validate_config")

__all__ = [
    "AXES",
    "CONTROLLED_SURFACES",
    "MODES",
    "SURFACES",
    "ControlOutput",
    "Controller",
    "ControllerConfig",
    "Measurements",
    "OnboardModel",
    "RateCommand",
    "SurfaceLimits",
    "derivative_keys",
    "validate_config",
]


def __getattr__(name: str) -> object:
    """``adaptive.Controller`` and ``adaptive.validate_config``, imported on first use.

    Parameters
    ----------
    name : str
        The attribute asked for.

    Returns
    -------
    object
        The name of :mod:`adaptive.controller`.

    Raises
    ------
    AttributeError
        For any other name.
    """
    if name in _COMPILED:
        # start-up time: the compiled law (numba) only where a controller is built
        from adaptive import controller  # noqa: PLC0415

        return getattr(controller, name)
    raise AttributeError(f"module 'adaptive' has no attribute {name!r}")
