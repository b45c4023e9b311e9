//! `trig::sin_cos` against libm's `f64::sin_cos`: at most one ulp apart on 10⁶ arguments per range, near
//! multiples of π/2 (where the reduction cancels) and at every branch boundary; and a negative control: a
//! one-step reduction, which the same arguments show more than one ulp off.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use mrqp_spatial::trig::{msun, sin_cos};
use mrqp_test_support::SplitMix64;

/// The distance in ulps between `a` and `b` (both finite, or both the same non-finite value).
fn ulps(a: f64, b: f64) -> u64 {
    if a.is_nan() && b.is_nan() {
        return 0;
    }
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 { i64::MIN - bits } else { bits }
    };
    key(a).abs_diff(key(b))
}

/// The largest distance to libm over `xs`, for sine and cosine, with its argument.
fn worst(xs: impl Iterator<Item = f64>, f: impl Fn(f64) -> (f64, f64)) -> (u64, f64) {
    let mut out = (0, 0.0);
    for x in xs {
        let (s, c) = f(x);
        let (ls, lc) = x.sin_cos();
        let d = ulps(s, ls).max(ulps(c, lc));
        if d > out.0 {
            out = (d, x);
        }
    }
    out
}

fn assert_within_one_ulp(what: &str, xs: impl Iterator<Item = f64>) {
    let (d, x) = worst(xs, sin_cos);
    assert!(
        d <= 1,
        "{what}: sin_cos({x:e}) = {:?}, libm {:?}: {d} ulps apart",
        sin_cos(x),
        x.sin_cos()
    );
}

/// Arguments next to `k·π/2` for `k = 1..=n` (step `step`), each the nearest double and four ulps either side:
/// where the reduction's first step cancels.
fn near_multiples(n: u64, step: u64) -> impl Iterator<Item = f64> {
    (1..=n).step_by(step as usize).flat_map(|k| {
        let x = k as f64 * FRAC_PI_2;
        let b = x.to_bits();
        (b - 4..=b + 4).flat_map(|u| [f64::from_bits(u), -f64::from_bits(u)])
    })
}

#[test]
fn within_one_ulp_of_libm_on_random_arguments() {
    let mut rng = SplitMix64::new(17);
    for (lo, hi) in [(-FRAC_PI_4, FRAC_PI_4), (-7.0, 7.0), (-1e3, 1e3), (-1.6e6, 1.6e6)] {
        let xs: Vec<f64> = (0..1_000_000).map(|_| rng.range(lo, hi)).collect();
        assert_within_one_ulp(&format!("uniform in [{lo}, {hi})"), xs.into_iter());
    }
    // Magnitudes spread over 2⁻⁶⁰..2²², both signs: the tiny-argument branches, the kernels, the reduction
    // and libm's range above 2²⁰·π/2.
    let xs: Vec<f64> = (0..1_000_000)
        .map(|_| {
            let m = rng.range(-60.0, 22.0).exp2();
            if rng.next_u64() & 1 == 0 { m } else { -m }
        })
        .collect();
    assert_within_one_ulp("log-uniform magnitudes", xs.into_iter());
}

#[test]
fn within_one_ulp_of_libm_next_to_multiples_of_half_pi() {
    assert_within_one_ulp("k pi/2, k <= 20000", near_multiples(20_000, 1));
    assert_within_one_ulp("k pi/2, k < 2^20", near_multiples(1 << 20, 97));
}

#[test]
fn within_one_ulp_of_libm_at_the_branch_boundaries() {
    // The high words where the branches change (|x| ≈ π/4, 2⁻²⁶, 2⁻²⁷·√2, 2²⁰·π/2), each with the first,
    // last and a few middle low words, both signs; the signed zeros, the smallest subnormal, the infinities
    // and NaN.
    let mut xs = vec![
        0.0,
        -0.0,
        f64::from_bits(1),
        f64::MIN_POSITIVE,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    xs.push(f64::NAN);
    for high in [0x3fe9_21fbu64, 0x3e50_0000, 0x3e46_a09e, 0x4139_21fb] {
        for h in high - 1..=high + 1 {
            for low in [0u64, 1, 0x5444_2d18, 0x8000_0000, 0xffff_fffe, 0xffff_ffff] {
                let x = f64::from_bits((h << 32) | low);
                xs.extend([x, -x]);
            }
        }
    }
    xs.extend([
        FRAC_PI_4,
        FRAC_PI_2,
        std::f64::consts::PI,
        1_647_099.0,
        1_647_100.0,
    ]);
    assert_within_one_ulp("branch boundaries", xs.iter().copied());
    assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits(), "sin(-0) is -0");
    assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
}

/// Every constant is the double msun's source names by its two 32-bit words (`e_rem_pio2.c`, `k_sin.c`,
/// `k_cos.c`): a mistyped digit of a decimal literal shows here.
#[test]
fn the_constants_are_msuns_bit_patterns() {
    use msun::*;
    let words = [
        (S1, 0xBFC5_5555_5555_5549u64),
        (S2, 0x3F81_1111_1110_F8A6),
        (S3, 0xBF2A_01A0_19C1_61D5),
        (S4, 0x3EC7_1DE3_57B1_FE7D),
        (S5, 0xBE5A_E5E6_8A2B_9CEB),
        (S6, 0x3DE5_D93A_5ACF_D57C),
        (C1, 0x3FA5_5555_5555_554C),
        (C2, 0xBF56_C16C_16C1_5177),
        (C3, 0x3EFA_01A0_19CB_1590),
        (C4, 0xBE92_7E4F_809C_52AD),
        (C5, 0x3E21_EE9E_BDB4_B1C4),
        (C6, 0xBDA8_FAE9_BE88_38D4),
        (INVPIO2, 0x3FE4_5F30_6DC9_C883),
        (PIO2_1, 0x3FF9_21FB_5440_0000),
        (PIO2_1T, 0x3DD0_B461_1A62_6331),
        (PIO2_2, 0x3DD0_B461_1A60_0000),
        (PIO2_2T, 0x3BA3_198A_2E03_7073),
        (PIO2_3, 0x3BA3_198A_2E00_0000),
        (PIO2_3T, 0x397B_839A_2520_49C1),
    ];
    for (i, (x, bits)) in words.iter().enumerate() {
        assert_eq!(
            x.to_bits(),
            *bits,
            "constant {i}: {x:e} is {:#018X}, msun's is {bits:#018X}",
            x.to_bits()
        );
    }
}

/// The negative control: the reduction without its second and third steps (`x − n·PIO2_1 − n·PIO2_1T`,
/// good to 85 bits) is more than one ulp off next to multiples of π/2, so the arguments above can see a
/// reduction that loses bits.
#[test]
fn a_one_step_reduction_fails_next_to_multiples_of_half_pi() {
    let one_step = |x: f64| {
        let n = (x * msun::INVPIO2).round();
        let y = (x - n * msun::PIO2_1) - n * msun::PIO2_1T;
        let (s, c) = sin_cos(y);
        match (n as i64).rem_euclid(4) {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    };
    let (d, x) = worst(near_multiples(20_000, 1), one_step);
    assert!(
        d > 1_000,
        "the one-step reduction is only {d} ulps off (at {x:e})"
    );
}
