//! The interpreter of the IR ([`eval`], [`eval_all`], in any scalar: `f64` or dual numbers)
//! and of derived equations ([`evaluate`], in the model's own coordinates): the checks that
//! the two derivations agree and that a model's mass matrix is regular, run on the IR without
//! compiling anything.
//!
//! A closed-form chain is derived in compound angles; [`evaluate`] maps it
//! back (`M_q = S^T M_phi S`, `F_q = S^T F_phi`, the Jacobians like `M`). A
//! recursive model's Jacobians are computed as the generated code computes
//! them, by forward-mode dual numbers through the forces; its Jacobi integral
//! as `q'^T M q' / 2 - T0 + V`.

use num_dual::{Dual64, DualNum};

use crate::ir::{DerivedModel, Expr, Form, Leaf};

/// `M`, `F`, the Jacobians (column-major) and `[T, V, h]` at one state.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    /// `M`, column-major.
    pub mass_matrix: Vec<f64>,
    /// `F`.
    pub forces: Vec<f64>,
    /// `dF/dq`, column-major.
    pub jacobian_q: Vec<f64>,
    /// `dF/dq'`, column-major.
    pub jacobian_qd: Vec<f64>,
    /// Kinetic energy, potential energy, Jacobi integral.
    pub energies: [f64; 3],
    /// For a recursive model, the accelerations of its articulated-body
    /// algorithm with no external force (`M^-1 F`).
    pub accelerations: Option<Vec<f64>>,
    /// With sections: the thrust and momentum theory's operating values (`spatial::AERO_OUTPUTS`).
    pub aerodynamics: Option<Vec<f64>>,
    /// With sections: the switching functions (the chordwise velocities `u_c`, m/s).
    pub switching: Option<Vec<f64>>,
}

/// The value of an expression in any scalar type.
pub fn eval<S: DualNum<f64> + Copy>(e: &Expr, leaf: &dyn Fn(Leaf) -> S) -> S {
    match e {
        Expr::Num(q) => S::from(q.to_f64()),
        Expr::Pi => S::from(std::f64::consts::PI),
        Expr::Leaf(l) => leaf(*l),
        Expr::Add(v) => v.iter().fold(S::from(0.0), |acc, x| acc + eval(x, leaf)),
        Expr::Mul(v) => v.iter().fold(S::from(1.0), |acc, x| acc * eval(x, leaf)),
        Expr::Pow(b, n) => eval(b, leaf).powi(*n),
        Expr::PowF(b, x) => (eval(x, leaf) * eval(b, leaf).ln()).exp(),
        Expr::Call(c, a) => c.apply(eval(a, leaf)),
    }
}

/// Values of `exprs`, with `Leaf::Tmp(i)` the value of `defs[i]`.
pub fn eval_all<S: DualNum<f64> + Copy>(defs: &[Expr], exprs: &[Expr], leaf: &dyn Fn(Leaf) -> S) -> Vec<S> {
    let mut values: Vec<S> = Vec::with_capacity(defs.len());
    for d in defs {
        let v = eval(d, &|l| match l {
            Leaf::Tmp(j) => values[j],
            other => leaf(other),
        });
        values.push(v);
    }
    exprs
        .iter()
        .map(|e| {
            eval(e, &|l| match l {
                Leaf::Tmp(j) => values[j],
                other => leaf(other),
            })
        })
        .collect()
}

/// `M`, `F`, Jacobians and energies of `m` at `(t, q, q')` with `params`.
pub fn evaluate(m: &DerivedModel, params: &[f64], t: f64, q: &[f64], qd: &[f64]) -> Values {
    let n = m.dof();
    match &m.form {
        Form::Closed { jacobian_q, jacobian_qd, energies } => {
            // The derivation's variables: compound angles for chains.
            let (phi, phid, s) = match &m.compound {
                None => (q.to_vec(), qd.to_vec(), identity(n)),
                Some(c) => {
                    let offsets: Vec<f64> = c.offsets.iter().map(|o| o.as_ref().map_or(0.0, |o| eval::<f64>(o, &|l| param_leaf(l, params)))).collect();
                    let mut s = identity(n);
                    for k in 0..n {
                        if let Some(p) = c.previous[k] {
                            for j in 0..n {
                                s[k + n * j] += s[p + n * j];
                            }
                        }
                    }
                    let phi = (0..n).map(|k| (0..n).map(|j| s[k + n * j] * (q[j] + offsets[j])).sum()).collect();
                    let phid = (0..n).map(|k| (0..n).map(|j| s[k + n * j] * qd[j]).sum()).collect();
                    (phi, phid, s)
                }
            };
            let leaf = |l: Leaf| match l {
                Leaf::Time => t,
                Leaf::Param(i) => params[i],
                Leaf::Q(i) => phi[i],
                Leaf::Qd(i) => phid[i],
                Leaf::Ext(_) => 0.0,
                Leaf::Const(_) | Leaf::Tmp(_) => f64::NAN,
            };
            let all = |v: &[Expr]| -> Vec<f64> { v.iter().map(|e| eval::<f64>(e, &leaf)).collect() };
            let congruence = |a: Vec<f64>| congruent(&s, &a, n);
            let f = all(&m.forces);
            let forces = (0..n).map(|i| (0..n).map(|k| s[k + n * i] * f[k]).sum()).collect();
            let e = all(energies);
            Values {
                mass_matrix: congruence(all(&m.mass_matrix)),
                forces,
                jacobian_q: congruence(all(jacobian_q)),
                jacobian_qd: congruence(all(jacobian_qd)),
                energies: [e[0], e[1], e[2]],
                accelerations: None,
                aerodynamics: None,
                switching: None,
            }
        }
        Form::Recursive { intermediates, energy_parts, accelerations, aerodynamics, switching, .. } => {
            let leaf = |l: Leaf| match l {
                Leaf::Time => t,
                Leaf::Param(i) => params[i],
                Leaf::Q(i) => q[i],
                Leaf::Qd(i) => qd[i],
                Leaf::Ext(_) => 0.0,
                Leaf::Const(_) | Leaf::Tmp(_) => f64::NAN,
            };
            let mass_matrix = eval_all::<f64>(intermediates, &m.mass_matrix, &leaf);
            let forces = eval_all::<f64>(intermediates, &m.forces, &leaf);
            let parts = eval_all::<f64>(intermediates, energy_parts, &leaf);
            let mut two_t2 = 0.0;
            for i in 0..n {
                for j in 0..n {
                    two_t2 += qd[i] * mass_matrix[i + n * j] * qd[j];
                }
            }
            let jacobian = |by_rate: bool| {
                let mut out = vec![0.0; n * n];
                for j in 0..n {
                    let dual = |l: Leaf| match l {
                        Leaf::Q(i) => Dual64::new(q[i], f64::from(u8::from(!by_rate && i == j))),
                        Leaf::Qd(i) => Dual64::new(qd[i], f64::from(u8::from(by_rate && i == j))),
                        other => Dual64::from(leaf(other)),
                    };
                    let col = eval_all::<Dual64>(intermediates, &m.forces, &dual);
                    for (i, c) in col.iter().enumerate() {
                        out[i + n * j] = c.eps;
                    }
                }
                out
            };
            Values {
                jacobian_q: jacobian(false),
                jacobian_qd: jacobian(true),
                energies: [parts[0], parts[1], 0.5 * two_t2 - parts[2] + parts[1]],
                accelerations: Some(eval_all::<f64>(intermediates, accelerations, &leaf)),
                aerodynamics: aerodynamics.as_ref().map(|a| eval_all::<f64>(intermediates, a, &leaf)),
                switching: switching.as_ref().map(|a| eval_all::<f64>(intermediates, a, &leaf)),
                mass_matrix,
                forces,
            }
        }
    }
}

fn param_leaf(l: Leaf, params: &[f64]) -> f64 {
    match l {
        Leaf::Param(i) => params[i],
        _ => f64::NAN,
    }
}

fn identity(n: usize) -> Vec<f64> {
    let mut s = vec![0.0; n * n];
    for i in 0..n {
        s[i + n * i] = 1.0;
    }
    s
}

/// `S^T A S` for column-major `n x n` matrices.
fn congruent(s: &[f64], a: &[f64], n: usize) -> Vec<f64> {
    let mut as_ = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            as_[i + n * j] = (0..n).map(|k| a[i + n * k] * s[k + n * j]).sum();
        }
    }
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            out[i + n * j] = (0..n).map(|k| s[k + n * i] * as_[k + n * j]).sum();
        }
    }
    out
}
