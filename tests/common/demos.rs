//! Seeded random demonstrations on real meshes, as a new user would try them: what
//! `examples/random_demos.rs` and the `random_demos` test share.
//!
//! The meshes are CGAL's sample data (Debian's `libcgal-demo`, whose `data.tar.gz` holds OFF
//! files: armadillo, bunny, camel, a double torus, elephant, fandisk, a knot, …) and
//! PrusaSlicer's shape gallery (Debian's `prusa-slicer`, `shapes/*.stl`). An OFF mesh is read
//! here (a small reader: vertices, then polygons fanned into triangles), scaled so that its
//! largest side is 60 mm and written as binary STL to a temporary folder.
//!
//! Each run picks, from a fixed seed, a point on the surface (area-weighted) and a tangent
//! direction, and demonstrates three round dome units 1/30 of the model's largest side across,
//! 1.7 unit sizes apart along the surface: the second along the direction, the third either
//! beyond it (a line) or square to it (a grid), alternately. Region and pattern are `auto`.

use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;
use tabby::io::stl;
use tabby::mesh::bvh::Bvh;
use tabby::mesh::{Mesh, Vec3};

/// CGAL's sample meshes used, as paths inside its `data.tar.gz`.
pub const CGAL: [&str; 9] = [
    "data/meshes/armadillo.off",
    "data/meshes/bunny00.off",
    "data/meshes/camel.off",
    "data/meshes/double-torus-example.off",
    "data/meshes/elephant.off",
    "data/meshes/fandisk.off",
    "data/meshes/knot1.off",
    "data/meshes/eight.off",
    "data/meshes/cow.off",
];
pub const CGAL_DATA: &str = "/usr/share/doc/libcgal-dev/data.tar.gz";

/// PrusaSlicer's gallery shapes used.
pub const PRUSA: [&str; 10] = [
    "box",
    "bunny",
    "cone",
    "cylinder",
    "sphere",
    "torus",
    "pyramid",
    "M3_hex_nut",
    "M3x10_screw",
    "helper_disk",
];
pub const PRUSA_SHAPES: &str = "/usr/share/PrusaSlicer/shapes";

/// The largest side OFF meshes are scaled to, in millimetres.
pub const OFF_SIZE: f64 = 60.0;

/// A mesh from OFF text: `OFF`, counts, vertices, then polygons (fanned).
pub fn read_off(text: &str) -> Result<Mesh, String> {
    let mut words = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(str::split_whitespace);
    if words.next() != Some("OFF") {
        return Err("no OFF header".into());
    }
    let mut number = || -> Result<f64, String> {
        let w = words.next().ok_or("the file ends early")?;
        w.parse::<f64>().map_err(|e| format!("{w}: {e}"))
    };
    let (nv, nf) = (number()? as usize, number()? as usize);
    number()?;
    let mut positions = Vec::with_capacity(nv);
    for _ in 0..nv {
        positions.push(Vec3::new(number()?, number()?, number()?));
    }
    let mut triangles = Vec::with_capacity(nf);
    for _ in 0..nf {
        let n = number()? as usize;
        let ring: Vec<u32> = (0..n)
            .map(|_| number().map(|i| i as u32))
            .collect::<Result<_, _>>()?;
        if ring.iter().any(|&i| i as usize >= nv) {
            return Err("an index is out of range".into());
        }
        for k in 1..n.saturating_sub(1) {
            triangles.push([ring[0], ring[k], ring[k + 1]]);
        }
    }
    Ok(Mesh::new(positions, triangles))
}

/// The meshes as STL files in `dir` (CGAL's, scaled) or in place (PrusaSlicer's), with their
/// names, and what is missing of the data, as the package to install.
pub fn prepare(dir: &Path) -> (Vec<(String, PathBuf)>, Vec<&'static str>) {
    let mut out = Vec::new();
    let mut missing = Vec::new();
    let unpacked = Command::new("tar")
        .args(["xzf", CGAL_DATA, "-C"])
        .arg(dir)
        .args(CGAL)
        .status();
    if !unpacked.is_ok_and(|s| s.success()) {
        missing.push("libcgal-demo");
    }
    for path in CGAL {
        out.extend(scaled_off(dir, path));
    }
    for name in PRUSA {
        let file = Path::new(PRUSA_SHAPES).join(format!("{name}.stl"));
        if file.exists() {
            out.push((format!("prusa-{name}"), file));
        } else if !missing.contains(&"prusa-slicer") {
            missing.push("prusa-slicer");
        }
    }
    (out, missing)
}

/// CGAL's mesh `path` (one of [`CGAL`]) unpacked into `dir`, scaled as [`prepare`] scales it
/// and written as STL; `None` where `libcgal-demo`'s data is not installed.
#[allow(dead_code)] // the tests use it; examples/random_demos.rs, which shares this file, does not
pub fn cgal_stl(dir: &Path, path: &str) -> Option<PathBuf> {
    let unpacked = Command::new("tar")
        .args(["xzf", CGAL_DATA, "-C"])
        .arg(dir)
        .arg(path)
        .status();
    if !unpacked.is_ok_and(|s| s.success()) {
        eprintln!("skipped: CGAL's {path} is not installed (libcgal-demo)");
        return None;
    }
    scaled_off(dir, path).map(|(_, file)| file)
}

/// The OFF mesh `dir/path` scaled so that its largest side is [`OFF_SIZE`], from the origin,
/// written as `dir/<stem>.stl`; its name and file, or `None` if it cannot be read.
fn scaled_off(dir: &Path, path: &str) -> Option<(String, PathBuf)> {
    let name = Path::new(path)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(path)
        .to_owned();
    let text = std::fs::read_to_string(dir.join(path)).ok()?;
    let mut mesh = read_off(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    let b = mesh.bounds();
    let scale = OFF_SIZE / (b.max - b.min).max_element();
    for p in &mut mesh.positions {
        *p = (*p - b.min) * scale;
    }
    let file = dir.join(format!("{name}.stl"));
    std::fs::write(&file, stl::write_binary(&mesh, &name)).expect("a temp file");
    Some((name, file))
}

/// SplitMix64: a small seeded generator.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Walks `distance` along the surface from `from` in tangent direction `dir`, in small steps
/// each projected back onto the mesh.
pub fn walk(mesh: &Mesh, bvh: &Bvh, from: Vec3, dir: Vec3, distance: f64) -> Vec3 {
    let steps = 16;
    let (mut q, mut t) = (from, dir);
    for _ in 0..steps {
        let Some(hit) = bvh.closest_point(mesh, q + t * (distance / steps as f64)) else {
            return q;
        };
        let n = mesh.face_cross(hit.face as usize).normalize_or_zero();
        t = (t - n * t.dot(n)).normalize_or(t);
        q = hit.point;
    }
    q
}

/// The three demonstrated points of run `seed` on `mesh`, `spacing` apart.
pub fn demonstration(mesh: &Mesh, seed: u64, spacing: f64) -> [Vec3; 3] {
    let mut rng = Rng(seed.wrapping_mul(0x2545_f491_4f6c_dd1d) ^ mesh.triangles.len() as u64);
    let areas: Vec<f64> = (0..mesh.triangles.len())
        .map(|f| mesh.face_cross(f).length())
        .collect();
    let total: f64 = areas.iter().sum();
    let mut pick = rng.next() * total;
    let face = areas
        .iter()
        .position(|&a| {
            pick -= a;
            pick <= 0.0
        })
        .unwrap_or(areas.len() - 1);
    let (mut u, mut v) = (rng.next(), rng.next());
    if u + v > 1.0 {
        (u, v) = (1.0 - u, 1.0 - v);
    }
    let [a, b, c] = mesh.corners(face);
    let p0 = a + (b - a) * u + (c - a) * v;
    let n = mesh.face_cross(face).normalize_or_zero();
    let angle = rng.next() * std::f64::consts::TAU;
    let e1 = (b - a).normalize_or_zero();
    let e2 = n.cross(e1);
    let t = e1 * angle.cos() + e2 * angle.sin();
    let bvh = Bvh::new(mesh);
    let p1 = walk(mesh, &bvh, p0, t, spacing);
    let p2 = if seed.is_multiple_of(2) {
        walk(mesh, &bvh, p0, t, 2.0 * spacing)
    } else {
        walk(mesh, &bvh, p0, n.cross(t), spacing)
    };
    [p0, p1, p2]
}

/// What every run demonstrates.
pub struct Demo {
    /// How many units (2 or 3).
    pub units: usize,
    /// The profile's name.
    pub profile: String,
}

/// The hints of a run: units `size` across at `points`, region and pattern `auto`.
pub fn hints(size: f64, points: &[Vec3], demo: &Demo) -> String {
    let value = json!({
        "version": 1,
        "units": "mm",
        "textures": [{
            "element": {
                "shape": { "circle": { "diameter": size } },
                "kind": "bump",
                "depth": 0.2 * size,
                "profile": demo.profile,
            },
            "demonstration": points[..demo.units].iter().map(|p| json!({ "at": p.to_array() })).collect::<Vec<_>>(),
        }]
    });
    serde_json::to_string_pretty(&value).expect("JSON")
}
