//! The mass matrix of a recursive model from its composite-inertia factors.
//!
//! The composite-rigid-body algorithm leaves, for every coordinate `i` (joint `k`),
//! the spatial force `I^c_k S_k = (n, f)` that a unit acceleration of `q_i` needs
//! from the composite body outboard of `k`, and the joint's motion subspace
//! `S_k = (s, u)` (world axis and `o x s`, in the reference frame). Then
//! `M_ij = (I^c_k S_k) . S_a` for `j` the coordinate of `a` = `k` or one of its
//! ancestors, and zero for coordinates on other branches (Featherstone, *Rigid Body
//! Dynamics Algorithms*, 2008, section 6.2). The generated code prints the `12 N`
//! factors; this loop does the dot products, so the code grows like `N` while the
//! work follows the nonzero entries (`N^2/2` for a chain, `N` times the depth for a
//! rotor, whose blades couple only through the hub).

use nalgebra::SMatrix;

/// `M` from the factors `factors[i] = [n, f, s, u]` (three components each) and the
/// coordinate tree `parent[i]` (the nearest ancestor joint's coordinate; `None` at
/// a root). Symmetric by construction.
pub fn assemble<const N: usize>(parent: &[Option<usize>; N], factors: &[[f64; 12]; N]) -> SMatrix<f64, N, N> {
    let mut m = SMatrix::<f64, N, N>::zeros();
    assemble_into(parent, factors, m.as_mut_slice());
    m
}

/// As [`assemble`], column-major into `m` (`N * N` with `N = parent.len()`, overwritten):
/// what the `Model` methods of a large model call, whose `N x N` matrix is too large to pass
/// by value on a thread's stack (468 kB at 242 coordinates).
///
/// # Panics
/// When `factors` or `m` does not have the length `parent` implies (a programming error).
pub fn assemble_into(parent: &[Option<usize>], factors: &[[f64; 12]], m: &mut [f64]) {
    let n = parent.len();
    assert!(factors.len() == n && m.len() == n * n, "assemble_into: {} factors and {} entries for {n} coordinates", factors.len(), m.len());
    m.fill(0.0);
    for i in 0..n {
        let force = &factors[i];
        let mut j = Some(i);
        while let Some(a) = j {
            let s = &factors[a];
            let mut e = 0.0;
            for c in 0..6 {
                e += force[c] * s[6 + c];
            }
            m[a * n + i] = e;
            m[i * n + a] = e;
            j = parent[a];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two links in a plane, revolute about `z` at the origin and at `(l1, 0)`, point
    /// masses at the link ends, at `q = 0` (straight along `x`): the textbook
    /// `M = [[m1 l1^2 + m2 (l1 + l2)^2, m2 l2 (l1 + l2)], [m2 l2 (l1 + l2), m2 l2^2]]`.
    #[test]
    fn two_link_arm_matches_the_textbook_matrix() {
        let (m1, m2, l1, l2) = (2.0, 3.0, 0.7, 0.4);
        // S = (z, o x z): o = 0 gives u = 0; o = (l1, 0, 0) gives u = (0, -l1, 0).
        let s1 = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let s2 = [0.0, 0.0, 1.0, 0.0, -l1, 0.0];
        // I^c S of point masses m at p: f = m (s x p + u), n = p x f; for s = z and
        // p = (x, 0, 0) the velocity s x p + u is (0, x + u_y, 0).
        let force = |masses: &[(f64, f64)], u_y: f64| {
            let (mut n, mut f) = ([0.0; 3], [0.0; 3]);
            for &(m, x) in masses {
                let v = x + u_y; // y-velocity of the point
                f[1] += m * v;
                n[2] += x * m * v;
            }
            [n, f]
        };
        let [n1, f1] = force(&[(m1, l1), (m2, l1 + l2)], 0.0);
        let [n2, f2] = force(&[(m2, l1 + l2)], -l1);
        let row = |n: [f64; 3], f: [f64; 3], s: [f64; 6]| -> [f64; 12] {
            [n[0], n[1], n[2], f[0], f[1], f[2], s[0], s[1], s[2], s[3], s[4], s[5]]
        };
        let m = assemble(&[None, Some(0)], &[row(n1, f1, s1), row(n2, f2, s2)]);
        let expected = [[m1 * l1 * l1 + m2 * (l1 + l2).powi(2), m2 * l2 * (l1 + l2)], [m2 * l2 * (l1 + l2), m2 * l2 * l2]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((m[(i, j)] - expected[i][j]).abs() <= 1e-14 * expected[i][j].abs(), "{i} {j}: {} vs {}", m[(i, j)], expected[i][j]);
            }
        }
    }

    /// Two branches on one root: entries between the branches stay zero.
    #[test]
    fn branches_do_not_couple() {
        let f = |v: f64| [v; 12];
        let m = assemble(&[None, Some(0), Some(0)], &[f(1.0), f(2.0), f(3.0)]);
        assert_eq!(m[(1, 2)], 0.0);
        assert_eq!(m[(2, 1)], 0.0);
        assert_eq!(m[(1, 0)], 2.0 * 6.0);
        assert_eq!(m[(2, 0)], 3.0 * 6.0);
        assert_eq!(m[(2, 2)], 3.0 * 3.0 * 6.0);
    }
}
