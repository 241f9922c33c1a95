"""Print trimesh's watertight and winding verdict for each model named on the command line.

One JSON object a line: {"path": ..., "watertight": bool, "winding_consistent": bool}.
trimesh merges vertices by position when it loads, as tabby welds them.
"""

import json
import sys

import trimesh

for path in sys.argv[1:]:
    mesh = trimesh.load(path, force="mesh", process=True)
    print(
        json.dumps(
            {
                "path": path,
                "watertight": bool(mesh.is_watertight),
                "winding_consistent": bool(mesh.is_winding_consistent),
            }
        )
    )
