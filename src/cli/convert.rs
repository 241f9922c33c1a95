//! `tabby convert IN OUT`: STL, OBJ or 3MF in; 3MF or binary STL out.
//!
//! Every object is welded on the way, so a 3MF written from an STL shares its vertices as the
//! 3MF specification requires of a manifold mesh. The output is written atomically, and the
//! input is never overwritten.

use super::{CliError, Exit, io_exit};
use clap::Args;
use std::path::PathBuf;
use tabby::io::{self, Format, Model, Object, atomic, stl, threemf};
use tabby::mesh::weld::{WeldOptions, weld};

/// Arguments of `tabby convert`.
#[derive(Args)]
pub struct ConvertArgs {
    /// The model to read (.stl, .obj or .3mf).
    input: PathBuf,
    /// The file to write (.3mf, or .stl for binary STL).
    output: PathBuf,
}

/// Runs `tabby convert`.
pub fn run(args: &ConvertArgs) -> Result<Exit, CliError> {
    let format = match Format::from_path(&args.output) {
        Some(f @ (Format::ThreeMf | Format::Stl)) => f,
        _ => {
            return Err(CliError::bad_input(format!(
                "{}: can only write .3mf or .stl",
                args.output.display()
            )));
        }
    };
    if same_file(&args.input, &args.output) {
        return Err(CliError::bad_input(format!(
            "{}: the output would overwrite the input",
            args.output.display()
        )));
    }
    let model = io::read_path(&args.input)?;
    for w in &model.warnings {
        eprintln!("tabby: warning: {}: {w}", args.input.display());
    }
    let welded = Model {
        objects: model
            .objects
            .iter()
            .map(|o| Object {
                mesh: weld(&o.mesh, &WeldOptions::DEFAULT).mesh,
                ..o.clone()
            })
            .collect(),
        ..model
    };
    let bytes = match format {
        Format::Stl => {
            let header = format!("tabby {}", env!("CARGO_PKG_VERSION"));
            stl::write_binary(&welded.merged(), &header)
        }
        _ => threemf::write_model(&welded, &threemf::WriteOptions::default()).map_err(|e| {
            CliError {
                code: Exit::Failed,
                message: format!("{}: {e}", args.output.display()),
            }
        })?,
    };
    atomic::write(&args.output, &bytes).map_err(|e| CliError {
        code: io_exit(&e),
        message: format!("{}: {e}", args.output.display()),
    })?;
    let triangles: usize = welded.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    eprintln!(
        "tabby: wrote {} ({} object{}, {triangles} triangles)",
        args.output.display(),
        welded.objects.len(),
        if welded.objects.len() == 1 { "" } else { "s" }
    );
    Ok(Exit::Ok)
}

/// Whether both paths name one existing file.
fn same_file(a: &std::path::Path, b: &std::path::Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}
