"""Actuator model and pseudo-control hedge."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive.allocation import Allocator, frame_bounds
from adaptive.hedging import ActuatorModel, hedge_radps2
from adaptive.inversion import Inversion
from adaptive.types import CONTROLLED_SURFACES

DT_S = 0.01


@pytest.fixture
def parts(model):
    lim = [model.limits[s] for s in CONTROLLED_SURFACES]
    arrays = [np.array([getattr(x, f) for x in lim]) for f in
              ("min_rad", "max_rad", "rate_radps", "lag_radps")]  # fmt: skip
    b = Inversion(model, CONTROLLED_SURFACES).effectiveness_radps2(445.0)
    return b, arrays


def test_actuator_model_lag_and_rate_limit(parts) -> None:
    _, (lo, hi, rate, lag) = parts
    act = ActuatorModel(lo, hi, rate, lag, DT_S)
    act.reset(np.zeros(6))
    small = np.full(6, 0.001)
    act.advance(small)
    np.testing.assert_allclose(act.position_rad, small * (1 - np.exp(-lag * DT_S)))
    act.reset(np.zeros(6))
    mean = act.advance(np.full(6, 0.3))  # large step: rate limited
    np.testing.assert_allclose(act.position_rad, rate * DT_S)
    np.testing.assert_allclose(mean, 0.5 * rate * DT_S)
    for _ in range(500):  # commands are within the limits (the allocator's bounds)
        act.advance(hi)
    np.testing.assert_allclose(act.position_rad, hi)


def test_hedge_zero_unsaturated_and_nonzero_saturated(parts) -> None:
    b, (lo, hi, rate, lag) = parts
    alloc = Allocator(np.ones(6), 1e-3)
    act = ActuatorModel(lo, hi, rate, lag, DT_S)
    act.reset(np.zeros(6))
    previous = np.zeros(6)

    def frame(m: np.ndarray) -> np.ndarray:
        nonlocal previous
        lower, upper = frame_bounds(previous, lo, hi, rate * DT_S)
        x, _, _ = alloc.solve(b, m, lower, upper, previous)
        previous = x
        return np.array(hedge_radps2(m, b, act.advance(x)))

    small = np.array([0.3, -0.2, 0.05])
    for _ in range(300):  # held demand, actuators settled, nothing at a limit
        h = frame(small)
    np.testing.assert_allclose(h, 0.0, atol=1e-4)
    big = np.array([40.0, 0.0, 0.0])  # far beyond roll authority
    for _ in range(300):
        h = frame(big)
    assert h[0] > 10.0
    # the hedge is the demand minus what the (modelled) positions deliver
    np.testing.assert_allclose(h, big - b @ act.position_rad, atol=1e-9)
    # the lag transient alone is hedged too (positive demand step: positive hedge)
    act.reset(np.zeros(6))
    previous = np.zeros(6)
    h = frame(small)
    assert h[0] > 0.5 * small[0]
    assert all(math.isfinite(x) for x in h)
