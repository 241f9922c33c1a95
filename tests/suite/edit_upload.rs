//! `POST /svg`: an SVG unit uploaded from the editor's page is checked as `tabby apply` checks
//! one, waits aside until "Save" writes it beside the sidecar, and gives the same units as
//! `tabby suggest` on what was saved.

use crate::common::editor::EditorProcess;
use crate::common::{self, CYLINDER_RADIUS};
use serde_json::{Value, json};
use std::path::Path;

/// A five-pointed star, filled.
const STAR: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" width="20" height="20" viewBox="0 0 20 20"><path d="M10 0 L12.9 6 L19.5 6.9 L14.7 11.5 L15.9 18.1 L10 15 L4.1 18.1 L5.3 11.5 L0.5 6.9 L7.1 6 Z"/></svg>"#;

/// Hints with the uploaded unit `file`, three stars on the cylinder's side.
fn hints(file: &str) -> String {
    let at = |degrees: f64, z: f64| {
        let phi = f64::to_radians(degrees);
        [CYLINDER_RADIUS * phi.cos(), CYLINDER_RADIUS * phi.sin(), z]
    };
    json!({
        "version": 1,
        "textures": [{
            "element": { "shape": { "svg": { "file": file, "width": 5 } }, "kind": "bump", "depth": 0.6 },
            "demonstration": [{ "at": at(0.0, 12.0) }, { "at": at(0.0, 19.0) }, { "at": at(27.0, 12.0) }],
            "region": { "smooth": { "max_angle": 30 } }
        }]
    })
    .to_string()
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = (std::fs::read_dir(dir).unwrap())
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn an_uploaded_svg_waits_aside_until_save_writes_it_beside_the_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("model");
    std::fs::create_dir(&folder).unwrap();
    let model = common::write_cylinder(&folder, "side", 40);
    let editor = EditorProcess::start(&model, &[], &dir.path().join("stderr.txt"));

    let r = editor.post("svg", STAR.as_bytes());
    assert_eq!(r.status, 200, "{}", r.text());
    let file = r.json()["file"].as_str().unwrap().to_owned();
    assert_eq!(file, "side.unit.svg");
    // Nothing beside the model changes before "Save"; the upload waits in a hidden folder.
    assert_eq!(names(&folder), [".side.tabby-edit", "side.stl"]);
    let r = editor.post("suggest", hints(&file).as_bytes());
    assert_eq!(r.status, 200, "{}", r.text());
    let units = r.json()["report"]["textures"][0]["pattern"]["units"]
        .as_u64()
        .unwrap();
    assert!(units > 3, "{units}");

    // "Save" writes the unit, then the hints; the waiting copy goes.
    let r = editor.post("save", hints(&file).as_bytes());
    assert_eq!(r.status, 200, "{}", r.text());
    let written: Vec<String> = serde_json::from_value(r.json()["written"].clone()).unwrap();
    assert!(
        written[0].ends_with("side.unit.svg") && written[1].ends_with("side.tabby.json"),
        "{written:?}"
    );
    assert_eq!(
        names(&folder),
        ["side.stl", "side.tabby.json", "side.unit.svg"]
    );
    assert_eq!(
        std::fs::read_to_string(folder.join("side.unit.svg")).unwrap(),
        STAR
    );
    // The page keeps suggesting from the saved file, and `tabby suggest` agrees with it.
    let r = editor.post("suggest?plan", hints(&file).as_bytes());
    assert_eq!(
        r.json()["report"]["textures"][0]["pattern"]["units"].as_u64(),
        Some(units)
    );
    let suggested = common::suggest_json(&model, None);
    assert_eq!(
        suggested["textures"][0]["pattern"]["units"].as_u64(),
        Some(units)
    );
}

#[test]
fn a_malformed_or_oversize_svg_is_refused_with_the_clis_message() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("model");
    std::fs::create_dir(&folder).unwrap();
    let model = common::write_cylinder(&folder, "side", 40);
    let editor = EditorProcess::start(&model, &[], &dir.path().join("stderr.txt"));
    let bad = "<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=\"M0 0 L1";
    let r = editor.post("svg", bad.as_bytes());
    assert_eq!(r.status, 400, "{}", r.text());
    let server = r.json()["error"]["message"].as_str().unwrap().to_owned();
    assert_eq!(r.json()["error"]["kind"], "shape");
    // `tabby apply` on the same file as the unit beside the same hints says the same.
    let cli = dir.path().join("cli");
    std::fs::create_dir(&cli).unwrap();
    let cli_model = common::write_cylinder(&cli, "side", 40);
    std::fs::write(cli.join("side.unit.svg"), bad).unwrap();
    std::fs::write(cli.join("side.tabby.json"), hints("side.unit.svg")).unwrap();
    let out = common::tabby()
        .args(["apply", "--json"])
        .arg(&cli_model)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let record: Value = serde_json::from_slice(&out.stderr).unwrap();
    let cli_message = record["error"]["message"]
        .as_str()
        .unwrap_or_default()
        .to_owned();
    let relative = |m: &str, folder: &Path| {
        m.replace(&folder.canonicalize().unwrap().display().to_string(), "DIR")
            .replace(&folder.display().to_string(), "DIR")
    };
    let (server, cli_message) = (relative(&server, &folder), relative(&cli_message, &cli));
    assert!(
        cli_message.contains(&server),
        "server: {server}\ncli: {cli_message}"
    );
    // Beyond the request limit: refused before it is read.
    let huge = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\"><!--{}--></svg>",
        "x".repeat(2 << 20)
    );
    assert_eq!(editor.post("svg", huge.as_bytes()).status, 413);
    // An SVG without a filled shape, and text that is not UTF-8.
    let empty = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"></svg>";
    assert_eq!(editor.post("svg", empty.as_bytes()).status, 400);
    assert_eq!(editor.post("svg", b"\xff\xfe<svg/>").status, 400);
    // Nothing was kept or written.
    assert_eq!(names(&folder), ["side.stl"]);
    assert_eq!(editor.get("svg").status, 405);
}
