//! The one error type of the reporting layer.

use std::path::{Path, PathBuf};

/// Everything that can go wrong while writing logs, plots and summaries.
///
/// Every variant that concerns a file names it; the `Display` text ends with a hint on how to fix the
/// problem.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// Creating, writing, reading or flushing a file failed.
    #[error("{action} {path}: {source} (hint: {hint})")]
    Io {
        /// What was being done ("cannot create", "cannot write", ...).
        action: &'static str,
        /// The file or directory concerned.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
        /// How to fix it.
        hint: &'static str,
    },
    /// A CSV row was ended with a number of cells different from the header's.
    #[error(
        "{path}: row {row} has {got} cells but the header has {expected} columns \
         (hint: push exactly one cell per header column before end_row; the row was discarded)"
    )]
    RowLength {
        /// The CSV file.
        path: PathBuf,
        /// Zero-based index of the data row (the header is not counted).
        row: u64,
        /// Number of header columns.
        expected: usize,
        /// Number of cells pushed.
        got: usize,
    },
    /// Input that the reporting layer cannot represent (an empty CSV header, series of unequal lengths,
    /// a NaN given to a strict statistic, ...).
    #[error("invalid input: {what} (hint: {hint})")]
    InvalidInput {
        /// What is wrong.
        what: String,
        /// How to fix it.
        hint: &'static str,
    },
    /// The plotting library failed to draw a figure.
    #[error("cannot draw {path}: {message} (hint: check the data for values the axes cannot show)")]
    Render {
        /// The image being drawn.
        path: PathBuf,
        /// The drawing library's message.
        message: String,
    },
    /// Encoding a PNG failed.
    #[error("cannot encode {path}: {message} (hint: the image may be too large; reduce its size)")]
    Png {
        /// The PNG file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// Serialising or parsing a JSON summary failed.
    #[error("JSON of {path}: {source} (hint: the file must be a summary written by write_summary)")]
    Json {
        /// The JSON file.
        path: PathBuf,
        /// The serialiser's error.
        #[source]
        source: serde_json::Error,
    },
}

impl ReportError {
    pub(crate) fn io(action: &'static str, path: &Path, source: std::io::Error) -> Self {
        let hint = match source.kind() {
            std::io::ErrorKind::NotFound => "create the parent directory first, or check the path",
            std::io::ErrorKind::PermissionDenied => "choose an output directory you may write to",
            std::io::ErrorKind::StorageFull => "free disk space or write to another disk",
            _ => "check that the path is a writable file in an existing directory",
        };
        Self::Io {
            action,
            path: path.to_path_buf(),
            source,
            hint,
        }
    }

    pub(crate) fn invalid(what: impl Into<String>, hint: &'static str) -> Self {
        Self::InvalidInput {
            what: what.into(),
            hint,
        }
    }
}
