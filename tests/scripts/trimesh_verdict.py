"""Print trimesh's watertight and winding verdict for each model named on the command line.

One JSON object a line: {"path": ..., "watertight": bool, "winding_consistent": bool}.
Texture coordinates and normals are dropped first: an OBJ loader keeps a vertex per distinct
(position, uv) pair, while tabby and every slicer weld by position alone.
"""

import json
import sys

import trimesh

for path in sys.argv[1:]:
    loaded = trimesh.load(path, force="mesh", process=False)
    mesh = trimesh.Trimesh(vertices=loaded.vertices, faces=loaded.faces, process=True)
    print(
        json.dumps(
            {
                "path": path,
                "watertight": bool(mesh.is_watertight),
                "winding_consistent": bool(mesh.is_winding_consistent),
            }
        )
    )
