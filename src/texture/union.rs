//! The 2D union of placed unit polygons, as rings oriented with the inside on their left.
//!
//! Units whose bounding boxes overlap (transitively) are merged with a non-zero-winding union
//! (`i_overlay`); a unit that overlaps no other keeps its coordinates bit for bit, so that a
//! unit alone on a flat face imprints with exactly its own area. Every output ring is oriented
//! so that the filled side is on its left: outer rings counter-clockwise, holes clockwise.
//!
//! # Complexity
//!
//! O(n log n) in the number of units for the clustering (a sweep over sorted boxes), plus the
//! overlay of each cluster, O(m log m) in its vertex count.
//!
//! # Errors
//!
//! [`ImprintError::NonFinitePolygon`] for a NaN or infinite coordinate and
//! [`ImprintError::DegeneratePolygon`] for a ring with fewer than three distinct points or zero
//! area.

use super::imprint::ImprintError;
use crate::shape::Placed;
use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::simplify::SimplifyShape;

/// Twice the signed area of a ring (positive when counter-clockwise).
pub fn ring_area2(ring: &[DVec2]) -> f64 {
    let n = ring.len();
    (0..n).map(|i| ring[i].perp_dot(ring[(i + 1) % n])).sum()
}

/// A ring without repeated consecutive points (and without a closing repeat of the first).
fn clean_ring(unit: usize, ring_index: usize, ring: &[DVec2]) -> Result<Vec<DVec2>, ImprintError> {
    let mut out: Vec<DVec2> = Vec::with_capacity(ring.len());
    for (vertex, &p) in ring.iter().enumerate() {
        if !p.is_finite() {
            return Err(ImprintError::NonFinitePolygon {
                unit,
                ring: ring_index,
                vertex,
            });
        }
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    if out.len() < 3 || ring_area2(&out) == 0.0 {
        return Err(ImprintError::DegeneratePolygon {
            unit,
            ring: ring_index,
        });
    }
    Ok(out)
}

/// Checks a ring given as it is (finite, at least three distinct points, some area), naming it
/// as ring 0 of `unit` in errors.
pub fn check_ring(unit: usize, ring: &[DVec2]) -> Result<(), ImprintError> {
    clean_ring(unit, 0, ring).map(|_| ())
}

/// The unit's rings, cleaned and oriented: outer counter-clockwise, holes clockwise.
fn oriented_rings(unit: usize, placed: &Placed) -> Result<Vec<Vec<DVec2>>, ImprintError> {
    let mut rings = Vec::with_capacity(1 + placed.holes.len());
    for (r, ring) in std::iter::once(&placed.outer)
        .chain(placed.holes.iter())
        .enumerate()
    {
        let mut ring = clean_ring(unit, r, ring)?;
        let ccw = ring_area2(&ring) > 0.0;
        if ccw != (r == 0) {
            ring.reverse();
        }
        rings.push(ring);
    }
    Ok(rings)
}

/// The lowest and highest corner of the box around `ring`.
pub(crate) fn bounds(ring: &[DVec2]) -> (DVec2, DVec2) {
    ring.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// One connected filled area of the union: its outer ring (counter-clockwise) first, then its
/// holes (clockwise), and the units (indices into the input) that make it up.
#[derive(Clone, Debug, PartialEq)]
pub struct UnionShape {
    /// Outer ring first, then holes, each with the filled side on its left.
    pub rings: Vec<Vec<DVec2>>,
    /// The input units whose polygons lie in this shape, ascending.
    pub units: Vec<usize>,
}

/// The union of all units as rings with the filled side on their left.
pub fn union(units: &[Placed]) -> Result<Vec<Vec<DVec2>>, ImprintError> {
    Ok(union_shapes(units)?
        .into_iter()
        .flat_map(|s| s.rings)
        .collect())
}

/// The union of all units as separate shapes, each with the units it came from.
pub fn union_shapes(units: &[Placed]) -> Result<Vec<UnionShape>, ImprintError> {
    let shapes: Vec<Vec<Vec<DVec2>>> = units
        .iter()
        .enumerate()
        .map(|(u, p)| oriented_rings(u, p))
        .collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    for cluster in overlap_clusters(&shapes) {
        if let [only] = cluster[..] {
            out.push(UnionShape {
                rings: shapes[only].clone(),
                units: vec![only],
            });
        } else {
            merge_cluster(&shapes, &cluster, &mut out);
        }
    }
    Ok(out)
}

/// The units (indices into `shapes`) grouped by transitively overlapping boxes of their outer
/// rings: a sweep in x, union-find on overlaps. Each group is ascending; the groups are in
/// order of their first unit.
fn overlap_clusters(shapes: &[Vec<Vec<DVec2>>]) -> Vec<Vec<usize>> {
    let boxes: Vec<(DVec2, DVec2)> = shapes.iter().map(|s| bounds(&s[0])).collect();
    let mut order: Vec<usize> = (0..shapes.len()).collect();
    order.sort_by(|&a, &b| boxes[a].0.x.total_cmp(&boxes[b].0.x));
    let mut parent: Vec<usize> = (0..shapes.len()).collect();
    let mut active: Vec<usize> = Vec::new();
    for &i in &order {
        let (lo, hi) = boxes[i];
        active.retain(|&j| boxes[j].1.x >= lo.x);
        for &j in &active {
            let (lo2, hi2) = boxes[j];
            if lo2.y <= hi.y && lo.y <= hi2.y {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
        active.push(i);
    }
    let mut clusters: Vec<Vec<usize>> = vec![Vec::new(); shapes.len()];
    for i in 0..shapes.len() {
        let r = find(&mut parent, i);
        clusters[r].push(i);
    }
    clusters.retain(|c| !c.is_empty());
    clusters
}

/// Appends to `out` the non-zero-winding union of the `cluster`'s shapes, one [`UnionShape`]
/// per connected filled area, and hands each unit to the shape that holds its outer ring's
/// centre of area (or the cluster's first shape).
fn merge_cluster(shapes: &[Vec<Vec<DVec2>>], cluster: &[usize], out: &mut Vec<UnionShape>) {
    let subject: Vec<Vec<Vec<[f64; 2]>>> = cluster
        .iter()
        .map(|&u| {
            shapes[u]
                .iter()
                .map(|r| r.iter().map(|p| [p.x, p.y]).collect())
                .collect()
        })
        .collect();
    let merged = subject.simplify_shape_as::<i64>(FillRule::NonZero);
    let first = out.len();
    for shape in merged {
        let mut rings = Vec::new();
        for (r, ring) in shape.into_iter().enumerate() {
            let mut ring: Vec<DVec2> = ring.into_iter().map(DVec2::from).collect();
            if ring.len() < 3 {
                continue;
            }
            let area = ring_area2(&ring);
            if area == 0.0 {
                continue;
            }
            if (area > 0.0) != (r == 0) {
                ring.reverse();
            }
            rings.push(ring);
        }
        if !rings.is_empty() {
            out.push(UnionShape {
                rings,
                units: Vec::new(),
            });
        }
    }
    for &u in cluster {
        let c = centroid(&shapes[u][0]);
        let at = (first..out.len())
            .find(|&s| super::imprint::winding(&out[s].rings, c) > 0)
            .unwrap_or(first);
        if at < out.len() {
            out[at].units.push(u);
        }
    }
}

/// The centre of area of a ring (its first point when it has no area).
pub fn centroid(ring: &[DVec2]) -> DVec2 {
    let n = ring.len();
    let (mut a, mut c) = (0.0, DVec2::ZERO);
    for i in 0..n {
        let (p, q) = (ring[i], ring[(i + 1) % n]);
        let w = p.perp_dot(q);
        a += w;
        c += (p + q) * w;
    }
    if a == 0.0 { ring[0] } else { c / (3.0 * a) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, s: f64) -> Vec<DVec2> {
        vec![
            DVec2::new(x, y),
            DVec2::new(x + s, y),
            DVec2::new(x + s, y + s),
            DVec2::new(x, y + s),
        ]
    }

    fn placed(outer: Vec<DVec2>) -> Placed {
        Placed {
            unit: 0,
            outer,
            holes: vec![],
        }
    }

    #[test]
    fn overlapping_squares_merge_into_one_ring() {
        let rings = union(&[placed(square(0.0, 0.0, 2.0)), placed(square(1.0, 1.0, 2.0))]).unwrap();
        assert_eq!(rings.len(), 1);
        assert!((ring_area2(&rings[0]) / 2.0 - 7.0).abs() < 1e-9);
    }

    #[test]
    fn a_lone_unit_keeps_its_points_and_is_turned_counter_clockwise() {
        let mut cw = square(0.1, 0.2, 0.3);
        cw.reverse();
        let rings = union(&[placed(cw.clone())]).unwrap();
        assert_eq!(rings.len(), 1);
        assert!(ring_area2(&rings[0]) > 0.0);
        let mut back = rings[0].clone();
        back.reverse();
        assert_eq!(back, cw);
    }

    #[test]
    fn holes_are_clockwise() {
        let mut hole = square(1.0, 1.0, 1.0);
        hole.reverse();
        hole.reverse();
        let p = Placed {
            unit: 0,
            outer: square(0.0, 0.0, 3.0),
            holes: vec![hole],
        };
        let rings = union(&[p]).unwrap();
        assert!(ring_area2(&rings[0]) > 0.0);
        assert!(ring_area2(&rings[1]) < 0.0);
    }
}
