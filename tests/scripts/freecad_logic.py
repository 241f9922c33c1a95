"""Tests the FreeCAD macro's logic (integrations/freecad/tabby_freecad.py) in plain Python.

Usage: freecad_logic.py INTEGRATION_DIR WATCH_DIR. Writes cube.tabby.json and cube.stl into
WATCH_DIR (for the caller to run `tabby apply` on) and checks the module's refusals.
"""

import json
import os
import struct
import sys

sys.path.insert(0, sys.argv[1])
import tabby_freecad  # noqa: E402

watch = sys.argv[2]

# A closed 20 mm cube, outward-wound, as FreeCAD's Mesh.Facets would list it.
s = 20.0
v = [(x, y, z) for x in (0.0, s) for y in (0.0, s) for z in (0.0, s)]
quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
triangles = []
for a, b, c, d in quads:
    triangles.append((v[a], v[b], v[c]))
    triangles.append((v[a], v[c], v[d]))

points = [(6.0, 6.0, 20.0), (14.0, 6.0, 20.0), (6.0, 14.0, 20.0)]
hints = tabby_freecad.build_hints(points, shape={"circle": {"diameter": 3.0}}, kind="bump",
                                  depth=0.6, pattern="single",
                                  region={"smooth": {"max_angle": 30}})
assert hints["textures"][0]["demonstration"][2]["at"] == [6.0, 14.0, 20.0], hints
sidecar, model = tabby_freecad.export(watch, "cube", triangles, hints)

# Exactly the two files, no temp files left behind.
assert sorted(os.listdir(watch)) == ["cube.stl", "cube.tabby.json"], os.listdir(watch)
with open(model, "rb") as f:
    data = f.read()
assert len(data) == 84 + 50 * 12, len(data)
assert struct.unpack("<I", data[80:84])[0] == 12
with open(sidecar) as f:
    assert json.load(f) == hints

# Readable by a daemon running as another user: the mode of a plain open(), not mkstemp's 0600.
umask = os.umask(0o022)
os.umask(umask)
for path in (sidecar, model):
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~umask, oct(os.stat(path).st_mode)

# The sidecar lands before the model: its mtime is not later.
assert os.stat(sidecar).st_mtime_ns <= os.stat(model).st_mtime_ns

# File names from labels: no separators, no hidden files.
assert tabby_freecad.file_name("Rounded box") == "Rounded_box"
assert tabby_freecad.file_name("part/v2.1") == "part_v2_1"
assert tabby_freecad.file_name(".hidden") == "hidden"
assert tabby_freecad.file_name("Würfel") == "Würfel"
try:
    tabby_freecad.file_name("..")
except ValueError as e:
    assert "rename it" in str(e)
else:
    raise AssertionError("accepted the label '..'")

# The click collector: points on the first object clicked, in order; clicks on another object
# and whole objects chosen in the tree (no sub-element, no point) are ignored.
said = []
collector = tabby_freecad.PointCollector(said.append)
collector.addSelection("Doc", "Box", "Face6", (1.0, 2.0, 3.0))
collector.addSelection("Doc", "Box", "", (0.0, 0.0, 0.0))
collector.addSelection("Doc", "Cylinder", "Face1", (9.0, 9.0, 9.0))
collector.addSelection("Doc", "Box", "Face6", (4, 5, 6))
assert (collector.document, collector.object) == ("Doc", "Box")
assert collector.points == [(1.0, 2.0, 3.0), (4.0, 5.0, 6.0)], collector.points
assert len(said) == 3 and "ignored a click on Cylinder" in said[1], said
try:
    tabby_freecad.PointCollector().resolve()
except ValueError as e:
    assert "no points were clicked" in str(e)
else:
    raise AssertionError("resolved a collector without clicks")

# Refusals.
for bad in [dict(points=[]), dict(points=[(1, 2)]), dict(points=points, kind="bumpy"),
            dict(points=points, depth=0), dict(points=points, profile="round")]:
    try:
        tabby_freecad.build_hints(**bad)
    except ValueError as e:
        assert str(e), bad
    else:
        raise AssertionError("accepted %r" % (bad,))
try:
    tabby_freecad.export(os.path.join(watch, "missing"), "x", triangles, hints)
except ValueError as e:
    assert "does not exist" in str(e)
else:
    raise AssertionError("exported into a missing folder")

# A failed write leaves nothing behind: a folder in the model's place makes rename fail.
os.mkdir(os.path.join(watch, "blocked.stl"))
try:
    tabby_freecad.write_atomic(os.path.join(watch, "blocked.stl"), b"x")
except OSError:
    pass
else:
    raise AssertionError("wrote over a folder")
os.rmdir(os.path.join(watch, "blocked.stl"))
assert sorted(os.listdir(watch)) == ["cube.stl", "cube.tabby.json"], os.listdir(watch)
print("ok")
