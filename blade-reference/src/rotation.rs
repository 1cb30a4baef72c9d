//! The exponential map of rotation vectors and its tangent, in any scalar.
//!
//! `exp([t]x) = 1 + a [t]x + b [t]x^2` and `T(t) = 1 + b [t]x + c [t]x^2` with
//! `a = sin x / x`, `b = (1 - cos x)/x^2`, `c = (x - sin x)/x^3`, `x = |t|`; for
//! `R(s) = exp([t(s)]x)`, `R' R^T = [T t']x` and `R^T R' = [T^T t']x` (checked in the tests).
//! The coefficients are series in `x^2` below `x^2 = 1e-2` (so that they and their
//! derivatives are smooth at zero), closed forms above.

use num_dual::DualNum;

pub type V3<S> = [S; 3];
pub type M3<S> = [[S; 3]; 3];

fn coefficients<S: DualNum<f64> + Copy>(t: &V3<S>) -> (S, S, S) {
    let x2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    if x2.re() < 1e-2 {
        let one = S::from(1.0);
        // Horner in x^2 to x^10: truncation below 1e-15 relative.
        let a = one - x2 / 6.0 * (one - x2 / 20.0 * (one - x2 / 42.0 * (one - x2 / 72.0 * (one - x2 / 110.0))));
        let b = (one - x2 / 12.0 * (one - x2 / 30.0 * (one - x2 / 56.0 * (one - x2 / 90.0 * (one - x2 / 132.0))))) * 0.5;
        let c = (one - x2 / 20.0 * (one - x2 / 42.0 * (one - x2 / 72.0 * (one - x2 / 110.0 * (one - x2 / 156.0))))) / 6.0;
        (a, b, c)
    } else {
        let x = x2.sqrt();
        let (s, co) = x.sin_cos();
        (s / x, (S::from(1.0) - co) / x2, (x - s) / (x2 * x))
    }
}

fn skew<S: DualNum<f64> + Copy>(t: &V3<S>) -> M3<S> {
    let z = S::from(0.0);
    [[z, -t[2], t[1]], [t[2], z, -t[0]], [-t[1], t[0], z]]
}

fn combine<S: DualNum<f64> + Copy>(t: &V3<S>, p: S, q: S) -> M3<S> {
    let k = skew(t);
    let k2: M3<S> = std::array::from_fn(|i| std::array::from_fn(|j| k[i][0] * k[0][j] + k[i][1] * k[1][j] + k[i][2] * k[2][j]));
    std::array::from_fn(|i| std::array::from_fn(|j| if i == j { S::from(1.0) } else { S::from(0.0) } + p * k[i][j] + q * k2[i][j]))
}

/// `exp([t]x)`.
pub fn exp<S: DualNum<f64> + Copy>(t: &V3<S>) -> M3<S> {
    let (a, b, _) = coefficients(t);
    combine(t, a, b)
}

/// `T(t)`: `R' R^T = [T t']x` for `R = exp([t]x)`.
pub fn tangent<S: DualNum<f64> + Copy>(t: &V3<S>) -> M3<S> {
    let (_, b, c) = coefficients(t);
    combine(t, b, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mul(a: &M3<f64>, b: &M3<f64>) -> M3<f64> {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
    }
    fn tr(a: &M3<f64>) -> M3<f64> {
        std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
    }

    #[test]
    fn exp_is_a_rotation_about_t() {
        for t in [[0.0, 0.0, 0.0], [1e-4, -2e-4, 3e-5], [0.05, 0.02, -0.03], [0.3, -1.2, 0.7], [0.0, 0.0, 3.0]] {
            let r = exp(&t);
            let i = mul(&r, &tr(&r));
            for (a, row) in i.iter().enumerate() {
                for (b, v) in row.iter().enumerate() {
                    assert!((v - f64::from(u8::from(a == b))).abs() < 1e-14);
                }
            }
            let rt: [f64; 3] = std::array::from_fn(|k| (0..3).map(|j| r[k][j] * t[j]).sum());
            for k in 0..3 {
                assert!((rt[k] - t[k]).abs() < 1e-14);
            }
        }
        // Rot(z, 0.5).
        let r = exp(&[0.0, 0.0, 0.5]);
        assert!((r[0][0] - 0.5f64.cos()).abs() < 1e-15 && (r[1][0] - 0.5f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn the_tangent_gives_both_trivialised_derivatives() {
        // Across the branch of the coefficients (x^2 = 1e-2).
        for (t, d) in [([0.03, -0.05, 0.07], [0.4, 0.1, -0.3]), ([0.5, 0.2, -0.9], [-0.2, 0.7, 0.1]), ([0.06, 0.05, 0.05], [1.0, -1.0, 0.5])] {
            let h = 1e-6;
            let at = |e: f64| exp(&std::array::from_fn(|k| t[k] + e * d[k]));
            let (rp, rm, r) = (at(h), at(-h), at(0.0));
            let rd: M3<f64> = std::array::from_fn(|i| std::array::from_fn(|j| (rp[i][j] - rm[i][j]) / (2.0 * h)));
            let spatial = mul(&rd, &tr(&r));
            let material = mul(&tr(&r), &rd);
            let tt = tangent(&t);
            let w: [f64; 3] = std::array::from_fn(|k| (0..3).map(|j| tt[k][j] * d[j]).sum());
            let wm: [f64; 3] = std::array::from_fn(|k| (0..3).map(|j| tt[j][k] * d[j]).sum());
            let axial = |m: &M3<f64>| [m[2][1], m[0][2], m[1][0]];
            for k in 0..3 {
                assert!((axial(&spatial)[k] - w[k]).abs() < 1e-8, "spatial {k}");
                assert!((axial(&material)[k] - wm[k]).abs() < 1e-8, "material {k}");
            }
        }
    }
}
