//! Hoisting parameter-only subexpressions out of the per-step code.
//!
//! In `M(q)` and `F(q, q')` many factors depend on parameters only
//! (`sin(gamma)`, `M_seg2*B*c`, `Omega^2`). An integrator evaluates the right
//! side tens of thousands of times with the same parameters, so these are
//! computed once per parameter set into the model's `Constants` and read as
//! [`Leaf::Const`] leaves. [`hoist`] replaces every maximal parameter-only
//! subexpression that costs at least one operation, and groups the
//! parameter-only factors of a product (and terms of a sum) into one constant.

use std::collections::HashMap;

use crate::ir::{Expr, Leaf};

/// The parameter-only subexpressions taken out of a set of expressions.
#[derive(Debug, Default)]
pub struct Hoisted {
    /// The constants, in terms of parameters; `Leaf::Const(k)` is `constants[k]`.
    pub constants: Vec<Expr>,
    index: HashMap<Expr, usize>,
}

impl Hoisted {
    fn intern(&mut self, e: Expr) -> Expr {
        let next = self.constants.len();
        let k = *self.index.entry(e.clone()).or_insert(next);
        if k == next {
            self.constants.push(e);
        }
        Expr::Leaf(Leaf::Const(k))
    }
}

/// Which intermediates are parameter-only, and the constant each became.
struct Status<'a> {
    constant_of: &'a [Option<usize>],
}

impl Status<'_> {
    /// Whether `e` depends on parameters and numbers only.
    fn parameter_only(&self, e: &Expr) -> bool {
        match e {
            Expr::Num(_) | Expr::Pi => true,
            Expr::Leaf(Leaf::Tmp(j)) => self.constant_of[*j].is_some(),
            Expr::Leaf(l) => matches!(l, Leaf::Param(_)),
            Expr::Add(v) | Expr::Mul(v) => v.iter().all(|x| self.parameter_only(x)),
            Expr::Pow(b, _) | Expr::Call(_, b) => self.parameter_only(b),
            Expr::PowF(b, x) => self.parameter_only(b) && self.parameter_only(x),
        }
    }

    /// `e` with parameter-only intermediates read as their constants.
    fn substitute(&self, e: &Expr) -> Expr {
        match e {
            Expr::Leaf(Leaf::Tmp(j)) => match self.constant_of[*j] {
                Some(k) => Expr::Leaf(Leaf::Const(k)),
                None => e.clone(),
            },
            Expr::Num(_) | Expr::Pi | Expr::Leaf(_) => e.clone(),
            Expr::Add(v) => Expr::Add(v.iter().map(|x| self.substitute(x)).collect()),
            Expr::Mul(v) => Expr::Mul(v.iter().map(|x| self.substitute(x)).collect()),
            Expr::Pow(b, n) => Expr::Pow(Box::new(self.substitute(b)), *n),
            Expr::PowF(b, x) => Expr::PowF(Box::new(self.substitute(b)), Box::new(self.substitute(x))),
            Expr::Call(c, a) => Expr::Call(*c, Box::new(self.substitute(a))),
        }
    }
}

/// Whether evaluating `e` costs nothing (a number or a single leaf).
fn free(e: &Expr) -> bool {
    matches!(e, Expr::Num(_) | Expr::Pi | Expr::Leaf(_))
}

/// Rewrites `exprs` with their parameter-only subexpressions as constants.
pub fn hoist(exprs: &[Expr]) -> (Vec<Expr>, Hoisted) {
    let (_, out, h) = hoist_with(&[], exprs);
    (out, h)
}

/// As [`hoist`], for expressions that read intermediates (`Leaf::Tmp(i)` is
/// `defs[i]`): a parameter-only intermediate becomes a constant of its own
/// (computed from earlier constants: the constants are a chain, see
/// [`crate::optimize::Program::build_chained`]), and the others are rewritten.
/// Returns the rewritten intermediates, the rewritten expressions and the constants.
pub fn hoist_with(defs: &[Expr], exprs: &[Expr]) -> (Vec<Expr>, Vec<Expr>, Hoisted) {
    let mut h = Hoisted::default();
    let mut constant_of: Vec<Option<usize>> = vec![None; defs.len()];
    let mut out_defs = Vec::with_capacity(defs.len());
    for (i, d) in defs.iter().enumerate() {
        let status = Status { constant_of: &constant_of };
        if status.parameter_only(d) {
            let c = h.intern(status.substitute(d));
            if let Expr::Leaf(Leaf::Const(k)) = c {
                constant_of[i] = Some(k);
            }
            out_defs.push(c);
        } else {
            let r = rewrite(d, &mut h, &status);
            out_defs.push(r);
        }
    }
    let status = Status { constant_of: &constant_of };
    let out = exprs.iter().map(|e| rewrite(e, &mut h, &status)).collect();
    (out_defs, out, h)
}

fn rewrite(e: &Expr, h: &mut Hoisted, s: &Status) -> Expr {
    if s.parameter_only(e) {
        return if free(e) { s.substitute(e) } else { h.intern(s.substitute(e)) };
    }
    match e {
        Expr::Add(v) | Expr::Mul(v) => {
            // Group the parameter-only operands (numbers stay where they are, so
            // the factoring still sees the numerical coefficients).
            let (fixed, rest): (Vec<&Expr>, Vec<&Expr>) = v.iter().partition(|x| s.parameter_only(x) && !matches!(x, Expr::Num(_)));
            let mut ops: Vec<Expr> = v.iter().filter(|x| matches!(x, Expr::Num(_))).cloned().collect();
            ops.extend(rest.iter().filter(|x| !matches!(x, Expr::Num(_))).map(|x| rewrite(x, h, s)));
            match fixed.len() {
                0 => {}
                1 if free(fixed[0]) => ops.push(s.substitute(fixed[0])),
                1 => ops.push(h.intern(s.substitute(fixed[0]))),
                _ => {
                    let group: Vec<Expr> = fixed.into_iter().map(|x| s.substitute(x)).collect();
                    let g = if matches!(e, Expr::Add(_)) { Expr::Add(group) } else { Expr::Mul(group) };
                    ops.push(h.intern(g));
                }
            }
            if matches!(e, Expr::Add(_)) { Expr::Add(ops) } else { Expr::Mul(ops) }
        }
        Expr::Pow(b, n) => Expr::Pow(Box::new(rewrite(b, h, s)), *n),
        Expr::PowF(b, x) => Expr::PowF(Box::new(rewrite(b, h, s)), Box::new(rewrite(x, h, s))),
        Expr::Call(c, a) => Expr::Call(*c, Box::new(rewrite(a, h, s))),
        Expr::Num(_) | Expr::Pi | Expr::Leaf(_) => e.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::Call;
    use crate::rational::Rational;

    #[test]
    fn hoisted_expressions_keep_their_value() {
        let (p, q) = (|i| Expr::Leaf(Leaf::Param(i)), |i| Expr::Leaf(Leaf::Q(i)));
        let sin_g = Expr::Call(Call::Sin, Box::new(p(0)));
        // 3 * a * b * sin(g) * sin(q0) + a + b + q1 * cos(q0 + g)
        let e = Expr::Add(vec![
            Expr::Mul(vec![Expr::Num(Rational::int(3)), p(1), p(2), sin_g.clone(), Expr::Call(Call::Sin, Box::new(q(0)))]),
            p(1),
            p(2),
            Expr::Mul(vec![q(1), Expr::Call(Call::Cos, Box::new(Expr::Add(vec![q(0), p(0)])))]),
        ]);
        let (out, h) = hoist(std::slice::from_ref(&e));
        assert_eq!(h.constants.len(), 2, "{:?}", h.constants);
        let params = [0.3, 1.7, -0.4];
        let qs = [0.9, -2.0];
        let direct = crate::eval::eval::<f64>(&e, &|l| match l {
            Leaf::Param(i) => params[i],
            Leaf::Q(i) => qs[i],
            _ => unreachable!(),
        });
        let consts: Vec<f64> = h.constants.iter().map(|c| crate::eval::eval::<f64>(c, &|l| if let Leaf::Param(i) = l { params[i] } else { unreachable!() })).collect();
        let via = crate::eval::eval::<f64>(&out[0], &|l| match l {
            Leaf::Param(i) => params[i],
            Leaf::Q(i) => qs[i],
            Leaf::Const(k) => consts[k],
            _ => unreachable!(),
        });
        assert!((direct - via).abs() < 1e-14, "{direct} vs {via}");
    }
}
