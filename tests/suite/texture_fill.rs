//! Image fills: a height map tiled over a whole region. On a cylinder's periodic chart the
//! tiles wrap without a seam (every vertex is moved by the image's height read on either side
//! of the seam, to 1e-6); through the binary the result passes our checker, lib3mf, trimesh
//! and PrusaSlicer; on a plate, two demonstrated points give the tiles' direction and width
//! and an element's rotation turns them (every top vertex raised by the image read in that
//! frame, to 1e-4 of the depth, faded over the hints' `fade`); a fill of a shape that is not an image, or a
//! `fade` on an image that is not filled, is exit 2.

use crate::common;
use glam::{DVec2, DVec3};
use serde_json::json;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tabby::mesh::{Mesh, primitives};
use tabby::shape::heightmaps;
use tabby::shape::image::{HeightImage, decode};
use tabby::texture::UvRegion;
use tabby::texture::height::{self, FillOptions, HeightOptions, ImageFill};
use tabby::vocab::ImageOutline;

const RADIUS: f64 = 10.0;
const HEIGHT: f64 = 12.0;
const AROUND: u32 = 7;
const DEPTH: f64 = 0.5;
const FADE: f64 = 1.5;

/// The side of a closed cylinder with the periodic chart `(r·θ, z)`, `θ` unwrapped per face
/// so that a face across θ = 0 lies on one side of the seam: its faces and corner UVs.
fn side_chart(mesh: &Mesh) -> (Vec<u32>, Vec<[DVec2; 3]>) {
    let mut faces = Vec::new();
    let mut uvs = Vec::new();
    for f in 0..mesh.triangles.len() {
        let corners = mesh.corners(f);
        let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        if normal.z.abs() > 1e-9 * normal.length() {
            continue;
        }
        let angle = |p: DVec3| p.y.atan2(p.x).rem_euclid(TAU);
        let first = angle(corners[0]);
        let uv = corners.map(|p| {
            let mut a = angle(p);
            if a - first > TAU / 2.0 {
                a -= TAU;
            } else if first - a > TAU / 2.0 {
                a += TAU;
            }
            DVec2::new(RADIUS * a, p.z)
        });
        faces.push(f as u32);
        uvs.push(uv);
    }
    (faces, uvs)
}

/// A cylinder in `dir` (`cyl.stl`) and the hints of a fill of its side by the image `file`,
/// 9 mm wide, raised by `depth`.
fn cylinder_fill(dir: &Path, file: &str, depth: f64) -> (PathBuf, serde_json::Value) {
    let model = common::write_cylinder(dir, "cyl", 4);
    let r = common::CYLINDER_RADIUS;
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": {
                "shape": { "image": { "file": file, "width": 9 } },
                "kind": "bump",
                "depth": depth
            },
            "demonstration": [{ "at": [r, 0.0, 20.0] }],
            "pattern": "fill",
            "region": { "smooth": { "max_angle": 20 } }
        }]
    });
    (model, hints)
}

/// Runs `tabby apply` on `model` with `hints` as its sidecar, asserts that it exits with 2 (bad
/// input), and returns what it wrote on stderr.
fn refused(model: &Path, hints: &serde_json::Value) -> String {
    std::fs::write(tabby::hints::sidecar_path(model), hints.to_string()).expect("hints");
    let run = common::tabby()
        .arg("apply")
        .arg(model)
        .arg("--quiet")
        .output()
        .expect("tabby apply");
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    stderr
}

#[test]
fn a_fill_around_a_cylinder_has_the_same_height_on_both_sides_of_the_seam() {
    let mesh = primitives::cylinder(RADIUS, HEIGHT, 48, 2);
    let (faces, uvs) = side_chart(&mesh);
    let img = heightmaps::noise(32, 8, 2, 5);
    let pixels = decode(&img.encode(), Path::new("noise.png")).expect("decodes");
    let around = TAU * RADIUS;
    let width = around / f64::from(AROUND);
    let image = Arc::new(HeightImage::new(
        pixels,
        width,
        Some(4.0),
        ImageOutline::Rect,
    ));
    let period = DVec2::new(around, 0.0);
    let origin = DVec2::new(0.3, 5.0);
    let fill = ImageFill {
        image: image.clone(),
        origin,
        steps: [DVec2::new(width, 0.0), DVec2::new(0.0, 4.0)],
        period: Some(period),
    };
    let options = HeightOptions {
        depth: DEPTH,
        tolerance: 0.02,
        ..HeightOptions::DEFAULT
    };
    let region = UvRegion {
        faces: &faces,
        corner_uv: &uvs,
    };
    let relief = height::fill(
        &mesh,
        &region,
        &fill,
        vec![0],
        &options,
        &FillOptions { fade: FADE },
    )
    .expect("fill");
    assert!(relief.mesh.triangles.len() > mesh.triangles.len());
    // The image's height at UV `p`, faded towards the rims: what every vertex must be moved by.
    let expected = |p: DVec2| {
        let local = (p - origin) / DVec2::new(width, 4.0) * image.size;
        let t = (p.y.min(HEIGHT - p.y) / FADE).clamp(0.0, 1.0);
        DEPTH * t * t * (3.0 - 2.0 * t) * image.sample_tiled(local)
    };
    let mut seam_vertices = 0;
    for (v, (out, base)) in relief
        .mesh
        .positions
        .iter()
        .zip(&relief.base.positions)
        .enumerate()
    {
        let moved = out.distance(*base);
        let a = base.y.atan2(base.x).rem_euclid(TAU);
        let p = DVec2::new(RADIUS * a, base.z);
        // The same point read on the seam's other side: one period over.
        let (here, there) = (expected(p), expected(p + period));
        assert!(
            (here - there).abs() <= 1e-6 * DEPTH,
            "vertex {v}: {here} vs {there} across the seam"
        );
        // The base lies on the facets, slightly inside the circle: the UV above is the
        // facet's angle, exact at the facets' own vertices and on the seam's edge.
        if !(1e-9..=TAU - 1e-9).contains(&a) {
            seam_vertices += 1;
            assert!(
                (moved - here).abs() <= 1e-6 * DEPTH,
                "seam vertex {v}: moved {moved}, the image says {here}"
            );
        }
    }
    assert!(seam_vertices > 4, "{seam_vertices} vertices on the seam");
}

#[test]
fn a_fill_on_a_cylinder_is_a_valid_solid_for_every_checker() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("dots.png"),
        heightmaps::dots(64, 2).encode(),
    )
    .expect("png");
    let (model, hints) = cylinder_fill(dir.path(), "dots.png", 0.5);
    std::fs::write(dir.path().join("cyl.tabby.json"), hints.to_string()).expect("hints");
    let out = dir.path().join("cyl.3mf");
    let report = common::apply_report(&model, &out);
    let pattern = &report["textures"][0]["pattern"];
    assert_eq!(pattern["pattern"], "fill");
    // 2π·15 / 9 ≈ 10.5 tiles around, snapped to a whole number.
    let around = pattern["units_around"].as_i64().expect("units around");
    assert!((10..=11).contains(&around), "{around} tiles around");
    super::texture_height::assert_valid_for_every_checker(out);
}

#[test]
fn a_fill_of_a_shape_that_is_not_an_image_is_exit_2_naming_the_pattern() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = common::write_cylinder(dir.path(), "cyl", 4);
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 3 } }, "kind": "bump", "depth": 0.5 },
            "demonstration": [{ "at": [common::CYLINDER_RADIUS, 0.0, 20.0] }],
            "pattern": "fill"
        }]
    });
    let stderr = refused(&model, &hints);
    assert!(
        stderr.contains("/textures/0/pattern") && stderr.contains("\"image\""),
        "{stderr}"
    );
}

/// The box the plate fills are made on: 40 × 30 × 5 mm, each side an 8 × 8 grid.
const PLATE: [f64; 3] = [40.0, 30.0, 5.0];
/// The fade width the plate fills' hints give (not the default of 1 mm).
const PLATE_FADE: f64 = 2.5;

/// Fills the top of the plate with a 16-bit noise image through the binary, the texture's
/// `element` and `demonstration` as given, and checks every vertex of the top against the
/// image read in the tile frame `origin`, `axis` (unit, the image's +X), `width` (a tile's
/// width): each is raised by `depth · f(d / fade) · I`, with `d` its distance to the top's
/// edges, to 1e-4 of the depth: the plate's chart is ARAP's iterative solution, off the
/// isometry by some 1e-6 mm, which the image's slope (a few depths per mm) turns into up to
/// 2e-5 of the depth; a tile turned by a degree or a width off by 1% moves vertices by about
/// 1e-2 of it. So the tiles' place, direction and size and the
/// fade width are those asked for.
fn assert_plate_fill_follows(
    element_extra: serde_json::Value,
    demonstration: serde_json::Value,
    (origin, axis, width): (DVec2, DVec2, f64),
) {
    let dir = tempfile::tempdir().expect("temp dir");
    let img = heightmaps::noise(24, 6, 2, 3);
    std::fs::write(dir.path().join("noise.png"), img.encode()).expect("png");
    let box_mesh = primitives::grid_box(8, DVec3::from_array(PLATE));
    let model = dir.path().join("plate.stl");
    std::fs::write(&model, tabby::io::stl::write_binary(&box_mesh, "plate")).expect("stl");
    let image_width = 6.0;
    let mut element = json!({
        "shape": { "image": { "file": "noise.png", "width": image_width, "fade": PLATE_FADE } },
        "kind": "bump",
        "depth": DEPTH
    });
    if let (Some(e), Some(extra)) = (element.as_object_mut(), element_extra.as_object()) {
        e.extend(extra.clone());
    }
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": element,
            "demonstration": demonstration,
            "pattern": "fill",
            "region": { "smooth": { "max_angle": 30 } }
        }]
    });
    std::fs::write(dir.path().join("plate.tabby.json"), hints.to_string()).expect("hints");
    let out = dir.path().join("plate.3mf");
    let report = common::apply_report(&model, &out);
    assert_eq!(report["textures"][0]["pattern"]["pattern"], "fill");
    let pixels = decode(&img.encode(), Path::new("noise.png")).expect("decodes");
    let image = HeightImage::new(pixels, image_width, None, ImageOutline::Rect);
    let y_axis = axis.perp();
    let expected = |p: DVec2| {
        let local = DVec2::new((p - origin).dot(axis), (p - origin).dot(y_axis));
        let d =
            p.x.min(PLATE[0] - p.x)
                .min(p.y)
                .min(PLATE[1] - p.y)
                .max(0.0);
        let t = (d / PLATE_FADE).min(1.0);
        DEPTH * t * t * (3.0 - 2.0 * t) * image.sample_tiled(local * image_width / width)
    };
    let textured = tabby::io::read_path(&out).expect("reads the output");
    let mut top = 0;
    let mut raised = 0;
    for q in textured.objects.iter().flat_map(|o| &o.mesh.positions) {
        if q.z < PLATE[2] - 1e-9 {
            continue;
        }
        let p = q.truncate();
        let want = expected(p);
        assert!(
            (q.z - PLATE[2] - want).abs() <= 1e-4 * DEPTH,
            "top vertex at {p}: raised {}, the image in the demonstrated frame says {want}",
            q.z - PLATE[2]
        );
        top += 1;
        raised += usize::from(want > 0.05 * DEPTH);
    }
    assert!(
        top > 200 && raised > top / 4,
        "{top} top vertices, {raised} raised"
    );
}

#[test]
fn a_two_point_fill_takes_the_tiles_direction_and_width_from_the_points_and_fades_as_the_hints_say()
{
    // The second point 8 mm from the first at 30° to +x: the tiles are 8 mm wide (not the
    // image's 6), their columns along that direction.
    let angle = 30f64.to_radians();
    let (first, step) = (
        DVec2::new(14.0, 11.0),
        8.0 * DVec2::new(angle.cos(), angle.sin()),
    );
    let second = first + step;
    assert_plate_fill_follows(
        json!({}),
        json!([
            { "at": [first.x, first.y, PLATE[2]] },
            { "at": [second.x, second.y, PLATE[2]] }
        ]),
        (first, step.normalize(), 8.0),
    );
}

#[test]
fn a_rotated_fill_turns_its_tiles_by_the_elements_rotation() {
    // One point and "rotation": 40: the tiles keep the image's width, their columns 40°
    // counter-clockwise (seen from above) from the first axis, +x on the top.
    let angle = 40f64.to_radians();
    let first = DVec2::new(17.0, 13.0);
    assert_plate_fill_follows(
        json!({ "rotation": 40 }),
        json!([{ "at": [first.x, first.y, PLATE[2]] }]),
        (first, DVec2::new(angle.cos(), angle.sin()), 6.0),
    );
}

#[test]
fn a_fade_on_an_image_that_is_not_a_fill_is_exit_2_naming_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("dots.png"),
        heightmaps::dots(64, 2).encode(),
    )
    .expect("png");
    let model = common::write_cylinder(dir.path(), "cyl", 4);
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": {
                "shape": { "image": { "file": "dots.png", "width": 9, "fade": 2 } },
                "kind": "bump",
                "depth": 0.5
            },
            "demonstration": [{ "at": [common::CYLINDER_RADIUS, 0.0, 20.0] }]
        }]
    });
    let stderr = refused(&model, &hints);
    assert!(
        stderr.contains("/textures/0/element/shape/image/fade") && stderr.contains("\"fill\""),
        "{stderr}"
    );
}

/// The share of the region's pixels in a `tabby suggest` preview of a fill of `image` around
/// the test cylinder whose colour is not a shade of the region's tint (nor the background's
/// or the bare model's): the pixels the height map colours.
fn height_shaded_share(image: &heightmaps::GrayImage) -> f64 {
    use tabby::pipeline::suggest::{MODEL_COLOR, REGION_COLOR};
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("tile.png"), image.encode()).expect("png");
    let (model, hints) = cylinder_fill(dir.path(), "tile.png", 0.8);
    let hints_path = dir.path().join("cyl.tabby.json");
    std::fs::write(&hints_path, hints.to_string()).expect("hints");
    let suggestion = tabby::pipeline::suggest(
        &model,
        &hints_path,
        &tabby::pipeline::RunOptions::DEFAULT,
        200,
        200,
    )
    .expect("suggests");
    let shade_of = |p: [u8; 3], c: [u8; 3]| {
        let ratios = [0, 1, 2].map(|k| f64::from(p[k]) / f64::from(c[k]));
        let (lo, hi) = ratios.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
        hi - lo < 0.04
    };
    let (mut region, mut shaded) = (0usize, 0usize);
    for &p in &suggestion.preview.pixels {
        if p == tabby::render::BACKGROUND || shade_of(p, MODEL_COLOR) {
            continue;
        }
        region += 1;
        shaded += usize::from(!shade_of(p, REGION_COLOR));
    }
    assert!(
        region > 2000,
        "{region} pixels of the region in the preview"
    );
    shaded as f64 / region as f64
}

#[test]
fn suggest_shades_a_fills_height_map_on_its_preview() {
    // Dots of full height on black: the dots are drawn in the unit's colour, the rest in the
    // region's; a black image leaves the whole region in the region's tint.
    let dots = height_shaded_share(&heightmaps::dots(64, 2));
    let flat = height_shaded_share(&heightmaps::GrayImage::from_fn(16, 16, 8, |_, _| 0.0));
    assert!(flat < 0.01, "{flat} of a flat fill's region shaded");
    assert!(dots > 0.15, "only {dots} of the dots' region shaded");
}
