//! What an editing session keeps between suggestions: the charts of recent regions with their
//! lookups, and recent regions by the inputs that decide them.
//!
//! Method: each cache is a short list, most recently used last (`Kept`), searched by an
//! exact key; a hit moves the entry to the end, a miss makes the value and drops the least
//! recently used entry beyond its capacity. Keys compare floating-point inputs bit for bit,
//! so a hit returns exactly what making the value again would.
//!
//! - [`ChartCache`]: a region's chart, keyed by its faces and the first demonstrated point
//!   (which places the chart's cut), with the chart's [`ChartLookup`]: the face-to-entry index
//!   and the UV grid that placing units and drawing them locate points in, the pattern's domain
//!   (built at the first pattern in the chart, `pattern::domain::KeptDomain`), and the units
//!   laid at their true size ([`super::laid`]).
//! - [`RegionCache`]: a region's faces and report, keyed by the hints' region value and the
//!   inputs of its method (`plan::select::region_key`): moving the third unit of a
//!   `smooth` region, or changing the unit's depth, finds the region kept.
//!
//! # Complexity
//! A lookup compares the key with at most [`CHARTS_KEPT`] (or [`REGIONS_KEPT`]) keys, O(r)
//! each for a region of r faces; a hit copies the value, O(r).
//!
//! # Errors
//! A value that cannot be made is not kept; its error is returned.

use crate::param::{Chart, ChartError};
use crate::pipeline::surface::ChartLookup;
use crate::region::RegionReport;
use std::sync::Arc;

/// How many charts a [`ChartCache`] keeps per object. Default of the cache: 4.
pub const CHARTS_KEPT: usize = 4;

/// How many regions a [`RegionCache`] keeps per object. Default of the cache: 8.
pub const REGIONS_KEPT: usize = 8;

/// A short list of values by key, most recently used last.
struct Kept<K, V> {
    entries: Vec<(K, V)>,
    capacity: usize,
    hits: usize,
    misses: usize,
}

impl<K: PartialEq, V: Clone> Kept<K, V> {
    fn new(capacity: usize) -> Self {
        Kept {
            entries: Vec::new(),
            capacity,
            hits: 0,
            misses: 0,
        }
    }

    /// The value kept for `key`, or the one `make` makes (then kept).
    fn get_or_make<E>(&mut self, key: K, make: impl FnOnce() -> Result<V, E>) -> Result<V, E> {
        if let Some(k) = self.entries.iter().position(|(k, _)| *k == key) {
            let entry = self.entries.remove(k);
            let value = entry.1.clone();
            self.entries.push(entry);
            self.hits += 1;
            return Ok(value);
        }
        let value = make()?;
        self.misses += 1;
        if self.entries.len() == self.capacity {
            self.entries.remove(0);
        }
        self.entries.push((key, value.clone()));
        Ok(value)
    }
}

/// A chart's key: the region's faces and the first demonstrated point, bit for bit.
#[derive(PartialEq)]
struct ChartKey {
    faces: Vec<u32>,
    avoid: [u64; 3],
}

/// The charts made of one mesh's regions, with their lookups.
pub struct ChartCache {
    kept: Kept<ChartKey, (Chart, Arc<ChartLookup>)>,
}

impl Default for ChartCache {
    fn default() -> Self {
        ChartCache {
            kept: Kept::new(CHARTS_KEPT),
        }
    }
}

impl ChartCache {
    /// The chart of the region `faces` charted away from `avoid`, and its lookup (`faces` is
    /// the mesh's face count): a copy of the one kept, or the one `make` makes, which is then
    /// kept (the least recently used one leaves beyond [`CHARTS_KEPT`]).
    ///
    /// # Errors
    /// What `make` returns; an error is not kept.
    pub fn get_or_make(
        &mut self,
        faces: &[u32],
        avoid: crate::mesh::Vec3,
        mesh_faces: usize,
        make: impl FnOnce() -> Result<Chart, ChartError>,
    ) -> Result<(Chart, Arc<ChartLookup>), ChartError> {
        let key = ChartKey {
            faces: faces.to_vec(),
            avoid: avoid.to_array().map(f64::to_bits),
        };
        self.kept.get_or_make(key, || {
            let chart = make()?;
            let lookup = Arc::new(ChartLookup::keeping_units(&chart, mesh_faces));
            Ok((chart, lookup))
        })
    }

    /// How many charts were found here rather than made.
    pub fn hits(&self) -> usize {
        self.kept.hits
    }

    /// How many charts were made.
    pub fn misses(&self) -> usize {
        self.kept.misses
    }
}

/// A region as selection found it: its faces, how it was found, what `auto` found, and its
/// report.
#[derive(Clone)]
pub struct FoundRegion {
    /// The region's faces.
    pub faces: Vec<u32>,
    /// Its report (method, faces, area, `auto`'s findings).
    pub report: RegionReport,
}

/// The regions selected on one mesh, by the inputs that decided them.
pub struct RegionCache {
    kept: Kept<Vec<u64>, FoundRegion>,
}

impl Default for RegionCache {
    fn default() -> Self {
        RegionCache {
            kept: Kept::new(REGIONS_KEPT),
        }
    }
}

impl RegionCache {
    /// The region whose inputs are `key` (see `plan::select::region_key`): the one
    /// kept, or the one `select` selects, which is then kept.
    ///
    /// # Errors
    /// What `select` returns; an error is not kept.
    pub fn get_or_select<E>(
        &mut self,
        key: Vec<u64>,
        select: impl FnOnce() -> Result<FoundRegion, E>,
    ) -> Result<FoundRegion, E> {
        self.kept.get_or_make(key, select)
    }

    /// How many regions were found here rather than selected.
    pub fn hits(&self) -> usize {
        self.kept.hits
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Vec3;
    use crate::param::{ChartOptions, chart};

    #[test]
    fn the_chart_cache_keeps_the_recent_charts_by_region_and_first_point() {
        let mesh = crate::mesh::primitives::grid_box(4, Vec3::new(10.0, 6.0, 2.0));
        let n = mesh.triangles.len();
        let top: Vec<u32> = (0..n as u32)
            .filter(|&f| mesh.face_cross(f as usize).normalize().z > 0.99)
            .collect();
        let make = |faces: &[u32]| {
            let faces = faces.to_vec();
            let mesh = &mesh;
            move || chart(mesh, &faces, &ChartOptions::DEFAULT)
        };
        let mut cache = ChartCache::default();
        let at = Vec3::new(1.0, 1.0, 2.0);
        let (first, lookup) = cache.get_or_make(&top, at, n, make(&top)).unwrap();
        let (again, lookup_again) = cache
            .get_or_make(&top, at, n, || panic!("the chart is kept"))
            .unwrap();
        // (`vertex_uv` is NaN off the region, so the charts are compared by their faces.)
        assert_eq!(
            (&first.faces, &first.corner_uv),
            (&again.faces, &again.corner_uv)
        );
        assert!(Arc::ptr_eq(&lookup, &lookup_again), "the lookup is kept");
        assert_eq!(lookup.index.entry(top[3]), Some(3));
        assert_eq!((cache.hits(), cache.misses()), (1, 1));
        // Another first point, or another region, is another chart.
        (cache.get_or_make(&top, Vec3::new(2.0, 1.0, 2.0), n, make(&top))).unwrap();
        let fewer = &top[..top.len() - 2];
        cache.get_or_make(fewer, at, n, make(fewer)).unwrap();
        assert_eq!((cache.hits(), cache.misses()), (1, 3));
        // Beyond CHARTS_KEPT the least recently used leaves: `at` on `top` was used before
        // the other two, so two more new ones push it out.
        for k in 0..CHARTS_KEPT - 2 {
            let p = Vec3::new(3.0 + k as f64, 1.0, 2.0);
            cache.get_or_make(&top, p, n, make(&top)).unwrap();
        }
        (cache.get_or_make(fewer, at, n, || panic!("still kept"))).unwrap();
        let misses = cache.misses();
        cache.get_or_make(&top, at, n, make(&top)).unwrap();
        assert_eq!(cache.misses(), misses + 1, "the least recently used left");
        // A failed chart is not kept.
        assert!(cache.get_or_make(&[], at, n, make(&[])).is_err());
        assert!(cache.get_or_make(&[], at, n, make(&[])).is_err());
    }

    #[test]
    fn the_region_cache_selects_once_per_key() {
        let mesh = crate::mesh::primitives::grid_box(2, Vec3::new(1.0, 1.0, 1.0));
        let adjacency = crate::mesh::adjacency::Adjacency::new(&mesh);
        let found = |faces: Vec<u32>| FoundRegion {
            report: crate::region::report(&mesh, &adjacency, &faces, "faces".into()),
            faces,
        };
        let mut cache = RegionCache::default();
        let one = cache
            .get_or_select(vec![1, 2], || Ok::<_, ()>(found(vec![0, 1])))
            .unwrap();
        let kept = cache
            .get_or_select(vec![1, 2], || -> Result<FoundRegion, ()> {
                panic!("the region is kept")
            })
            .unwrap();
        assert_eq!(one.faces, kept.faces);
        assert_eq!(one.report, kept.report);
        let other = cache
            .get_or_select(vec![1, 3], || Ok::<_, ()>(found(vec![2])))
            .unwrap();
        assert_eq!(other.faces, [2]);
        assert_eq!(cache.hits(), 1);
        assert!(cache.get_or_select(vec![4], || Err(())).is_err());
        assert!(
            cache
                .get_or_select(vec![4], || Ok::<_, ()>(found(vec![3])))
                .is_ok(),
            "a failed selection is not kept"
        );
    }
}
