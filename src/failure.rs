//! How a failure is told to the outside: the documented exit codes, the names of error kinds,
//! and the error record that `tabby apply --json` prints and the watch daemon reads back.
//!
//! The binary and the daemon are two ends of one contract: the daemon runs `tabby apply` as a
//! child, decides from its [`Exit`] code whether to retry, and turns the child's
//! [`ErrorRecord`] into the `NAME.error.json` it writes. Both ends use the types here, so the
//! codes and the kind names are defined once. Kind names are snake_case in every file a user
//! sees, spelled by one table ([`ErrorKind`]'s [`Vocabulary::ALL`]).

use crate::vocab::Vocabulary;
use serde::{Deserialize, Deserializer, Serialize};

/// The documented exit codes of `tabby`, ordered by severity, so that the worst of several
/// outcomes is their maximum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Exit {
    /// Done.
    Ok = 0,
    /// The result failed verification, or `check` found a model unprintable.
    Failed = 1,
    /// Bad input or usage.
    BadInput = 2,
    /// A missing program, a full disk, no permission: worth retrying once fixed.
    Environment = 3,
}

impl Exit {
    /// Every exit code.
    pub const ALL: [Exit; 4] = [Exit::Ok, Exit::Failed, Exit::BadInput, Exit::Environment];

    /// The process exit code.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The exit code a process ended with, if it is one of ours.
    pub fn from_code(code: i32) -> Option<Exit> {
        Self::ALL.into_iter().find(|e| i32::from(e.code()) == code)
    }
}

impl From<Exit> for std::process::ExitCode {
    fn from(e: Exit) -> std::process::ExitCode {
        std::process::ExitCode::from(e.code())
    }
}

/// The kind of an error, as `--json` errors and error files name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The model could not be read.
    Model,
    /// The hints file could not be read or is invalid.
    Hints,
    /// The hints name no object, or one the model does not have.
    Object,
    /// The model is not a closed, oriented, manifold solid.
    NotSolid,
    /// A demonstrated point is off the surface or outside the region.
    Point,
    /// The region could not be selected.
    Region,
    /// The region could not be charted.
    Chart,
    /// The unit's shape could not be made.
    Shape,
    /// A combination the tool does not support.
    Unsupported,
    /// The imprint of the units failed.
    Imprint,
    /// The pattern could not be inferred.
    Pattern,
    /// A unit would break the solid.
    Unit,
    /// Making a texture's geometry failed.
    Texture,
    /// The result failed verification.
    Verification,
    /// The result could not be encoded.
    Encode,
    /// `--separate-volume` cannot write this texture.
    SeparateVolume,
    /// A texture's units stand on an earlier texture's.
    Overlap,
    /// Bad arguments or input outside the pipeline.
    Usage,
    /// A missing program, a full disk, no permission.
    Environment,
    /// A model in a watch folder has no hints.
    NoHints,
    /// A job ran over its time limit.
    TimeLimit,
    /// A job exited 0 but wrote no output.
    NoOutput,
    /// A job stopped without saying why.
    Crashed,
    /// A job most likely ran out of its memory cap.
    MemoryLimit,
}

impl Vocabulary for ErrorKind {
    const ALL: &'static [(ErrorKind, &'static str)] = &[
        (ErrorKind::Model, "model"),
        (ErrorKind::Hints, "hints"),
        (ErrorKind::Object, "object"),
        (ErrorKind::NotSolid, "not_solid"),
        (ErrorKind::Point, "point"),
        (ErrorKind::Region, "region"),
        (ErrorKind::Chart, "chart"),
        (ErrorKind::Shape, "shape"),
        (ErrorKind::Unsupported, "unsupported"),
        (ErrorKind::Imprint, "imprint"),
        (ErrorKind::Pattern, "pattern"),
        (ErrorKind::Unit, "unit"),
        (ErrorKind::Texture, "texture"),
        (ErrorKind::Verification, "verification"),
        (ErrorKind::Encode, "encode"),
        (ErrorKind::SeparateVolume, "separate_volume"),
        (ErrorKind::Overlap, "overlap"),
        (ErrorKind::Usage, "usage"),
        (ErrorKind::Environment, "environment"),
        (ErrorKind::NoHints, "no_hints"),
        (ErrorKind::TimeLimit, "time_limit"),
        (ErrorKind::NoOutput, "no_output"),
        (ErrorKind::Crashed, "crashed"),
        (ErrorKind::MemoryLimit, "memory_limit"),
    ];
}

crate::vocab::spelled!(ErrorKind);

impl<'de> Deserialize<'de> for ErrorKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        ErrorKind::from_name(&name)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown error kind {name:?}")))
    }
}

/// One error as `tabby apply --json` prints it (`{"error": {...}}` on one line of stderr) and
/// an error file holds it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ErrorRecord {
    /// What kind of error.
    pub kind: ErrorKind,
    /// What went wrong, and where.
    pub message: String,
    /// The file it is in, when it is in one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Its line in `file`, from 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// Its column in `file`, from 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<usize>,
    /// The JSON pointer of the hints value it is about.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pointer: Option<String>,
    /// What to do about it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hint: Option<String>,
}

impl ErrorRecord {
    /// A record with only a kind and a message.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> ErrorRecord {
        ErrorRecord {
            kind,
            message: message.into(),
            file: None,
            line: None,
            column: None,
            pointer: None,
            hint: None,
        }
    }

    /// The record with a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> ErrorRecord {
        self.hint = Some(hint.into());
        self
    }

    /// The record with a file.
    pub fn with_file(mut self, file: impl Into<String>) -> ErrorRecord {
        self.file = Some(file.into());
        self
    }

    /// The record a line of `--json` stderr holds, if it holds one.
    pub fn from_line(line: &str) -> Option<ErrorRecord> {
        #[derive(Deserialize)]
        struct Line {
            error: ErrorRecord,
        }
        serde_json::from_str::<Line>(line.trim())
            .ok()
            .map(|l| l.error)
    }

    /// The line `tabby apply --json` prints: `{"error": {...}}`, keys in sorted order.
    pub fn to_line(&self) -> String {
        serde_json::json!({ "error": self }).to_string()
    }

    /// Every text of the record that may hold a path, to rewrite paths in.
    pub fn texts_mut(&mut self) -> impl Iterator<Item = &mut String> {
        [
            Some(&mut self.message),
            self.file.as_mut(),
            self.hint.as_mut(),
        ]
        .into_iter()
        .flatten()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_are_the_documented_ones() {
        let codes: Vec<u8> = Exit::ALL.iter().map(|e| e.code()).collect();
        assert_eq!(codes, [0, 1, 2, 3]);
        assert_eq!(Exit::from_code(3), Some(Exit::Environment));
        assert_eq!(Exit::from_code(101), None);
        assert!(Exit::Environment > Exit::BadInput && Exit::BadInput > Exit::Failed);
    }

    #[test]
    fn kinds_are_snake_case_and_spelled_once() {
        for (i, (k, n)) in ErrorKind::ALL.iter().enumerate() {
            assert!(n.chars().all(|c| c.is_ascii_lowercase() || c == '_'), "{n}");
            assert!(
                ErrorKind::ALL[i + 1..]
                    .iter()
                    .all(|(j, m)| j != k && m != n)
            );
        }
    }

    #[test]
    fn the_readme_and_the_print_server_guide_name_every_kind_as_spelled() {
        let docs = [
            include_str!("../README.md"),
            include_str!("../integrations/print-server/README.md"),
        ]
        .concat();
        for (_, n) in ErrorKind::ALL {
            assert!(docs.contains(&format!("`{n}`")), "{n} is not documented");
        }
    }

    #[test]
    fn a_record_round_trips_through_its_line() {
        let mut r = ErrorRecord::new(ErrorKind::Hints, "bad").with_hint("fix it");
        r.line = Some(3);
        let line = r.to_line();
        assert_eq!(
            line,
            r#"{"error":{"hint":"fix it","kind":"hints","line":3,"message":"bad"}}"#
        );
        assert_eq!(ErrorRecord::from_line(&line), Some(r));
        assert_eq!(
            ErrorRecord::from_line(r#"{"error":{"kind":"nope","message":"x"}}"#),
            None
        );
        assert_eq!(ErrorRecord::from_line("thread 'main' panicked"), None);
    }
}
