//! A unit's map grown face by face, nearest first: step 3 (**Unfold**) of the
//! [parent module](super), with the sheets joined where the chart is continuous and the
//! tears recorded where a cut runs between two laid faces of one sheet (it ends under the
//! unit).

use super::{
    Candidate, Laid, Sheets, Surroundings, UnitMap, continuation, place, triangle_distance,
    well_laid,
};
use crate::pipeline::surface::TriangleGrid;
use glam::DVec2;
use rustc_hash::FxHashMap;
use std::collections::BinaryHeap;

/// A unit's map while it is unfolded: the faces laid so far and those waiting, nearest first.
pub(super) struct Growth<'a> {
    around: Surroundings<'a>,
    /// The unit's centre in the chart.
    center: DVec2,
    /// Each laid vertex's place in the unit's plane.
    flat: FxHashMap<u32, DVec2>,
    /// Each laid chart entry's index in `faces`.
    pub(super) laid_entry: FxHashMap<usize, usize>,
    pub(super) faces: Vec<Laid>,
    pub(super) heap: BinaryHeap<Candidate>,
    sheets: Sheets,
    /// Pairs of laid faces whose chart UVs disagree on a side they share.
    torn: Vec<(usize, usize)>,
}

impl<'a> Growth<'a> {
    /// Nothing laid yet; sheet 0 (the centre's) made.
    pub(super) fn new(around: Surroundings<'a>, center: DVec2) -> Growth<'a> {
        let mut sheets = Sheets::default();
        sheets.add();
        Growth {
            around,
            center,
            flat: FxHashMap::default(),
            laid_entry: FxHashMap::default(),
            faces: Vec::new(),
            heap: BinaryHeap::new(),
            sheets,
            torn: Vec::new(),
        }
    }

    /// Lays `candidate`'s face (flat as `given`, the centre face, or unfolded across a laid
    /// side) and queues its neighbours; `None` when it cannot be laid well.
    pub(super) fn lay(&mut self, candidate: Candidate, given: Option<[DVec2; 3]>) -> Option<()> {
        let Candidate {
            distance,
            entry,
            shift,
            sheet,
        } = candidate;
        let Surroundings {
            mesh,
            adjacency,
            chart,
            index,
            ..
        } = self.around;
        let face = chart.faces[entry];
        let tri = mesh.triangles[face as usize];
        let uv = chart.corner_uv[entry].map(|q| q - shift);
        let flat_tri = match given {
            Some(f) => f,
            None => place(mesh, tri, &self.flat)?,
        };
        if !well_laid(mesh.corners(face as usize), flat_tri) {
            return None;
        }
        for (k, &v) in tri.iter().enumerate() {
            self.flat.entry(v).or_insert(flat_tri[k]);
        }
        let this = self.faces.len();
        self.laid_entry.insert(entry, this);
        self.faces.push(Laid {
            flat: flat_tri,
            uv,
            sheet,
        });
        for side in 0..3 {
            let Some(next) = adjacency.neighbour(face, side) else {
                continue;
            };
            let Some(next_entry) = index.entry(next) else {
                continue;
            };
            let ends = [side, (side + 1) % 3].map(|k| (tri[k], uv[k]));
            self.queue(this, (next, next_entry), ends, distance);
        }
        Some(())
    }

    /// Queues the neighbour `next` (its chart entry `next_entry`) of laid face `this` across
    /// the side whose two vertices have the laid UVs `side`, or, if it is laid already, joins
    /// their sheets (or records the tear) there.
    fn queue(
        &mut self,
        this: usize,
        (next, next_entry): (u32, usize),
        side: [(u32, DVec2); 2],
        distance: f64,
    ) {
        let (mesh, chart) = (self.around.mesh, self.around.chart);
        let [(a, ua), (b, ub)] = side;
        let sheet = self.faces[this].sheet;
        let next_uv = chart.corner_uv[next_entry];
        let next_tri = mesh.triangles[next as usize];
        if let Some(&j) = self.laid_entry.get(&next_entry) {
            // Laid already: where the chart agrees with it on this side, the two sheets are
            // one; where it does not, a cut runs between them.
            let other = &self.faces[j];
            let at = |v: u32| next_tri.iter().position(|&w| w == v).map(|k| other.uv[k]);
            let tolerance = 1e-4 * ua.distance(ub);
            let agrees = |v: u32, u: DVec2| at(v).is_some_and(|q| q.distance(u) <= tolerance);
            if agrees(a, ua) && agrees(b, ub) {
                self.sheets.join(sheet, other.sheet);
            } else {
                self.torn.push((this, j));
            }
            return;
        }
        // Across a cut of the chart the face starts a sheet of its own, in its own UV.
        let (next_shift, next_sheet) = match continuation(chart, next_tri, next_uv, side) {
            Some(shift) => (shift, sheet),
            None => (DVec2::ZERO, self.sheets.add()),
        };
        let distance = match place(mesh, next_tri, &self.flat) {
            Some(t) => triangle_distance(self.center, t),
            None => distance,
        };
        self.heap.push(Candidate {
            distance,
            entry: next_entry,
            shift: next_shift,
            sheet: next_sheet,
        });
    }

    /// The map of the laid faces, their sheets numbered from the centre's.
    pub(super) fn finish(self) -> UnitMap {
        let Growth {
            mut faces,
            sheets,
            torn,
            ..
        } = self;
        let cut_inside =
            (torn.iter()).any(|&(i, j)| sheets.root(faces[i].sheet) == sheets.root(faces[j].sheet));
        let mut numbers: FxHashMap<usize, usize> = FxHashMap::default();
        for laid in &mut faces {
            let root = sheets.root(laid.sheet);
            let next = numbers.len();
            laid.sheet = *numbers.entry(root).or_insert(next);
        }
        let triangles: Vec<[DVec2; 3]> = faces.iter().map(|f| f.flat).collect();
        let grid = TriangleGrid::new(&triangles, 1.0);
        UnitMap {
            faces,
            grid,
            sheets: numbers.len(),
            cut_inside,
        }
    }
}
