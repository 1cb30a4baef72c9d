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
///
/// The matrix is balanced first ([`balance`]: a diagonal similarity by powers of two, exact, the
/// eigenvalues unchanged and each vector scaled back): the first-order matrix of a stiff blade
/// spans ten orders of magnitude between its identity block and `M^-1 K`. The Schur form is
/// faer's QR iteration ([`real_schur_eigen`]).
pub fn eigen(n: usize, column_major: &[f64]) -> Option<Eigen> {
    if column_major.len() != n * n || column_major.iter().any(|x| !x.is_finite()) {
        return None;
    }
    if n == 0 {
        return Some(Eigen { values: vec![], vectors: vec![] });
    }
    let mut balanced = column_major.to_vec();
    let d = balance(n, &mut balanced);
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| balanced[i + n * j]);
    let (values, packed) = real_schur_eigen(a.as_ref())?;
    let mut vectors = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        // A complex pair (LAPACK's packing): columns k and k+1 hold the real and imaginary parts.
        let pair = values[k].1 != 0.0 && k + 1 < n;
        let parts: Vec<Complex> = (0..n).map(|i| if pair { (packed[(i, k)], packed[(i, k + 1)]) } else { (packed[(i, k)], 0.0) }).collect();
        for sign in if pair { [1.0, -1.0].as_slice() } else { [1.0].as_slice() } {
            // The balanced matrix's vector w is D^-1 v.
            let v: Vec<Complex> = parts.iter().zip(&d).map(|(&(re, im), s)| (re * s, sign * im * s)).collect();
            let norm = v.iter().map(|(re, im)| re * re + im * im).sum::<f64>().sqrt();
            let scale = if norm > 0.0 { 1.0 / norm } else { 1.0 };
            vectors.push(v.into_iter().map(|(re, im)| (re * scale, im * scale)).collect());
        }
        k += if pair { 2 } else { 1 };
    }
    if values.iter().any(|(r, i)| !r.is_finite() || !i.is_finite()) {
        return None;
    }
    Some(Eigen { values, vectors })
}

/// Matrices of more states than this are reduced to Schur form by faer's unblocked double-shift QR:
/// on the multiblade state matrix of a 242-coordinate rotor (484 states) the blocked path
/// (multishift sweeps with aggressive early deflation) did not return at two rotor speeds of 79,
/// with and without balancing. Below it the blocked path, about twice as fast at 180 states (the
/// 90-coordinate blade's `blade modes` 43 ms against 65 ms), has returned on every matrix of the
/// test suite and the benchmarks.
pub const UNBLOCKED_ABOVE: usize = 256;

/// The eigenvalues `(re, im)` and the right eigenvectors packed as LAPACK's `dgeev` packs them
/// (a complex pair's real and imaginary parts in two columns) of `a`, by faer's Hessenberg
/// reduction and Francis QR: its blocked path (`blocking_threshold` 75, the default) up to
/// [`UNBLOCKED_ABOVE`] states, the unblocked double-shift iteration above.
fn real_schur_eigen(a: faer::MatRef<'_, f64>) -> Option<(Vec<Complex>, faer::Mat<f64>)> {
    use faer::linalg::evd::{self, ComputeEigenvectors, EvdParams, SchurParams};
    use faer::{Auto, Par, Spec};
    let n = a.nrows();
    let defaults = <SchurParams as Auto<f64>>::auto();
    let blocking_threshold = if n > UNBLOCKED_ABOVE { usize::MAX } else { defaults.blocking_threshold };
    let params: EvdParams = EvdParams { schur: SchurParams { blocking_threshold, ..defaults }, ..<EvdParams as Auto<f64>>::auto() };
    let params: Spec<EvdParams, f64> = Spec::new(params);
    let mut u = faer::Mat::<f64>::zeros(n, n);
    let mut s_re = faer::diag::Diag::<f64>::zeros(n);
    let mut s_im = faer::diag::Diag::<f64>::zeros(n);
    let par = Par::Seq;
    let mut buffer = faer::dyn_stack::MemBuffer::new(evd::evd_scratch::<f64>(n, ComputeEigenvectors::No, ComputeEigenvectors::Yes, par, params));
    let stack = faer::dyn_stack::MemStack::new(&mut buffer);
    evd::evd_real(a, s_re.as_mut(), s_im.as_mut(), None, Some(u.as_mut()), par, stack, params).ok()?;
    let (re, im) = (s_re.column_vector(), s_im.column_vector());
    Some(((0..n).map(|k| (re[k], im[k])).collect(), u))
}

/// Balances the `n x n` column-major `a` in place to `D^-1 A D` and returns `D`'s diagonal: `D`
/// diagonal, powers of two (no rounding), chosen so that each state's off-diagonal row and column
/// 1-norms are within a factor of two (B. N. Parlett and C. Reinsch, *Balancing a matrix for
/// calculation of eigenvalues and eigenvectors*, Numer. Math. 13, 1969; LAPACK `dgebal` without
/// its permutation). A state without off-diagonal entries in its row or column is left as is.
pub fn balance(n: usize, a: &mut [f64]) -> Vec<f64> {
    let mut d = vec![1.0f64; n];
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut col, mut row) = (0.0f64, 0.0f64);
            for j in (0..n).filter(|&j| j != i) {
                col += a[j + n * i].abs();
                row += a[i + n * j].abs();
            }
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let sum = col + row;
            let (mut c, mut r, mut f) = (col, row, 1.0f64);
            while c < r / 2.0 {
                (c, r, f) = (c * 2.0, r / 2.0, f * 2.0);
            }
            while c >= r * 2.0 {
                (c, r, f) = (c / 2.0, r * 2.0, f / 2.0);
            }
            if c + r < 0.95 * sum {
                converged = false;
                d[i] *= f;
                for j in 0..n {
                    a[i + n * j] /= f;
                    a[j + n * i] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    d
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
    use super::{balance, eigen, symmetric_eigen, Complex, Eigen};

    /// `A v = lambda v` for every pair of `e`, each component to `1e-12 scale(lambda)`.
    fn assert_pairs_hold(n: usize, a: &[f64], e: &Eigen, scale: impl Fn(Complex) -> f64) {
        for (l, v) in e.values.iter().zip(&e.vectors) {
            let tol = 1e-12 * scale(*l);
            for i in 0..n {
                let (mut re, mut im) = (0.0, 0.0);
                for j in 0..n {
                    re += a[i + n * j] * v[j].0;
                    im += a[i + n * j] * v[j].1;
                }
                let (lr, li) = (l.0 * v[i].0 - l.1 * v[i].1, l.0 * v[i].1 + l.1 * v[i].0);
                assert!((re - lr).abs() < tol && (im - li).abs() < tol, "{l:?}");
            }
        }
    }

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
        assert_pairs_hold(n, &a, &e, |_| 1.0);
        let trace: f64 = e.values.iter().map(|l| l.0).sum();
        assert!((trace - (0.0 - 0.3 - 1.0 + 0.1)).abs() < 1e-12);
    }

    /// A first-order matrix `[[0, I], [-K, -C]]` with stiffnesses from 1 to 1e10 (the spread of a
    /// stiff blade): balancing brings its rows and columns within a factor of four, is exact (powers
    /// of two), and the pairs of the balanced solve satisfy the original equation; the undamped
    /// frequencies are the closed-form `sqrt(k)` to `1e-12`.
    #[test]
    fn a_badly_scaled_state_matrix_is_balanced_and_its_pairs_hold() {
        let k = [1.0f64, 1e4, 1e7, 1e10];
        let n = 2 * k.len();
        let mut a = vec![0.0; n * n];
        for (i, &ki) in k.iter().enumerate() {
            let m = k.len();
            a[i + n * (m + i)] = 1.0;
            a[(m + i) + n * i] = -ki;
            a[(m + i) + n * (m + i)] = -1e-9 * ki.sqrt();
        }
        let mut b = a.clone();
        let d = balance(n, &mut b);
        assert!(d.iter().all(|s| s.log2().fract() == 0.0), "{d:?}");
        for i in 0..n {
            let row: f64 = (0..n).filter(|&j| j != i).map(|j| b[i + n * j].abs()).sum();
            let col: f64 = (0..n).filter(|&j| j != i).map(|j| b[j + n * i].abs()).sum();
            assert!(row / col < 4.0 && col / row < 4.0, "state {i}: row {row}, column {col}");
            for j in 0..n {
                assert_eq!(b[i + n * j], a[i + n * j] * d[j] / d[i]);
            }
        }
        let e = eigen(n, &a).expect("converges");
        assert_pairs_hold(n, &a, &e, |l| (l.0 * l.0 + l.1 * l.1).sqrt().max(1.0));
        let mut w: Vec<f64> = e.values.iter().filter(|l| l.1 > 0.0).map(|l| (l.0 * l.0 + l.1 * l.1).sqrt()).collect();
        w.sort_by(f64::total_cmp);
        for (w, k) in w.iter().zip(k) {
            assert!((w / k.sqrt() - 1.0).abs() < 1e-12, "{w} against {}", k.sqrt());
        }
    }

    #[test]
    fn refuses_non_finite_entries() {
        assert!(eigen(1, &[f64::NAN]).is_none());
        assert!(eigen(2, &[1.0]).is_none());
    }
}
