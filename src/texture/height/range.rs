//! The range of a height image over a box of pixels: a min/max pyramid, so that the
//! refinement and the simplification can pass a face over a flat area of the image at once,
//! without sampling it.
//!
//! # Method
//! The image's bilinear interpolation between pixel centres is a convex blend of the four
//! pixels around each point, so over any region of the image it stays within the least and
//! the greatest of the pixels whose cells the region touches. Level `k` of the pyramid holds,
//! per block of `2^k × 2^k` pixels, the least and the greatest height in it (level 0 is the
//! image itself). A query for the pixels `i0..=i1 × j0..=j1` climbs to the first level at which
//! the box covers at most four blocks a side and combines those blocks: a range that holds the
//! box's own (it may be wider, by up to a block on each side, never narrower).
//!
//! Levels above 0 are stored as `f32`, the least rounded down and the greatest up, so a
//! stored range always holds the exact one; a flat area's range is its one value to within
//! `f32` rounding (a few parts in 10⁸), and exactly 0 where the image is black.
//!
//! A query in pixel coordinates (`u = i` at the centre of column `i`, `v = j` at the centre of
//! row `j`) covers the pixels from `⌊u_min⌋` to `⌈u_max⌉` (and the same for rows); outside the
//! image the height is zero ([`HeightImage::sample`]), or, for a tiled image
//! ([`HeightImage::sample_tiled`]), the indices wrap round, split into at most two runs a side.
//!
//! # Complexity
//! Building: linear in the pixels; memory a third of the pixels' count in `f32` pairs. A query:
//! O(log(box side)) to choose the level and at most 16 blocks per run.

use crate::shape::image::HeightImage;
use glam::{DAffine2, DMat2, DVec2};

/// A level of the pyramid: per block, its least and greatest height.
struct Level {
    columns: i64,
    rows: i64,
    range: Vec<[f32; 2]>,
}

/// The min/max pyramid of one image; see the module docs.
pub(crate) struct RangePyramid {
    columns: i64,
    rows: i64,
    /// Levels 1, 2, …: blocks of 2, 4, … pixels a side, up to one block.
    levels: Vec<Level>,
}

/// `x` as an `f32` no greater than it.
fn down(x: f64) -> f32 {
    let y = x as f32;
    if f64::from(y) > x { y.next_down() } else { y }
}

/// `x` as an `f32` no less than it.
fn up(x: f64) -> f32 {
    let y = x as f32;
    if f64::from(y) < x { y.next_up() } else { y }
}

impl RangePyramid {
    /// The pyramid of `image`'s heights.
    pub(crate) fn new(image: &HeightImage) -> RangePyramid {
        let columns = i64::from(image.pixels.columns.max(1));
        let rows = i64::from(image.pixels.rows.max(1));
        let heights = &image.pixels.heights;
        let pixel = |i: i64, j: i64| {
            let h = heights
                .get((j * columns + i) as usize)
                .copied()
                .unwrap_or(0.0);
            [down(h), up(h)]
        };
        let mut levels: Vec<Level> = Vec::new();
        let (mut c, mut r) = (columns, rows);
        while c > 1 || r > 1 {
            let (nc, nr) = ((c + 1) / 2, (r + 1) / 2);
            let mut range = Vec::with_capacity((nc * nr) as usize);
            for j in 0..nr {
                for i in 0..nc {
                    let mut m = [f32::INFINITY, f32::NEG_INFINITY];
                    for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let (x, y) = (2 * i + di, 2 * j + dj);
                        if x >= c || y >= r {
                            continue;
                        }
                        let q = match levels.last() {
                            None => pixel(x, y),
                            Some(below) => below.range[(y * below.columns + x) as usize],
                        };
                        m = [m[0].min(q[0]), m[1].max(q[1])];
                    }
                    range.push(m);
                }
            }
            levels.push(Level {
                columns: nc,
                rows: nr,
                range,
            });
            (c, r) = (nc, nr);
        }
        RangePyramid {
            columns,
            rows,
            levels,
        }
    }

    /// The range of the pixels `i0..=i1 × j0..=j1`, all inside the image.
    fn run(&self, image: &HeightImage, [i0, i1]: [i64; 2], [j0, j1]: [i64; 2]) -> [f64; 2] {
        let mut k = 0;
        while k < self.levels.len() && ((i1 >> k) - (i0 >> k) > 3 || (j1 >> k) - (j0 >> k) > 3) {
            k += 1;
        }
        let mut m = [f64::INFINITY, f64::NEG_INFINITY];
        for j in (j0 >> k)..=(j1 >> k) {
            for i in (i0 >> k)..=(i1 >> k) {
                let q = if k == 0 {
                    let h = image.pixels.heights[(j * self.columns + i) as usize];
                    [h, h]
                } else {
                    let level = &self.levels[k - 1];
                    let q = level.range[(j.min(level.rows - 1) * level.columns
                        + i.min(level.columns - 1))
                        as usize];
                    [f64::from(q[0]), f64::from(q[1])]
                };
                m = [m[0].min(q[0]), m[1].max(q[1])];
            }
        }
        m
    }

    /// A range in `[0, 1]` that holds `image.sample(p)` (or `sample_tiled` if `tiled`) for
    /// every `p` whose pixel coordinates lie in the box `lo..=hi`; `None` for a box that is
    /// not finite.
    pub(crate) fn range(
        &self,
        image: &HeightImage,
        lo: DVec2,
        hi: DVec2,
        tiled: bool,
    ) -> Option<[f64; 2]> {
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let limit = 4.0 * (self.columns.max(self.rows) as f64) + 8.0;
        let (a, b) = (lo.floor(), hi.ceil());
        let runs = |a: f64, b: f64, n: i64| -> (Vec<[i64; 2]>, bool) {
            if tiled {
                if b - a + 1.0 >= n as f64 {
                    return (vec![[0, n - 1]], false);
                }
                let start = (a % n as f64) as i64;
                let start = start.rem_euclid(n);
                let end = start + (b - a) as i64;
                if end < n {
                    (vec![[start, end]], false)
                } else {
                    (vec![[start, n - 1], [0, end - n]], false)
                }
            } else {
                let outside = a < 0.0 || b > (n - 1) as f64;
                let (s, e) = (a.max(0.0), b.min((n - 1) as f64));
                if s > e {
                    (Vec::new(), true)
                } else {
                    (vec![[s as i64, e as i64]], outside)
                }
            }
        };
        if !tiled && (a.x > limit || a.y > limit || b.x < -limit || b.y < -limit) {
            return Some([0.0, 0.0]);
        }
        let (across, out_x) = runs(a.x.max(-limit), b.x.min(limit), self.columns);
        let (down_runs, out_y) = runs(a.y.max(-limit), b.y.min(limit), self.rows);
        let mut m = if out_x || out_y {
            [0.0, 0.0]
        } else {
            [f64::INFINITY, f64::NEG_INFINITY]
        };
        for &x in &across {
            for &y in &down_runs {
                let q = self.run(image, x, y);
                m = [m[0].min(q[0]), m[1].max(q[1])];
            }
        }
        (m[0] <= m[1]).then_some(m)
    }
}

/// The pixel coordinates of `p` in `image`'s frame: `(i, j)` at the centre of pixel `(i, j)`.
pub(crate) fn pixel_coordinates(image: &HeightImage, p: DVec2) -> DVec2 {
    let s = image.pixel();
    DVec2::new(
        (p.x + image.size.x / 2.0) / s.x - 0.5,
        (image.size.y / 2.0 - p.y) / s.y - 0.5,
    )
}

/// [`pixel_coordinates`] as an affine map.
pub(crate) fn to_pixels(image: &HeightImage) -> DAffine2 {
    let s = image.pixel();
    DAffine2::from_mat2_translation(
        DMat2::from_diagonal(DVec2::new(1.0 / s.x, -1.0 / s.y)),
        DVec2::new(image.size.x / (2.0 * s.x), image.size.y / (2.0 * s.y)) - 0.5,
    )
}

/// The box of the points `corners` (in `image`'s frame) in pixel coordinates.
pub(crate) fn pixel_box(image: &HeightImage, corners: &[DVec2]) -> (DVec2, DVec2) {
    corners
        .iter()
        .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), &p| {
            let q = pixel_coordinates(image, p);
            (lo.min(q), hi.max(q))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::heightmaps;
    use crate::shape::image::decode;
    use crate::vocab::ImageOutline;
    use std::path::Path;

    fn noise() -> HeightImage {
        // 37 × 23 pixels: odd sides, so the pyramid's last blocks are partial.
        let img = heightmaps::GrayImage::from_fn(37, 23, 16, |i, j| {
            let (x, y) = (f64::from(i), f64::from(j));
            0.5 + 0.5 * (0.7 * x).sin() * (0.45 * y + 0.3).cos()
        });
        let pixels = decode(&img.encode(), Path::new("noise.png")).expect("decodes");
        HeightImage::new(pixels, 10.0, None, ImageOutline::Rect)
    }

    /// Every sample in a box lies within the range the pyramid gives for it, tiled or not,
    /// boxes inside, across the edge and across the wrap.
    #[test]
    fn every_sample_in_a_box_lies_in_its_range() {
        let image = noise();
        let pyramid = RangePyramid::new(&image);
        let boxes = [
            (DVec2::new(3.2, 4.7), DVec2::new(9.9, 6.1)),
            (DVec2::new(-2.5, -1.0), DVec2::new(1.5, 30.0)),
            (DVec2::new(30.0, 20.0), DVec2::new(41.0, 25.5)),
            (DVec2::new(-80.0, -3.0), DVec2::new(-60.0, 2.0)),
            (DVec2::new(0.0, 0.0), DVec2::new(36.0, 22.0)),
        ];
        let s = image.pixel();
        let frame = |q: DVec2| {
            DVec2::new(
                (q.x + 0.5) * s.x - image.size.x / 2.0,
                image.size.y / 2.0 - (q.y + 0.5) * s.y,
            )
        };
        for (lo, hi) in boxes {
            for tiled in [false, true] {
                let [a, b] = pyramid.range(&image, lo, hi, tiled).expect("finite");
                for i in 0..=40 {
                    for j in 0..=40 {
                        let t = DVec2::new(f64::from(i), f64::from(j)) / 40.0;
                        let p = frame(lo + (hi - lo) * t);
                        let h = if tiled {
                            image.sample_tiled(p)
                        } else {
                            image.sample(p)
                        };
                        assert!(
                            a <= h && h <= b,
                            "{h} outside [{a}, {b}] at {p} ({lo} – {hi}, tiled {tiled})"
                        );
                    }
                }
                // Not wider than the whole image's range.
                assert!(a >= 0.0 && b <= 1.0, "[{a}, {b}]");
            }
        }
    }

    /// A flat image's range is its one value, to `f32` rounding.
    #[test]
    fn a_flat_area_has_an_exact_range() {
        let mut image = noise();
        image.pixels.heights.iter_mut().for_each(|h| *h = 0.3);
        let pyramid = RangePyramid::new(&image);
        let r = pyramid.range(&image, DVec2::new(1.0, 1.0), DVec2::new(30.0, 20.0), true);
        assert_eq!(
            r.map(|[a, b]| (a <= 0.3, b >= 0.3, b - a < 1e-7)),
            Some((true, true, true))
        );
    }
}
