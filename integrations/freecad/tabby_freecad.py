"""The logic of the tabby FreeCAD macro.

Plain Python (importable without FreeCAD):
- build_hints() makes a hints file (version 1, see `tabby schema`) from the points picked
  on the selected object;
- write_atomic() writes a file whole or not at all (temp file in the same folder, fsync,
  rename);
- export() drops NAME.tabby.json and then NAME.stl into a watch folder, the sidecar first
  and the model last, so the daemon pairs them at once;
- file_name() turns an object's label into a file name;
- PointCollector records clicks as a selection observer.

Given FreeCAD's objects (FreeCAD's modules are imported only by these):
- object_triangles() meshes a Part object (or takes a Mesh object's facets) in the
  document's global frame, in millimetres;
- export_object() writes an object and points picked on it as a pair in the watch folder;
- run() is one run of the macro: export the selection's picked points, or collect clicks
  until the next run.

FreeCAD's lengths are millimetres internally, whatever unit its preferences display, and
picked points are in the global frame, so the hints say "units": "mm" and the mesh is
moved by the placements of the containers (App::Part) that hold the object.
"""

import json
import os
import tempfile

SHAPES = ("circle", "rect", "polygon", "star")
KINDS = ("bump", "emboss", "hole")
PROFILES = ("flat", "dome", "cone", "chamfer")


def build_hints(points, shape=None, kind="bump", depth=1.0, profile="flat",
                rotation=0.0, pattern="auto", region=None):
    """The hints as a dict. points: [(x, y, z), ...] in the model's (world) millimetres."""
    if not points:
        raise ValueError("pick at least one point on the object (Ctrl+click)")
    if kind not in KINDS:
        raise ValueError("kind must be one of %s, not %r" % (", ".join(KINDS), kind))
    if profile not in PROFILES:
        raise ValueError("profile must be one of %s, not %r" % (", ".join(PROFILES), profile))
    if not depth > 0:
        raise ValueError("depth must be > 0, not %r" % (depth,))
    shape = shape or {"circle": {"diameter": 3.0}}
    demonstration = []
    for i, p in enumerate(points):
        if len(p) != 3:
            raise ValueError("point %d must be (x, y, z), not %r" % (i + 1, p))
        demonstration.append({"at": [float(c) for c in p]})
    texture = {
        "element": {"shape": shape, "kind": kind, "depth": float(depth),
                    "profile": profile, "rotation": float(rotation)},
        "demonstration": demonstration,
        "pattern": pattern,
    }
    if region is not None:
        texture["region"] = region
    return {"version": 1, "units": "mm", "textures": [texture]}


def write_atomic(path, data):
    """Writes bytes to path whole or not at all."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, temp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp",
                                dir=folder)
    try:
        # mkstemp makes the file private (0600); a daemon running as another user must
        # read it, so it gets the mode a plain open() would give.
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temp, path)
    except BaseException:
        try:
            os.unlink(temp)
        except OSError:
            pass
        raise
    try:
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass


def _umask():
    """The process's umask (os.umask can only be read by setting it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def stl_bytes(triangles, name="tabby"):
    """Binary STL of [((x, y, z), (x, y, z), (x, y, z)), ...] (normals left zero)."""
    import struct
    header = ("tabby export " + name).encode("ascii", "replace")[:80].ljust(80, b" ")
    out = [header, struct.pack("<I", len(triangles))]
    for tri in triangles:
        out.append(struct.pack("<3f", 0.0, 0.0, 0.0))
        for v in tri:
            out.append(struct.pack("<3f", *v))
        out.append(b"\0\0")
    return b"".join(out)


def export(folder, name, triangles, hints):
    """Drops NAME.tabby.json, then NAME.stl, into folder. Returns the two paths."""
    if not os.path.isdir(folder):
        raise ValueError("the watch folder %s does not exist" % folder)
    sidecar = os.path.join(folder, name + ".tabby.json")
    model = os.path.join(folder, name + ".stl")
    write_atomic(sidecar, json.dumps(hints, indent=2).encode("utf-8"))
    write_atomic(model, stl_bytes(triangles, name))
    return sidecar, model


def file_name(label):
    """A file name from an object's label: characters other than letters, digits, "-" and
    "_" become "_", and a leading "." goes (the watch folder ignores hidden files)."""
    name = "".join(c if c.isalnum() or c in "-_" else "_" for c in label).lstrip("._")
    if not name:
        raise ValueError("the object's label %r gives no file name; rename it" % (label,))
    return name


# Meshing of Part objects (MeshPart.meshFromShape): the largest distance from the true
# surface (mm) and the largest angle between neighbouring facets (radians).
LINEAR_DEFLECTION = 0.05
ANGULAR_DEFLECTION = 0.1


def object_triangles(obj, linear_deflection=LINEAR_DEFLECTION,
                     angular_deflection=ANGULAR_DEFLECTION):
    """The triangles of a FreeCAD object in the global frame: [((x, y, z), ...x3), ...]."""
    if obj.isDerivedFrom("Mesh::Feature"):
        mesh = obj.Mesh.copy()
    elif hasattr(obj, "Shape"):
        import MeshPart

        shape = obj.Shape
        if shape.isNull() or not shape.Faces:
            raise ValueError("%s has no faces to texture" % obj.Label)
        mesh = MeshPart.meshFromShape(Shape=shape, LinearDeflection=linear_deflection,
                                      AngularDeflection=angular_deflection)
    else:
        raise ValueError("%s is neither a Part nor a Mesh object" % obj.Label)
    # obj.Shape and obj.Mesh include the object's own placement, not that of the App::Part
    # containers above it; picked points are global.
    parents = obj.getGlobalPlacement().multiply(obj.Placement.inverse())
    if not parents.isIdentity():
        mesh.transformGeometry(parents.toMatrix())
    if mesh.CountFacets == 0:
        raise ValueError("%s meshes to no triangles" % obj.Label)
    points, facets = mesh.Topology
    xyz = [(p.x, p.y, p.z) for p in points]
    return [(xyz[a], xyz[b], xyz[c]) for a, b, c in facets]


def export_object(folder, obj, points, element):
    """Exports obj and the points picked on it into folder. element: the keyword arguments
    of build_hints() but the points. Returns the two paths written."""
    hints = build_hints(points, **element)
    triangles = object_triangles(obj)
    return export(folder, file_name(obj.Label), triangles, hints)


class PointCollector:
    """A FreeCAD selection observer that collects the points clicked on one object.

    FreeCAD's selection keeps one picked point per face (a second click on a selected face
    replaces its point, or with Ctrl removes it), so two or three units on one flat face
    cannot be shown by selecting. Installed with FreeCADGui.Selection.addObserver(), this
    records every click on a face, edge or vertex of the first object clicked; clicks on
    other objects, and whole objects chosen in the tree (they carry no point), are ignored.
    """

    def __init__(self, say=print):
        self.document = None
        self.object = None
        self.points = []
        self.say = say

    def add(self, document, name, point):
        """Records a point on object `name` of `document`, if it is the collected object."""
        if self.object is None:
            self.document, self.object = document, name
        elif (document, name) != (self.document, self.object):
            self.say("tabby: ignored a click on %s: the points go on %s" % (name, self.object))
            return
        self.points.append(tuple(float(c) for c in point))
        self.say("tabby: point %d at (%.3f, %.3f, %.3f) on %s"
                 % ((len(self.points),) + self.points[-1] + (name,)))

    def addSelection(self, document, name, sub, point):  # noqa: N802 (FreeCAD's name)
        if sub:
            self.add(document, name, point)

    def resolve(self):
        """The collected object."""
        if self.object is None:
            raise ValueError("no points were clicked: click where the first units go, "
                             "then run the macro again")
        import FreeCAD

        doc = FreeCAD.listDocuments().get(self.document)
        obj = doc.getObject(self.object) if doc is not None else None
        if obj is None:
            raise ValueError("%s is gone from document %s" % (self.object, self.document))
        return obj


# The collector of a macro run that is waiting for clicks (this module stays imported
# between runs of the macro while FreeCAD runs).
_collecting = None


def run(selection, folder, element, say=print):
    """One run of the macro. selection: FreeCADGui.Selection.

    Two or more picked points in the selection (on different faces, or a Mesh object's
    facets) are exported at once. Otherwise the run starts collecting clicks (keeping a point
    already picked), and the next run exports them. Returns the two paths written, or None
    when it started collecting."""
    global _collecting
    if _collecting is not None:
        collector, _collecting = _collecting, None
        selection.removeObserver(collector)
        obj = collector.resolve()
        return export_object(folder, obj, collector.points, element)
    chosen = selection.getSelectionEx()
    points = [(p.x, p.y, p.z) for p in chosen[0].PickedPoints] if chosen else []
    if len(points) >= 2:
        return export_object(folder, chosen[0].Object, points, element)
    if not os.path.isdir(folder):
        raise ValueError("the watch folder %s does not exist" % folder)
    collector = PointCollector(say)
    for point in points:
        collector.add(chosen[0].Object.Document.Name, chosen[0].Object.Name, point)
    selection.addObserver(collector)
    _collecting = collector
    say("tabby: click the object where the first units go (each click adds a point, also on "
        "one face), then run the macro again to export")
    return None
