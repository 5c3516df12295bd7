"""Physics checks of the reduced gait model (each could fail if a sign or term were wrong)."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from meeso_sim.batch import run_batch
from meeso_sim.controllers import LawSpec
from meeso_sim.gait import GaitModel, Geometry
from meeso_sim.magnet import FrequencySchedule, draw_trials
from meeso_sim.params import DEFAULT, SimParams


def _travel_mm(
    params: SimParams, law: LawSpec, *, f_hz: float = 1.0, dur: float = 8.0
) -> np.ndarray:
    res = run_batch(
        [law],
        4,
        "ideal",
        params=params,
        duration_s=dur,
        stop_x_mm=None,
        schedule=FrequencySchedule(f_hz),
    )
    x = res.gait.x_mm
    return x[:, -1] - x[:, 0]


def test_the_drive_sense_moves_the_robot_to_plus_x(quiet_params: SimParams) -> None:
    travel = _travel_mm(quiet_params, LawSpec("off"))
    assert np.all(travel > 8.0), travel  # ~2 mm per turn for 8 turns


def test_reversing_the_rotation_reverses_travel(quiet_params: SimParams) -> None:
    fwd = _travel_mm(quiet_params, LawSpec("off"), f_hz=1.0)
    rev = _travel_mm(quiet_params, LawSpec("off"), f_hz=-1.0)
    assert np.all(rev < -8.0), rev
    np.testing.assert_allclose(-rev.mean(), fwd.mean(), rtol=0.25)  # mirror symmetry


def test_swapping_both_polarities_equals_a_half_turn_of_the_magnet(quiet_params: SimParams) -> None:
    """U = -m·B is bilinear in the foot and actuator moments: flipping both feet is the same
    as turning the magnet by pi. (So the polarity cannot set the direction; it only moves
    the phase reference of the sine/square laws by pi, see docs/simulation.md.)"""
    t = np.arange(0.0, 4.0, quiet_params.dt_gait_s)
    rng = np.random.default_rng(3)
    trials = draw_trials(3, rng, quiet_params.actuator, quiet_params.noise, robot_axis_z_m=0.00635)
    angle = np.tile(2 * np.pi * t, (3, 1))
    moment = np.full_like(angle, 2e-5)
    start = np.full(3, -2e-3)
    scatter = np.zeros((3, 2))
    swapped = dc.replace(quiet_params, rear_foot_polarity=-quiet_params.rear_foot_polarity)
    a = GaitModel(quiet_params).run(t, angle, moment, trials, start, rng, friction_scatter=scatter)
    b = GaitModel(swapped).run(
        t, angle + np.pi, moment, trials, start, rng, friction_scatter=scatter
    )
    np.testing.assert_allclose(a.x_mm, b.x_mm, atol=1e-4)  # 0.1 µm: rounding only
    assert a.x_mm[:, -1].min() > 3.0


def test_zero_actuator_moment_gives_no_motion(quiet_params: SimParams) -> None:
    dead = dc.replace(quiet_params, actuator=dc.replace(quiet_params.actuator, moment_am2=0.0))
    assert np.all(np.abs(_travel_mm(dead, LawSpec("dc", dc_voltage_v=3.0))) < 1e-6)
    # the IPMC alone, switching smoothly, cannot walk the robot (the paper's §3 remark). A
    # square-switching IPMC does walk the reduced robot a little (unequal foot friction and
    # the feet's inertia at each edge), which the 3D model does not show: docs/simulation.md
    # §8 lists it as an open disagreement.
    ipmc_only = _travel_mm(dead, LawSpec("sine", amplitude_v=3.0, phase_deg=0.0))
    assert np.all(np.abs(ipmc_only) < 0.5), ipmc_only


def test_positive_ipmc_voltage_arches_the_body(quiet_params: SimParams) -> None:
    res = run_batch(
        [LawSpec("dc", dc_voltage_v=-3.0), LawSpec("dc", dc_voltage_v=3.0)],
        2,
        "ideal",
        params=quiet_params,
        duration_s=3.0,
        stop_x_mm=None,
    )
    a = res.gait.alpha_rad
    assert a[res.slices[1]].mean() > a[res.slices[0]].mean() + 0.1


def test_geometry_is_continuous_and_rolls_with_gain_2r() -> None:
    geo = Geometry(DEFAULT)
    eps = 1e-9
    for f in (geo.anchor_offset, geo.centre_z):
        assert abs(f(np.array(eps)) - f(np.array(-eps))) < 1e-8
    sep = geo.anchor_separation
    assert abs(sep(np.array(eps), np.array(-eps)) - sep(np.array(-eps), np.array(eps))) < 1e-8
    # small-angle rocking gain -dS/dalpha = 2R for an arch (feet +alpha, -alpha) of feet
    # tipping on their base (docs/reference/gait-numbers.md §8); the clamps and the strip add
    # only second order
    h = 1e-4
    gain = -(sep(np.array(h), np.array(-h)) - sep(np.array(-h), np.array(h))) / (2 * h)
    np.testing.assert_allclose(gain, 2 * DEFAULT.foot.radius_m, rtol=1e-3)


def test_a_pitched_foot_in_the_trough_bears_on_its_face_edge_up_the_walls() -> None:
    """Brute force: the lowest centre height at which a ring foot (sharp edges) pitched by th
    fits in the half-cylinder, over points of its two face-edge circles, against the model's
    closed form; and the rolling lever -d(offset)/dth = centre height minus the height of
    the line it pitches about (where those points touch the wall)."""
    p = dc.replace(DEFAULT, foot=dc.replace(DEFAULT.foot, base_radius_m=0.0))
    geo = Geometry(p)
    r, t = p.foot.radius_m, p.foot.thickness_m
    rt = 0.5 * p.model3d.trough_diameter_m
    psi = np.linspace(0.0, 2 * np.pi, 200001)
    for th in (0.2, 0.5, 0.7, 0.9, -0.7):
        best_z, best_zc = -np.inf, 0.0
        for face in (-0.5, 0.5):
            y = r * np.cos(psi)
            dz = r * np.sin(psi) * np.cos(th) + face * t * np.sin(th)  # rim point below centre
            wall = rt - np.sqrt(np.maximum(rt * rt - y * y, 0.0))  # trough surface height at y
            need = wall - dz  # centre height that puts this rim point on the wall
            i = int(np.argmax(need))
            if need[i] > best_z:
                best_z, best_zc = need[i], wall[i]
        np.testing.assert_allclose(geo.centre_z(np.array(th)), best_z, atol=2e-7)
        h = 1e-6
        lever = -(geo.anchor_offset(np.array(th + h)) - geo.anchor_offset(np.array(th - h)))
        lever = lever / (2 * h)
        np.testing.assert_allclose(lever, best_z - best_zc, atol=2e-6)
    # below th_c it stands on its bottom corner, as on a flat floor; the wedge factor is 1
    # there and grows beyond it (more normal force per unit weight on the walls)
    flat = Geometry(dc.replace(p, trough=False))
    th = np.array([0.1, 0.3, 0.42])
    np.testing.assert_allclose(geo.centre_z(th), flat.centre_z(th), rtol=1e-12)
    np.testing.assert_allclose(geo.wedge(th), 1.0)
    assert np.all(np.diff(geo.wedge(np.array([0.5, 0.7, 0.9]))) > 0)


def test_symmetric_arch_is_the_arc_of_the_one_coordinate_model() -> None:
    """Feet +a and -a: the strip's chord is L_b sin(a)/a and the feet sit the clamps' reach
    further apart, horizontally, as for an arc between the clamp ends."""
    geo = Geometry(DEFAULT)
    a = np.array([0.05, 0.3, 0.6])
    sh = geo.shape(a, -a)
    lb, c = DEFAULT.body.length_m, geo.clamp
    np.testing.assert_allclose(sh.chord, lb * np.sin(a) / a, rtol=1e-9)
    np.testing.assert_allclose(sh.dx, lb * np.sin(a) / a + 2 * c * np.cos(a), rtol=1e-9)
    np.testing.assert_allclose(sh.b1, a, atol=1e-12)
    np.testing.assert_allclose(sh.b2, -a, atol=1e-12)


def test_the_two_feet_pitch_differently_in_the_actuator_field(quiet_params: SimParams) -> None:
    """Unequal torques on the opposite-polarity feet: the pitches are not mirror images."""
    res = run_batch(
        [LawSpec("off")], 2, "ideal", params=quiet_params, duration_s=3.0, stop_x_mm=None
    )
    g = res.gait
    s_mode = 0.5 * (g.pitch_rear_rad + g.pitch_front_rad)  # 0 for a symmetric arch
    assert np.nanmax(np.abs(s_mode)) > 0.05, np.nanmax(np.abs(s_mode))
    assert np.nanmax(np.abs(g.alpha_rad)) > 0.2


def test_component_loads_match_the_vector_magnetics() -> None:
    """The gait's hand-expanded force/torque equal magnetics.py's (itself checked vs magpylib)."""
    from meeso_sim.gait import _mag_loads
    from meeso_sim.magnetics import dipole_force, dipole_torque

    rng = np.random.default_rng(5)
    m_a = rng.normal(0, 30, (6, 3))
    r_a = rng.normal(0, 0.02, (6, 3)) + np.array([0.0, 0.0, 0.2])
    px, pz = rng.normal(0, 0.03, 6), rng.uniform(0.004, 0.008, 6)
    mx, mz = rng.normal(0, 0.3, 6), rng.normal(0, 0.3, 6)
    fx, fz, ty = _mag_loads(px, pz, mx, mz, m_a, r_a)
    m = np.stack([mx, np.zeros(6), mz], axis=1)
    p = np.stack([px, np.zeros(6), pz], axis=1)
    f = dipole_force(m_a, r_a, m, p)
    t = dipole_torque(m_a, r_a, m, p)
    np.testing.assert_allclose(fx, f[:, 0], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(fz, f[:, 2], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(ty, t[:, 1], rtol=1e-9, atol=1e-15)


def test_per_step_jitter_is_drawn_and_still_walks() -> None:
    jittery = dc.replace(DEFAULT, noise=dc.replace(DEFAULT.noise, per_step_jitter=True))
    calm = _travel_mm(DEFAULT, LawSpec("off"))
    shaky = _travel_mm(jittery, LawSpec("off"))
    assert np.all(shaky > 4.0), shaky
    assert not np.allclose(calm, shaky)  # the jitter reached the physics
