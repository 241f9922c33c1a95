//! Per-triangle paint kept on the faces of a replaced mesh that are the input's own.
//!
//! Slicers store what the user painted on a face as attributes of its `<triangle>` element:
//! PrusaSlicer's `slic3rpe:mmu_segmentation` (colours), `slic3rpe:custom_supports` and
//! `slic3rpe:custom_seam`; OrcaSlicer's and Bambu Studio's `paint_color`, `paint_supports`,
//! `paint_seam` and `face_property`. Each value describes a subdivision of that triangle
//! relative to its corners in their stored order. A texture leaves most faces of the mesh it
//! replaces as they were (the same corners, in the same order), so their paint can stay.
//!
//! # Method
//!
//! 1. [`Paint::of`]: each painted triangle of the old mesh (a `<triangle>` with attributes
//!    besides `v1`, `v2`, `v3`) is keyed by its three corner positions in order, each
//!    coordinate rounded to a grid of 1e-9 of the mesh's box diagonal (so a part mapped into
//!    its object's frame and back, by a component transform and its inverse, still matches);
//!    its value is those other attributes' text.
//! 2. [`push_triangles`]: each new triangle whose corners, in its order, are a painted old
//!    triangle's gets that triangle's attributes back; every other new triangle (a face the
//!    texture cut, moved or made, or an old one turned or flipped) is written unpainted,
//!    since the old subdivision does not describe it.
//!
//! # Complexity
//!
//! Linear in the old mesh's triangle elements and the new mesh's triangles (one hash each).
//!
//! # Errors
//!
//! None: a triangle element whose text cannot be split into attributes is treated as
//! unpainted.

use super::parts::take_attribute;
use crate::mesh::{Mesh, Vec3};
use std::collections::HashMap;
use std::ops::Range;

/// The grid, relative to the mesh's box diagonal, that corner positions are rounded to.
const GRID: f64 = 1e-9;

/// A triangle's corners, rounded to the grid, in order.
type Corners = [[i64; 3]; 3];

/// The paint of a mesh's triangles, by their corners.
#[derive(Debug, Default)]
pub(crate) struct Paint {
    /// The grid step, in the mesh's unit.
    step: f64,
    /// Each painted triangle's other attributes (` paint_color="4"`, with the leading space).
    by_corners: HashMap<Corners, String>,
}

impl Paint {
    /// The paint of triangles `triangles` of `mesh`, whose elements are at `elements` of
    /// `text` (one per triangle of that range, in order); empty when they do not line up.
    pub(crate) fn of(
        text: &str,
        elements: &[Range<usize>],
        mesh: &Mesh,
        triangles: Range<usize>,
    ) -> Paint {
        let Some(faces) = mesh.triangles.get(triangles) else {
            return Paint::default();
        };
        if faces.len() != elements.len() {
            return Paint::default();
        }
        let step = grid_step(mesh);
        let mut by_corners = HashMap::new();
        for (t, range) in faces.iter().zip(elements) {
            let Some(extra) = extra_attributes(&text[range.clone()]) else {
                continue;
            };
            let corners = t.map(|v| mesh.positions[v as usize]);
            by_corners.insert(key(corners, step), extra);
        }
        Paint { step, by_corners }
    }

    /// Whether no triangle is painted.
    pub(crate) fn is_empty(&self) -> bool {
        self.by_corners.is_empty()
    }

    /// The attributes of the painted triangle with these corners, in this order.
    fn get(&self, corners: [Vec3; 3]) -> Option<&str> {
        self.by_corners
            .get(&key(corners, self.step))
            .map(String::as_str)
    }
}

/// 1e-9 of `mesh`'s box diagonal, or 1e-9 for a mesh of no extent.
fn grid_step(mesh: &Mesh) -> f64 {
    let mut lo = Vec3::splat(f64::INFINITY);
    let mut hi = Vec3::splat(f64::NEG_INFINITY);
    for &p in &mesh.positions {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let diagonal = (hi - lo).length();
    if diagonal.is_finite() && diagonal > 0.0 {
        diagonal * GRID
    } else {
        GRID
    }
}

fn key(corners: [Vec3; 3], step: f64) -> Corners {
    corners.map(|p| [p.x, p.y, p.z].map(|c| (c / step).round() as i64))
}

/// The attributes of a `<triangle …/>` element other than `v1`, `v2` and `v3`, with a leading
/// space; `None` when it has none.
fn extra_attributes(element: &str) -> Option<String> {
    let mut tag = element.to_owned();
    for name in ["v1", "v2", "v3"] {
        tag = take_attribute(&tag, name).0;
    }
    let inner = tag.strip_prefix('<')?;
    let after_name = inner.find(char::is_whitespace)?;
    let rest = inner[after_name..].trim_end();
    let rest = rest
        .strip_suffix("/>")
        .or_else(|| rest.strip_suffix('>'))?
        .trim();
    (!rest.is_empty()).then(|| format!(" {rest}"))
}

/// Appends one `<triangle>` line per triangle of `mesh`, its indices raised by `offset`,
/// indented by `ind` and two spaces, with the paint of the old triangle it is, if any.
pub(crate) fn push_triangles(
    out: &mut Vec<u8>,
    mesh: &Mesh,
    offset: u32,
    ind: &[u8],
    paint: &Paint,
) {
    super::writer::mesh::push_triangles_with(out, &mesh.triangles, offset, ind, |f| {
        let [a, b, c] = mesh.triangles[f];
        paint.get([a, b, c].map(|v| mesh.positions[v as usize]))
    });
}

/// `<mesh>…</mesh>` for `mesh`, indented by `indent`, with the paint of its faces that are
/// `paint`'s (see the module docs).
pub(crate) fn mesh_xml(mesh: &Mesh, indent: &str, paint: &Paint) -> Vec<u8> {
    let ind = indent.as_bytes();
    let mut vertices = Vec::new();
    super::writer::mesh::push_vertices(&mut vertices, &mesh.positions, 1.0, ind);
    let mut triangles = Vec::new();
    push_triangles(&mut triangles, mesh, 0, ind, paint);
    super::writer::mesh::mesh_element(ind, &vertices, &triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Mesh {
        Mesh {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    #[test]
    fn a_kept_face_keeps_its_paint_and_a_new_or_turned_one_does_not() {
        let text = "<triangle v1=\"0\" v2=\"1\" v3=\"2\" paint_color=\"8\"/>\n\
                    <triangle v1=\"0\" v2=\"2\" v3=\"3\"/>";
        let first = text.find('\n').unwrap();
        let elements = vec![0..first, first + 1..text.len()];
        let old = square();
        let paint = Paint::of(text, &elements, &old, 0..2);
        assert!(!paint.is_empty());
        // The new mesh: the painted face renumbered and moved by a transform and back, the
        // other face split, and the painted face's corners turned.
        let t = glam::DAffine3::from_translation(Vec3::new(0.1, -7.3, 2.9));
        let back = t.inverse();
        let moved = |p: Vec3| back.transform_point3(t.transform_point3(p));
        let new = Mesh {
            positions: vec![
                moved(Vec3::new(1.0, 1.0, 0.0)),
                moved(Vec3::new(0.0, 0.0, 0.0)),
                moved(Vec3::new(1.0, 0.0, 0.0)),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.5, 0.5, 0.0),
            ],
            triangles: vec![[1, 2, 0], [1, 0, 4], [2, 0, 1]],
        };
        let mut out = Vec::new();
        push_triangles(&mut out, &new, 0, b"", &paint);
        let lines: Vec<&str> = std::str::from_utf8(&out).unwrap().lines().collect();
        assert_eq!(
            lines,
            [
                "  <triangle v1=\"1\" v2=\"2\" v3=\"0\" paint_color=\"8\"/>",
                "  <triangle v1=\"1\" v2=\"0\" v3=\"4\"/>",
                "  <triangle v1=\"2\" v2=\"0\" v3=\"1\"/>",
            ]
        );
    }

    #[test]
    fn only_attributes_other_than_the_corners_are_paint() {
        assert_eq!(
            extra_attributes("<triangle v1=\"0\" v2=\"1\" v3=\"2\"/>"),
            None
        );
        assert_eq!(
            extra_attributes(
                "<triangle v1=\"0\" slic3rpe:mmu_segmentation=\"1C\" v2=\"1\" v3=\"2\" />"
            )
            .as_deref(),
            Some(" slic3rpe:mmu_segmentation=\"1C\"")
        );
    }
}
