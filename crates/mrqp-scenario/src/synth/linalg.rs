//! Small dense linear algebra for the IK: a symmetric positive-definite solve by Cholesky factorisation.
//!
//! The IK's normal equations are 72 × 72; a plain `O(n³/3)` factorisation is a few tens of microseconds, so
//! this module stays dependency-free instead of reaching for a dense-matrix library.

/// Solves `H x = g` in place (`g` becomes `x`) for a symmetric positive-definite `H` (`n × n`, row-major,
/// overwritten by its Cholesky factor `L` in the lower triangle). Returns `false` when `H` is not positive
/// definite (a pivot `≤ 0` or not finite); `g` is then left in an unspecified state.
pub(crate) fn cholesky_solve(h: &mut [f64], g: &mut [f64], n: usize) -> bool {
    if h.len() != n * n || g.len() != n {
        return false;
    }
    // H = L Lᵀ, L lower-triangular, stored in the lower triangle of `h`.
    for j in 0..n {
        let mut d = h[j * n + j];
        for k in 0..j {
            d -= h[j * n + k] * h[j * n + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        h[j * n + j] = d;
        for i in j + 1..n {
            let mut s = h[i * n + j];
            for k in 0..j {
                s -= h[i * n + k] * h[j * n + k];
            }
            h[i * n + j] = s / d;
        }
    }
    // L y = g.
    for i in 0..n {
        let mut s = g[i];
        for k in 0..i {
            s -= h[i * n + k] * g[k];
        }
        g[i] = s / h[i * n + i];
    }
    // Lᵀ x = y.
    for i in (0..n).rev() {
        let mut s = g[i];
        for k in i + 1..n {
            s -= h[k * n + i] * g[k];
        }
        g[i] = s / h[i * n + i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::cholesky_solve;

    #[test]
    fn solves_a_small_spd_system() {
        // H = A Aᵀ + I for a fixed A; check H x = g.
        let n = 4;
        let a = [
            [1.0, 2.0, 0.0, -1.0],
            [0.5, -1.0, 3.0, 0.0],
            [2.0, 0.0, 1.0, 1.0],
            [0.0, 1.0, -2.0, 0.5],
        ];
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] =
                    (0..n).map(|k| a[i][k] * a[j][k]).sum::<f64>() + if i == j { 1.0 } else { 0.0 };
            }
        }
        let h0 = h.clone();
        let g0 = vec![1.0, -2.0, 0.5, 3.0];
        let mut x = g0.clone();
        assert!(cholesky_solve(&mut h, &mut x, n));
        for i in 0..n {
            let r: f64 = (0..n).map(|j| h0[i * n + j] * x[j]).sum::<f64>() - g0[i];
            assert!(r.abs() < 1e-12, "residual {r}");
        }
    }

    #[test]
    fn rejects_an_indefinite_matrix() {
        let mut h = vec![1.0, 2.0, 2.0, 1.0];
        let mut g = vec![1.0, 1.0];
        assert!(!cholesky_solve(&mut h, &mut g, 2));
        assert!(!cholesky_solve(&mut [1.0], &mut g, 2));
    }
}
