#!/usr/bin/env python3
"""Generate every restatement of the meeso contract from firmware/contract/contract.toml.

    python3 firmware/contract/generate.py           rewrite the generated files in place
    python3 firmware/contract/generate.py --check   regenerate into a temporary directory and
                                                    fail (exit 1, with a diff) if a committed
                                                    generated file differs
    python3 firmware/contract/generate.py --out DIR write the generated files under DIR

Standard library only (tomllib: Python >= 3.11), so it runs without the project's venv.
Whole files are generated, except in files that mix hand-written and generated text; there
only the text between `BEGIN GENERATED <name>` and `END GENERATED <name>` marker lines is
replaced (the marker lines themselves stay).
"""

from __future__ import annotations

import argparse
import difflib
import sys
import tempfile
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
SOURCE = HERE / "contract.toml"
SOURCE_REL = "firmware/contract/contract.toml"
GENERATOR_REL = "firmware/contract/generate.py"

CPP_HEADER = "firmware/src/core/contract_gen.h"
NATIVE_HEADER = "firmware/native/meeso_native.h"
PY_MODULE = "host/meeso/contract.py"
PROTOCOL_DOC = "docs/protocol.md"

MAX_MEANING_CHARS = 72  # `param <i>` sends it; keeps the longest reply under 255 bytes
TYPE_CHARS = {"float": "f", "int": "i", "bool": "b", "enum": "e"}
CPP_TYPES = {"float": "kFloat", "int": "kInt", "bool": "kBool", "enum": "kEnum"}
STORES = {"float": "kF32", "uint8_t": "kU8", "uint16_t": "kU16"}
NATIVE_CTYPES = {"uint16_t", "uint32_t", "uint64_t", "int32_t", "float"}
TELEMETRY_KINDS = {"u32", "fixed", "hex"}


class ContractError(Exception):
    pass


# ------------------------------------------------------------------ model ---


def camel(name: str) -> str:
    return "".join(part[:1].upper() + part[1:] for part in name.replace(".", "_").split("_"))


def cpp_float(value: float) -> str:
    text = repr(float(value))
    if "e" not in text and "." not in text:
        text += ".0"
    return text + "f"


def fmt_number(value: float | int, kind: str) -> str:
    """A number as the docs and `param` show it (7 significant digits, no trailing zeros)."""
    if kind in ("int", "bool", "enum"):
        return str(int(value))
    text = f"{float(value):.7g}"
    return "0" if text == "-0" else text


@dataclass(frozen=True)
class Param:
    index: int
    name: str
    type: str
    unit: str
    min: float
    max: float
    default: float  # enums: the value's index
    default_text: str  # as the protocol shows it (enums: the name)
    readonly: bool
    values: tuple[str, ...]
    field: str
    ctype: str
    store: str
    meaning: str

    @property
    def enum_id(self) -> str:
        return "kEnum" + camel(self.name)


class Contract:
    def __init__(self, data: dict[str, Any]) -> None:
        self.data = data
        self.protocol_version = int(data["protocol_version"])
        self.constants: dict[str, float | int] = dict(data["constants"])
        self.loopback: dict[str, float | int] = dict(data.get("loopback", {}))
        self.modes: list[dict[str, Any]] = data["mode"]
        self.locks: list[dict[str, Any]] = data["lock"]
        self.faults: list[dict[str, Any]] = data["fault"]
        self.errors: list[dict[str, Any]] = data["error"]
        self.telemetry: list[dict[str, Any]] = data["telemetry"]
        self.structs: list[dict[str, Any]] = data["config"]["structs"]
        self.native: dict[str, Any] = data["native"]
        self.params = [self._param(i, row) for i, row in enumerate(data["param"])]
        self._check()

    def _bound(self, value: Any, what: str) -> float:
        if isinstance(value, str):
            if value not in self.constants:
                raise ContractError(f"{what}: {value!r} is not a [constants] entry")
            return float(self.constants[value])
        return float(value)

    def _param(self, index: int, row: dict[str, Any]) -> Param:
        name = row["name"]
        kind = row["type"]
        if kind not in TYPE_CHARS:
            raise ContractError(
                f"param {name}: type {kind!r} is not one of {', '.join(TYPE_CHARS)}"
            )
        values: tuple[str, ...] = ()
        if kind == "enum":
            raw = row["values"]
            values = tuple(m["name"] for m in self.modes) if raw == "modes" else tuple(raw)
            lo, hi = 0.0, float(len(values) - 1)
            if row["default"] not in values:
                raise ContractError(f"param {name}: default {row['default']!r} not in {values}")
            default = float(values.index(row["default"]))
            default_text = str(row["default"])
        elif kind == "bool":
            lo, hi = 0.0, 1.0
            default = float(row["default"])
            default_text = fmt_number(default, kind)
        else:
            lo = self._bound(row["min"], f"param {name} min")
            hi = self._bound(row["max"], f"param {name} max")
            default = float(row["default"])
            default_text = fmt_number(default, kind)
        if not lo <= default <= hi:
            raise ContractError(f"param {name}: default {default} outside [{lo}, {hi}]")
        if kind == "int" and default != int(default):
            raise ContractError(f"param {name}: an int parameter needs an integer default")
        store = row.get("store", "")
        field = row.get("field", "mode" if store == "mode" else "")
        ctype = row.get("ctype", "")
        if store == "mode":
            ctype = "Mode"
        elif store == "tele_rate":
            if default != 0:
                raise ContractError(f"param {name}: a tele_rate parameter boots at 0 (off)")
        elif store:
            raise ContractError(f"param {name}: store {store!r} is not mode or tele_rate")
        if not store and ctype not in STORES:
            raise ContractError(f"param {name}: ctype {ctype!r} is not one of {', '.join(STORES)}")
        if not store and (ctype == "float") != (kind == "float"):
            raise ContractError(f"param {name}: a {kind} parameter cannot be held as {ctype}")
        if store != "mode" and field.split(".")[0] not in {s["name"] for s in self.structs}:
            raise ContractError(f"param {name}: field {field!r} is not in a [config] struct")
        meaning = row["meaning"]
        if len(meaning) > MAX_MEANING_CHARS or "*" in meaning or "\n" in meaning:
            raise ContractError(
                f"param {name}: meaning must be one line of at most {MAX_MEANING_CHARS} "
                "characters without '*'"
            )
        return Param(
            index=index,
            name=name,
            type=kind,
            unit=row["unit"],
            min=lo,
            max=hi,
            default=default,
            default_text=default_text,
            readonly=bool(row.get("readonly", False)),
            values=values,
            field=field,
            ctype=ctype,
            store=store,
            meaning=meaning,
        )

    def _check(self) -> None:
        def unique(items: list[str], what: str) -> None:
            seen = set()
            for item in items:
                if item in seen:
                    raise ContractError(f"{what} {item!r} appears twice")
                seen.add(item)

        unique([m["name"] for m in self.modes], "mode")
        unique([f["name"] for f in self.faults], "fault")
        unique([str(f["bit"]) for f in self.faults], "fault bit")
        unique([e["name"] for e in self.errors], "error")
        unique([str(e["code"]) for e in self.errors], "error code")
        unique([p.name for p in self.params], "param")
        unique([p.field for p in self.params], "param field")
        unique([t["name"] for t in self.telemetry], "telemetry field")
        for t in self.telemetry:
            if t["kind"] not in TELEMETRY_KINDS:
                raise ContractError(f"telemetry {t['name']}: kind {t['kind']!r} unknown")
        for s in self.native["state"]:
            if s["ctype"] not in NATIVE_CTYPES:
                raise ContractError(f"native.state {s['name']}: ctype {s['ctype']!r} unknown")

    def mode_cpp(self, mode: dict[str, Any]) -> str:
        return mode.get("cpp", "k" + camel(mode["name"]))

    def fault_cpp(self, fault: dict[str, Any]) -> str:
        return fault.get("cpp", "kFault" + camel(fault["name"]))

    def error_cpp(self, error: dict[str, Any]) -> str:
        name = error["name"]
        return error.get("cpp", "k" + camel(name[2:].lower() if name.startswith("E_") else name))

    def lock_cpp(self, lock: dict[str, Any]) -> str:
        return lock.get("cpp", "k" + camel(lock["name"]))

    def mode_prefix(self, mode: dict[str, Any]) -> str:
        prefix = mode["name"] + "."
        return prefix if any(p.name.startswith(prefix) for p in self.params) else ""


# ----------------------------------------------------------------- C++ ------

GENERATED_NOTE = (
    f"GENERATED from {SOURCE_REL} by {GENERATOR_REL}: do not edit; run `make generate`."
)


def cpp_str(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def cpp_default(c: Contract, p: Param) -> str:
    if p.store == "mode":
        return "Mode::" + c.mode_cpp(c.modes[int(p.default)])
    if p.ctype == "float":
        return cpp_float(p.default)
    return str(int(p.default))


def gen_cpp_header(c: Contract) -> str:
    out: list[str] = []
    w = out.append
    w(f"// {GENERATED_NOTE}")
    w("//")
    w("// The contract's enums, the firmware's Config (one member per parameter) and")
    w("// X-macro lists of the modes, lock states, fault bits, error codes, telemetry")
    w("// fields and parameters. The hand-written code expands the lists where it needs")
    w("// them (params.cpp: the parameter table; protocol.cpp: the mode commands, lock")
    w("// and error names; telemetry.cpp: the frame), so each fact exists once.")
    w("#ifndef MEESO_CORE_CONTRACT_GEN_H")
    w("#define MEESO_CORE_CONTRACT_GEN_H")
    w("")
    w("#include <stdint.h>")
    w("")
    w("namespace meeso {")
    w("")
    w(f"static const unsigned kProtocolVersion = {c.protocol_version}u;")
    w(f"static const uint32_t kTickUs = {int(c.constants['tick_us'])}u;  // the control tick")
    w(f"static const float kHardLimitV = {cpp_float(c.constants['hard_limit_v'])};")
    w(f"static const uint16_t kDelayMaxSamples = {int(c.constants['delay_max_samples'])};")
    w(f"static const uint8_t kTableMaxPoints = {int(c.constants['table_max_points'])};")
    w(f"static const int16_t kTableLimitMv = {int(c.constants['table_limit_mv'])};")
    w("// The output read-back divider and ADC ([loopback]; docs/firmware.md, output self-test).")
    for key, value in c.loopback.items():
        if isinstance(value, int):
            w(f"static const uint32_t kLoopback{camel(key)} = {value}u;")
        else:
            w(f"static const float kLoopback{camel(key)} = {cpp_float(value)};")
    w("")
    w("enum class Mode : uint8_t {")
    for i, m in enumerate(c.modes):
        w(f"  {c.mode_cpp(m)} = {i},  // {m['meaning']}")
    w("};")
    w(f"static const uint8_t kModeCount = {len(c.modes)};")
    w("")
    w("enum class LockState : uint8_t {")
    for i, lk in enumerate(c.locks):
        w(f"  {c.lock_cpp(lk)} = {i},  // {lk['meaning']}")
    w("};")
    w(f"static const uint8_t kLockStateCount = {len(c.locks)};")
    w("")
    w("// Fault bits, reported in telemetry (`faults`), status and fault events.")
    w("enum FaultBits : uint32_t {")
    for f in c.faults:
        w(f"  {c.fault_cpp(f)} = 1u << {f['bit']},  // {f['meaning']}")
    w("};")
    sensor = [c.fault_cpp(f) for f in c.faults if f.get("sensor", False)]
    w(f"static const uint32_t kSensorFaultMask = {' | '.join(sensor)};")
    w("")
    w("// Protocol error codes; kOk = success.")
    w("enum class ErrorCode : uint8_t {")
    w("  kOk = 0,")
    for e in c.errors:
        w(f"  {c.error_cpp(e)} = {e['code']},  // {e['name']}")
    w("};")
    w("")
    by_struct: dict[str, list[Param]] = {s["name"]: [] for s in c.structs}
    for p in c.params:
        if p.store != "mode":
            by_struct[p.field.split(".")[0]].append(p)
    for s in c.structs:
        if "comment" in s:
            w(f"// {s['comment']}")
        w(f"struct {s['type']} {{")
        for p in by_struct[s["name"]]:
            member = p.field.split(".", 1)[1]
            w(f"  {p.ctype} {member};  // {p.name} [{p.unit}] {p.meaning}")
        w("};")
        w("")
    w("// The firmware's whole configuration: every member is a parameter (above).")
    w("struct Config {")
    w("  Mode mode;  // mode")
    for s in c.structs:
        w(f"  {s['type']} {s['name']};")
    w("};")
    w("")
    w("}  // namespace meeso")
    w("")
    w('// X(enumerator, "name", "parameter prefix of its keys", "keys its reply reports")')
    w("#define MEESO_MODES(X) \\")
    for m in c.modes:
        keys = cpp_str(" ".join(m.get("reply_keys", [])))
        prefix = cpp_str(c.mode_prefix(m))
        w(f"  X({c.mode_cpp(m)}, {cpp_str(m['name'])}, {prefix}, {keys}) \\")
    w("")
    w('// X(enumerator, "name")')
    w("#define MEESO_LOCK_STATES(X) \\")
    for lk in c.locks:
        w(f"  X({c.lock_cpp(lk)}, {cpp_str(lk['name'])}) \\")
    w("")
    w('// X(enumerator, "name")')
    w("#define MEESO_FAULTS(X) \\")
    for f in c.faults:
        w(f"  X({c.fault_cpp(f)}, {cpp_str(f['name'])}) \\")
    w("")
    w('// X(enumerator, "name"), code 0 (success) included')
    w("#define MEESO_ERRORS(X) \\")
    w('  X(kOk, "OK") \\')
    for e in c.errors:
        w(f"  X({c.error_cpp(e)}, {cpp_str(e['name'])}) \\")
    w("")
    w('// X(TickSnapshot member, kind, digits): the frame\'s fields after "T", in order')
    w("#define MEESO_TELEMETRY_FIELDS(X) \\")
    for t in c.telemetry:
        w(f"  X({t['name']}, {t['kind']}, {int(t.get('digits', 0))}) \\")
    w("")
    w('// X(array identifier, count, "value name"...): the names of the enum parameters')
    w("#define MEESO_PARAM_ENUMS(X) \\")
    for p in c.params:
        if p.type == "enum":
            names = ", ".join(cpp_str(v) for v in p.values)
            w(f"  X({p.enum_id}, {len(p.values)}, {names}) \\")
    w("")
    w('// X("name", ParamType, "unit", min, max, enum names or NULL, enum count, ParamStore,')
    w('//   Config member, read-only, default as a C value, default as a float, "meaning")')
    w("#define MEESO_PARAMS(X) \\")
    for p in c.params:
        enum_id = p.enum_id if p.type == "enum" else "NULL"
        count = len(p.values)
        store = {"mode": "kMode", "tele_rate": "kTeleRate"}.get(p.store) or STORES[p.ctype]
        ro = "true" if p.readonly else "false"
        w(
            f"  X({cpp_str(p.name)}, {CPP_TYPES[p.type]}, {cpp_str(p.unit)}, {cpp_float(p.min)}, "
            f"{cpp_float(p.max)}, {enum_id}, {count}, {store}, {p.field}, {ro}, "
            f"{cpp_default(c, p)}, {cpp_float(p.default)}, {cpp_str(p.meaning)}) \\"
        )
    w("")
    w("#endif  // MEESO_CORE_CONTRACT_GEN_H")
    return "\n".join(out) + "\n"


def gen_native_region(c: Contract) -> str:
    n = c.native
    version = int(n["abi_version"])
    out = [f"/* {GENERATED_NOTE} */", f"#define MEESO_NATIVE_ABI_VERSION {version}u", ""]
    out.append("/* Faults the emulated sensor and bus can be told to show. */")
    out.append("enum meeso_native_fault {")
    faults = n["fault"]
    for i, f in enumerate(faults):
        comma = "," if i + 1 < len(faults) else ""
        out.append(f"  MEESO_FAULT_{f['name'].upper()} = {f['code']}{comma} /* {f['meaning']} */")
    out.append("};")
    out.append("")
    out.append("typedef struct {")
    for s in n["state"]:
        out.append(f"  {s['ctype']} {s['name']}; /* {s['meaning']} */")
    out.append("} meeso_native_state;")
    return "\n".join(out) + "\n"


# -------------------------------------------------------------- Python ------


def py_str(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def py_tuple(items: list[str] | tuple[str, ...]) -> str:
    """A tuple of strings as ruff format writes it on one line."""
    if len(items) == 1:
        return f"({py_str(items[0])},)"
    return "(" + ", ".join(py_str(i) for i in items) + ")"


def gen_py_module(c: Contract) -> str:
    out: list[str] = []
    w = out.append
    w(f'"""The meeso contract for Python: {GENERATED_NOTE}')
    w("")
    w("Modes, lock states, fault bits, error codes, telemetry fields, the parameter table and")
    w("the native library's state struct, as the firmware has them. This module imports")
    w("nothing of meeso: every other module may read it.")
    w('"""')
    w("")
    w("# ruff: noqa: E501")
    w("")
    w("from __future__ import annotations")
    w("")
    w("from dataclasses import dataclass")
    w("")
    w(f"PROTO_VERSION = {c.protocol_version}")
    w(f"TICK_US = {int(c.constants['tick_us'])}")
    w(f"HARD_LIMIT_V = {float(c.constants['hard_limit_v'])!r}")
    w(f"DELAY_MAX_SAMPLES = {int(c.constants['delay_max_samples'])}")
    w(f"TABLE_MAX_POINTS = {int(c.constants['table_max_points'])}")
    w(f"TABLE_LIMIT_MV = {int(c.constants['table_limit_mv'])}")
    w("# The output read-back divider and ADC ([loopback]; docs/firmware.md, output self-test).")
    for key, value in c.loopback.items():
        w(f"LOOPBACK_{key.upper()} = {value!r}")
    w("")
    w("# Mode names; the index is the number telemetry and the native state carry.")
    w("MODES: tuple[str, ...] = (")
    for m in c.modes:
        w(f"    {py_str(m['name'])},")
    w(")")
    w("# The keys each mode command reports in its reply (under the prefix `<mode>.`).")
    w("MODE_REPLY_KEYS: dict[str, tuple[str, ...]] = {")
    for m in c.modes:
        w(f"    {py_str(m['name'])}: {py_tuple(m.get('reply_keys', []))},")
    w("}")
    w("LOCK_NAMES: tuple[str, ...] = (")
    for lk in c.locks:
        w(f"    {py_str(lk['name'])},")
    w(")")
    w("FAULT_NAMES: dict[int, str] = {")
    for f in c.faults:
        w(f"    0x{1 << int(f['bit']):02X}: {py_str(f['name'])},")
    w("}")
    mask = sum(1 << int(f["bit"]) for f in c.faults if f.get("sensor", False))
    w(f"SENSOR_FAULT_MASK = 0x{mask:02X}")
    w("ERROR_NAMES: dict[int, str] = {")
    for e in c.errors:
        w(f"    {e['code']}: {py_str(e['name'])},")
    w("}")
    w("ERROR_HINTS: dict[str, str] = {")
    for e in c.errors:
        w(f"    {py_str(e['name'])}: {py_str(e['hint'])},")
    w("}")
    for e in c.errors:
        w(f"{e['name']} = {e['code']}")
    w("")
    w("# Telemetry: `T <field> ...` in this order; kind u32 (decimal), fixed (float), hex.")
    w("TELEMETRY_FIELDS: tuple[str, ...] = (")
    for t in c.telemetry:
        w(f"    {py_str(t['name'])},")
    w(")")
    w("TELEMETRY_KINDS: dict[str, str] = {")
    for t in c.telemetry:
        w(f"    {py_str(t['name'])}: {py_str(t['kind'])},")
    w("}")
    w("")
    w("")
    w("@dataclass(frozen=True)")
    w("class ParamSpec:")
    w('    """One row of the parameter table, as `param <i>` enumerates it."""')
    w("")
    w("    index: int")
    w("    name: str")
    w("    type: str  # f float, i int, b bool, e enum")
    w("    unit: str")
    w("    min: float  # enums: 0 (the first value's index)")
    w("    max: float  # enums: the last value's index")
    w("    default: str  # as the device shows it (enums: the value name)")
    w("    readonly: bool  # `set` refuses it (E_READONLY)")
    w("    values: tuple[str, ...]  # enum value names, () otherwise")
    w("    meaning: str")
    w("")
    w("")
    w("PARAMS: tuple[ParamSpec, ...] = (")
    for p in c.params:
        w("    ParamSpec(")
        w(f"        index={p.index},")
        w(f"        name={py_str(p.name)},")
        w(f"        type={py_str(TYPE_CHARS[p.type])},")
        w(f"        unit={py_str(p.unit)},")
        w(f"        min={float(p.min)!r},")
        w(f"        max={float(p.max)!r},")
        w(f"        default={py_str(p.default_text)},")
        w(f"        readonly={p.readonly},")
        w(f"        values={py_tuple(p.values)},")
        w(f"        meaning={py_str(p.meaning)},")
        w("    ),")
    w(")")
    w("PARAM_BY_NAME: dict[str, ParamSpec] = {p.name: p for p in PARAMS}")
    w("")
    w("# The native library (firmware/native/meeso_native.h).")
    w(f"NATIVE_ABI_VERSION = {int(c.native['abi_version'])}")
    w("# meeso_native_state, in layout order: (member, C type).")
    w("NATIVE_STATE_FIELDS: tuple[tuple[str, str], ...] = (")
    for s in c.native["state"]:
        w(f"    ({py_str(s['name'])}, {py_str(s['ctype'])}),")
    w(")")
    w("# meeso_native_inject_fault codes.")
    w("NATIVE_FAULTS: dict[str, int] = {")
    for f in c.native["fault"]:
        w(f"    {py_str(f['name'])}: {f['code']},")
    w("}")
    w("")
    w("")
    w("@dataclass(frozen=True)")
    w("class NativeStateRecord:")
    w('    """meeso_native_state as Python values (the members of NATIVE_STATE_FIELDS)."""')
    w("")
    for s in c.native["state"]:
        py_type = "float" if s["ctype"] == "float" else "int"
        w(f"    {s['name']}: {py_type}  # {s['meaning']}")
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------- docs ------


def md_code(text: str) -> str:
    return f"`{text}`"


def gen_doc_errors(c: Contract) -> str:
    rows = ["| code | name | when |", "|---|---|---|"]
    rows += [f"| {e['code']} | `{e['name']}` | {e['meaning']} |" for e in c.errors]
    return "\n".join(rows) + "\n"


def gen_doc_modes(c: Contract) -> str:
    rows = ["| value | mode | law |", "|---|---|---|"]
    rows += [f"| {i} | `{m['name']}` | {m['meaning']} |" for i, m in enumerate(c.modes)]
    return "\n".join(rows) + "\n"


def gen_doc_params(c: Contract) -> str:
    rows = [
        "| index | name | type | unit | range | default | meaning |",
        "|---|---|---|---|---|---|---|",
    ]
    for p in c.params:
        if p.type == "enum":
            rng = ", ".join(p.values)
        elif p.type == "bool":
            rng = "0, 1"
        else:
            rng = f"[{fmt_number(p.min, p.type)}, {fmt_number(p.max, p.type)}]"
        meaning = p.meaning + (" (read-only to `set`)" if p.readonly else "")
        meaning = meaning.replace("|", "\\|")
        rows.append(
            f"| {p.index} | `{p.name}` | {TYPE_CHARS[p.type]} | {p.unit} | {rng} | "
            f"{p.default_text} | {meaning} |"
        )
    return "\n".join(rows) + "\n"


def gen_doc_telemetry(c: Contract) -> str:
    names = " ".join(f"<{t['name']}>" for t in c.telemetry)
    lines = ["```", f"T {names}*crc", "```", "", "| field | format | meaning |", "|---|---|---|"]
    for t in c.telemetry:
        kind = t["kind"]
        digits = int(t.get("digits", 0))
        fmt = {"u32": "decimal", "hex": "hex"}.get(kind) or f"{digits} decimal" + "s" * (
            digits != 1
        )
        lines.append(f"| `{t['name']}` | {fmt} | {t['meaning']} |")
    return "\n".join(lines) + "\n"


def gen_doc_faults(c: Contract) -> str:
    rows = ["| bit | name | meaning |", "|---|---|---|"]
    rows += [f"| 0x{1 << int(f['bit']):02x} | `{f['name']}` | {f['meaning']} |" for f in c.faults]
    return "\n".join(rows) + "\n"


def gen_doc_locks(c: Contract) -> str:
    rows = ["| value | lock | meaning |", "|---|---|---|"]
    rows += [f"| {i} | `{lk['name']}` | {lk['meaning']} |" for i, lk in enumerate(c.locks)]
    return "\n".join(rows) + "\n"


# ------------------------------------------------------------- outputs ------


@dataclass(frozen=True)
class Region:
    name: str
    begin: str  # the marker line's text, with {name}
    end: str
    make: Callable[[Contract], str]


MD_BEGIN = "<!-- BEGIN GENERATED {name}: " + f"from {SOURCE_REL}, run `make generate` -->"
MD_END = "<!-- END GENERATED {name} -->"
C_BEGIN = "/* BEGIN GENERATED {name} */"
C_END = "/* END GENERATED {name} */"

WHOLE_FILES: dict[str, Callable[[Contract], str]] = {
    CPP_HEADER: gen_cpp_header,
    PY_MODULE: gen_py_module,
}
REGION_FILES: dict[str, list[Region]] = {
    NATIVE_HEADER: [Region("native_abi", C_BEGIN, C_END, gen_native_region)],
    PROTOCOL_DOC: [
        Region("errors", MD_BEGIN, MD_END, gen_doc_errors),
        Region("modes", MD_BEGIN, MD_END, gen_doc_modes),
        Region("params", MD_BEGIN, MD_END, gen_doc_params),
        Region("telemetry", MD_BEGIN, MD_END, gen_doc_telemetry),
        Region("locks", MD_BEGIN, MD_END, gen_doc_locks),
        Region("faults", MD_BEGIN, MD_END, gen_doc_faults),
    ],
}


def replace_region(text: str, region: Region, body: str, path: str) -> str:
    begin = region.begin.format(name=region.name)
    end = region.end.format(name=region.name)
    lines = text.splitlines(keepends=True)
    starts = [i for i, line in enumerate(lines) if line.strip() == begin]
    ends = [i for i, line in enumerate(lines) if line.strip() == end]
    if len(starts) != 1 or len(ends) != 1 or ends[0] < starts[0]:
        raise ContractError(
            f"{path}: needs exactly one line {begin!r} and, after it, one line {end!r}"
        )
    return "".join(lines[: starts[0] + 1]) + body + "".join(lines[ends[0] :])


def render(c: Contract, repo: Path) -> dict[str, str]:
    """Every generated file's full text, keyed by its path in the repository."""
    files = {path: make(c) for path, make in WHOLE_FILES.items()}
    for path, regions in REGION_FILES.items():
        text = (repo / path).read_text(encoding="utf-8")
        for region in regions:
            text = replace_region(text, region, region.make(c), path)
        files[path] = text
    return files


def load(source: Path = SOURCE) -> Contract:
    with source.open("rb") as fh:
        return Contract(tomllib.load(fh))


def write_tree(files: dict[str, str], root: Path) -> None:
    for path, text in files.items():
        target = root / path
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")


def check(files: dict[str, str], repo: Path = REPO) -> int:
    stale = []
    with tempfile.TemporaryDirectory(prefix="meeso-contract-") as tmp:
        write_tree(files, Path(tmp))
        for path in sorted(files):
            fresh = (Path(tmp) / path).read_text(encoding="utf-8")
            old = repo / path
            committed = old.read_text(encoding="utf-8") if old.exists() else ""
            if fresh != committed:
                stale.append(path)
                diff = difflib.unified_diff(
                    committed.splitlines(keepends=True),
                    fresh.splitlines(keepends=True),
                    f"{path} (committed)",
                    f"{path} (from {SOURCE_REL})",
                )
                sys.stdout.writelines(list(diff)[:40])
    if stale:
        print(
            f"\ncheck-generated: FAIL, {len(stale)} file(s) differ from what {SOURCE_REL} gives: "
            f"{', '.join(stale)}\n"
            f"Edit {SOURCE_REL} (not the generated files) and run `make generate`."
        )
        return 1
    print(f"check-generated: {len(files)} generated files match {SOURCE_REL}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="fail if a committed file is stale")
    ap.add_argument("--out", type=Path, help="write the generated files under this directory")
    ap.add_argument(
        "--repo",
        type=Path,
        default=REPO,
        help="the repository to read and check (default: this one)",
    )
    args = ap.parse_args(argv)
    repo = args.repo.resolve()
    try:
        files = render(load(repo / SOURCE_REL), repo)
    except (ContractError, KeyError, OSError) as exc:
        print(f"generate.py: {exc}", file=sys.stderr)
        return 2
    if args.check:
        return check(files, repo)
    root = args.out or repo
    write_tree(files, root)
    for path in sorted(files):
        print(f"wrote {root / path}" if args.out else f"generated {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
