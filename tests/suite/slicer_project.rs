//! A PrusaSlicer project goes through `tabby apply` and comes back textured with its
//! settings intact: the project is made by `prusa-slicer --export-3mf`, and the result is
//! read by `prusa-slicer --info`.

use crate::common;

use serde_json::json;
use std::io::Read;
use std::path::Path;
use tabby::io::{stl, threemf};
use tabby::mesh::primitives;

fn entry(path: &Path, name: &str) -> Vec<u8> {
    let file = std::fs::File::open(path).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut bytes = Vec::new();
    zip.by_name(name).unwrap().read_to_end(&mut bytes).unwrap();
    bytes
}

fn names(path: &Path) -> Vec<String> {
    let file = std::fs::File::open(path).unwrap();
    let zip = zip::ZipArchive::new(file).unwrap();
    let mut names: Vec<String> = zip.file_names().map(|n| n.unwrap().into_owned()).collect();
    names.sort();
    names
}

#[test]
fn a_prusa_project_comes_back_textured_with_its_settings() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let stl_path = dir.path().join("tube.stl");
    let mesh = primitives::cylinder(15.0, 40.0, 96, 16);
    std::fs::write(&stl_path, stl::write_binary(&mesh, "tube")).unwrap();
    let project = dir.path().join("tube.3mf");
    common::prusa_export_3mf(&prusa, &stl_path, &project);
    let before = std::fs::read(&project).unwrap();
    let package = threemf::read(&before).unwrap();
    let (id, _, _) = package.objects()[0];
    // Demonstrations in the object's own frame, as the project stores it.
    let b = package.object_mesh(id).unwrap().bounds();
    let c = (b.min + b.max) * 0.5;
    let at = |x: f64, y: f64, z: f64| json!([c.x + x, c.y + y, c.z + z]);
    let hints = json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "circle": { "diameter": 4 } }, "kind": "bump", "depth": 0.8 },
            "demonstration": [
                { "at": at(15.2, 0.0, -8.0) },
                { "at": at(0.0, 15.0, 0.0) },
                { "at": at(-15.0, 0.3, 8.0) }
            ],
            "pattern": "single",
            "region": { "smooth": { "max_angle": 30 } }
        }]
    });
    std::fs::write(
        dir.path().join("tube.tabby.json"),
        serde_json::to_string_pretty(&hints).unwrap(),
    )
    .unwrap();
    let output = dir.path().join("tube.textured.3mf");
    let out = common::tabby().arg("apply").arg(&project).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The settings: every entry is still there, and the model config (objects, volumes,
    // names) is as it was but for the new triangle count.
    assert_eq!(names(&project), names(&output));
    let textured = threemf::read(&std::fs::read(&output).unwrap())
        .unwrap()
        .object_mesh(id)
        .unwrap();
    assert!(textured.triangles.len() > mesh.triangles.len());
    let config = "Metadata/Slic3r_PE_model.config";
    let was = String::from_utf8(entry(&project, config)).unwrap();
    let now = String::from_utf8(entry(&output, config)).unwrap();
    let lastid = format!("lastid=\"{}\"", textured.triangles.len() - 1);
    assert!(now.contains(&lastid), "{now}");
    let old_lastid = format!(
        "lastid=\"{}\"",
        package.object_mesh(id).unwrap().triangles.len() - 1
    );
    assert_eq!(
        was.replace(&old_lastid, &lastid),
        now,
        "only lastid changes"
    );
    let info = common::prusa_info(&output).unwrap();
    assert_eq!(common::info_value(&info, "manifold"), "yes", "{info:?}");
}
