//! The QP dump: the problems a run solved, with the project's answers, in a solver-neutral binary format.
//!
//! A dump is one stream (a file, `qp.dump` in the scenario runner's dump folder): a file header, then one
//! record per dumped solve. Everything is little-endian; every record carries its own sizes, so records of
//! different stages (the first stage of a cascade and the main QP) interleave in one stream. The layout,
//! field by field, and a numpy-only Python reader are in `docs/qp-dump.md`.
//!
//! ```text
//! file   = "MRQPDUMP" (8 bytes) | version u32 (= 1) | meta_len u32 | meta (UTF-8, meta_len bytes) | crc u32
//! record = "QPRC" (4 bytes) | body_len u32 | body (body_len bytes) | crc u32 (CRC-32/IEEE of body)
//! ```
//!
//! The matrices are sparse (compressed sparse columns, exact zeros dropped, every other value stored bit for
//! bit): `H` by its lower triangle, `A_eq`, `C` and `D` in full. Vectors are dense `f64`. Reading back gives
//! the same bits ([`QpRecord`] compares equal); a truncated or corrupted stream is a typed [`DumpError`]
//! naming the file, the record and the tick.
//!
//! This module does no file IO itself: it writes to any [`Write`] and reads from any [`Read`]; the caller
//! opens the file and passes its name for the error messages.

use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

use crate::active_set::{ActiveConstraint, ActiveSide};
use crate::backend::{Multipliers, SolveStatus};
use crate::problem::{QpDims, QpProblem};

/// The file magic.
pub const FILE_MAGIC: [u8; 8] = *b"MRQPDUMP";
/// The record magic.
pub const RECORD_MAGIC: [u8; 4] = *b"QPRC";
/// The format version this module writes and reads.
pub const VERSION: u32 = 1;
/// Largest record body accepted by the reader (bytes): a guard against a corrupted length field.
pub const MAX_RECORD_BYTES: u32 = 1 << 30;

/// Which QP of a step a record holds.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// The controller's QP (the only one without a cascade; the second stage of a cascade).
    Main,
    /// The first stage of a cascaded controller (its own QP, solved before the main one).
    First,
}

impl Stage {
    /// `"main"` or `"first"`.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Main => "main",
            Stage::First => "first",
        }
    }
    fn code(self) -> u8 {
        match self {
            Stage::Main => 0,
            Stage::First => 1,
        }
    }
    fn from_code(c: u8) -> Option<Self> {
        match c {
            0 => Some(Stage::Main),
            1 => Some(Stage::First),
            _ => None,
        }
    }
}

/// The status code of the format (`docs/qp-dump.md`): 0 solved, 1 almost solved, 2 primal infeasible,
/// 3 dual infeasible, 4 max iterations, 5 max time, 6 numerical error, 7 invalid input.
pub fn status_code(s: SolveStatus) -> u8 {
    match s {
        SolveStatus::Solved => 0,
        SolveStatus::AlmostSolved => 1,
        SolveStatus::PrimalInfeasible => 2,
        SolveStatus::DualInfeasible => 3,
        SolveStatus::MaxIterations => 4,
        SolveStatus::MaxTime => 5,
        SolveStatus::NumericalError => 6,
        SolveStatus::InvalidInput => 7,
    }
}

fn status_from_code(c: u8) -> Option<SolveStatus> {
    Some(match c {
        0 => SolveStatus::Solved,
        1 => SolveStatus::AlmostSolved,
        2 => SolveStatus::PrimalInfeasible,
        3 => SolveStatus::DualInfeasible,
        4 => SolveStatus::MaxIterations,
        5 => SolveStatus::MaxTime,
        6 => SolveStatus::NumericalError,
        7 => SolveStatus::InvalidInput,
        _ => return None,
    })
}

fn side_code(s: ActiveSide) -> u32 {
    match s {
        ActiveSide::Lower => 0,
        ActiveSide::Upper => 1,
        ActiveSide::Equal => 2,
    }
}

fn side_from_code(c: u32) -> Option<ActiveSide> {
    match c {
        0 => Some(ActiveSide::Lower),
        1 => Some(ActiveSide::Upper),
        2 => Some(ActiveSide::Equal),
        _ => None,
    }
}

/// One contact's force block in the decision vector, and how its coefficients become point forces.
#[derive(Clone, Debug, PartialEq)]
pub struct DumpContact {
    /// Contact name (the controller's).
    pub name: String,
    /// First variable of the block in `x`.
    pub offset: usize,
    /// Number of coefficients `m` (points × coefficients per point).
    pub size: usize,
    /// Number of contact points `P` (`m` is a multiple of it).
    pub n_points: usize,
    /// Whether the contact was active at this step (an inactive block is bounded to zero).
    pub active: bool,
    /// The force map, `m` rows of 3 (row-major, length `3 m`): row `j` is the force (N, world axes) that one
    /// unit of coefficient `j` adds to point `j / (m / P)`, as received by the contact's entity (side A). The
    /// point forces of a solution `x` are `f_p = Σ_{j of p} x[offset + j] · row_j`.
    pub force_map: Vec<f64>,
}

impl DumpContact {
    /// The point forces (N, world axes; `P` entries) of the coefficients `lambda` (`m` entries).
    pub fn point_forces(&self, lambda: &[f64]) -> Vec<[f64; 3]> {
        let k = self.size / self.n_points.max(1);
        let mut out = vec![[0.0; 3]; self.n_points];
        for (j, l) in lambda.iter().enumerate().take(self.size) {
            let p = j / k.max(1);
            if let Some(f) = out.get_mut(p) {
                for (a, fa) in f.iter_mut().enumerate() {
                    *fa += l * self.force_map[3 * j + a];
                }
            }
        }
        out
    }
}

/// The project's answer to a dumped QP.
#[derive(Clone, Debug, PartialEq)]
pub struct DumpSolution {
    /// The backend's status.
    pub status: SolveStatus,
    /// Backend iterations.
    pub iterations: u32,
    /// Wall time of the backend's solve call (ns).
    pub solve_time_ns: u64,
    /// Objective `½ xᵀ H x + gᵀ x` at `x`.
    pub objective: f64,
    /// Largest constraint violation of `x` (absolute, [`QpProblem::primal_residual`]).
    pub primal_residual: f64,
    /// Stationarity residual of `x` and the multipliers (∞-norm, [`QpProblem::dual_residual_soc`]).
    pub dual_residual: f64,
    /// The solution `x` (n).
    pub x: Vec<f64>,
    /// The multipliers, in the sign convention of [`Multipliers`].
    pub multipliers: Multipliers,
    /// The active-set backend's working set after the solve (inequality rows and bounds, indices as
    /// [`ActiveConstraint`]); empty for another backend.
    pub working_set: Vec<ActiveConstraint>,
}

/// One dumped solve: the problem, the answer and the contacts' force blocks.
#[derive(Clone, Debug)]
pub struct QpRecord {
    /// Control tick of the run (0-based).
    pub tick: u64,
    /// Time of the tick in the run (s).
    pub time_s: f64,
    /// Which QP of the step.
    pub stage: Stage,
    /// The QP as the backend received it.
    pub problem: QpProblem,
    /// The project's answer.
    pub solution: DumpSolution,
    /// The contacts' force blocks, in the controller's order.
    pub contacts: Vec<DumpContact>,
}

impl PartialEq for QpRecord {
    /// Equal when every field holds the same bits (problem values compared bit for bit, `H` by its lower
    /// triangle, which is what backends read).
    fn eq(&self, o: &Self) -> bool {
        self.tick == o.tick
            && self.time_s.to_bits() == o.time_s.to_bits()
            && self.stage == o.stage
            && problems_bit_equal(&self.problem, &o.problem)
            && solutions_bit_equal(&self.solution, &o.solution)
            && self.contacts.len() == o.contacts.len()
            && self.contacts.iter().zip(&o.contacts).all(|(a, b)| {
                a.name == b.name
                    && a.offset == b.offset
                    && a.size == b.size
                    && a.n_points == b.n_points
                    && a.active == b.active
                    && bits_eq(&a.force_map, &b.force_map)
            })
    }
}

fn bits_eq(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn solutions_bit_equal(a: &DumpSolution, b: &DumpSolution) -> bool {
    a.status == b.status
        && a.iterations == b.iterations
        && a.solve_time_ns == b.solve_time_ns
        && a.objective.to_bits() == b.objective.to_bits()
        && a.primal_residual.to_bits() == b.primal_residual.to_bits()
        && a.dual_residual.to_bits() == b.dual_residual.to_bits()
        && bits_eq(&a.x, &b.x)
        && bits_eq(a.multipliers.eq(), b.multipliers.eq())
        && bits_eq(a.multipliers.ineq(), b.multipliers.ineq())
        && bits_eq(a.multipliers.bounds(), b.multipliers.bounds())
        && bits_eq(a.multipliers.soc(), b.multipliers.soc())
        && a.working_set == b.working_set
}

/// `true` when the two problems have the same dimensions, cones and bits (`H` by its lower triangle).
pub fn problems_bit_equal(a: &QpProblem, b: &QpProblem) -> bool {
    if a.dims() != b.dims() || a.soc_cones() != b.soc_cones() {
        return false;
    }
    let n = a.dims().n;
    for j in 0..n {
        for i in j..n {
            if a.hessian()[(i, j)].to_bits() != b.hessian()[(i, j)].to_bits() {
                return false;
            }
        }
    }
    let mat_eq = |x: faer::MatRef<'_, f64>, y: faer::MatRef<'_, f64>| {
        (0..x.ncols()).all(|j| (0..x.nrows()).all(|i| x[(i, j)].to_bits() == y[(i, j)].to_bits()))
    };
    mat_eq(a.eq_matrix(), b.eq_matrix())
        && mat_eq(a.ineq_matrix(), b.ineq_matrix())
        && mat_eq(a.soc_matrix(), b.soc_matrix())
        && bits_eq(a.gradient(), b.gradient())
        && bits_eq(a.eq_rhs(), b.eq_rhs())
        && bits_eq(a.ineq_lower(), b.ineq_lower())
        && bits_eq(a.ineq_upper(), b.ineq_upper())
        && bits_eq(a.lower_bounds(), b.lower_bounds())
        && bits_eq(a.upper_bounds(), b.upper_bounds())
        && bits_eq(a.soc_offset(), b.soc_offset())
}

/// What went wrong writing or reading a dump. Every variant names the file; reading errors also name the
/// record (0-based, in stream order) and, once its header was read, the tick.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DumpError {
    /// The underlying stream failed.
    #[error("{}: {action} failed at record {record}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// `"writing"` or `"reading"`.
        action: &'static str,
        /// Record index.
        record: usize,
        /// The IO error.
        #[source]
        source: io::Error,
    },
    /// The stream does not start with [`FILE_MAGIC`].
    #[error("{}: not a QP dump (no MRQPDUMP header); write one with `--dump-qp DIR`", file.display())]
    NotADump {
        /// The file.
        file: PathBuf,
    },
    /// The stream's version is not [`VERSION`].
    #[error("{}: QP dump version {found}, this build reads version {VERSION}; dump the run again", file.display())]
    Version {
        /// The file.
        file: PathBuf,
        /// The version found.
        found: u32,
    },
    /// The stream ends inside the file header or a record.
    #[error(
        "{}: truncated in {}{} at byte {offset}; the run that wrote it did not finish: dump it again",
        file.display(), record_text(*record), tick_text(*tick)
    )]
    Truncated {
        /// The file.
        file: PathBuf,
        /// Record index (`usize::MAX` for the file header).
        record: usize,
        /// The record's tick, when its body was read.
        tick: Option<u64>,
        /// Byte offset of the record's start in the stream.
        offset: u64,
    },
    /// A record's checksum or structure is wrong.
    #[error(
        "{}: {}{} at byte {offset} is corrupted ({what}); dump the run again",
        file.display(), record_text(*record), tick_text(*tick)
    )]
    Corrupted {
        /// The file.
        file: PathBuf,
        /// Record index (`usize::MAX` for the file header).
        record: usize,
        /// The record's tick, when it could be read.
        tick: Option<u64>,
        /// Byte offset of the record's start in the stream.
        offset: u64,
        /// What is wrong.
        what: String,
    },
    /// A record handed to the writer is inconsistent (a vector's length against the problem's sizes).
    #[error("{}: record {record} (tick {tick}): {what} has {found} entries, expected {expected}", file.display())]
    Inconsistent {
        /// The file.
        file: PathBuf,
        /// Record index.
        record: usize,
        /// The record's tick.
        tick: u64,
        /// Which quantity.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        found: usize,
    },
}

fn record_text(r: usize) -> String {
    if r == usize::MAX {
        "the file header".into()
    } else {
        format!("record {r}")
    }
}

fn tick_text(t: Option<u64>) -> String {
    t.map_or(String::new(), |t| format!(" (tick {t})"))
}

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), the checksum of zlib's `crc32` and of zip.
pub fn crc32(bytes: &[u8]) -> u32 {
    const fn table() -> [u32; 256] {
        let mut t = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
                k += 1;
            }
            t[i] = c;
            i += 1;
        }
        t
    }
    const TABLE: [u32; 256] = table();
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c = TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    c ^ 0xFFFF_FFFF
}

/// Writes a dump: the file header at [`create`](Self::create), one record per [`write`](Self::write).
pub struct QpDumpWriter<W: Write> {
    file: PathBuf,
    out: W,
    records: usize,
    bytes: u64,
    body: Vec<u8>,
}

impl<W: Write> QpDumpWriter<W> {
    /// Starts a dump on `out` (named `file` in errors) with the run's metadata `meta` (free UTF-8 text; the
    /// scenario runner writes a JSON object).
    pub fn create(file: impl Into<PathBuf>, mut out: W, meta: &str) -> Result<Self, DumpError> {
        let file = file.into();
        let mut head = Vec::with_capacity(20 + meta.len());
        head.extend_from_slice(&FILE_MAGIC);
        head.extend_from_slice(&VERSION.to_le_bytes());
        head.extend_from_slice(&(meta.len() as u32).to_le_bytes());
        head.extend_from_slice(meta.as_bytes());
        head.extend_from_slice(&crc32(meta.as_bytes()).to_le_bytes());
        out.write_all(&head).map_err(|source| DumpError::Io {
            file: file.clone(),
            action: "writing",
            record: 0,
            source,
        })?;
        Ok(Self {
            file,
            out,
            records: 0,
            bytes: head.len() as u64,
            body: Vec::new(),
        })
    }

    /// Records written so far.
    pub fn records(&self) -> usize {
        self.records
    }

    /// Bytes written so far (header included).
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Appends one record.
    pub fn write(&mut self, r: &QpRecord) -> Result<(), DumpError> {
        self.write_parts(r.tick, r.time_s, r.stage, &r.problem, &r.solution, &r.contacts)
    }

    /// Appends one record from its parts (no copy of the problem).
    pub fn write_parts(
        &mut self,
        tick: u64,
        time_s: f64,
        stage: Stage,
        problem: &QpProblem,
        solution: &DumpSolution,
        contacts: &[DumpContact],
    ) -> Result<(), DumpError> {
        let QpDims { n, n_eq, n_in, n_soc } = problem.dims();
        let m = &solution.multipliers;
        let inconsistent = |what, expected, found| DumpError::Inconsistent {
            file: self.file.clone(),
            record: self.records,
            tick,
            what,
            expected,
            found,
        };
        for (what, expected, found) in [
            ("x", n, solution.x.len()),
            ("equality multipliers", n_eq, m.eq().len()),
            ("inequality multipliers", n_in, m.ineq().len()),
            ("bound multipliers", n, m.bounds().len()),
            ("cone multipliers", n_soc, m.soc().len()),
        ] {
            if expected != found {
                return Err(inconsistent(what, expected, found));
            }
        }
        for c in contacts {
            if c.force_map.len() != 3 * c.size {
                return Err(inconsistent("contact force map", 3 * c.size, c.force_map.len()));
            }
            if c.offset + c.size > n {
                return Err(inconsistent("contact block end", n, c.offset + c.size));
            }
        }
        let b = &mut self.body;
        b.clear();
        put_u64(b, tick);
        put_f64(b, time_s);
        b.push(stage.code());
        b.push(status_code(solution.status));
        b.extend_from_slice(&[0, 0]);
        put_u32(b, solution.iterations);
        put_u64(b, solution.solve_time_ns);
        put_f64(b, solution.objective);
        put_f64(b, solution.primal_residual);
        put_f64(b, solution.dual_residual);
        for d in [n, n_eq, n_in, n_soc, problem.soc_cones().len()] {
            put_u32(b, d as u32);
        }
        for &k in problem.soc_cones() {
            put_u32(b, k as u32);
        }
        put_csc(b, problem.hessian(), true);
        put_f64s(b, problem.gradient());
        put_csc(b, problem.eq_matrix(), false);
        put_f64s(b, problem.eq_rhs());
        put_csc(b, problem.ineq_matrix(), false);
        put_f64s(b, problem.ineq_lower());
        put_f64s(b, problem.ineq_upper());
        put_f64s(b, problem.lower_bounds());
        put_f64s(b, problem.upper_bounds());
        put_csc(b, problem.soc_matrix(), false);
        put_f64s(b, problem.soc_offset());
        put_f64s(b, &solution.x);
        put_f64s(b, m.eq());
        put_f64s(b, m.ineq());
        put_f64s(b, m.bounds());
        put_f64s(b, m.soc());
        put_u32(b, solution.working_set.len() as u32);
        for a in &solution.working_set {
            put_u32(b, a.index as u32);
            put_u32(b, side_code(a.side));
        }
        put_u32(b, contacts.len() as u32);
        for c in contacts {
            put_u32(b, c.name.len() as u32);
            b.extend_from_slice(c.name.as_bytes());
            put_u32(b, c.offset as u32);
            put_u32(b, c.size as u32);
            put_u32(b, c.n_points as u32);
            put_u32(b, u32::from(c.active));
            put_f64s(b, &c.force_map);
        }
        let crc = crc32(b);
        let len = b.len() as u32;
        let write = |out: &mut W, bytes: &[u8]| out.write_all(bytes);
        let res = write(&mut self.out, &RECORD_MAGIC)
            .and_then(|()| write(&mut self.out, &len.to_le_bytes()))
            .and_then(|()| write(&mut self.out, &self.body))
            .and_then(|()| write(&mut self.out, &crc.to_le_bytes()));
        res.map_err(|source| DumpError::Io {
            file: self.file.clone(),
            action: "writing",
            record: self.records,
            source,
        })?;
        self.bytes += 12 + u64::from(len);
        self.records += 1;
        Ok(())
    }

    /// Flushes and returns the stream.
    pub fn finish(mut self) -> Result<W, DumpError> {
        self.out.flush().map_err(|source| DumpError::Io {
            file: self.file.clone(),
            action: "writing",
            record: self.records,
            source,
        })?;
        Ok(self.out)
    }
}

fn put_u32(b: &mut Vec<u8>, v: u32) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_u64(b: &mut Vec<u8>, v: u64) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_f64(b: &mut Vec<u8>, v: f64) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_f64s(b: &mut Vec<u8>, v: &[f64]) {
    for &x in v {
        put_f64(b, x);
    }
}

/// Compressed sparse columns of `m` (the lower triangle only when `lower`): `nnz u32`, `col_ptr`
/// (`ncols + 1` u32), `row` (nnz u32), `value` (nnz f64). Entries whose bits are all zero (`+0.0`) are
/// dropped; every other value (`−0.0` included) is kept.
fn put_csc(b: &mut Vec<u8>, m: faer::MatRef<'_, f64>, lower: bool) {
    let (rows, cols) = (m.nrows(), m.ncols());
    let mut ptr = Vec::with_capacity(cols + 1);
    let mut idx = Vec::new();
    let mut val = Vec::new();
    ptr.push(0u32);
    for j in 0..cols {
        for i in (if lower { j } else { 0 })..rows {
            let v = m[(i, j)];
            if v.to_bits() != 0 {
                idx.push(i as u32);
                val.push(v);
            }
        }
        ptr.push(idx.len() as u32);
    }
    put_u32(b, idx.len() as u32);
    for p in ptr {
        put_u32(b, p);
    }
    for i in idx {
        put_u32(b, i);
    }
    put_f64s(b, &val);
}

/// Reads a dump record by record.
pub struct QpDumpReader<R: Read> {
    file: PathBuf,
    input: R,
    meta: String,
    record: usize,
    offset: u64,
}

impl<R: Read> QpDumpReader<R> {
    /// Reads the file header of `input` (named `file` in errors).
    pub fn new(file: impl Into<PathBuf>, mut input: R) -> Result<Self, DumpError> {
        let file = file.into();
        let header = usize::MAX;
        let io = |source| DumpError::Io {
            file: file.clone(),
            action: "reading",
            record: header,
            source,
        };
        let truncated = || DumpError::Truncated {
            file: file.clone(),
            record: header,
            tick: None,
            offset: 0,
        };
        let mut head = [0u8; 16];
        let got = read_full(&mut input, &mut head).map_err(io)?;
        if got >= 8 && head[..8] != FILE_MAGIC {
            return Err(DumpError::NotADump { file });
        }
        if got < head.len() {
            return Err(truncated());
        }
        let version = u32::from_le_bytes([head[8], head[9], head[10], head[11]]);
        if version != VERSION {
            return Err(DumpError::Version { file, found: version });
        }
        let len = u32::from_le_bytes([head[12], head[13], head[14], head[15]]);
        if len > MAX_RECORD_BYTES {
            return Err(DumpError::Corrupted {
                file,
                record: header,
                tick: None,
                offset: 0,
                what: format!("metadata length {len}"),
            });
        }
        let mut meta = vec![0u8; len as usize + 4];
        if read_full(&mut input, &mut meta).map_err(io)? < meta.len() {
            return Err(truncated());
        }
        let crc = u32::from_le_bytes([
            meta[len as usize],
            meta[len as usize + 1],
            meta[len as usize + 2],
            meta[len as usize + 3],
        ]);
        meta.truncate(len as usize);
        if crc32(&meta) != crc {
            return Err(DumpError::Corrupted {
                file,
                record: header,
                tick: None,
                offset: 0,
                what: "metadata checksum".into(),
            });
        }
        let meta = String::from_utf8(meta).map_err(|_| DumpError::Corrupted {
            file: file.clone(),
            record: header,
            tick: None,
            offset: 0,
            what: "metadata is not UTF-8".into(),
        })?;
        Ok(Self {
            file,
            input,
            meta,
            record: 0,
            offset: 20 + u64::from(len),
        })
    }

    /// The run's metadata as written.
    pub fn meta(&self) -> &str {
        &self.meta
    }

    /// Bytes of the stream read so far (the header and every record returned).
    pub fn position(&self) -> u64 {
        self.offset
    }

    /// The file's name as given.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The next record, `None` at the end of the stream.
    pub fn next_record(&mut self) -> Result<Option<QpRecord>, DumpError> {
        let start = self.offset;
        let mut head = [0u8; 8];
        let got = read_full(&mut self.input, &mut head).map_err(|e| self.io(e))?;
        if got == 0 {
            return Ok(None);
        }
        if got < 8 {
            return Err(self.truncated(None, start));
        }
        if head[..4] != RECORD_MAGIC {
            return Err(self.corrupted(None, start, "no record magic QPRC".into()));
        }
        let len = u32::from_le_bytes([head[4], head[5], head[6], head[7]]);
        if len > MAX_RECORD_BYTES {
            return Err(self.corrupted(None, start, format!("record length {len}")));
        }
        let mut body = vec![0u8; len as usize + 4];
        let got = read_full(&mut self.input, &mut body).map_err(|e| self.io(e))?;
        let tick = (got >= 8).then(|| u64::from_le_bytes(body[..8].try_into().unwrap_or_default()));
        if got < body.len() {
            return Err(self.truncated(tick, start));
        }
        let l = len as usize;
        let crc = u32::from_le_bytes([body[l], body[l + 1], body[l + 2], body[l + 3]]);
        body.truncate(l);
        if crc32(&body) != crc {
            return Err(self.corrupted(tick, start, "checksum mismatch".into()));
        }
        let rec = parse_record(&body).map_err(|what| self.corrupted(tick, start, what))?;
        self.offset += 12 + u64::from(len);
        self.record += 1;
        Ok(Some(rec))
    }

    /// Every remaining record.
    pub fn read_all(&mut self) -> Result<Vec<QpRecord>, DumpError> {
        let mut out = Vec::new();
        while let Some(r) = self.next_record()? {
            out.push(r);
        }
        Ok(out)
    }

    fn io(&self, source: io::Error) -> DumpError {
        DumpError::Io {
            file: self.file.clone(),
            action: "reading",
            record: self.record,
            source,
        }
    }
    fn truncated(&self, tick: Option<u64>, offset: u64) -> DumpError {
        DumpError::Truncated {
            file: self.file.clone(),
            record: self.record,
            tick,
            offset,
        }
    }
    fn corrupted(&self, tick: Option<u64>, offset: u64, what: String) -> DumpError {
        DumpError::Corrupted {
            file: self.file.clone(),
            record: self.record,
            tick,
            offset,
            what,
        }
    }
}

/// Reads until `buf` is full or the stream ends; the number of bytes read.
fn read_full<R: Read>(r: &mut R, buf: &mut [u8]) -> io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// A cursor over a record body; every read is bounds-checked.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, k: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(k).filter(|&e| e <= self.b.len());
        match end {
            Some(e) => {
                let s = &self.b[self.at..e];
                self.at = e;
                Ok(s)
            }
            None => Err(format!("{what} runs past the record's end")),
        }
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let s = self.take(4, what)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn size(&mut self, what: &str) -> Result<usize, String> {
        Ok(self.u32(what)? as usize)
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        let s = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(s);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    fn f64s_into(&mut self, out: &mut [f64], what: &str) -> Result<(), String> {
        let s = self.take(8 * out.len(), what)?;
        for (o, c) in out.iter_mut().zip(s.chunks_exact(8)) {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            *o = f64::from_le_bytes(a);
        }
        Ok(())
    }
    fn f64s(&mut self, k: usize, what: &str) -> Result<Vec<f64>, String> {
        let mut v = vec![0.0; k];
        self.f64s_into(&mut v, what)?;
        Ok(v)
    }
    /// A CSC matrix into `out` (rows × cols); `lower`: mirror into the upper triangle.
    fn csc_into(&mut self, mut out: faer::MatMut<'_, f64>, lower: bool, what: &str) -> Result<(), String> {
        let (rows, cols) = (out.nrows(), out.ncols());
        let nnz = self.size(what)?;
        if nnz > rows.saturating_mul(cols) {
            return Err(format!("{what}: {nnz} non-zeros in a {rows} x {cols} matrix"));
        }
        let mut ptr = Vec::with_capacity(cols + 1);
        for _ in 0..=cols {
            ptr.push(self.size(what)?);
        }
        let mut idx = Vec::with_capacity(nnz);
        for _ in 0..nnz {
            idx.push(self.size(what)?);
        }
        let vals = self.f64s(nnz, what)?;
        if ptr[0] != 0 || ptr[cols] != nnz || ptr.windows(2).any(|w| w[0] > w[1]) {
            return Err(format!(
                "{what}: column pointers are not increasing from 0 to {nnz}"
            ));
        }
        for j in 0..cols {
            for p in ptr[j]..ptr[j + 1] {
                let i = idx[p];
                if i >= rows || (lower && i < j) {
                    return Err(format!("{what}: row {i} in column {j} is outside the matrix"));
                }
                out[(i, j)] = vals[p];
                if lower && i != j {
                    out[(j, i)] = vals[p];
                }
            }
        }
        Ok(())
    }
}

fn parse_record(body: &[u8]) -> Result<QpRecord, String> {
    let mut c = Cursor { b: body, at: 0 };
    let tick = c.u64("tick")?;
    let time_s = c.f64("time")?;
    let stage = Stage::from_code(c.u8("stage")?).ok_or("unknown stage code")?;
    let status = status_from_code(c.u8("status")?).ok_or("unknown status code")?;
    c.take(2, "padding")?;
    let iterations = c.u32("iterations")?;
    let solve_time_ns = c.u64("solve time")?;
    let objective = c.f64("objective")?;
    let primal_residual = c.f64("primal residual")?;
    let dual_residual = c.f64("dual residual")?;
    let n = c.size("n")?;
    let n_eq = c.size("m_eq")?;
    let n_in = c.size("m_in")?;
    let n_soc = c.size("m_soc")?;
    let n_cones = c.size("cones")?;
    // Every size is bounded by the record's length (8 bytes per vector entry at least).
    let limit = body.len() / 8 + 1;
    if [n, n_eq, n_in, n_soc, n_cones].iter().any(|&d| d > limit) {
        return Err(format!(
            "sizes n {n}, m_eq {n_eq}, m_in {n_in}, m_soc {n_soc}, cones {n_cones} do not fit the record"
        ));
    }
    let mut cones = Vec::with_capacity(n_cones);
    for _ in 0..n_cones {
        cones.push(c.size("cone size")?);
    }
    let dims = QpDims::new(n, n_eq, n_in).with_soc(n_soc);
    let mut p = QpProblem::with_soc(dims, &cones);
    c.csc_into(p.hessian_mut(), true, "H")?;
    c.f64s_into(p.gradient_mut(), "g")?;
    c.csc_into(p.eq_matrix_mut(), false, "A_eq")?;
    c.f64s_into(p.eq_rhs_mut(), "b_eq")?;
    c.csc_into(p.ineq_matrix_mut(), false, "C")?;
    c.f64s_into(p.ineq_lower_mut(), "l")?;
    c.f64s_into(p.ineq_upper_mut(), "u")?;
    c.f64s_into(p.lower_bounds_mut(), "lb")?;
    c.f64s_into(p.upper_bounds_mut(), "ub")?;
    c.csc_into(p.soc_matrix_mut(), false, "D")?;
    c.f64s_into(p.soc_offset_mut(), "e")?;
    let x = c.f64s(n, "x")?;
    let mut multipliers = Multipliers::new(dims);
    {
        let (y, z, w, l) = multipliers.all_parts_mut();
        c.f64s_into(y, "y")?;
        c.f64s_into(z, "z")?;
        c.f64s_into(w, "w")?;
        c.f64s_into(l, "lambda")?;
    }
    let n_ws = c.size("working set")?;
    if n_ws > n_eq + n_in + n {
        return Err(format!(
            "working set of {n_ws} entries for {} constraints",
            n_eq + n_in + n
        ));
    }
    let mut working_set = Vec::with_capacity(n_ws);
    for _ in 0..n_ws {
        let index = c.size("working set index")?;
        let side = side_from_code(c.u32("working set side")?).ok_or("unknown working set side")?;
        if index >= n_eq + n_in + n {
            return Err(format!("working set index {index} out of range"));
        }
        working_set.push(ActiveConstraint { index, side });
    }
    let n_contacts = c.size("contacts")?;
    if n_contacts > limit {
        return Err(format!("{n_contacts} contacts do not fit the record"));
    }
    let mut contacts = Vec::with_capacity(n_contacts);
    for _ in 0..n_contacts {
        let len = c.size("contact name")?;
        let name = String::from_utf8(c.take(len, "contact name")?.to_vec())
            .map_err(|_| "contact name is not UTF-8".to_string())?;
        let offset = c.size("contact offset")?;
        let size = c.size("contact size")?;
        let n_points = c.size("contact points")?;
        let active = c.u32("contact active")? != 0;
        if offset + size > n || (n_points == 0 && size > 0) || (n_points > 0 && size % n_points != 0) {
            return Err(format!(
                "contact {name}: block {offset}..{} of {size} coefficients over {n_points} points does not fit \
                 n = {n}",
                offset + size
            ));
        }
        let force_map = c.f64s(3 * size, "contact force map")?;
        contacts.push(DumpContact {
            name,
            offset,
            size,
            n_points,
            active,
            force_map,
        });
    }
    if c.at != body.len() {
        return Err(format!("{} bytes after the last field", body.len() - c.at));
    }
    Ok(QpRecord {
        tick,
        time_s,
        stage,
        problem: p,
        solution: DumpSolution {
            status,
            iterations,
            solve_time_ns,
            objective,
            primal_residual,
            dual_residual,
            x,
            multipliers,
            working_set,
        },
        contacts,
    })
}
