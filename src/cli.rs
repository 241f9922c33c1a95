//! The subcommands, and the mapping from library errors to the exit codes of
//! [`tabby::failure::Exit`].

/// Prints a line on standard output through [`out::line`]: a closed pipe ends the command
/// quietly with exit 0.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::out::line(format_args!($($arg)*))
    };
}

pub mod apply;
pub mod check;
pub mod convert;
pub mod edit;
pub mod limits;
pub mod out;
pub mod scad;
pub mod schema;
pub mod suggest;
pub mod watch;

pub use tabby::failure::Exit;
use tabby::io::ReadError;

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
