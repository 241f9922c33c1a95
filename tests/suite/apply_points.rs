//! Errors about demonstrated points through `tabby apply --json`: each names the point and
//! where it landed in millimetres, and says which surface it hit; a point on the surface but
//! outside the region gets a hint about the region, a point too far from the surface one about
//! the surface.

use crate::common;

use serde_json::{Value, json};
use std::path::Path;

/// A tube of outer radius 15 and a 3 mm wall, 40 mm tall, as binary STL in `dir`.
fn write_tube(dir: &Path) -> std::path::PathBuf {
    let mesh = tabby::mesh::primitives::tube(15.0, 3.0, 40.0, 96, 16);
    let path = dir.join("tube.stl");
    std::fs::write(&path, tabby::io::stl::write_binary(&mesh, "tube")).unwrap();
    path
}

/// Applies a texture of 4 mm circles demonstrated at `points` on the tube's outer wall's
/// smooth region, and returns the error record of the refused run.
fn refused(model: &Path, points: &[[f64; 3]]) -> Value {
    let demonstration: Vec<Value> = points.iter().map(|p| json!({ "at": p })).collect();
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 4 } }, "kind": "bump", "depth": 0.8 },
            "demonstration": demonstration,
            "pattern": "single",
            "region": { "smooth": { "max_angle": 30 } }
        }]
    });
    std::fs::write(
        tabby::hints::sidecar_path(model),
        serde_json::to_string_pretty(&hints).unwrap(),
    )
    .unwrap();
    let output = model.with_file_name("out.3mf");
    let out = common::tabby()
        .args(["apply", "--json"])
        .arg(model)
        .arg("-o")
        .arg(&output)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!output.exists());
    let record: Value = serde_json::from_slice(&out.stderr)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    record["error"].clone()
}

fn text<'a>(error: &'a Value, key: &str) -> &'a str {
    error[key].as_str().unwrap_or_default()
}

#[test]
fn a_point_inside_a_thin_wall_lands_on_its_far_side_and_the_message_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let model = write_tube(dir.path());
    // Unit 1 is inside the wall, nearer the inner side (radius 12) than the outer.
    let e = refused(&model, &[[15.2, 0.0, 12.0], [0.0, 12.5, 20.0]]);
    assert_eq!(e["kind"], "point");
    assert_eq!(e["pointer"], "/textures/0/demonstration/1/at");
    let message = text(&e, "message");
    assert!(
        message.contains("demonstrated unit 1 lands at [0.0, 12.0, 20.0] mm")
            && message.contains("facing -y")
            && message.contains("the other side of the wall from the region: 3.0 mm through it")
            && message.contains("region's nearest point [0.")
            && message.contains(", 15.0, 20.0] mm"),
        "{message}"
    );
    assert!(!message.contains(" face "), "no bare face index: {message}");
    let hint = text(&e, "hint");
    assert!(
        hint.contains("region") && !hint.contains("on the surface"),
        "{hint}"
    );
}

#[test]
fn a_point_on_the_rim_is_beside_the_region() {
    let dir = tempfile::tempdir().unwrap();
    let model = write_tube(dir.path());
    let e = refused(&model, &[[15.2, 0.0, 12.0], [-13.5, 0.0, 40.5]]);
    let message = text(&e, "message");
    assert!(
        message.contains("lands at [-13.5, 0.0, 40.0] mm on a surface facing +z beside the region")
            && message.contains("1.5 mm from the region's nearest point [-15.0, 0.0, 40.0] mm"),
        "{message}"
    );
    assert!(text(&e, "hint").contains("region"));
}

#[test]
fn a_point_far_from_the_surface_is_named_in_millimetres() {
    let dir = tempfile::tempdir().unwrap();
    let model = write_tube(dir.path());
    let e = refused(&model, &[[15.2, 0.0, 12.0], [40.0, 0.0, 20.0]]);
    let message = text(&e, "message");
    assert!(
        message.contains("demonstrated unit 1 at [40.0, 0.0, 20.0] mm is 25.0 mm from the surface")
            && message.contains("more than 3 unit sizes (12.0 mm)")
            && message.contains("[15.0, 0.0, 20.0] mm"),
        "{message}"
    );
    assert!(text(&e, "hint").contains("on (or just above) the surface"));
}
