//! Small dense kernels on row-major slices.
//!
//! The DDP's matrices have a handful of rows (states up to 6, controls 2), so
//! plain loops over flat row-major buffers beat a general matrix library: no
//! allocation, no dispatch on shapes. Every function takes its dimensions
//! explicitly; `a[i * cols + j]` is row `i`, column `j`.

// Index loops mirror the formulas (row i, column j, control a).
#![allow(clippy::needless_range_loop)]

/// Factors the `n x n` row-major symmetric matrix `a` in place as `L L^T`
/// (Cholesky), writing `L` into the lower triangle; the strict upper triangle
/// is left untouched. Returns `false` if `a` is not positive definite (or has
/// a non-finite entry).
#[inline(always)]
pub(crate) fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for p in 0..j {
            d -= a[j * n + p] * a[j * n + p];
        }
        // `!(d > 0)` also rejects NaN.
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for p in 0..j {
                s -= a[i * n + p] * a[j * n + p];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Solves `L L^T y = b` in place (`b` becomes `y`), with `L` from [`cholesky`].
#[inline(always)]
pub(crate) fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for p in 0..i {
            s -= l[i * n + p] * b[p];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for p in i + 1..n {
            s -= l[p * n + i] * b[p];
        }
        b[i] = s / l[i * n + i];
    }
}

/// `y += A x` for the `rows x cols` matrix `A`.
#[inline(always)]
pub(crate) fn gemv_add(a: &[f64], rows: usize, cols: usize, x: &[f64], y: &mut [f64]) {
    for (i, yi) in y.iter_mut().enumerate().take(rows) {
        let row = &a[i * cols..(i + 1) * cols];
        *yi += row.iter().zip(x).map(|(r, v)| r * v).sum::<f64>();
    }
}

/// `y += A^T x` for the `rows x cols` matrix `A` (`x` has `rows` entries, `y`
/// has `cols`).
#[inline(always)]
pub(crate) fn gemv_t_add(a: &[f64], rows: usize, cols: usize, x: &[f64], y: &mut [f64]) {
    for (i, &xi) in x.iter().enumerate().take(rows) {
        let row = &a[i * cols..(i + 1) * cols];
        for (yj, r) in y.iter_mut().zip(row) {
            *yj += r * xi;
        }
    }
}

/// `C = A B` for `A` (`n x p`) and `B` (`p x m`); `C` is `n x m`.
#[inline(always)]
pub(crate) fn gemm(a: &[f64], b: &[f64], n: usize, p: usize, m: usize, c: &mut [f64]) {
    for i in 0..n {
        let ci = &mut c[i * m..(i + 1) * m];
        ci.fill(0.0);
        for q in 0..p {
            let aiq = a[i * p + q];
            let bq = &b[q * m..(q + 1) * m];
            for (cij, bqj) in ci.iter_mut().zip(bq) {
                *cij += aiq * bqj;
            }
        }
    }
}

/// `C += A^T B` for `A` (`p x n`) and `B` (`p x m`); `C` is `n x m`.
#[inline(always)]
pub(crate) fn gemm_tn_add(a: &[f64], b: &[f64], p: usize, n: usize, m: usize, c: &mut [f64]) {
    for q in 0..p {
        let aq = &a[q * n..(q + 1) * n];
        let bq = &b[q * m..(q + 1) * m];
        for (i, &aqi) in aq.iter().enumerate() {
            if aqi == 0.0 {
                continue;
            }
            let ci = &mut c[i * m..(i + 1) * m];
            for (cij, bqj) in ci.iter_mut().zip(bq) {
                *cij += aqi * bqj;
            }
        }
    }
}

/// `x^T A y` for the `rows x cols` matrix `A`.
#[inline(always)]
pub(crate) fn bilinear(x: &[f64], a: &[f64], rows: usize, cols: usize, y: &[f64]) -> f64 {
    let mut s = 0.0;
    for (i, &xi) in x.iter().enumerate().take(rows) {
        let row = &a[i * cols..(i + 1) * cols];
        s += xi * row.iter().zip(y).map(|(r, v)| r * v).sum::<f64>();
    }
    s
}

/// The dot product.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_known_system() {
        // A = [[4, 2, 0], [2, 5, 1], [0, 1, 3]], x = [1, -2, 3] => b = A x.
        let a0 = [4.0, 2.0, 0.0, 2.0, 5.0, 1.0, 0.0, 1.0, 3.0];
        let x = [1.0, -2.0, 3.0];
        let mut b = [0.0; 3];
        gemv_add(&a0, 3, 3, &x, &mut b);
        assert_eq!(b, [0.0, -5.0, 7.0]);
        let mut a = a0;
        assert!(cholesky(&mut a, 3));
        cholesky_solve(&a, 3, &mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn cholesky_rejects_indefinite_and_nan() {
        let mut a = [1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky(&mut a, 2));
        let mut a = [f64::NAN, 0.0, 0.0, 1.0];
        assert!(!cholesky(&mut a, 2));
        let mut a = [0.0; 0];
        assert!(cholesky(&mut a, 0));
    }

    #[test]
    fn products_match_hand_computation() {
        // A (2x3), B (3x2).
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let b = [1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let mut c = [9.0; 4];
        gemm(&a, &b, 2, 3, 2, &mut c);
        assert_eq!(c, [4.0, 5.0, 10.0, 11.0]);
        // A^T A (3x3) += ...
        let mut ata = [0.0; 9];
        gemm_tn_add(&a, &a, 2, 3, 3, &mut ata);
        assert_eq!(ata, [17.0, 22.0, 27.0, 22.0, 29.0, 36.0, 27.0, 36.0, 45.0]);
        let mut y = [0.0; 3];
        gemv_t_add(&a, 2, 3, &[1.0, -1.0], &mut y);
        assert_eq!(y, [-3.0, -3.0, -3.0]);
        assert_eq!(bilinear(&[1.0, 1.0], &a, 2, 3, &[1.0, 0.0, -1.0]), -4.0);
        assert_eq!(dot(&[1.0, 2.0], &[3.0, 4.0]), 11.0);
    }
}
