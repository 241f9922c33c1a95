//! `tabby edit`'s server, through the binary over a loopback socket: the token, the host and
//! origin checks, folder confinement, body limits, errors that are the CLI's, and suggestions
//! that are `tabby suggest`'s.

use crate::common::editor::EditorProcess;
use crate::common::{self, root};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A folder with the grip example (model and sidecar) in `dir/model/`.
fn grip_in(dir: &Path) -> PathBuf {
    let folder = dir.join("model");
    std::fs::create_dir(&folder).unwrap();
    for name in ["grip.stl", "grip.tabby.json"] {
        std::fs::copy(root().join("examples/grip").join(name), folder.join(name)).unwrap();
    }
    folder.join("grip.stl")
}

fn start(model: &Path, args: &[&str]) -> EditorProcess {
    let stem = model.file_stem().unwrap().to_string_lossy();
    let outside = model.parent().unwrap().parent().unwrap();
    EditorProcess::start(
        model,
        args,
        &outside.join(format!("{stem}.edit-stderr.txt")),
    )
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            let meta = std::fs::symlink_metadata(&path).unwrap();
            if meta.is_dir() {
                stack.push(path);
            } else if meta.is_file() {
                out.insert(path.clone(), std::fs::read(&path).unwrap());
            }
        }
    }
    out
}

#[test]
fn every_request_needs_the_token_and_this_servers_host_and_origin() {
    let dir = tempfile::tempdir().unwrap();
    let model = grip_in(dir.path());
    let editor = start(&model, &[]);
    assert!(editor.addr.ip().is_loopback(), "{}", editor.url);
    assert_eq!(editor.token.len(), 32);
    assert_eq!(editor.get("session").status, 200);
    assert_eq!(editor.get("").status, 200);
    let page = editor.get("");
    assert!(String::from_utf8_lossy(&page.body).contains("editor.js"));
    for path in ["/session", "/", "/mesh"] {
        let r = editor.send("GET", path, &[], b"");
        assert_eq!(r.status, 403, "{path}: {}", r.text());
    }
    let wrong = format!("/{}/session", "0".repeat(32));
    assert_eq!(editor.send("GET", &wrong, &[], b"").status, 403);
    let own = format!("/{}/session", editor.token);
    let foreign_host = format!("evil.example:{}", editor.addr.port());
    let r = editor.send("GET", &own, &[("Host", &foreign_host)], b"");
    assert_eq!(r.status, 403);
    let r = editor.send("GET", &own, &[("Origin", "http://evil.example")], b"");
    assert_eq!(r.status, 403);
    let hints = std::fs::read(model.with_extension("tabby.json")).unwrap();
    let r = editor.send(
        "POST",
        &format!("/{}/save", editor.token),
        &[("Origin", "http://evil.example")],
        &hints,
    );
    assert_eq!(r.status, 403);
    let own_origin = format!("http://{}", editor.addr);
    let r = editor.send("GET", &own, &[("Origin", &own_origin)], b"");
    assert_eq!(r.status, 200);
}

#[test]
fn listening_beyond_loopback_warns_and_still_needs_the_token() {
    let dir = tempfile::tempdir().unwrap();
    let model = grip_in(dir.path());
    let editor = start(&model, &["--listen", "0.0.0.0:0"]);
    let stderr = std::fs::read_to_string(&editor.stderr).unwrap();
    assert!(
        stderr.contains("warning: listening on 0.0.0.0:"),
        "{stderr}"
    );
    assert_eq!(editor.send("GET", "/session", &[], b"").status, 403);
    let other_name = format!("printer.local:{}", editor.addr.port());
    let r = editor.send("GET", "/", &[("Host", &other_name)], b"");
    assert_eq!(r.status, 403);
    let own = format!("/{}/session", editor.token);
    assert_eq!(
        editor
            .send("GET", &own, &[("Host", &other_name)], b"")
            .status,
        200
    );
}

#[test]
fn traversal_and_links_out_of_the_folder_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let model = grip_in(dir.path());
    let secret = dir.path().join("secret.json");
    std::fs::write(&secret, r#"{"secret": true}"#).unwrap();
    let editor = start(&model, &[]);
    for path in [
        "../secret.json",
        "../../etc/passwd",
        "%2e%2e/secret.json",
        "vendor/../../secret.json",
    ] {
        let r = editor.send("GET", &format!("/{}/{path}", editor.token), &[], b"");
        assert_eq!(r.status, 404, "{path}");
        assert!(!r.text().contains("secret\": true"));
    }
    // An SVG unit outside the hints' folder is refused as in a watch folder.
    std::fs::write(
        dir.path().join("leaf.svg"),
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><rect width="10" height="10"/></svg>"#,
    )
    .unwrap();
    let mut hints: Value =
        serde_json::from_slice(&std::fs::read(model.with_extension("tabby.json")).unwrap())
            .unwrap();
    hints["textures"][0]["element"]["shape"] =
        serde_json::json!({ "svg": { "file": "../leaf.svg", "width": 4 } });
    let r = editor.post("suggest", hints.to_string().as_bytes());
    assert_eq!(r.status, 400);
    let message = r.json()["error"]["message"].as_str().unwrap().to_owned();
    assert!(message.contains("leaves the folder"), "{message}");
    // A sidecar that is a link out of the folder is neither read nor written through.
    let sidecar = model.with_extension("tabby.json");
    std::fs::remove_file(&sidecar).unwrap();
    std::os::unix::fs::symlink(&secret, &sidecar).unwrap();
    let r = editor.get("hints");
    assert_eq!(r.status, 403, "{}", r.text());
    let grip_hints = std::fs::read(root().join("examples/grip/grip.tabby.json")).unwrap();
    let r = editor.post("save", &grip_hints);
    assert_eq!(r.status, 403, "{}", r.text());
    assert_eq!(
        std::fs::read_to_string(&secret).unwrap(),
        r#"{"secret": true}"#
    );
    assert!(std::fs::symlink_metadata(&sidecar).unwrap().is_symlink());
}

#[test]
fn a_body_over_the_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let model = grip_in(dir.path());
    let editor = start(&model, &[]);
    let big = vec![b' '; (1 << 20) + 1];
    for route in ["suggest", "save", "apply"] {
        let r = editor.post(route, &big);
        assert_eq!(r.status, 413, "{route}");
    }
    assert_eq!(
        std::fs::read(model.with_extension("tabby.json")).unwrap(),
        std::fs::read(root().join("examples/grip/grip.tabby.json")).unwrap()
    );
    // The server still answers.
    assert_eq!(editor.get("session").status, 200);
}

/// The error record `tabby suggest --json MODEL` prints on stderr.
fn cli_error(model: &Path) -> Value {
    let out = common::tabby()
        .args(["suggest", "--json"])
        .arg(model)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let line = String::from_utf8_lossy(&out.stderr);
    serde_json::from_str::<Value>(line.lines().last().unwrap()).unwrap()["error"].clone()
}

#[test]
fn malformed_hints_and_models_get_the_clis_message() {
    let dir = tempfile::tempdir().unwrap();
    let model = grip_in(dir.path());
    let editor = start(&model, &[]);
    let sidecar = model.with_extension("tabby.json");
    let bad = [
        r#"{"version": 1, "textures": [{"element": {"shape": {"circle": {"diameter": 4}}, "kind": "bump", "depth": 1}, "demonstration": [{"at": [16, 0, 15]}], "colour": 1}]}"#,
        r#"{"version": 1, "textures": [{"element": {"shape": {"circle": {"diameter": -4}}, "kind": "bump", "depth": 1}, "demonstration": [{"at": [16, 0, 15]}]}]}"#,
        r#"{"version": 1, "textures": [{"element": {"shape": {"circle": {"diameter": 4}}, "kind": "bump", "depth": 1}, "demonstration": [{"at": [160, 0, 15]}]}]}"#,
        "{\"version\": 1,",
    ];
    for text in bad {
        let r = editor.post("suggest", text.as_bytes());
        assert_eq!(r.status, 400, "{text}");
        std::fs::write(&sidecar, text).unwrap();
        assert_eq!(r.json()["error"], cli_error(&model), "{text}");
    }

    // A model that is not a solid: the editor shows it, and suggesting on it answers as the
    // CLI does.
    let open = dir.path().join("open");
    std::fs::create_dir(&open).unwrap();
    let mut mesh = tabby::mesh::primitives::cube(10.0);
    mesh.triangles.pop();
    let open_model = open.join("open.stl");
    std::fs::write(&open_model, tabby::io::stl::write_binary(&mesh, "open")).unwrap();
    let hints = r#"{"version": 1, "textures": [{"element": {"shape": {"circle": {"diameter": 2}}, "kind": "bump", "depth": 0.5}, "demonstration": [{"at": [5, 5, 10]}]}]}"#;
    std::fs::write(open_model.with_extension("tabby.json"), hints).unwrap();
    let editor = start(&open_model, &[]);
    let r = editor.post("suggest", hints.as_bytes());
    assert_eq!(r.status, 400);
    assert_eq!(r.json()["error"], cli_error(&open_model));
    assert_eq!(r.json()["error"]["kind"], "not_solid");

    // A model that cannot be read: `tabby edit` ends as `tabby suggest` does.
    let broken = open.join("broken.stl");
    std::fs::write(
        &broken,
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n",
    )
    .unwrap();
    std::fs::write(broken.with_extension("tabby.json"), hints).unwrap();
    let edit = common::tabby().arg("edit").arg(&broken).output().unwrap();
    assert_eq!(edit.status.code(), Some(2));
    let suggest = common::tabby()
        .arg("suggest")
        .arg(&broken)
        .output()
        .unwrap();
    assert_eq!(
        String::from_utf8_lossy(&edit.stderr),
        String::from_utf8_lossy(&suggest.stderr)
    );
}

#[test]
fn suggestions_are_tabby_suggests_and_reuse_the_chart() {
    let dir = tempfile::tempdir().unwrap();
    let model = grip_in(dir.path());
    let editor = start(&model, &[]);
    let hints = std::fs::read(model.with_extension("tabby.json")).unwrap();
    let first = editor.post("suggest", &hints);
    assert_eq!(first.status, 200, "{}", first.text());
    let first = first.json();
    let out = common::tabby()
        .args(["suggest", "--json"])
        .arg(&model)
        .output()
        .unwrap();
    assert!(out.status.success());
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    let (ours, theirs) = (&first["report"]["textures"][0], &cli["textures"][0]);
    for key in ["pattern", "region", "units", "dropped"] {
        assert_eq!(ours[key], theirs[key], "{key}");
    }
    let untimed = |chart: &Value| {
        let mut chart = chart.as_object().unwrap().clone();
        chart.retain(|k, _| !k.ends_with("_seconds"));
        chart
    };
    assert_eq!(untimed(&ours["chart"]), untimed(&theirs["chart"]));
    let units = first["textures"][0]["units"].as_array().unwrap();
    assert_eq!(units.len(), theirs["units"].as_array().unwrap().len());
    // Each unit's centre lies on the grip's outer wall (radius 16 mm, see grip.scad) and its
    // normal points away from the axis.
    for u in units {
        let c: Vec<f64> = serde_json::from_value(u["center"].clone()).unwrap();
        let n: Vec<f64> = serde_json::from_value(u["normal"].clone()).unwrap();
        let r = c[0].hypot(c[1]);
        assert!((r - 16.0).abs() < 0.2, "{c:?}");
        assert!((c[0] * n[0] + c[1] * n[1]) / r > 0.9, "{c:?} {n:?}");
        assert!(!u["outline"].as_array().unwrap().is_empty());
    }
    let region = first["textures"][0]["region_faces"].as_array().unwrap();
    assert_eq!(
        region.len() as u64,
        theirs["region"]["faces"].as_u64().unwrap()
    );
    assert_eq!(
        (
            first["charts_made"].as_u64(),
            first["charts_reused"].as_u64()
        ),
        (Some(1), Some(0))
    );
    // A deeper bump: same region and first point, so the chart is reused.
    let mut deeper: Value = serde_json::from_slice(&hints).unwrap();
    deeper["textures"][0]["element"]["depth"] = 0.5.into();
    let second = editor.post("suggest", deeper.to_string().as_bytes()).json();
    assert_eq!(
        (
            second["charts_made"].as_u64(),
            second["charts_reused"].as_u64()
        ),
        (Some(1), Some(1))
    );
    assert_eq!(second["report"]["textures"][0]["units"], theirs["units"]);
    // Every unit stayed where it was, so each outline at its true size was kept from the
    // first suggestion, and is the one laid then.
    let n = units.len() as u64;
    assert_eq!(
        (first["units_laid"].as_u64(), first["units_kept"].as_u64()),
        (Some(n), Some(0))
    );
    assert_eq!(
        (second["units_laid"].as_u64(), second["units_kept"].as_u64()),
        (Some(0), Some(n))
    );
    assert_eq!(
        second["textures"][0]["units"],
        first["textures"][0]["units"]
    );
    // The plan alone: the same units, the geometry not made.
    let plan = editor.post("suggest?plan", &hints).json();
    assert_eq!(
        (plan["geometry"].as_bool(), first["geometry"].as_bool()),
        (Some(false), Some(true))
    );
    assert_eq!(plan["report"]["textures"][0]["units"], theirs["units"]);
    assert_eq!(
        plan["textures"][0]["units"].as_array().unwrap().len(),
        units.len()
    );
}

#[test]
fn the_editor_writes_only_its_folders() {
    let dir = tempfile::tempdir().unwrap();
    let model = grip_in(dir.path());
    let watch = dir.path().join("watch");
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir(&watch).unwrap();
    std::fs::create_dir(&elsewhere).unwrap();
    std::fs::write(elsewhere.join("keep.txt"), b"keep").unwrap();
    let before = snapshot(dir.path());
    let hints = std::fs::read_to_string(model.with_extension("tabby.json")).unwrap();
    let edited = hints.replace("\"depth\": 0.8", "\"depth\": 0.6");
    assert_ne!(edited, hints);

    // Save into a watch folder: the hints, then the model, nothing beside the model.
    let editor = start(&model, &["--to-folder", watch.to_str().unwrap()]);
    let r = editor.post("save", edited.as_bytes());
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(
        std::fs::read_to_string(watch.join("grip.tabby.json")).unwrap(),
        edited
    );
    assert_eq!(
        std::fs::read(watch.join("grip.stl")).unwrap(),
        std::fs::read(&model).unwrap()
    );
    drop(editor);

    // Save and apply beside the model.
    let editor = start(&model, &[]);
    assert_eq!(editor.post("suggest", edited.as_bytes()).status, 200);
    let r = editor.post("save", edited.as_bytes());
    assert_eq!(r.status, 200);
    let applied = editor.post("apply", edited.as_bytes());
    assert_eq!(applied.status, 200, "{}", applied.text());
    let report = applied.json()["report"].clone();
    assert_eq!(report["verification"][0]["ok"], true);
    // The page shows the result: the written 3MF read back, in the wire form.
    let result = editor.get("result");
    assert_eq!(result.status, 200);
    let word = |at: usize| u32::from_le_bytes(result.body[at..at + 4].try_into().unwrap());
    assert_eq!(&result.body[..8], b"TABBYMSH");
    assert_eq!(word(12), 1, "one object");
    assert_eq!(
        u64::from(word(20)),
        report["verification"][0]["triangles"].as_u64().unwrap()
    );
    drop(editor);

    let after = snapshot(dir.path());
    let folder = model.parent().unwrap();
    let expected: Vec<PathBuf> = vec![
        folder.join("grip.tabby.json"),
        folder.join("grip.textured.3mf"),
        folder.join("grip.textured.report.json"),
        watch.join("grip.stl"),
        watch.join("grip.tabby.json"),
    ];
    let changed: Vec<&PathBuf> = (after.iter())
        .filter(|(p, bytes)| before.get(*p) != Some(bytes))
        .map(|(p, _)| p)
        .filter(|p| !p.to_string_lossy().ends_with("edit-stderr.txt"))
        .collect();
    let expected: Vec<&PathBuf> = expected.iter().collect();
    assert_eq!(changed, expected);
    assert!(before.keys().all(|p| after.contains_key(p)));
    // What the page saved, `tabby apply` reproduces: the same units.
    let out = dir.path().join("again.3mf");
    let again = common::apply_report(&model, &out);
    assert_eq!(
        again["textures"][0]["units"],
        report["textures"][0]["units"]
    );
    assert_eq!(again["hints"]["sha256"], report["hints"]["sha256"]);
}

/// A binary suggestion (`POST /suggest?wire`): its head's JSON and its data.
fn wire_suggestion(body: &[u8]) -> (Value, &[u8]) {
    assert_eq!(&body[..8], b"TABBYSUG");
    let word = |at: usize| u32::from_le_bytes(body[at..at + 4].try_into().unwrap()) as usize;
    assert_eq!(word(8), 1, "version");
    let length = word(12);
    let head = serde_json::from_slice(&body[16..16 + length]).unwrap();
    (head, &body[16 + length.next_multiple_of(4)..])
}

#[test]
fn a_binary_suggestion_holds_the_json_ones_units_and_leaves_out_a_held_region() {
    let dir = tempfile::tempdir().unwrap();
    let model = grip_in(dir.path());
    let editor = start(&model, &[]);
    let hints = std::fs::read(model.with_extension("tabby.json")).unwrap();
    let json = editor.post("suggest?plan", &hints).json();
    let reply = editor.post("suggest?plan&wire", &hints);
    assert_eq!(reply.status, 200, "{}", reply.text());
    let (head, data) = wire_suggestion(&reply.body);
    assert_eq!(head["report"]["textures"], json["report"]["textures"]);
    let (ours, theirs) = (&head["textures"][0], &json["textures"][0]);
    // The region's faces, as u32 words.
    let region = &head["textures"][0]["region"];
    let faces_at = region["faces"]["offset"].as_u64().unwrap() as usize;
    let faces: Vec<u32> = (0..region["faces"]["count"].as_u64().unwrap() as usize)
        .map(|i| {
            let at = faces_at + 4 * i;
            u32::from_le_bytes(data[at..at + 4].try_into().unwrap())
        })
        .collect();
    let expected: Vec<u32> = serde_json::from_value(theirs["region_faces"].clone()).unwrap();
    assert_eq!(faces, expected);
    // Every unit, and every outline point as f32 in order.
    let units = ours["units"].as_array().unwrap();
    assert_eq!(units.len(), theirs["units"].as_array().unwrap().len());
    let outline_at = ours["outline"]["offset"].as_u64().unwrap() as usize;
    let point = |i: usize| -> [f32; 3] {
        std::array::from_fn(|c| {
            let at = outline_at + 12 * i + 4 * c;
            f32::from_le_bytes(data[at..at + 4].try_into().unwrap())
        })
    };
    let mut next = 0;
    for (u, v) in units.iter().zip(theirs["units"].as_array().unwrap()) {
        assert_eq!(
            (&u["center"], &u["demonstrated"]),
            (&v["center"], &v["demonstrated"])
        );
        let pieces = v["outline"].as_array().unwrap();
        assert_eq!(u["pieces"].as_array().unwrap().len(), pieces.len());
        for piece in pieces {
            for p in piece.as_array().unwrap() {
                let p: [f64; 3] = serde_json::from_value(p.clone()).unwrap();
                assert_eq!(point(next), p.map(|x| x as f32));
                next += 1;
            }
        }
    }
    assert_eq!(ours["outline"]["count"].as_u64(), Some(next as u64));
    // The page holds that region: the next answer names it and leaves its faces out.
    let digest = region["digest"].as_str().unwrap();
    let again = editor.post(&format!("suggest?plan&wire&have={digest}"), &hints);
    let (head, data_again) = wire_suggestion(&again.body);
    assert_eq!(head["textures"][0]["region"]["digest"], digest);
    assert!(head["textures"][0]["region"]["faces"].is_null());
    assert_eq!(data_again.len(), data.len() - 4 * faces.len());
    assert!(
        head["regions_reused"].as_u64().unwrap() >= 1,
        "{}",
        head["regions_reused"]
    );
}
