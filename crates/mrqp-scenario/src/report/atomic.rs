//! Files written whole or not at all.
//!
//! Every file of a run (log, plots, summary) is written under a temporary name in its own folder,
//! `.<name>.<pid>-<n>.tmp`, and renamed to its name once complete (a rename within one folder replaces the
//! target in one step). A write that fails, or a process that stops before the end, leaves no file under
//! the final name: the temporary file is removed when the [`StagedFile`] is dropped without
//! [`StagedFile::commit`] (after a crash, only a hidden `.tmp` file can remain). A file that existed under
//! the final name stays as it was until the new one replaces it.

use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::ReportError;

/// A file being written under a temporary name beside its final path.
///
/// ```
/// # use mrqp_scenario::report::StagedFile;
/// # let dir = tempfile::tempdir()?;
/// use std::io::Write;
/// let path = dir.path().join("out.txt");
/// let staged = StagedFile::new(&path)?;
/// staged.create()?.write_all(b"complete\n")?;
/// assert!(!path.exists());
/// staged.commit()?;
/// assert_eq!(std::fs::read_to_string(&path)?, "complete\n");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct StagedFile {
    path: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl StagedFile {
    /// Reserves a temporary name for `path` in the same folder (nothing is created yet). `path` must have
    /// a file name.
    pub fn new(path: impl AsRef<Path>) -> Result<Self, ReportError> {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let path = path.as_ref().to_path_buf();
        let Some(name) = path.file_name() else {
            return Err(ReportError::invalid(
                format!("{} has no file name", path.display()),
                "give the path of a file, e.g. out/summary.json",
            ));
        };
        let tmp = path.with_file_name(format!(
            ".{}.{}-{}.tmp",
            name.to_string_lossy(),
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        Ok(Self {
            path,
            tmp,
            committed: false,
        })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary path, for writers that take a path instead of a file.
    pub fn tmp_path(&self) -> &Path {
        &self.tmp
    }

    /// Creates (or truncates) the temporary file. Errors name the final path.
    pub fn create(&self) -> Result<File, ReportError> {
        File::create(&self.tmp).map_err(|e| ReportError::io("cannot create", &self.path, e))
    }

    /// Moves the complete temporary file to the final path (its data on disk first) and returns the
    /// final path.
    pub fn commit(mut self) -> Result<PathBuf, ReportError> {
        File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| ReportError::io("cannot write", &self.path, e))?;
        fs::rename(&self.tmp, &self.path).map_err(|e| ReportError::io("cannot replace", &self.path, e))?;
        self.committed = true;
        Ok(std::mem::take(&mut self.path))
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if !self.committed {
            // Nothing to do when it was never created.
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` through a [`StagedFile`]: the file appears complete or not at all. The folder
/// must exist.
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> Result<(), ReportError> {
    let staged = StagedFile::new(path)?;
    fs::write(staged.tmp_path(), bytes).map_err(|e| ReportError::io("cannot write", staged.path(), e))?;
    staged.commit().map(|_| ())
}
