//! Items bucketed into the cells of a uniform 2D grid, in compressed-row form ([`bucket`]),
//! and the grid of square cells over a box that the imprint's segments, the relief's nearest
//! boundary, the height field's units and the charts' triangles are looked up in ([`Grid`]).
//! The pattern domain's grids (cells of two sides) use [`bucket`] alone.

use glam::DVec2;

/// Buckets item `i` into every cell of `ranges[i]` (`[x0, x1, y0, y1]`, inclusive; `None`: no
/// cell) of an `nx × ny` grid. Returns `(start, items)`: the items of cell `c = y·nx + x` are
/// `items[start[c]..start[c + 1]]`, in increasing order. Two passes, linear in the number of
/// (item, cell) pairs.
pub(crate) fn bucket(nx: usize, ny: usize, ranges: &[Option<[usize; 4]>]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; nx * ny + 1];
    for r in ranges.iter().flatten() {
        for y in r[2]..=r[3] {
            for x in r[0]..=r[1] {
                start[y * nx + x + 1] += 1;
            }
        }
    }
    for i in 0..nx * ny {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut items = vec![0; start[nx * ny] as usize];
    for (s, r) in ranges.iter().enumerate() {
        let Some(r) = r else { continue };
        for y in r[2]..=r[3] {
            for x in r[0]..=r[1] {
                let c = y * nx + x;
                items[fill[c] as usize] = s as u32;
                fill[c] += 1;
            }
        }
    }
    (start, items)
}

/// Square cells over a box, each listing the items whose boxes meet it (see [`bucket`]).
#[derive(Debug)]
pub(crate) struct Grid {
    lo: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    /// A grid over `[lo, hi]` of cells of side `cell`, enlarged so that no side has more than
    /// `max_side` cells; item `i` is listed in every cell that `boxes[i]` (low and high
    /// corners) meets.
    pub fn new(
        lo: DVec2,
        hi: DVec2,
        cell: f64,
        max_side: usize,
        boxes: impl IntoIterator<Item = (DVec2, DVec2)>,
    ) -> Grid {
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let cell = cell
            .max(size.max_element() / max_side as f64)
            .max(f64::MIN_POSITIVE);
        let side = |s: f64| ((s / cell).ceil() as usize).clamp(1, max_side);
        let mut grid = Grid {
            lo,
            cell,
            nx: side(size.x),
            ny: side(size.y),
            start: Vec::new(),
            items: Vec::new(),
        };
        let ranges: Vec<Option<[usize; 4]>> =
            boxes.into_iter().map(|(a, b)| grid.range(a, b)).collect();
        (grid.start, grid.items) = bucket(grid.nx, grid.ny, &ranges);
        grid
    }

    /// The side of a cell.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// The number of columns and rows.
    pub fn sides(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// The cell of `p`, clamped into the grid; `None` for a non-finite point.
    pub fn cell_of(&self, p: DVec2) -> Option<(usize, usize)> {
        let c = (p - self.lo) / self.cell;
        if !c.is_finite() {
            return None;
        }
        let clamp = |v: f64, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        Some((clamp(c.x, self.nx), clamp(c.y, self.ny)))
    }

    /// The cell of `p` when it lies within the grid (its far sides included).
    pub fn cell_within(&self, p: DVec2) -> Option<(usize, usize)> {
        let c = (p - self.lo) / self.cell;
        let inside = c.x >= 0.0 && c.y >= 0.0 && c.x <= self.nx as f64 && c.y <= self.ny as f64;
        if inside { self.cell_of(p) } else { None }
    }

    /// The columns and rows `[x0, x1, y0, y1]` (inclusive) of the cells that the box `[a, b]`
    /// meets, clamped into the grid; `None` for a box that misses the grid or is not finite.
    pub fn range(&self, a: DVec2, b: DVec2) -> Option<[usize; 4]> {
        let extent = DVec2::new(self.nx as f64, self.ny as f64) * self.cell;
        let (from, to) = (a - self.lo, b - self.lo);
        if !(from.is_finite() && to.is_finite())
            || to.x < 0.0
            || to.y < 0.0
            || from.x > extent.x
            || from.y > extent.y
        {
            return None;
        }
        let ((x0, y0), (x1, y1)) = (self.cell_of(a)?, self.cell_of(b)?);
        Some([x0, x1, y0, y1])
    }

    /// The items listed in cell `(x, y)`.
    pub fn items(&self, x: usize, y: usize) -> &[u32] {
        let c = y * self.nx + x;
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// The items listed in the cells of `range` (as [`Grid::range`] gives it), with repeats.
    pub fn items_in(&self, [x0, x1, y0, y1]: [usize; 4]) -> impl Iterator<Item = u32> + '_ {
        (y0..=y1).flat_map(move |y| (x0..=x1).flat_map(move |x| self.items(x, y).iter().copied()))
    }
}

#[cfg(test)]
mod tests {
    use super::{Grid, bucket};
    use glam::DVec2;

    #[test]
    fn items_land_in_every_cell_of_their_range() {
        let (start, items) = bucket(2, 2, &[Some([0, 1, 0, 0]), None, Some([1, 1, 0, 1])]);
        let cell = |c: usize| &items[start[c] as usize..start[c + 1] as usize];
        assert_eq!(cell(0), [0]);
        assert_eq!(cell(1), [0, 2]);
        assert_eq!(cell(2), [] as [u32; 0]);
        assert_eq!(cell(3), [2]);
    }

    #[test]
    fn a_grid_lists_each_box_in_the_cells_it_meets_and_clamps_points() {
        let boxes = [
            (DVec2::new(0.0, 0.0), DVec2::new(0.5, 0.5)),
            (DVec2::new(1.5, 0.2), DVec2::new(3.9, 0.4)),
        ];
        let grid = Grid::new(DVec2::ZERO, DVec2::new(4.0, 2.0), 1.0, 1024, boxes);
        assert_eq!(grid.sides(), (4, 2));
        assert_eq!(grid.items(0, 0), [0]);
        assert_eq!(grid.items(1, 0), [1]);
        assert_eq!(grid.items(3, 0), [1]);
        assert!(grid.items(0, 1).is_empty());
        assert_eq!(grid.cell_of(DVec2::new(-5.0, 9.0)), Some((0, 1)));
        assert_eq!(grid.cell_within(DVec2::new(-5.0, 9.0)), None);
        assert_eq!(grid.cell_of(DVec2::NAN), None);
        assert_eq!(grid.range(DVec2::new(5.0, 0.0), DVec2::new(6.0, 1.0)), None);
        let mut near: Vec<u32> = grid.items_in([0, 1, 0, 0]).collect();
        near.dedup();
        assert_eq!(near, [0, 1]);
        // At most `max_side` cells a side.
        let coarse = Grid::new(DVec2::ZERO, DVec2::new(4.0, 2.0), 1e-9, 8, boxes);
        assert_eq!(coarse.sides(), (8, 4));
    }
}
