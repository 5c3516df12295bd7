"""The contract (firmware/contract/contract.toml) against the firmware that was built from it.

The device's parameter table (`meeso params`, from the native firmware on the virtual bench)
must be the contract's (`meeso params --offline`, no board) row by row: names, types, units,
ranges, defaults, read-only flags and meanings, and every value right after boot must be its
default. The generator's stale-file check must be able to fail.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from meeso import contract
from meeso.device.protocol import Reply, parse_line, with_crc

if TYPE_CHECKING:
    from conftest import Cli

REPO = Path(__file__).resolve().parents[2]
GENERATOR = REPO / "firmware" / "contract" / "generate.py"
GENERATED = (
    "firmware/src/core/contract_gen.h",
    "firmware/native/meeso_native.h",
    "host/meeso/contract.py",
    "docs/protocol.md",
)


def _same_number(a: str, b: str) -> bool:
    return math.isclose(float(a), float(b), rel_tol=1e-6, abs_tol=0.0)


def _rows(result_json: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {row["name"]: row for row in result_json["params"]}


def test_device_table_is_the_contract(cli: Cli, cli_nobench: Cli) -> None:
    offline = cli_nobench("params", "--offline", "--json", port=False)
    assert offline.code == 0, offline.err
    assert offline.json()["source"] == "contract"
    device = cli("params", "--json")
    assert device.code == 0, device.err
    assert device.json()["source"] == "device"
    want, got = _rows(offline.json()), _rows(device.json())
    assert list(got) == list(want), "names or order differ"
    assert len(got) == len(contract.PARAMS) > 30
    for name, w in want.items():
        g = got[name]
        for key in ("index", "type", "unit", "readonly", "meaning"):
            assert g[key] == w[key], f"{name}: device {key}={g[key]!r}, contract {w[key]!r}"
        for key in ("min", "max"):  # enums: value indices, as `param` reports them
            assert _same_number(g[key], w[key]), f"{name}: {key} {g[key]} vs {w[key]}"
        if w["type"] == "f":
            assert _same_number(g["default"], w["default"]), name
            assert _same_number(g["value"], w["default"]), f"{name}: boots at {g['value']}"
        else:
            assert g["default"] == w["default"], name
            assert g["value"] == w["default"], f"{name}: boots at {g['value']}"


def test_contract_knows_the_documented_facts() -> None:
    # Independent oracles (docs/protocol.md as first published), not copies of the contract.
    assert contract.MODES == ("off", "dc", "sine", "square", "delay")
    assert contract.ERROR_NAMES[4] == "E_BUSY" and contract.E_BUSY == 4
    assert contract.FAULT_NAMES[0x01] == "sensor_nak" and contract.SENSOR_FAULT_MASK == 0x1F
    assert contract.LOCK_NAMES == ("none", "acquiring", "locked")
    assert contract.TELEMETRY_FIELDS[0] == "seq" and contract.TELEMETRY_FIELDS[-1] == "tick_us"
    sq = contract.PARAM_BY_NAME["square.phase_deg"]
    assert (sq.min, sq.max, sq.default) == (-360.0, 360.0, "270")
    assert contract.PARAM_BY_NAME["out.cal_code_b"].readonly
    assert not contract.PARAM_BY_NAME["out.limit_v"].readonly
    assert all(p.meaning for p in contract.PARAMS)


def test_param_reply_old_and_new_forms_parse() -> None:
    old = parse_line(
        with_crc("@7 ok param index=3 name=sine.phase_deg type=f unit=deg min=-360 max=360 value=0")
        + "\r\n"
    )
    assert isinstance(old, Reply) and old.values["value"] == "0"
    assert "default" not in old.values and "meaning" not in old.values
    new = parse_line(
        with_crc(
            "@7 ok param index=3 name=sine.phase_deg type=f unit=deg min=-360 "
            "max=360 value=0 default=0 ro=0 meaning=Eq. 10 phase phi=x y"
        )
        + "\r\n"
    )
    assert isinstance(new, Reply)
    assert new.values["meaning"] == "Eq. 10 phase phi=x y"  # runs to the end, '=' and all
    assert new.values["default"] == "0" and new.values["ro"] == "0"
    assert new.req_id == "7" and new.words == ()


def _copy_repo_part(tmp: Path) -> Path:
    repo = tmp / "repo"
    for rel in ("firmware/contract/contract.toml", *GENERATED):
        (repo / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(REPO / rel, repo / rel)
    return repo


def _check(repo: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(GENERATOR), "--repo", str(repo), "--check"],
        capture_output=True,
        text=True,
        check=False,
    )


def test_stale_generated_file_fails_the_check(tmp_path: Path) -> None:
    repo = _copy_repo_part(tmp_path)
    fresh = _check(repo)
    assert fresh.returncode == 0, fresh.stdout + fresh.stderr
    header = repo / "firmware/src/core/contract_gen.h"
    header.write_text(header.read_text().replace("kSquare = 3", "kSquare = 7"))
    stale = _check(repo)
    assert stale.returncode == 1
    assert "firmware/src/core/contract_gen.h" in stale.stdout and "FAIL" in stale.stdout
    # An edit of the contract alone (not regenerated) is stale too.
    shutil.copy(REPO / "firmware/src/core/contract_gen.h", header)
    toml = repo / "firmware/contract/contract.toml"
    toml.write_text(toml.read_text().replace('meaning = "Eq. 10 amplitude"', 'meaning = "A"'))
    edited = _check(repo)
    assert edited.returncode == 1
    for rel in ("contract_gen.h", "host/meeso/contract.py", "docs/protocol.md"):
        assert rel in edited.stdout
