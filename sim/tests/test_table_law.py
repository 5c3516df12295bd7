"""The TABLE law's meaning (points, interpolation, wrap, phase), CSV tables, and the IPMC cost."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from meeso.table_law import (
    TableError,
    check_table_mv,
    load_table,
    parse_csv_law,
    resample,
    square_table_mv,
    table_volts,
    write_table_csv,
)
from meeso_sim.actuator_chain import ActuatorChain
from meeso_sim.controllers import LawSpec, ideal_volts, run_ideal
from meeso_sim.ipmc_cost import ipmc_cost
from meeso_sim.magnet import FrequencySchedule
from meeso_sim.params import DEFAULT

DEG = math.pi / 180


def test_points_interpolation_wrap_and_phase() -> None:
    tab = [0, 1000, -1000, 3000]  # points at 0, 90, 180, 270 deg
    at = lambda deg, ph=0.0: float(table_volts(tab, deg * DEG, ph))  # noqa: E731
    assert at(0) == 0.0 and at(90) == 1.0 and at(270) == 3.0
    assert at(45) == pytest.approx(0.5)
    assert at(135) == pytest.approx(0.0)
    assert at(315) == pytest.approx(1.5)  # from the last point back towards the first
    assert at(360 + 45) == pytest.approx(0.5) and at(-45) == pytest.approx(1.5)
    assert at(0, ph=90.0) == pytest.approx(1.0)  # V = table(theta + phase)
    assert at(-90, ph=90.0) == 0.0


def test_against_an_independent_periodic_interpolation() -> None:
    rng = np.random.default_rng(5)
    tab = [int(v) for v in rng.integers(-3000, 3001, 37)]
    deg = rng.uniform(-720, 720, 2000)
    ph = 33.3
    pts = np.arange(38) * 360.0 / 37
    ref = np.interp(np.mod(deg + ph, 360.0), pts, [*tab, tab[0]]) / 1000.0
    assert np.max(np.abs(table_volts(tab, deg * DEG, ph) - ref)) < 1e-9


def test_tables_are_checked() -> None:
    assert check_table_mv([3000, -3000]) == (3000, -3000)
    with pytest.raises(TableError, match="3001 mV"):
        check_table_mv([0, 3001])
    with pytest.raises(TableError, match="1 to 64 points"):
        check_table_mv([0] * 65)
    with pytest.raises(TableError, match="1 to 64 points"):
        check_table_mv([])
    with pytest.raises(TableError, match="whole number"):
        check_table_mv([0.5])
    with pytest.raises(ValueError, match="3001"):
        LawSpec("table", table_mv=(3001,))
    # the spec keeps the checked table (a tuple), not the caller's list
    assert LawSpec("table", table_mv=[1000, -1000]).table_mv == (1000, -1000)


def test_csv_rows_of_the_grid_load_unchanged(tmp_path: Path) -> None:
    tab = tuple(int(v) for v in np.rint(2500 * np.sin(np.arange(64) * 2 * np.pi / 64)))
    path = write_table_csv(tmp_path / "law.csv", tab)
    got = load_table(path)
    assert got.table_mv == tab and got.max_change_mv < 1.0 and got.warning is None
    # 16 uniform rows stay 16 points
    sixteen = write_table_csv(tmp_path / "16.csv", tab[::4])
    assert load_table(sixteen).table_mv == tab[::4]


def test_resampling_measures_its_change() -> None:
    # 32 uniform rows onto 64 points: every row is a point, the midpoints are linear
    rows = "\n".join(f"{11.25 * k},{2.0 * math.sin(k * 2 * math.pi / 32):.4f}" for k in range(32))
    fine = resample(parse_csv_law(rows), points=64)
    assert len(fine.table_mv) == 64 and fine.max_change_mv <= 0.5 and fine.warning is None
    # a sharp step between 179 and 181 deg: 64 points (5.6 deg apart) cannot hold it
    for text, warn in (("0,3\n179,3\n181,0\n359,0\n", True), (SEVEN_ROWS, True)):
        law = parse_csv_law(text)
        got = resample(law)
        assert (got.warning is not None) == warn and "64 rows" in (got.warning or "64 rows")
        # the measured change is the true largest gap: check it on a dense grid
        dense = np.linspace(0, 360, 72001)
        gap = np.abs(table_volts(got.table_mv, dense * DEG, 0.0) - law.volts_at(dense))
        assert got.max_change_mv == pytest.approx(gap.max() * 1000.0, abs=0.5)
    assert resample(parse_csv_law("0,3\n179,3\n181,0\n359,0\n")).max_change_mv > 1000


SEVEN_ROWS = "angle_deg,volts\n0,0\n50,1\n100,2\n170,2.5\n220,1\n300,-1\n340,-0.5\n"


def test_bad_csv_is_refused_with_where() -> None:
    with pytest.raises(TableError, match=r"row 3: 3\.2 V"):
        parse_csv_law("angle_deg,volts\n0,1\n90,3.2\n")
    with pytest.raises(TableError, match="two rows at 0 deg"):
        parse_csv_law("0,1\n360,2\n")
    with pytest.raises(TableError, match="header"):
        parse_csv_law("theta,v\n0,1\n")
    with pytest.raises(TableError, match="no rows"):
        parse_csv_law("# nothing\n")
    with pytest.raises(TableError, match="not two numbers"):
        parse_csv_law("0,one\n")


def test_ideal_table_law_is_the_table_on_the_nominal_angle() -> None:
    tab = square_table_mv(3.0, 270.0)
    t = np.arange(3000) * 1e-3
    sched = FrequencySchedule(1.0)
    tr = run_ideal(LawSpec("table", table_mv=tab, phase_deg=0.0), t, sched, np.zeros((2, 3000)))
    deg = np.mod(360.0 * t, 360.0)
    ref = np.interp(deg, np.arange(65) * 360 / 64, [*tab, tab[0]]) / 1000.0
    assert np.max(np.abs(tr.v_act_v - ref[None, :])) < 1e-9
    # the square table is the square law except on the two one-point ramps
    sq = ideal_volts(LawSpec("square", amplitude_v=3.0, phase_deg=270.0), 2 * np.pi * t, t, 0.0)
    differ = np.abs(tr.v_act_v[0] - sq) > 1e-9
    assert 0 < differ.mean() <= 2 * (1 / 64) + 0.002


def test_ipmc_energy_of_dc_is_v_squared_over_the_resistances() -> None:
    chain = ActuatorChain(DEFAULT.stage, DEFAULT.ipmc, DEFAULT.body, DEFAULT.tick_s)
    t = np.arange(5000) * 1e-3
    v = np.stack([np.full_like(t, 3.0), np.zeros_like(t), np.full_like(t, -2.0)])
    cost = ipmc_cost(v, t, chain, FrequencySchedule(1.0))
    r = DEFAULT.ipmc.r_series_ohm + DEFAULT.ipmc.r_leak_ohm  # steady state: C carries no current
    assert cost.energy_j_per_rev == pytest.approx([9.0 / r, 0.0, 4.0 / r], rel=1e-3)
    assert cost.active_s_per_rev == pytest.approx([1.0, 0.0, 1.0])
    # at 2 Hz a revolution takes half the time: half the energy per revolution
    fast = ipmc_cost(v[:1], t, chain, FrequencySchedule(2.0))
    assert fast.energy_j_per_rev[0] == pytest.approx(4.5 / r, rel=1e-3)


def test_ipmc_energy_of_a_square_law_charges_the_double_layer_every_turn() -> None:
    """0/3 V square at 1 Hz on R_s + (R_p || C), from the periodic RC solution: the source
    delivers V·i only while high, i = (V - v_C)/R_s."""
    ip = DEFAULT.ipmc
    chain = ActuatorChain(DEFAULT.stage, ip, DEFAULT.body, DEFAULT.tick_s)
    t = np.arange(11000) * 1e-3
    volts, half = 3.0, 0.5
    v = np.where(np.mod(t, 1.0) < half, volts, 0.0)[None, :]
    cost = ipmc_cost(v, t, chain, FrequencySchedule(1.0), settle_s=3.0)
    rs, rp, c = ip.r_series_ohm, ip.r_leak_ohm, ip.c_double_layer_f
    tau = rs * rp / (rs + rp) * c
    vf = volts * rp / (rs + rp)  # v_C it tends to while high (0 while low)
    a = math.exp(-half / tau)
    low = vf * a / (1 + a)  # v_C at the rising edge in the periodic regime
    int_vc = vf * half + (low - vf) * tau * (1 - a)
    energy = volts / rs * (volts * half - int_vc)
    assert energy > 2.5 * 9.0 / (rs + rp)  # three times DC's, from recharging C every turn
    assert cost.energy_j_per_rev[0] == pytest.approx(energy, rel=0.01)
    assert cost.active_s_per_rev[0] == pytest.approx(0.5, abs=0.002)


def test_a_scenario_runs_a_table_file(tmp_path: Path) -> None:
    from meeso_sim.scenario import ScenarioError, load, run_scenario

    write_table_csv(tmp_path / "law.csv", [0, 1500, 3000, 1500])
    sc = {
        "duration_s": 2.0,
        "controller": "ideal",
        "firmware": {"mode": "table", "table_file": str(tmp_path / "law.csv"), "phase_deg": 90},
    }
    trace = np.genfromtxt(
        run_scenario(sc, tmp_path / "out", progress=False), delimiter=",", names=True
    )
    nominal = 2 * np.pi * trace["t_s"]  # 1 Hz; the ideal law runs on the nominal angle
    want = table_volts([0, 1500, 3000, 1500], nominal, 90.0)
    assert np.max(np.abs(trace["v_cmd_v"] - want)) < 1e-4
    # the filled-in scenario carries the table itself and loads again
    again = load(tmp_path / "out" / "scenario.json")
    assert again["firmware"]["table_mv"] == [0, 1500, 3000, 1500]
    with pytest.raises(ScenarioError, match="table_file"):
        load({"firmware": {"mode": "table"}})
    with pytest.raises(ScenarioError, match="3100 mV"):
        load({"firmware": {"mode": "table", "table_mv": [0, 3100]}})
