//! Procedural height maps, written as gray PNGs: knurling, dots, brick, value noise and a
//! 16-bit ramp, for the examples, the tests and the benchmarks (the project's own images are
//! made by this code, not shipped).
//!
//! Every generator returns a [`GrayImage`]: samples row-major from the top row, 8 or 16 bits,
//! optionally with alpha; [`GrayImage::encode`] writes it with the `png` crate. Generators are
//! deterministic (noise from a fixed seed).

/// A gray image to be written as a PNG.
#[derive(Clone, Debug, PartialEq)]
pub struct GrayImage {
    /// Pixels per row.
    pub columns: u32,
    /// Rows.
    pub rows: u32,
    /// 8 or 16.
    pub bits: u8,
    /// Gray samples, row-major from the top, each below `2^bits`.
    pub gray: Vec<u16>,
    /// Alpha samples, if the image has alpha.
    pub alpha: Option<Vec<u16>>,
}

impl GrayImage {
    /// An image of `columns × rows` whose gray at `(i, j)` is `level(i, j)` in `[0, 1]`,
    /// quantised to `bits` (8 or 16).
    pub fn from_fn(columns: u32, rows: u32, bits: u8, level: impl Fn(u32, u32) -> f64) -> Self {
        let max = if bits == 16 { 65_535.0 } else { 255.0 };
        let mut gray = Vec::with_capacity(columns as usize * rows as usize);
        for j in 0..rows {
            for i in 0..columns {
                gray.push((level(i, j).clamp(0.0, 1.0) * max).round() as u16);
            }
        }
        GrayImage {
            columns,
            rows,
            bits: if bits == 16 { 16 } else { 8 },
            gray,
            alpha: None,
        }
    }

    /// The PNG file's bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.columns, self.rows);
            encoder.set_color(if self.alpha.is_some() {
                png::ColorType::GrayscaleAlpha
            } else {
                png::ColorType::Grayscale
            });
            encoder.set_depth(if self.bits == 16 {
                png::BitDepth::Sixteen
            } else {
                png::BitDepth::Eight
            });
            let mut data = Vec::new();
            for (k, &g) in self.gray.iter().enumerate() {
                let mut push = |v: u16| {
                    if self.bits == 16 {
                        data.extend_from_slice(&v.to_be_bytes());
                    } else {
                        data.push(v as u8);
                    }
                };
                push(g);
                if let Some(a) = &self.alpha {
                    push(a[k]);
                }
            }
            // Writing to a Vec cannot fail, and the data has the header's size.
            let mut writer = encoder.write_header().expect("PNG header to memory");
            writer
                .write_image_data(&data)
                .expect("PNG data of the header's size");
        }
        out
    }
}

/// Diamond knurling, `n × n` pixels, `ridges` diamonds across: two crossed families of
/// triangle-wave ridges, their maximum the height (pyramids with sharp crests).
pub fn knurl(n: u32, ridges: u32) -> GrayImage {
    let period = f64::from(n) / f64::from(ridges.max(1));
    let wave = |t: f64| 1.0 - (2.0 * (t / period - (t / period).floor()) - 1.0).abs();
    GrayImage::from_fn(n, n, 8, |i, j| {
        let (x, y) = (f64::from(i) + 0.5, f64::from(j) + 0.5);
        wave(x + y).min(wave(x - y + f64::from(n)))
    })
}

/// Round dots (half spheres) on a black ground, `n × n` pixels, `count × count` dots.
pub fn dots(n: u32, count: u32) -> GrayImage {
    let period = f64::from(n) / f64::from(count.max(1));
    let radius = 0.35 * period;
    GrayImage::from_fn(n, n, 8, |i, j| {
        let local = |t: f64| (t % period) - period / 2.0;
        let (x, y) = (local(f64::from(i) + 0.5), local(f64::from(j) + 0.5));
        let d2 = (x * x + y * y) / (radius * radius);
        if d2 < 1.0 { (1.0 - d2).sqrt() } else { 0.0 }
    })
}

/// Running-bond brickwork, `n × n` pixels, `courses` courses: raised bricks with mortar
/// grooves one sixteenth of a course wide.
pub fn brick(n: u32, courses: u32) -> GrayImage {
    let course = f64::from(n) / f64::from(courses.max(1));
    let length = 2.0 * course;
    let mortar = course / 16.0;
    GrayImage::from_fn(n, n, 8, |i, j| {
        let (x, y) = (f64::from(i) + 0.5, f64::from(j) + 0.5);
        let row = (y / course).floor();
        let shift = if row as i64 % 2 == 0 {
            0.0
        } else {
            length / 2.0
        };
        let (u, v) = ((x + shift) % length, y % course);
        let edge = u.min(length - u).min(v).min(course - v);
        (edge / mortar).clamp(0.0, 1.0)
    })
}

/// Smooth value noise, `n × n` pixels, 16 bits: a lattice of random values every `cell`
/// pixels (from `seed`), interpolated with a smoothstep, `octaves` octaves summed.
pub fn noise(n: u32, cell: u32, octaves: u32, seed: u64) -> GrayImage {
    let hash = |x: i64, y: i64, o: u32| {
        let mut h = seed
            ^ (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ u64::from(o).wrapping_mul(0x1656_67B1_9E37_79F9);
        h ^= h >> 33;
        h = h.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        h ^= h >> 33;
        (h >> 11) as f64 / (1u64 << 53) as f64
    };
    let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
    GrayImage::from_fn(n, n, 16, |i, j| {
        let (mut sum, mut weight, mut total) = (0.0, 1.0, 0.0);
        for o in 0..octaves.max(1) {
            let c = f64::from(cell.max(1)) / f64::from(1u32 << o.min(16));
            let (x, y) = (f64::from(i) / c, f64::from(j) / c);
            let (x0, y0) = (x.floor(), y.floor());
            let (fx, fy) = (smooth(x - x0), smooth(y - y0));
            let (x0, y0) = (x0 as i64, y0 as i64);
            let top = hash(x0, y0, o) * (1.0 - fx) + hash(x0 + 1, y0, o) * fx;
            let bottom = hash(x0, y0 + 1, o) * (1.0 - fx) + hash(x0 + 1, y0 + 1, o) * fx;
            sum += weight * (top * (1.0 - fy) + bottom * fy);
            total += weight;
            weight *= 0.5;
        }
        sum / total
    })
}

/// A 16-bit ramp `columns` wide and `rows` tall: pixel `(i, j)` has gray `first + i` (one
/// 16-bit step per column).
pub fn ramp16(columns: u32, rows: u32, first: u16) -> GrayImage {
    let gray = (0..rows)
        .flat_map(|_| (0..columns).map(move |i| first.saturating_add(i.min(65_535) as u16)))
        .collect();
    GrayImage {
        columns,
        rows,
        bits: 16,
        gray,
        alpha: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::image::decode;
    use std::path::Path;

    #[test]
    fn written_images_decode_to_their_levels() {
        for img in [knurl(32, 4), dots(32, 2), brick(32, 4), noise(32, 8, 3, 7)] {
            let max = if img.bits == 16 { 65_535.0 } else { 255.0 };
            let back = decode(&img.encode(), Path::new("m.png")).expect("decodes");
            assert_eq!((back.columns, back.rows, back.bits), (32, 32, img.bits));
            for (h, g) in back.heights.iter().zip(&img.gray) {
                assert_eq!(*h, f64::from(*g) / max);
            }
        }
    }

    #[test]
    fn alpha_is_written_and_read() {
        let mut img = ramp16(4, 1, 100);
        img.alpha = Some(vec![0, 65_535, 65_535, 0]);
        let back = decode(&img.encode(), Path::new("a.png")).expect("decodes");
        assert!(back.has_alpha);
        assert_eq!(back.mask, vec![false, true, true, false]);
        assert_eq!(back.heights[0], 0.0);
        assert_eq!(back.heights[1], 101.0 / 65_535.0);
    }
}
