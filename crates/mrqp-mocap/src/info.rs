//! What `cargo xtask mocap info` and `cargo xtask mocap angles` call: a file summary and the joint-angle CSV.

use crate::angles::{JointAngleModel, MvnAngleSequence};
use crate::bvh::{BvhOptions, BvhReader};
use crate::clip::{Clip, ClipHeader, Frame, IsbOffsetSource, SourceFormat};
use crate::error::{Location, MocapError};
use crate::mvnx::MvnxReader;
use mrqp_spatial::Vec3;
use std::fmt;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// The two file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileFormat {
    /// MVNX (XML).
    Mvnx,
    /// BVH.
    Bvh,
}

/// Guesses the format from the first bytes (`<` for XML, `HIERARCHY` for BVH), then from the extension.
pub fn detect_format(path: &Path) -> Result<FileFormat, MocapError> {
    let mut head = [0u8; 512];
    let mut f = File::open(path).map_err(|e| MocapError::Io {
        file: path.to_path_buf(),
        source: e,
    })?;
    let mut n = 0;
    while n < head.len() {
        match f.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => {
                return Err(MocapError::Io {
                    file: path.to_path_buf(),
                    source: e,
                });
            }
        }
    }
    let text = String::from_utf8_lossy(&head[..n]);
    let t = text.trim_start_matches('\u{feff}').trim_start();
    if t.starts_with('<') {
        return Ok(FileFormat::Mvnx);
    }
    if t.get(..9).is_some_and(|h| h.eq_ignore_ascii_case("HIERARCHY")) {
        return Ok(FileFormat::Bvh);
    }
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("mvnx") => Ok(FileFormat::Mvnx),
        Some("bvh") => Ok(FileFormat::Bvh),
        _ => Err(MocapError::Format {
            file: path.to_path_buf(),
            at: Location::line(1),
            problem: "neither MVNX (XML) nor BVH (HIERARCHY)".to_string(),
        }),
    }
}

/// A summary of a motion file: what `cargo xtask mocap info FILE` prints.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipInfo {
    /// The file.
    pub file: PathBuf,
    /// `MVNX v4`, `MVNX v3`, `BVH (MVN skeleton)`, `BVH (generic skeleton)`, ...
    pub format: String,
    /// The recording software (`MVN 2019.0.0, build ...`), when known.
    pub software: Option<String>,
    /// Subject label.
    pub subject: String,
    /// Frames per second.
    pub frame_rate: f64,
    /// Number of normal frames.
    pub frame_count: usize,
    /// Time stamp of the first normal frame (ms).
    pub first_time_ms: Option<f64>,
    /// Time stamp of the last normal frame (ms).
    pub last_time_ms: Option<f64>,
    /// `frame_count / frame_rate` (s).
    pub duration_s: f64,
    /// Types of the special frames.
    pub special_frames: Vec<String>,
    /// Segment labels.
    pub segments: Vec<String>,
    /// Joint labels.
    pub joints: Vec<String>,
    /// Number of sensors.
    pub sensors: usize,
    /// Foot-contact definitions.
    pub foot_contacts: Vec<String>,
    /// Frame fields present.
    pub fields: Vec<String>,
    /// Where the ISB offsets come from.
    pub isb_offsets: IsbOffsetSource,
}

impl ClipInfo {
    fn from_header(
        file: &Path,
        h: &ClipHeader,
        fields: &[String],
        times: &TimeStats,
        bvh_mvn: Option<bool>,
    ) -> Self {
        let s = &h.subject;
        let format = match (&h.source, bvh_mvn) {
            (SourceFormat::Mvnx { version }, _) => format!("MVNX v{version}"),
            (SourceFormat::Bvh, Some(true)) => "BVH (MVN skeleton)".to_string(),
            (SourceFormat::Bvh, _) => "BVH (generic skeleton)".to_string(),
            (SourceFormat::Synthetic, _) => "synthetic".to_string(),
        };
        let software = h.mvn_version.as_ref().map(|v| match &h.mvn_build {
            Some(b) => format!("MVN {v} ({b})"),
            None => format!("MVN {v}"),
        });
        ClipInfo {
            file: file.to_path_buf(),
            format,
            software,
            subject: s.label.clone(),
            frame_rate: s.frame_rate,
            frame_count: times.count,
            first_time_ms: times.first,
            last_time_ms: times.last,
            duration_s: if s.frame_rate > 0.0 {
                times.count as f64 / s.frame_rate
            } else {
                0.0
            },
            special_frames: h
                .special_frames
                .iter()
                .map(|f| f.kind.as_str().to_string())
                .collect(),
            segments: s.segments.iter().map(|x| x.label.clone()).collect(),
            joints: s.joints.iter().map(|x| x.label.clone()).collect(),
            sensors: s.sensors.len(),
            foot_contacts: s.foot_contacts.clone(),
            fields: fields.to_vec(),
            isb_offsets: h.isb_offset_source,
        }
    }

    /// The summary of a clip in memory.
    pub fn of_clip(file: &Path, clip: &Clip) -> Self {
        let mut t = TimeStats::default();
        clip.frames.iter().for_each(|f| t.add(f));
        Self::from_header(file, &clip.header, &clip.fields, &t, None)
    }
}

#[derive(Default)]
struct TimeStats {
    count: usize,
    first: Option<f64>,
    last: Option<f64>,
}

impl TimeStats {
    fn add(&mut self, f: &Frame) {
        self.count += 1;
        self.first.get_or_insert(f.time_ms);
        self.last = Some(f.time_ms);
    }
}

fn list(v: &[String]) -> String {
    if v.is_empty() {
        "none".to_string()
    } else {
        v.join(", ")
    }
}

impl fmt::Display for ClipInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "file:           {}", self.file.display())?;
        match &self.software {
            Some(s) => writeln!(f, "format:         {} ({s})", self.format)?,
            None => writeln!(f, "format:         {}", self.format)?,
        }
        writeln!(f, "subject:        {}", self.subject)?;
        writeln!(f, "frame rate:     {} Hz", self.frame_rate)?;
        writeln!(
            f,
            "frames:         {} normal; special: {}",
            self.frame_count,
            list(&self.special_frames)
        )?;
        match (self.first_time_ms, self.last_time_ms) {
            (Some(a), Some(b)) => writeln!(
                f,
                "duration:       {:.3} s (time stamps {a} to {b} ms)",
                self.duration_s
            )?,
            _ => writeln!(f, "duration:       {:.3} s", self.duration_s)?,
        }
        writeln!(
            f,
            "segments:       {}: {}",
            self.segments.len(),
            list(&self.segments)
        )?;
        writeln!(f, "joints:         {}: {}", self.joints.len(), list(&self.joints))?;
        writeln!(f, "sensors:        {}", self.sensors)?;
        writeln!(f, "foot contacts:  {}", list(&self.foot_contacts))?;
        writeln!(f, "fields:         {}", list(&self.fields))?;
        let off = match self.isb_offsets {
            IsbOffsetSource::FileFrames => "from the file's special frames",
            IsbOffsetSource::MvnDefault => "MVN's usual arm offsets (not in the file)",
            IsbOffsetSource::Identity => "identity (not in the file)",
        };
        write!(f, "ISB offsets:    {off}")
    }
}

/// Summarises an MVNX or BVH file, streaming through it (memory does not grow with the file).
pub fn info(path: impl AsRef<Path>) -> Result<ClipInfo, MocapError> {
    let path = path.as_ref();
    let mut t = TimeStats::default();
    match detect_format(path)? {
        FileFormat::Mvnx => {
            let mut r = MvnxReader::open(path)?;
            let mut f = Frame::new(crate::clip::FrameKind::Normal, 0);
            while r.read_frame_into(&mut f)? {
                t.add(&f);
            }
            Ok(ClipInfo::from_header(path, r.header(), r.fields(), &t, None))
        }
        FileFormat::Bvh => {
            let mut r = BvhReader::open(path, BvhOptions::default())?;
            while let Some(f) = r.next_frame()? {
                t.add(&f);
            }
            let fields = ["orientation".to_string(), "position".to_string()];
            Ok(ClipInfo::from_header(
                path,
                r.header(),
                &fields,
                &t,
                Some(r.is_mvn()),
            ))
        }
    }
}

fn csv_header<W: Write>(out: &mut W, h: &ClipHeader) -> std::io::Result<()> {
    out.write_all(b"frame,time_ms")?;
    for j in &h.subject.joints {
        write!(out, ",{0}_x,{0}_y,{0}_z", j.label)?;
    }
    out.write_all(b"\n")
}

fn csv_row<W: Write>(out: &mut W, ordinal: usize, f: &Frame, angles: &[Vec3]) -> std::io::Result<()> {
    match f.index {
        Some(i) => write!(out, "{i}")?,
        None => write!(out, "{ordinal}")?,
    }
    write!(out, ",{}", f.time_ms)?;
    for a in angles {
        write!(out, ",{:.6},{:.6},{:.6}", a.x, a.y, a.z)?;
    }
    out.write_all(b"\n")
}

/// Writes the joint angles of every normal frame of `clip` as CSV: `frame,time_ms`, then `<joint>_x,<joint>_y,
/// <joint>_z` for each joint in file order, in degrees, in MVN's `jointAngle` convention (computed from the
/// orientations, never copied from the file).
pub fn write_angles_csv<W: Write>(clip: &Clip, mut out: W) -> Result<(), MocapError> {
    let io = |e| MocapError::Io {
        file: PathBuf::from("<csv output>"),
        source: e,
    };
    let model = JointAngleModel::new(clip.subject(), &clip.header.isb_offsets)?;
    csv_header(&mut out, &clip.header).map_err(io)?;
    let mut angles = vec![Vec3::ZERO; model.joint_count()];
    for (i, f) in clip.frames.iter().enumerate() {
        model.compute_into(&f.orientation, MvnAngleSequence::Zxy, &mut angles)?;
        csv_row(&mut out, i, f, &angles).map_err(io)?;
    }
    out.flush().map_err(io)
}

/// As [`write_angles_csv`], streaming frames from a reader (for files too large to hold); returns the number of
/// rows.
pub fn write_angles_csv_streaming<R: BufRead, W: Write>(
    reader: &mut MvnxReader<R>,
    mut out: W,
) -> Result<usize, MocapError> {
    let io = |e| MocapError::Io {
        file: PathBuf::from("<csv output>"),
        source: e,
    };
    let model = JointAngleModel::new(&reader.header().subject, &reader.header().isb_offsets)?;
    csv_header(&mut out, reader.header()).map_err(io)?;
    let mut angles = vec![Vec3::ZERO; model.joint_count()];
    let mut f = Frame::new(crate::clip::FrameKind::Normal, 0);
    let mut rows = 0;
    while reader.read_frame_into(&mut f)? {
        model.compute_into(&f.orientation, MvnAngleSequence::Zxy, &mut angles)?;
        csv_row(&mut out, rows, &f, &angles).map_err(io)?;
        rows += 1;
    }
    out.flush().map_err(io)?;
    Ok(rows)
}

/// `cargo xtask mocap angles INPUT.mvnx --out OUTPUT.csv`: streams `input` into `output`; returns the rows.
/// The rows go to a hidden temporary file beside `output` (`.NAME.tmp`), renamed to `output` when the take
/// was read to its end: a take that fails half way leaves no partial CSV (and an older `output` untouched).
pub fn mvnx_angles_to_csv(input: impl AsRef<Path>, output: impl AsRef<Path>) -> Result<usize, MocapError> {
    let output = output.as_ref();
    let io = |source| MocapError::Io {
        file: output.to_path_buf(),
        source,
    };
    let mut reader = MvnxReader::open(input)?;
    let name = output
        .file_name()
        .map_or_else(|| "angles.csv".into(), |n| n.to_string_lossy());
    let tmp = output.with_file_name(format!(".{name}.tmp"));
    let f = File::create(&tmp).map_err(io)?;
    let written = write_angles_csv_streaming(&mut reader, BufWriter::new(f))
        .map_err(|e| match e {
            MocapError::Io { source, file } if file == Path::new("<csv output>") => io(source),
            other => other,
        })
        .and_then(|rows| std::fs::rename(&tmp, output).map(|()| rows).map_err(io));
    if written.is_err() {
        // Best effort: the temporary file is the only trace of the failed write.
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Reads an MVNX or BVH file (format detected) into a clip; BVH with [`BvhOptions::default`].
pub fn read_any(path: impl AsRef<Path>) -> Result<Clip, MocapError> {
    let path = path.as_ref();
    match detect_format(path)? {
        FileFormat::Mvnx => crate::mvnx::read_clip(path),
        FileFormat::Bvh => {
            let f = File::open(path).map_err(|e| MocapError::Io {
                file: path.to_path_buf(),
                source: e,
            })?;
            crate::bvh::read_bvh_from(BufReader::new(f), path, BvhOptions::default())
        }
    }
}
