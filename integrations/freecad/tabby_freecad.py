"""The logic of the tabby FreeCAD macro, in plain Python (no FreeCAD import here).

build_hints() makes a hints file (version 1, see `tabby schema`) from the points picked on
the selected object; write_atomic() writes a file whole or not at all (temp file in the
same folder, fsync, rename); export() drops NAME.tabby.json and then NAME.stl into a watch
folder, the sidecar first and the model last, so the daemon pairs them at once.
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
