"""The TABLE law from the host: `rig.table(...)`, `meeso table FILE.csv`, `meeso table --show`,
against the native firmware on the virtual bench."""

from __future__ import annotations

import binascii
import struct
from pathlib import Path
from typing import TYPE_CHECKING

import meeso
import pytest
from meeso.errors import TableUploadError
from meeso.table_law import table_crc
from meeso.vbench import VirtualBench

if TYPE_CHECKING:
    from conftest import Cli


def test_table_crc_is_the_documented_one() -> None:
    # docs/protocol.md: CRC-16/CCITT-FALSE over the count byte and the int16 LE points
    assert table_crc([0]) == 0xFBAC
    raw = struct.pack("<Bhh", 2, 1000, -1000)
    assert table_crc([1000, -1000]) == binascii.crc_hqx(raw, 0xFFFF)


def test_rig_table_uploads_reads_back_and_switches(bench: VirtualBench) -> None:
    volts = [3.0 * ((i % 8) / 7.0) - 1.5 for i in range(40)]
    with meeso.connect(bench.port) as rig:
        info = rig.table(volts, phase_deg=45.0)
        want = tuple(round(v * 1000) for v in volts)
        assert info.points == 40 and info.table_mv == want
        assert info.crc == table_crc(want)
        assert rig.get("mode") == "table" and rig.get("table.phase_deg") == 45.0
        st = rig.request("status")
        assert st.get_hex("table_crc") == info.crc and st.get_int("table_points") == 40
        assert rig.request("id").get_hex("table_crc") == info.crc
        assert rig.read_table() == info
        # bad values never reach the device: the host refuses them, and so does the device
        with pytest.raises(ValueError, match="3100 mV"):
            rig.table([0.0, 3.1])
        rig.request("table begin 2")
        with pytest.raises(TableUploadError, match="incomplete"):
            rig.request("table commit 0000")
        assert rig.read_table() == info  # unchanged


def test_cli_table_upload_and_show(cli: Cli, tmp_path: Path) -> None:
    law = tmp_path / "law.csv"
    law.write_text("angle_deg,volts\n0,0\n90,3\n180,0\n270,-3\n")  # 4 uniform rows: 4 points
    r = cli("table", str(law), "--phase", "270", "--json")
    assert r.code == 0, r.err
    d = r.json()
    assert d["points"] == 4 and d["volts"] == [0.0, 3.0, 0.0, -3.0] and d["phase_deg"] == 270.0
    assert "warning" not in r.err
    png = tmp_path / "shown.png"
    show = cli("table", "--show", "--plot", str(png))
    assert show.code == 0, show.err
    assert f"CRC {d['crc']}" in show.out and "mode table" in show.out and "+3.000 V" in show.out
    assert png.stat().st_size > 5000
    # a sharp law resampled to 64 points: uploaded, with the 10 mV warning
    sharp = tmp_path / "sharp.csv"
    sharp.write_text("0,3\n179,3\n181,0\n359,0\n")
    r = cli("table", str(sharp))
    assert r.code == 0 and "warning: resampling to 64 points" in r.err
    # a value beyond 3 V: a usage error naming the row, nothing sent
    bad = tmp_path / "bad.csv"
    bad.write_text("angle_deg,volts\n0,0\n180,3.5\n")
    r = cli("table", str(bad))
    assert r.code == 2 and "row 3: 3.5 V" in r.err
    still = cli("table", "--show", "--json", "--plot", str(tmp_path / "still.png")).json()
    assert still["points"] == 64  # the sharp one still runs
