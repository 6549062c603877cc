"""The informed track: a law's ``on_fault`` is told each fault's onset and removal, in the
frame it happens, only when the card (or ``harness benchmark --track informed``) says so;
real JSBSim, a real law written outside the harness, real benchmark folders."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from harness.batch.benchmark import run_benchmark
from harness.batch.benchmark.caseset import CASES_DIR, load_case_set
from harness.batch.benchmark.outputs import compare, read_results
from harness.core.cards import parse_card
from harness.core.loop import ClosedLoop
from harness.core.record import read_telemetry
from harness.errors import UserError

#: A law that uses what it is told: INDI whose ``known_faults`` internal counts the active
#: faults it was told of, and which keeps every notice with the time of its last step.
LAW = '''
from adaptive.indi import indi_law
from adaptive.law import LawOutput, Signal


class Told:
    def __init__(self, law):
        self._law = law
        self.internals = (*law.internals,
                          Signal("known_faults", "1", "active faults told", integer=True))
        self.notices = []
        self.active = set()
        self.last_step_s = None

    def parameters(self):
        return self._law.parameters()

    def set_parameters(self, values):
        self._law.set_parameters(values)

    def reset(self):
        self._law.reset()
        self.active = set()

    def on_fault(self, notice):
        self.notices.append((notice, self.last_step_s))
        if notice.active:
            self.active.add(notice.fault_id)
        else:
            self.active.discard(notice.fault_id)

    def step(self, meas, cmd):
        self.last_step_s = meas.time_s
        out = self._law.step(meas, cmd)
        return LawOutput(out.surface_cmd_rad, (*out.internals, len(self.active)))


def make(model, dt_s, params):
    return Told(indi_law(model, dt_s, params))
'''

FAULTS = {
    "faults": [{"id": "ail", "surface": "aileron_left", "kind": "loss", "effectiveness": 0.0,
                "start_s": 1.0, "end_s": 2.0}],
    "plant_faults": [{"id": "wing", "kind": "mass", "start_s": 1.5,
                      "point_masses": [{"weight_lbs": -300.0, "x_in": 0.0, "y_in": -220.0}]}],
}


@pytest.fixture(scope="module")
def law_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("law") / "told.py"
    path.write_text(LAW, encoding="utf-8")
    return path


def _fly(law_file: Path, informed: bool):
    card = parse_card({"name": "told", "duration_s": 3.0,
                       "controller": {"law": f"{law_file}:make", "informed": informed},
                       **FAULTS})
    loop = ClosedLoop.from_card(card, law=None)
    loop.run()
    return loop, loop.law


def test_the_law_is_told_at_the_onset_and_removal_only_on_the_informed_track(
        law_file: Path) -> None:
    loop, law = _fly(law_file, informed=True)
    told = [(n.fault_id, n.category, n.active, n.time_s, last) for n, last in law.notices]
    frame_s = loop.frame_dt_s
    # in the frame the entry starts or ends, before that frame's step (the last step was the
    # frame before)
    assert told == [("ail", "surface", True, 1.0, pytest.approx(1.0 - frame_s)),
                    ("wing", "plant", True, 1.5, pytest.approx(1.5 - frame_s)),
                    ("ail", "surface", False, 2.0, pytest.approx(2.0 - frame_s))]
    ail = law.notices[0][0].spec
    assert ail == {"surface": "aileron_left", "kind": "loss", "effectiveness": 0.0}
    assert law.notices[1][0].spec["point_masses"][0]["weight_lbs"] == -300.0
    rows = loop.recorder.arrays()
    t_s, known = rows["time_s"], rows["known_faults"]
    expected = np.select([t_s < 1.0 - 1e-9, t_s < 1.5 - 1e-9, t_s < 2.0 - 1e-9], [0, 1, 2], 1)
    assert np.array_equal(known, expected)
    passive_loop, passive = _fly(law_file, informed=False)
    assert passive.notices == []
    assert not np.any(passive_loop.recorder.arrays()["known_faults"])


def _tiny_case_set(folder: Path) -> Path:
    """The shipped manifest with 20 s runs and one case (D5: an aileron lost, an aero and a
    mass plant fault and a rolling-moment step, all at t_f)."""
    folder.mkdir()
    text = (CASES_DIR / "v1" / "manifest.yaml").read_text()
    assert "\nduration_s: 60 " in text
    (folder / "manifest.yaml").write_text(text.replace("\nduration_s: 60 ", "\nduration_s: 20 "))
    shutil.copy(CASES_DIR / "v1" / "D5.yaml", folder / "D5.yaml")
    return folder


def test_benchmark_informed_track_tells_the_law_and_is_labelled_apart(
        law_file: Path, tmp_path: Path) -> None:
    cases = load_case_set(folder=_tiny_case_set(tmp_path / "cases"))
    kwargs = dict(quick=True, reference=False, workers=1, progress=False, cases=cases,
                  base_dir=law_file.parent)
    law = "told.py:make"
    informed, code = run_benchmark([law], tmp_path / "informed", track="informed", **kwargs)
    passive, code_passive = run_benchmark([law], tmp_path / "passive", **kwargs)
    assert (code, code_passive) == (0, 0)
    assert (informed["track"], passive["track"]) == ("informed", "passive")
    run = next(r for r in informed["runs"] if not r["twin"])
    assert run["track"] == "informed" and "--set controller.informed=true" in run["command"]
    assert all(r["track"] == "passive" and "informed" not in r["command"]
               for r in passive["runs"])
    # the information arrives at the onset, and only on the informed track
    for results, folder, told in ((informed, "informed", 4), (passive, "passive", 0)):
        run = next(r for r in results["runs"] if not r["twin"])
        tel = read_telemetry(tmp_path / folder / run["telemetry"] / "telemetry.parquet")
        before = tel["time_s"] < run["onset_s"] - 1e-9
        assert not np.any(tel["known_faults"][before])
        assert np.all(tel["known_faults"][~before] == told), folder
        twin = next(r for r in results["runs"] if r["twin"])
        tel = read_telemetry(tmp_path / folder / twin["telemetry"] / "telemetry.parquet")
        assert not np.any(tel["known_faults"])
    junit = ET.fromstring((tmp_path / "informed" / "junit.xml").read_text())
    assert "informed track" in junit.get("name")
    assert all(s.get("name").endswith("[informed]") for s in junit.iter("testsuite"))
    page = (tmp_path / "informed" / "leaderboard.html").read_text()
    assert "[informed track]" in page and "INFORMED TRACK" in page
    assert "informed" not in ET.fromstring((tmp_path / "passive" / "junit.xml").read_text()
                                           ).get("name")
    # never mixed: one folder holds one track, and two tracks are not compared
    with pytest.raises(UserError, match="track"):
        run_benchmark([law], tmp_path / "passive", track="informed", **kwargs)
    with pytest.raises(UserError, match="different tracks"):
        compare(read_results(tmp_path / "passive"), read_results(tmp_path / "informed"),
                "passive", "informed")
    spec = json.loads((tmp_path / "passive" / "benchmark.spec.json").read_text())
    assert spec["track"] == "passive"
