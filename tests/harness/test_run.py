"""The closed loop and `harness run`: real JSBSim, real controller, real files."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from harness import properties as props
from harness.cards import shipped_cards
from harness.cli import main
from harness.core.cards import apply_overrides, load_card, parse_card
from harness.core.loop import ClosedLoop
from harness.core.record import read_telemetry
from harness.flight.run import run_card


def _card(**fields):
    data = {
        "name": "short",
        "duration_s": 3.0,
        "rate_commands": {"p_dps": [{"kind": "pulse", "start_s": 0.5, "duration_s": 1.0,
                                     "amplitude": 10.0, "rise_s": 0.3}]},
    }  # fmt: skip
    data.update(fields)
    return parse_card(data)


def test_same_card_and_seed_give_byte_identical_telemetry(tmp_path: Path) -> None:
    card = _card(sensors={"gyro_noise_dps": {"p": 0.05, "q": 0.05, "r": 0.05}})
    for name in ("a", "b"):
        run_card(card, seed=7, out_dir=tmp_path / name, plots=False)
    a = (tmp_path / "a" / "telemetry.parquet").read_bytes()
    b = (tmp_path / "b" / "telemetry.parquet").read_bytes()
    assert a == b
    run_card(card, seed=8, out_dir=tmp_path / "c", plots=False)
    assert (tmp_path / "c" / "telemetry.parquet").read_bytes() != a


def test_run_writes_telemetry_metrics_card_and_plots(tmp_path: Path) -> None:
    card = _card(criteria=[{"name": "roll", "kind": "max_abs_error", "axis": "roll",
                            "limit_dps": 1.0}])  # fmt: skip
    result = run_card(card, out_dir=tmp_path)
    for name in ("telemetry.parquet", "metrics.json", "card.yaml", "rates.png",
                 "surfaces.png", "network.png"):  # fmt: skip
        assert (tmp_path / name).is_file(), name
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics == json.loads(json.dumps(result.metrics))
    for key in ("card", "controller", "verdict", "abort_reason", "criteria", "max_error_dps",
                "node_count"):  # fmt: skip
        assert key in metrics
    assert set(metrics["node_count"]) == {"roll", "pitch", "yaw"}
    assert set(metrics["max_error_dps"]["roll"]) == {"roll", "pitch", "yaw"}
    roll_max_dps = metrics["max_error_dps"]["roll"]["roll"]
    assert metrics["criteria"][0]["value"] == pytest.approx(roll_max_dps)
    tel = read_telemetry(tmp_path / "telemetry.parquet")
    assert len(tel["time_s"]) == 300
    assert np.allclose(np.diff(tel["time_s"]), 0.01)
    # the card copy loads back to the card that was flown
    assert load_card(tmp_path / "card.yaml") == card


def test_controller_internals_are_written_into_the_property_tree() -> None:
    loop = ClosedLoop.from_card(_card())
    for _ in range(80):
        loop.step_frame()
    row = loop.recorder.arrays()
    assert loop.read(props.law_internal("p_err_radps", "rad/s")) != 0.0
    assert loop.read(props.law_internal("roll_node_count", "1")) == row["roll_node_count"][-1]
    assert loop.read(props.rate_cmd_radps["roll"]) == pytest.approx(row["p_cmd_radps"][-1])
    assert loop.read(props.response_model_radps["roll"]) == pytest.approx(
        row["p_model_radps"][-1])


def test_trim_relative_lock_holds_the_surface_through_the_tree() -> None:
    card = _card(
        duration_s=4.0,
        faults=[{"id": "lock", "surface": "stab_right", "kind": "lock", "angle_deg": -10,
                 "relative_to": "trim", "start_s": 1.0, "end_s": 3.0}],
    )  # fmt: skip
    loop = ClosedLoop.from_card(card)
    loop.run()
    tel = loop.recorder.arrays()
    trim = loop.trim.surface_pos_rad["stab_right"]
    t = tel["time_s"]
    held = (t > 2.0) & (t < 3.0)
    assert np.allclose(tel["stab_right_pos_rad"][held], trim - math.radians(10.0), atol=1e-4)
    # the left stabilator keeps moving with the controller's commands
    assert np.ptp(tel["stab_left_pos_rad"][held]) > math.radians(0.05)
    assert [text for _, text in loop.events] == ["fault lock on: stab_right lock", "fault lock off"]
    assert abs(tel["stab_right_pos_rad"][-1] - trim) < math.radians(5.0)


def test_controller_flies_on_sensors_not_truth() -> None:
    # a 2 deg/s roll-gyro bias: the controller holds the *sensed* rate at zero, so the
    # aircraft's true roll rate settles near -2 deg/s.
    card = _card(duration_s=6.0, rate_commands=None, sensors={"gyro_bias_dps": {"p": 2.0}},
                 controller={"mode": "di"})  # fmt: skip
    loop = ClosedLoop.from_card(card)
    loop.run()
    p_true_dps = np.rad2deg(loop.recorder.arrays()["p_radps"][-100:])
    assert np.allclose(p_true_dps, -2.0, atol=0.3)


def test_abort_keeps_what_was_recorded(tmp_path: Path) -> None:
    card = _card(abort={"rate_max_dps": 5.0})
    result = run_card(card, out_dir=tmp_path, plots=False)
    assert result.verdict == "ABORTED"
    assert "body rate" in result.abort_reason
    tel = read_telemetry(tmp_path / "telemetry.parquet")
    assert 50 < len(tel["time_s"]) < 300
    assert json.loads((tmp_path / "metrics.json").read_text())["verdict"] == "ABORTED"


def test_cli_exit_codes(tmp_path: Path, capsys) -> None:
    card_path = tmp_path / "card.yaml"
    card_path.write_text(
        "name: cli\nduration_s: 2\n"
        "criteria:\n  - {name: tight, kind: max_abs_error, axis: roll, limit_dps: 1.0}\n"
    )
    assert main(["run", str(card_path), "--out", str(tmp_path / "pass"), "--quiet",
                 "--no-plots"]) == 0  # fmt: skip
    assert main(["run", str(card_path), "--out", str(tmp_path / "fail"), "--quiet", "--no-plots",
                 "--set", "criteria.0.limit_dps=0"]) == 1  # fmt: skip
    assert main(["run", str(card_path), "--out", str(tmp_path / "bad"), "--set",
                 "duration_s=-1"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "duration_s" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "bad").exists()
    assert main(["run", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "x")]) == 2
    (tmp_path / "a_file").write_text("in the way")
    assert main(["run", str(card_path), "--out", str(tmp_path / "a_file" / "out")]) == 2
    assert "cannot create the output folder" in capsys.readouterr().err
    assert main(["run", str(card_path), "--out", str(tmp_path / "p"),
                 "--set", "controller.params.no_such_gain=1"]) == 2  # fmt: skip
    assert not (tmp_path / "p").exists()


@pytest.mark.slow
def test_ctrl_c_leaves_readable_telemetry_and_metrics(tmp_path: Path) -> None:
    card = apply_overrides(load_card(shipped_cards()["nominal"]), {"duration_s": 300})
    card_path = tmp_path / "long.yaml"
    card_path.write_text(json.dumps(card.model_dump(mode="json", by_alias=True)))
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "harness", "run", str(card_path), "--out", str(out),
         "--no-plots"],
        env={**os.environ, "PYTHONUNBUFFERED": "1"}, stdout=subprocess.PIPE, text=True,
        # SIGINT at its default in the child: a job a non-interactive shell starts in the
        # background inherits SIGINT ignored (POSIX), and Python then never raises Ctrl-C
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    # wait for an event, "a tenth of the card is flown", not for a clock
    assert proc.stdout is not None
    first = proc.stdout.readline()
    if first.startswith("compiling"):  # this version's first flight compiles the law first
        first = proc.stdout.readline()
    assert first.startswith("flying nominal")
    assert proc.stdout.readline().strip() == "30.0 s of 300 s flown"
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=120) == 130
    proc.stdout.close()
    metrics = json.loads((out / "metrics.json").read_text())
    # an interruption is the machine's, not the aircraft's: ERROR, nothing judged
    assert metrics["verdict"] == "ERROR"
    assert metrics["error"] == "interrupted (Ctrl-C)"
    assert metrics["abort_reason"] is None and metrics["criteria"] == []
    tel = read_telemetry(out / "telemetry.parquet")
    assert 3000 <= len(tel["time_s"]) < 30000
    # the frame in flight when Ctrl-C lands is recorded but may not have completed
    last_s = tel["time_s"][-1]
    assert last_s - 1e-9 <= metrics["duration_s"] <= last_s + 0.01 + 1e-9


def test_a_first_run_of_this_version_compiles_the_law_before_the_flight(
        tmp_path: Path, unmarked_cache) -> None:
    """A cache the shipped laws were not compiled into (a copy of this process's, without its
    marker, so the compile loads instead of taking 20 s): ``harness run`` says it compiles,
    fills and marks the cache before the flight starts; ``--quiet`` says nothing; a marked
    cache compiles nothing."""
    from adaptive import kernels
    from harness.flight.compiled import MARKER

    def run(cache_dir: Path, *extra: str) -> list[str]:
        out = tmp_path / f"out{len(list(tmp_path.iterdir()))}"
        proc = subprocess.run(
            [sys.executable, "-m", "harness", "run", "nominal", "--set", "duration_s=0.2",
             "--no-plots", "--out", str(out), *extra], capture_output=True, text=True,
            timeout=600, env={**os.environ, kernels.CACHE_DIR_VARIABLE: str(cache_dir)})
        assert proc.returncode == 0, proc.stderr
        return proc.stdout.splitlines()

    for quiet in (False, True):
        cache_dir, copy = unmarked_cache()
        lines = run(cache_dir, *(["--quiet"] if quiet else []))
        assert (copy / MARKER).exists()  # compiled (here: loaded) and marked
        if quiet:
            assert lines == []
        else:
            assert lines[0].startswith("compiling the shipped control laws before the flight")
            assert lines[1].startswith("flying nominal")
    assert not any("compiling" in line for line in run(cache_dir))  # marked: nothing to do
