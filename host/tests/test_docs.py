"""The documentation is tested: what a newcomer copies from README.md and docs/ works.

- Every command in a fenced ``bash`` block (and in the first column of a README
  table) is listed in COMMANDS below with the output that proves it worked, and is
  run against a `meeso bench` started as the README says; or the doc marks it
  ``needs a rig`` (a board, arduino-cli) or ``interactive`` (a terminal program,
  checked by hil_tests/manual/terminal_check.sh). A command added to a doc and not here fails
  `test_every_documented_command_is_checked`; a command edited in a doc no longer
  matches and fails the same way; a command the CLI no longer accepts fails its run.
- Long runs are shortened the way a user would (`--trials 30` -> 2, `--duration 10`
  -> 2): SHORTER lists every such substitution; the command's shape is kept.
- ``python`` blocks run too (the same substitutions).
- Every relative link and every repository path named in a doc exists, and every
  inline `meeso ...` names a real sub-command.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from meeso.cli.main import build_parser

REPO = Path(__file__).resolve().parents[2]
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
SHELL_LANGS = {"bash", "sh", "shell", "console"}
MARKS = ("needs a rig", "interactive", "needs a cluster")
VENV_BIN = Path(sys.executable).parent

# Shorter runs of the same commands (documented figures are for 30 trials).
SHORTER = [
    ("--trials 30", "--trials 2"),
    ("--trials 5", "--trials 2"),
    ("--duration 10", "--duration 2"),
    ("--duration 5", "--duration 2"),
    ("--revolutions 3", "--revolutions 1.2"),
    # 10 s: under that, the stream's start trips the soak's 90 % frame bound
    ("DURATION=600", "DURATION=10"),
    (", 30, ", ", 2, "),
    ("table1(5,", "table1(2,"),
]


@dataclass
class Check:
    """What a documented command must print (regex on stdout+stderr) and leave behind."""

    expect: str
    files: tuple[str, ...] = ()
    before: tuple[str, ...] = ()  # bench set-up commands run first (e.g. stop the magnet)
    after: tuple[str, ...] = ()
    stdin: str = ""
    cwd_repo: bool = False  # make/ctest/pytest targets run in the repository itself
    json_file: str | None = None  # a file that must be JSON whose numbers are numbers
    exit_code: int = 0  # a documented failure (`meeso selftest` on a faulty chain) exits 1


STOP_MAGNET = ("meeso bench magnet --hz 0 --angle-deg 0",)
TURN_MAGNET = ("meeso bench magnet --hz 1",)

COMMANDS: dict[str, Check] = {
    # README.md
    ".venv/bin/meeso ports": Check(r"meeso-bench-\d+\s+virtual bench .*--port auto uses"),
    ".venv/bin/meeso info": Check(r"board native over pipe, boot id [0-9A-F]{8}"),
    ".venv/bin/meeso calibrate sensor": Check(r"RMS residual .*written to the device"),
    ".venv/bin/meeso calibrate zero": Check(
        r"reads as 0 deg with cal\.zero_rad .*\(written\)", before=STOP_MAGNET, after=TURN_MAGNET
    ),
    ".venv/bin/meeso bench magnet --hz 0 --angle-deg 0": Check(r"magnet stopped at 0 deg"),
    ".venv/bin/meeso bench magnet --hz 1": Check(r"magnet turning at 1 Hz"),
    "meeso bench magnet --hz 0 --angle-deg 90": Check(
        r"magnet stopped at 90 deg", after=TURN_MAGNET
    ),
    "meeso bench magnet --hz 1": Check(r"magnet turning at 1 Hz"),
    ".venv/bin/meeso params --json > rig.json": Check(r"^$", json_file="rig.json"),
    ".venv/bin/meeso square --amplitude 3 --phase 270": Check(
        r"ok square amplitude_v=3 phase_deg=270 duty=0\.5.*left running"
    ),
    ".venv/bin/meeso stream --duration 10 --rate 1000 --out run.csv --plot": Check(
        r"wrote run\.csv: \d+ frames .* at 1000 Hz.*plot run\.png", files=("run.csv", "run.png")
    ),
    ".venv/bin/meeso off": Check(r"ok off"),
    "meeso sim sweep --scheme dc --values=-3,-2,-1,0,1,2,3 --trials 30 --controller ideal "
    "--out out/": Check(r"dc value 3\.0 V .*speed at x0", files=("out/results.json",)),
    "meeso bench run sim/scenarios/delay_law_1hz.json --out out/": Check(
        r"wrote out/trace\.csv.*out/trace\.png", files=("out/trace.csv", "out/trace.png")
    ),
    "meeso params --offline": Check(r"sup\.host_timeout_ms .*tele\.rate_hz .*term\.echo"),
    "meeso monitor --duration 2": Check(r"theta .* deg .*lock locked .*monitor ended"),
    # docs/calibration.md
    "meeso params --json > rig.json": Check(r"^$", json_file="rig.json"),
    "meeso params --restore rig.json": Check(r"restored:"),
    "meeso off": Check(r"off"),
    "meeso params --save": Check(
        r"saved in flash as record \d+; the next boot loads it", before=("meeso off",)
    ),
    "meeso status": Check(
        r"mode off .*\ncalibration from flash \(record \d+\)",
        before=("meeso off", "meeso params --save"),
    ),
    "meeso calibrate sensor --revolutions 3": Check(r"over 1\.\d+ revolution.*written"),
    "meeso calibrate zero --angle 90": Check(
        r"reads as 90 deg", before=("meeso bench magnet --hz 0 --angle-deg 90",), after=TURN_MAGNET
    ),
    "meeso stream --duration 5 --rate 200 --out check.csv --plot": Check(
        r"wrote check\.csv: .* at 200 Hz", files=("check.csv", "check.png")
    ),
    "meeso calibrate output": Check(
        r"measured volts.*\n.*output calibration: code \d+ -> -2\.0000 V", stdin="-2\n2\n"
    ),
    "meeso calibrate output --measured=-1.98,2.03": Check(r"code \d+ -> -1\.9800 V"),
    # docs/firmware.md (output self-test) and README.md
    ".venv/bin/meeso selftest --dummy-load": Check(
        r"gain (0\.99|1\.00)\d\d .*offset [+-]0\.0\d\d\d V .*linearity 0\.00\d\d V "
        r".*\nPASS\noutput left OFF"
    ),
    "meeso selftest --dummy-load": Check(r"\nPASS\noutput left OFF"),
    ".venv/bin/meeso bench fault amp_gain": Check(
        r"bench fault amp_gain active", after=("meeso bench fault amp_gain --clear",)
    ),
    ".venv/bin/meeso selftest --dummy-load --steps 5": Check(
        r"FAIL: gain 1\.09\d\d|FAIL: gain 1\.10\d\d",
        before=("meeso bench fault amp_gain",),
        after=("meeso bench fault amp_gain --clear",),
        exit_code=1,
    ),
    ".venv/bin/meeso bench fault amp_gain --clear": Check(r"bench fault amp_gain cleared"),
    # docs/reproducing-the-paper.md
    ".venv/bin/meeso sim table1 --trials 30 --out build/table1": Check(
        r"SQW", files=("build/table1/table1.txt", "build/table1/table1.json")
    ),
    ".venv/bin/meeso sim sweep --scheme dc --trials 30 --out build/fig4a": Check(
        r"dc value", files=("build/fig4a/fig4_dc.png",)
    ),
    ".venv/bin/meeso sim sweep --scheme sine --trials 30 --out build/fig4b": Check(
        r"sine .*phase 270", files=("build/fig4b/fig4_sine.png",)
    ),
    ".venv/bin/meeso sim sweep --scheme square --trials 30 --out build/fig4c": Check(
        r"square .*phase 270", files=("build/fig4c/fig4_square.png",)
    ),
    ".venv/bin/meeso sim sweep --scheme square --trials 30 --controller firmware "
    "--out build/fig4c-fw": Check(r"square .*phase 0", files=("build/fig4c-fw/results.json",)),
    ".venv/bin/meeso bench run sim/scenarios/delay_law_1hz.json --out build/delay": Check(
        r"wrote build/delay/trace\.csv", files=("build/delay/trace.csv", "build/delay/trace.png")
    ),
    ".venv/bin/meeso plot build/delay/trace.csv": Check(r"wrote build/delay/trace\.png"),
    # docs/testing.md
    "make native": Check(r"", cwd_repo=True),
    "ctest --test-dir build/native -R Supervisor --output-on-failure": Check(
        r"100% tests passed", cwd_repo=True
    ),
    "make soak DURATION=600": Check(r"soak \d+ s .*frames \d+, seq gaps", cwd_repo=True),
    ".venv/bin/pytest hil_tests -k faults -s": Check(r"\d+ passed", cwd_repo=True),
}

# Not run here, with the reason; each is run by make test itself.
RUN_ELSEWHERE = {
    "meeso sim search --budget 200 --trials 10 --out out/search": (
        "sim/tests/test_search.py runs a small search through the same entry point"
    ),
    "meeso sim sweep ... --executor dask --scheduler tcp://HOST:8786": (
        "sim/tests/test_executor.py runs sweeps on a two-worker LocalCluster"
    ),
    "make mutate": "the mutation run (~25 min of CPU, not part of `make test`)",
    "python3 firmware/tools/mutate_core.py --list": "part of `make mutate`",
    "python3 firmware/tools/mutate_core.py --only pt-lock-on-unlock-threshold --verbose": (
        "part of `make mutate`"
    ),
    ".venv/bin/python host/tools/mutate_python.py --only laws": "part of `make mutate`",
    "python3 firmware/tools/mutate_core.py --only sup-sensor-faults-ignored,vl-square-phase-sign "
    '--then ".venv/bin/pytest -q -x hil_tests/test_sensor_faults.py hil_tests/test_law_phase.py"': (
        "part of `make mutate`"
    ),
    "make test": "this test runs inside `make test`",
    "make demo": "host/tests/test_demo.py runs the demo's entry point (meeso.demo.main)",
    "make bench": "a benchmark target (minutes of CPU): it prints figures, it asserts nothing",
    "make target-test": "a step of `make test` (the QEMU comparison)",
    "make generate": "its check, `make check-generated`, is the first step of `make test`",
    "make target-bench": "a step of `make bench` (the Cortex-M3 budget under QEMU)",
}


@dataclass
class DocCommand:
    doc: str
    text: str
    marked: bool


@dataclass
class DocBlock:
    doc: str
    lang: str
    lines: list[str] = field(default_factory=list)


def _blocks(path: Path) -> Iterator[DocBlock]:
    block: DocBlock | None = None
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            if block is None:
                block = DocBlock(path.name, line[3:].strip())
            else:
                yield block
                block = None
        elif block is not None:
            block.lines.append(line)
    assert block is None, f"{path.name}: a ``` block is not closed"


def _split_comment(line: str) -> tuple[str, str]:
    if line.startswith("#"):  # a whole-line comment
        return "", line[1:]
    m = re.search(r"\s+#\s", line)
    return (line[: m.start()], line[m.end() :]) if m else (line, "")


def documented_commands() -> list[DocCommand]:
    found: list[DocCommand] = []
    for path in DOCS:
        for block in _blocks(path):
            if block.lang not in SHELL_LANGS:
                continue
            joined: list[str] = []
            for line in block.lines:
                if joined and joined[-1].endswith("\\"):
                    joined[-1] = joined[-1][:-1].rstrip() + " " + line.strip()
                else:
                    joined.append(line)
            for line in joined:
                cmd, comment = _split_comment(line.strip())
                cmd = " ".join(cmd.split())
                if cmd:
                    found.append(DocCommand(path.name, cmd, any(m in comment for m in MARKS)))
        if path.name == "README.md":  # commands in the first column of its tables
            for m in re.finditer(
                r"^\| `((?:make|meeso|\.venv/bin/meeso) [^`]+)` \|", _text(path), re.M
            ):
                found.append(DocCommand(path.name, m.group(1), False))
    return found


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def test_every_documented_command_is_checked() -> None:
    docs = documented_commands()
    assert len(docs) > 20  # the collector found the blocks
    unknown = sorted(
        {f"{c.doc}: {c.text}" for c in docs if not c.marked}
        - {f"{c.doc}: {c.text}" for c in docs if c.text in COMMANDS or c.text in RUN_ELSEWHERE}
    )
    assert not unknown, (
        "documented commands that no test runs (add them to COMMANDS in this file with the "
        "output that proves they work, or mark them `# needs a rig` in the doc):\n  "
        + "\n  ".join(unknown)
    )
    texts = {c.text for c in docs}
    stale = sorted(set(COMMANDS) - texts)
    assert not stale, f"COMMANDS lists commands no doc shows any more: {stale}"


def test_rig_only_commands_are_marked() -> None:
    marked = {c.text for c in documented_commands() if c.marked}
    assert "make flash PORT=/dev/ttyACM0" in marked and "make firmware" in marked


# ------------------------------------------------------------------ runs ----
def _shorter(text: str) -> str:
    for long, short in SHORTER:
        text = text.replace(long, short)
    return text


@pytest.fixture(scope="module")
def docs_env(tmp_path_factory: pytest.TempPathFactory, native_lib: str) -> Iterator[dict[str, str]]:
    """A user's shell: cwd with the repo's sim/ and .venv, and one `meeso bench` running."""
    from meeso.device.ports import list_ports

    if list_ports():
        pytest.skip("a real Arduino Due is attached: the docs test would drive it, not the bench")
    work = tmp_path_factory.mktemp("docs-cwd")
    run_dir = tmp_path_factory.mktemp("xdg-run")
    os.chmod(run_dir, 0o700)
    (work / "sim").symlink_to(REPO / "sim")
    (work / ".venv").symlink_to(REPO / ".venv")
    env = dict(os.environ)
    env.update(
        XDG_RUNTIME_DIR=str(run_dir),
        PATH=f"{VENV_BIN}{os.pathsep}{env.get('PATH', '')}",
        MEESO_NATIVE_LIB=native_lib,
        MPLBACKEND="Agg",
        COLUMNS="100",
    )
    env.pop("MAKEFLAGS", None)
    env.pop("MAKELEVEL", None)
    bench = subprocess.Popen(
        ["meeso", "bench"],
        cwd=work,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert bench.stdout is not None
        line = bench.stdout.readline()
        assert line.startswith("port="), f"meeso bench did not start: {line!r}"
        env["_WORK"] = str(work)
        yield env
    finally:
        bench.terminate()
        bench.wait(timeout=10)


def _run(
    env: dict[str, str], text: str, check: Check, stdin: str = ""
) -> subprocess.CompletedProcess[str]:
    cwd = REPO if check.cwd_repo else Path(env["_WORK"])
    return subprocess.run(
        ["bash", "-c", "set -o pipefail; " + text],
        cwd=cwd,
        env=env,
        input=stdin,
        capture_output=True,
        text=True,
        timeout=900,
    )


@pytest.mark.parametrize("text", sorted(COMMANDS))
def test_documented_command_runs_on_the_bench(docs_env: dict[str, str], text: str) -> None:
    check = COMMANDS[text]
    for pre in check.before:
        r = _run(docs_env, pre, Check(""))
        assert r.returncode == 0, f"{pre}: {r.stderr}"
    try:
        r = _run(docs_env, _shorter(text), check, check.stdin)
    finally:
        for post in check.after:
            _run(docs_env, post, Check(""))
    output = r.stdout + r.stderr
    assert r.returncode == check.exit_code, f"`{text}` exited {r.returncode}:\n{output[-3000:]}"
    if check.expect == r"^$":
        assert r.stdout == "", r.stdout[:500]
    else:
        assert re.search(check.expect, output, re.S), f"`{text}` printed:\n{output[-3000:]}"
    base = REPO if check.cwd_repo else Path(docs_env["_WORK"])
    for name in check.files:
        assert (base / name).is_file() and (base / name).stat().st_size > 0, f"{name} missing"
    if check.json_file:
        params = json.loads((base / check.json_file).read_text())["params"]
        for p in params:
            assert not isinstance(p["value"], str) or p["type"] == "e", p


def test_python_blocks_run_on_the_bench(docs_env: dict[str, str]) -> None:
    blocks = [
        (b.doc, "\n".join(b.lines))
        for path in DOCS
        for b in _blocks(path)
        if b.lang == "python" and not any(m in (b.lines or [""])[0] for m in MARKS)
    ]
    assert len(blocks) >= 3
    for doc, code in blocks:
        code = _shorter(code).replace("duration_s=5.0", "duration_s=1.0")
        r = subprocess.run(
            [sys.executable, "-c", code.replace("...", "pass")],
            cwd=docs_env["_WORK"],
            env=docs_env,
            capture_output=True,
            text=True,
            timeout=900,
        )
        assert r.returncode == 0, f"the python block in {doc} failed:\n{r.stderr[-3000:]}"
        # the README's snippet leaves the output OFF (connect() is safe by default)
        st = subprocess.run(
            ["meeso", "status", "--json"],
            cwd=docs_env["_WORK"],
            env=docs_env,
            capture_output=True,
            text=True,
        )
        assert json.loads(st.stdout)["mode"] == "off", f"after the {doc} snippet: {st.stdout}"


# ------------------------------------------------------- links and paths ----
LINK = re.compile(r"\]\(([^)#\s]+)(#[^)]*)?\)")
TOP = ("firmware/", "host/", "sim/", "hil_tests/", "docs/", ".ci/")
PATH_SPAN = re.compile(r"`([A-Za-z0-9_.\-/*]+)`")


def test_links_and_named_files_exist() -> None:
    missing: list[str] = []
    for path in DOCS:
        text = _text(path)
        for m in LINK.finditer(text):
            target = m.group(1)
            if re.match(r"[a-z]+://", target):
                continue
            if not (path.parent / target).exists():
                missing.append(f"{path.name}: link {target}")
        for m in PATH_SPAN.finditer(text):
            name = m.group(1)
            if not name.startswith(TOP):
                continue
            if not list(REPO.glob(name)):
                missing.append(f"{path.name}: {name}")
    assert not missing, "docs name files that do not exist:\n  " + "\n  ".join(missing)


def test_inline_meeso_commands_name_real_subcommands() -> None:
    parser = build_parser()
    bad: list[str] = []
    for path in DOCS:
        for m in re.finditer(r"`(?:\.venv/bin/)?meeso ([a-z][a-z0-9 ]*)", _text(path)):
            words = m.group(1).split()
            path_words: list[str] = []
            action = parser._subparsers._group_actions[0] if parser._subparsers else None
            for w in words:
                choices = getattr(action, "choices", None)
                if not choices or w not in choices:
                    break
                path_words.append(w)
                sub = choices[w]
                action = sub._subparsers._group_actions[0] if sub._subparsers else None
            if not path_words:
                bad.append(f"{path.name}: meeso {' '.join(words)}")
    assert not bad, "inline commands that are not meeso sub-commands:\n  " + "\n  ".join(bad)


def test_the_docs_test_fails_on_a_broken_command(docs_env: dict[str, str]) -> None:
    """The argparse trap the README once had: a negative list read as an option."""
    r = _run(docs_env, "meeso sim sweep --scheme dc --values -3,3 --trials 2 --out out/", Check(""))
    assert r.returncode == 2 and "expected one argument" in r.stderr


def test_shlex_parses_every_command() -> None:
    for c in documented_commands():
        shlex.split(c.text)
