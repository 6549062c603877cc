"""PI error feedback and the Lyapunov matrix of its error dynamics."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from adaptive.pi import PIChannels, error_dynamics_matrix, lyapunov_matrix


def test_lyapunov_matrix_closed_form_kp2_ki1() -> None:
    p = lyapunov_matrix(2.0, 1.0)
    np.testing.assert_allclose(p, [[1.5, 0.5], [0.5, 0.5]], atol=1e-12)


@pytest.mark.parametrize(("kp", "ki"), [(2.0, 1.0), (6.0, 9.0), (4.0, 4.0), (0.5, 7.0)])
def test_lyapunov_matrix_solves_the_equation(kp: float, ki: float) -> None:
    a = error_dynamics_matrix(kp, ki)
    p = lyapunov_matrix(kp, ki)
    np.testing.assert_allclose(a.T @ p + p @ a, -np.eye(2), atol=1e-10)
    assert np.all(np.linalg.eigvalsh(p) > 0.0)
    # closed form for this companion matrix
    np.testing.assert_allclose(
        p,
        [
            [(kp**2 + ki + ki**2) / (2 * kp * ki), 1 / (2 * ki)],
            [1 / (2 * ki), (1 + ki) / (2 * kp * ki)],
        ],
        rtol=1e-10,
    )


@pytest.mark.parametrize(("kp", "ki"), [(0.0, 1.0), (1.0, 0.0), (-1.0, 2.0)])
def test_non_hurwitz_gains_are_rejected(kp: float, ki: float) -> None:
    with pytest.raises(ValueError, match="Hurwitz"):
        lyapunov_matrix(kp, ki)


def test_integrator_clamp_and_conditional_integration() -> None:
    pi = PIChannels((6.0, 6.0, 6.0), (9.0, 9.0, 9.0), (0.1, 0.1, 0.1))
    for _ in range(1000):
        pi.advance((1.0, -1.0, 0.0), (0.0, 0.0, 0.0), 0.01)
    assert pi.integral_rad == pytest.approx([0.1, -0.1, 0.0])
    pi.reset()
    # saturated with unmet positive demand: a negative error (which would raise the
    # demand -Ki * integral) is not integrated, a positive one (backing off) is
    pi.advance((-0.5, 0.5, -0.5), (2.0, 2.0, 0.0), 0.01)
    assert pi.integral_rad == pytest.approx([0.0, 0.005, -0.005])


#: Prints the Lyapunov matrix of Kp = 6, Ki = 9 (hex, row by row) and whether scipy.linalg
#: was imported to solve it.
_SOLVE = """
import sys
from adaptive.pi import lyapunov_matrix
p = lyapunov_matrix(6.0, 9.0)
print(" ".join(float(x).hex() for x in p.ravel()), "scipy.linalg" in sys.modules)
"""


def _solve(cache_dir: Path) -> list[str]:
    proc = subprocess.run([sys.executable, "-c", _SOLVE], capture_output=True, text=True,
                          timeout=300, env={**os.environ, "NF15B_HARNESS_CACHE_DIR":
                                            str(cache_dir)})
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.split()


def test_a_solution_kept_in_the_cache_is_scipys_and_spares_its_import(tmp_path: Path) -> None:
    import scipy.linalg

    a = error_dynamics_matrix(6.0, 9.0)
    p = scipy.linalg.solve_continuous_lyapunov(a.T, -np.eye(2))
    scipys = [float(x).hex() for x in (0.5 * (p + p.T)).ravel()]
    first = _solve(tmp_path / "cache")  # solved, and kept
    assert first == [*scipys, "True"]
    (kept,) = (tmp_path / "cache").glob("lyapunov-*.json")
    assert _solve(tmp_path / "cache") == [*scipys, "False"]  # found: no scipy.linalg
    data = json.loads(kept.read_text(encoding="utf-8"))
    data["solved_with"] = data["solved_with"].replace(np.__version__, "0.0")  # another numpy
    kept.write_text(json.dumps(data), encoding="utf-8")
    assert _solve(tmp_path / "cache") == [*scipys, "True"]  # not used: solved again
    assert _solve(tmp_path / "cache") == [*scipys, "False"]  # and replaced
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    assert _solve(blocker / "cache") == [*scipys, "True"]  # no cache: solved in the process
