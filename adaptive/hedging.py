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

from collections.abc import Sequence

import numpy as np


class ActuatorModel:
    """First-order lag + rate limit + position limit per surface, advanced a frame at a time.

    The state is kept as plain Python floats: with six surfaces, per-element float
    arithmetic costs about half as much as the numpy calls it replaces, and gives the same
    numbers (the same IEEE operations in the same order).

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
        decay = np.exp(-np.asarray(lag_radps, dtype=float) * dt_s)
        step = np.asarray(rate_radps, dtype=float) * dt_s
        # (decay, step) per surface, as floats
        self._coefficients = tuple(zip(decay.tolist(), step.tolist(), strict=True))
        n = self.min_rad.shape[0]
        self.lag_state_rad: list[float] = [0.0] * n
        self.position_rad: list[float] = [0.0] * n

    def reset(self, position_rad: np.ndarray) -> None:
        """Set lag state and position to ``position_rad``, clipped to the position limits.

        Parameters
        ----------
        position_rad : numpy.ndarray
            Per-surface positions, rad.
        """
        start = np.minimum(np.maximum(position_rad, self.min_rad), self.max_rad).tolist()
        self.lag_state_rad = list(start)
        self.position_rad = list(start)

    def hold(self, mask: np.ndarray, position_rad: np.ndarray) -> None:
        """Force the surfaces in ``mask`` to ``position_rad`` (held surfaces).

        Parameters
        ----------
        mask : numpy.ndarray of bool
            Per surface, True for the surfaces to hold.
        position_rad : numpy.ndarray
            Per-surface positions, rad (not clipped); only the masked ones are used.
        """
        for i in np.flatnonzero(mask).tolist():
            value = float(position_rad[i])
            self.lag_state_rad[i] = value
            self.position_rad[i] = value

    def advance(self, cmd_rad: Sequence[float]) -> list[float]:
        """Run one frame with commands ``cmd_rad``; return the mean position over it.

        Parameters
        ----------
        cmd_rad : sequence of float
            Commands, one per surface (a list is fastest; an array is accepted).

        Returns
        -------
        list of float
            Expected achieved positions ``delta_hat`` for the frame (rad).
        """
        if isinstance(cmd_rad, np.ndarray):
            cmd_rad = cmd_rad.tolist()
        lag_state: list[float] = []
        position: list[float] = []
        mean: list[float] = []
        for cmd, lag, start, (decay, step) in zip(
            cmd_rad, self.lag_state_rad, self.position_rad, self._coefficients, strict=True
        ):
            lag = (lag - cmd) * decay + cmd
            move = lag - start
            # rate limit (step > 0): the same as min(max(move, -step), step)
            if move > step:
                move = step
            elif move < -step:
                move = -step
            lag_state.append(lag)
            # commands and the starting state are inside the position limits, and so then
            # is every lag output and every rate-limited step towards it: no position clip
            position.append(start + move)
            mean.append(move * 0.5 + start)
        self.lag_state_rad = lag_state
        self.position_rad = position
        return mean


def hedge_radps2(
    m_alloc_radps2: Sequence[float], b_matrix: np.ndarray, achieved_rad: Sequence[float]
) -> tuple[float, float, float]:
    """``v_h = M_alloc - B delta_hat``: the demand the positions ``delta_hat`` do not meet.

    With the actuator model's expected positions it is the hedge; with the allocated
    commands it is the allocation's unmet demand (non-zero only when saturated).

    Parameters
    ----------
    m_alloc_radps2 : sequence of 3 float
        Demanded pseudo-moment, rad/s^2.
    b_matrix : numpy.ndarray
        3 x n effectiveness ``I^-1 G(P)`` of the surfaces in ``achieved_rad``.
    achieved_rad : sequence of float
        Expected achieved positions (n).

    Returns
    -------
    tuple of 3 float
        Hedge, rad/s^2.
    """
    achieved = (b_matrix @ np.array(achieved_rad)).tolist()
    return (
        m_alloc_radps2[0] - achieved[0],
        m_alloc_radps2[1] - achieved[1],
        m_alloc_radps2[2] - achieved[2],
    )
