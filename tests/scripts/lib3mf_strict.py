"""Read each 3MF named on the command line with lib3mf in strict mode.

One JSON object a line: {"path", "error" (null, or lib3mf's message), "warnings": [...],
"meshes": number of mesh objects, "manifold_and_oriented": whether every mesh object is}.
"""

import json
import sys

import lib3mf

wrapper = lib3mf.get_wrapper()
for path in sys.argv[1:]:
    result = {"path": path, "error": None, "warnings": [], "meshes": 0, "manifold_and_oriented": False}
    try:
        model = wrapper.CreateModel()
        reader = model.QueryReader("3mf")
        reader.SetStrictModeActive(True)
        reader.ReadFromFile(path)
        result["warnings"] = [reader.GetWarning(i)[1] for i in range(reader.GetWarningCount())]
        meshes = model.GetMeshObjects()
        verdicts = []
        while meshes.MoveNext():
            verdicts.append(bool(meshes.GetCurrentMeshObject().IsManifoldAndOriented()))
        result["meshes"] = len(verdicts)
        result["manifold_and_oriented"] = bool(verdicts) and all(verdicts)
    except Exception as e:  # lib3mf raises its own exception type with the reader's message
        result["error"] = str(e)
    print(json.dumps(result))
