//! Tree descriptions: rigid bodies connected by joints (`[[bodies]]`,
//! `[[joints]]`), and the tree a chain stands for ([`Chain::tree`]).
//!
//! # Convention (`docs/model-description.md`, "Trees")
//!
//! Every body has a frame. A joint places its child's frame in its parent's
//! frame (the ground's frame is the inertial frame): the *joint frame* is the
//! parent frame moved by `offset` and turned by the fixed orientation
//!
//! ```text
//! C = Rot(lag, prelag - sweep) Rot(flap, precone - droop) Rot(pitch, twist)
//! ```
//!
//! and the child frame is the joint frame turned by `Rot(axis, preset + q)`
//! (revolute) or moved by `(preset + q) axis` (prismatic); `q` is the joint's
//! coordinate or its prescribed motion of `t`. Named axes: `lag = +z`,
//! `flap = -x` (flap up positive for a blade along `-y` turning about `+z`),
//! `pitch = -y` (nose up positive), and `x`, `y`, `z`, `-x`, `-y`, `-z`.
//! `Rot(a, p)` is the right-handed rotation by `p` about the unit vector `a`.

use std::collections::HashSet;

use toml::Spanned;

use crate::names::{check_identifier, Allowed, Coordinate, Ctx, Names, Parameter};
use crate::error::FileError;
use crate::expr::Ast;
use crate::raw::{RawAxis, RawBody, RawDescription, RawJoint, RawVector, Scalar};
use crate::suggest::{closest, did_you_mean};

/// The name of the inertial frame, the parent of the root joint.
pub const GROUND: &str = "ground";

/// A validated tree of bodies and joints.
///
/// `bodies[k]` is the child of `joints[k]`, and parents come before their
/// children (`joints[k].parent < Some(k)`), so a pass from `0` to `n - 1` meets
/// every parent before its children. `joints[0]` is the root, attached to the
/// ground.
#[derive(Debug, Clone)]
pub struct Tree {
    /// Bodies, parents first.
    pub bodies: Vec<TreeBody>,
    /// `joints[k]` attaches `bodies[k]` to its parent.
    pub joints: Vec<Joint>,
    /// Potential energies of several coordinates (`[[potentials]]`).
    pub potentials: Vec<Potential>,
}

/// A potential energy of a tree's coordinates (`[[potentials]]`).
#[derive(Debug, Clone)]
pub struct Potential {
    /// `V` (J), coordinates and parameters only.
    pub expression: Ast,
    /// The coordinates it reads, in equation order.
    pub coordinates: Vec<usize>,
    /// Free text.
    pub note: String,
}

/// A rigid body of a tree.
#[derive(Debug, Clone)]
pub struct TreeBody {
    /// Identifier.
    pub name: String,
    /// Mass (kg), parameters only; zero for a massless frame.
    pub mass: Ast,
    /// Centre of mass in the body frame (m).
    pub com: [Ast; 3],
    /// Inertia tensor about the centre of mass in body axes (kg m^2).
    pub inertia: Inertia,
    /// Free text.
    pub note: String,
}

impl TreeBody {
    /// Whether the body has neither mass nor inertia (a frame only).
    pub fn is_massless(&self) -> bool {
        is_zero(&self.mass) && self.inertia.is_zero()
    }
}

/// A symmetric inertia tensor `[[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]` (kg m^2).
#[derive(Debug, Clone)]
pub struct Inertia {
    /// `I_xx`.
    pub xx: Ast,
    /// `I_yy`.
    pub yy: Ast,
    /// `I_zz`.
    pub zz: Ast,
    /// Tensor entry `xy` (minus the product of inertia `int x y dm`).
    pub xy: Ast,
    /// Tensor entry `xz`.
    pub xz: Ast,
    /// Tensor entry `yz`.
    pub yz: Ast,
}

impl Inertia {
    /// No rotational inertia (a point mass).
    pub fn zero() -> Inertia {
        let z = || Ast::Num(0.0);
        Inertia { xx: z(), yy: z(), zz: z(), xy: z(), xz: z(), yz: z() }
    }

    /// Whether every entry is the literal zero.
    pub fn is_zero(&self) -> bool {
        self.entries().iter().all(|a| is_zero(a))
    }

    /// The tensor row by row.
    pub fn matrix(&self) -> [[&Ast; 3]; 3] {
        [[&self.xx, &self.xy, &self.xz], [&self.xy, &self.yy, &self.yz], [&self.xz, &self.yz, &self.zz]]
    }

    fn entries(&self) -> [&Ast; 6] {
        [&self.xx, &self.yy, &self.zz, &self.xy, &self.xz, &self.yz]
    }
}

/// What a joint lets its child do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis.
    Revolute,
    /// Translation along the axis.
    Prismatic,
    /// No motion (the child is rigidly attached).
    Fixed,
}

impl JointKind {
    /// Name as written in descriptions.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }
}

/// How a joint moves.
#[derive(Debug, Clone)]
pub enum Motion {
    /// Driven by the coordinate with this index into [`crate::Description::coordinates`].
    Coordinate(usize),
    /// Prescribed as an expression of `t` and the parameters (rad or m).
    Prescribed(Ast),
    /// A fixed joint.
    None,
}

/// A joint spring.
#[derive(Debug, Clone)]
pub enum JointSpring {
    /// `V = k/2 (q - rest)^2`.
    Linear {
        /// Stiffness, parameters only.
        stiffness: Ast,
        /// Rest value of the coordinate, parameters only (absent: zero).
        rest: Option<Ast>,
    },
    /// `V` given as an expression of the joint's coordinate and the parameters.
    Potential(Ast),
}

/// A joint of a tree.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Identifier.
    pub name: String,
    /// Index of the parent body, `None` for the ground.
    pub parent: Option<usize>,
    /// Kind of joint.
    pub kind: JointKind,
    /// Axis in the joint frame (parameters only): a unit vector when written with
    /// numbers or a name; written with expressions, the derivation normalises it.
    /// `[0, 0, 0]` for a fixed joint.
    pub axis: [Ast; 3],
    /// The axis as written, for display (`flap`, `[0.6, 0.8, 0]`).
    pub axis_text: String,
    /// How the joint moves.
    pub motion: Motion,
    /// Fixed part of the motion (rad or m), parameters only, absent when zero.
    pub preset: Option<Ast>,
    /// Joint position in the parent frame (m), parameters only.
    pub offset: [Ast; 3],
    /// Fixed rotation about the lag axis, `prelag - sweep` (rad), absent when zero.
    pub lag_turn: Option<Ast>,
    /// Fixed rotation about the flap axis, `precone - droop` (rad), absent when zero.
    pub flap_turn: Option<Ast>,
    /// Fixed rotation about the pitch axis, `twist` (rad), absent when zero.
    pub pitch_turn: Option<Ast>,
    /// Spring on the coordinate.
    pub spring: Option<JointSpring>,
    /// Rayleigh damper on the coordinate, `D = c/2 q'^2`, parameters only.
    pub damper: Option<Ast>,
}

fn is_zero(a: &Ast) -> bool {
    matches!(a, Ast::Num(v) if *v == 0.0)
}

fn zero3() -> [Ast; 3] {
    [Ast::Num(0.0), Ast::Num(0.0), Ast::Num(0.0)]
}

/// Kind of hinge of a link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hinge {
    /// Rotation about the hub axis direction (`+z` of the link frame): lead-lag.
    Lag,
    /// Rotation about the link frame's `-x` axis (out of the rotor plane): flap.
    Flap,
    /// Rotation about the link's own axis (`-y` of the link frame, nose up
    /// positive): pitch or feathering. Derived by the recursive path only.
    Pitch,
}

impl Hinge {
    /// Every hinge, in the order messages list them.
    pub const ALL: [Hinge; 3] = [Hinge::Lag, Hinge::Flap, Hinge::Pitch];

    /// Name as written in descriptions (the named axis, `lag`, `flap`, `pitch`).
    pub fn name(self) -> &'static str {
        match self {
            Hinge::Lag => "lag",
            Hinge::Flap => "flap",
            Hinge::Pitch => "pitch",
        }
    }

    /// The hinge axis in its joint frame: `lag = +z`, `flap = -x`, `pitch = -y` (the one
    /// definition of the named blade axes).
    pub fn axis(self) -> [f64; 3] {
        match self {
            Hinge::Lag => [0.0, 0.0, 1.0],
            Hinge::Flap => [-1.0, 0.0, 0.0],
            Hinge::Pitch => [0.0, -1.0, 0.0],
        }
    }

    /// The hinge of a name, if it is one.
    pub fn named(name: &str) -> Option<Hinge> {
        Hinge::ALL.into_iter().find(|h| h.name() == name)
    }
}

/// The unit vector of a named axis, if the name is one: a blade hinge's ([`Hinge::axis`]) or a
/// coordinate axis.
pub fn named_axis(name: &str) -> Option<[f64; 3]> {
    if let Some(h) = Hinge::named(name) {
        return Some(h.axis());
    }
    Some(match name {
        "x" | "+x" => [1.0, 0.0, 0.0],
        "y" | "+y" => [0.0, 1.0, 0.0],
        "z" | "+z" => [0.0, 0.0, 1.0],
        "-x" => [-1.0, 0.0, 0.0],
        "-y" => [0.0, -1.0, 0.0],
        "-z" => [0.0, 0.0, -1.0],
        _ => return None,
    })
}

/// Names [`named_axis`] accepts, for messages and the reference.
pub const AXIS_NAMES: [&str; 9] = ["flap", "lag", "pitch", "x", "y", "z", "-x", "-y", "-z"];

fn num3(v: [f64; 3]) -> [Ast; 3] {
    v.map(Ast::Num)
}

// ---------------------------------------------------------------------------
// Validation

/// A parameter-only expression with its value at the defaults.
pub(crate) struct Value {
    pub(crate) ast: Ast,
    pub(crate) at_defaults: f64,
}

fn defaults(parameters: &[Parameter]) -> impl Fn(&str) -> Option<f64> + '_ {
    move |n| parameters.iter().find(|p| p.name == n).map(|p| p.default)
}

pub(crate) struct Checker<'a, 'b> {
    pub(crate) ctx: &'a Ctx<'b>,
    pub(crate) names: &'a Names,
    pub(crate) parameters: &'a [Parameter],
}

impl Checker<'_, '_> {
    pub(crate) fn scalar(&self, value: &Spanned<Scalar>, field: &str) -> Result<Value, FileError> {
        let ast = self.ctx.scalar(value, field)?;
        if let Scalar::Text(_) = value.get_ref() {
            let spanned = Spanned::new(value.span(), value.get_ref().text());
            self.names.check(self.ctx, &spanned, &ast, field, Allowed::Constants)?;
        }
        match ast.eval(&defaults(self.parameters)) {
            Some(v) if v.is_finite() => Ok(Value { ast, at_defaults: v }),
            _ => Err(self.ctx.err(Some(value.span()), field, "the expression has no finite value with the default parameters")),
        }
    }

    fn vector(&self, value: &RawVector, field: &str) -> Result<([Ast; 3], [f64; 3]), FileError> {
        let items = value.get_ref();
        if items.len() != 3 {
            return Err(self.ctx.err(Some(value.span()), field, format!("expected 3 components [x, y, z], got {}", items.len())));
        }
        let mut asts = Vec::with_capacity(3);
        let mut vals = [0.0; 3];
        for (k, item) in items.iter().enumerate() {
            let v = self.scalar(item, &format!("{field}[{k}]"))?;
            vals[k] = v.at_defaults;
            asts.push(v.ast);
        }
        let [x, y, z]: [Ast; 3] = asts.try_into().expect("three components");
        Ok(([x, y, z], vals))
    }

    fn optional_vector(&self, value: &Option<RawVector>, field: &str) -> Result<([Ast; 3], [f64; 3]), FileError> {
        match value {
            Some(v) => self.vector(v, field),
            None => Ok((zero3(), [0.0; 3])),
        }
    }

    pub(crate) fn optional_scalar(&self, value: &Option<Spanned<Scalar>>, field: &str) -> Result<Option<Value>, FileError> {
        value.as_ref().map(|v| self.scalar(v, field)).transpose()
    }

    /// A kinematic expression of `t` and the parameters (a prescribed motion).
    pub(crate) fn of_time(&self, value: &Spanned<String>, field: &str) -> Result<Ast, FileError> {
        let ast = self.ctx.expr(value, field)?;
        self.names.check(self.ctx, value, &ast, field, Allowed::Time)?;
        Ok(ast)
    }
}

/// Whether the description is a tree (it has `[[bodies]]` or `[[joints]]`).
pub(crate) fn is_tree(raw: &RawDescription) -> bool {
    !raw.bodies.is_empty() || !raw.joints.is_empty()
}

/// A tree takes its masses, springs and dampers from its bodies and joints.
pub(crate) fn refuse_other_sections(ctx: &Ctx, raw: &RawDescription) -> Result<(), FileError> {
    let given = [("points", !raw.points.is_empty()), ("masses", !raw.masses.is_empty()), ("springs", !raw.springs.is_empty()), ("dampers", !raw.dampers.is_empty())];
    if let Some((section, _)) = given.iter().find(|(_, g)| *g) {
        return Err(ctx.err(None, *section, format!("a tree description ([[bodies]] and [[joints]]) gives its masses on bodies and its springs and dampers on joints; remove the [[{section}]] entries")));
    }
    if raw.chain.is_some() {
        return Err(ctx.err(None, "chain", "a description is either a [chain] or a tree of [[bodies]] and [[joints]], not both"));
    }
    if raw.bodies.is_empty() {
        return Err(ctx.err(None, "bodies", "a tree needs at least one [[bodies]] entry"));
    }
    if raw.joints.is_empty() {
        return Err(ctx.err(None, "joints", "a tree needs at least one [[joints]] entry"));
    }
    Ok(())
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (Smith's trigonometric method).
pub fn symmetric_eigenvalues(a: [[f64; 3]; 3]) -> [f64; 3] {
    let p1 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    if p1 == 0.0 {
        let mut d = [a[0][0], a[1][1], a[2][2]];
        d.sort_by(f64::total_cmp);
        return d;
    }
    let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let mut b = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            b[i][j] = (a[i][j] - if i == j { q } else { 0.0 }) / p;
        }
    }
    let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    let r = (det / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let hi = q + 2.0 * p * phi.cos();
    let lo = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    let mid = 3.0 * q - hi - lo;
    [lo, mid, hi]
}

/// Checks an inertia tensor's values: positive semidefinite and the triangle
/// inequality of its principal moments (what a real mass distribution has).
fn check_inertia(values: [[f64; 3]; 3]) -> Result<(), String> {
    let [l1, l2, l3] = symmetric_eigenvalues(values);
    let scale = l3.abs().max(l1.abs()).max(f64::MIN_POSITIVE);
    let tol = 1e-9 * scale;
    if l1 < -tol {
        return Err(format!(
            "the inertia tensor is not positive definite with the default parameters: its principal moments are {}, {}, {} kg m^2 (a real body has none negative)",
            crate::Num(l1),
            crate::Num(l2),
            crate::Num(l3)
        ));
    }
    if l3 > l1 + l2 + tol {
        return Err(format!(
            "the inertia tensor violates the triangle inequality with the default parameters: the largest principal moment {} exceeds the sum of the others {} + {} kg m^2, which no mass distribution has",
            crate::Num(l3),
            crate::Num(l1),
            crate::Num(l2)
        ));
    }
    Ok(())
}

/// Checks principal moments (a diagonal tensor) as [`check_inertia`] does.
pub(crate) fn check_principal(moments: [f64; 3]) -> Result<(), String> {
    let [a, b, c] = moments;
    check_inertia([[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]])
}

fn body(ch: &Checker, raw: &RawBody, i: usize) -> Result<TreeBody, FileError> {
    let f = |name: &str| format!("bodies[{i}].{name}");
    let mass = ch.optional_scalar(&raw.mass, &f("mass"))?;
    if let Some(m) = &mass
        && m.at_defaults < 0.0
    {
        return Err(ch.ctx.err(raw.mass.as_ref().map(|m| m.span()), f("mass"), format!("the mass must not be negative; it is {} with the default parameters", crate::Num(m.at_defaults))));
    }
    let (com, _) = ch.optional_vector(&raw.com, &f("com"))?;
    let (principal, pv) = ch.optional_vector(&raw.inertia, &f("inertia"))?;
    let (products, xv) = ch.optional_vector(&raw.products, &f("products"))?;
    if raw.products.is_some() && raw.inertia.is_none() {
        return Err(ch.ctx.err(raw.products.as_ref().map(|p| p.span()), f("products"), "products of inertia without `inertia`; give the moments `inertia = [Ixx, Iyy, Izz]` too"));
    }
    let [xx, yy, zz] = principal;
    let [xy, xz, yz] = products;
    let inertia = Inertia { xx, yy, zz, xy, xz, yz };
    if let Some(span) = raw.inertia.as_ref().map(|v| v.span()) {
        let values = [[pv[0], xv[0], xv[1]], [xv[0], pv[1], xv[2]], [xv[1], xv[2], pv[2]]];
        check_inertia(values).map_err(|m| ch.ctx.err(Some(span.clone()), f("inertia"), m))?;
        let mass_value = mass.as_ref().map_or(0.0, |m| m.at_defaults);
        if mass_value <= 0.0 && values.iter().flatten().any(|v| *v != 0.0) {
            return Err(ch.ctx.err(Some(span), f("inertia"), "a body with rotational inertia needs a positive mass; give `mass`"));
        }
    }
    Ok(TreeBody { name: raw.name.get_ref().clone(), mass: mass.map_or(Ast::Num(0.0), |m| m.ast), com, inertia, note: raw.note.clone() })
}

fn axis(ch: &Checker, raw: &RawJoint, i: usize, kind: JointKind) -> Result<([Ast; 3], String), FileError> {
    let field = format!("joints[{i}].axis");
    let Some(spanned) = &raw.axis else {
        if kind == JointKind::Fixed {
            return Ok((zero3(), String::new()));
        }
        return Err(ch.ctx.err(Some(raw.kind.span()), field, format!("a {} joint needs an `axis`: one of {} or a unit vector [x, y, z]", kind.name(), AXIS_NAMES.join(", "))));
    };
    let span = Some(spanned.span());
    if kind == JointKind::Fixed {
        return Err(ch.ctx.err(span, field, "a fixed joint has no axis; remove `axis`"));
    }
    match spanned.get_ref() {
        RawAxis::Named(name) => {
            let Some(v) = named_axis(name.trim()) else {
                let hint = did_you_mean(closest(name, AXIS_NAMES));
                return Err(ch.ctx.err(span, field, format!("unknown axis `{name}`{hint}; use one of {} or a unit vector [x, y, z]", AXIS_NAMES.join(", "))));
            };
            Ok((num3(v), name.trim().to_owned()))
        }
        RawAxis::Vector(items) => {
            if items.len() != 3 {
                return Err(ch.ctx.err(span, field, format!("expected 3 components [x, y, z], got {}", items.len())));
            }
            let spanned_items: Vec<Spanned<Scalar>> = items.iter().map(|s| Spanned::new(spanned.span(), s.clone())).collect();
            let mut asts = Vec::new();
            let mut vals = [0.0; 3];
            for (k, item) in spanned_items.iter().enumerate() {
                let v = ch.scalar(item, &format!("{field}[{k}]"))?;
                vals[k] = v.at_defaults;
                asts.push(v.ast);
            }
            let norm = (vals[0] * vals[0] + vals[1] * vals[1] + vals[2] * vals[2]).sqrt();
            if norm == 0.0 {
                return Err(ch.ctx.err(span, field, "the axis has zero length; give a unit vector such as [0, 0, 1] or a name (flap, lag, pitch, x, y, z)"));
            }
            let numeric = items.iter().all(|s| matches!(s, Scalar::Number(_)));
            let text = format!("[{}]", items.iter().map(Scalar::text).collect::<Vec<_>>().join(", "));
            if numeric {
                // Numbers are normalised: `[1, 1, 0]` is the diagonal of the x-y plane.
                return Ok((vals.map(|v| Ast::Num(v / norm)), text));
            }
            // Expressions are normalised by the derivation (once per parameter set).
            let [x, y, z]: [Ast; 3] = asts.try_into().expect("three components");
            Ok(([x, y, z], text))
        }
    }
}

/// Validates `[[bodies]]` and `[[joints]]` into a [`Tree`] (parents first).
pub(crate) fn validate(ctx: &Ctx, raw: &RawDescription, names: &Names, coordinates: &[Coordinate], parameters: &[Parameter]) -> Result<Tree, FileError> {
    let ch = Checker { ctx, names, parameters };
    // Bodies: unique names, not the ground, not a coordinate or parameter.
    let mut raw_bodies: Vec<TreeBody> = Vec::new();
    let mut body_names: HashSet<&str> = HashSet::new();
    for (i, b) in raw.bodies.iter().enumerate() {
        let field = format!("bodies[{i}].name");
        check_identifier(ctx, &b.name, &field)?;
        let n = b.name.get_ref().as_str();
        if n == GROUND {
            return Err(ctx.err(Some(b.name.span()), field, "`ground` is the inertial frame, not a body; choose another name"));
        }
        if !body_names.insert(n) {
            return Err(ctx.err(Some(b.name.span()), field, format!("duplicate body name `{n}`")));
        }
        raw_bodies.push(body(&ch, b, i)?);
    }
    let body_index = |n: &str| raw.bodies.iter().position(|b| b.name.get_ref() == n);
    let unknown_body = |value: &Spanned<String>, field: String, ground_ok: bool| -> FileError {
        let mut candidates: Vec<&str> = raw.bodies.iter().map(|b| b.name.get_ref().as_str()).collect();
        if ground_ok {
            candidates.push(GROUND);
        }
        let hint = did_you_mean(closest(value.get_ref(), candidates.iter().copied()));
        ctx.err(Some(value.span()), field, format!("unknown body `{}`{hint}; declare it under [[bodies]]{}", value.get_ref(), if ground_ok { " or attach to `ground`" } else { "" }))
    };

    // Joints: names, topology.
    let n = raw.bodies.len();
    let mut joint_names: HashSet<&str> = HashSet::new();
    let mut parent_of: Vec<Option<(usize, Option<usize>)>> = vec![None; n]; // body -> (joint, parent body)
    let mut root: Option<usize> = None;
    let mut driven: Vec<Option<usize>> = vec![None; coordinates.len()];
    for (j, joint) in raw.joints.iter().enumerate() {
        let field = format!("joints[{j}].name");
        check_identifier(ctx, &joint.name, &field)?;
        if !joint_names.insert(joint.name.get_ref().as_str()) {
            return Err(ctx.err(Some(joint.name.span()), field, format!("duplicate joint name `{}`", joint.name.get_ref())));
        }
        let parent = if joint.parent.get_ref() == GROUND {
            if let Some(r) = root {
                return Err(ctx.err(
                    Some(joint.parent.span()),
                    format!("joints[{j}].parent"),
                    format!("two roots: joints `{}` and `{}` both attach to `ground`; a tree has one root joint (attach one to a body of the other)", raw.joints[r].name.get_ref(), joint.name.get_ref()),
                ));
            }
            root = Some(j);
            None
        } else {
            Some(body_index(joint.parent.get_ref()).ok_or_else(|| unknown_body(&joint.parent, format!("joints[{j}].parent"), true))?)
        };
        if joint.child.get_ref() == GROUND {
            return Err(ctx.err(Some(joint.child.span()), format!("joints[{j}].child"), "`ground` cannot be a child; it is the root of the tree"));
        }
        let child = body_index(joint.child.get_ref()).ok_or_else(|| unknown_body(&joint.child, format!("joints[{j}].child"), false))?;
        if parent == Some(child) {
            return Err(ctx.err(Some(joint.child.span()), format!("joints[{j}].child"), format!("joint `{}` connects body `{}` to itself", joint.name.get_ref(), joint.child.get_ref())));
        }
        if let Some((other, _)) = parent_of[child] {
            return Err(ctx.err(
                Some(joint.child.span()),
                format!("joints[{j}].child"),
                format!("body `{}` already has the parent joint `{}`; every body has exactly one parent joint (a tree has no closed loops)", joint.child.get_ref(), raw.joints[other].name.get_ref()),
            ));
        }
        parent_of[child] = Some((j, parent));
        if let Some(c) = &joint.coordinate {
            let field = format!("joints[{j}].coordinate");
            let Some(ci) = coordinates.iter().position(|k| &k.name == c.get_ref()) else {
                let hint = closest(c.get_ref(), coordinates.iter().map(|k| k.name.as_str())).map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_else(|| " (declare it under [[coordinates]])".into());
                return Err(ctx.err(Some(c.span()), field, format!("unknown coordinate `{}`{hint}", c.get_ref())));
            };
            if let Some(other) = driven[ci] {
                return Err(ctx.err(Some(c.span()), field, format!("coordinate `{}` already drives joint `{}`; each coordinate drives one joint", c.get_ref(), raw.joints[other].name.get_ref())));
            }
            driven[ci] = Some(j);
        }
    }
    let Some(root) = root else {
        return Err(ctx.err(Some(raw.joints[0].parent.span()), "joints", "no joint attaches to `ground`; the root joint's parent must be `ground`"));
    };
    for (b, p) in parent_of.iter().enumerate() {
        if p.is_none() {
            return Err(ctx.err(Some(raw.bodies[b].name.span()), format!("bodies[{b}]"), format!("body `{}` is attached by no joint; add a [[joints]] entry with `child = \"{}\"`", raw.bodies[b].name.get_ref(), raw.bodies[b].name.get_ref())));
        }
    }
    // Cycles: following parents from any body must reach the ground.
    for start in 0..n {
        let mut seen = vec![false; n];
        let mut b = start;
        let mut path = Vec::new();
        loop {
            let (j, parent) = parent_of[b].expect("every body has a parent joint");
            if seen[b] {
                let names: Vec<&str> = path.iter().map(|&j: &usize| raw.joints[j].name.get_ref().as_str()).collect();
                return Err(ctx.err(
                    Some(raw.joints[j].parent.span()),
                    format!("joints[{j}].parent"),
                    format!("the joints {} form a cycle, which no tree has; one of them must attach to a body nearer `ground`", names.join(" -> ")),
                ));
            }
            seen[b] = true;
            path.push(j);
            match parent {
                None => break,
                Some(p) => b = p,
            }
        }
    }
    for (ci, d) in driven.iter().enumerate() {
        if d.is_none() {
            let span = raw.coordinates.get(ci).map(|c| c.name.span());
            return Err(ctx.err(span, format!("coordinates[{ci}]"), format!("coordinate `{}` drives no joint; name it in a joint's `coordinate`, or remove it", coordinates[ci].name)));
        }
    }

    // Order: breadth first from the root, so parents come first; children in file order.
    let mut order: Vec<usize> = Vec::with_capacity(n); // body indices
    let root_body = body_index(raw.joints[root].child.get_ref()).expect("checked");
    order.push(root_body);
    let mut k = 0;
    while k < order.len() {
        let b = order[k];
        for (c, p) in parent_of.iter().enumerate() {
            if p.is_some_and(|(_, parent)| parent == Some(b)) {
                order.push(c);
            }
        }
        k += 1;
    }
    let position = |b: usize| order.iter().position(|&o| o == b).expect("reachable");

    let mut bodies = Vec::with_capacity(n);
    let mut joints = Vec::with_capacity(n);
    for &b in &order {
        let (j, parent) = parent_of[b].expect("attached");
        joints.push(joint(&ch, &raw.joints[j], j, parent.map(position), coordinates)?);
        bodies.push(raw_bodies[b].clone());
    }
    let potentials = raw.potentials.iter().enumerate().map(|(i, v)| potential(ctx, names, v, i, coordinates)).collect::<Result<Vec<_>, _>>()?;
    let tree = Tree { bodies, joints, potentials };
    // Every coordinate must move something: some body with mass at or beyond its joint.
    for (k, jt) in tree.joints.iter().enumerate() {
        if let Motion::Coordinate(ci) = jt.motion
            && !tree.subtree(k).iter().any(|&b| !tree.bodies[b].is_massless())
        {
            let j = raw.joints.iter().position(|r| r.name.get_ref() == &jt.name).expect("joint");
            return Err(ctx.err(
                raw.joints[j].coordinate.as_ref().map(|c| c.span()),
                format!("joints[{j}].coordinate"),
                format!("coordinate `{}` moves nothing: no body at or beyond joint `{}` has a mass, so its row of the mass matrix would be zero", coordinates[ci].name, jt.name),
            ));
        }
    }
    Ok(tree)
}

/// A `[[potentials]]` entry: an expression of coordinates and parameters that reads at least one
/// coordinate and not `t`.
fn potential(ctx: &Ctx, names: &Names, raw: &crate::raw::RawPotential, i: usize, coordinates: &[Coordinate]) -> Result<Potential, FileError> {
    let field = format!("potentials[{i}].expression");
    let ast = ctx.expr(&raw.expression, &field)?;
    names.check(ctx, &raw.expression, &ast, &field, Allowed::Kinematic)?;
    let symbols = ast.symbols();
    for &(name, offset) in &symbols {
        if name == "t" {
            let at = raw.expression.span().start + 1 + offset;
            return Err(ctx.err(Some(at..at + 1), field, "a potential may not depend on time `t` (a time-dependent load is a prescribed motion or an external force)"));
        }
    }
    // One pass over the symbols, not one per coordinate (a blade's 30 rotation-vector
    // potentials against its 90 coordinates).
    let mentioned: std::collections::HashSet<&str> = symbols.iter().map(|&(n, _)| n).collect();
    let read: Vec<usize> = (0..coordinates.len()).filter(|&c| mentioned.contains(coordinates[c].name.as_str())).collect();
    if read.is_empty() {
        return Err(ctx.err(Some(raw.expression.span()), field, "the potential reads no coordinate, so it adds no force; write it in terms of the coordinates it couples"));
    }
    Ok(Potential { expression: ast, coordinates: read, note: raw.note.clone() })
}

fn joint(ch: &Checker, raw: &RawJoint, j: usize, parent: Option<usize>, coordinates: &[Coordinate]) -> Result<Joint, FileError> {
    let ctx = ch.ctx;
    let f = |name: &str| format!("joints[{j}].{name}");
    let kind = match raw.kind.get_ref().as_str() {
        "revolute" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        "fixed" => JointKind::Fixed,
        other => {
            let hint = did_you_mean(closest(other, ["revolute", "prismatic", "fixed"]));
            return Err(ctx.err(Some(raw.kind.span()), f("type"), format!("unknown joint type `{other}`{hint}; use \"revolute\", \"prismatic\" or \"fixed\"")));
        }
    };
    let (axis, axis_text) = axis(ch, raw, j, kind)?;
    let wrong = |span: std::ops::Range<usize>, field: &str, message: String| ctx.err(Some(span), f(field), message);
    if kind != JointKind::Revolute
        && let Some(a) = &raw.angle
    {
        return Err(wrong(a.span(), "angle", format!("a {} joint has no prescribed `angle`{}", kind.name(), if kind == JointKind::Prismatic { "; use `displacement`" } else { "" })));
    }
    if kind != JointKind::Prismatic
        && let Some(d) = &raw.displacement
    {
        return Err(wrong(d.span(), "displacement", format!("a {} joint has no prescribed `displacement`{}", kind.name(), if kind == JointKind::Revolute { "; use `angle`" } else { "" })));
    }
    let prescribed = raw.angle.as_ref().or(raw.displacement.as_ref());
    let motion = match (kind, &raw.coordinate, prescribed) {
        (JointKind::Fixed, Some(c), _) => return Err(wrong(c.span(), "coordinate", "a fixed joint has no coordinate; remove `coordinate` or make the joint revolute or prismatic".into())),
        (JointKind::Fixed, None, _) => Motion::None,
        (_, Some(c), Some(p)) => {
            return Err(wrong(p.span(), if raw.angle.is_some() { "angle" } else { "displacement" }, format!("the joint has both a coordinate `{}` and a prescribed motion; give one", c.get_ref())));
        }
        (_, Some(c), None) => {
            let ci = coordinates.iter().position(|k| &k.name == c.get_ref()).expect("checked in the topology pass");
            let unit = &coordinates[ci].unit;
            let expected = if kind == JointKind::Revolute { "rad" } else { "m" };
            if unit != expected {
                return Err(wrong(c.span(), "coordinate", format!("coordinate `{}` drives a {} joint, so its unit must be `{expected}`, not `{unit}`", c.get_ref(), kind.name())));
            }
            Motion::Coordinate(ci)
        }
        (_, None, Some(p)) => Motion::Prescribed(ch.of_time(p, &f(if raw.angle.is_some() { "angle" } else { "displacement" }))?),
        (_, None, None) => {
            let what = if kind == JointKind::Revolute { "`angle`" } else { "`displacement`" };
            return Err(wrong(raw.kind.span(), "coordinate", format!("a {} joint needs a `coordinate` (a degree of freedom) or a prescribed {what} (an expression of t)", kind.name())));
        }
    };
    let preset = ch.optional_scalar(&raw.preset, &f("preset"))?;
    if kind == JointKind::Fixed
        && let Some(p) = &raw.preset
    {
        return Err(wrong(p.span(), "preset", "a fixed joint does not move; use `sweep`, `prelag`, `precone`, `droop` or `twist` to orient it".into()));
    }
    let (offset, _) = ch.optional_vector(&raw.offset, &f("offset"))?;
    let turn = |a: &Option<Spanned<Scalar>>, b: &Option<Spanned<Scalar>>, fa: &str, fb: &str| -> Result<Option<Ast>, FileError> {
        let a = ch.optional_scalar(a, &f(fa))?.map(|v| v.ast).filter(|x| !is_zero(x));
        let b = ch.optional_scalar(b, &f(fb))?.map(|v| v.ast).filter(|x| !is_zero(x));
        Ok(match (a, b) {
            (None, None) => None,
            (Some(a), None) => Some(a),
            (None, Some(b)) => Some(Ast::Neg(Box::new(b))),
            (Some(a), Some(b)) => Some(Ast::Sub(Box::new(a), Box::new(b))),
        })
    };
    let lag_turn = turn(&raw.prelag, &raw.sweep, "prelag", "sweep")?;
    let flap_turn = turn(&raw.precone, &raw.droop, "precone", "droop")?;
    let pitch_turn = ch.optional_scalar(&raw.twist, &f("twist"))?.map(|v| v.ast).filter(|x| !is_zero(x));
    let free = matches!(motion, Motion::Coordinate(_));
    let spring = match &raw.spring {
        None => None,
        Some(s) if !free => return Err(wrong(s.span(), "spring", "only a joint with a coordinate can have a spring".into())),
        Some(s) => {
            let spec = s.get_ref();
            match (&spec.stiffness, &spec.potential) {
                (Some(k), None) => {
                    let stiffness = ch.scalar(k, &f("spring.stiffness"))?.ast;
                    let rest = ch.optional_scalar(&spec.rest, &f("spring.rest"))?.map(|v| v.ast).filter(|x| !is_zero(x));
                    Some(JointSpring::Linear { stiffness, rest })
                }
                (None, Some(v)) => {
                    if let Some(r) = &spec.rest {
                        return Err(wrong(r.span(), "spring.rest", "`rest` belongs to a linear spring (`stiffness`); write the rest value into the `potential`".into()));
                    }
                    let field = f("spring.potential");
                    let ast = ctx.expr(v, &field)?;
                    ch.names.check(ctx, v, &ast, &field, Allowed::Kinematic)?;
                    let own = match motion {
                        Motion::Coordinate(ci) => coordinates[ci].name.as_str(),
                        _ => unreachable!("free joint"),
                    };
                    for (name, offset) in ast.symbols() {
                        let at = v.span().start + 1 + offset;
                        if name == "t" {
                            return Err(ctx.err(Some(at..at + 1), field, "a spring potential may not depend on time `t`"));
                        }
                        if name != own && coordinates.iter().any(|c| c.name == name) {
                            return Err(ctx.err(Some(at..at + 1), field, format!("a joint's spring potential depends on its own coordinate `{own}` only, not on `{name}`")));
                        }
                    }
                    Some(JointSpring::Potential(ast))
                }
                (Some(_), Some(p)) => return Err(wrong(p.span(), "spring", "give either `stiffness` (a linear spring) or `potential`, not both".into())),
                (None, None) => return Err(wrong(s.span(), "spring", "a spring needs `stiffness` (with an optional `rest`) or a `potential`".into())),
            }
        }
    };
    let damper = match &raw.damper {
        None => None,
        Some(d) if !free => return Err(wrong(d.span(), "damper", "only a joint with a coordinate can have a damper".into())),
        Some(d) => Some(ch.scalar(d, &f("damper"))?.ast).filter(|x| !is_zero(x)),
    };
    Ok(Joint {
        name: raw.name.get_ref().clone(),
        parent,
        kind,
        axis,
        axis_text,
        motion,
        preset: preset.map(|v| v.ast).filter(|x| !is_zero(x)),
        offset,
        lag_turn,
        flap_turn,
        pitch_turn,
        spring,
        damper,
    })
}

impl Tree {
    /// Bodies at or beyond joint `k` (its child and the child's descendants).
    pub fn subtree(&self, k: usize) -> Vec<usize> {
        let mut out = vec![k];
        for b in k + 1..self.bodies.len() {
            if self.joints[b].parent.is_some_and(|p| out.contains(&p)) {
                out.push(b);
            }
        }
        out
    }

    /// The joint that a coordinate drives.
    pub fn joint_of(&self, coordinate: usize) -> Option<usize> {
        self.joints.iter().position(|j| matches!(j.motion, Motion::Coordinate(c) if c == coordinate))
    }

    /// Whether every body is a point mass (no rotational inertia).
    pub fn point_masses_only(&self) -> bool {
        self.bodies.iter().all(|b| b.inertia.is_zero())
    }
}


