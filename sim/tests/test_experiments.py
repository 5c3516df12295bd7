"""Table 1 (firmware in the loop) and sweep bookkeeping on short runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from meeso_sim.experiments import scenarios_for, sweep, table1


def test_table1_runs_the_three_methods_with_the_firmware(
    tmp_path: Path, native_firmware_available: bool
) -> None:
    # medium rig, ~2 mm/turn; the slowest of these 8 trials (its rear foot's friction draw
    # well above its front foot's, docs/simulation.md §9) needs ~47 s from x = 0 to 20 mm
    tab = table1(8, tmp_path, progress=False, duration_s=60.0)
    text = tab.format()
    assert "20 mm" in text and "60 mm" in text and "paper (experiment)" in text
    # 60 s is too short for most robots to reach 60 mm: said ("k/8" or "not reached"), not hidden
    row60 = next(line for line in text.splitlines() if line.strip().startswith("60 mm"))
    assert "not reached" in row60 or re.search(r"\([0-7]/8\)", row60), row60
    st = {m: tab.row(m, "20") for m in ("No Act.", "DC Act.", "SQW Act.")}
    assert all(s["n"] == 8 for s in st.values()), st
    # +3 V DC is the fastest method, the IPMC off the slowest (the paper's ordering)
    assert st["DC Act."]["mean"] < st["SQW Act."]["mean"] < st["No Act."]["mean"]
    saved = json.loads((tmp_path / "table1.json").read_text())
    assert saved["trials"] == 8 and saved["controller"] == "firmware"
    assert (tmp_path / "table1.txt").read_text().startswith("Table 1")


def test_table1_methods_differ_significantly(
    tmp_path: Path, native_firmware_available: bool
) -> None:
    # 30 trials per method, as the paper's simulations ran (docs/reference/paper.md §3): the
    # model's trial-to-trial spread in the rig medium (~30 %) is larger than the DC gain's
    # share at 8 trials (p = 0.2-0.4 there, docs/simulation.md §5)
    tab = table1(30, tmp_path, progress=False, duration_s=28.0)
    p = tab.p_value("20")
    assert p is not None and 0.0 <= p < 0.05, p


def test_periodic_sweeps_carry_the_zero_volt_reference(tmp_path: Path) -> None:
    specs = scenarios_for("square", None, [0, 270])
    assert [(s.scheme, s.value_v, s.phase_deg) for s in specs] == [
        ("dc", 0.0, None),
        ("square", 3.0, 0.0),
        ("square", 3.0, 270.0),
    ]
    res = sweep("square", None, [270], 2, "ideal", tmp_path, progress=False, duration_s=8.0)
    assert [r["scheme"] for r in res["scenarios"]] == ["dc", "square"]
    assert (tmp_path / "fig4_square.png").exists()


def test_unknown_scheme_and_controller_are_refused() -> None:
    with pytest.raises(ValueError, match="scheme"):
        scenarios_for("triangle", None, None)
    with pytest.raises(ValueError, match="controller"):
        sweep("dc", [0.0], None, 1, "pid", Path("/nonexistent"), progress=False, duration_s=1.0)
