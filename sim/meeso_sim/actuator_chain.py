"""DAC code -> DAC volts -> LM675 stage -> v_act_v -> IPMC (current, moment), at the 1 ms tick.

The LTI parts are python-control transfer functions discretised (zero-order hold) at the tick;
they are applied along the last (time) axis with scipy.signal.lfilter, so a whole batch of
trials is filtered at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
import numpy.typing as npt
from scipy.signal import lfilter, lfiltic

from .params import DEFAULT, BodyParams, IpmcParams, StageParams

Array = npt.NDArray[np.float64]


def _discrete(sys: ct.TransferFunction, dt_s: float) -> tuple[Array, Array]:
    d = ct.c2d(sys, dt_s, method="zoh")
    num = np.atleast_1d(np.squeeze(d.num[0][0]))
    den = np.atleast_1d(np.squeeze(d.den[0][0]))
    return num / den[0], den / den[0]


def _filter(num_den: tuple[Array, Array], x: Array) -> Array:
    """Filter along time from rest at the first sample's value (no start-up transient)."""
    num, den = num_den
    x = np.asarray(x, dtype=float)
    dc = num.sum() / den.sum()
    x0 = x[..., :1]
    # steady state for a constant input x0, so a held DC level stays put
    zi_unit = lfiltic(num, den, y=np.full(len(den) - 1, dc), x=np.ones(len(num) - 1))
    zi = zi_unit * x0
    y, _ = lfilter(num, den, x, axis=-1, zi=zi)
    return np.asarray(y)


@dataclass(frozen=True)
class ActuatorChain:
    stage: StageParams = DEFAULT.stage
    ipmc: IpmcParams = DEFAULT.ipmc
    body: BodyParams = DEFAULT.body
    tick_s: float = DEFAULT.tick_s

    # ---------------------------------------------------------------- models --
    def stage_tf(self) -> ct.TransferFunction:
        """LM675 stage volts/volt around its midpoint: gain with its (far) power bandwidth."""
        tau = 1.0 / (2 * np.pi * self.stage.bandwidth_hz)
        return ct.tf([self.stage.gain], [tau, 1.0])

    def current_tf(self) -> ct.TransferFunction:
        """IPMC admittance I/V = 1 / (R_s + R_p || 1/(sC))."""
        rs, rp, c = self.ipmc.r_series_ohm, self.ipmc.r_leak_ohm, self.ipmc.c_double_layer_f
        return ct.tf([rp * c, 1.0], [rs * rp * c, rs + rp])

    def moment_tf(self) -> ct.TransferFunction:
        """M/V (N·m/V): m0, optionally with the first-order lag and back-relaxation."""
        m0 = self.body.m0_n_m_per_v
        ip = self.ipmc
        if ip.moment_model == "linear":
            return ct.tf([m0], [1.0])
        lag = ct.tf([m0], [ip.tau1_s, 1.0])
        if ip.moment_model == "lag":
            return lag
        if ip.moment_model == "relax":
            # back-relaxation: the full response at first, (1 - r) of it under a sustained
            # voltage, i.e. 1 - r/(1 + s·τ2). (An earlier draft's 1 - r·τ2 s/(1 + τ2 s) has the
            # opposite limits: full at DC, reduced at high frequency.)
            r = ip.relax_fraction
            relax = ct.tf([ip.tau2_s, 1.0 - r], [ip.tau2_s, 1.0])
            return lag * relax
        raise ValueError(f"ipmc.moment_model={ip.moment_model!r}; use 'linear', 'lag' or 'relax'")

    # ------------------------------------------------------------ signals --
    def dac_volts(self, dac_code: npt.ArrayLike) -> Array:
        s = self.stage
        full = (1 << s.dac_bits) - 1
        return s.dac_v_min + (s.dac_v_max - s.dac_v_min) * np.asarray(dac_code, float) / full

    def v_act(self, dac_code: npt.ArrayLike) -> Array:
        """Amplifier output (V) per tick for DAC codes (..., n_ticks), clamped like the stage."""
        v_in = self.dac_volts(dac_code) - self.stage.v_mid
        y = _filter(_discrete(self.stage_tf(), self.tick_s), v_in)
        return np.clip(y, -self.stage.clamp_v, self.stage.clamp_v)

    def code_for_volts(self, volts: npt.ArrayLike) -> Array:
        """Nearest DAC code for stage-output volts (the inverse of the static map)."""
        s = self.stage
        full = (1 << s.dac_bits) - 1
        v_dac = np.asarray(volts, float) / s.gain + s.v_mid
        code = np.rint((v_dac - s.dac_v_min) / (s.dac_v_max - s.dac_v_min) * full)
        return np.clip(code, 0, full)

    def current_a(self, v_act: Array) -> Array:
        return _filter(_discrete(self.current_tf(), self.tick_s), v_act)

    def moment_n_m(self, v_act: Array) -> Array:
        """IPMC moment per tick (N·m) for amplifier volts (..., n_ticks)."""
        if self.ipmc.moment_model == "linear":
            return self.body.m0_n_m_per_v * np.clip(v_act, -3.0, 3.0)
        return _filter(_discrete(self.moment_tf(), self.tick_s), v_act)
