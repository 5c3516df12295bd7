"""MJCF of the rig, generated from params.py: two ring-magnet feet with clamps, an N-segment
IPMC strip on N - 1 torsional springs (Eq. 9), and the paper's half-cylindrical trough.

Pure text generation (no `import mujoco` here), so the reduced model never pays for it.

Frame as the reduced model: x along the trough (travel to +x), y lateral, z up. The trough is
a half cylinder of diameter 14 mm whose lowest line is z = 0, built from boxes on the arc
(MuJoCo collides a mesh as its convex hull, so a concave half-pipe must be decomposed). A foot
resting on the bottom has its axis at z = R, where the reduced model puts it too, so the
actuator height means the same in both models.

Body tree (one kinematic chain, the rear foot is the root):
  foot_rear (free joint) > clamp_rear > seg1 > seg2 (hinge) > ... > segN (hinge)
  > clamp_front > foot_front
seg1 and segN are rigid with their clamps; the N - 1 hinges about the strip's y axis carry
k = (N - 1) E I / L each. A positive hinge angle bends the strip's far end down: an arch
(∩, concave toward the ground), the shape the paper's positive V makes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .params import DEFAULT, SimParams

ROBOT_CONTYPE = 1  # robot geoms touch the trough (conaffinity 1) but nothing else:
TROUGH_CONAFFINITY = 1  # robots superposed in one world or feet of one robot never collide


@dataclass(frozen=True)
class RingInertia:
    mass_kg: float
    axial_kg_m2: float  # about the ring's axis
    transverse_kg_m2: float  # about a diameter through the centre


def ring_inertia(p: SimParams = DEFAULT) -> RingInertia:
    """A hollow cylinder's mass and inertia [C]: MuJoCo would make a solid disc of the geom."""
    f = p.foot
    ro, ri, t = f.od_m / 2, f.id_m / 2, f.thickness_m
    mass = f.density_kg_m3 * math.pi * (ro**2 - ri**2) * t
    return RingInertia(
        mass_kg=mass,
        axial_kg_m2=0.5 * mass * (ro**2 + ri**2),
        transverse_kg_m2=mass * (3 * (ro**2 + ri**2) + t**2) / 12.0,
    )


def hinge_stiffness_n_m_rad(p: SimParams = DEFAULT) -> float:
    """Eq. 9: k = n E I / L with n = N - 1 springs over the body length L."""
    n = p.model3d.n_segments - 1
    return n * p.body.ei_n_m2 / p.body.length_m


def strip_height_m(p: SimParams = DEFAULT) -> float:
    """Height of the strip's mid-plane relative to the foot axes (negative: below)."""
    return p.model3d.strip_z_m


def foot_spacing_m(p: SimParams = DEFAULT) -> float:
    """Centre-to-centre distance of the feet with a straight strip."""
    m3 = p.model3d
    return p.body.length_m + p.foot.thickness_m + 2 * m3.clamp_length_m


def _gravcomp(density_kg_m3: float, p: SimParams) -> float:
    """Buoyancy as MuJoCo's gravity compensation: the share of the weight the water carries."""
    return min(p.model3d.water_density_kg_m3 / density_kg_m3, 1.0) if p.foot.buoyancy else 0.0


def _v(*xs: float) -> str:
    return " ".join(f"{x:.9g}" for x in xs)


def _foot(name: str, p: SimParams, rgba: str) -> list[str]:
    ri = ring_inertia(p)
    f = p.foot
    return [
        f'<inertial pos="0 0 0" mass="{ri.mass_kg:.9g}" '
        f'diaginertia="{_v(ri.axial_kg_m2, ri.transverse_kg_m2, ri.transverse_kg_m2)}"/>',
        f'<geom name="{name}" class="robot" type="cylinder" zaxis="1 0 0" '
        f'size="{_v(f.radius_m, f.thickness_m / 2)}" rgba="{rgba}"/>',
        # the ring's hole, drawn only (it is hulled into a disc for contact anyway)
        f'<geom name="{name}_bore" type="cylinder" zaxis="1 0 0" contype="0" conaffinity="0" '
        f'group="1" mass="0" size="{_v(f.id_m / 2, f.thickness_m / 2 + 1e-5)}" '
        'rgba="0.1 0.1 0.1 1"/>',
    ]


def _clamp_geom(name: str, p: SimParams) -> str:
    m3 = p.model3d
    return (
        f'<geom name="{name}" class="robot" type="box" density="{m3.clamp_density_kg_m3:g}" '
        f'size="{_v(m3.clamp_length_m / 2, m3.clamp_width_m / 2, m3.clamp_height_m / 2)}" '
        f'rgba="0.92 0.92 0.88 1"/>'
    )


def _trough(p: SimParams) -> list[str]:
    m3 = p.model3d
    rt = m3.trough_diameter_m / 2
    n = m3.trough_facets
    half_t = 0.5e-3  # wall half-thickness
    x0, x1 = m3.trough_x_range_m
    dth = math.pi / n
    half_w = rt * math.tan(dth / 2) * 1.02  # facets overlap slightly: no seams to catch on
    out = []
    for i in range(n):
        th = -math.pi / 2 + (i + 0.5) * dth  # 0 = straight down
        r = rt + half_t
        pos = ((x0 + x1) / 2, r * math.sin(th), rt - r * math.cos(th))
        out.append(
            f'<geom name="trough{i}" class="trough" type="box" pos="{_v(*pos)}" '
            f'euler="{th:.9g} 0 0" size="{_v((x1 - x0) / 2, half_w, half_t)}"/>'
        )
    return out


def mjcf(
    p: SimParams = DEFAULT,
    *,
    fixed_root: bool = False,
    front_foot: bool = True,
    trough: bool = True,
    gravity: bool = True,
    start_x_m: float = 0.0,
    medium: str | None = None,
    dt_s: float | None = None,
) -> str:
    """The model as MJCF text. start_x_m is where the robot's centre (mid-feet) starts.

    fixed_root welds the rear foot to the world (the cantilever test), front_foot=False ends
    the body at the front clamp's strip end, medium overrides p.model3d.medium.
    """
    m3 = p.model3d
    medium = medium or m3.medium
    if medium not in ("paper", "rig"):
        raise ValueError(f"medium {medium!r}: use 'paper' or 'rig'")
    dt = dt_s or m3.dt_s
    nseg = m3.n_segments
    if nseg < 2:
        raise ValueError("the body needs at least 2 segments (1 spring)")
    ls = p.body.length_m / nseg
    zs = strip_height_m(p)
    t = p.foot.thickness_m
    cl = m3.clamp_length_m
    k = hinge_stiffness_n_m_rad(p)
    fluid = (
        f'density="{m3.water_density_kg_m3:g}" viscosity="{m3.water_viscosity_pa_s:g}"'
        if medium == "rig"
        else 'density="0" viscosity="0"'
    )
    g = "0 0 -9.81" if gravity else "0 0 0"
    rear_x = start_x_m - foot_spacing_m(p) / 2
    mu = m3.mu
    sr = f"{m3.solref_timeconst_s:g} 1"
    si = _v(*m3.solimp)

    gc_foot = _gravcomp(p.foot.density_kg_m3, p)
    gc_clamp = _gravcomp(m3.clamp_density_kg_m3, p)
    gc_strip = _gravcomp(m3.strip_density_kg_m3, p)

    lines: list[str] = []
    lines.append('<mujoco model="meeso_rig">')
    lines.append('  <compiler angle="radian" autolimits="true"/>')
    if m3.convex_collider not in ("libccd", "native"):
        raise ValueError(f"convex_collider {m3.convex_collider!r}: use 'libccd' or 'native'")
    ccd = "disable" if m3.convex_collider == "libccd" else "enable"
    lines.append(
        f'  <option timestep="{dt:g}" integrator="discrete" cone="elliptic" '
        f'impratio="{m3.impratio:g}" solver="Newton" gravity="{g}" {fluid}>'
        f'<flag nativeccd="{ccd}"/></option>'
    )
    lines.append('  <size memory="2M"/>')
    lines.append(
        '  <visual><global offwidth="1280" offheight="960" fovy="30"/>'
        '<quality shadowsize="2048"/><map znear="0.001" zfar="10"/>'
        '<headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/></visual>'
    )
    lines.append(
        '  <asset><texture type="skybox" builtin="gradient" rgb1="1 1 1" rgb2="0.75 0.8 0.88" '
        'width="64" height="64"/></asset>'
    )
    lines.append("  <default>")
    lines.append(
        f'    <default class="robot"><geom contype="{ROBOT_CONTYPE}" conaffinity="0" '
        f'condim="3" friction="{mu:g} 0.005 0.0001" solref="{sr}" solimp="{si}"/></default>'
    )
    lines.append(
        f'    <default class="trough"><geom contype="0" conaffinity="{TROUGH_CONAFFINITY}" '
        f'condim="3" friction="{mu:g} 0.005 0.0001" solref="{sr}" solimp="{si}" '
        f'rgba="0.55 0.75 0.95 0.35"/></default>'
    )
    lines.append("  </default>")
    lines.append("  <worldbody>")
    lines.append('    <light pos="0.02 -0.05 0.08" dir="-0.2 0.6 -0.8" diffuse="0.6 0.6 0.6"/>')
    if trough:
        lines.extend("    " + s for s in _trough(p))
    depth = 2
    ind = "  " * depth

    def open_body(name: str, pos: tuple[float, float, float], extra: str = "") -> None:
        nonlocal depth, ind
        lines.append(f'{ind}<body name="{name}" pos="{_v(*pos)}"{extra}>')
        depth += 1
        ind = "  " * depth

    def close_body() -> None:
        nonlocal depth, ind
        depth -= 1
        ind = "  " * depth
        lines.append(f"{ind}</body>")

    open_body("foot_rear", (rear_x, 0.0, p.foot.radius_m), f' gravcomp="{gc_foot:.6g}"')
    if not fixed_root:
        lines.append(f'{ind}<freejoint name="root"/>')
    lines.extend(ind + s for s in _foot("foot_rear", p, "0.55 0.55 0.6 1"))
    open_body("clamp_rear", (t / 2 + cl / 2, 0.0, zs), f' gravcomp="{gc_clamp:.6g}"')
    lines.append(ind + _clamp_geom("clamp_rear", p))
    strip = (
        f'class="robot" type="box" density="{m3.strip_density_kg_m3:g}" '
        f'size="{_v(ls / 2, m3.strip_width_m / 2, m3.strip_thickness_m / 2)}" '
        f'pos="{_v(ls / 2, 0, 0)}" rgba="0.15 0.15 0.12 1"'
    )
    for i in range(1, nseg + 1):
        pos = (cl / 2, 0.0, 0.0) if i == 1 else (ls, 0.0, 0.0)
        open_body(f"seg{i}", pos, f' gravcomp="{gc_strip:.6g}"')
        if i > 1:
            lines.append(
                f'{ind}<joint name="bend{i - 1}" type="hinge" axis="0 1 0" '
                f'stiffness="{k:.9g}" springref="0" damping="{m3.joint_damping_n_m_s:g}"/>'
            )
        lines.append(f'{ind}<geom name="seg{i}" {strip}/>')
    lines.append(f'{ind}<site name="strip_tip" pos="{_v(ls, 0, 0)}" size="0.0003"/>')
    open_body("clamp_front", (ls + cl / 2, 0.0, 0.0), f' gravcomp="{gc_clamp:.6g}"')
    lines.append(ind + _clamp_geom("clamp_front", p))
    if front_foot:
        open_body("foot_front", (cl / 2 + t / 2, 0.0, -zs), f' gravcomp="{gc_foot:.6g}"')
        lines.extend(ind + s for s in _foot("foot_front", p, "0.6 0.55 0.55 1"))
        close_body()
    close_body()
    for _ in range(nseg):
        close_body()
    close_body()  # clamp_rear
    close_body()  # foot_rear
    lines.append("  </worldbody>")
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"
