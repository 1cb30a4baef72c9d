//! Eigenvalues with eigenvectors of a real general matrix.
//!
//! nalgebra (the runtime's linear algebra) gives a general matrix's eigenvalues but not its
//! eigenvectors; the modal analysis found each mode's vector as the smallest singular vector of
//! `A - lambda I`, one complex SVD per mode, `O(n^4)` for `n` modes (2.7 s for the 90 coordinates of
//! a 30-joint lag-flap-pitch chain). faer's eigendecomposition (Hessenberg, Francis QR, and the
//! eigenvectors by back substitution on the Schur form, as LAPACK's `dgeev`) gives all of them in
//! `O(n^3)`: 10 ms for a 180-state matrix on this machine. It is called through one non-generic
//! function so that its generic code is instantiated, and optimised, in this crate alone (the
//! workspace compiles this crate and faer at `opt-level = 3` in the dev profile too).

/// A complex number `(re, im)`.
pub type Complex = (f64, f64);

/// The eigenvalues `values[k]` and unit eigenvectors `vectors[k]` (entries `(re, im)`) of a
/// matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigen {
    /// Eigenvalues.
    pub values: Vec<Complex>,
    /// Right eigenvectors, one per eigenvalue, Euclidean norm one.
    pub vectors: Vec<Vec<Complex>>,
}

/// The eigendecomposition of the `n x n` matrix whose entry `(i, j)` is `column_major[i + n j]`;
/// `None` when an entry is not finite or the iteration does not converge.
pub fn eigen(n: usize, column_major: &[f64]) -> Option<Eigen> {
    if column_major.len() != n * n || column_major.iter().any(|x| !x.is_finite()) {
        return None;
    }
    if n == 0 {
        return Some(Eigen { values: vec![], vectors: vec![] });
    }
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| column_major[i + n * j]);
    let e = a.eigen().ok()?;
    let s = e.S().column_vector();
    let u = e.U();
    let mut values = Vec::with_capacity(n);
    let mut vectors = Vec::with_capacity(n);
    for k in 0..n {
        let l = s[k];
        values.push((l.re, l.im));
        let norm = (0..n).map(|i| u[(i, k)].re * u[(i, k)].re + u[(i, k)].im * u[(i, k)].im).sum::<f64>().sqrt();
        let scale = if norm > 0.0 { 1.0 / norm } else { 1.0 };
        vectors.push((0..n).map(|i| (u[(i, k)].re * scale, u[(i, k)].im * scale)).collect());
    }
    if values.iter().any(|(r, i)| !r.is_finite() || !i.is_finite()) {
        return None;
    }
    Some(Eigen { values, vectors })
}

/// The eigenvalues (ascending) and orthonormal eigenvectors (`vectors[k]`) of the symmetric
/// `n x n` matrix whose entry `(i, j)` is `column_major[i + n j]` (its lower triangle is read);
/// `None` when an entry is not finite or the iteration does not converge.
pub fn symmetric_eigen(n: usize, column_major: &[f64]) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
    if column_major.len() != n * n || column_major.iter().any(|x| !x.is_finite()) {
        return None;
    }
    if n == 0 {
        return Some((vec![], vec![]));
    }
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| column_major[i + n * j]);
    let e = a.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let s = e.S().column_vector();
    let u = e.U();
    let values: Vec<f64> = (0..n).map(|k| s[k]).collect();
    let vectors: Vec<Vec<f64>> = (0..n).map(|k| (0..n).map(|i| u[(i, k)]).collect()).collect();
    values.iter().all(|v| v.is_finite()).then_some((values, vectors))
}

#[cfg(test)]
mod tests {
    use super::{eigen, symmetric_eigen};

    #[test]
    fn symmetric_pairs_are_orthonormal_and_ascending() {
        let a = [2.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 2.0];
        let (values, vectors) = symmetric_eigen(3, &a).expect("converges");
        let exact = [2.0 - 2f64.sqrt(), 2.0, 2.0 + 2f64.sqrt()];
        for k in 0..3 {
            assert!((values[k] - exact[k]).abs() < 1e-12, "{values:?}");
            let norm: f64 = vectors[k].iter().map(|x| x * x).sum();
            assert!((norm - 1.0).abs() < 1e-12);
        }
    }


    /// A x = lambda x for every pair of a nonsymmetric matrix with a complex pair.
    #[test]
    fn eigenpairs_satisfy_their_equation() {
        let n = 4;
        let a = [0.0, -2.0, 0.1, 0.0, 1.0, -0.3, 0.0, 0.2, 0.5, 0.0, -1.0, 3.0, 0.0, 0.4, -2.0, 0.1];
        let e = eigen(n, &a).expect("converges");
        assert_eq!(e.values.len(), n);
        for (l, v) in e.values.iter().zip(&e.vectors) {
            for i in 0..n {
                let (mut re, mut im) = (0.0, 0.0);
                for j in 0..n {
                    re += a[i + n * j] * v[j].0;
                    im += a[i + n * j] * v[j].1;
                }
                let (lr, li) = (l.0 * v[i].0 - l.1 * v[i].1, l.0 * v[i].1 + l.1 * v[i].0);
                assert!((re - lr).abs() < 1e-12 && (im - li).abs() < 1e-12, "{l:?}");
            }
        }
        let trace: f64 = e.values.iter().map(|l| l.0).sum();
        assert!((trace - (0.0 - 0.3 - 1.0 + 0.1)).abs() < 1e-12);
    }

    #[test]
    fn refuses_non_finite_entries() {
        assert!(eigen(1, &[f64::NAN]).is_none());
        assert!(eigen(2, &[1.0]).is_none());
    }
}
