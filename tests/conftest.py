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


# A batch's inputs for tests/test_batch*.py: 20 procedural objects (scene files with their
# primitive models, so that nothing is fitted) and a corrupt mesh, with cheap settings.
BATCH_OBJECTS = 20
BATCH_SETTINGS = {"hand": "parallel_jaw", "density": "coarse"}
CORRUPT_OBJ = "v 0 0 0\nv 0.05 nan 0\nv 0 0.05 0\nf 1 2 3\n"


@pytest.fixture(scope="session")
def batch_inputs(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """The scene files of 20 procedural objects and a corrupt OBJ file, in that order."""
    from primgrasp.examples import random_objects, write_scenes

    folder = tmp_path_factory.mktemp("batch_inputs")
    scenes = write_scenes(random_objects(BATCH_OBJECTS, seed=7), folder)
    corrupt = folder / "corrupt.obj"
    corrupt.write_text(CORRUPT_OBJ)
    return [*map(str, scenes), str(corrupt)]


@pytest.fixture(scope="session")
def local_dataset(tmp_path_factory: pytest.TempPathFactory, batch_inputs: list[str]) -> Path:
    """``batch_inputs`` batched on the local pool with 2 workers, uninterrupted."""
    import primgrasp as pg

    out = tmp_path_factory.mktemp("local") / "dataset"
    pg.batch.run(batch_inputs, out, workers=2, **BATCH_SETTINGS)
    return out


def comparable(table):  # type: ignore[no-untyped-def]
    """A dataset table without the columns that vary from run to run, in a fixed order."""
    from primgrasp.batch import TIMING_COLUMNS

    keep = [c for c in table.column_names if c not in TIMING_COLUMNS]
    return table.select(keep).to_pylist()
