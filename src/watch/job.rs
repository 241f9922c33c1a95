//! One job: run `apply` on a claimed model as a child process under limits, then put its
//! outputs in place or write its error file, and move its inputs.
//!
//! The child writes into `OUT/.tabby-staging/CLAIM/`; on success the report and then the 3MF
//! are renamed into `OUT` (one filesystem, so each rename is atomic) and the folder is synced.
//! On failure `OUT/NAME.error.json` is written atomically, an older output of that name is
//! removed, and the inputs move to `IN/failed/`. The side files the sidecar names go with it
//! ([`super::sides`]). An environment failure (exit code 3, or our
//! own I/O error, such as an error file that a full disk refuses) puts the model back for a
//! later retry instead. The child's stderr comes back through a pipe, so a full `OUT` cannot
//! swallow what it says (`tests/suite/watch_full_disk.rs` runs all this on a full tmpfs).
//!
//! # Errors
//! None escape: every failure becomes an [`Outcome`] and, where it is the job's, an error file.

use super::claim::Claim;
use super::ledger::{Inputs, Ledger};
use super::sides::{self, SideFate};
use super::{DoneAction, FOLDER_HINTS, Folders, Runner, STAGING_DIR};
use crate::failure::{ErrorKind, ErrorRecord, Exit};
use crate::io::atomic;
use serde_json::{Value, json};
use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

/// Where a job's hints come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum HintsSource {
    /// The sidecar beside the model.
    Sidecar(PathBuf),
    /// The folder default `IN/.tabby.json`.
    Folder(PathBuf),
    /// Neither exists.
    Missing,
}

/// A claimed job.
#[derive(Debug)]
pub struct Job {
    /// Its name: the model's file name without extension.
    pub name: String,
    /// The claim on its model.
    pub claim: Claim,
    /// Its hints.
    pub hints: HintsSource,
    /// Whether a model that cannot be read while it is still young is put back to wait for the
    /// rest of its copy ([`JobContext::unfinished_wait`]); false once it has waited.
    pub may_wait: bool,
}

/// How a job ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Outputs written, inputs done.
    Done,
    /// The output existed for the same inputs.
    Skipped,
    /// An error file was written; the kind of error.
    Failed(ErrorKind),
    /// An environment failure; the model is back in `IN` for a later try.
    Retry(String),
    /// Stopped by an abort; the model is back in `IN`.
    Aborted,
    /// The model could not be read and changed less than [`JobContext::unfinished_wait`] ago:
    /// it is back in `IN`, waiting for the rest of its copy.
    Unfinished,
}

/// What every job shares.
#[derive(Debug)]
pub struct JobContext {
    /// The folders.
    pub folders: Folders,
    /// The command that applies hints.
    pub runner: Runner,
    /// The time limit of one job.
    pub time_limit: Option<Duration>,
    /// The memory cap of one job, in bytes.
    pub memory_limit: Option<u64>,
    /// What becomes of done inputs.
    pub done: DoneAction,
    /// How young an unreadable model must be to be waited on ([`Outcome::Unfinished`]).
    pub unfinished_wait: Duration,
    /// The ledger of done jobs.
    pub ledger: Ledger,
    /// Set to kill running children at once.
    pub abort: Arc<AtomicBool>,
}

/// The end of a child process.
enum ChildEnd {
    Exited(ExitStatus),
    TimedOut(Duration),
    Aborted,
}

/// Runs a job to its end.
pub fn execute(job: Job, ctx: &JobContext) -> Outcome {
    let Job {
        name,
        claim,
        hints,
        may_wait,
    } = job;
    let out = &ctx.folders.output;
    let staging = out.join(STAGING_DIR).join(claim.id());
    let outcome = execute_in(&name, claim, &hints, may_wait, ctx, &staging);
    let _ = fs::remove_dir_all(&staging);
    if let Some(parent) = staging.parent() {
        let _ = fs::remove_dir(parent); // only if empty
    }
    outcome
}

fn execute_in(
    name: &str,
    claim: Claim,
    hints: &HintsSource,
    may_wait: bool,
    ctx: &JobContext,
    staging: &Path,
) -> Outcome {
    let input = &ctx.folders.input;
    let out = &ctx.folders.output;
    let hints_path = match hints {
        HintsSource::Sidecar(p) | HintsSource::Folder(p) => p.clone(),
        HintsSource::Missing => {
            let error = no_hints(name, &claim.original, input);
            return fail(name, claim, hints, error, None, ctx);
        }
    };
    let inputs = match Inputs::of(&claim.model, &hints_path) {
        Ok(i) => i,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            let message = format!("{}: the hints file disappeared: {e}", hints_path.display());
            let error = ErrorRecord::new(ErrorKind::NoHints, message)
                .with_file(hints_path.display().to_string());
            return fail(name, claim, hints, error, None, ctx);
        }
        Err(e) => return retry(name, claim, format!("reading the inputs: {e}"), ctx),
    };
    let outputs = Outputs::new(&ctx.folders.output, name);
    if ctx.ledger.get(name).as_ref() == Some(&inputs) && outputs.model.exists() {
        tracing::info!(job = name, "output exists for the same inputs; not redone");
        finish_done(claim, hints, ctx);
        return Outcome::Skipped;
    }
    let _ = fs::remove_dir_all(staging);
    if let Err(e) = fs::create_dir_all(staging) {
        return retry(name, claim, format!("{}: {e}", staging.display()), ctx);
    }
    let staged = Outputs::new(staging, name);
    let started = Instant::now();
    let (end, stderr) = match run_child(ctx, &claim.model, &hints_path, &staged) {
        Ok(ended) => ended,
        Err(e) => return retry(name, claim, format!("starting the job: {e}"), ctx),
    };
    let status = match end {
        ChildEnd::Aborted => {
            if let Err(e) = claim.restore() {
                tracing::warn!(job = name, "putting the model back: {e}");
            }
            return Outcome::Aborted;
        }
        ChildEnd::TimedOut(limit) => {
            let message = format!(
                "the job ran over its time limit of {} s and was stopped",
                limit.as_secs_f64()
            );
            let error = ErrorRecord::new(ErrorKind::TimeLimit, message)
                .with_hint("raise --time-limit, or use a smaller model or fewer units");
            return fail(name, claim, hints, error, None, ctx);
        }
        ChildEnd::Exited(status) => status,
    };
    let seconds = started.elapsed().as_secs_f64();
    match status.code().map(|c| (c, Exit::from_code(c))) {
        Some((_, Some(Exit::Ok))) if staged.model.is_file() && staged.report.is_file() => {
            match promote(&staged, &outputs) {
                Ok(()) => {}
                Err(e) => return retry(name, claim, format!("writing the outputs: {e}"), ctx),
            }
            if let Err(e) = ctx.ledger.put(name, &inputs) {
                tracing::warn!(job = name, "recording the job in the ledger: {e}");
            }
            tracing::info!(job = name, seconds, output = %outputs.model.display(), "done");
            finish_done(claim, hints, ctx);
            Outcome::Done
        }
        Some((code, Some(Exit::Ok))) => {
            let error = ErrorRecord::new(
                ErrorKind::NoOutput,
                "apply exited 0 but wrote no 3MF or no report",
            );
            fail(name, claim, hints, error, Some(code), ctx)
        }
        Some((_, Some(Exit::Environment))) => {
            let error = child_error(&stderr, &[(claim.dir(), input), (staging, out)]);
            retry(name, claim, error.message, ctx)
        }
        code => {
            let mut error = failure_record(
                status,
                &stderr,
                ctx,
                &[(claim.dir(), input), (staging, out)],
            );
            if error.kind == ErrorKind::Model {
                if may_wait && changed_within(&claim.model, ctx.unfinished_wait) {
                    return wait_for_rest(name, claim, &error.message);
                }
                if !may_wait {
                    error = error.with_hint(format!(
                        "the file had not changed for {} s: if it was being copied, the copy \
                         stopped part-way; copy it again",
                        ctx.unfinished_wait.as_secs_f64()
                    ));
                }
            }
            fail(name, claim, hints, error, code.map(|(c, _)| c), ctx)
        }
    }
}

/// The error of a model with neither a sidecar nor a folder default.
fn no_hints(name: &str, model: &Path, input: &Path) -> ErrorRecord {
    let message = format!(
        "{}: no hints: put {name}.tabby.json beside it, or a folder default {}",
        model.display(),
        input.join(super::FOLDER_HINTS).display()
    );
    ErrorRecord::new(ErrorKind::NoHints, message)
        .with_file(model.display().to_string())
        .with_hint(format!(
            "write {name}.tabby.json (see `tabby schema`) and drop {} again",
            file_name(model)
        ))
}

/// The error record of a child that failed: its own `--json` error, or what its exit status
/// and the end of its stderr say (the memory cap, a signal).
fn failure_record(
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

/// A job's two output files in one folder.
struct Outputs {
    model: PathBuf,
    report: PathBuf,
}

impl Outputs {
    fn new(dir: &Path, name: &str) -> Outputs {
        Outputs {
            model: dir.join(format!("{name}.3mf")),
            report: dir.join(format!("{name}.report.json")),
        }
    }
}

/// Renames the staged report, then the staged 3MF, into place, and syncs the folder.
fn promote(staged: &Outputs, outputs: &Outputs) -> io::Result<()> {
    fs::rename(&staged.report, &outputs.report)?;
    fs::rename(&staged.model, &outputs.model)?;
    if let Some(dir) = outputs.model.parent() {
        let _ = File::open(dir).and_then(|d| d.sync_all());
        let stale_error = error_path(dir, &crate::watch::files::job_name(&outputs.model));
        let _ = fs::remove_file(stale_error);
    }
    Ok(())
}

fn error_path(out: &Path, name: &str) -> PathBuf {
    out.join(format!("{name}.error.json"))
}

/// Starts the child, waits for it under the limits; returns how it ended and the tail of
/// its stderr.
///
/// Its stderr is a pipe, not a file: a file in `OUT` would fill with the disk it reports on,
/// and a child whose stderr write fails panics (exit 101), which would turn a full disk into
/// a crash and the inputs into failed ones.
fn run_child(
    ctx: &JobContext,
    model: &Path,
    hints: &Path,
    staged: &Outputs,
) -> io::Result<(ChildEnd, String)> {
    let mut command = Command::new(&ctx.runner.program);
    command
        .args(&ctx.runner.args)
        .arg("apply")
        .arg(model)
        .arg("--hints")
        .arg(hints)
        .arg("-o")
        .arg(&staged.model)
        .arg("--report")
        .arg(&staged.report)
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
fn child_error(stderr: &str, folders: &[(&Path, &Path)]) -> ErrorRecord {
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

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

/// Moves, keeps or deletes the inputs of a done job.
fn finish_done(claim: Claim, hints: &HintsSource, ctx: &JobContext) {
    let done = ctx.folders.input.join("done");
    let model_name = file_name(&claim.original);
    let result = match ctx.done {
        DoneAction::Move => claim.finish_move(&done.join(&model_name)),
        DoneAction::Keep => claim.restore(),
        DoneAction::Delete => claim.finish_delete(),
    };
    if let Err(e) = result {
        tracing::warn!(model = model_name, "finishing the inputs: {e}");
    }
    if let HintsSource::Sidecar(sidecar) = hints {
        let side_files = sides::named(sidecar);
        let (result, fate) = match ctx.done {
            DoneAction::Move => (
                fs::rename(sidecar, done.join(file_name(sidecar))),
                SideFate::MoveTo(&done),
            ),
            DoneAction::Keep => (Ok(()), SideFate::Keep),
            DoneAction::Delete => (fs::remove_file(sidecar), SideFate::Delete),
        };
        if let Err(e) = result {
            tracing::warn!(sidecar = %sidecar.display(), "finishing the sidecar: {e}");
        }
        finish_sides(ctx, &side_files, fate);
    }
}

/// Sends a finished job's side files after its sidecar ([`sides::finish`]).
fn finish_sides(ctx: &JobContext, side_files: &[PathBuf], fate: SideFate) {
    let input = &ctx.folders.input;
    sides::finish(input, &input.join(FOLDER_HINTS), side_files, fate);
}

/// Writes the error file, removes an older output, moves the inputs to `IN/failed/`.
fn fail(
    name: &str,
    claim: Claim,
    hints: &HintsSource,
    error: ErrorRecord,
    exit_code: Option<i32>,
    ctx: &JobContext,
) -> Outcome {
    let input = &ctx.folders.input;
    let failed = input.join("failed");
    let kind = error.kind;
    let hints_name = match hints {
        HintsSource::Sidecar(p) | HintsSource::Folder(p) => Value::String(file_name(p)),
        HintsSource::Missing => Value::Null,
    };
    let record = json!({
        "error": error,
        "model": file_name(&claim.original),
        "hints": hints_name,
        "exit_code": exit_code,
        "inputs_moved_to": failed.display().to_string(),
        "tabby": env!("CARGO_PKG_VERSION"),
    });
    let out = &ctx.folders.output;
    let text = serde_json::to_vec_pretty(&record).unwrap_or_default();
    if let Err(e) = atomic::write(&error_path(out, name), &text) {
        return retry(name, claim, format!("writing the error file: {e}"), ctx);
    }
    let outputs = Outputs::new(out, name);
    let _ = fs::remove_file(&outputs.model);
    let _ = fs::remove_file(&outputs.report);
    ctx.ledger.remove(name);
    tracing::warn!(job = name, %kind, message = %error.message, "failed");
    let model_name = file_name(&claim.original);
    if let Err(e) = claim.finish_move(&failed.join(&model_name)) {
        tracing::warn!(model = model_name, "moving to failed/: {e}");
    }
    if let HintsSource::Sidecar(sidecar) = hints {
        let side_files = sides::named(sidecar);
        if let Err(e) = fs::rename(sidecar, failed.join(file_name(sidecar))) {
            tracing::warn!(sidecar = %sidecar.display(), "moving to failed/: {e}");
        }
        finish_sides(ctx, &side_files, SideFate::MoveTo(&failed));
    }
    Outcome::Failed(kind)
}

/// Puts the model back for a later try (an environment failure).
fn retry(name: &str, claim: Claim, message: String, ctx: &JobContext) -> Outcome {
    tracing::warn!(job = name, "environment problem, will retry: {message}");
    let record = json!({
        "error": ErrorRecord::new(ErrorKind::Environment, message.clone())
            .with_hint("the job is retried later"),
        "model": file_name(&claim.original),
        "retry": true,
        "tabby": env!("CARGO_PKG_VERSION"),
    });
    let text = serde_json::to_vec_pretty(&record).unwrap_or_default();
    let _ = atomic::write(&error_path(&ctx.folders.output, name), &text);
    if let Err(e) = claim.restore() {
        tracing::warn!(job = name, "putting the model back: {e}");
    }
    Outcome::Retry(message)
}

/// Whether `path` was modified less than `window` ago (or its time is in the future).
fn changed_within(path: &Path, window: Duration) -> bool {
    fs::metadata(path)
        .and_then(|m| m.modified())
        .is_ok_and(|t| t.elapsed().map_or(true, |age| age < window))
}

/// Puts back a model that could not be read while it may still be arriving.
fn wait_for_rest(name: &str, claim: Claim, message: &str) -> Outcome {
    tracing::info!(
        job = name,
        "cannot be read yet and changed recently, waiting for the rest of it: {message}"
    );
    if let Err(e) = claim.restore() {
        tracing::warn!(job = name, "putting the model back: {e}");
    }
    Outcome::Unfinished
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
