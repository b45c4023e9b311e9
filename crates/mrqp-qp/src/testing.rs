//! Seeded QP generators for tests and benchmarks (reproducible across platforms), behind the `testing`
//! feature; not for production use. Random numbers come from the workspace's one seeded generator,
//! `mrqp_test_support::SplitMix64` (uniform and normal draws).
//!
//! * [`random_feasible_qp`]: a dense random QP with a known feasible point and every kind of row.
//! * [`WholeBodyModel`]: whole-body-like multi-robot QPs with the structure of the paper's problem
//!   (see `reference/anchors.md`): a 38-DoF humanoid, a 72-DoF human (22 spherical joints) and a 6-DoF pole;
//!   block-diagonal mass matrices; contact Jacobians on kinematic chains; four-generator linearised
//!   friction cones with non-negative coefficients, shared between a hand and the pole with opposite signs;
//!   task costs `Σ w ‖J a − a*‖²` and a `1e-5` force regularisation. Two forms:
//!   [`WholeBodyForm::TorquesEliminated`] (196 variables, 54 equalities, 98 inequality rows, 80 bounds) and
//!   [`WholeBodyForm::TorquesAsVariables`] (294 variables, 152 equalities, 178 bounds); and
//!   [`WholeBodyModel::tsid_like`], the 62-variable single-humanoid QP of TSID (18 equalities, 66 rows).
//!
//! Every generated QP is consistent by construction: the constraint data is computed from a feasible point
//! `x*` that [`WholeBodyModel::fill`] also returns. Consecutive `tick` values change the targets, biases and
//! `x*` smoothly, as consecutive control ticks do.

use mrqp_test_support::SplitMix64;

use crate::problem::{QpDims, QpProblem};

/// The generator of a seed: the workspace's [`SplitMix64`] with the seed mixed with the generator's increment
/// (as this module always seeded it), so that the QPs of a seed, and the benchmark figures measured on them, do
/// not change.
fn seeded(seed: u64) -> SplitMix64 {
    SplitMix64::new(seed ^ SplitMix64::GAMMA)
}

/// A random dense QP with `n` variables, `n_eq` equalities and `n_in` inequality rows, feasible by
/// construction. `H = BᵀB + 0.1 I` is positive definite when `psd` is false; with `psd` the last
/// `n / 4` variables have no curvature at all (`H` positive semi-definite, bounded by their box bounds).
///
/// Row kinds are mixed: two-sided, one-sided either way, `l = u`, and free rows; bounds likewise. Returns the
/// problem and the feasible point.
pub fn random_feasible_qp(seed: u64, n: usize, n_eq: usize, n_in: usize, psd: bool) -> (QpProblem, Vec<f64>) {
    let mut rng = seeded(seed);
    let mut p = QpProblem::new(QpDims::new(n, n_eq, n_in));
    let x_star: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let n_curved = if psd { n - n / 4 } else { n };
    let b: Vec<f64> = (0..n * n).map(|_| rng.normal()).collect();
    {
        let mut h = p.hessian_mut();
        for i in 0..n_curved {
            for j in 0..n_curved {
                let mut s = 0.0;
                for k in 0..n {
                    s += b[k + i * n] * b[k + j * n];
                }
                h[(i, j)] = s / n as f64 + if i == j { 0.1 } else { 0.0 };
            }
        }
    }
    for g in p.gradient_mut() {
        *g = 3.0 * rng.normal();
    }
    for i in 0..n_eq {
        let mut s = 0.0;
        for j in 0..n {
            let a = rng.normal();
            p.eq_matrix_mut()[(i, j)] = a;
            s += a * x_star[j];
        }
        p.eq_rhs_mut()[i] = s;
    }
    for i in 0..n_in {
        let mut s = 0.0;
        for j in 0..n {
            let a = rng.normal();
            p.ineq_matrix_mut()[(i, j)] = a;
            s += a * x_star[j];
        }
        let (lo, hi) = sides(&mut rng, s);
        p.ineq_lower_mut()[i] = lo;
        p.ineq_upper_mut()[i] = hi;
    }
    for j in 0..n {
        let (lo, hi) = if psd && j >= n_curved {
            (x_star[j] - rng.range(0.1, 1.0), x_star[j] + rng.range(0.1, 1.0))
        } else {
            sides(&mut rng, x_star[j])
        };
        p.lower_bounds_mut()[j] = lo;
        p.upper_bounds_mut()[j] = hi;
    }
    (p, x_star)
}

fn sides(rng: &mut SplitMix64, value: f64) -> (f64, f64) {
    let lo = value - rng.range(0.0, 1.0);
    let hi = value + rng.range(0.0, 1.0);
    match rng.next_u64() % 8 {
        0 => (lo, f64::INFINITY),
        1 => (f64::NEG_INFINITY, hi),
        2 => (value, value),
        3 => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (lo, hi),
    }
}

/// Which variables a [`WholeBodyModel`] QP has.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum WholeBodyForm {
    /// `x = [accelerations; force coefficients]`; the actuated rows of the dynamics are two-sided torque-limit
    /// rows, the unactuated ones equalities (Tasks' formulation).
    TorquesEliminated,
    /// `x = [accelerations; force coefficients; torques]`; the whole dynamics is an equality and the torque
    /// limits are bounds.
    TorquesAsVariables,
}

/// One entity: a floating multibody (or rigid body) with its dynamics and task data.
#[derive(Clone, Debug)]
struct Entity {
    nv: usize,
    /// Number of unactuated leading DoFs (6 for a floating base; `nv` for the pole).
    n_unact: usize,
    mass: Vec<f64>,
    bias: Vec<f64>,
    bias_drift: Vec<f64>,
    tau_limit: Vec<f64>,
    /// Task rows: (weight, row over `nv`, target, target drift).
    tasks: Vec<(f64, Vec<f64>, f64, f64)>,
}

/// A contact point: its entity (and optional second entity with opposite force), point Jacobians and cone.
#[derive(Clone, Debug)]
struct ContactPoint {
    entity: usize,
    jac: Vec<f64>,
    other: Option<(usize, Vec<f64>)>,
    /// 3 × 4 generators, column-major.
    generators: [f64; 12],
}

/// A kinematic contact constraint: rows over one or two entities (`J_a a_a − J_b a_b = rhs`).
#[derive(Clone, Debug)]
struct ContactRows {
    rows: usize,
    entity: usize,
    jac: Vec<f64>,
    other: Option<(usize, Vec<f64>)>,
}

/// A whole-body-like QP generator. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct WholeBodyModel {
    form: WholeBodyForm,
    entities: Vec<Entity>,
    points: Vec<ContactPoint>,
    contact_rows: Vec<ContactRows>,
    force_regularization: f64,
    torque_regularization: f64,
    x_star: Vec<f64>,
    x_drift: Vec<f64>,
    slack: Vec<f64>,
    tsid: Option<TsidData>,
}

/// Extra data of the TSID-like problem (explicit 3-D corner forces).
#[derive(Clone, Debug)]
struct TsidData {
    mu: f64,
}

const MU: f64 = 0.7;

fn chain_jacobian(
    rng: &mut SplitMix64,
    rows: usize,
    nv: usize,
    chain: &[(usize, usize)],
    scale: f64,
) -> Vec<f64> {
    // Row-major rows × nv.
    let mut j = vec![0.0; rows * nv];
    for r in 0..rows {
        for &(s, e) in chain {
            for c in s..e.min(nv) {
                j[r * nv + c] = scale * rng.normal();
            }
        }
    }
    j
}

fn spd_mass(rng: &mut SplitMix64, nv: usize, base_mass: f64) -> Vec<f64> {
    // Column-major nv × nv: B Bᵀ coupling plus a dominant diagonal.
    let b: Vec<f64> = (0..nv * nv).map(|_| 0.3 * rng.normal()).collect();
    let mut m = vec![0.0; nv * nv];
    for i in 0..nv {
        for j in 0..nv {
            let mut s = 0.0;
            for k in 0..nv {
                s += b[i * nv + k] * b[j * nv + k];
            }
            m[i + j * nv] = s / nv as f64;
        }
        m[i + i * nv] += if i < 3 {
            base_mass
        } else if i < 6 {
            0.1 * base_mass
        } else {
            rng.range(0.05, 2.0)
        };
    }
    m
}

fn cone(rng: &mut SplitMix64, normal: [f64; 3]) -> [f64; 12] {
    let nn = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
    let n = [normal[0] / nn, normal[1] / nn, normal[2] / nn];
    let a = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let mut t1 = [
        a[1] * n[2] - a[2] * n[1],
        a[2] * n[0] - a[0] * n[2],
        a[0] * n[1] - a[1] * n[0],
    ];
    let t1n = (t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]).sqrt();
    t1.iter_mut().for_each(|v| *v /= t1n);
    let t2 = [
        n[1] * t1[2] - n[2] * t1[1],
        n[2] * t1[0] - n[0] * t1[2],
        n[0] * t1[1] - n[1] * t1[0],
    ];
    let phase = rng.range(0.0, 1.0);
    let mut g = [0.0; 12];
    for k in 0..4 {
        let th = 2.0 * std::f64::consts::PI * (k as f64 + phase) / 4.0;
        let mut v = [0.0; 3];
        for d in 0..3 {
            v[d] = n[d] + MU * (th.cos() * t1[d] + th.sin() * t2[d]);
        }
        let vn = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        for d in 0..3 {
            g[3 * k + d] = v[d] / vn;
        }
    }
    g
}

/// Corner Jacobians `J_lin − [r]× J_ang` of a 6-row surface Jacobian `[J_lin; J_ang]` (row-major 6 × nv).
fn corner_jacobian(j6: &[f64], nv: usize, r: [f64; 3]) -> Vec<f64> {
    let mut j = vec![0.0; 3 * nv];
    for c in 0..nv {
        let (wx, wy, wz) = (j6[3 * nv + c], j6[4 * nv + c], j6[5 * nv + c]);
        // [r]× w = r × w
        let cr = [
            r[1] * wz - r[2] * wy,
            r[2] * wx - r[0] * wz,
            r[0] * wy - r[1] * wx,
        ];
        for d in 0..3 {
            j[d * nv + c] = j6[d * nv + c] - cr[d];
        }
    }
    j
}

impl WholeBodyModel {
    /// The three-entity multi-robot QP (humanoid 38 DoF, human 72 DoF, pole 6 DoF; 2 × 4 foot points per
    /// biped and 4 hand points on the pole; 80 force coefficients). `psd_pole`: give the pole no cost at all
    /// (a positive semi-definite `H`); otherwise it has a `1e-4` acceleration regularisation (Tasks' diagonal
    /// constant). Torque regularisation in the torques-as-variables form: `1e-5`.
    pub fn multi_robot(form: WholeBodyForm, seed: u64, psd_pole: bool) -> Self {
        let mut rng = seeded(seed);
        // Chains (column ranges) per entity.
        let robot_legs = [[(0, 6), (6, 12)], [(0, 6), (12, 18)]];
        let robot_arms = [[(0, 6), (18, 21), (21, 28)], [(0, 6), (18, 21), (28, 35)]];
        let human_legs = [[(0, 6), (6, 18)], [(0, 6), (18, 30)]];
        let human_arms = [[(0, 6), (30, 45), (45, 57)], [(0, 6), (30, 45), (57, 69)]];
        let mut entities = Vec::new();
        for (nv, n_unact, base_mass, posture_w, full_w) in [
            (38usize, 6usize, 40.0, 1.0, 0.0),
            (72, 6, 70.0, 0.0, 1e4),
            (6, 6, 3.0, 0.0, 0.0),
        ] {
            let mass = spd_mass(&mut rng, nv, base_mass);
            let bias: Vec<f64> = (0..nv)
                .map(|k| {
                    if k == 2 {
                        base_mass * 9.81
                    } else {
                        5.0 * rng.normal()
                    }
                })
                .collect();
            let bias_drift = (0..nv).map(|_| rng.normal()).collect();
            let tau_limit = (0..nv).map(|_| rng.range(60.0, 300.0)).collect();
            let mut tasks = Vec::new();
            let unit = |k: usize| {
                let mut r = vec![0.0; nv];
                r[k] = 1.0;
                r
            };
            if posture_w > 0.0 {
                for k in 6..nv {
                    tasks.push((posture_w, unit(k), 2.0 * rng.normal(), rng.normal()));
                }
                // CoM (3 rows) and two hand poses (6 rows each) of the humanoid.
                for _ in 0..3 {
                    let row: Vec<f64> = (0..nv).map(|_| 0.3 * rng.normal()).collect();
                    tasks.push((100.0, row, rng.normal(), rng.normal()));
                }
                for arm in &robot_arms {
                    let j = chain_jacobian(&mut rng, 6, nv, arm, 0.5);
                    for r in 0..6 {
                        tasks.push((
                            1000.0,
                            j[r * nv..(r + 1) * nv].to_vec(),
                            rng.normal(),
                            rng.normal(),
                        ));
                    }
                }
            }
            if full_w > 0.0 {
                for k in 0..nv {
                    tasks.push((full_w, unit(k), 2.0 * rng.normal(), rng.normal()));
                }
            }
            if nv == 6 && !psd_pole {
                for k in 0..nv {
                    tasks.push((1e-4, unit(k), 0.0, 0.0));
                }
            }
            entities.push(Entity {
                nv,
                n_unact,
                mass,
                bias,
                bias_drift,
                tau_limit,
                tasks,
            });
        }
        let mut points = Vec::new();
        let mut contact_rows = Vec::new();
        // Feet of the humanoid (entity 0) and the human (entity 1): 6-row surface constraints, 4 corners.
        for (e, legs) in [(0usize, &robot_legs), (1, &human_legs)] {
            let nv = entities[e].nv;
            for leg in legs.iter() {
                let j6 = chain_jacobian(&mut rng, 6, nv, leg, 0.5);
                for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                    let jac = corner_jacobian(&j6, nv, [0.1 * sx, 0.04 * sy, 0.0]);
                    points.push(ContactPoint {
                        entity: e,
                        jac,
                        other: None,
                        generators: cone(&mut rng, [0.0, 0.0, 1.0]),
                    });
                }
                contact_rows.push(ContactRows {
                    rows: 6,
                    entity: e,
                    jac: j6,
                    other: None,
                });
            }
        }
        // Hands on the pole (entity 2): one point each, 3 coupling rows each.
        for (e, arms) in [(0usize, &robot_arms), (1, &human_arms)] {
            let nv = entities[e].nv;
            for arm in arms.iter() {
                let jac = chain_jacobian(&mut rng, 3, nv, arm, 0.5);
                let r = [rng.range(-0.5, 0.5), 0.0, 0.0];
                // Pole point Jacobian [I, −[r]×] in the pole frame (row-major 3 × 6).
                let mut jp = vec![0.0; 18];
                for d in 0..3 {
                    jp[d * 6 + d] = 1.0;
                }
                jp[3] = 0.0;
                jp[4] = -r[2];
                jp[5] = r[1];
                jp[6 + 3] = r[2];
                jp[6 + 5] = -r[0];
                jp[12 + 3] = -r[1];
                jp[12 + 4] = r[0];
                let normal = [rng.normal(), rng.normal(), rng.normal()];
                points.push(ContactPoint {
                    entity: e,
                    jac: jac.clone(),
                    other: Some((2, jp.clone())),
                    generators: cone(&mut rng, normal),
                });
                contact_rows.push(ContactRows {
                    rows: 3,
                    entity: e,
                    jac,
                    other: Some((2, jp)),
                });
            }
        }
        let mut model = Self {
            form,
            entities,
            points,
            contact_rows,
            force_regularization: 1e-5,
            torque_regularization: 1e-5,
            x_star: Vec::new(),
            x_drift: Vec::new(),
            slack: Vec::new(),
            tsid: None,
        };
        model.draw_feasible_point(&mut rng);
        model
    }

    /// The TSID-like single-humanoid QP: 38 accelerations and 24 explicit corner forces (two 6-D foot contacts
    /// with 4 corners), 18 equalities (floating-base dynamics, foot accelerations) and 66 two-sided rows
    /// (32 torque limits, 4 friction-pyramid faces per corner and a normal-force bound per foot).
    pub fn tsid_like(seed: u64) -> Self {
        let mut m = Self::multi_robot(WholeBodyForm::TorquesEliminated, seed, false);
        let mut rng = seeded(seed.wrapping_add(7));
        m.entities.truncate(1);
        // Base orientation rows (3) so that the acceleration block of H is positive definite.
        let nv = m.entities[0].nv;
        for k in 3..6 {
            let mut r = vec![0.0; nv];
            r[k] = 1.0;
            m.entities[0].tasks.push((1.0, r, rng.normal(), rng.normal()));
        }
        m.points.retain(|p| p.entity == 0 && p.other.is_none());
        m.contact_rows.retain(|c| c.entity == 0 && c.other.is_none());
        m.tsid = Some(TsidData { mu: MU / 2f64.sqrt() });
        m.draw_feasible_point(&mut rng);
        m
    }

    fn n_accel(&self) -> usize {
        self.entities.iter().map(|e| e.nv).sum()
    }
    fn n_force(&self) -> usize {
        self.points.len() * if self.tsid.is_some() { 3 } else { 4 }
    }
    fn n_actuated(&self) -> usize {
        self.entities.iter().map(|e| e.nv - e.n_unact).sum()
    }
    fn n_unactuated(&self) -> usize {
        self.entities.iter().map(|e| e.n_unact).sum()
    }
    fn n_contact_rows(&self) -> usize {
        self.contact_rows.iter().map(|c| c.rows).sum()
    }
    fn entity_offset(&self, e: usize) -> usize {
        self.entities[..e].iter().map(|x| x.nv).sum()
    }

    /// The QP's dimensions.
    pub fn dims(&self) -> QpDims {
        let (na, nf, nt) = (self.n_accel(), self.n_force(), self.n_actuated());
        let nc = self.n_contact_rows();
        if self.tsid.is_some() {
            let n_feet = self.contact_rows.len();
            return QpDims::new(
                na + nf,
                self.n_unactuated() + nc,
                nt + self.points.len() * 4 + n_feet,
            );
        }
        match self.form {
            WholeBodyForm::TorquesEliminated => QpDims::new(na + nf, self.n_unactuated() + nc, nt),
            WholeBodyForm::TorquesAsVariables => QpDims::new(na + nf + nt, na + nc, 0),
        }
    }

    fn draw_feasible_point(&mut self, rng: &mut SplitMix64) {
        let (na, nf) = (self.n_accel(), self.n_force());
        let mut x = Vec::with_capacity(na + nf);
        for _ in 0..na {
            x.push(rng.normal());
        }
        if let Some(t) = &self.tsid {
            for _ in 0..self.points.len() {
                let fz = rng.range(20.0, 200.0);
                x.push(rng.range(-1.0, 1.0) * t.mu * fz);
                x.push(rng.range(-1.0, 1.0) * t.mu * fz);
                x.push(fz);
            }
        } else {
            for _ in 0..nf {
                x.push(if rng.uniform() < 0.3 {
                    0.0
                } else {
                    rng.range(0.0, 100.0)
                });
            }
        }
        self.x_drift = (0..x.len()).map(|_| rng.normal()).collect();
        self.x_star = x;
        self.slack = (0..4 * (na + nf) + 64).map(|_| rng.range(0.5, 60.0)).collect();
    }

    /// The feasible point at `tick` (accelerations, forces; plus torques in the torques-as-variables form).
    fn point_at(&self, tick: usize) -> (Vec<f64>, f64) {
        let t = tick as f64 * 0.001;
        let s = (2.0 * std::f64::consts::PI * t).sin();
        let na = self.n_accel();
        let mut x = self.x_star.clone();
        for (k, v) in x.iter_mut().enumerate() {
            let d = 0.05 * s * self.x_drift[k];
            *v = if k < na {
                *v + d
            } else {
                (*v * (1.0 + 0.1 * d)).max(0.0)
            };
        }
        if self.tsid.is_some() {
            // Keep corner forces inside the pyramid: scale the tangential parts back if needed.
            let mu = self.tsid.as_ref().map_or(MU, |t| t.mu);
            for p in 0..self.points.len() {
                let o = na + 3 * p;
                x[o + 2] = x[o + 2].max(20.0);
                for d in 0..2 {
                    x[o + d] = x[o + d].clamp(-0.9 * mu * x[o + 2], 0.9 * mu * x[o + 2]);
                }
            }
        }
        (x, s)
    }

    /// Writes the QP at control tick `tick` into `problem` (which must have [`dims`](Self::dims)) and returns
    /// the feasible point it was built around. The problem is cleared first.
    pub fn fill(&self, problem: &mut QpProblem, tick: usize) -> Vec<f64> {
        problem.clear();
        let (xs, s) = self.point_at(tick);
        let (na, nf) = (self.n_accel(), self.n_force());
        let dims = self.dims();
        let per_point = if self.tsid.is_some() { 3 } else { 4 };
        // Cost: tasks per entity, force and torque regularisation.
        for (e, ent) in self.entities.iter().enumerate() {
            let o = self.entity_offset(e);
            for (w, row, target, drift) in &ent.tasks {
                let target = target + 0.2 * s * drift;
                let nz: Vec<usize> = (0..ent.nv).filter(|&k| row[k] != 0.0).collect();
                let mut h = problem.hessian_mut();
                for &a in &nz {
                    for &b in &nz {
                        h[(o + a, o + b)] += w * row[a] * row[b];
                    }
                }
                let g = problem.gradient_mut();
                for &a in &nz {
                    g[o + a] -= w * row[a] * target;
                }
            }
        }
        for k in na..na + nf {
            problem.hessian_mut()[(k, k)] += self.force_regularization;
        }
        // Dynamics rows: M a − Σ Jᵀ G λ (per entity, rows over x). Build them densely per entity.
        let n = dims.n;
        let mut dyn_rows: Vec<Vec<f64>> = Vec::new();
        let mut dyn_rhs: Vec<f64> = Vec::new();
        let mut dyn_entity: Vec<(usize, usize)> = Vec::new();
        for (e, ent) in self.entities.iter().enumerate() {
            let o = self.entity_offset(e);
            for k in 0..ent.nv {
                let mut row = vec![0.0; n];
                for c in 0..ent.nv {
                    row[o + c] = ent.mass[k + c * ent.nv];
                }
                for (p, pt) in self.points.iter().enumerate() {
                    let (jac, sign) = if pt.entity == e {
                        (&pt.jac, 1.0)
                    } else if let Some((oe, oj)) = &pt.other
                        && *oe == e
                    {
                        (oj, -1.0)
                    } else {
                        continue;
                    };
                    let nv = ent.nv;
                    for gk in 0..per_point {
                        // Column gk of G (or unit axis gk for explicit forces), J_pᵀ row k.
                        let mut v = 0.0;
                        for d in 0..3 {
                            let gd = if self.tsid.is_some() {
                                if d == gk { 1.0 } else { 0.0 }
                            } else {
                                pt.generators[3 * gk + d]
                            };
                            v += jac[d * nv + k] * gd;
                        }
                        row[na + per_point * p + gk] -= sign * v;
                    }
                }
                let bias = ent.bias[k] + 2.0 * s * ent.bias_drift[k];
                dyn_rhs.push(-bias);
                dyn_rows.push(row);
                dyn_entity.push((e, k));
            }
        }
        let row_dot = |row: &[f64], x: &[f64]| row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
        let mut eq = 0usize;
        let mut ineq = 0usize;
        let mut slack = self.slack.iter().cycle();
        let mut put_eq = |problem: &mut QpProblem, row: &[f64], rhs: f64| {
            for (j, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    problem.eq_matrix_mut()[(eq, j)] = v;
                }
            }
            problem.eq_rhs_mut()[eq] = rhs;
            eq += 1;
        };
        let torque_as_var = self.form == WholeBodyForm::TorquesAsVariables && self.tsid.is_none();
        let mut tau_index = 0usize;
        let mut x_full = xs.clone();
        let mut tau_bounds: Vec<(f64, f64)> = Vec::new();
        for ((row, rhs), &(e, k)) in dyn_rows.iter().zip(&dyn_rhs).zip(&dyn_entity) {
            let ent = &self.entities[e];
            let unact = k < ent.n_unact;
            let value = row_dot(&row[..na + nf], &xs);
            if unact {
                // Consistency: the unactuated rows hold at x*: shift the bias into the rhs exactly.
                put_eq(problem, row, value);
                let _ = rhs;
                continue;
            }
            // Torque at x*: τ = row·x* − rhs.
            let tau = value - rhs;
            let lim = ent.tau_limit[k];
            let lo = (-lim).min(tau - slack.next().copied().unwrap_or(1.0));
            let hi = lim.max(tau + slack.next().copied().unwrap_or(1.0));
            if torque_as_var {
                let mut row = row.clone();
                row[na + nf + tau_index] = -1.0;
                put_eq(problem, &row, *rhs);
                x_full.push(tau);
                tau_bounds.push((lo, hi));
                tau_index += 1;
            } else {
                for (j, &v) in row.iter().enumerate() {
                    if v != 0.0 {
                        problem.ineq_matrix_mut()[(ineq, j)] = v;
                    }
                }
                problem.ineq_lower_mut()[ineq] = lo + rhs;
                problem.ineq_upper_mut()[ineq] = hi + rhs;
                ineq += 1;
            }
        }
        // Contact kinematics rows.
        for c in &self.contact_rows {
            let oa = self.entity_offset(c.entity);
            let nva = self.entities[c.entity].nv;
            for r in 0..c.rows {
                let mut row = vec![0.0; n];
                for k in 0..nva {
                    row[oa + k] = c.jac[r * nva + k];
                }
                if let Some((ob, jb)) = &c.other {
                    let o = self.entity_offset(*ob);
                    let nvb = self.entities[*ob].nv;
                    for k in 0..nvb {
                        row[o + k] -= jb[r * nvb + k];
                    }
                }
                let rhs = row_dot(&row, &x_full);
                put_eq(problem, &row, rhs);
            }
        }
        // Bounds and friction rows.
        if let Some(t) = &self.tsid {
            for p in 0..self.points.len() {
                let o = na + 3 * p;
                for (d, sgn) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
                    problem.ineq_matrix_mut()[(ineq, o + d)] = sgn;
                    problem.ineq_matrix_mut()[(ineq, o + 2)] = -t.mu;
                    problem.ineq_upper_mut()[ineq] = 0.0;
                    ineq += 1;
                }
            }
            for (f, _) in self.contact_rows.iter().enumerate() {
                let mut total = 0.0;
                for p in 4 * f..4 * f + 4 {
                    problem.ineq_matrix_mut()[(ineq, na + 3 * p + 2)] = 1.0;
                    total += x_full[na + 3 * p + 2];
                }
                problem.ineq_lower_mut()[ineq] = 0.0;
                problem.ineq_upper_mut()[ineq] = total.max(1000.0);
                ineq += 1;
            }
        } else {
            for k in na..na + nf {
                problem.lower_bounds_mut()[k] = 0.0;
            }
        }
        for (i, (lo, hi)) in tau_bounds.iter().enumerate() {
            let k = na + nf + i;
            problem.lower_bounds_mut()[k] = *lo;
            problem.upper_bounds_mut()[k] = *hi;
            problem.hessian_mut()[(k, k)] += self.torque_regularization;
        }
        debug_assert_eq!(eq, dims.n_eq);
        debug_assert_eq!(ineq, dims.n_in);
        x_full
    }
}

/// Violations of the optimality (KKT) conditions of a primal-dual pair, each relative to the data's scale.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct KktViolation {
    /// Largest constraint violation divided by `1 + |bound|`.
    pub primal: f64,
    /// `‖H x + g + A_eqᵀ y + Cᵀ z + w‖∞ / (1 + ‖g‖∞ + ‖Aᵀλ‖ terms)`.
    pub stationarity: f64,
    /// Largest `|multiplier| · distance to its side`, divided by `1 + |multiplier| · (1 + |side|)`.
    pub complementarity: f64,
    /// Largest multiplier of the wrong sign (or on an infinite side), divided by `1 + ‖multipliers‖∞`.
    pub sign: f64,
}

impl KktViolation {
    /// The largest of the four measures.
    pub fn max(&self) -> f64 {
        self.primal
            .max(self.stationarity)
            .max(self.complementarity)
            .max(self.sign)
    }
}

/// Checks the KKT conditions of `x` with multipliers `(y, z, w)` in the convention of
/// [`Multipliers`](crate::Multipliers): an independent certificate of optimality.
pub fn kkt_violation(problem: &QpProblem, x: &[f64], y: &[f64], z: &[f64], w: &[f64]) -> KktViolation {
    let QpDims { n, n_eq, n_in, .. } = problem.dims();
    let mut out = KktViolation::default();
    let a = problem.eq_matrix();
    let c = problem.ineq_matrix();
    let mut scratch = vec![0.0; n];
    let stat = problem.dual_residual(x, y, z, w, &mut scratch);
    let mut scale: f64 = 1.0 + problem.gradient().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut lam_max: f64 = 0.0;
    for v in y.iter().chain(z).chain(w) {
        lam_max = lam_max.max(v.abs());
    }
    scale += lam_max;
    out.stationarity = stat / scale;
    let mut check = |value: f64, lo: f64, hi: f64, lam: f64| {
        let viol = (lo - value).max(value - hi).max(0.0);
        out.primal = out
            .primal
            .max(viol / (1.0 + if value > hi { hi.abs() } else { lo.abs() }));
        if lo != hi {
            let wrong = if lam > 0.0 && !hi.is_finite() || lam < 0.0 && !lo.is_finite() {
                lam.abs()
            } else {
                0.0
            };
            out.sign = out.sign.max(wrong / (1.0 + lam_max));
            let side = if lam > 0.0 { hi } else { lo };
            if lam != 0.0 && side.is_finite() {
                let gap = (value - side).abs();
                out.complementarity = out
                    .complementarity
                    .max(lam.abs() * gap / (1.0 + lam.abs() * (1.0 + side.abs())));
            }
        }
    };
    for i in 0..n_eq {
        let v: f64 = (0..n).map(|j| a[(i, j)] * x[j]).sum();
        check(v, problem.eq_rhs()[i], problem.eq_rhs()[i], y[i]);
    }
    for i in 0..n_in {
        let v: f64 = (0..n).map(|j| c[(i, j)] * x[j]).sum();
        check(v, problem.ineq_lower()[i], problem.ineq_upper()[i], z[i]);
    }
    for j in 0..n {
        check(x[j], problem.lower_bounds()[j], problem.upper_bounds()[j], w[j]);
    }
    out
}
