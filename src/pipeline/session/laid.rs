//! Each unit's outline laid at its true size, kept with its chart between suggestions, so that
//! an edit that leaves a unit where it was does not unfold its surroundings again.
//!
//! Laying a unit at its true size (`true_size::lay_one`) reads the chart and the mesh around
//! it (fixed for one chart: a [`LaidCache`] lives in that chart's
//! [`ChartLookup`](crate::pipeline::surface::ChartLookup)), the unit's centre in the chart,
//! and its polygons placed around that centre (which are its shape turned and scaled). So the
//! key of a unit is its centre and every point of its polygons, bit for bit: a hit returns
//! exactly what laying it again would, whatever moved elsewhere in the pattern.
//!
//! # Steps, per call of [`lay`]
//!
//! 1. Each unit's key is made, and looked up in the cache (under its lock, once for all).
//! 2. The units not found are laid in parallel by `true_size::lay_one`, as
//!    `true_size::lay` lays them.
//! 3. They are kept, and every unit's entry is marked with this call's number; entries not
//!    used by the last [`GENERATIONS_KEPT`] calls leave, so the cache holds at most that many
//!    patterns' units.
//!
//! What does not hit: a unit that moved, even slightly (its map is unfolded from its new
//! centre; the pattern moved as a whole by a moved demonstrated unit moves every generated
//! unit), or that turned or changed size or shape.
//!
//! # Complexity
//! O(u·s) to key and find u units of s outline points, plus `true_size::lay_one` for each
//! unit not found. Memory: the laid polygons of at most [`GENERATIONS_KEPT`] patterns.
//!
//! # Errors
//! None: a unit whose surroundings cannot be unfolded keeps the chart's polygons, as in
//! `true_size::lay`, and that outcome is kept too.

use crate::pattern::Layout;
use crate::pipeline::true_size::{self, Surroundings};
use crate::shape::PolygonWithHoles;
use glam::DVec2;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use std::sync::Mutex;

/// How many calls of [`lay`] an entry outlives its last use by. Default of the cache: 4 (an
/// edit and its undo, and a plan-only suggestion followed by one with the geometry, all find
/// their units).
pub const GENERATIONS_KEPT: u64 = 4;

/// The laid units of one chart; see the [module documentation](self).
#[derive(Default)]
pub struct LaidCache {
    kept: Mutex<Kept>,
}

#[derive(Default)]
struct Kept {
    entries: FxHashMap<Vec<u64>, Entry>,
    /// The number of the current call.
    generation: u64,
    hits: usize,
    misses: usize,
    /// The last call's units found and laid.
    last: (usize, usize),
}

/// One unit's laid polygons, or `None` where its surroundings could not be unfolded.
struct Entry {
    laid: Option<Vec<PolygonWithHoles>>,
    used: u64,
}

/// A unit's key: its centre and every point of its polygons, as bits, with the lengths of
/// their rings between them (so that two different splits of the same points differ).
fn key(center: DVec2, polys: &[PolygonWithHoles]) -> Vec<u64> {
    let points: usize = (polys.iter())
        .map(|p| p.outer.len() + p.holes.iter().map(Vec::len).sum::<usize>())
        .sum();
    let mut key = Vec::with_capacity(3 + 2 * points + 2 * polys.len());
    key.extend([center.x.to_bits(), center.y.to_bits(), polys.len() as u64]);
    let ring = |key: &mut Vec<u64>, r: &[DVec2]| {
        key.push(r.len() as u64);
        key.extend(r.iter().flat_map(|q| [q.x.to_bits(), q.y.to_bits()]));
    };
    for p in polys {
        ring(&mut key, &p.outer);
        for h in &p.holes {
            ring(&mut key, h);
        }
        // The hole count closes the polygon, so that rings cannot shift between polygons.
        key.push(p.holes.len() as u64);
    }
    key
}

impl LaidCache {
    /// How many units were found here rather than laid, over the cache's life.
    pub fn hits(&self) -> usize {
        self.lock().hits
    }

    /// How many units were laid, over the cache's life.
    pub fn misses(&self) -> usize {
        self.lock().misses
    }

    /// How many units the last call of [`lay`] found here, and how many it laid.
    pub fn last_call(&self) -> (usize, usize) {
        self.lock().last
    }

    /// How many units are kept.
    pub fn len(&self) -> usize {
        self.lock().entries.len()
    }

    /// Whether no unit is kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Kept> {
        // A panic while the lock was held left at worst an entry half-counted, never one
        // half-written (entries are inserted whole): the cache stays usable.
        self.kept
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// What `true_size::lay` returns for `layout` and `outlines`, taking the units `cache` holds
/// from it and keeping the others there; without a cache, `true_size::lay` itself.
pub fn lay(
    around: Surroundings,
    layout: &Layout,
    outlines: Vec<Vec<PolygonWithHoles>>,
    cache: Option<&LaidCache>,
) -> (Vec<Vec<PolygonWithHoles>>, usize) {
    let Some(cache) = cache else {
        return true_size::lay(around, layout, outlines);
    };
    let centers: Vec<DVec2> = layout.placements.iter().map(|p| p.center).collect();
    let keys: Vec<Vec<u64>> = (centers.par_iter())
        .zip(outlines.par_iter())
        .map(|(&c, polys)| key(c, polys))
        .collect();
    let found: Vec<Option<Option<Vec<PolygonWithHoles>>>> = {
        let mut kept = cache.lock();
        kept.generation += 1;
        let generation = kept.generation;
        let found: Vec<_> = (keys.iter())
            .map(|k| {
                kept.entries.get_mut(k).map(|e| {
                    e.used = generation;
                    e.laid.clone()
                })
            })
            .collect();
        kept.hits += found.iter().filter(|f| f.is_some()).count();
        found
    };
    // Per unit, its laid polygons (or `None`: the chart's), and whether it was laid now.
    let results: Vec<(Option<Vec<PolygonWithHoles>>, bool)> = (found.into_par_iter())
        .zip(centers.par_iter())
        .zip(outlines.par_iter())
        .map(|((found, &c), polys)| match found {
            Some(kept) => (kept, false),
            None => (true_size::lay_one(around, c, polys), true),
        })
        .collect();
    {
        let mut kept = cache.lock();
        let generation = kept.generation;
        for (key, (laid, _)) in keys.into_iter().zip(&results).filter(|(_, (_, new))| *new) {
            kept.misses += 1;
            let laid = laid.clone();
            kept.entries.insert(
                key,
                Entry {
                    laid,
                    used: generation,
                },
            );
        }
        kept.entries
            .retain(|_, e| e.used + GENERATIONS_KEPT > generation);
        let laid = results.iter().filter(|(_, new)| *new).count();
        kept.last = (results.len() - laid, laid);
    }
    let unlaid = results.iter().filter(|(laid, _)| laid.is_none()).count();
    let out = (results.into_iter().zip(outlines))
        .map(|((laid, _), polys)| laid.unwrap_or(polys))
        .collect();
    (out, unlaid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::adjacency::Adjacency;
    use crate::param::{Chart, ChartOptions, chart};
    use crate::pattern::{Demonstrated, PatternInput, PatternOptions};
    use crate::pipeline::surface::ChartLookup;
    use crate::vocab::{Edge, Pattern};

    /// The side of a capped cylinder (r 10, h 30), charted with its period, and a grid of
    /// circles on it.
    struct Side {
        mesh: crate::mesh::Mesh,
        adjacency: Adjacency,
        chart: Chart,
        lookup: ChartLookup,
        shape: Vec<PolygonWithHoles>,
    }

    impl Side {
        fn new() -> Side {
            let mesh = crate::mesh::primitives::cylinder(10.0, 30.0, 64, 24);
            let side: Vec<u32> = (0..mesh.triangles.len() as u32)
                .filter(|&f| mesh.face_cross(f as usize).normalize().z.abs() < 0.1)
                .collect();
            let chart = chart(&mesh, &side, &ChartOptions::DEFAULT).unwrap();
            let lookup = ChartLookup::keeping_units(&chart, mesh.triangles.len());
            Side {
                adjacency: Adjacency::new(&mesh),
                shape: vec![PolygonWithHoles::new(crate::shape::circle(1.5, 0.01))],
                mesh,
                chart,
                lookup,
            }
        }

        fn around(&self) -> Surroundings<'_> {
            Surroundings {
                mesh: &self.mesh,
                adjacency: &self.adjacency,
                chart: &self.chart,
                index: &self.lookup.index,
                locator: &self.lookup.locator,
            }
        }

        /// The grid from a first unit `uv0` from a point near the chart's middle, with steps
        /// 4 and 4.5 mm.
        fn grid(&self, uv0: DVec2) -> Layout {
            let unit = |uv| Demonstrated {
                uv,
                rotation: 0.0,
                scale: 1.0,
            };
            let (along, across) = (DVec2::new(4.0, 0.0), DVec2::new(0.0, 4.5));
            let corners = self.chart.corner_uv.iter().flatten();
            let lo = corners.clone().fold(DVec2::INFINITY, |a, &b| a.min(b));
            let hi = corners.fold(DVec2::NEG_INFINITY, |a, &b| a.max(b));
            let start = (lo + hi) / 2.0 - DVec2::new(6.0, 4.5) + uv0;
            let demonstrated = [unit(start), unit(start + along), unit(start + across)];
            crate::pattern::infer(&PatternInput {
                pattern: Pattern::Grid,
                count: Some(crate::hints::Count::Grid(4, 3)),
                edge: Edge::Whole,
                demonstrated: &demonstrated,
                stroke: None,
                first_axis: DVec2::X,
                shape: &self.shape,
                mesh: &self.mesh,
                chart: &self.chart,
                seed: 1,
                options: PatternOptions::DEFAULT,
            })
            .unwrap()
        }

        /// `true_size::lay`'s answer and the cached one, which must be the same.
        fn both(&self, layout: &Layout) -> (Vec<Vec<PolygonWithHoles>>, usize) {
            let outlines = crate::pattern::outlines(layout, &self.shape);
            let fresh = true_size::lay(self.around(), layout, outlines.clone());
            let cached = lay(self.around(), layout, outlines, self.lookup.laid.as_ref());
            assert_eq!(fresh, cached, "the cache answers what laying again would");
            cached
        }
    }

    fn cache(side: &Side) -> &LaidCache {
        side.lookup
            .laid
            .as_ref()
            .expect("a session's lookup keeps units")
    }

    #[test]
    fn kept_units_are_exactly_the_laid_ones_and_a_moved_unit_alone_is_laid_again() {
        let side = Side::new();
        let layout = side.grid(DVec2::ZERO);
        let n = layout.placements.len();
        assert_eq!(n, 12, "a 4 × 3 grid");
        let (laid, unlaid) = side.both(&layout);
        assert_eq!(unlaid, 0, "a cylinder's side unfolds");
        assert!(laid.iter().all(|polys| !polys.is_empty()));
        assert_eq!(cache(&side).last_call(), (0, n));
        // The same pattern again (a deeper bump, say): every unit is found.
        side.both(&layout);
        assert_eq!(cache(&side).last_call(), (n, 0));
        // One generated unit moved (a unit of the pattern edited by hand): it alone is laid.
        let mut moved = layout.clone();
        moved.placements[7].center += DVec2::new(0.25, -0.1);
        side.both(&moved);
        assert_eq!(cache(&side).last_call(), (n - 1, 1));
        // One turned: laid again too (its polygon is another).
        let mut turned = moved.clone();
        turned.placements[3].rotation += 15.0;
        side.both(&turned);
        assert_eq!(cache(&side).last_call(), (n - 1, 1));
        assert_eq!(
            (cache(&side).hits(), cache(&side).misses()),
            (3 * n - 2, n + 2)
        );
    }

    #[test]
    fn units_unused_for_the_kept_generations_leave() {
        let side = Side::new();
        let first = side.grid(DVec2::ZERO);
        let n = first.placements.len();
        side.both(&first);
        // Patterns moved as a whole: no unit is shared, each is laid.
        for k in 1..GENERATIONS_KEPT {
            side.both(&side.grid(DVec2::new(0.3 * k as f64, 0.0)));
            assert_eq!(cache(&side).last_call(), (0, n));
        }
        assert_eq!(cache(&side).len(), GENERATIONS_KEPT as usize * n);
        // The first is still kept (used GENERATIONS_KEPT − 1 calls ago)...
        side.both(&first);
        assert_eq!(cache(&side).last_call(), (n, 0));
        // ...and after GENERATIONS_KEPT calls without it, it has left.
        for k in 1..=GENERATIONS_KEPT {
            side.both(&side.grid(DVec2::new(0.0, 0.2 * k as f64)));
        }
        assert_eq!(cache(&side).len(), GENERATIONS_KEPT as usize * n);
        side.both(&first);
        assert_eq!(cache(&side).last_call(), (0, n));
    }
}
