"""The coupled stepper of the reduced model (gait_coupled.py): its friction solve obeys
Coulomb's law, and both of the reduced model's steppers walk the robot the right way."""

from __future__ import annotations

import numpy as np
import pytest
from meeso_sim.batch import run_batch
from meeso_sim.controllers import LawSpec
from meeso_sim.gait_coupled import solve_friction
from meeso_sim.params import DEFAULT, SimParams, rolling_model


def _problems(n: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    b = rng.normal(size=(n, 3, 3))
    a = b @ b.transpose(0, 2, 1) + 0.5 * np.eye(3)
    r = rng.normal(size=(n, 3))
    # slip directions as the model's: well apart (singular values of L within 0.5..2)
    u, _, vt = np.linalg.svd(rng.normal(size=(n, 3, 3)))
    lmat = u @ (rng.uniform(0.5, 2.0, size=(n, 3))[:, :, None] * vt)
    cap = rng.uniform(0.0, 2.0, size=(n, 3))
    return a, r, lmat, cap


def test_friction_solve_is_the_coulomb_solution() -> None:
    """Stationarity A y + r + L lam = 0, |lam_i| <= cap_i, and a contact that slips carries
    its full friction against the slip (lam_i = cap_i sign(l_i · y))."""
    a, r, lmat, cap = _problems(400, 1)
    y, lam = solve_friction(a, r, lmat, cap, np.zeros((400, 3)), sweeps=300)
    resid = np.einsum("nij,nj->ni", a, y) + r + np.einsum("nij,nj->ni", lmat, lam)
    assert np.abs(resid).max() < 1e-9
    assert np.all(np.abs(lam) <= cap + 1e-12)
    slip = np.einsum("nki,nk->ni", lmat, y)
    moving = np.abs(slip) > 1e-6
    np.testing.assert_allclose(lam[moving], (cap * np.sign(slip))[moving], atol=1e-6)
    # a contact short of its friction does not slip
    held = np.abs(lam) < cap - 1e-6
    assert np.abs(slip[held]).max() < 1e-6
    assert moving.sum() > 100 and held.sum() > 100  # both cases were exercised


def test_friction_solve_limits() -> None:
    a, r, lmat, _ = _problems(50, 2)
    free, _ = solve_friction(a, r, lmat, np.zeros((50, 3)), np.zeros((50, 3)))
    np.testing.assert_allclose(free, -np.linalg.solve(a, r[..., None])[..., 0], rtol=1e-10)
    # friction that can hold anything: every contact sticks
    y, _ = solve_friction(a, r, lmat, np.full((50, 3), 1e9), np.zeros((50, 3)), sweeps=500)
    assert np.abs(np.einsum("nki,nk->ni", lmat, y)).max() < 1e-6


def test_a_warm_start_converges_across_steps() -> None:
    """The stepper runs few sweeps a step from the last step's forces: repeated on one
    problem, that reaches the converged forces."""
    a, r, lmat, cap = _problems(100, 3)
    _, lam_ref = solve_friction(a, r, lmat, cap, np.zeros((100, 3)), sweeps=300)
    lam = np.zeros((100, 3))
    for _ in range(100):
        _, lam = solve_friction(a, r, lmat, cap, lam)
    np.testing.assert_allclose(lam, lam_ref, atol=1e-6)


@pytest.mark.parametrize("params", [DEFAULT, rolling_model()], ids=["coupled", "rolling"])
def test_both_steppers_walk_forward_faster_with_positive_voltage(params: SimParams) -> None:
    res = run_batch(
        [LawSpec("dc", dc_voltage_v=-3.0), LawSpec("dc", dc_voltage_v=3.0)],
        4,
        "ideal",
        params=params,
        duration_s=6.0,
        stop_x_mm=None,
    )
    x = res.gait.x_mm
    neg, pos = x[res.slices[0]], x[res.slices[1]]
    travel_neg, travel_pos = neg[:, -1] - neg[:, 0], pos[:, -1] - pos[:, 0]
    assert np.all(travel_neg > 2.0), travel_neg
    assert travel_pos.mean() > 1.3 * travel_neg.mean(), (travel_pos, travel_neg)


def test_dynamic_normal_forces_carry_the_feet_inertia() -> None:
    """Newton-Euler on the whole robot: the floor's extra push is the feet's mass times their
    upward accelerations, and a pitch acceleration needs a couple from the floor, a load
    moved from one contact to the other, span·dN_front = -I_cm (th1'' + th2'')."""
    from meeso_sim.gait import GaitModel

    gm = GaitModel(DEFAULT, medium="paper")
    rng = np.random.default_rng(8)
    n = 16
    th = np.stack([rng.uniform(0.05, 0.4, n), rng.uniform(-0.4, -0.05, n)], axis=1)
    x = rng.uniform(-0.01, 0.01, n)
    m_a = np.tile([0.0, 0.0, -33.0], (n, 1))
    r_a = np.tile([0.0, 0.0, 0.22], (n, 1))
    zero = np.zeros(n)
    q1, q2, _, _ = gm.normal_forces(th, x, m_a, r_a)
    s1, s2, _, _ = gm.normal_forces(th, x, m_a, r_a, accel=(zero,) * 6)
    np.testing.assert_allclose((s1, s2), (q1, q2), rtol=0, atol=1e-15)

    a1z, a2z = rng.normal(0.0, 2.0, n), rng.normal(0.0, 2.0, n)  # m/s²
    d1, d2, _, _ = gm.normal_forces(th, x, m_a, r_a, accel=(zero, a1z, zero, zero, a2z, zero))
    np.testing.assert_allclose(
        (d1 - q1) + (d2 - q2), gm.slide_mass_kg * (a1z + a2z), rtol=1e-9, atol=1e-12
    )

    al1, al2 = rng.normal(0.0, 300.0, n), rng.normal(0.0, 300.0, n)  # rad/s²
    p1, p2, _, _ = gm.normal_forces(th, x, m_a, r_a, accel=(zero, zero, al1, zero, zero, al2))
    np.testing.assert_allclose(p1 - q1, -(p2 - q2), rtol=0, atol=1e-12)
    sh = gm.geo.shape(th[:, 0], th[:, 1])
    span = sh.dx - gm.geo.contact_offset(th[:, 1]) + gm.geo.contact_offset(th[:, 0])
    np.testing.assert_allclose(
        span * (p2 - q2), -gm.pitch_inertia_cm_kg_m2 * (al1 + al2), rtol=1e-9, atol=1e-15
    )
    assert np.abs(p2 - q2).max() > 1e-4  # the couples moved a measurable load (> 0.1 mN)


def test_the_coupled_stepper_uses_the_dynamic_normal_forces_only_when_asked() -> None:
    """At rest the two balances agree; in the walk the inertial terms move load between the
    feet (recorded n_rear_n, n_front_n), by mN in the snap-through."""
    import dataclasses as dc

    law = [LawSpec("dc", dc_voltage_v=0.0)]
    runs = {}
    for mode in ("quasi_static", "dynamic"):
        p = dc.replace(DEFAULT, normal_forces=mode)
        runs[mode] = run_batch(
            law, 2, "ideal", params=p, duration_s=3.0, stop_x_mm=None, medium="paper"
        ).gait
    q, d = runs["quasi_static"], runs["dynamic"]
    # the first steps (before three states are known) are the same balance
    np.testing.assert_allclose(d.n_rear_n[:, :3], q.n_rear_n[:, :3], rtol=1e-12)
    gap = np.abs(d.n_front_n - q.n_front_n).max()
    assert gap > 1e-3, gap  # > 1 mN somewhere in three turns
    with pytest.raises(ValueError, match="normal_forces"):
        run_batch(
            law, 1, "ideal", params=dc.replace(DEFAULT, normal_forces="static"),
            duration_s=0.1, stop_x_mm=None, medium="paper",
        )  # fmt: skip
