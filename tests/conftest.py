"""Shared fixtures: analytic objects and the GraspIt data folder (optional)."""

from __future__ import annotations

from pathlib import Path

import pytest
import trimesh

from primgrasp.scene import GraspObject, Primitive, Scene, mass_properties

GRASPIT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "graspit-objects"
# Third-party hand files (never in the repository; tests that use them skip without them) and
# our own grasp profiles for them (bench/profiles, docs/grasp-profile.md).
HANDS_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "hands"
FRANKA = HANDS_DATA / "franka_hand" / "franka_hand.urdf"
ALLEGRO = HANDS_DATA / "allegro" / "right_hand_collision.xml"
PROFILES = Path(__file__).resolve().parents[1] / "bench" / "profiles"
FRANKA_PROFILE = (PROFILES / "franka_hand.yaml").read_text()
ALLEGRO_PROFILE = (PROFILES / "allegro_right.yaml").read_text()


def cylinder_scene(r: float = 0.04, h: float = 0.10, material: str = "glass") -> Scene:
    """A closed cylinder (axis z) modelled by its own primitive."""
    mesh = trimesh.creation.cylinder(radius=r, height=h, sections=64)
    cog, src = mass_properties(mesh, None)
    obj = GraspObject("cylinder", mesh, (Primitive("cylinder", (r, h)),), material, 0.3, cog, src)
    return Scene(obj)


def box_scene(
    size: tuple[float, float, float] = (0.06, 0.05, 0.2), material: str = "plastic"
) -> Scene:
    """A box modelled by its own primitive."""
    mesh = trimesh.creation.box(extents=size)
    cog, src = mass_properties(mesh, None)
    obj = GraspObject("box", mesh, (Primitive("box", size),), material, 0.3, cog, src)
    return Scene(obj)


@pytest.fixture
def graspit_data() -> Path:
    """The GraspIt objects folder; the test is skipped when it is absent."""
    if not (GRASPIT_DATA / "objects.json").is_file():
        pytest.skip(f"GraspIt reference data not present at {GRASPIT_DATA}")
    return GRASPIT_DATA
