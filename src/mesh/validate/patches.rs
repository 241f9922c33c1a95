//! Patches of a mesh that provably do not intersect themselves: whole regions whose face pairs
//! the self-intersection search never has to look at.
//!
//! On a fine mesh almost every pair of faces near each other lies in one smooth stretch of the
//! surface, and a diagonal fan of slivers (a cylinder's cap) packs hundreds of them into every
//! box however the boxes are cut. This module finds regions that are graphs over a coordinate
//! plane and proves that no two of their faces meet beyond what they share, so that
//! [`crate::mesh::bvh::split::SplitBvh::search`] can skip every pair inside one region, subtree
//! by subtree.
//!
//! # The certificate
//!
//! Take a set `P` of faces and a coordinate axis `k` with a sign. Project along `k` (drop
//! coordinate `k`; the projection of a coordinate is exact). If
//!
//! 1. every face of `P` projects to a triangle of exactly positive orientation (the sign of its
//!    normal's `k` component, an exact `orient2d`), and
//! 2. the directed sides of the faces of `P` that no face of `P` runs the other way form one
//!    cycle whose projection is a simple polygon (no two of its sides meet, but consecutive
//!    ones at their common corner),
//!
//! then the projection is one-to-one on the union of `P`, so no two faces of `P` meet beyond
//! their shared corners and sides. Why: for any point `y` of the plane off the projected
//! sides, the number of faces of `P` whose projection holds `y` is the winding number around
//! `y` of the boundary chain of `P` (each positive triangle winds once around its inside, and
//! sides run both ways cancel), which for a simple polygon is 0 or 1. So the projected faces'
//! insides are disjoint; two faces that met at a point of neither's inside would make a corner
//! or a side of the boundary touch another one, which 2 excludes. This is the argument by which
//! a locally orientation-preserving piecewise-linear map with a simple boundary is one-to-one
//! (Floater), used as Volino and Magnenat-Thalmann use the normal cone and the contour of a
//! patch to skip its self-collision test; here both conditions are decided exactly, so skipping
//! is never an approximation. Pairs on a side still reach [`super::search::side_pairs`], which
//! decides them from the adjacency, and the search still tests every pair of faces from
//! different patches.
//!
//! # Method
//!
//! 1. Faces are taken in index order; each face not yet in a patch seeds one. The seed's axis
//!    is its normal's largest component, with that component's sign.
//! 2. The patch grows breadth-first across consistently oriented manifold edges to faces that
//!    project positively along the axis and whose normal is within the cone
//!    [`PatchOptions::min_cosine`] of it, up to the seed's budget of faces (unbounded at first).
//!    Then it is filled in: free faces with two or more sides on it that project positively
//!    join it; one ring of free faces across its sides joins it in a cone of half that cosine
//!    (a vertex pushed off the surface, as on a scan, tilts its whole fan past the cone, a hole
//!    that no face of it fills alone); and the first fill runs again.
//! 3. All patches grown in a round are checked in parallel: the boundary cycle is traced from
//!    the adjacency, and its projected sides are bucketed in a grid of cells about twice
//!    their mean length (sorted by cell), and each pair that shares a cell is tested with exact
//!    `orient2d` signs.
//! 4. A patch whose boundary touches itself at a vertex, or that has holes, is mended: the free
//!    faces around those vertices that it admits in the wider cone join it, or, where some face
//!    around a vertex stays out, the patch's own faces around it leave it; and it is checked
//!    again in the next round (at most twice). The faces of a patch that fails are
//!    freed, with a budget of a quarter of its size, and seed patches again in the next round;
//!    a face still free after six rounds, or whose budget falls below
//!    [`PatchOptions::min_faces`], stays a patch of its own.
//!
//! # References
//!
//! - M. S. Floater, "One-to-one piecewise linear mappings over triangulations", Mathematics of
//!   Computation 72(242), 2003.
//! - P. Volino, N. Magnenat-Thalmann, "Efficient self-collision detection on smoothly
//!   discretized surface animations using geometrical shape regularity", Computer Graphics
//!   Forum 13(3), 1994.
//!
//! # Complexity
//!
//! A round grows each free face into one patch (`O(F)`) and checks a patch of `B` boundary
//! sides in `O(B log B)` (a sort of its grid cells; a crowded cell or a grid that needs more
//! than a fixed multiple of `B` cells fails the patch instead). Later rounds look only at the
//! faces that failed or mended patches let go, and there are at most six: `O(F)`, and
//! one round on a smooth surface. Memory: 12 bytes per face, and per patch its faces and boundary.

use crate::mesh::adjacency::{Adjacency, NO_FACE};
use crate::mesh::{Mesh, Vec3};
use rayon::prelude::*;
use robust::Coord;

/// How [`patches`] grows its patches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatchOptions {
    /// The least cosine between a face's normal and its patch's axis: patches stay within a
    /// cone about the axis, where projections are well shaped (every normal is within 55° of
    /// some axis). Default: 0.5 (60°).
    pub min_cosine: f64,
    /// Patches smaller than this are not grown: their faces stay alone. Default: 4.
    pub min_faces: usize,
}

impl PatchOptions {
    /// The documented defaults.
    pub const DEFAULT: PatchOptions = PatchOptions {
        min_cosine: 0.5,
        min_faces: 4,
    };
}

impl Default for PatchOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What [`patches`] found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Patches {
    /// Per face, its patch: faces with the same value lie in one certified patch (a face alone,
    /// a skipped face included, has a value no other face has). Values are below the number of
    /// faces.
    pub patch: Vec<u32>,
    /// How many certified patches of two or more faces there are.
    pub count: usize,
    /// How many faces lie in them.
    pub faces: usize,
    /// How many grown patches failed the certificate (and were grown again smaller).
    pub failed: usize,
}

/// A coordinate axis and a sign: the direction a patch is projected along.
#[derive(Clone, Copy, Debug)]
struct Axis {
    k: usize,
    positive: bool,
}

impl Axis {
    /// The axis of `normal`'s largest component, with its sign.
    fn of(normal: Vec3) -> Axis {
        let a = normal.abs();
        let k = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        Axis {
            k,
            positive: normal[k] > 0.0,
        }
    }

    /// The projection of `p` to the plane across the axis, keeping coordinates `k + 1` and
    /// `k + 2` in that order, so that a face's projected orientation has the sign of its
    /// normal's component `k`.
    fn project(&self, p: Vec3) -> Coord<f64> {
        Coord {
            x: p[(self.k + 1) % 3],
            y: p[(self.k + 2) % 3],
        }
    }

    /// Whether face `f` belongs in a patch along this axis: its projection has exactly the
    /// axis's orientation, and its normal lies in the cone of `min_cosine`.
    fn admits(&self, mesh: &Mesh, f: usize, min_cosine: f64) -> bool {
        let n = mesh.face_cross(f);
        let along = if self.positive { n[self.k] } else { -n[self.k] };
        along >= min_cosine * n.length() && self.projects_positively(mesh, f)
    }

    /// Whether face `f`'s projection has exactly the axis's orientation.
    fn projects_positively(&self, mesh: &Mesh, f: usize) -> bool {
        let [a, b, c] = mesh.corners(f);
        let o = robust::orient2d(self.project(a), self.project(b), self.project(c));
        if self.positive { o > 0.0 } else { o < 0.0 }
    }
}

/// The owner of a face that no patch has taken yet.
const FREE: u32 = crate::index::NONE_RAW;

/// One grown patch: its seed's axis and its faces in the order they were reached.
struct Grown {
    axis: Axis,
    faces: Vec<u32>,
}

/// Grows a patch from `seed` breadth-first over free faces, at most `budget` faces, marking
/// them with `id` in `owner`; then fills it in with free faces that have two or more sides on
/// it and project positively (a face whose normal leaves the cone inside the patch would
/// otherwise leave a hole, and a patch with a hole fails the certificate).
fn grow(
    mesh: &Mesh,
    adj: &Adjacency,
    seed: u32,
    budget: usize,
    id: u32,
    owner: &mut [u32],
    options: &PatchOptions,
) -> Grown {
    let axis = Axis::of(mesh.face_cross(seed as usize));
    // The faces across the consistent manifold sides of `f`.
    let across = |f: u32| {
        let edges = adj.face_edges(f);
        let neighbours = adj.neighbours(f);
        (0..3)
            .filter(move |&k| neighbours[k] != NO_FACE && adj.is_consistent(edges[k]))
            .map(move |k| neighbours[k])
    };
    let mut faces = vec![seed];
    owner[seed as usize] = id;
    let mut next = 0;
    while next < faces.len() && faces.len() < budget {
        let f = faces[next];
        next += 1;
        for g in across(f) {
            if faces.len() >= budget {
                break;
            }
            if owner[g as usize] == FREE && axis.admits(mesh, g as usize, options.min_cosine) {
                owner[g as usize] = id;
                faces.push(g);
            }
        }
    }
    let fill = |faces: &mut Vec<u32>, owner: &mut [u32], mut candidates: Vec<u32>| {
        while let Some(g) = candidates.pop() {
            if faces.len() >= budget {
                break;
            }
            if owner[g as usize] != FREE
                || across(g).filter(|&h| owner[h as usize] == id).count() < 2
                || !axis.projects_positively(mesh, g as usize)
            {
                continue;
            }
            owner[g as usize] = id;
            faces.push(g);
            candidates.extend(across(g).filter(|&h| owner[h as usize] == FREE));
        }
    };
    let candidates: Vec<u32> = faces.iter().flat_map(|&f| across(f)).collect();
    fill(&mut faces, owner, candidates);
    // One ring more, in a cone of half the cosine: a vertex pushed out tilts all its faces
    // together, and a fan just past the cone is a hole that no face of it can fill alone.
    let ring: Vec<u32> = faces
        .iter()
        .flat_map(|&f| across(f))
        .filter(|&g| owner[g as usize] == FREE)
        .collect();
    let mut added = Vec::new();
    for g in ring {
        if faces.len() >= budget {
            break;
        }
        if owner[g as usize] == FREE && axis.admits(mesh, g as usize, 0.5 * options.min_cosine) {
            owner[g as usize] = id;
            faces.push(g);
            added.push(g);
        }
    }
    let candidates: Vec<u32> = added.iter().flat_map(|&f| across(f)).collect();
    fill(&mut faces, owner, candidates);
    Grown { axis, faces }
}

/// The directed boundary sides `[from, to]` of the faces of `p`, all marked `id` in `owner`:
/// the sides whose consistent manifold neighbour is not in the patch.
fn boundary(mesh: &Mesh, adj: &Adjacency, p: &Grown, id: u32, owner: &[u32]) -> Vec<[u32; 2]> {
    let mut sides = Vec::new();
    for &f in &p.faces {
        let t = mesh.triangles[f as usize];
        let edges = adj.face_edges(f);
        for (k, g) in adj.neighbours(f).into_iter().enumerate() {
            let inside = g != NO_FACE && owner[g as usize] == id && adj.is_consistent(edges[k]);
            if !inside {
                sides.push([t[k], t[(k + 1) % 3]]);
            }
        }
    }
    sides
}

/// The boundary sides in cycle order if they form exactly one cycle of three or more sides;
/// else the vertices where they go wrong: those with two sides leaving them, or the corners of
/// every cycle but the longest.
fn one_cycle(mut sides: Vec<[u32; 2]>) -> Result<Vec<[u32; 2]>, Vec<u32>> {
    if sides.len() < 3 {
        return Err(Vec::new());
    }
    sides.sort_unstable();
    let pinches: Vec<u32> = sides
        .windows(2)
        .filter(|w| w[0][0] == w[1][0])
        .map(|w| w[0][0])
        .collect();
    if !pinches.is_empty() {
        return Err(pinches);
    }
    let mut seen = vec![false; sides.len()];
    let mut cycles: Vec<Vec<[u32; 2]>> = Vec::new();
    for start in 0..sides.len() {
        if seen[start] {
            continue;
        }
        let mut cycle = Vec::new();
        let mut at = start;
        while !seen[at] {
            seen[at] = true;
            cycle.push(sides[at]);
            let Ok(next) = sides.binary_search_by_key(&sides[at][1], |s| s[0]) else {
                return Err(vec![sides[at][1]]);
            };
            at = next;
        }
        if at != start {
            return Err(vec![sides[at][0]]);
        }
        cycles.push(cycle);
    }
    if cycles.len() == 1 {
        return Ok(cycles.swap_remove(0));
    }
    let longest = (0..cycles.len())
        .max_by_key(|&c| cycles[c].len())
        .unwrap_or(0);
    Err(cycles
        .iter()
        .enumerate()
        .filter(|&(c, _)| c != longest)
        .flat_map(|(_, cycle)| cycle.iter().map(|s| s[0]))
        .collect())
}

fn orient(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>) -> f64 {
    robust::orient2d(a, b, c)
}

/// Whether `c`, collinear with `a` and `b`, lies on the closed segment `ab`.
fn within(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>) -> bool {
    a.x.min(b.x) <= c.x && c.x <= a.x.max(b.x) && a.y.min(b.y) <= c.y && c.y <= a.y.max(b.y)
}

/// Whether the closed segments `pq` and `rs` meet (exact).
fn segments_meet(p: Coord<f64>, q: Coord<f64>, r: Coord<f64>, s: Coord<f64>) -> bool {
    let (d1, d2) = (orient(r, s, p), orient(r, s, q));
    let (d3, d4) = (orient(p, q, r), orient(p, q, s));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && within(r, s, p))
        || (d2 == 0.0 && within(r, s, q))
        || (d3 == 0.0 && within(p, q, r))
        || (d4 == 0.0 && within(p, q, s))
}

/// Whether consecutive sides `ab` and `bc` meet beyond `b`: only when they fold back along
/// one line.
fn fold_back(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>) -> bool {
    orient(a, b, c) == 0.0 && (within(a, b, c) || within(b, c, a))
}

/// The most grid cells, per side, that a boundary may need before its patch fails.
const CELLS_PER_SIDE: usize = 16;

/// The most sides one grid cell may hold before its patch fails (their pairs are tested).
const CROWDED: usize = 256;

/// Whether the polygon of `points` (closed, in order) is simple: see step 3 of the
/// [module documentation](self).
fn is_simple(points: &[Coord<f64>]) -> bool {
    let n = points.len();
    let side = |i: usize| (points[i], points[(i + 1) % n]);
    let mean = (0..n)
        .map(|i| {
            let (p, q) = side(i);
            (p.x - q.x).abs().max((p.y - q.y).abs())
        })
        .sum::<f64>()
        / n as f64;
    let (lo_x, lo_y) = points
        .iter()
        .fold((f64::INFINITY, f64::INFINITY), |(x, y), p| {
            (x.min(p.x), y.min(p.y))
        });
    if !(mean > 0.0 && mean.is_finite()) {
        return false;
    }
    // The cells a side's box covers, by a monotone function of its coordinates, so that two
    // sides with a common point share a cell.
    let range = |a: f64, b: f64, lo: f64, cell: f64| {
        let at = |x: f64| ((x - lo) / cell).floor() as u64;
        (at(a.min(b)), at(a.max(b)))
    };
    let cells_at = |cell: f64| -> usize {
        (0..n)
            .map(|i| {
                let (p, q) = side(i);
                let (x0, x1) = range(p.x, q.x, lo_x, cell);
                let (y0, y1) = range(p.y, q.y, lo_y, cell);
                ((x1 - x0 + 1) * (y1 - y0 + 1)) as usize
            })
            .sum()
    };
    let Some(cell) = (0..8)
        .map(|doublings| 2.0 * mean * f64::from(1u32 << doublings))
        .find(|&cell| cells_at(cell) <= CELLS_PER_SIDE * n + 64)
    else {
        return false;
    };
    let mut entries: Vec<(u64, u32)> = Vec::with_capacity(cells_at(cell));
    for i in 0..n {
        let (p, q) = side(i);
        let (x0, x1) = range(p.x, q.x, lo_x, cell);
        let (y0, y1) = range(p.y, q.y, lo_y, cell);
        for x in x0..=x1 {
            for y in y0..=y1 {
                entries.push((x << 32 | (y & 0xffff_ffff), i as u32));
            }
        }
    }
    entries.sort_unstable();
    let mut start = 0;
    while start < entries.len() {
        let key = entries[start].0;
        let end = start + entries[start..].partition_point(|e| e.0 == key);
        if end - start > CROWDED {
            return false;
        }
        for a in start..end {
            for b in a + 1..end {
                let (i, j) = (entries[a].1 as usize, entries[b].1 as usize);
                let ((p, q), (r, s)) = (side(i), side(j));
                let meet = if j == (i + 1) % n {
                    fold_back(p, q, s)
                } else if i == (j + 1) % n {
                    fold_back(r, s, q)
                } else {
                    segments_meet(p, q, r, s)
                };
                if meet {
                    return false;
                }
            }
        }
        start = end;
    }
    true
}

/// What the certificate says of a patch.
enum Verdict {
    /// The patch is one-to-one in its projection.
    Certified,
    /// Its boundary is not one cycle: it touches itself, or the patch has holes, at these
    /// vertices, where free faces may mend it.
    Mend(Vec<u32>),
    /// It fails.
    Failed,
}

/// Whether patch `p` (marked `id` in `owner`) passes the certificate of the
/// [module documentation](self). Its faces were admitted by [`Axis::admits`].
fn certified(mesh: &Mesh, adj: &Adjacency, p: &Grown, id: u32, owner: &[u32]) -> Verdict {
    let cycle = match one_cycle(boundary(mesh, adj, p, id, owner)) {
        Ok(cycle) => cycle,
        Err(at) if !at.is_empty() => return Verdict::Mend(at),
        Err(_) => return Verdict::Failed,
    };
    let points: Vec<Coord<f64>> = cycle
        .iter()
        .map(|s| p.axis.project(mesh.positions[s[0] as usize]))
        .collect();
    if is_simple(&points) {
        Verdict::Certified
    } else {
        Verdict::Failed
    }
}

/// How many times a patch is mended before it fails.
const MENDS: u8 = 2;

/// How many rounds of growing and checking run; the faces still free after them stay alone.
const ROUNDS: usize = 6;

/// Mends patch `p` (marked `id`) at `vertices`: adds the free faces around each that it admits
/// in a cone of half its cosine, within `budget`; where that leaves a face around the vertex
/// outside the patch, frees the patch's faces around it instead (but the seed), onto `free`.
/// Returns whether the patch changed.
fn mend(
    mesh: &Mesh,
    adj: &Adjacency,
    p: &mut Grown,
    vertices: &[u32],
    (id, budget): (u32, usize),
    (owner, free): (&mut [u32], &mut Vec<u32>),
    options: &PatchOptions,
) -> bool {
    let seed = p.faces[0];
    let mut changed = false;
    let mut freed = false;
    for &v in vertices {
        let around = adj.vertex_faces(v);
        for &f in around {
            if p.faces.len() < budget
                && owner[f as usize] == FREE
                && p.axis.admits(mesh, f as usize, 0.5 * options.min_cosine)
            {
                owner[f as usize] = id;
                p.faces.push(f);
                changed = true;
            }
        }
        if around.iter().any(|&f| owner[f as usize] != id) {
            for &f in around {
                if f != seed && owner[f as usize] == id {
                    owner[f as usize] = FREE;
                    free.push(f);
                    freed = true;
                }
            }
        }
    }
    if freed {
        p.faces.retain(|&f| owner[f as usize] == id);
    }
    changed || freed
}

/// The certified patches of `mesh`'s faces without `skip`: see the
/// [module documentation](self).
pub fn patches(mesh: &Mesh, adj: &Adjacency, skip: &[bool], options: &PatchOptions) -> Patches {
    let faces = mesh.triangles.len();
    let mut growth = Growth {
        mesh,
        adj,
        options,
        owner: vec![FREE; faces],
        budget: vec![u32::MAX; faces],
        free: (0..faces as u32).collect(),
        mended: Vec::new(),
        result: Patches::default(),
    };
    // Skipped faces, and faces whose budget is spent, are patches of their own, named by
    // themselves: a grown patch is named by its seed, which no other patch holds.
    for (f, _) in skip.iter().enumerate().filter(|&(_, &skipped)| skipped) {
        growth.owner[f] = f as u32;
    }
    for rounds_left in (0..ROUNDS).rev() {
        let round = growth.plant(rounds_left == 0);
        if round.is_empty() {
            break;
        }
        let verdicts: Vec<Verdict> = round
            .par_iter()
            .map(|(p, _)| {
                if p.faces.len() == 1 {
                    Verdict::Certified
                } else {
                    certified(mesh, adj, p, p.faces[0], &growth.owner)
                }
            })
            .collect();
        growth.settle(round, verdicts, rounds_left);
    }
    growth.result.patch = growth.owner;
    growth.result
}

/// The state of [`patches`] between its rounds.
struct Growth<'a> {
    mesh: &'a Mesh,
    adj: &'a Adjacency,
    options: &'a PatchOptions,
    /// Each face's patch (its seed), or [`FREE`].
    owner: Vec<u32>,
    /// The most faces a patch seeded at each face may grow to.
    budget: Vec<u32>,
    /// The faces that may be free: all at first, then those a failed or mended patch let go.
    free: Vec<u32>,
    /// Patches mended in the last round, with how often each was mended.
    mended: Vec<(Grown, u8)>,
    /// The counts so far; its `patch` is `owner` once the rounds are over.
    result: Patches,
}

impl Growth<'_> {
    /// This round's patches: the mended ones, and one grown from each free face that may
    /// still seed one (in the `last` round none may: each becomes a patch of its own).
    fn plant(&mut self, last: bool) -> Vec<(Grown, u8)> {
        let mut round = std::mem::take(&mut self.mended);
        self.free.sort_unstable();
        self.free.dedup();
        for seed in std::mem::take(&mut self.free) {
            if self.owner[seed as usize] != FREE {
                continue;
            }
            let b = self.budget[seed as usize] as usize;
            let axis = Axis::of(self.mesh.face_cross(seed as usize));
            if last
                || b < self.options.min_faces
                || !axis.admits(self.mesh, seed as usize, self.options.min_cosine)
            {
                self.owner[seed as usize] = seed;
                continue;
            }
            let grown = grow(
                self.mesh,
                self.adj,
                seed,
                b,
                seed,
                &mut self.owner,
                self.options,
            );
            round.push((grown, 0));
        }
        round
    }

    /// Counts the certified patches of a round, keeps the mended ones for the next, and frees
    /// the faces of the failed ones with a quarter of their budget.
    fn settle(&mut self, round: Vec<(Grown, u8)>, verdicts: Vec<Verdict>, rounds_left: usize) {
        for ((mut p, mends), verdict) in round.into_iter().zip(verdicts) {
            let seed = p.faces[0];
            let limit = self.budget[seed as usize] as usize;
            match verdict {
                Verdict::Certified => {
                    if p.faces.len() > 1 {
                        self.result.count += 1;
                        self.result.faces += p.faces.len();
                    }
                    continue;
                }
                Verdict::Mend(at)
                    if mends < MENDS
                        && rounds_left > 1
                        && mend(
                            self.mesh,
                            self.adj,
                            &mut p,
                            &at,
                            (seed, limit),
                            (&mut self.owner, &mut self.free),
                            self.options,
                        ) =>
                {
                    self.mended.push((p, mends + 1));
                    continue;
                }
                _ => {}
            }
            self.result.failed += 1;
            let quarter = (p.faces.len().min(limit) / 4) as u32;
            for &f in &p.faces {
                self.owner[f as usize] = FREE;
                self.budget[f as usize] = self.budget[f as usize].min(quarter);
            }
            self.free.extend(&p.faces);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;
    use crate::mesh::validate::intersect::faces_intersect;

    fn c(x: f64, y: f64) -> Coord<f64> {
        Coord { x, y }
    }

    #[test]
    fn simple_polygons_pass_and_touching_or_folded_ones_fail() {
        let square = [c(0.0, 0.0), c(1.0, 0.0), c(1.0, 1.0), c(0.0, 1.0)];
        assert!(is_simple(&square));
        // Collinear consecutive sides going on are fine; folding back is not.
        let on = [c(0.0, 0.0), c(0.5, 0.0), c(1.0, 0.0), c(1.0, 1.0)];
        assert!(is_simple(&on));
        let back = [c(0.0, 0.0), c(1.0, 0.0), c(0.5, 0.0), c(0.5, 1.0)];
        assert!(!is_simple(&back));
        // A bow tie crosses; a polygon visiting one point twice touches itself.
        let bow = [c(0.0, 0.0), c(1.0, 1.0), c(1.0, 0.0), c(0.0, 1.0)];
        assert!(!is_simple(&bow));
        let twice = [
            c(0.0, 0.0),
            c(1.0, 0.0),
            c(0.5, 0.5),
            c(1.0, 1.0),
            c(0.0, 1.0),
            c(0.5, 0.5),
        ];
        assert!(!is_simple(&twice));
    }

    #[test]
    fn a_cylinder_is_cut_into_few_patches_and_a_doubled_sheet_is_not_one() {
        let mesh = primitives::subdivide(&primitives::cylinder(2.0, 6.0, 64, 1), 1);
        let adj = Adjacency::new(&mesh);
        let skip = vec![false; mesh.triangles.len()];
        let p = patches(&mesh, &adj, &skip, &PatchOptions::DEFAULT);
        assert_eq!(p.faces, mesh.triangles.len());
        assert!(p.count <= 8, "{} patches", p.count);
        assert!(p.patch.iter().all(|&x| (x as usize) < mesh.triangles.len()));
        // A strip of squares wound twice around a circle in one plane: every face projects
        // positively, but the boundary crosses itself, so it is not one patch.
        let n = 24u32;
        let mut positions = Vec::new();
        for i in 0..n {
            let a = 4.0 * std::f64::consts::PI * i as f64 / n as f64;
            let r = 1.0 + 0.02 * i as f64;
            positions.push(Vec3::new(r * a.cos(), r * a.sin(), 0.0));
            positions.push(Vec3::new(1.3 * r * a.cos(), 1.3 * r * a.sin(), 0.0));
        }
        let mut triangles = Vec::new();
        for i in 0..n - 1 {
            let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
        let spiral = Mesh::new(positions, triangles);
        let adj = Adjacency::new(&spiral);
        let skip = vec![false; spiral.triangles.len()];
        let p = patches(&spiral, &adj, &skip, &PatchOptions::DEFAULT);
        assert!(p.failed > 0);
        // Faces a turn apart overlap, but no two faces of one patch meet beyond what they share.
        let n = spiral.triangles.len() as u32;
        let mut overlapping = 0;
        for f in 0..n {
            for g in f + 1..n {
                let meet = faces_intersect(&spiral, f, g);
                overlapping += meet as usize;
                if p.patch[f as usize] == p.patch[g as usize] {
                    assert!(!meet, "faces {f} and {g} meet in one patch");
                }
            }
        }
        assert!(overlapping > 0);
    }
}
