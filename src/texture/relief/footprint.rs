//! Footprints triangulated by themselves: each inside patch of an imprint of the units'
//! *outlines* is triangulated again in UV from its boundary and its profile's inset rings, so
//! that the mesh's edges under a unit cut no ring and the input's vertices under it stay only
//! where the surface needs them.
//!
//! Imprinting the inset rings together with the mesh cuts each ring at every mesh edge it
//! crosses: on a fine or sliver-heavy mesh the patch holds the slivers' pieces between every
//! pair of rings, and on a coarse one a few dozen vertices per unit that the profile does not
//! need. Here only the outlines are imprinted (their crossings with the mesh's edges are
//! vertices shared with the outside faces), and each patch of inside faces is replaced:
//!
//! 1. **Patches**: the components of inside faces across edges that are not on a boundary loop;
//!    the corners of a patch must have one UV each (a patch that straddles a chart's seam has
//!    two), and a patch with faces inside an imprinted inset ring (level above 1) keeps its
//!    faces.
//! 2. **Rings**: every inset ring is located, corner by corner, in the inside faces (a grid of
//!    their UV boxes); all its corners must fall in one patch (a ring across a seam, the
//!    region's border or two patches leaves those patches as they are). A corner within ε of a
//!    face's corner is that vertex; any other becomes a new vertex, lifted from the face it
//!    falls in (on the surface: heights then go along the surface normal as for any vertex).
//! 3. **Triangulation** (per patch, in parallel; [`patch`]): a constrained Delaunay
//!    triangulation of the patch's boundary vertices and its rings' corners, constrained by
//!    its boundary edges and its ring edges. Every boundary edge must come out whole (no
//!    vertex on it), so the patch meets the outside faces along exactly the edges it had:
//!    watertight by construction. The input's vertices under the patch are put back only
//!    where the triangulation, lifted to 3D, passes farther than the chordal tolerance from
//!    them (a crease, a rough scan); the others, and the imprint's vertices that no face uses
//!    any more, are left unused.
//! 4. **Selection and levels**: the triangles reached from the left of the boundary edges
//!    without crossing one, each with its level (1 at the boundary, one more across a ring edge
//!    from its right to its left); a level that disagrees or a walk that leaves the
//!    triangulation fails the patch.
//! 5. **Origins**: each new triangle takes the input face under its UV centroid.
//!
//! A patch that fails keeps the imprint's faces, and its rings are returned
//! ([`Retriangulated::left`]): the relief then imprints them with the mesh, as the old path did.
//! A new triangle may span several input faces; its corners lie on the surface and it departs
//! from the surface by no more than the mesh's own faceting across that span (and by the
//! tolerance at the input vertices left out).
//!
//! # Complexity
//!
//! Linear in the inside faces for the patches and the grid, O(k log k) per patch of k points for
//! the triangulation (a few times when input vertices must be put back).
//!
//! # Errors
//!
//! None: a patch that cannot be re-triangulated as above keeps the imprint's faces.
//!
//! # References
//!
//! - L. P. Chew, "Constrained Delaunay triangulations", Algorithmica 4, 1989.

mod patch;

use super::chord::barycentric;
use crate::cells::Grid;
use crate::mesh::{Mesh, Vec3};
use crate::texture::imprint::{Imprint, VertexOrigin};
use glam::DVec2;
use rayon::prelude::*;
use rustc_hash::{FxHashMap, FxHashSet};

/// Keys at or above this are a patch's new vertices (index = key − `NEW`).
const NEW: u32 = 1 << 31;

/// One patch of inside faces and the rings that lie in it.
#[derive(Default)]
struct Patch {
    faces: Vec<u32>,
    rings: Vec<usize>,
    /// Whether it may be re-triangulated.
    usable: bool,
}

/// A patch triangulated: its new vertices (ring corners) and triangles in keys.
struct PatchOut {
    vertices: Vec<(Vec3, VertexOrigin)>,
    tris: Vec<[u32; 3]>,
    uvs: Vec<[DVec2; 3]>,
    levels: Vec<u32>,
    origins: Vec<u32>,
}

/// What [`retriangulate`] made.
pub(super) struct Retriangulated {
    /// The imprint with its patches replaced.
    pub imprint: Imprint,
    /// How many patches were triangulated by themselves.
    pub done: usize,
    /// How many patches kept the imprint's faces.
    pub kept: usize,
    /// The rings (indices into the rings given) that no re-triangulated patch holds, ascending:
    /// those of the patches that kept their faces, and those across seams, borders or two
    /// patches. Rings already imprinted (in a patch with faces above level 1) are not listed.
    pub left: Vec<usize>,
}

/// The patches of `im` (an imprint of the outlines, and possibly of some inset rings) with the
/// inset `rings` (each with its filled side on its left) re-triangulated by themselves; a patch
/// that cannot be (see the [module documentation](self)) keeps the imprint's faces. `eps` is
/// the imprint's snapping distance in UV, `tolerance` how far the surface may depart from an
/// input vertex that is left out.
pub(super) fn retriangulate(
    im: &Imprint,
    input: &Mesh,
    rings: &[&[DVec2]],
    eps: f64,
    tolerance: f64,
) -> Retriangulated {
    let mut patches = patches(im);
    let inside: Vec<u32> = (0..im.mesh.triangles.len() as u32)
        .filter(|&f| im.inside[f as usize])
        .collect();
    if inside.is_empty() {
        return Retriangulated {
            imprint: im.clone(),
            done: 0,
            kept: 0,
            left: (0..rings.len()).collect(),
        };
    }
    let locator = Locator::new(im, &inside);
    let mut left = assign_rings(im, &mut patches, rings, &locator);
    let loop_edges = loop_edges(im);
    let context = patch::Context {
        im,
        input,
        rings,
        locator: &locator,
        loop_edges: &loop_edges,
        eps,
        tolerance,
    };
    let outs: Vec<Option<PatchOut>> = patches
        .par_iter()
        .map(|p| p.usable.then(|| patch::triangulate(&context, p)).flatten())
        .collect();
    for (p, out) in patches.iter().zip(&outs) {
        if out.is_none() {
            left.extend(&p.rings);
        }
    }
    left.sort_unstable();
    left.dedup();
    let done = outs.iter().flatten().count();
    Retriangulated {
        imprint: assemble(im, &patches, outs),
        done,
        kept: patches.len() - done,
        left,
    }
}

/// Gives each ring to the patch that holds all its corners; a patch that shares a ring with
/// another patch, a seam or the border is not usable. Returns the rings that fall in no patch
/// or in several.
fn assign_rings(
    im: &Imprint,
    patches: &mut [Patch],
    rings: &[&[DVec2]],
    locator: &Locator,
) -> Vec<usize> {
    let mut patch_of: Vec<Option<u32>> = vec![None; im.mesh.triangles.len()];
    for (p, patch) in patches.iter().enumerate() {
        for &f in &patch.faces {
            patch_of[f as usize] = Some(p as u32);
        }
    }
    let mut left = Vec::new();
    for (r, ring) in rings.iter().enumerate() {
        let owners: Vec<Option<u32>> = (ring.iter())
            .map(|&q| locator.face_at(im, q).and_then(|f| patch_of[f as usize]))
            .collect();
        match owners.first().copied().flatten() {
            Some(p) if owners.iter().all(|&o| o == Some(p)) => patches[p as usize].rings.push(r),
            _ => {
                // Across a seam, the region's border or two patches: those keep their faces.
                for p in owners.into_iter().flatten() {
                    patches[p as usize].usable = false;
                }
                left.push(r);
            }
        }
    }
    // The rings of a patch whose rings were imprinted are in its faces already.
    let imprinted: Vec<bool> = (patches.iter())
        .map(|p| p.faces.iter().any(|&f| im.level[f as usize] > 1))
        .collect();
    for (patch, &done) in patches.iter_mut().zip(&imprinted) {
        if done {
            patch.usable = false;
            patch.rings.clear();
        }
    }
    left.retain(|&r| {
        let at = rings[r].first().and_then(|&q| locator.face_at(im, q));
        !at.and_then(|f| patch_of[f as usize])
            .is_some_and(|p| imprinted[p as usize])
    });
    left
}

/// The components of inside faces across edges off the boundary loops; a patch that gives a
/// vertex two UVs (a seam) is not usable.
fn patches(im: &Imprint) -> Vec<Patch> {
    let mut by_edge: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    for (f, t) in im.mesh.triangles.iter().enumerate() {
        if im.inside[f] {
            for k in 0..3 {
                by_edge.insert((t[k], t[(k + 1) % 3]), f as u32);
            }
        }
    }
    let boundary = loop_edges(im);
    let mut seen = vec![false; im.mesh.triangles.len()];
    let mut uv_of: FxHashMap<u32, DVec2> = FxHashMap::default();
    let mut patches = Vec::new();
    for start in 0..im.mesh.triangles.len() {
        if !im.inside[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        let mut patch = Patch {
            usable: true,
            ..Patch::default()
        };
        let mut stack = vec![start as u32];
        while let Some(f) = stack.pop() {
            patch.faces.push(f);
            let t = im.mesh.triangles[f as usize];
            let Some(uv) = im.face_uv[f as usize] else {
                patch.usable = false;
                continue;
            };
            for k in 0..3 {
                let known = *uv_of.entry(t[k]).or_insert(uv[k]);
                if known.distance(uv[k]) > 1e-9 * (1.0 + known.length()) {
                    patch.usable = false;
                }
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if boundary.contains(&(a, b)) {
                    continue;
                }
                if let Some(&g) = by_edge.get(&(b, a))
                    && !seen[g as usize]
                {
                    seen[g as usize] = true;
                    stack.push(g);
                }
            }
        }
        patch.faces.sort_unstable();
        patches.push(patch);
    }
    patches
}

/// The directed edges of the boundary loops.
fn loop_edges(im: &Imprint) -> FxHashSet<(u32, u32)> {
    (im.boundary_loops.iter())
        .flat_map(|lp| (0..lp.len()).map(move |i| (lp[i], lp[(i + 1) % lp.len()])))
        .collect()
}

/// Which inside face a UV point falls in: a grid of the inside faces' UV boxes.
struct Locator {
    grid: Grid,
    faces: Vec<u32>,
}

impl Locator {
    fn new(im: &Imprint, inside: &[u32]) -> Locator {
        let boxes: Vec<(DVec2, DVec2)> = (inside.iter())
            .map(|&f| {
                let c = im.face_uv[f as usize].unwrap_or([DVec2::ZERO; 3]);
                (c[0].min(c[1]).min(c[2]), c[0].max(c[1]).max(c[2]))
            })
            .collect();
        let (lo, hi) = boxes.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), &(a, b)| (lo.min(a), hi.max(b)),
        );
        let size = hi - lo;
        let cell = (size.x * size.y / inside.len() as f64).sqrt();
        Locator {
            grid: Grid::new(lo, hi, cell, 4096, boxes),
            faces: inside.to_vec(),
        }
    }

    /// The inside face whose UV triangle holds `q` (its sides included), if any.
    fn face_at(&self, im: &Imprint, q: DVec2) -> Option<u32> {
        let range = self.grid.range(q, q)?;
        let mut best: Option<(f64, u32)> = None;
        for i in self.grid.items_in(range) {
            let f = self.faces[i as usize];
            let Some(c) = im.face_uv[f as usize] else {
                continue;
            };
            // The smallest barycentric weight: ≥ 0 inside; the face with the largest wins.
            let w = uv_barycentric(&c, q);
            let m = w[0].min(w[1]).min(w[2]);
            if best.is_none_or(|(b, _)| m > b) {
                best = Some((m, f));
            }
        }
        best.filter(|&(m, _)| m >= -1e-9).map(|(_, f)| f)
    }
}

/// The barycentric coordinates of `q` in the UV triangle `c`.
fn uv_barycentric(c: &[DVec2; 3], q: DVec2) -> [f64; 3] {
    let d = (c[1] - c[0]).perp_dot(c[2] - c[0]);
    let w1 = (q - c[0]).perp_dot(c[2] - c[0]) / d;
    let w2 = (c[1] - c[0]).perp_dot(q - c[0]) / d;
    [1.0 - w1 - w2, w1, w2]
}

/// The surface point of UV `q` in face `f` of `im` (a piece of one input face), and its origin.
fn lift(im: &Imprint, input: &Mesh, f: u32, q: DVec2) -> (Vec3, VertexOrigin) {
    let t = im.mesh.triangles[f as usize];
    let w = im.face_uv[f as usize].map_or([1.0 / 3.0; 3], |c| uv_barycentric(&c, q));
    let [a, b, c] = t.map(|v| im.mesh.positions[v as usize]);
    let p = a * w[0] + b * w[1] + c * w[2];
    let origin = im.face_origin[f as usize];
    let corners = input.triangles[origin as usize];
    let barycentric = barycentric(p, corners.map(|v| input.positions[v as usize]));
    (
        p,
        VertexOrigin::Face {
            face: origin,
            corners,
            barycentric,
        },
    )
}

/// The imprint with every re-triangulated patch's faces replaced by its new triangles
/// (appended after the faces kept) and its new vertices appended; the imprint's vertices that no
/// face uses any more are dropped (the input's keep their indices).
fn assemble(im: &Imprint, patches: &[Patch], outs: Vec<Option<PatchOut>>) -> Imprint {
    let mut replaced = vec![false; im.mesh.triangles.len()];
    for (p, out) in patches.iter().zip(&outs) {
        if out.is_some() {
            p.faces.iter().for_each(|&f| replaced[f as usize] = true);
        }
    }
    let kept: Vec<usize> = (0..im.mesh.triangles.len())
        .filter(|&f| !replaced[f])
        .collect();
    let mut result = Imprint {
        mesh: Mesh::new(
            im.mesh.positions.clone(),
            kept.iter().map(|&f| im.mesh.triangles[f]).collect(),
        ),
        inside: kept.iter().map(|&f| im.inside[f]).collect(),
        level: kept.iter().map(|&f| im.level[f]).collect(),
        in_region: kept.iter().map(|&f| im.in_region[f]).collect(),
        face_origin: kept.iter().map(|&f| im.face_origin[f]).collect(),
        face_uv: kept.iter().map(|&f| im.face_uv[f]).collect(),
        vertex_origin: im.vertex_origin.clone(),
        boundary_loops: im.boundary_loops.clone(),
    };
    for out in outs.into_iter().flatten() {
        let base = result.mesh.positions.len() as u32;
        for (p, origin) in out.vertices {
            result.mesh.positions.push(p);
            result.vertex_origin.push(origin);
        }
        let map = |k: u32| if k >= NEW { base + (k - NEW) } else { k };
        let faces = out
            .tris
            .iter()
            .zip(out.uvs)
            .zip(out.levels)
            .zip(out.origins);
        for (((t, uv), level), origin) in faces {
            result.mesh.triangles.push(t.map(map));
            result.inside.push(true);
            result.level.push(level);
            result.in_region.push(true);
            result.face_origin.push(origin);
            result.face_uv.push(Some(uv));
        }
    }
    drop_unused(&mut result, input_vertices(im));
    result
}

/// How many of the imprint's first vertices are the input's (their origin is themselves).
fn input_vertices(im: &Imprint) -> usize {
    (im.vertex_origin.iter())
        .take_while(|o| matches!(o, VertexOrigin::Vertex(_)))
        .count()
}

/// Drops the vertices past the first `keep` that no face uses, renumbering the rest in order.
fn drop_unused(im: &mut Imprint, keep: usize) {
    let n = im.mesh.positions.len();
    let mut used = vec![false; n];
    used[..keep.min(n)].iter_mut().for_each(|u| *u = true);
    for t in &im.mesh.triangles {
        t.iter().for_each(|&v| used[v as usize] = true);
    }
    let mut index = vec![0u32; n];
    let mut next = 0u32;
    for v in 0..n {
        index[v] = next;
        if used[v] {
            im.mesh.positions[next as usize] = im.mesh.positions[v];
            im.vertex_origin[next as usize] = im.vertex_origin[v];
            next += 1;
        }
    }
    im.mesh.positions.truncate(next as usize);
    im.vertex_origin.truncate(next as usize);
    for t in &mut im.mesh.triangles {
        *t = t.map(|v| index[v as usize]);
    }
    for lp in &mut im.boundary_loops {
        lp.iter_mut().for_each(|v| *v = index[*v as usize]);
    }
}
