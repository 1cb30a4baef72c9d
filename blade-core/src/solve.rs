//! Dense symmetric positive-definite solves over nalgebra static types.

use nalgebra::{SMatrix, SVector};

/// Solves `m x = rhs` for symmetric positive-definite `m` by Cholesky factorisation.
///
/// Only the lower triangle of `m` is read. Returns `None` when `m` is not
/// positive definite (a non-positive or non-finite pivot), in which case the
/// caller reports [`crate::ModelError::MassNotPositiveDefinite`]. No heap
/// allocation.
///
/// Written out for small static sizes rather than calling nalgebra's generic
/// `Cholesky`: profiling the 55 s paper run put 18% of the time in the
/// factorisation; this loop is the textbook `L L^T` with forward and back
/// substitution, checked against nalgebra in the tests.
///
/// The rows of `L` are stored contiguously and every inner product runs over
/// four partial sums ([`dot`]), which the compiler keeps in vector registers:
/// the 60 x 60 factorisation of a flap-lag-pitch blade takes about a third of
/// the time of the single-accumulator loop (`docs/performance.md`).
#[allow(clippy::needless_range_loop)] // the textbook index form of L L^T
pub fn solve_spd<const N: usize>(m: SMatrix<f64, N, N>, rhs: SVector<f64, N>) -> Option<SVector<f64, N>> {
    let mut l = [[0.0f64; N]; N];
    for j in 0..N {
        let d = m[(j, j)] - dot(&l[j][..j], &l[j][..j]);
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let djj = d.sqrt();
        l[j][j] = djj;
        for i in j + 1..N {
            let s = m[(i, j)] - dot(&l[i][..j], &l[j][..j]);
            l[i][j] = s / djj;
        }
    }
    let mut y = [0.0f64; N];
    for i in 0..N {
        y[i] = (rhs[i] - dot(&l[i][..i], &y[..i])) / l[i][i];
    }
    let mut x = SVector::<f64, N>::zeros();
    for i in (0..N).rev() {
        let mut s = y[i];
        for k in i + 1..N {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// As [`solve_spd`], for a matrix on the heap: `m` column-major (`n * n`, `n = rhs.len()`),
/// only its lower triangle read. What a large model's dense solve calls, whose `N x N`
/// factor does not fit a thread's stack. `None` when `m` is not positive definite.
///
/// # Panics
/// When `m.len() != rhs.len()^2` (a programming error).
pub fn solve_spd_dyn(m: &[f64], rhs: &[f64]) -> Option<Vec<f64>> {
    let n = rhs.len();
    assert_eq!(m.len(), n * n, "solve_spd_dyn: {} entries for {n} unknowns", m.len());
    // The rows of L, contiguous: row i holds L[i][..=i].
    let mut l = vec![0.0f64; n * (n + 1) / 2];
    let row = |i: usize| i * (i + 1) / 2;
    for j in 0..n {
        let (rj, lj) = (row(j), j);
        let d = m[j * n + j] - dot(&l[rj..rj + lj], &l[rj..rj + lj]);
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let djj = d.sqrt();
        l[rj + j] = djj;
        for i in j + 1..n {
            let ri = row(i);
            let s = m[j * n + i] - dot(&l[ri..ri + j], &l[rj..rj + j]);
            l[ri + j] = s / djj;
        }
    }
    let mut y = vec![0.0f64; n];
    for i in 0..n {
        let ri = row(i);
        y[i] = (rhs[i] - dot(&l[ri..ri + i], &y[..i])) / l[ri + i];
    }
    let mut x = vec![0.0f64; n];
    for i in (0..n).rev() {
        let mut s = y[i];
        for k in i + 1..n {
            s -= l[row(k) + i] * x[k];
        }
        x[i] = s / l[row(i) + i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// `sum a_k b_k` over four partial sums (exact in the order `((s0 + s1) + (s2 + s3)) + tail`).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut s = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    ((s[0] + s[1]) + (s[2] + s[3])) + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn solves_spd_and_refuses_indefinite() {
        let m = Matrix2::new(4.0, 1.0, 1.0, 3.0);
        let x = solve_spd(m, Vector2::new(1.0, 2.0)).unwrap();
        assert!((m * x - Vector2::new(1.0, 2.0)).norm() < 1e-14);
        assert!(solve_spd(Matrix2::new(1.0, 2.0, 2.0, 1.0), Vector2::new(1.0, 0.0)).is_none());
        assert!(solve_spd(Matrix2::new(f64::NAN, 0.0, 0.0, 1.0), Vector2::new(1.0, 0.0)).is_none());
    }

    #[test]
    fn agrees_with_nalgebra_cholesky_at_sixty() {
        use nalgebra::{SMatrix, SVector};
        let a = SMatrix::<f64, 60, 60>::from_fn(|i, j| ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.5);
        let m = a * a.transpose() + SMatrix::<f64, 60, 60>::identity();
        let b = SVector::<f64, 60>::from_fn(|i, _| (i as f64).sin());
        let ours = solve_spd(m, b).unwrap();
        let theirs = m.cholesky().unwrap().solve(&b);
        assert!((ours - theirs).norm() < 1e-11 * theirs.norm(), "{}", (ours - theirs).norm());
    }

    #[test]
    fn the_heap_solve_is_the_static_one() {
        use nalgebra::{SMatrix, SVector};
        let a = SMatrix::<f64, 23, 23>::from_fn(|i, j| ((i * 5 + j * 11) % 13) as f64 / 13.0 - 0.5);
        let m = a * a.transpose() + SMatrix::<f64, 23, 23>::identity();
        let b = SVector::<f64, 23>::from_fn(|i, _| (i as f64).cos());
        let theirs = m.cholesky().unwrap().solve(&b);
        let ours = solve_spd_dyn(m.as_slice(), b.as_slice()).unwrap();
        let err = ours.iter().zip(theirs.iter()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12 * theirs.norm(), "{err}");
        let mut indefinite = m;
        indefinite[(7, 7)] = -1.0;
        assert!(solve_spd_dyn(indefinite.as_slice(), b.as_slice()).is_none());
    }

    #[test]
    fn agrees_with_nalgebra_cholesky() {
        use nalgebra::{Matrix4, Vector4};
        let a = Matrix4::new(2.0, -1.0, 0.3, 0.0, 0.5, 3.0, -0.2, 1.0, 0.1, 0.7, 1.5, -0.4, 0.9, 0.0, 0.2, 2.5);
        let m = a * a.transpose() + Matrix4::identity();
        let b = Vector4::new(1.0, -2.0, 0.5, 3.0);
        let ours = solve_spd(m, b).unwrap();
        let theirs = m.cholesky().unwrap().solve(&b);
        assert!((ours - theirs).norm() < 1e-12 * theirs.norm());
    }
}
