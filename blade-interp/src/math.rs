//! Three-vectors and 3 x 3 matrices in any scalar (`f64` or a dual number).

use num_dual::DualNum;

/// A number the interpreter computes in.
pub trait Real: DualNum<f64> + Copy {}

impl<T: DualNum<f64> + Copy> Real for T {}

/// A three-vector.
pub type V3<S> = [S; 3];
/// A 3 x 3 matrix, rows first.
pub type M3<S> = [[S; 3]; 3];

pub fn zero<S: Real>() -> S {
    S::from(0.0)
}

pub fn zero3<S: Real>() -> V3<S> {
    [zero(); 3]
}

pub fn lift3<S: Real>(v: [f64; 3]) -> V3<S> {
    v.map(S::from)
}

pub fn lift33<S: Real>(m: [[f64; 3]; 3]) -> M3<S> {
    m.map(lift3)
}

pub fn identity<S: Real>() -> M3<S> {
    std::array::from_fn(|i| std::array::from_fn(|j| S::from(if i == j { 1.0 } else { 0.0 })))
}

pub fn add<S: Real>(a: V3<S>, b: V3<S>) -> V3<S> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn sub<S: Real>(a: V3<S>, b: V3<S>) -> V3<S> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn scale<S: Real>(a: V3<S>, s: S) -> V3<S> {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub fn dot<S: Real>(a: V3<S>, b: V3<S>) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross<S: Real>(a: V3<S>, b: V3<S>) -> V3<S> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub fn mat_vec<S: Real>(m: &M3<S>, v: V3<S>) -> V3<S> {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

pub fn mat_mul<S: Real>(a: &M3<S>, b: &M3<S>) -> M3<S> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

pub fn transpose<S: Real>(a: &M3<S>) -> M3<S> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// `E I E^T`: a tensor given in the frame `E` maps to, in the outer frame.
pub fn similar<S: Real>(e: &M3<S>, i: &M3<S>) -> M3<S> {
    mat_mul(&mat_mul(e, i), &transpose(e))
}

/// `Rot(a, p) = cos p 1 + sin p [a]x + (1 - cos p) a a^T` for the unit vector `a`.
pub fn rotation<S: Real>(a: [f64; 3], p: S) -> M3<S> {
    let (s, c) = p.sin_cos();
    let one = S::from(1.0);
    let k = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let d = if i == j { c } else { zero() };
            d + s * k[i][j] + (one - c) * a[i] * a[j]
        })
    })
}

/// `Rot(a, p)` in `f64`.
pub fn rotation_f64(a: [f64; 3], p: f64) -> [[f64; 3]; 3] {
    rotation::<f64>(a, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_right_handed_and_orthogonal() {
        let r = rotation_f64([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
        let x = mat_vec(&r, [1.0, 0.0, 0.0]);
        assert!((x[1] - 1.0).abs() < 1e-15 && x[0].abs() < 1e-15);
        let a = [0.6, 0.0, 0.8];
        let r = rotation_f64(a, 0.7);
        let rrt = mat_mul(&r, &transpose(&r));
        for (i, row) in rrt.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-15);
            }
        }
        assert!((mat_vec(&r, a)[2] - 0.8).abs() < 1e-15, "the axis is fixed");
    }
}
