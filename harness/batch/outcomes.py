"""How one run fares on each measure of its seeded group, and which runs keep their telemetry.

The measures are those of :mod:`harness.batch.robustness` (its module notes say what each
counts). They are here, apart from the groups' pass rates and their intervals, because a
suite's workers judge each seeded run they fly (:class:`FullTelemetry`: does it keep every
frame?) and should not import what only the parent needs (``scipy.stats`` for the
intervals: about 0.6 s of a worker's start on a 2-core machine).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from harness.batch.baseline import Tolerance, criterion_is_marginal
from harness.verdict.criteria import FLIGHT_TEST_MEASURE, PAPER_MEASURE

#: A tracking measure -> the ``measure`` its tracking criteria carry in ``metrics.json``.
CRITERION_MEASURE: dict[str, str] = {
    "paper": "-".join(PAPER_MEASURE),
    "flight_test": "-".join(FLIGHT_TEST_MEASURE),
}


def flight_test_only(criterion: Mapping[str, Any]) -> bool:
    """A criterion the paper's measure does not count: a transient (true motion after an
    event), an aircraft limit or the envelope; the flight-test measure and the verdict do."""
    return "transient" in str(criterion.get("kind", "")) or \
        criterion.get("origin", "card") != "card"


def measure_outcome(record: Mapping[str, Any], measure: str,
                    tolerances: Sequence[tuple[str, Tolerance]]) -> str | None:
    """How one run fares on a measure (see :mod:`harness.batch.robustness`).

    Parameters
    ----------
    record : mapping
        The run's record (an entry of ``summary.json``'s ``runs``: ``status``, ``metrics``).
    measure : {"paper", "flight_test", "verdict"}
        The measure (``verdict``: the run's gating criteria).
    tolerances : sequence of (pattern, Tolerance)
        Tolerances deciding which criteria are marginal.

    Returns
    -------
    str or None
        ``"pass"``, ``"fail"``, ``"marginal pass"`` (passes with a criterion of the measure
        within tolerance of its limit), ``"marginal fail"`` (fails only on such criteria);
        ``"no result"`` for a run without metrics or that crashed; ``"fail"`` for an aborted
        run; None when the run has no tracking criterion of the measure (for ``verdict``: no
        gating criterion).
    """
    metrics = record.get("metrics")
    if record.get("crashed") or record.get("status") == "ERROR" or metrics is None:
        return "no result"
    if record.get("status") == "ABORTED":
        return "fail"
    criteria = metrics.get("criteria") or []
    if measure == "verdict":
        counted = [c for c in criteria if c.get("gate")]
    else:
        tracking = CRITERION_MEASURE[measure]
        counted = [c for c in criteria if c.get("measure") == tracking
                   or (c.get("measure") is None and c.get("gate")
                       and (measure != "paper" or not flight_test_only(c)))]
    if not counts_measure(criteria, measure):
        return None
    failed = [c for c in counted if not c.get("passed")]
    marginal = [c for c in counted if criterion_is_marginal(c, tolerances)]
    if failed:
        return "marginal fail" if all(c in marginal for c in failed) else "fail"
    return "marginal pass" if marginal else "pass"


@dataclass(frozen=True)
class FullTelemetry:
    """Whether a seeded run keeps its full telemetry (``harness regress --keep-telemetry
    failed``, the default): when it did not pass, fails a measure its group is gated on, or
    has a criterion within tolerance of its limit. Otherwise it keeps its metrics and a
    decimated trace: a passing seed is summed up by its group's rates and errors, and its
    command in the report flies it again with everything.

    A picklable callable (it runs in the worker that flew the run, see
    :class:`harness.batch.executors.RunSpec`).

    Parameters
    ----------
    measures : tuple of str
        The measures the run's group states an expected pass rate on.
    tolerances : tuple of (pattern, Tolerance)
        Tolerances deciding which criteria are marginal.
    """

    measures: tuple[str, ...]
    tolerances: tuple[tuple[str, Tolerance], ...]

    def __call__(self, metrics: Mapping[str, Any]) -> bool:
        """Whether the run with these metrics keeps its full telemetry.

        Parameters
        ----------
        metrics : mapping
            The run's metrics (``metrics.json``).

        Returns
        -------
        bool
        """
        if metrics.get("verdict") != "PASS":
            return True
        if any(criterion_is_marginal(c, self.tolerances) for c in metrics.get("criteria") or []):
            return True
        record = {"status": metrics.get("verdict"), "metrics": metrics}
        return any(measure_outcome(record, m, self.tolerances) not in (None, "pass")
                   for m in self.measures)


def counts_measure(criteria: Sequence[Mapping[str, Any]], measure: str) -> bool:
    """Whether criteria have a rate on the measure: a tracking criterion of it (for
    ``verdict``, a gating criterion)."""
    if measure == "verdict":
        return any(c.get("gate") for c in criteria)
    return any(c.get("measure") == CRITERION_MEASURE[measure] for c in criteria)
