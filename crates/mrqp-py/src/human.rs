//! `human(height_m, mass_kg, sex, segment_points=None)`: the MVN-compatible human of `mrqp-human` as a
//! `Model` and its URDF text (the one `cargo xtask human` writes), so that Pinocchio can load the same model.

use std::collections::BTreeMap;

use mrqp_dynamics::RootJoint;
use mrqp_human::{HumanParams, SegmentOverrides, Sex, build_human};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::dynamics::PyModel;
use crate::errors::{rust_err, urdf_err};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(human, m)?)?;
    Ok(())
}

/// Parses `"male"` / `"female"`.
pub(crate) fn sex(s: &str) -> PyResult<Sex> {
    Sex::parse(s).ok_or_else(|| PyValueError::new_err(format!("sex is '{s}'; give 'male' or 'female'")))
}

/// Segment points as `mrqp-human` takes them: `segment label -> [(point label, [x, y, z])]`.
pub(crate) type SegmentPoints = BTreeMap<String, Vec<(String, [f64; 3])>>;

/// Segment points in `mrqp-human`'s form from `{segment: {point: (x, y, z)}}` (or `{segment: [(point,
/// (x, y, z)), ...]}`), positions in m in the segment's frame, as an MVNX file's subject gives them.
fn segment_points(obj: &Bound<'_, PyAny>) -> PyResult<SegmentPoints> {
    let mut out = BTreeMap::new();
    let dict = obj.cast::<pyo3::types::PyDict>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "segment_points must be a dict {segment label: {point label: (x, y, z)}} (m, segment frame)",
        )
    })?;
    for (seg, points) in dict.iter() {
        let seg: String = seg.extract()?;
        let list: Vec<(String, [f64; 3])> = if let Ok(d) = points.cast::<pyo3::types::PyDict>() {
            d.iter()
                .map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<[f64; 3]>()?)))
                .collect::<PyResult<_>>()?
        } else {
            points.extract().map_err(|_| {
                PyValueError::new_err(format!(
                    "segment_points['{seg}'] must map point labels to (x, y, z) triples (m)"
                ))
            })?
        };
        out.insert(seg, list);
    }
    Ok(out)
}

/// The generated human (23 MVN segments, 22 joints × 3 revolute DoF, a free-flyer pelvis; de Leva's
/// segment masses and inertias scaled to `height_m` (m) and `mass_kg` (kg); `sex` `"male"` or `"female"`),
/// optionally with the segment points of an MVNX subject (`segment_points`, see `mvnx_segment_points`).
///
/// Returns `(model, urdf_text)`: the model is parsed from the URDF text, so its joint order and `q` layout
/// are the ones Pinocchio gives for `pin.buildModelFromXML(urdf_text, pin.JointModelFreeFlyer())`.
#[pyfunction]
#[pyo3(signature = (height_m, mass_kg, sex = "male", segment_points = None))]
fn human(
    height_m: f64,
    mass_kg: f64,
    sex: &str,
    segment_points: Option<&Bound<'_, PyAny>>,
) -> PyResult<(PyModel, String)> {
    let mut params = HumanParams::new(height_m, mass_kg, self::sex(sex)?);
    if let Some(points) = segment_points.filter(|p| !p.is_none()) {
        let points = self::segment_points(points)?;
        params = params.with_overrides(SegmentOverrides::from_segment_points(&points).map_err(rust_err)?);
    }
    let h = build_human(&params).map_err(rust_err)?;
    model_and_urdf(&h)
}

/// A generated human's URDF text and the model parsed from it (Pinocchio's joint order and `q` layout for
/// `buildModelFromXML(urdf, JointModelFreeFlyer())`).
pub(crate) fn model_and_urdf(h: &mrqp_human::HumanModel) -> PyResult<(PyModel, String)> {
    let urdf = mrqp_urdf::write_urdf(&h.spec).map_err(urdf_err)?;
    let parsed = mrqp_urdf::parse_str(&urdf, RootJoint::FreeFlyer).map_err(urdf_err)?;
    let model = mrqp_dynamics::Model::compile(&parsed.spec).map_err(rust_err)?;
    Ok((PyModel::new(model), urdf))
}
