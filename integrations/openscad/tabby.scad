// tabby.scad: texture hints for tabby, written while you model.
//
//   include <tabby.scad>
//
//   cylinder(r = 15, h = 40, $fn = 96);
//   tabby_element(tabby_circle(4), kind = "bump", depth = 0.8);
//   tabby_demo([15, 0, 12]);
//   tabby_demo([0, 15, 20]);
//   tabby_demo([-15, 0, 28]);
//   tabby_pattern("single");
//   tabby_region_smooth(30);
//
// then `tabby scad part.scad -o part.3mf` (or `--to-folder DIR` for `tabby watch`).
//
// Every module here draws nothing: it echoes one record, `ECHO: "tabby", KIND, ...`, which
// `tabby scad` reads from OpenSCAD's output and turns into a hints file (version 1). A texture
// starts at `tabby_element`; the records after it (demonstrations, pattern, region, edge,
// stroke, object) belong to that texture until the next `tabby_element`.
//
// WORLD COORDINATES. OpenSCAD 2021.01 cannot tell a module the transform it is called under:
// `translate([0, 0, 10]) tabby_demo([15, 0, 0])` still records [15, 0, 0]. Every point
// (demonstrations, strokes, region centres) is in the coordinates of the exported model, so
// call these modules at the top level, outside translate/rotate/scale, or compute the world
// point yourself (the `tabby_at` helper applies a 4x4 matrix you keep alongside your own
// transforms).
//
// Strings must not contain double quotes: OpenSCAD 2021.01 echoes them unescaped.

// ---- shapes (functions: pass their value to tabby_element) --------------------------------

// A circle of diameter d.
function tabby_circle(diameter) = ["circle", diameter];
// A rectangle, optionally with rounded corners.
function tabby_rect(width, height, corner_radius = 0) = ["rect", width, height, corner_radius];
// A regular polygon with n sides, circumscribed diameter d.
function tabby_polygon(sides, diameter) = ["polygon", sides, diameter];
// A star with n points, outer and inner circumscribed diameters.
function tabby_star(points, outer, inner) = ["star", points, outer, inner];
// A simple polygon: outer ring counter-clockwise, [[x, y], ...], and optional holes.
function tabby_points(outer, holes = []) = ["points", outer, holes];
// An SVG drawing (path relative to the .scad file) scaled to the given width.
function tabby_svg(file, width) = ["svg", file, width];

// ---- records --------------------------------------------------------------------------------

// Units of every length and point in the hints: "mm" (default), "cm", "m", "inch", "micron".
module tabby_units(units) { echo("tabby", "units", units); }

// Starts a texture. kind: "bump", "emboss" or "hole"; profile: "flat", "dome", "cone",
// "chamfer"; rotation in degrees about the surface normal.
module tabby_element(shape, kind = "bump", depth = 1, profile = "flat", rotation = 0) {
    echo("tabby", "element", shape, kind, depth, profile, rotation);
}

// Which object of a multi-object model the texture goes on (name or id).
module tabby_object(name) { echo("tabby", "object", name); }

// A demonstrated unit at a world point, with its own rotation (degrees) and scale.
module tabby_demo(at, rotation = 0, scale = 1) { echo("tabby", "demo", at, rotation, scale); }

// A stroke: a polyline of world points the units repeat along.
module tabby_stroke(points) { echo("tabby", "stroke", points); }

// The pattern: "auto", "single", "line", "grid", "stroke" or "scatter"; count: undef, [n]
// or [n, m].
module tabby_pattern(name, count = undef) { echo("tabby", "pattern", name, count); }

// The region: "auto" or "all".
module tabby_region(name) { echo("tabby", "region", name); }
// The faces within a surface distance `radius` of the surface point nearest `center`.
module tabby_region_within(center, radius) { echo("tabby", "region", "within", center, radius); }
// The faces reached from the first unit across edges whose dihedral angle is under max_angle.
module tabby_region_smooth(max_angle = 30) { echo("tabby", "region", "smooth", max_angle); }
// The faces by index, in the exported model's triangle order.
module tabby_region_faces(faces) { echo("tabby", "region", "faces", faces); }

// "whole" (keep only units wholly inside the region) or "clip".
module tabby_edge(edge) { echo("tabby", "edge", edge); }

// ---- helpers for world coordinates -------------------------------------------------------

// Matrices for keeping track of a transform yourself, to match translate/rotate/scale.
function tabby_translate(v) = [[1, 0, 0, v[0]], [0, 1, 0, v[1]], [0, 0, 1, v[2]], [0, 0, 0, 1]];
function tabby_scale(s) = let(v = is_list(s) ? s : [s, s, s])
    [[v[0], 0, 0, 0], [0, v[1], 0, 0], [0, 0, v[2], 0], [0, 0, 0, 1]];
function tabby_rotate_z(a) = [[cos(a), -sin(a), 0, 0], [sin(a), cos(a), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
function tabby_rotate_y(a) = [[cos(a), 0, sin(a), 0], [0, 1, 0, 0], [-sin(a), 0, cos(a), 0], [0, 0, 0, 1]];
function tabby_rotate_x(a) = [[1, 0, 0, 0], [0, cos(a), -sin(a), 0], [0, sin(a), cos(a), 0], [0, 0, 0, 1]];
// The world point of p under matrix m: use the same m in multmatrix(m) for the geometry.
function tabby_at(m, p) = let(q = m * [p[0], p[1], p[2], 1]) [q[0], q[1], q[2]];
