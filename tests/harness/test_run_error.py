"""A crash in judging keeps the flight: telemetry, card and fault log are on disk before the
criteria are judged, and an exception while judging gives verdict ERROR with the traceback in
the run's folder and one line on the console. And a user law that lacks a column a criterion
needs is refused before flying, as a shipped law is.

Real JSBSim, a real user law in a file next to the card (no mocks): the law declares a roll
node count it has no network to count, and records NaN for it; the node-count summary of the
run cannot make an integer of NaN and raises while the run is judged.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from harness.cli import main
from harness.core.record import read_telemetry

LAW = '''
"""INDI, declaring a roll node count it cannot count (recorded as NaN)."""
from adaptive.indi import indi_law
from adaptive.law import LawOutput, Signal


class Countless:
    def __init__(self, inner, count):
        self.inner = inner
        self.count = count
        extra = (Signal("roll_node_count", "1", "roll network nodes (none: NaN)"),)
        self.internals = (*inner.internals, *extra[:count])

    def parameters(self):
        return self.inner.parameters()

    def set_parameters(self, values):
        self.inner.set_parameters(values)

    def reset(self):
        self.inner.reset()

    def step(self, meas, cmd):
        out = self.inner.step(meas, cmd)
        return LawOutput(out.surface_cmd_rad, (*out.internals, *(float("nan"),)[:self.count]))


def nan_nodes(model, dt_s, params):
    return Countless(indi_law(model, dt_s, params), 1)


def no_nodes(model, dt_s, params):
    return Countless(indi_law(model, dt_s, params), 0)
'''


def _card(folder: Path, factory: str) -> Path:
    (folder / "countless.py").write_text(LAW, encoding="utf-8")
    data = {"name": "countless", "duration_s": 2.0,
            "controller": {"law": f"countless.py:{factory}"},
            "gyro_faults": [{"id": "pbias", "gyro": "p", "kind": "bias", "bias_dps": 0.5,
                             "start_s": 1.0}],
            "criteria": [{"name": "roll_error", "kind": "max_abs_error", "axis": "roll",
                          "limit_dps": 3.0},
                         {"name": "roll_nodes", "kind": "max_node_count", "axis": "roll",
                          "limit": 15}]}  # fmt: skip
    path = folder / "countless.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


@pytest.mark.slow
def test_an_exception_in_judging_keeps_the_flight_and_says_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    card = _card(tmp_path, "nan_nodes")
    out = tmp_path / "out"
    code = main(["run", str(card), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1
    assert err.count("\n") == 1 and "judging failed: ValueError" in err and "error.txt" in err
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["verdict"] == "ERROR" and metrics["error_file"] == "error.txt"
    assert metrics["error"].startswith("judging failed: ValueError")
    assert metrics["duration_s"] == pytest.approx(2.0)  # the whole card was flown
    tel = read_telemetry(out / "telemetry.parquet")
    assert tel["time_s"][-1] == pytest.approx(2.0 - 0.01) and "roll_node_count" in tel
    log = (out / "error.txt").read_text()
    assert "--- judging" in log and "Traceback" in log and "ValueError" in log
    faults = json.loads((out / "faults.json").read_text())
    assert faults["fault_windows_s"]["pbias"] == [1.0, 2.0]
    assert any("pbias" in e["text"] for e in faults["events"])


def test_a_user_law_without_a_column_a_criterion_needs_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    card = _card(tmp_path, "no_nodes")
    assert main(["check", str(card)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "criteria.1.kind" in err and "'roll_node_count'" in err
    out = tmp_path / "out"
    assert main(["run", str(card), "--out", str(out), "--quiet"]) == 2
    assert capsys.readouterr().err.count("\n") == 1 and not out.exists()


def _never_full(metrics: dict) -> bool:
    """A seeded run's telemetry policy that would keep a trace of any run."""
    return False


@pytest.mark.slow
def test_a_seeded_run_whose_judging_raises_keeps_every_frame(tmp_path: Path) -> None:
    """A run with a telemetry policy writes its telemetry once judged (so once, a trace
    when it passes): when judging raises, it is every frame, as for any other run."""
    from harness.flight.run import run_card_file

    out = tmp_path / "out"
    # 800 frames: more than a trace keeps (TRACE_ROWS), so a trace would be decimated
    metrics = run_card_file(str(_card(tmp_path, "nan_nodes")), str(out), seed=3, plots=False,
                            overrides={"duration_s": 8.0}, full_telemetry=_never_full)
    assert metrics["verdict"] == "ERROR" and metrics["error"].startswith("judging failed")
    assert "telemetry" not in metrics  # not a trace
    tel = read_telemetry(out / "telemetry.parquet")
    assert len(tel["time_s"]) == 800 and tel["time_s"][-1] == pytest.approx(8.0 - 0.01)
    assert sorted(p.name for p in out.iterdir()) == [
        "card.yaml", "error.txt", "faults.json", "metrics.json", "telemetry.parquet"]
