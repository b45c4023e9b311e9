//! A known configuration trajectory `q(t)` of a generated human and the MVN clip it makes, for the
//! retargeting tests: segment world poses from the human model's own forward kinematics.
#![allow(dead_code)] // each test file uses a part
#![allow(clippy::unwrap_used, clippy::expect_used)]

use mrqp_dynamics::{Data, FrameKind as ModelFrameKind, Model, forward_kinematics, update_frame_placements};
use mrqp_human::{HumanModel, HumanParams, Segment, Sex, build_human};
use mrqp_mocap::mvnx::{MvnxVersion, MvnxWriteOptions, read_clip_from, write_mvnx_to};
use mrqp_mocap::retarget::subject_from_human;
use mrqp_mocap::testing::mvn_isb_offsets;
use mrqp_mocap::{Clip, ClipHeader, Frame, FrameKind, IsbOffsetSource, SourceFormat};
use mrqp_spatial::{Mat3, Quat, Vec3};
use mrqp_test_support::SplitMix64;
use std::f64::consts::TAU;

/// The human of the tests.
pub fn human() -> HumanModel {
    build_human(&HumanParams::new(1.75, 72.0, Sex::Male)).unwrap()
}

pub fn compile(h: &HumanModel) -> Model {
    Model::compile(&h.spec).unwrap()
}

/// `q_i(t) = c_i + A_i sin(ω_i t + φ_i)` for each revolute coordinate `i` (q index `7 + i`), and a walking,
/// turning, swaying pelvis.
#[derive(Clone, Debug)]
pub struct Known {
    pub c: Vec<f64>,
    pub amp: Vec<f64>,
    pub w: Vec<f64>,
    pub ph: Vec<f64>,
}

impl Known {
    /// Every coordinate oscillates inside its limits: centre at the middle of the limits, amplitude up to 70 %
    /// of the half range, 0.3 to 1.5 Hz.
    pub fn within_limits(model: &Model, seed: u64) -> Known {
        let mut rng = SplitMix64::new(seed);
        let (mut c, mut amp, mut w, mut ph) = (vec![], vec![], vec![], vec![]);
        for iq in 7..model.nq {
            let (lo, hi) = (model.lower_position_limit[iq], model.upper_position_limit[iq]);
            c.push(0.5 * (lo + hi));
            amp.push(0.5 * (hi - lo) * rng.range(0.35, 0.7));
            w.push(TAU * rng.range(0.3, 1.5));
            ph.push(rng.range(0.0, TAU));
        }
        Known { c, amp, w, ph }
    }

    /// Pelvis pose at `t`: forward at 0.9 m/s, turning, with small tilts and sway.
    pub fn root(&self, t: f64) -> (Vec3, Quat) {
        let yaw = 0.4 * (0.3 * t).sin() + 0.8 * t;
        let pitch = 0.08 * (1.7 * t).sin();
        let roll = 0.05 * (2.3 * t + 0.4).sin();
        let r = Mat3::from_rpy(roll, pitch, yaw);
        let p = Vec3::new(
            0.9 * t + 0.2,
            0.05 * (1.9 * t).sin(),
            0.95 + 0.02 * (3.8 * t).sin(),
        );
        (p, Quat::from_rotation(&r))
    }

    /// The configuration (nq) at `t`.
    pub fn q(&self, t: f64) -> Vec<f64> {
        let (p, r) = self.root(t);
        let mut q = vec![p.x, p.y, p.z, r.x, r.y, r.z, r.w];
        for i in 0..self.c.len() {
            q.push(self.c[i] + self.amp[i] * (self.w[i] * t + self.ph[i]).sin());
        }
        q
    }
    /// `q̇` of revolute coordinate `i` at `t`.
    pub fn dq(&self, i: usize, t: f64) -> f64 {
        self.amp[i] * self.w[i] * (self.w[i] * t + self.ph[i]).cos()
    }
    /// `q̈` of revolute coordinate `i` at `t`.
    pub fn ddq(&self, i: usize, t: f64) -> f64 {
        -self.amp[i] * self.w[i] * self.w[i] * (self.w[i] * t + self.ph[i]).sin()
    }
    /// `max |q⁽ⁿ⁾|` of revolute coordinate `i`.
    pub fn max_derivative(&self, i: usize, n: i32) -> f64 {
        self.amp[i] * self.w[i].powi(n)
    }
}

/// Segment orientations and positions of the model at `q`, MVN order.
pub fn segment_poses(model: &Model, data: &mut Data, q: &[f64]) -> (Vec<Quat>, Vec<Vec3>) {
    forward_kinematics(model, data, q).unwrap();
    update_frame_placements(model, data);
    let mut o = Vec::with_capacity(23);
    let mut p = Vec::with_capacity(23);
    for s in Segment::ALL {
        let fid = model.frame_id_of_kind(s.label(), ModelFrameKind::Body).unwrap();
        let m = data.world_from_frame[fid];
        o.push(Quat::from_rotation(&m.rotation));
        p.push(m.translation);
    }
    (o, p)
}

/// The clip of `q(t)` sampled at `rate` for `frames` frames: MVN-like frames (`index`, `time` rounded to
/// whole milliseconds), the subject with the model's geometry, MVN's usual ISB offsets.
pub fn clip_of(human: &HumanModel, q_at: &dyn Fn(f64) -> Vec<f64>, frames: usize, rate: f64) -> Clip {
    let model = compile(human);
    let mut data = Data::new(&model);
    let subject = subject_from_human(human, rate);
    let mut out = Vec::with_capacity(frames);
    for k in 0..frames {
        let t = k as f64 / rate;
        let (o, p) = segment_poses(&model, &mut data, &q_at(t));
        let mut f = Frame::new(FrameKind::Normal, 23);
        f.index = Some(k as i64);
        f.time_ms = (t * 1000.0).round();
        f.orientation = o;
        f.position = p;
        out.push(f);
    }
    Clip {
        header: ClipHeader {
            source: SourceFormat::Synthetic,
            mvn_version: None,
            mvn_build: None,
            comment: Some("known q(t)".to_string()),
            subject,
            isb_offsets: mvn_isb_offsets(),
            isb_offset_source: IsbOffsetSource::MvnDefault,
            special_frames: Vec::new(),
        },
        frames: out,
        fields: Vec::new(),
    }
}

/// Writes `clip` as MVNX `version` at full precision and reads it back.
pub fn through_mvnx(clip: &Clip, version: MvnxVersion) -> Clip {
    let opts = MvnxWriteOptions {
        version,
        decimals: None,
        ..Default::default()
    };
    let bytes = write_mvnx_to(Vec::new(), clip, &opts, "known.mvnx").unwrap();
    read_clip_from(&bytes[..], "known.mvnx").unwrap()
}

/// Rotation angle between two quaternions (rad).
pub fn angle_between(a: &Quat, b: &Quat) -> f64 {
    mrqp_spatial::log3(&a.to_rotation().transpose_mul(&b.to_rotation())).norm()
}
