"""Pseudo-control hedging (paper Sec. V.D) from an actuator model's achieved positions.

``v_h = M_alloc - I^-1 G(P) delta_hat`` (rad/s^2), where ``delta_hat`` is what the surfaces
are expected to achieve over the coming frame, not what was commanded: the actuator model
(first-order lag, then rate limit, then position limit, as the aircraft's actuators) is run
with the allocated commands and ``delta_hat`` is the mean of its position over the frame
(trapezoid of start and end). The hedge is therefore non-zero whenever the achieved moment
falls short of the demand: position or rate saturation, and the transient of the actuator
lag; it is zero in steady state with nothing saturated.

The actuator model runs on its own state, driven only by the commands (re-initialised from
measured positions at reset and when a surface is declared available again): a surface that
fails without the controller being told (stuck, locked, lost effectiveness) is *not* hedged
away, so the tracking error shows it and the adaptation can act. Surfaces the allocator has
been told are unavailable are held at their measured positions.
"""

from __future__ import annotations

import numpy as np


class ActuatorModel:
    """First-order lag + rate limit + position limit per surface, advanced a frame at a time.

    Parameters
    ----------
    min_rad, max_rad, rate_radps, lag_radps : numpy.ndarray
        Per-surface limits and lag bandwidths.
    dt_s : float
        Frame length.
    """

    def __init__(
        self,
        min_rad: np.ndarray,
        max_rad: np.ndarray,
        rate_radps: np.ndarray,
        lag_radps: np.ndarray,
        dt_s: float,
    ) -> None:
        self.min_rad = np.asarray(min_rad, dtype=float)
        self.max_rad = np.asarray(max_rad, dtype=float)
        self._decay = np.exp(-np.asarray(lag_radps, dtype=float) * dt_s)
        self._step_rad = np.asarray(rate_radps, dtype=float) * dt_s
        self._neg_step_rad = -self._step_rad
        self.lag_state_rad = np.zeros(self.min_rad.shape)
        self.position_rad = np.zeros(self.min_rad.shape)

    def reset(self, position_rad: np.ndarray) -> None:
        """Set lag state and position to ``position_rad``, clipped to the position limits."""
        start = np.minimum(np.maximum(position_rad, self.min_rad), self.max_rad)
        self.lag_state_rad = start.copy()
        self.position_rad = start.copy()

    def hold(self, mask: np.ndarray, position_rad: np.ndarray) -> None:
        """Force the surfaces in ``mask`` to ``position_rad`` (held surfaces)."""
        self.lag_state_rad[mask] = position_rad[mask]
        self.position_rad[mask] = position_rad[mask]

    def advance(self, cmd_rad: np.ndarray) -> np.ndarray:
        """Run one frame with commands ``cmd_rad``; return the mean position over it.

        Returns
        -------
        numpy.ndarray
            Expected achieved positions ``delta_hat`` for the frame (rad).
        """
        start = self.position_rad
        lag = self.lag_state_rad - cmd_rad
        lag *= self._decay
        lag += cmd_rad
        move = np.minimum(np.maximum(lag - start, self._neg_step_rad), self._step_rad)
        self.lag_state_rad = lag
        # commands and the starting state are inside the position limits, and so then is
        # every lag output and every rate-limited step towards it: no position clip needed
        self.position_rad = start + move
        move *= 0.5
        move += start
        return move


def hedge_radps2(
    m_alloc_radps2: np.ndarray, b_matrix: np.ndarray, achieved_rad: np.ndarray
) -> np.ndarray:
    """``v_h = M_alloc - B delta_hat``.

    Parameters
    ----------
    m_alloc_radps2 : numpy.ndarray
        Demanded pseudo-moment (3,), rad/s^2.
    b_matrix : numpy.ndarray
        3 x n effectiveness ``I^-1 G(P)`` of the surfaces in ``achieved_rad``.
    achieved_rad : numpy.ndarray
        Expected achieved positions (n,).

    Returns
    -------
    numpy.ndarray
        Hedge (3,), rad/s^2.
    """
    return m_alloc_radps2 - b_matrix @ achieved_rad
