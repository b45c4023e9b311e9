//! `cargo xtask replay-check DIR`: opens `DIR/replay.html` in headless Chromium and checks it against the
//! logs beside it.
//!
//! Chromium is driven through its DevTools protocol over `--remote-debugging-pipe` (file descriptors 3 and
//! 4, set up by `sh`: no WebSocket, no driver to install). The check fails when:
//! - the page reports an error or an exception, or the browser's console gets an error (warnings are
//!   counted and listed, not fatal);
//! - `window.mrqpReplay.ready` does not resolve in time;
//! - at chosen times (the grasp, the human's largest lean, the end, and between), for every run of the page
//!   whose log is in `DIR`, a drawn link is farther than the tolerance from the forward kinematics of the
//!   configuration `log.csv` holds for that tick (the robot from the URDF the page carries, the human from
//!   the URDF of its generated model the page carries), the pole from the log's `pole_*` columns, a CoM
//!   marker from the log's `*_com_*` columns, or a force arrow from the log's contact wrench; or, in the
//!   main run, a collision mesh from the forward kinematics of its frame and its placement in that frame;
//! - a screenshot (grasp, largest lean, end; the paper's view) is blank: fewer than 2 % of the 3D view's
//!   pixels differ from the background or fewer than 64 distinct colours, or, at the largest lean, no red
//!   force arrow.
//!
//! It writes the screenshots (`replay-grasp.png`, `replay-lean.png`, `replay-end.png`, and
//! `replay-collision.png` with the collision geometry layer on when the page has one) and
//! `replay-check.json` (every figure measured) into `DIR` (or `--out`).

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use mrqp_dynamics::spatial::{Quat, Se3, Vec3};
use mrqp_dynamics::{
    Data, FrameKind, Model, RootJoint, forward_kinematics, frame_placement, update_frame_placements,
};
use serde_json::{Value, json};

/// Tolerances of the pose comparison: position (m), rotation (rad), force (N).
pub const POSITION_TOL_M: f64 = 2e-4;
/// Rotation tolerance (rad).
pub const ROTATION_TOL_RAD: f64 = 2e-3;
/// Force tolerance (N).
pub const FORCE_TOL_N: f64 = 0.05;

/// The check's viewport (CSS px).
const VIEWPORT: (u32, u32) = (1400, 860);

/// The smaller viewports (CSS px) the frame rate is measured in after the full one (0.5× and 0.25× the
/// check's 1400 × 860 on each side).
const FPS_VIEWPORTS: [(u32, u32); 2] = [(700, 430), (350, 215)];

/// What costs the frames: the page's frame rate at the check's viewport with one thing changed each
/// (`measureFps`'s options): the resolution scale, the shadow map's side (0: no shadows), the shapes'
/// coarse geometry, parts of the scene left out.
const FPS_COSTS: [(&str, &str); 11] = [
    ("scale 0.75", "{scale: 0.75}"),
    ("scale 0.5", "{scale: 0.5}"),
    ("scale 0.25", "{scale: 0.25}"),
    ("shadow map 1024", "{shadow: 1024}"),
    ("no shadows", "{shadow: 0}"),
    ("coarse human", "{detail: 'low'}"),
    (
        "scale 0.35, no shadows, coarse human",
        "{scale: 0.35, shadow: 0, detail: 'low'}",
    ),
    ("no robot", "{hide: ['robot']}"),
    ("no human", "{hide: ['human']}"),
    ("no floor, pole, arrows, markers", "{hide: ['rest']}"),
    ("robot only", "{hide: ['human', 'rest']}"),
];

/// Seconds the page plays with auto quality before its frame rate is measured (its first windows step
/// down from full quality; then it tries the level above now and then).
const AUTO_SETTLE_S: f64 = 12.0;

/// Options of the check.
#[derive(Clone, Debug)]
pub struct Options {
    /// The run folder (`replay.html`, `log.csv`, ...).
    pub dir: PathBuf,
    /// Where the screenshots and `replay-check.json` go (default: `dir`).
    pub out: Option<PathBuf>,
    /// The Chromium binary (default: `$MRQP_CHROMIUM`, else `chromium`, `chromium-browser`, `google-chrome`
    /// on the PATH).
    pub chromium: Option<PathBuf>,
    /// Seconds allowed for the page to get ready, and for each step.
    pub timeout_s: f64,
    /// Seconds of playback to measure the frame rate over (0: not measured).
    pub fps_seconds: f64,
}

impl Options {
    /// Defaults for a run folder.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Options {
            dir: dir.into(),
            out: None,
            chromium: None,
            timeout_s: 120.0,
            fps_seconds: 2.0,
        }
    }
}

/// What the check measured.
#[derive(Debug, Default)]
pub struct Report {
    /// Failures, in words (empty: the check passed).
    pub failures: Vec<String>,
    /// Console warnings of the page.
    pub warnings: Vec<String>,
    /// Seconds until `ready`.
    pub load_s: f64,
    /// Frames per second while playing (headless, software rendering).
    pub fps: f64,
    /// Mean time a played frame spends in the page's script, 3D render aside (ms).
    pub frame_update_ms: f64,
    /// The same browser's frame rate in the same run with the shadow map not redrawn (`shadow-kept`), the 3D
    /// scene hidden (`empty`) and nothing drawn to the canvas (`no-webgl`), frames/s.
    pub fps_baselines: Vec<(String, f64)>,
    /// The frame rate with one thing changed each ([`FPS_COSTS`]), frames/s.
    pub fps_costs: Vec<(String, f64)>,
    /// The frame rate without multisampling (the page reloaded with `?antialias=0`), frames/s.
    pub fps_no_msaa: f64,
    /// The frame rate with auto quality, after [`AUTO_SETTLE_S`] of playing, frames/s.
    pub fps_auto: f64,
    /// The resolution scale auto quality drew at at the end of its measurement (1: full).
    pub auto_scale: f64,
    /// The shadow map's side (texels) auto quality drew with at the end (0: no shadows).
    pub auto_shadow: f64,
    /// How often auto quality changed its level during its measurement.
    pub auto_level_changes: u64,
    /// Largest position error of a drawn link (m), rotation error (rad), force error (N).
    pub max_position_error_m: f64,
    /// Largest rotation error (rad).
    pub max_rotation_error_rad: f64,
    /// Largest force error (N).
    pub max_force_error_n: f64,
    /// Poses compared.
    pub poses_checked: usize,
    /// Collision meshes compared with the forward kinematics of their frames (at the checked times).
    pub collision_checked: usize,
    /// Drawn STL meshes compared with their files in the model cache (key, vertex count, box in the link).
    pub meshes_checked: usize,
    /// Screenshots written.
    pub screenshots: Vec<PathBuf>,
    /// The page's size (bytes).
    pub page_bytes: u64,
    /// Wall time of the whole check (s).
    pub wall_s: f64,
}

/// `None` when the page's quality state (`mrqpReplay.quality()`) is full quality: level 0, resolution scale
/// 1, the full shadow map (2048 texels), the shapes' fine geometry, and a drawing buffer of the canvas's CSS
/// size (px) times the pixel ratio (within a pixel); else what differs, in words. Screenshots are taken at
/// full quality only.
pub fn not_full_quality(q: &Value) -> Option<String> {
    let num = |k: &str| q[k].as_f64().unwrap_or(f64::NAN);
    let pair = |k: &str| {
        let v = as_f64s(&q[k]).unwrap_or_default();
        (
            v.first().copied().unwrap_or(f64::NAN),
            v.get(1).copied().unwrap_or(f64::NAN),
        )
    };
    let (cw, ch) = pair("canvas");
    let (sw, sh) = pair("css");
    let pr = num("pixel_ratio");
    let buffer_ok = (cw - (sw * pr).floor()).abs() <= 1.0 && (ch - (sh * pr).floor()).abs() <= 1.0;
    let fine = q["detail"] == "high";
    if num("level") == 0.0 && num("scale") == 1.0 && num("shadow") == 2048.0 && fine && buffer_ok {
        None
    } else {
        Some(format!(
            "the page is not at full quality: level {}, resolution scale {}, shadow map {}, detail {}, \
             drawing buffer {cw} x {ch} px for a canvas of {sw} x {sh} px at pixel ratio {pr}",
            q["level"], q["scale"], q["shadow"], q["detail"]
        ))
    }
}

// ---------------------------------------------------------------------------------------------------------
// Chromium over the DevTools pipe

struct Browser {
    child: Child,
    tx: ChildStdin,
    rx: Receiver<Value>,
    next_id: u64,
    session: Option<String>,
    events: Vec<Value>,
    timeout: Duration,
    profile: PathBuf,
}

fn find_chromium(explicit: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = explicit {
        return Ok(p.to_path_buf());
    }
    if let Some(p) = std::env::var_os("MRQP_CHROMIUM").filter(|p| !p.is_empty()) {
        return Ok(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for name in [
        "chromium",
        "chromium-browser",
        "google-chrome",
        "google-chrome-stable",
    ] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Ok(p);
            }
        }
    }
    bail!(
        "no Chromium found (looked for chromium, chromium-browser, google-chrome on the PATH); install Debian's \
         `chromium` package (apt-get install chromium) or set MRQP_CHROMIUM"
    )
}

impl Browser {
    fn launch(chromium: &Path, timeout: Duration) -> Result<Browser> {
        // A fresh profile per launch (removed when the browser is dropped).
        static LAUNCHES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = LAUNCHES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let profile = std::env::temp_dir().join(format!("mrqp-chromium-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&profile).with_context(|| format!("creating {}", profile.display()))?;
        let mut cmd = Command::new("sh");
        // fd 3: what Chromium reads (our pipe into its stdin); fd 4: what it writes (its stdout pipe).
        cmd.arg("-c")
            .arg(r#"exec "$0" "$@" 3<&0 4>&1 0</dev/null 1>/dev/null"#)
            .arg(chromium)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--disable-quic",
                "--no-first-run",
                "--no-default-browser-check",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--mute-audio",
                "--hide-scrollbars",
                "--remote-debugging-pipe",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null());
        let mut child = cmd
            .spawn()
            .with_context(|| format!("starting {}", chromium.display()))?;
        let tx = child.stdin.take().context("Chromium's input pipe")?;
        let out = child.stdout.take().context("Chromium's output pipe")?;
        let (send, rx) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(out);
            loop {
                let mut buf = Vec::new();
                match r.read_until(0, &mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(_) => {
                        if buf.last() == Some(&0) {
                            buf.pop();
                        }
                        if let Ok(v) = serde_json::from_slice::<Value>(&buf)
                            && send.send(v).is_err()
                        {
                            break;
                        }
                    }
                }
            }
        });
        Ok(Browser {
            child,
            tx,
            rx,
            next_id: 0,
            session: None,
            events: Vec::new(),
            timeout,
            profile,
        })
    }

    fn send(&mut self, method: &str, params: Value, session: bool) -> Result<u64> {
        self.next_id += 1;
        let mut msg = json!({"id": self.next_id, "method": method, "params": params});
        if session && let Some(s) = &self.session {
            msg["sessionId"] = json!(s);
        }
        let mut bytes = serde_json::to_vec(&msg)?;
        bytes.push(0);
        self.tx
            .write_all(&bytes)
            .and_then(|_| self.tx.flush())
            .with_context(|| format!("sending {method} to Chromium (did it exit?)"))?;
        Ok(self.next_id)
    }

    fn wait_for(&mut self, pred: impl Fn(&Value) -> bool, what: &str, timeout: Duration) -> Result<Value> {
        let end = Instant::now() + timeout;
        loop {
            let left = end.saturating_duration_since(Instant::now());
            match self.rx.recv_timeout(left) {
                Ok(v) => {
                    if pred(&v) {
                        return Ok(v);
                    }
                    if v.get("method").is_some() {
                        self.events.push(v);
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    bail!("Chromium: no {what} within {:.0} s", timeout.as_secs_f64())
                }
                Err(RecvTimeoutError::Disconnected) => bail!("Chromium exited while waiting for {what}"),
            }
        }
    }

    fn call(&mut self, method: &str, params: Value) -> Result<Value> {
        let id = self.send(method, params, true)?;
        let v = self.wait_for(|v| v["id"] == json!(id), method, self.timeout)?;
        if let Some(e) = v.get("error") {
            bail!("Chromium: {method} failed: {e}");
        }
        Ok(v["result"].clone())
    }

    /// Evaluates `expr` in the page (awaiting a promise); returns its JSON value.
    fn eval(&mut self, expr: &str) -> Result<Value> {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expr, "awaitPromise": true, "returnByValue": true}),
        )?;
        if let Some(ex) = r.get("exceptionDetails") {
            let text = ex["exception"]["description"]
                .as_str()
                .or(ex["text"].as_str())
                .unwrap_or("?")
                .to_string();
            bail!(
                "the page threw while evaluating `{}`: {text}",
                expr.chars().take(60).collect::<String>()
            );
        }
        Ok(r["result"]["value"].clone())
    }

    /// A JSON value computed in the page by `expr` (which must give a string of JSON).
    fn eval_json(&mut self, expr: &str) -> Result<Value> {
        let s = self.eval(&format!("Promise.resolve({expr}).then(v => JSON.stringify(v))"))?;
        let s = s.as_str().context("the page returned no JSON")?;
        serde_json::from_str(s).context("the page's JSON")
    }

    fn open(&mut self, url: &str, width: u32, height: u32) -> Result<()> {
        let id = self.send("Target.createTarget", json!({"url": "about:blank"}), false)?;
        let v = self.wait_for(|v| v["id"] == json!(id), "a new tab", self.timeout)?;
        let target = v["result"]["targetId"].clone();
        let id = self.send(
            "Target.attachToTarget",
            json!({"targetId": target, "flatten": true}),
            false,
        )?;
        let v = self.wait_for(|v| v["id"] == json!(id), "the tab's session", self.timeout)?;
        self.session = v["result"]["sessionId"].as_str().map(str::to_string);
        for d in ["Page.enable", "Runtime.enable", "Log.enable"] {
            self.call(d, json!({}))?;
        }
        self.call(
            "Emulation.setDeviceMetricsOverride",
            json!({"width": width, "height": height, "deviceScaleFactor": 1, "mobile": false}),
        )?;
        self.call("Page.navigate", json!({"url": url}))?;
        let t = self.timeout;
        self.wait_for(|v| v["method"] == "Page.loadEventFired", "page load", t)?;
        Ok(())
    }

    /// Sets the page to full quality (`mrqpReplay.setQuality('full')`) and returns a failure, in words, when
    /// it does not then draw at it ([`not_full_quality`]).
    fn full_quality(&mut self) -> Result<Option<String>> {
        let q = self.eval_json("mrqpReplay.setQuality('full')")?;
        Ok(not_full_quality(&q))
    }

    fn screenshot(&mut self) -> Result<Vec<u8>> {
        let r = self.call("Page.captureScreenshot", json!({"format": "png"}))?;
        base64_decode(r["data"].as_str().context("no screenshot data")?).context("screenshot base64")
    }

    /// Console errors, exceptions and warnings seen so far.
    fn console(&mut self) -> (Vec<String>, Vec<String>) {
        while let Ok(v) = self.rx.try_recv() {
            if v.get("method").is_some() {
                self.events.push(v);
            }
        }
        let (mut errors, mut warnings) = (Vec::new(), Vec::new());
        for e in &self.events {
            let p = &e["params"];
            match e["method"].as_str().unwrap_or("") {
                "Runtime.exceptionThrown" => errors.push(format!(
                    "exception: {}",
                    p["exceptionDetails"]["exception"]["description"]
                        .as_str()
                        .or(p["exceptionDetails"]["text"].as_str())
                        .unwrap_or("?")
                )),
                "Runtime.consoleAPICalled" => {
                    let text: Vec<String> = p["args"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .map(|a| {
                            a["value"]
                                .as_str()
                                .map_or_else(|| a["description"].to_string(), str::to_string)
                        })
                        .collect();
                    match p["type"].as_str().unwrap_or("") {
                        "error" | "assert" => errors.push(format!("console.error: {}", text.join(" "))),
                        "warning" => warnings.push(format!("console.warn: {}", text.join(" "))),
                        _ => {}
                    }
                }
                "Log.entryAdded" => {
                    let text = format!(
                        "{}: {}",
                        p["entry"]["source"].as_str().unwrap_or("?"),
                        p["entry"]["text"].as_str().unwrap_or("")
                    );
                    match p["entry"]["level"].as_str().unwrap_or("") {
                        "error" => errors.push(text),
                        "warning" => warnings.push(text),
                        _ => {}
                    }
                }
                _ => {}
            }
        }
        (errors, warnings)
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.send("Browser.close", json!({}), false);
        let end = Instant::now() + Duration::from_secs(3);
        let mut exited = false;
        while Instant::now() < end {
            if let Ok(Some(_)) = self.child.try_wait() {
                exited = true;
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        if !exited {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

// ---------------------------------------------------------------------------------------------------------
// The page's files and the logs

/// Standard base64 (padding and ASCII whitespace allowed); `None` for another character.
pub fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for b in text.bytes() {
        let v = match b {
            b'A'..=b'Z' => b - b'A',
            b'a'..=b'z' => b - b'a' + 26,
            b'0'..=b'9' => b - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            b'=' | b' ' | b'\n' | b'\r' | b'\t' => continue,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// The inlined files of a page: name → (bytes, inflated).
fn page_assets(html: &str) -> Result<BTreeMap<String, Vec<u8>>> {
    let mut out = BTreeMap::new();
    for part in html
        .split("<script type=\"application/octet-stream\" data-asset=\"")
        .skip(1)
    {
        let name = part.split('"').next().unwrap_or("").to_string();
        let head_end = part.find('>').context("an asset tag without end")?;
        let head = &part[..head_end];
        let body = &part[head_end + 1..part.find("</script>").context("an asset without </script>")?];
        let raw = base64_decode(body).with_context(|| format!("asset {name}: not base64"))?;
        let bytes = if head.contains("data-gzip=\"true\"") {
            let mut v = Vec::new();
            flate2::read::GzDecoder::new(raw.as_slice())
                .read_to_end(&mut v)
                .with_context(|| format!("asset {name}: not gzip"))?;
            v
        } else {
            raw
        };
        out.insert(name, bytes);
    }
    Ok(out)
}

fn page_meta(html: &str) -> Result<Value> {
    let start = html
        .find("<script type=\"application/json\" id=\"mrqp-meta\">")
        .context("the page has no mrqp-meta block: not a replay written by mrqp-replay")?;
    let rest = &html[start..];
    let body =
        &rest[rest.find('>').unwrap_or(0) + 1..rest.find("</script>").context("mrqp-meta not closed")?];
    serde_json::from_str(body).context("the page's mrqp-meta is not JSON")
}

/// A log read for checking: complete lines only, rows with the header's cell count.
struct Columns {
    index: BTreeMap<String, usize>,
    rows: Vec<Vec<f64>>,
}

impl Columns {
    fn read(path: &Path) -> Result<Columns> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut lines: Vec<&str> = text.split('\n').collect();
        // The last piece is empty for a complete file, a partial line otherwise: left out either way.
        lines.pop();
        let header: Vec<&str> = lines
            .first()
            .context("the log has no header")?
            .split(',')
            .collect();
        let index = header
            .iter()
            .enumerate()
            .map(|(i, h)| (h.trim().to_string(), i))
            .collect();
        let rows = lines[1..]
            .iter()
            .map(|l| {
                l.split(',')
                    .map(|c| c.parse::<f64>().unwrap_or(f64::NAN))
                    .collect::<Vec<f64>>()
            })
            .filter(|r| r.len() == header.len())
            .collect();
        Ok(Columns { index, rows })
    }
    fn get(&self, row: usize, name: &str) -> Option<f64> {
        self.index
            .get(name)
            .and_then(|&i| self.rows.get(row).map(|r| r[i]))
    }
    fn row_at(&self, t: f64) -> Option<usize> {
        let i = *self.index.get("time_s")?;
        self.rows
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1[i] - t).abs().total_cmp(&(b.1[i] - t).abs()))
            .filter(|(_, r)| (r[i] - t).abs() < 1e-5)
            .map(|(k, _)| k)
    }
    /// The values of the columns `names` at `row`, if all are present.
    fn q(&self, row: usize, names: &[String]) -> Option<Vec<f64>> {
        names.iter().map(|n| self.get(row, n)).collect()
    }
}

fn rot_error(a: &[f64], b: &[f64]) -> f64 {
    let d = (a[3] * b[3] + a[4] * b[4] + a[5] * b[5] + a[6] * b[6])
        .abs()
        .min(1.0);
    2.0 * d.acos()
}

fn pos_error(a: &[f64], b: &[f64]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// `[x, y, z, qx, qy, qz, qw]` as a placement.
fn se3(v: &Value) -> Option<Se3> {
    let p = as_f64s(v).filter(|p| p.len() == 7)?;
    Some(Se3::from_quat(
        &Quat::from_xyzw(&p[3..7]),
        Vec3::new(p[0], p[1], p[2]),
    ))
}

fn as_f64s(v: &Value) -> Option<Vec<f64>> {
    v.as_array()?.iter().map(Value::as_f64).collect()
}

/// The 3D view's share of non-background pixels, its distinct colours (quantised to 5 bits a channel), and
/// its red (force arrow) pixels, in the rectangle `(x, y, w, h)` of a PNG screenshot.
pub fn pixel_stats(png_bytes: &[u8], rect: (u32, u32, u32, u32)) -> Result<(f64, usize, usize)> {
    let dec = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut reader = dec.read_info().context("screenshot PNG")?;
    let mut buf = vec![0u8; reader.output_buffer_size().context("screenshot size")?];
    let info = reader.next_frame(&mut buf).context("screenshot pixels")?;
    let ch = match info.color_type {
        png::ColorType::Rgba => 4,
        png::ColorType::Rgb => 3,
        c => bail!("screenshot colour type {c:?}"),
    };
    let (x0, y0) = (rect.0.min(info.width), rect.1.min(info.height));
    let (x1, y1) = (
        (rect.0 + rect.2).min(info.width),
        (rect.1 + rect.3).min(info.height),
    );
    let mut colours = std::collections::HashSet::new();
    let (mut n, mut other, mut red) = (0usize, 0usize, 0usize);
    for y in y0..y1 {
        for x in x0..x1 {
            let i = (y as usize * info.width as usize + x as usize) * ch;
            let (r, g, b) = (buf[i], buf[i + 1], buf[i + 2]);
            n += 1;
            if r < 245 || g < 245 || b < 245 {
                other += 1;
            }
            if r > 140 && g < 90 && b < 90 && r as i32 - g as i32 > 80 {
                red += 1;
            }
            colours.insert((r >> 3, g >> 3, b >> 3));
        }
    }
    Ok((other as f64 / n.max(1) as f64, colours.len(), red))
}

// ---------------------------------------------------------------------------------------------------------
// The check

struct Kin {
    model: Model,
    data: Data,
}

impl Kin {
    fn from_urdf(text: &str) -> Result<Kin> {
        let spec = mrqp_urdf::parse_str(text, RootJoint::FreeFlyer)
            .context("the page's URDF")?
            .spec;
        let model = Model::compile(&spec).context("compiling the page's URDF")?;
        let data = Data::new(&model);
        Ok(Kin { model, data })
    }
    /// The forward kinematics and frame placements at `q`, for [`Kin::frame`].
    fn at(&mut self, q: &[f64]) -> Result<()> {
        forward_kinematics(&self.model, &mut self.data, q)?;
        update_frame_placements(&self.model, &mut self.data);
        Ok(())
    }
    /// The world placement of the frame named `frame` (any kind) at the last [`Kin::at`].
    fn frame(&self, frame: &str) -> Option<Se3> {
        (self.model.frame_id(frame)).and_then(|f| frame_placement(&self.model, &self.data, f).ok())
    }
    fn poses(&mut self, q: &[f64], links: &[String]) -> Result<Vec<Option<[f64; 7]>>> {
        forward_kinematics(&self.model, &mut self.data, q)?;
        update_frame_placements(&self.model, &mut self.data);
        Ok(links
            .iter()
            .map(|l| {
                let f = self.model.frame_id_of_kind(l, FrameKind::Body)?;
                let x = frame_placement(&self.model, &self.data, f).ok()?;
                let r = Quat::from_rotation(&x.rotation);
                let p: Vec3 = x.translation;
                Some([p.x, p.y, p.z, r.x, r.y, r.z, r.w])
            })
            .collect())
    }
}

/// Compares what the page draws at its current time with the logs; returns the failures.
fn compare(
    b: &mut Browser,
    meta: &Value,
    kins: &mut BTreeMap<String, Kin>,
    logs: &BTreeMap<usize, Columns>,
    t: f64,
    report: &mut Report,
) -> Result<Vec<String>> {
    let mut fails = Vec::new();
    let poses = b.eval_json("mrqpReplay.drawnPoses()")?;
    let arrows = b.eval_json("mrqpReplay.drawnArrows()")?;
    let models = meta["models"].as_array().cloned().unwrap_or_default();
    let robot = models
        .first()
        .and_then(|m| m["name"].as_str())
        .unwrap_or("")
        .to_string();
    for (i, run) in meta["runs"].as_array().into_iter().flatten().enumerate() {
        let Some(log) = logs.get(&i) else { continue };
        if !poses[i]["visible"].as_bool().unwrap_or(false) {
            continue;
        }
        let label = run["label"].as_str().unwrap_or("?");
        let times = b.eval_json(&format!("mrqpReplay.frameTimes({i})"))?;
        let times = as_f64s(&times).unwrap_or_default();
        let Some(&tf) = times.iter().rfind(|x| **x <= t + 1e-9) else {
            continue;
        };
        let Some(row) = log.row_at(tf) else {
            fails.push(format!(
                "{label}: the page shows t = {tf:.6} s, which is not a tick of {}",
                run["log"]
            ));
            continue;
        };
        for e in run["entities"].as_array().into_iter().flatten() {
            let name = e["name"].as_str().unwrap_or("");
            let model_name = e["model"].as_str().unwrap_or("");
            let m = models
                .iter()
                .find(|m| m["name"] == model_name)
                .cloned()
                .unwrap_or(Value::Null);
            let links: Vec<String> = m["links"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(|l| l.as_str().map(str::to_string))
                .collect();
            let drawn = &poses[i]["entities"][name]["links"];
            // The expected poses: FK of the logged q, or the pole's own columns.
            let expected: Vec<Option<[f64; 7]>> = if m["look"] == "cylinder" {
                // A rigid body's free-flyer columns (`state_columns`: `<name>_q_base_x`, ...).
                let cols = ["x", "y", "z", "qx", "qy", "qz", "qw"].map(|c| format!("{name}_q_base_{c}"));
                let q = log.q(row, &cols);
                links
                    .iter()
                    .map(|_| q.as_ref().map(|q| [q[0], q[1], q[2], q[3], q[4], q[5], q[6]]))
                    .collect()
            } else {
                let Some(k) = kins.get_mut(model_name) else {
                    continue;
                };
                let cols = &mrqp_scenario::report::state_columns(name, &k.model)[..k.model.nq];
                let Some(q) = log.q(row, cols) else {
                    continue;
                };
                if !q.iter().all(|x| x.is_finite()) {
                    continue;
                }
                k.poses(&q, &links)?
            };
            for (l, want) in links.iter().zip(&expected) {
                let got = as_f64s(&drawn[l]);
                match (want, got) {
                    (Some(w), Some(g)) if g.len() == 7 => {
                        let (dp, dr) = (pos_error(w, &g), rot_error(w, &g));
                        report.poses_checked += 1;
                        report.max_position_error_m = report.max_position_error_m.max(dp);
                        report.max_rotation_error_rad = report.max_rotation_error_rad.max(dr);
                        if dp > POSITION_TOL_M || dr > ROTATION_TOL_RAD {
                            fails.push(format!(
                                "{label}: {name} link {l} at t = {tf:.3} s is drawn {dp:.4} m and {:.4} rad from \
                                 the pose of {} (tick {})",
                                dr,
                                run["log"].as_str().unwrap_or("the log"),
                                row
                            ));
                        }
                    }
                    (Some(_), _) => {
                        fails.push(format!("{label}: {name} link {l} at t = {tf:.3} s is not drawn"))
                    }
                    (None, _) => {}
                }
            }
            // Independent log columns: the pole's centre, the CoMs.
            if m["look"] == "cylinder"
                && let (Some(g), Some(px)) = (as_f64s(&drawn[&links[0]]), log.get(row, "pole_x_m"))
            {
                let w = [
                    px,
                    log.get(row, "pole_y_m").unwrap_or(f64::NAN),
                    log.get(row, "pole_z_m").unwrap_or(f64::NAN),
                ];
                let d = pos_error(&w, &g);
                report.max_position_error_m = report.max_position_error_m.max(d);
                if d.is_nan() || d > POSITION_TOL_M {
                    fails.push(format!(
                        "{label}: the pole at t = {tf:.3} s is drawn {d:.4} m from pole_x/y/z_m"
                    ));
                }
            }
            let com_prefix = if name == robot { "robot_com" } else { "human_com" };
            if let Some(g) = as_f64s(&poses[i]["entities"][name]["com"])
                && let Some(w) = ["x", "y", "z"]
                    .iter()
                    .map(|a| log.get(row, &format!("{com_prefix}_{a}_m")))
                    .collect::<Option<Vec<f64>>>()
            {
                let d = pos_error(&w, &g);
                report.max_position_error_m = report.max_position_error_m.max(d);
                if d.is_nan() || d > POSITION_TOL_M {
                    fails.push(format!(
                        "{label}: the {name} CoM marker at t = {tf:.3} s is {d:.4} m from {com_prefix}_*"
                    ));
                }
            }
        }
        // The main run's collision meshes: each placed by the forward kinematics of its own frame and the
        // page's frame_from_mesh (independent of the link the page hangs it on).
        if i == 0 {
            let drawn = b.eval_json("mrqpReplay.drawnCollision()")?;
            for c in drawn.as_array().into_iter().flatten() {
                let (entity, frame) = (
                    c["entity"].as_str().unwrap_or(""),
                    c["frame"].as_str().unwrap_or(""),
                );
                let what = format!("{label}: collision shape {} ({entity}, {frame})", c["name"]);
                let model_name = (run["entities"].as_array().into_iter().flatten())
                    .find(|e| e["name"] == entity)
                    .and_then(|e| e["model"].as_str())
                    .unwrap_or("");
                let Some(k) = kins.get_mut(model_name) else {
                    fails.push(format!("{what}: its entity has no model in the page"));
                    continue;
                };
                let cols = &mrqp_scenario::report::state_columns(entity, &k.model)[..k.model.nq];
                let Some(q) = log.q(row, cols).filter(|q| q.iter().all(|x| x.is_finite())) else {
                    continue;
                };
                // The frame from the page's URDF, or (a frame the run added, e.g. a palm) from its link.
                k.at(&q)?;
                let want = k.frame(frame).or_else(|| {
                    let link = k.frame(c["link"].as_str().unwrap_or(""))?;
                    Some(link * se3(&c["link_from_frame"])?)
                });
                let (Some(want), Some(frame_from_mesh), Some(got)) = (
                    want,
                    se3(&c["frame_from_mesh"]),
                    as_f64s(&c["pose"]).filter(|x| x.len() == 7),
                ) else {
                    fails.push(format!("{what}: its frame or pose is missing"));
                    continue;
                };
                let x = want * frame_from_mesh;
                let r = Quat::from_rotation(&x.rotation);
                let w = [
                    x.translation.x,
                    x.translation.y,
                    x.translation.z,
                    r.x,
                    r.y,
                    r.z,
                    r.w,
                ];
                let (dp, dr) = (pos_error(&w, &got), rot_error(&w, &got));
                report.collision_checked += 1;
                report.max_position_error_m = report.max_position_error_m.max(dp);
                report.max_rotation_error_rad = report.max_rotation_error_rad.max(dr);
                if !(dp <= POSITION_TOL_M && dr <= ROTATION_TOL_RAD) {
                    fails.push(format!(
                        "{what} at t = {tf:.3} s is drawn {dp:.4} m, {dr:.4} rad from its frame"
                    ));
                }
            }
        }
        for a in run["arrows"].as_array().into_iter().flatten() {
            let c = a["contact"].as_str().unwrap_or("");
            let drawn = &arrows[i]["arrows"][c];
            if drawn.is_null() {
                fails.push(format!("{label}: contact {c} has no arrow in the page"));
                continue;
            }
            let Some(w) = ["fx_n", "fy_n", "fz_n", "nx_nm", "ny_nm", "nz_nm"]
                .iter()
                .map(|s| log.get(row, &format!("{c}_{s}")))
                .collect::<Option<Vec<f64>>>()
            else {
                continue;
            };
            let scale = drawn["m_per_n"].as_f64().unwrap_or(f64::NAN);
            let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            let visible = drawn["visible"].as_bool().unwrap_or(false);
            if norm * scale > 0.006 && !visible {
                fails.push(format!(
                    "{label}: contact {c} at t = {tf:.3} s carries {norm:.1} N but has no arrow"
                ));
                continue;
            }
            if !visible {
                continue;
            }
            let f = as_f64s(&drawn["force"]).unwrap_or_default();
            let df = pos_error(&w, &f);
            report.max_force_error_n = report.max_force_error_n.max(df);
            if df > FORCE_TOL_N + 1e-3 * norm {
                fails.push(format!(
                    "{label}: the arrow of {c} at t = {tf:.3} s stands for a force {df:.3} N from the log's"
                ));
            }
            if a["floor"].as_bool().unwrap_or(false) && w[2].abs() > 1e-6 {
                let p = [-w[4] / w[2], w[3] / w[2], 0.0];
                let s = as_f64s(&drawn["start"]).unwrap_or_default();
                let d = pos_error(&p, &s);
                if d > POSITION_TOL_M {
                    fails.push(format!(
                        "{label}: the arrow of {c} at t = {tf:.3} s starts {d:.4} m from the logged CoP"
                    ));
                }
            }
        }
    }
    Ok(fails)
}

// ---------------------------------------------------------------------------------------------------------
// The meshes

/// Largest difference (m) between a drawn mesh's box in its link and the box of its file's vertices
/// placed by the URDF's visual origin and scale (both from the same float32 coordinates).
pub const MESH_BOX_TOL_M: f64 = 1e-5;

/// A tag's attribute (`name="..."` or `name='...'`).
fn xml_attr<'t>(tag: &'t str, name: &str) -> Option<&'t str> {
    for q in ['"', '\''] {
        let key = format!(" {name}={q}");
        if let Some(i) = tag.find(&key) {
            let rest = &tag[i + key.len()..];
            return rest.find(q).map(|j| &rest[..j]);
        }
    }
    None
}

fn xml_numbers(s: Option<&str>, dflt: [f64; 3]) -> [f64; 3] {
    let v: Vec<f64> = s
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    if v.len() == 3 { [v[0], v[1], v[2]] } else { dflt }
}

/// One STL visual of a URDF link: its mesh key (the path below `meshes/`), origin and scale.
#[derive(Debug, Clone, PartialEq)]
struct StlVisual {
    key: String,
    xyz: [f64; 3],
    rpy: [f64; 3],
    scale: [f64; 3],
}

/// The STL visuals of every link of a URDF, in file order.
fn stl_visuals(urdf: &str) -> BTreeMap<String, Vec<StlVisual>> {
    let mut out = BTreeMap::new();
    for chunk in urdf.split("<link").skip(1) {
        let tag_end = chunk.find('>').unwrap_or(chunk.len());
        let Some(name) = xml_attr(&format!(" {}", &chunk[..tag_end]), "name").map(str::to_string) else {
            continue;
        };
        if chunk[..tag_end].ends_with('/') {
            continue;
        }
        let body = chunk.split("</link>").next().unwrap_or("");
        let mut list = Vec::new();
        for visual in body.split("<visual").skip(1) {
            let visual = visual.split("</visual>").next().unwrap_or("");
            let tag = |t: &str| {
                visual.find(&format!("<{t}")).map(|i| {
                    visual[i + t.len() + 1..]
                        .split('>')
                        .next()
                        .unwrap_or("")
                        .to_string()
                })
            };
            let Some(mesh) = tag("mesh") else { continue };
            let Some(file) = xml_attr(&mesh, "filename") else {
                continue;
            };
            let key = match file.find("/meshes/") {
                Some(i) => file[i + "/meshes/".len()..].to_string(),
                None => file.rsplit('/').next().unwrap_or(file).to_string(),
            };
            if !key.to_ascii_lowercase().ends_with(".stl") {
                continue;
            }
            let origin = tag("origin").unwrap_or_default();
            list.push(StlVisual {
                key,
                xyz: xml_numbers(xml_attr(&origin, "xyz"), [0.0; 3]),
                rpy: xml_numbers(xml_attr(&origin, "rpy"), [0.0; 3]),
                scale: xml_numbers(xml_attr(&mesh, "scale"), [1.0; 3]),
            });
        }
        if !list.is_empty() {
            out.insert(name, list);
        }
    }
    out
}

/// The vertices of a binary STL file (three per triangle, float32 as stored).
fn stl_vertices(bytes: &[u8]) -> std::result::Result<Vec<[f32; 3]>, String> {
    let n = bytes
        .get(80..84)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
        .ok_or("shorter than an STL header (84 bytes)")?;
    if bytes.len() != 84 + 50 * n {
        return Err(format!(
            "{} bytes, where a binary STL of {n} triangles has {} (an ASCII STL is not read here)",
            bytes.len(),
            84 + 50 * n
        ));
    }
    let f = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let mut v = Vec::with_capacity(3 * n);
    for t in 0..n {
        for k in 0..3 {
            let o = 84 + 50 * t + 12 + 12 * k;
            v.push([f(o), f(o + 4), f(o + 8)]);
        }
    }
    Ok(v)
}

/// The box [min, max] (m) in the link frame of a visual's vertices: `xyz + R(rpy) (scale ⊙ v)`, with the
/// URDF's `R(rpy) = Rz(yaw) Ry(pitch) Rx(roll)`.
fn visual_box(v: &StlVisual, vertices: &[[f32; 3]]) -> [f64; 6] {
    let [r, p, y] = v.rpy;
    let (sr, cr, sp, cp, sy, cy) = (r.sin(), r.cos(), p.sin(), p.cos(), y.sin(), y.cos());
    let m = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ];
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for w in vertices {
        let s = [
            f64::from(w[0]) * v.scale[0],
            f64::from(w[1]) * v.scale[1],
            f64::from(w[2]) * v.scale[2],
        ];
        for i in 0..3 {
            let x = v.xyz[i] + m[i][0] * s[0] + m[i][1] * s[1] + m[i][2] * s[2];
            b[i] = b[i].min(x);
            b[i + 3] = b[i + 3].max(x);
        }
    }
    b
}

/// Compares run 0's drawn STL meshes (`mrqpReplay.drawnMeshes`) with the URDF inside the page and the mesh
/// files in `<cache>/<model>/meshes/<key>`: every link draws its STL visuals' files, in order, each with
/// the file's vertex count and its box in the link (origin and scale applied). A mesh drawn on the wrong
/// link, or the file of another folder (a key by base name), fails.
fn compare_meshes(
    b: &mut Browser,
    meta: &Value,
    assets: &BTreeMap<String, Vec<u8>>,
    cache: &Path,
    report: &mut Report,
) -> Result<Vec<String>> {
    let mut fails = Vec::new();
    let drawn = b.eval_json("mrqpReplay.drawnMeshes(0)")?;
    let mut files: BTreeMap<PathBuf, std::result::Result<Vec<[f32; 3]>, String>> = BTreeMap::new();
    for m in meta["models"].as_array().into_iter().flatten() {
        if m["look"] != "urdf" {
            continue;
        }
        let model = m["name"].as_str().unwrap_or("");
        let Some(urdf) = m["urdf"].as_str().and_then(|u| assets.get(u)) else {
            continue;
        };
        let visuals = stl_visuals(&String::from_utf8_lossy(urdf));
        let mesh_dir = cache.join(model).join("meshes");
        // The entity of run 0 that shows this model.
        let entity = meta["runs"][0]["entities"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|e| e["model"] == m["name"])
            .and_then(|e| e["name"].as_str())
            .unwrap_or(model);
        for l in m["links"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(Value::as_str)
        {
            let want = visuals.get(l).cloned().unwrap_or_default();
            let got: Vec<&Value> = drawn[entity][l]
                .as_array()
                .into_iter()
                .flatten()
                .filter(|d| {
                    d["key"]
                        .as_str()
                        .is_some_and(|k| k.to_ascii_lowercase().ends_with(".stl"))
                })
                .collect();
            if want.len() != got.len() {
                fails.push(format!(
                    "{model} link {l}: draws {} STL meshes, its URDF visuals name {}",
                    got.len(),
                    want.len()
                ));
                continue;
            }
            for (w, g) in want.iter().zip(got) {
                let key = g["key"].as_str().unwrap_or("");
                if key != format!("mesh/{}", w.key) {
                    fails.push(format!(
                        "{model} link {l}: draws {key} where its URDF visual names meshes/{}",
                        w.key
                    ));
                    continue;
                }
                let path = mesh_dir.join(&w.key);
                let vertices = files.entry(path.clone()).or_insert_with(|| {
                    std::fs::read(&path)
                        .map_err(|e| format!("{e} (run `cargo xtask models`)"))
                        .and_then(|b| stl_vertices(&b))
                });
                let vertices = match vertices {
                    Ok(v) => v,
                    Err(e) => {
                        fails.push(format!("{model} link {l}: cannot check {}: {e}", path.display()));
                        continue;
                    }
                };
                report.meshes_checked += 1;
                let n = g["vertices"].as_u64().unwrap_or(0) as usize;
                if n != vertices.len() {
                    fails.push(format!(
                        "{model} link {l}: {key} is drawn with {n} vertices, {} has {}",
                        path.display(),
                        vertices.len()
                    ));
                    continue;
                }
                let want_box = visual_box(w, vertices);
                let got_box = as_f64s(&g["box"]).unwrap_or_default();
                let d = if got_box.len() == 6 {
                    want_box
                        .iter()
                        .zip(&got_box)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max)
                } else {
                    f64::INFINITY
                };
                if d.is_nan() || d > MESH_BOX_TOL_M {
                    fails.push(format!(
                        "{model} link {l}: {key} is drawn {d:.5} m off the box of {} placed by the URDF visual \
                         (origin xyz {:?} rpy {:?}, scale {:?})",
                        path.display(),
                        w.xyz,
                        w.rpy,
                        w.scale
                    ));
                }
            }
        }
    }
    Ok(fails)
}

/// Runs the check; a failing check is an `Ok` report with failures (the caller decides).
pub fn check(opts: &Options) -> Result<Report> {
    let start = Instant::now();
    let dir = &opts.dir;
    let page = dir.join("replay.html");
    let html = std::fs::read_to_string(&page).with_context(|| {
        format!(
            "reading {} (is {} a scenario's output folder?)",
            page.display(),
            dir.display()
        )
    })?;
    let out = opts.out.clone().unwrap_or_else(|| dir.clone());
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let mut report = Report {
        page_bytes: html.len() as u64,
        ..Report::default()
    };
    let meta = page_meta(&html)?;
    let assets = page_assets(&html)?;
    let mut kins = BTreeMap::new();
    for m in meta["models"].as_array().into_iter().flatten() {
        if let Some(u) = m["urdf"].as_str() {
            let text = assets.get(u).with_context(|| format!("the page has no {u}"))?;
            kins.insert(
                m["name"].as_str().unwrap_or("").to_string(),
                Kin::from_urdf(&String::from_utf8_lossy(text))?,
            );
        }
    }
    let mut logs = BTreeMap::new();
    for (i, r) in meta["runs"].as_array().into_iter().flatten().enumerate() {
        let p = dir.join(r["log"].as_str().unwrap_or("log.csv"));
        if p.is_file() {
            logs.insert(i, Columns::read(&p)?);
        }
    }
    let main = logs
        .get(&0)
        .context("the main run's log is not beside the page")?;

    let chromium = find_chromium(opts.chromium.as_deref())?;
    let timeout = Duration::from_secs_f64(opts.timeout_s.max(1.0));
    let mut b = Browser::launch(&chromium, timeout)?;
    let url = format!(
        "file://{}",
        std::fs::canonicalize(&page).unwrap_or(page.clone()).display()
    );
    b.open(&url, VIEWPORT.0, VIEWPORT.1)?;
    if let Err(e) = b.eval("mrqpReplay.ready.then(() => true)") {
        let (errors, _) = b.console();
        bail!(
            "the page did not get ready: {e:#}; console: {}",
            errors.join(" | ")
        );
    }
    report.load_s = start.elapsed().as_secs_f64();
    // The page starts in auto quality; the check looks at it at full quality.
    if let Some(f) = b.full_quality()? {
        report.failures.push(f);
    }

    // The times: the grasp, the human's largest lean (smallest CoM margin), the end, and three between.
    let times = as_f64s(&b.eval_json("mrqpReplay.frameTimes(0)")?).unwrap_or_default();
    if times.is_empty() {
        report.failures.push("the main run has no frame".into());
    }
    let (t0, t1) = (
        times.first().copied().unwrap_or(0.0),
        times.last().copied().unwrap_or(0.0),
    );
    let grasp = meta["runs"][0]["grasp_time"].as_f64().unwrap_or(t0);
    let lean = main.index.get("human_com_margin_m").and_then(|&m| {
        let ti = main.index["time_s"];
        main.rows
            .iter()
            .filter(|r| r[m].is_finite())
            .min_by(|a, b| a[m].total_cmp(&b[m]))
            .map(|r| r[ti])
    });
    let lean = lean.unwrap_or(0.5 * (t0 + t1));
    let snap = |t: f64| {
        times
            .iter()
            .copied()
            .min_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs()))
            .unwrap_or(t)
    };
    let mut checks = vec![snap(grasp), snap(lean), t1];
    for f in [0.2, 0.5, 0.8] {
        checks.push(snap(t0 + f * (t1 - t0)));
    }
    // Every run visible, so that the comparison runs are checked too.
    let n_runs = meta["runs"].as_array().map_or(0, Vec::len);
    for i in 0..n_runs {
        b.eval(&format!("mrqpReplay.setRunVisible({i}, true)"))?;
    }
    for &t in &checks {
        b.eval(&format!("mrqpReplay.seek({t})"))?;
        let f = compare(&mut b, &meta, &mut kins, &logs, t, &mut report)?;
        report.failures.extend(f);
    }
    for i in 1..n_runs {
        b.eval(&format!("mrqpReplay.setRunVisible({i}, false)"))?;
    }
    let cache = crate::models::cache_dir(None)?;
    let f = compare_meshes(&mut b, &meta, &assets, &cache, &mut report)?;
    report.failures.extend(f);

    // Screenshots in the paper's view.
    let rect = b.eval_json(
        "(() => { const r = document.getElementById('view').getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; })()",
    )?;
    let r = as_f64s(&rect).unwrap_or_else(|| vec![0.0, 0.0, 1400.0, 860.0]);
    let rect = (r[0] as u32, r[1] as u32, r[2] as u32, r[3] as u32);
    b.eval("mrqpReplay.setView('paper')")?;
    for (name, t) in [("grasp", snap(grasp)), ("lean", snap(lean)), ("end", t1)] {
        if let Some(f) = b.full_quality()? {
            report.failures.push(format!("screenshot at the {name}: {f}"));
        }
        b.eval(&format!("mrqpReplay.seek({t})"))?;
        let png = b.screenshot()?;
        let path = out.join(format!("replay-{name}.png"));
        std::fs::write(&path, &png).with_context(|| format!("writing {}", path.display()))?;
        let (share, colours, red) = pixel_stats(&png, rect)?;
        if share < 0.02 || colours < 64 {
            report.failures.push(format!(
                "screenshot at the {name} (t = {t:.2} s) looks blank: {:.1} % of the view drawn, {colours} colours",
                100.0 * share
            ));
        }
        if name == "lean" && red < 30 {
            report.failures.push(format!(
                "screenshot at the largest lean (t = {t:.2} s) shows no red force arrow ({red} red pixels)"
            ));
        }
        report.screenshots.push(path);
    }
    // The controller's collision geometry at the largest lean, when the page has any (the layer on).
    if b.eval_json("mrqpReplay.drawnCollision().length")?
        .as_u64()
        .unwrap_or(0)
        > 0
    {
        let t = snap(lean);
        if let Some(f) = b.full_quality()? {
            report.failures.push(format!("collision screenshot: {f}"));
        }
        b.eval(&format!(
            "mrqpReplay.setLayer('collision', true); mrqpReplay.seek({t})"
        ))?;
        let png = b.screenshot()?;
        b.eval("mrqpReplay.setLayer('collision', false)")?;
        let path = out.join("replay-collision.png");
        std::fs::write(&path, &png).with_context(|| format!("writing {}", path.display()))?;
        report.screenshots.push(path);
    }
    let mut fps = Value::Null;
    let mut fps_by_viewport = Vec::new();
    let mut fps_baselines = Vec::new();
    let mut fps_costs = Vec::new();
    let mut fps_auto = Value::Null;
    let mut fps_no_msaa = Value::Null;
    if opts.fps_seconds > 0.0 {
        fps = b.eval_json(&format!("mrqpReplay.measureFps({})", opts.fps_seconds))?;
        report.fps = fps["fps"].as_f64().unwrap_or(f64::NAN);
        report.frame_update_ms = fps["update_ms"].as_f64().unwrap_or(f64::NAN);
        // The same playback in smaller viewports: if the rate grows as the pixels fall, software rasterising
        // (fill) is the limit, which a GPU lifts; if it stays, the limit is per frame (script, draw
        // submission, vertex work), the same at every size.
        for (w, h) in FPS_VIEWPORTS {
            b.call(
                "Emulation.setDeviceMetricsOverride",
                json!({"width": w, "height": h, "deviceScaleFactor": 1, "mobile": false}),
            )?;
            let mut m = b.eval_json(&format!("mrqpReplay.measureFps({})", opts.fps_seconds))?;
            m["viewport"] = json!([w, h]);
            fps_by_viewport.push(m);
        }
        // Baselines in the same browser and run, at the first viewport: the same frames with the shadow map
        // not redrawn (its 2048² depth pass, the same at every viewport size, left out), with the 3D scene
        // hidden (the canvas cleared and presented) and with nothing drawn to the canvas. If the hidden scene
        // runs no faster than the full one, this browser's frame rate is set by presenting a WebGL frame, not
        // by what the page draws.
        b.call(
            "Emulation.setDeviceMetricsOverride",
            json!({"width": VIEWPORT.0, "height": VIEWPORT.1, "deviceScaleFactor": 1, "mobile": false}),
        )?;
        for mode in ["shadow-kept", "empty", "no-webgl"] {
            let m = b.eval_json(&format!("mrqpReplay.measureFps({}, '{mode}')", opts.fps_seconds))?;
            report
                .fps_baselines
                .push((mode.to_string(), m["fps"].as_f64().unwrap_or(f64::NAN)));
            fps_baselines.push(m);
        }
        for (label, o) in FPS_COSTS {
            let mut m = b.eval_json(&format!(
                "mrqpReplay.measureFps({}, 'full', {o})",
                opts.fps_seconds
            ))?;
            report
                .fps_costs
                .push((label.to_string(), m["fps"].as_f64().unwrap_or(f64::NAN)));
            m["label"] = json!(label);
            fps_costs.push(m);
        }
        // Auto quality, as a user gets the page, once it has settled.
        fps_auto = b.eval_json(&format!(
            "mrqpReplay.measureFps({}, 'full', {{quality: 'auto', settle_s: {AUTO_SETTLE_S}}})",
            opts.fps_seconds
        ))?;
        report.fps_auto = fps_auto["fps"].as_f64().unwrap_or(f64::NAN);
        report.auto_scale = fps_auto["scale"].as_f64().unwrap_or(f64::NAN);
        report.auto_shadow = fps_auto["shadow"].as_f64().unwrap_or(f64::NAN);
        report.auto_level_changes = fps_auto["level_changes"].as_u64().unwrap_or(0);
        // Multisampling is fixed when a WebGL context is made: the same page reloaded without it, in a tab
        // of its own.
        b.open(&format!("{url}?antialias=0"), VIEWPORT.0, VIEWPORT.1)?;
        b.eval("mrqpReplay.ready.then(() => true)")?;
        fps_no_msaa = b.eval_json(&format!("mrqpReplay.measureFps({})", opts.fps_seconds))?;
        report.fps_no_msaa = fps_no_msaa["fps"].as_f64().unwrap_or(f64::NAN);
    }
    let (errors, warnings) = b.console();
    for e in errors {
        report.failures.push(format!("console: {e}"));
    }
    report.warnings = warnings;
    drop(b);
    report.wall_s = start.elapsed().as_secs_f64();
    let json = json!({
        "page": page.display().to_string(),
        "page_bytes": report.page_bytes,
        "passed": report.failures.is_empty(),
        "failures": report.failures,
        "console_warnings": report.warnings,
        "load_s": report.load_s,
        "playback_headless_software_gl": fps,
        "playback_headless_software_gl_by_viewport": fps_by_viewport,
        "playback_headless_software_gl_baselines": fps_baselines,
        "playback_headless_software_gl_costs": fps_costs,
        "playback_headless_software_gl_no_msaa": fps_no_msaa,
        "playback_headless_software_gl_auto_quality": fps_auto,
        "poses_checked": report.poses_checked,
        "collision_checked": report.collision_checked,
        "meshes_checked": report.meshes_checked,
        "max_position_error_m": report.max_position_error_m,
        "max_rotation_error_rad": report.max_rotation_error_rad,
        "max_force_error_n": report.max_force_error_n,
        "checked_times_s": checks,
        "screenshots": report.screenshots.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "wall_s": report.wall_s,
    });
    let path = out.join("replay-check.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(report)
}

/// `cargo xtask replay-check DIR`: prints the report; fails when the check does.
pub fn run(opts: &Options) -> Result<()> {
    let r = check(opts)?;
    println!(
        "replay-check {}: {} poses and {} collision meshes compared (worst {:.1e} m, {:.1e} rad, forces {:.1e} N); \
         ready in {:.1} s; \
         {:.1} frames/s (headless, software rendering; {:.2} ms a frame in the page's script; same browser \
         {}); with auto quality {:.1} frames/s at resolution scale {:.2}, {} ({} level changes while \
         measured); without MSAA {:.1} frames/s; page {:.2} MB; {} console warnings; {:.1} s",
        opts.dir.display(),
        r.poses_checked,
        r.collision_checked,
        r.max_position_error_m,
        r.max_rotation_error_rad,
        r.max_force_error_n,
        r.load_s,
        r.fps,
        r.frame_update_ms,
        r.fps_baselines
            .iter()
            .map(|(m, f)| format!("{m} {f:.1} frames/s"))
            .collect::<Vec<_>>()
            .join(", "),
        r.fps_auto,
        r.auto_scale,
        if r.auto_shadow > 0.0 {
            format!("shadow map {}", r.auto_shadow)
        } else {
            "no shadows".to_string()
        },
        r.auto_level_changes,
        r.fps_no_msaa,
        r.page_bytes as f64 / 1e6,
        r.warnings.len(),
        r.wall_s
    );
    println!(
        "  frames/s with one thing changed: {}",
        r.fps_costs
            .iter()
            .map(|(m, f)| format!("{m} {f:.1}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for s in &r.screenshots {
        println!("  screenshot {}", s.display());
    }
    if !r.failures.is_empty() {
        for f in r.failures.iter().take(20) {
            println!("  FAIL {f}");
        }
        bail!("replay-check failed: {} problem(s) (see above)", r.failures.len());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png_of(w: u32, h: u32, px: impl Fn(u32, u32) -> [u8; 3]) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut e = png::Encoder::new(&mut out, w, h);
            e.set_color(png::ColorType::Rgb);
            e.set_depth(png::BitDepth::Eight);
            let mut wr = e.write_header().unwrap();
            let mut data = Vec::with_capacity((w * h * 3) as usize);
            for y in 0..h {
                for x in 0..w {
                    data.extend(px(x, y));
                }
            }
            wr.write_image_data(&data).unwrap();
        }
        out
    }

    #[test]
    fn pixel_stats_tell_a_blank_view_from_a_drawn_one_and_see_red() {
        let blank = png_of(64, 48, |_, _| [255, 255, 255]);
        let (share, colours, red) = pixel_stats(&blank, (0, 0, 64, 48)).unwrap();
        assert_eq!((share, colours, red), (0.0, 1, 0));
        let drawn = png_of(64, 48, |x, y| {
            if x < 8 && y < 8 {
                [214, 39, 40]
            } else {
                [(x * 4) as u8, (y * 5) as u8, 128]
            }
        });
        let (share, colours, red) = pixel_stats(&drawn, (0, 0, 64, 48)).unwrap();
        assert!(
            share > 0.9 && colours > 64 && red == 64,
            "{share} {colours} {red}"
        );
        // Only the rectangle counts.
        let (share, _, red) = pixel_stats(&drawn, (60, 40, 100, 100)).unwrap();
        assert!(share > 0.9 && red == 0);
        assert!(pixel_stats(b"not a png", (0, 0, 1, 1)).is_err());
    }

    #[test]
    fn page_parts_are_read_back_and_a_non_replay_is_refused() {
        let html = "<script type=\"application/octet-stream\" data-asset=\"a/b\" data-kind=\"text\" \
                    data-mime=\"x\" data-gzip=\"false\">aGVsbG8=</script>\n<script type=\"application/json\" \
                    id=\"mrqp-meta\">{\"runs\": []}</script>";
        assert_eq!(page_assets(html).unwrap()["a/b"], b"hello");
        assert_eq!(page_meta(html).unwrap()["runs"], json!([]));
        assert!(format!("{:#}", page_meta("<html></html>").unwrap_err()).contains("not a replay"));
        assert_eq!(base64_decode("Zm9v YmFy\n").unwrap(), b"foobar");
        assert!(base64_decode("Zm9v*").is_none());
    }

    #[test]
    fn a_log_for_checking_keeps_complete_rows_only() {
        let dir = std::env::temp_dir().join(format!("mrqp-replay-cols-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("log.csv");
        std::fs::write(&p, "time_s,x_q0\n0,1\n0.005,2\n0.01,3\n0.015,4").unwrap();
        let c = Columns::read(&p).unwrap();
        assert_eq!(c.rows.len(), 3);
        assert_eq!(c.row_at(0.010000001), Some(2));
        assert_eq!(c.row_at(0.5), None);
        assert_eq!(c.q(1, &["x_q0".to_string()]), Some(vec![2.0]));
        assert_eq!(c.q(1, &["x_q1".to_string()]), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    // ------------------------------------------------------------------------------------------------------
    // In the browser (Chromium and the model cache with three.js: `cargo xtask models`).

    use mrqp_scenario::run::{RunOptions, run_scenario};

    fn options(seconds: f64) -> RunOptions {
        let root = crate::workspace_root();
        RunOptions {
            height_m: Some(1.75),
            max_motion_s: Some(seconds),
            ..RunOptions::new(
                "balance-assist",
                mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
                root.join("fixtures/mocap/balance-assist.mvnx"),
            )
        }
    }

    fn copy_dir(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap().flatten() {
            if e.path().is_file() {
                std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
            }
        }
    }

    /// The page of `dir` with every drawn link of the main run's robot moved `dx` along x: adds `dx` to the
    /// first delta of each x channel (the page's data are delta-coded, so every frame moves).
    fn offset_robot(dir: &Path, dx: f64) {
        use flate2::{Compression, write::GzEncoder};
        let path = dir.join("replay.html");
        let html = std::fs::read_to_string(&path).unwrap();
        let meta = page_meta(&html).unwrap();
        let run = &meta["runs"][0];
        let robot = &run["entities"][0];
        assert_eq!(robot["name"], "jvrc1");
        let key = format!("data-asset=\"{}\"", run["data"].as_str().unwrap());
        let start = html.find(&key).unwrap();
        let body_start = start + html[start..].find('>').unwrap() + 1;
        let body_end = body_start + html[body_start..].find("</script>").unwrap();
        let mut bytes = Vec::new();
        flate2::read::GzDecoder::new(base64_decode(&html[body_start..body_end]).unwrap().as_slice())
            .read_to_end(&mut bytes)
            .unwrap();
        let n = run["frames"].as_u64().unwrap() as usize;
        let first = robot["ch"].as_u64().unwrap() as usize;
        for l in 0..robot["links"].as_u64().unwrap() as usize {
            let c = first + 7 * l;
            let scale = run["scales"][c].as_f64().unwrap();
            let i = c * n * 4;
            let d = i32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) + (dx / scale).round() as i32;
            bytes[i..i + 4].copy_from_slice(&d.to_le_bytes());
        }
        let mut e = GzEncoder::new(Vec::new(), Compression::default());
        e.write_all(&bytes).unwrap();
        let b64 = crate::web::base64_encode(&e.finish().unwrap());
        let out = format!("{}{}{}", &html[..body_start], b64, &html[body_end..]);
        std::fs::write(&path, out).unwrap();
    }

    #[test]
    #[ignore = "needs Chromium and `cargo xtask models` (three.js); CI runs it: cargo test -p xtask -- --ignored"]
    fn a_scenario_replay_passes_and_the_same_page_with_the_robot_moved_fails() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good");
        let out = run_scenario(&options(1.0), &good).unwrap();
        assert!(
            good.join("replay.html").is_file(),
            "no replay.html; notes: {:?}",
            out.summary.notes
        );
        let mut o = Options::new(&good);
        o.fps_seconds = 0.5;
        let r = check(&o).unwrap();
        assert!(r.failures.is_empty(), "{:#?}", r.failures);
        assert!(r.poses_checked > 500, "{}", r.poses_checked);
        // Palms, chest, torso, head at each checked time.
        assert!(r.collision_checked >= 5, "{}", r.collision_checked);
        assert!(
            r.max_position_error_m < 1e-4 && r.max_force_error_n < 0.01,
            "{r:?}"
        );
        // Grasp, lean, end, and the collision geometry.
        assert_eq!(r.screenshots.len(), 4);
        assert!(r.screenshots.iter().all(|p| p.is_file()));
        // The frame rate and its three baselines were measured (frames drawn in each).
        assert!(r.fps > 0.0, "{r:?}");
        let modes: Vec<&str> = r.fps_baselines.iter().map(|(m, _)| m.as_str()).collect();
        assert_eq!(modes, ["shadow-kept", "empty", "no-webgl"]);
        assert!(r.fps_baselines.iter().all(|(_, f)| *f > 0.0), "{r:?}");

        // Negative control: the robot drawn 3 cm off.
        let bad = dir.path().join("bad");
        copy_dir(&good, &bad);
        offset_robot(&bad, 0.03);
        let mut o = Options::new(&bad);
        o.fps_seconds = 0.0;
        let r = check(&o).unwrap();
        assert!(!r.failures.is_empty(), "a robot drawn 3 cm off passed the check");
        assert!(
            r.failures
                .iter()
                .any(|f| f.contains("jvrc1 link") && f.contains("0.0300 m")),
            "{:#?}",
            r.failures
        );
        assert!(
            r.failures.iter().all(|f| f.contains("jvrc1")),
            "only the robot is off: {:#?}",
            r.failures
        );

        // Negative control: the first collision shape (the right palm's ball) hung 3 cm off in its link.
        let moved = dir.path().join("collision-moved");
        copy_dir(&good, &moved);
        let path = moved.join("replay.html");
        let html = std::fs::read_to_string(&path).unwrap();
        let key = "\"link_from_mesh\":[";
        let at = html.find(key).expect("the page has collision shapes") + key.len();
        let end = at + html[at..].find(',').unwrap();
        let x: f64 = html[at..end].parse().unwrap();
        std::fs::write(&path, format!("{}{}{}", &html[..at], x + 0.03, &html[end..])).unwrap();
        let mut o = Options::new(&moved);
        o.fps_seconds = 0.0;
        let r = check(&o).unwrap();
        assert!(
            !r.failures.is_empty()
                && r.failures
                    .iter()
                    .all(|f| f.contains("collision shape") && f.contains("right_palm")),
            "{:#?}",
            r.failures
        );
    }

    #[test]
    fn full_quality_is_told_from_a_reduced_one() {
        let full = json!({"level": 0, "scale": 1.0, "shadow": 2048, "detail": "high", "pixel_ratio": 1.0,
            "canvas": [1060, 790], "css": [1060, 790]});
        assert_eq!(not_full_quality(&full), None);
        // Negative controls: each way of drawing below full quality is told.
        for (k, v) in [
            ("level", json!(1)),
            ("scale", json!(0.5)),
            ("shadow", json!(0)),
            ("shadow", json!(1024)),
            ("detail", json!("low")),
            ("canvas", json!([530, 395])),
        ] {
            let mut q = full.clone();
            q[k] = v;
            assert!(not_full_quality(&q).is_some(), "{q}");
        }
    }

    /// Auto quality in the real page. The frames are the 3D scene hidden (`empty`, the display's rate in
    /// this browser whatever the machine) with or without a busy wait, so that slow and fast frames do not
    /// depend on the software rasteriser's speed. What breaking it shows: an auto quality that never steps
    /// down (or steps down on fast frames, or never steps back up) fails the first three asserts; a
    /// `setQuality('full')` that leaves the drawing buffer small, or the shadows off, fails the last ones.
    #[test]
    #[ignore = "needs Chromium and `cargo xtask models` (three.js); CI runs it: cargo test -p xtask -- --ignored"]
    fn auto_quality_steps_down_on_slow_frames_and_full_quality_is_restored_for_screenshots() {
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("run");
        run_scenario(&options(1.0), &run).unwrap();
        let mut b = Browser::launch(&find_chromium(None).unwrap(), Duration::from_secs(120)).unwrap();
        let url = format!("file://{}", run.join("replay.html").display());
        b.open(&url, VIEWPORT.0, VIEWPORT.1).unwrap();
        b.eval("mrqpReplay.ready.then(() => true)").unwrap();
        let q = b.eval_json("mrqpReplay.quality()").unwrap();
        assert_eq!(q["quality"], "auto", "{q}");
        // Fast frames: auto stays at full quality.
        let m = b
            .eval_json("mrqpReplay.measureFps(3, 'empty', {quality: 'auto'})")
            .unwrap();
        assert_eq!(
            (m["level"].as_u64(), m["level_changes"].as_u64()),
            (Some(0), Some(0)),
            "{m}"
        );
        // Slow frames (a 50 ms busy wait in each, three display periods): auto steps down.
        let m = b
            .eval_json("mrqpReplay.measureFps(1, 'empty', {quality: 'auto', delay_ms: 50, settle_s: 4})")
            .unwrap();
        assert!(
            m["level"].as_u64().unwrap() > 0 && m["scale"].as_f64().unwrap() < 1.0,
            "{m}"
        );
        // Fast frames again from the lowest level: it steps back up.
        let lowest = m["levels"].as_u64().unwrap() - 1;
        let m = b
            .eval_json(&format!(
                "mrqpReplay.measureFps(1, 'empty', {{quality: 'auto', start_level: {lowest}, settle_s: 8}})"
            ))
            .unwrap();
        assert!(m["level"].as_u64().unwrap() < lowest, "{m}");
        // Afterwards the page is back in the mode it had (auto), at the level it had.
        let q = b.eval_json("mrqpReplay.quality()").unwrap();
        assert_eq!(
            (q["quality"].as_str(), q["level"].as_u64()),
            (Some("auto"), Some(0)),
            "{q}"
        );
        // Reduced quality is told; the check's `full_quality` restores it before a screenshot.
        let q = b.eval_json("mrqpReplay.setQuality('fast')").unwrap();
        assert!(not_full_quality(&q).is_some(), "{q}");
        assert_eq!(
            (q["shadow"].as_u64(), q["detail"].as_str()),
            (Some(0), Some("low")),
            "{q}"
        );
        assert_eq!(b.full_quality().unwrap(), None);
        let q = b.eval_json("mrqpReplay.quality()").unwrap();
        assert_eq!(
            (
                q["canvas"][0].as_f64(),
                q["shadow"].as_u64(),
                q["detail"].as_str()
            ),
            (q["css"][0].as_f64(), Some(2048), Some("high")),
            "{q}"
        );
        let rect = b
            .eval_json("(() => { const r = document.getElementById('view').getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; })()")
            .unwrap();
        let r = as_f64s(&rect).unwrap();
        b.eval("mrqpReplay.seek(mrqpReplay.t1)").unwrap();
        let png = b.screenshot().unwrap();
        let (share, colours, _) =
            pixel_stats(&png, (r[0] as u32, r[1] as u32, r[2] as u32, r[3] as u32)).unwrap();
        assert!(share > 0.02 && colours >= 64, "{share} {colours}");
        let badge = b
            .eval_json("document.getElementById('quality-badge').hidden")
            .unwrap();
        assert_eq!(
            badge,
            json!(true),
            "the reduced-quality badge shows at full quality"
        );
    }

    /// The page of `dir` with the inlined files named `a` and `b` swapped (their `data-asset` names).
    fn swap_assets(dir: &Path, a: &str, b: &str) {
        let path = dir.join("replay.html");
        let html = std::fs::read_to_string(&path).unwrap();
        let (ka, kb) = (format!("data-asset=\"{a}\""), format!("data-asset=\"{b}\""));
        assert!(
            html.contains(&ka) && html.contains(&kb),
            "{a} and {b} are in the page"
        );
        let out = html
            .replace(&ka, "data-asset=\"\u{1}\"")
            .replace(&kb, &ka)
            .replace("data-asset=\"\u{1}\"", &kb);
        std::fs::write(&path, out).unwrap();
    }

    #[test]
    #[ignore = "needs Chromium and `cargo xtask models` (three.js, TALOS's meshes); CI runs it: cargo test -p xtask -- --ignored"]
    fn a_talos_replay_draws_its_stl_meshes_and_a_mesh_of_the_wrong_folder_fails() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good");
        let opts = RunOptions {
            robot_urdf: mrqp_test_support::model_urdf_path("talos").unwrap_or_else(|e| panic!("{e}")),
            robot: mrqp_scenario::run::robot::RobotProfile::talos(),
            ..options(0.5)
        };
        let out = run_scenario(&opts, &good).unwrap();
        assert!(
            good.join("replay.html").is_file(),
            "no replay.html; notes: {:?}",
            out.summary.notes
        );
        let mut o = Options::new(&good);
        o.fps_seconds = 0.0;
        let r = check(&o).unwrap();
        assert!(r.failures.is_empty(), "{:#?}", r.failures);
        assert!(r.poses_checked > 500, "{}", r.poses_checked);
        // TALOS's reduced URDF: 37 visual meshes on its links (grippers included).
        assert!(r.meshes_checked >= 30, "{}", r.meshes_checked);
        assert!(r.max_position_error_m < 1e-4, "{r:?}");

        // Negative control: the two base_link.STL files (torso/ and gripper/) swapped, as a page keying
        // meshes by base name would draw one of them on both links.
        let bad = dir.path().join("bad");
        copy_dir(&good, &bad);
        swap_assets(&bad, "mesh/torso/base_link.STL", "mesh/gripper/base_link.STL");
        let r = check(&Options {
            fps_seconds: 0.0,
            ..Options::new(&bad)
        })
        .unwrap();
        assert!(!r.failures.is_empty(), "swapped meshes passed the check");
        assert!(
            r.failures.iter().all(|f| f.contains("base_link.STL")),
            "only the swapped meshes fail: {:#?}",
            r.failures
        );
        assert!(
            r.failures.iter().any(|f| f.contains("mesh/torso/base_link.STL")),
            "{:#?}",
            r.failures
        );
        assert!(
            r.failures
                .iter()
                .any(|f| f.contains("mesh/gripper/base_link.STL")),
            "{:#?}",
            r.failures
        );
    }

    fn stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend((triangles.len() as u32).to_le_bytes());
        for t in triangles {
            b.extend([0u8; 12]);
            for v in t {
                for x in v {
                    b.extend(x.to_le_bytes());
                }
            }
            b.extend([0u8; 2]);
        }
        b
    }

    #[test]
    fn stl_visuals_are_placed_by_their_urdf_origin_and_scale() {
        let urdf = r#"<robot name="r"><link name="base"/>
  <link name="a"><visual><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/><geometry><mesh filename="package://p/robots/x/meshes/torso/base_link.STL" scale="2 2 2"/></geometry></visual>
  <collision><geometry><mesh filename="package://p/robots/x/meshes/torso/c.STL"/></geometry></collision></link>
  <link name="b"><visual><geometry><mesh filename="package://p/meshes/B.dae"/></geometry></visual></link></robot>"#;
        let v = stl_visuals(urdf);
        assert_eq!(v.len(), 1, "{v:?}");
        let a = &v["a"][0];
        assert_eq!(a.key, "torso/base_link.STL");
        assert_eq!((a.xyz, a.scale), ([1.0, 0.0, 0.0], [2.0; 3]));
        let bytes = stl(&[[[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.0, 0.25, 0.1]]]);
        let vs = stl_vertices(&bytes).unwrap();
        assert_eq!(vs.len(), 3);
        // Scaled by 2, turned 90° about z (x → y, y → −x), moved 1 m along x.
        let b = visual_box(a, &vs);
        let want = [0.5, 0.0, 0.0, 1.0, 1.0, 0.2];
        // 0.1 is not a float32: the file's 0.1 is 0.1 + 1.5e-9.
        assert!(b.iter().zip(want).all(|(x, y)| (x - y).abs() < 1e-8), "{b:?}");
        // Negative control: without the turn the box differs.
        let flat = StlVisual {
            rpy: [0.0; 3],
            ..a.clone()
        };
        assert!(
            visual_box(&flat, &vs)
                .iter()
                .zip(want)
                .any(|(x, y)| (x - y).abs() > 0.1)
        );
        // A cut file is refused with its sizes.
        let e = stl_vertices(&bytes[..100]).unwrap_err();
        assert!(e.contains("134"), "{e}");
    }

    #[test]
    #[ignore = "needs Chromium and `cargo xtask models` (three.js); CI runs it: cargo test -p xtask -- --ignored"]
    fn a_replay_of_a_partial_log_opens_and_shows_what_was_logged() {
        use mrqp_replay::{ArrowAt, ContactArrow, Entity, Look, ReplayInput, RunInput};
        let dir = tempfile::tempdir().unwrap();
        let opts = options(1.0);
        run_scenario(&opts, dir.path()).unwrap();
        // The run killed while writing: log.csv cut in the middle of a line, two thirds in.
        let log = dir.path().join("log.csv");
        let text = std::fs::read_to_string(&log).unwrap();
        let cut = text.len() * 2 / 3;
        std::fs::write(&log, &text[..cut]).unwrap();
        let rows = text[..cut].matches('\n').count() - 1;
        std::fs::remove_file(dir.path().join("replay.html")).unwrap();

        let clip = mrqp_mocap::mvnx::read_clip(&opts.mocap).unwrap();
        let params =
            mrqp_mocap::retarget::params_for_subject(clip.subject(), opts.height_m, opts.mass_kg, opts.sex)
                .unwrap();
        let m = mrqp_scenario::run::load_models(
            &opts.robot_urdf,
            &opts.robot,
            mrqp_human::build_human(&params).unwrap(),
        )
        .unwrap();
        let input = ReplayInput {
            title: "partial".into(),
            subtitle: String::new(),
            entities: vec![
                Entity {
                    name: "jvrc1",
                    model: &m.robot,
                    look: Look::Urdf(&opts.robot_urdf),
                },
                Entity {
                    name: "human",
                    model: &m.human,
                    look: Look::Human(&m.human_model),
                },
                Entity {
                    name: "pole",
                    model: &m.pole,
                    look: Look::Cylinder,
                },
            ],
            ghosts: vec![],
            collision: vec![],
            contacts: vec![ContactArrow {
                contact: "robot_left_foot".into(),
                entity: "jvrc1".into(),
                at: ArrowAt::Floor,
            }],
            runs: vec![RunInput {
                label: "stopped".into(),
                log: log.clone(),
                supports: vec![],
                stopped: Some("killed".into()),
            }],
            summary: None,
            web_dir: None,
            display_rate_hz: mrqp_replay::DISPLAY_RATE_HZ,
        };
        let w = mrqp_replay::write(&dir.path().join("replay.html"), &input).unwrap();
        assert!(
            w.warnings.iter().any(|x| x.contains("incomplete")),
            "{:?}",
            w.warnings
        );
        let mut o = Options::new(dir.path());
        o.fps_seconds = 0.0;
        let r = check(&o).unwrap();
        assert!(r.failures.is_empty(), "{:#?}", r.failures);
        // The page ends at the last complete tick.
        let meta = page_meta(&std::fs::read_to_string(dir.path().join("replay.html")).unwrap()).unwrap();
        assert_eq!(meta["runs"][0]["ticks"].as_u64().unwrap() as usize, rows);
        let last = Columns::read(&log).unwrap();
        let t_last = last.rows.last().unwrap()[last.index["time_s"]];
        let checked = std::fs::read_to_string(dir.path().join("replay-check.json")).unwrap();
        let checked: Value = serde_json::from_str(&checked).unwrap();
        let times = as_f64s(&checked["checked_times_s"]).unwrap();
        assert!((times[2] - t_last).abs() < 1e-5, "{times:?} {t_last}");
    }
}
