//! The intermediate representation between derivation and emission.
//!
//! [`crate::derive`] produces a [`DerivedModel`]: named coordinates and
//! parameters plus, for every generated function, a list of simplified
//! expressions. The emitter only reads this IR; no computer-algebra type
//! appears here.

use blade_schema::{Coordinate as CoordinateDesc, Parameter as ParameterDesc};
use crate::rational::Rational;

/// A leaf of an expression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Leaf {
    /// Time `t` (s).
    Time,
    /// Parameter by index into [`DerivedModel::parameters`].
    Param(usize),
    /// Coordinate `q_i` (rad).
    Q(usize),
    /// Coordinate rate `q'_i` (rad/s).
    Qd(usize),
    /// A parameter-only subexpression precomputed once per parameter set
    /// (index into the model's `Constants`; see [`crate::hoist`]).
    Const(usize),
    /// An intermediate of a recursive derivation (index into
    /// [`Form::Recursive`]'s `intermediates`; it reads only earlier ones).
    Tmp(usize),
    /// The external generalised force `Q_i` (N m), read by the accelerations
    /// of a recursive model.
    Ext(usize),
}

/// Elementary functions the emitter knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Call {
    /// `sin`.
    Sin,
    /// `cos`.
    Cos,
    /// `exp`.
    Exp,
    /// Natural logarithm.
    Ln,
    /// Square root.
    Sqrt,
    /// Absolute value (derivative `sgn(x)`).
    Abs,
    /// Sign: `1`, `-1`, or `0` at zero (derivative 0), [`sign`].
    Sign,
}

/// The sign of `x`: `1` above zero, `-1` below, `0` at zero (and for NaN, NaN). The generated
/// code calls `blade_core::dual::sign` so that `f64` and dual numbers agree at zero.
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x * 0.0
    }
}

impl Call {
    /// The function's value at `x`, in any scalar (`f64`, or a dual number for derivatives):
    /// `|x|` and `sgn(x)` by the sign of the real part, as the generated code computes them.
    pub fn apply<S: num_dual::DualNum<f64> + Copy>(self, x: S) -> S {
        match self {
            Call::Sin => x.sin(),
            Call::Cos => x.cos(),
            Call::Exp => x.exp(),
            Call::Ln => x.ln(),
            Call::Sqrt => x.sqrt(),
            Call::Abs => {
                if x.re() < 0.0 {
                    -x
                } else {
                    x
                }
            }
            Call::Sign => S::from(sign(x.re())),
        }
    }
}

/// An expression tree. Sums and products are n-ary; subtraction is a product
/// with the coefficient `-1`; division is a negative power.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Expr {
    /// An exact rational constant.
    Num(Rational),
    /// The constant pi.
    Pi,
    /// A leaf.
    Leaf(Leaf),
    /// Sum of the terms.
    Add(Vec<Expr>),
    /// Product of the factors.
    Mul(Vec<Expr>),
    /// Integer power.
    Pow(Box<Expr>, i32),
    /// Real power `base^exp` (rare; e.g. a square root written as `^0.5`).
    PowF(Box<Expr>, Box<Expr>),
    /// Elementary function.
    Call(Call, Box<Expr>),
}

impl Expr {
    /// Zero.
    pub fn zero() -> Expr {
        Expr::Num(Rational::ZERO)
    }

    /// Whether the expression is the constant zero.
    pub fn is_zero(&self) -> bool {
        matches!(self, Expr::Num(q) if q.is_zero())
    }

    /// Whether a leaf occurs in the expression.
    pub fn mentions(&self, leaf: Leaf) -> bool {
        match self {
            Expr::Num(_) | Expr::Pi => false,
            Expr::Leaf(l) => *l == leaf,
            Expr::Add(v) | Expr::Mul(v) => v.iter().any(|e| e.mentions(leaf)),
            Expr::Pow(b, _) | Expr::Call(_, b) => b.mentions(leaf),
            Expr::PowF(b, e) => b.mentions(leaf) || e.mentions(leaf),
        }
    }
}

/// Operation counts of straight-line code.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications (including by constants) and negations.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Transcendental calls (`sin`, `cos`, `sin_cos`, `exp`, `ln`, `sqrt`, `powf`).
    pub calls: usize,
}

impl OpCount {
    /// Arithmetic operations (add + mul + div).
    pub fn arithmetic(&self) -> usize {
        self.add + self.mul + self.div
    }
}

impl std::ops::AddAssign for OpCount {
    fn add_assign(&mut self, o: OpCount) {
        self.add += o.add;
        self.mul += o.mul;
        self.div += o.div;
        self.calls += o.calls;
    }
}

/// Which generated function a group of expressions belongs to (and which lowered program
/// prints it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Function {
    /// `M(t, q)`, N x N, column-major.
    MassMatrix,
    /// `F(t, q, q')`, N.
    Forces,
    /// `dF/dq`, N x N, column-major.
    JacobianQ,
    /// `dF/dq'`, N x N, column-major.
    JacobianQd,
    /// `[T, V, h]`.
    Energies,
}

impl Function {
    /// The functions in the order they are emitted.
    pub const ALL: [Function; 5] = [Function::MassMatrix, Function::Forces, Function::JacobianQ, Function::JacobianQd, Function::Energies];
}

/// What a derived model is, whichever derivation formed its equations: names, roles and the
/// tree, taken from the description once ([`Header::of`]).
#[derive(Debug, Clone)]
pub struct Header {
    /// Registry name.
    pub name: String,
    /// One-line summary.
    pub summary: String,
    /// Reference text.
    pub reference: String,
    /// Description file name relative to the models directory (for the file header).
    pub source_file: String,
    /// Coordinates in equation order.
    pub coordinates: Vec<CoordinateDesc>,
    /// Parameters.
    pub parameters: Vec<ParameterDesc>,
    /// The tree of bodies and joints the model was derived from, for display.
    pub structure: Option<Structure>,
    /// Index into `parameters` of the rotor speed (rad/s), if the description names one.
    pub rotor_speed: Option<usize>,
    /// Index into `parameters` of the one momentum theory sets (`[aerodynamics.momentum]`).
    pub inflow_parameter: Option<usize>,
    /// The coordinates of the Pitt–Peters inflow states (`[aerodynamics.pitt_peters]`).
    pub inflow_states: Option<[usize; 3]>,
    /// The rotor's layout (blades, azimuths, coordinate groups), for a `[rotor]` description.
    pub rotor: Option<blade_schema::Rotor>,
    /// The description's text (embedded in `INFO`).
    pub text: String,
    /// What a discretised blade stands for.
    pub discretisation: Option<blade_schema::raw::RawDiscretisation>,
}

impl Header {
    /// The header of a validated description.
    pub fn of(desc: &blade_schema::Description) -> Header {
        Header {
            name: desc.name.clone(),
            summary: desc.summary.clone(),
            reference: desc.reference.clone(),
            source_file: desc.path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
            coordinates: desc.coordinates.clone(),
            parameters: desc.parameters.clone(),
            structure: desc.body.tree().map(|t| Structure::of(desc, &t)),
            rotor_speed: desc.rotor_speed,
            inflow_parameter: desc.aerodynamics.as_ref().and_then(|a| a.momentum.as_ref()).map(|m| m.parameter),
            inflow_states: desc.aerodynamics.as_ref().and_then(|a| a.pitt_peters.as_ref()).map(|p| p.coordinates),
            rotor: desc.rotor.clone(),
            text: desc.text.clone(),
            discretisation: desc.discretisation.clone(),
        }
    }
}

/// The derived equations of a model, ready for emission.
#[derive(Debug, Clone)]
pub struct DerivedModel {
    /// Names, roles and the tree.
    pub header: Header,
    /// Mass matrix entries, column-major `N * N`.
    pub mass_matrix: Vec<Expr>,
    /// Generalised forces `F` (without the external `Q`).
    pub forces: Vec<Expr>,
    /// How the equations were formed, with what each form adds.
    pub form: Form,
    /// For chains: the expressions above are in compound angles (see [`Compound`]).
    pub compound: Option<Compound>,
    /// Whether any equation depends explicitly on time.
    pub time_dependent: bool,
    /// Wall-clock time spent in symbolic derivation, s.
    pub derivation_seconds: f64,
}

impl DerivedModel {
    /// Number of coordinates.
    pub fn dof(&self) -> usize {
        self.header.coordinates.len()
    }

    /// The expressions of one generated function of the closed form (`None`
    /// for the Jacobians and energies of a recursive model, which are not
    /// expressions of their own).
    pub fn outputs(&self, f: Function) -> Option<&[Expr]> {
        match (f, &self.form) {
            (Function::MassMatrix, _) => Some(&self.mass_matrix),
            (Function::Forces, _) => Some(&self.forces),
            (Function::JacobianQ, Form::Closed { jacobian_q, .. }) => Some(jacobian_q),
            (Function::JacobianQd, Form::Closed { jacobian_qd, .. }) => Some(jacobian_qd),
            (Function::Energies, Form::Closed { energies, .. }) => Some(energies),
            (_, Form::Recursive { .. }) => None,
        }
    }

    /// The intermediates the expressions read (none for the closed form).
    pub fn intermediates(&self) -> &[Expr] {
        match &self.form {
            Form::Closed { .. } => &[],
            Form::Recursive { intermediates, .. } => intermediates,
        }
    }

    /// Whether the equations were formed recursively.
    pub fn is_recursive(&self) -> bool {
        matches!(self.form, Form::Recursive { .. })
    }
}

/// How the equations of a model were formed (`docs/ARCHITECTURE.md`, "Two derivations").
#[derive(Debug, Clone)]
pub enum Form {
    /// Lagrange's equations expanded into one closed-form expression per entry.
    Closed {
        /// `dF/dq`, column-major.
        jacobian_q: Vec<Expr>,
        /// `dF/dq'`, column-major.
        jacobian_qd: Vec<Expr>,
        /// Kinetic energy, potential energy, Jacobi integral.
        energies: [Expr; 3],
    },
    /// Recursive kinematics over the tree: `M` by composite inertias, `F` by
    /// Newton-Euler with `q'' = 0`, every per-body quantity an intermediate
    /// ([`Leaf::Tmp`]). The Jacobians come from forward-mode dual numbers run
    /// through the generated forces; the Jacobi integral from
    /// `h = q'^T M q' / 2 - T0 + V`.
    Recursive {
        /// `Leaf::Tmp(i)` is `intermediates[i]`; each reads only earlier ones.
        intermediates: Vec<Expr>,
        /// `M` as its factors, by coordinate: `I^c_i S_i` then `S_i` (six each; see
        /// `crate::spatial::Outputs::mass_factors`), what the emitted code assembles `M` from.
        mass_factors: Vec<[Expr; 12]>,
        /// By coordinate: the nearest ancestor joint's coordinate (`None` at a root), so
        /// `M_ij` is nonzero only for `j` on the chain `i, parent(i), ...` (or the reverse).
        mass_parent: Vec<Option<usize>>,
        /// Kinetic energy `T`, potential energy `V`, and the kinetic energy `T0`
        /// of the prescribed motion alone (every `q' = 0`).
        energy_parts: [Expr; 3],
        /// `q'' = M^-1 (F + Q)` by the articulated-body algorithm (`O(N)`),
        /// reading `Q` as [`Leaf::Ext`].
        accelerations: Vec<Expr>,
        /// With aerodynamic sections: the thrust and the operating values of momentum theory
        /// (`crate::spatial::AERO_OUTPUTS`).
        aerodynamics: Option<Vec<Expr>>,
        /// With aerodynamic sections: the switching functions, the chordwise velocities `u_c`
        /// of the quadrature points whose loads have a kink or a jump at `u_c = 0` (reverse flow).
        switching: Option<Vec<Expr>>,
        /// What the emitted code calls the intermediates, and the blocks they belong to.
        labels: Labels,
    },
}

/// Names and blocks of a recursive model's intermediates, for the reader of the emitted code:
/// `names[i]` of `Leaf::Tmp(i)` after its body or joint (`omega_link_3_x`, `tau_hinge_2`), and
/// `blocks[i]` an index into `titles` (`link_3: kinematics`), the comment the emitter writes
/// before each run of a block's statements. They change no computation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Labels {
    /// One name per intermediate, where the recursion gave one.
    pub names: Vec<Option<String>>,
    /// One block per intermediate, where it was bound inside one.
    pub blocks: Vec<Option<usize>>,
    /// The blocks' titles.
    pub titles: Vec<String>,
}

/// The bodies and joints of a tree model, as `blade models` shows them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Structure {
    /// Bodies, parents first.
    pub bodies: Vec<StructureBody>,
    /// `joints[k]` attaches `bodies[k]` to its parent.
    pub joints: Vec<StructureJoint>,
}

impl Structure {
    /// The bodies and joints of a description's tree, for display.
    pub fn of(desc: &blade_schema::Description, tree: &blade_schema::Tree) -> Structure {
        let bodies = tree
            .bodies
            .iter()
            .map(|b| StructureBody {
                name: b.name.clone(),
                kind: if b.is_massless() {
                    "massless frame".into()
                } else if b.inertia.is_zero() {
                    "point mass".into()
                } else {
                    "rigid body".into()
                },
            })
            .collect();
        let joints = tree
            .joints
            .iter()
            .map(|j| StructureJoint {
                name: j.name.clone(),
                parent: j.parent.map_or_else(|| blade_schema::GROUND.to_owned(), |p| tree.bodies[p].name.clone()),
                kind: j.kind.name().to_owned(),
                axis: {
                    let bare = |a: &blade_schema::Ast| a.to_string().trim_start_matches('(').trim_end_matches(')').to_owned();
                    let mut text = j.axis_text.clone();
                    let turns: Vec<String> = [(&j.lag_turn, "lag"), (&j.flap_turn, "flap"), (&j.pitch_turn, "pitch")]
                        .iter()
                        .filter_map(|(t, axis)| t.as_ref().map(|t| format!("{} about {axis}", bare(t))))
                        .collect();
                    if !turns.is_empty() {
                        text.push_str(&format!(" (joint frame turned by {})", turns.join(", then ")));
                    }
                    text
                },
                motion: match &j.motion {
                    blade_schema::Motion::Coordinate(c) => match &j.preset {
                        Some(p) => format!("{} + {}", p.to_string().trim_start_matches('(').trim_end_matches(')'), desc.coordinates[*c].name),
                        None => desc.coordinates[*c].name.clone(),
                    },
                    blade_schema::Motion::Prescribed(a) => format!("prescribed {}", without_outer_parentheses(&a.to_string())),
                    blade_schema::Motion::None => String::new(),
                },
            })
            .collect();
        Structure { bodies, joints }
    }
}

/// `(a+b)` -> `a+b`, but `(a)+(b)` unchanged: one outer pair, only when it encloses the whole text.
fn without_outer_parentheses(text: &str) -> &str {
    let Some(inner) = text.strip_prefix('(').and_then(|t| t.strip_suffix(')')) else { return text };
    let mut depth = 0i32;
    for c in inner.chars() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth < 0 {
                    return text;
                }
            }
            _ => {}
        }
    }
    if depth == 0 { inner } else { text }
}

/// A body of a [`Structure`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StructureBody {
    /// Name.
    pub name: String,
    /// `point mass`, `rigid body`, `massless frame`.
    pub kind: String,
}

/// A joint of a [`Structure`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StructureJoint {
    /// Name.
    pub name: String,
    /// Parent body name (`ground` for the root).
    pub parent: String,
    /// `revolute`, `prismatic`, `fixed`.
    pub kind: String,
    /// The axis as written (`flap`, `[0, 0.6, 0.8]`), empty for a fixed joint.
    pub axis: String,
    /// The coordinate's name, or the prescribed motion (`Omega*t`), or empty.
    pub motion: String,
}

/// Compound angles of a chain: `phi_k = offset_k + q_k + phi_previous(k)`, i.e.
/// `phi = S (q + offset)` with `S` unit lower triangular. When present, every
/// expression of the [`DerivedModel`] uses [`Leaf::Q`]`(k)` for `phi_k` and
/// [`Leaf::Qd`]`(k)` for its rate; in the coordinates `q` the model is
/// `M_q = S^T M_phi S`, `F_q = S^T F_phi`, and the Jacobians transform like `M`.
#[derive(Debug, Clone, PartialEq)]
pub struct Compound {
    /// Internal names of the angles (`phi__beta_1`).
    pub names: Vec<String>,
    /// The previous coordinate of the same run of hinges, if any.
    pub previous: Vec<Option<usize>>,
    /// Equilibrium offsets (rad), parameters only.
    pub offsets: Vec<Option<Expr>>,
}

impl Expr {
    /// The expression as readable text (`B*c*M_seg2*cos(gamma)`, `x^2`, `-a - b`),
    /// with `name` giving each leaf's name: for comments in generated code.
    pub fn text(&self, name: &dyn Fn(Leaf) -> String) -> String {
        fn go(e: &Expr, name: &dyn Fn(Leaf) -> String, out: &mut String, parens: bool) {
            match e {
                Expr::Num(q) => {
                    let s = q.to_string();
                    if parens && (s.starts_with('-') || s.contains('/')) {
                        out.push('(');
                        out.push_str(&s);
                        out.push(')');
                    } else {
                        out.push_str(&s);
                    }
                }
                Expr::Pi => out.push_str("pi"),
                Expr::Leaf(l) => out.push_str(&name(*l)),
                Expr::Add(ts) => {
                    if parens {
                        out.push('(');
                    }
                    for (k, t) in ts.iter().enumerate() {
                        let mut s = String::new();
                        go(t, name, &mut s, false);
                        match (k, s.strip_prefix('-')) {
                            (0, _) => out.push_str(&s),
                            (_, Some(rest)) => {
                                out.push_str(" - ");
                                out.push_str(rest);
                            }
                            (_, None) => {
                                out.push_str(" + ");
                                out.push_str(&s);
                            }
                        }
                    }
                    if parens {
                        out.push(')');
                    }
                }
                Expr::Mul(fs) => {
                    let mut fs: Vec<&Expr> = fs.iter().collect();
                    let mut sign = "";
                    if let Some(Expr::Num(q)) = fs.first()
                        && *q == -Rational::ONE
                        && fs.len() > 1
                    {
                        sign = "-";
                        fs.remove(0);
                    }
                    out.push_str(sign);
                    for (k, f) in fs.iter().enumerate() {
                        if k > 0 {
                            out.push('*');
                        }
                        go(f, name, out, true);
                    }
                }
                Expr::Pow(b, k) => {
                    go(b, name, out, true);
                    out.push_str(&format!("^{k}"));
                }
                Expr::PowF(b, x) => {
                    go(b, name, out, true);
                    out.push('^');
                    go(x, name, out, true);
                }
                Expr::Call(c, a) => {
                    out.push_str(match c {
                        Call::Sin => "sin",
                        Call::Cos => "cos",
                        Call::Exp => "exp",
                        Call::Ln => "ln",
                        Call::Sqrt => "sqrt",
                        Call::Abs => "abs",
                        Call::Sign => "sign",
                    });
                    out.push('(');
                    go(a, name, out, false);
                    out.push(')');
                }
            }
        }
        let mut out = String::new();
        go(self, name, &mut out, false);
        out
    }
}
