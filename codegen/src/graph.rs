//! A builder of shared straight-line expressions for the recursive derivation.
//!
//! [`Graph`] folds numbers as it builds (`0 * x = 0`, `1 * x = x`, `x + 0 = x`),
//! so the zeros of named axes, massless frames and point masses vanish before
//! they cost anything, and binds every composite result it is asked to keep to
//! an intermediate ([`Leaf::Tmp`]): a body's rotation, position, velocity or
//! inertia is computed once from its parent's and read by name afterwards,
//! never expanded into its children's expressions. Equal intermediates are
//! shared (hash-consing).

use std::collections::HashMap;

use crate::ir::{Expr, Labels, Leaf};
use crate::rational::Rational;

/// A 3-vector of expressions.
pub type V3 = [Expr; 3];
/// A 3x3 matrix of expressions, row by row.
pub type M3 = [[Expr; 3]; 3];

/// Intermediates under construction, with what the emitted code calls them.
#[derive(Debug, Default)]
pub struct Graph {
    /// `Leaf::Tmp(i)` is `defs[i]`.
    pub defs: Vec<Expr>,
    /// Names and blocks of the intermediates ([`Graph::block`], [`Graph::name`]).
    pub labels: Labels,
    index: HashMap<Expr, usize>,
    current: Option<usize>,
}

/// The number `v`.
pub fn num(v: i64) -> Expr {
    Expr::Num(Rational::int(v))
}

/// Zero.
pub fn zero() -> Expr {
    Expr::zero()
}

/// The zero vector.
pub fn zero3() -> V3 {
    [zero(), zero(), zero()]
}

/// The identity matrix.
pub fn identity() -> M3 {
    [[num(1), zero(), zero()], [zero(), num(1), zero()], [zero(), zero(), num(1)]]
}

fn as_num(e: &Expr) -> Option<Rational> {
    match e {
        Expr::Num(q) => Some(*q),
        _ => None,
    }
}

impl Graph {
    /// Binds `e` to an intermediate unless it is a number or a leaf (or the
    /// negation of one), and returns what to read instead.
    pub fn bind(&mut self, e: Expr) -> Expr {
        let trivial = match &e {
            Expr::Num(_) | Expr::Pi | Expr::Leaf(_) => true,
            Expr::Mul(fs) => fs.len() == 2 && matches!((&fs[0], &fs[1]), (Expr::Num(_), Expr::Leaf(_))),
            _ => false,
        };
        if trivial {
            return e;
        }
        let next = self.defs.len();
        let k = *self.index.entry(e.clone()).or_insert(next);
        if k == next {
            self.defs.push(e);
            self.labels.names.push(None);
            self.labels.blocks.push(self.current);
        }
        Expr::Leaf(Leaf::Tmp(k))
    }

    /// Starts a block: the intermediates bound from now on belong to it (the emitted code puts
    /// one comment, `title`, before each run of its statements).
    pub fn block(&mut self, title: String) {
        self.labels.titles.push(title);
        self.current = Some(self.labels.titles.len() - 1);
    }

    /// Names the intermediate `e` reads (`omega_link_3_x`), if it is one without a name.
    pub fn name(&mut self, e: &Expr, name: &str) {
        if let Expr::Leaf(Leaf::Tmp(k)) = e
            && self.labels.names[*k].is_none()
        {
            self.labels.names[*k] = Some(name.to_owned());
        }
    }

    /// Names the components of a vector `name_x`, `name_y`, `name_z`.
    pub fn name3(&mut self, v: &V3, name: &str) {
        for (e, axis) in v.iter().zip(["x", "y", "z"]) {
            self.name(e, &format!("{name}_{axis}"));
        }
    }

    /// Names the entries of a matrix `name_xx` ... `name_zz` (row, column).
    pub fn name33(&mut self, m: &M3, name: &str) {
        for (row, r) in m.iter().zip(["x", "y", "z"]) {
            for (e, c) in row.iter().zip(["x", "y", "z"]) {
                self.name(e, &format!("{name}_{r}{c}"));
            }
        }
    }

    /// `sum(terms)`, numbers folded, zeros dropped (not bound).
    pub fn add(&mut self, terms: impl IntoIterator<Item = Expr>) -> Expr {
        let mut out = Vec::new();
        let mut c = Rational::ZERO;
        for t in terms {
            match t {
                Expr::Num(q) => c = c + q,
                Expr::Add(v) => {
                    for x in v {
                        match x {
                            Expr::Num(q) => c = c + q,
                            other => out.push(other),
                        }
                    }
                }
                other => out.push(other),
            }
        }
        if !c.is_zero() {
            out.push(Expr::Num(c));
        }
        match out.len() {
            0 => zero(),
            1 => out.pop().expect("one term"),
            _ => Expr::Add(out),
        }
    }

    /// `product(factors)`, numbers folded (not bound).
    pub fn mul(&mut self, factors: impl IntoIterator<Item = Expr>) -> Expr {
        let mut out = Vec::new();
        let mut c = Rational::ONE;
        for f in factors {
            match f {
                Expr::Num(q) => c = c * q,
                Expr::Mul(v) => {
                    for x in v {
                        match x {
                            Expr::Num(q) => c = c * q,
                            other => out.push(other),
                        }
                    }
                }
                other => out.push(other),
            }
            if c.is_zero() {
                return zero();
            }
        }
        if out.is_empty() {
            return Expr::Num(c);
        }
        if c != Rational::ONE {
            out.insert(0, Expr::Num(c));
        }
        if out.len() == 1 { out.pop().expect("one factor") } else { Expr::Mul(out) }
    }

    /// `-e`.
    pub fn neg(&mut self, e: Expr) -> Expr {
        self.mul([num(-1), e])
    }

    /// `a * b`.
    pub fn mul2(&mut self, a: &Expr, b: &Expr) -> Expr {
        self.mul([a.clone(), b.clone()])
    }

    /// `sum_k a_k b_k`, bound.
    pub fn dot(&mut self, a: &V3, b: &V3) -> Expr {
        let terms: Vec<Expr> = (0..3).map(|k| self.mul2(&a[k], &b[k])).collect();
        let s = self.add(terms);
        self.bind(s)
    }

    /// `a x b`, bound.
    pub fn cross(&mut self, a: &V3, b: &V3) -> V3 {
        let c = |g: &mut Graph, i: usize, j: usize| {
            let p = g.mul2(&a[i], &b[j]);
            let m = g.mul2(&a[j], &b[i]);
            let m = g.neg(m);
            let s = g.add([p, m]);
            g.bind(s)
        };
        [c(self, 1, 2), c(self, 2, 0), c(self, 0, 1)]
    }

    /// `a + b`, bound.
    pub fn add3(&mut self, a: &V3, b: &V3) -> V3 {
        std::array::from_fn(|k| {
            let s = self.add([a[k].clone(), b[k].clone()]);
            self.bind(s)
        })
    }

    /// `s a` for a scalar `s`, bound.
    pub fn scale3(&mut self, s: &Expr, a: &V3) -> V3 {
        std::array::from_fn(|k| {
            let p = self.mul2(s, &a[k]);
            self.bind(p)
        })
    }

    /// `m a` (matrix times vector), bound.
    pub fn mat_vec(&mut self, m: &M3, a: &V3) -> V3 {
        std::array::from_fn(|i| self.dot(&m[i].clone(), a))
    }

    /// `a b` (matrix product), bound.
    pub fn mat_mul(&mut self, a: &M3, b: &M3) -> M3 {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let col = [b[0][j].clone(), b[1][j].clone(), b[2][j].clone()];
                self.dot(&a[i].clone(), &col)
            })
        })
    }

    /// `m x` for a symmetric matrix given by its entries `[xx, yy, zz, xy, xz, yz]`, bound.
    pub fn sym_vec(&mut self, m: &[Expr; 6], x: &V3) -> V3 {
        let [xx, yy, zz, xy, xz, yz] = m;
        let rows = [[xx.clone(), xy.clone(), xz.clone()], [xy.clone(), yy.clone(), yz.clone()], [xz.clone(), yz.clone(), zz.clone()]];
        self.mat_vec(&rows, x)
    }
}

/// Whether an expression is the number zero.
pub fn is_zero(e: &Expr) -> bool {
    as_num(e).is_some_and(|q| q.is_zero())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_fold_and_intermediates_are_shared() {
        let mut g = Graph::default();
        let x = Expr::Leaf(Leaf::Q(0));
        let y = Expr::Leaf(Leaf::Q(1));
        let a = [x.clone(), zero(), num(1)];
        let b = [y.clone(), x.clone(), zero()];
        let c = g.cross(&a, &b);
        // (0*0 - 1*x, 1*y - x*0, x*x - 0*y) = (-x, y, x^2)
        assert_eq!(c[1], y);
        assert!(matches!(c[2], Expr::Leaf(Leaf::Tmp(_))));
        let again = g.cross(&a, &b);
        assert_eq!(c, again, "equal intermediates are shared");
        assert_eq!(g.defs.len(), 1, "only x^2 costs an operation: {:?}", g.defs);
        assert!(is_zero(&g.mul([zero(), x.clone()])));
        assert_eq!(g.add([zero(), x.clone()]), x);
    }
}
