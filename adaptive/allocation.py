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

Solvers. The QP is strictly convex (``B^T B + lambda W^2`` is positive definite), so its
minimiser is unique and every correct solver returns it, to rounding. The default,
``"active-set"``, is a primal active-set method compiled with the rest of the law
(:func:`adaptive.kernels.box_qp`; Harkegard's active-set allocation, IEEE CDC 2002): about
1 us for the six surfaces, inside the controller's compiled frame. ``"daqp"`` calls daqp
through its own Python API (about 4 us), any other name a solver qpsolvers knows through
``qpsolvers.solve_qp``; ``via_qpsolvers`` routes daqp (and the default) through
``qpsolvers.solve_qp`` too. The tests check the compiled solver against daqp and qpsolvers
on random, saturated and degenerate problems. For the full surface set
:meth:`Allocator.solve_scaled` (what the controller's frame does when no surface is held)
first evaluates the exact unconstrained minimiser from a precomputed eigen-decomposition; when
it is within the frame's bounds it *is* the QP's solution, and no solver runs.

Fallback, never an exception: if the solver fails or reports anything but a solution, the
answer is the weighted pseudo-inverse solution clipped to the bounds; if even that cannot be
computed, the ``hold`` vector clipped to the bounds.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator, Sequence

import numpy as np

from adaptive import kernels
from adaptive.config import ACTIVE_SET

_QP_OK_FLAGS = (1, 2)  # daqp: optimal, soft-optimal


class SolverChoices(Sequence[str]):
    """The values a law's ``qp_solver`` parameter may take: its default and every solver
    qpsolvers finds, sorted; found the first time they are listed.

    qpsolvers imports each solver package it knows of, and ``scipy.sparse`` with its
    ``scipy.linalg``, to find them (about 0.3 s of CPU with a fresh scipy): a law's module
    would pay that at import for a list read only when a card or a ground station names a
    solver other than the default (:meth:`__contains__` knows the default without it).

    Parameters
    ----------
    default : str
        The law's default solver, always one of the choices.
    """

    def __init__(self, default: str) -> None:
        self.default = default

    @functools.cached_property
    def _names(self) -> tuple[str, ...]:
        # start-up time: qpsolvers loads every solver it finds; only to list them
        import qpsolvers  # noqa: PLC0415

        return tuple(sorted({self.default, *qpsolvers.available_solvers}))

    def __getitem__(self, index: int) -> str:  # type: ignore[override]
        return self._names[index]

    def __len__(self) -> int:
        return len(self._names)

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __contains__(self, value: object) -> bool:
        return value == self.default or value in self._names

    def __bool__(self) -> bool:
        return True

    def __repr__(self) -> str:
        return repr(self._names)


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
    previous = np.asarray(previous_cmd_rad, dtype=float)
    lower, upper = np.empty_like(previous), np.empty_like(previous)
    kernels.frame_bounds_into(previous, np.asarray(min_rad, dtype=float),
                              np.asarray(max_rad, dtype=float),
                              np.asarray(step_rad, dtype=float), lower, upper)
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
        :data:`ACTIVE_SET` (compiled, the default), ``"daqp"`` or any solver name
        qpsolvers knows.
    via_qpsolvers : bool
        Use ``qpsolvers.solve_qp`` (with daqp for :data:`ACTIVE_SET` and ``"daqp"``; slower;
        for cross-checks).

    Raises
    ------
    ValueError
        When a weight or the gain is not positive, or the solver is not available.
    """

    def __init__(
        self,
        effort_weights: np.ndarray,
        effort_gain: float,
        solver: str = ACTIVE_SET,
        via_qpsolvers: bool = False,
    ) -> None:
        weights = np.asarray(effort_weights, dtype=float)
        if weights.ndim != 1 or np.any(weights <= 0.0) or not effort_gain > 0.0:
            raise ValueError("allocation effort weights and gain must be positive")
        self.effort_weights = weights
        self.effort_gain = effort_gain
        #: (n,) lambda W^2, the diagonal of the effort term.
        self.regularization = effort_gain * weights * weights
        self.solver = solver
        #: Whether the QP is solved by the compiled solver (in the controller's frame too).
        self.compiled = solver == ACTIVE_SET and not via_qpsolvers
        self._direct = solver == "daqp" and not via_qpsolvers
        if self._direct:
            # start-up time: the QP solver's package only for a law that solves with it
            import daqp  # noqa: PLC0415

            self._daqp_solve = daqp.solve
        elif not self.compiled:
            # start-up time: qpsolvers loads every solver it finds; only for a law that asks
            import qpsolvers  # noqa: PLC0415

            self._qpsolvers_name = "daqp" if solver == ACTIVE_SET else solver
            if self._qpsolvers_name not in qpsolvers.available_solvers:
                raise ValueError(
                    f"QP solver {solver!r} is not available; have {ACTIVE_SET!r} and "
                    f"{qpsolvers.available_solvers}"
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
        r_inv_sqrt = 1.0 / np.sqrt(self.regularization)
        g = (r_inv_sqrt[:, None] * (b0.T @ b0)) * r_inv_sqrt[None, :]
        eigenvalues, vectors = np.linalg.eigh(0.5 * (g + g.T))
        keep = eigenvalues > 1e-12 * max(float(eigenvalues.max()), 1e-300)
        vectors = vectors[:, keep]
        #: (k,) the eigenvalues l > 0; (n, k) R^-1/2 V; (k, 3) V^T R^-1/2 B0^T.
        self.modes = np.ascontiguousarray(eigenvalues[keep], dtype=float)
        self.lift = np.ascontiguousarray(r_inv_sqrt[:, None] * vectors)
        self.project = np.ascontiguousarray((vectors.T * r_inv_sqrt[None, :]) @ b0.T)
        #: (3, n) position minimum, maximum and largest step in one frame per column.
        self.limits = np.array([min_rad, max_rad, step_rad], dtype=float)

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
        previous_cmd = np.array(previous_rad, dtype=float)
        lower, upper = frame_bounds(previous_cmd, *self.limits)
        x = self.unconstrained(moment_radps2, scale)
        if kernels.within(x, lower, upper):
            return x.tolist(), False, False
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
        out = np.empty(self.lift.shape[0])
        kernels.unconstrained_into(self.project, self.lift, self.modes,
                                   np.asarray(moment_radps2, dtype=float), float(scale), out)
        return out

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
            deflection is held at a bound by the solution (for the compiled solver and
            daqp: a bound in the final active set, i.e. it limits the answer).
        """
        n = b_matrix.shape[1]
        if n == 0:
            return np.zeros(0), False, False
        lower_rad = np.asarray(lower_rad, dtype=float)
        upper_rad = np.asarray(upper_rad, dtype=float)
        regularization = self.regularization if columns is None else self.regularization[columns]
        try:
            hessian, linear = np.empty((n, n)), np.empty(n)
            kernels.qp_terms(np.ascontiguousarray(b_matrix, dtype=float),
                             np.asarray(moment_radps2, dtype=float),
                             np.ascontiguousarray(regularization), hessian, linear)
            if self.compiled:
                x = np.empty(n)
                held = kernels.box_qp(hessian, linear, lower_rad, upper_rad, x,
                                      np.empty(n, dtype=np.int64), np.empty((n + 3, n)))
                if held != kernels.QP_FAILED:
                    return x, False, held > 0
            elif self._direct:
                a_empty, sense = self._empty_constraints(n)
                x, cost, flag, info = self._daqp_solve(
                    hessian, linear, a_empty, upper_rad, lower_rad, sense
                )
                if flag in _QP_OK_FLAGS and math.isfinite(cost):
                    x = np.minimum(np.maximum(x, lower_rad), upper_rad)
                    return x, False, bool(info["lam"].any())
            else:
                x = self._solve_qp(hessian, linear, lb=lower_rad, ub=upper_rad,
                                   solver=self._qpsolvers_name)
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
