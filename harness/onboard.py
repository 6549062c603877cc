"""The controller's onboard model, built from the same derivative table as the aircraft.

:mod:`adaptive` reads no files: the harness turns the table into plain numbers
(:class:`adaptive.types.OnboardModel`). Controller-side model errors (a wrong Clp, as in
Sec. VI.C of the paper) are applied by the controller from its configuration, not here.
"""

from __future__ import annotations

from functools import lru_cache

from adaptive.types import OnboardModel, SurfaceLimits
from aircraft.table import DerivativeTable, load_table
from harness.properties import CONTROLLED_SURFACES


def onboard_model_from_table(table: DerivativeTable) -> OnboardModel:
    """Onboard model of the aircraft a derivative table describes.

    Parameters
    ----------
    table : DerivativeTable
        The derivative table (internal units: rad, s, ft, slug*ft^2).

    Returns
    -------
    OnboardModel
        Every derivative, the inertias, geometry and actuator limits; the controlled
        surfaces are allocated.
    """
    limits = {
        name: SurfaceLimits(spec.min_rad, spec.max_rad, spec.rate_radps, spec.lag_radps)
        for name, spec in table.actuators.items()
    }
    return OnboardModel.from_table(
        {key: table.derivative(key) for key in table.derivative_keys()},
        ixx_slugft2=table.ixx_slugft2,
        iyy_slugft2=table.iyy_slugft2,
        izz_slugft2=table.izz_slugft2,
        ixz_slugft2=table.ixz_slugft2,
        wing_area_ft2=table.wing_area_ft2,
        span_ft=table.span_ft,
        chord_ft=table.chord_ft,
        limits=limits,
        surfaces=CONTROLLED_SURFACES,
    )


@lru_cache(maxsize=1)
def onboard_model() -> OnboardModel:
    """Onboard model from the shipped derivative table (read once per process)."""
    return onboard_model_from_table(load_table())
