//! `tabby suggest`: the report without geometry, and a preview PNG that an independent decoder
//! (Pillow) reads, showing the region's tint and the units' footprints.

use crate::common;

use serde_json::{Value, json};
use std::path::PathBuf;

#[test]
fn suggest_reports_the_plan_and_draws_the_region_and_units() {
    let dir = tempfile::tempdir().unwrap();
    let model = common::write_cylinder(dir.path(), "tube", 16);
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 6 } }, "depth": 0.8 },
            "demonstration": [ { "at": [15, 0, 15] }, { "at": [15, 0, 25] } ],
            "pattern": "single",
            "region": { "smooth": { "max_angle": 30 } }
        }]
    });
    std::fs::write(tabby::hints::sidecar_path(&model), hints.to_string()).unwrap();
    let png = dir.path().join("preview.png");
    let out = common::tabby()
        .args(["suggest", "--json", "--size", "320x240", "--png"])
        .arg(&png)
        .arg(&model)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = &report["textures"][0];
    assert_eq!(t["pattern"]["units"], 2);
    assert_eq!(t["region"]["faces"], 96 * 16 * 2);
    assert_eq!(t["footprints"].as_array().unwrap().len(), 2);
    // The object's box in the file's frame, where the hints' points lie.
    let object = &report["objects"][0];
    let (min, max) = (&object["min"], &object["max"]);
    let r = common::CYLINDER_RADIUS;
    assert!((min[0].as_f64().unwrap() + r).abs() < 1e-9, "{object}");
    assert!((max[0].as_f64().unwrap() - r).abs() < 1e-9, "{object}");
    assert!(
        (max[2].as_f64().unwrap() - min[2].as_f64().unwrap() - common::CYLINDER_HEIGHT).abs()
            < 1e-9
    );
    assert!(object["triangles"].as_u64().unwrap() >= 96 * 16 * 2);
    let text = common::tabby().arg("suggest").arg(&model).output().unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    let first = text.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("object #1: ")
            && first.contains("box [-15.00, ")
            && first.contains("re-centre"),
        "{text}"
    );
    assert!(
        !dir.path().join("tube.textured.3mf").exists(),
        "no geometry written"
    );

    let Some(python) = common::python_with(&["PIL"]) else {
        return;
    };
    let script = "import sys\nfrom PIL import Image\nim = Image.open(sys.argv[1]).convert('RGB')\n\
        px = list(im.getdata())\nprint(im.size[0], im.size[1], px.count((120, 170, 230)) + sum(1 for p in px if p[2] > p[0] + 40), \
        sum(1 for p in px if p[0] < 70 and p[2] < 80))";
    let out = std::process::Command::new(python)
        .args(["-c", script])
        .arg(PathBuf::from(&png))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let v: Vec<u64> = text
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!((v[0], v[1]), (320, 240));
    assert!(v[2] > 2000, "the region is tinted: {} bluish pixels", v[2]);
    assert!(v[3] > 20, "the units are drawn: {} dark pixels", v[3]);
}
