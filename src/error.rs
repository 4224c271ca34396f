//! The library's error type and the program's exit codes.
//!
//! Every error names the URL or path it concerns and what was wrong, in one
//! line without a trailing period. Exit codes are decided in one place
//! ([`ExitCode`]); this module does not print anything.

use std::fmt;

/// Everything that can stop a job before a flight is written.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file or URL could not be fetched (missing, refused, timed out, ...).
    #[error("{location}: {reason}")]
    Fetch {
        /// The URL or path.
        location: String,
        /// What went wrong.
        reason: String,
    },
    /// The content was fetched but is not what the spec describes.
    #[error("{location}: {reason}")]
    BadData {
        /// The URL or path.
        location: String,
        /// What was wrong with it.
        reason: String,
    },
    /// A world file is missing, unreadable or not a valid world (exit 2,
    /// like any bad input named on the command line).
    #[error("bad world {path}: {reason}")]
    BadWorld {
        /// The world file.
        path: String,
        /// What was wrong, naming the feature.
        reason: String,
    },
    /// The command line or a requested job is not valid (bad date, start
    /// outside the area, ...).
    #[error("{0}")]
    Usage(String),
    /// Writing an output file failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The planner produced a flight that the independent check refused.
    /// This is a bug; nothing is written.
    #[error("internal error: the planned flight failed the final check: {0}")]
    IllegalFlight(String),
}

impl Error {
    /// The exit code for this error.
    pub fn exit_code(&self) -> ExitCode {
        match self {
            Error::Usage(_) | Error::BadWorld { .. } => ExitCode::Usage,
            Error::Fetch { .. } | Error::BadData { .. } => ExitCode::Data,
            Error::Write { .. } => ExitCode::Write,
            Error::IllegalFlight(_) => ExitCode::Internal,
        }
    }
}

/// The process exit status, documented in the README.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExitCode {
    /// Everything worked: all flights legal, complete and returned.
    Success,
    /// A check found a violation, or a flight is incomplete (`check`,
    /// `batch`).
    CheckFailed,
    /// Bad command line or request (clap's own errors also exit 2).
    Usage,
    /// Input data could not be fetched or is invalid.
    Data,
    /// A flight that breaks no rule was written, but not every sensor gave
    /// a good reading: some could not be reached (reported grey), or one
    /// with a good battery gave no reading (bad data, which the referee
    /// counts against "valid").
    Partial,
    /// An output file could not be written.
    Write,
    /// A bug: the planner's flight failed the final check.
    Internal,
}

impl From<ExitCode> for u8 {
    fn from(code: ExitCode) -> u8 {
        match code {
            ExitCode::Success => 0,
            ExitCode::CheckFailed => 1,
            ExitCode::Usage => 2,
            ExitCode::Data => 3,
            ExitCode::Partial => 4,
            ExitCode::Write => 5,
            ExitCode::Internal => 70,
        }
    }
}

impl fmt::Display for ExitCode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", u8::from(*self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_are_distinct() {
        let all = [
            ExitCode::Success,
            ExitCode::CheckFailed,
            ExitCode::Usage,
            ExitCode::Data,
            ExitCode::Partial,
            ExitCode::Write,
            ExitCode::Internal,
        ];
        let codes: std::collections::HashSet<u8> = all.iter().map(|&c| c.into()).collect();
        assert_eq!(codes.len(), all.len());
        assert_eq!(u8::from(ExitCode::Success), 0);
    }

    #[test]
    fn errors_map_to_their_codes() {
        let e = Error::Fetch { location: "http://x/y".into(), reason: "refused".into() };
        assert_eq!(e.exit_code(), ExitCode::Data);
        assert_eq!(e.to_string(), "http://x/y: refused");
        assert_eq!(Error::Usage("bad".into()).exit_code(), ExitCode::Usage);
    }
}
