//! [`imprint_rings`], step by step: the region indexed, the rings as segments, each face
//! classified (step 2), the edge crossings created once and checked from both sides of each
//! edge (step 3), the cut faces triangulated (step 4), and the mesh assembled in input face
//! order. The steps are those of the [module documentation](super).

use super::triangulate::{self, FaceOut, LOCAL, SidePoints, TriangulateError};
use super::{
    Grid, Imprint, ImprintError, ImprintOptions, MAX_COORDINATE, SegmentSet, UvRegion,
    VertexOrigin, classify, label,
};
use crate::index::OptIndex;
use crate::mesh::adjacency::Adjacency;
use crate::mesh::weld::WeldOptions;
use crate::mesh::{Mesh, Vec3};
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// The imprint of rings already oriented, each with the level on its left.
pub(crate) fn imprint_rings(
    mesh: &Mesh,
    region: &UvRegion,
    rings: Vec<(Vec<DVec2>, u32)>,
    options: &ImprintOptions,
) -> Result<Imprint, ImprintError> {
    let indexed = Indexed::new(mesh, region)?;
    let set = segment_set(rings);
    let eps = if region.faces.is_empty() {
        0.0
    } else {
        let weld = WeldOptions::DEFAULT.relative_tolerance * mesh.bounds().diagonal();
        (options.epsilon.max(0.0) * (indexed.hi - indexed.lo).length())
            .max(options.weld_margin.max(0.0) * weld * indexed.uv_per_unit)
    };
    let adjacency = Adjacency::new(mesh);
    let cuts = classify_faces(mesh, region, &set, &indexed, eps)?;
    let mut vertices = Vertices {
        positions: mesh.positions.clone(),
        origin: (0..mesh.positions.len() as u32)
            .map(VertexOrigin::Vertex)
            .collect(),
    };
    let crossings = edge_crossings(mesh, region, &adjacency, &cuts, &mut vertices);
    let split_outside = check_seams(&adjacency, &crossings, &cuts, &indexed.index, eps)?;
    let faces = Faces {
        mesh,
        region,
        adjacency: &adjacency,
        crossings: &crossings,
    };
    let outs = faces.triangulate(&cuts, &split_outside)?;
    Ok(assemble(
        mesh,
        region,
        &indexed.index,
        outs,
        vertices,
        &set.rings,
    ))
}

/// Step 1: per mesh face, its index in the region (none outside it), the region's UV
/// box, and its mean scale: UV length per model unit (the root of the ratio of its UV area to
/// its 3D area; 1 for a region without area).
struct Indexed {
    index: Vec<OptIndex>,
    lo: DVec2,
    hi: DVec2,
    uv_per_unit: f64,
}

impl Indexed {
    /// Indexes `region`, checking that its faces exist, appear once and have finite UVs in
    /// range.
    fn new(mesh: &Mesh, region: &UvRegion) -> Result<Indexed, ImprintError> {
        let nf = mesh.triangles.len();
        if region.faces.len() != region.corner_uv.len() {
            return Err(ImprintError::RegionLength {
                faces: region.faces.len(),
                uvs: region.corner_uv.len(),
            });
        }
        let mut index = vec![OptIndex::NONE; nf];
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        let (mut uv_area, mut area) = (0.0, 0.0);
        for (i, (&f, uv)) in region.faces.iter().zip(region.corner_uv).enumerate() {
            let slot = index
                .get_mut(f as usize)
                .ok_or(ImprintError::FaceOutOfRange {
                    index: i,
                    face: f,
                    count: nf,
                })?;
            if let Some(first) = slot.index() {
                return Err(ImprintError::DuplicateFace {
                    face: f,
                    first,
                    second: i,
                });
            }
            *slot = OptIndex::some(i as u32);
            if !uv.iter().all(|p| p.is_finite()) {
                return Err(ImprintError::NonFiniteUv { face: f });
            }
            if !uv.iter().all(|p| p.abs().max_element() <= MAX_COORDINATE) {
                return Err(ImprintError::UvOutOfRange { face: f });
            }
            for &p in uv {
                lo = lo.min(p);
                hi = hi.max(p);
            }
            uv_area += 0.5 * uv_area2(uv).abs();
            area += 0.5 * mesh.face_cross(f as usize).length();
        }
        let ratio = (uv_area / area).sqrt();
        let uv_per_unit = if ratio.is_finite() && ratio > 0.0 {
            ratio
        } else {
            1.0
        };
        Ok(Indexed {
            index,
            lo,
            hi,
            uv_per_unit,
        })
    }
}

/// The rings as closed chains of directed segments, each with its level (at least 1).
fn segment_set(rings: Vec<(Vec<DVec2>, u32)>) -> SegmentSet {
    let mut set = SegmentSet {
        points: Vec::new(),
        segments: Vec::new(),
        levels: Vec::new(),
        rings: Vec::with_capacity(rings.len()),
    };
    for (ring, level) in rings {
        let base = set.points.len() as u32;
        let n = ring.len() as u32;
        set.points.extend_from_slice(&ring);
        set.segments
            .extend((0..n).map(|i| [base + i, base + (i + 1) % n]));
        set.levels.extend((0..n).map(|_| level.max(1)));
        set.rings.push(ring);
    }
    set
}

/// Step 2, in parallel: what each region face sees (`None` when no segment touches it).
///
/// # Errors
/// [`ImprintError::InvertedUv`] for a cut face whose UV triangle is not counter-clockwise.
fn classify_faces(
    mesh: &Mesh,
    region: &UvRegion,
    set: &SegmentSet,
    indexed: &Indexed,
    eps: f64,
) -> Result<Vec<Option<classify::FaceCut>>, ImprintError> {
    let grid = (!region.faces.is_empty())
        .then(|| Grid::new(set, indexed.lo, indexed.hi, region.faces.len()));
    let cuts: Vec<Option<classify::FaceCut>> = region
        .faces
        .par_iter()
        .zip(region.corner_uv.par_iter())
        .map_init(Vec::new, |cand, (&f, c)| {
            let grid = grid.as_ref()?;
            let (a, b) = (c[0].min(c[1]).min(c[2]), c[0].max(c[1]).max(c[2]));
            grid.query(a - DVec2::splat(eps), b + DVec2::splat(eps), cand);
            if cand.is_empty() {
                return None;
            }
            let cut = classify::classify(c, &mesh.triangles[f as usize], set, cand, eps);
            (!cut.is_empty()).then_some(cut)
        })
        .collect();
    for (i, cut) in cuts.iter().enumerate() {
        if cut.is_some() && uv_area2(&region.corner_uv[i]) <= 0.0 {
            return Err(ImprintError::InvertedUv {
                face: region.faces[i],
            });
        }
    }
    Ok(cuts)
}

/// Twice the signed area of a UV triangle, exactly.
fn uv_area2(c: &[DVec2; 3]) -> f64 {
    robust::orient2d(
        classify::coord(c[0]),
        classify::coord(c[1]),
        classify::coord(c[2]),
    )
}

/// The output vertices and where each comes from.
struct Vertices {
    positions: Vec<Vec3>,
    origin: Vec<VertexOrigin>,
}

/// Per cut edge: the first region face that cut it, its canonical crossing parameters and the
/// id of the first vertex made for them.
type Crossings = FxHashMap<u32, (u32, Vec<f64>, u32)>;

/// Step 3: the crossings of each edge, created once.
fn edge_crossings(
    mesh: &Mesh,
    region: &UvRegion,
    adjacency: &Adjacency,
    cuts: &[Option<classify::FaceCut>],
    vertices: &mut Vertices,
) -> Crossings {
    let mut crossings = Crossings::default();
    for (i, cut) in cuts.iter().enumerate() {
        let Some(cut) = cut else { continue };
        let f = region.faces[i];
        for k in 0..3 {
            let ts = &cut.events[k];
            if ts.is_empty() {
                continue;
            }
            let e = adjacency.face_edges(f)[k];
            if crossings.contains_key(&e) {
                continue;
            }
            let [a, b] = adjacency.edge(e);
            let first = vertices.positions.len() as u32;
            for &t in ts {
                let p = mesh.positions[a as usize].lerp(mesh.positions[b as usize], t);
                vertices.positions.push(p);
                vertices.origin.push(VertexOrigin::Edge { a, b, t });
            }
            crossings.insert(e, (f, ts.clone(), first));
        }
    }
    crossings
}

/// Every region face on a cut edge must agree on its crossings; the faces outside the region on
/// a cut edge, sorted, are split too.
///
/// # Errors
/// [`ImprintError::SeamMismatch`] when two faces of an edge see different crossings.
fn check_seams(
    adjacency: &Adjacency,
    crossings: &Crossings,
    cuts: &[Option<classify::FaceCut>],
    region_index: &[OptIndex],
    snap: f64,
) -> Result<Vec<u32>, ImprintError> {
    let mut split_outside: Vec<u32> = Vec::new();
    let mut edges: Vec<&u32> = crossings.keys().collect();
    edges.sort_unstable();
    for &e in edges {
        let (first_face, ts, _) = &crossings[&e];
        for side in adjacency.edge_sides(e) {
            let g = side.face();
            let Some(r) = region_index[g as usize].index() else {
                split_outside.push(g);
                continue;
            };
            let seen = cuts[r].as_ref().map_or(0, |c| c.events[side.side()].len());
            if seen != ts.len() {
                return Err(ImprintError::SeamMismatch {
                    edge: adjacency.edge(e),
                    first_face: *first_face,
                    first: ts.len(),
                    other_face: g,
                    other: seen,
                    snap,
                    units: Vec::new(),
                });
            }
        }
    }
    split_outside.sort_unstable();
    split_outside.dedup();
    Ok(split_outside)
}

/// What triangulating a face needs.
struct Faces<'a> {
    mesh: &'a Mesh,
    region: &'a UvRegion<'a>,
    adjacency: &'a Adjacency,
    crossings: &'a Crossings,
}

/// Per mesh face, its triangulation and the UV frame it was made in (`None` for a face kept
/// whole).
type FaceOuts = Vec<Option<(FaceOut, [DVec2; 3])>>;

impl Faces<'_> {
    /// The crossings on each side of face `f`.
    fn side_points(&self, f: u32) -> [SidePoints<'_>; 3] {
        let fe = self.adjacency.face_edges(f);
        [0, 1, 2].map(|k| match self.crossings.get(&fe[k]) {
            Some((_, t, first)) => SidePoints { t, first: *first },
            None => SidePoints { t: &[], first: 0 },
        })
    }

    /// Step 4, in parallel: every cut region face in its chart, and every split face outside
    /// the region in a reference frame.
    fn triangulate(
        &self,
        cuts: &[Option<classify::FaceCut>],
        split_outside: &[u32],
    ) -> Result<FaceOuts, ImprintError> {
        let (mesh, region) = (self.mesh, self.region);
        let region_outs: Vec<Option<Result<FaceOut, TriangulateError>>> = cuts
            .par_iter()
            .enumerate()
            .map(|(i, cut)| {
                let cut = cut.as_ref()?;
                let f = region.faces[i];
                let c = &region.corner_uv[i];
                Some(triangulate::triangulate(
                    c,
                    &mesh.triangles[f as usize],
                    self.side_points(f),
                    cut,
                ))
            })
            .collect();
        let empty = classify::FaceCut::default();
        let reference = [DVec2::ZERO, DVec2::X, DVec2::Y];
        let outside_outs: Vec<Result<FaceOut, TriangulateError>> = split_outside
            .par_iter()
            .map(|&f| {
                triangulate::triangulate(
                    &reference,
                    &mesh.triangles[f as usize],
                    self.side_points(f),
                    &empty,
                )
            })
            .collect();
        // In input face order.
        let mut outs: FaceOuts = (0..mesh.triangles.len()).map(|_| None).collect();
        for (i, out) in region_outs.into_iter().enumerate() {
            if let Some(out) = out {
                let f = region.faces[i];
                let out = out.map_err(|e| tri_error(e, f))?;
                outs[f as usize] = Some((out, region.corner_uv[i]));
            }
        }
        for (&f, out) in split_outside.iter().zip(outside_outs) {
            outs[f as usize] = Some((out.map_err(|e| tri_error(e, f))?, reference));
        }
        Ok(outs)
    }
}

/// Assembly, in input face order: faces kept whole, and the triangles of each split face with
/// its new vertices lifted from its frame.
fn assemble(
    mesh: &Mesh,
    region: &UvRegion,
    region_index: &[OptIndex],
    mut outs: FaceOuts,
    vertices: Vertices,
    rings: &[Vec<DVec2>],
) -> Imprint {
    let Vertices {
        mut positions,
        mut origin,
    } = vertices;
    let mut result = label::Assembled::default();
    for f in 0..mesh.triangles.len() {
        let uv = region_index[f].index().map(|r| region.corner_uv[r]);
        let Some((out, frame)) = outs[f].take() else {
            result.push(mesh.triangles[f], f as u32, uv, None);
            continue;
        };
        let base = positions.len() as u32;
        let tri = mesh.triangles[f];
        for &p in &out.local_uv {
            let w = barycentric(&frame, p);
            let [a, b, c] = tri.map(|v| mesh.positions[v as usize]);
            positions.push(a * w.x + b * w.y + c * w.z);
            origin.push(VertexOrigin::Face {
                face: f as u32,
                corners: tri,
                barycentric: w,
            });
        }
        let map = |k: u32| if k >= LOCAL { base + (k - LOCAL) } else { k };
        for ((t, t_uv), label) in out.tris.iter().zip(&out.uvs).zip(&out.labels) {
            let label = if uv.is_some() { *label } else { Some(0) };
            result.push(t.map(map), f as u32, uv.map(|_| *t_uv), label);
        }
        result
            .boundary
            .extend(out.dirs.iter().map(|(d, _)| d.map(map)));
    }
    result.finish(positions, origin, rings)
}

fn tri_error(e: TriangulateError, face: u32) -> ImprintError {
    match e {
        TriangulateError::OutOfRange => ImprintError::UvOutOfRange { face },
        TriangulateError::Coincident => ImprintError::CoincidentPoints { face },
    }
}

/// The barycentric coordinates of `p` in the UV triangle `c`.
fn barycentric(c: &[DVec2; 3], p: DVec2) -> DVec3 {
    let d = (c[1] - c[0]).perp_dot(c[2] - c[0]);
    let w1 = (p - c[0]).perp_dot(c[2] - c[0]) / d;
    let w2 = (c[1] - c[0]).perp_dot(p - c[0]) / d;
    DVec3::new(1.0 - w1 - w2, w1, w2)
}
