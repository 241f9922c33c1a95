"""Runs the FreeCAD macro in FreeCAD's GUI with its real selection (under a virtual display).

Usage: TABBY_INTEGRATION=DIR TABBY_WATCH=DIR TABBY_RESULT=FILE xvfb-run -a freecad freecad_gui.py

Builds a 40 x 30 x 12 mm box inside a moved and turned App::Part, and clicks three points on
its top face through FreeCADGui.Selection as the 3D view does (a plain click clears the
selection and adds the clicked face with the point under the cursor): the first before the
macro runs, two while it collects. FreeCAD's selection keeps only the last point of that
face; the macro's observer must have all three. The second run of the macro exports them.
Writes "ok" or the traceback to TABBY_RESULT, then quits FreeCAD (exit 0, or 1 on failure).
"""

import json
import os
import runpy
import traceback

import FreeCAD
import FreeCADGui

V = FreeCAD.Vector
MACRO = os.path.join(os.environ["TABBY_INTEGRATION"], "tabby_export.FCMacro")
WATCH = os.environ["TABBY_WATCH"]


def click(doc, top, sub, point):
    """A plain click on `sub` of `top` at the global `point`, as the 3D view makes it."""
    FreeCADGui.Selection.clearSelection()
    FreeCADGui.Selection.addSelection(doc.Name, top.Name, sub, point.x, point.y, point.z)


def main():
    doc = FreeCAD.newDocument("tabby_gui_test")
    holder = doc.addObject("App::Part", "Holder")
    holder.Placement = FreeCAD.Placement(V(100, 50, 5), FreeCAD.Rotation(V(0, 0, 1), 30))
    box = doc.addObject("Part::Box", "Box")
    box.Length, box.Width, box.Height = 40, 30, 12
    box.Label = "Gui box"
    holder.addObject(box)
    doc.recompute()
    top = [i for i, f in enumerate(box.Shape.Faces) if abs(f.CenterOfMass.z - 12) < 1e-9]
    assert len(top) == 1, top
    sub = "Box.Face%d" % (top[0] + 1)
    picked = [holder.Placement.multVec(p) for p in (V(12, 10, 12), V(20, 10, 12), V(12, 18, 12))]

    click(doc, holder, sub, picked[0])
    runpy.run_path(MACRO, run_name="__main__")
    assert os.listdir(WATCH) == [], os.listdir(WATCH)
    for point in picked[1:]:
        click(doc, holder, sub, point)
    kept = FreeCADGui.Selection.getSelectionEx()[0].PickedPoints
    assert len(kept) == 1, "FreeCAD's selection now keeps %d points of one face" % len(kept)
    runpy.run_path(MACRO, run_name="__main__")

    assert sorted(os.listdir(WATCH)) == ["Gui_box.stl", "Gui_box.tabby.json"], os.listdir(WATCH)
    with open(os.path.join(WATCH, "Gui_box.tabby.json")) as f:
        hints = json.load(f)
    at = [d["at"] for d in hints["textures"][0]["demonstration"]]
    assert len(at) == 3, at
    # The view's points are single precision.
    for a, p in zip(at, picked):
        assert max(abs(x - y) for x, y in zip(a, (p.x, p.y, p.z))) < 1e-4, (a, p)


try:
    main()
    result, code = "ok\n", 0
except BaseException:
    result, code = traceback.format_exc(), 1
with open(os.environ["TABBY_RESULT"], "w") as f:
    f.write(result)
# FreeCAD's GUI would stay open: leave at once.
os._exit(code)
