use crate::{Force, Mat3, Mat6, Motion, Se3, Vec3};
use core::ops::{Add, AddAssign};

/// Spatial inertia of a rigid body in some frame: mass `m` (kg), centre of mass `c` (m, in that frame) and
/// rotational inertia `I_c` (kg·m², about `c`, in that frame's orientation), as Pinocchio's `Inertia`.
///
/// As a 6×6 matrix acting on `[v; ω]`:
/// `Y = [[m I, -m [c]×], [m [c]×, I_c - m [c]×²]]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Inertia {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Centre of mass `c` (m).
    pub lever: Vec3,
    /// Rotational inertia about the centre of mass `I_c` (kg·m²), symmetric.
    pub rotational: Mat3,
}

impl Inertia {
    /// The zero inertia.
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        lever: Vec3::ZERO,
        rotational: Mat3::ZERO,
    };

    /// Builds `(m, c, I_c)`.
    #[inline(always)]
    pub const fn from_parts(mass: f64, lever: Vec3, rotational: Mat3) -> Self {
        Inertia {
            mass,
            lever,
            rotational,
        }
    }
    /// The momentum `Y v = [m (v - c × ω); I_c ω + c × (m (v - c × ω))]`.
    #[inline(always)]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        let lin = (v.linear - self.lever.cross(v.angular)) * self.mass;
        Force {
            linear: lin,
            angular: self.rotational * v.angular + self.lever.cross(lin),
        }
    }
    /// The bias force `v ×* (Y v)`.
    #[inline(always)]
    pub fn bias_force(&self, v: &Motion) -> Force {
        v.cross_force(&self.mul_motion(v))
    }
    /// The lower Cholesky factor `L` of `I_c` (`L Lᵀ = I_c`), as `[l₀₀, l₁₀, l₁₁, l₂₀, l₂₁, l₂₂]`, for
    /// [`OriginInertia::from_placed_factored`]; `None` when a pivot is not positive (`I_c` singular or not
    /// positive definite, e.g. a point mass), or a last pivot below zero.
    pub fn rotational_cholesky(&self) -> Option<[f64; 6]> {
        let i = &self.rotational.m;
        if i[0][0].is_nan() || i[0][0] <= 0.0 {
            return None;
        }
        let l00 = i[0][0].sqrt();
        let (l10, l20) = (i[1][0] / l00, i[2][0] / l00);
        let d1 = i[1][1] - l10 * l10;
        if d1.is_nan() || d1 <= 0.0 {
            return None;
        }
        let l11 = d1.sqrt();
        let l21 = (i[2][1] - l20 * l10) / l11;
        let d2 = i[2][2] - l20 * l20 - l21 * l21;
        if d2.is_nan() || d2 < 0.0 {
            return None;
        }
        Some([l00, l10, l11, l20, l21, d2.sqrt()])
    }
    /// Rotational inertia about the frame origin: `I_c - m [c]×²`.
    #[inline]
    pub fn rotational_at_origin(&self) -> Mat3 {
        let s = Mat3::skew(self.lever);
        self.rotational - (s * s) * self.mass
    }
    /// The dense 6×6 matrix `Y`.
    pub fn to_mat6(&self) -> Mat6 {
        let m = self.mass;
        let mc = Mat3::skew(self.lever) * m;
        let mut out = Mat6::ZERO;
        let ang = self.rotational_at_origin();
        for i in 0..3 {
            out.m[i][i] = m;
            for j in 0..3 {
                out.m[i][j + 3] = -mc.m[i][j];
                out.m[i + 3][j] = mc.m[i][j];
                out.m[i + 3][j + 3] = ang.m[i][j];
            }
        }
        out
    }
    /// Kinetic energy `½ vᵀ Y v` (J).
    #[inline]
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&self.mul_motion(v))
    }
    /// True when every value is finite.
    pub fn is_finite(&self) -> bool {
        self.mass.is_finite() && self.lever.is_finite() && self.rotational.is_finite()
    }
}

impl Add for Inertia {
    type Output = Inertia;
    /// The inertia of two bodies rigidly joined, both expressed in the same frame.
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        let mass = self.mass + o.mass;
        if mass <= 0.0 {
            return Inertia {
                mass: 0.0,
                lever: Vec3::ZERO,
                rotational: self.rotational + o.rotational,
            };
        }
        let lever = (self.lever * self.mass + o.lever * o.mass) * (1.0 / mass);
        let d = self.lever - o.lever;
        let s = Mat3::skew(d);
        let shift = (s * s) * (-(self.mass * o.mass) / mass);
        Inertia {
            mass,
            lever,
            rotational: self.rotational + o.rotational + shift,
        }
    }
}
impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        *self = *self + o;
    }
}

/// Spatial inertia in "origin" form: mass `m` (kg), first moment `h = m c` (kg·m) and rotational inertia about
/// the frame origin `I_O = I_c - m [c]×²` (kg·m²). Sums of bodies expressed in one frame are plain sums in this
/// form, which makes it the cheap representation for composite inertias (CRBA, centroidal dynamics).
///
/// `Y v = [m v - h × ω; I_O ω + h × v]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct OriginInertia {
    /// Mass `m` (kg).
    pub mass: f64,
    /// First moment of mass `h = m c` (kg·m).
    pub first_moment: Vec3,
    /// Rotational inertia about the frame origin (kg·m²), symmetric.
    pub rotational: Mat3,
}

impl OriginInertia {
    /// The zero inertia.
    pub const ZERO: OriginInertia = OriginInertia {
        mass: 0.0,
        first_moment: Vec3::ZERO,
        rotational: Mat3::ZERO,
    };

    /// The inertia `y` (expressed in frame `b`) expressed in frame `a`, for `x = a_from_b`, in origin form.
    #[inline]
    pub fn from_placed(x: &Se3, y: &Inertia) -> OriginInertia {
        let c = x.act_point(y.lever);
        let m = y.mass;
        // R I_c Rᵀ - m c cᵀ + m |c|² 1 (= R I_c Rᵀ - m [c]×²), symmetric: the six entries of the upper
        // triangle from A = R I_c, each mirrored (bit for bit symmetric, 18 products fewer than the full
        // product and the full outer product).
        let a = x.rotation * y.rotational;
        OriginInertia::shifted(&a.m, &x.rotation.m, m, c)
    }
    /// [`OriginInertia::from_placed`] from the lower Cholesky factor `l` of `y`'s rotational inertia
    /// ([`Inertia::rotational_cholesky`]): `R I_c Rᵀ = (R L)(R L)ᵀ`, with `R L` in 18 products (L is
    /// triangular) instead of 27 for `R I_c`, and the upper triangle of `(R L)(R L)ᵀ` in 18 as before. Equal to
    /// [`OriginInertia::from_placed`] up to rounding (`L Lᵀ` is `I_c` to a few ulps).
    #[inline]
    pub fn from_placed_factored(x: &Se3, y: &Inertia, l: &[f64; 6]) -> OriginInertia {
        let c = x.act_point(y.lever);
        let m = y.mass;
        let r = &x.rotation.m;
        let row = |ri: &[f64; 3]| {
            [
                ri[0] * l[0] + ri[1] * l[1] + ri[2] * l[3],
                ri[1] * l[2] + ri[2] * l[4],
                ri[2] * l[5],
            ]
        };
        let b = [row(&r[0]), row(&r[1]), row(&r[2])];
        OriginInertia::shifted(&b, &b, m, c)
    }
    /// The origin form of mass `m` at `c` with the rotational inertia about `c` given as `A Bᵀ` (rows of `a`
    /// and `b`, `A Bᵀ` symmetric): `I_O = A Bᵀ - m c cᵀ + m |c|² 1` from its upper triangle, each entry mirrored
    /// (bit for bit symmetric).
    #[inline(always)]
    fn shifted(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3], m: f64, c: Vec3) -> OriginInertia {
        let mc = c * m;
        let cc = c.norm_squared();
        let mut i_o = Mat3::ZERO;
        for i in 0..3 {
            for j in i..3 {
                let v = a[i][0] * b[j][0] + a[i][1] * b[j][1] + a[i][2] * b[j][2] - mc[i] * c[j];
                i_o.m[i][j] = v;
                i_o.m[j][i] = v;
            }
            i_o.m[i][i] += m * cc;
        }
        OriginInertia {
            mass: m,
            first_moment: mc,
            rotational: i_o,
        }
    }
    /// The momentum `Y v`.
    #[inline(always)]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force {
            linear: v.linear * self.mass - self.first_moment.cross(v.angular),
            angular: self.rotational * v.angular + self.first_moment.cross(v.linear),
        }
    }
    /// The centre of mass `h / m` (the origin when the mass is zero).
    #[inline]
    pub fn com(&self) -> Vec3 {
        if self.mass > 0.0 {
            self.first_moment * (1.0 / self.mass)
        } else {
            Vec3::ZERO
        }
    }
    /// Back to `(m, c, I_c)`.
    pub fn to_inertia(&self) -> Inertia {
        let c = self.com();
        let s = Mat3::skew(c);
        Inertia::from_parts(self.mass, c, self.rotational + (s * s) * self.mass)
    }
}

impl Add for OriginInertia {
    type Output = OriginInertia;
    #[inline(always)]
    fn add(self, o: OriginInertia) -> OriginInertia {
        OriginInertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}
impl AddAssign for OriginInertia {
    #[inline(always)]
    fn add_assign(&mut self, o: OriginInertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}
