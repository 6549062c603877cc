"""Shared fixtures: F-15-like onboard model and a linear rigid-body plant written here.

The plant is independent of the controller's code: rigid-body rotational dynamics with the
full inertia tensor, linear aerodynamic moments of every surface, simple alpha/beta
kinematics, and JSBSim-style actuators (first-order lag, then rate limit, then position
limit) integrated at 200 Hz.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from adaptive.types import (
    CONTROLLED_SURFACES,
    SURFACES,
    Measurements,
    OnboardModel,
    RateCommand,
    SurfaceLimits,
)

DEG = math.pi / 180.0

#: F-15-like derivatives at Mach 0.9 / 25,000 ft (per rad; rates per rad of pb/2V, ...).
BASE = {
    "CL0": 0.2, "CLa": 4.0, "CLq": 4.0, "CLadot": 0.0, "CD0": 0.02, "CDa": 0.3,
    "CY0": 0.0, "CYb": -0.9, "CYp": 0.1, "CYr": 0.3,
    "Cl0": 0.0, "Clb": -0.08, "Clp": -0.25, "Clr": 0.08,
    "Cm0": 0.02, "Cma": -0.434, "Cmq": -4.0, "Cmadot": 0.0,
    "Cn0": 0.0, "Cnb": 0.207, "Cnp": -0.05, "Cnr": -0.30,
}  # fmt: skip
EFFECTIVENESS = {
    "aileron_left": (0.033, 0.0, -0.002),
    "aileron_right": (-0.033, 0.0, 0.002),
    "stab_left": (0.02, -0.23, 0.006),
    "stab_right": (-0.02, -0.23, -0.006),
    "rudder_left": (0.0025, 0.0, -0.037),
    "rudder_right": (0.0025, 0.0, -0.037),
    "canard_left": (0.003, 0.05, 0.01),
    "canard_right": (-0.003, 0.05, -0.01),
}
LIMITS = {
    "aileron_left": SurfaceLimits(-20 * DEG, 20 * DEG, 100 * DEG, 26.7),
    "aileron_right": SurfaceLimits(-20 * DEG, 20 * DEG, 100 * DEG, 26.7),
    "stab_left": SurfaceLimits(-29 * DEG, 15 * DEG, 46 * DEG, 26.7),
    "stab_right": SurfaceLimits(-29 * DEG, 15 * DEG, 46 * DEG, 26.7),
    "rudder_left": SurfaceLimits(-30 * DEG, 30 * DEG, 105 * DEG, 22.7),
    "rudder_right": SurfaceLimits(-30 * DEG, 30 * DEG, 105 * DEG, 22.7),
    "canard_left": SurfaceLimits(-35 * DEG, 15 * DEG, 40 * DEG, 20.0),
    "canard_right": SurfaceLimits(-35 * DEG, 15 * DEG, 40 * DEG, 20.0),
}
GEOMETRY = {
    "ixx_slugft2": 24830.0,
    "iyy_slugft2": 196225.0,
    "izz_slugft2": 216155.0,
    "ixz_slugft2": -5329.0,
    "wing_area_ft2": 608.0,
    "span_ft": 42.7,
    "chord_ft": 15.94,
}
QBAR_PSF = 445.0
VTRUE_FPS = 914.0
ALPHA_TRIM_RAD = 0.05
CANARD_RAD = -2.0 * DEG


def make_model(base: dict[str, float] | None = None) -> OnboardModel:
    """The onboard model of the table (optionally with other base derivatives)."""
    return OnboardModel(
        **GEOMETRY,
        base=dict(BASE if base is None else base),
        effectiveness=dict(EFFECTIVENESS),
        limits=dict(LIMITS),
        surfaces=CONTROLLED_SURFACES,
    )


class F15Plant:
    """Linear rigid-body rotational plant at constant qbar and airspeed.

    Parameters
    ----------
    scales : dict, optional
        Plant-side derivative factors (the truth differs from the table).
    disturbance_lbfft : callable, optional
        t -> (L, M, N) extra moment.
    locked : dict, optional
        surface -> absolute position it is locked at, from ``lock_time_s`` on.
    """

    dt_s = 0.005

    def __init__(
        self,
        scales: dict[str, float] | None = None,
        disturbance_lbfft: Callable[[float], tuple[float, float, float]] | None = None,
        locked: dict[str, float] | None = None,
        lock_time_s: float = 0.0,
    ) -> None:
        scales = scales or {}
        self.base = {k: v * scales.get(k, 1.0) for k, v in BASE.items()}
        self.eff = np.array(
            [
                [EFFECTIVENESS[s][i] * scales.get(f"{p}_{s}", 1.0) for s in SURFACES]
                for i, p in enumerate(("Cl", "Cm", "Cn"))
            ]
        )
        g = GEOMETRY
        self.inertia = np.array(
            [
                [g["ixx_slugft2"], 0.0, -g["ixz_slugft2"]],
                [0.0, g["iyy_slugft2"], 0.0],
                [-g["ixz_slugft2"], 0.0, g["izz_slugft2"]],
            ]
        )
        self.inertia_inv = np.linalg.inv(self.inertia)
        self.disturbance = disturbance_lbfft
        self.locked = locked or {}
        self.lock_time_s = lock_time_s
        self.time_s = 0.0
        self.omega = np.zeros(3)
        self.alpha = ALPHA_TRIM_RAD
        self.beta = 0.0
        lo = np.array([LIMITS[s].min_rad for s in SURFACES])
        hi = np.array([LIMITS[s].max_rad for s in SURFACES])
        self.lo, self.hi = lo, hi
        self.rate = np.array([LIMITS[s].rate_radps for s in SURFACES])
        self.lag = np.array([LIMITS[s].lag_radps for s in SURFACES])
        pos = np.zeros(8)
        pos[6:] = CANARD_RAD
        pos[2:4] = self.trim_stab_rad()
        self.pos = pos
        self.lag_state = pos.copy()
        self.cmd = pos.copy()

    def trim_stab_rad(self) -> float:
        b = self.base
        cm = b["Cm0"] + b["Cma"] * ALPHA_TRIM_RAD + (self.eff[1, 6] + self.eff[1, 7]) * CANARD_RAD
        return -cm / (self.eff[1, 2] + self.eff[1, 3])

    def measurements(self) -> Measurements:
        return Measurements(
            time_s=self.time_s,
            p_radps=float(self.omega[0]),
            q_radps=float(self.omega[1]),
            r_radps=float(self.omega[2]),
            alpha_rad=self.alpha,
            beta_rad=self.beta,
            vtrue_fps=VTRUE_FPS,
            qbar_psf=QBAR_PSF,
            mach=0.9,
            surface_pos_rad=tuple(self.pos.tolist()),
        )

    def command(self, surface_cmd_rad: tuple[float, ...]) -> None:
        self.cmd[:6] = surface_cmd_rad

    def _moment(self, omega: np.ndarray, alpha: float, beta: float, alphadot: float):
        b = self.base
        g = GEOMETRY
        s, span, c = g["wing_area_ft2"], g["span_ft"], g["chord_ft"]
        kb, kc = span / (2 * VTRUE_FPS), c / (2 * VTRUE_FPS)
        p, q, r = omega
        coeff = self.eff @ self.pos
        cl = b["Cl0"] + b["Clb"] * beta + kb * (b["Clp"] * p + b["Clr"] * r) + coeff[0]
        cm = b["Cm0"] + b["Cma"] * alpha + kc * (b["Cmq"] * q + b["Cmadot"] * alphadot) + coeff[1]
        cn = b["Cn0"] + b["Cnb"] * beta + kb * (b["Cnp"] * p + b["Cnr"] * r) + coeff[2]
        moment = QBAR_PSF * s * np.array([span * cl, c * cm, span * cn])
        if self.disturbance is not None:
            moment = moment + np.asarray(self.disturbance(self.time_s))
        return moment

    def _derivatives(self, omega, alpha, beta):
        alphadot = omega[1] - 1.0 * (alpha - ALPHA_TRIM_RAD)
        betadot = -0.25 * beta - omega[2] + omega[0] * alpha
        moment = self._moment(omega, alpha, beta, alphadot)
        omegadot = self.inertia_inv @ (moment - np.cross(omega, self.inertia @ omega))
        return omegadot, alphadot, betadot

    def _actuators(self) -> None:
        dt = self.dt_s
        self.lag_state = self.cmd + (self.lag_state - self.cmd) * np.exp(-self.lag * dt)
        step = self.rate * dt
        new = self.pos + np.clip(self.lag_state - self.pos, -step, step)
        new = np.clip(new, self.lo, self.hi)
        if self.time_s >= self.lock_time_s:
            for name, angle in self.locked.items():
                new[SURFACES.index(name)] = angle
        self.pos = new

    def advance(self, duration_s: float) -> None:
        """Integrate (RK2 for the rigid body) for ``duration_s``."""
        for _ in range(round(duration_s / self.dt_s)):
            self._actuators()
            dt = self.dt_s
            w0, a0, b0 = self.omega, self.alpha, self.beta
            k1 = self._derivatives(w0, a0, b0)
            k2 = self._derivatives(w0 + dt * k1[0], a0 + dt * k1[1], b0 + dt * k1[2])
            self.omega = w0 + 0.5 * dt * (k1[0] + k2[0])
            self.alpha = a0 + 0.5 * dt * (k1[1] + k2[1])
            self.beta = b0 + 0.5 * dt * (k1[2] + k2[2])
            self.time_s += dt


def smooth_step(t: float, t0: float, rise_s: float) -> float:
    """0 before t0, 1 after t0 + rise_s, raised cosine between."""
    if t <= t0:
        return 0.0
    if t >= t0 + rise_s:
        return 1.0
    return 0.5 - 0.5 * math.cos(math.pi * (t - t0) / rise_s)


def roll_doublets(t: float) -> RateCommand:
    """Smooth, coordinated roll-rate doublets up to 60 deg/s, small pitch and yaw steps."""
    p = 60 * DEG * (smooth_step(t, 1.0, 0.5) - 2 * smooth_step(t, 4.0, 1.0)
                    + smooth_step(t, 7.0, 0.5))  # fmt: skip
    q = 5 * DEG * (smooth_step(t, 2.0, 0.5) - smooth_step(t, 5.0, 0.5))
    r = 2 * DEG * (smooth_step(t, 3.0, 0.5) - smooth_step(t, 6.0, 0.5))
    # coordinated: roll about the velocity vector (r = p alpha), as a pilot would fly it
    return RateCommand(p, q, r + ALPHA_TRIM_RAD * p)


def fly(controller, plant: F15Plant, command, duration_s: float) -> dict[str, np.ndarray]:
    """Close the loop at the controller's rate; return per-frame arrays."""
    frame = controller.config.dt_s
    rows = []
    for _ in range(round(duration_s / frame)):
        meas = plant.measurements()
        cmd = command(plant.time_s)
        out = controller.step(meas, cmd)
        plant.command(out.surface_cmd_rad)
        plant.advance(frame)
        rows.append(
            (meas.time_s, meas.p_radps, meas.q_radps, meas.r_radps, cmd.p_radps, cmd.q_radps,
             cmd.r_radps, *out.ref_radps, *out.error_radps, *out.hedge_radps2,
             *out.net_out_radps2, *out.node_count, float(out.saturated), *out.surface_cmd_rad)
        )  # fmt: skip
    data = np.array(rows)
    names = (
        "time_s p q r p_cmd q_cmd r_cmd p_ref q_ref r_ref p_err q_err r_err "
        "hedge_p hedge_q hedge_r net_p net_q net_r nodes_p nodes_q nodes_r saturated"
    ).split() + [f"{s}_cmd" for s in CONTROLLED_SURFACES]
    return {name: data[:, i] for i, name in enumerate(names)}


@pytest.fixture
def model() -> OnboardModel:
    return make_model()


@pytest.fixture
def plant_factory():
    return F15Plant


@pytest.fixture
def flight():
    """The closed-loop helpers: ``fly``, command shapes, constants."""

    class Helpers:
        pass

    h = Helpers()
    h.fly = fly
    h.roll_doublets = roll_doublets
    h.smooth_step = smooth_step
    h.make_model = make_model
    h.deg = DEG
    h.base = BASE
    return h
