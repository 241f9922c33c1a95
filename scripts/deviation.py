#!/usr/bin/env python3
"""How far a textured cylinder lies from the surface its tool meant to make.

Each tool is measured against its own ideal: the base surface (the side of the prism of
`slices` facets that the benchmark's cylinder is) displaced along the tool's normal by the
height its own mapping gives, the image sampled as that tool samples it:

  S*(s, z) = P(s) + z·ez + h(s, z)·N(s)

with `s` the arc length round the prism from the vertex at angle 0 (counter-clockwise seen
from +z), `P(s)` the point of the facet polygon there and `N(s)` the normalised linear blend
of the facet's two corner normals (radial at the corners). Both tools displace along that
field: tabby along its blended vertex normal, BumpMesh along the normal its subdivision
interpolates between the corners (the facets meet at 7.5°, under its 30° sharp angle).

- `tabby` (its `fill` pattern): `h = depth · f(d/w) · I(x, y)`, `I` the image repeated edge
  to edge with a wrapping bilinear interpolation between pixel centres, pixel (i, j) centred
  at ((i + 1/2)·W/columns − W/2, H/2 − (j + 1/2)·H/rows) of a tile W × H; the tile lattice's
  origin at the demonstrated point (s = s0, z = z0), the image's +X along +s with the tile
  `a` long, its +Y along +z with the tile `b` tall (both from tabby's report, after the
  snap); `f(t) = 3t² − 2t³` of the distance `d` to the nearer rim over the fade width `w`.
- `bumpmesh` (its cylindrical mapping, `js/mapping.js` and `js/displacement.js`): the base
  point's angle θ = atan2(y − cy, x − cx) gives u = (θ/2π + 1/2)·C/scale, the height
  v = (z − min z)/scale; its sampler reads the image at (fract(u)·columns − 1/2,
  (1 − fract(v))·rows − 1/2) in pixels, bilinear and wrapping; `h = amplitude · gray`
  (its symmetric displacement off: 0 to +amplitude).

Points are sampled uniformly by area on the output's faces whose sample lies in the band of
heights given (the rims, where the two tools fade differently, left out) and off the caps.
For each, the foot (s, z) on the base where the point lies along N is found, and the point's
gap along N from the ideal surface there is its height error; from that foot a damped
Gauss-Newton descent finds a nearer point of S*, and the distance to it (never more than
the height error, and the point-to-surface distance where the descent reaches the nearest
point) is the deviation. The output's own vertices are measured the same way: a tool places
its vertices on its surface, so their median deviation (about the 3MF's or STL's rounding)
checks that the mapping read here is the tool's.

Prints one JSON object: triangles, samples, the deviation's mean, p95 and max, the height
error's, and the vertices' median and p95.

    deviation.py MESH SPEC.json

SPEC: {"tool": "tabby" | "bumpmesh", "image": "tile.gray", "radius": 15, "height": 40,
"slices": 48, "band": [1, 39], "samples": 200000, "seed": 1, and for tabby "depth", "fade",
"tile": [a, b], "origin": [s0, z0]; for bumpmesh the `MAPPING` line of
scripts/bumpmesh-cylinder.mjs ("center", "min_z", "circumference", "tile", "amplitude")}.
`image.gray` is "columns rows\\n" then one byte a pixel, rows from the top.
"""

import json
import sys

import numpy as np
import trimesh


def read_gray(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"\n")
    columns, rows = (int(x) for x in data[:end].split())
    pixels = np.frombuffer(data[end + 1:end + 1 + columns * rows], dtype=np.uint8)
    if pixels.size != columns * rows:
        raise SystemExit(f"{path}: {pixels.size} pixels, not {columns} x {rows}")
    return pixels.reshape(rows, columns).astype(np.float64) / 255.0


def bilinear_wrapped(image, fx, fy):
    """The image at pixel coordinates (fx, fy) (pixel centres at integers), wrapping."""
    rows, columns = image.shape
    x0, y0 = np.floor(fx), np.floor(fy)
    tx, ty = fx - x0, fy - y0
    x0 = x0.astype(np.int64) % columns
    y0 = y0.astype(np.int64) % rows
    x1, y1 = (x0 + 1) % columns, (y0 + 1) % rows
    return (image[y0, x0] * (1 - tx) * (1 - ty) + image[y0, x1] * tx * (1 - ty)
            + image[y1, x0] * (1 - tx) * ty + image[y1, x1] * tx * ty)


class Prism:
    """The side of a regular prism: arc length s round it, z along it."""

    def __init__(self, radius, slices):
        self.n = slices
        angles = 2 * np.pi * np.arange(slices + 1) / slices
        self.corners = radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
        self.normals = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        self.edge = 2 * radius * np.sin(np.pi / slices)
        self.perimeter = self.edge * slices

    def at(self, s):
        """P(s) and N(s), both (k, 2)."""
        s = np.mod(s, self.perimeter)
        k = np.minimum((s // self.edge).astype(np.int64), self.n - 1)
        t = (s - k * self.edge) / self.edge
        p = self.corners[k] * (1 - t)[:, None] + self.corners[k + 1] * t[:, None]
        n = self.normals[k] * (1 - t)[:, None] + self.normals[k + 1] * t[:, None]
        return p, n / np.linalg.norm(n, axis=1)[:, None]

    def foot(self, q):
        """The s where the point q (k, 2) lies on the line P(s) + λ·N(s)."""
        s = np.mod(np.arctan2(q[:, 1], q[:, 0]), 2 * np.pi) / (2 * np.pi) * self.perimeter
        for _ in range(6):
            p, n = self.at(s)
            cross = n[:, 0] * (q[:, 1] - p[:, 1]) - n[:, 1] * (q[:, 0] - p[:, 0])
            h = 1e-6
            p2, n2 = self.at(s + h)
            cross2 = n2[:, 0] * (q[:, 1] - p2[:, 1]) - n2[:, 1] * (q[:, 0] - p2[:, 0])
            slope = (cross2 - cross) / h
            s = s - np.where(np.abs(slope) > 1e-12, cross / np.where(slope == 0, 1, slope), 0)
        return s


class TabbyFill:
    def __init__(self, spec, image, prism):
        self.image, self.prism = image, prism
        self.depth, self.fade = spec["depth"], spec["fade"]
        self.a, self.b = spec["tile"]
        self.s0, self.z0 = spec["origin"]
        self.height = spec["height"]

    def h(self, s, z):
        rows, columns = self.image.shape
        # Lattice coordinates, then the image's frame (its centre at the lattice point).
        x = (s - self.s0) / self.a
        y = (z - self.z0) / self.b
        fx = (x + 0.5) * columns - 0.5
        fy = (0.5 - y) * rows - 0.5
        d = np.minimum(z, self.height - z)
        t = np.clip(d / self.fade, 0.0, 1.0)
        return self.depth * t * t * (3 - 2 * t) * bilinear_wrapped(self.image, fx, fy)


class BumpMeshCylindrical:
    def __init__(self, spec, image, prism):
        self.image, self.prism = image, prism
        self.cx, self.cy = spec["center"]
        self.min_z, self.c = spec["min_z"], spec["circumference"]
        self.scale, self.amplitude = spec["tile"], spec["amplitude"]

    def h(self, s, z):
        rows, columns = self.image.shape
        p, _ = self.prism.at(s)
        theta = np.arctan2(p[:, 1] - self.cy, p[:, 0] - self.cx)
        u = (theta / (2 * np.pi) + 0.5) * self.c / self.scale
        v = (z - self.min_z) / self.scale
        u, v = u - np.floor(u), v - np.floor(v)
        fx = u * columns - 0.5
        fy = (1 - v) * rows - 0.5
        return self.amplitude * bilinear_wrapped(self.image, fx, fy)


def ideal(mapping, s, z):
    p, n = mapping.prism.at(s)
    h = mapping.h(s, z)
    xy = p + h[:, None] * n
    return np.column_stack([xy, z])


def measure(mapping, q):
    """Per point of q (k, 3): (deviation, height error)."""
    s = mapping.prism.foot(q[:, :2])
    z = q[:, 2].copy()
    gap = np.linalg.norm(q - ideal(mapping, s, z), axis=1)
    best = gap.copy()
    step = 1e-5
    damping = np.full(len(q), 1e-9)
    for _ in range(12):
        r = q - ideal(mapping, s, z)
        js = (ideal(mapping, s + step, z) - ideal(mapping, s - step, z)) / (2 * step)
        jz = (ideal(mapping, s, z + step) - ideal(mapping, s, z - step)) / (2 * step)
        # Solve (JᵀJ + μI) δ = Jᵀr for δ = (δs, δz).
        a11 = (js * js).sum(1) + damping
        a12 = (js * jz).sum(1)
        a22 = (jz * jz).sum(1) + damping
        b1, b2 = (js * r).sum(1), (jz * r).sum(1)
        det = a11 * a22 - a12 * a12
        ds = (a22 * b1 - a12 * b2) / det
        dz = (a11 * b2 - a12 * b1) / det
        s2, z2 = s + ds, z + dz
        d2 = np.linalg.norm(q - ideal(mapping, s2, z2), axis=1)
        better = d2 < np.linalg.norm(r, axis=1)
        s, z = np.where(better, s2, s), np.where(better, z2, z)
        damping = np.where(better, damping * 0.3, damping * 10 + 1e-6)
        best = np.minimum(best, np.where(better, d2, best))
    return best, gap


def sample(mesh, band, count, seed):
    """Points uniformly by area on the side faces, those whose z lies in band."""
    faces = mesh.triangles
    normals = mesh.face_normals
    side = np.abs(normals[:, 2]) < 0.9
    tri = faces[side]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(tri), size=count, p=area / area.sum())
    r1, r2 = rng.random(count), rng.random(count)
    flip = r1 + r2 > 1
    r1, r2 = np.where(flip, 1 - r1, r1), np.where(flip, 1 - r2, r2)
    t = tri[pick]
    points = t[:, 0] + r1[:, None] * (t[:, 1] - t[:, 0]) + r2[:, None] * (t[:, 2] - t[:, 0])
    keep = (points[:, 2] >= band[0]) & (points[:, 2] <= band[1])
    return points[keep]


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    mesh = trimesh.load(sys.argv[1], force="mesh")
    with open(sys.argv[2]) as f:
        spec = json.load(f)
    image = read_gray(spec["image"])
    prism = Prism(spec["radius"], spec["slices"])
    kinds = {"tabby": TabbyFill, "bumpmesh": BumpMeshCylindrical}
    if spec["tool"] not in kinds:
        raise SystemExit(f"unknown tool {spec['tool']!r}; one of {sorted(kinds)}")
    mapping = kinds[spec["tool"]](spec, image, prism)
    band = spec["band"]
    points = sample(mesh, band, spec.get("samples", 200000), spec.get("seed", 1))
    deviation, gap = measure(mapping, points)
    v = mesh.vertices
    r = np.linalg.norm(v[:, :2], axis=1)
    on_side = (v[:, 2] >= band[0]) & (v[:, 2] <= band[1]) & (r > 0.5 * spec["radius"])
    vertex_deviation, _ = measure(mapping, v[on_side])
    result = {
        "tool": spec["tool"],
        "triangles": int(len(mesh.faces)),
        "samples": int(len(points)),
        "mean": float(deviation.mean()),
        "p95": float(np.percentile(deviation, 95)),
        "max": float(deviation.max()),
        "height_error_mean": float(gap.mean()),
        "height_error_p95": float(np.percentile(gap, 95)),
        "height_error_max": float(gap.max()),
        "vertices": int(on_side.sum()),
        "vertex_median": float(np.median(vertex_deviation)),
        "vertex_p95": float(np.percentile(vertex_deviation, 95)),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
