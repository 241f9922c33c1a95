//! The `tabby` command: a thin shell over the library. Each subcommand lives in `cli/`.
//!
//! Exit codes, for every command: 0 done; 1 the result failed verification (or `check` found
//! a model unprintable); 2 bad input or usage; 3 an environment problem (a missing program, a
//! full disk, no permission).

mod cli;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[global_allocator]
static ALLOCATOR: cli::limits::Allocator = cli::limits::Allocator;

/// An "Exit codes:" help section from its lines.
macro_rules! exit_codes {
    ($($line:literal),* $(,)?) => {
        concat!("Exit codes:", $("\n  ", $line),*)
    };
}

const EXIT_CODES: &str = exit_codes!(
    "0  done",
    "1  the result failed verification (check: a model is not printable)",
    "2  bad input or usage",
    "3  an environment problem (missing program, disk full, permissions)",
);
const APPLY_EXIT: &str = exit_codes!(
    "0  done",
    "1  the result failed verification",
    "2  bad input or usage",
    "3  an environment problem (missing program, disk full, permissions)",
);
const CHECK_EXIT: &str = exit_codes!(
    "0  every model is printable",
    "1  a model is not printable",
    "2  a model cannot be read, or bad usage",
    "3  an environment problem (permissions)",
);
const CONVERT_EXIT: &str = exit_codes!(
    "0  done",
    "1  the model cannot be written in the output format",
    "2  bad input or usage",
    "3  an environment problem (disk full, permissions)",
);
const EDIT_EXIT: &str = exit_codes!(
    "0  stopped",
    "2  the model cannot be read, or bad usage (an address that cannot be bound)",
    "3  an environment problem (no random source, permissions)",
);
const SCHEMA_EXIT: &str = exit_codes!("0  done", "3  standard output cannot be written");
const SUGGEST_EXIT: &str = exit_codes!(
    "0  done",
    "1  the units cannot be imprinted on the surface",
    "2  bad input or usage",
    "3  an environment problem (disk full, permissions)",
);
const WATCH_EXIT: &str = exit_codes!(
    "0  stopped (with --once: every job done)",
    "1  with --once: a job failed",
    "2  bad folders or usage",
    "3  an environment problem (inotify limits, permissions; with --once: a job waits for a retry)",
);

/// Autocomplete textures for 3D printing.
#[derive(Parser)]
#[command(name = "tabby", version, about, after_help = EXIT_CODES)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Texture a model as its hints describe, verify it, and write a 3MF and a report.
    #[command(after_help = APPLY_EXIT)]
    Apply(cli::apply::ApplyArgs),
    /// Check that models are closed, manifold, consistently oriented solids.
    #[command(after_help = CHECK_EXIT)]
    Check(cli::check::CheckArgs),
    /// Convert a model: STL, OBJ or 3MF in; 3MF or binary STL out.
    #[command(after_help = CONVERT_EXIT)]
    Convert(cli::convert::ConvertArgs),
    /// Demonstrate units in a local web page and see the suggested pattern as you edit.
    #[command(after_help = EDIT_EXIT)]
    Edit(cli::edit::EditArgs),
    /// Print the JSON Schema of the hints file (`part.tabby.json`).
    #[command(after_help = SCHEMA_EXIT)]
    Schema,
    /// Run OpenSCAD on a .scad file that uses tabby.scad, then texture it or drop it in a watch folder.
    #[command(after_help = APPLY_EXIT)]
    Scad(cli::scad::ScadArgs),
    /// Show what `apply` would do (units, region, chart) and draw a preview PNG.
    #[command(after_help = SUGGEST_EXIT)]
    Suggest(cli::suggest::SuggestArgs),
    /// Watch a folder: texture every model that arrives with its hints (a daemon).
    #[command(after_help = WATCH_EXIT)]
    Watch(cli::watch::WatchArgs),
}

fn main() -> ExitCode {
    let args = Args::parse();
    let result = match args.command {
        Command::Apply(a) => cli::apply::run(&a),
        Command::Check(a) => cli::check::run(&a),
        Command::Convert(a) => cli::convert::run(&a),
        Command::Edit(a) => cli::edit::run(&a),
        Command::Schema => cli::schema::run(),
        Command::Scad(a) => cli::scad::run(&a),
        Command::Suggest(a) => cli::suggest::run(&a),
        Command::Watch(a) => cli::watch::run(&a),
    };
    match result {
        Ok(code) => code.into(),
        Err(e) => {
            if !e.message.is_empty() {
                eprintln!("tabby: {}", e.message);
            }
            e.code.into()
        }
    }
}
