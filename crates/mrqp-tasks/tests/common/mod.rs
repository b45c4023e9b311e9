#![allow(clippy::unwrap_used)] // Test helpers may panic (clippy.toml allows it in #[test] functions only).
#![allow(dead_code)]
use mrqp_dynamics::sample::random_tree;
use mrqp_dynamics::*;
use mrqp_test_support::SplitMix64;

pub struct Ent {
    pub model: Model,
    pub data: Data,
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

pub fn entity(seed: u64, n: usize, root: RootJoint) -> Ent {
    let model = Model::compile(&random_tree(seed, n, root)).unwrap();
    let data = Data::new(&model);
    let mut rng = SplitMix64::new(seed + 100);
    let mut q = vec![0.0; model.nq];
    random_configuration(&model, &mut || rng.uniform(), &mut q).unwrap();
    let mut v = vec![0.0; model.nv];
    let mut a = vec![0.0; model.nv];
    rng.fill(&mut v, 1.0);
    rng.fill(&mut a, 1.0);
    Ent { model, data, q, v, a }
}

pub fn actuation(model: &Model) -> Vec<bool> {
    let ff = model.njoints > 1 && model.joints[1] == JointType::FreeFlyer;
    (0..model.nv).map(|k| !(ff && k < 6)).collect()
}

/// q(t) = q ⊕ (v t + ½ a t²): velocity v and acceleration a at t = 0.
pub fn q_at(model: &Model, q: &[f64], v: &[f64], a: &[f64], t: f64) -> Vec<f64> {
    let d: Vec<f64> = v.iter().zip(a).map(|(v, a)| v * t + 0.5 * a * t * t).collect();
    let mut out = vec![0.0; model.nq];
    integrate(model, q, &d, &mut out).unwrap();
    out
}

/// Solves the k × k system A x = b (Gaussian elimination with partial pivoting).
pub fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// Minimum-norm solution of J x = r for a full-row-rank dense J (k × n): x = Jᵀ (J Jᵀ)⁻¹ r.
pub fn min_norm(j: &faer::Mat<f64>, r: &[f64]) -> Vec<f64> {
    let (k, n) = (j.nrows(), j.ncols());
    let jjt: Vec<Vec<f64>> = (0..k)
        .map(|a| {
            (0..k)
                .map(|b| (0..n).map(|c| j[(a, c)] * j[(b, c)]).sum())
                .collect()
        })
        .collect();
    let y = solve(jjt, r.to_vec());
    (0..n).map(|c| (0..k).map(|a| j[(a, c)] * y[a]).sum()).collect()
}
