"""The adaptive rate controller: DI + PI + allocation + hedging + RBF networks.

One frame (:meth:`Controller.step`)::

    e2 = w - w_ref,  e1 = integral(e2)                  (error convention of eq. 53)
    nu = w_ref'(unhedged) - Kp e2 - Ki e1 - Delta_hat  (eq. 57)
    M_alloc = nu - I^-1 (M_aero - w x I w)              (Sec. V.C, rad/s^2)
    delta = argmin ||I^-1 G delta - M_alloc||^2 + small effort, within position/rate limits
    v_h = M_alloc - I^-1 G delta_hat                    (delta_hat: actuator-model positions)
    w_ref advances with w_ref' - v_h; the integrator with e2 (conditional while saturated)

Modes: ``"di"`` (no network), ``"di+rbf"`` (fixed 36-node network per axis), ``"di+sorbfn"``
(self-organizing network per axis). Every tunable is a field of :class:`ControllerConfig`.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence

import numpy as np

from adaptive import kernels
from adaptive.allocation import Allocator
from adaptive.config import MODES, ControllerConfig, check_fields, steps
from adaptive.hedging import ActuatorModel
from adaptive.inversion import Inversion, scaled_model
from adaptive.pi import PIChannels, lyapunov_matrix
from adaptive.rbf import RBFNetworks
from adaptive.reference import ReferenceModels
from adaptive.types import (
    CONTROLLED_SURFACES,
    ControlOutput,
    Measurements,
    OnboardModel,
    RateCommand,
)


class Controller:
    """The adaptive rate controller of the paper.

    Its parts (:class:`~adaptive.reference.ReferenceModels`,
    :class:`~adaptive.pi.PIChannels`, :class:`~adaptive.rbf.RBFNetworks`,
    :class:`~adaptive.inversion.Inversion`, :class:`~adaptive.allocation.Allocator`,
    :class:`~adaptive.hedging.ActuatorModel`) hold the state in numpy arrays, views into
    three buffers the controller packs them in; a frame is
    :func:`adaptive.kernels.paper_frame_packed` on those buffers, one compiled call. A QP solver
    other than the compiled one, and the allocation's fallback, run in Python between the
    frame's two halves.

    Parameters
    ----------
    model : OnboardModel
        Onboard model (the harness builds it from the derivative table).
    config : ControllerConfig
        Tunables and mode.
    """

    def __init__(self, model: OnboardModel, config: ControllerConfig) -> None:
        self.model = model
        self._n = len(CONTROLLED_SURFACES)
        # surfaces the onboard model does not allocate are held at their measured positions
        self._available = np.array([name in model.surfaces for name in CONTROLLED_SURFACES])
        lim = [model.limits.get(name) for name in CONTROLLED_SURFACES]
        big = 1e3
        self._min_rad = np.array([-big if x is None else x.min_rad for x in lim])
        self._max_rad = np.array([big if x is None else x.max_rad for x in lim])
        self._rate_radps = np.array([big if x is None else x.rate_radps for x in lim])
        self._lag_radps = np.array([big if x is None else x.lag_radps for x in lim])
        # the frame's state beyond its parts, and its buffers
        self._started = np.zeros(1, dtype=np.bool_)
        self._previous = np.zeros(self._n)
        self._b = np.zeros((3, self._n))
        self._hessian = np.zeros((self._n, self._n))
        self._qp_state = np.zeros(self._n, dtype=np.int64)
        self._qp_work = np.zeros((self._n + 3, self._n))
        self._work = np.zeros((kernels.WORK_ROWS, self._n))
        self._axes = np.zeros((kernels.AXES_ROWS, 3))
        self._out = np.zeros(kernels.FRAME_SIZE)
        self._inputs = np.zeros(kernels.INPUT_SIZE)
        self._bind_frame()
        self._pending: ControllerConfig | None = None
        self._configure(config, keep_state=False)
        self.reset()

    # --- public ------------------------------------------------------------------------
    @property
    def config(self) -> ControllerConfig:
        """The configuration in force."""
        return self._config

    @property
    def next_config(self) -> ControllerConfig:
        """The configuration of the next step: the one given last to :meth:`reconfigure`,
        or the one in force."""
        return self._pending if self._pending is not None else self._config

    @property
    def networks(self) -> RBFNetworks | None:
        """The networks (None in mode ``di``): node counts, centers, weights, outputs."""
        return self._networks

    def reset(self, *, keep_networks: bool = False) -> None:
        """Forget all state: references, integrators, networks, actuator model, commands.

        Parameters
        ----------
        keep_networks : bool
            Keep the networks' nodes and weights (a law whose learning is carried to another
            operating point, e.g. for a linear analysis with the networks frozen).
        """
        self._started[0] = False
        self._pi.reset()
        if self._networks is not None and not keep_networks:
            self._networks.reset()
        self._previous[:] = 0.0

    @property
    def _previous_cmd(self) -> np.ndarray:
        """Previous commands (the origin of this frame's rate limits), a copy."""
        return self._previous.copy()

    def reconfigure(self, config: ControllerConfig) -> None:
        """Use ``config`` from the next step on.

        References, integrators, actuator model and commands carry over. The networks keep
        their nodes and weights and take the new learning parameters (gamma, error bound,
        Na, Nd, prune floor, initial-weight gain); they restart (empty SORBFN, zero-weight
        fixed grid) when the mode, dt, sigma, node cap or the fixed grid changes.

        Parameters
        ----------
        config : ControllerConfig
            The new configuration; validated now.

        Raises
        ------
        ValueError
            Now, not in the next step, if the configuration cannot be used with this
            onboard model (unknown derivative key, unavailable QP solver, ...).
        """
        validate_config(self.model, config)
        self._pending = config

    # --- configuration -----------------------------------------------------------------
    def _configure(self, config: ControllerConfig, keep_state: bool) -> None:
        old = getattr(self, "_config", None)
        self._config = config
        dt = config.dt_s
        self._inversion = _build_inversion(self.model, config)
        old_references = self._references if keep_state else None
        self._references = _build_references(config)
        if old_references is not None:
            self._references.copy_state(old_references)
        integral = self._pi.integral_rad.copy() if keep_state else np.zeros(3)
        self._pi = _build_pi(config)
        self._pi.integral_rad[:] = integral
        gains = zip(config.kp_1ps, config.ki_1ps2, strict=True)
        p_matrices = [lyapunov_matrix(kp, ki) for kp, ki in gains]
        self._p_entries = np.array([(p[0, 0], p[0, 1], p[1, 1]) for p in p_matrices])
        self._step_rad = self._rate_radps * dt
        self._allocator = _build_allocator(config)
        self._allocator.prepare_unconstrained(
            self._inversion.effectiveness_radps2(1.0), self._min_rad, self._max_rad, self._step_rad
        )
        actuator_state = self._actuators.state.copy() if keep_state else None
        self._actuators = ActuatorModel(
            self._min_rad, self._max_rad, self._rate_radps, self._lag_radps, dt
        )
        if actuator_state is not None:
            self._actuators.state[:] = actuator_state
        if not keep_state or _network_structure_changed(old, config):
            self._networks = _build_networks(config)
        elif self._networks is not None:
            _retune_networks(self._networks, config)
        self._frame_arguments = self._gather_arguments()

    def _gather_arguments(self) -> tuple[tuple, tuple]:
        """Pack the frame's arrays (:data:`adaptive.kernels.FRAME_ARRAYS`, each read from its
        owner) into three buffers (:func:`adaptive.kernels.pack_arrays`) and put the packed
        views back into the owners, so the parts work on them; the arguments after
        ``inputs`` of :func:`adaptive.kernels.paper_frame_packed` and of
        :func:`adaptive.kernels.paper_frame_end_packed`, in their order."""
        declared = kernels.FRAME_ARRAYS
        arrays = tuple(self._frame_array(array) for array in declared)
        packed, views = kernels.pack_arrays(arrays)
        # from here on every part works on its view: what the compiled frame changes in the
        # buffers is what the parts see, and the other way round
        for array, view in zip(declared, views, strict=True):
            owner, _, attribute = array.owner.rpartition(".")
            part = self._frame_owner(owner)
            if part is not _NO_NETWORKS:
                setattr(part, attribute, view)
        all_allocated = bool(self._available.all())
        dt_s = float(self._config.dt_s)
        frame = (*packed, self._networks is not None, all_allocated, self._allocator.compiled,
                 dt_s)
        end = (*packed, all_allocated, dt_s)
        return frame, end

    def _frame_owner(self, owner: str) -> object:
        """The object holding a frame array (the controller, or a part: ``owner`` is the
        attribute path of :attr:`adaptive.kernels.FrameArray.owner` without its last
        name); the networks' stand-in in mode ``di``."""
        part: object = self
        for name in owner.split(".") if owner else ():
            part = getattr(part, name)
        return _NO_NETWORKS if part is None else part

    def _frame_array(self, array: kernels.FrameArray) -> np.ndarray:
        """The array a row of :data:`adaptive.kernels.FRAME_ARRAYS` declares, from its
        owner (RuntimeError, a defect of the program, when its dtype or dimensions are not
        the declared ones)."""
        owner, _, attribute = array.owner.rpartition(".")
        value = getattr(self._frame_owner(owner), attribute)
        if not (isinstance(value, np.ndarray) and value.dtype == array.dtype
                and value.ndim == array.ndim):
            raise RuntimeError(f"the frame array {array.name} ({array.owner}) is not a "
                               f"{array.ndim}-dimensional array of {np.dtype(array.dtype)}")
        return value

    def _bind_frame(self) -> None:
        """How a frame writes its inputs: packed as doubles straight into the inputs array
        (cheaper than numpy's conversion of a sequence, the same float64 values); and how it
        calls the compiled frame: through numba's dispatcher the first time, which compiles
        or loads it, then straight (:meth:`_first_frame`)."""
        self._inputs_format = struct.Struct(f"{kernels.INPUT_SIZE}d")
        self._inputs_bytes = memoryview(self._inputs).cast("B")
        self._frame_call: Callable[..., int] = self._first_frame

    def _first_frame(self, inputs: np.ndarray, *frame: object) -> int:
        """:func:`adaptive.kernels.paper_frame_packed` through its dispatcher, and its
        compiled function for these arguments' types bound for the next frames
        (:func:`adaptive.kernels.undispatched`: the same machine code, without resolving
        the arguments' types at every call)."""
        status = kernels.paper_frame_packed(inputs, *frame)
        self._frame_call = kernels.undispatched(kernels.paper_frame_packed, (inputs, *frame))
        return status

    def __getstate__(self) -> dict:
        """The state to copy (``copy.deepcopy``, pickle): all but the frame's bindings."""
        state = dict(self.__dict__)
        del state["_inputs_format"], state["_inputs_bytes"], state["_frame_call"]
        return state

    def __setstate__(self, state: dict) -> None:
        """A copy (``copy.deepcopy``, pickle) packs its own arrays: a copied view is an array
        of its own, no longer a view into the copied buffers."""
        self.__dict__.update(state)
        self._bind_frame()
        self._frame_arguments = self._gather_arguments()

    # --- one frame ---------------------------------------------------------------------
    def step(self, meas: Measurements, cmd: RateCommand) -> ControlOutput:
        """Run one frame.

        Parameters
        ----------
        meas : Measurements
            Sensors and surface positions of this frame.
        cmd : RateCommand
            Pilot rate commands.

        Returns
        -------
        ControlOutput
            Surface commands and the internals worth recording. With non-finite
            measurements the previous commands are held, no state changes, and
            ``alloc_fallback`` is True.
        """
        v = self.frame(meas, cmd)
        n, ref, err, hedge, net, nodes = (self._n, kernels.REF, kernels.ERR, kernels.HEDGE,
                                          kernels.NET, kernels.NODES)  # fmt: skip
        return ControlOutput(
            tuple(v[:n]), tuple(v[ref:ref + 3]), tuple(v[err:err + 3]),
            tuple(v[hedge:hedge + 3]), tuple(v[net:net + 3]),
            tuple(int(c) for c in v[nodes:nodes + 3]), bool(v[kernels.SATURATED]),
            bool(v[kernels.CAP]), bool(v[kernels.FALLBACK]),
        )  # fmt: skip

    def frame(self, meas: Measurements, cmd: RateCommand) -> list[float]:
        """Run one frame; its results as one list, the fast form of :meth:`step`.

        Parameters
        ----------
        meas : Measurements
            Sensors and surface positions of this frame.
        cmd : RateCommand
            Pilot rate commands.

        Returns
        -------
        list of float
            The 6 surface commands, then the internals in
            :data:`adaptive.paper_law.INTERNALS` order (counts and flags as floats).
        """
        return self.frame_values(meas.p_radps, meas.q_radps, meas.r_radps, meas.alpha_rad,
                                 meas.beta_rad, meas.vtrue_fps, meas.qbar_psf, meas.mach,
                                 meas.surface_pos_rad, cmd.p_radps, cmd.q_radps, cmd.r_radps)

    def frame_values(self, p_radps: float, q_radps: float, r_radps: float, alpha_rad: float,
                     beta_rad: float, vtrue_fps: float, qbar_psf: float, mach: float,
                     surface_pos_rad: Sequence[float], p_cmd_radps: float,
                     q_cmd_radps: float, r_cmd_radps: float) -> list[float]:
        """:meth:`frame` on plain values: the fields of :class:`Measurements` but the time
        and those of :class:`RateCommand` (the signature of
        :meth:`adaptive.law.ValuesLaw.step_values`).

        Parameters
        ----------
        p_radps, q_radps, r_radps : float
            Measured body rates, rad/s.
        alpha_rad, beta_rad : float
            Angle of attack and sideslip, rad.
        vtrue_fps : float
            True airspeed, ft/s.
        qbar_psf : float
            Dynamic pressure, lbf/ft^2.
        mach : float
            Mach number (not used by the law).
        surface_pos_rad : sequence of float
            Positions of all surfaces, ``SURFACES`` order, rad.
        p_cmd_radps, q_cmd_radps, r_cmd_radps : float
            Pilot rate commands, rad/s.

        Returns
        -------
        list of float
            As :meth:`frame`.
        """
        if self._pending is not None:
            self._configure(self._pending, keep_state=True)
            self._pending = None
        inputs = self._inputs
        self._inputs_format.pack_into(
            self._inputs_bytes, 0, p_radps, q_radps, r_radps, p_cmd_radps, q_cmd_radps,
            r_cmd_radps, alpha_rad, beta_rad, vtrue_fps, qbar_psf, *surface_pos_rad)
        frame, end = self._frame_arguments
        status = self._frame_call(inputs, *frame)
        if status == kernels.HOLD:
            return self._hold_values(inputs)
        if status == kernels.ALLOCATE_IN_PYTHON:
            self._allocate_in_python(inputs)
            kernels.paper_frame_end_packed(inputs, *end)
        return self._out.tolist()

    def _allocate_in_python(self, inputs: np.ndarray) -> None:
        """Allocate the problem the frame's first half left (another solver than the
        compiled one, held surfaces, or a compiled solve that failed: then the fallback)."""
        b, m_alloc = self._b, self._axes[kernels.M_ALLOC]
        lower, upper = self._work[kernels.LOWER], self._work[kernels.UPPER]
        positions = inputs[kernels.POSITIONS:kernels.POSITIONS + self._n]
        columns = np.flatnonzero(self._available)
        held = ~self._available
        demand = m_alloc - b[:, held] @ positions[held]  # held surfaces at their positions
        solution, fallback, saturated = self._allocator.solve(
            b[:, columns], demand, lower[columns], upper[columns], self._previous[columns],
            None if columns.size == self._n else columns)
        cmd = self._out[kernels.CMD:kernels.CMD + self._n]
        cmd[:] = positions
        cmd[columns] = solution
        self._out[kernels.SATURATED] = float(saturated)
        self._out[kernels.FALLBACK] = float(fallback)

    def _hold_values(self, inputs: np.ndarray) -> list[float]:
        """The frame's results for non-finite inputs: commands held, nothing changed."""
        positions = inputs[kernels.POSITIONS:kernels.POSITIONS + self._n]
        finite = np.where(np.isfinite(positions), positions, 0.0)
        started = bool(self._started[0])
        command = self._previous.copy() if started else finite
        held = ~self._available
        command[held] = np.where(np.isfinite(positions), positions, command)[held]
        counts = self._networks.node_counts() if self._networks is not None else (0, 0, 0)
        refs = self._references.rates_radps() if started else (0.0, 0.0, 0.0)
        return [*command.tolist(), *refs, *(0.0,) * 9, *map(float, counts), 0.0, 0.0, 1.0]


#: Stand-in for the network arrays of :data:`adaptive.kernels.FRAME_ARRAYS` in mode ``di``
#: (packed, never read; its arrays are not replaced by the packed views).
_NO_NETWORKS = RBFNetworks.self_organizing_networks(3, 3, sigma=1.0, gamma=1.0, error_bound=0.0,
                                                    dt_s=1.0, max_nodes=1)


#: Fields that change a network's structure: changing one restarts the networks.
_NETWORK_STRUCTURE_FIELDS = (
    "mode", "dt_s", "sigma_radps", "max_nodes", "fixed_half_range_radps", "fixed_grid_shape",
    "fixed_sigma_radps",
)  # fmt: skip


def _network_structure_changed(old: ControllerConfig | None, new: ControllerConfig) -> bool:
    if old is None:
        return True
    return any(getattr(old, name) != getattr(new, name) for name in _NETWORK_STRUCTURE_FIELDS)


def _retune_networks(networks: RBFNetworks, config: ControllerConfig) -> None:
    """Apply the learning parameters of ``config`` to running networks (nodes kept)."""
    fixed = config.mode == "di+rbf"
    networks.retune(
        gamma=config.fixed_gamma if fixed else config.gamma,
        error_bound=config.error_bound_radps,
        add_steps=steps(config.add_time_s, config.dt_s),
        prune_steps=steps(config.prune_time_s, config.dt_s),
        prune_floor=config.prune_floor,
        init_weight_gain_1ps=config.init_weight_gain_1ps,
        decision_filter_s=config.decision_filter_s,
    )


def validate_config(model: OnboardModel, config: ControllerConfig) -> None:
    """Check that ``Controller(model, config)`` would accept ``config``, without flying.

    Runs the field checks of :class:`ControllerConfig` (types, tuple lengths, ranges) and
    builds every part of the control law that can reject a configuration (onboard-model
    errors, QP solver, PI gains, reference models, networks), so a bad parameter is
    reported before a run starts. :class:`Controller` and :meth:`Controller.reconfigure`
    use the same checks and builders.

    Parameters
    ----------
    model : OnboardModel
        The onboard model the controller would use.
    config : ControllerConfig
        The configuration to check.

    Raises
    ------
    ValueError
        With a one-line message naming the field, for the first problem found.
    """
    check_fields(config)
    _build_inversion(model, config)
    _build_references(config)
    _build_pi(config)
    _build_allocator(config)
    _build_networks(config)


def _build_inversion(model: OnboardModel, config: ControllerConfig) -> Inversion:
    """The inversion of the onboard model with the configured errors (ValueError names
    ``onboard_scales`` for an unknown derivative key)."""
    return Inversion(scaled_model(model, config.onboard_scales), CONTROLLED_SURFACES)


def _build_references(config: ControllerConfig) -> ReferenceModels:
    return ReferenceModels(
        config.roll_tau_s,
        config.pitch_wn_radps,
        config.pitch_zeta,
        config.yaw_wn_radps,
        config.yaw_zeta,
    )


def _build_pi(config: ControllerConfig) -> PIChannels:
    return PIChannels(config.kp_1ps, config.ki_1ps2, config.integral_limit_rad)


def _build_allocator(config: ControllerConfig) -> Allocator:
    try:
        return Allocator(
            np.array(config.effort_weights),
            config.effort_gain,
            config.qp_solver,
            config.qp_via_qpsolvers,
        )
    except ValueError as exc:  # the fields are checked: what is left is the solver name
        raise ValueError(f"ControllerConfig.qp_solver: {exc}") from None


def _build_networks(config: ControllerConfig) -> RBFNetworks | None:
    if config.mode == "di":
        return None
    if config.mode == "di+rbf":
        return RBFNetworks.fixed_grid(
            3,
            config.fixed_half_range_radps,
            config.fixed_grid_shape,
            sigma=config.fixed_sigma_radps,
            gamma=config.fixed_gamma,
            error_bound=config.error_bound_radps,
            dt_s=config.dt_s,
        )
    return RBFNetworks.self_organizing_networks(
        3,
        3,
        sigma=config.sigma_radps,
        gamma=config.gamma,
        error_bound=config.error_bound_radps,
        dt_s=config.dt_s,
        max_nodes=config.max_nodes,
        add_steps=steps(config.add_time_s, config.dt_s),
        prune_steps=steps(config.prune_time_s, config.dt_s),
        prune_floor=config.prune_floor,
        init_weight_gain_1ps=config.init_weight_gain_1ps,
        decision_filter_s=config.decision_filter_s,
    )


__all__ = ["MODES", "Controller", "ControllerConfig", "validate_config"]
