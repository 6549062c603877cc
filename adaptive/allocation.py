"""Constrained control allocation (paper Sec. V.C) as a small box-constrained QP.

Each frame solves::

    min_delta  ||B delta - m||^2 + lambda ||W delta||^2
    s.t.       lb <= delta <= ub

with ``B = I^-1 G(P)`` (rad/s^2 per rad), ``m`` the moment to allocate (rad/s^2), ``W`` a
diagonal of per-surface effort weights and ``lambda`` small: the effort term only picks the
least-effort (about zero deflection) solution from the null space of ``B`` so the answer is
unique; when nothing saturates the result is the weighted pseudo-inverse answer
``W^-1 (B W^-1)^+ m`` to within ``lambda`` (see the tests). ``lb, ub`` are the tighter of
the position limits and the per-frame rate limits around the previous command
(:func:`frame_bounds`).

Solvers: daqp is called through its own Python API by default (about 4 us a solve, against
about 13 us through ``qpsolvers.solve_qp``); any solver qpsolvers knows can be selected.
For the full surface set :meth:`Allocator.solve_scaled` (what the controller calls when no
surface is held) first evaluates the exact unconstrained minimiser from a precomputed
eigen-decomposition (about 4 us, no solver call); when it is within the frame's bounds it
*is* the QP's solution, otherwise the QP is solved.

Fallback, never an exception: if the solver fails or reports anything but a solution, the
answer is the weighted pseudo-inverse solution clipped to the bounds; if even that cannot be
computed, the ``hold`` vector clipped to the bounds.
"""

from __future__ import annotations

import math

import numpy as np

_QP_OK_FLAGS = (1, 2)  # daqp: optimal, soft-optimal
_AT_BOUND_TOL_RAD = 1e-7


def frame_bounds(
    previous_cmd_rad: np.ndarray,
    min_rad: np.ndarray,
    max_rad: np.ndarray,
    step_rad: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The tighter of position limits and per-frame rate limits around the previous command.

    Parameters
    ----------
    previous_cmd_rad : numpy.ndarray
        Previous commands, assumed within the position limits.
    min_rad, max_rad : numpy.ndarray
        Position limits.
    step_rad : numpy.ndarray
        Largest change in one frame, rate limit times frame length.

    Returns
    -------
    tuple of numpy.ndarray
        Lower and upper bounds, ``lb <= ub`` whenever the previous command is within limits.
    """
    lower = np.maximum(min_rad, previous_cmd_rad - step_rad)
    upper = np.minimum(max_rad, previous_cmd_rad + step_rad)
    return lower, upper


def at_bounds(x: np.ndarray, lower_rad: np.ndarray, upper_rad: np.ndarray) -> bool:
    """Whether any element of ``x`` is within 1e-7 rad of its bound.

    Parameters
    ----------
    x : numpy.ndarray
        Deflections, rad.
    lower_rad, upper_rad : numpy.ndarray
        Their lower and upper bounds, rad.

    Returns
    -------
    bool
    """
    return bool(
        np.any(x <= lower_rad + _AT_BOUND_TOL_RAD) or np.any(x >= upper_rad - _AT_BOUND_TOL_RAD)
    )


def weighted_pinv_solution(
    b_matrix: np.ndarray, moment_radps2: np.ndarray, effort_weights: np.ndarray
) -> np.ndarray:
    """The minimum-``||W delta||`` least-squares answer ``W^-1 (B W^-1)^+ m``.

    Parameters
    ----------
    b_matrix : numpy.ndarray
        3 x n effectiveness.
    moment_radps2 : numpy.ndarray
        Moment to allocate, rad/s^2.
    effort_weights : numpy.ndarray
        Positive per-surface weights (the diagonal of W).

    Returns
    -------
    numpy.ndarray
        n deflections (unbounded).
    """
    w_inv = 1.0 / effort_weights
    return w_inv * (np.linalg.pinv(b_matrix * w_inv) @ moment_radps2)


class Allocator:
    """Box-constrained least-squares allocator with a defined fallback.

    Parameters
    ----------
    effort_weights : numpy.ndarray
        Diagonal of W, one positive weight per column (surface).
    effort_gain : float
        lambda, positive ((rad/s^2)^2 per (weighted rad)^2).
    solver : str
        ``"daqp"`` or any solver name qpsolvers knows.
    via_qpsolvers : bool
        Use ``qpsolvers.solve_qp`` even for daqp (slower; for checks).

    Raises
    ------
    ValueError
        When a weight or the gain is not positive, or the solver is not available.
    """

    def __init__(
        self,
        effort_weights: np.ndarray,
        effort_gain: float,
        solver: str = "daqp",
        via_qpsolvers: bool = False,
    ) -> None:
        weights = np.asarray(effort_weights, dtype=float)
        if weights.ndim != 1 or np.any(weights <= 0.0) or not effort_gain > 0.0:
            raise ValueError("allocation effort weights and gain must be positive")
        self.effort_weights = weights
        self.effort_gain = effort_gain
        self._regularization = effort_gain * weights * weights
        self._regularization_matrix = np.diag(self._regularization)
        self.solver = solver
        self._direct = solver == "daqp" and not via_qpsolvers
        if self._direct:
            import daqp

            self._daqp_solve = daqp.solve
        else:
            import qpsolvers

            if solver not in qpsolvers.available_solvers:
                raise ValueError(
                    f"QP solver {solver!r} is not available; have {qpsolvers.available_solvers}"
                )
            self._solve_qp = qpsolvers.solve_qp
        self._empty: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def prepare_unconstrained(
        self,
        b_per_unit: np.ndarray,
        min_rad: np.ndarray,
        max_rad: np.ndarray,
        step_rad: np.ndarray,
    ) -> None:
        """Prepare :meth:`solve_scaled`: the exact unconstrained answer for
        ``B = scale * b_per_unit`` and the limits of the frame bounds (:func:`frame_bounds`).

        With ``H = scale^2 H0 + R`` (``H0 = B0^T B0``, ``R = lambda W^2``) and the
        eigen-decomposition ``R^-1/2 H0 R^-1/2 = V diag(l) V^T``, the unconstrained
        minimiser is ``delta = R^-1/2 V diag(scale / (scale^2 l + 1)) V^T R^-1/2 B0^T m``;
        only the eigenvalues l > 0 contribute (the others span the null space of B0).
        :meth:`solve_scaled` returns it when it is within the bounds, which makes it the
        QP's solution too, and calls the QP otherwise.

        Parameters
        ----------
        b_per_unit : numpy.ndarray
            3 x n effectiveness per unit scale (per psf of dynamic pressure), all columns.
        min_rad, max_rad : numpy.ndarray
            Position limits of the n columns.
        step_rad : numpy.ndarray
            Largest change of each column in one frame (rate limit times frame length).
        """
        b0 = np.asarray(b_per_unit, dtype=float)
        r_inv_sqrt = 1.0 / np.sqrt(self._regularization)
        g = (r_inv_sqrt[:, None] * (b0.T @ b0)) * r_inv_sqrt[None, :]
        eigenvalues, vectors = np.linalg.eigh(0.5 * (g + g.T))
        keep = eigenvalues > 1e-12 * max(float(eigenvalues.max()), 1e-300)
        vectors = vectors[:, keep]
        self._modes = tuple(float(v) for v in eigenvalues[keep])
        self._factors = np.zeros(len(self._modes))
        self._lift = r_inv_sqrt[:, None] * vectors  # n x k
        self._project = (vectors.T * r_inv_sqrt[None, :]) @ b0.T  # k x 3
        self._min_rad = np.asarray(min_rad, dtype=float)
        self._max_rad = np.asarray(max_rad, dtype=float)
        self._step_rad = np.asarray(step_rad, dtype=float)
        # (min, max, step) per column as floats: the bounds check costs less than numpy calls
        self._frame_limits = tuple(
            zip(
                self._min_rad.tolist(),
                self._max_rad.tolist(),
                self._step_rad.tolist(),
                strict=True,
            )
        )

    def solve_scaled(
        self,
        b_matrix: np.ndarray,
        scale: float,
        moment_radps2: np.ndarray,
        previous_rad: list[float],
    ) -> tuple[list[float], bool, bool]:
        """:meth:`solve` for all columns within the frame bounds around ``previous_rad``,
        ``b_matrix = scale * b_per_unit``; fast when the unconstrained answer is within
        them (see :meth:`prepare_unconstrained`).

        Parameters
        ----------
        b_matrix : numpy.ndarray
            3 x n effectiveness, ``scale`` times the prepared ``b_per_unit``.
        scale : float
            Dynamic pressure (psf), the scale of ``b_per_unit``.
        moment_radps2 : numpy.ndarray
            Moment to allocate (3,), rad/s^2, finite.
        previous_rad : list of float
            Previous commands (within the position limits): the origin of the rate limits
            and the fallback's last resort.

        Returns
        -------
        tuple of (list of float, bool, bool)
            As :meth:`solve`, the deflections as a list.
        """
        x = self.unconstrained(moment_radps2, scale).tolist()
        limits = zip(x, previous_rad, self._frame_limits, strict=True)
        for value, previous, (lo, hi, step) in limits:
            # lower = max(lo, previous - step), upper = min(hi, previous + step)
            below = previous - step
            above = previous + step
            if not (
                value >= (lo if lo >= below else below) and value <= (hi if hi <= above else above)
            ):
                break
        else:
            return x, False, False
        previous_cmd = np.array(previous_rad)
        lower, upper = frame_bounds(previous_cmd, self._min_rad, self._max_rad, self._step_rad)
        solution, fallback, saturated = self.solve(
            b_matrix, moment_radps2, lower, upper, previous_cmd
        )
        return solution.tolist(), fallback, saturated

    def unconstrained(self, moment_radps2: np.ndarray, scale: float) -> np.ndarray:
        """The exact unconstrained minimiser for ``B = scale * b_per_unit`` (no bounds).

        Parameters
        ----------
        moment_radps2 : numpy.ndarray
            Moment to allocate (3,), rad/s^2.
        scale : float
            The scale of :meth:`prepare_unconstrained` (dynamic pressure, psf).

        Returns
        -------
        numpy.ndarray
            n deflections; within the bounds of a frame it is the QP's answer.
        """
        project = self._project @ moment_radps2
        factors = self._factors
        for i, mode in enumerate(self._modes):
            factors[i] = scale / (scale * scale * mode + 1.0)
        project *= factors
        return self._lift @ project

    def _empty_constraints(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        if n not in self._empty:
            self._empty[n] = (np.zeros((0, n)), np.zeros(n, dtype=np.intc))
        return self._empty[n]

    def solve(
        self,
        b_matrix: np.ndarray,
        moment_radps2: np.ndarray,
        lower_rad: np.ndarray,
        upper_rad: np.ndarray,
        hold_rad: np.ndarray,
        columns: np.ndarray | None = None,
    ) -> tuple[np.ndarray, bool, bool]:
        """Allocate ``moment_radps2`` over the columns of ``b_matrix`` within the bounds.

        Parameters
        ----------
        b_matrix : numpy.ndarray
            3 x n effectiveness (only the surfaces in the problem).
        moment_radps2 : numpy.ndarray
            Moment to allocate (3,), rad/s^2, finite.
        lower_rad, upper_rad : numpy.ndarray
            Bounds (n,), ``lower <= upper``.
        hold_rad : numpy.ndarray
            Last-resort answer (n,), clipped to the bounds.
        columns : numpy.ndarray, optional
            Indices of the columns in the problem into the weight vector (all by default).

        Returns
        -------
        tuple of (numpy.ndarray, bool, bool)
            Deflections within the bounds; whether the fallback was used; whether any
            deflection is at a bound (for daqp: a bound is active with a non-zero
            multiplier, i.e. it limits the answer).
        """
        n = b_matrix.shape[1]
        if n == 0:
            return np.zeros(0), False, False
        if columns is None:
            regularization = self._regularization_matrix
        else:
            regularization = np.diag(self._regularization[columns])
        hessian = b_matrix.T @ b_matrix
        hessian += regularization
        linear = moment_radps2 @ b_matrix
        np.negative(linear, out=linear)
        try:
            if self._direct:
                a_empty, sense = self._empty_constraints(n)
                x, cost, flag, info = self._daqp_solve(
                    hessian, linear, a_empty, upper_rad, lower_rad, sense
                )
                if flag in _QP_OK_FLAGS and math.isfinite(cost):
                    x = np.minimum(np.maximum(x, lower_rad), upper_rad)
                    return x, False, bool(info["lam"].any())
            else:
                x = self._solve_qp(hessian, linear, lb=lower_rad, ub=upper_rad, solver=self.solver)
                if x is not None and np.all(np.isfinite(x)):
                    x = np.minimum(np.maximum(x, lower_rad), upper_rad)
                    return x, False, at_bounds(x, lower_rad, upper_rad)
        except Exception:  # noqa: BLE001 - any solver failure goes to the fallback
            pass
        weights = self.effort_weights if columns is None else self.effort_weights[columns]
        x, _ = self.fallback(b_matrix, moment_radps2, lower_rad, upper_rad, hold_rad, weights)
        return x, True, at_bounds(x, lower_rad, upper_rad)

    @staticmethod
    def fallback(
        b_matrix: np.ndarray,
        moment_radps2: np.ndarray,
        lower_rad: np.ndarray,
        upper_rad: np.ndarray,
        hold_rad: np.ndarray,
        effort_weights: np.ndarray,
    ) -> tuple[np.ndarray, bool]:
        """Clipped weighted pseudo-inverse answer, or the clipped hold vector.

        The hold vector is used when the pseudo-inverse fails or is not finite.

        Parameters
        ----------
        b_matrix : numpy.ndarray
            (3, n) control effectiveness, rad/s^2 per rad.
        moment_radps2 : numpy.ndarray
            (3,) angular acceleration asked for, rad/s^2.
        lower_rad, upper_rad : numpy.ndarray
            (n,) deflection bounds, rad.
        hold_rad : numpy.ndarray
            (n,) deflections to fall back to, rad.
        effort_weights : numpy.ndarray
            (n,) effort weights of the pseudo-inverse.

        Returns
        -------
        tuple of (numpy.ndarray, bool)
            Deflections within the bounds and True (the fallback flag).
        """
        try:
            x = weighted_pinv_solution(b_matrix, moment_radps2, effort_weights)
            if not np.all(np.isfinite(x)):
                x = hold_rad
        except (np.linalg.LinAlgError, ValueError, FloatingPointError):
            x = hold_rad
        return np.minimum(np.maximum(x, lower_rad), upper_rad), True
