//! Symbolic derivation with the Symbolica computer-algebra system.
//!
//! This is the only module that touches Symbolica. Without a licence key
//! Symbolica runs as a restricted instance that allows one thread per user, so
//! every computer-algebra operation runs on a single dedicated worker thread
//! ([`run_on_worker`]); callers on any thread submit jobs and wait. Symbolica
//! values never leave that thread: a job returns the CAS-free IR of
//! [`crate::ir`].
//!
//! # Method
//!
//! 1. Positions `r_k(t, q)` are built from the description's expressions.
//! 2. Velocities by the chain rule, with the coordinates functions of time:
//!    `v = dr/dt + sum_i dr/dq_i q'_i`.
//! 3. `T = 1/2 sum m_k v_k.v_k`, `V = sum k_i/2 (q_i - rest_i)^2 + sum m_k g (-e_g . r_k)`,
//!    `D = sum c_i/2 q'_i^2`.
//! 4. Trigonometric normal form ([`TrigBasis`]): every `sin`/`cos` argument is a
//!    linear combination of monomials (`Omega*t`, `zeta`, `gamma`, ...). A basis
//!    of angles is chosen (time monomials first, then parameter-only angles,
//!    then the arguments themselves, shortest first); every trig function is
//!    expanded by the angle-addition formulas into sines and cosines of basis
//!    angles, the result is expanded, and `sin^2 = 1 - cos^2` is applied until
//!    no sine appears squared. The basis angles are linearly independent, so
//!    this form is unique: an expression that does not depend on time has no
//!    time monomial in its normal form. For a steadily rotating hub `T` and `V`
//!    come out free of `t`.
//! 5. Lagrange's equations `d/dt(dL/dq'_i) - dL/dq_i + dD/dq'_i = Q_i` in
//!    mass-matrix form: `M_ij = d^2 L / dq'_i dq'_j` and
//!    `F_i = dL/dq_i - sum_j (d^2 L/dq'_i dq_j) q'_j - d^2 L/dq'_i dt - dD/dq'_i`,
//!    so that `M q'' = F + Q`. `M` is never inverted symbolically.
//! 6. Jacobians `dF/dq`, `dF/dq'`, energies and the Jacobi integral
//!    `h = sum q'_i dL/dq'_i - L`; each result is brought to normal form.

use std::collections::{BTreeMap, HashMap};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc;
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

use symbolica::atom::{Atom, AtomCore, AtomView, Symbol};
use symbolica::coefficient::CoefficientView;
use symbolica::symbol;

use blade_schema::{Ast, Description, Func};

use crate::error::CodegenError;
use crate::ir::{Call, DerivedModel, Expr, Leaf};
use crate::mechanics::Mechanics;
use crate::rational::Rational;

type Job = Box<dyn FnOnce() + Send>;

/// Runs `f` on the single Symbolica worker thread and waits for its result.
///
/// Jobs from all threads are serialised. A panic inside `f` is caught and
/// reported as `None`; the worker survives it.
pub fn run_on_worker<R: Send + 'static>(f: impl FnOnce() -> R + Send + 'static) -> Option<R> {
    static WORKER: OnceLock<Mutex<mpsc::Sender<Job>>> = OnceLock::new();
    let sender = WORKER.get_or_init(|| {
        let (tx, rx) = mpsc::channel::<Job>();
        std::thread::Builder::new()
            .name("symbolica".into())
            .spawn(move || {
                for job in rx {
                    let _ = catch_unwind(AssertUnwindSafe(job));
                }
            })
            .expect("spawn the derivation thread");
        Mutex::new(tx)
    });
    let (tx, rx) = mpsc::channel();
    let job: Job = Box::new(move || {
        let _ = tx.send(f());
    });
    sender.lock().ok()?.send(job).ok()?;
    rx.recv().ok()
}

/// Derives the closed form of a description (Lagrange's equations of its points or of its chain
/// in compound angles). Runs on the caller's thread: call it through [`run_on_worker`].
pub(crate) fn derive_closed(desc: &Description) -> Result<DerivedModel, CodegenError> {
    let mech = Mechanics::of(desc);
    let names = closed_form_names(desc, &mech);
    Deriver::new(desc, &names).and_then(|d| d.run(desc, &mech))
}

/// The closed form's variables: a chain's compound angles, else the coordinates.
fn closed_form_names(desc: &Description, mech: &Mechanics) -> Vec<String> {
    match &mech.compound {
        Some(c) => c.names.clone(),
        None => desc.coordinates.iter().map(|c| c.name.clone()).collect(),
    }
}

/// Symbols of one model.
pub(crate) struct Syms {
    pub(crate) t: Symbol,
    pub(crate) q: Vec<Symbol>,
    pub(crate) qd: Vec<Symbol>,
    by_name: HashMap<String, Symbol>,
    leaves: HashMap<Symbol, Leaf>,
}

/// The symbols of a model and the conversions between descriptions, Symbolica and the IR.
pub(crate) struct Deriver {
    pub(crate) model: String,
    pub(crate) syms: Syms,
}

impl Deriver {
    /// Symbols for `t`, the parameters and the variables `coordinate_names` (with rates).
    pub(crate) fn new(desc: &Description, coordinate_names: &[String]) -> Result<Self, CodegenError> {
        let t = symbol!("t");
        let mut by_name = HashMap::new();
        let mut leaves = HashMap::new();
        leaves.insert(t, Leaf::Time);
        by_name.insert("t".to_owned(), t);
        let mut q = Vec::new();
        let mut qd = Vec::new();
        for (i, name) in coordinate_names.iter().enumerate() {
            let s = symbol!(format!("{name}"));
            let sd = symbol!(format!("{name}__d"));
            by_name.insert(name.clone(), s);
            leaves.insert(s, Leaf::Q(i));
            leaves.insert(sd, Leaf::Qd(i));
            q.push(s);
            qd.push(sd);
        }
        for (i, p) in desc.parameters.iter().enumerate() {
            let s = symbol!(format!("{}", p.name));
            by_name.insert(p.name.clone(), s);
            leaves.insert(s, Leaf::Param(i));
        }
        Ok(Deriver { model: desc.name.clone(), syms: Syms { t, q, qd, by_name, leaves } })
    }

    /// Coordinate `q_i` in the derivation's variables: `phi_i - phi_previous - offset_i`
    /// for chains, `q_i` otherwise.
    fn coordinate(&self, mech: &Mechanics, i: usize) -> Result<Atom, CodegenError> {
        let mut q = Atom::var(self.syms.q[i]);
        if let Some(c) = &mech.compound {
            if let Some(j) = c.previous[i] {
                q -= Atom::var(self.syms.q[j]);
            }
            if let Some(o) = &c.offsets[i] {
                q -= self.atom(o)?;
            }
        }
        Ok(q)
    }

    /// Rate `q'_i` in the derivation's variables.
    fn coordinate_rate(&self, mech: &Mechanics, i: usize) -> Atom {
        let mut qd = Atom::var(self.syms.qd[i]);
        if let Some(j) = mech.compound.as_ref().and_then(|c| c.previous[i]) {
            qd -= Atom::var(self.syms.qd[j]);
        }
        qd
    }

    pub(crate) fn unsupported(&self, expr: impl std::fmt::Display, reason: impl Into<String>) -> CodegenError {
        CodegenError::UnsupportedExpression { model: self.model.clone(), expr: expr.to_string(), reason: reason.into() }
    }

    pub(crate) fn atom(&self, ast: &Ast) -> Result<Atom, CodegenError> {
        Ok(match ast {
            Ast::Num(v) => {
                let q = Rational::from_f64(*v).ok_or_else(|| self.unsupported(v, "the number has too many digits to be exact"))?;
                rational_atom(q)
            }
            Ast::Pi => Atom::var(Symbol::PI),
            Ast::Sym { name, .. } => {
                let s = self.syms.by_name.get(name).ok_or_else(|| self.unsupported(name, "unknown symbol"))?;
                Atom::var(*s)
            }
            Ast::Neg(a) => -self.atom(a)?,
            Ast::Add(a, b) => self.atom(a)? + self.atom(b)?,
            Ast::Sub(a, b) => self.atom(a)? - self.atom(b)?,
            Ast::Mul(a, b) => self.atom(a)? * self.atom(b)?,
            Ast::Div(a, b) => self.atom(a)? / self.atom(b)?,
            Ast::Pow(a, b) => self.atom(a)?.pow(&self.atom(b)?),
            Ast::Call(f, a) => {
                let x = self.atom(a)?;
                match f {
                    Func::Sin => x.sin(),
                    Func::Cos => x.cos(),
                    Func::Tan => x.sin() / x.cos(),
                    Func::Exp => x.exp(),
                    Func::Log => x.log(),
                    Func::Sqrt => x.sqrt(),
                }
            }
        })
    }

    /// Total time derivative with `q'` as the rates of `q` (no `q''` appears: the
    /// expressions differentiated here never contain `q'`).
    fn time_derivative(&self, e: &Atom) -> Atom {
        let mut terms = vec![e.derivative(self.syms.t)];
        for (q, qd) in self.syms.q.iter().zip(&self.syms.qd) {
            terms.push(e.derivative(*q) * Atom::var(*qd));
        }
        Atom::add_many(terms.iter())
    }

    fn run(&self, desc: &Description, mech: &Mechanics) -> Result<DerivedModel, CodegenError> {
        let start = Instant::now();
        let n = desc.coordinates.len();
        let positions: Vec<[Atom; 3]> = mech
            .points
            .iter()
            .map(|p| Ok([self.atom(&p.position[0])?, self.atom(&p.position[1])?, self.atom(&p.position[2])?]))
            .collect::<Result<_, CodegenError>>()?;
        let basis = TrigBasis::from_expressions(self, positions.iter().flatten())?;

        // Kinetic and potential energy.
        let half = rational_atom(Rational::new(1, 2));
        let mut t_terms = Vec::new();
        let mut v_terms = Vec::new();
        for m in &mech.masses {
            let mass = self.atom(&m.mass)?;
            let r = &positions[m.point];
            let v: Vec<Atom> = r.iter().map(|c| self.time_derivative(c)).collect();
            let v2 = Atom::add_many(v.iter().map(|c| c * c));
            t_terms.push(&half * &mass * v2);
            if let Some(g) = &mech.gravity {
                let acc = self.atom(&g.acceleration)?;
                let mut height = Vec::new();
                for (k, d) in g.direction.iter().enumerate() {
                    if *d != 0.0 {
                        let d = Rational::from_f64(-*d).ok_or_else(|| self.unsupported(d, "gravity direction component"))?;
                        height.push(rational_atom(d) * &r[k]);
                    }
                }
                v_terms.push(&mass * &acc * Atom::add_many(height.iter()));
            }
        }
        for s in &mech.springs {
            let k = self.atom(&s.stiffness)?;
            let mut stretch = self.coordinate(mech, s.coordinate)?;
            if let Some(rest) = &s.rest {
                stretch -= self.atom(rest)?;
            }
            v_terms.push(&half * &k * &stretch * &stretch);
        }
        let mut d_terms = Vec::new();
        for d in &mech.dampers {
            let c = self.atom(&d.coefficient)?;
            let qd = self.coordinate_rate(mech, d.coordinate);
            d_terms.push(&half * &c * &qd * &qd);
        }
        let kinetic = basis.normal_form(self, &Atom::add_many(t_terms.iter()))?;
        let potential = basis.normal_form(self, &Atom::add_many(v_terms.iter()))?;
        let dissipation = Atom::add_many(d_terms.iter());
        let lagrangian = &kinetic - &potential;

        // Lagrange's equations in mass-matrix form.
        let momenta: Vec<Atom> = self.syms.qd.iter().map(|qd| lagrangian.derivative(*qd)).collect();
        let mut mass_matrix = vec![Atom::new(); n * n];
        let mut forces = Vec::with_capacity(n);
        for i in 0..n {
            for j in 0..n {
                mass_matrix[i + n * j] = basis.normal_form(self, &momenta[i].derivative(self.syms.qd[j]))?;
            }
            let rate = self.time_derivative(&momenta[i]);
            let f = lagrangian.derivative(self.syms.q[i]) - rate - dissipation.derivative(self.syms.qd[i]);
            forces.push(basis.normal_form(self, &f)?);
        }
        for i in 0..n {
            if mass_matrix[i + n * i].is_zero() {
                return Err(CodegenError::SingularMassMatrix { model: self.model.clone(), coordinate: desc.coordinates[i].name.clone() });
            }
        }
        let mut jacobian_q = vec![Atom::new(); n * n];
        let mut jacobian_qd = vec![Atom::new(); n * n];
        for i in 0..n {
            for j in 0..n {
                jacobian_q[i + n * j] = basis.normal_form(self, &forces[i].derivative(self.syms.q[j]))?;
                jacobian_qd[i + n * j] = basis.normal_form(self, &forces[i].derivative(self.syms.qd[j]))?;
            }
        }
        let jacobi = Atom::add_many(momenta.iter().zip(&self.syms.qd).map(|(p, qd)| p * Atom::var(*qd))) - &lagrangian;
        let jacobi = basis.normal_form(self, &jacobi)?;

        let to_ir = |v: &[Atom]| -> Result<Vec<Expr>, CodegenError> { v.iter().map(|a| self.ir(a.as_view())).collect() };
        let mass_matrix = to_ir(&mass_matrix)?;
        let forces = to_ir(&forces)?;
        let jacobian_q = to_ir(&jacobian_q)?;
        let jacobian_qd = to_ir(&jacobian_qd)?;
        let energies = [self.ir(kinetic.as_view())?, self.ir(potential.as_view())?, self.ir(jacobi.as_view())?];
        let time_dependent = [&mass_matrix, &forces, &jacobian_q, &jacobian_qd]
            .iter()
            .any(|v| v.iter().any(|e| e.mentions(Leaf::Time)));
        Ok(DerivedModel {
            header: crate::ir::Header::of(desc),
            mass_matrix,
            forces,
            form: crate::ir::Form::Closed { jacobian_q, jacobian_qd, energies },
            compound: match &mech.compound {
                None => None,
                Some(c) => Some(crate::ir::Compound {
                    names: c.names.clone(),
                    previous: c.previous.clone(),
                    offsets: c.offsets.iter().map(|o| o.as_ref().map(|o| self.atom(o).and_then(|a| self.ir(a.as_view()))).transpose()).collect::<Result<_, _>>()?,
                }),
            },
            time_dependent,
            derivation_seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// Converts a Symbolica expression to the IR.
    pub(crate) fn ir(&self, v: AtomView<'_>) -> Result<Expr, CodegenError> {
        Ok(match v {
            AtomView::Num(n) => Expr::Num(self.rational(n.get_coeff_view(), v)?),
            AtomView::Var(s) => {
                let sym = s.get_symbol();
                if sym == Symbol::PI {
                    Expr::Pi
                } else {
                    Expr::Leaf(*self.syms.leaves.get(&sym).ok_or_else(|| self.unsupported(v, "unknown symbol"))?)
                }
            }
            // Symbolica orders terms by internal symbol ids, which depend on the order
            // in which symbols were first created in the process; sort by the IR's own
            // order so the output does not depend on what was derived before.
            AtomView::Add(a) => {
                let mut terms = a.iter().map(|c| self.ir(c)).collect::<Result<Vec<_>, _>>()?;
                terms.sort();
                Expr::Add(terms)
            }
            AtomView::Mul(m) => {
                let mut factors = m.iter().map(|c| self.ir(c)).collect::<Result<Vec<_>, _>>()?;
                factors.sort();
                Expr::Mul(factors)
            }
            AtomView::Pow(p) => {
                let (b, e) = p.get_base_exp();
                let base = self.ir(b)?;
                match self.ir(e)? {
                    Expr::Num(q) if q.is_integer() && q.num().abs() <= i32::MAX as i128 => Expr::Pow(Box::new(base), q.num() as i32),
                    exp => Expr::PowF(Box::new(base), Box::new(exp)),
                }
            }
            AtomView::Fun(f) => {
                let call = match f.get_symbol() {
                    s if s == Symbol::SIN => Call::Sin,
                    s if s == Symbol::COS => Call::Cos,
                    s if s == Symbol::EXP => Call::Exp,
                    s if s == Symbol::LOG => Call::Ln,
                    s if s == Symbol::SQRT => Call::Sqrt,
                    _ => return Err(self.unsupported(v, "unknown function")),
                };
                if f.get_nargs() != 1 {
                    return Err(self.unsupported(v, "functions take one argument"));
                }
                Expr::Call(call, Box::new(self.ir(f.get(0))?))
            }
        })
    }

    fn rational(&self, c: CoefficientView<'_>, v: AtomView<'_>) -> Result<Rational, CodegenError> {
        match c {
            CoefficientView::Natural(n, d, 0, _) => Ok(Rational::new(n.into(), d.into())),
            _ => Err(self.unsupported(v, "only exact real rational numbers are supported")),
        }
    }
}

pub(crate) fn rational_atom(q: Rational) -> Atom {
    let (n, d) = (q.num(), q.den());
    match (i64::try_from(n), i64::try_from(d)) {
        (Ok(n), Ok(1)) => Atom::num(n),
        (Ok(n), Ok(d)) => Atom::num((n, d)),
        _ => Atom::num(n as f64 / d as f64),
    }
}

/// A linear combination of monomials with rational coefficients, keyed by the
/// monomial's canonical string (deterministic order).
type Linear = BTreeMap<String, Rational>;

/// The angle basis of a model's trigonometric normal form (see the module docs).
pub(crate) struct TrigBasis {
    /// Monomial atoms by key.
    monomials: BTreeMap<String, Atom>,
    /// `sin` and `cos` of each basis angle.
    sin_cos: Vec<(Atom, Atom)>,
    /// The basis in echelon form, for expressing angles.
    lattice: Lattice,
    /// Expansions already computed, by the argument's canonical string.
    cache: std::cell::RefCell<HashMap<String, (Atom, Atom)>>,
}

impl TrigBasis {
    /// Chooses the basis from every trig argument found in `exprs`.
    pub(crate) fn from_expressions<'a>(d: &Deriver, exprs: impl Iterator<Item = &'a Atom>) -> Result<Self, CodegenError> {
        let mut monomials = BTreeMap::new();
        let mut args: Vec<Linear> = Vec::new();
        for e in exprs {
            let mut found = Vec::new();
            collect_trig_args(e.as_view(), &mut found);
            for a in found {
                let lin = linear_form(d, &a, &mut monomials)?;
                if !args.contains(&lin) {
                    args.push(lin);
                }
            }
        }
        let has = |key: &str, syms: &[Symbol]| syms.iter().any(|s| monomials[key].contains_symbol(*s));
        // Candidate angles in order of preference.
        let mut candidates: Vec<(u8, usize, Linear)> = Vec::new();
        for a in &args {
            let (time, rest): (Linear, Linear) = a.iter().map(|(k, q)| (k.clone(), *q)).partition(|(k, _)| has(k, &[d.syms.t]));
            for (k, _) in time {
                candidates.push((0, 1, Linear::from([(k, Rational::ONE)])));
            }
            for (k, _) in rest.iter().filter(|(k, _)| !has(k, &d.syms.q)) {
                candidates.push((1, 1, Linear::from([(k.clone(), Rational::ONE)])));
            }
            if !rest.is_empty() {
                candidates.push((2, rest.len(), normalise_sign(d, &monomials, rest)));
            }
        }
        // Preference order; ties broken by the canonical text, not by discovery order
        // (which follows Symbolica's internal term order).
        candidates.sort_by(|a, b| (a.0, a.1, &a.2).cmp(&(b.0, b.1, &b.2)));
        let mut lattice = Lattice::default();
        let mut basis = Vec::new();
        for (_, _, c) in candidates {
            if lattice.insert(&c) {
                basis.push(c);
            }
        }
        let sin_cos = basis
            .iter()
            .map(|b| {
                let angle = Atom::add_many(b.iter().map(|(k, q)| rational_atom(*q) * &monomials[k]).collect::<Vec<_>>().iter());
                (angle.sin(), angle.cos())
            })
            .collect();
        let tb = TrigBasis { monomials, sin_cos, lattice, cache: Default::default() };
        // Every argument must be an integer combination of the basis.
        for a in &args {
            tb.coordinates(d, a)?;
        }
        Ok(tb)
    }

    /// Integer coordinates of an angle in the basis.
    fn coordinates(&self, d: &Deriver, angle: &Linear) -> Result<Vec<i64>, CodegenError> {
        let lattice = &self.lattice;
        let describe = || angle.iter().map(|(k, q)| format!("{q}*{k}")).collect::<Vec<_>>().join(" + ");
        let combo = lattice
            .express(angle)
            .ok_or_else(|| d.unsupported(describe(), "trigonometric argument outside the angle basis"))?;
        combo
            .iter()
            .map(|q| {
                if q.is_integer() {
                    i64::try_from(q.num()).map_err(|_| d.unsupported(describe(), "multiple angle too large"))
                } else {
                    Err(d.unsupported(describe(), "a trigonometric argument is a fractional multiple of the other angles"))
                }
            })
            .collect()
    }

    /// sin and cos of `sum_k n_k b_k` as polynomials in the basis sines and cosines.
    fn expand_angle(&self, coords: &[i64]) -> (Atom, Atom) {
        let mut s = Atom::num(0);
        let mut c = Atom::num(1);
        for (k, &n) in coords.iter().enumerate() {
            if n == 0 {
                continue;
            }
            let (sb, cb) = &self.sin_cos[k];
            // Multiple angle by repeated addition.
            let (mut sn, mut cn) = (sb.clone(), cb.clone());
            for _ in 1..n.unsigned_abs() {
                let s2 = &sn * cb + &cn * sb;
                let c2 = &cn * cb - &sn * sb;
                (sn, cn) = (s2, c2);
            }
            if n < 0 {
                sn = -sn;
            }
            let s2 = &s * &cn + &c * &sn;
            let c2 = &c * &cn - &s * &sn;
            (s, c) = (s2, c2);
        }
        (s, c)
    }

    /// The unique trigonometric normal form of `e` (see the module docs).
    pub(crate) fn normal_form(&self, d: &Deriver, e: &Atom) -> Result<Atom, CodegenError> {
        let mut monomials = self.monomials.clone();
        let mut failure = None;
        let replaced = rebuild(e.as_view(), &mut |f| {
            let sym = f.get_symbol();
            if (sym != Symbol::SIN && sym != Symbol::COS) || failure.is_some() {
                return None;
            }
            let arg = f.get(0).to_owned();
            let key = arg.to_canonical_string();
            if let Some((s, c)) = self.cache.borrow().get(&key) {
                return Some(if sym == Symbol::SIN { s.clone() } else { c.clone() });
            }
            let expanded = linear_form(d, &arg, &mut monomials).and_then(|lin| self.coordinates(d, &lin));
            match expanded {
                Ok(coords) => {
                    let (s, c) = self.expand_angle(&coords);
                    let out = if sym == Symbol::SIN { s.clone() } else { c.clone() };
                    self.cache.borrow_mut().insert(key, (s, c));
                    Some(out)
                }
                Err(err) => {
                    failure = Some(err);
                    None
                }
            }
        });
        if let Some(err) = failure {
            return Err(err);
        }
        let expanded = replaced.expand();
        let reduced = rebuild_pow(expanded.as_view());
        Ok(reduced.expand())
    }
}

/// Makes the majority of coefficients positive (ties: the first coordinate term).
fn normalise_sign(d: &Deriver, monomials: &BTreeMap<String, Atom>, lin: Linear) -> Linear {
    let pos = lin.values().filter(|q| **q > Rational::ZERO).count();
    let neg = lin.len() - pos;
    let first_coordinate_negative = lin
        .iter()
        .find(|(k, _)| d.syms.q.iter().any(|s| monomials[*k].contains_symbol(*s)))
        .is_some_and(|(_, q)| *q < Rational::ZERO);
    if neg > pos || (neg == pos && first_coordinate_negative) {
        lin.into_iter().map(|(k, q)| (k, -q)).collect()
    } else {
        lin
    }
}

/// Arguments of every `sin`/`cos` in `v`.
fn collect_trig_args(v: AtomView<'_>, out: &mut Vec<Atom>) {
    match v {
        AtomView::Num(_) | AtomView::Var(_) => {}
        AtomView::Fun(f) => {
            let sym = f.get_symbol();
            if (sym == Symbol::SIN || sym == Symbol::COS) && f.get_nargs() == 1 {
                out.push(f.get(0).to_owned());
            }
            for a in f.iter() {
                collect_trig_args(a, out);
            }
        }
        AtomView::Add(a) => a.iter().for_each(|c| collect_trig_args(c, out)),
        AtomView::Mul(m) => m.iter().for_each(|c| collect_trig_args(c, out)),
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            collect_trig_args(b, out);
            collect_trig_args(e, out);
        }
    }
}

/// Writes an angle as `sum q_k m_k` over monomials `m_k`.
fn linear_form(d: &Deriver, arg: &Atom, monomials: &mut BTreeMap<String, Atom>) -> Result<Linear, CodegenError> {
    let expanded = arg.expand();
    let mut lin = Linear::new();
    let mut push = |coef: Rational, mono: Atom, lin: &mut Linear| {
        let key = mono.to_canonical_string();
        monomials.entry(key.clone()).or_insert(mono);
        let entry = lin.entry(key.clone()).or_insert(Rational::ZERO);
        *entry = *entry + coef;
        if entry.is_zero() {
            lin.remove(&key);
        }
    };
    let terms: Vec<AtomView<'_>> = match expanded.as_view() {
        AtomView::Add(a) => a.iter().collect(),
        other => vec![other],
    };
    for term in terms {
        match term {
            AtomView::Num(n) => push(d.rational(n.get_coeff_view(), term)?, Atom::num(1), &mut lin),
            AtomView::Mul(m) => {
                let mut coef = Rational::ONE;
                let mut factors = Vec::new();
                for f in m.iter() {
                    match f {
                        AtomView::Num(n) => coef = coef * d.rational(n.get_coeff_view(), f)?,
                        other => factors.push(other.to_owned()),
                    }
                }
                push(coef, Atom::mul_many(factors.iter()), &mut lin);
            }
            other => push(Rational::ONE, other.to_owned(), &mut lin),
        }
    }
    for key in lin.keys() {
        let m = &monomials[key];
        let coordinate_factor = d.syms.q.iter().chain(&d.syms.qd).any(|s| m.contains_symbol(*s));
        if coordinate_factor && !d.syms.q.iter().any(|s| m == &Atom::var(*s)) {
            return Err(d.unsupported(arg, "trigonometric arguments must be linear in the coordinates"));
        }
    }
    Ok(lin)
}

/// Rebuilds an expression bottom-up, letting `f` replace function calls.
fn rebuild(v: AtomView<'_>, f: &mut impl FnMut(symbolica::atom::representation::FunView<'_>) -> Option<Atom>) -> Atom {
    match v {
        AtomView::Num(_) | AtomView::Var(_) => v.to_owned(),
        AtomView::Add(a) => {
            let parts: Vec<Atom> = a.iter().map(|c| rebuild(c, f)).collect();
            Atom::add_many(parts.iter())
        }
        AtomView::Mul(m) => {
            let parts: Vec<Atom> = m.iter().map(|c| rebuild(c, f)).collect();
            Atom::mul_many(parts.iter())
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            rebuild(b, f).pow(rebuild(e, f))
        }
        AtomView::Fun(fun) => {
            if let Some(r) = f(fun) {
                return r;
            }
            let args: Vec<Atom> = fun.iter().map(|c| rebuild(c, f)).collect();
            fun.get_symbol().call_args(args.iter())
        }
    }
}

/// Replaces `sin(x)^n`, `n >= 2`, by `sin(x)^(n mod 2) (1 - cos(x)^2)^(n div 2)`.
fn rebuild_pow(v: AtomView<'_>) -> Atom {
    match v {
        AtomView::Num(_) | AtomView::Var(_) | AtomView::Fun(_) => v.to_owned(),
        AtomView::Add(a) => {
            let parts: Vec<Atom> = a.iter().map(rebuild_pow).collect();
            Atom::add_many(parts.iter())
        }
        AtomView::Mul(m) => {
            let parts: Vec<Atom> = m.iter().map(rebuild_pow).collect();
            Atom::mul_many(parts.iter())
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            if let (AtomView::Fun(f), AtomView::Num(n)) = (b, e)
                && f.get_symbol() == Symbol::SIN
                && let CoefficientView::Natural(k, 1, 0, _) = n.get_coeff_view()
                && k >= 2
            {
                let cos = f.get(0).to_owned().cos();
                let one_minus = Atom::num(1) - &cos * &cos;
                let rest = one_minus.pow(Atom::num(k / 2));
                return if k % 2 == 1 { b.to_owned() * rest } else { rest };
            }
            rebuild_pow(b).pow(rebuild_pow(e))
        }
    }
}

/// Incremental Gaussian elimination over the rationals on sparse vectors.
#[derive(Default)]
struct Lattice {
    /// Echelon rows: (pivot key, row, combination of inserted vectors giving the row).
    rows: Vec<(String, Linear, Vec<Rational>)>,
    inserted: usize,
}

impl Lattice {
    fn reduce(&self, v: &Linear) -> (Linear, Vec<Rational>) {
        let mut r = v.clone();
        let mut combo = vec![Rational::ZERO; self.inserted];
        for (pivot, row, rc) in &self.rows {
            let Some(&f) = r.get(pivot) else { continue };
            let p = row[pivot];
            let factor = f / p;
            for (k, q) in row {
                let e = r.entry(k.clone()).or_insert(Rational::ZERO);
                *e = *e - factor * *q;
                if e.is_zero() {
                    r.remove(k);
                }
            }
            for (c, x) in combo.iter_mut().zip(rc) {
                *c = *c + factor * *x;
            }
        }
        (r, combo)
    }

    /// Adds `v` if it is independent of the vectors so far.
    fn insert(&mut self, v: &Linear) -> bool {
        let (residual, combo) = self.reduce(v);
        let Some(pivot) = residual.keys().next().cloned() else { return false };
        // residual = v - sum combo_k b_k.
        let mut rc: Vec<Rational> = combo.iter().map(|q| -*q).collect();
        rc.push(Rational::ONE);
        for (_, _, old) in &mut self.rows {
            old.push(Rational::ZERO);
        }
        self.inserted += 1;
        self.rows.push((pivot, residual, rc));
        true
    }

    /// Coefficients of `v` in the inserted vectors, if `v` is in their span.
    fn express(&self, v: &Linear) -> Option<Vec<Rational>> {
        let (residual, combo) = self.reduce(v);
        residual.is_empty().then_some(combo)
    }
}
