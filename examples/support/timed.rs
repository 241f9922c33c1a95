//! A child process run to its end with its wall time, processor time and peak memory, shared
//! by the benchmarks that compare tabby with other programs.

use std::process::Command;
use std::time::Instant;

/// What one finished child process cost.
pub struct ChildCost {
    /// Wall time from spawning to reaping, in seconds.
    pub seconds: f64,
    /// Its processor time (user and system, from `wait4`), in seconds.
    pub cpu_seconds: f64,
    /// Its peak resident memory (`wait4`'s `ru_maxrss`), in MiB.
    pub peak_mib: f64,
    /// What it printed on standard output.
    pub stdout: String,
}

/// Runs `command` to its end (its standard error discarded); an error if it cannot start or
/// does not exit with 0. `name` names it in the errors.
pub fn timed(mut command: Command, name: &str) -> Result<ChildCost, String> {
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
    Ok(ChildCost {
        seconds,
        cpu_seconds: super::peak::processor_seconds(&usage),
        peak_mib: usage.ru_maxrss as f64 / 1024.0,
        stdout: std::fs::read_to_string(out.path()).map_err(|e| e.to_string())?,
    })
}
