//! [`WholeBodyIk`]: regularised Gauss–Newton inverse kinematics of the generated human (see the module
//! documentation of [`crate::synth`] for the math).

use mrqp_dynamics::spatial::{Se3, Vec3, log3};
use mrqp_dynamics::{
    Data, FrameId, FrameKind, JointType, Model, ReferenceFrame, frame_jacobian, frame_placement, integrate,
    jacobian_center_of_mass,
};
use mrqp_human::{HumanModel, JointKind, MvnJoint};

use super::SynthError;
use super::linalg::cholesky_solve;

/// The four contact frames the IK constrains, in [`IkTargets::contacts`] order.
pub const IK_FRAMES: [&str; 4] = ["RightSole", "LeftSole", "RightPalm", "LeftPalm"];

/// Weights and stopping rules of [`WholeBodyIk`].
#[derive(Clone, Debug, PartialEq)]
pub struct IkWeights {
    /// Weight of the 6-D pose residuals of the soles and palms (m and rad).
    pub contact: f64,
    /// Weight of the horizontal CoM residual (m).
    pub com: f64,
    /// Weight of the pelvis position residual (m), when [`IkTargets::pelvis`] is set.
    pub pelvis: f64,
    /// Scale of the posture regularisation (rad); each joint's weight is this times
    /// [`posture_factor`] of its kind.
    pub posture: f64,
    /// Weight (relative to each joint's posture weight) of staying near the configuration the solve started
    /// from (the previous frame when warm-started).
    pub continuity: f64,
    /// Levenberg–Marquardt damping added to every diagonal entry of the normal equations.
    pub damping: f64,
    /// Largest change of one coordinate per iteration (rad or m).
    pub max_step: f64,
    /// Stop when the largest coordinate change of an iteration falls below this (rad or m).
    pub tolerance: f64,
    /// Iteration budget of one [`WholeBodyIk::solve`].
    pub max_iterations: usize,
}

impl Default for IkWeights {
    fn default() -> Self {
        IkWeights {
            contact: 1e2,
            com: 1.0,
            pelvis: 1e-2,
            posture: 1e-4,
            continuity: 0.0,
            damping: 1e-10,
            max_step: 0.1,
            tolerance: 1e-11,
            max_iterations: 400,
        }
    }
}

/// Relative posture weight of a joint kind: the kinds a standing person moves freely (ankles, shoulders,
/// elbows) cost little, the ones it keeps still (toes, neck, clavicles, knees) cost more.
pub fn posture_factor(kind: JointKind) -> f64 {
    match kind {
        JointKind::Ankle => 0.2,
        JointKind::Shoulder | JointKind::Elbow => 0.5,
        JointKind::Hip | JointKind::Wrist => 1.0,
        JointKind::Spine => 3.0,
        JointKind::Knee => 4.0,
        JointKind::Neck | JointKind::Clavicle => 5.0,
        JointKind::BallFoot => 20.0,
    }
}

/// Targets of one IK solve, all in the world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct IkTargets {
    /// Placements of the contact frames [`IK_FRAMES`] (soles, then palms).
    pub contacts: [Se3; 4],
    /// Horizontal position `(x, y)` of the whole-body centre of mass (m).
    pub com_xy: [f64; 2],
    /// Position of the pelvis origin (m), optional.
    pub pelvis: Option<Vec3>,
}

/// What a solve reached.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IkReport {
    /// Iterations used.
    pub iterations: usize,
    /// Largest contact-frame position error (m).
    pub position_error: f64,
    /// Largest contact-frame orientation error (rad).
    pub rotation_error: f64,
    /// Horizontal CoM error (m).
    pub com_error: f64,
    /// Coordinates held at a joint limit in the last iteration.
    pub at_limits: usize,
}

/// Whole-body IK on a generated human: both soles and palms on 6-D targets, the horizontal CoM on a target,
/// optionally the pelvis position, and a posture regularisation towards a reference configuration, with the
/// model's joint limits enforced.
#[derive(Clone, Debug)]
pub struct WholeBodyIk {
    model: Model,
    data: Data,
    weights: IkWeights,
    frames: [FrameId; 4],
    pelvis_frame: FrameId,
    /// [`posture_factor`] of each velocity coordinate (0 on the free-flyer).
    posture_factor: Vec<f64>,
    /// Posture weight of each velocity coordinate: the factor times [`IkWeights::posture`].
    posture_weight: Vec<f64>,
    /// `(q index, v index)` of every revolute coordinate.
    revolutes: Vec<(usize, usize)>,
    reference: Vec<f64>,
    // Scratch.
    start: Vec<f64>,
    jac: Vec<f64>,
    h: Vec<f64>,
    h_work: Vec<f64>,
    g: Vec<f64>,
    dq: Vec<f64>,
    q_next: Vec<f64>,
    fixed: Vec<Option<f64>>,
}

fn check_weights(w: &IkWeights) -> Result<(), SynthError> {
    for (name, v) in [
        ("contact", w.contact),
        ("com", w.com),
        ("pelvis", w.pelvis),
        ("posture", w.posture),
        ("continuity", w.continuity),
        ("damping", w.damping),
        ("max_step", w.max_step),
        ("tolerance", w.tolerance),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(SynthError::InvalidSetting {
                problem: format!("IK weight `{name}` = {v} must be finite and non-negative"),
            });
        }
    }
    if w.max_step <= 0.0 || w.max_iterations == 0 {
        return Err(SynthError::InvalidSetting {
            problem: "the IK needs a positive step bound and at least one iteration".to_string(),
        });
    }
    Ok(())
}

fn mismatch(problem: impl Into<String>) -> SynthError {
    SynthError::ModelMismatch {
        problem: problem.into(),
    }
}

impl WholeBodyIk {
    /// An IK for `human` with posture reference `reference` (nq).
    ///
    /// Errors: the model does not compile or lacks a contact frame, a joint is not one of the human's,
    /// `reference` has the wrong length or is not a valid configuration, or a weight is negative or not
    /// finite.
    pub fn new(human: &HumanModel, reference: &[f64], weights: IkWeights) -> Result<Self, SynthError> {
        let model = Model::compile(&human.spec)?;
        let data = Data::new(&model);
        check_weights(&weights)?;
        if !model.has_free_flyer() {
            return Err(mismatch("the human model has no free-flyer root"));
        }
        let mut frames = [0; 4];
        for (k, name) in IK_FRAMES.iter().enumerate() {
            frames[k] = model
                .frame_id_of_kind(name, FrameKind::Operational)
                .ok_or_else(|| mismatch(format!("the human model has no contact frame `{name}`")))?;
        }
        let pelvis_frame = model
            .frame_id_of_kind("Pelvis", FrameKind::Body)
            .ok_or_else(|| mismatch("the human model has no `Pelvis` link"))?;
        let mut factor = vec![0.0; model.nv];
        let mut revolutes = Vec::with_capacity(model.nv);
        for j in 2..model.njoints {
            if !matches!(model.joints[j], JointType::Revolute(_)) {
                return Err(mismatch(format!(
                    "joint `{}` is not a bounded revolute",
                    model.names[j]
                )));
            }
            let name = &model.names[j];
            let label = name.rsplit_once("_rot").map(|(l, _)| l).unwrap_or(name);
            let joint = MvnJoint::from_label(label)
                .ok_or_else(|| mismatch(format!("joint `{name}` is not a DoF of an MVN joint")))?;
            factor[model.idx_v[j]] = posture_factor(joint.kind());
            revolutes.push((model.idx_q[j], model.idx_v[j]));
        }
        let mut ik = WholeBodyIk {
            jac: vec![0.0; 6 * model.nv],
            h: vec![0.0; model.nv * model.nv],
            h_work: vec![0.0; model.nv * model.nv],
            g: vec![0.0; model.nv],
            dq: vec![0.0; model.nv],
            q_next: vec![0.0; model.nq],
            fixed: vec![None; model.nv],
            reference: Vec::new(),
            start: vec![0.0; model.nq],
            model,
            data,
            frames,
            pelvis_frame,
            posture_weight: factor.iter().map(|f| f * weights.posture).collect(),
            posture_factor: factor,
            weights,
            revolutes,
        };
        ik.set_reference(reference)?;
        Ok(ik)
    }

    /// The compiled human model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The weights.
    pub fn weights(&self) -> &IkWeights {
        &self.weights
    }

    /// Replaces the weights (checked as in [`WholeBodyIk::new`]).
    pub fn set_weights(&mut self, weights: IkWeights) -> Result<(), SynthError> {
        check_weights(&weights)?;
        self.posture_weight
            .iter_mut()
            .zip(&self.posture_factor)
            .for_each(|(p, f)| *p = weights.posture * f);
        self.weights = weights;
        Ok(())
    }

    /// The posture reference (nq).
    pub fn reference(&self) -> &[f64] {
        &self.reference
    }

    /// Replaces the posture reference (nq; only its joint coordinates are used).
    pub fn set_reference(&mut self, reference: &[f64]) -> Result<(), SynthError> {
        self.check_configuration(reference)?;
        self.reference = reference.to_vec();
        Ok(())
    }

    fn check_configuration(&self, q: &[f64]) -> Result<(), SynthError> {
        if q.len() != self.model.nq {
            return Err(SynthError::InvalidSetting {
                problem: format!(
                    "a configuration of {} values, expected {}",
                    q.len(),
                    self.model.nq
                ),
            });
        }
        if q.iter().any(|x| !x.is_finite()) {
            return Err(SynthError::InvalidSetting {
                problem: "a configuration with non-finite values".to_string(),
            });
        }
        Ok(())
    }

    /// Adds `w Jᵀ J` and `w Jᵀ e` of the rows `rows` of the 6 × nv column-major Jacobian in `self.jac`.
    fn accumulate(&mut self, rows: std::ops::Range<usize>, e: &[f64], w: f64) {
        let nv = self.model.nv;
        for (r, &er) in rows.zip(e) {
            for a in 0..nv {
                let ja = self.jac[6 * a + r];
                if ja == 0.0 {
                    continue;
                }
                self.g[a] += w * ja * er;
                let row = &mut self.h[a * nv..(a + 1) * nv];
                for b in 0..nv {
                    row[b] += w * ja * self.jac[6 * b + r];
                }
            }
        }
    }

    /// Errors of the contact frames and the CoM at the kinematics in `self.data` (after
    /// [`jacobian_center_of_mass`]).
    fn errors(&self, targets: &IkTargets) -> Result<(f64, f64, f64), SynthError> {
        let (mut pe, mut re) = (0.0f64, 0.0f64);
        for k in 0..4 {
            let m = frame_placement(&self.model, &self.data, self.frames[k])?;
            pe = pe.max((targets.contacts[k].translation - m.translation).norm());
            re = re.max(log3(&m.rotation.transpose_mul(&targets.contacts[k].rotation)).norm());
        }
        let c = self.data.com();
        let ce = ((targets.com_xy[0] - c.x).powi(2) + (targets.com_xy[1] - c.y).powi(2)).sqrt();
        Ok((pe, re, ce))
    }

    /// Moves `q` (nq, the warm start) to the configuration that best meets `targets`, within the joint
    /// limits. Converges when the largest coordinate change of an iteration is below
    /// [`IkWeights::tolerance`]; errors with [`SynthError::IkNotConverged`] when the budget runs out first
    /// (`q` then holds the last iterate).
    pub fn solve(&mut self, q: &mut [f64], targets: &IkTargets) -> Result<IkReport, SynthError> {
        self.check_configuration(q)?;
        let finite = targets.contacts.iter().all(Se3::is_finite)
            && targets.com_xy.iter().all(|x| x.is_finite())
            && targets.pelvis.is_none_or(|p| p.is_finite());
        if !finite {
            return Err(SynthError::InvalidSetting {
                problem: "IK targets must be finite".to_string(),
            });
        }
        let nv = self.model.nv;
        let w = self.weights.clone();
        let mut report = IkReport::default();
        self.start.copy_from_slice(q);
        for it in 0..w.max_iterations {
            let com = jacobian_center_of_mass(&self.model, &mut self.data, q)?;
            self.h.fill(0.0);
            self.g.fill(0.0);
            // Contact frames: e = [p* − p; R ω_local], ω_local = log(Rᵀ R*), LOCAL_WORLD_ALIGNED Jacobian.
            for k in 0..4 {
                let m = frame_placement(&self.model, &self.data, self.frames[k])?;
                let t = &targets.contacts[k];
                let dp = t.translation - m.translation;
                let dw = m.rotation * log3(&m.rotation.transpose_mul(&t.rotation));
                frame_jacobian(
                    &self.model,
                    &self.data,
                    self.frames[k],
                    ReferenceFrame::LocalWorldAligned,
                    faer::MatMut::from_column_major_slice_mut(&mut self.jac, 6, nv),
                )?;
                let e = [dp.x, dp.y, dp.z, dw.x, dw.y, dw.z];
                self.accumulate(0..6, &e, w.contact);
            }
            // Horizontal CoM: the first two rows of J_com, copied into the Jacobian scratch.
            {
                let jcom = self.data.com_jacobian();
                for c in 0..nv {
                    self.jac[6 * c] = jcom[(0, c)];
                    self.jac[6 * c + 1] = jcom[(1, c)];
                }
            }
            let e = [targets.com_xy[0] - com.x, targets.com_xy[1] - com.y];
            self.accumulate(0..2, &e, w.com);
            if let Some(p) = targets.pelvis {
                let m = frame_placement(&self.model, &self.data, self.pelvis_frame)?;
                frame_jacobian(
                    &self.model,
                    &self.data,
                    self.pelvis_frame,
                    ReferenceFrame::LocalWorldAligned,
                    faer::MatMut::from_column_major_slice_mut(&mut self.jac, 6, nv),
                )?;
                let d = p - m.translation;
                self.accumulate(0..3, &[d.x, d.y, d.z], w.pelvis);
            }
            // Posture: w_k (q_ref,k − q_k − dq_k)².
            for &(iq, iv) in &self.revolutes {
                let pw = self.posture_weight[iv];
                let cw = pw * w.continuity;
                self.h[iv * nv + iv] += pw + cw;
                self.g[iv] += pw * (self.reference[iq] - q[iq]) + cw * (self.start[iq] - q[iq]);
            }
            for a in 0..nv {
                self.h[a * nv + a] += w.damping;
            }
            let at_limits = self.bounded_step(q)?;
            // Step bound, then q ⊕ dq, clamped into the limits.
            let largest = self.dq.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if largest > w.max_step {
                let s = w.max_step / largest;
                self.dq.iter_mut().for_each(|x| *x *= s);
            }
            integrate(&self.model, q, &self.dq, &mut self.q_next)?;
            for &(iq, _) in &self.revolutes {
                let (lo, hi) = (
                    self.model.lower_position_limit[iq],
                    self.model.upper_position_limit[iq],
                );
                self.q_next[iq] = self.q_next[iq].clamp(lo, hi);
            }
            q.copy_from_slice(&self.q_next);
            report.iterations = it + 1;
            report.at_limits = at_limits;
            if largest < w.tolerance {
                jacobian_center_of_mass(&self.model, &mut self.data, q)?;
                let (pe, re, ce) = self.errors(targets)?;
                report.position_error = pe;
                report.rotation_error = re;
                report.com_error = ce;
                return Ok(report);
            }
        }
        jacobian_center_of_mass(&self.model, &mut self.data, q)?;
        let (pe, re, _) = self.errors(targets)?;
        Err(SynthError::IkNotConverged {
            iterations: w.max_iterations,
            position_error: pe,
            rotation_error: re,
        })
    }

    /// Solves the normal equations in `self.h`, `self.g` into `self.dq` with every revolute coordinate kept
    /// inside its limits: coordinates whose step would cross a limit are fixed on it and the rest re-solved,
    /// until no step crosses one. Returns the number of fixed coordinates.
    fn bounded_step(&mut self, q: &[f64]) -> Result<usize, SynthError> {
        self.fixed.fill(None);
        let mut h = std::mem::take(&mut self.h_work);
        let result = self.bounded_passes(q, &mut h);
        self.h_work = h;
        result
    }

    fn bounded_passes(&mut self, q: &[f64], h: &mut [f64]) -> Result<usize, SynthError> {
        let nv = self.model.nv;
        for _pass in 0..nv {
            h.copy_from_slice(&self.h);
            self.dq.copy_from_slice(&self.g);
            // Fixed coordinates: dq_k = value, moved to the right-hand side.
            for k in 0..nv {
                if let Some(value) = self.fixed[k] {
                    for i in 0..nv {
                        self.dq[i] -= h[i * nv + k] * value;
                        h[i * nv + k] = 0.0;
                        h[k * nv + i] = 0.0;
                    }
                    h[k * nv + k] = 1.0;
                    self.dq[k] = value;
                }
            }
            if !cholesky_solve(h, &mut self.dq, nv) {
                return Err(SynthError::Singular);
            }
            let mut crossed = false;
            for &(iq, iv) in &self.revolutes {
                if self.fixed[iv].is_some() {
                    continue;
                }
                let (lo, hi) = (
                    self.model.lower_position_limit[iq],
                    self.model.upper_position_limit[iq],
                );
                let next = q[iq] + self.dq[iv];
                if next > hi {
                    self.fixed[iv] = Some(hi - q[iq]);
                    crossed = true;
                } else if next < lo {
                    self.fixed[iv] = Some(lo - q[iq]);
                    crossed = true;
                }
            }
            if !crossed {
                return Ok(self.fixed.iter().filter(|f| f.is_some()).count());
            }
        }
        Ok(self.fixed.iter().filter(|f| f.is_some()).count())
    }

    /// World placement of a contact frame ([`IK_FRAMES`] index `k`) at `q`.
    pub fn contact_placement(&mut self, q: &[f64], k: usize) -> Result<Se3, SynthError> {
        let frame = *self.frames.get(k).ok_or_else(|| SynthError::InvalidSetting {
            problem: format!("contact frame index {k} (there are 4)"),
        })?;
        mrqp_dynamics::forward_kinematics(&self.model, &mut self.data, q)?;
        Ok(frame_placement(&self.model, &self.data, frame)?)
    }

    /// The whole-body centre of mass at `q` (world, m).
    pub fn com(&mut self, q: &[f64]) -> Result<Vec3, SynthError> {
        Ok(mrqp_dynamics::center_of_mass(
            &self.model,
            &mut self.data,
            q,
            None,
            None,
        )?)
    }
}
