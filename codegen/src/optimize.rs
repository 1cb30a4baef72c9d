//! From expanded expressions to straight-line code.
//!
//! Two passes, measured by [`OpCount`]:
//!
//! 1. **Factoring** (a greedy multivariate Horner scheme): in every sum of
//!    products, the factor shared by the most terms is pulled out, recursively;
//!    a common numerical factor is pulled out last.
//! 2. **Common-subexpression elimination** by hash-consing: every distinct
//!    subexpression of all the outputs of one function becomes one node of a
//!    DAG, with the operands of sums and products sorted so that equal
//!    subexpressions written in different orders are shared.
//!
//! [`tree_count`] counts the operations of the expressions as derived (no
//! sharing); [`Program::count`] counts the DAG that is emitted.

use std::collections::{BTreeMap, HashMap};

use crate::ir::{Call, Expr, Leaf, OpCount};
use crate::rational::Rational;

/// Index of a node in a [`Program`].
pub type Id = usize;

/// A node of the shared expression DAG.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Node {
    /// Exact constant.
    Num(Rational),
    /// pi.
    Pi,
    /// Input.
    Leaf(Leaf),
    /// Sum; `true` marks a subtracted term.
    Sum(Vec<(bool, Id)>),
    /// `coef * product(factors)`, `coef` positive or negative.
    Product(Rational, Vec<Id>),
    /// Integer power.
    Pow(Id, i32),
    /// Real power.
    PowF(Id, Id),
    /// Elementary function.
    Call(Call, Id),
}

/// Straight-line code: nodes in topological order and the output nodes.
#[derive(Debug, Clone, Default)]
pub struct Program {
    /// Nodes; operands always precede their users.
    pub nodes: Vec<Node>,
    /// One node per output expression.
    pub outputs: Vec<Id>,
    index: HashMap<Node, Id>,
    /// The node of each intermediate (`Leaf::Tmp`) lowered so far.
    tmp: HashMap<usize, Id>,
    /// Nodes of intermediates and chained outputs: used as a whole by their
    /// readers, never flattened into a reader's sum or product (which would
    /// recompute their operands in every reader).
    pinned: std::collections::HashSet<Id>,
    /// Whether `Leaf::Const(k)` reads output `k` (a chain of constants, each
    /// computed from earlier ones: `Constants::new` of a recursive model).
    chained: bool,
}

/// The intermediates (`Leaf::Tmp`) that `exprs` read, directly or through other intermediates.
pub fn reachable(defs: &[Expr], exprs: &[Expr]) -> Vec<bool> {
    fn mark(e: &Expr, out: &mut Vec<usize>) {
        match e {
            Expr::Num(_) | Expr::Pi => {}
            Expr::Leaf(Leaf::Tmp(j)) => out.push(*j),
            Expr::Leaf(_) => {}
            Expr::Add(v) | Expr::Mul(v) => v.iter().for_each(|x| mark(x, out)),
            Expr::Pow(b, _) | Expr::Call(_, b) => mark(b, out),
            Expr::PowF(b, x) => {
                mark(b, out);
                mark(x, out);
            }
        }
    }
    let mut used = vec![false; defs.len()];
    let mut stack = Vec::new();
    exprs.iter().for_each(|e| mark(e, &mut stack));
    while let Some(j) = stack.pop() {
        if !used[j] {
            used[j] = true;
            mark(&defs[j], &mut stack);
        }
    }
    used
}

impl Program {
    /// Builds the factored, shared program of a list of expressions.
    pub fn build(exprs: &[Expr]) -> Program {
        Program::build_with(&[], exprs)
    }

    /// Builds the program of `exprs` reading the intermediates `defs`
    /// (`Leaf::Tmp(i)` is `defs[i]`; only those the outputs reach are lowered).
    pub fn build_with(defs: &[Expr], exprs: &[Expr]) -> Program {
        let mut p = Program::default();
        let used = reachable(defs, exprs);
        for (i, d) in defs.iter().enumerate() {
            if used[i] {
                let id = p.lower(&factor(d));
                p.tmp.insert(i, id);
                p.pinned.insert(id);
            }
        }
        for e in exprs {
            let factored = factor(e);
            let id = p.lower(&factored);
            p.outputs.push(id);
        }
        p
    }

    /// Builds a chain of constants: `Leaf::Const(k)` in `exprs[i]` (`k < i`)
    /// reads output `k`.
    pub fn build_chained(exprs: &[Expr]) -> Program {
        let mut p = Program { chained: true, ..Program::default() };
        for e in exprs {
            let id = p.lower(&factor(e));
            p.outputs.push(id);
            p.pinned.insert(id);
        }
        p
    }

    /// The node of each intermediate the program lowered (`Leaf::Tmp(i)` -> node), for naming
    /// the emitted statements after them.
    pub fn intermediates(&self) -> &HashMap<usize, Id> {
        &self.tmp
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = self.nodes.len();
        self.nodes.push(node.clone());
        self.index.insert(node, id);
        id
    }

    fn lower(&mut self, e: &Expr) -> Id {
        match e {
            Expr::Num(q) => self.intern(Node::Num(*q)),
            Expr::Pi => self.intern(Node::Pi),
            Expr::Leaf(Leaf::Tmp(j)) => *self.tmp.get(j).expect("intermediates are lowered before their readers"),
            Expr::Leaf(Leaf::Const(k)) if self.chained => self.outputs[*k],
            Expr::Leaf(l) => self.intern(Node::Leaf(*l)),
            Expr::Pow(b, n) => {
                let b = self.lower(b);
                match n {
                    0 => self.intern(Node::Num(Rational::ONE)),
                    1 => b,
                    _ => self.intern(Node::Pow(b, *n)),
                }
            }
            Expr::PowF(b, x) => {
                let (b, x) = (self.lower(b), self.lower(x));
                self.intern(Node::PowF(b, x))
            }
            Expr::Call(c, a) => {
                let a = self.lower(a);
                self.intern(Node::Call(*c, a))
            }
            Expr::Mul(fs) => {
                let mut coef = Rational::ONE;
                let mut ids = Vec::new();
                for f in fs {
                    match f {
                        Expr::Num(q) => coef = coef * *q,
                        other => {
                            let id = self.lower(other);
                            match &self.nodes[id] {
                                Node::Num(q) => coef = coef * *q,
                                Node::Product(c, inner) if !self.pinned.contains(&id) => {
                                    coef = coef * *c;
                                    ids.extend(inner.iter().copied());
                                }
                                _ => ids.push(id),
                            }
                        }
                    }
                }
                if coef.is_zero() {
                    return self.intern(Node::Num(Rational::ZERO));
                }
                ids.sort_unstable();
                match (ids.len(), coef == Rational::ONE) {
                    (0, _) => self.intern(Node::Num(coef)),
                    (1, true) => ids[0],
                    _ => self.intern(Node::Product(coef, ids)),
                }
            }
            Expr::Add(ts) => {
                let mut terms = Vec::new();
                let mut constant = Rational::ZERO;
                for t in ts {
                    let id = self.lower(t);
                    let pinned = self.pinned.contains(&id);
                    match self.nodes[id].clone() {
                        Node::Num(q) => constant = constant + q,
                        Node::Product(c, fs) if c < Rational::ZERO && !pinned => {
                            let pos = if c == -Rational::ONE && fs.len() == 1 { fs[0] } else { self.intern(Node::Product(-c, fs)) };
                            terms.push((true, pos));
                        }
                        Node::Sum(inner) if !pinned => terms.extend(inner),
                        _ => terms.push((false, id)),
                    }
                }
                if !constant.is_zero() {
                    let neg = constant < Rational::ZERO;
                    let c = self.intern(Node::Num(if neg { -constant } else { constant }));
                    terms.push((neg, c));
                }
                terms.sort_unstable_by_key(|(neg, id)| (*id, *neg));
                match terms.len() {
                    0 => self.intern(Node::Num(Rational::ZERO)),
                    1 if !terms[0].0 => terms[0].1,
                    _ => self.intern(Node::Sum(terms)),
                }
            }
        }
    }

    /// Number of uses of every node reachable from the outputs (outputs count as uses).
    pub fn uses(&self) -> Vec<usize> {
        let mut uses = vec![0usize; self.nodes.len()];
        let mut reachable = vec![false; self.nodes.len()];
        for &o in &self.outputs {
            reachable[o] = true;
            uses[o] += 1;
        }
        for id in (0..self.nodes.len()).rev() {
            if !reachable[id] {
                continue;
            }
            for c in self.operands(id) {
                uses[c] += 1;
                reachable[c] = true;
            }
        }
        uses
    }

    /// Operands of a node.
    pub fn operands(&self, id: Id) -> Vec<Id> {
        match &self.nodes[id] {
            Node::Num(_) | Node::Pi | Node::Leaf(_) => vec![],
            Node::Sum(ts) => ts.iter().map(|(_, c)| *c).collect(),
            Node::Product(_, fs) => fs.clone(),
            Node::Pow(b, _) | Node::Call(_, b) => vec![*b],
            Node::PowF(b, x) => vec![*b, *x],
        }
    }

    /// Whether both `sin(x)` and `cos(x)` are used, so one `sin_cos` call serves both.
    pub fn sin_cos_pairs(&self, uses: &[usize]) -> BTreeMap<Id, (Id, Id)> {
        let mut sin = HashMap::new();
        let mut cos = HashMap::new();
        for (id, n) in self.nodes.iter().enumerate() {
            if uses[id] == 0 {
                continue;
            }
            match n {
                Node::Call(Call::Sin, a) => {
                    sin.insert(*a, id);
                }
                Node::Call(Call::Cos, a) => {
                    cos.insert(*a, id);
                }
                _ => {}
            }
        }
        sin.into_iter().filter_map(|(a, s)| cos.get(&a).map(|&c| (a, (s, c)))).collect()
    }

    /// Operations of the emitted code (each node once; `sin_cos` pairs as one call).
    pub fn count(&self) -> OpCount {
        let uses = self.uses();
        let pairs = self.sin_cos_pairs(&uses);
        let mut c = OpCount::default();
        for (id, n) in self.nodes.iter().enumerate() {
            if uses[id] == 0 {
                continue;
            }
            match n {
                Node::Num(_) | Node::Pi | Node::Leaf(_) => {}
                Node::Sum(ts) => {
                    c.add += ts.len() - 1;
                    if ts.iter().all(|(neg, _)| *neg) {
                        c.mul += 1;
                    }
                }
                Node::Product(q, fs) => {
                    c.mul += fs.len().saturating_sub(1) + usize::from(*q != Rational::ONE && *q != -Rational::ONE) + usize::from(*q == -Rational::ONE);
                }
                Node::Pow(_, k) => count_pow(*k, &mut c),
                Node::PowF(..) => c.calls += 1,
                Node::Call(call, a) => {
                    let paired = pairs.get(a).is_some_and(|&(s, _)| s != id) && *call == Call::Cos;
                    if !paired {
                        c.calls += 1;
                    }
                }
            }
        }
        c
    }
}

fn count_pow(k: i32, c: &mut OpCount) {
    match k {
        2 | 3 => c.mul += (k - 1) as usize,
        -1 => c.div += 1,
        -2 => {
            c.mul += 1;
            c.div += 1;
        }
        _ => c.calls += 1,
    }
}

/// Operations of an expression tree as written (no sharing, no factoring).
pub fn tree_count(e: &Expr) -> OpCount {
    let mut c = OpCount::default();
    tree_count_into(e, &mut c);
    c
}

fn tree_count_into(e: &Expr, c: &mut OpCount) {
    match e {
        Expr::Num(_) | Expr::Pi | Expr::Leaf(_) => {}
        Expr::Add(ts) => {
            c.add += ts.len().saturating_sub(1);
            ts.iter().for_each(|t| tree_count_into(t, c));
        }
        Expr::Mul(fs) => {
            let numeric = fs.iter().filter(|f| matches!(f, Expr::Num(_))).count();
            let others = fs.len() - numeric;
            c.mul += others.saturating_sub(1) + usize::from(numeric > 0);
            fs.iter().for_each(|f| tree_count_into(f, c));
        }
        Expr::Pow(b, k) => {
            count_pow(*k, c);
            tree_count_into(b, c);
        }
        Expr::PowF(b, x) => {
            c.calls += 1;
            tree_count_into(b, c);
            tree_count_into(x, c);
        }
        Expr::Call(_, a) => {
            c.calls += 1;
            tree_count_into(a, c);
        }
    }
}

/// A term of a sum: coefficient times factors with positive integer exponents.
#[derive(Debug, Clone)]
struct Term {
    coef: Rational,
    factors: BTreeMap<Expr, i32>,
    /// Factors that cannot be split (negative powers etc.).
    other: Vec<Expr>,
}

fn to_term(e: &Expr) -> Term {
    let mut t = Term { coef: Rational::ONE, factors: BTreeMap::new(), other: Vec::new() };
    let push = |f: &Expr, t: &mut Term| match f {
        Expr::Num(q) => t.coef = t.coef * *q,
        Expr::Pow(b, k) if *k > 0 => *t.factors.entry(factor(b)).or_insert(0) += *k,
        Expr::Add(_) => t.other.push(factor(f)),
        Expr::Pow(b, k) => t.other.push(Expr::Pow(Box::new(factor(b)), *k)),
        other => *t.factors.entry(factor(other)).or_insert(0) += 1,
    };
    match e {
        Expr::Mul(fs) => fs.iter().for_each(|f| push(f, &mut t)),
        other => push(other, &mut t),
    }
    t
}

fn from_term(t: Term) -> Expr {
    let mut fs = Vec::new();
    if t.coef != Rational::ONE || (t.factors.is_empty() && t.other.is_empty()) {
        fs.push(Expr::Num(t.coef));
    }
    for (b, k) in t.factors {
        fs.push(if k == 1 { b } else { Expr::Pow(Box::new(b), k) });
    }
    fs.extend(t.other);
    if fs.len() == 1 { fs.pop().expect("one factor") } else { Expr::Mul(fs) }
}

/// Recursively factors every sum of `e` (greedy Horner scheme).
pub fn factor(e: &Expr) -> Expr {
    match e {
        Expr::Add(ts) => factor_terms(ts.iter().map(to_term).collect()),
        Expr::Mul(_) => from_term(to_term(e)),
        Expr::Pow(b, k) => Expr::Pow(Box::new(factor(b)), *k),
        Expr::PowF(b, x) => Expr::PowF(Box::new(factor(b)), Box::new(factor(x))),
        Expr::Call(c, a) => Expr::Call(*c, Box::new(factor(a))),
        other => other.clone(),
    }
}

fn factor_terms(terms: Vec<Term>) -> Expr {
    if terms.len() <= 1 {
        return terms.into_iter().next().map_or(Expr::zero(), from_term);
    }
    // The factor shared by most terms (ties broken by the expression order).
    let mut counts: BTreeMap<&Expr, usize> = BTreeMap::new();
    for t in &terms {
        for b in t.factors.keys() {
            *counts.entry(b).or_insert(0) += 1;
        }
    }
    let best = counts.iter().max_by(|a, b| a.1.cmp(b.1).then_with(|| b.0.cmp(a.0))).map(|(e, n)| ((*e).clone(), *n));
    match best {
        Some((b, n)) if n >= 2 => {
            let (mut with, without): (Vec<Term>, Vec<Term>) = terms.into_iter().partition(|t| t.factors.contains_key(&b));
            for t in &mut with {
                let k = t.factors.get_mut(&b).expect("has factor");
                *k -= 1;
                if *k == 0 {
                    t.factors.remove(&b);
                }
            }
            let inner = factor_terms(with);
            let head = Expr::Mul(vec![b, inner]);
            if without.is_empty() { head } else { Expr::Add(vec![head, factor_terms(without)]) }
        }
        _ => {
            // No shared factor: pull out a common numerical factor.
            let g = terms.iter().map(|t| t.coef).reduce(rational_gcd).unwrap_or(Rational::ONE);
            let neg = terms.iter().all(|t| t.coef < Rational::ZERO);
            let g = if neg { -g } else { g };
            if g == Rational::ONE || g.is_zero() {
                return Expr::Add(terms.into_iter().map(from_term).collect());
            }
            let inner = terms.into_iter().map(|mut t| {
                t.coef = t.coef / g;
                from_term(t)
            });
            Expr::Mul(vec![Expr::Num(g), Expr::Add(inner.collect())])
        }
    }
}

fn rational_gcd(a: Rational, b: Rational) -> Rational {
    fn igcd(mut a: i128, mut b: i128) -> i128 {
        a = a.abs();
        b = b.abs();
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    }
    let num = igcd(a.num(), b.num());
    let den = a.den() / igcd(a.den(), b.den()) * b.den();
    if num == 0 { Rational::ONE } else { Rational::new(num, den) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leaf(i: usize) -> Expr {
        Expr::Leaf(Leaf::Param(i))
    }

    #[test]
    fn factoring_and_sharing_preserve_value_and_save_operations() {
        // a*b*c + a*b*d + a*e + 2*a*b*c*d
        let (a, b, c, d, e) = (leaf(0), leaf(1), leaf(2), leaf(3), leaf(4));
        let expr = Expr::Add(vec![
            Expr::Mul(vec![a.clone(), b.clone(), c.clone()]),
            Expr::Mul(vec![a.clone(), b.clone(), d.clone()]),
            Expr::Mul(vec![a.clone(), e.clone()]),
            Expr::Mul(vec![Expr::Num(Rational::int(2)), a.clone(), b.clone(), c.clone(), d.clone()]),
        ]);
        let sin = Expr::Call(Call::Sin, Box::new(Expr::Add(vec![a.clone(), b.clone()])));
        let second = Expr::Mul(vec![sin.clone(), Expr::Call(Call::Cos, Box::new(Expr::Add(vec![b.clone(), a.clone()])))]);
        let exprs = vec![expr.clone(), second.clone(), Expr::Mul(vec![Expr::Num(Rational::int(-1)), sin])];
        let p = Program::build(&exprs);
        let before: OpCount = exprs.iter().map(tree_count).fold(OpCount::default(), |mut acc, c| {
            acc += c;
            acc
        });
        let after = p.count();
        assert!(after.arithmetic() < before.arithmetic(), "{after:?} vs {before:?}");
        assert_eq!(after.calls, 1, "sin and cos of the same argument share one sin_cos");
        let vals = [1.3, -0.7, 2.1, 0.4, -1.9];
        let leafv = |l: Leaf| match l {
            Leaf::Param(i) => vals[i],
            _ => 0.0,
        };
        for (e, &o) in exprs.iter().zip(&p.outputs) {
            let direct = crate::eval::eval::<f64>(e, &leafv);
            let via = eval_node(&p, o, &leafv);
            assert!((direct - via).abs() < 1e-12, "{direct} vs {via}");
        }
    }

    fn eval_node(p: &Program, id: Id, leaf: &impl Fn(Leaf) -> f64) -> f64 {
        match &p.nodes[id] {
            Node::Num(q) => q.to_f64(),
            Node::Pi => std::f64::consts::PI,
            Node::Leaf(l) => leaf(*l),
            Node::Sum(ts) => ts.iter().map(|(neg, c)| if *neg { -eval_node(p, *c, leaf) } else { eval_node(p, *c, leaf) }).sum(),
            Node::Product(q, fs) => q.to_f64() * fs.iter().map(|c| eval_node(p, *c, leaf)).product::<f64>(),
            Node::Pow(b, k) => eval_node(p, *b, leaf).powi(*k),
            Node::PowF(b, x) => eval_node(p, *b, leaf).powf(eval_node(p, *x, leaf)),
            Node::Call(c, a) => c.apply(eval_node(p, *a, leaf)),
        }
    }
}
