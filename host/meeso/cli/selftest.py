"""`selftest`: the output self-test over the read-back (docs/firmware.md)."""

from __future__ import annotations

import argparse
from typing import Any

from .. import contract
from ..errors import UsageError
from .common import EXIT_DEVICE, EXIT_OK, Progress, connect, emit

REFUSAL = (
    "the self-test drives the output to +-3 V, which moves the robot and loads the IPMC: "
    "disconnect the IPMC (or put the dummy load on the amplifier output) and confirm with "
    "--dummy-load"
)


def cmd_selftest(args: argparse.Namespace) -> int:
    from ..tools.selftest import selftest  # the tools layer only when running it

    if not args.dummy_load:
        raise UsageError(REFUSAL)
    progress = Progress(args)
    # keep_running=False: the output ends OFF and the host timeout is armed while it runs,
    # so a killed selftest leaves the rig OFF within a second.
    with connect(args, keep_running=False) as rig:
        result = selftest(rig, steps=args.steps, span_v=args.span, progress=progress)
    progress.done()
    lines = [" commanded V  code  expected V  measured V  residual V"]
    for p in result.points:
        lines.append(
            f"     {p.commanded_v:+6.3f}  {p.dac_code:4d}     {p.expected_v:+7.4f}"
            f"     {p.measured_v:+7.4f}     {p.residual_v:+7.4f}"
        )
    lim = result.limits
    lines.append(
        f"gain {result.gain:.4f} (limit 1 +- {lim.gain_tol:g}), offset {result.offset_v:+.4f} V "
        f"(limit +-{lim.offset_v:g} V), linearity {result.linearity_v:.4f} V "
        f"(limit {lim.linearity_v:g} V)"
    )
    lines.append("PASS" if result.passed else "FAIL: " + "; ".join(result.failures))
    lines.append("output left OFF")
    emit(args, result.as_dict(), "\n".join(lines))
    return EXIT_OK if result.passed else EXIT_DEVICE


def _levels(text: str) -> int:
    n = int(text)
    if n < 3:
        raise argparse.ArgumentTypeError("at least 3 levels")
    return n


def _span(text: str) -> float:
    v = float(text)
    if not 0.0 < v <= contract.HARD_LIMIT_V:
        raise argparse.ArgumentTypeError(f"the span must be in (0, {contract.HARD_LIMIT_V:g}] V")
    return v


def add_parsers(sub: argparse._SubParsersAction[Any], common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "selftest",
        parents=[common],
        help="step the output over +-3 V and check the read-back (IPMC disconnected!)",
        description="Steps DC over --steps levels from -SPAN to +SPAN V, reads the output "
        "back through the loopback divider on A0 and fits it against the output calibration: "
        "gain, offset and linearity, PASS or FAIL (exit code 1). Needs the loopback wiring "
        "(docs/firmware.md). Leaves the output OFF.",
    )
    p.add_argument(
        "--dummy-load",
        action="store_true",
        help="confirm that the IPMC is disconnected or replaced by a dummy load (required)",
    )
    p.add_argument("--steps", type=_levels, default=13, metavar="N", help="levels (default 13)")
    p.add_argument(
        "--span", type=_span, default=3.0, metavar="V", help="largest |V| (default 3, at most 3)"
    )
    p.set_defaults(func=cmd_selftest)
