"""Reference models: their responses and the effect of the hedge."""

from __future__ import annotations

import math

import pytest

from adaptive.reference import FirstOrderReference, ReferenceModels, SecondOrderReference


def test_first_order_reaches_63_percent_at_tau() -> None:
    ref = FirstOrderReference(0.4)
    ref.reset(0.0)
    for _ in range(40):  # 0.4 s at 100 Hz
        ref.advance(1.0, 0.0, 0.01)
    assert ref.rate_radps == pytest.approx(1.0 - math.exp(-1.0), abs=0.01)


def test_second_order_overshoot_matches_damping() -> None:
    ref = SecondOrderReference(4.0, 0.5)
    ref.reset(0.0)
    peak = 0.0
    for _ in range(5000):  # 5 s at 1 kHz
        ref.advance(1.0, 0.0, 0.001)
        peak = max(peak, ref.rate_radps)
    expected = 1.0 + math.exp(-math.pi * 0.5 / math.sqrt(1 - 0.25))
    assert peak == pytest.approx(expected, abs=0.01)
    assert ref.rate_radps == pytest.approx(1.0, abs=0.01)


def test_hedge_slows_the_reference() -> None:
    free = ReferenceModels(0.4, 4.0, 0.75, 2.5, 0.7)
    hedged = ReferenceModels(0.4, 4.0, 0.75, 2.5, 0.7)
    for refs in (free, hedged):
        refs.reset((0.0, 0.0, 0.0))
    for _ in range(50):
        free.advance((1.0, 1.0, 1.0), (0.0, 0.0, 0.0), 0.01)
        hedged.advance((1.0, 1.0, 1.0), (0.5, 0.5, 0.5), 0.01)
    for f, h in zip(free.rates_radps(), hedged.rates_radps(), strict=True):
        assert h < f - 0.1
    # the fed-forward acceleration is the unhedged model acceleration at the state
    assert hedged.accels_radps2((1.0, 0.0, 0.0))[0] == pytest.approx(
        (1.0 - hedged.rates_radps()[0]) / 0.4
    )


def test_bad_parameters_are_rejected() -> None:
    with pytest.raises(ValueError):
        FirstOrderReference(0.0)
    with pytest.raises(ValueError):
        SecondOrderReference(4.0, -0.1)
