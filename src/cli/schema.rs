//! `tabby schema`: prints the JSON Schema of the hints file (version 1) on stdout.
//!
//! Editors that understand JSON Schema validate and complete a hints file that names it in
//! its `$schema` key. The schema is the one [`tabby::hints::json_schema`] derives; the
//! reader checks a few relations between values that a schema cannot express (see there).

use super::{CliError, Exit};

/// Runs `tabby schema`.
pub fn run() -> Result<Exit, CliError> {
    let text =
        serde_json::to_string_pretty(&tabby::hints::json_schema()).map_err(|e| CliError {
            code: Exit::Environment,
            message: format!("cannot format the schema: {e}"),
        })?;
    outln!("{text}");
    Ok(Exit::Ok)
}
