"""Runs the FreeCAD macro (integrations/freecad/tabby_export.FCMacro) in real FreeCAD, headless.

Usage: TABBY_INTEGRATION=DIR TABBY_WATCH=DIR freecadcmd freecad_export.py

Builds a new document with two objects: a Part box with filleted vertical edges inside an
App::Part container that is moved and turned, and a Mesh object (a tessellated tube) with a
placement of its own. freecadcmd has no GUI, so FreeCADGui.Selection is a stand-in: it
returns the selection that getSelectionEx() gives after clicks on the surface (the object and
its picked points, global and in millimetres), and keeps the observers the macro installs, to
which clicks are then fed as FreeCAD's selection feeds them (document, object, sub-element,
point). The macro file itself runs, as FreeCAD runs a macro:
- the box: one point selected, so the macro starts collecting; two more clicks on the same
  top face (which FreeCAD's selection cannot hold), one on another object and one whole-object
  pick from the tree (both ignored); the second run exports three points;
- the tube: two points on two facets, exported at once;
- refusals: a run with nothing selected starts collecting, and a second without clicks says
  so and writes nothing.
Each pair is checked from inside FreeCAD: the hints hold the picked points, and the STL, read
back by FreeCAD's Mesh module, is a closed solid in the global frame with the object's
volume. Prints "tabby-freecad: ok" at the end; any failure exits 1 (freecadcmd exits 0 on an
uncaught exception).
"""

import json
import os
import runpy
import sys
import traceback
import types

import FreeCAD
import Mesh
import Part

INTEGRATION = os.environ["TABBY_INTEGRATION"]
WATCH = os.environ["TABBY_WATCH"]
MACRO = os.path.join(INTEGRATION, "tabby_export.FCMacro")
V = FreeCAD.Vector


class Picked:
    """What getSelectionEx() lists for one object: the object and the points clicked on it."""

    def __init__(self, obj, subs, points):
        self.Object = obj
        self.ObjectName = obj.Name
        self.PickedPoints = points
        self.SubElementNames = subs
        self.HasSubObjects = bool(points)


class Selection:
    """The part of FreeCADGui.Selection that the macro uses."""

    def __init__(self, chosen):
        self.chosen = list(chosen)
        self.observers = []

    def getSelectionEx(self, *args):  # noqa: N802 (FreeCAD's names)
        return list(self.chosen)

    def addObserver(self, observer):  # noqa: N802
        self.observers.append(observer)

    def removeObserver(self, observer):  # noqa: N802
        self.observers.remove(observer)

    def click(self, obj, sub, point):
        """A click on obj: FreeCAD clears the selection and adds the clicked element."""
        self.chosen = [Picked(obj, [sub], [point]) if sub else Picked(obj, [], [])]
        for observer in self.observers:
            observer.addSelection(obj.Document.Name, obj.Name, sub, (point.x, point.y, point.z))


def run_macro(selection):
    """Runs the macro file as FreeCAD runs a macro, with the stand-in `selection`."""
    gui = types.ModuleType("FreeCADGui")
    gui.Selection = selection
    saved = sys.modules.get("FreeCADGui")
    sys.modules["FreeCADGui"] = gui
    try:
        runpy.run_path(MACRO, run_name="__main__")
    finally:
        if saved is None:
            del sys.modules["FreeCADGui"]
        else:
            sys.modules["FreeCADGui"] = saved


def nearest_facet(mesh, point):
    """The index of the facet whose centre is nearest `point` (the one a click there hits)."""
    def distance(facet):
        centre = [sum(c) / 3 for c in zip(*facet.Points)]
        return sum((a - b) ** 2 for a, b in zip(centre, point))
    return min(mesh.Facets, key=distance).Index


def listing():
    return sorted(os.listdir(WATCH))


def check_pair(name, picked, volume, bound_box):
    """The pair NAME.tabby.json + NAME.stl in WATCH: picked points in the hints, and a closed
    mesh with the given volume (mm^3) and global bounding box."""
    sidecar = os.path.join(WATCH, name + ".tabby.json")
    model = os.path.join(WATCH, name + ".stl")
    with open(sidecar) as f:
        hints = json.load(f)
    assert hints["version"] == 1 and hints["units"] == "mm", hints
    at = [d["at"] for d in hints["textures"][0]["demonstration"]]
    want = [[p.x, p.y, p.z] for p in picked]
    assert len(at) == len(want), (at, want)
    for a, w in zip(at, want):
        assert max(abs(x - y) for x, y in zip(a, w)) < 1e-9, (a, w)
    mesh = Mesh.Mesh(model)
    assert mesh.CountFacets > 100, mesh.CountFacets
    assert mesh.isSolid(), "%s.stl is not closed" % name
    assert not mesh.hasNonManifolds(), "%s.stl has non-manifold edges" % name
    assert abs(mesh.Volume - volume) < 0.01 * volume, (name, mesh.Volume, volume)
    box = mesh.BoundBox
    got = (box.XMin, box.YMin, box.ZMin, box.XMax, box.YMax, box.ZMax)
    want = (bound_box.XMin, bound_box.YMin, bound_box.ZMin,
            bound_box.XMax, bound_box.YMax, bound_box.ZMax)
    assert max(abs(g - w) for g, w in zip(got, want)) < 0.1, (name, got, want)
    print("tabby-freecad: %s: %d triangles, volume %.1f mm^3, points %s"
          % (name, mesh.CountFacets, mesh.Volume, at))


def main():
    doc = FreeCAD.newDocument("tabby_export_test")

    # A 40 x 30 x 12 mm box, its four vertical edges filleted (r 4), in a container that is
    # moved and turned 30 degrees: the object's Shape is in the container's frame, the picked
    # points are global.
    holder = doc.addObject("App::Part", "Holder")
    holder.Placement = FreeCAD.Placement(V(100, 50, 5), FreeCAD.Rotation(V(0, 0, 1), 30))
    box = doc.addObject("Part::Box", "Box")
    box.Length, box.Width, box.Height = 40, 30, 12
    doc.recompute()
    fillet = doc.addObject("Part::Fillet", "Fillet")
    fillet.Base = box
    fillet.Edges = [(i + 1, 4.0, 4.0) for i, e in enumerate(box.Shape.Edges)
                    if abs(e.Vertexes[0].Point.z - e.Vertexes[1].Point.z) > 1e-6]
    fillet.Label = "Rounded box"
    holder.addObject(box)
    holder.addObject(fillet)
    box.Visibility = False
    doc.recompute()
    assert fillet.Shape.isValid() and len(fillet.Shape.Faces) == 10, fillet.Shape.Faces
    # Three points on the top face, 8 mm apart: a grid.
    local = [V(12, 10, 12), V(20, 10, 12), V(12, 18, 12)]
    faces = fillet.Shape.Faces
    top = [i for i, f in enumerate(faces) if abs(f.CenterOfMass.z - 12) < 1e-9]
    assert len(top) == 1, top
    for p in local:
        assert faces[top[0]].isInside(p, 1e-9, True), p
    picked = [holder.Placement.multVec(p) for p in local]
    face = "Face%d" % (top[0] + 1)
    selection = Selection([Picked(fillet, [face], picked[:1])])
    run_macro(selection)
    assert listing() == [] and len(selection.observers) == 1, (listing(), selection.observers)
    selection.click(fillet, face, picked[1])
    selection.click(box, "Face1", V(0, 0, 0))
    selection.click(fillet, "", V(0, 0, 0))
    selection.click(fillet, face, picked[2])
    run_macro(selection)
    assert selection.observers == [], "the observer stays installed"
    placed = fillet.Shape.copy()
    placed.transformShape(holder.Placement.toMatrix())
    check_pair("Rounded_box", picked, fillet.Shape.Volume, placed.BoundBox)

    # A Mesh object: a tube of radius 10 and length 20 along its own x axis, turned upright
    # by its placement and moved. Two points 30 degrees apart around it: a ring.
    tube = doc.addObject("Mesh::Feature", "Tube")
    tube.Mesh = Mesh.createCylinder(10.0, 20.0, True, 1.0, 64)
    tube.Placement = FreeCAD.Placement(V(-40, -30, 0), FreeCAD.Rotation(V(0, 1, 0), -90))
    doc.recompute()
    # The tube's own frame: x along the axis, the side at radius 10.
    local = [V(10, 10, 0), V(10, 10 * 0.8660254037844387, 5)]
    picked = [tube.Placement.multVec(p) for p in local]
    assert all(abs(p.z - 10) < 1e-9 for p in picked), picked
    facets = ["Facet%d" % (nearest_facet(tube.Mesh, p) + 1) for p in picked]
    run_macro(Selection([Picked(tube, facets, picked)]))
    check_pair("Tube", picked, tube.Mesh.Volume, tube.Mesh.BoundBox)

    # Refusals: nothing selected starts collecting; running again without a click says so.
    # Nothing more is written.
    before = listing()
    selection = Selection([])
    run_macro(selection)
    assert len(selection.observers) == 1, selection.observers
    try:
        run_macro(selection)
    except ValueError as e:
        assert "no points were clicked" in str(e), e
        print("tabby-freecad: refused: %s" % e)
    else:
        raise AssertionError("the macro exported without points")
    assert selection.observers == [], selection.observers
    assert listing() == before, (listing(), before)
    assert before == ["Rounded_box.stl", "Rounded_box.tabby.json", "Tube.stl",
                      "Tube.tabby.json"], before
    FreeCAD.closeDocument(doc.Name)
    print("tabby-freecad: ok")


try:
    main()
except BaseException:
    traceback.print_exc()
    sys.stdout.flush()
    sys.stderr.flush()
    sys.exit(1)
