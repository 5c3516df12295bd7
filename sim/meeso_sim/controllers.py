"""Where V_act(t) comes from: the paper's ideal laws, or the native firmware in the loop.

`ideal`: Eq. 10 / 11 / constant on the nominal (noise-free) time and schedule, as the paper's
simulation did, and Eq. 13 on the true sensor signal; the IPMC sees those volts directly.
`firmware`: one native firmware (meeso.native.NativeFirmware) per trial. Its emulated
MLX90393 sees sensor.py's true field. It is configured through the serial protocol, as a
host would: the rig calibration (cal.*) at the start of a pre-roll, the scenario's mode at
t = 0. Its DAC codes go through the actuator chain.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from meeso import contract
from meeso.device.protocol import Client, PipeLink, Reply
from meeso.native import NO_REPLY_ADVICE, TICK_S, NativeFirmware

from .actuator_chain import ActuatorChain
from .magnet import FrequencySchedule
from .params import DEFAULT, SimParams
from .sensor import Calibration, SensorGeometry, default_calibration

Array = npt.NDArray[np.float64]
MODES = contract.MODES  # the firmware's modes (the contract)
PRE_ROLL_S = 3.0  # lets the firmware's tracker lock before t = 0 (a rig turns before a run)


@dataclass(frozen=True)
class LawSpec:
    """The firmware configuration of a run (names as docs/protocol.md)."""

    mode: str = "off"
    dc_voltage_v: float = 0.0
    amplitude_v: float = 3.0
    offset_v: float = 0.0
    phase_deg: float = 0.0
    duty: float = 0.5
    delay_samples: int = 250

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"firmware mode {self.mode!r} is not one of {', '.join(MODES)}")

    def command(self) -> str:
        """The protocol line that selects this law."""
        if self.mode == "off":
            return "off"
        if self.mode == "dc":
            return f"dc {self.dc_voltage_v:g}"
        if self.mode == "sine":
            return (
                f"sine amplitude_v={self.amplitude_v:g} phase_deg={self.phase_deg:g} "
                f"offset_v={self.offset_v:g}"
            )
        if self.mode == "square":
            return (
                f"square amplitude_v={self.amplitude_v:g} phase_deg={self.phase_deg:g} "
                f"duty={self.duty:g}"
            )
        return f"delay samples={self.delay_samples:d} amplitude_v={self.amplitude_v:g}"


@dataclass(frozen=True)
class ControlTrace:
    """Per-tick signals, (n_trials, n_ticks); tick i holds from t_s[i] to t_s[i] + 1 ms."""

    t_s: Array
    v_cmd_v: Array
    v_act_v: Array
    dac_code: npt.NDArray[np.uint16] | None


def ideal_volts(
    spec: LawSpec, nominal_angle_rad: Array, sensor_y_ut: Array, offset_y_ut: float
) -> Array:
    """Eq. 10/11/13 (or a constant) per tick. nominal_angle_rad = 2π f t on the schedule."""
    th = nominal_angle_rad
    if spec.mode == "off":
        return np.zeros_like(th)
    if spec.mode == "dc":
        return np.full_like(th, np.clip(spec.dc_voltage_v, -3.0, 3.0))
    ph = np.deg2rad(spec.phase_deg)
    if spec.mode == "sine":
        v = spec.amplitude_v * np.sin(th + ph) + spec.offset_v
    elif spec.mode == "square":
        frac = np.mod((th + ph) / (2 * np.pi), 1.0)
        v = np.where(frac < spec.duty, spec.amplitude_v, 0.0)
    else:  # delay, Eq. 13 thresholded at the midpoint, on the sensor's Y signal
        k = spec.delay_samples
        bit = (sensor_y_ut - offset_y_ut) >= 0.0
        delayed = np.zeros_like(bit)
        delayed[..., k:] = bit[..., :-k]
        v = np.where(delayed, spec.amplitude_v, 0.0)
    return np.clip(v, -3.0, 3.0)


def run_ideal(
    spec: LawSpec,
    t_s: Array,
    schedule: FrequencySchedule,
    true_angle_rad: Array,
    params: SimParams = DEFAULT,
) -> ControlTrace:
    """true_angle_rad (n, ticks) is only used by the delay law (it reads the sensor)."""
    nominal = np.broadcast_to(schedule.angle_rad(t_s), true_angle_rad.shape)
    by, offset_y = nominal, 0.0
    if spec.mode == "delay":
        geo = SensorGeometry(params.sensor, params.actuator.moment_am2)
        by = geo.field_ut(true_angle_rad)[..., 1]
        offset_y = default_calibration(geo).offset_y_ut
    v = ideal_volts(spec, nominal, by, offset_y)
    v = np.ascontiguousarray(np.broadcast_to(v, true_angle_rad.shape), dtype=float)
    return ControlTrace(t_s=t_s, v_cmd_v=v, v_act_v=v.copy(), dac_code=None)


# ------------------------------------------------------------------ firmware --
class ProtocolSession:
    """Host side of the serial protocol over the native pipe, through the host's protocol
    client (meeso.device.protocol: ids, CRCs checked both ways, error replies raised by code),
    ticking the firmware while it waits (the field keeps coming from `field_at_tick`).
    A reply must come within `max_ticks`; E_BUSY is re-sent at once, up to `retries` times."""

    def __init__(
        self,
        fw: NativeFirmware,
        field_at_tick: Callable[[int], Array],
        *,
        max_ticks: int = 200,
        retries: int = 20,
    ) -> None:
        self.fw = fw
        self.field_at_tick = field_at_tick
        self.tick = 0
        self.codes: list[int] = []
        self.v_cmd: list[float] = []
        link = PipeLink(fw.rx_write_fitting, fw.tx_read, self._tick, tick_s=TICK_S)
        self._client = Client(
            link,
            retries=0,
            timeout_s=max_ticks * TICK_S,
            busy_retries=retries - 1,
            on_busy=lambda: None,
            timeout_advice=NO_REPLY_ADVICE,
        )

    def _tick(self) -> None:
        field = np.asarray(self.field_at_tick(self.tick), dtype=np.float32)[None, :]
        dac, v = self.fw.run(field)
        assert dac is not None and v is not None
        self.codes.append(int(dac[0]))
        self.v_cmd.append(float(v[0]))
        self.tick += 1

    def send(self, line: str) -> Reply:
        """One command; its `ok` reply (a refusal raises the DeviceError of its code)."""
        return self._client.request(line)


def _held(field: npt.NDArray[np.float32]) -> Callable[[int], Array]:
    """Field of tick i, holding the last row if the protocol exchange runs past the end."""

    def at(i: int) -> Array:
        return np.asarray(field[min(i, len(field) - 1)], dtype=np.float64)

    return at


def run_firmware(
    spec: LawSpec,
    t_s: Array,
    field_fn: Callable[[Array], Array],
    seeds: list[int],
    params: SimParams = DEFAULT,
    calibration: Calibration | None = None,
    sensor_noise_ut: float | None = None,
) -> ControlTrace:
    """field_fn(t_s (n_ticks,)) -> (n_trials, n_ticks, 3) true chip-frame field (µT).

    t_s must be the tick grid 0, 1 ms, 2 ms, ...; the pre-roll before 0 uses field_fn too.
    """
    cal = calibration or default_calibration(
        SensorGeometry(params.sensor, params.actuator.moment_am2)
    )
    dt = params.tick_s
    n_pre = round(PRE_ROLL_S / dt)
    pre_t = (np.arange(n_pre, dtype=np.float64) - n_pre) * dt
    # Step i runs from t_i to t_i + dt and is given the field at its end (meeso_native.h).
    pre_field = field_fn(pre_t + dt).astype(np.float32)
    main_field = field_fn(t_s + dt).astype(np.float32)
    n = len(seeds)
    codes = np.zeros((n, len(t_s)), dtype=np.uint16)
    vcmd = np.zeros((n, len(t_s)), dtype=np.float32)
    for j, seed in enumerate(seeds):
        fw = NativeFirmware(seed)
        try:
            if sensor_noise_ut is not None:
                fw.set_noise_ut(sensor_noise_ut)
            pre = pre_field[j]
            main = main_field[j]
            sess = ProtocolSession(fw, _held(pre))
            for name, value in cal.as_params().items():
                sess.send(f"set {name} {value:.9g}")
            if sess.tick < n_pre:
                fw.run(pre[sess.tick :])
            # the mode is still OFF here: this code and 0 V are what hold before t = 0
            code_at_0 = fw.dac_code()
            # t = 0: the host applies the run's configuration; time keeps running meanwhile
            sess2 = ProtocolSession(fw, _held(main))
            sess2.send(spec.command())
            k = sess2.tick
            codes[j, :k] = sess2.codes
            vcmd[j, :k] = sess2.v_cmd
            dac, v = fw.run(main[k:])
            assert dac is not None and v is not None
            codes[j, k:] = dac
            vcmd[j, k:] = v
            # Align with t_s: step i's edge (at t_i + dt) writes the code tick i-1 computed,
            # so the code in effect at t_i is dac[i-1] and its command v_cmd[i-2].
            codes[j] = np.concatenate(([code_at_0], codes[j, :-1]))
            vcmd[j] = np.concatenate(([0.0, 0.0], vcmd[j, :-2]))
        finally:
            fw.destroy()
    chain = ActuatorChain(params.stage, params.ipmc, params.body, dt)
    return ControlTrace(
        t_s=t_s, v_cmd_v=vcmd.astype(float), v_act_v=chain.v_act(codes), dac_code=codes
    )
