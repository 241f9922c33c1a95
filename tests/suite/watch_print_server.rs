//! The print-server integration (`integrations/print-server/`): the systemd unit runs
//! `tabby watch` with options it has, and the OctoPrint feed slices each finished 3MF into the
//! watched folder once, whole.

use crate::common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn integration(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("integrations/print-server")
        .join(file)
}

/// The `--options` named in `text`.
fn flags(text: &str) -> Vec<String> {
    text.split_whitespace()
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .map(|w| w.split('=').next().unwrap_or(w).to_owned())
        .collect()
}

#[test]
fn the_unit_and_its_settings_use_options_tabby_watch_has() {
    let unit = fs::read_to_string(integration("tabby-watch.service")).unwrap();
    let exec = unit
        .lines()
        .find(|l| l.starts_with("ExecStart="))
        .expect("an ExecStart line");
    assert!(exec.contains("tabby watch ${TABBY_IN}"), "{exec}");
    let env = fs::read_to_string(integration("tabby-watch.env")).unwrap();
    let options: String = env
        .lines()
        .filter(|l| l.starts_with("TABBY_OPTIONS="))
        .collect();
    let help = common::tabby().args(["watch", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout);
    let used = flags(exec).into_iter().chain(flags(&options));
    for flag in used {
        assert!(help.contains(&flag), "tabby watch has no {flag}:\n{help}");
    }
    // Drain on the first SIGTERM: the signal must reach the daemon only, not its jobs.
    assert!(unit.contains("KillMode=mixed"));
}

#[test]
fn the_octoprint_feed_slices_each_3mf_once_and_whole() {
    let Some(prusa) = common::program("prusa-slicer") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (out, watched) = (dir.path().join("out"), dir.path().join("watched"));
    fs::create_dir(&out).unwrap();
    fs::create_dir(&watched).unwrap();
    let stl = dir.path().join("cube.stl");
    let cube = tabby::mesh::primitives::cube(20.0);
    fs::write(&stl, tabby::io::stl::write_binary(&cube, "cube")).unwrap();
    let converted = common::tabby()
        .arg("convert")
        .arg(&stl)
        .arg(out.join("cube.3mf"))
        .status()
        .unwrap();
    assert!(converted.success());
    let feed = || {
        Command::new("bash")
            .arg(integration("octoprint-feed.sh"))
            .arg(&out)
            .arg(&watched)
            .arg("--once")
            .env("PRUSA_SLICER", &prusa)
            .output()
            .unwrap()
    };
    let first = feed();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(String::from_utf8_lossy(&first.stdout).contains("cube.gcode"));
    let names: Vec<String> = fs::read_dir(&watched)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["cube.gcode"], "only the whole G-code is there");
    let gcode = fs::read_to_string(watched.join("cube.gcode")).unwrap();
    assert!(gcode.lines().any(|l| l.starts_with("G1 ")), "real G-code");
    // OctoPrint takes the file away; the same 3MF is not sliced again.
    fs::remove_file(watched.join("cube.gcode")).unwrap();
    let second = feed();
    assert!(second.status.success());
    assert!(
        second.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&second.stdout)
    );
    assert_eq!(fs::read_dir(&watched).unwrap().count(), 0);
}

#[test]
fn the_octoprint_feed_refuses_bad_usage() {
    let status = Command::new("bash")
        .arg(integration("octoprint-feed.sh"))
        .arg("/nonexistent-out")
        .output()
        .unwrap();
    assert_eq!(status.status.code(), Some(2));
}
