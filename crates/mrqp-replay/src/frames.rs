//! A run's display frames: which ticks are shown, and at each, the world placement of every drawn link
//! (forward kinematics of the logged configuration), the contact arrows, the CoMs, the series, the grasp
//! flag and the QP status.

use mrqp_dynamics::spatial::{Quat, Se3, Vec3};
use mrqp_dynamics::{Data, FrameId, Model, center_of_mass, frame_placement, update_frame_placements};

use crate::log::Log;
use crate::{ArrowAt, Look, ReplayError, ReplayInput, RunInput};

/// The links drawn for one entity (frame ids in its model, names as the page knows them).
#[derive(Clone, Debug)]
pub(crate) struct Tracked {
    /// `(link name, body frame id)`.
    pub links: Vec<(String, FrameId)>,
}

/// The drawn links of one entity (or ghost) over a run's frames.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawnLinks {
    /// The log name (entity name or ghost prefix).
    pub name: String,
    /// The entity whose model and look it has.
    pub model: String,
    /// Drawn translucent (a ghost).
    pub ghost: bool,
    /// The links, in the page's order.
    pub links: Vec<String>,
    /// `poses[frame][link]`: world placement `[x, y, z, qx, qy, qz, qw]` (m; NaN where the logged
    /// configuration is not finite).
    pub poses: Vec<Vec<[f64; 7]>>,
    /// The entity's CoM per frame (m, world), for entities drawn with a CoM marker.
    pub com: Option<Vec<[f64; 3]>>,
}

impl DrawnLinks {
    /// Moves every drawn pose by `d` (m, world axes). For tests that must see a wrong page fail.
    pub fn translate(&mut self, d: [f64; 3]) {
        for frame in &mut self.poses {
            for p in frame.iter_mut() {
                for i in 0..3 {
                    p[i] += d[i];
                }
            }
        }
    }
}

/// One logged series shown in the side panel.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Series {
    pub key: String,
    pub label: String,
    pub unit: String,
    pub scale: f64,
    pub values: Vec<f64>,
}

/// A contact's arrow over a run's frames.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Arrow {
    pub contact: String,
    pub entity: String,
    /// Starts on the floor (a sole): drawn at the floor scale.
    pub floor: bool,
    /// `[px, py, pz, fx, fy, fz]` per frame: where it starts (m) and the force (N), world axes.
    pub frames: Vec<[f64; 6]>,
}

/// One run's display frames.
#[derive(Clone, Debug, PartialEq)]
pub struct RunData {
    /// The run's label.
    pub label: String,
    /// The log's file name.
    pub log_name: String,
    /// The time of each frame (s).
    pub times: Vec<f64>,
    /// The log row of each frame.
    pub rows: Vec<usize>,
    /// The drawn entities and ghosts present in the log.
    pub entities: Vec<DrawnLinks>,
    pub(crate) arrows: Vec<Arrow>,
    pub(crate) series: Vec<Series>,
    pub(crate) grasp: Vec<f64>,
    /// The QP status of each frame: the first unsuccessful status among the ticks since the previous
    /// frame, else the frame's own.
    pub(crate) status: Vec<String>,
    pub(crate) supports: Vec<(String, Vec<[f64; 2]>)>,
    /// What was wrong with the log, in words.
    pub warnings: Vec<String>,
    pub(crate) stopped: Option<String>,
    /// Ticks in the log.
    pub ticks: usize,
}

/// The series of the scenario logs shown in the side panel: column, label, unit, resolution.
const SERIES: [(&str, &str, &str, f64); 11] = [
    ("human_hand_error_m", "human hand error (vs mocap)", "m", 1e-6),
    ("human_com_error_m", "human CoM error (vs mocap)", "m", 1e-6),
    ("robot_pull_force_n", "robot pull force on the pole", "N", 1e-4),
    (
        "robot_right_hand_fx_n",
        "force x on the robot's right hand (Fig. 6)",
        "N",
        1e-4,
    ),
    ("robot_com_margin_m", "robot CoM margin in its support", "m", 1e-6),
    ("human_com_margin_m", "human CoM margin in its support", "m", 1e-6),
    (
        "robot_mirror_error_m",
        "robot hand error (vs mirror target)",
        "m",
        1e-6,
    ),
    ("step_time_us", "QP step time", "µs", 1e-2),
    ("robot_tilt_deg", "robot tilt (physics)", "°", 1e-4),
    ("human_tilt_deg", "human tilt (physics)", "°", 1e-4),
    ("robot_cop_margin_m", "robot CoP margin (physics)", "m", 1e-6),
];

/// QP statuses that mean a usable solution.
const SOLVED: [&str; 2] = ["Solved", "AlmostSolved"];

/// The rows shown: the first at or after each multiple of `1 / rate` from the first time, and the last.
pub(crate) fn sample_rows(t: &[f64], rate: f64) -> Vec<usize> {
    let dt = 1.0 / rate;
    let mut rows = Vec::new();
    let Some(t0) = t.iter().copied().find(|x| x.is_finite()) else {
        return rows;
    };
    let mut next = t0;
    let mut last_t = f64::NEG_INFINITY;
    let mut last_row = None;
    for (i, &ti) in t.iter().enumerate() {
        if !ti.is_finite() || ti <= last_t {
            continue;
        }
        last_t = ti;
        last_row = Some(i);
        if ti >= next - 1e-9 {
            rows.push(i);
            next = t0 + dt * (((ti - t0) / dt + 1e-6).floor() + 1.0);
        }
    }
    if let Some(l) = last_row
        && rows.last() != Some(&l)
    {
        rows.push(l);
    }
    rows
}

/// A placement as the page takes it: `[x, y, z, qx, qy, qz, qw]` (m; unit quaternion).
pub(crate) fn pose7(x: &Se3) -> [f64; 7] {
    let q = Quat::from_rotation(&x.rotation).normalized();
    let p = x.translation;
    [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
}

struct Kin<'a> {
    name: String,
    model: &'a Model,
    data: Data,
    q_cols: Option<Vec<&'a [f64]>>,
    q: Vec<f64>,
    ok: bool,
}

impl<'a> Kin<'a> {
    fn new(name: &str, model: &'a Model, log: &'a Log) -> Self {
        Kin {
            name: name.to_string(),
            model,
            data: Data::new(model),
            // Joint-named columns (`state_columns`), or the numbered ones of older logs (`<name>_q0`, ...).
            q_cols: log
                .columns_named(&crate::state_columns(name, model)[..model.nq])
                .or_else(|| log.columns_numbered(&format!("{name}_q"), model.nq)),
            q: vec![0.0; model.nq],
            ok: false,
        }
    }

    /// Forward kinematics at `row`; returns the CoM (m) or `None` when the entity is not in the log or its
    /// configuration is not finite there.
    fn at(&mut self, row: usize) -> Result<Option<Vec3>, ReplayError> {
        self.ok = false;
        let Some(cols) = &self.q_cols else {
            return Ok(None);
        };
        for (q, c) in self.q.iter_mut().zip(cols) {
            *q = c[row];
        }
        if !self.q.iter().all(|x| x.is_finite()) {
            return Ok(None);
        }
        let com = center_of_mass(self.model, &mut self.data, &self.q, None, None).map_err(|e| {
            ReplayError::Kinematics {
                entity: self.name.clone(),
                reason: e.to_string(),
            }
        })?;
        update_frame_placements(self.model, &mut self.data);
        self.ok = true;
        Ok(Some(com))
    }

    fn pose(&self, frame: FrameId) -> [f64; 7] {
        if !self.ok {
            return [f64::NAN; 7];
        }
        frame_placement(self.model, &self.data, frame).map_or([f64::NAN; 7], |x| pose7(&x))
    }
}

/// The display frames of run `r`. A log that cannot be read gives a run with no frame and the reason in
/// its warnings.
pub(crate) fn run_data(
    input: &ReplayInput,
    tracked: &[Tracked],
    r: &RunInput,
) -> Result<RunData, ReplayError> {
    let log_name = r.log.file_name().map_or_else(
        || r.log.display().to_string(),
        |n| n.to_string_lossy().to_string(),
    );
    let mut out = RunData {
        label: r.label.clone(),
        log_name: log_name.clone(),
        times: Vec::new(),
        rows: Vec::new(),
        entities: Vec::new(),
        arrows: Vec::new(),
        series: Vec::new(),
        grasp: Vec::new(),
        status: Vec::new(),
        supports: r.supports.clone(),
        warnings: Vec::new(),
        stopped: r.stopped.clone(),
        ticks: 0,
    };
    let log = match std::fs::read(&r.log) {
        Err(e) => {
            out.warnings
                .push(format!("{}: cannot be read ({e})", r.log.display()));
            return Ok(out);
        }
        Ok(bytes) => match Log::parse(&String::from_utf8_lossy(&bytes), &log_name) {
            None => {
                out.warnings.push(format!("{log_name}: empty (no header line)"));
                return Ok(out);
            }
            Some(l) => l,
        },
    };
    out.warnings.extend(log.warnings.iter().cloned());
    out.ticks = log.rows();
    let Some(t) = log.column("time_s") else {
        out.warnings.push(format!("{log_name}: no time_s column"));
        return Ok(out);
    };
    let rows = sample_rows(t, input.display_rate_hz);
    if rows.is_empty() {
        out.warnings.push(format!("{log_name}: no tick logged"));
    }
    out.times = rows.iter().map(|&i| t[i]).collect();

    // Entities and ghosts: (drawn name, model entity, ghost, tracked links).
    let mut kins = Vec::new();
    let mut drawn = Vec::new();
    for (e, tr) in input.entities.iter().zip(tracked) {
        let k = Kin::new(e.name, e.model, &log);
        if k.q_cols.is_some() {
            drawn.push((
                kins.len(),
                e.name.to_string(),
                false,
                tr,
                !matches!(e.look, Look::Cylinder),
            ));
            kins.push(k);
        }
    }
    for g in &input.ghosts {
        let Some((e, tr)) = input.entities.iter().zip(tracked).find(|(e, _)| e.name == g.of) else {
            return Err(ReplayError::Input(format!(
                "ghost {} is of {}, which is not an entity",
                g.prefix, g.of
            )));
        };
        let k = Kin::new(g.prefix, e.model, &log);
        if k.q_cols.is_some() {
            drawn.push((kins.len(), e.name.to_string(), true, tr, false));
            kins.push(k);
        }
    }
    let names: Vec<String> = kins.iter().map(|k| k.name.clone()).collect();
    let mut entities: Vec<DrawnLinks> = drawn
        .iter()
        .map(|(ki, model, ghost, tr, with_com)| DrawnLinks {
            name: names[*ki].clone(),
            model: model.clone(),
            ghost: *ghost,
            links: tr.links.iter().map(|(n, _)| n.clone()).collect(),
            poses: Vec::with_capacity(rows.len()),
            com: with_com.then(|| Vec::with_capacity(rows.len())),
        })
        .collect();

    // Contacts: the wrench columns and, for frame arrows, the frame.
    const WRENCH: [&str; 6] = ["fx_n", "fy_n", "fz_n", "nx_nm", "ny_nm", "nz_nm"];
    let mut arrows = Vec::new();
    for c in &input.contacts {
        let Some(cols) = log.columns_suffixed(&c.contact, &WRENCH) else {
            continue;
        };
        let at = match &c.at {
            ArrowAt::Floor => None,
            ArrowAt::Frame(f) => {
                let Some(ki) = kins.iter().position(|k| k.name == c.entity) else {
                    continue;
                };
                let Some(fid) = kins[ki].model.frame_id(f) else {
                    return Err(ReplayError::Input(format!(
                        "contact {}: {} has no frame {f}",
                        c.contact, c.entity
                    )));
                };
                Some((ki, fid))
            }
        };
        arrows.push((c, cols, at, Vec::with_capacity(rows.len())));
    }

    for &row in &rows {
        let mut coms = Vec::with_capacity(kins.len());
        for k in kins.iter_mut() {
            coms.push(k.at(row)?);
        }
        for (d, (ki, _, _, tr, _)) in entities.iter_mut().zip(&drawn) {
            d.poses
                .push(tr.links.iter().map(|(_, f)| kins[*ki].pose(*f)).collect());
            if let Some(c) = d.com.as_mut() {
                c.push(coms[*ki].map_or([f64::NAN; 3], |v| [v.x, v.y, v.z]));
            }
        }
        for (_, cols, at, frames) in arrows.iter_mut() {
            let w: Vec<f64> = cols.iter().map(|c| c[row]).collect();
            let p = match at {
                None if w[2].abs() > 1e-9 => [-w[4] / w[2], w[3] / w[2], 0.0],
                None => [f64::NAN; 3],
                Some((ki, fid)) => {
                    let x = kins[*ki].pose(*fid);
                    [x[0], x[1], x[2]]
                }
            };
            frames.push([p[0], p[1], p[2], w[0], w[1], w[2]]);
        }
    }
    out.entities = entities;
    out.arrows = arrows
        .into_iter()
        .map(|(c, _, _, frames)| Arrow {
            contact: c.contact.clone(),
            entity: c.entity.clone(),
            floor: c.at == ArrowAt::Floor,
            frames,
        })
        .collect();
    for (key, label, unit, scale) in SERIES {
        if let Some(col) = log.column(key)
            && col.iter().any(|x| x.is_finite())
        {
            out.series.push(Series {
                key: key.to_string(),
                label: label.to_string(),
                unit: unit.to_string(),
                scale,
                values: rows.iter().map(|&i| col[i]).collect(),
            });
        }
    }
    if let Some(g) = log.column("grasp") {
        out.grasp = rows.iter().map(|&i| g[i]).collect();
    }
    if log.status.len() == log.rows() && !log.status.is_empty() {
        let mut from = 0;
        for &row in &rows {
            let window = &log.status[from..=row];
            let worst = window
                .iter()
                .find(|s| !SOLVED.contains(&s.as_str()))
                .unwrap_or(&log.status[row]);
            out.status.push(worst.clone());
            from = row + 1;
        }
    }
    out.rows = rows;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_takes_the_ticks_on_the_display_grid_and_the_last() {
        let t: Vec<f64> = (0..=21).map(|k| k as f64 * 0.005).collect();
        assert_eq!(sample_rows(&t, 50.0), [0, 4, 8, 12, 16, 20, 21]);
        // 1 kHz: every 20th tick.
        let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.001).collect();
        assert_eq!(sample_rows(&t, 50.0), [0, 20, 40, 60, 80, 100]);
        // Gaps, NaN and times going back are skipped.
        let t = [0.0, f64::NAN, 0.01, 0.005, 0.05, 0.2];
        assert_eq!(sample_rows(&t, 50.0), [0, 4, 5]);
        assert!(sample_rows(&[], 50.0).is_empty());
        assert!(sample_rows(&[f64::NAN], 50.0).is_empty());
    }
}
