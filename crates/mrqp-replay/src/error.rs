//! The error type of the replay writer.

use std::path::{Path, PathBuf};

/// What went wrong while writing a replay. Every message says what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// A file the page needs (the 3D library, a mesh) is missing or unreadable.
    #[error("{what} {path}: {reason}; {fix}")]
    Asset {
        /// What the file is.
        what: String,
        /// Where it was looked for.
        path: PathBuf,
        /// Why it cannot be used.
        reason: String,
        /// What to do.
        fix: String,
    },
    /// The input does not make a replay (no run, a bad rate, an entity unknown to its model...).
    #[error("replay input: {0}")]
    Input(String),
    /// The forward kinematics of a logged configuration failed.
    #[error("forward kinematics of {entity}: {reason}")]
    Kinematics {
        /// The entity.
        entity: String,
        /// The dynamics library's message.
        reason: String,
    },
    /// Writing the page failed.
    #[error("cannot write {path}: {source}; check that the folder exists and is writable")]
    Write {
        /// The page's path.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
}

impl ReplayError {
    pub(crate) fn asset(what: &str, path: &Path, reason: impl std::fmt::Display) -> Self {
        ReplayError::Asset {
            what: what.to_string(),
            path: path.to_path_buf(),
            reason: reason.to_string(),
            fix: "run `cargo xtask models` (it fetches three.js and unpacks the robots' meshes into the model cache)"
                .to_string(),
        }
    }
}
