//! `cargo xtask dynamics --urdf FILE --states STATES.json --out OUT.json`: the dynamics of a URDF (free-flyer
//! root) evaluated on given states, in Pinocchio's conventions, for comparison with other libraries.
//!
//! Input, `STATES.json`:
//! ```text
//! {"frames": ["<link>", ...],                      links whose placement and Jacobian are wanted (may be empty)
//!  "states": [{"q": [nq], "v": [nv], "a": [nv], "tau": [nv]}, ...]}
//! ```
//! Output, `OUT.json` (matrices are nested arrays of rows, `[[row 0], [row 1], ...]`):
//! ```text
//! {"nq", "nv", "joint_names": [non-root joints, in q order],
//!  "results": [{"rnea": rnea(q, v, a), "nle": nonLinearEffects(q, v), "crba": crba(q) (nv x nv),
//!               "aba": aba(q, v, tau)            left out when M is singular, with "aba_skipped": reason,
//!               "com": centerOfMass(q), "jcom": jacobianCenterOfMass(q) (3 x nv),
//!               "frames": {"<link>": {"translation": [3], "rotation": (3 x 3, world <- link),
//!                                     "jacobian_world_aligned": (6 x nv, LOCAL_WORLD_ALIGNED, [linear; angular])}}}]}
//! ```
//! `M` counts as singular when its 2-norm condition number exceeds [`SINGULAR_CONDITION`] (the threshold of
//! the golden fixtures) or when ABA meets a vanishing pivot.
//!
//! JSON has no NaN: the `NaN`, `Infinity` and `-Infinity` tokens that Python's `json` writes are read as
//! non-finite values, so that the error names the state and the entry instead of a parse position.

use std::fs;
use std::path::Path;

use anyhow::{Context, Result, bail};
use faer::Mat;
use mrqp_dynamics::{
    Data, DynamicsError, FrameId, FrameKind, Model, ReferenceFrame, RootJoint, aba, center_of_mass,
    compute_joint_jacobians, crba, frame_jacobian, jacobian_center_of_mass, nonlinear_effects, rnea,
    update_frame_placements,
};
use serde_json::{Map, Value, json};

/// Condition number of `M` above which ABA is not evaluated (as in `fixtures/dynamics`).
pub const SINGULAR_CONDITION: f64 = 1e12;

/// One state of `STATES.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Configuration (nq).
    pub q: Vec<f64>,
    /// Velocity (nv).
    pub v: Vec<f64>,
    /// Acceleration (nv).
    pub a: Vec<f64>,
    /// Torques for ABA (nv).
    pub tau: Vec<f64>,
}

/// The contents of `STATES.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct States {
    /// Link names.
    pub frames: Vec<String>,
    /// The states.
    pub states: Vec<State>,
}

/// Replaces the bare tokens `NaN`, `Infinity` and `-Infinity` (outside strings) by a marker string that
/// [`parse_states`] reads as a non-finite number.
fn mark_non_finite(text: &str) -> String {
    // A JSON string holding a NUL character, which no link name or number can be.
    const MARK: &str = "\"\\u0000nonfinite\"";
    let mut out = String::with_capacity(text.len());
    let mut in_string = false;
    let mut escaped = false;
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if in_string {
            out.push(c);
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
            rest = &rest[c.len_utf8()..];
            continue;
        }
        if c == '"' {
            in_string = true;
        } else {
            let token = ["-Infinity", "Infinity", "NaN"]
                .into_iter()
                .find(|t| rest.starts_with(t));
            if let Some(t) = token {
                out.push_str(MARK);
                rest = &rest[t.len()..];
                continue;
            }
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

fn is_marker(v: &Value) -> bool {
    v.as_str() == Some("\u{0}nonfinite")
}

fn vector(state: usize, name: &str, v: Option<&Value>) -> Result<Vec<f64>> {
    let Some(v) = v else {
        bail!("state {state}: `{name}` is missing (each state needs q, v, a and tau)");
    };
    let Some(items) = v.as_array() else {
        bail!("state {state}: `{name}` must be an array of numbers");
    };
    items
        .iter()
        .enumerate()
        .map(|(k, x)| match x.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ if is_marker(x) => bail!("state {state}: {name}[{k}] is NaN or infinite"),
            _ => bail!("state {state}: {name}[{k}] is not a number ({x})"),
        })
        .collect()
}

/// Parses the text of `STATES.json`.
pub fn parse_states(text: &str) -> Result<States> {
    let doc: Value = serde_json::from_str(&mark_non_finite(text)).context("not valid JSON")?;
    let Some(obj) = doc.as_object() else {
        bail!("expected an object {{\"frames\": [...], \"states\": [...]}}");
    };
    for key in obj.keys() {
        if key != "frames" && key != "states" {
            bail!("unexpected key `{key}` (expected `frames` and `states`)");
        }
    }
    let mut frames = Vec::new();
    if let Some(f) = obj.get("frames") {
        let Some(items) = f.as_array() else {
            bail!("`frames` must be an array of link names");
        };
        for (k, name) in items.iter().enumerate() {
            let Some(name) = name.as_str() else {
                bail!("frames[{k}] is not a string ({name})");
            };
            if frames.iter().any(|n| n == name) {
                bail!("frames[{k}]: link `{name}` is listed twice");
            }
            frames.push(name.to_string());
        }
    }
    let Some(items) = obj.get("states").and_then(Value::as_array) else {
        bail!("`states` must be an array of {{\"q\", \"v\", \"a\", \"tau\"}} objects");
    };
    let mut states = Vec::with_capacity(items.len());
    for (i, s) in items.iter().enumerate() {
        let Some(s) = s.as_object() else {
            bail!("state {i}: expected an object {{\"q\", \"v\", \"a\", \"tau\"}}");
        };
        for key in s.keys() {
            if !["q", "v", "a", "tau"].contains(&key.as_str()) {
                bail!("state {i}: unexpected key `{key}` (expected q, v, a, tau)");
            }
        }
        states.push(State {
            q: vector(i, "q", s.get("q"))?,
            v: vector(i, "v", s.get("v"))?,
            a: vector(i, "a", s.get("a"))?,
            tau: vector(i, "tau", s.get("tau"))?,
        });
    }
    Ok(States { frames, states })
}

/// The BODY frames of the requested links; the error names the link that is not one.
pub fn link_frames(model: &Model, names: &[String]) -> Result<Vec<FrameId>> {
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            if let Some(id) = model.frame_id_of_kind(name, FrameKind::Body) {
                return Ok(id);
            }
            let other = model.frames.iter().find(|f| &f.name == name);
            let links: Vec<&str> = model
                .frames
                .iter()
                .filter(|f| f.kind == FrameKind::Body)
                .map(|f| f.name.as_str())
                .collect();
            let shown = links.len().min(12);
            let more = if links.len() > shown { ", ..." } else { "" };
            match other {
                Some(f) => bail!(
                    "frames[{k}]: `{name}` is a {:?} frame, not a link of the model",
                    f.kind
                ),
                None => bail!(
                    "frames[{k}]: no link named `{name}` in the model ({} links: {}{more})",
                    links.len(),
                    links[..shown].join(", ")
                ),
            }
        })
        .collect()
}

fn rows(m: faer::MatRef<'_, f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|r| Value::Array((0..m.ncols()).map(|c| json!(m[(r, c)])).collect()))
            .collect(),
    )
}

/// 2-norm condition number of a symmetric matrix (`inf` when singular or when the eigenvalues fail).
pub fn condition_number(m: faer::MatRef<'_, f64>) -> f64 {
    match m.self_adjoint_eigenvalues(faer::Side::Lower) {
        Ok(ev) if !ev.is_empty() => {
            let abs: Vec<f64> = ev.iter().map(|x| x.abs()).collect();
            let hi = abs.iter().copied().fold(0.0, f64::max);
            let lo = abs.iter().copied().fold(f64::INFINITY, f64::min);
            if lo > 0.0 && hi.is_finite() {
                hi / lo
            } else {
                f64::INFINITY
            }
        }
        Ok(_) => 1.0,
        Err(_) => f64::INFINITY,
    }
}

fn check_lengths(model: &Model, i: usize, s: &State) -> Result<()> {
    for (name, v, n, what) in [
        ("q", &s.q, model.nq, "nq"),
        ("v", &s.v, model.nv, "nv"),
        ("a", &s.a, model.nv, "nv"),
        ("tau", &s.tau, model.nv, "nv"),
    ] {
        if v.len() != n {
            bail!("state {i}: {name} has {} entries, expected {what} = {n}", v.len());
        }
    }
    Ok(())
}

/// Evaluates one state; the second value is the warning when ABA was left out.
fn evaluate_state(
    model: &Model,
    data: &mut Data,
    frames: &[(String, FrameId)],
    s: &State,
) -> Result<(Value, Option<String>), DynamicsError> {
    let mut out = Map::new();
    rnea(model, data, &s.q, &s.v, &s.a)?;
    out.insert("rnea".into(), json!(data.tau));
    nonlinear_effects(model, data, &s.q, &s.v)?;
    out.insert("nle".into(), json!(data.tau));
    crba(model, data, &s.q)?;
    out.insert("crba".into(), rows(data.mass_matrix()));
    let cond = condition_number(data.mass_matrix());
    let skipped = if cond > SINGULAR_CONDITION || !cond.is_finite() {
        Some(format!(
            "mass matrix is singular or ill-conditioned (condition number {cond:.4e} > {SINGULAR_CONDITION:e}): \
             zero-mass moving bodies?"
        ))
    } else {
        match aba(model, data, &s.q, &s.v, &s.tau) {
            Ok(()) if data.ddq.iter().all(|x| x.is_finite()) => {
                out.insert("aba".into(), json!(data.ddq));
                None
            }
            Ok(()) => Some("aba gave non-finite accelerations".to_string()),
            Err(e @ DynamicsError::SingularMassMatrix { .. }) => Some(e.to_string()),
            Err(e) => return Err(e),
        }
    };
    if let Some(reason) = &skipped {
        out.insert("aba_skipped".into(), json!(reason));
    }
    let com = center_of_mass(model, data, &s.q, None, None)?;
    out.insert("com".into(), json!([com.x, com.y, com.z]));
    jacobian_center_of_mass(model, data, &s.q)?;
    out.insert("jcom".into(), rows(data.com_jacobian()));
    compute_joint_jacobians(model, data, &s.q)?;
    update_frame_placements(model, data);
    let mut jac = Mat::<f64>::zeros(6, model.nv);
    let mut fr = Map::new();
    for (name, id) in frames {
        let p = data.world_from_frame[*id];
        frame_jacobian(model, data, *id, ReferenceFrame::LocalWorldAligned, jac.as_mut())?;
        let t = p.translation;
        fr.insert(
            name.clone(),
            json!({
                "translation": [t.x, t.y, t.z],
                "rotation": p.rotation.m,
                "jacobian_world_aligned": rows(jac.as_ref()),
            }),
        );
    }
    out.insert("frames".into(), Value::Object(fr));
    Ok((Value::Object(out), skipped))
}

/// Evaluates the states on the model; returns `OUT.json` and the warnings.
pub fn evaluate(model: &Model, states: &States) -> Result<(Value, Vec<String>)> {
    let ids = link_frames(model, &states.frames)?;
    let frames: Vec<(String, FrameId)> = states.frames.iter().cloned().zip(ids).collect();
    for (i, s) in states.states.iter().enumerate() {
        check_lengths(model, i, s)?;
    }
    let mut data = Data::new(model);
    let mut results = Vec::with_capacity(states.states.len());
    let mut warnings = Vec::new();
    for (i, s) in states.states.iter().enumerate() {
        let (r, skipped) =
            evaluate_state(model, &mut data, &frames, s).with_context(|| format!("state {i}"))?;
        if let Some(w) = skipped {
            warnings.push(format!("state {i}: aba left out: {w}"));
        }
        results.push(r);
    }
    let first = if model.has_free_flyer() { 2 } else { 1 };
    let joint_names: Vec<&str> = model.names.iter().skip(first).map(String::as_str).collect();
    let out = json!({
        "nq": model.nq,
        "nv": model.nv,
        "joint_names": joint_names,
        "results": results,
    });
    Ok((out, warnings))
}

/// `cargo xtask dynamics`.
pub fn run(urdf: &Path, states_path: &Path, out_path: &Path) -> Result<()> {
    let loaded = mrqp_urdf::load_file(urdf, RootJoint::FreeFlyer)
        .with_context(|| format!("loading the URDF {}", urdf.display()))?;
    let model = Model::compile(&loaded.spec).with_context(|| format!("compiling {}", urdf.display()))?;
    let text =
        fs::read_to_string(states_path).with_context(|| format!("reading {}", states_path.display()))?;
    let states = parse_states(&text).with_context(|| format!("{}", states_path.display()))?;
    let (out, warnings) = evaluate(&model, &states).with_context(|| format!("{}", states_path.display()))?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let mut text = serde_json::to_string(&out).context("serialising the results")?;
    text.push('\n');
    crate::write_atomic(out_path, text.as_bytes())?;
    println!(
        "dynamics: {} (nq {}, nv {}): {} states, {} frames -> {}",
        urdf.display(),
        model.nq,
        model.nv,
        states.states.len(),
        states.frames.len(),
        out_path.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_tokens_are_marked_outside_strings_only() {
        let t = r#"{"frames": ["NaN\"Infinity"], "states": [{"q": [NaN, -Infinity, 1, Infinity]}]}"#;
        let m = mark_non_finite(t);
        let v: Value = serde_json::from_str(&m).unwrap();
        assert_eq!(v["frames"][0], "NaN\"Infinity");
        let q = v["states"][0]["q"].as_array().unwrap();
        assert!(is_marker(&q[0]) && is_marker(&q[1]) && is_marker(&q[3]));
        assert_eq!(q[2], 1);
    }

    #[test]
    fn states_errors_name_the_state_and_entry() {
        let ok = r#"{"frames": ["a"], "states": [{"q": [1], "v": [], "a": [], "tau": []}]}"#;
        let s = parse_states(ok).unwrap();
        assert_eq!(s.frames, ["a"]);
        assert_eq!(s.states[0].q, [1.0]);
        let err = |t: &str| format!("{:#}", parse_states(t).unwrap_err());
        let e = err(
            r#"{"states": [{"q": [1], "v": [], "a": [], "tau": []}, {"q": [0, NaN], "v": [], "a": [], "tau": []}]}"#,
        );
        assert!(e.contains("state 1: q[1] is NaN or infinite"), "{e}");
        let e = err(r#"{"states": [{"q": [1], "v": ["x"], "a": [], "tau": []}]}"#);
        assert!(e.contains("state 0: v[0] is not a number"), "{e}");
        let e = err(r#"{"states": [{"q": [1], "v": [], "a": []}]}"#);
        assert!(e.contains("state 0: `tau` is missing"), "{e}");
        let e = err(r#"{"states": [{"q": [1], "v": [], "a": [], "tau": [], "dq": []}]}"#);
        assert!(e.contains("unexpected key `dq`"), "{e}");
        let e = err(r#"{"frames": ["a", "a"], "states": []}"#);
        assert!(e.contains("listed twice"), "{e}");
        let e = err(r#"{"frames": []}"#);
        assert!(e.contains("`states` must be an array"), "{e}");
        let e = err("[1, 2");
        assert!(e.contains("not valid JSON"), "{e}");
    }

    #[test]
    fn condition_number_of_simple_matrices() {
        let m = Mat::<f64>::from_fn(2, 2, |r, c| if r == c { [1.0, 4.0][r] } else { 0.0 });
        assert!((condition_number(m.as_ref()) - 4.0).abs() < 1e-12);
        let s = Mat::<f64>::from_fn(2, 2, |_, _| 1.0);
        assert!(condition_number(s.as_ref()) > SINGULAR_CONDITION);
    }
}
