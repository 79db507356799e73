"""Write a scene's object as JSON for the core's Rust examples (``examples/profile_phases.rs``).

    python bench/scene_json.py mug > /tmp/mug.json
    cargo run --release -p primgrasp-core --example profile_phases -- /tmp/mug.json

The argument is a built-in example's name or a scene file. The JSON holds what the core's
``GraspObject`` takes: ``vertices`` (n, 3) and ``triangles`` (m, 3) of the mesh (m), the
``primitives`` (each ``type``, ``dims`` in m, ``position`` in m, ``wxyz``), ``material``,
``mass`` (kg) and ``cog`` (m). The hand, obstacles and arm are not written: the examples plan
with the Barrett on the isolated object, as ``pg.plan`` does for the built-in examples.
"""

from __future__ import annotations

import json
import sys

import primgrasp as pg
from primgrasp.compiled import primitive_arg
from primgrasp.scene.types import object_arrays


def main() -> None:
    name = sys.argv[1] if len(sys.argv) > 1 else "mug"
    is_file = name.endswith((".yaml", ".yml", ".json"))
    scene = pg.load_scene(name) if is_file else pg.example_scene(name)
    w = scene.workcell
    if w.obstacles or w.arm is not None or scene.hand_model.name != "barrett_bh8":
        sys.exit(f"{name}: the examples plan the Barrett on the object alone; this scene has more")
    if scene.hand_materials or list(scene.friction):
        sys.exit(f"{name}: the examples use the default materials; this scene sets its own")
    o = scene.object
    v, f = object_arrays(o)
    doc = {
        "vertices": v.tolist(),
        "triangles": f.tolist(),
        "primitives": [
            {"type": t, "dims": list(dims), "position": list(pos), "wxyz": list(q)}
            for t, dims, pos, q in (primitive_arg(p) for p in o.primitives)
        ],
        "material": o.material,
        "mass": o.mass,
        "cog": list(o.cog),
    }
    json.dump(doc, sys.stdout)


if __name__ == "__main__":
    main()
