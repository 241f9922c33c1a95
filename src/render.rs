//! A small software rasterizer for previews: a mesh with a colour per face, seen along a
//! direction in orthographic projection, flat-shaded by a light at the eye, written as PNG.
//!
//! Each triangle is projected to the image plane and filled by its edge functions over its
//! pixel box, keeping the nearest surface per pixel (a depth buffer). The PNG writer emits one
//! 8-bit RGB image: signature, `IHDR`, one zlib-compressed `IDAT` with filter 0 on every row,
//! and `IEND`, each chunk with its CRC-32 (ISO 3309, as the PNG specification asks).
//!
//! A height map's relief is shaded twice over: by the light, as every face is, and by its
//! colour, [`blend`]ed from the surface's colour at height zero to the unit colour at the full
//! depth by each face's mean height over the face of the mesh it stands on
//! ([`height_fractions`]).
//!
//! # Complexity
//!
//! O(triangles + covered pixels).

use crate::index::OptIndex;
use crate::mesh::{Mesh, Vec3};
use flate2::Compression;
use flate2::write::ZlibEncoder;
use std::io::Write;

/// An 8-bit RGB image, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// `width × height` pixels, row by row.
    pub pixels: Vec<[u8; 3]>,
}

/// Where the camera looks from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The direction the camera looks in (from the eye into the scene).
    pub forward: Vec3,
    /// Roughly up in the image; made orthogonal to `forward`.
    pub up: Vec3,
}

/// The background colour.
pub const BACKGROUND: [u8; 3] = [246, 246, 242];

impl View {
    /// The unit forward direction (−Z when it has none), the up direction made orthogonal to
    /// it (any, when parallel), and right.
    fn frame(&self) -> [Vec3; 3] {
        let forward = self.forward.normalize_or_zero();
        let forward = if forward == Vec3::ZERO {
            Vec3::NEG_Z
        } else {
            forward
        };
        let mut up = self.up - forward * self.up.dot(forward);
        if up.length_squared() < 1e-12 {
            up = forward.any_orthonormal_vector();
        }
        let up = up.normalize();
        [forward, up, forward.cross(up)]
    }
}

/// Renders `mesh` with `face_colors[f]` for face `f`, fitted into a `width × height` image
/// with a small margin.
pub fn render(mesh: &Mesh, face_colors: &[[u8; 3]], view: &View, width: u32, height: u32) -> Image {
    let [forward, up, right] = view.frame();
    let project = |p: Vec3| (p.dot(right), p.dot(up), p.dot(forward));
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for &p in &mesh.positions {
        let (x, y, _) = project(p);
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    let (w, h) = (f64::from(width), f64::from(height));
    let span = ((hi.0 - lo.0) / w)
        .max((hi.1 - lo.1) / h)
        .max(f64::MIN_POSITIVE)
        * 1.08;
    let centre = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    let to_screen = |p: Vec3| {
        let (x, y, z) = project(p);
        (
            (x - centre.0) / span + w / 2.0,
            h / 2.0 - (y - centre.1) / span,
            z,
        )
    };
    let mut pixels = vec![BACKGROUND; (width * height) as usize];
    let mut depth = vec![f64::INFINITY; pixels.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let n = mesh.face_cross(t).normalize_or_zero();
        let facing = -n.dot(forward);
        let light = if facing > 0.0 {
            0.3 + 0.7 * facing
        } else {
            0.2
        };
        let base = face_colors.get(t).copied().unwrap_or([200, 200, 200]);
        let color = base.map(|c| (f64::from(c) * light).round().clamp(0.0, 255.0) as u8);
        let [a, b, c] = tri.map(|v| to_screen(mesh.positions[v as usize]));
        let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        if area.abs() < 1e-12 {
            continue;
        }
        let x0 = a.0.min(b.0).min(c.0).floor().max(0.0) as u32;
        let x1 = (a.0.max(b.0).max(c.0).ceil().min(w - 1.0)).max(0.0) as u32;
        let y0 = a.1.min(b.1).min(c.1).floor().max(0.0) as u32;
        let y1 = (a.1.max(b.1).max(c.1).ceil().min(h - 1.0)).max(0.0) as u32;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                let e = |p: (f64, f64, f64), q: (f64, f64, f64)| {
                    ((q.0 - p.0) * (py - p.1) - (q.1 - p.1) * (px - p.0)) / area
                };
                let (wa, wb, wc) = (e(b, c), e(c, a), e(a, b));
                if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                    continue;
                }
                let z = wa * a.2 + wb * b.2 + wc * c.2;
                let i = (y * width + x) as usize;
                if z < depth[i] {
                    depth[i] = z;
                    pixels[i] = color;
                }
            }
        }
    }
    Image {
        width,
        height,
        pixels,
    }
}

/// `low` blended into `high` by `t` (clamped to `[0, 1]`; NaN is 0).
pub fn blend(low: [u8; 3], high: [u8; 3], t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
    [
        mix(low[0], high[0]),
        mix(low[1], high[1]),
        mix(low[2], high[2]),
    ]
}

/// Per face of `raised` (a relief made on `base`), its mean height over the plane of the face
/// of `base` it stands on (`origin[f]`), as a fraction of `depth`: `None` for a face with no
/// such face (none, or out of range) or a depth that is not positive.
///
/// Vertices of a relief move along blended normals that stay within a few degrees of their
/// face's on the meshes a texture goes on, so the distance to the plane is the height the map
/// gave them to within that angle's cosine.
pub fn height_fractions(
    raised: &Mesh,
    base: &Mesh,
    origin: &[OptIndex],
    depth: f64,
) -> Vec<Option<f64>> {
    (0..raised.triangles.len())
        .map(|f| {
            let o = origin.get(f)?.index()?;
            if o >= base.triangles.len() || !(depth.is_finite() && depth > 0.0) {
                return None;
            }
            let n = base.face_cross(o).normalize_or_zero();
            if n == Vec3::ZERO {
                return None;
            }
            let on = base.positions[base.triangles[o][0] as usize];
            let corners = raised.corners(f);
            let mean = corners.iter().map(|p| (*p - on).dot(n)).sum::<f64>() / 3.0;
            Some(mean.abs() / depth)
        })
        .collect()
}

impl Image {
    /// The image as a PNG file.
    pub fn to_png(&self) -> Vec<u8> {
        let mut raw = Vec::with_capacity(self.pixels.len() * 3 + self.height as usize);
        for row in self.pixels.chunks(self.width.max(1) as usize) {
            raw.push(0);
            raw.extend(row.iter().flatten());
        }
        let mut z = ZlibEncoder::new(Vec::new(), Compression::new(6));
        z.write_all(&raw).expect("writing to memory");
        let idat = z.finish().expect("writing to memory");
        let mut ihdr = Vec::with_capacity(13);
        ihdr.extend(self.width.to_be_bytes());
        ihdr.extend(self.height.to_be_bytes());
        ihdr.extend([8, 2, 0, 0, 0]);
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        chunk(&mut out, b"IHDR", &ihdr);
        chunk(&mut out, b"IDAT", &idat);
        chunk(&mut out, b"IEND", &[]);
        out
    }
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend((data.len() as u32).to_be_bytes());
    let mut crc = flate2::Crc::new();
    crc.update(kind);
    crc.update(data);
    out.extend(kind);
    out.extend(data);
    out.extend(crc.sum().to_be_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives::cube;

    #[test]
    fn a_cube_seen_along_its_axis_fills_a_square() {
        let mesh = cube(10.0);
        let colors = vec![[255, 0, 0]; 12];
        let view = View {
            forward: Vec3::NEG_Z,
            up: Vec3::Y,
        };
        let img = render(&mesh, &colors, &view, 100, 100);
        let lit = img.pixels.iter().filter(|p| **p != BACKGROUND).count();
        // The square spans 1/1.08 of the image side.
        let expected = (100.0 / 1.08f64).powi(2);
        assert!(
            (lit as f64 / expected - 1.0).abs() < 0.05,
            "{lit} vs {expected}"
        );
        // Facing the light: full red.
        assert_eq!(img.pixels[50 * 100 + 50], [255, 0, 0]);
    }

    #[test]
    fn heights_over_the_base_faces_are_fractions_of_the_depth() {
        let base = cube(10.0);
        let mut raised = base.clone();
        // Raise the whole cube's top (z = 10) by 0.25: its two faces stand on themselves.
        for p in &mut raised.positions {
            if p.z > 9.0 {
                p.z += 0.25;
            }
        }
        let origin: Vec<OptIndex> = (0..12).map(OptIndex::some).collect();
        let fractions = height_fractions(&raised, &base, &origin, 0.5);
        for (f, t) in raised.triangles.iter().zip(&fractions) {
            let top = f.iter().all(|&v| raised.positions[v as usize].z > 9.0);
            if top {
                assert!((t.expect("a height") - 0.5).abs() < 1e-12, "{t:?}");
            }
        }
        assert_eq!(
            height_fractions(&raised, &base, &[OptIndex::NONE; 12], 0.5)[0],
            None
        );
        assert_eq!(blend([0, 0, 0], [200, 100, 50], 0.5), [100, 50, 25]);
        assert_eq!(blend([0, 0, 0], [200, 100, 50], f64::NAN), [0, 0, 0]);
    }

    #[test]
    fn the_png_has_its_chunks_and_checksums() {
        let img = Image {
            width: 2,
            height: 1,
            pixels: vec![[1, 2, 3], [4, 5, 6]],
        };
        let png = img.to_png();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&png[12..16], b"IHDR");
        // IHDR's CRC over "IHDR" and its 13 bytes.
        let mut crc = flate2::Crc::new();
        crc.update(&png[12..29]);
        assert_eq!(&png[29..33], crc.sum().to_be_bytes());
        assert_eq!(&png[png.len() - 8..png.len() - 4], b"IEND");
        // The IEND CRC is the well-known constant.
        assert_eq!(&png[png.len() - 4..], [0xae, 0x42, 0x60, 0x82]);
    }
}
