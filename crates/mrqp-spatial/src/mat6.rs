use crate::{Force, Mat3, Motion, Se3};
use core::ops::{Add, AddAssign, Sub, SubAssign};

/// A dense 6×6 matrix, row-major, for spatial operators (e.g. articulated-body inertias mapping motions
/// `[v; ω]` to forces `[f; n]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat6 {
    /// Rows.
    pub m: [[f64; 6]; 6],
}

impl Default for Mat6 {
    fn default() -> Self {
        Mat6::ZERO
    }
}

impl Mat6 {
    /// The zero matrix.
    pub const ZERO: Mat6 = Mat6 { m: [[0.0; 6]; 6] };

    /// The identity.
    pub fn identity() -> Mat6 {
        let mut m = Mat6::ZERO;
        for i in 0..6 {
            m.m[i][i] = 1.0;
        }
        m
    }
    /// `Y m` for a motion `m`, giving a force.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        let x = v.to_array();
        let mut out = [0.0; 6];
        for i in 0..6 {
            let r = &self.m[i];
            out[i] = r[0] * x[0] + r[1] * x[1] + r[2] * x[2] + r[3] * x[3] + r[4] * x[4] + r[5] * x[5];
        }
        Force::from_slice(&out)
    }
    /// `A x` for a raw 6-vector.
    #[inline]
    pub fn mul_vec(&self, x: &[f64; 6]) -> [f64; 6] {
        let mut out = [0.0; 6];
        for i in 0..6 {
            let r = &self.m[i];
            out[i] = r[0] * x[0] + r[1] * x[1] + r[2] * x[2] + r[3] * x[3] + r[4] * x[4] + r[5] * x[5];
        }
        out
    }
    /// The 3×3 block at block-row `bi`, block-column `bj` (0 linear, 1 angular).
    #[inline]
    pub fn block(&self, bi: usize, bj: usize) -> Mat3 {
        let mut b = Mat3::ZERO;
        for i in 0..3 {
            for j in 0..3 {
                b.m[i][j] = self.m[3 * bi + i][3 * bj + j];
            }
        }
        b
    }
    /// Sets the 3×3 block at `(bi, bj)`.
    #[inline]
    pub fn set_block(&mut self, bi: usize, bj: usize, b: &Mat3) {
        for i in 0..3 {
            for j in 0..3 {
                self.m[3 * bi + i][3 * bj + j] = b.m[i][j];
            }
        }
    }
    /// Transpose.
    pub fn transpose(&self) -> Mat6 {
        let mut t = Mat6::ZERO;
        for i in 0..6 {
            for j in 0..6 {
                t.m[i][j] = self.m[j][i];
            }
        }
        t
    }
    /// Congruence of a symmetric force-from-motion operator under a change of frame: with `X = a_from_b`,
    /// returns `X* Y X⁻¹` (the operator expressed in `a`), where `X*` acts on forces and `X⁻¹` on motions.
    ///
    /// With `Y = [[A, B], [Bᵀ, C]]` already rotated, and `P = [p]×`:
    /// `[[A, B - A P], [Bᵀ + P A, C + P B - Bᵀ P - P A P]]`.
    pub fn congruence_force_motion(&self, x: &Se3) -> Mat6 {
        // For a symmetric operator (articulated inertias) the lower-left block is the transpose of the
        // upper-right one and A, C are symmetric; this is exploited below, so `self` must be symmetric.
        // Products by P = [p]× take two terms per entry (its zero diagonal), and C'' is symmetric: its
        // upper triangle from C'' = C + P B2 + (P B)ᵀ with B2 = B - A P (Bᵀ P = -(P B)ᵀ since Pᵀ = -P).
        let r = &x.rotation;
        let a = symmetric_congruence(r, &self.block(0, 0));
        let b = (*r * self.block(0, 1)).mul_transpose(r);
        let c = symmetric_congruence(r, &self.block(1, 1));
        let p = x.translation;
        let b2 = b - mul_skew(&a, p);
        let (pb2, pb) = (skew_mul(p, &b2), skew_mul(p, &b));
        let mut out = Mat6::ZERO;
        for i in 0..3 {
            for j in 0..3 {
                out.m[i][j] = a.m[i][j];
                out.m[i][j + 3] = b2.m[i][j];
                out.m[j + 3][i] = b2.m[i][j];
            }
            for j in i..3 {
                let v = c.m[i][j] + pb2.m[i][j] + pb.m[j][i];
                out.m[i + 3][j + 3] = v;
                out.m[j + 3][i + 3] = v;
            }
        }
        out
    }
    /// Symmetric rank-k update `self -= U D⁻¹ Uᵀ` given `U` (6×k, as k columns) and `D⁻¹` (k×k, row-major).
    pub fn sub_low_rank(&mut self, u: &[[f64; 6]], dinv: &[f64]) {
        let k = u.len();
        if k == 1 {
            let (u, s) = (&u[0], dinv[0]);
            for i in 0..6 {
                let ui = u[i] * s;
                for j in i..6 {
                    let v = ui * u[j];
                    self.m[i][j] -= v;
                    if j != i {
                        self.m[j][i] -= v;
                    }
                }
            }
            return;
        }
        for i in 0..6 {
            for j in i..6 {
                let mut s = 0.0;
                for a in 0..k {
                    let ua = u[a][i];
                    for b in 0..k {
                        s += ua * dinv[a * k + b] * u[b][j];
                    }
                }
                self.m[i][j] -= s;
                if j != i {
                    self.m[j][i] -= s;
                }
            }
        }
    }
    /// Largest absolute entry.
    pub fn max_abs(&self) -> f64 {
        self.m.iter().flatten().fold(0.0_f64, |a, b| a.max(b.abs()))
    }
}

impl Add for Mat6 {
    type Output = Mat6;
    fn add(mut self, o: Mat6) -> Mat6 {
        self += o;
        self
    }
}
impl AddAssign for Mat6 {
    #[inline]
    fn add_assign(&mut self, o: Mat6) {
        for i in 0..6 {
            for j in 0..6 {
                self.m[i][j] += o.m[i][j];
            }
        }
    }
}
impl Sub for Mat6 {
    type Output = Mat6;
    fn sub(mut self, o: Mat6) -> Mat6 {
        self -= o;
        self
    }
}
impl SubAssign for Mat6 {
    #[inline]
    fn sub_assign(&mut self, o: Mat6) {
        for i in 0..6 {
            for j in 0..6 {
                self.m[i][j] -= o.m[i][j];
            }
        }
    }
}

/// `R S Rᵀ` for a symmetric `S`: the upper triangle from `A = R S` (six 3-term products), mirrored.
#[inline(always)]
fn symmetric_congruence(r: &Mat3, s: &Mat3) -> Mat3 {
    let a = *r * *s;
    let mut out = Mat3::ZERO;
    for i in 0..3 {
        for j in i..3 {
            let v = a.m[i][0] * r.m[j][0] + a.m[i][1] * r.m[j][1] + a.m[i][2] * r.m[j][2];
            out.m[i][j] = v;
            out.m[j][i] = v;
        }
    }
    out
}

/// `X [v]×`: column j of `[v]×` has two non-zero entries, so two products per entry.
#[inline(always)]
fn mul_skew(x: &Mat3, v: crate::Vec3) -> Mat3 {
    let mut out = Mat3::ZERO;
    for i in 0..3 {
        let row = &x.m[i];
        out.m[i] = [
            row[1] * v.z - row[2] * v.y,
            row[2] * v.x - row[0] * v.z,
            row[0] * v.y - row[1] * v.x,
        ];
    }
    out
}

/// `[v]× X`: row i of `[v]×` has two non-zero entries, so two products per entry.
#[inline(always)]
fn skew_mul(v: crate::Vec3, x: &Mat3) -> Mat3 {
    let mut out = Mat3::ZERO;
    for j in 0..3 {
        let (x0, x1, x2) = (x.m[0][j], x.m[1][j], x.m[2][j]);
        out.m[0][j] = v.y * x2 - v.z * x1;
        out.m[1][j] = v.z * x0 - v.x * x2;
        out.m[2][j] = v.x * x1 - v.y * x0;
    }
    out
}
