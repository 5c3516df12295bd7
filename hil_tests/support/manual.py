"""Skip reasons that point at the documented manual step in docs/testing.md.

A behaviour the bench can force (a fault, the true magnet angle) has no
software switch on a real rig: the test skips there and names the section
of docs/testing.md that says how to check it by hand.
"""

from __future__ import annotations

DOC = "docs/testing.md"

MANUAL_STEPS: dict[str, str] = {
    "sensor-nak": "Manual fault: sensor NAK / unplug",
    "stuck-bus": "Manual fault: stuck bus",
    "sensor-stale": "Manual fault: sensor NAK / unplug",
    "device-reset": "Manual fault: device reset",
    "frequency-steps": "Manual check: frequency steps",
    "true-angle": "Manual check: true magnet angle",
    "output-calibration": "Manual check: output calibration",
    "watchdog": "Manual check: watchdog",
    "loopback-fault": "Manual check: output self-test",
}


def manual_reason(step: str) -> str:
    title = MANUAL_STEPS[step]
    return f"needs the virtual bench on this point; on a rig do the manual step '{title}' in {DOC}"
