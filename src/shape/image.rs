//! Height-map units: a grayscale PNG read as a height field and its outline.
//!
//! An image unit is `columns × rows` pixels laid out `width × height` (length units) around
//! the unit's origin. Its gray levels are heights between 0 and 1 (times the element's
//! depth, in [`crate::texture::height`]); its outline is where those heights can be non-zero.
//!
//! # Frame
//! The image's centre is the unit's origin; its columns run along +X (the pattern's first
//! axis) and its first row is its top, at +Y, as the picture looks seen from outside the
//! surface. Pixel `(i, j)` (column `i`, row `j`, from 0) is `sx = width / columns` by
//! `sy = height / rows` and its centre is at
//! `x = (i + ½)·sx − width/2`, `y = height/2 − (j + ½)·sy`.
//!
//! # Steps
//! 1. [`decode`]: the `png` crate reads the header; an image wider or taller than
//!    [`MAX_IMAGE_SIDE`] pixels is refused before any pixel is decoded. Gray images of 1, 2,
//!    4, 8 or 16 bits, with or without alpha, are accepted (low bit depths expanded to 8 bits,
//!    16 bits kept); colour and palette images are refused with a message saying so.
//! 2. Each pixel's height is `gray · alpha` scaled to `[0, 1]` (`gray / (2^bits − 1)`, so a
//!    16-bit image keeps its 65 536 levels), and its mask says whether it belongs to the unit:
//!    its alpha is non-zero (an image with alpha), else its gray is non-zero (the non-black
//!    area), or every pixel with [`ImageOutline::Rect`].
//! 3. [`HeightImage::sample`] interpolates heights bilinearly between pixel centres; outside
//!    the pixels the image is padded with zero, so the height falls to zero over the half
//!    pixel beyond the image's edge.
//! 4. [`HeightImage::outline`]: the cells of the pixel-centre lattice (padding included) with a
//!    masked pixel at one of their corners, unioned into polygons (i_overlay). Every edge of
//!    that outline joins two pixel centres that are not masked, whose heights are zero, so the
//!    bilinear height is exactly zero all along the outline: a unit's border stays on the
//!    surface. Cells that touch only at a corner get one of their two common neighbours added
//!    (a zero-height cell), so that no outline pinches to a point.
//!
//! # Limits
//! [`MAX_IMAGE_SIDE`] pixels a side, the file itself under the side-file size cap
//! ([`crate::io::file::FileLimits`]), and at most [`MAX_OUTLINE_VERTICES`] outline vertices.
//!
//! # Complexity
//! Linear in the pixels for decoding and the outline (plus i_overlay's union of one rectangle
//! per run of cells in a row); a sample is constant time.
//!
//! # References
//! PNG (Third Edition), W3C Recommendation 2025, §7–§9 (colour types, bit depths, alpha).
//!
//! # Errors
//! [`ImageError::Decode`] (not a PNG, or broken), [`ImageError::Format`] (colour),
//! [`ImageError::TooLarge`], [`ImageError::Empty`] (nothing masked) and
//! [`ImageError::TooComplex`].

use super::{PolygonWithHoles, Shape, ShapeError};
use crate::io::file::{FileError, SideFiles};
use crate::vocab::ImageOutline;
use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::float::simplify::SimplifyShape;
use std::path::{Path, PathBuf};

/// The most pixels an image unit may have along either side.
pub const MAX_IMAGE_SIDE: u32 = 4096;

/// The most vertices an image unit's outline may have.
pub const MAX_OUTLINE_VERTICES: usize = 100_000;

/// A decoded gray image: per pixel, row-major from the top row, its height in `[0, 1]` and
/// whether it is masked (part of the unit).
#[derive(Clone, Debug, PartialEq)]
pub struct Decoded {
    /// Pixels per row.
    pub columns: u32,
    /// Rows.
    pub rows: u32,
    /// Bits per gray sample after expansion: 8 or 16.
    pub bits: u8,
    /// `gray · alpha`, each scaled to `[0, 1]`.
    pub heights: Vec<f64>,
    /// Whether an alpha channel was present.
    pub has_alpha: bool,
    /// Per pixel: its alpha is non-zero (with alpha), or its gray is (without).
    pub mask: Vec<bool>,
}

/// Decodes a gray PNG; `path` names it in errors. See the module docs.
///
/// # Errors
/// [`ImageError::Decode`], [`ImageError::Format`], [`ImageError::TooLarge`].
pub fn decode(data: &[u8], path: &Path) -> Result<Decoded, ImageError> {
    let broken = |e: png::DecodingError| ImageError::Decode {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let too_large = |columns, rows| ImageError::TooLarge {
        path: path.to_owned(),
        columns,
        rows,
        limit: MAX_IMAGE_SIDE,
    };
    let mut decoder = png::Decoder::new(std::io::Cursor::new(data));
    decoder.set_transformations(png::Transformations::EXPAND);
    let side = MAX_IMAGE_SIDE as usize;
    // Two bytes per channel, two channels: what the largest accepted image needs, and a bit.
    decoder.set_limits(png::Limits {
        bytes: side * side * 4 + (1 << 20),
    });
    let mut reader = decoder.read_info().map_err(broken)?;
    let (columns, rows, color) = {
        let info = reader.info();
        (info.width, info.height, info.color_type)
    };
    if columns > MAX_IMAGE_SIDE || rows > MAX_IMAGE_SIDE {
        return Err(too_large(columns, rows));
    }
    if !matches!(
        color,
        png::ColorType::Grayscale | png::ColorType::GrayscaleAlpha
    ) {
        return Err(ImageError::Format {
            path: path.to_owned(),
            found: format!("{color:?}"),
        });
    }
    // A transparency chunk on a gray image is expanded to an alpha channel.
    let has_alpha = reader.output_color_type().0 == png::ColorType::GrayscaleAlpha;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| too_large(columns, rows))?;
    let mut buffer = vec![0u8; size];
    let frame = reader.next_frame(&mut buffer).map_err(broken)?;
    let samples = Samples {
        bytes: &buffer[..frame.buffer_size()],
        bits: match frame.bit_depth {
            png::BitDepth::Sixteen => 16,
            _ => 8,
        },
        channels: if has_alpha { 2 } else { 1 },
        line_size: frame.line_size,
    };
    let (heights, mask) = samples.heights(columns, rows);
    Ok(Decoded {
        columns,
        rows,
        bits: samples.bits,
        heights,
        has_alpha,
        mask,
    })
}

/// A decoded frame's samples: gray, or gray and alpha, of 8 or 16 bits, rows `line_size`
/// bytes apart.
struct Samples<'a> {
    bytes: &'a [u8],
    bits: u8,
    channels: usize,
    line_size: usize,
}

impl Samples<'_> {
    /// The `k`-th sample of the frame.
    fn sample(&self, k: usize) -> u16 {
        if self.bits == 16 {
            let at = 2 * k;
            u16::from_be_bytes([self.bytes[at], self.bytes[at + 1]])
        } else {
            u16::from(self.bytes[k])
        }
    }

    /// Per pixel, row by row from the top, its height (gray over the largest level, times
    /// the alpha's coverage) and whether it lies in the outline (a non-zero alpha, else a
    /// non-black gray).
    fn heights(&self, columns: u32, rows: u32) -> (Vec<f64>, Vec<bool>) {
        let has_alpha = self.channels == 2;
        let bytes_per_sample = usize::from(self.bits / 8);
        let max = f64::from(if self.bits == 16 {
            u16::MAX
        } else {
            u16::from(u8::MAX)
        });
        let pixels = columns as usize * rows as usize;
        let mut heights = Vec::with_capacity(pixels);
        let mut mask = Vec::with_capacity(pixels);
        for j in 0..rows as usize {
            for i in 0..columns as usize {
                let first = (j * self.line_size) / bytes_per_sample + i * self.channels;
                let gray = self.sample(first);
                let alpha = if has_alpha { self.sample(first + 1) } else { 1 };
                let coverage = if has_alpha {
                    f64::from(alpha) / max
                } else {
                    1.0
                };
                heights.push(f64::from(gray) / max * coverage);
                mask.push(if has_alpha { alpha > 0 } else { gray > 0 });
            }
        }
        (heights, mask)
    }
}

/// The height map of an image shape, read as `side` says; `None` for every other shape.
///
/// # Errors
/// [`ShapeError`] for an image that cannot be read (see the module docs) or a size that is not
/// positive.
pub fn height_image(shape: &Shape, side: &SideFiles) -> Result<Option<HeightImage>, ShapeError> {
    let Shape::Image {
        file,
        width,
        height,
        outline,
        ..
    } = shape
    else {
        return Ok(None);
    };
    let positive = |what: &'static str, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(ShapeError::Size { what, value })
        }
    };
    let width = positive("width", *width)?;
    let height = height.map(|h| positive("height", h)).transpose()?;
    let path = side.folder.join(file);
    let data = side.read(file, "an image unit").map_err(|e| match e {
        FileError::Io { source, .. } => ImageError::Io {
            path: path.clone(),
            source,
        },
        source => ImageError::File {
            source: Box::new(source),
        },
    })?;
    let pixels = decode(&data, &path)?;
    Ok(Some(HeightImage::new(pixels, width, height, *outline)))
}

/// Why an image unit could not be read or outlined.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The image file could not be read.
    #[error("{}: cannot read the image file: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The image file is not a PNG the decoder can read (or it is broken).
    #[error("{}: not a readable PNG image: {message}", path.display())]
    Decode {
        /// The file.
        path: PathBuf,
        /// The decoder's message.
        message: String,
    },
    /// The PNG is not a gray image.
    #[error(
        "{}: a height map must be a gray PNG (8 or 16 bits, optionally with alpha), this one is {found}; convert it to grayscale",
        path.display()
    )]
    Format {
        /// The file.
        path: PathBuf,
        /// Its colour type.
        found: String,
    },
    /// The PNG has more pixels along a side than an image unit may.
    #[error(
        "{}: the image is {columns} × {rows} pixels, over the limit of {limit} pixels a side; scale it down",
        path.display()
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its width in pixels.
        columns: u32,
        /// Its height in pixels.
        rows: u32,
        /// The limit, [`MAX_IMAGE_SIDE`].
        limit: u32,
    },
    /// No pixel of the image belongs to the unit.
    #[error(
        "{}: no pixel belongs to the unit (every {} is zero); give the unit some {}, or use \"outline\": \"rect\"",
        path.display(),
        if *alpha { "alpha" } else { "gray level" },
        if *alpha { "opaque pixels" } else { "non-black pixels" }
    )]
    Empty {
        /// The file.
        path: PathBuf,
        /// Whether the image has alpha (which made the outline).
        alpha: bool,
    },
    /// The outline has more vertices than a unit may.
    #[error(
        "{}: the image's outline has {vertices} vertices, more than {limit}; use fewer, larger areas or \"outline\": \"rect\"",
        path.display()
    )]
    TooComplex {
        /// The file.
        path: PathBuf,
        /// Its vertex count.
        vertices: usize,
        /// The limit, [`MAX_OUTLINE_VERTICES`].
        limit: usize,
    },
    /// The image file is not a regular file, is too large, or lies outside the hints file's
    /// folder.
    #[error("{source}")]
    File {
        /// Why it was not read.
        source: Box<FileError>,
    },
}

/// An image unit: its pixels laid out at their size, ready to sample.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightImage {
    /// The decoded pixels.
    pub pixels: Decoded,
    /// Its size along X and Y once placed (length units).
    pub size: DVec2,
    /// Which pixels make the outline.
    pub outline: ImageOutline,
}

impl HeightImage {
    /// The image `width` wide and `height` tall (default: from the aspect ratio).
    pub fn new(pixels: Decoded, width: f64, height: Option<f64>, outline: ImageOutline) -> Self {
        let height =
            height.unwrap_or(width * f64::from(pixels.rows) / f64::from(pixels.columns.max(1)));
        HeightImage {
            pixels,
            size: DVec2::new(width, height),
            outline,
        }
    }

    /// The size of one pixel (length units).
    pub fn pixel(&self) -> DVec2 {
        self.size / DVec2::new(f64::from(self.pixels.columns), f64::from(self.pixels.rows))
    }

    /// The centre of pixel `(i, j)` in the unit's frame (see the module docs).
    pub fn pixel_center(&self, i: u32, j: u32) -> DVec2 {
        let s = self.pixel();
        DVec2::new(
            (f64::from(i) + 0.5) * s.x - self.size.x / 2.0,
            self.size.y / 2.0 - (f64::from(j) + 0.5) * s.y,
        )
    }

    /// The height of pixel `(i, j)`, 0 outside the image.
    fn at(&self, i: i64, j: i64) -> f64 {
        let (c, r) = (i64::from(self.pixels.columns), i64::from(self.pixels.rows));
        if (0..c).contains(&i) && (0..r).contains(&j) {
            self.pixels.heights[(j * c + i) as usize]
        } else {
            0.0
        }
    }

    /// The height in `[0, 1]` at `p` (the unit's frame), interpolated bilinearly between
    /// pixel centres, zero beyond the half pixel around the image.
    pub fn sample(&self, p: DVec2) -> f64 {
        let s = self.pixel();
        let u = (p.x + self.size.x / 2.0) / s.x - 0.5;
        let v = (self.size.y / 2.0 - p.y) / s.y - 0.5;
        let limit = f64::from(MAX_IMAGE_SIDE) + 2.0;
        if !(u.abs() <= limit && v.abs() <= limit) {
            return 0.0;
        }
        let (i, j) = (u.floor(), v.floor());
        let (fu, fv) = (u - i, v - j);
        let (i, j) = (i as i64, j as i64);
        let top = self.at(i, j) * (1.0 - fu) + self.at(i + 1, j) * fu;
        let bottom = self.at(i, j + 1) * (1.0 - fu) + self.at(i + 1, j + 1) * fu;
        top * (1.0 - fv) + bottom * fv
    }

    /// The image's rectangle around its centre, counter-clockwise: a tile of a fill.
    pub fn tile(&self) -> PolygonWithHoles {
        let h = self.size / 2.0;
        PolygonWithHoles {
            outer: vec![
                DVec2::new(-h.x, -h.y),
                DVec2::new(h.x, -h.y),
                DVec2::new(h.x, h.y),
                DVec2::new(-h.x, h.y),
            ],
            holes: Vec::new(),
        }
    }

    /// The height in `[0, 1]` at `p` (the unit's frame) of the image repeated without gaps
    /// (a tile of a fill): bilinear between pixel centres, the pixels of the first column
    /// and row following the last ones, so the tiles meet without a seam.
    pub fn sample_tiled(&self, p: DVec2) -> f64 {
        let s = self.pixel();
        let u = (p.x + self.size.x / 2.0) / s.x - 0.5;
        let v = (self.size.y / 2.0 - p.y) / s.y - 0.5;
        if !(u.is_finite() && v.is_finite()) {
            return 0.0;
        }
        let (c, r) = (
            i64::from(self.pixels.columns.max(1)),
            i64::from(self.pixels.rows.max(1)),
        );
        let (i, j) = (u.floor(), v.floor());
        let (fu, fv) = (u - i, v - j);
        // Whole periods of the image away from the first tile, within i64 range (`%` on
        // floats only where the integer part would not fit).
        let wrap = |x: f64, n: i64| {
            if x.abs() < 1e15 {
                (x as i64).rem_euclid(n)
            } else {
                (x % n as f64) as i64
            }
        };
        let (i, j) = (wrap(i, c), wrap(j, r));
        let at = |i: i64, j: i64| {
            let (i, j) = (i.rem_euclid(c), j.rem_euclid(r));
            self.pixels.heights[(j * c + i) as usize]
        };
        let top = at(i, j) * (1.0 - fu) + at(i + 1, j) * fu;
        let bottom = at(i, j + 1) * (1.0 - fu) + at(i + 1, j + 1) * fu;
        top * (1.0 - fv) + bottom * fv
    }

    /// Whether pixel `(i, j)` belongs to the unit (never outside the image).
    fn masked(&self, i: i64, j: i64) -> bool {
        let (c, r) = (i64::from(self.pixels.columns), i64::from(self.pixels.rows));
        (0..c).contains(&i)
            && (0..r).contains(&j)
            && match self.outline {
                ImageOutline::Rect => true,
                ImageOutline::Auto => self.pixels.mask[(j * c + i) as usize],
            }
    }

    /// The unit's outline; see the module docs, step 4. `path` names the file in errors.
    ///
    /// # Errors
    /// [`ImageError::Empty`] when no pixel is masked, [`ImageError::TooComplex`] for
    /// an outline of more than [`MAX_OUTLINE_VERTICES`] vertices.
    pub fn outline(&self, path: &Path) -> Result<Vec<PolygonWithHoles>, ImageError> {
        // Cell (a, b) of the lattice joins pixel centres (a − 1 .. a, b − 1 .. b); a and b run
        // over 0..=columns and 0..=rows, so the padding ring is included.
        let (nc, nr) = (
            self.pixels.columns as usize + 1,
            self.pixels.rows as usize + 1,
        );
        let mut cells = vec![false; nc * nr];
        for b in 0..nr {
            for a in 0..nc {
                let (i, j) = (a as i64, b as i64);
                cells[b * nc + a] = self.masked(i - 1, j - 1)
                    || self.masked(i, j - 1)
                    || self.masked(i - 1, j)
                    || self.masked(i, j);
            }
        }
        if !cells.iter().any(|&c| c) {
            return Err(ImageError::Empty {
                path: path.to_owned(),
                alpha: self.pixels.has_alpha,
            });
        }
        close_pinches(&mut cells, nc, nr);
        let s = self.pixel();
        // Lattice line k lies at the centre of pixel k − 1 (x) or row k − 1 (y).
        let x = |a: usize| (a as f64 - 0.5) * s.x - self.size.x / 2.0;
        let y = |b: usize| self.size.y / 2.0 - (b as f64 - 0.5) * s.y;
        let mut runs: Vec<Vec<[f64; 2]>> = Vec::new();
        for b in 0..nr {
            let mut a = 0;
            while a < nc {
                if !cells[b * nc + a] {
                    a += 1;
                    continue;
                }
                let start = a;
                while a < nc && cells[b * nc + a] {
                    a += 1;
                }
                let (x0, x1, y0, y1) = (x(start), x(a), y(b + 1), y(b));
                runs.push(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
            }
        }
        let union = runs.simplify_shape(FillRule::NonZero);
        let polygons = super::from_overlay(union);
        let vertices: usize = polygons.iter().map(|p| p.vertices().count()).sum();
        if vertices > MAX_OUTLINE_VERTICES {
            return Err(ImageError::TooComplex {
                path: path.to_owned(),
                vertices,
                limit: MAX_OUTLINE_VERTICES,
            });
        }
        Ok(polygons)
    }
}

/// Adds a cell wherever two cells of `cells` (`nc × nr`) touch only at a corner, until none
/// do: the lower-left of the two common neighbours, a cell whose corners are all zero.
fn close_pinches(cells: &mut [bool], nc: usize, nr: usize) {
    let mut changed = true;
    while changed {
        changed = false;
        for b in 0..nr.saturating_sub(1) {
            for a in 0..nc.saturating_sub(1) {
                let (p, q, r, t) = (
                    b * nc + a,
                    b * nc + a + 1,
                    (b + 1) * nc + a,
                    (b + 1) * nc + a + 1,
                );
                if cells[p] == cells[t] && cells[q] == cells[r] && cells[p] != cells[q] {
                    let add = if cells[p] { r } else { p };
                    cells[add] = true;
                    changed = true;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(columns: u32, rows: u32, heights: Vec<f64>) -> HeightImage {
        let mask = heights.iter().map(|&h| h > 0.0).collect();
        let pixels = Decoded {
            columns,
            rows,
            bits: 8,
            heights,
            has_alpha: false,
            mask,
        };
        HeightImage::new(pixels, f64::from(columns), None, ImageOutline::Auto)
    }

    #[test]
    fn samples_are_the_pixels_at_their_centres_and_zero_half_a_pixel_out() {
        let img = image(3, 2, vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
        for j in 0..2 {
            for i in 0..3 {
                let want = img.pixels.heights[(j * 3 + i) as usize];
                assert!((img.sample(img.pixel_center(i, j)) - want).abs() < 1e-15);
            }
        }
        // Top-left pixel centre is at (-1, 0.5): x = 0.5 - 1.5, y = 1 - 0.5.
        assert_eq!(img.pixel_center(0, 0), DVec2::new(-1.0, 0.5));
        assert_eq!(img.sample(DVec2::new(-2.0, 0.5)), 0.0);
        assert!((img.sample(DVec2::new(-1.5, 0.5)) - 0.05).abs() < 1e-15);
    }

    #[test]
    fn the_outline_runs_where_the_height_is_zero() {
        // A plus of three masked pixels in a 5 × 5 image with a gap.
        let mut h = vec![0.0; 25];
        for k in [7, 11, 12, 13, 17, 4] {
            h[k] = 1.0;
        }
        let img = image(5, 5, h);
        let outline = img.outline(Path::new("t.png")).expect("outline");
        for p in &outline {
            for ring in std::iter::once(&p.outer).chain(&p.holes) {
                for k in 0..ring.len() {
                    let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                    for t in [0.0, 0.25, 0.5, 0.75] {
                        assert_eq!(img.sample(a.lerp(b, t)), 0.0, "{a} {b}");
                    }
                }
            }
        }
        assert!(crate::shape::area(&outline) > 0.0);
    }

    #[test]
    fn diagonal_neighbours_do_not_pinch() {
        let img = image(2, 2, vec![1.0, 0.0, 0.0, 1.0]);
        let outline = img.outline(Path::new("t.png")).expect("outline");
        assert_eq!(outline.len(), 1);
        let ring = &outline[0].outer;
        let mut q: Vec<_> = ring
            .iter()
            .map(|p| [p.x.to_bits(), p.y.to_bits()])
            .collect();
        q.sort_unstable();
        q.dedup();
        assert_eq!(q.len(), ring.len(), "a vertex repeats: the outline pinches");
    }

    #[test]
    fn an_image_with_nothing_masked_is_empty() {
        let img = image(2, 2, vec![0.0; 4]);
        assert!(matches!(
            img.outline(Path::new("t.png")),
            Err(ImageError::Empty { .. })
        ));
    }
}
