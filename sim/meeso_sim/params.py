"""Every physical value the simulator uses, in SI, each with its provenance.

Provenance tags: [P §n] the paper (docs/reference/paper.md §n), [S] a public source,
[C] computed from cited numbers, [M] recollection not confirmed, [A] assumption,
[CAL] chosen by the calibration in docs/simulation.md (constant-voltage results and the
experimental step sizes only; never the sine/square outcomes). "gait-numbers §n" is section n
of docs/reference/gait-numbers.md, where the magnet, IPMC and friction numbers are sourced.

All values are frozen dataclasses; use dataclasses.replace() for variants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

MU0 = 4e-7 * math.pi  # T·m/A, [P Eq. 1]
G_M_S2 = 9.81


def _ring_moment_am2(br_t: float, od_m: float, id_m: float, thick_m: float) -> float:
    """m = Br·V/μ0 for a uniformly magnetised ring."""
    volume = math.pi / 4.0 * (od_m**2 - id_m**2) * thick_m
    return br_t * volume / MU0


# The paper prints m0 = 0.0193 "nN·m/V". Read literally (1.93e-11 N·m/V) the IPMC would bend
# the body by ~1e-5 rad; the only plausible one-character fix is N·mm/V (1.93e-5 N·m/V).
M0_PAPER_RAW = 0.0193
M0_UNIT_FACTORS = {"N_mm_per_V": 1e-3, "nN_m_per_V": 1e-9}


@dataclass(frozen=True)
class FootParams:
    """One annular N52 foot magnet, R842 (12.7 x 6.35 x 3.175 mm, axial) [P §1][M]."""

    od_m: float = 12.7e-3  # [M] K&J R842 part-number decoding
    id_m: float = 6.35e-3  # [M]
    thickness_m: float = 3.175e-3  # [M]
    # The foot's bottom edge in side view: it rolls on an arc of this radius (t/2 = fully
    # rounded). 0 = a sharp edge, the 3D model's cylinder [C]; the rolling stepper needed
    # 0.4 mm (its feet stuck flat on a sharp edge), the coupled one does not
    # (docs/simulation.md §3).
    base_radius_m: float = 0.0
    br_t: float = 1.45  # [S] N52 remanence tables, 1.42-1.48 T
    density_kg_m3: float = 7500.0  # [S] NdFeB
    silicone_mass_kg: float = 0.0  # [A] the silicone wrap's buoyant weight is neglected
    buoyancy: bool = True  # [P §1] the rig is submerged in water

    # Damping of a foot's pitch (the strip's internal losses), N·m per rad/s [CAL]: chosen
    # with body.strip_s_cubic_share on the DC sweep against the 3D model, whose feet have no
    # damping but their contacts' (docs/simulation.md §3); about a fifth of critical for the
    # pitch mode. The rolling stepper used 1e-5.
    pitch_damping_n_m_s: float = 2e-6

    @property
    def radius_m(self) -> float:
        return self.od_m / 2.0

    @property
    def mass_kg(self) -> float:
        return self.density_kg_m3 * math.pi / 4.0 * (self.od_m**2 - self.id_m**2) * self.thickness_m

    @property
    def pitch_inertia_kg_m2(self) -> float:
        """[C] A ring's inertia about a diameter, m(3(Ro² + Ri²) + t²)/12, plus m·R² to carry
        it about its floor contact (the foot pitches about that point)."""
        ro, ri, t = self.od_m / 2, self.id_m / 2, self.thickness_m
        m = self.mass_kg
        return m * (3 * (ro**2 + ri**2) + t**2) / 12.0 + m * ro**2

    @property
    def pitch_inertia_cm_kg_m2(self) -> float:
        """[C] The ring's inertia about a diameter through its centre."""
        ro, ri, t = self.od_m / 2, self.id_m / 2, self.thickness_m
        return self.mass_kg * (3 * (ro**2 + ri**2) + t**2) / 12.0

    @property
    def moment_am2(self) -> float:  # [C] 0.348 A·m² at 1.45 T
        return _ring_moment_am2(self.br_t, self.od_m, self.id_m, self.thickness_m)

    @property
    def weight_n(self) -> float:
        """Weight in water [C]: 2.26 g of NdFeB, less its displaced water when submerged."""
        volume = math.pi / 4.0 * (self.od_m**2 - self.id_m**2) * self.thickness_m
        rho = self.density_kg_m3 - (1000.0 if self.buoyancy else 0.0)
        return (rho * volume + self.silicone_mass_kg) * G_M_S2


@dataclass(frozen=True)
class BodyParams:
    """The IPMC body between the feet (an inextensible constant-curvature arc)."""

    length_m: float = 25e-3  # [A] gait-numbers §8 default L_b
    ei_n_m2: float = 2.0e-6  # [CAL] bending stiffness; must exceed the gravity fold limit (§sim)
    # Side-view shape of the strip between the clamps for given end slopes: "arc_sine" (the
    # arc for the arch part, the full sine for the S part), "cubic" (the exact small-deflection
    # shape under end moments and end shear with no load along the strip, the arc for the
    # arch part: its S stiffness is 6/pi² = 0.61 of the sine's; the 3D model's pitches before
    # the snap-through match it, docs/simulation.md §9) or "sine" (half- and full-sine) [A]
    strip_shape: str = "arc_blend"
    # arc_blend: the S mode's share of the cubic (1) against the full sine (0) [CAL], chosen
    # with foot.pitch_damping_n_m_s on the DC sweep against the 3D model (docs/simulation.md
    # §3); the pure cubic lets the coupled model fold into an S at +3 V, which the 3D robot
    # does not do at its 15 segments (it does at 20 and more: the share's S stiffness is
    # the 15-segment chain's, docs/simulation.md §8.6, §9)
    strip_s_cubic_share: float = 0.8
    floor_stiffness_n_m_rad: float = 2.0e-3  # [A] the floor resisting a sag beyond contact
    m0_raw: float = M0_PAPER_RAW  # [P Eq. 8] the printed number
    m0_unit: str = "N_mm_per_V"  # [C] the unit reading; "nN_m_per_V" = literal print

    @property
    def m0_n_m_per_v(self) -> float:
        """IPMC moment per volt, tau_V = m0·V [P Eq. 8]."""
        return self.m0_raw * M0_UNIT_FACTORS[self.m0_unit]


@dataclass(frozen=True)
class ActuatorParams:
    """The external rotating actuation magnet (treated as a point dipole) [P §1, §3]."""

    moment_am2: float = 33.0  # [M] K&J DY0X0 read as 1.5" x 1" N52 cylinder (gait-numbers §2); [A]
    height_m: float = 0.220  # [CAL] height of its centre above the robot's foot axes
    x_m: float = 0.0  # [P §3] the robot passes under it at x = 0
    # Sense: + angle (drive sense) turns the dipole clockwise in the side view (x right, z up),
    # the sense that drives the robot to +x [P §3]. dipole = (cos a, 0, -sin a) in (x, y, z).


@dataclass(frozen=True)
class FrictionParams:
    """Magnet-in-silicone feet on the trough [A]; gait-numbers §8 defaults, scatter for foot
    defects."""

    mu_static: float = 0.35  # [A] the 3D model's one coefficient (model3d.mu)
    # [A] = mu_static, as the 3D model's one coefficient; chosen by the DC cross-check
    # (docs/simulation.md §3; 0.3 before: +3 V effect 5 pp further from the 3D's)
    mu_kinetic: float = 0.35
    scatter: float = 0.10  # [A] per-foot, per-trial relative sd (foot defects, gait-numbers §8)
    # Linear drag on a sliding foot in every medium, N per m/s [A]: small (a foot's Stokes
    # drag in water is ~1e-4); it makes the split unique when both feet slide.
    viscous_n_s_m: float = 1e-4
    # Water's drag on a sliding foot in the rig medium [C]: Stokes 6·pi·mu·R for a sphere of
    # the foot's radius (water, 0.9 mPa·s).
    water_drag_n_s_m: float = 6 * math.pi * 0.0009 * 6.35e-3
    # The reduced model's lumped drag of the tether on the rear foot in the rig medium,
    # N per m/s [CAL]: chosen for the experiment's ~2 mm step per turn with the IPMC off
    # (docs/simulation.md §3); the 3D model has its own (model3d.tether_drag_n_s_m).
    tether_drag_n_s_m: float = 0.25


@dataclass(frozen=True)
class NoiseParams:
    """Trial-to-trial variability [P §3]: sd 2 mm and 2 deg on the actuator."""

    position_mm: float = 2.0  # [P §3]
    angle_deg: float = 2.0  # [P §3]
    per_step_jitter: bool = False  # [A] the paper's wording is ambiguous; per-trial offsets default
    start_x_mm: tuple[float, float] = (-4.0, -1.0)  # [A] uniform start range, robot behind x = 0


@dataclass(frozen=True)
class IpmcParams:
    """IPMC electrical and electromechanical response (gait-numbers §4)."""

    r_series_ohm: float = 12.0  # [S] ~12-14 Ω effective, Shahinpoor & Kim fig. 2.2
    c_double_layer_f: float = 0.015  # [A] gives R·C ≈ 0.18 s, inside the 0.05-1 s range [M]
    r_leak_ohm: float = 200.0  # [A] leakage across the double layer
    # moment model: "linear" (M = m0·V, the paper's WEBOTS model), "lag" (M = m0·V/(1+sτ1)),
    # "relax" (lag times the back-relaxation factor 1 - r·τ2 s/(1 + τ2 s)).
    moment_model: str = "linear"
    tau1_s: float = 0.2  # [A] gait-numbers §4, 0.1-0.5 s
    tau2_s: float = 30.0  # [A] gait-numbers §4, 10-60 s
    relax_fraction: float = 0.3  # [A] gait-numbers §4, r in [0, 0.5]: the share lost under DC


@dataclass(frozen=True)
class StageParams:
    """Due DAC0 -> LM675 stage -> IPMC terminals [P §1][S LM675 datasheet]."""

    dac_bits: int = 12  # [S] SAM3X8E DAC
    dac_v_min: float = 0.55  # [P §1] Due DAC range (1/6 to 5/6 of 3.3 V)
    dac_v_max: float = 2.75  # [P §1]
    # The stage maps the DAC span onto ±3 V (code 0 -> -3 V, 4095 -> +3 V, the firmware's default
    # output calibration): gain 6/2.2 around the 1.65 V midpoint [A].
    gain: float = 6.0 / 2.2
    v_mid: float = 1.65
    bandwidth_hz: float = 70e3  # [S] LM675 power bandwidth; irrelevant at 1 Hz (kept for honesty)
    clamp_v: float = 3.0  # [P §1] the hardware never passes more than ±3 V


@dataclass(frozen=True)
class SensorParams:
    """MLX90393 placement beside the magnet, near its rotation axis [A] (see sensor.py).

    On the rotation axis the field is -k·m_hat, a circle; the x offset makes it an ellipse with
    chip Y still exactly ∝ sin(angle). Chip Y along +z, X along -x, Z along +y.
    """

    distance_m: float = 0.120  # [A] along the rotation axis (y) from the magnet centre
    x_offset_m: float = 0.030  # [A] off the axis along x: an ellipse (X 1.06:1 Y at 30 mm)
    # Background field in the chip frame (Earth + rig steel) [A]; makes the offsets non-zero.
    background_ut: tuple[float, float, float] = (18.0, -32.0, 41.0)
    range_ut: float = 5000.0  # firmware sensor.range_ut default (config.h)


@dataclass(frozen=True)
class Model3dParams:
    """The 3D MuJoCo model's own values (sim/meeso_sim/mujoco_model.py, docs/simulation.md §8).

    Shared values (feet, body length, EI, m0, actuator, noise) come from the other groups.
    """

    n_segments: int = 15  # [P Eq. 9] N rigid elements, N - 1 torsional springs k = nEI/L
    strip_width_m: float = 5e-3  # [A] IPMC strip width (gait-numbers §4: w = 3-5 mm)
    strip_thickness_m: float = 0.2e-3  # [M] hydrated Nafion-117 IPMC, 0.18-0.22 mm
    strip_density_kg_m3: float = 2000.0  # [A] Nafion (~2.0 g/cm³) with thin Pt electrodes
    joint_damping_n_m_s: float = 1e-7  # [A] light, numerical; the strip's own losses are unknown
    # Height of the strip above the feet's axes. The clamps hold it on the axis [A]: with the
    # feet repelling each other (~0.05 N), a strip held low would be a lever that folds them.
    strip_z_m: float = 0.0
    clamp_length_m: float = 3e-3  # [A] along x, from each foot's inner face to the strip
    clamp_width_m: float = 6e-3  # [A] along y
    clamp_height_m: float = 2e-3  # [A] along z, centred on the strip
    clamp_density_kg_m3: float = 1200.0  # [A] plastic
    trough_diameter_m: float = 14e-3  # [P §1] half-cylindrical trough
    trough_facets: int = 24  # [S] MuJoCo: boxes on the arc (7.5 deg facets, 180 deg)
    trough_x_range_m: tuple[float, float] = (-0.08, 0.14)  # [A] covers the 0-60 mm run
    mu: float = 0.35  # [A] one MuJoCo coefficient between mu_s 0.4 and mu_k 0.3 (gait-numbers §8)
    # contacts: stiff enough for ~5 µm penetration, timeconst >= 2 dt (MuJoCo's refsafe) [S]
    solref_timeconst_s: float = 0.004
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.0001)  # [S] MuJoCo docs, width 0.1 mm
    impratio: float = 10.0  # [S] MuJoCo docs: elliptic cones with a large impratio against creep
    # Which of MuJoCo's convex colliders makes the feet's (cylinder on trough box) contacts:
    # "libccd" or "native" (MuJoCo's default). The native one makes a single contact whose point
    # on a foot's rim jumps from step to step: a step-size-dependent shaking that moved the
    # robot faster the coarser the step (16 % and 43 % at the halvings below 0.5 ms); libccd's
    # contact converges (docs/simulation.md §8.2) [S] MuJoCo issues #13 and #420:
    # cylinder-box contacts are noisy
    convex_collider: str = "libccd"
    # [S] the convergence ladder (docs/simulation.md §8.2): halving 2 ms changes the speed at
    # x = 0 by +1 %, and the two halvings after that by less than 2 % each
    dt_s: float = 0.002
    # medium "paper": the paper's WEBOTS model (buoyancy, no viscous water, no tether) [P §5];
    # "rig": MuJoCo's inertia-box water drag (rho, mu of water [S]) and the tether's drag.
    medium: str = "paper"
    water_density_kg_m3: float = 1000.0  # [S]
    water_viscosity_pa_s: float = 0.0009  # [S] water at 25 C
    # Lumped drag of the tether wire on the rear foot (it passes through that ring) along x,
    # N per m/s [A][CAL]: the only free parameter of the rig medium.
    tether_drag_n_s_m: float = 0.2


@dataclass(frozen=True)
class SimParams:
    foot: FootParams = field(default_factory=FootParams)
    body: BodyParams = field(default_factory=BodyParams)
    actuator: ActuatorParams = field(default_factory=ActuatorParams)
    friction: FrictionParams = field(default_factory=FrictionParams)
    noise: NoiseParams = field(default_factory=NoiseParams)
    ipmc: IpmcParams = field(default_factory=IpmcParams)
    stage: StageParams = field(default_factory=StageParams)
    sensor: SensorParams = field(default_factory=SensorParams)
    # [A] by the convergence check: halving it changes the speed at x = 0 by < 2 %
    # (docs/simulation.md §3); a multiple of the 1 ms control tick
    dt_gait_s: float = 0.003
    # the reduced model's stepper (docs/simulation.md §1): "coupled", the pitches and the
    # position in one implicit step with Coulomb friction at each contact (a sliding foot
    # spins about its centre, as the 3D model's do), or "rolling", the previous revision's
    # (each foot pitches about its contact; the anchors' slides picked from stick/slip
    # candidates afterwards; with shape_friction) [A]
    foot_dynamics: str = "coupled"
    # the coupled stepper's normal forces, and so its friction capacities [C]: "dynamic",
    # the robot's balance under gravity, buoyancy, the magnetic loads and the feet's
    # inertial forces and couples (d'Alembert; in the snap-through they move several mN
    # between the feet, as the 3D model's contact forces do, docs/simulation.md §1, §9);
    # "quasi_static", without the inertial terms (the previous revisions')
    normal_forces: str = "dynamic"
    # projected Gauss-Seidel sweeps of the coupled stepper's friction solve per step,
    # warm-started from the step before [A]: 30 change the speeds by < 0.2 % (§3 step 4)
    friction_sweeps: int = 3
    # damped Newton steps per gait step on the two foot pitches (after a predictor) [A]:
    # checked against 4 steps in docs/simulation.md
    newton_iters: int = 1
    # the reduced model: friction resists the shape change (a shape that needs a foot to
    # slide is held while the weaker anchor's static friction can hold it), as the 3D model
    # shows (docs/simulation.md §9) [A]; False: the shape from the energy alone
    shape_friction: bool = True
    # the reduced model: the feet stand in the half-cylindrical trough (model3d's diameter):
    # beyond ~0.43 rad of pitch a foot bears on its face edge up the trough's sides (a shorter
    # rolling lever, more friction per unit weight), and the clamps and the strip meet the
    # walls above the bottom line [P §1][C]; False: a flat floor
    trough: bool = True
    tick_s: float = 0.001  # [P §1] the 1 kHz control tick
    # Which foot's dipole points along +x at rest (+1 rear, -1 front). Chosen so that the drive
    # sense moves the robot to +x [P §3]; reversing it reverses travel (a test).
    rear_foot_polarity: int = -1
    model3d: Model3dParams = field(default_factory=Model3dParams)


DEFAULT = SimParams()


def rolling_model(p: SimParams = DEFAULT) -> SimParams:
    """The previous revision's reduced model, for comparison (docs/simulation.md §3, §9): the
    rolling stepper with its own calibration (0.4 mm base radius, pitch damping 1e-5, the
    arc + full-sine strip, a 5 ms step, tether drag 0.3 N·s/m)."""
    return replace(
        p,
        foot_dynamics="rolling",
        dt_gait_s=0.005,
        foot=replace(p.foot, base_radius_m=0.4e-3, pitch_damping_n_m_s=1e-5),
        body=replace(p.body, strip_shape="arc_sine"),
        friction=replace(p.friction, tether_drag_n_s_m=0.3),
    )


def dimensionless(p: SimParams = DEFAULT) -> dict[str, float]:
    """The groups of gait-numbers §7 at x = 0: Pi (magnetic torque / bending), Lambda (lift /
    weight), beta (IPMC arch half-angle at 3 V)."""
    h = p.actuator.height_m
    k = MU0 / (4 * math.pi) * p.actuator.moment_am2 / h**3
    m = p.foot.moment_am2
    ei = p.body.ei_n_m2
    lb = p.body.length_m
    return {
        "k_ut": k * 1e6,
        "Pi": m * k * lb / ei,
        "Lambda": 3 * m * k / (h * p.foot.weight_n),
        "beta_3v_rad": p.body.m0_n_m_per_v * 3.0 * lb / (2 * ei),
        # the feet roll outward on their rounded bases: gravity's negative arch stiffness
        "gravity_fold_ratio": 2
        * p.foot.weight_n
        * (p.foot.radius_m - p.foot.base_radius_m)
        / (4 * ei / lb),
    }
