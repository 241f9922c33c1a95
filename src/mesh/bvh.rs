//! A bounding volume hierarchy over the triangles of a mesh.
//!
//! [`Bvh::new`] sorts the triangles along a Morton (Z-order) curve of their centroids and cuts
//! the sorted list where the highest bit of the code changes, which splits every node at the
//! spatial median of its cell along x, y and z in turn (the linear BVH of Lauterbach et al.).
//! Nodes are stored flat, in depth-first order: a node's left child follows it and it records
//! where its right child is. Leaves hold up to [`LEAF_SIZE`] triangles, each with its own box.
//!
//! The queries:
//!
//! - [`Bvh::closest_point`]: the point of the mesh nearest to a point, with its face and
//!   barycentric coordinates (branch and bound, nearer child first);
//! - [`Bvh::overlapping_pairs`] and [`Bvh::overlapping_pairs_where`]: every pair of triangles
//!   whose boxes overlap, found by a simultaneous descent of the tree against itself, in
//!   parallel;
//! - [`Bvh::faces_in_box`] and [`Bvh::for_each_in_box`]: the triangles whose boxes meet a box;
//! - [`Bvh::for_each_on_ray`]: the triangles whose boxes a segment meets (slab tests).
//!
//! The tree stores boxes, not geometry: every query that needs triangles takes the same mesh
//! that built the tree.
//!
//! # References
//!
//! - C. Lauterbach, M. Garland, S. Sengupta, D. Luebke, D. Manocha, "Fast BVH Construction on
//!   GPUs", Computer Graphics Forum 28(2), 2009 (the linear BVH from Morton codes).
//! - C. Ericson, *Real-Time Collision Detection*, Morgan Kaufmann 2005, §5.1.5 (the closest
//!   point on a triangle by its Voronoi regions) and §6.5 (tree-against-tree descent).
//!
//! # Complexity
//!
//! Building sorts `F` codes, `O(F log F)` with a parallel sort, then cuts them in `O(F)`. A
//! closest-point query visits `O(log F)` nodes for a point near a well-shaped mesh. The pair
//! search costs `O(F + K)` on a mesh whose triangles are small against the model, for `K`
//! overlapping pairs. Memory: about `50 F` bytes (the nodes and a box per triangle).
//!
//! Boxes are stored in `f32`, rounded outward, so every query is conservative: box queries and
//! box pairs may include triangles whose exact boxes miss by a relative 1e-7 or so, never the
//! reverse, and closest-point answers are exact.

pub mod split;

use super::{Aabb, Mesh, Vec3};
use rayon::prelude::*;

/// The most triangles a leaf holds.
pub const LEAF_SIZE: usize = 4;

/// A box in `f32`, rounded outward from the `f64` box it stands for: half the memory, and
/// overlap and distance tests that can only err towards "maybe".
#[derive(Clone, Copy, Debug, PartialEq)]
struct Box32 {
    min: [f32; 3],
    max: [f32; 3],
}

/// The largest `f32` at most `x`.
fn round_down(x: f64) -> f32 {
    let y = x as f32;
    if y as f64 > x { y.next_down() } else { y }
}

/// The smallest `f32` at least `x`.
fn round_up(x: f64) -> f32 {
    let y = x as f32;
    if (y as f64) < x { y.next_up() } else { y }
}

impl Box32 {
    const EMPTY: Box32 = Box32 {
        min: [f32::INFINITY; 3],
        max: [f32::NEG_INFINITY; 3],
    };

    fn around(b: &Aabb) -> Box32 {
        Box32 {
            min: b.min.to_array().map(round_down),
            max: b.max.to_array().map(round_up),
        }
    }

    fn to_aabb(self) -> Aabb {
        Aabb {
            min: Vec3::from_array(self.min.map(f64::from)),
            max: Vec3::from_array(self.max.map(f64::from)),
        }
    }

    fn union(self, o: Box32) -> Box32 {
        Box32 {
            min: [0, 1, 2].map(|i| self.min[i].min(o.min[i])),
            max: [0, 1, 2].map(|i| self.max[i].max(o.max[i])),
        }
    }

    /// The box where two overlapping boxes overlap.
    fn meet(&self, o: &Box32) -> Box32 {
        Box32 {
            min: [0, 1, 2].map(|i| self.min[i].max(o.min[i])),
            max: [0, 1, 2].map(|i| self.max[i].min(o.max[i])),
        }
    }

    #[inline]
    fn overlaps(&self, o: &Box32) -> bool {
        self.min[0] <= o.max[0]
            && o.min[0] <= self.max[0]
            && self.min[1] <= o.max[1]
            && o.min[1] <= self.max[1]
            && self.min[2] <= o.max[2]
            && o.min[2] <= self.max[2]
    }

    fn contains(&self, o: &Box32) -> bool {
        (0..3).all(|i| self.min[i] <= o.min[i] && o.max[i] <= self.max[i])
    }

    fn size(&self) -> f32 {
        (0..3).map(|i| self.max[i] - self.min[i]).sum()
    }
}

/// A node of the flattened tree.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    bounds: Box32,
    /// For a leaf, the first slot of its triangles in `order`; for an inner node, the index of
    /// its right child (its left child is the next node).
    first: u32,
    /// How many triangles a leaf holds; 0 for an inner node.
    count: u32,
}

impl Node {
    fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// A bounding volume hierarchy over the triangles of one mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangle indices in leaf order.
    order: Vec<u32>,
    /// The box of triangle `order[i]`, at `i`.
    boxes: Vec<Box32>,
}

/// The point of a mesh nearest to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// The face the point lies on (the lowest index among equally near faces is not promised).
    pub face: u32,
    /// The point.
    pub point: Vec3,
    /// The weights of the face's three corners that give `point`; they sum to 1.
    pub barycentric: Vec3,
    /// The distance from the query point.
    pub distance: f64,
}

/// Spreads the low 21 bits of `x` to every third bit.
fn spread_bits(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// The 63-bit Morton code of a point in the box `frame`.
fn morton(p: Vec3, frame: &Aabb) -> u64 {
    let extent = (frame.max - frame.min).max(Vec3::splat(f64::MIN_POSITIVE));
    let q = ((p - frame.min) / extent * 2_097_151.0).clamp(Vec3::ZERO, Vec3::splat(2_097_151.0));
    spread_bits(q.x as u64) << 2 | spread_bits(q.y as u64) << 1 | spread_bits(q.z as u64)
}

/// The box of a triangle.
fn triangle_box(mesh: &Mesh, t: usize) -> Aabb {
    let [a, b, c] = mesh.corners(t);
    Aabb {
        min: a.min(b).min(c),
        max: a.max(b).max(c),
    }
}

/// The squared distance from `p` to the box (0 inside).
fn box_distance_squared(b: &Box32, p: Vec3) -> f64 {
    let b = b.to_aabb();
    let d = (b.min - p).max(p - b.max).max(Vec3::ZERO);
    d.length_squared()
}

/// The closest point to `p` on the triangle `abc` and its barycentric coordinates, by the
/// Voronoi regions of the corners, the sides and the face. A degenerate triangle is treated as
/// its longest side.
pub fn closest_point_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, Vec3) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Vec3::X);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Vec3::Y);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 && d1 - d3 > 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, Vec3::new(1.0 - v, v, 0.0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Vec3::Z);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 && d2 - d6 > 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, Vec3::new(1.0 - w, 0.0, w));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 && (d4 - d3) + (d5 - d6) > 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), Vec3::new(0.0, 1.0 - w, w));
    }
    let denom = va + vb + vc;
    if denom > 0.0 && denom.is_finite() {
        let v = vb / denom;
        let w = vc / denom;
        return (a + v * ab + w * ac, Vec3::new(1.0 - v - w, v, w));
    }
    // A degenerate (collinear) triangle: the nearest of its sides.
    let sides = [(a, b, 0usize, 1usize), (b, c, 1, 2), (c, a, 2, 0)];
    let mut best = (a, Vec3::X, f64::INFINITY);
    for (s, e, i, j) in sides {
        let d = e - s;
        let len2 = d.length_squared();
        let t = if len2 > 0.0 {
            ((p - s).dot(d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = s + t * d;
        let dist = (p - q).length_squared();
        if dist < best.2 {
            let mut bary = Vec3::ZERO;
            bary[i] = 1.0 - t;
            bary[j] += t;
            best = (q, bary, dist);
        }
    }
    (best.0, best.1)
}

/// Builds the subtree over `codes` into `nodes` (depth-first, with right-child indices
/// relative to the start of `nodes`), and returns its box.
fn build_serial(
    keys: &[u64],
    index_bits: u32,
    offset: usize,
    boxes: &[Box32],
    nodes: &mut Vec<Node>,
) -> Box32 {
    let me = nodes.len();
    if keys.len() <= LEAF_SIZE {
        let bounds = boxes.iter().fold(Box32::EMPTY, |acc, b| acc.union(*b));
        nodes.push(Node {
            bounds,
            first: offset as u32,
            count: keys.len() as u32,
        });
        return bounds;
    }
    nodes.push(Node {
        bounds: Box32::EMPTY,
        first: 0,
        count: 0,
    });
    let mid = split_at(keys, index_bits);
    let left = build_serial(&keys[..mid], index_bits, offset, &boxes[..mid], nodes);
    nodes[me].first = nodes.len() as u32;
    let right = build_serial(&keys[mid..], index_bits, offset + mid, &boxes[mid..], nodes);
    let bounds = left.union(right);
    nodes[me].bounds = bounds;
    bounds
}

/// Where to cut a sorted run of keys: at the highest bit where their codes differ, or in the
/// middle when the codes are all equal.
fn split_at(keys: &[u64], index_bits: u32) -> usize {
    let (first, last) = (keys[0], keys[keys.len() - 1]);
    let differ = first ^ last;
    if differ >> index_bits == 0 {
        keys.len() / 2
    } else {
        let bit = 63 - differ.leading_zeros();
        keys.partition_point(|&k| k >> bit & 1 == 0)
    }
}

impl Bvh {
    /// Builds the hierarchy over the triangles of `mesh`.
    pub fn new(mesh: &Mesh) -> Bvh {
        let boxes: Vec<Box32> = (0..mesh.triangles.len())
            .into_par_iter()
            .map(|t| Box32::around(&triangle_box(mesh, t)))
            .collect();
        Bvh::over_items(None, boxes)
    }

    /// Builds the hierarchy over items with the boxes `boxes`: item `i` stands for the
    /// triangle `ids[i]`, or for triangle `i` when `ids` is `None`.
    fn over_items(ids: Option<Vec<u32>>, boxes: Vec<Box32>) -> Bvh {
        let items = boxes.len();
        if items == 0 {
            return Bvh::default();
        }
        let centre = |b: &Box32| {
            let b = b.to_aabb();
            0.5 * (b.min + b.max)
        };
        let frame = boxes
            .par_iter()
            .map(|b| Aabb::EMPTY.grow(centre(b)))
            .reduce(|| Aabb::EMPTY, Aabb::union);
        // One u64 per item: the Morton code's top bits, then the item's index.
        let index_bits = (usize::BITS - (items - 1).leading_zeros()).max(1);
        let mut keys: Vec<u64> = boxes
            .par_iter()
            .enumerate()
            .map(|(i, b)| morton(centre(b), &frame) >> (index_bits - 1) << index_bits | i as u64)
            .collect();
        keys.par_sort_unstable();
        let mask = (1u64 << index_bits) - 1;
        let slot_item = |k: &u64| (k & mask) as usize;
        let order: Vec<u32> = match &ids {
            Some(ids) => keys.par_iter().map(|k| ids[slot_item(k)]).collect(),
            None => keys.par_iter().map(|k| slot_item(k) as u32).collect(),
        };
        drop(ids);
        let boxes: Vec<Box32> = keys.par_iter().map(|k| boxes[slot_item(k)]).collect();
        // One allocation for all nodes (there are fewer than 2 F / LEAF_SIZE · 2 in practice;
        // untouched capacity costs nothing).
        let mut nodes = Vec::with_capacity(items);
        build_serial(&keys, index_bits, 0, &boxes, &mut nodes);
        Bvh {
            nodes,
            order,
            boxes,
        }
    }

    /// The number of triangles in the tree.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether the tree holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// A box around every triangle, rounded outward to `f32` (empty for an empty mesh).
    pub fn bounds(&self) -> Aabb {
        self.nodes
            .first()
            .map_or(Aabb::EMPTY, |n| n.bounds.to_aabb())
    }

    /// The slots of a leaf's triangles in `order` and `boxes`.
    fn leaf(&self, node: &Node) -> std::ops::Range<usize> {
        node.first as usize..(node.first + node.count) as usize
    }

    /// The point of `mesh` nearest to `p`, or `None` for a mesh without triangles. `mesh` must
    /// be the mesh the tree was built from.
    pub fn closest_point(&self, mesh: &Mesh, p: Vec3) -> Option<ClosestPoint> {
        self.closest_point_within(mesh, p, f64::INFINITY)
    }

    /// The point of `mesh` nearest to `p` if it is at most `max_distance` away.
    pub fn closest_point_within(
        &self,
        mesh: &Mesh,
        p: Vec3,
        max_distance: f64,
    ) -> Option<ClosestPoint> {
        debug_assert_eq!(
            self.len(),
            mesh.triangles.len(),
            "the tree was built from another mesh"
        );
        let root = self.nodes.first()?;
        let mut best: Option<ClosestPoint> = None;
        let mut best2 = max_distance * max_distance;
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        let d0 = box_distance_squared(&root.bounds, p);
        if d0 > best2 {
            return None;
        }
        stack.push((0, d0));
        while let Some((n, d)) = stack.pop() {
            if d > best2 {
                continue;
            }
            let node = &self.nodes[n as usize];
            if node.is_leaf() {
                for slot in self.leaf(node) {
                    if box_distance_squared(&self.boxes[slot], p) > best2 {
                        continue;
                    }
                    let face = self.order[slot];
                    let [a, b, c] = mesh.corners(face as usize);
                    let (q, bary) = closest_point_on_triangle(p, a, b, c);
                    let dist2 = (q - p).length_squared();
                    if dist2 <= best2 {
                        best2 = dist2;
                        best = Some(ClosestPoint {
                            face,
                            point: q,
                            barycentric: bary,
                            distance: dist2.sqrt(),
                        });
                    }
                }
            } else {
                let (l, r) = (n + 1, node.first);
                let dl = box_distance_squared(&self.nodes[l as usize].bounds, p);
                let dr = box_distance_squared(&self.nodes[r as usize].bounds, p);
                // Push the farther child first so the nearer one is searched first.
                let (near, far) = if dl <= dr {
                    ((l, dl), (r, dr))
                } else {
                    ((r, dr), (l, dl))
                };
                if far.1 <= best2 {
                    stack.push(far);
                }
                if near.1 <= best2 {
                    stack.push(near);
                }
            }
        }
        best
    }

    /// Calls `visit` with every triangle whose box meets `query`.
    pub fn for_each_in_box(&self, query: &Aabb, mut visit: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let query = &Box32::around(query);
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !node.bounds.overlaps(query) {
                continue;
            }
            if node.is_leaf() {
                for slot in self.leaf(node) {
                    if self.boxes[slot].overlaps(query) {
                        visit(self.order[slot]);
                    }
                }
            } else {
                stack.push(node.first);
                stack.push(n + 1);
            }
        }
    }

    /// Calls `visit` with every triangle whose box the segment `origin + t·dir`, `0 ≤ t ≤
    /// t_max`, meets (a slab test per box, conservative like the boxes). The caller tests the
    /// triangles themselves.
    pub fn for_each_on_ray(&self, origin: Vec3, dir: Vec3, t_max: f64, mut visit: impl FnMut(u32)) {
        // A zero component of `dir` gives infinite slab bounds; 0·∞ = NaN, which `min` and
        // `max` ignore, so a ray lying in a slab's plane counts as inside it.
        let inv = dir.recip();
        let meets = |b: &Box32| {
            let b = b.to_aabb();
            let (t0, t1) = ((b.min - origin) * inv, (b.max - origin) * inv);
            t0.min(t1).max_element().max(0.0) <= t0.max(t1).min_element().min(t_max)
        };
        let mut stack = if self.nodes.is_empty() {
            vec![]
        } else {
            vec![0u32]
        };
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !meets(&node.bounds) {
                continue;
            }
            if node.is_leaf() {
                for slot in self.leaf(node) {
                    if meets(&self.boxes[slot]) {
                        visit(self.order[slot]);
                    }
                }
            } else {
                stack.push(node.first);
                stack.push(n + 1);
            }
        }
    }

    /// The triangles whose boxes meet `query`, in increasing order.
    pub fn faces_in_box(&self, query: &Aabb) -> Vec<u32> {
        let mut faces = Vec::new();
        self.for_each_in_box(query, |f| faces.push(f));
        faces.sort_unstable();
        faces
    }

    /// Every pair of distinct triangles whose boxes overlap, as `[lower, higher]`, sorted.
    pub fn overlapping_pairs(&self) -> Vec<[u32; 2]> {
        self.overlapping_pairs_where(|_, _| true)
    }

    /// The pairs of distinct triangles whose boxes overlap and for which `keep(lower, higher)`
    /// holds, sorted. `keep` runs in parallel, once per overlapping pair.
    pub fn overlapping_pairs_where(&self, keep: impl Fn(u32, u32) -> bool + Sync) -> Vec<[u32; 2]> {
        let mut pairs = self.leaf_pair_search(
            |_, _| true,
            |a, b, found| self.leaf_pairs(a, b, &keep, found),
        );
        pairs.par_sort_unstable();
        pairs
    }

    /// A simultaneous descent of the tree against itself, in parallel: every pair of nodes
    /// `(a, b)` with overlapping boxes (or `a == b`) for which `enter(a, b)` holds is entered,
    /// and `leaves(a, b, found)` is called on each such pair of leaves. What the calls find is
    /// gathered, in no particular order.
    fn leaf_pair_search<T: Send>(
        &self,
        enter: impl Fn(u32, u32) -> bool + Sync,
        leaves: impl Fn(u32, u32, &mut Vec<T>) + Sync,
    ) -> Vec<T> {
        self.pair_tasks(&enter)
            .into_par_iter()
            .fold(Vec::new, |mut found, task| {
                self.descend(task, &enter, |a, b| leaves(a, b, &mut found));
                found
            })
            .reduce(Vec::new, |mut x, mut y| {
                x.append(&mut y);
                x
            })
    }

    /// The first levels of the descent of [`Bvh::leaf_pair_search`], breadth-first, until
    /// there are enough independent node pairs for the threads: the tasks that
    /// [`Bvh::descend`] finishes.
    fn pair_tasks(&self, enter: &(impl Fn(u32, u32) -> bool + Sync)) -> Vec<(u32, u32)> {
        if self.nodes.is_empty() || !enter(0, 0) {
            return Vec::new();
        }
        let target = 64 * rayon::current_num_threads();
        let mut tasks = vec![(0u32, 0u32)];
        let mut at_leaves = Vec::new();
        while !tasks.is_empty() && tasks.len() < target {
            let mut next = Vec::with_capacity(3 * tasks.len());
            for (a, b) in tasks {
                if !self.expand(a, b, &mut next) {
                    at_leaves.push((a, b));
                }
            }
            next.retain(|&(a, b)| enter(a, b));
            tasks = next;
        }
        tasks.extend(at_leaves);
        tasks
    }

    /// The descent below one task of [`Bvh::pair_tasks`], depth-first: `leaves(a, b)` on every
    /// pair of leaves reached through entered node pairs.
    fn descend(
        &self,
        task: (u32, u32),
        enter: &(impl Fn(u32, u32) -> bool + Sync),
        mut leaves: impl FnMut(u32, u32),
    ) {
        let mut stack = vec![task];
        while let Some((a, b)) = stack.pop() {
            let before = stack.len();
            if !self.expand(a, b, &mut stack) {
                leaves(a, b);
                continue;
            }
            let mut i = before;
            while i < stack.len() {
                if enter(stack[i].0, stack[i].1) {
                    i += 1;
                } else {
                    stack.swap_remove(i);
                }
            }
        }
    }

    /// Pushes the node pairs below `(a, b)` that may hold overlapping triangles, where `a == b`
    /// or their boxes overlap. Returns false, pushing nothing, when both are leaves (or
    /// `a == b` is a leaf).
    fn expand(&self, a: u32, b: u32, out: &mut Vec<(u32, u32)>) -> bool {
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        // Pairs of distinct nodes are pushed only when their boxes overlap.
        let mut push = |x: u32, y: u32| {
            if self.nodes[x as usize]
                .bounds
                .overlaps(&self.nodes[y as usize].bounds)
            {
                out.push((x, y));
            }
        };
        if a == b {
            if na.is_leaf() {
                return false;
            }
            let (l, r) = (a + 1, na.first);
            push(l, r);
            out.extend([(l, l), (r, r)]);
            return true;
        }
        let split_a = match (na.is_leaf(), nb.is_leaf()) {
            (true, true) => return false,
            (false, true) => true,
            (true, false) => false,
            (false, false) => na.bounds.size() >= nb.bounds.size(),
        };
        if split_a {
            push(a + 1, b);
            push(na.first, b);
        } else {
            push(a, b + 1);
            push(a, nb.first);
        }
        true
    }

    /// The overlapping triangle pairs between two leaves (or within one).
    fn leaf_pairs(
        &self,
        a: u32,
        b: u32,
        keep: &(impl Fn(u32, u32) -> bool + Sync),
        found: &mut Vec<[u32; 2]>,
    ) {
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        for i in self.leaf(na) {
            let others = if a == b {
                i + 1..self.leaf(nb).end
            } else {
                self.leaf(nb)
            };
            for j in others {
                if self.boxes[i].overlaps(&self.boxes[j]) {
                    let (s, t) = (self.order[i], self.order[j]);
                    let (lo, hi) = (s.min(t), s.max(t));
                    if keep(lo, hi) {
                        found.push([lo, hi]);
                    }
                }
            }
        }
    }

    /// Panics when the tree is inconsistent with `mesh`: for tests.
    pub fn sanity_check(&self, mesh: &Mesh) {
        assert_eq!(self.order.len(), mesh.triangles.len());
        let mut seen = vec![false; self.order.len()];
        for &t in &self.order {
            assert!(
                !std::mem::replace(&mut seen[t as usize], true),
                "triangle {t} twice"
            );
        }
        for (slot, &t) in self.order.iter().enumerate() {
            assert_eq!(
                self.boxes[slot],
                Box32::around(&triangle_box(mesh, t as usize))
            );
        }
        let mut covered = 0;
        for (n, node) in self.nodes.iter().enumerate() {
            if node.is_leaf() {
                assert!(node.count as usize <= LEAF_SIZE);
                for slot in self.leaf(node) {
                    assert!(node.bounds.contains(&self.boxes[slot]));
                }
                covered += node.count as usize;
            } else {
                let (l, r) = (n + 1, node.first as usize);
                assert!(l < r && r < self.nodes.len());
                assert!(node.bounds.contains(&self.nodes[l].bounds));
                assert!(node.bounds.contains(&self.nodes[r].bounds));
            }
        }
        assert_eq!(covered, self.order.len());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn morton_codes_interleave_x_highest() {
        let frame = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        assert_eq!(morton(Vec3::ZERO, &frame), 0);
        assert_eq!(
            morton(Vec3::new(1.0, 0.0, 0.0), &frame),
            0x4924_9249_2492_4924
        );
        assert_eq!(morton(Vec3::ONE, &frame), (1 << 63) - 1);
    }

    #[test]
    fn closest_point_on_a_triangle_in_each_region() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let cases = [
            (Vec3::new(0.2, 0.2, 1.0), Vec3::new(0.2, 0.2, 0.0)),
            (Vec3::new(-1.0, -1.0, 0.0), a),
            (Vec3::new(2.0, -0.5, 0.0), b),
            (Vec3::new(-0.1, 3.0, 0.0), c),
            (Vec3::new(0.5, -1.0, 0.0), Vec3::new(0.5, 0.0, 0.0)),
            (Vec3::new(-1.0, 0.5, 0.0), Vec3::new(0.0, 0.5, 0.0)),
            (Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.5, 0.5, 0.0)),
        ];
        for (p, want) in cases {
            let (q, bary) = closest_point_on_triangle(p, a, b, c);
            assert!((q - want).length() < 1e-12, "{p} -> {q}, want {want}");
            assert!((bary.x * a + bary.y * b + bary.z * c - q).length() < 1e-12);
            assert!((bary.x + bary.y + bary.z - 1.0).abs() < 1e-12);
        }
        // A degenerate triangle is its longest side.
        let (q, bary) =
            closest_point_on_triangle(Vec3::new(0.5, 1.0, 0.0), a, Vec3::X, 2.0 * Vec3::X);
        assert!((q - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-12);
        assert!((bary.x + bary.y + bary.z - 1.0).abs() < 1e-12);
    }

    #[test]
    fn sphere_tree_is_sound_and_finds_the_surface() {
        let mesh = primitives::uv_sphere(2.0, 40, 80);
        let bvh = Bvh::new(&mesh);
        bvh.sanity_check(&mesh);
        assert_eq!(bvh.len(), mesh.triangles.len());
        let hit = bvh
            .closest_point(&mesh, Vec3::new(0.0, 0.0, 10.0))
            .expect("a hit");
        assert!((hit.distance - 8.0).abs() < 1e-9);
        assert!(mesh.triangles[hit.face as usize].contains(&0));
        let inside = bvh
            .closest_point(&mesh, Vec3::new(0.3, -0.2, 0.1))
            .expect("a hit");
        assert!(inside.distance > 1.5 && inside.distance < 1.7);
        assert!(
            bvh.closest_point_within(&mesh, Vec3::splat(10.0), 1.0)
                .is_none()
        );
        let empty = Mesh::default();
        assert!(Bvh::new(&empty).closest_point(&empty, Vec3::ZERO).is_none());
    }

    #[test]
    fn cube_box_pairs_are_every_pair_sharing_a_box_point() {
        let mesh = primitives::cube(1.0);
        let bvh = Bvh::new(&mesh);
        bvh.sanity_check(&mesh);
        // The boxes of the cube's triangles are its faces' squares; every two squares of a
        // cube touch except opposite ones: 66 pairs minus 3 · 4 opposite pairs.
        assert_eq!(bvh.overlapping_pairs().len(), 66 - 12);
        let bottom = Aabb {
            min: Vec3::new(0.2, 0.2, -0.1),
            max: Vec3::new(0.8, 0.8, 0.1),
        };
        assert_eq!(bvh.faces_in_box(&bottom), [0, 1]);
    }
}
