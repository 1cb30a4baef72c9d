//! The dynamics of a tree of rigid bodies, evaluated numerically in the inertial frame.
//!
//! Written from the textbook recursions, independently of the generated code
//! (`codegen/src/spatial.rs`), so that each checks the other:
//!
//! * **Kinematics, root to tip.** Joint `k` with parent frame `(E_p, o_p, w_p, v_p)` (rotation
//!   to the inertial frame, origin, angular velocity, origin velocity; the ground's are the
//!   identity and zeros): the joint frame is `E_j = E_p C`, `o_j = o_p + E_p offset`, its axis
//!   in the inertial frame `u = E_j a`. A revolute joint turns the child by `Rot(a, theta)`
//!   about `u` through `o_j` (`w = w_p + u theta'`), a prismatic one slides it by `theta u`
//!   (`v += u theta'`); `theta = preset + q` or the prescribed motion. Accelerations follow with
//!   `q'' = 0`: `w' = w'_p + (w_p x u) theta' + u theta''`, and for the origin
//!   `a = a_p + w'_p x r + w_p x (w_p x r)` (`r = o - o_p`) plus `2 w_p x u theta' + u theta''`
//!   for a prismatic joint.
//! * **Forces, tip to root (Newton-Euler).** Each body needs `f = m (a_c - g)` at its centre of
//!   mass and `n = I w' + w x I w` about it (`I` in inertial axes). Summed over the subtree of
//!   joint `k` (force `F`, moment `N` about the inertial origin), the generalised force of
//!   the motion is `-u . (N - o_k x F)` (revolute) or `-u . F` (prismatic).
//! * **Mass matrix (composite bodies).** A coordinate's unit rate moves its subtree with the
//!   twist `s = (u, o_k x u)` (revolute; the velocity of the point at the inertial origin) or
//!   `(0, u)`; the composite of a subtree about the origin (mass `m`, first moment `h`, inertia
//!   `J_O`) has the momentum `p = m v + w x h`, `L = J_O w + h x v` under the twist `(w, v)`,
//!   and `M_ij = s_i . (L, p)(s_j)` for `j` at or beyond `i`.

use crate::eval::Expr;
use crate::layout::{Drive, Numbers, SpringExpr, TreeExpr};
use crate::math::{add, cross, dot, lift3, lift33, mat_mul, mat_vec, rotation, scale, similar, sub, zero, zero3, Real, M3, V3};
use num_dual::{Dual, Dual2_64};

/// A body's frame and motion in the inertial frame.
#[derive(Debug, Clone, Copy)]
pub struct Frame<S> {
    /// Body axes to inertial axes.
    pub rotation: M3<S>,
    /// Body origin.
    pub origin: V3<S>,
    /// Angular velocity.
    pub omega: V3<S>,
    /// Origin velocity.
    pub velocity: V3<S>,
    /// Angular acceleration with `q'' = 0`.
    pub alpha: V3<S>,
    /// Origin acceleration with `q'' = 0`.
    pub accel: V3<S>,
    /// The joint's axis in inertial axes (zero for a fixed joint).
    pub axis: V3<S>,
}

/// Value, rate and acceleration of a prescribed motion at `t`.
fn prescribed(e: &Expr, p: &[f64], t: f64) -> (f64, f64, f64) {
    let d = e.eval::<Dual2_64>(p, &[], Dual2_64::new(t, 1.0, 0.0));
    (d.re, d.v1, d.v2)
}

/// The frames of every body, root to tip, at `(t, q, q')` with `q'' = 0`.
pub fn frames<S: Real>(tree: &TreeExpr, n: &Numbers, p: &[f64], t: f64, q: &[S], qd: &[S]) -> Vec<Frame<S>> {
    let ground = Frame { rotation: crate::math::identity(), origin: zero3(), omega: zero3(), velocity: zero3(), alpha: zero3(), accel: zero3(), axis: zero3() };
    let mut out: Vec<Frame<S>> = Vec::with_capacity(tree.joints.len());
    for (k, j) in tree.joints.iter().enumerate() {
        let jn = &n.joints[k];
        let parent = j.parent.map_or(ground, |i| out[i]);
        let e_j = mat_mul(&parent.rotation, &lift33(jn.orientation));
        let o_j = add(parent.origin, mat_vec(&parent.rotation, lift3(jn.offset)));
        let u = mat_vec(&e_j, lift3(jn.axis));
        let preset = S::from(jn.preset);
        let (theta, rate, accel) = match &j.drive {
            Drive::Coordinate(i) => (preset + q[*i], qd[*i], zero()),
            Drive::Prescribed(e) => {
                let (v, r, a) = prescribed(e, p, t);
                (preset + S::from(v), S::from(r), S::from(a))
            }
            Drive::None => (zero(), zero(), zero()),
        };
        let (w_p, al_p) = (parent.omega, parent.alpha);
        let frame = match j.kind {
            blade_schema::JointKind::Revolute => {
                let r = sub(o_j, parent.origin);
                Frame {
                    rotation: mat_mul(&e_j, &rotation(jn.axis, theta)),
                    origin: o_j,
                    omega: add(w_p, scale(u, rate)),
                    velocity: add(parent.velocity, cross(w_p, r)),
                    alpha: add(add(al_p, scale(cross(w_p, u), rate)), scale(u, accel)),
                    accel: add(add(parent.accel, cross(al_p, r)), cross(w_p, cross(w_p, r))),
                    axis: u,
                }
            }
            blade_schema::JointKind::Prismatic => {
                let o = add(o_j, scale(u, theta));
                let r = sub(o, parent.origin);
                let slide = add(scale(cross(w_p, u), S::from(2.0) * rate), scale(u, accel));
                Frame {
                    rotation: e_j,
                    origin: o,
                    omega: w_p,
                    velocity: add(add(parent.velocity, cross(w_p, r)), scale(u, rate)),
                    alpha: al_p,
                    accel: add(add(add(parent.accel, cross(al_p, r)), cross(w_p, cross(w_p, r))), slide),
                    axis: u,
                }
            }
            blade_schema::JointKind::Fixed => {
                let r = sub(o_j, parent.origin);
                Frame {
                    rotation: e_j,
                    origin: o_j,
                    omega: w_p,
                    velocity: add(parent.velocity, cross(w_p, r)),
                    alpha: al_p,
                    accel: add(add(parent.accel, cross(al_p, r)), cross(w_p, cross(w_p, r))),
                    axis: zero3(),
                }
            }
        };
        out.push(frame);
    }
    out
}

/// A body's centre of mass, its velocity and acceleration (`q'' = 0`) and its inertia tensor,
/// all in inertial axes.
struct Mass<S> {
    m: f64,
    c: V3<S>,
    vc: V3<S>,
    ac: V3<S>,
    inertia: M3<S>,
}

fn mass_of<S: Real>(f: &Frame<S>, b: &crate::layout::BodyNumbers) -> Mass<S> {
    let rho = mat_vec(&f.rotation, lift3(b.com));
    Mass {
        m: b.mass,
        c: add(f.origin, rho),
        vc: add(f.velocity, cross(f.omega, rho)),
        ac: add(add(f.accel, cross(f.alpha, rho)), cross(f.omega, cross(f.omega, rho))),
        inertia: similar(&f.rotation, &lift33(b.inertia)),
    }
}

/// `-dV/dq_i` for each coordinate `i` a potential reads, by a dual number seeded on `q_i`.
fn gradient_forces<S: Real>(v: &Expr, coordinates: &[usize], p: &[f64], q: &[S], f: &mut [S]) {
    let mut qq: Vec<Dual<S, f64>> = q.iter().map(|&x| Dual::from_re(x)).collect();
    for &i in coordinates {
        qq[i].eps = S::from(1.0);
        let d = v.eval(p, &qq, Dual::from_re(S::from(0.0)));
        f[i] -= d.eps;
        qq[i].eps = S::from(0.0);
    }
}

/// `F(t, q, q')` (without the external force).
pub fn forces<S: Real>(tree: &TreeExpr, n: &Numbers, p: &[f64], t: f64, q: &[S], qd: &[S]) -> Vec<S> {
    let fr = frames(tree, n, p, t, q, qd);
    let g = lift3::<S>(n.gravity);
    let nb = tree.bodies.len();
    // Force and moment (about the inertial origin) each subtree needs.
    let mut force: Vec<V3<S>> = vec![zero3(); nb];
    let mut moment: Vec<V3<S>> = vec![zero3(); nb];
    for k in 0..nb {
        let b = &n.bodies[k];
        if b.mass == 0.0 && b.inertia.iter().flatten().all(|&x| x == 0.0) {
            continue;
        }
        let ms = mass_of(&fr[k], b);
        let f = scale(sub(ms.ac, g), S::from(ms.m));
        let w = fr[k].omega;
        let nn = add(mat_vec(&ms.inertia, fr[k].alpha), cross(w, mat_vec(&ms.inertia, w)));
        force[k] = f;
        moment[k] = add(cross(ms.c, f), nn);
    }
    let mut out = vec![zero::<S>(); q.len()];
    for k in (0..nb).rev() {
        let j = &tree.joints[k];
        if let Drive::Coordinate(i) = j.drive {
            let u = fr[k].axis;
            out[i] = match j.kind {
                blade_schema::JointKind::Revolute => -dot(u, sub(moment[k], cross(fr[k].origin, force[k]))),
                _ => -dot(u, force[k]),
            };
        }
        if let Some(parent) = j.parent {
            force[parent] = add(force[parent], force[k]);
            moment[parent] = add(moment[parent], moment[k]);
        }
    }
    for (k, j) in tree.joints.iter().enumerate() {
        let Drive::Coordinate(i) = j.drive else { continue };
        let jn = &n.joints[k];
        match &j.spring {
            Some(SpringExpr::Linear { .. }) => {
                let (stiffness, rest) = jn.linear.expect("evaluated");
                out[i] -= S::from(stiffness) * (q[i] - S::from(rest));
            }
            Some(SpringExpr::Potential(v)) => gradient_forces(v, &[i], p, q, &mut out),
            None => {}
        }
        out[i] -= S::from(jn.damper) * qd[i];
    }
    for v in &tree.potentials {
        gradient_forces(&v.expression, &v.coordinates, p, q, &mut out);
    }
    out
}

/// `M(t, q)`, column-major.
pub fn mass_matrix(tree: &TreeExpr, n: &Numbers, p: &[f64], t: f64, q: &[f64]) -> Vec<f64> {
    let dof = q.len();
    let zeros = vec![0.0; dof];
    let fr = frames(tree, n, p, t, q, &zeros);
    let nb = tree.bodies.len();
    // Composite mass, first moment and inertia about the origin of every subtree.
    let mut m = vec![0.0; nb];
    let mut h = vec![[0.0; 3]; nb];
    let mut jo = vec![[[0.0; 3]; 3]; nb];
    for k in 0..nb {
        let ms = mass_of(&fr[k], &n.bodies[k]);
        let c = ms.c;
        m[k] = ms.m;
        h[k] = scale(c, ms.m);
        let cc = dot(c, c);
        jo[k] = std::array::from_fn(|a| std::array::from_fn(|b| ms.inertia[a][b] + ms.m * (if a == b { cc } else { 0.0 } - c[a] * c[b])));
    }
    for k in (0..nb).rev() {
        if let Some(pa) = tree.joints[k].parent {
            m[pa] += m[k];
            h[pa] = add(h[pa], h[k]);
            let add_j: [[f64; 3]; 3] = std::array::from_fn(|a| std::array::from_fn(|b| jo[pa][a][b] + jo[k][a][b]));
            jo[pa] = add_j;
        }
    }
    let twist = |k: usize| -> ([f64; 3], [f64; 3]) {
        let u = fr[k].axis;
        match tree.joints[k].kind {
            blade_schema::JointKind::Revolute => (u, cross(fr[k].origin, u)),
            _ => ([0.0; 3], u),
        }
    };
    let mut out = vec![0.0; dof * dof];
    for kj in 0..nb {
        let Drive::Coordinate(j) = tree.joints[kj].drive else { continue };
        let (w, v) = twist(kj);
        let p_lin = add(scale(v, m[kj]), cross(w, h[kj]));
        let l_ang = add(mat_vec(&jo[kj], w), cross(h[kj], v));
        let mut ki = Some(kj);
        while let Some(k) = ki {
            if let Drive::Coordinate(i) = tree.joints[k].drive {
                let (wi, vi) = twist(k);
                let e = dot(wi, l_ang) + dot(vi, p_lin);
                out[i + dof * j] = e;
                out[j + dof * i] = e;
            }
            ki = tree.joints[k].parent;
        }
    }
    out
}

/// Kinetic energy, kinetic energy of the prescribed motion alone and potential energy.
pub fn energies(tree: &TreeExpr, n: &Numbers, p: &[f64], t: f64, q: &[f64], qd: &[f64]) -> (f64, f64, f64) {
    let kinetic = |qd: &[f64]| {
        let fr = frames(tree, n, p, t, q, qd);
        (0..tree.bodies.len())
            .map(|k| {
                let ms = mass_of(&fr[k], &n.bodies[k]);
                let w = fr[k].omega;
                0.5 * (ms.m * dot(ms.vc, ms.vc) + dot(w, mat_vec(&ms.inertia, w)))
            })
            .sum::<f64>()
    };
    let t_full = kinetic(qd);
    let t_prescribed = kinetic(&vec![0.0; q.len()]);
    let fr = frames(tree, n, p, t, q, qd);
    let mut v = 0.0;
    for (f, b) in fr.iter().zip(&n.bodies) {
        let ms = mass_of(f, b);
        v -= ms.m * dot(n.gravity, ms.c);
    }
    for (k, j) in tree.joints.iter().enumerate() {
        let Drive::Coordinate(i) = j.drive else { continue };
        match &j.spring {
            Some(SpringExpr::Linear { .. }) => {
                let (stiffness, rest) = n.joints[k].linear.expect("evaluated");
                v += 0.5 * stiffness * (q[i] - rest) * (q[i] - rest);
            }
            Some(SpringExpr::Potential(e)) => v += e.eval::<f64>(p, q, t),
            None => {}
        }
    }
    for pot in &tree.potentials {
        v += pot.expression.eval::<f64>(p, q, t);
    }
    (t_full, t_prescribed, v)
}
