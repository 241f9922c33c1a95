//! The subcommands, and the mapping from library errors to exit codes.

pub mod apply;
pub mod check;
pub mod convert;
pub mod limits;
pub mod scad;
pub mod schema;
pub mod suggest;
pub mod watch;

use std::process::ExitCode;
use tabby::io::ReadError;

/// The documented exit codes.
/// Ordered by severity, so that the worst of several outcomes is their maximum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Exit {
    /// Done.
    Ok = 0,
    /// The result failed verification, or `check` found a model unprintable.
    Failed = 1,
    /// Bad input or usage.
    BadInput = 2,
    /// A missing program, a full disk, no permission.
    Environment = 3,
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> ExitCode {
        ExitCode::from(e as u8)
    }
}

/// A failure to report: one message, one exit code.
#[derive(Debug)]
pub struct CliError {
    /// The exit code.
    pub code: Exit,
    /// What went wrong, where, and what to do.
    pub message: String,
}

impl CliError {
    /// A bad-input error.
    pub fn bad_input(message: impl Into<String>) -> CliError {
        CliError {
            code: Exit::BadInput,
            message: message.into(),
        }
    }
}

/// The exit code an I/O error deserves: a missing input is the user's; the rest is the
/// environment's.
pub fn io_exit(e: &std::io::Error) -> Exit {
    match e.kind() {
        std::io::ErrorKind::NotFound | std::io::ErrorKind::InvalidInput => Exit::BadInput,
        _ => Exit::Environment,
    }
}

impl From<ReadError> for CliError {
    fn from(e: ReadError) -> CliError {
        let code = match &e {
            ReadError::Io { source, .. } => io_exit(source),
            _ => Exit::BadInput,
        };
        CliError {
            code,
            message: e.to_string(),
        }
    }
}
