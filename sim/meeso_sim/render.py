"""`meeso sim render SCENARIO.json --model 3d --out DIR`: pictures of the 3D model.

Writes DIR/still.png (the robot in the trough, like the paper's Fig. 3a) and DIR/gait.gif
(two magnet turns, with the IPMC voltage and the magnet's angle drawn on every frame), plus
DIR/gait.mp4 when imageio-ffmpeg is installed. MuJoCo's offscreen renderer runs headless
through EGL (Mesa's software rasteriser on a machine without a GPU; `make setup` installs it).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported anywhere in this process

import numpy as np
import numpy.typing as npt

from .params import DEFAULT, SimParams

FPS = 15
STILL_SIZE = (640, 400)  # width, height
FRAME_SIZE = (400, 248)  # multiples of 4 for the MP4 encoder


def _camera(
    mujoco: Any, centre_x_m: float, azimuth_deg: float = -62.0, elevation_deg: float = -24.0
) -> Any:
    """A free camera on the robot's centre; azimuth 90 would look along +y (x to the right)."""
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = (centre_x_m, 0.0, 0.005)
    cam.distance = 0.08
    cam.azimuth = azimuth_deg
    cam.elevation = elevation_deg
    return cam


def _overlay(img: npt.NDArray[np.uint8], t_s: float, volts: float, angle_rad: float) -> Any:
    """The frame with the time, the IPMC voltage (bar) and a dial of the magnet's angle."""
    from PIL import Image, ImageDraw

    im = Image.fromarray(img)
    dr = ImageDraw.Draw(im)
    w, _ = im.size
    dr.rectangle((0, 0, w, 34), fill=(255, 255, 255))
    dr.text((6, 4), f"t = {t_s:5.2f} s", fill=(0, 0, 0))
    dr.text((6, 18), f"IPMC {volts:+.2f} V", fill=(0, 0, 0))
    # voltage bar, -3..+3 V
    x0, x1, y = 96, 196, 24
    dr.rectangle((x0, y - 4, x1, y + 4), outline=(0, 0, 0))
    mid = (x0 + x1) / 2
    xv = mid + (x1 - x0) / 2 * max(min(volts / 3.0, 1.0), -1.0)
    colour = (200, 40, 40) if volts >= 0 else (40, 40, 200)
    dr.rectangle((min(mid, xv), y - 3, max(mid, xv), y + 3), fill=colour)
    # magnet dial: the dipole in the side view (x right, z up), drive sense clockwise
    cx, cy, r = w - 60, 17, 13
    dr.ellipse((cx - r, cy - r, cx + r, cy + r), outline=(0, 0, 0))
    ex, ez = math.cos(angle_rad), -math.sin(angle_rad)
    dr.line((cx - r * ex, cy + r * ez, cx + r * ex, cy - r * ez), fill=(0, 0, 0), width=2)
    dr.ellipse((cx + r * ex - 3, cy - r * ez - 3, cx + r * ex + 3, cy - r * ez + 3), fill=colour)
    dr.text((cx - r - 44, 10), "magnet", fill=(0, 0, 0))
    return im


def render_scenario(
    scenario: dict[str, Any] | Path | str,
    out_dir: Path,
    *,
    medium: str | None = None,
    params: SimParams = DEFAULT,
    cycles: float = 2.0,
) -> dict[str, Path]:
    """Simulate the scenario with the 3D model (at most 1 s of lead-in and `cycles` turns)
    and write the still and the animation of its last `cycles` turns."""
    from .scenario import load, simulate

    sc = load(scenario if not isinstance(scenario, str) else Path(scenario))
    f_hz = abs(float(sc["magnet"]["frequency_hz"][0][1])) or 1.0
    span_s = cycles / f_hz
    sc["duration_s"] = min(float(sc["duration_s"]), 1.0 + span_s)
    sc["model"] = "3d"
    run = simulate(sc, False, params, medium=medium, qpos_every_s=1.0 / FPS)
    import mujoco

    from .mujoco_model import mjcf

    g = run.gait
    assert g.qpos is not None and g.qpos_t_s is not None
    model = mujoco.MjModel.from_xml_string(mjcf(run.params, medium=run.scenario["medium"]))
    data = mujoco.MjData(model)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t_frames = g.qpos_t_s
    t_end = float(t_frames[-1])
    show = np.nonzero(t_frames >= t_end - span_s)[0]

    def pose(i: int) -> float:
        data.qpos[:] = g.qpos[0, i]
        mujoco.mj_forward(model, data)
        return float(np.interp(t_frames[i], g.t_s, g.x_mm[0])) * 1e-3

    def volts(t: float) -> float:
        return float(np.interp(t, run.t_ticks, run.trace.v_act_v[0]))

    def angle(t: float) -> float:
        return float(np.interp(t, run.t_ticks, run.angle_ticks))

    paths: dict[str, Path] = {}
    w, h = STILL_SIZE
    # the still: the most bent pose of the shown turns (the gait's deformation is the point)
    bent = int(show[np.argmax(np.abs(np.interp(t_frames[show], g.t_s, g.alpha_rad[0])))])
    with mujoco.Renderer(model, height=h, width=w) as ren:
        x = pose(bent)
        ren.update_scene(data, camera=_camera(mujoco, x))
        img = ren.render()
    from PIL import Image

    paths["still"] = out_dir / "still.png"
    Image.fromarray(img).quantize(colors=128).save(paths["still"], optimize=True)

    frames = []
    w, h = FRAME_SIZE
    with mujoco.Renderer(model, height=h, width=w) as ren:
        x_cam = pose(int(show[0]))  # a fixed camera: the robot is seen to walk
        for i in show:
            pose(int(i))
            ren.update_scene(data, camera=_camera(mujoco, x_cam + 0.004, 70.0, -12.0))
            t = float(t_frames[i])
            frames.append(_overlay(ren.render(), t, volts(t), angle(t)))
    paths["animation"] = out_dir / "gait.gif"
    pal = [fr.quantize(colors=64) for fr in frames]
    pal[0].save(
        paths["animation"],
        save_all=True,
        append_images=pal[1:],
        duration=round(1000 / FPS),
        loop=0,
        optimize=True,
    )
    try:
        import imageio.v2 as imageio

        mp4 = out_dir / "gait.mp4"
        with imageio.get_writer(mp4, fps=FPS, macro_block_size=4) as wr:
            for fr in frames:
                wr.append_data(np.asarray(fr.convert("RGB")))  # type: ignore[attr-defined]  # v2 writer, untyped
        paths["mp4"] = mp4
    except (ImportError, RuntimeError, OSError):  # no ffmpeg: the GIF is the animation
        pass
    return paths
