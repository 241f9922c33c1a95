"""Print trimesh's verdict on each mesh object of each 3MF named on the command line.

One JSON object a line: {"path": ..., "parts": [{"name", "watertight", "winding_consistent",
"volume", "bodies"}, ...]}, one entry per geometry of the scene trimesh loads, by name. Each
part is welded by position (process=True) on its own, as a slicer reads it.
"""

import json
import sys

import trimesh

for path in sys.argv[1:]:
    scene = trimesh.load(path, force="scene", process=False)
    parts = []
    for name in sorted(scene.geometry):
        g = scene.geometry[name]
        mesh = trimesh.Trimesh(vertices=g.vertices, faces=g.faces, process=True)
        parts.append(
            {
                "name": name,
                "watertight": bool(mesh.is_watertight),
                "winding_consistent": bool(mesh.is_winding_consistent),
                "volume": float(mesh.volume),
                "bodies": len(mesh.split(only_watertight=False)),
            }
        )
    print(json.dumps({"path": path, "parts": parts}))
