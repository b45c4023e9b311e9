//! The seeded pseudo-random generator of every test, benchmark and sample model: SplitMix64 (Steele, Lea and
//! Flood, *Fast splittable pseudorandom number generators*, OOPSLA 2014).
//!
//! One generator for the workspace, so that a seed means the same numbers everywhere, on every platform and
//! in every release: the sequence of a seed is fixed by [`SplitMix64::next_u64`] (checked against reference
//! values in its tests) and every other draw is a documented function of it.
//!
//! ```
//! use mrqp_test_support::SplitMix64;
//! let mut rng = SplitMix64::new(7);
//! let x = rng.range(-1.0, 1.0);
//! assert!((-1.0..1.0).contains(&x));
//! ```

/// SplitMix64: 64 bits of state, a Weyl sequence with increment [`SplitMix64::GAMMA`] through a 64-bit
/// finaliser. Not for cryptography.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The Weyl increment, `⌊2⁶⁴/φ⌋` rounded to odd.
    pub const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

    /// A generator whose state is the seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(Self::GAMMA);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`: the top 53 bits of [`SplitMix64::next_u64`] times `2⁻⁵³` (exact).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`: `lo + (hi - lo) · u` with `u` from [`SplitMix64::uniform`].
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// `N` values uniform in `[-r, r)`, drawn in order (a point of the cube of half-width `r`).
    pub fn symmetric<const N: usize>(&mut self, r: f64) -> [f64; N] {
        std::array::from_fn(|_| self.range(-r, r))
    }

    /// Fills `out`, in order, with values uniform in `[-r, r)`.
    pub fn fill(&mut self, out: &mut [f64], r: f64) {
        out.iter_mut().for_each(|x| *x = self.range(-r, r));
    }

    /// A standard normal draw (Box–Muller, cosine branch; two uniform draws, the first clamped away from 0).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sequence_is_the_reference_one() {
        // The first outputs for seed 1234567 of the reference algorithm (Vigna's splitmix64.c), computed
        // independently of this implementation.
        let mut rng = SplitMix64::new(1_234_567);
        let got: Vec<u64> = (0..5).map(|_| rng.next_u64()).collect();
        assert_eq!(
            got,
            [
                6_457_827_717_110_365_317,
                3_203_168_211_198_807_973,
                9_817_491_932_198_370_423,
                4_593_380_528_125_082_431,
                16_408_922_859_458_223_821,
            ]
        );
        // Seed 0: the first output is the finaliser of GAMMA.
        assert_eq!(SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn draws_stay_in_their_ranges_and_differ_by_seed() {
        let mut rng = SplitMix64::new(3);
        for _ in 0..10_000 {
            let u = rng.uniform();
            assert!((0.0..1.0).contains(&u), "{u}");
            let x = rng.range(-2.0, 5.0);
            assert!((-2.0..5.0).contains(&x), "{x}");
            assert!(rng.normal().is_finite());
        }
        let p: [f64; 3] = rng.symmetric(0.5);
        assert!(p.iter().all(|x| (-0.5..0.5).contains(x)), "{p:?}");
        let mut v = [9.0; 4];
        rng.fill(&mut v, 1.0);
        assert!(v.iter().all(|x| (-1.0..1.0).contains(x)), "{v:?}");
        assert_ne!(SplitMix64::new(1).next_u64(), SplitMix64::new(2).next_u64());
    }

    #[test]
    fn the_normal_draws_have_unit_variance() {
        let mut rng = SplitMix64::new(11);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard errors: 1/√n ≈ 0.007 for the mean, √(2/n) ≈ 0.01 for the variance.
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
    }

    #[test]
    fn symmetric_and_fill_draw_like_range() {
        let (mut a, mut b) = (SplitMix64::new(5), SplitMix64::new(5));
        let p: [f64; 3] = a.symmetric(0.3);
        assert_eq!(p, [b.range(-0.3, 0.3), b.range(-0.3, 0.3), b.range(-0.3, 0.3)]);
        let mut v = [0.0; 2];
        a.fill(&mut v, 2.0);
        assert_eq!(v, [b.range(-2.0, 2.0), b.range(-2.0, 2.0)]);
    }
}
