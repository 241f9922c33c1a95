//! What a test needs from the machine: outside CI a missing program, file or permission skips
//! the test with a `SKIPPED:` line; in CI (`CI=true`) it fails it.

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
