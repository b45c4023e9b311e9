//! Time laws: minimum-jerk (quintic) blends between keyframes.

/// The minimum-jerk blend `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` on `τ ∈ [0, 1]` (clamped outside): `s(0) = 0`,
/// `s(1) = 1`, first and second derivatives zero at both ends.
pub fn min_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// A scalar function of time through keyframes `(t_k, v_k)`: constant before the first and after the last,
/// and [`min_jerk`] blends between consecutive keyframes. Every blend starts and ends at rest, so the whole
/// curve is C² (its velocity and acceleration vanish at every keyframe).
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframes {
    keys: Vec<(f64, f64)>,
}

impl Keyframes {
    /// Keyframes with strictly increasing, finite times and finite values; `None` otherwise or when empty.
    pub fn new(keys: &[(f64, f64)]) -> Option<Self> {
        let finite = keys.iter().all(|(t, v)| t.is_finite() && v.is_finite());
        let increasing = keys.windows(2).all(|w| w[1].0 > w[0].0);
        (!keys.is_empty() && finite && increasing).then(|| Keyframes { keys: keys.to_vec() })
    }

    /// The value at time `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        let k = &self.keys;
        let last = k[k.len() - 1];
        if t <= k[0].0 {
            return k[0].1;
        }
        if t >= last.0 {
            return last.1;
        }
        let i = k.partition_point(|(tk, _)| *tk <= t) - 1;
        let (t0, v0) = k[i];
        let (t1, v1) = k[i + 1];
        v0 + (v1 - v0) * min_jerk((t - t0) / (t1 - t0))
    }

    /// Time of the last keyframe (s).
    pub fn end_time(&self) -> f64 {
        self.keys[self.keys.len() - 1].0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blends_are_c2_at_the_keys() {
        let k = Keyframes::new(&[(0.0, 0.0), (1.0, 0.0), (3.0, 0.3), (4.0, -0.2)]).unwrap();
        let h = 1e-4;
        for t in [1.0, 3.0] {
            let v = (k.value(t + h) - k.value(t - h)) / (2.0 * h);
            let a = (k.value(t + h) - 2.0 * k.value(t) + k.value(t - h)) / (h * h);
            assert!(v.abs() < 1e-6 && a.abs() < 1e-2, "t = {t}: v = {v}, a = {a}");
        }
        assert_eq!(k.value(-1.0), 0.0);
        assert_eq!(k.value(3.0), 0.3);
        assert_eq!(k.value(10.0), -0.2);
        assert!((k.value(2.0) - 0.15).abs() < 1e-12);
        assert!(Keyframes::new(&[(1.0, 0.0), (1.0, 1.0)]).is_none());
        assert!(Keyframes::new(&[]).is_none());
    }
}
