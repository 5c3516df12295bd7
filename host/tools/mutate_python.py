#!/usr/bin/env python3
"""Mutation run (mutmut) of the Python packages: the protocol codec, the rig client, the
simulator's voltage laws, magnetics and gait. Prints a score per package.

    .venv/bin/python host/tools/mutate_python.py [--work build/mutate/python] [--only NAMES]

The repository is never touched: host/meeso, sim/meeso_sim and the chosen test files are
copied into WORK (afresh on every run), mutmut writes its mutants under WORK/mutants, and
the tests there import the mutated copies. Each package names the functions mutated and the
fast tests that judge them (PACKAGES below); mutmut runs, for each mutant, only those of
these tests that reach the mutated function. The firmware the simulator tests load is the
unmutated build/native/libmeeso_native.so (MEESO_NATIVE_LIB).
Score = killed / (killed + survived + no tests); timeouts count as killed (the mutant
changed the behaviour), and are shown; survivors that EQUIVALENT explains (no behaviour
changed) are shown as equivalent and not scored. Survivors are listed with their diff in
WORK/survivors.txt; docs/testing.md says which are equivalent.
"""

from __future__ import annotations

import argparse
import ast
import difflib
import fnmatch
import json
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
MUTMUT = Path(sys.executable).parent / "mutmut"


@dataclass(frozen=True)
class Package:
    name: str
    module: str  # path inside WORK (= inside host/ or sim/)
    tests: list[str]  # repo paths of test files (pytest node ids allowed)
    # mutmut's mutant-name globs of the functions mutated ("*" = every function of the module);
    # mutmut names functions x_name and methods xǁClassǁname
    functions: list[str] = field(default_factory=lambda: ["*"])
    skip_tests: list[str] = field(default_factory=list)  # slow tests left out, by name


DTYPE = "dtype"  # the rule: the line is the same once every dtype=float / None is dropped
# Survivors that change no behaviour, by the mutated line (before, after) and why. Matched
# per package, so each reason is checked against that package's code.
EQUIVALENT: dict[str, list[tuple[str, str, str]]] = {
    "magnetics": [
        (
            DTYPE,
            DTYPE,
            "dtype=float dropped: the inputs are numbers and the first operation with a float "
            "gives float64 anyway",
        ),
        (
            r'einsum\("[a-z.,>-]+"',
            r'einsum\("[A-Z.,>-]+"',
            "einsum subscripts upper-cased: the same subscripts, the same contraction",
        ),
    ],
    "laws": [
        (
            r"table_volts\(spec\.table_mv, th, spec\.phase_deg\), -3\.0, 3\.0\)",
            r"table_volts\(spec\.table_mv, th, spec\.phase_deg\), (None|-4\.0|-3\.0), "
            r"(None|4\.0|3\.0)\)",
            "the TABLE clip widened or dropped: LawSpec already refuses points beyond +-3000 mV "
            "(check_table_mv) and linear interpolation stays between two points",
        ),
        (DTYPE, DTYPE, "dtype=float dropped: the volts are float64 already"),
        (
            r"np\.(zeros|full)_like\(th",
            r"np\.(zeros|full)_like\(None",
            "the shape dropped: run_ideal, the only caller, broadcasts to the trials' shape",
        ),
        (
            r"bit = \(sensor_y_ut - offset_y_ut\) >= 0\.0",
            r"bit = \(sensor_y_ut - offset_y_ut\) >= 1\.0",
            "the threshold 1 uT off: Y swings +-1744 uT, ~11 uT per tick at its midpoint at "
            "1 Hz, so an edge moves by < 0.1 tick, below the law's one-tick resolution",
        ),
        (
            r"SensorGeometry\(params\.sensor, params\.actuator\.moment_am2\)",
            r"SensorGeometry\(params\.sensor, ?\)",
            "the default moment: the moment scales the dipole field about the background, so "
            "where Y crosses its midpoint (the only thing DELAY uses) does not move",
        ),
        (
            r"by, offset_y = nominal, 0\.0",
            r"by, offset_y = ",
            "the sensor signal of the non-DELAY laws, which never read it",
        ),
        (
            r"bit = \(sensor_y_ut - offset_y_ut\) >= 0\.0",
            r"bit = \(sensor_y_ut - offset_y_ut\) > 0\.0",
            "> for >= at the midpoint: differs only when the field equals it exactly",
        ),
        (
            r"v = np\.where\(frac < spec\.duty",
            r"v = np\.where\(frac <= spec\.duty",
            "<= for < at the falling edge: differs only at the instant frac == duty",
        ),
    ],
}


PROPERTY_TESTS = [
    "test_random_bytes_raise_only_malformed",
    "test_random_text_with_valid_crc_raises_only_malformed",
    "test_garbled_valid_lines_never_pass_the_crc_silently",
]
GAIT_FAST = ["sim/tests/test_gait.py::test_positive_ipmc_voltage_arches_the_body"]

# The functions mutated: the logic each package is trusted for. mutmut costs about a second per
# mutant on 2 shared cores (a forked pytest run), so the lists stay short; error-message text and
# plumbing are left out.
PROTOCOL_CORE = [
    "x_crc16",
    "x_with_crc",
    "x_strip_crc",
    "x__is_id",
    "x__to_hex",
    "x__to_int",
    "x_parse_line",
    "x_format_value",
    "x_parse_value",
]
RIG_CORE = ["xǁRigǁrequest", "xǁRigǁ_saw_boot"]

PACKAGES = [
    # the codec: framing, CRC, the dispatcher and the number parsers (the hypothesis properties
    # are left out: seconds per mutant, where the unit tests name each case in milliseconds)
    Package(
        "protocol",
        "meeso/device/protocol.py",
        ["host/tests/test_protocol.py", "host/tests/test_client.py"],
        PROTOCOL_CORE,
        skip_tests=PROPERTY_TESTS,
    ),
    # the client's request/reply core (ids, E_BUSY retries, errors), boot detection, values
    Package("rig", "meeso/device/rig.py", ["host/tests/test_rig_behaviour.py"], RIG_CORE),
    # the simulator's voltage laws (the ideal controller; the firmware controller is the
    # firmware's own, scored by mutate_core.py)
    Package(
        "laws",
        "meeso_sim/controllers.py",
        [
            "sim/tests/test_ideal_laws.py",
            "sim/tests/test_firmware_loop.py",
            "sim/tests/test_table_law.py",
            "sim/tests/test_table_firmware.py",
        ],
        ["x_ideal_volts", "x_run_ideal", "xǁLawSpecǁ*"],
    ),
    Package("magnetics", "meeso_sim/magnetics.py", ["sim/tests/test_magnetics.py"]),
    # the gait model's closed-form magnet energy (the whole-walk solver costs seconds per test)
    Package("gait", "meeso_sim/gait.py", GAIT_FAST, ["x__mag_energy", "x__sinc"]),
]

SETUP_CFG = """\
[mutmut]
source_paths =
    meeso
    meeso_sim
only_mutate =
{only}
pytest_add_cli_args =
    -p
    no:cacheprovider
    --hypothesis-seed=1
    -q
pytest_add_cli_args_test_selection =
{tests}
use_git_change_detection = false

[tool:pytest]
timeout = 600
markers =
    rig_magnet: rig fixture
    rig_loopback: rig fixture
    rig_ipmc: rig fixture
    bench_only: bench fixture
    slow: longer runs
"""


def status_of(code: int | None) -> str:
    if code in (1, 3):
        return "killed"
    if code == 0:
        return "survived"
    if code in (5, 33):
        return "no tests"
    if code in (36, 24, -24, 152, 255):
        return "timeout"
    if code is None:
        return "not checked"
    if code == 34:
        return "skipped"
    return "suspicious"


def prepare(work: Path, pkgs: list[Package]) -> None:
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(REPO / "host" / "meeso", work / "meeso", ignore=ignore)
    shutil.copytree(REPO / "sim" / "meeso_sim", work / "meeso_sim", ignore=ignore)
    tests: list[str] = []
    for p in pkgs:
        for t in p.tests:
            path = t.split("::")[0]
            nodes = [t]
            if p.skip_tests and "::" not in t:
                names = re.findall(r"^def (test_\w+)", (REPO / path).read_text(), re.M)
                nodes = [f"{path}::{n}" for n in names if n not in p.skip_tests]
            dest = work / "tests" / path
            dest.parent.mkdir(parents=True, exist_ok=True)
            if not dest.exists():
                shutil.copy2(REPO / path, dest)
            conftest = REPO / Path(path).parent / "conftest.py"
            if conftest.exists() and not (dest.parent / "conftest.py").exists():
                shutil.copy2(conftest, dest.parent / "conftest.py")
            for node in ("tests/" + n for n in nodes):
                if node not in tests:
                    tests.append(node)
    only = "\n".join(f"    {p.module}" for p in pkgs)
    sel = "\n".join(f"    {t}" for t in tests)
    (work / "setup.cfg").write_text(SETUP_CFG.format(only=only, tests=sel))


def module_name(pkg: Package) -> str:
    return pkg.module.removesuffix(".py").replace("/", ".")


def patterns(pkgs: list[Package]) -> list[str]:
    return [f"{module_name(p)}.{f}__mutmut_*" for p in pkgs for f in p.functions]


def results(work: Path, pkg: Package) -> dict[str, str]:
    meta = work / "mutants" / (pkg.module + ".meta")
    data = json.loads(meta.read_text())
    out: dict[str, str] = {}
    for f in pkg.functions:
        glob = f"{module_name(pkg)}.{f}__mutmut_*"
        keys = [k for k in data["exit_code_by_key"] if fnmatch.fnmatchcase(k, glob)]
        if not keys:
            sys.exit(f"{pkg.name}: no function matches {f!r} (renamed?): update PACKAGES")
        out.update((k, status_of(data["exit_code_by_key"][k])) for k in keys)
    return out


def function_sources(mutated_module: Path) -> dict[str, str]:
    """Source of every function in mutmut's rewritten module (originals and mutants)."""
    text = mutated_module.read_text()
    lines = text.splitlines()
    return {
        n.name: "\n".join(lines[n.lineno - 1 : n.end_lineno])
        for n in ast.walk(ast.parse(text))
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef) and "__mutmut_" in n.name
    }


def mutant_diff(sources: dict[str, str], key: str) -> str:
    """The changed lines of mutant `key` against the original function, as - / + lines."""
    fn = key.rsplit(".", 1)[1]
    orig = fn.rsplit("__mutmut_", 1)[0] + "__mutmut_orig"
    a = sources.get(orig, "").replace(orig, "f").splitlines()
    b = sources.get(fn, "").replace(fn, "f").splitlines()
    lines = [x for x in difflib.unified_diff(a, b, lineterm="", n=0) if x[:1] in "-+"]
    return "\n".join(x for x in lines if not x.startswith(("---", "+++")))


def changed_lines(diff: str) -> tuple[str, str]:
    minus = [x[1:] for x in diff.splitlines() if x.startswith("-") and not x.startswith("---")]
    plus = [x[1:] for x in diff.splitlines() if x.startswith("+") and not x.startswith("+++")]
    return "\n".join(minus), "\n".join(plus)


def _no_dtype(line: str) -> str:
    return re.sub(r",?\s*dtype=(float|None)\s*", "", line).replace(" ", "").replace(",)", ")")


def equivalence(pkg: Package, diff: str) -> str:
    before, after = changed_lines(diff)
    for rx_before, rx_after, why in EQUIVALENT.get(pkg.name, []):
        if rx_before == DTYPE:
            if "dtype=float" in before and _no_dtype(before) == _no_dtype(after):
                return why
        elif re.search(rx_before, before) and re.search(rx_after, after):
            return why
    return ""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=REPO / "build" / "mutate" / "python")
    ap.add_argument("--only", default="", help="comma-separated package names")
    ap.add_argument("--max-children", type=int, default=2)
    args = ap.parse_args()
    pkgs = PACKAGES
    if args.only:
        want = args.only.split(",")
        pkgs = [p for p in PACKAGES if p.name in want]
        unknown = set(want) - {p.name for p in pkgs}
        if unknown:
            sys.exit(f"unknown packages {sorted(unknown)}; use {[p.name for p in PACKAGES]}")
    for p in pkgs:
        if not (REPO / ("host" if p.module.startswith("meeso/") else "sim") / p.module).exists():
            sys.exit(f"{p.name}: {p.module} is gone; update PACKAGES in {Path(__file__).name}")
    lib = Path(os.environ.get("MEESO_NATIVE_LIB", REPO / "build" / "native" / "libmeeso_native.so"))
    if not lib.exists():
        sys.exit(f"{lib} is missing: build it with `make native`")
    work = args.work.resolve()
    prepare(work, pkgs)
    env = dict(os.environ, MEESO_NATIVE_LIB=str(lib.resolve()))
    t0 = time.monotonic()
    print(f"python mutation run: {', '.join(p.name for p in pkgs)} (workspace {args.work})")
    cmd = [str(MUTMUT), "run", "--max-children", str(args.max_children), *patterns(pkgs)]
    log = work / "mutmut.log"
    with log.open("w") as f:
        rc = subprocess.run(cmd, cwd=work, env=env, stdout=f, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        print(log.read_text()[-4000:])
        sys.exit(f"mutmut failed (exit {rc}); its output is in {log}")
    lines: list[str] = []
    report: list[str] = []
    for p in pkgs:
        res = results(work, p)
        sources = function_sources(work / "mutants" / p.module)
        for name, st in sorted(res.items()):
            if st in ("survived", "no tests", "suspicious"):
                diff = mutant_diff(sources, name)
                why = equivalence(p, diff)
                if why:
                    res[name] = "equivalent"
                report.append(f"## {p.name}: {name} ({res[name]}{': ' + why if why else ''})")
                report.append(diff)
        n = {s: sum(1 for v in res.values() if v == s) for s in set(res.values())}
        killed = n.get("killed", 0) + n.get("timeout", 0)
        scored = killed + n.get("survived", 0) + n.get("no tests", 0)
        pct = 100.0 * killed / scored if scored else 0.0
        extra = ", ".join(f"{k} {v}" for k, v in sorted(n.items()) if k != "killed")
        lines.append(f"  {p.name:10s} {killed:4d} / {scored:4d} killed = {pct:5.1f} %  ({extra})")
    (work / "survivors.txt").write_text("\n".join(report))
    print(f"score per package ({(time.monotonic() - t0) / 60:.1f} min):")
    print("\n".join(lines))
    print(f"survivors with their diffs: {work / 'survivors.txt'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
