//! `tabby apply MODEL [--hints FILE] [-o OUT.3mf] [--report FILE] [--separate-volume
//! [--texture-extruder N]] [--tolerance MM] [--json] [--quiet]`.
//!
//! Runs the pipeline, then writes the report and the 3MF, in that order, each atomically, so
//! that a 3MF's presence means the job is done. On failure nothing is written (a report already
//! written is removed if the 3MF then cannot be), and the error goes to stderr: one line, or
//! with `--json` one JSON object `{"error": {"kind", "message", "file", "line", "column",
//! "pointer", "hint"}}`.

use super::limits::LimitArgs;
use super::{CliError, Exit, io_exit};
use clap::Args;
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use tabby::failure::{ErrorKind, ErrorRecord};
use tabby::hints;
use tabby::io::atomic;
use tabby::pipeline::{self, PipelineError, RunOptions};

/// Arguments of `tabby apply`.
#[derive(Args)]
pub struct ApplyArgs {
    /// The model to texture (.stl, .obj or .3mf).
    model: PathBuf,
    /// The hints file. Default: the sidecar beside the model (`part.tabby.json`).
    #[arg(long)]
    hints: Option<PathBuf>,
    /// The 3MF to write. Default: `part.textured.3mf` beside the model.
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
    /// The report to write. Default: `<output stem>.report.json` beside the output.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Print the report to stdout, and errors to stderr, as JSON.
    #[arg(long)]
    json: bool,
    /// No progress or summary on stderr.
    #[arg(long)]
    quiet: bool,
    /// Write the texture as its own part of the same object (the bumps, each closed by its
    /// footprint on the base), so that a multi-material printer can print it in another
    /// colour. Bumps only: an emboss or a hole is a usage error.
    #[arg(long)]
    separate_volume: bool,
    /// The chordal tolerance in millimetres: how far curved outlines and profiles may depart
    /// from their ideal shape. Smaller is smoother and heavier.
    #[arg(long, value_name = "MM", default_value_t = RunOptions::DEFAULT.tolerance_mm,
          value_parser = positive_mm)]
    tolerance: f64,
    /// With --separate-volume: the extruder (1 = the first) that prints the texture part,
    /// written into the slicer project's settings of that part (a PrusaSlicer project's
    /// volume `extruder`); the base keeps its own. Needs a slicer project as the model: an
    /// STL, OBJ or plain 3MF has nowhere to say it.
    #[arg(
        long,
        value_name = "N",
        requires = "separate_volume",
        value_parser = clap::value_parser!(u32).range(1..=255)
    )]
    texture_extruder: Option<u32>,
    /// How far an image unit's surface may depart from the image's height, in millimetres;
    /// smaller follows the image more closely with more triangles.
    #[arg(long, value_name = "MM", default_value_t = RunOptions::DEFAULT.height_tolerance_mm, value_parser = positive_mm)]
    height_tolerance: f64,
    #[command(flatten)]
    limits: LimitArgs,
}

/// A length in millimetres that must be a positive finite number.
fn positive_mm(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{text}` is not a positive number of millimetres")),
    }
}

/// How long a run goes before progress is shown.
const PROGRESS_AFTER: Duration = Duration::from_secs(1);

/// The default output of a model: `dir/part.stl` → `dir/part.textured.3mf`.
pub fn default_output(model: &Path) -> PathBuf {
    model.with_extension("textured.3mf")
}

/// The default report of an output: `dir/x.3mf` → `dir/x.report.json`.
pub fn default_report(output: &Path) -> PathBuf {
    output.with_extension("report.json")
}

/// Runs `tabby apply`.
pub fn run(args: &ApplyArgs) -> Result<Exit, CliError> {
    let hints_path = args
        .hints
        .clone()
        .unwrap_or_else(|| hints::sidecar_path(&args.model));
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(&args.model));
    let report_path = args
        .report
        .clone()
        .unwrap_or_else(|| default_report(&output));
    let fail = |e: CliError| Err(failure(args.json, e, None));
    if let Err(e) = args.limits.limit_memory(args.json) {
        return fail(e);
    }
    if let Err(e) = check_paths(args, &hints_path, &output, &report_path) {
        return fail(e);
    }

    let started = Instant::now();
    let shown = Cell::new(false);
    let quiet = args.quiet;
    let progress = |stage: &str| {
        if !quiet && started.elapsed() >= PROGRESS_AFTER {
            shown.set(true);
            eprintln!("tabby: {stage}… ({:.1} s)", started.elapsed().as_secs_f64());
        }
    };
    let options = args.limits.options(RunOptions {
        progress: &progress,
        separate_volume: args.separate_volume,
        tolerance_mm: args.tolerance,
        texture_extruder: args.texture_extruder.and_then(std::num::NonZeroU32::new),
        height_tolerance_mm: args.height_tolerance,
        ..RunOptions::DEFAULT
    });
    let outcome = match pipeline::run(&args.model, &hints_path, &options) {
        Ok(o) => o,
        Err(e) => return Err(pipeline_failure(args.json, &e)),
    };
    let report = serde_json::to_vec_pretty(&outcome.report).expect("reports serialize");
    let write = |path: &Path, bytes: &[u8]| {
        atomic::write(path, bytes).map_err(|e| CliError {
            code: io_exit(&e),
            message: format!("{}: {e}", path.display()),
        })
    };
    write(&report_path, &report).map_err(|e| failure(args.json, e, None))?;
    if let Err(e) = write(&output, &outcome.model) {
        let _ = std::fs::remove_file(&report_path);
        return Err(failure(args.json, e, None));
    }
    if args.json {
        outln!("{}", String::from_utf8_lossy(&report));
    }
    if !quiet {
        summarise(&outcome.report, &output, &report_path, started);
    }
    Ok(Exit::Ok)
}

/// Refuses, before any work, a missing model or hints file and outputs that are not a 3MF or
/// would overwrite an input.
fn check_paths(
    args: &ApplyArgs,
    hints_path: &Path,
    output: &Path,
    report_path: &Path,
) -> Result<(), CliError> {
    if !args.model.exists() {
        return Err(CliError::bad_input(format!(
            "{}: no such model file",
            args.model.display()
        )));
    }
    if output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        != Some("3mf".into())
    {
        return Err(CliError::bad_input(format!(
            "{}: the output must be a .3mf file",
            output.display()
        )));
    }
    for written in [output, report_path] {
        for input in [args.model.as_path(), hints_path] {
            if same_path(written, input) {
                return Err(CliError::bad_input(format!(
                    "{}: the output would overwrite the input {}",
                    written.display(),
                    input.display()
                )));
            }
        }
    }
    if args.hints.is_none() && !hints_path.exists() {
        return Err(CliError::bad_input(format!(
            "{}: no hints file; write one beside the model (see `tabby schema`) or name it with --hints",
            hints_path.display()
        )));
    }

    Ok(())
}

/// Prints the warnings and one line of what was written, with units, triangles and size.
fn summarise(
    report: &pipeline::report::Report,
    output: &Path,
    report_path: &Path,
    started: Instant,
) {
    for w in &report.warnings {
        eprintln!("tabby: warning: {w}");
    }
    let units: usize = report.textures.iter().map(|t| t.pattern.units).sum();
    let triangles: usize = report.verification.iter().map(|v| v.triangles).sum();
    eprintln!(
        "tabby: wrote {} ({units} unit{}, {triangles} triangles, {}) and {} in {:.2} s",
        output.display(),
        if units == 1 { "" } else { "s" },
        size(report.bytes),
        report_path.display(),
        started.elapsed().as_secs_f64()
    );
}

/// A file size as a person reads it: `512 bytes`, `48.3 kB`, `4.7 MB`.
fn size(bytes: usize) -> String {
    match bytes {
        0..1000 => format!("{bytes} bytes"),
        1000..1_000_000 => format!("{:.1} kB", bytes as f64 / 1e3),
        _ => format!("{:.1} MB", bytes as f64 / 1e6),
    }
}

/// The CLI error for a pipeline error, printed as JSON when asked.
pub fn pipeline_failure(json: bool, e: &PipelineError) -> CliError {
    let mut message = e.to_string();
    if let Some(hint) = e.hint()
        && !json
    {
        message.push_str(&format!("\n  hint: {hint}"));
    }
    let code = e.exit();
    failure(json, CliError { code, message }, Some(e.record()))
}

/// Prints the error as JSON when asked (then the caller prints nothing more).
fn failure(json: bool, e: CliError, record: Option<ErrorRecord>) -> CliError {
    if !json {
        return e;
    }
    let record = record.unwrap_or_else(|| {
        let kind = match e.code {
            Exit::Environment => ErrorKind::Environment,
            _ => ErrorKind::Usage,
        };
        ErrorRecord::new(kind, e.message)
    });
    eprintln!("{}", record.to_line());
    CliError {
        code: e.code,
        message: String::new(),
    }
}

/// Whether two paths name the same file (or would: the same absolute path).
fn same_path(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => std::path::absolute(a).ok() == std::path::absolute(b).ok(),
    }
}
