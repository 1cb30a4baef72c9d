//! Expressions of a description compiled to an indexed form and evaluated in any scalar
//! ([`f64`], dual numbers for derivatives).

use blade_schema::expr::Func;
use blade_schema::Ast;
use num_dual::DualNum;

/// An expression with its symbols resolved to parameter and coordinate indices.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Num(f64),
    /// Parameter `i`.
    Param(usize),
    /// Coordinate `i`.
    Q(usize),
    /// Time.
    T,
    /// `-a`.
    Neg(Box<Expr>),
    /// `a + b`.
    Add(Box<Expr>, Box<Expr>),
    /// `a - b`.
    Sub(Box<Expr>, Box<Expr>),
    /// `a * b`.
    Mul(Box<Expr>, Box<Expr>),
    /// `a / b`.
    Div(Box<Expr>, Box<Expr>),
    /// `a ^ b`.
    Pow(Box<Expr>, Box<Expr>),
    /// `f(a)`.
    Call(Func, Box<Expr>),
}

/// What a symbol of an expression stands for.
pub trait Symbols {
    /// The parameter or coordinate a name is, or `T` for time; `None` for an unknown name (the
    /// description was validated, so this does not happen for a parsed description).
    fn resolve(&self, name: &str) -> Option<Expr>;
}

impl Expr {
    /// Compiles `ast`; `None` if a name is not resolved.
    pub fn compile(ast: &Ast, symbols: &impl Symbols) -> Option<Expr> {
        let b = |a: &Ast| Expr::compile(a, symbols).map(Box::new);
        Some(match ast {
            Ast::Num(v) => Expr::Num(*v),
            Ast::Pi => Expr::Num(std::f64::consts::PI),
            Ast::Sym { name, .. } => symbols.resolve(name)?,
            Ast::Neg(a) => Expr::Neg(b(a)?),
            Ast::Add(x, y) => Expr::Add(b(x)?, b(y)?),
            Ast::Sub(x, y) => Expr::Sub(b(x)?, b(y)?),
            Ast::Mul(x, y) => Expr::Mul(b(x)?, b(y)?),
            Ast::Div(x, y) => Expr::Div(b(x)?, b(y)?),
            Ast::Pow(x, y) => Expr::Pow(b(x)?, b(y)?),
            Ast::Call(f, a) => Expr::Call(*f, b(a)?),
        })
    }

    /// The value with parameters `p`, coordinates `q` and time `t`.
    pub fn eval<S: DualNum<f64> + Copy>(&self, p: &[f64], q: &[S], t: S) -> S {
        match self {
            Expr::Num(v) => S::from(*v),
            Expr::Param(i) => S::from(p[*i]),
            Expr::Q(i) => q[*i],
            Expr::T => t,
            Expr::Neg(a) => -a.eval(p, q, t),
            Expr::Add(a, b) => a.eval(p, q, t) + b.eval(p, q, t),
            Expr::Sub(a, b) => a.eval(p, q, t) - b.eval(p, q, t),
            Expr::Mul(a, b) => a.eval(p, q, t) * b.eval(p, q, t),
            Expr::Div(a, b) => a.eval(p, q, t) / b.eval(p, q, t),
            Expr::Pow(a, b) => power(a.eval(p, q, t), b, p, q, t),
            Expr::Call(f, a) => {
                let x = a.eval(p, q, t);
                match f {
                    Func::Sin => x.sin(),
                    Func::Cos => x.cos(),
                    Func::Tan => x.tan(),
                    Func::Exp => x.exp(),
                    Func::Log => x.ln(),
                    Func::Sqrt => x.sqrt(),
                }
            }
        }
    }

    /// The value of an expression of parameters only.
    pub fn constant(&self, p: &[f64]) -> f64 {
        self.eval::<f64>(p, &[], 0.0)
    }
}

/// `x^e`: an integer exponent (the common case, `q^2`) as repeated products so that dual
/// numbers and negative bases are exact; otherwise `exp(e ln x)` with the exponent's own
/// derivative.
fn power<S: DualNum<f64> + Copy>(x: S, e: &Expr, p: &[f64], q: &[S], t: S) -> S {
    match e {
        Expr::Num(v) if v.fract() == 0.0 && v.abs() <= 64.0 => x.powi(*v as i32),
        Expr::Num(v) => x.powf(*v),
        _ => x.powd(e.eval(p, q, t)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual2_64, Dual64};

    struct Names;
    impl Symbols for Names {
        fn resolve(&self, name: &str) -> Option<Expr> {
            match name {
                "k" => Some(Expr::Param(0)),
                "x" => Some(Expr::Q(0)),
                "t" => Some(Expr::T),
                _ => None,
            }
        }
    }

    fn compile(src: &str) -> Expr {
        Expr::compile(&blade_schema::expr::parse(src).unwrap(), &Names).unwrap()
    }

    #[test]
    fn values_and_derivatives_are_exact() {
        let e = compile("k*x^2/2 + sin(t)*x - (-x)^3");
        let (k, x, t) = (3.0, -1.5, 0.7);
        let v: f64 = e.eval(&[k], &[x], t);
        assert!((v - (k * x * x / 2.0 + t.sin() * x + x * x * x)).abs() < 1e-14);
        let d = e.eval(&[k], &[Dual64::new(x, 1.0)], Dual64::from(t));
        assert!((d.eps - (k * x + t.sin() + 3.0 * x * x)).abs() < 1e-14);
        // The second time derivative through Dual2: d2/dt2 sin(t) x = -sin(t) x.
        let d2 = e.eval(&[k], &[Dual2_64::from(x)], Dual2_64::new(t, 1.0, 0.0));
        assert!((d2.v2 - (-t.sin() * x)).abs() < 1e-14, "{}", d2.v2);
        assert!((d2.v1 - t.cos() * x).abs() < 1e-14);
    }

    #[test]
    fn unknown_names_do_not_compile() {
        assert!(Expr::compile(&blade_schema::expr::parse("y + 1").unwrap(), &Names).is_none());
    }
}
