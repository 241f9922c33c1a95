//! Items bucketed into the cells of a uniform 2D grid, in compressed-row form: the point
//! location behind the imprint's segment grid, the relief's nearest-boundary grid and the
//! pattern domain's triangle and border grids.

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

#[cfg(test)]
mod tests {
    use super::bucket;

    #[test]
    fn items_land_in_every_cell_of_their_range() {
        let (start, items) = bucket(2, 2, &[Some([0, 1, 0, 0]), None, Some([1, 1, 0, 1])]);
        let cell = |c: usize| &items[start[c] as usize..start[c + 1] as usize];
        assert_eq!(cell(0), [0]);
        assert_eq!(cell(1), [0, 2]);
        assert_eq!(cell(2), [] as [u32; 0]);
        assert_eq!(cell(3), [2]);
    }
}
