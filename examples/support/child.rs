//! A child process run to its end and measured, for the benchmarks that compare tabby with
//! other programs.

use std::process::Command;
use std::time::Instant;

/// Runs `command` to its end: its wall time, its processor time and peak resident memory
/// (`wait4`) and its standard output; an error if it cannot start or fails.
pub fn timed(mut command: Command, name: &str) -> Result<(f64, f64, f64, String), String> {
    let out = tempfile::NamedTempFile::new().map_err(|e| e.to_string())?;
    let stdout = out.reopen().map_err(|e| e.to_string())?;
    let start = Instant::now();
    let child = command
        .stdout(stdout)
        .stderr(std::process::Stdio::null())
        .spawn()
        .map_err(|e| format!("{name} does not run: {e}"))?;
    let mut status = 0;
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
    // SAFETY: wait4 writes the status and a whole rusage into the pointers it is given.
    let waited = unsafe { libc::wait4(child.id() as i32, &mut status, 0, usage.as_mut_ptr()) };
    let seconds = start.elapsed().as_secs_f64();
    if waited < 0 {
        return Err(format!(
            "waiting for {name}: {}",
            std::io::Error::last_os_error()
        ));
    }
    if !(libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0) {
        return Err(format!("{name} failed (status {status})"));
    }
    // SAFETY: initialised by the successful call above.
    let usage = unsafe { usage.assume_init() };
    let text = std::fs::read_to_string(out.path()).map_err(|e| e.to_string())?;
    Ok((
        seconds,
        super::peak::processor_seconds(&usage),
        usage.ru_maxrss as f64 / 1024.0,
        text,
    ))
}
