"""`make demo` without a board: Table 1 on the virtual bench plus its figures."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from meeso import demo
from meeso.device import ports as ports_mod


def test_demo_without_a_board_writes_table1_and_the_delay_trace(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, native_lib: str
) -> None:
    monkeypatch.setattr(ports_mod._serial_ports, "comports", lambda: [])
    monkeypatch.setattr(demo, "list_ports", ports_mod.list_ports)
    assert demo.main(["--out", str(tmp_path), "--trials", "2"]) == 0
    table = json.loads((tmp_path / "table1.json").read_text())
    assert table["trials"] == 2 and table["controller"] == "firmware"
    # the three methods of the paper's Table 1, each reaching 20 mm
    row20 = table["rows"]["20"]
    assert {"No Act.", "DC Act.", "SQW Act."} <= set(row20)
    for method in ("No Act.", "DC Act."):
        assert row20[method]["mean"] is not None and row20[method]["mean"] > 0
    for png in ("table1.png", "delay_law_1hz.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with (tmp_path / "delay_law_1hz" / "trace.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) > 1000
    assert max(float(r["v_act_v"]) for r in rows) > 2.5  # the DELAY law switched the IPMC on


def test_demo_with_a_board_identifies_it_and_records_its_telemetry(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, native_lib: str
) -> None:
    """The rig branch, against the virtual bench standing in for the attached Due."""
    import os

    from meeso.vbench import VirtualBench

    link = tmp_path / "meeso-bench"
    monkeypatch.setattr(ports_mod._serial_ports, "comports", lambda: [])
    monkeypatch.setattr(ports_mod, "bench_link_path", lambda: link)
    monkeypatch.setattr(demo, "list_ports", lambda: ["a Due"])
    bench = VirtualBench(seed=3, link_path=link).start()
    link.with_suffix(".pid").write_text(f"{os.getpid()}\n")
    try:
        assert demo.main(["--out", str(tmp_path / "out")]) == 0
    finally:
        bench.stop()
    with (tmp_path / "out" / "rig-telemetry.csv").open() as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    assert len(rows) > 500  # 5 s at 200 Hz, less what the start costs
    assert (tmp_path / "out" / "rig-telemetry.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
