//! `sin` and `cos` of a joint angle without a call into libm: FreeBSD msun's kernels and its medium-size
//! argument reduction, inlined at the caller.
//!
//! A call to libm's `sincos` costs about 190 instructions on x86-64 (glibc 2.36's `__sincos_fma`, counted
//! with callgrind) and, the SysV ABI making every vector register caller-saved, forces the caller's live
//! floating-point state through memory. The kinematics call it once per revolute joint and per pass
//! (JVRC-1: 44 times in each CRBA, RNEA, ABA and Jacobian pass). [`sin_cos`] is about 40 instructions for
//! `|x| ≤ π/4` and about 60 up to `|x| < 2²⁰·π/2`, and leaves the registers alone.
//!
//! Method (msun `s_sin.c`, `s_cos.c`, `e_rem_pio2.c`, `k_sin.c`, `k_cos.c`):
//! 1. `|x| ≲ π/4`: the kernels directly.
//! 2. `|x| < 2²⁰·π/2`: `x = n·π/2 + (y₀ + y₁)` by Cody–Waite reduction with π/2 split in three 33-bit
//!    parts and their tails, a second and third step only when the first cancels (`y₀ + y₁` good to 85, 118
//!    or 151 bits); then the kernels on `(y₀, y₁)` and the quadrant `n mod 4`.
//! 3. Larger, infinite or NaN: `f64::sin_cos` (libm's Payne–Hanek reduction; never a joint angle).
//!
//! msun documents an error below one ulp. The tests compare with libm over 10⁶ arguments per range, near
//! multiples of π/2 and at the range limits: never more than one ulp apart (`tests/trig.rs`).
//!
//! The coefficients and the split of π/2 are msun's, with their published digits:
//!   Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//!   Developed at SunSoft, a Sun Microsystems, Inc. business.
//!   Permission to use, copy, modify, and distribute this software is freely granted, provided that this
//!   notice is preserved.

/// msun's minimax polynomials of `sin x / x` (`S1..S6`, `k_sin.c`) and `cos x` (`C1..C6`, `k_cos.c`) on
/// `|x| ≤ π/4` (relative error of each polynomial at most 2⁻⁵⁸), and the reduction's constants
/// (`e_rem_pio2.c`): `2/π` to 53 bits, `π/2 = PIO2_1 + PIO2_2 + PIO2_3 + PIO2_3T` in 33-bit parts, and the
/// tails `PIO2_1T = π/2 − PIO2_1`, `PIO2_2T = π/2 − (PIO2_1 + PIO2_2)`. Each literal rounds to the f64 msun
/// uses.
#[allow(clippy::excessive_precision)]
pub mod msun {
    /// `sin x / x` polynomial, coefficient of `x²`.
    pub const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    /// Coefficient of `x⁴`.
    pub const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    /// Coefficient of `x⁶`.
    pub const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    /// Coefficient of `x⁸`.
    pub const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    /// Coefficient of `x¹⁰`.
    pub const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    /// Coefficient of `x¹²`.
    pub const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    /// `cos x` polynomial, coefficient of `x⁴`.
    pub const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    /// Coefficient of `x⁶`.
    pub const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    /// Coefficient of `x⁸`.
    pub const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    /// Coefficient of `x¹⁰`.
    pub const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    /// Coefficient of `x¹²`.
    pub const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    /// Coefficient of `x¹⁴`.
    pub const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    /// `2/π` to 53 bits (0x3FE45F30_6DC9C883, msun's `6.36619772367581382433e-01`: the f64 nearest to 2/π).
    pub const INVPIO2: f64 = core::f64::consts::FRAC_2_PI;
    /// The first 33 bits of `π/2` (0x3FF921FB_54400000).
    pub const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
    /// `π/2 − PIO2_1` (0x3DD0B461_1A626331).
    pub const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    /// The second 33 bits of `π/2` (0x3DD0B461_1A600000).
    pub const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
    /// `π/2 − (PIO2_1 + PIO2_2)` (0x3BA3198A_2E037073).
    pub const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
    /// The third 33 bits of `π/2` (0x3BA3198A_2E000000).
    pub const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
    /// `π/2 − (PIO2_1 + PIO2_2 + PIO2_3)` (0x397B839A_252049C1).
    pub const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;
}
use msun::*;

/// `1.5 · 2⁵²`: adding and subtracting it rounds a float below 2⁵¹ in magnitude to the nearest integer
/// (ties to even) in the default rounding mode.
const TO_INT: f64 = 6_755_399_441_055_744.0;

/// msun's `r_s(z)` (`k_sin.c`), `z = x²`, `|x| ≲ π/4`: `sin x ≈ x + x z (S1 + z r_s(z))`.
#[inline(always)]
pub fn sin_poly(z: f64) -> f64 {
    let w = z * z;
    S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
}

/// msun's `r_c(z)` (`k_cos.c`), `z = x²`, `|x| ≲ π/4`: `cos x ≈ 1 − z/2 + z r_c(z)`.
#[inline(always)]
pub fn cos_poly(z: f64) -> f64 {
    let w = z * z;
    z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
}

/// `cos(x + y)` from `z = x²` and `xy = x·y` (`y` the tail of `x`), msun's `k_cos.c`: `1 − z/2` split as
/// `w + ((1 − w) − z/2)` so that no bit of it is lost.
#[inline(always)]
fn cos_with_tail(z: f64, xy: f64) -> f64 {
    let r = cos_poly(z);
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - xy))
}

/// `cos x` for `|x| ≲ π/4` from `z = x²` alone (an exact argument).
#[inline(always)]
pub fn cos_of_square(z: f64) -> f64 {
    cos_with_tail(z, 0.0)
}

/// `sin(x + y)` for `|x + y| ≲ π/4`, `y` the tail of `x` (`|y| ≤ ulp(x)/2`).
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let r = sin_poly(z);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// `sin x` for `|x| ≲ π/4` (`kernel_sin(x, 0)` as msun writes it for an exact argument).
#[inline(always)]
fn kernel_sin_exact(x: f64) -> f64 {
    let z = x * x;
    let r = sin_poly(z);
    let v = z * x;
    x + v * (S1 + z * r)
}

/// The high 32 bits of `x`'s representation without the sign bit.
#[inline(always)]
fn high_word_abs(x: f64) -> u32 {
    ((x.to_bits() >> 32) as u32) & 0x7fff_ffff
}

/// `x = n·π/2 + (y₀ + y₁)` for `π/4 ≲ |x| < 2²⁰·π/2` (`ix` the high word of `|x|`): `(n, y₀, y₁)`,
/// `|y₀ + y₁| ≲ π/4`.
#[inline(always)]
fn reduce_medium(x: f64, ix: u32) -> (i32, f64, f64) {
    let fnum = (x * INVPIO2 + TO_INT) - TO_INT;
    let n = fnum as i32;
    let mut r = x - fnum * PIO2_1;
    let mut w = fnum * PIO2_1T;
    let j = (ix >> 20) as i32;
    let mut y0 = r - w;
    let lost = |y: f64| j - ((high_word_abs(y) >> 20) & 0x7ff) as i32;
    // One more step of the reduction with the next 33 bits of π/2 (`part`) and their tail: `r` less
    // `fnum · part`, exactly, and the new tail `w`.
    let step = |r: f64, part: f64, tail: f64| {
        let w = fnum * part;
        let rr = r - w;
        let w = fnum * tail - ((r - rr) - w);
        (rr, w, rr - w)
    };
    if lost(y0) > 16 {
        // The first step cancelled more than 16 bits: a second, good to 118 bits.
        (r, w, y0) = step(r, PIO2_2, PIO2_2T);
        if lost(y0) > 49 {
            // And a third, good to 151 bits, which covers every double below 2²⁰·π/2.
            (r, w, y0) = step(r, PIO2_3, PIO2_3T);
        }
    }
    (n, y0, (r - y0) - w)
}

/// `(sin x, cos x)`, `x` in rad: within one ulp of libm's (see the module docs); libm's own for
/// `|x| ≥ 2²⁰·π/2`, infinities and NaN.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let ix = high_word_abs(x);
    if ix <= 0x3fe9_21fb {
        // |x| ≲ π/4. Below 2⁻²⁶ sin x rounds to x, below about 2⁻²⁷ cos x to 1 (msun's thresholds), and the
        // polynomials would only compute tiny, possibly subnormal, squares.
        let s = if ix < 0x3e50_0000 { x } else { kernel_sin_exact(x) };
        let c = if ix < 0x3e46_a09e {
            1.0
        } else {
            cos_of_square(x * x)
        };
        return (s, c);
    }
    if ix >= 0x4139_21fb {
        return x.sin_cos();
    }
    let (n, y0, y1) = reduce_medium(x, ix);
    let (s, c) = (kernel_sin(y0, y1), cos_with_tail(y0 * y0, y0 * y1));
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}
