//! `tabby scad FILE.scad [-o OUT.3mf | --to-folder DIR] [--openscad PATH]`.
//!
//! Runs openscad headless on the file, reads the `tabby.scad` echo records into a hints file
//! (see `tabby::scad`), and then either textures the mesh exactly as `tabby apply` does (the
//! same code: report first, 3MF last, each atomically) or drops `NAME.tabby.json` and then
//! `NAME.stl` into a watch folder, each atomically, so that the daemon pairs them at once.
//!
//! Exit codes: 0 done; 1 the result failed verification; 2 openscad failed, no tabby records,
//! a malformed record, or bad hints; 3 openscad is missing, or a file could not be written.

use super::apply::{self, ApplyArgs};
use super::{CliError, Exit, io_exit};
use clap::{Args, FromArgMatches};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use tabby::io::atomic;
use tabby::scad::{self, ScadError};

/// Arguments of `tabby scad`.
#[derive(Args)]
pub struct ScadArgs {
    /// The OpenSCAD model; it includes tabby.scad and calls its modules.
    file: PathBuf,
    /// The 3MF to write. Default: `NAME.textured.3mf` beside the .scad file.
    #[arg(short = 'o', long = "output", conflicts_with = "to_folder")]
    output: Option<PathBuf>,
    /// Instead of texturing here, drop NAME.stl and NAME.tabby.json into this watch folder.
    #[arg(long, value_name = "DIR")]
    to_folder: Option<PathBuf>,
    /// The openscad program. Default: `openscad` on the PATH.
    #[arg(long, value_name = "PATH", default_value = "openscad")]
    openscad: PathBuf,
    /// No progress or summary on stderr.
    #[arg(long)]
    quiet: bool,
}

/// A temporary folder, removed when dropped.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `tabby scad`.
pub fn run(args: &ScadArgs) -> Result<Exit, CliError> {
    let stem = args
        .file
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .ok_or_else(|| {
            CliError::bad_input(format!("{}: not a .scad file name", args.file.display()))
        })?
        .to_owned();
    if !args.file.is_file() {
        return Err(CliError::bad_input(format!(
            "{}: no such file",
            args.file.display()
        )));
    }
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    let scratch =
        Scratch(std::env::temp_dir().join(format!("tabby-scad-{}-{nanos}", std::process::id())));
    std::fs::create_dir_all(&scratch.0).map_err(|e| CliError {
        code: Exit::Environment,
        message: format!("{}: {e}", scratch.0.display()),
    })?;
    let stl = scratch.0.join(format!("{stem}.stl"));
    let echoes = scad::run_openscad(&args.openscad, &args.file, &stl).map_err(scad_error)?;
    let hints = scad::hints_from_echoes(&echoes, &args.file).map_err(scad_error)?;
    let write = |path: &Path, bytes: &[u8]| {
        atomic::write(path, bytes).map_err(|e| CliError {
            code: io_exit(&e),
            message: format!("{}: {e}", path.display()),
        })
    };

    if let Some(dir) = &args.to_folder {
        if !dir.is_dir() {
            return Err(CliError::bad_input(format!(
                "{}: the watch folder does not exist",
                dir.display()
            )));
        }
        let mesh = std::fs::read(&stl).map_err(|e| CliError {
            code: Exit::Environment,
            message: format!("{}: {e}", stl.display()),
        })?;
        let sidecar = dir.join(format!("{stem}.tabby.json"));
        let model = dir.join(format!("{stem}.stl"));
        write(&sidecar, hints.as_bytes())?;
        write(&model, &mesh)?;
        if !args.quiet {
            eprintln!("tabby: wrote {} and {}", sidecar.display(), model.display());
        }
        return Ok(Exit::Ok);
    }

    let sidecar = tabby::hints::sidecar_path(&stl);
    write(&sidecar, hints.as_bytes())?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| args.file.with_extension("textured.3mf"));
    let mut argv: Vec<OsString> = vec!["apply".into(), stl.into(), "-o".into(), output.into()];
    if args.quiet {
        argv.push("--quiet".into());
    }
    let command = <ApplyArgs as clap::Args>::augment_args(clap::Command::new("apply"));
    let matches = command
        .try_get_matches_from(argv)
        .map_err(|e| CliError::bad_input(e.to_string()))?;
    let apply_args =
        ApplyArgs::from_arg_matches(&matches).map_err(|e| CliError::bad_input(e.to_string()))?;
    apply::run(&apply_args)
}

/// The CLI error of a `tabby::scad` error.
fn scad_error(e: ScadError) -> CliError {
    match &e {
        ScadError::Missing { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            CliError {
                code: Exit::Environment,
                message: format!(
                    "{e}\n  hint: install OpenSCAD (e.g. `apt install openscad`) or name it with --openscad PATH"
                ),
            }
        }
        ScadError::Missing { .. } => CliError {
            code: Exit::Environment,
            message: e.to_string(),
        },
        _ => CliError::bad_input(e.to_string()),
    }
}
