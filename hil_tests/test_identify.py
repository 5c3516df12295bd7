"""Identify and version: the `id` reply, the boot banner, boot state OFF at 0 V."""

from __future__ import annotations

import re

from meeso import PROTO_VERSION

from .support.dut import Dut


def test_identify_reports_protocol_firmware_and_boot_id(dut: Dut) -> None:
    ident = dut.rig.identify()
    assert ident.proto == PROTO_VERSION == 1
    assert re.fullmatch(r"\d+\.\d+\.\d+", ident.fw), ident.fw
    assert re.fullmatch(r"[0-9A-Fa-f]{8}", ident.boot), ident.boot
    assert ident.board in ("due", "native")
    assert ident.port in ("usb", "uart", "pipe")
    assert ident.build  # a git hash, or "unknown" for a build outside git
    if dut.is_bench:
        assert (ident.board, ident.port) == ("native", "pipe")
    # A second `id` on the same boot gives the same boot id: no reset counted.
    assert dut.rig.identify().boot == ident.boot
    assert dut.rig.device_resets == 0


def test_help_lists_every_documented_command(dut: Dut) -> None:
    words = set(dut.rig.help())
    documented = {"id", "status", "off", "dc", "sine", "square", "delay", "params", "param"}
    documented |= {"get", "set", "stream", "clear", "ping", "reset", "help"}
    assert documented <= words, documented - words


def test_boots_off_at_zero_volts(dut: Dut) -> None:
    """Right after boot: mode OFF, the 0 V code, no fault (on the bench the board
    has just booted; a rig booted before the suite: manual step 'device reset')."""
    dut.require_bench("device-reset")
    st = dut.rig.status()
    assert st.mode == "off"
    assert abs(st.v_cmd_v) < 0.002
    assert (st.faults, st.latched) == (0, 0)
    assert dut.rig.get("mode") == "off"
