"""Fault injection on the bench, timed in device ticks.

`inject(bench, fault, active)` runs on the bench thread between two ticks and
returns the number of the first tick that runs with the fault in place (the
firmware's tick counter at that moment), so "within 2 ticks" is exact.
"""

from __future__ import annotations

from meeso.vbench import VirtualBench


def inject(bench: VirtualBench, fault: str, active: bool = True) -> int:
    def act() -> int:
        bench.fw.inject_fault(fault, active)
        return bench.fw.get_state().tick

    return bench.call(act)
