"""Constrained allocation: limits, pseudo-inverse agreement, solver choice, fallback."""

from __future__ import annotations

import numpy as np
import pytest

from adaptive.allocation import Allocator, frame_bounds, weighted_pinv_solution
from adaptive.inversion import Inversion
from adaptive.types import CONTROLLED_SURFACES

QBAR_PSF = 445.0
DT_S = 0.01


@pytest.fixture
def setup(model):
    b = Inversion(model, CONTROLLED_SURFACES).effectiveness_radps2(QBAR_PSF)
    lim = [model.limits[s] for s in CONTROLLED_SURFACES]
    lo = np.array([x.min_rad for x in lim])
    hi = np.array([x.max_rad for x in lim])
    rate = np.array([x.rate_radps for x in lim])
    return b, lo, hi, rate


def test_effectiveness_magnitudes_are_f15_like(setup) -> None:
    b, *_ = setup
    # roll per rad of right aileron TED: qbar S b Cl / Ixx-ish, about -15 rad/s^2
    assert -20.0 < b[0, 1] < -10.0
    assert b[1, 2] < 0.0 and b[1, 3] < 0.0  # stabilators nose down
    assert b[2, 4] < 0.0  # rudder TEL -> nose left


def test_unsaturated_answer_is_the_weighted_pseudo_inverse(setup) -> None:
    b, lo, hi, rate = setup
    weights = np.array([1.0, 1.0, 2.0, 2.0, 1.0, 1.0])
    alloc = Allocator(weights, 1e-6)
    m = np.array([0.5, -0.3, 0.1])
    lower, upper = np.full(6, -1.0), np.full(6, 1.0)
    x, fallback, _ = alloc.solve(b, m, lower, upper, np.zeros(6))
    assert not fallback
    expected = weighted_pinv_solution(b, m, weights)
    assert np.all(np.abs(expected) < 0.5)  # really unsaturated
    np.testing.assert_allclose(b @ x, m, atol=1e-6)
    np.testing.assert_allclose(x, expected, atol=1e-5)


def test_every_limit_is_respected(setup) -> None:
    b, lo, hi, rate = setup
    alloc = Allocator(np.ones(6), 1e-3)
    rng = np.random.default_rng(3)
    previous = np.zeros(6)
    for _ in range(300):
        m = rng.normal(scale=5.0, size=3)
        lower, upper = frame_bounds(previous, lo, hi, rate * DT_S)
        x, fallback, _ = alloc.solve(b, m, lower, upper, previous)
        assert not fallback
        assert np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12)
        assert np.all(np.abs(x - previous) <= rate * DT_S + 1e-12)
        previous = x
    # a large demand ends up at position limits, with a residual
    previous = hi.copy()
    x, _, _ = alloc.solve(b, np.array([-100.0, 0, 0]), *frame_bounds(previous, lo, hi, rate * 1.0),
                       previous)  # fmt: skip
    assert np.linalg.norm(b @ x - np.array([-100.0, 0, 0])) > 50.0
    assert np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12)


def test_qpsolvers_path_agrees_with_direct_daqp(setup) -> None:
    b, lo, hi, rate = setup
    direct = Allocator(np.ones(6), 1e-3)
    routed = Allocator(np.ones(6), 1e-3, "daqp", via_qpsolvers=True)
    lower, upper = frame_bounds(np.zeros(6), lo, hi, rate * DT_S)
    m = np.array([3.0, -1.0, 0.5])
    x1, f1, _ = direct.solve(b, m, lower, upper, np.zeros(6))
    x2, f2, _ = routed.solve(b, m, lower, upper, np.zeros(6))
    assert not f1 and not f2
    np.testing.assert_allclose(x1, x2, atol=1e-7)


def test_unknown_solver_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="not available"):
        Allocator(np.ones(6), 1e-3, "no-such-solver")


def test_degenerate_and_failing_frames_fall_back_without_exceptions(setup) -> None:
    b, lo, hi, rate = setup
    alloc = Allocator(np.ones(6), 1e-3)
    lower, upper = frame_bounds(np.zeros(6), lo, hi, rate * DT_S)
    # zero effectiveness (qbar 0): defined answer within bounds
    x, _, _ = alloc.solve(np.zeros((3, 6)), np.array([1.0, 1.0, 1.0]), lower, upper, np.zeros(6))
    assert np.all(np.isfinite(x)) and np.all(x >= lower) and np.all(x <= upper)
    # a broken problem (non-finite effectiveness) makes the solver fail: fallback, hold
    bad = b.copy()
    bad[0, 0] = np.nan
    hold = np.full(6, 0.001)
    x, fallback, _ = alloc.solve(bad, np.array([1.0, 0.0, 0.0]), lower, upper, hold)
    assert fallback
    assert np.all(np.isfinite(x)) and np.all(x >= lower) and np.all(x <= upper)
    # the fallback itself: clipped weighted pseudo-inverse
    m = np.array([50.0, 0.0, 0.0])
    x, fallback = Allocator.fallback(b, m, lower, upper, np.zeros(6), np.ones(6))
    assert fallback
    np.testing.assert_allclose(x, np.clip(weighted_pinv_solution(b, m, np.ones(6)), lower, upper))
    # no surfaces left in the problem
    x, fallback, _ = alloc.solve(np.zeros((3, 0)), m, np.zeros(0), np.zeros(0), np.zeros(0))
    assert x.shape == (0,) and not fallback


def test_unconstrained_shortcut_is_the_qp_answer(model, setup) -> None:
    b, lo, hi, rate = setup
    per_psf = b / QBAR_PSF
    alloc = Allocator(np.array([1.0, 1.0, 2.0, 2.0, 1.0, 1.0]), 1e-3)
    alloc.prepare_unconstrained(per_psf, lo, hi, rate * DT_S)
    rng = np.random.default_rng(5)
    saturated_seen = 0
    for _ in range(200):
        # the previous command: a least-effort answer, as the allocator leaves them
        previous = weighted_pinv_solution(b, rng.normal(scale=1.0, size=3), alloc.effort_weights)
        lower, upper = frame_bounds(previous, lo, hi, rate * DT_S)
        # half the demands are reachable within one frame, half are not
        reach = rng.uniform(-1.0, 1.0, size=6) * rate * DT_S * (0.5 if _ % 2 else 3.0)
        m = b @ (previous + reach)
        fast = alloc.solve_scaled(b, QBAR_PSF, m, previous.tolist())
        reference = alloc.solve(b, m, lower, upper, previous)
        assert isinstance(fast[0], list)
        np.testing.assert_allclose(fast[0], reference[0], atol=1e-7)
        assert fast[1:] == reference[1:]
        saturated_seen += fast[2]
    assert 0 < saturated_seen < 200  # both paths were exercised


def test_unconstrained_shortcut_with_a_rank_deficient_model() -> None:
    b = np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 2.0]])
    alloc = Allocator(np.ones(3), 1e-6)
    alloc.prepare_unconstrained(b, -np.ones(3), np.ones(3), np.full(3, 10.0))  # bounds +-1
    x, fallback, saturated = alloc.solve_scaled(b, 1.0, np.array([0.2, 5.0, 0.2]), [0.0] * 3)
    assert not fallback and not saturated
    np.testing.assert_allclose(x, [0.1, 0.1, 0.1], atol=1e-5)  # pitch is unreachable


# --- the compiled active-set solver against daqp, qpsolvers and scipy's BVLS ----------------


def _random_problem(rng: np.random.Generator, n: int, saturate: bool):
    """A box QP as the allocator builds it: F-15-like effectiveness (random signs and sizes),
    effort weights, frame bounds around a previous command within the position limits."""
    b = rng.normal(scale=15.0, size=(3, n)) * rng.uniform(0.05, 1.0, size=n)
    weights = rng.uniform(0.5, 2.0, size=n)
    lo = -rng.uniform(0.2, 0.5, size=n)
    hi = rng.uniform(0.2, 0.5, size=n)
    previous = rng.uniform(lo, hi)
    step = rng.uniform(0.005, 0.05, size=n)
    lower, upper = frame_bounds(previous, lo, hi, step)
    m = rng.normal(scale=40.0 if saturate else 0.5, size=3)
    return b, m, weights, lower, upper, previous


def _kkt_violation(b, m, regularization, x, lower, upper) -> float:
    """Largest violation of the optimality conditions of the QP at x (gradient units)."""
    grad = b.T @ (b @ x - m) + regularization * x
    scale = 1.0 + np.abs(b.T @ m).max()
    free = (x > lower + 1e-12) & (x < upper - 1e-12)
    worst = np.abs(grad[free]).max(initial=0.0)
    worst = max(worst, (-grad[(x <= lower + 1e-12) & ~free]).max(initial=0.0))
    worst = max(worst, grad[(x >= upper - 1e-12) & ~free].max(initial=0.0))
    return worst / scale


def test_compiled_solver_agrees_with_daqp_qpsolvers_and_bvls() -> None:
    from scipy.optimize import lsq_linear

    rng = np.random.default_rng(17)
    saturated_seen = 0
    for case in range(400):
        n = 1 + case % 6
        b, m, weights, lower, upper, previous = _random_problem(rng, n, saturate=case % 3 != 0)
        gain = 10.0 ** rng.uniform(-6, -2)
        compiled = Allocator(weights, gain)
        daqp = Allocator(weights, gain, "daqp")
        routed = Allocator(weights, gain, "daqp", via_qpsolvers=True)
        x, fallback, saturated = compiled.solve(b, m, lower, upper, previous)
        x_daqp, fallback_daqp, saturated_daqp = daqp.solve(b, m, lower, upper, previous)
        x_routed, *_ = routed.solve(b, m, lower, upper, previous)
        assert not fallback and not fallback_daqp
        assert np.all(x >= lower) and np.all(x <= upper)
        scale = np.abs(upper - lower).max()
        np.testing.assert_allclose(x, x_daqp, atol=1e-7 * scale + 1e-12)
        np.testing.assert_allclose(x, x_routed, atol=1e-7 * scale + 1e-12)
        # an independent method: bounded-variable least squares on [B; sqrt(R)] x = [m; 0]
        a = np.vstack([b, np.diag(np.sqrt(compiled.regularization))])
        bvls = lsq_linear(a, np.concatenate([m, np.zeros(n)]), bounds=(lower, upper),
                          method="bvls", tol=1e-14)
        np.testing.assert_allclose(x, bvls.x, atol=1e-6 * scale + 1e-12)
        assert _kkt_violation(b, m, compiled.regularization, x, lower, upper) < 1e-9
        assert saturated == saturated_daqp
        saturated_seen += saturated
    assert 150 < saturated_seen < 400  # saturated and unsaturated problems both


def test_compiled_solver_degenerate_problems() -> None:
    from adaptive import kernels

    rng = np.random.default_rng(3)
    b = rng.normal(size=(3, 6))
    b[:, 4] = 0.0  # a surface without effect: only the effort term places it
    b[:, 5] = b[:, 0]  # two identical surfaces: the effort term splits the work
    alloc = Allocator(np.ones(6), 1e-4)
    lower, upper = np.full(6, -0.1), np.full(6, 0.1)
    lower[2] = upper[2] = 0.05  # a fixed surface (equal bounds)
    x, fallback, saturated = alloc.solve(b, np.array([5.0, -3.0, 1.0]), lower, upper, np.zeros(6))
    reference, *_ = Allocator(np.ones(6), 1e-4, "daqp").solve(
        b, np.array([5.0, -3.0, 1.0]), lower, upper, np.zeros(6))
    assert not fallback and saturated
    np.testing.assert_allclose(x, reference, atol=1e-9)
    assert x[2] == 0.05 and abs(x[4]) < 1e-12 and x[0] == pytest.approx(x[5], abs=1e-9)
    # every variable at a bound; and a demand met inside the bounds (nothing holds)
    x, _, saturated = alloc.solve(b, 1e3 * np.ones(3), lower, upper, np.zeros(6))
    np.testing.assert_allclose(x, Allocator(np.ones(6), 1e-4, "daqp").solve(
        b, 1e3 * np.ones(3), lower, upper, np.zeros(6))[0], atol=1e-9)
    x, _, saturated = alloc.solve(b, b @ np.full(6, 0.01), np.full(6, -1.0), np.full(6, 1.0),
                                  np.zeros(6))
    assert not saturated
    # what the solver refuses: inconsistent bounds, a non-finite or indefinite problem
    n = 3
    state, work, out = np.zeros(n, dtype=np.int64), np.zeros((n + 3, n)), np.zeros(n)
    h, f = np.eye(n), np.ones(n)
    assert kernels.box_qp(h, f, np.ones(n), np.zeros(n), out, state, work) == kernels.QP_FAILED
    assert kernels.box_qp(h * np.nan, f, -np.ones(n), np.ones(n), out, state, work) == \
        kernels.QP_FAILED
    assert kernels.box_qp(-h, f, -np.ones(n), np.ones(n), out, state, work) == kernels.QP_FAILED
    assert kernels.box_qp(h, 0.5 * f, -np.ones(n), np.ones(n), out, state, work) == 0
    np.testing.assert_allclose(out, -0.5 * f)  # the unconstrained minimiser, inside the bounds


def test_the_laws_list_their_qp_solvers_without_importing_qpsolvers_until_asked() -> None:
    import subprocess
    import sys

    script = """
import sys
from adaptive import indi, paper_law
laws = [{p.name: p for p in module.PARAMETERS}["qp_solver"] for module in (paper_law, indi)]
loaded = ["qpsolvers" in sys.modules]
loaded.append(all(p.check(p.default) == p.default for p in laws))  # the default, unlisted
loaded.append("qpsolvers" in sys.modules)
import qpsolvers
print(loaded, [list(p.choices) == sorted({p.default, *qpsolvers.available_solvers})
               for p in laws])
"""
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split("] [") == ["[False, True, False", "True, True]\n"]
