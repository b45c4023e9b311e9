//! Streaming MVNX reader (pull parser, bounded memory).

use super::input::Input;
use crate::clip::{
    Clip, ClipHeader, ErgonomicJoint, Frame, FrameKind, IsbOffsetSource, Joint, Point, Segment, SegmentPoint,
    SourceFormat, Subject,
};
use crate::error::{Location, MocapError, short_token};
use crate::mvn;
use mrqp_spatial::{Quat, Vec3};
use quick_xml::events::{BytesStart, Event};
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Reader settings.
#[derive(Clone, Debug, PartialEq)]
pub struct MvnxOptions {
    /// Largest accepted `| |q| - 1 |` of a segment orientation; MVN writes 6 decimals, so real files are within
    /// a few 1e-6. Orientations within the tolerance are normalised.
    pub quaternion_tolerance: f64,
    /// Largest XML event (one tag or one text node) accepted, in bytes; bounds the reader's memory.
    pub max_event_bytes: u64,
}

impl Default for MvnxOptions {
    fn default() -> Self {
        MvnxOptions {
            quaternion_tolerance: 1e-3,
            max_event_bytes: 64 << 20,
        }
    }
}

/// Element names the reader knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tag {
    Mvnx,
    Mvn,
    Comment,
    Subject,
    Segments,
    Segment,
    Points,
    Point,
    PosB,
    PosS,
    Sensors,
    Sensor,
    Joints,
    Joint,
    Connector1,
    Connector2,
    ErgoAngles,
    ErgoAngle,
    FootContactDef,
    ContactDef,
    Frames,
    Frame,
    Orientation,
    Position,
    Velocity,
    Acceleration,
    AngularVelocity,
    AngularAcceleration,
    FootContacts,
    JointAngle,
    JointAngleXzy,
    CenterOfMass,
    SecurityCode,
    Other,
}

fn tag_of(name: &[u8]) -> Tag {
    match name {
        b"mvnx" => Tag::Mvnx,
        b"mvn" => Tag::Mvn,
        b"comment" => Tag::Comment,
        b"subject" => Tag::Subject,
        b"segments" => Tag::Segments,
        b"segment" => Tag::Segment,
        b"points" => Tag::Points,
        b"point" => Tag::Point,
        b"pos_b" => Tag::PosB,
        b"pos_s" => Tag::PosS,
        b"sensors" => Tag::Sensors,
        b"sensor" => Tag::Sensor,
        b"joints" => Tag::Joints,
        b"joint" => Tag::Joint,
        b"connector1" => Tag::Connector1,
        b"connector2" => Tag::Connector2,
        b"ergonomicJointAngles" => Tag::ErgoAngles,
        b"ergonomicJointAngle" => Tag::ErgoAngle,
        b"footContactDefinition" => Tag::FootContactDef,
        b"contactDefinition" => Tag::ContactDef,
        b"frames" => Tag::Frames,
        b"frame" => Tag::Frame,
        b"orientation" => Tag::Orientation,
        b"position" => Tag::Position,
        b"velocity" => Tag::Velocity,
        b"acceleration" => Tag::Acceleration,
        b"angularVelocity" => Tag::AngularVelocity,
        b"angularAcceleration" => Tag::AngularAcceleration,
        b"footContacts" => Tag::FootContacts,
        b"jointAngle" => Tag::JointAngle,
        b"jointAngleXZY" => Tag::JointAngleXzy,
        b"centerOfMass" => Tag::CenterOfMass,
        b"securityCode" => Tag::SecurityCode,
        _ => Tag::Other,
    }
}

fn tag_name(t: Tag) -> &'static str {
    match t {
        Tag::Mvnx => "mvnx",
        Tag::Mvn => "mvn",
        Tag::Comment => "comment",
        Tag::Subject => "subject",
        Tag::Segments => "segments",
        Tag::Segment => "segment",
        Tag::Points => "points",
        Tag::Point => "point",
        Tag::PosB => "pos_b",
        Tag::PosS => "pos_s",
        Tag::Sensors => "sensors",
        Tag::Sensor => "sensor",
        Tag::Joints => "joints",
        Tag::Joint => "joint",
        Tag::Connector1 => "connector1",
        Tag::Connector2 => "connector2",
        Tag::ErgoAngles => "ergonomicJointAngles",
        Tag::ErgoAngle => "ergonomicJointAngle",
        Tag::FootContactDef => "footContactDefinition",
        Tag::ContactDef => "contactDefinition",
        Tag::Frames => "frames",
        Tag::Frame => "frame",
        Tag::Orientation => "orientation",
        Tag::Position => "position",
        Tag::Velocity => "velocity",
        Tag::Acceleration => "acceleration",
        Tag::AngularVelocity => "angularVelocity",
        Tag::AngularAcceleration => "angularAcceleration",
        Tag::FootContacts => "footContacts",
        Tag::JointAngle => "jointAngle",
        Tag::JointAngleXzy => "jointAngleXZY",
        Tag::CenterOfMass => "centerOfMass",
        Tag::SecurityCode => "securityCode",
        Tag::Other => "?",
    }
}

fn wants_attributes(t: Tag) -> bool {
    matches!(
        t,
        Tag::Mvnx
            | Tag::Mvn
            | Tag::Subject
            | Tag::Segment
            | Tag::Point
            | Tag::Sensor
            | Tag::Joint
            | Tag::ErgoAngle
            | Tag::ContactDef
            | Tag::Frames
            | Tag::Frame
    )
}

/// Where a value was read (line, frame), turned into a [`Location`] only when there is an error.
#[derive(Clone, Copy)]
struct At<'a>(u64, Option<&'a str>);

impl At<'_> {
    fn loc(&self) -> Location {
        Location {
            line: Some(self.0),
            frame: self.1.map(str::to_string),
        }
    }
}

/// A pulled event, owned (attributes and text live in the reader's scratch buffers).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ev {
    Start(Tag),
    Empty(Tag),
    End(Tag),
    Text,
    Eof,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    /// Inside `<frames>`, more frames may follow.
    Frames,
    /// The document is complete.
    Done,
    /// An error was returned; nothing more is read.
    Failed,
}

/// Bit of a known frame field in a mask.
fn field_bit(t: Tag) -> u32 {
    match t {
        Tag::Orientation => 1,
        Tag::Position => 1 << 1,
        Tag::Velocity => 1 << 2,
        Tag::Acceleration => 1 << 3,
        Tag::AngularVelocity => 1 << 4,
        Tag::AngularAcceleration => 1 << 5,
        Tag::FootContacts => 1 << 6,
        Tag::JointAngle => 1 << 7,
        Tag::JointAngleXzy => 1 << 8,
        Tag::CenterOfMass => 1 << 9,
        _ => 0,
    }
}

/// A streaming MVNX reader.
///
/// [`MvnxReader::new`] reads the header (subject, segments, joints ...) and the special frames that precede the
/// first normal frame, so that [`MvnxReader::header`] is complete (including the ISB offsets) before any normal
/// frame is returned. Then the reader is an iterator over the normal frames; special frames met later are added
/// to the header. Memory use does not depend on the file's length.
///
/// ```no_run
/// use mrqp_mocap::MvnxReader;
/// let mut reader = MvnxReader::open("take.mvnx")?;
/// println!("{} segments", reader.header().subject.segments.len());
/// for frame in &mut reader {
///     let frame = frame?;
///     println!("{} ms: pelvis at {:?}", frame.time_ms, frame.position[0]);
/// }
/// # Ok::<(), mrqp_mocap::MocapError>(())
/// ```
pub struct MvnxReader<R: BufRead> {
    xml: quick_xml::Reader<Input<R>>,
    file: PathBuf,
    opts: MvnxOptions,
    version: u32,
    header: ClipHeader,
    state: State,
    buf: Vec<u8>,
    text: Vec<u8>,
    collecting: bool,
    /// An entity reference in the collected text that XML does not define (`&name;`), if any.
    bad_entity: Option<String>,
    last_empty: bool,
    attrs: Vec<(String, String)>,
    other_name: String,
    nums: Vec<f64>,
    pending: Option<Frame>,
    frame_ordinal: u64,
    joint_count_attr: Option<usize>,
    fields: Vec<String>,
    known_fields_seen: u32,
}

impl MvnxReader<BufReader<File>> {
    /// Opens a file with default options.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, MocapError> {
        Self::open_with(path, MvnxOptions::default())
    }
    /// Opens a file.
    pub fn open_with(path: impl AsRef<Path>, opts: MvnxOptions) -> Result<Self, MocapError> {
        let path = path.as_ref();
        let f = File::open(path).map_err(|e| MocapError::Io {
            file: path.to_path_buf(),
            source: e,
        })?;
        Self::with_options(BufReader::with_capacity(1 << 16, f), path, opts)
    }
}

impl<R: BufRead> MvnxReader<R> {
    /// Reads the header of an MVNX document from `reader`; `name` is used in error messages.
    pub fn new(reader: R, name: impl Into<PathBuf>) -> Result<Self, MocapError> {
        Self::with_options(reader, name, MvnxOptions::default())
    }

    /// As [`MvnxReader::new`], with options.
    pub fn with_options(reader: R, name: impl Into<PathBuf>, opts: MvnxOptions) -> Result<Self, MocapError> {
        let mut xml = quick_xml::Reader::from_reader(Input::new(reader, opts.max_event_bytes));
        xml.config_mut().trim_text(false);
        let mut r = MvnxReader {
            xml,
            file: name.into(),
            opts,
            version: 0,
            header: ClipHeader {
                source: SourceFormat::Mvnx { version: 0 },
                mvn_version: None,
                mvn_build: None,
                comment: None,
                subject: Subject::default(),
                isb_offsets: Vec::new(),
                isb_offset_source: IsbOffsetSource::Identity,
                special_frames: Vec::new(),
            },
            state: State::Frames,
            buf: Vec::with_capacity(4096),
            text: Vec::with_capacity(4096),
            collecting: false,
            bad_entity: None,
            last_empty: false,
            attrs: Vec::new(),
            other_name: String::new(),
            nums: Vec::with_capacity(128),
            pending: None,
            frame_ordinal: 0,
            joint_count_attr: None,
            fields: Vec::new(),
            known_fields_seen: 0,
        };
        r.read_header()?;
        Ok(r)
    }

    /// The header: subject, special frames read so far, ISB offsets.
    pub fn header(&self) -> &ClipHeader {
        &self.header
    }

    /// The MVNX version (3 or 4).
    pub fn version(&self) -> u32 {
        self.version
    }

    /// The frame fields met so far in normal frames, in order of first appearance.
    pub fn fields(&self) -> &[String] {
        &self.fields
    }

    /// Reads the next normal frame, or `None` at the end of the document.
    pub fn next_frame(&mut self) -> Result<Option<Frame>, MocapError> {
        if let Some(f) = self.pending.take() {
            return Ok(Some(f));
        }
        let mut f = Frame::new(FrameKind::Normal, 0);
        if self.read_frame_into(&mut f)? {
            Ok(Some(f))
        } else {
            Ok(None)
        }
    }

    /// Reads the next normal frame into `frame`, reusing its allocations; `false` at the end of the document.
    pub fn read_frame_into(&mut self, frame: &mut Frame) -> Result<bool, MocapError> {
        if let Some(f) = self.pending.take() {
            *frame = f;
            return Ok(true);
        }
        match self.state {
            State::Done | State::Failed => return Ok(false),
            State::Frames => {}
        }
        match self.advance(frame) {
            Ok(more) => Ok(more),
            Err(e) => {
                self.state = State::Failed;
                Err(e)
            }
        }
    }

    /// Reads all remaining frames into a [`Clip`].
    pub fn into_clip(mut self) -> Result<Clip, MocapError> {
        let mut frames = Vec::new();
        while let Some(f) = self.next_frame()? {
            frames.push(f);
        }
        Ok(Clip {
            header: self.header,
            frames,
            fields: self.fields,
        })
    }

    // ----- low-level events -------------------------------------------------------------------------------

    fn line(&self) -> u64 {
        self.xml.get_ref().line()
    }

    fn at(&self) -> Location {
        Location::line(self.line())
    }

    fn format_err(&self, at: Location, problem: impl Into<String>) -> MocapError {
        MocapError::Format {
            file: self.file.clone(),
            at,
            problem: problem.into(),
        }
    }

    fn truncated(&self, inside: impl Into<String>, frame: Option<String>) -> MocapError {
        MocapError::Truncated {
            file: self.file.clone(),
            at: Location {
                line: Some(self.line()),
                frame,
            },
            inside: inside.into(),
        }
    }

    fn map_xml_error(&self, e: quick_xml::Error) -> MocapError {
        use quick_xml::errors::{Error, SyntaxError};
        let input = self.xml.get_ref();
        if input.over_budget() {
            return self.format_err(
                self.at(),
                format!("an XML element is larger than {} bytes", input.limit()),
            );
        }
        match e {
            Error::Io(io) => MocapError::Io {
                file: self.file.clone(),
                source: std::io::Error::other(io.to_string()),
            },
            Error::Syntax(
                SyntaxError::UnclosedTag
                | SyntaxError::UnclosedComment
                | SyntaxError::UnclosedCData
                | SyntaxError::UnclosedDoctype
                | SyntaxError::UnclosedPIOrXmlDecl,
            ) => self.truncated("a tag", None),
            other => MocapError::Xml {
                file: self.file.clone(),
                at: self.at(),
                message: other.to_string(),
            },
        }
    }

    fn read_ev(&mut self) -> Result<Ev, MocapError> {
        loop {
            self.xml.get_mut().reset_budget();
            self.buf.clear();
            let res = self.xml.read_event_into(&mut self.buf);
            let ev = match res {
                Ok(ev) => ev,
                Err(e) => return Err(self.map_xml_error(e)),
            };
            let out = match ev {
                Event::Start(s) => {
                    let t = tag_of(s.local_name().as_ref());
                    note_tag(t, &s, &mut self.other_name);
                    if wants_attributes(t) {
                        collect_attributes(&s, &mut self.attrs).map_err(|m| MocapError::Xml {
                            file: self.file.clone(),
                            at: Location::line(self.xml.get_ref().line()),
                            message: m,
                        })?;
                    }
                    self.last_empty = false;
                    Ev::Start(t)
                }
                Event::Empty(s) => {
                    let t = tag_of(s.local_name().as_ref());
                    note_tag(t, &s, &mut self.other_name);
                    if wants_attributes(t) {
                        collect_attributes(&s, &mut self.attrs).map_err(|m| MocapError::Xml {
                            file: self.file.clone(),
                            at: Location::line(self.xml.get_ref().line()),
                            message: m,
                        })?;
                    }
                    self.last_empty = true;
                    Ev::Empty(t)
                }
                Event::End(e) => Ev::End(tag_of(e.local_name().as_ref())),
                Event::Text(t) => {
                    if self.collecting {
                        self.text.extend_from_slice(&t);
                    }
                    Ev::Text
                }
                Event::CData(t) => {
                    if self.collecting {
                        self.text.extend_from_slice(&t);
                    }
                    Ev::Text
                }
                Event::GeneralRef(r) => {
                    // Resolved here, so that CDATA sections (copied verbatim above) are never unescaped.
                    if self.collecting {
                        let name = String::from_utf8_lossy(&r);
                        match r.resolve_char_ref() {
                            Ok(Some(c)) => {
                                let mut utf8 = [0u8; 4];
                                self.text.extend_from_slice(c.encode_utf8(&mut utf8).as_bytes());
                            }
                            Ok(None) => match quick_xml::escape::resolve_predefined_entity(&name) {
                                Some(v) => self.text.extend_from_slice(v.as_bytes()),
                                None => {
                                    self.bad_entity.get_or_insert_with(|| format!("&{name};"));
                                }
                            },
                            Err(_) => {
                                self.bad_entity.get_or_insert_with(|| format!("&{name};"));
                            }
                        }
                    }
                    Ev::Text
                }
                Event::Eof => Ev::Eof,
                Event::Decl(_) | Event::PI(_) | Event::Comment(_) | Event::DocType(_) => continue,
            };
            return Ok(out);
        }
    }

    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    fn attr_owned(&self, key: &str) -> Option<String> {
        self.attr(key).map(str::to_string)
    }

    /// After `Start(tag)`: skips to the matching end tag.
    fn skip(&mut self, what: &str, frame: Option<&str>) -> Result<(), MocapError> {
        let mut depth = 0usize;
        loop {
            match self.read_ev()? {
                Ev::Start(_) => depth += 1,
                Ev::End(_) => {
                    if depth == 0 {
                        return Ok(());
                    }
                    depth -= 1;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated(format!("<{what}>"), frame.map(str::to_string))),
            }
        }
    }

    /// After `Start(tag)`: collects the text up to the matching end tag into `self.text`.
    fn read_text(&mut self, what: &str, frame: Option<&str>) -> Result<(), MocapError> {
        self.text.clear();
        self.bad_entity = None;
        self.collecting = true;
        let r = self.skip(what, frame);
        self.collecting = false;
        r
    }

    /// The collected text (entity references resolved as they were read, CDATA verbatim), trimmed.
    fn text_string(&self) -> Result<String, MocapError> {
        if let Some(entity) = &self.bad_entity {
            return Err(MocapError::Xml {
                file: self.file.clone(),
                at: self.at(),
                message: format!(
                    "unknown entity reference {entity}: XML defines &amp; &lt; &gt; &quot; &apos; and character \
                     references (&#38;); write a literal & as &amp; or inside <![CDATA[...]]>"
                ),
            });
        }
        Ok(String::from_utf8_lossy(&self.text).trim().to_string())
    }

    /// Parses the collected text as whitespace-separated numbers into `self.nums`.
    fn parse_numbers(&mut self, element: &str, at: &At<'_>) -> Result<(), MocapError> {
        self.nums.clear();
        for tok in self
            .text
            .split(|b| b.is_ascii_whitespace())
            .filter(|t| !t.is_empty())
        {
            match parse_f64(tok) {
                Some(v) => self.nums.push(v),
                None => {
                    return Err(MocapError::BadNumber {
                        file: self.file.clone(),
                        at: at.loc(),
                        element: element.to_string(),
                        token: short_token(&String::from_utf8_lossy(tok)),
                    });
                }
            }
        }
        Ok(())
    }

    fn expect_count(&self, element: &str, at: &At<'_>, expected: usize) -> Result<(), MocapError> {
        if self.nums.len() != expected {
            return Err(MocapError::WrongValueCount {
                file: self.file.clone(),
                at: at.loc(),
                element: element.to_string(),
                expected,
                found: self.nums.len(),
            });
        }
        Ok(())
    }

    fn non_finite(&self, element: &str, at: &At<'_>, who: String) -> MocapError {
        MocapError::NonFinite {
            file: self.file.clone(),
            at: at.loc(),
            element: element.to_string(),
            segment: who,
        }
    }

    // ----- header -----------------------------------------------------------------------------------------

    fn read_header(&mut self) -> Result<(), MocapError> {
        // Root element.
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::Mvnx) => break,
                Ev::Text => {}
                Ev::Eof => return Err(self.format_err(self.at(), "not an MVNX file: no <mvnx> root element")),
                Ev::Empty(Tag::Mvnx) => return Err(self.format_err(self.at(), "empty <mvnx> element")),
                Ev::Start(t) | Ev::Empty(t) | Ev::End(t) => {
                    let name = if t == Tag::Other {
                        self.other_name.clone()
                    } else {
                        tag_name(t).to_string()
                    };
                    return Err(
                        self.format_err(self.at(), format!("not an MVNX file: root element is <{name}>"))
                    );
                }
            }
        }
        let version = self.attr("version").unwrap_or("");
        self.version = match version.trim() {
            "3" => 3,
            "4" => 4,
            v => {
                return Err(self.format_err(
                    self.at(),
                    format!("unsupported MVNX version `{v}` (3 and 4 are read)"),
                ));
            }
        };
        self.header.source = SourceFormat::Mvnx {
            version: self.version,
        };
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::Mvn) | Ev::Empty(Tag::Mvn) => {
                    self.header.mvn_version = self.attr_owned("version");
                    self.header.mvn_build = self.attr_owned("build");
                    if self.last_was_start() {
                        self.skip("mvn", None)?;
                    }
                }
                Ev::Start(Tag::Comment) => {
                    self.read_text("comment", None)?;
                    let c = self.text_string()?;
                    self.header.comment = (!c.is_empty()).then_some(c);
                }
                Ev::Start(Tag::Subject) => {
                    self.read_subject_attributes()?;
                    return self.read_subject();
                }
                Ev::Empty(Tag::Subject) => return Err(self.format_err(self.at(), "<subject> is empty")),
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::End(_) => return Err(self.format_err(self.at(), "<mvnx> has no <subject>")),
                Ev::Eof => return Err(self.truncated("<mvnx>", None)),
            }
        }
    }

    /// Whether the last event was a start tag (as opposed to an empty element).
    fn last_was_start(&self) -> bool {
        !self.last_empty
    }

    fn name_of(&self, t: Tag) -> String {
        if t == Tag::Other {
            self.other_name.clone()
        } else {
            tag_name(t).to_string()
        }
    }

    fn read_subject_attributes(&mut self) -> Result<(), MocapError> {
        let s = &mut self.header.subject;
        let get = |k: &str| self.attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone());
        s.label = get("label").unwrap_or_default();
        s.rec_date = get("recDate");
        s.original_filename = get("originalFilename");
        s.configuration = get("configuration");
        s.user_scenario = get("userScenario");
        s.torso_color = get("torsoColor");
        s.processing_quality = get("processingQuality");
        let rate = get("frameRate");
        let count = get("segmentCount");
        let at = Location::line(self.xml.get_ref().line());
        let rate = match rate {
            Some(r) => r
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|r| r.is_finite() && *r > 0.0)
                .ok_or_else(|| {
                    self.format_err(
                        at.clone(),
                        format!("<subject frameRate=\"{}\"> is not a positive number", r),
                    )
                })?,
            None => return Err(self.format_err(at, "<subject> has no frameRate attribute")),
        };
        self.header.subject.frame_rate = rate;
        if let Some(c) = count
            && c.trim()
                .parse::<usize>()
                .map(|c| c != mvn::SEGMENT_COUNT)
                .unwrap_or(true)
        {
            return Err(self.format_err(
                at,
                format!(
                    "<subject segmentCount=\"{c}\">: the MVN model has {} segments",
                    mvn::SEGMENT_COUNT
                ),
            ));
        }
        Ok(())
    }

    fn read_subject(&mut self) -> Result<(), MocapError> {
        let mut have_segments = false;
        let mut have_joints = false;
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::Comment) => {
                    self.read_text("comment", None)?;
                    let c = self.text_string()?;
                    self.header.subject.comment = (!c.is_empty()).then_some(c);
                }
                Ev::Start(Tag::Segments) => {
                    self.read_segments()?;
                    have_segments = true;
                }
                Ev::Empty(Tag::Segments) => {
                    return Err(MocapError::MissingSegment {
                        file: self.file.clone(),
                        at: self.at(),
                        label: mvn::SEGMENT_LABELS[0].to_string(),
                    });
                }
                Ev::Start(Tag::Sensors) => self.read_sensors()?,
                Ev::Start(Tag::Joints) => {
                    if !have_segments {
                        return Err(self.format_err(self.at(), "<joints> comes before <segments>"));
                    }
                    self.read_joints()?;
                    have_joints = true;
                }
                Ev::Start(Tag::ErgoAngles) => self.read_ergonomic()?,
                Ev::Start(Tag::FootContactDef) => self.read_contact_defs()?,
                Ev::Start(Tag::Frames) | Ev::Empty(Tag::Frames) => {
                    let empty = !self.last_was_start();
                    if !have_segments {
                        return Err(self.format_err(self.at(), "<frames> comes before <segments>"));
                    }
                    self.check_frames_attributes()?;
                    if !have_joints {
                        self.default_joints();
                    }
                    if empty {
                        self.read_tail()?;
                        self.state = State::Done;
                    }
                    return self.read_leading_frames();
                }
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::End(_) => return Err(self.format_err(self.at(), "<subject> has no <frames>")),
                Ev::Eof => return Err(self.truncated("<subject>", None)),
            }
        }
    }

    fn read_segments(&mut self) -> Result<(), MocapError> {
        let mut seen = [false; mvn::SEGMENT_COUNT];
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::Segment) | Ev::Empty(Tag::Segment) => {
                    let at = self.at();
                    let is_start = self.last_was_start();
                    let label = self.attr_owned("label").unwrap_or_default();
                    let id = self.attr("id").and_then(|s| s.trim().parse::<u32>().ok());
                    let idx = mvn::segment_index(&label).ok_or_else(|| MocapError::UnknownSegment {
                        file: self.file.clone(),
                        at: at.clone(),
                        label: label.clone(),
                    })?;
                    if seen[idx] {
                        return Err(self.format_err(at, format!("segment `{label}` is defined twice")));
                    }
                    seen[idx] = true;
                    let mut seg = Segment {
                        label,
                        id,
                        points: Vec::new(),
                    };
                    if is_start {
                        self.read_segment_body(&mut seg)?;
                    }
                    self.header.subject.segments.push(seg);
                }
                Ev::End(_) => break,
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated("<segments>", None)),
            }
        }
        if let Some(missing) = seen.iter().position(|s| !s) {
            return Err(MocapError::MissingSegment {
                file: self.file.clone(),
                at: self.at(),
                label: mvn::SEGMENT_LABELS[missing].to_string(),
            });
        }
        Ok(())
    }

    fn read_segment_body(&mut self, seg: &mut Segment) -> Result<(), MocapError> {
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::Points) => loop {
                    match self.read_ev()? {
                        Ev::Start(Tag::Point) | Ev::Empty(Tag::Point) => {
                            let label = self.attr_owned("label").unwrap_or_default();
                            if self.last_was_start() {
                                let position = self.read_point_body(&seg.label, &label)?;
                                if seg.point_index(&label).is_some() {
                                    return Err(self.format_err(
                                        self.at(),
                                        format!("segment `{}` defines point `{label}` twice", seg.label),
                                    ));
                                }
                                seg.points.push(Point { label, position });
                            } else {
                                return Err(self.format_err(
                                    self.at(),
                                    format!("point `{label}` of `{}` has no coordinates", seg.label),
                                ));
                            }
                        }
                        Ev::End(_) => break,
                        Ev::Start(t) => {
                            let name = self.name_of(t);
                            self.skip(&name, None)?;
                        }
                        Ev::Empty(_) | Ev::Text => {}
                        Ev::Eof => return Err(self.truncated("<points>", None)),
                    }
                },
                Ev::End(_) => return Ok(()),
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated(format!("<segment label=\"{}\">", seg.label), None)),
            }
        }
    }

    fn read_point_body(&mut self, segment: &str, point: &str) -> Result<Vec3, MocapError> {
        let mut pos = None;
        loop {
            match self.read_ev()? {
                Ev::Start(t @ (Tag::PosB | Tag::PosS)) => {
                    let at = At(self.line(), None);
                    self.read_text(tag_name(t), None)?;
                    self.parse_numbers(tag_name(t), &at)?;
                    self.expect_count(tag_name(t), &at, 3)?;
                    let v = Vec3::from_array([self.nums[0], self.nums[1], self.nums[2]]);
                    if !v.is_finite() {
                        return Err(self.non_finite(tag_name(t), &at, format!("{segment}/{point}")));
                    }
                    pos = Some(v);
                }
                Ev::End(_) => break,
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated(format!("<point label=\"{point}\">"), None)),
            }
        }
        pos.ok_or_else(|| {
            self.format_err(
                self.at(),
                format!("point `{point}` of `{segment}` has no <pos_b> or <pos_s>"),
            )
        })
    }

    fn read_sensors(&mut self) -> Result<(), MocapError> {
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::Sensor) | Ev::Empty(Tag::Sensor) => {
                    let label = self.attr_owned("label").unwrap_or_default();
                    self.header.subject.sensors.push(label);
                    if self.last_was_start() {
                        self.skip("sensor", None)?;
                    }
                }
                Ev::End(_) => return Ok(()),
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated("<sensors>", None)),
            }
        }
    }

    fn resolve_connector(&self, text: &str, at: &Location) -> Result<SegmentPoint, MocapError> {
        let (seg, point) = text.split_once('/').ok_or_else(|| {
            self.format_err(
                at.clone(),
                format!("joint connector `{text}` is not `Segment/point`"),
            )
        })?;
        let s = self
            .header
            .subject
            .segment_index(seg)
            .ok_or_else(|| MocapError::UnknownSegment {
                file: self.file.clone(),
                at: at.clone(),
                label: seg.to_string(),
            })?;
        let p = self.header.subject.segments[s]
            .point_index(point)
            .ok_or_else(|| MocapError::UnknownPoint {
                file: self.file.clone(),
                at: at.clone(),
                segment: seg.to_string(),
                point: point.to_string(),
            })?;
        Ok(SegmentPoint { segment: s, point: p })
    }

    fn read_joints(&mut self) -> Result<(), MocapError> {
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::Joint) => {
                    let at = self.at();
                    let label = self.attr_owned("label").unwrap_or_default();
                    let Some(mvn_idx) = mvn::joint_index(&label) else {
                        return Err(MocapError::UnknownJoint {
                            file: self.file.clone(),
                            at,
                            label,
                        });
                    };
                    if self.header.subject.joint_index(&label).is_some() {
                        return Err(self.format_err(at, format!("joint `{label}` is defined twice")));
                    }
                    let (mut c1, mut c2) = (None, None);
                    loop {
                        match self.read_ev()? {
                            Ev::Start(t @ (Tag::Connector1 | Tag::Connector2)) => {
                                let cat = self.at();
                                self.read_text(tag_name(t), None)?;
                                let txt = self.text_string()?;
                                let sp = self.resolve_connector(&txt, &cat)?;
                                if t == Tag::Connector1 {
                                    c1 = Some(sp);
                                } else {
                                    c2 = Some(sp);
                                }
                            }
                            Ev::End(_) => break,
                            Ev::Start(t) => {
                                let name = self.name_of(t);
                                self.skip(&name, None)?;
                            }
                            Ev::Empty(_) | Ev::Text => {}
                            Ev::Eof => return Err(self.truncated(format!("<joint label=\"{label}\">"), None)),
                        }
                    }
                    let (Some(parent), Some(child)) = (c1, c2) else {
                        return Err(self.format_err(at, format!("joint `{label}` lacks a connector")));
                    };
                    let mj = &mvn::JOINTS[mvn_idx];
                    let subj = &self.header.subject;
                    let (pl, cl) = (
                        &subj.segments[parent.segment].label,
                        &subj.segments[child.segment].label,
                    );
                    if pl != mvn::SEGMENT_LABELS[mj.parent] || cl != mvn::SEGMENT_LABELS[mj.child] {
                        return Err(self.format_err(
                            at,
                            format!(
                                "joint `{label}` connects {pl} to {cl}; the MVN model connects {} to {}",
                                mvn::SEGMENT_LABELS[mj.parent],
                                mvn::SEGMENT_LABELS[mj.child]
                            ),
                        ));
                    }
                    self.header.subject.joints.push(Joint { label, parent, child });
                }
                Ev::End(_) => return Ok(()),
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated("<joints>", None)),
            }
        }
    }

    /// Files without `<joints>`: the MVN joints whose points the segments define.
    fn default_joints(&mut self) {
        let subj = &mut self.header.subject;
        for mj in mvn::JOINTS.iter() {
            let label = mvn::label_for_version(mj.label_v4, self.version);
            let (Some(ps), Some(cs)) = (
                subj.segment_index(mvn::SEGMENT_LABELS[mj.parent]),
                subj.segment_index(mvn::SEGMENT_LABELS[mj.child]),
            ) else {
                continue;
            };
            let (Some(pp), Some(cp)) = (
                subj.segments[ps].point_index(label),
                subj.segments[cs].point_index(label),
            ) else {
                continue;
            };
            subj.joints.push(Joint {
                label: label.to_string(),
                parent: SegmentPoint {
                    segment: ps,
                    point: pp,
                },
                child: SegmentPoint {
                    segment: cs,
                    point: cp,
                },
            });
        }
    }

    fn read_ergonomic(&mut self) -> Result<(), MocapError> {
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::ErgoAngle) | Ev::Empty(Tag::ErgoAngle) => {
                    let e = ErgonomicJoint {
                        label: self.attr_owned("label").unwrap_or_default(),
                        index: self.attr("index").and_then(|s| s.trim().parse().ok()),
                        parent_segment: self.attr_owned("parentSegment").unwrap_or_default(),
                        child_segment: self.attr_owned("childSegment").unwrap_or_default(),
                    };
                    self.header.subject.ergonomic_joints.push(e);
                    if self.last_was_start() {
                        self.skip("ergonomicJointAngle", None)?;
                    }
                }
                Ev::End(_) => return Ok(()),
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated("<ergonomicJointAngles>", None)),
            }
        }
    }

    fn read_contact_defs(&mut self) -> Result<(), MocapError> {
        let mut defs: Vec<(usize, String)> = Vec::new();
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::ContactDef) | Ev::Empty(Tag::ContactDef) => {
                    let label = self.attr_owned("label").unwrap_or_default();
                    let index = self
                        .attr("index")
                        .and_then(|s| s.trim().parse::<usize>().ok())
                        .unwrap_or(defs.len());
                    defs.push((index, label));
                    if self.last_was_start() {
                        self.skip("contactDefinition", None)?;
                    }
                }
                Ev::End(_) => break,
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated("<footContactDefinition>", None)),
            }
        }
        defs.sort_by_key(|d| d.0);
        self.header.subject.foot_contacts = defs.into_iter().map(|d| d.1).collect();
        Ok(())
    }

    fn check_frames_attributes(&mut self) -> Result<(), MocapError> {
        let at = self.at();
        let n = self.header.subject.segments.len();
        if let Some(c) = self.attr("segmentCount")
            && c.trim().parse::<usize>().ok() != Some(n)
        {
            return Err(self.format_err(
                at,
                format!("<frames segmentCount=\"{c}\"> but {n} segments are defined"),
            ));
        }
        if let Some(c) = self.attr("jointCount") {
            let jc = c.trim().parse::<usize>().ok();
            let defined = self.header.subject.joints.len();
            if jc.is_none() || (defined > 0 && jc != Some(defined)) {
                return Err(self.format_err(
                    at,
                    format!("<frames jointCount=\"{c}\"> but {defined} joints are defined"),
                ));
            }
            self.joint_count_attr = jc;
        }
        Ok(())
    }

    /// Reads the special frames before the first normal frame, derives the ISB offsets, converts them.
    fn read_leading_frames(&mut self) -> Result<(), MocapError> {
        let mut raw_special: Vec<Frame> = Vec::new();
        let mut first_normal = None;
        if self.state == State::Frames {
            loop {
                let mut f = Frame::new(FrameKind::Normal, 0);
                if !self.read_raw_frame(&mut f)? {
                    break;
                }
                if f.kind.is_special() {
                    raw_special.push(f);
                } else {
                    first_normal = Some(f);
                    break;
                }
            }
        }
        let n = self.header.subject.segments.len();
        let find = |k: FrameKind| raw_special.iter().find(|f| f.kind == k);
        if self.version == 3 {
            match find(FrameKind::NPose) {
                Some(np) => {
                    self.header.isb_offsets = np.orientation.clone();
                    self.header.isb_offset_source = IsbOffsetSource::FileFrames;
                }
                None if first_normal.is_some() => {
                    return Err(MocapError::MissingSpecialFrame {
                        file: self.file.clone(),
                        kind: "npose".to_string(),
                        reason:
                            "MVNX v3 orientations of the arms are in ISB frames; the npose frame gives the \
                                 rotation back to the frames of the segment points"
                                .to_string(),
                    });
                }
                None => {
                    self.header.isb_offsets = vec![Quat::IDENTITY; n];
                    self.header.isb_offset_source = IsbOffsetSource::Identity;
                }
            }
        } else {
            match (find(FrameKind::TPose), find(FrameKind::TPoseIsb)) {
                (Some(t), Some(ti)) => {
                    self.header.isb_offsets = t
                        .orientation
                        .iter()
                        .zip(&ti.orientation)
                        .map(|(a, b)| (a.conjugate() * *b).normalized())
                        .collect();
                    self.header.isb_offset_source = IsbOffsetSource::FileFrames;
                }
                _ => {
                    self.header.isb_offsets = vec![Quat::IDENTITY; n];
                    self.header.isb_offset_source = IsbOffsetSource::Identity;
                }
            }
        }
        for mut f in raw_special {
            self.to_segment_frames(&mut f);
            self.header.special_frames.push(f);
        }
        if let Some(mut f) = first_normal {
            self.to_segment_frames(&mut f);
            self.pending = Some(f);
        }
        Ok(())
    }

    /// v3: `q_segment = q_file ⊗ q_offset*` (the file's arm orientations are in ISB frames).
    fn to_segment_frames(&self, f: &mut Frame) {
        if self.version == 3 {
            for (q, off) in f.orientation.iter_mut().zip(&self.header.isb_offsets) {
                *q = *q * off.conjugate();
            }
        }
    }

    /// Next normal frame (converted); special frames met on the way go to the header.
    fn advance(&mut self, frame: &mut Frame) -> Result<bool, MocapError> {
        loop {
            if !self.read_raw_frame(frame)? {
                return Ok(false);
            }
            self.to_segment_frames(frame);
            if frame.kind.is_special() {
                self.header.special_frames.push(frame.clone());
                continue;
            }
            return Ok(true);
        }
    }

    /// Reads the next `<frame>` as written in the file; `false` after `</frames>` (the rest of the document is
    /// then checked).
    fn read_raw_frame(&mut self, frame: &mut Frame) -> Result<bool, MocapError> {
        loop {
            match self.read_ev()? {
                Ev::Start(Tag::Frame) => {
                    self.parse_frame(frame)?;
                    return Ok(true);
                }
                Ev::Empty(Tag::Frame) => {
                    let at = self.at();
                    return Err(self.format_err(at, "empty <frame/> (no orientation or position)"));
                }
                Ev::End(Tag::Frames) => {
                    self.read_tail()?;
                    self.state = State::Done;
                    return Ok(false);
                }
                Ev::End(_) => return Err(self.format_err(self.at(), "unexpected end tag inside <frames>")),
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated("<frames>", None)),
            }
        }
    }

    /// After `</frames>`: `</subject>`, optional `<securityCode>`, `</mvnx>`.
    fn read_tail(&mut self) -> Result<(), MocapError> {
        let mut open = "<subject>";
        loop {
            match self.read_ev()? {
                Ev::End(Tag::Subject) => open = "<mvnx>",
                Ev::End(Tag::Mvnx) => return Ok(()),
                Ev::Start(t) => {
                    let name = self.name_of(t);
                    self.skip(&name, None)?;
                }
                Ev::End(_) | Ev::Empty(_) | Ev::Text => {}
                Ev::Eof => return Err(self.truncated(open, None)),
            }
        }
    }

    fn parse_frame(&mut self, frame: &mut Frame) -> Result<(), MocapError> {
        let line = self.line();
        self.frame_ordinal += 1;
        let kind = FrameKind::parse(self.attr("type").unwrap_or("normal"));
        let index = self.attr("index").and_then(|s| s.trim().parse::<i64>().ok());
        let label = match (&kind, index) {
            (FrameKind::Normal, Some(i)) => i.to_string(),
            (FrameKind::Normal, None) => format!("#{}", self.frame_ordinal - 1),
            (k, _) => k.as_str().to_string(),
        };
        let time_ms = match self.attr("time") {
            Some(t) => t
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|t| t.is_finite())
                .ok_or_else(|| {
                    self.format_err(
                        Location::frame(line, label.clone()),
                        format!("time=\"{t}\" is not a number"),
                    )
                })?,
            None => 0.0,
        };
        frame.kind = kind;
        frame.index = index;
        frame.time_ms = time_ms;
        frame.timecode = self.attr_owned("tc");
        frame.epoch_ms = self
            .attr("ms")
            .and_then(|s| s.trim().parse::<f64>().ok())
            .map(|v| v as i64);
        let normal = !frame.kind.is_special();
        let n = self.header.subject.segments.len();
        let mut seen: u32 = 0;
        loop {
            match self.read_ev()? {
                Ev::Start(t) if field_bit(t) != 0 => {
                    let at = At(self.line(), Some(&label));
                    self.read_text(tag_name(t), Some(&label))?;
                    self.parse_numbers(tag_name(t), &at)?;
                    self.store_field(t, frame, n, &at)?;
                    seen |= field_bit(t);
                    if normal {
                        self.note_field(t);
                    }
                }
                Ev::Empty(t) if field_bit(t) != 0 => {
                    let at = At(self.line(), Some(&label));
                    self.nums.clear();
                    self.store_field(t, frame, n, &at)?;
                    seen |= field_bit(t);
                    if normal {
                        self.note_field(t);
                    }
                }
                Ev::Start(t) => {
                    if normal {
                        self.note_field(t);
                    }
                    let name = self.name_of(t);
                    self.skip(&name, Some(&label))?;
                }
                Ev::Empty(t) => {
                    if normal {
                        self.note_field(t);
                    }
                }
                Ev::Text => {}
                Ev::End(_) => break,
                Ev::Eof => return Err(self.truncated(format!("<frame> {label}"), Some(label))),
            }
        }
        for (bit, what) in [
            (field_bit(Tag::Orientation), "orientation"),
            (field_bit(Tag::Position), "position"),
        ] {
            if seen & bit == 0 {
                return Err(self.format_err(Location::frame(line, label), format!("frame has no <{what}>")));
            }
        }
        if seen & field_bit(Tag::Velocity) == 0 {
            frame.velocity = None;
        }
        if seen & field_bit(Tag::Acceleration) == 0 {
            frame.acceleration = None;
        }
        if seen & field_bit(Tag::AngularVelocity) == 0 {
            frame.angular_velocity = None;
        }
        if seen & field_bit(Tag::AngularAcceleration) == 0 {
            frame.angular_acceleration = None;
        }
        if seen & field_bit(Tag::FootContacts) == 0 {
            frame.foot_contacts = None;
        }
        if seen & field_bit(Tag::JointAngle) == 0 {
            frame.joint_angle_deg = None;
        }
        if seen & field_bit(Tag::JointAngleXzy) == 0 {
            frame.joint_angle_xzy_deg = None;
        }
        if seen & field_bit(Tag::CenterOfMass) == 0 {
            frame.center_of_mass = None;
        }
        Ok(())
    }

    fn note_field(&mut self, t: Tag) {
        let bit = field_bit(t);
        if bit != 0 {
            if self.known_fields_seen & bit == 0 {
                self.known_fields_seen |= bit;
                self.fields.push(tag_name(t).to_string());
            }
        } else {
            let name = self.name_of(t);
            if !self.fields.contains(&name) {
                self.fields.push(name);
            }
        }
    }

    fn store_vec3s(&self, t: Tag, out: &mut Vec<Vec3>, n: usize, at: &At<'_>) -> Result<(), MocapError> {
        let name = tag_name(t);
        self.expect_count(name, at, 3 * n)?;
        out.clear();
        for (s, c) in self.nums.chunks_exact(3).enumerate() {
            let v = Vec3::new(c[0], c[1], c[2]);
            if !v.is_finite() {
                return Err(self.non_finite(name, at, self.segment_label(s)));
            }
            out.push(v);
        }
        Ok(())
    }

    fn segment_label(&self, s: usize) -> String {
        self.header
            .subject
            .segments
            .get(s)
            .map(|s| s.label.clone())
            .unwrap_or_else(|| format!("#{s}"))
    }

    fn joint_label(&self, j: usize) -> String {
        self.header
            .subject
            .joints
            .get(j)
            .map(|s| s.label.clone())
            .unwrap_or_else(|| format!("joint #{j}"))
    }

    fn store_angles(&self, t: Tag, out: &mut Vec<Vec3>, at: &At<'_>) -> Result<(), MocapError> {
        let name = tag_name(t);
        let joints = match self.header.subject.joints.len() {
            0 => self.joint_count_attr,
            j => Some(j),
        };
        match joints {
            Some(j) => self.expect_count(name, at, 3 * j)?,
            None if !self.nums.len().is_multiple_of(3) => {
                self.expect_count(name, at, 3 * self.nums.len().div_ceil(3))?;
            }
            None => {}
        }
        out.clear();
        for (j, c) in self.nums.chunks_exact(3).enumerate() {
            let v = Vec3::new(c[0], c[1], c[2]);
            if !v.is_finite() {
                return Err(self.non_finite(name, at, self.joint_label(j)));
            }
            out.push(v);
        }
        Ok(())
    }

    fn store_field(&mut self, t: Tag, frame: &mut Frame, n: usize, at: &At<'_>) -> Result<(), MocapError> {
        match t {
            Tag::Orientation => {
                self.expect_count("orientation", at, 4 * n)?;
                frame.orientation.clear();
                for (s, c) in self.nums.chunks_exact(4).enumerate() {
                    // MVN writes w x y z; the workspace's Quat is built from (x, y, z, w).
                    let q = Quat::new(c[1], c[2], c[3], c[0]);
                    if !(q.x.is_finite() && q.y.is_finite() && q.z.is_finite() && q.w.is_finite()) {
                        return Err(self.non_finite("orientation", at, self.segment_label(s)));
                    }
                    let norm = q.norm();
                    if (norm - 1.0).abs() > self.opts.quaternion_tolerance {
                        return Err(MocapError::NonUnitQuaternion {
                            file: self.file.clone(),
                            at: at.loc(),
                            segment: self.segment_label(s),
                            norm,
                        });
                    }
                    frame.orientation.push(if (norm - 1.0).abs() > 1e-15 {
                        q.normalized()
                    } else {
                        q
                    });
                }
            }
            Tag::Position => {
                let mut v = std::mem::take(&mut frame.position);
                let r = self.store_vec3s(t, &mut v, n, at);
                frame.position = v;
                r?;
            }
            Tag::Velocity => {
                let mut v = frame.velocity.take().unwrap_or_default();
                self.store_vec3s(t, &mut v, n, at)?;
                frame.velocity = Some(v);
            }
            Tag::Acceleration => {
                let mut v = frame.acceleration.take().unwrap_or_default();
                self.store_vec3s(t, &mut v, n, at)?;
                frame.acceleration = Some(v);
            }
            Tag::AngularVelocity => {
                let mut v = frame.angular_velocity.take().unwrap_or_default();
                self.store_vec3s(t, &mut v, n, at)?;
                frame.angular_velocity = Some(v);
            }
            Tag::AngularAcceleration => {
                let mut v = frame.angular_acceleration.take().unwrap_or_default();
                self.store_vec3s(t, &mut v, n, at)?;
                frame.angular_acceleration = Some(v);
            }
            Tag::FootContacts => {
                let defs = self.header.subject.foot_contacts.len();
                if defs > 0 {
                    self.expect_count("footContacts", at, defs)?;
                }
                let mut v = frame.foot_contacts.take().unwrap_or_default();
                v.clear();
                for &x in &self.nums {
                    if !x.is_finite() {
                        return Err(self.non_finite("footContacts", at, "-".to_string()));
                    }
                    v.push(x != 0.0);
                }
                frame.foot_contacts = Some(v);
            }
            Tag::JointAngle => {
                let mut v = frame.joint_angle_deg.take().unwrap_or_default();
                self.store_angles(t, &mut v, at)?;
                frame.joint_angle_deg = Some(v);
            }
            Tag::JointAngleXzy => {
                let mut v = frame.joint_angle_xzy_deg.take().unwrap_or_default();
                self.store_angles(t, &mut v, at)?;
                frame.joint_angle_xzy_deg = Some(v);
            }
            Tag::CenterOfMass => {
                // 3 values (position), or 9 in newer MVN versions (position, velocity, acceleration).
                if self.nums.len() != 3 && self.nums.len() != 9 {
                    self.expect_count("centerOfMass", at, 3)?;
                }
                let v = Vec3::new(self.nums[0], self.nums[1], self.nums[2]);
                if !v.is_finite() {
                    return Err(self.non_finite("centerOfMass", at, "-".to_string()));
                }
                frame.center_of_mass = Some(v);
            }
            _ => {}
        }
        Ok(())
    }
}

impl<R: BufRead> Iterator for MvnxReader<R> {
    type Item = Result<Frame, MocapError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_frame().transpose()
    }
}

/// `10^k` for `k = 0..=22`, all exact in `f64`.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18,
    1e19, 1e20, 1e21, 1e22,
];

/// Parses a number exactly as `str::parse::<f64>` does (correctly rounded).
///
/// Fast path (Clinger): a plain decimal `[-+]digits[.digits]` whose digits form an integer `m < 2^53` with at
/// most 22 decimals is `m / 10^k`, one correctly rounded division of two exact values. MVN's fixed 6-decimal
/// values always take it; anything else (exponents, long mantissas, `NaN`) goes to the standard parser.
pub(crate) fn parse_f64(tok: &[u8]) -> Option<f64> {
    fast_f64(tok).or_else(|| std::str::from_utf8(tok).ok()?.parse::<f64>().ok())
}

/// The fast path of [`parse_f64`], `None` when it does not apply.
fn fast_f64(tok: &[u8]) -> Option<f64> {
    let (neg, body) = match tok.first() {
        Some(b'-') => (true, &tok[1..]),
        Some(b'+') => (false, &tok[1..]),
        _ => (false, tok),
    };
    let mut mant: u64 = 0;
    let mut frac: usize = 0;
    let mut dot = false;
    let mut digits = false;
    let mut fast = !body.is_empty();
    for &c in body {
        match c {
            b'0'..=b'9' => {
                if mant >= (1u64 << 53) {
                    fast = false;
                    break;
                }
                mant = mant * 10 + u64::from(c - b'0');
                digits = true;
                frac += usize::from(dot);
            }
            b'.' if !dot => dot = true,
            _ => {
                fast = false;
                break;
            }
        }
    }
    if fast && digits && mant < (1u64 << 53) && frac < POW10.len() {
        let v = mant as f64 / POW10[frac];
        return Some(if neg { -v } else { v });
    }
    None
}

fn note_tag(t: Tag, s: &BytesStart<'_>, other: &mut String) {
    if t == Tag::Other {
        other.clear();
        other.push_str(&String::from_utf8_lossy(s.local_name().as_ref()));
    }
}

fn collect_attributes(s: &BytesStart<'_>, out: &mut Vec<(String, String)>) -> Result<(), String> {
    out.clear();
    for a in s.attributes() {
        let a = a.map_err(|e| e.to_string())?;
        let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
        let value = a.unescape_value().map_err(|e| e.to_string())?.into_owned();
        out.push((key, value));
    }
    Ok(())
}

/// Reads a whole MVNX file (v3 or v4) into a [`Clip`].
pub fn read_clip(path: impl AsRef<Path>) -> Result<Clip, MocapError> {
    MvnxReader::open(path)?.into_clip()
}

/// Reads a whole MVNX document from `reader` into a [`Clip`]; `name` is used in error messages.
pub fn read_clip_from<R: BufRead>(reader: R, name: impl Into<PathBuf>) -> Result<Clip, MocapError> {
    MvnxReader::new(reader, name)?.into_clip()
}

#[cfg(test)]
mod tests {
    use super::{fast_f64, parse_f64};

    #[test]
    fn mvn_numbers_take_the_fast_path() {
        for s in ["0.123456", "-0.000001", "1", "-12.5", "0.70710678118654"] {
            assert!(fast_f64(s.as_bytes()).is_some(), "{s}");
        }
        for s in ["1e5", "NaN", "12345678901234567890", "0.12345678901234567"] {
            assert!(fast_f64(s.as_bytes()).is_none(), "{s}");
        }
    }

    #[test]
    fn fast_float_parsing_is_exact() {
        let cases = [
            "0",
            "-0.000000",
            "1",
            "1.",
            ".5",
            "-0.123456",
            "0.999999",
            "123456.789012",
            "3.141592653589793",
            "0.1",
            "-2.2250738585072014e-308",
            "1e-7",
            "6.02214076e23",
            "+4.5",
            "9007199254740993",
            "0.30000000000000004",
            "12345678901234567890",
            "1.7976931348623157e308",
            "NaN",
            "inf",
            "-.",
            "",
            "-",
            "1.2.3",
            "0x10",
            "1e",
            "٣",
        ];
        for c in cases {
            let std = c.parse::<f64>().ok();
            let ours = parse_f64(c.as_bytes());
            match (std, ours) {
                (Some(a), Some(b)) if a.is_nan() => assert!(b.is_nan(), "{c}"),
                (a, b) => assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{c}"),
            }
        }
        // Shortest round-trip text of many values parses back to the same bits.
        let mut x = 0.123_f64;
        for i in 0..20_000 {
            x = (x * 1.618_033_988_749_895 + 0.1).fract()
                * if i % 3 == 0 { -1.0 } else { 1.0 }
                * 10f64.powi(i % 9 - 4);
            for s in [format!("{x:?}"), format!("{x:.6}"), format!("{x:.3}")] {
                assert_eq!(
                    parse_f64(s.as_bytes()).map(f64::to_bits),
                    s.parse::<f64>().ok().map(f64::to_bits),
                    "{s}"
                );
            }
        }
    }
}
