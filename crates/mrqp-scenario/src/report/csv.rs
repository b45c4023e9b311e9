//! A streaming, buffered CSV writer for per-tick logs.
//!
//! Format (RFC 4180 subset): one header line, then one line per row, cells separated by `,`, lines ended by
//! `\n`. A text cell is quoted with `"` (inner quotes doubled) when it contains a comma, a quote, a CR or
//! an LF, or starts or ends with a space. Numbers are never quoted:
//! - `f64` is written as the shortest decimal string that parses back to the same bits (`1.0`, `0.1`,
//!   `-0.0`, `1e-7`, `1.2345678901234567e+300`); NaN as `NaN`, infinities as `inf` and `-inf`, so Rust's
//!   `str::parse::<f64>` (and NumPy, pandas) read every cell back bit for bit (the sign of a NaN aside).
//! - `u64` is written in decimal.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::{ReportError, StagedFile};

/// Size of the output buffer: rows go to the file in chunks of this many bytes.
const BUFFER_BYTES: usize = 1 << 17;

/// A CSV file being written row by row.
///
/// Cells are pushed one by one into the current row (the pushes cannot fail); [`CsvLog::end_row`] checks
/// the cell count against the header and hands the row to the buffered file.
///
/// The rows go to a temporary file beside `path` ([`StagedFile`]); [`CsvLog::finish`] flushes it and
/// renames it to `path`. A log dropped without `finish` (a failed write, an error of the run) removes its
/// temporary file: no partial log is left under `path`.
///
/// ```no_run
/// # use mrqp_scenario::report::CsvLog;
/// let mut log = CsvLog::create("run/log.csv", &["t_s", "com_x_m", "method"])?;
/// log.push_f64(0.005).push_f64(0.0123).push_str("single");
/// log.end_row()?;
/// log.finish()?;
/// # Ok::<(), mrqp_scenario::report::ReportError>(())
/// ```
#[derive(Debug)]
pub struct CsvLog {
    // Declared before `staged`, so that the file is closed before a dropped log removes it.
    out: BufWriter<File>,
    staged: StagedFile,
    columns: usize,
    /// The current row, without its line ending.
    row: Vec<u8>,
    cells: usize,
    rows: u64,
}

impl CsvLog {
    /// Starts the log of `path` (written under a temporary name until [`CsvLog::finish`]) with its header
    /// line.
    ///
    /// The header must have at least one column. The parent directory must exist.
    pub fn create<S: AsRef<str>>(path: impl AsRef<Path>, header: &[S]) -> Result<Self, ReportError> {
        let path = path.as_ref();
        if header.is_empty() {
            return Err(ReportError::invalid(
                format!("the CSV header of {} has no column", path.display()),
                "give at least one column name",
            ));
        }
        let staged = StagedFile::new(path)?;
        let file = staged.create()?;
        let mut log = Self {
            out: BufWriter::with_capacity(BUFFER_BYTES, file),
            staged,
            columns: header.len(),
            row: Vec::with_capacity(32 * header.len()),
            cells: 0,
            rows: 0,
        };
        for name in header {
            log.push_str(name.as_ref());
        }
        log.write_row()?;
        Ok(log)
    }

    /// Appends a floating-point cell in its shortest round-trip form.
    pub fn push_f64(&mut self, x: f64) -> &mut Self {
        self.separator();
        let mut buf = zmij::Buffer::new();
        self.row.extend_from_slice(buf.format(x).as_bytes());
        self
    }

    /// Appends one floating-point cell per element of `xs`.
    pub fn push_f64s(&mut self, xs: &[f64]) -> &mut Self {
        for &x in xs {
            self.push_f64(x);
        }
        self
    }

    /// Appends an unsigned integer cell.
    pub fn push_u64(&mut self, n: u64) -> &mut Self {
        self.separator();
        let mut buf = itoa::Buffer::new();
        self.row.extend_from_slice(buf.format(n).as_bytes());
        self
    }

    /// Appends a text cell, quoted and escaped if needed (see the module documentation).
    pub fn push_str(&mut self, s: &str) -> &mut Self {
        self.separator();
        let needs_quotes = s.bytes().any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r'))
            || s.starts_with(' ')
            || s.ends_with(' ');
        if needs_quotes {
            self.row.push(b'"');
            for b in s.bytes() {
                if b == b'"' {
                    self.row.push(b'"');
                }
                self.row.push(b);
            }
            self.row.push(b'"');
        } else {
            self.row.extend_from_slice(s.as_bytes());
        }
        self
    }

    /// Ends the current row and hands it to the file buffer.
    ///
    /// If the row does not have exactly one cell per header column, it is discarded (the file stays
    /// well-formed) and [`ReportError::RowLength`] is returned; the next push starts a new row.
    pub fn end_row(&mut self) -> Result<(), ReportError> {
        if self.cells != self.columns {
            let err = ReportError::RowLength {
                path: self.staged.path().to_path_buf(),
                row: self.rows,
                expected: self.columns,
                got: self.cells,
            };
            self.row.clear();
            self.cells = 0;
            return Err(err);
        }
        self.write_row()?;
        self.rows += 1;
        Ok(())
    }

    /// Writes the buffered rows to the temporary file. A row being pushed (not yet ended) stays pending.
    pub fn flush(&mut self) -> Result<(), ReportError> {
        self.out
            .flush()
            .map_err(|e| ReportError::io("cannot write", self.staged.path(), e))
    }

    /// Flushes and closes the file and renames it to its path, which it returns. A row being pushed (not
    /// yet ended) is dropped. On an error the temporary file is removed.
    pub fn finish(mut self) -> Result<PathBuf, ReportError> {
        self.flush()?;
        let Self { out, staged, .. } = self;
        drop(out);
        staged.commit()
    }

    /// The file being written (its final path).
    pub fn path(&self) -> &Path {
        self.staged.path()
    }

    /// Number of header columns.
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// Number of data rows ended so far (the header is not counted).
    pub fn rows(&self) -> u64 {
        self.rows
    }

    fn separator(&mut self) {
        if self.cells > 0 {
            self.row.push(b',');
        }
        self.cells += 1;
    }

    fn write_row(&mut self) -> Result<(), ReportError> {
        self.row.push(b'\n');
        let res = self.out.write_all(&self.row);
        self.row.clear();
        self.cells = 0;
        res.map_err(|e| ReportError::io("cannot write", self.staged.path(), e))
    }
}

/// Splits one line of a file written by [`CsvLog`] into its cells (quotes removed, doubled quotes undone;
/// text cells with line breaks are not supported).
fn split_cells(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (false, ',') => cells.push(std::mem::take(&mut cell)),
            (false, '"') => quoted = true,
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            (true, '"') => quoted = false,
            (_, c) => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

/// Reads the columns `names` of a CSV file written by [`CsvLog`] as numbers: for each name, `None` when
/// the header has no such column, else its values row by row (a cell that is not a number reads as NaN).
///
/// Errors: the file cannot be read, has no header, or a row has a different number of cells than the
/// header.
pub fn read_columns(path: impl AsRef<Path>, names: &[&str]) -> Result<Vec<Option<Vec<f64>>>, ReportError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| ReportError::io("cannot read", path, e))?;
    let mut lines = text.lines();
    let header = split_cells(lines.next().ok_or_else(|| {
        ReportError::invalid(
            format!("{} is empty", path.display()),
            "read a log written by CsvLog (a header line, then one line per row)",
        )
    })?);
    let index: Vec<Option<usize>> = names.iter().map(|n| header.iter().position(|h| h == n)).collect();
    let mut out: Vec<Option<Vec<f64>>> = index.iter().map(|i| i.map(|_| Vec::new())).collect();
    for (row, line) in lines.enumerate() {
        let cells = split_cells(line);
        if cells.len() != header.len() {
            return Err(ReportError::RowLength {
                path: path.to_path_buf(),
                row: row as u64,
                expected: header.len(),
                got: cells.len(),
            });
        }
        for (col, i) in out.iter_mut().zip(&index) {
            if let (Some(col), Some(i)) = (col, i) {
                col.push(cells[*i].parse().unwrap_or(f64::NAN));
            }
        }
    }
    Ok(out)
}
