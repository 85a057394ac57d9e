//! Dense Cholesky factorisation `K = L·Lᵀ` of a symmetric positive definite matrix, and
//! solves with it (Golub and Van Loan, "Matrix Computations", 4th ed., 4.2). The stress
//! solver factors each node's 6×6 block and its coarse system with it.

/// Factors the `dim × dim` symmetric matrix `k` (row by row) in place into its lower
/// Cholesky factor (the upper triangle zeroed), after adding `regularisation` times its
/// largest diagonal entry to the diagonal. Returns `false`, leaving `k` partly
/// overwritten, when a pivot is NaN or at most `min_pivot` times its diagonal entry (so
/// `min_pivot` 0 asks only for positive pivots).
pub(crate) fn factor(k: &mut [f64], dim: usize, regularisation: f64, min_pivot: f64) -> bool {
    if regularisation > 0.0 {
        let largest = (0..dim).map(|i| k[i * dim + i]).fold(0.0, f64::max);
        for i in 0..dim {
            k[i * dim + i] += regularisation * largest;
        }
    }
    for j in 0..dim {
        let diagonal = k[j * dim + j];
        let mut d = diagonal;
        for l in 0..j {
            d -= k[j * dim + l] * k[j * dim + l];
        }
        if d.is_nan() || d <= min_pivot * diagonal.abs() {
            return false;
        }
        let d = d.sqrt();
        k[j * dim + j] = d;
        for i in j + 1..dim {
            let mut s = k[i * dim + j];
            for l in 0..j {
                s -= k[i * dim + l] * k[j * dim + l];
            }
            k[i * dim + j] = s / d;
        }
    }
    for i in 0..dim {
        for j in i + 1..dim {
            k[i * dim + j] = 0.0;
        }
    }
    true
}

/// Solves `L·Lᵀ·x = b` in place, `l` a factor from [`factor`].
pub(crate) fn solve(l: &[f64], dim: usize, b: &mut [f64]) {
    for i in 0..dim {
        let row = &l[i * dim..i * dim + i];
        let s = dot(row, &b[..i]);
        b[i] = (b[i] - s) / l[i * dim + i];
    }
    for i in (0..dim).rev() {
        b[i] /= l[i * dim + i];
        let bi = b[i];
        for (x, a) in b[..i].iter_mut().zip(&l[i * dim..i * dim + i]) {
            *x -= a * bi;
        }
    }
}

/// `Σ aᵢ·xᵢ` in four running sums, so that the sum is not one chain of additions.
fn dot(a: &[f64], x: &[f64]) -> f64 {
    let mut sums = [0.0f64; 4];
    let (a4, x4) = (a.chunks_exact(4), x.chunks_exact(4));
    let tail: f64 = a4
        .remainder()
        .iter()
        .zip(x4.remainder())
        .map(|(a, x)| a * x)
        .sum();
    for (a, x) in a4.zip(x4) {
        for k in 0..4 {
            sums[k] += a[k] * x[k];
        }
    }
    (sums[0] + sums[1]) + (sums[2] + sums[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_and_solves_a_definite_matrix_and_refuses_a_singular_one() {
        let m = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let mut l = m;
        assert!(factor(&mut l, 3, 0.0, 0.0));
        let mut x = [1.0, 2.0, 3.0];
        solve(&l, 3, &mut x);
        for r in 0..3 {
            let mx: f64 = (0..3).map(|c| m[r * 3 + c] * x[c]).sum();
            assert!((mx - [1.0, 2.0, 3.0][r]).abs() < 1e-12);
        }
        let mut singular = [1.0, 1.0, 1.0, 1.0];
        assert!(!factor(&mut singular.clone(), 2, 0.0, 1e-12));
        assert!(factor(&mut singular, 2, 1e-9, 0.0));
    }
}
