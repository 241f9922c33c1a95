//! Measures of the imprinted units, for the report and for checking fidelity.

use crate::mesh::Vec3;
use crate::mesh::adjacency::{Adjacency, NO_FACE};
use crate::texture::Imprint;
use serde::Serialize;

/// One connected inside patch of an imprint: a unit's footprint on the surface (units that
/// overlap merge into one patch).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Footprint {
    /// The units (placements, from 0 in the pattern's order) it holds; empty when unknown.
    pub units: Vec<usize>,
    /// The area-weighted centroid of the patch (just under a convex surface), where known.
    pub center: Option<[f64; 3]>,
    /// The patch's area on the surface, in the model's unit squared.
    pub area: f64,
}

/// The inside patches of `imprint`, connected across edges whose faces are both inside, in
/// the order of their lowest face.
pub fn footprints(imprint: &Imprint) -> Vec<Footprint> {
    let mesh = &imprint.mesh;
    let adjacency = Adjacency::new(mesh);
    let mut seen = vec![false; mesh.triangles.len()];
    let mut out = Vec::new();
    for start in 0..mesh.triangles.len() {
        if seen[start] || !imprint.inside[start] {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start as u32];
        let (mut area, mut moment) = (0.0, Vec3::ZERO);
        while let Some(f) = stack.pop() {
            let [a, b, c] = mesh.corners(f as usize);
            let da = (b - a).cross(c - a).length() / 2.0;
            area += da;
            moment += (a + b + c) / 3.0 * da;
            for g in adjacency.neighbours(f) {
                if g != NO_FACE && !seen[g as usize] && imprint.inside[g as usize] {
                    seen[g as usize] = true;
                    stack.push(g);
                }
            }
        }
        out.push(Footprint {
            units: Vec::new(),
            center: (area > 0.0).then(|| (moment / area).to_array()),
            area,
        });
    }
    out
}
