"""Shared fixtures of the simulator tests."""

from __future__ import annotations

import dataclasses as dc
import os

import pytest
from meeso_sim.params import DEFAULT, SimParams

# the 3D tests import mujoco directly; its OpenGL back end is fixed at that import and the
# render test needs the headless one
os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture
def quiet_params() -> SimParams:
    """Default physics without the actuator pose noise (deterministic geometry)."""
    return dc.replace(DEFAULT, noise=dc.replace(DEFAULT.noise, position_mm=0.0, angle_deg=0.0))


@pytest.fixture(scope="session")
def native_firmware_available() -> bool:
    """The firmware tests need libmeeso_native.so (`make native`): fail loudly, never skip."""
    from meeso.native import library_path

    library_path()  # raises NativeLibraryError with the fix ("build it with `make native`")
    return True
