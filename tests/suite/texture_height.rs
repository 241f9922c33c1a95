//! Image units (height maps): the surface reproduces the image at its pixel centres, keeps a
//! 16-bit image's steps, stays within the tolerance elsewhere, and, through the binary on a
//! cylinder, passes our checker, lib3mf, trimesh and PrusaSlicer; bad images are exit 2.

use crate::common;
use crate::common::texture::plane_region;
use glam::DVec2;
use serde_json::json;
use std::path::Path;
use std::sync::Arc;
use tabby::mesh::Mesh;
use tabby::shape::heightmaps::{self, GrayImage};
use tabby::shape::image::{HeightImage, decode};
use tabby::shape::{Placed, PolygonWithHoles};
use tabby::texture::height::{self, HeightOptions, ImageUnits, UnitFrame};
use tabby::texture::{Relief, UvRegion};
use tabby::vocab::ImageOutline;

/// The plate's side (mm), its unit at the centre.
const PLATE: u32 = 24;
const CENTER: DVec2 = DVec2::new(12.0, 12.0);

/// The relief of one image unit `width` wide at the centre of a flat 1 mm grid plate.
fn plate_relief(
    img: &GrayImage,
    width: f64,
    outline: ImageOutline,
    options: &HeightOptions,
) -> (Relief, Arc<HeightImage>) {
    let mesh = common::flat_grid(PLATE, PLATE, 1.0);
    let (faces, uvs) = plane_region(&mesh, 0.0);
    let pixels = decode(&img.encode(), Path::new("plate.png")).expect("decodes");
    let image = Arc::new(HeightImage::new(pixels, width, None, outline));
    let shape: Vec<PolygonWithHoles> = image.outline(Path::new("plate.png")).expect("outline");
    let placed: Vec<Placed> = shape
        .iter()
        .map(|p| Placed {
            unit: 0,
            outer: p.outer.iter().map(|&q| q + CENTER).collect(),
            holes: p
                .holes
                .iter()
                .map(|h| h.iter().map(|&q| q + CENTER).collect())
                .collect(),
        })
        .collect();
    let units = ImageUnits {
        image: image.clone(),
        frames: vec![UnitFrame {
            center: CENTER,
            rotation: 0.0,
            scale: 1.0,
        }],
        period: None,
    };
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let relief = height::relief(&mesh, &region, &placed, &units, options).expect("relief");
    (relief, image)
}

/// The height of the displaced plate over `(x, y)`: the plate's normal is +z, so the surface
/// is a graph; interpolated in the output face whose (x, y) triangle holds the point.
fn surface_z(mesh: &Mesh, p: DVec2) -> f64 {
    let mut best: Option<(f64, f64)> = None;
    for f in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(f);
        let (a2, b2, c2) = (a.truncate(), b.truncate(), c.truncate());
        let area = (b2 - a2).perp_dot(c2 - a2);
        if area <= 0.0 {
            continue;
        }
        let wb = (p - a2).perp_dot(c2 - a2) / area;
        let wc = (b2 - a2).perp_dot(p - a2) / area;
        let wa = 1.0 - wb - wc;
        let least = wa.min(wb).min(wc);
        if best.is_none_or(|(l, _)| least > l) {
            best = Some((least, a.z * wa + b.z * wb + c.z * wc));
        }
    }
    let (least, z) = best.expect("a face");
    assert!(least > -1e-9, "{p} lies in no face");
    z
}

/// The centre of pixel `(i, j)` on the plate.
fn pixel_on_plate(image: &HeightImage, i: u32, j: u32) -> DVec2 {
    CENTER + image.pixel_center(i, j)
}

#[test]
fn heights_at_pixel_centres_on_a_flat_plate_are_the_pixels_times_the_depth() {
    let img = heightmaps::noise(16, 3, 2, 11);
    let depth = 1.5;
    let options = HeightOptions {
        depth,
        tolerance: 1e-7,
        ..HeightOptions::DEFAULT
    };
    let (relief, image) = plate_relief(&img, 16.0, ImageOutline::Rect, &options);
    for j in 0..16 {
        for i in 0..16 {
            let want = f64::from(img.gray[(j * 16 + i) as usize]) / 65_535.0 * depth;
            let got = surface_z(&relief.mesh, pixel_on_plate(&image, i, j));
            assert!(
                (got - want).abs() <= 1e-6 * depth,
                "pixel ({i}, {j}): {got} vs {want}"
            );
        }
    }
}

#[test]
fn a_16_bit_ramp_keeps_its_16_bit_steps() {
    let img = heightmaps::ramp16(16, 4, 30_000);
    let depth = 10.0;
    let options = HeightOptions {
        depth,
        tolerance: 1e-7,
        ..HeightOptions::DEFAULT
    };
    let (relief, image) = plate_relief(&img, 16.0, ImageOutline::Rect, &options);
    let step = depth / 65_535.0;
    for j in 0..4 {
        let z: Vec<f64> = (0..16)
            .map(|i| surface_z(&relief.mesh, pixel_on_plate(&image, i, j)))
            .collect();
        for (i, w) in z.windows(2).enumerate() {
            assert!(
                (w[1] - w[0] - step).abs() < 1e-9,
                "row {j}, columns {i}–{}: step {} instead of {step}",
                i + 1,
                w[1] - w[0]
            );
        }
        assert!((z[0] - 30_000.0 * step).abs() < 1e-6 * depth);
    }
}

#[test]
fn the_surface_stays_within_the_tolerance_of_the_image_and_on_the_plate_outside_it() {
    let img = heightmaps::dots(64, 4);
    let options = HeightOptions {
        depth: 0.8,
        ..HeightOptions::DEFAULT
    };
    let (relief, image) = plate_relief(&img, 12.0, ImageOutline::Auto, &options);
    let mut worst: f64 = 0.0;
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..4000 {
        let p = CENTER + DVec2::new(next() - 0.5, next() - 0.5) * 14.0;
        let want = options.depth * image.sample(p - CENTER);
        worst = worst.max((surface_z(&relief.mesh, p) - want).abs());
    }
    // The refinement tests its faces on a half-pixel lattice; between those points the
    // bilinear surface may bend a little further.
    assert!(worst <= 1.5 * options.tolerance, "worst departure {worst}");
    // Only faces inside the dots moved, and fewer faces than a uniform grid at the tolerance.
    let moved = (0..relief.mesh.positions.len())
        .filter(|&v| relief.mesh.positions[v] != relief.base.positions[v])
        .count();
    assert!(moved > 0);
    let plate = common::flat_grid(PLATE, PLATE, 1.0);
    let untouched = plate
        .triangles
        .iter()
        .filter(|t| relief.mesh.triangles.contains(t))
        .count();
    assert!(
        untouched > plate.triangles.len() / 2,
        "{untouched} faces kept"
    );
}

/// A folder with a closed cylinder and a hints file whose unit is `shape`.
fn cylinder_case(
    dir: &Path,
    shape: serde_json::Value,
    demonstration: serde_json::Value,
) -> std::path::PathBuf {
    let model = common::write_cylinder(dir, "cyl", 20);
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": { "shape": shape, "kind": "bump", "depth": 0.6 },
            "demonstration": demonstration,
            "region": { "smooth": { "max_angle": 20 } }
        }]
    });
    std::fs::write(dir.join("cyl.tabby.json"), hints.to_string()).expect("hints");
    model
}

#[test]
fn a_ring_of_image_units_on_a_cylinder_is_a_valid_solid_for_every_checker() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("knurl.png"),
        heightmaps::knurl(64, 4).encode(),
    )
    .expect("png");
    let r = common::CYLINDER_RADIUS;
    let at = |deg: f64, z: f64| {
        let a = deg.to_radians();
        json!([r * a.cos(), r * a.sin(), z])
    };
    let model = cylinder_case(
        dir.path(),
        json!({ "image": { "file": "knurl.png", "width": 8, "outline": "rect" } }),
        json!([{ "at": at(0.0, 14.0) }, { "at": at(40.0, 14.0) }, { "at": at(0.0, 26.0) }]),
    );
    let out = dir.path().join("cyl.3mf");
    let report = common::apply_report(&model, &out);
    let t = &report["textures"][0];
    let units = t["pattern"]["units"].as_u64().expect("units");
    assert!(units >= 18, "{units} units");
    assert_valid_for_every_checker(out);
}

/// Asserts that `out` passes `tabby check --strict`, lib3mf, trimesh and PrusaSlicer.
pub(crate) fn assert_valid_for_every_checker(out: std::path::PathBuf) {
    common::assert_checked(&out);
}

/// Runs `tabby apply` on `model`, which must fail with exit 2 and a message naming `file`.
fn assert_refused(model: &Path, file: &str, says: &str) {
    let run = common::tabby()
        .arg("apply")
        .arg(model)
        .arg("--quiet")
        .output()
        .expect("run tabby");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(file) && stderr.contains(says), "{stderr}");
}

#[test]
fn a_malformed_png_is_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut bytes = heightmaps::knurl(32, 4).encode();
    bytes.truncate(bytes.len() / 2);
    std::fs::write(dir.path().join("broken.png"), &bytes).expect("png");
    let demonstration = json!([{ "at": [common::CYLINDER_RADIUS, 0.0, 20.0] }]);
    let model = cylinder_case(
        dir.path(),
        json!({ "image": { "file": "broken.png", "width": 8 } }),
        demonstration,
    );
    assert_refused(&model, "broken.png", "not a readable PNG");
}

#[test]
fn a_png_over_the_size_limit_is_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let wide = GrayImage::from_fn(4097, 2, 8, |i, _| f64::from(i % 2));
    std::fs::write(dir.path().join("wide.png"), wide.encode()).expect("png");
    let demonstration = json!([{ "at": [common::CYLINDER_RADIUS, 0.0, 20.0] }]);
    let model = cylinder_case(
        dir.path(),
        json!({ "image": { "file": "wide.png", "width": 8 } }),
        demonstration,
    );
    assert_refused(&model, "wide.png", "4096");
}

#[test]
fn a_colour_png_is_exit_2_saying_it_must_be_gray() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, 2, 2);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().expect("header");
        writer.write_image_data(&[255; 12]).expect("data");
    }
    std::fs::write(dir.path().join("rgb.png"), &bytes).expect("png");
    let demonstration = json!([{ "at": [common::CYLINDER_RADIUS, 0.0, 20.0] }]);
    let model = cylinder_case(
        dir.path(),
        json!({ "image": { "file": "rgb.png", "width": 8 } }),
        demonstration,
    );
    assert_refused(&model, "rgb.png", "gray PNG");
}

#[test]
fn an_image_unit_cut_as_a_hole_or_given_a_profile_is_exit_2_naming_the_key() {
    for (key, element) in [
        ("kind", json!({ "kind": "hole" })),
        (
            "profile",
            json!({ "kind": "bump", "depth": 0.5, "profile": "dome" }),
        ),
    ] {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("k.png"), heightmaps::knurl(32, 4).encode()).expect("png");
        let model = common::write_cylinder(dir.path(), "cyl", 20);
        let mut element = element;
        element["shape"] = json!({ "image": { "file": "k.png", "width": 8 } });
        let hints = json!({
            "version": 1,
            "textures": [{
                "element": element,
                "demonstration": [{ "at": [common::CYLINDER_RADIUS, 0.0, 20.0] }]
            }]
        });
        std::fs::write(dir.path().join("cyl.tabby.json"), hints.to_string()).expect("hints");
        assert_refused(&model, &format!("/textures/0/element/{key}"), "image unit");
    }
}

#[test]
fn the_schema_describes_image_units() {
    let out = common::tabby()
        .arg("schema")
        .output()
        .expect("tabby schema");
    let schema: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let text = schema.to_string();
    assert!(
        text.contains("\"image\"") && text.contains("\"rect\"") && text.contains("\"fade\""),
        "{text}"
    );
}

#[test]
fn simplifying_keeps_the_border_and_the_faces_outside_and_the_tolerance_with_fewer_faces() {
    let img = heightmaps::dots(64, 4);
    let refined_only = HeightOptions {
        depth: 0.8,
        simplify: false,
        ..HeightOptions::DEFAULT
    };
    let simplified = HeightOptions {
        simplify: true,
        ..refined_only
    };
    let (before, image) = plate_relief(&img, 12.0, ImageOutline::Auto, &refined_only);
    let (after, _) = plate_relief(&img, 12.0, ImageOutline::Auto, &simplified);
    let (n0, n1) = (before.mesh.triangles.len(), after.mesh.triangles.len());
    assert!(n1 * 10 < n0 * 9, "{n0} faces refined, {n1} simplified");
    // The faces outside the units and the boundary loops are the same, corner for corner.
    let outside = |r: &Relief| {
        let mut faces: Vec<[[u64; 3]; 3]> = r
            .mesh
            .triangles
            .iter()
            .zip(&r.base_inside)
            .filter(|(_, inside)| !**inside)
            .map(|(t, _)| t.map(|v| r.mesh.positions[v as usize].to_array().map(f64::to_bits)))
            .collect();
        faces.sort_unstable();
        faces
    };
    assert_eq!(outside(&before), outside(&after));
    let loops = |r: &Relief| {
        let mut points: Vec<[u64; 3]> = r
            .boundary_loops
            .iter()
            .flatten()
            .map(|&v| r.mesh.positions[v as usize].to_array().map(f64::to_bits))
            .collect();
        points.sort_unstable();
        points
    };
    assert_eq!(loops(&before), loops(&after));
    // Still within the tolerance, and still a closed solid.
    let mut worst: f64 = 0.0;
    for j in 0..120 {
        for i in 0..120 {
            let p = CENTER + (DVec2::new(f64::from(i), f64::from(j)) / 119.0 - 0.5) * 13.0;
            let want = simplified.depth * image.sample(p - CENTER);
            worst = worst.max((surface_z(&after.mesh, p) - want).abs());
        }
    }
    assert!(
        worst <= 1.5 * simplified.tolerance,
        "worst departure {worst}"
    );
    // The same open plate: its own border only, no edge or vertex made non-manifold, no
    // edge turned, no face degenerate or repeated, no crossing.
    let check = |r: &Relief| tabby::mesh::validate::validate(&r.mesh, &Default::default());
    let (b, a) = (check(&before), check(&after));
    assert_eq!(a.boundary_edges.count, b.boundary_edges.count);
    for (what, count) in [
        ("non-manifold edges", a.non_manifold_edges.count),
        ("inconsistent edges", a.inconsistent_edges.count),
        ("non-manifold vertices", a.non_manifold_vertices.count),
        ("degenerate triangles", a.degenerate_triangles.count),
        ("duplicate triangles", a.duplicate_triangles.count),
        (
            "self-intersections",
            a.self_intersections.as_ref().map_or(0, |f| f.count),
        ),
    ] {
        assert_eq!(count, 0, "{what}");
    }
}
