"""What a law costs the IPMC: electrical energy per magnet revolution and time above 1 V.

An IPMC wears with the charge driven through it and with the time it is held at a high
voltage (the paper's argument for the square law: half the active time of DC). The energy
is the integral of v_act · i over whole revolutions, i from the actuator chain's IPMC
admittance (actuator_chain.current_tf): over a whole number of revolutions in a periodic
regime the double layer's stored energy returns, so what is left is what the IPMC
dissipates (R_s and R_p).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .actuator_chain import ActuatorChain
from .magnet import FrequencySchedule

Array = npt.NDArray[np.float64]

ACTIVE_LEVEL_V = 1.0  # "time above 1 V": |v_act| beyond this counts as active
SETTLE_S = 1.0  # [A] the first second is left out: the chain starts from rest


@dataclass(frozen=True)
class IpmcCost:
    energy_j_per_rev: Array  # (..., ) per trial
    active_s_per_rev: Array  # time with |v_act| > 1 V, per revolution


def ipmc_cost(
    v_act_v: Array,
    t_s: Array,
    chain: ActuatorChain,
    schedule: FrequencySchedule,
    settle_s: float = SETTLE_S,
) -> IpmcCost:
    """v_act_v (..., n_ticks) on the tick grid t_s: cost per revolution after settle_s."""
    v = np.asarray(v_act_v, dtype=float)
    i_a = chain.current_a(v)
    keep = t_s >= settle_s
    if not np.any(keep):
        raise ValueError(f"the run ({t_s[-1]:.1f} s) is shorter than the settling {settle_s} s")
    dt = chain.tick_s
    t0, t1 = float(t_s[keep][0]), float(t_s[keep][-1]) + dt
    turns = float(np.abs(schedule.angle_rad(t1) - schedule.angle_rad(t0))) / (2 * np.pi)
    if turns <= 0:
        raise ValueError("the magnet does not turn: no cost per revolution")
    energy = np.sum(v[..., keep] * i_a[..., keep], axis=-1) * dt / turns
    active = np.sum(np.abs(v[..., keep]) > ACTIVE_LEVEL_V, axis=-1) * dt / turns
    return IpmcCost(energy_j_per_rev=energy, active_s_per_rev=active)
