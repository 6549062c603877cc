"""Onboard model and dynamic inversion of the rotational dynamics (paper eqs. 45-48, 54, 61).

Rotational dynamics (eq. 45): ``w' = -I^-1 (w x I w) + I^-1 (M_aero + G delta)``.

* ``I`` holds ``Ixx, Iyy, Izz`` on the diagonal and ``-Ixz`` off it (``Ixz`` = integral of
  x z dm, NF-15B -5329 slug ft^2). Engine angular momentum is not modelled.
* ``M_aero`` (eq. 61, extended to every base term of the table) is computed from measured
  alpha, beta, rates, airspeed, dynamic pressure, and the *measured* canard positions::

      L = qbar S b (Cl0 + Clb beta + b/2V (Clp p + Clr r) + sum_c Cl_c delta_c)
      M = qbar S c (Cm0 + Cma alpha + c/2V (Cmq + Cmadot) q + sum_c Cm_c delta_c)
      N = qbar S b (Cn0 + Cnb beta + b/2V (Cnp p + Cnr r) + sum_c Cn_c delta_c)

  alpha-dot is not measured; the onboard model takes ``alphadot ~ q`` (the classical
  short-period approximation ``Mq + Malphadot``); the difference is an inversion error the
  PI and the networks absorb.
* ``G`` has a column per allocated surface: its (Cl, Cm, Cn) effectiveness times
  ``qbar S b``, ``qbar S c``, ``qbar S b``. Everything is linear in the absolute deflections,
  like the derivative table.

A controller-side error set ``scales`` (derivative key -> factor) multiplies derivatives of
the onboard model only, e.g. ``{"Clp": 0.5}`` for the wrong-Clp case of Sec. VI.C.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from adaptive.types import (
    SCHEDULED_SURFACES,
    SURFACES,
    OnboardModel,
    derivative_keys,
)

_MIN_SPEED_FPS = 1.0


def inertia_matrix(model: OnboardModel) -> np.ndarray:
    """The inertia tensor (slug ft^2) with ``-Ixz`` off the diagonal.

    Parameters
    ----------
    model : OnboardModel
        Onboard model.

    Returns
    -------
    numpy.ndarray
        3x3 symmetric matrix.
    """
    ixz = model.ixz_slugft2
    return np.array(
        [
            [model.ixx_slugft2, 0.0, -ixz],
            [0.0, model.iyy_slugft2, 0.0],
            [-ixz, 0.0, model.izz_slugft2],
        ]
    )


def scaled_model(model: OnboardModel, scales: Mapping[str, float]) -> OnboardModel:
    """The onboard model with derivatives multiplied by ``scales``.

    Parameters
    ----------
    model : OnboardModel
        Nominal model.
    scales : mapping of str to float
        Derivative key (as in the table) to factor.

    Returns
    -------
    OnboardModel
        A new model; ``model`` is untouched.

    Raises
    ------
    ValueError
        For a key that is not a derivative key.
    """
    valid = set(derivative_keys())
    unknown = sorted(key for key in scales if key not in valid)
    if unknown:
        raise ValueError(f"onboard_scales: unknown derivative keys {unknown}")
    base = {key: value * scales.get(key, 1.0) for key, value in model.base.items()}
    effectiveness = {
        name: (
            cl * scales.get(f"Cl_{name}", 1.0),
            cm * scales.get(f"Cm_{name}", 1.0),
            cn * scales.get(f"Cn_{name}", 1.0),
        )
        for name, (cl, cm, cn) in model.effectiveness.items()
    }
    return dataclasses.replace(model, base=base, effectiveness=effectiveness)


class Inversion:
    """Evaluates the onboard model: free angular acceleration and control effectiveness.

    Parameters
    ----------
    model : OnboardModel
        The onboard model (already scaled, see :func:`scaled_model`).
    columns : tuple of str
        Surfaces whose effectiveness columns :meth:`effectiveness_radps2` returns, in order.
    """

    def __init__(self, model: OnboardModel, columns: tuple[str, ...]) -> None:
        self.model = model
        inertia = inertia_matrix(model)
        self.inertia_slugft2 = inertia
        inv = np.linalg.inv(inertia)
        self.inertia_inv = inv
        s, b, c = model.wing_area_ft2, model.span_ft, model.chord_ft
        self._geometry = (s, b, c)
        arm = np.array([s * b, s * c, s * b])
        coefficients = np.array([model.effectiveness[name] for name in columns]).T  # 3 x n
        # I^-1 diag(S b, S c, S b) E: multiply by qbar to get rad/s^2 per rad.
        self._b_per_qbar = inv @ (arm[:, None] * coefficients)
        # (index into the measured positions, (Cl, Cm, Cn)) of each scheduled surface
        self._canard_terms = tuple(
            (SURFACES.index(name), tuple(float(c) for c in model.effectiveness[name]))
            for name in SCHEDULED_SURFACES
        )
        get = model.base.get
        self._cl = (get("Cl0", 0.0), get("Clb", 0.0), get("Clp", 0.0), get("Clr", 0.0))
        self._cm = (get("Cm0", 0.0), get("Cma", 0.0), get("Cmq", 0.0) + get("Cmadot", 0.0))
        self._cn = (get("Cn0", 0.0), get("Cnb", 0.0), get("Cnp", 0.0), get("Cnr", 0.0))
        self._i = tuple(float(x) for x in inertia.ravel())
        self._iinv = tuple(float(x) for x in inv.ravel())

    def effectiveness_radps2(self, qbar_psf: float) -> np.ndarray:
        """``I^-1 G(P)``: angular acceleration per rad of each column surface (3 x n).

        Parameters
        ----------
        qbar_psf : float
            Dynamic pressure, lbf/ft^2.

        Returns
        -------
        numpy.ndarray
            (3, n) rad/s^2 per rad, columns in the order of ``columns``.
        """
        return qbar_psf * self._b_per_qbar

    def aero_moment_lbfft(
        self,
        p_radps: float,
        q_radps: float,
        r_radps: float,
        alpha_rad: float,
        beta_rad: float,
        vtrue_fps: float,
        qbar_psf: float,
        surface_pos_rad: tuple[float, ...],
    ) -> tuple[float, float, float]:
        """Base aerodynamic moments (L, M, N) incl. the measured canard terms (lbf ft).

        ``Cmq`` and ``Cmadot`` both multiply ``q c / 2V`` (alpha-dot taken as q).

        Parameters
        ----------
        p_radps, q_radps, r_radps : float
            Body rates, rad/s.
        alpha_rad, beta_rad : float
            Angle of attack and sideslip, rad.
        vtrue_fps : float
            True airspeed, ft/s (bounded below for the rate terms).
        qbar_psf : float
            Dynamic pressure, lbf/ft^2.
        surface_pos_rad : tuple of float
            Positions of all eight surfaces, SURFACES order, rad; only the scheduled
            (canard) surfaces are used.

        Returns
        -------
        tuple of float
            ``(L, M, N)``, lbf ft.
        """
        s, b, c = self._geometry
        v = max(vtrue_fps, _MIN_SPEED_FPS)
        kb = b / (2.0 * v)
        kc = c / (2.0 * v)
        cl0, clb, clp, clr = self._cl
        cm0, cma, cmq = self._cm
        cn0, cnb, cnp, cnr = self._cn
        cl = cl0 + clb * beta_rad + kb * (clp * p_radps + clr * r_radps)
        cm = cm0 + cma * alpha_rad + kc * cmq * q_radps
        cn = cn0 + cnb * beta_rad + kb * (cnp * p_radps + cnr * r_radps)
        for index, (cl_c, cm_c, cn_c) in self._canard_terms:
            d = surface_pos_rad[index]
            cl += cl_c * d
            cm += cm_c * d
            cn += cn_c * d
        return (qbar_psf * s * b * cl, qbar_psf * s * c * cm, qbar_psf * s * b * cn)

    def free_accel_radps2(
        self,
        p_radps: float,
        q_radps: float,
        r_radps: float,
        moment_lbfft: tuple[float, float, float],
    ) -> tuple[float, float, float]:
        """``I^-1 (M_aero - w x I w)``: the acceleration with surfaces at zero (rad/s^2).

        Parameters
        ----------
        p_radps, q_radps, r_radps : float
            Body rates, rad/s.
        moment_lbfft : tuple of float
            Aerodynamic moments ``(L, M, N)``, lbf ft (see :meth:`aero_moment_lbfft`).

        Returns
        -------
        tuple of float
            Angular accelerations ``(p', q', r')``, rad/s^2.
        """
        i00, i01, i02, i10, i11, i12, i20, i21, i22 = self._i
        hx = i00 * p_radps + i01 * q_radps + i02 * r_radps
        hy = i10 * p_radps + i11 * q_radps + i12 * r_radps
        hz = i20 * p_radps + i21 * q_radps + i22 * r_radps
        # w x h
        gx = q_radps * hz - r_radps * hy
        gy = r_radps * hx - p_radps * hz
        gz = p_radps * hy - q_radps * hx
        mx = moment_lbfft[0] - gx
        my = moment_lbfft[1] - gy
        mz = moment_lbfft[2] - gz
        a00, a01, a02, a10, a11, a12, a20, a21, a22 = self._iinv
        return (
            a00 * mx + a01 * my + a02 * mz,
            a10 * mx + a11 * my + a12 * mz,
            a20 * mx + a21 * my + a22 * mz,
        )
