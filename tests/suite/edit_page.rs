//! The page `tabby edit` ships: the three.js files are the pinned package's, byte for byte,
//! and the page loads nothing from elsewhere (it works offline).
//!
//! `src/edit/web/vendor.sh` unpacks the package pinned in `package-lock.json` and records, in
//! `vendor/MANIFEST`, the lock file's integrity of the package and the sha256 of each file it
//! copied. The lock's integrity is a hash of the package tarball, not of a file in it, so the
//! chain checked here is: lock file → manifest (same version and integrity) → shipped files
//! (same sha256).

use crate::common::root;
use serde_json::Value;
use sha2::{Digest, Sha256};

fn web() -> std::path::PathBuf {
    root().join("src/edit/web")
}

#[test]
fn the_shipped_three_js_is_the_pinned_packages() {
    let lock: Value =
        serde_json::from_slice(&std::fs::read(web().join("package-lock.json")).unwrap()).unwrap();
    let package: Value =
        serde_json::from_slice(&std::fs::read(web().join("package.json")).unwrap()).unwrap();
    let locked = &lock["packages"]["node_modules/three"];
    let version = locked["version"].as_str().unwrap();
    assert_eq!(package["dependencies"]["three"], version, "pinned exactly");
    let manifest = std::fs::read_to_string(web().join("vendor/MANIFEST")).unwrap();
    let mut files = Vec::new();
    let (mut named_version, mut integrity) = (None, None);
    for line in manifest.lines().filter(|l| !l.starts_with('#')) {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["package", "three", v] => named_version = Some(*v),
            ["integrity", i] => integrity = Some(*i),
            ["sha256", hash, shipped, _in_package] => files.push((*hash, *shipped)),
            _ => panic!("unexpected manifest line {line:?}"),
        }
    }
    assert_eq!(named_version, Some(version));
    assert_eq!(integrity, locked["integrity"].as_str());
    let shipped: Vec<&str> = files.iter().map(|(_, f)| *f).collect();
    for needed in [
        "three.module.min.js",
        "three.core.min.js",
        "OrbitControls.js",
        "LICENSE",
    ] {
        assert!(shipped.contains(&needed), "{needed} is in the manifest");
    }
    for (hash, name) in files {
        let bytes = std::fs::read(web().join("vendor").join(name)).unwrap();
        let digest: String = Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(digest, hash, "{name} differs from the pinned package's");
    }
}

#[test]
fn the_page_loads_nothing_from_elsewhere() {
    for page in ["index.html", "editor.js", "paint.js", "wire.js", "shape.js"] {
        let text = std::fs::read_to_string(web().join(page)).unwrap();
        for far in ["http://", "https://", "//cdn", "unpkg", "jsdelivr"] {
            assert!(!text.contains(far), "{page} names {far:?}");
        }
    }
    let index = std::fs::read_to_string(web().join("index.html")).unwrap();
    assert!(index.contains("\"./vendor/three.module.min.js\""));
    assert!(index.contains("\"./vendor/OrbitControls.js\""));
}
