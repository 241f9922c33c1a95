//! A job's child process: `tabby apply` started under a time limit and a memory cap, its
//! stderr read through a pipe, and what it said when it failed turned into an
//! [`ErrorRecord`].
//!
//! # Method
//!
//! 1. [`run_child`] starts `apply MODEL --hints H -o … --report … --json --quiet` with
//!    `RLIMIT_AS` and `PR_SET_PDEATHSIG` set before `exec` ([`limits`]), reads its stderr on a
//!    thread (only its last 64 KiB are kept), and polls it every 20 ms against the time limit
//!    and the daemon's abort flag.
//! 2. [`failure_record`] reads the `--json` error the child printed last, with the claim and
//!    staging folders in its paths replaced by `IN` and `OUT`; a child that said nothing
//!    useful is a crash, and one that ran out of address space under the cap is a memory
//!    error.
//!
//! # Errors
//!
//! [`run_child`] returns the I/O error of starting the child or waiting for it.

use super::JobContext;
use crate::failure::{ErrorKind, ErrorRecord};
use std::io;
use std::path::Path;
use std::process::{Command, ExitStatus, Stdio};
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The end of a child process.
pub(super) enum ChildEnd {
    Exited(ExitStatus),
    TimedOut(Duration),
    Aborted,
}

/// The error record of a child that failed: its own `--json` error, or what its exit status
/// and the end of its stderr say (the memory cap, a signal).
pub(super) fn failure_record(
    status: ExitStatus,
    stderr: &str,
    ctx: &JobContext,
    folders: &[(&Path, &Path)],
) -> ErrorRecord {
    use std::os::unix::process::ExitStatusExt;
    if let Some(code) = status.code() {
        let error = child_error(stderr, folders);
        return match ctx.memory_limit.filter(|_| out_of_memory(stderr)) {
            Some(cap) if error.kind == ErrorKind::Crashed => {
                memory_error(cap, &format!("exit code {code}"), stderr)
            }
            _ => error,
        };
    }
    let signal = status.signal().unwrap_or(0);
    // A child that faults before printing anything, under a cap smaller than twice its own
    // program file, could not even map itself: that is the cap too.
    let program_size = std::fs::metadata(&ctx.runner.program).map_or(0, |m| m.len());
    let silent_fault = |cap: u64| {
        stderr.trim().is_empty()
            && matches!(signal, libc::SIGSEGV | libc::SIGBUS | libc::SIGABRT)
            && cap < 2 * program_size
    };
    match ctx
        .memory_limit
        .filter(|&cap| out_of_memory(stderr) || silent_fault(cap))
    {
        Some(cap) => memory_error(cap, &format!("signal {signal}"), stderr),
        None => {
            // A fault with no word about memory may still be the cap (a stack that could not
            // be mapped): say so without claiming it.
            let cap = ctx.memory_limit.map_or_else(String::new, |cap| {
                format!(
                    " (it ran under a memory cap of {} MiB; a larger --memory-limit may help)",
                    cap >> 20
                )
            });
            let message = format!(
                "the job was killed by signal {signal}{cap}: {}",
                last_lines(stderr)
            );
            ErrorRecord::new(ErrorKind::Crashed, message)
        }
    }
}

/// Starts the child, waits for it under the limits; returns how it ended and the tail of
/// its stderr.
///
/// Its stderr is a pipe, not a file: a file in `OUT` would fill with the disk it reports on,
/// and a child whose stderr write fails panics (exit 101), which would turn a full disk into
/// a crash and the inputs into failed ones.
pub(super) fn run_child(
    ctx: &JobContext,
    model: &Path,
    hints: &Path,
    output: &Path,
    report: &Path,
) -> io::Result<(ChildEnd, String)> {
    let mut command = Command::new(&ctx.runner.program);
    command
        .args(&ctx.runner.args)
        .arg("apply")
        .arg(model)
        .arg("--hints")
        .arg(hints)
        .arg("-o")
        .arg(output)
        .arg("--report")
        .arg(report)
        .args(["--json", "--quiet"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if ctx.memory_limit.is_some() {
        // glibc reserves 64 MiB of address space per malloc arena (about one per thread), which
        // counts against RLIMIT_AS on a many-core machine without being memory in use.
        command.env("MALLOC_ARENA_MAX", "2");
    }
    limits::apply(&mut command, ctx.memory_limit);
    let mut child = command.spawn()?;
    let tail = match child.stderr.take().map(read_tail) {
        Some(Ok(tail)) => tail,
        Some(Err(e)) => {
            let _ = child.kill();
            let _ = child.wait();
            return Err(e);
        }
        None => return Err(io::Error::other("the child's stderr was not a pipe")),
    };
    let started = Instant::now();
    let end = loop {
        if let Some(status) = child.try_wait()? {
            break ChildEnd::Exited(status);
        }
        if ctx.abort.load(Ordering::SeqCst) {
            let _ = child.kill();
            let _ = child.wait();
            break ChildEnd::Aborted;
        }
        if let Some(limit) = ctx.time_limit.filter(|l| started.elapsed() > *l) {
            let _ = child.kill();
            let _ = child.wait();
            break ChildEnd::TimedOut(limit);
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    // The pipe ends when the child does, unless something it started still holds it open:
    // wait a little, then go on with what was read.
    let stderr = tail.recv_timeout(STDERR_GRACE).unwrap_or_default();
    Ok((end, stderr))
}

/// How long the end of a child's stderr is waited for after the child ended.
const STDERR_GRACE: Duration = Duration::from_secs(2);
/// How much of a child's stderr is kept (its end).
const STDERR_TAIL: usize = 64 << 10;

/// Reads `pipe` on a thread until it ends; the receiver gets its last [`STDERR_TAIL`] bytes.
fn read_tail(mut pipe: std::process::ChildStderr) -> io::Result<mpsc::Receiver<String>> {
    use std::io::Read;
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("job stderr".into())
        .spawn(move || {
            let mut kept = Vec::new();
            let mut buf = [0u8; 8192];
            loop {
                match pipe.read(&mut buf) {
                    Ok(0) => break,
                    Ok(n) => kept.extend_from_slice(&buf[..n]),
                    Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                    Err(_) => break,
                }
                if kept.len() > 2 * STDERR_TAIL {
                    kept.drain(..kept.len() - STDERR_TAIL);
                }
            }
            let start = kept.len().saturating_sub(STDERR_TAIL);
            let _ = tx.send(String::from_utf8_lossy(&kept[start..]).into_owned());
        })?;
    Ok(rx)
}

mod limits {
    //! The child's memory cap and its death with the daemon (Linux system calls).
    use std::process::Command;

    /// Sets `RLIMIT_AS` to `memory` and `PR_SET_PDEATHSIG` to SIGKILL in the child.
    pub fn apply(command: &mut Command, memory: Option<u64>) {
        use std::os::unix::process::CommandExt;
        // SAFETY: the closure runs in the forked child before exec and calls only
        // async-signal-safe functions (setrlimit, prctl, getppid); it allocates nothing.
        let parent = std::process::id() as libc::pid_t;
        unsafe {
            command.pre_exec(move || {
                if let Some(bytes) = memory {
                    let limit = libc::rlimit {
                        rlim_cur: bytes as libc::rlim_t,
                        rlim_max: bytes as libc::rlim_t,
                    };
                    if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                        return Err(std::io::Error::last_os_error());
                    }
                }
                #[cfg(target_os = "linux")]
                {
                    if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                        return Err(std::io::Error::last_os_error());
                    }
                    // The daemon may have died between fork and prctl.
                    if libc::getppid() != parent {
                        libc::_exit(i32::from(crate::failure::Exit::Environment.code()));
                    }
                }
                #[cfg(not(target_os = "linux"))]
                let _ = parent;
                Ok(())
            });
        }
    }
}

/// Whether stderr shows a failure to get memory (allocation, mapping, thread stacks).
fn out_of_memory(stderr: &str) -> bool {
    [
        "memory allocation of",
        "Cannot allocate memory",
        "failed to map segment",
        "out of memory",
        "ThreadPoolBuildError",
        "failed to spawn thread",
    ]
    .iter()
    .any(|s| stderr.contains(s))
}

fn memory_error(cap: u64, how: &str, stderr: &str) -> ErrorRecord {
    let message = format!(
        "the job stopped ({how}) under its memory cap of {} MiB, which it most likely needed more than: {}",
        cap >> 20,
        last_lines(stderr)
    );
    ErrorRecord::new(ErrorKind::MemoryLimit, message)
        .with_hint("raise --memory-limit, or use a smaller model or fewer units")
}

fn last_lines(text: &str) -> String {
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let start = lines.len().saturating_sub(3);
    lines[start..].join(" | ")
}

/// The `error` object the child printed (`{"error": {...}}` on one line of stderr), with each
/// `(from, to)` folder in its paths replaced (the claim folder by the watched folder, the
/// staging folder by the output folder); or one made from stderr.
pub(super) fn child_error(stderr: &str, folders: &[(&Path, &Path)]) -> ErrorRecord {
    let found = stderr.lines().rev().find_map(ErrorRecord::from_line);
    let mut error = found.unwrap_or_else(|| {
        let message = format!("apply failed without saying why: {}", last_lines(stderr));
        ErrorRecord::new(ErrorKind::Crashed, message)
    });
    for (from, to) in folders {
        let from = from.display().to_string();
        let to = to.display().to_string();
        for s in error.texts_mut().filter(|s| s.contains(&from)) {
            *s = s.replace(&from, &to);
        }
    }
    error
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_child_error_is_found_and_its_paths_rewritten() {
        let stderr = "note: something\n{\"error\": {\"kind\": \"model\", \"message\": \"/in/.tabby-watch/claims/c-1/part.stl: line 3: bad\", \"file\": \"/in/.tabby-watch/claims/c-1/part.stl\", \"line\": 3}}\n";
        let folders = [
            (Path::new("/in/.tabby-watch/claims/c-1"), Path::new("/in")),
            (Path::new("/out/.tabby-staging/c-1"), Path::new("/out")),
        ];
        let e = child_error(stderr, &folders);
        assert_eq!(e.kind, ErrorKind::Model);
        assert_eq!(e.file.as_deref(), Some("/in/part.stl"));
        assert_eq!(e.message, "/in/part.stl: line 3: bad");
        assert_eq!(e.line, Some(3));
        let full = "{\"error\": {\"kind\": \"environment\", \"message\": \"/out/.tabby-staging/c-1/part.report.json: No space left on device (os error 28)\"}}";
        let e = child_error(full, &folders);
        assert_eq!(
            e.message,
            "/out/part.report.json: No space left on device (os error 28)"
        );
    }

    #[test]
    fn a_child_that_says_nothing_useful_is_a_crash() {
        let folders = [(Path::new("/c"), Path::new("/in"))];
        let e = child_error("thread 'main' panicked at x\nboom\n", &folders);
        assert_eq!(e.kind, ErrorKind::Crashed);
        assert!(e.message.contains("boom"));
    }
}
