"""``harness serve`` / ``harness fly`` command lines: bad input is one line and exit 2; a
ground station that listens (as QGroundControl does on 14550) is found by ``--out``."""

from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path

import pytest

from harness.mavlink.ground import GroundStation


def _harness(*args: str, timeout: float = 120, cwd: Path | None = None
             ) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "harness", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=cwd)


@pytest.mark.parametrize("args", [
    ["serve", "--out", "tcp:127.0.0.1:5760"],
    ["serve", "--listen", "udpout:127.0.0.1:5760"],
    ["serve", "no_such_card_anywhere"],
    ["serve", "--speed", "-1"],
    ["serve", "--fly-card"],
    ["serve", "--signing-key", "/no/such/key"],
    ["serve", "nominal", "--fly-card", "--lockstep"],
    ["serve", "--flightgear", "tcp:127.0.0.1:5500"],
    ["serve", "--flightgear", "udp:127.0.0.1:0"],
    ["fly", "nominal", "--connect", "bogus", "--out", "unused"],
])
def test_bad_input_is_one_line_and_exit_2(args, tmp_path, monkeypatch, capsys):
    # through the real command line in this process, where it runs (a refused `harness fly`
    # as a real process: tests/harness/test_hostile_inputs.py); --duration bounds a serve
    # should a check ever let it fly
    from harness import cli

    monkeypatch.chdir(tmp_path)
    bound = ["--duration", "1"] if args[0] == "serve" else []
    assert cli.main([*args, *bound]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"harness {args[0]}: error: "), lines
    assert list(tmp_path.iterdir()) == []     # a refused command creates nothing


def test_fly_without_a_vehicle_says_so(tmp_path, capsys):
    from harness import cli

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    assert cli.main(["fly", "nominal", "--connect", f"udpin:127.0.0.1:{port}",
                     "--out", str(tmp_path), "--timeout", "1"]) == 2
    assert "no vehicle heard" in capsys.readouterr().err


def test_list_cards_numbers_the_shipped_cards():
    from harness.cards import shipped_cards

    proc = _harness("serve", "--list-cards")
    assert proc.returncode == 0
    lines = proc.stdout.strip().splitlines()
    assert lines[0].startswith("0 ")
    assert [line.split()[1] for line in lines[1:]] == list(shipped_cards())


def test_a_listening_ground_station_gets_telemetry_and_commands_back(serve_process):
    gs = GroundStation("udpin:127.0.0.1:0")
    try:
        port = gs.link.local_port
        with serve_process(["--out", f"udpout:127.0.0.1:{port}"]) as serve:
            hb = gs.wait_heartbeat(10.0)
            assert hb.get_srcSystem() == 1
            # replies go back over the vehicle's --out link
            assert gs.param_get("SIM_FAIL_SRV1")[0] == 0.0
            # a second serve cannot take the same --listen port
            busy = _harness("serve", "--out", "none", "--listen", f"udpin:127.0.0.1:{serve.port}",
                            "--duration", "1")
            assert busy.returncode == 2 and "cannot open links" in busy.stderr
            assert serve.stop() == 0
    finally:
        gs.close()


def test_serve_compiles_the_law_before_its_link_opens(serve_process, unmarked_cache,
                                                      monkeypatch):
    """A cache the shipped laws were not compiled into: ``harness serve`` compiles them (here
    into a copy of this process's cache, so it loads instead of compiling for 20 s) and only
    then opens its link, so its loop never stops for a compile with a ground station on it
    (which would see no heartbeat for the compile's duration)."""
    from adaptive import kernels
    from harness.flight.compiled import MARKER

    cache_dir, copy = unmarked_cache()
    monkeypatch.setenv(kernels.CACHE_DIR_VARIABLE, str(cache_dir))
    with serve_process() as serve:
        assert (copy / MARKER).exists()  # compiled before it listened
        compiling = next(i for i, line in enumerate(serve.lines) if "compiling" in line)
        listening = next(i for i, line in enumerate(serve.lines) if line.startswith("listening"))
        assert compiling < listening, serve.lines
        assert serve.stop() == 0, serve.stderr
    with serve_process() as serve:  # the cache marked: nothing to compile, nothing said
        assert not any("compiling" in line for line in serve.lines), serve.lines
        assert serve.stop() == 0, serve.stderr


@pytest.mark.slow
def test_serve_fly_card_prints_the_verdict_of_harness_run():
    from harness.cards import shipped_cards
    from harness.core.cards import load_card
    from harness.flight.run import run_card

    ran = run_card(load_card(shipped_cards()["nominal"])).metrics
    proc = _harness("serve", "nominal", "--fly-card", "--speed", "30", "--duration", "31",
                    "--out", "none", "--listen", "udpin:127.0.0.1:0")
    assert proc.returncode == 0, proc.stderr
    assert "card nominal start" in proc.stdout
    assert f"card nominal end: {ran['verdict']}" in proc.stdout


# --- file options are checked before anything is flown ------------------------------------
# In-process through the real CLI; --duration bounds the run should a check ever let it fly.
_SERVE_NOWHERE = ["serve", "--out", "none", "--listen", "udpin:127.0.0.1:0", "--quiet",
                  "--duration", "1"]


def _serve_in_process(capsys, *args: str) -> tuple[int, str, list[str]]:
    from harness import cli

    rc = cli.main([*_SERVE_NOWHERE, *args])
    out, err = capsys.readouterr()
    return rc, out, err.strip().splitlines()


@pytest.mark.parametrize("where", ["under_a_file", "is_a_file"])
def test_serve_with_a_bad_telemetry_folder_is_one_line_and_flies_nothing(tmp_path, capsys,
                                                                          where):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    folder = blocker / "tel" if where == "under_a_file" else blocker
    tlog = tmp_path / "serve.tlog"
    rc, out, lines = _serve_in_process(capsys, "--telemetry", str(folder), "--tlog", str(tlog))
    assert rc == 2
    assert len(lines) == 1 and "error: --telemetry" in lines[0] and str(folder) in lines[0]
    assert "Traceback" not in lines[0]
    assert out == ""            # no "listening on", no "flying": nothing was flown
    assert not tlog.exists()    # nor any file opened


@pytest.mark.parametrize("where", ["under_a_file", "is_a_folder"])
def test_serve_with_a_bad_tlog_names_tlog_and_flies_nothing(tmp_path, capsys, where):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    tlog = blocker / "serve.tlog" if where == "under_a_file" else tmp_path
    tel_dir = tmp_path / "tel"
    rc, out, lines = _serve_in_process(capsys, "--tlog", str(tlog), "--telemetry", str(tel_dir))
    assert rc == 2
    assert len(lines) == 1 and "error: --tlog" in lines[0] and str(tlog) in lines[0]
    assert "cannot open links" not in lines[0]
    assert out == ""
    assert not (tel_dir / "telemetry.parquet").exists()


def test_serve_writes_the_telemetry_and_tlog_it_was_given(tmp_path, capsys):
    from harness.core.record import read_telemetry

    tel_dir = tmp_path / "new" / "tel"     # created by serve
    tlog = tmp_path / "serve.tlog"
    rc, out, lines = _serve_in_process(capsys, "--telemetry", str(tel_dir), "--tlog", str(tlog))
    assert rc == 0, lines
    assert "flying live" in out
    tel = read_telemetry(tel_dir / "telemetry.parquet")
    assert len(tel["time_s"]) == 100       # --duration 1 at the 100 Hz control rate
    assert tlog.stat().st_size > 0


def test_fly_with_a_bad_tlog_names_tlog(tmp_path, capsys):
    from harness import cli

    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    assert cli.main(["fly", "nominal", "--connect", "udpin:127.0.0.1:0", "--out",
                     str(tmp_path / "out"), "--tlog", str(blocker / "fly.tlog"),
                     "--timeout", "1"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "error: --tlog" in lines[0] and "--connect" not in lines[0]
