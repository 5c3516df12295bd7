"""DAC -> LM675 -> IPMC chain against closed-form responses."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from meeso_sim.actuator_chain import ActuatorChain
from meeso_sim.params import DEFAULT


def test_dac_span_maps_to_plus_minus_3_v_and_clamps() -> None:
    chain = ActuatorChain()
    np.testing.assert_allclose(chain.dac_volts([0, 4095]), [0.55, 2.75])
    v = chain.v_act(np.array([[0, 0, 4095, 4095, 2048]]))
    np.testing.assert_allclose(v[0, [0, 1, 3]], [-3.0, -3.0, 3.0], atol=1e-9)
    assert abs(v[0, 4]) < 2e-3  # mid code: within one LSB of 0 V
    loud = dc.replace(DEFAULT.stage, gain=10.0)
    v2 = ActuatorChain(stage=loud).v_act(np.array([[0, 4095]]))
    np.testing.assert_allclose(v2[0], [-3.0, 3.0])  # the stage clamp holds whatever the gain


def test_code_for_volts_inverts_the_static_map() -> None:
    chain = ActuatorChain()
    volts = np.linspace(-3, 3, 13)
    codes = chain.code_for_volts(volts)
    back = chain.v_act(codes[None, :])[0]
    assert np.abs(back - volts).max() <= 6.0 / 4095


def test_ipmc_current_step_is_the_rc_response() -> None:
    ip = DEFAULT.ipmc
    chain = ActuatorChain()
    v = np.concatenate([np.zeros(10), np.full(3000, 2.0)])
    i = chain.current_a(v[None, :])[0]
    rs, rp, c = ip.r_series_ohm, ip.r_leak_ohm, ip.c_double_layer_f
    tau = rs * rp * c / (rs + rp)
    t = (np.arange(len(v)) - 10) * 1e-3
    expected = np.where(
        t >= 0, 2.0 / (rs + rp) + (2.0 / rs - 2.0 / (rs + rp)) * np.exp(-t / tau), 0
    )
    # zero-order hold: the discrete response equals the continuous one at the sample instants
    np.testing.assert_allclose(i[11:], expected[11:], rtol=0.02)


def test_moment_lag_and_back_relaxation() -> None:
    ip = dc.replace(DEFAULT.ipmc, moment_model="relax", tau1_s=0.2, tau2_s=5.0, relax_fraction=0.4)
    chain = ActuatorChain(ipmc=ip)
    m0 = DEFAULT.body.m0_n_m_per_v
    v = np.concatenate([np.zeros(5), np.full(60000, 3.0)])
    m = chain.moment_n_m(v[None, :])[0]
    peak = m.max()
    assert 0.8 * 3 * m0 < peak < 3 * m0  # rises with the lag, then relaxes
    np.testing.assert_allclose(m[-1], (1 - 0.4) * 3 * m0, rtol=1e-3)
    lin = ActuatorChain().moment_n_m(v[None, :])[0]
    np.testing.assert_allclose(lin[-1], 3 * m0)
    lag = ActuatorChain(ipmc=dc.replace(ip, moment_model="lag")).moment_n_m(v[None, :])[0]
    np.testing.assert_allclose(lag[5 + 200], 3 * m0 * (1 - np.exp(-1.0)), rtol=0.01)
