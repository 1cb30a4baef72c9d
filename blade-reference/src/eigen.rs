//! Natural frequencies and modes of `M q'' + G q' + K q = 0` (`M`, `K` symmetric, `G` skew).
//!
//! Without gyroscopic coupling: the symmetric definite problem `K x = w^2 M x` through the
//! Cholesky factor of `M`. With it, and `K` positive definite: the first-order form
//! `B z' + A z = 0`, `A = diag(K, M)` (positive definite), `B = [[G, M], [-M, 0]]` (skew), whose
//! eigenvalues are `i w`; with `A = L L^T` and `S = L^-1 B L^-T` (real skew), `-S^2` is symmetric
//! with the eigenvalues `1/w^2`, each twice, and the mode is `z = L^-T (y - i S y / s)` for an
//! eigenvector `y` (`s = 1/w`). Both are symmetric eigenproblems: accurate and about ten times
//! cheaper than a general one. An indefinite `K` (an unstable or unconstrained rod) is left to
//! the general eigenvalues of the state matrix, frequencies only.

use nalgebra::{Complex, DMatrix, DVector};

use crate::RefError;

type Modes = (Vec<f64>, Vec<Vec<Complex<f64>>>);

/// `D X D` for the diagonal `d`.
fn scaled(x: &DMatrix<f64>, d: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| d[i] * x[(i, j)] * d[j])
}

/// `L^-1 X L^-T` by triangular solves (no explicit inverse: the factor of a penalised stiffness
/// is ill-conditioned).
fn congruence(l: &DMatrix<f64>, x: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let y = l.solve_lower_triangular(x)?;
    let z = l.solve_lower_triangular(&y.transpose())?;
    Some((&z + z.transpose()) * 0.5)
}

pub fn modes(m: &DMatrix<f64>, g: &DMatrix<f64>, k: &DMatrix<f64>, omega: f64) -> Result<Modes, RefError> {
    let n = m.nrows();
    let gyroscopic = omega != 0.0 && g.iter().any(|&v| v != 0.0);
    // Equilibrate: scale every coordinate by 1/sqrt(K_ii) (metres and radians, penalty and
    // bending entries to one size), which leaves the frequencies unchanged.
    let d = DVector::from_fn(n, |i, _| {
        let v = k[(i, i)].abs().max(m[(i, i)].abs());
        if v > 0.0 { 1.0 / v.sqrt() } else { 1.0 }
    });
    let (k, m, g) = (scaled(k, &d), scaled(m, &d), scaled(g, &d));
    if !gyroscopic {
        // 1/w^2 as the eigenvalues of R^-1 M R^-T (K + shift M = R R^T): the low frequencies are
        // the large eigenvalues, accurate however stiff the penalised shear and extension are.
        let (r, shift) = match k.clone().cholesky() {
            Some(r) => (r, 0.0),
            None => {
                let shift = 1e-9 * k.diagonal().amax() / m.diagonal().amax().max(f64::MIN_POSITIVE);
                let r = (&k + &m * shift).cholesky().ok_or_else(|| RefError::Eigen("the stiffness is indefinite (an unstable rod)".into()))?;
                (r, shift)
            }
        };
        let l = r.l();
        let c = congruence(&l, &m).ok_or_else(|| RefError::Eigen("singular stiffness factor".into()))?;
        let e = c.symmetric_eigen();
        let mut order: Vec<usize> = (0..n).filter(|&i| e.eigenvalues[i] > 0.0).collect();
        order.sort_by(|&a, &b| e.eigenvalues[b].total_cmp(&e.eigenvalues[a]));
        let lt = l.transpose();
        let freqs = order.iter().map(|&i| (1.0 / e.eigenvalues[i] - shift).max(0.0).sqrt()).collect();
        let vecs = order
            .iter()
            .map(|&i| {
                let x = lt.solve_upper_triangular(&e.eigenvectors.column(i).into_owned()).unwrap_or_else(|| DVector::zeros(n));
                (0..n).map(|j| Complex::new(d[j] * x[j], 0.0)).collect()
            })
            .collect();
        return Ok((freqs, vecs));
    }
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, 0), (n, n)).copy_from(&k);
    a.view_mut((n, n), (n, n)).copy_from(&m);
    let Some(chol) = a.clone().cholesky() else {
        return general(&m, &g, &k, &d);
    };
    let mut b = DMatrix::zeros(2 * n, 2 * n);
    b.view_mut((0, 0), (n, n)).copy_from(&g);
    b.view_mut((0, n), (n, n)).copy_from(&m);
    b.view_mut((n, 0), (n, n)).copy_from(&(-&m));
    let l = chol.l();
    // S = L^-1 B L^-T (skew).
    let y = l.solve_lower_triangular(&b).ok_or_else(|| RefError::Eigen("singular factor".into()))?;
    let z = l.solve_lower_triangular(&y.transpose()).ok_or_else(|| RefError::Eigen("singular factor".into()))?;
    let s = (z.transpose() - &z) * 0.5;
    let h = s.transpose() * &s;
    let h = (&h + h.transpose()) * 0.5;
    let e = h.symmetric_eigen();
    let mut order: Vec<usize> = (0..2 * n).collect();
    order.sort_by(|&x, &y| e.eigenvalues[y].total_cmp(&e.eigenvalues[x]));
    let lt = l.transpose();
    let mut freqs = Vec::with_capacity(n);
    let mut vecs = Vec::with_capacity(n);
    // Eigenvalues come in equal pairs: take every other one.
    for pair in order.chunks(2) {
        let i = pair[0];
        let sigma2 = e.eigenvalues[i];
        if sigma2 <= 0.0 {
            break;
        }
        let sigma = sigma2.sqrt();
        let y: DVector<f64> = e.eigenvectors.column(i).into_owned();
        let sy = &s * &y / sigma;
        let re = lt.solve_upper_triangular(&y).unwrap_or_else(|| DVector::zeros(2 * n));
        let im = lt.solve_upper_triangular(&(-sy)).unwrap_or_else(|| DVector::zeros(2 * n));
        freqs.push(1.0 / sigma);
        vecs.push((0..n).map(|j| Complex::new(d[j] * re[j], d[j] * im[j])).collect());
    }
    Ok((freqs, vecs))
}

fn general(m: &DMatrix<f64>, g: &DMatrix<f64>, k: &DMatrix<f64>, _scale: &DVector<f64>) -> Result<Modes, RefError> {
    let n = m.nrows();
    let minv = m.clone().cholesky().ok_or_else(|| RefError::Eigen("the mass matrix is not positive definite".into()))?.inverse();
    let mut s = DMatrix::zeros(2 * n, 2 * n);
    s.view_mut((0, n), (n, n)).copy_from(&DMatrix::identity(n, n));
    s.view_mut((n, 0), (n, n)).copy_from(&(-(&minv * k)));
    s.view_mut((n, n), (n, n)).copy_from(&(-(&minv * g)));
    let ev = s.complex_eigenvalues();
    let mut freqs: Vec<f64> = ev.iter().filter(|c| c.im > 0.0).map(|c| c.norm()).collect();
    freqs.sort_by(f64::total_cmp);
    Ok((freqs, Vec::new()))
}
