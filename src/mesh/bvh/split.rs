//! A BVH over pieces of triangles, for pair searches that stay near-linear whatever the
//! triangles' shape.
//!
//! A triangle's box is a poor stand-in for a long sliver that runs diagonally to the axes (a
//! fan of a cylinder's cap, 20 mm long and 0.02 mm wide, has a 14 mm square box) or for a large
//! triangle tilted against them: such boxes overlap the boxes of hundreds of faces the
//! triangle is nowhere near, and a box-pair search then tests hundreds of pairs per face. This
//! module cuts those triangles into pieces with tight boxes (an early spatial split, as in
//! Ernst and Greiner), builds the usual [`Bvh`] over the pieces, and filters every pair of
//! overlapping piece boxes with a triangle–box separating-axis test before anyone runs an
//! exact triangle–triangle test.
//!
//! # Method
//!
//! 1. For each triangle, its *width* `w` is its height over its longest side. A box is *loose*
//!    when its middle extent (of the three) is more than the *limit*: [`SplitOptions::slack`]
//!    times `w`, or the mesh's *spacing* `s` times [`SplitOptions::min_piece`] when that is
//!    more. Then the triangle runs diagonally in the box and most of the box is empty. (A
//!    sliver along an axis keeps a tight box and is not cut.) The spacing is the side of a
//!    square of the mean triangle area, `s = √(A / F)`: a piece smaller than the triangles
//!    around it meets no fewer of them, so the pieces of a sliver of length `L` number about
//!    `L / max(slack · w, s)`, whatever its width.
//! 2. A loose triangle is clipped, as a convex polygon, by the plane through the middle of its
//!    box's longest side, and both halves are treated the same way, until every piece is tight
//!    or [`SplitOptions::max_depth`] halvings are done (at most `2^max_depth` pieces). A piece's
//!    box is the box of its clipped polygon, widened by a bound on the rounding of the clipped
//!    corners, so the pieces' boxes cover the triangle.
//! 3. The tree holds one item per piece, tagged with its triangle; a triangle may appear many
//!    times. A pair search over it ([`SplitBvh::search`]) skips pairs of pieces of one
//!    triangle, hands each remaining pair of overlapping piece boxes, with the box where they
//!    overlap, to the caller's filter (which may test each triangle against that box with
//!    [`triangle_may_meet_box`], the separating-axis test of Akenine-Möller), and collects the
//!    triangle pairs that pass in a bounded batch per thread. A full batch is sorted and
//!    deduplicated, so each pair of triangles is handed to the caller's exact test once per
//!    batch however many of their pieces meet, and only the pairs that pass it are kept.
//! 4. With groups ([`SplitBvh::with_groups`]: the validator's certified patches, whose faces
//!    provably do not meet), pairs of pieces of one group are skipped, and so is every pair of
//!    nodes whose pieces all belong to one group: a smooth stretch of fine slivers, where
//!    every piece box meets dozens of others, costs nothing but its tree.
//!
//! # References
//!
//! - M. Ernst, G. Greiner, "Early Split Clipping for Bounding Volume Hierarchies", IEEE
//!   Symposium on Interactive Ray Tracing 2007 (splitting the boxes of large triangles).
//! - T. Akenine-Möller, "Fast 3D Triangle-Box Overlap Testing", Journal of Graphics Tools 6(1),
//!   2001 (the thirteen separating axes).
//!
//! # Complexity
//!
//! Cutting is `O(P)` for `P` pieces, `P ≤ 2^max_depth · F`, and about `F` plus the total
//! length of the loose slivers over the limit. The tree and the search cost what [`Bvh`]
//! costs for `P` items: `O(P + K)` for `K` overlapping piece pairs, which is about the length
//! of each sliver over the gap between it and its neighbours. Memory: about 60 bytes per
//! piece for the tree, and a batch of at most [`BATCH`] triangle pairs (8 bytes each) per
//! thread; the search keeps only the pairs that pass the exact test. The separating-axis
//! tests are conservative: they reject only what is separated by a margin far above the
//! rounding of the test, so every pair of triangles that meet is handed on.

use super::{Box32, Bvh, Node, triangle_box};
use crate::mesh::{Aabb, Mesh, Vec3};
use rayon::prelude::*;

/// How [`SplitBvh::new`] cuts triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplitOptions {
    /// How many times its own width a triangle's box may be across its middle extent before
    /// the triangle is cut. Default: 8.
    pub slack: f64,
    /// The most halvings of one triangle (at most `2^max_depth` pieces). Default: 6.
    pub max_depth: u32,
    /// The smallest piece worth cutting, in multiples of the mesh's spacing (the side of a
    /// square of its mean triangle area): no box is cut below this middle extent. Default: 1.
    pub min_piece: f64,
}

impl SplitOptions {
    /// The documented defaults.
    pub const DEFAULT: SplitOptions = SplitOptions {
        slack: 8.0,
        max_depth: 6,
        min_piece: 1.0,
    };
}

impl Default for SplitOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A [`Bvh`] over the pieces of a mesh's triangles, with an optional mark per triangle that
/// restricts the pair search to pairs with a marked member, and an optional group per
/// triangle that excludes the pairs within one group.
#[derive(Clone, Debug, Default)]
pub struct SplitBvh {
    tree: Bvh,
    /// Per node, whether a marked triangle lies below it (all true without marks).
    marked_below: Vec<bool>,
    /// Per triangle, whether it is marked; empty when every triangle is.
    marked: Vec<bool>,
    /// Per triangle, its group; empty when every triangle is alone.
    group: Vec<u32>,
    /// Per node, the group of every triangle below it, or [`MIXED`]; empty without groups.
    group_below: Vec<u32>,
}

/// The value of a node's group when the triangles below it are not all in one group.
const MIXED: u32 = crate::index::NONE_RAW;

/// A convex polygon of at most [`MAX_CORNERS`] corners: a triangle clipped by planes.
#[derive(Clone, Copy)]
struct Polygon {
    corners: [Vec3; MAX_CORNERS],
    len: usize,
}

/// Each clip by a plane adds at most one corner.
const MAX_CORNERS: usize = 3 + 16;

impl Polygon {
    fn corners(&self) -> &[Vec3] {
        &self.corners[..self.len]
    }

    fn bounds(&self) -> Aabb {
        Aabb::of_points(self.corners())
    }

    /// The parts of the polygon with `p[axis] ≤ at` and `p[axis] ≥ at` (Sutherland–Hodgman);
    /// the new corners lie exactly on the plane along `axis`.
    fn halves(&self, axis: usize, at: f64) -> [Polygon; 2] {
        let empty = Polygon {
            corners: [Vec3::ZERO; MAX_CORNERS],
            len: 0,
        };
        let mut out = [empty, empty];
        let mut push = |side: usize, p: Vec3| {
            let o = &mut out[side];
            if o.len < MAX_CORNERS {
                o.corners[o.len] = p;
                o.len += 1;
            }
        };
        let c = self.corners();
        for (i, &p) in c.iter().enumerate() {
            let q = c[(i + 1) % c.len()];
            let (sp, sq) = (p[axis] - at, q[axis] - at);
            if sp <= 0.0 {
                push(0, p);
            }
            if sp >= 0.0 {
                push(1, p);
            }
            if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
                let mut x = p + (q - p) * (sp / (sp - sq));
                x[axis] = at;
                push(0, x);
                push(1, x);
            }
        }
        out
    }
}

/// The triangle's height over its longest side.
fn width(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let longest = [(b - a), (c - b), (a - c)]
        .map(|e| e.length_squared())
        .into_iter()
        .fold(0.0, f64::max)
        .sqrt();
    if longest > 0.0 {
        (b - a).cross(c - a).length() / longest
    } else {
        0.0
    }
}

/// The middle of the three extents of a box.
fn middle_extent(b: &Aabb) -> f64 {
    let e = b.max - b.min;
    e.x + e.y + e.z - e.max_element() - e.min_element()
}

/// The boxes of the pieces of triangle `abc`, pushed onto `out`: no box is cut whose middle
/// extent is at most `floor` (the mesh's spacing times [`SplitOptions::min_piece`]).
fn pieces(corners: [Vec3; 3], floor: f64, options: &SplitOptions, out: &mut Vec<Box32>) {
    let [a, b, c] = corners;
    let whole = Aabb::of_points(&corners);
    let limit = (options.slack * width(a, b, c)).max(floor);
    if middle_extent(&whole) <= limit {
        out.push(Box32::around(&whole));
        return;
    }
    // Each clipped corner is within a few units of rounding of the exact one, relative to the
    // largest coordinate; a margin of 64 ε per halving covers that with room to spare.
    let scale = corners
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    let depth = options.max_depth.min((MAX_CORNERS - 3) as u32);
    let margin = 64.0 * f64::EPSILON * scale * (depth + 1) as f64;
    let mut corners_array = [Vec3::ZERO; MAX_CORNERS];
    corners_array[..3].copy_from_slice(&corners);
    let mut stack = vec![(
        Polygon {
            corners: corners_array,
            len: 3,
        },
        0u32,
    )];
    while let Some((poly, level)) = stack.pop() {
        if poly.len == 0 {
            continue;
        }
        let bounds = poly.bounds();
        if level >= depth || middle_extent(&bounds) <= limit {
            out.push(Box32::around(&Aabb {
                min: bounds.min - Vec3::splat(margin),
                max: bounds.max + Vec3::splat(margin),
            }));
            continue;
        }
        let e = bounds.max - bounds.min;
        let axis = if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        };
        let at = 0.5 * (bounds.min[axis] + bounds.max[axis]);
        for half in poly.halves(axis, at) {
            stack.push((half, level + 1));
        }
    }
}

/// Whether the axis `axis` separates the points `v` (relative to a box's centre) from the box
/// of half-extents `half` by more than a margin far above the rounding of the test. Every
/// coordinate and difference is at most `scale`; the rounding of the shifted points and of the
/// products is a few ε · scale · |axis|.
fn apart(v: &[Vec3], half: Vec3, scale: f64, axis: Vec3) -> bool {
    let r = half.dot(axis.abs());
    let margin = 1e-9 * scale * axis.abs().max_element();
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
            let p = axis.dot(*q);
            (lo.min(p), hi.max(p))
        });
    lo > r + margin || hi < -r - margin
}

/// The centre and half-extents of `b`, and the largest coordinate of `b` and `points`.
fn frame(points: &[Vec3], b: &Aabb) -> (Vec3, Vec3, f64) {
    let scale = points
        .iter()
        .chain([&b.min, &b.max])
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    (0.5 * (b.min + b.max), 0.5 * (b.max - b.min), scale)
}

/// Whether the closed triangle `t` may meet the box `b`: false only when one of the
/// separating axes of Akenine-Möller separates them by a clear margin. The three axes of the
/// box are left out: callers test boxes that lie in the triangle's own box.
pub fn triangle_may_meet_box(t: [Vec3; 3], b: &Aabb) -> bool {
    let (centre, half, scale) = frame(&t, b);
    let v = t.map(|p| p - centre);
    let edges = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    if apart(&v, half, scale, edges[0].cross(edges[1])) {
        return false;
    }
    !edges.iter().any(|e| {
        [Vec3::X, Vec3::Y, Vec3::Z]
            .iter()
            .any(|&axis| apart(&v, half, scale, e.cross(axis)))
    })
}

/// Whether the closed segment `pq` may meet the box `b`: false only when one of the box's
/// axes, or the cross product of the segment with one of them, separates them by a clear
/// margin (the separating axes of a segment and a box).
pub fn segment_may_meet_box(p: Vec3, q: Vec3, b: &Aabb) -> bool {
    let (centre, half, scale) = frame(&[p, q], b);
    let v = [p - centre, q - centre];
    let d = q - p;
    ![Vec3::X, Vec3::Y, Vec3::Z]
        .iter()
        .any(|&axis| apart(&v, half, scale, axis) || apart(&v, half, scale, d.cross(axis)))
}

/// What a pair search found: the pairs, and how many it looked at on the way.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PairSearch {
    /// The triangle pairs `[lower, higher]` that passed the exact test, sorted, without repeats.
    pub pairs: Vec<[u32; 2]>,
    /// What it cost.
    pub counts: PairCounts,
}

/// The work of one [`SplitBvh::search`], for benchmarks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PairCounts {
    /// Pairs of pieces of distinct triangles with overlapping boxes (with a marked member,
    /// in different groups).
    pub piece_pairs: u64,
    /// Of those, the ones the filter kept.
    pub kept: u64,
    /// Distinct triangle pairs handed to the exact test (once per batch that holds them).
    pub tested: u64,
}

impl PairCounts {
    fn add(self, o: PairCounts) -> PairCounts {
        PairCounts {
            piece_pairs: self.piece_pairs + o.piece_pairs,
            kept: self.kept + o.kept,
            tested: self.tested + o.tested,
        }
    }
}

/// How many triangles one task of [`SplitBvh::new`] cuts.
const CHUNK: usize = 1 << 12;

/// The most triangle pairs a thread gathers before it deduplicates and tests them: 2 MB.
pub const BATCH: usize = 1 << 18;

/// One thread's state in [`SplitBvh::search`].
#[derive(Default)]
struct Gather {
    batch: Vec<[u32; 2]>,
    found: Vec<[u32; 2]>,
    counts: PairCounts,
}

impl Gather {
    /// Deduplicates the batch, tests each pair once and keeps those that pass.
    fn flush(&mut self, test: &(impl Fn(u32, u32) -> bool + Sync)) {
        self.batch.sort_unstable();
        self.batch.dedup();
        self.counts.tested += self.batch.len() as u64;
        let found = &mut self.found;
        found.extend(self.batch.drain(..).filter(|&[f, g]| test(f, g)));
    }
}

impl SplitBvh {
    /// Cuts the triangles of `mesh` (but those with `skip[t]`) into pieces and builds the tree
    /// over them. With `marked`, one flag per triangle, [`SplitBvh::search`] finds only pairs
    /// with at least one marked triangle.
    pub fn new(
        mesh: &Mesh,
        skip: &[bool],
        marked: Option<&[bool]>,
        options: &SplitOptions,
    ) -> SplitBvh {
        let kept = || {
            (0..mesh.triangles.len())
                .into_par_iter()
                .filter(|&t| !skip[t])
        };
        let (area, count) = kept()
            .map(|t| {
                let [a, b, c] = mesh.corners(t);
                (0.5 * (b - a).cross(c - a).length(), 1usize)
            })
            .reduce(|| (0.0, 0), |x, y| (x.0 + y.0, x.1 + y.1));
        let floor = options.min_piece * (area / count.max(1) as f64).sqrt();
        // Pieces by chunks of triangles, gathered with one copy: growing and appending vectors
        // of pieces cost more than cutting them.
        let chunks: Vec<(Vec<u32>, Vec<Box32>)> = (0..mesh.triangles.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let (mut ids, mut boxes) = (Vec::new(), Vec::new());
                let end = ((c + 1) * CHUNK).min(mesh.triangles.len());
                for (t, _) in skip
                    .iter()
                    .enumerate()
                    .take(end)
                    .skip(c * CHUNK)
                    .filter(|s| !*s.1)
                {
                    let before = boxes.len();
                    pieces(mesh.corners(t), floor, options, &mut boxes);
                    ids.extend(std::iter::repeat_n(t as u32, boxes.len() - before));
                }
                (ids, boxes)
            })
            .collect();
        let total = chunks.iter().map(|c| c.0.len()).sum();
        let (mut ids, mut boxes) = (Vec::with_capacity(total), Vec::with_capacity(total));
        for (i, b) in chunks {
            ids.extend(i);
            boxes.extend(b);
        }
        let tree = Bvh::over_items(Some(ids), boxes);
        let marked: Vec<bool> = marked.map_or_else(Vec::new, <[bool]>::to_vec);
        let marked_below = marks_below(&tree, &marked);
        SplitBvh {
            tree,
            marked_below,
            marked,
            group: Vec::new(),
            group_below: Vec::new(),
        }
    }

    /// The same tree, with the search skipping every pair of triangles in one group: `group`
    /// has one value per triangle of the mesh, each below [`u32::MAX`], and triangles with the
    /// same value are never paired. Whole pairs of subtrees within one group are skipped.
    pub fn with_groups(mut self, group: Vec<u32>) -> SplitBvh {
        self.group_below = groups_below(&self.tree, &group);
        self.group = group;
        self
    }

    /// How many pieces the tree holds.
    pub fn pieces(&self) -> usize {
        self.tree.len()
    }

    /// The triangle pairs `[lower, higher]` with overlapping piece boxes and a member marked
    /// (when there are marks) that pass `keep` and then `test`. `keep(lower, higher, overlap)`
    /// sees each pair of overlapping pieces with the box where they overlap (a pair of
    /// triangles that meet has a point in one such box); `test` sees each pair that some
    /// `keep` passed, once per batch. Both run in parallel. See the
    /// [module documentation](self).
    pub fn search(
        &self,
        keep: impl Fn(u32, u32, &Aabb) -> bool + Sync,
        test: impl Fn(u32, u32) -> bool + Sync,
    ) -> PairSearch {
        let tree = &self.tree;
        let one_group = |a: u32, b: u32| {
            !self.group_below.is_empty() && {
                let g = self.group_below[a as usize];
                g != MIXED && g == self.group_below[b as usize]
            }
        };
        let enter = |a: u32, b: u32| {
            (self.marked_below[a as usize] || self.marked_below[b as usize]) && !one_group(a, b)
        };
        let (mut pairs, counts) = tree
            .pair_tasks(&enter)
            .into_par_iter()
            .fold(Gather::default, |mut g, task| {
                tree.descend(task, &enter, |a, b| {
                    self.leaf_pairs(a, b, &keep, &mut g);
                    if g.batch.len() >= BATCH {
                        g.flush(&test);
                    }
                });
                g
            })
            .map(|mut g| {
                g.flush(&test);
                (g.found, g.counts)
            })
            .reduce(
                || (Vec::new(), PairCounts::default()),
                |(mut x, c), (mut y, d)| {
                    x.append(&mut y);
                    (x, c.add(d))
                },
            );
        pairs.par_sort_unstable();
        pairs.dedup();
        PairSearch { pairs, counts }
    }

    /// The pairs of pieces between two leaves (or within one) that `keep` passes, into the
    /// batch.
    fn leaf_pairs(
        &self,
        a: u32,
        b: u32,
        keep: &(impl Fn(u32, u32, &Aabb) -> bool + Sync),
        g: &mut Gather,
    ) {
        let tree = &self.tree;
        let is_marked = |f: u32| self.marked.is_empty() || self.marked[f as usize];
        let same_group = |s: u32, t: u32| {
            !self.group.is_empty() && self.group[s as usize] == self.group[t as usize]
        };
        let (na, nb) = (&tree.nodes[a as usize], &tree.nodes[b as usize]);
        for i in tree.leaf(na) {
            let others = if a == b {
                i + 1..tree.leaf(nb).end
            } else {
                tree.leaf(nb)
            };
            for j in others {
                let (s, t) = (tree.order[i], tree.order[j]);
                if s == t
                    || !tree.boxes[i].overlaps(&tree.boxes[j])
                    || !(is_marked(s) || is_marked(t))
                    || same_group(s, t)
                {
                    continue;
                }
                g.counts.piece_pairs += 1;
                let (lo, hi) = (s.min(t), s.max(t));
                if keep(lo, hi, &tree.boxes[i].meet(&tree.boxes[j]).to_aabb()) {
                    g.counts.kept += 1;
                    g.batch.push([lo, hi]);
                }
            }
        }
    }

    /// Panics when the tree is inconsistent with `mesh`: for tests. Every piece box lies in
    /// its triangle's box (widened by the clipping margin), and every triangle not skipped has
    /// a piece.
    pub fn sanity_check(&self, mesh: &Mesh, skip: &[bool]) {
        let mut seen = vec![false; mesh.triangles.len()];
        for (slot, &t) in self.tree.order.iter().enumerate() {
            assert!(!skip[t as usize], "skipped triangle {t} has a piece");
            seen[t as usize] = true;
            let whole = triangle_box(mesh, t as usize);
            let pad = 1e-6 * (1.0 + whole.max.abs().max(whole.min.abs()).max_element());
            let piece = self.tree.boxes[slot].to_aabb();
            assert!((piece.min - whole.min).min_element() >= -pad);
            assert!((whole.max - piece.max).min_element() >= -pad);
        }
        for (t, s) in seen.iter().enumerate() {
            assert!(*s || skip[t], "triangle {t} has no piece");
        }
    }
}

/// Per node of `tree`, whether a triangle with `marked` set lies below it (all true when
/// `marked` is empty). Children follow their parents in the node array, so one backward pass
/// suffices.
fn marks_below(tree: &Bvh, marked: &[bool]) -> Vec<bool> {
    let mut below = vec![marked.is_empty(); tree.nodes.len()];
    if marked.is_empty() {
        return below;
    }
    for n in (0..tree.nodes.len()).rev() {
        let node: &Node = &tree.nodes[n];
        below[n] = if node.is_leaf() {
            tree.leaf(node)
                .any(|slot| marked[tree.order[slot] as usize])
        } else {
            below[n + 1] || below[node.first as usize]
        };
    }
    below
}

/// Per node of `tree`, the group of every triangle below it, or [`MIXED`] (one backward pass,
/// as in [`marks_below`]).
fn groups_below(tree: &Bvh, group: &[u32]) -> Vec<u32> {
    let mut below = vec![MIXED; tree.nodes.len()];
    for n in (0..tree.nodes.len()).rev() {
        let node: &Node = &tree.nodes[n];
        below[n] = if node.is_leaf() {
            let mut of = tree.leaf(node).map(|slot| group[tree.order[slot] as usize]);
            let first = of.next().unwrap_or(MIXED);
            if of.all(|g| g == first) { first } else { MIXED }
        } else {
            let (l, r) = (below[n + 1], below[node.first as usize]);
            if l == r { l } else { MIXED }
        };
    }
    below
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn a_diagonal_sliver_is_cut_into_tight_pieces_that_cover_it() {
        let t = [
            Vec3::ZERO,
            Vec3::new(20.0, 20.0, 0.0),
            Vec3::new(20.0, 20.02, 0.0),
        ];
        let mut out = Vec::new();
        pieces(t, 0.0, &SplitOptions::DEFAULT, &mut out);
        assert_eq!(out.len(), 64);
        let area: f64 = out
            .iter()
            .map(|b| (b.max[0] - b.min[0]) as f64 * (b.max[1] - b.min[1]) as f64)
            .sum();
        // The whole box is 400 mm²; the pieces cover the sliver with about 400 / 64 · 2.
        assert!(area < 20.0, "{area}");
        // Points along the sliver are in some piece.
        for k in 0..=100 {
            let p = t[0] + (t[1] - t[0]) * (k as f64 / 100.0);
            let inside = out
                .iter()
                .any(|b| b.to_aabb().overlaps(&Aabb { min: p, max: p }));
            assert!(inside, "{p}");
        }
        // An axis-aligned sliver keeps its box.
        out.clear();
        pieces(
            [
                Vec3::ZERO,
                Vec3::new(0.0, 0.0, 20.0),
                Vec3::new(0.01, 0.0, 20.0),
            ],
            0.0,
            &SplitOptions::DEFAULT,
            &mut out,
        );
        assert_eq!(out.len(), 1);
    }

    #[test]
    fn the_separating_axis_test_parts_only_what_is_apart() {
        let t = [
            Vec3::ZERO,
            Vec3::new(10.0, 0.0, 10.0),
            Vec3::new(0.0, 10.0, 10.0),
        ];
        // The triangle's plane passes far from the box's corner (0, 10, 0) region.
        let far = Aabb {
            min: Vec3::new(8.0, 8.0, 0.0),
            max: Vec3::new(9.0, 9.0, 1.0),
        };
        assert!(!triangle_may_meet_box(t, &far));
        let on = Aabb {
            min: Vec3::new(1.0, 1.0, 1.5),
            max: Vec3::new(2.0, 2.0, 2.5),
        };
        assert!(triangle_may_meet_box(t, &on));
        // Touching a corner of the box counts.
        let corner = Aabb {
            min: Vec3::new(-1.0, -1.0, -1.0),
            max: Vec3::ZERO,
        };
        assert!(triangle_may_meet_box(t, &corner));
    }

    #[test]
    fn marks_limit_the_search_to_pairs_with_a_marked_member() {
        let mesh = primitives::subdivide(&primitives::cylinder(2.0, 6.0, 64, 1), 1);
        let skip = vec![false; mesh.triangles.len()];
        let all = SplitBvh::new(&mesh, &skip, None, &SplitOptions::DEFAULT);
        all.sanity_check(&mesh, &skip);
        let every = all.search(|_, _, _| true, |_, _| true).pairs;
        let mut marked = vec![false; mesh.triangles.len()];
        marked[5] = true;
        marked[300] = true;
        let some = SplitBvh::new(&mesh, &skip, Some(&marked), &SplitOptions::DEFAULT);
        let want: Vec<[u32; 2]> = every
            .iter()
            .copied()
            .filter(|&[a, b]| marked[a as usize] || marked[b as usize])
            .collect();
        assert!(!want.is_empty());
        assert_eq!(some.search(|_, _, _| true, |_, _| true).pairs, want);
    }
}
