//! The dynamics of point masses at explicit positions `p(t, q)`.
//!
//! With `J = dp/dq` and `b` the acceleration of the point with `q'' = 0` (the second
//! derivative of `p(t + s, q + s q')` at `s = 0`, taken by a second-order dual number):
//! `M = sum m J^T J`, `F = -sum m J^T (b - g) + springs + dampers`; `T = 1/2 sum m |p'|^2`
//! with `p' = J q' + dp/dt`, and the prescribed motion's part uses `dp/dt` alone.

use num_dual::{Dual, Dual2};

use crate::layout::{Numbers, PointsExpr};
use crate::math::{dot, sub, zero, Real, V3};

fn position<S: Real>(e: &[crate::eval::Expr; 3], p: &[f64], q: &[S], t: S) -> V3<S> {
    [e[0].eval(p, q, t), e[1].eval(p, q, t), e[2].eval(p, q, t)]
}

/// `dp/dq_j` for every `j`, by dual numbers.
fn jacobian<S: Real>(e: &[crate::eval::Expr; 3], p: &[f64], t: f64, q: &[S]) -> Vec<V3<S>> {
    let mut qq: Vec<Dual<S, f64>> = q.iter().map(|&x| Dual::from_re(x)).collect();
    (0..q.len())
        .map(|j| {
            qq[j].eps = S::from(1.0);
            let r = position(e, p, &qq, Dual::from_re(S::from(t)));
            qq[j].eps = S::from(0.0);
            r.map(|x| x.eps)
        })
        .collect()
}

/// Velocity and acceleration (with `q'' = 0`) of a point along the motion `(t + s, q + s q')`.
fn motion<S: Real>(e: &[crate::eval::Expr; 3], p: &[f64], t: f64, q: &[S], qd: &[S]) -> (V3<S>, V3<S>) {
    let qq: Vec<Dual2<S, f64>> = q.iter().zip(qd).map(|(&x, &v)| Dual2::new(x, v, S::from(0.0))).collect();
    let r = position(e, p, &qq, Dual2::new(S::from(t), S::from(1.0), S::from(0.0)));
    (r.map(|x| x.v1), r.map(|x| x.v2))
}

pub fn forces<S: Real>(pts: &PointsExpr, n: &Numbers, p: &[f64], t: f64, q: &[S], qd: &[S]) -> Vec<S> {
    let mut out = vec![zero::<S>(); q.len()];
    let g = n.gravity.map(S::from);
    for (point, mass) in &pts.masses {
        let m = S::from(mass.constant(p));
        let e = &pts.points[*point].1;
        let jac = jacobian(e, p, t, q);
        let (_, b) = motion(e, p, t, q, qd);
        let need = sub(b, g);
        for (i, col) in jac.iter().enumerate() {
            out[i] -= m * dot(*col, need);
        }
    }
    for (c, k, rest) in &pts.springs {
        let rest = rest.as_ref().map_or(0.0, |r| r.constant(p));
        out[*c] -= S::from(k.constant(p)) * (q[*c] - S::from(rest));
    }
    for (c, d) in &pts.dampers {
        out[*c] -= S::from(d.constant(p)) * qd[*c];
    }
    out
}

pub fn mass_matrix(pts: &PointsExpr, p: &[f64], t: f64, q: &[f64]) -> Vec<f64> {
    let n = q.len();
    let mut out = vec![0.0; n * n];
    for (point, mass) in &pts.masses {
        let m = mass.constant(p);
        let jac = jacobian(&pts.points[*point].1, p, t, q);
        for i in 0..n {
            for j in 0..n {
                out[i + n * j] += m * dot(jac[i], jac[j]);
            }
        }
    }
    out
}

/// Kinetic energy, its part of the prescribed motion alone, potential energy.
pub fn energies(pts: &PointsExpr, n: &Numbers, p: &[f64], t: f64, q: &[f64], qd: &[f64]) -> (f64, f64, f64) {
    let zeros = vec![0.0; q.len()];
    let (mut kinetic, mut prescribed, mut v) = (0.0, 0.0, 0.0);
    for (point, mass) in &pts.masses {
        let m = mass.constant(p);
        let e = &pts.points[*point].1;
        let (vel, _) = motion(e, p, t, q, qd);
        let (vel0, _) = motion(e, p, t, q, &zeros);
        kinetic += 0.5 * m * dot(vel, vel);
        prescribed += 0.5 * m * dot(vel0, vel0);
        v -= m * dot(n.gravity, position(e, p, q, t));
    }
    for (c, k, rest) in &pts.springs {
        let rest = rest.as_ref().map_or(0.0, |r| r.constant(p));
        v += 0.5 * k.constant(p) * (q[*c] - rest) * (q[*c] - rest);
    }
    (kinetic, prescribed, v)
}
