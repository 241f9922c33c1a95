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
//! swallow what it says (`tests/suite/watch_full_disk.rs` runs all this on a full tmpfs);
//! [`child`] starts it and reads what it said.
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
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

mod child;

use child::{ChildEnd, child_error, failure_record, run_child};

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
    let (input, out) = (&ctx.folders.input, &ctx.folders.output);
    let (hints_path, inputs) = match job_inputs(name, &claim, hints, input) {
        Ok(found) => found,
        Err(Early::Fail(error)) => return fail(name, claim, hints, *error, None, ctx),
        Err(Early::Retry(message)) => return retry(name, claim, message, ctx),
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
    let (end, stderr) = match run_child(
        ctx,
        &claim.model,
        &hints_path,
        &staged.model,
        &staged.report,
    ) {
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
            return fail(name, claim, hints, time_limit_error(limit), None, ctx);
        }
        ChildEnd::Exited(status) => status,
    };
    let seconds = started.elapsed().as_secs_f64();
    match status.code().map(|c| (c, Exit::from_code(c))) {
        Some((_, Some(Exit::Ok))) if staged.model.is_file() && staged.report.is_file() => {
            if let Err(e) = promote(&staged, &outputs) {
                return retry(name, claim, format!("writing the outputs: {e}"), ctx);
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
            let folders = [(claim.dir(), input.as_path()), (staging, out.as_path())];
            let error = failure_record(status, &stderr, ctx, &folders);
            let code = code.map(|(c, _)| c);
            failed(name, claim, hints, may_wait, ctx, error, code)
        }
    }
}

/// The error of a child stopped at the time limit.
fn time_limit_error(limit: Duration) -> ErrorRecord {
    let message = format!(
        "the job ran over its time limit of {} s and was stopped",
        limit.as_secs_f64()
    );
    ErrorRecord::new(ErrorKind::TimeLimit, message)
        .with_hint("raise --time-limit, or use a smaller model or fewer units")
}

/// Ends a job whose child failed with `error` (exit `code`): a model that cannot be read and
/// changed recently waits for the rest of its copy ([`JobContext::unfinished_wait`]); any
/// other error is the job's.
fn failed(
    name: &str,
    claim: Claim,
    hints: &HintsSource,
    may_wait: bool,
    ctx: &JobContext,
    error: ErrorRecord,
    code: Option<i32>,
) -> Outcome {
    if error.kind != ErrorKind::Model {
        return fail(name, claim, hints, error, code, ctx);
    }
    if may_wait && changed_within(&claim.model, ctx.unfinished_wait) {
        return wait_for_rest(name, claim, &error.message);
    }
    let error = if may_wait {
        error
    } else {
        unfinished(error, ctx)
    };
    fail(name, claim, hints, error, code, ctx)
}

/// What ends a job before its child runs.
enum Early {
    /// The job fails with this error.
    Fail(Box<ErrorRecord>),
    /// The job is put back, to be retried, for this reason.
    Retry(String),
}

/// The job's hints file and what its inputs hash to.
fn job_inputs(
    name: &str,
    claim: &Claim,
    hints: &HintsSource,
    input: &Path,
) -> Result<(PathBuf, Inputs), Early> {
    let hints_path = match hints {
        HintsSource::Sidecar(p) | HintsSource::Folder(p) => p.clone(),
        HintsSource::Missing => {
            return Err(Early::Fail(Box::new(no_hints(
                name,
                &claim.original,
                input,
            ))));
        }
    };
    match Inputs::of(&claim.model, &hints_path) {
        Ok(inputs) => Ok((hints_path, inputs)),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            let message = format!("{}: the hints file disappeared: {e}", hints_path.display());
            Err(Early::Fail(Box::new(
                ErrorRecord::new(ErrorKind::NoHints, message)
                    .with_file(hints_path.display().to_string()),
            )))
        }
        Err(e) => Err(Early::Retry(format!("reading the inputs: {e}"))),
    }
}

/// A model error of a file that has not changed for the wait: it says that a copy may have
/// stopped part-way.
fn unfinished(error: ErrorRecord, ctx: &JobContext) -> ErrorRecord {
    error.with_hint(format!(
        "the file had not changed for {} s: if it was being copied, the copy stopped part-way; \
         copy it again",
        ctx.unfinished_wait.as_secs_f64()
    ))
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
