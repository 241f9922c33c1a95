//! Helpers shared by the integration tests: where the shared data lives, and how to find the
//! external programs that check our output (skipped locally when missing, required in CI).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The shared test data folder (`../shared/data` beside the repository).
pub fn shared_data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data")
}

/// A file of the paper's demo models and units.
pub fn paper(name: &str) -> PathBuf {
    shared_data().join("paper").join(name)
}

/// Whether this run is CI's, where every external program must be present.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

/// Says that a test skips because `what` is missing, or panics in CI, where it must be there.
/// Returns `None` so a test can write `let Some(x) = ... else { return };`.
pub fn missing<T>(what: &str) -> Option<T> {
    if in_ci() {
        panic!("{what} is required in CI but missing");
    }
    eprintln!("SKIPPED: {what} is missing");
    None
}

/// The path of `program` if it is on PATH.
pub fn program(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(program))
        .find(|p| p.is_file())
        .or_else(|| missing(program))
}

/// A Python interpreter that can import every module in `modules`: `TABBY_PYTHON`, else the
/// repository's `.venv` (which `.ci/run` makes), else `python3`.
pub fn python_with(modules: &[&str]) -> Option<PathBuf> {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    let candidates = std::env::var_os("TABBY_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([venv, PathBuf::from("python3")]);
    let import = format!("import {}", modules.join(", "));
    for python in candidates {
        let ok = Command::new(&python)
            .args(["-c", &import])
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Some(python);
        }
    }
    missing(&format!("a Python with {}", modules.join(", ")))
}

/// The `tabby` binary that cargo built for these tests.
pub fn tabby() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tabby"))
}
