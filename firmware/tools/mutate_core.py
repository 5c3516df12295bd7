#!/usr/bin/env python3
"""Mutation run of the portable firmware core: plant each bug of core_mutations.py, rebuild
the GoogleTest binary, run the tests named for it, and count it killed when they fail.

    python3 firmware/tools/mutate_core.py [--work build/mutate/core] [--only ID,ID] [--list]

The source tree is never touched: firmware/ is mirrored into WORK/src (files copied only when
their content differs, so the build there stays incremental), every mutation is applied to
that copy and undone in a `finally` (also on Ctrl-C and SIGTERM), and the next run's mirror
step overwrites anything a killed run left behind. Only the test binary and the library its
NativeAbi tests load are rebuilt (`ninja meeso_tests meeso_native`: the mutated object and two
links). Prints one line per mutation, a score per source file and in total, and each survivor
with a hint of what else fails.
With --then CMD the mutant is judged by CMD instead (for example a hil_tests file, which
loads the mutant through MEESO_NATIVE_LIB).
Exit status: 0 when every mutation applied and built, 2 when an entry is stale (its pattern
not found the expected number of times, or the mutant does not compile): fix the list.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from core_mutations import MUTATIONS, Mutation

FIRMWARE = Path(__file__).resolve().parents[1]
TEST_TIMEOUT_S = 300
BUILD_TIMEOUT_S = 900


@dataclass
class Outcome:
    mutation: Mutation
    status: str  # killed | survived | equivalent | stale
    detail: str
    seconds: float


def _terminate(signum: int, _frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def mirror(src: Path, dst: Path) -> None:
    """dst becomes a copy of src; unchanged files keep their mtime (incremental builds)."""
    keep: set[Path] = set()
    for root, dirs, files in os.walk(src):
        dirs[:] = [d for d in dirs if d not in ("build", "__pycache__", ".pio")]
        rel = Path(root).relative_to(src)
        (dst / rel).mkdir(parents=True, exist_ok=True)
        keep.add(dst / rel)
        for name in files:
            s, d = Path(root) / name, dst / rel / name
            keep.add(d)
            if not d.exists() or not filecmp.cmp(s, d, shallow=False):
                shutil.copy2(s, d)
                os.utime(d)  # newer than any object built from an older copy
    for root, dirs, files in os.walk(dst, topdown=False):
        for name in files:
            p = Path(root) / name
            if p not in keep:
                p.unlink()
        for name in dirs:
            p = Path(root) / name
            if p not in keep and not any(p.iterdir()):
                p.rmdir()


def run(cmd: list[str], timeout_s: float, cwd: Path | None = None) -> tuple[int, str]:
    try:
        p = subprocess.run(
            cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout_s, check=False
        )
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout if isinstance(exc.stdout, str) else ""
        return 124, out + f"\n(timed out after {timeout_s:.0f} s)"
    return p.returncode, p.stdout + p.stderr


def first_failure(output: str) -> str:
    """The first gtest failure message (file:line: Failure and what follows), one line."""
    lines = output.splitlines()
    for i, line in enumerate(lines):
        if "Failure" in line or "timed out" in line or "Segmentation" in line:
            msg = " | ".join(x.strip() for x in lines[i : i + 6] if x.strip())
            return msg[:400]
    failed = [x for x in lines if x.startswith("[  FAILED  ]")]
    return failed[0] if failed else (lines[-1] if lines else "")


def failed_tests(output: str) -> list[str]:
    found = re.findall(r"^\[  FAILED  \] (\S+\.[^\s,]+)", output, re.M)
    return sorted(set(found))


class Workspace:
    def __init__(self, work: Path) -> None:
        self.src = work / "src"
        self.build = work / "build"

    def prepare(self) -> None:
        mirror(FIRMWARE, self.src)
        if not (self.build / "build.ninja").exists():
            rc, out = run(
                [
                    "cmake", "-S", str(self.src), "-B", str(self.build), "-G", "Ninja",
                    "-DCMAKE_BUILD_TYPE=Release",
                ],
                BUILD_TIMEOUT_S,
            )  # fmt: skip
            if rc != 0:
                sys.exit(f"cmake failed:\n{out}")

    def make(self) -> tuple[int, str]:
        # the tests and the shared library the NativeAbi tests load, both on the mutant
        return run(["ninja", "-C", str(self.build), "meeso_tests", "meeso_native"], BUILD_TIMEOUT_S)

    def test(self, gtest_filter: str | None) -> tuple[int, str]:
        cmd = [str(self.build / "meeso_tests"), "--gtest_brief=1"]
        if gtest_filter:
            cmd.append(f"--gtest_filter={gtest_filter}")
        return run(cmd, TEST_TIMEOUT_S)


def apply_one(ws: Workspace, m: Mutation, then: str | None = None) -> Outcome:
    t0 = time.monotonic()
    path = ws.src / m.file
    original = path.read_text()
    found = original.count(m.find)
    if found != m.count:
        return Outcome(m, "stale", f"pattern found {found} times, want {m.count}: {m.find!r}", 0)
    try:
        path.write_text(original.replace(m.find, m.replace))
        rc, out = ws.make()
        if rc != 0:
            err = [x for x in out.splitlines() if "error" in x][:2]
            return Outcome(m, "stale", "mutant does not compile: " + " | ".join(err), 0)
        if then:  # another test of the mutant, through the library it loads
            env = dict(os.environ, MEESO_NATIVE_LIB=str(ws.build / "libmeeso_native.so"))
            p = subprocess.run(then, shell=True, env=env, capture_output=True, text=True)
            tail = " | ".join((p.stdout + p.stderr).strip().splitlines()[-4:])
            status = "killed" if p.returncode != 0 else "survived"
            detail = f"`{then}` exit {p.returncode}: {tail}"
            return Outcome(m, status, detail, time.monotonic() - t0)
        rc, out = ws.test(m.tests)
        if re.search(r"\] 0 tests from", out):
            return Outcome(m, "stale", f"the filter {m.tests!r} selects no test", 0)
        if rc != 0:
            if m.equivalent:
                note = f"claimed equivalent, but killed: {first_failure(out)}"
                return Outcome(m, "stale", note, 0)
            return Outcome(m, "killed", first_failure(out), time.monotonic() - t0)
        if m.equivalent:
            return Outcome(m, "equivalent", m.equivalent, time.monotonic() - t0)
        rc_all, out_all = ws.test(None)
        hint = (
            "the full suite fails too: " + ", ".join(failed_tests(out_all)[:5])
            if rc_all != 0
            else "no native test fails"
        )
        return Outcome(m, "survived", hint, time.monotonic() - t0)
    finally:
        path.write_text(original)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=FIRMWARE.parent / "build" / "mutate" / "core")
    ap.add_argument("--only", default="", help="comma-separated mutation ids")
    ap.add_argument("--list", action="store_true", help="print the mutations and exit")
    ap.add_argument("--verbose", action="store_true", help="print each kill's failure message")
    ap.add_argument(
        "--then",
        metavar="CMD",
        help="instead of the named gtests, run this shell command on each mutant, with "
        "MEESO_NATIVE_LIB pointing at the mutant's libmeeso_native.so (killed = non-zero exit)",
    )
    args = ap.parse_args()
    chosen = MUTATIONS
    if args.only:
        want = set(args.only.split(","))
        chosen = [m for m in MUTATIONS if m.id in want]
        missing = want - {m.id for m in chosen}
        if missing:
            sys.exit(f"unknown mutation ids: {', '.join(sorted(missing))}")
    if args.list:
        for m in chosen:
            print(f"{m.id:32s} {m.file:32s} {m.tests}\n{'':32s} {m.bug}")
        return 0
    ids = [m.id for m in MUTATIONS]
    dup = {i for i in ids if ids.count(i) > 1}
    if dup:
        sys.exit(f"duplicate mutation ids: {', '.join(sorted(dup))}")

    signal.signal(signal.SIGTERM, _terminate)
    ws = Workspace(args.work.resolve())
    t_start = time.monotonic()
    ws.prepare()
    print(f"firmware core mutation run: {len(chosen)} mutations, workspace {args.work}")
    rc, out = ws.make()
    if rc != 0:
        sys.exit(f"the unmutated copy does not build:\n{out[-3000:]}")
    rc, out = ws.test(None)
    if rc != 0:
        sys.exit(f"the native tests fail on the unmutated code:\n{first_failure(out)}")
    print(f"baseline: the native suite passes ({time.monotonic() - t_start:.0f} s incl. build)")

    outcomes: list[Outcome] = []
    try:
        for m in sorted(chosen, key=lambda x: x.file):  # one file at a time: fewer rebuilds
            o = apply_one(ws, m, args.then)
            outcomes.append(o)
            line = f"{o.status.upper():9s} {m.id:32s} {o.seconds:5.1f} s"
            if o.status != "killed" or args.verbose:
                line += f"  {o.detail}"
            print(line, flush=True)
    finally:
        ws.prepare()  # the copy back to the source, whatever happened
    return report(outcomes, time.monotonic() - t_start)


def report(outcomes: list[Outcome], seconds: float) -> int:
    per_file: dict[str, list[Outcome]] = defaultdict(list)
    for o in outcomes:
        per_file[Path(o.mutation.file).name].append(o)
    print("\nscore per file (killed / scored; equivalent mutants are not scored):")
    for name in sorted(per_file):
        os_ = [o for o in per_file[name] if o.status in ("killed", "survived")]
        k = sum(o.status == "killed" for o in os_)
        print(f"  {name:28s} {k:3d} / {len(os_):3d}")
    applied = [o for o in outcomes if o.status in ("killed", "survived")]
    killed = sum(o.status == "killed" for o in applied)
    pct = 100.0 * killed / len(applied) if applied else 0.0
    print(f"firmware core: {killed} / {len(applied)} killed = {pct:.1f} % ({seconds / 60:.1f} min)")
    for o in outcomes:
        if o.status == "survived":
            print(f"  survivor {o.mutation.id}: {o.mutation.bug} ({o.detail})")
    for o in outcomes:
        if o.status == "equivalent":
            print(f"  equivalent {o.mutation.id}: {o.mutation.bug}: {o.detail}")
    stale = [o for o in outcomes if o.status == "stale"]
    for o in stale:
        print(f"  STALE {o.mutation.id} in {o.mutation.file}: {o.detail}", file=sys.stderr)
    if stale:
        print(f"{len(stale)} stale entries in firmware/tools/core_mutations.py", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
