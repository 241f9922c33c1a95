//! Whether a face follows the height field within the tolerance: the test the refinement
//! splits by and the simplification collapses by (steps 2 and 3 of the
//! [height relief](super)).
//!
//! Notation: over one face with corners `p₀, p₁, p₂` (UV) and heights `z₀, z₁, z₂`, `L` is the
//! linear interpolation of the heights and `g = H − L` the face's departure from the field.
//! The face passes when `|g| ≤ tol` all over it.
//!
//! # Method
//! 1. **Range.** When the field knows a range `[lo, hi]` of `H` over the face
//!    ([`Field::range`], a min/max pyramid of the image) and `H` stays within `tol` of every
//!    corner height there, the face passes at once (`L` lies between its corners' heights):
//!    a flat area of the image costs no sample.
//! 2. **Exact, over an image.** Where the field is, all over the face, `s · B(A·p + c)`
//!    ([`Field::pixels`]: `B` the bilinear interpolation of an image's pixels, padded with
//!    zero or wrapped round for a tiled image, `A·p + c` the affine map from UV to pixel
//!    coordinates, `s` the depth), the test is exact. In pixel coordinates the lattice lines
//!    through the pixel centres cut the face into convex pieces, and on each piece `g` is
//!    bilinear (`B` is, `L` is affine). A bilinear function has no local extremum inside a
//!    piece (its one critical point, if any, is a saddle), so `|g|` is greatest on a piece's
//!    boundary: along a lattice line `g` is affine, greatest at the line's ends; along a side
//!    of the face it is quadratic, greatest at an end or at its vertex. So the greatest
//!    `|g|` over the face is the greatest of its values at
//!    - the pixel centres inside the face (where `B` is one pixel's height: a lookup),
//!    - the face's corners and the points where its sides cross lattice lines,
//!    - the vertex of the quadratic on each piece of a side between two such crossings,
//!      found from the quadratic through the piece's ends and its midpoint.
//! 3. **Sampled, otherwise** (a unit's field where two units overlap, a fill's faded
//!    border): `H` against `L` on a barycentric lattice whose points are at most `spacing`
//!    apart (half a pixel, from the caller), through [`Field::sampled`], which a field may
//!    give a cheaper way to the same heights (a fill finds the border segments near the face
//!    once, not per sample).
//!
//! A face too large for either test (more than [`MAX_PIXELS_PER_SIDE`] pixels along a side
//! for the exact one, [`MAX_SAMPLES_PER_SIDE`] samples for the sampled one) is not decided:
//! the refinement splits it, the simplification refuses to make it.
//!
//! # Complexity
//! The exact test costs one lookup per pixel centre in the face (its area in pixels) and
//! three evaluations per lattice line a side crosses (a tiled face is first moved by whole
//! tiles next to the image, so that a lookup wraps by one subtraction, not a division); the sampled test about four samples
//! per pixel area. Both stop at the first point that departs.

use super::Field;
use crate::shape::image::HeightImage;
use glam::{DAffine2, DVec2};

/// The most samples along a face's longest side in one sampled test; a face that would need
/// more is split without testing.
pub const MAX_SAMPLES_PER_SIDE: usize = 48;

/// The most pixels along a face's longest side in one exact test; a larger face is split
/// without testing.
pub const MAX_PIXELS_PER_SIDE: f64 = 64.0;

/// A field that is `scale · B(to_pixel(p))` over a face: see step 2 of the module docs.
pub(crate) struct PixelMap<'a> {
    /// The image whose pixels `B` interpolates.
    pub image: &'a HeightImage,
    /// UV to pixel coordinates (`(i, j)` at the centre of column `i`, row `j`).
    pub to_pixel: DAffine2,
    /// The height of gray level 1 (the depth, signed).
    pub scale: f64,
    /// Whether the image repeats (a fill's tile) rather than being zero outside.
    pub tiled: bool,
}

impl PixelMap<'_> {
    /// The height of pixel `(i, j)`, 0 outside the image (not tiled).
    fn pixel(&self, i: i64, j: i64) -> f64 {
        let (c, r) = self.sides();
        if (0..c).contains(&i) && (0..r).contains(&j) {
            self.image.pixels.heights[(j * c + i) as usize]
        } else {
            0.0
        }
    }

    /// The image's columns and rows (at least 1).
    fn sides(&self) -> (i64, i64) {
        (
            i64::from(self.image.pixels.columns.max(1)),
            i64::from(self.image.pixels.rows.max(1)),
        )
    }

    /// `scale · B(q)` at the pixel coordinates `q`.
    fn at(&self, q: DVec2) -> f64 {
        let (i, j) = (floor(q.x), floor(q.y));
        let (fu, fv) = (q.x - i as f64, q.y - j as f64);
        let [h00, h10, h01, h11] = if self.tiled {
            // One wrap a side: the next column (row) after the last is the first. A face
            // moved near the first tile (`departs`) needs at most one subtraction.
            let (c, r) = self.sides();
            let wrap = |k: i64, n: i64| {
                if (0..n).contains(&k) {
                    k
                } else if (n..2 * n).contains(&k) {
                    k - n
                } else {
                    k.rem_euclid(n)
                }
            };
            let (i0, j0) = (wrap(i, c), wrap(j, r));
            let i1 = if i0 + 1 == c { 0 } else { i0 + 1 };
            let j1 = if j0 + 1 == r { 0 } else { j0 + 1 };
            let h = &self.image.pixels.heights;
            let at = |i: i64, j: i64| h[(j * c + i) as usize];
            [at(i0, j0), at(i1, j0), at(i0, j1), at(i1, j1)]
        } else {
            [
                self.pixel(i, j),
                self.pixel(i + 1, j),
                self.pixel(i, j + 1),
                self.pixel(i + 1, j + 1),
            ]
        };
        let top = h00 * (1.0 - fu) + h10 * fu;
        let bottom = h01 * (1.0 - fu) + h11 * fu;
        self.scale * (top * (1.0 - fv) + bottom * fv)
    }

    /// Whether `|g|` exceeds `tolerance` anywhere on the face with pixel coordinates `q` and
    /// heights `z` (step 2 of the module docs); `None` for a face too large or not finite.
    fn departs(&self, q: [DVec2; 3], z: [f64; 3], tolerance: f64) -> Option<bool> {
        let longest = (0..3)
            .map(|k| (q[k] - q[(k + 1) % 3]).abs().max_element())
            .fold(0.0, f64::max);
        if !(longest.is_finite() && z.iter().all(|h| h.is_finite()))
            || longest > MAX_PIXELS_PER_SIDE
        {
            return None;
        }
        let q = self.near_first_tile(q);
        for k in 0..3 {
            if self.side_departs(q[k], q[(k + 1) % 3], z[k], z[(k + 1) % 3], tolerance) {
                return Some(true);
            }
        }
        Some(self.inside_departs(q, z, tolerance))
    }

    /// A tiled face moved by whole tiles (exactly: by integer multiples of the image's sides)
    /// so that its lowest corner lies in the first tile, where [`PixelMap::at`] wraps by one
    /// subtraction at most; any other face as it is.
    fn near_first_tile(&self, q: [DVec2; 3]) -> [DVec2; 3] {
        if !self.tiled {
            return q;
        }
        let (c, r) = self.sides();
        let (c, r) = (c as f64, r as f64);
        let lo = q[0].min(q[1]).min(q[2]);
        let shift = DVec2::new((lo.x / c).floor() * c, (lo.y / r).floor() * r);
        q.map(|p| p - shift)
    }

    /// Whether `|g|` exceeds `tolerance` on the side from `a` (height `za`) to `b` (`zb`): at
    /// its ends, its crossings with the lattice lines and the vertices of the quadratic
    /// between them.
    fn side_departs(&self, a: DVec2, b: DVec2, za: f64, zb: f64, tolerance: f64) -> bool {
        let d = b - a;
        let g = |t: f64| self.at(a + d * t) - (za + (zb - za) * t);
        // The crossings with x = integer and y = integer, in increasing t, merged.
        let steps = |from: f64, delta: f64| -> (f64, f64) {
            if delta > 0.0 {
                (((from.floor() + 1.0) - from) / delta, 1.0 / delta)
            } else if delta < 0.0 {
                (((from.ceil() - 1.0) - from) / delta, -1.0 / delta)
            } else {
                (f64::INFINITY, f64::INFINITY)
            }
        };
        let (mut next_x, step_x) = steps(a.x, d.x);
        let (mut next_y, step_y) = steps(a.y, d.y);
        let (mut t0, mut g0) = (0.0, g(0.0));
        if g0.abs() > tolerance {
            return true;
        }
        while t0 < 1.0 {
            let t1 = next_x.min(next_y).min(1.0);
            if next_x <= t1 {
                next_x += step_x;
            }
            if next_y <= t1 {
                next_y += step_y;
            }
            if t1 <= t0 {
                continue;
            }
            let (gm, g1) = (g(0.5 * (t0 + t1)), g(t1));
            if gm.abs() > tolerance || g1.abs() > tolerance {
                return true;
            }
            // g(s) = g0 + β·s + α·s² on the piece, s in [0, 1].
            let alpha = 2.0 * g0 - 4.0 * gm + 2.0 * g1;
            let beta = -3.0 * g0 + 4.0 * gm - g1;
            if alpha != 0.0 {
                let s = -beta / (2.0 * alpha);
                if s > 0.0 && s < 1.0 && (g0 + beta * s + alpha * s * s).abs() > tolerance {
                    return true;
                }
            }
            (t0, g0) = (t1, g1);
        }
        false
    }

    /// Whether `|g|` exceeds `tolerance` at a pixel centre inside the face.
    fn inside_departs(&self, q: [DVec2; 3], z: [f64; 3], tolerance: f64) -> bool {
        let (e1, e2) = (q[1] - q[0], q[2] - q[0]);
        let det = e1.perp_dot(e2);
        if det.abs() <= 1e-12 {
            // No inside: the sides hold the whole face.
            return false;
        }
        let (d1, d2) = (z[1] - z[0], z[2] - z[0]);
        let gradient = DVec2::new(d1 * e2.y - d2 * e1.y, d2 * e1.x - d1 * e2.x) / det;
        let (c, r) = self.sides();
        let lo_y = q[0].y.min(q[1].y).min(q[2].y).ceil();
        let hi_y = q[0].y.max(q[1].y).max(q[2].y).floor();
        let mut y = lo_y;
        while y <= hi_y {
            // The face's span along the row y.
            let (mut lo_x, mut hi_x) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..3 {
                let (a, b) = (q[k], q[(k + 1) % 3]);
                if (a.y - y) * (b.y - y) > 0.0 {
                    continue;
                }
                let (xa, xb) = if a.y == b.y {
                    (a.x, b.x)
                } else {
                    let x = a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y);
                    (x, x)
                };
                lo_x = lo_x.min(xa.min(xb));
                hi_x = hi_x.max(xa.max(xb));
            }
            let (first, last) = (lo_x.ceil(), hi_x.floor());
            if first <= last {
                let j = y as i64;
                let row_inside = self.tiled || (0..r).contains(&j);
                let row = if self.tiled { j.rem_euclid(r) } else { j };
                let i = first as i64;
                let mut wrapped = if self.tiled { i.rem_euclid(c) } else { i };
                let linear_step = gradient.x;
                let mut linear = z[0] + gradient.dot(DVec2::new(first, y) - q[0]);
                for _ in 0..=((last - first) as i64) {
                    let h = if row_inside && (0..c).contains(&wrapped) {
                        self.scale * self.image.pixels.heights[(row * c + wrapped) as usize]
                    } else {
                        0.0
                    };
                    if (h - linear).abs() > tolerance {
                        return true;
                    }
                    wrapped += 1;
                    if self.tiled && wrapped == c {
                        wrapped = 0;
                    }
                    linear += linear_step;
                }
            }
            y += 1.0;
        }
        false
    }
}

/// `⌊x⌋` as an integer, without a call to the C library's `floor` (exact for every `x` an
/// `i64` holds; pixel coordinates are far smaller).
fn floor(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

/// Whether the face with corners at `uv`, heights `z` there, departs from `field` by more than
/// `tolerance` anywhere on it (see the module docs); `None` when it is too large to test.
pub(crate) fn departure(
    field: &dyn Field,
    uv: [DVec2; 3],
    z: [f64; 3],
    spacing: f64,
    tolerance: f64,
) -> Option<bool> {
    if let Some([lo, hi]) = field.range(uv) {
        let (z_lo, z_hi) = (z[0].min(z[1]).min(z[2]), z[0].max(z[1]).max(z[2]));
        if (hi - z_lo).max(z_hi - lo) <= tolerance {
            return Some(false);
        }
    }
    let field = field.unfaded(uv).unwrap_or(field);
    if let Some(map) = field.pixels(uv) {
        return map.departs(uv.map(|p| map.to_pixel.transform_point2(p)), z, tolerance);
    }
    field.sampled(uv, z, spacing, tolerance)
}

/// Step 3 of the module docs: `height` against `L` on a barycentric lattice at most
/// `spacing` apart; `None` past [`MAX_SAMPLES_PER_SIDE`] samples a side.
pub(crate) fn sampled(
    height: impl Fn(DVec2) -> f64,
    uv: [DVec2; 3],
    z: [f64; 3],
    spacing: f64,
    tolerance: f64,
) -> Option<bool> {
    let longest = (0..3)
        .map(|k| uv[k].distance(uv[(k + 1) % 3]))
        .fold(0.0, f64::max);
    let n = (longest / spacing).ceil().max(2.0);
    if n.is_nan() || n > MAX_SAMPLES_PER_SIDE as f64 {
        return None;
    }
    let n = n as usize;
    for i in 0..=n {
        for j in 0..=n - i {
            let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
            let c = 1.0 - a - b;
            let p = uv[0] * a + uv[1] * b + uv[2] * c;
            let linear = z[0] * a + z[1] * b + z[2] * c;
            if (height(p) - linear).abs() > tolerance {
                return Some(true);
            }
        }
    }
    Some(false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::heightmaps;
    use crate::shape::image::decode;
    use crate::vocab::ImageOutline;
    use std::path::Path;

    fn noise() -> HeightImage {
        let img = heightmaps::GrayImage::from_fn(13, 9, 16, |i, j| {
            let (x, y) = (f64::from(i), f64::from(j));
            0.5 + 0.5 * (1.3 * x).sin() * (0.9 * y + 0.4).cos()
        });
        let pixels = decode(&img.encode(), Path::new("noise.png")).expect("decodes");
        HeightImage::new(pixels, 6.5, None, ImageOutline::Rect)
    }

    /// `image` tiled in its own pixel coordinates, `scale` high at gray level 1.
    fn tiled(image: &HeightImage, scale: f64) -> PixelMap<'_> {
        PixelMap {
            image,
            to_pixel: DAffine2::IDENTITY,
            scale,
            tiled: true,
        }
    }

    /// The greatest `|g|` over the face, sampled on a dense barycentric lattice.
    fn dense_max(map: &PixelMap, q: [DVec2; 3], z: [f64; 3]) -> f64 {
        let n = 400;
        let mut m: f64 = 0.0;
        for i in 0..=n {
            for j in 0..=n - i {
                let (a, b) = (f64::from(i) / f64::from(n), f64::from(j) / f64::from(n));
                let c = 1.0 - a - b;
                let p = q[0] * a + q[1] * b + q[2] * c;
                m = m.max((map.at(p) - (z[0] * a + z[1] * b + z[2] * c)).abs());
            }
        }
        m
    }

    /// The exact test agrees with dense sampling: it finds a departure just under the sampled
    /// maximum and none a little above it (the sampling's own error), for faces inside the
    /// image, across its edge (zero padding) and across the wrap (tiled).
    #[test]
    fn the_exact_test_finds_the_greatest_departure() {
        let image = noise();
        let faces = [
            [
                DVec2::new(1.2, 1.7),
                DVec2::new(6.9, 2.3),
                DVec2::new(3.1, 7.4),
            ],
            [
                DVec2::new(-2.5, -1.0),
                DVec2::new(2.2, 0.4),
                DVec2::new(0.3, 3.9),
            ],
            [
                DVec2::new(10.4, 6.2),
                DVec2::new(14.7, 7.9),
                DVec2::new(11.0, 10.6),
            ],
            [
                DVec2::new(4.0, 4.0),
                DVec2::new(5.0, 4.0),
                DVec2::new(4.0, 5.0),
            ],
            [
                DVec2::new(2.25, 3.5),
                DVec2::new(8.75, 3.5),
                DVec2::new(5.5, 3.5001),
            ],
        ];
        for tiled in [false, true] {
            let map = PixelMap {
                image: &image,
                to_pixel: DAffine2::IDENTITY,
                scale: 0.8,
                tiled,
            };
            for q in faces {
                for z in [[0.0, 0.0, 0.0], [0.3, 0.5, 0.1], [0.8, 0.0, 0.4]] {
                    let m = dense_max(&map, q, z);
                    assert_eq!(map.departs(q, z, m - 1e-9), Some(true), "{q:?} {z:?} {m}");
                    assert_eq!(map.departs(q, z, m + 0.01), Some(false), "{q:?} {z:?} {m}");
                }
            }
        }
    }

    /// A tiled face moved by whole tiles, far out or below zero, gets the verdict it gets
    /// next to the image (the test moves it back exactly), and `floor` is the floor.
    #[test]
    fn a_tiled_face_far_from_the_image_is_tested_as_near_it() {
        let image = noise();
        let map = tiled(&image, 0.8);
        let q = [
            DVec2::new(1.2, 1.7),
            DVec2::new(6.9, 2.3),
            DVec2::new(3.1, 7.4),
        ];
        let z = [0.3, 0.5, 0.1];
        let m = dense_max(&map, q, z);
        for tiles in [DVec2::new(700.0, -3.0), DVec2::new(-41.0, 250.0)] {
            let moved = q.map(|p| p + tiles * DVec2::new(13.0, 9.0));
            assert_eq!(map.departs(moved, z, m - 1e-9), Some(true));
            assert_eq!(map.departs(moved, z, m + 0.01), Some(false));
        }
        for x in [-2.5, -2.0, -0.0, 0.0, 0.25, 3.0, 1e12, -1e12] {
            assert_eq!(floor(x) as f64, x.floor(), "{x}");
        }
    }

    /// A face larger than the exact test takes is left undecided.
    #[test]
    fn a_face_too_large_is_not_decided() {
        let image = noise();
        let map = tiled(&image, 1.0);
        let side = MAX_PIXELS_PER_SIDE + 1.0;
        let q = [DVec2::ZERO, DVec2::new(side, 0.0), DVec2::new(0.0, 1.0)];
        assert_eq!(map.departs(q, [0.0; 3], 0.1), None);
    }
}
