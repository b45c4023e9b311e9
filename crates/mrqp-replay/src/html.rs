//! The page: the template of `web/`, the inlined assets (three.js's modules, the URDFs, meshes, textures,
//! each run's data) and the JSON description the page's script reads.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::assets::{self, Library};
use crate::encode::{Channels, base64, gzip};
use crate::frames::{RunData, Tracked};
use crate::{Look, ReplayError, ReplayInput, shapes};

const TEMPLATE: &str = include_str!("../web/replay.html");
const CSS: &str = include_str!("../web/replay.css");
const BOOT: &str = include_str!("../web/boot.js");
const APP: &str = include_str!("../web/replay.js");

/// Resolutions of the data channels: positions (m), unit quaternions, forces (N), times (s).
const POSITION_RES: f64 = 1e-5;
const QUATERNION_RES: f64 = 1e-6;
const FORCE_RES: f64 = 1e-3;
const TIME_RES: f64 = 1e-6;

/// What [`crate::write`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    /// The page's path.
    pub path: PathBuf,
    /// Its size (bytes).
    pub bytes: usize,
    /// Of which the inlined 3D library (bytes, gzipped and base64).
    pub library_bytes: usize,
    /// Of which the models: URDFs, meshes, textures (bytes, as inlined).
    pub model_bytes: usize,
    /// Of which the runs' data (bytes, as inlined).
    pub data_bytes: usize,
    /// Display frames of the main run.
    pub frames: usize,
    /// What the page warns about (damaged logs, runs without frames...).
    pub warnings: Vec<String>,
}

/// One inlined file.
#[derive(Debug)]
struct Asset {
    name: String,
    /// `module` (an ES module of the library), `text` or `binary`.
    kind: &'static str,
    mime: String,
    gzipped: bool,
    base64: String,
}

impl Asset {
    fn new(name: String, kind: &'static str, mime: &str, bytes: &[u8], compress: bool) -> Asset {
        let body = if compress { gzip(bytes) } else { bytes.to_vec() };
        Asset {
            name,
            kind,
            mime: mime.to_string(),
            gzipped: compress,
            base64: base64(&body),
        }
    }

    fn html(&self) -> String {
        format!(
            "<script type=\"application/octet-stream\" data-asset=\"{}\" data-kind=\"{}\" data-mime=\"{}\" \
             data-gzip=\"{}\">{}</script>\n",
            attr_escape(&self.name),
            self.kind,
            attr_escape(&self.mime),
            self.gzipped,
            self.base64
        )
    }
}

fn attr_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn text_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// JSON that can sit inside a `<script>` element: every `<` written as `\u003c`.
fn script_json(v: &Value) -> String {
    v.to_string().replace('<', "\\u003c")
}

fn read(what: &str, path: &Path) -> Result<Vec<u8>, ReplayError> {
    std::fs::read(path).map_err(|e| ReplayError::asset(what, path, e))
}

fn mime_of(file: &str) -> &'static str {
    let lower = file.to_ascii_lowercase();
    if lower.ends_with(".png") {
        "image/png"
    } else if lower.ends_with(".jpg") || lower.ends_with(".jpeg") {
        "image/jpeg"
    } else {
        "application/octet-stream"
    }
}

/// The page before its runs' data: assets, models, the drawn links of each entity.
#[derive(Debug)]
pub(crate) struct Page {
    pub tracked: Vec<Tracked>,
    title: String,
    subtitle: String,
    library: Library,
    library_bytes: usize,
    models: Vec<Asset>,
    model_meta: Vec<Value>,
    ghosts: Vec<Value>,
    licences: Vec<(String, String)>,
    summary: Option<Value>,
    rate_hz: f64,
}

impl Page {
    pub fn assemble(input: &ReplayInput) -> Result<Page, ReplayError> {
        let first_urdf = input.entities.iter().find_map(|e| match e.look {
            Look::Urdf(p) => Some(p),
            _ => None,
        });
        let web = assets::web_dir(input.web_dir.as_deref(), first_urdf.unwrap_or(Path::new(".")));
        let library = Library::load(&web.join("three"))?;
        let mut lib_assets = Vec::new();
        for m in &library.modules {
            lib_assets.push(Asset::new(
                m.name.clone(),
                "module",
                "text/javascript",
                m.text.as_bytes(),
                true,
            ));
        }
        let library_bytes = lib_assets.iter().map(|a| a.html().len()).sum();
        let mut models = lib_assets;
        let mut model_meta = Vec::new();
        let mut tracked = Vec::new();
        let mut licences = vec![(
            format!(
                "{} {} ({})",
                library.manifest.package, library.manifest.version, library.manifest.licence
            ),
            library.licence_text.clone(),
        )];
        for e in &input.entities {
            let links: Vec<(String, usize)>;
            let mut meta = json!({ "name": e.name });
            match e.look {
                Look::Urdf(path) => {
                    let text = String::from_utf8_lossy(&read("robot URDF", path)?).to_string();
                    let visuals = assets::urdf_visuals(&text);
                    let urdf_name = format!("urdf/{}", e.name);
                    models.push(Asset::new(
                        urdf_name.clone(),
                        "text",
                        "application/xml",
                        text.as_bytes(),
                        true,
                    ));
                    let dir = assets::mesh_dir(path);
                    let mut images = std::collections::BTreeSet::new();
                    for mesh in &visuals.meshes {
                        let bytes = read("robot mesh", &dir.join(mesh))?;
                        let lower = mesh.to_ascii_lowercase();
                        let (kind, mime) = if lower.ends_with(".dae") {
                            // Images sit in the mesh's folder: `sub/` of `sub/x.dae`.
                            let folder = mesh
                                .rsplit_once('/')
                                .map(|(f, _)| format!("{f}/"))
                                .unwrap_or_default();
                            images.extend(
                                assets::collada_images(&String::from_utf8_lossy(&bytes))
                                    .into_iter()
                                    .map(|i| format!("{folder}{i}")),
                            );
                            ("text", "model/vnd.collada+xml")
                        } else if lower.ends_with(".stl") {
                            ("binary", "model/stl")
                        } else {
                            return Err(ReplayError::asset(
                                "robot mesh",
                                &dir.join(mesh),
                                "the page draws COLLADA (.dae) and STL (.stl) meshes only; convert it or give \
                                 the visual a primitive geometry",
                            ));
                        };
                        models.push(Asset::new(format!("mesh/{mesh}"), kind, mime, &bytes, true));
                    }
                    for img in &images {
                        let bytes = read("mesh texture", &dir.join(img))?;
                        models.push(Asset::new(
                            format!("mesh/{img}"),
                            "binary",
                            mime_of(img),
                            &bytes,
                            false,
                        ));
                    }
                    let licence = dir.join("LICENSE");
                    if let Ok(t) = std::fs::read_to_string(&licence) {
                        licences.push((format!("{} model and meshes", e.name), t));
                    }
                    links = visuals
                        .links
                        .iter()
                        .filter_map(|l| {
                            e.model
                                .frame_id_of_kind(l, mrqp_dynamics::FrameKind::Body)
                                .map(|f| (l.clone(), f))
                        })
                        .collect();
                    meta["look"] = json!("urdf");
                    meta["urdf"] = json!(urdf_name);
                }
                Look::Human(h) => {
                    let shapes = shapes::human_shapes(h);
                    links = shapes
                        .iter()
                        .filter_map(|s| {
                            e.model
                                .frame_id_of_kind(&s.link, mrqp_dynamics::FrameKind::Body)
                                .map(|f| (s.link.clone(), f))
                        })
                        .collect();
                    let urdf = mrqp_urdf::write_urdf(&h.spec)
                        .map_err(|err| ReplayError::Input(format!("the human model as URDF: {err}")))?;
                    let urdf_name = format!("urdf/{}", e.name);
                    models.push(Asset::new(
                        urdf_name.clone(),
                        "text",
                        "application/xml",
                        urdf.as_bytes(),
                        true,
                    ));
                    meta["look"] = json!("human");
                    meta["urdf"] = json!(urdf_name);
                    meta["shapes"] = serde_json::to_value(&shapes).unwrap_or(Value::Null);
                }
                Look::Cylinder => {
                    let mut shapes = Vec::new();
                    for f in &e.model.frames {
                        if f.kind != mrqp_dynamics::FrameKind::Body {
                            continue;
                        }
                        // A body's inertia is its joint's; only the frame that is the joint's own body.
                        let inertia = &e.model.inertias[f.parent_joint];
                        let in_joint = f.joint_from_frame;
                        if in_joint.translation.norm() > 1e-12
                            || (in_joint.rotation - mrqp_dynamics::spatial::Mat3::IDENTITY).max_abs() > 1e-12
                        {
                            continue;
                        }
                        if let Some(s) =
                            shapes::cylinder(&f.name, inertia.mass, inertia.lever, &inertia.rotational)
                        {
                            shapes.push(s);
                        }
                    }
                    links = shapes
                        .iter()
                        .filter_map(|s| {
                            e.model
                                .frame_id_of_kind(&s.link, mrqp_dynamics::FrameKind::Body)
                                .map(|f| (s.link.clone(), f))
                        })
                        .collect();
                    meta["look"] = json!("cylinder");
                    meta["shapes"] = serde_json::to_value(&shapes).unwrap_or(Value::Null);
                }
            }
            if links.is_empty() {
                return Err(ReplayError::Input(format!(
                    "entity {} has nothing to draw",
                    e.name
                )));
            }
            let mut links = links;
            meta["collision"] = json!(crate::collision::collision_meta(e, &input.collision, &mut links)?);
            meta["links"] = json!(links.iter().map(|(n, _)| n).collect::<Vec<_>>());
            model_meta.push(meta);
            tracked.push(Tracked { links });
        }
        let ghosts = input
            .ghosts
            .iter()
            .map(|g| json!({"prefix": g.prefix, "of": g.of, "label": g.label}))
            .collect();
        Ok(Page {
            tracked,
            title: input.title.clone(),
            subtitle: input.subtitle.clone(),
            library,
            library_bytes,
            models,
            model_meta,
            ghosts,
            licences,
            summary: input.summary.clone(),
            rate_hz: input.display_rate_hz,
        })
    }

    /// The data asset and description of one run.
    fn run(&self, i: usize, r: &RunData) -> (Asset, Value) {
        let n = r.times.len();
        let mut c = Channels::new(n);
        let time = c.push(&r.times, TIME_RES);
        let grasp = (!r.grasp.is_empty()).then(|| c.push(&r.grasp, 1.0));
        let mut entities = Vec::new();
        for e in &r.entities {
            let first = c.len();
            for l in 0..e.links.len() {
                for k in 0..7 {
                    let v: Vec<f64> = e.poses.iter().map(|f| f[l][k]).collect();
                    c.push(&v, if k < 3 { POSITION_RES } else { QUATERNION_RES });
                }
            }
            let com = e.com.as_ref().map(|com| {
                let first = c.len();
                for k in 0..3 {
                    c.push(&com.iter().map(|p| p[k]).collect::<Vec<_>>(), POSITION_RES);
                }
                first
            });
            entities.push(json!({
                "name": e.name, "model": e.model, "ghost": e.ghost, "links": e.links.len(), "ch": first, "com": com,
            }));
        }
        let mut arrows = Vec::new();
        for a in &r.arrows {
            let first = c.len();
            for k in 0..6 {
                let v: Vec<f64> = a.frames.iter().map(|f| f[k]).collect();
                c.push(&v, if k < 3 { POSITION_RES } else { FORCE_RES });
            }
            arrows.push(json!({"contact": a.contact, "entity": a.entity, "floor": a.floor, "ch": first}));
        }
        let mut series = Vec::new();
        for s in &r.series {
            let ch = c.push(&s.values, s.scale);
            series.push(json!({"key": s.key, "label": s.label, "unit": s.unit, "ch": ch}));
        }
        let mut names: Vec<String> = Vec::new();
        let status: Vec<usize> = r
            .status
            .iter()
            .map(|s| {
                names.iter().position(|x| x == s).unwrap_or_else(|| {
                    names.push(s.clone());
                    names.len() - 1
                })
            })
            .collect();
        let mut warnings = r.warnings.clone();
        if c.clamped > 0 {
            warnings.push(format!(
                "{} values out of the page's range were clamped",
                c.clamped
            ));
        }
        let asset = Asset::new(
            format!("data/{i}"),
            "binary",
            "application/octet-stream",
            &c.bytes(),
            true,
        );
        let grasp_time = r.grasp.iter().position(|g| *g > 0.5).map(|k| r.times[k]);
        let supports: Vec<Value> = r
            .supports
            .iter()
            .map(|(e, p)| json!({"entity": e, "points": p}))
            .collect();
        let meta = json!({
            "label": r.label, "log": r.log_name, "main": i == 0, "ticks": r.ticks, "frames": n,
            "data": asset.name, "scales": c.scales, "time": time, "grasp": grasp, "grasp_time": grasp_time,
            "status": status, "status_names": names, "entities": entities, "arrows": arrows,
            "series": series, "supports": supports, "warnings": warnings, "stopped": r.stopped,
        });
        (asset, meta)
    }

    pub fn write(&self, path: &Path, runs: &[RunData]) -> Result<Written, ReplayError> {
        let mut data_assets = Vec::new();
        let mut run_meta = Vec::new();
        let mut warnings = Vec::new();
        for (i, r) in runs.iter().enumerate() {
            let (a, m) = self.run(i, r);
            warnings.extend(
                m["warnings"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(Value::as_str)
                    .map(|w| format!("{}: {w}", r.label)),
            );
            if r.times.is_empty() {
                warnings.push(format!("{}: no frame to show", r.label));
            }
            data_assets.push(a);
            run_meta.push(m);
        }
        let meta = json!({
            "format": 1,
            "generator": format!("mrqp-replay {}", env!("CARGO_PKG_VERSION")),
            "title": self.title,
            "subtitle": self.subtitle,
            "library": {
                "package": self.library.manifest.package,
                "version": self.library.manifest.version,
                "licence": self.library.manifest.licence,
                "modules": self.library.modules.iter().map(|m| &m.name).collect::<Vec<_>>(),
            },
            "rate_hz": self.rate_hz,
            "models": self.model_meta,
            "ghosts": self.ghosts,
            "runs": run_meta,
            "summary": self.summary,
            "warnings": warnings,
        });
        let licences: String = self
            .licences
            .iter()
            .map(|(what, text)| {
                format!(
                    "<section><h3>{}</h3><pre>{}</pre></section>\n",
                    text_escape(what),
                    text_escape(text)
                )
            })
            .collect();
        let licence_comment: String = self
            .licences
            .iter()
            .map(|(what, text)| format!("{what}:\n{}\n", text.replace("--", "- -")))
            .collect();
        let model_html: String = self.models.iter().map(Asset::html).collect();
        let data_html: String = data_assets.iter().map(Asset::html).collect();
        let model_bytes = model_html.len() - self.library_bytes;
        // In the template's order.
        let pieces: [(&str, String); 10] = [
            ("%%TITLE%%", text_escape(&self.title)),
            ("%%LICENCE_COMMENT%%", licence_comment),
            ("%%CSS%%", CSS.to_string()),
            ("%%TITLE%%", text_escape(&self.title)),
            ("%%LICENCES%%", licences),
            ("%%ASSETS%%", model_html),
            ("%%DATA%%", data_html.clone()),
            ("%%META%%", script_json(&meta)),
            ("%%BOOT%%", BOOT.to_string()),
            ("%%APP%%", APP.to_string()),
        ];
        let mut html =
            String::with_capacity(TEMPLATE.len() + pieces.iter().map(|(_, p)| p.len()).sum::<usize>());
        let mut rest = TEMPLATE;
        for (marker, text) in &pieces {
            let Some(i) = rest.find(marker) else {
                return Err(ReplayError::Input(format!("the page template has no {marker}")));
            };
            html.push_str(&rest[..i]);
            html.push_str(text);
            rest = &rest[i + marker.len()..];
        }
        html.push_str(rest);

        let tmp = path.with_extension("html.tmp");
        std::fs::write(&tmp, html.as_bytes()).map_err(|e| ReplayError::Write {
            path: tmp.clone(),
            source: e,
        })?;
        std::fs::rename(&tmp, path).map_err(|e| ReplayError::Write {
            path: path.to_path_buf(),
            source: e,
        })?;
        Ok(Written {
            path: path.to_path_buf(),
            bytes: html.len(),
            library_bytes: self.library_bytes,
            model_bytes,
            data_bytes: data_html.len(),
            frames: runs.first().map_or(0, |r| r.times.len()),
            warnings,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_web_sources_can_be_inlined() {
        for (name, text) in [("replay.js", APP), ("boot.js", BOOT), ("replay.css", CSS)] {
            assert!(!text.contains("</script"), "{name} contains </script");
            assert!(!text.contains("<!--"), "{name} contains <!--");
            assert!(!text.contains("%%"), "{name} contains a template marker");
        }
    }

    #[test]
    fn json_in_a_script_has_no_tag() {
        let v = json!({"a": "</script><!-- x"});
        let s = script_json(&v);
        assert!(!s.contains('<'));
        assert_eq!(serde_json::from_str::<Value>(&s).unwrap(), v);
    }
}
