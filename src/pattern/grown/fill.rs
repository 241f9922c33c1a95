//! Step 4 of the [parent module](super), **Fill**: the holes the fronts leave where they meet
//! filled from the region's vertices and centroids, and the largest hole measured for the
//! report.

use super::{Accepted, Centre, Surface};
use crate::mesh::Vec3;
use crate::pattern::PatternError;

/// [`PatternError::TooManyUnits`] when `n` centres reach `limit`.
pub(super) fn too_many(n: usize, limit: usize) -> Result<(), PatternError> {
    if n >= limit {
        return Err(PatternError::TooManyUnits {
            estimated: n as u64 + 1,
            limit,
        });
    }
    Ok(())
}

/// Step 4, **Fill**: every region vertex and face centroid farther than `near` from every
/// centre becomes one, in the region's order, with its nearest centre's frame laid onto its
/// face.
///
/// # Errors
/// [`PatternError::TooManyUnits`] when the centres reach `limit`.
pub(super) fn fill(
    surface: &Surface,
    accepted: &mut Accepted,
    centres: &mut Vec<Centre>,
    near: f64,
    limit: usize,
) -> Result<(), PatternError> {
    let mesh = surface.mesh;
    for &face in &surface.chart.faces {
        let corners = mesh.corners(face as usize);
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        let normal = surface.normal(face);
        for point in corners.into_iter().chain([centroid]) {
            if accepted.nearest(point, normal, near).is_some() {
                continue;
            }
            // The nearest centre within two cells gives the frame (the first one's if none).
            let from = accepted
                .nearest(point, normal, accepted.cell)
                .map_or(0, |n| n.1);
            let c = centres[from];
            let onto = |v: Vec3| (v - normal * v.dot(normal)).normalize_or_zero() * v.length();
            too_many(centres.len(), limit)?;
            accepted.add(point, normal);
            centres.push(Centre {
                face,
                point,
                a: onto(c.a),
                b: onto(c.b),
                index: c.index,
            });
        }
    }
    Ok(())
}

/// The report's note on the largest hole: the widest empty disc centred on a region vertex,
/// in `spacing`s across.
pub(super) fn gap_note(surface: &Surface, accepted: &Accepted, spacing: f64) -> String {
    let mut widest: f64 = 0.0;
    let mut seen = vec![false; surface.mesh.positions.len()];
    for &f in &surface.chart.faces {
        for v in surface.mesh.triangles[f as usize] {
            if std::mem::replace(&mut seen[v as usize], true) {
                continue;
            }
            let p = surface.mesh.positions[v as usize];
            let r = (accepted.nearest(p, surface.normal(f), spacing)).map_or(spacing, |n| n.0);
            widest = widest.max(r);
        }
    }
    format!(
        "the largest hole (an empty disc centred on the surface) is {:.2} spacings across{}",
        2.0 * widest / spacing,
        if 2.0 * widest >= 1.5 * spacing {
            ", where fronts of the lattice grown round the surface meet (a lattice cannot close \
             seamlessly over a curved closed surface)"
        } else {
            ""
        }
    )
}
