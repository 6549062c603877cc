"""The benchmark's flight conditions are flyable: each trims inside the aircraft's declared
envelope and its no-fault twin of the first task, flown by INDI, stays inside it for the whole
run (real JSBSim). The design's corners of the envelope did not (docs/benchmark.md, "The case
set"): a condition no law can fly without a fault scores the envelope, not the law."""

from __future__ import annotations

from pathlib import Path

import pytest

from aircraft.table import shipped_table
from harness.batch.benchmark.caseset import compose_card, load_case_set
from harness.flight.run import run_card_file
from harness.yamlfile import dump_yaml

CASES = load_case_set()


@pytest.mark.parametrize("condition", sorted(CASES.manifest.conditions))
def test_each_condition_trims_and_its_no_fault_twin_stays_inside_the_envelope(
        condition: str, tmp_path: Path) -> None:
    envelope = shipped_table().envelope
    point = CASES.manifest.conditions[condition]
    assert envelope.alt_ft[0] < point.alt_ft < envelope.alt_ft[1]
    assert envelope.mach[0] < point.mach < envelope.mach[1]

    case = next(c for c in CASES.cases if condition in c.conditions)
    plan = compose_card(CASES, case, condition, case.tasks[0], 0, twin=True,
                        quick=True)
    card = tmp_path / "twin.yaml"
    card.write_text(dump_yaml(plan.card), encoding="utf-8")
    metrics = run_card_file(str(card), None, seed=plan.draw.run_seed,
                            overrides={"controller.law": "indi"}, plots=False)

    assert metrics["verdict"] != "ABORTED", metrics.get("reason")
    judged = {c["name"]: c for c in metrics["criteria"]}
    assert judged["envelope"]["value"] == 0.0, judged["envelope"]
    for name in ("aircraft_mach_max", "aircraft_alt_min_ft", "aircraft_qbar_max_psf"):
        assert judged[name]["passed"], judged[name]
