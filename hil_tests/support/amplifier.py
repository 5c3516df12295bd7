"""The simulated amplifier: DAC code -> LM675 stage -> volts at the IPMC.

Uses the simulator's actuator chain (meeso_sim.actuator_chain) with its
hardware clamp moved out of the way (a clamp in the *model* would hide the
very overvoltage the invariant looks for). Without meeso_sim the same static
map comes from the default stage values (DAC 0.55-2.75 V, gain 6/2.2 about
1.65 V: code 0 -> -3 V, code 4095 -> +3 V).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import numpy.typing as npt

DAC_V_MIN = 0.55
DAC_V_MAX = 2.75
DAC_FULL = 4095
DEFAULT_GAIN = 6.0 / 2.2
V_MID = 1.65


class Amplifier:
    """gain_scale > 1 models a stage built with more gain than the default (a
    rig whose full DAC swing is more than +-3 V): only a correct out.cal_* then
    keeps the IPMC within 3 V."""

    def __init__(self, gain_scale: float = 1.0) -> None:
        self.gain_v_per_v = DEFAULT_GAIN * gain_scale
        self._chain = None
        try:
            from meeso_sim.actuator_chain import ActuatorChain
            from meeso_sim.params import StageParams
        except ImportError:
            return
        stage = dataclasses.replace(StageParams(), gain=self.gain_v_per_v, clamp_v=1e6)
        self._chain = ActuatorChain(stage=stage)

    @property
    def uses_sim_chain(self) -> bool:
        return self._chain is not None

    def static_volts(self, dac_code: npt.ArrayLike) -> npt.NDArray[np.float64]:
        code = np.asarray(dac_code, dtype=np.float64)
        v_dac = DAC_V_MIN + (DAC_V_MAX - DAC_V_MIN) * code / DAC_FULL
        return np.asarray(self.gain_v_per_v * (v_dac - V_MID))

    def volts(self, dac_code: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Volts at the IPMC per tick for a DAC code sequence (1 ms ticks)."""
        if self._chain is None:
            return self.static_volts(dac_code)
        return np.asarray(self._chain.v_act(np.asarray(dac_code, dtype=np.float64)))

    def code_for(self, volts: float) -> int:
        v_dac = volts / self.gain_v_per_v + V_MID
        return round((v_dac - DAC_V_MIN) / (DAC_V_MAX - DAC_V_MIN) * DAC_FULL)
