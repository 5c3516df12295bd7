"""ctypes binding of the native firmware (firmware/native/meeso_native.h).

One NativeFirmware = one virtual Arduino Due running the unmodified portable
core on a simulated 1 ms clock. Used by the virtual bench (vbench), the
simulator (meeso_sim) and the hil_tests. The library is found through
MEESO_NATIVE_LIB, else <repo>/build/native/libmeeso_native.so.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import contract
from ..device.protocol import Client, PipeLink, Reply
from ..errors import MeesoError

ABI_VERSION = contract.NATIVE_ABI_VERSION  # MEESO_NATIVE_ABI_VERSION of meeso_native.h
LIB_ENV = "MEESO_NATIVE_LIB"
_REPO = Path(__file__).resolve().parents[3]
DEFAULT_LIB = _REPO / "build" / "native" / "libmeeso_native.so"

FAULTS = contract.NATIVE_FAULTS  # meeso_native_inject_fault codes by name
MODE_NAMES = contract.MODES
TICK_S = contract.TICK_US / 1e6  # one step of the native firmware's simulated clock
NO_REPLY_ADVICE = (
    "the native firmware did not answer in simulated time (a firmware bug: `make test-native`)"
)


class NativeLibraryError(MeesoError):
    pass


_CTYPES: dict[str, type[ctypes._SimpleCData[Any]]] = {
    "uint16_t": ctypes.c_uint16,
    "uint32_t": ctypes.c_uint32,
    "uint64_t": ctypes.c_uint64,
    "int32_t": ctypes.c_int32,
    "float": ctypes.c_float,
}


class _State(ctypes.Structure):
    # meeso_native_state: both this layout and the C struct are generated from the contract.
    _fields_ = tuple((name, _CTYPES[ctype]) for name, ctype in contract.NATIVE_STATE_FIELDS)


@dataclass(frozen=True)
class NativeState(contract.NativeStateRecord):
    """meeso_native_state as Python values (the fields come from the contract)."""

    @property
    def mode_name(self) -> str:
        return MODE_NAMES[self.mode] if 0 <= self.mode < len(MODE_NAMES) else str(self.mode)


def library_path() -> Path:
    env = os.environ.get(LIB_ENV)
    if env:
        path = Path(env)
        if not path.is_file():
            raise NativeLibraryError(f"{LIB_ENV}={env} does not name a file")
        return path
    if DEFAULT_LIB.is_file():
        return DEFAULT_LIB
    raise NativeLibraryError(
        f"the native firmware library was not found at {DEFAULT_LIB}; build it with `make native`"
        f" (or point {LIB_ENV} at a libmeeso_native.so)"
    )


_lib: ctypes.CDLL | None = None
_lib_path: Path | None = None


def _declare(lib: ctypes.CDLL) -> None:
    p = ctypes.c_void_p
    u8p = ctypes.POINTER(ctypes.c_uint8)
    sigs: dict[str, tuple[object, list[object]]] = {
        "meeso_native_abi_version": (ctypes.c_uint32, []),
        "meeso_native_create": (p, [ctypes.c_uint64]),
        "meeso_native_destroy": (None, [p]),
        "meeso_native_reset": (None, [p]),
        "meeso_native_set_field_ut": (None, [p, ctypes.c_float, ctypes.c_float, ctypes.c_float]),
        "meeso_native_set_noise_ut": (None, [p, ctypes.c_float]),
        "meeso_native_step": (None, [p, ctypes.c_uint32]),
        "meeso_native_service": (None, [p]),
        "meeso_native_run": (
            None,
            [
                p,
                ctypes.c_uint32,
                ctypes.POINTER(ctypes.c_float),
                ctypes.POINTER(ctypes.c_uint16),
                ctypes.POINTER(ctypes.c_float),
            ],
        ),
        "meeso_native_dac_code": (ctypes.c_uint16, [p]),
        "meeso_native_v_cmd": (ctypes.c_float, [p]),
        "meeso_native_v_out": (ctypes.c_float, [p]),
        "meeso_native_ipmc_volts": (ctypes.c_float, [p]),
        "meeso_native_rx_write": (ctypes.c_size_t, [p, u8p, ctypes.c_size_t]),
        "meeso_native_rx_space": (ctypes.c_size_t, [p]),
        "meeso_native_tx_read": (ctypes.c_size_t, [p, u8p, ctypes.c_size_t]),
        "meeso_native_set_link": (None, [p, ctypes.c_uint32, ctypes.c_int]),
        "meeso_native_inject_fault": (None, [p, ctypes.c_int, ctypes.c_int]),
        "meeso_native_get_state": (None, [p, ctypes.POINTER(_State)]),
    }
    for name, (restype, argtypes) in sigs.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes


def check_abi_version(lib: ctypes.CDLL, target: Path) -> None:
    try:
        fn = lib.meeso_native_abi_version
    except AttributeError as exc:
        raise NativeLibraryError(
            f"{target} is not a meeso native firmware library (no meeso_native_abi_version)"
        ) from exc
    fn.restype = ctypes.c_uint32
    fn.argtypes = []
    version = int(fn())
    if version != ABI_VERSION:
        raise NativeLibraryError(
            f"{target} has C ABI version {version}, this host needs {ABI_VERSION} "
            "(the library and the host come from different versions of meeso); "
            "rebuild the library with `make native`"
        )


def load_library(path: Path | None = None) -> ctypes.CDLL:
    global _lib, _lib_path
    target = path or library_path()
    if _lib is not None and _lib_path == target:
        return _lib
    try:
        lib = ctypes.CDLL(str(target))
    except OSError as exc:
        raise NativeLibraryError(
            f"cannot load {target}: {exc}; rebuild with `make native`"
        ) from exc
    # The version first: a library of another ABI may lack symbols, and its
    # state struct has another layout (reading it would be garbage, not an error).
    check_abi_version(lib, target)
    try:
        _declare(lib)
    except AttributeError as exc:
        raise NativeLibraryError(
            f"{target} lacks a symbol of meeso_native.h ({exc}); rebuild with `make native`"
        ) from exc
    _lib, _lib_path = lib, target
    return lib


def _f32(a: npt.ArrayLike, shape_last: int | None = None) -> npt.NDArray[np.float32]:
    arr = np.ascontiguousarray(a, dtype=np.float32)
    if shape_last is not None and (arr.ndim != 2 or arr.shape[1] != shape_last):
        raise ValueError(f"field_ut must have shape (n, {shape_last}), got {arr.shape}")
    return arr


class NativeFirmware:
    """One virtual Due. Not thread-safe: drive it from one thread."""

    def __init__(self, seed: int = 1, *, lib_path: Path | None = None) -> None:
        self._lib = load_library(lib_path)
        handle = self._lib.meeso_native_create(ctypes.c_uint64(seed & 0xFFFFFFFFFFFFFFFF))
        if not handle:
            raise NativeLibraryError("meeso_native_create returned NULL")
        self._h: int | None = handle
        self._rxbuf = (ctypes.c_uint8 * 4096)()
        self.seed = seed
        self._client: Client | None = None

    @property
    def handle(self) -> int:
        if self._h is None:
            raise NativeLibraryError("this NativeFirmware was destroyed")
        return self._h

    def destroy(self) -> None:
        if self._h is not None:
            self._lib.meeso_native_destroy(self._h)
            self._h = None

    close = destroy

    def __enter__(self) -> NativeFirmware:
        return self

    def __exit__(self, *exc: object) -> None:
        self.destroy()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.destroy()

    # ---------------------------------------------------------------- time ---
    def step(self, n: int = 1) -> None:
        self._lib.meeso_native_step(self.handle, n)

    def service(self) -> None:
        self._lib.meeso_native_service(self.handle)

    def run(
        self, field_ut: npt.ArrayLike, *, want_dac: bool = True, want_v_cmd: bool = True
    ) -> tuple[npt.NDArray[np.uint16] | None, npt.NDArray[np.float32] | None]:
        """One tick per row of field_ut (n x 3, uT); returns (dac_code[n], v_cmd_v[n])."""
        field = _f32(field_ut, 3)
        n = field.shape[0]
        dac = np.empty(n, dtype=np.uint16) if want_dac else None
        vcmd = np.empty(n, dtype=np.float32) if want_v_cmd else None
        self._lib.meeso_native_run(
            self.handle,
            n,
            field.ctypes.data_as(ctypes.POINTER(ctypes.c_float)),
            dac.ctypes.data_as(ctypes.POINTER(ctypes.c_uint16)) if dac is not None else None,
            vcmd.ctypes.data_as(ctypes.POINTER(ctypes.c_float)) if vcmd is not None else None,
        )
        return dac, vcmd

    # ------------------------------------------------------------- physics ---
    def set_field_ut(self, bx_ut: float, by_ut: float, bz_ut: float) -> None:
        self._lib.meeso_native_set_field_ut(self.handle, bx_ut, by_ut, bz_ut)

    def set_noise_ut(self, rms_ut: float) -> None:
        self._lib.meeso_native_set_noise_ut(self.handle, rms_ut)

    def inject_fault(self, fault: int | str, active: bool = True) -> None:
        code = FAULTS[fault] if isinstance(fault, str) else int(fault)
        if code not in FAULTS.values():
            raise ValueError(f"unknown fault {fault!r}; one of {', '.join(FAULTS)}")
        self._lib.meeso_native_inject_fault(self.handle, code, 1 if active else 0)

    def reset(self) -> None:
        self._lib.meeso_native_reset(self.handle)

    def set_link(self, bytes_per_tick: int, host_reading: bool = True) -> None:
        self._lib.meeso_native_set_link(self.handle, bytes_per_tick, 1 if host_reading else 0)

    # ---------------------------------------------------------------- link ---
    def rx_write(self, data: bytes) -> int:
        """Host -> device; returns how many bytes the device accepted."""
        if not data:
            return 0
        buf = (ctypes.c_uint8 * len(data)).from_buffer_copy(data)
        return int(self._lib.meeso_native_rx_write(self.handle, buf, len(data)))

    def rx_space(self) -> int:
        """Bytes the device's RX buffer takes now (what a flow-controlled USB port lets through)."""
        return int(self._lib.meeso_native_rx_space(self.handle))

    def rx_write_fitting(self, data: bytes) -> int:
        """Host -> device over the flow-controlled USB port: only what fits now is
        written (the rest waits with the host), so no byte is dropped."""
        return self.rx_write(data[: self.rx_space()])

    def tx_read(self, cap: int = 4096) -> bytes:
        """Device -> host bytes waiting (up to cap)."""
        if cap > len(self._rxbuf):
            self._rxbuf = (ctypes.c_uint8 * cap)()
        n = int(self._lib.meeso_native_tx_read(self.handle, self._rxbuf, cap))
        return bytes(self._rxbuf[:n]) if n else b""

    # --------------------------------------------------------------- state ---
    def dac_code(self) -> int:
        return int(self._lib.meeso_native_dac_code(self.handle))

    def v_cmd(self) -> float:
        return float(self._lib.meeso_native_v_cmd(self.handle))

    def v_out(self) -> float:
        return float(self._lib.meeso_native_v_out(self.handle))

    def ipmc_volts(self) -> float:
        """The output chain model's volts at the IPMC terminals (amplifier faults
        applied): what the output read-back measures, before its divider and ADC."""
        return float(self._lib.meeso_native_ipmc_volts(self.handle))

    def get_state(self) -> NativeState:
        st = _State()
        self._lib.meeso_native_get_state(self.handle, ctypes.byref(st))
        return NativeState(**{f[0]: getattr(st, f[0]) for f in _State._fields_})

    # ------------------------------------------------------ conveniences ---
    def request(self, body: str, *, max_ticks: int = 50) -> Reply:
        """Send one command through the protocol client and return its `ok` reply; an
        error reply raises its DeviceError subclass. The device answers in service()
        at once; while it has not, simulated time advances a tick at a time (the field
        stays as last set). E_BUSY is retried a tick later, up to 20 times."""
        if self._client is None:
            link = PipeLink(self.rx_write_fitting, self.tx_read, self.service, self._one_tick)
            self._client = Client(
                link,
                retries=0,
                busy_retries=19,
                on_busy=self._one_tick,
                timeout_advice=NO_REPLY_ADVICE,
            )
        return self._client.request(body, timeout_s=max_ticks * TICK_S)

    def _one_tick(self) -> None:
        self.step(1)
