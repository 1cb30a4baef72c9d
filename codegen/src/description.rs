//! Model descriptions: the TOML files in `blade-models/models/` that users edit.
//!
//! Parsing is two-stage: serde reads the TOML into raw structs that keep the
//! source span of every expression, then [`validate`] checks names, symbols,
//! expressions and defaults and produces a [`Description`] whose expressions are
//! parsed [`Ast`]s. Every error names the file, the line and column, the field
//! path (`points[3].x`) and what is wrong. See `docs/model-description.md` for
//! the reference.

use std::collections::{BTreeMap, HashSet};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use crate::expr::{self, Ast, Func};

pub mod chain;

/// A validated model description.
#[derive(Debug, Clone)]
pub struct Description {
    /// File the description was read from.
    pub path: PathBuf,
    /// Registry name, a Rust identifier (`lag_flap`).
    pub name: String,
    /// One-line summary.
    pub summary: String,
    /// Free-text reference (paper equations).
    pub reference: String,
    /// Generalised coordinates in equation order.
    pub coordinates: Vec<CoordinateDesc>,
    /// Parameters in declaration order.
    pub parameters: Vec<ParameterDesc>,
    /// Points with resolved inertial positions (vector sums already expanded).
    pub points: Vec<PointDesc>,
    /// Point masses.
    pub masses: Vec<MassDesc>,
    /// Uniform gravity, if any.
    pub gravity: Option<GravityDesc>,
    /// Torsional springs on coordinates.
    pub springs: Vec<SpringDesc>,
    /// Rayleigh dampers on coordinates.
    pub dampers: Vec<DamperDesc>,
    /// For chains: the compound hinge angles the positions are written in.
    pub compound: Option<CompoundAngles>,
}

/// Compound hinge angles of a chain (see [`chain`]): the positions of a chain
/// description are written in angles `phi_k = offset_k + q_k + phi_previous(k)`,
/// the accumulated angle of a run of hinges about the same axis, so that the
/// kinetic energy stays compact. `phi = S (q + offset)` with `S` unit lower
/// triangular; the derivation works in `phi` and the emitted code maps back with
/// `M_q = S^T M_phi S`, `F_q = S^T F_phi`.
#[derive(Debug, Clone)]
pub struct CompoundAngles {
    /// Names of the compound angles in positions, one per coordinate (`phi__beta_1`).
    pub names: Vec<String>,
    /// The previous coordinate of the same run, if any.
    pub previous: Vec<Option<usize>>,
    /// Equilibrium offsets (rad, parameters only), if any.
    pub offsets: Vec<Option<Ast>>,
}

/// A generalised coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateDesc {
    /// Identifier.
    pub name: String,
    /// Human-readable label.
    pub label: String,
    /// Unit (normally `rad`).
    pub unit: String,
    /// Whether an external generalised force may act on it.
    pub forcible: bool,
}

/// A parameter with its default value.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterDesc {
    /// Identifier.
    pub name: String,
    /// Default value in `unit`.
    pub default: f64,
    /// SI unit.
    pub unit: String,
    /// One-line meaning.
    pub meaning: String,
    /// Optional note (sources, alternative values).
    pub note: String,
}

/// A named point with its inertial position.
#[derive(Debug, Clone)]
pub struct PointDesc {
    /// Identifier.
    pub name: String,
    /// Inertial position `[x, y, z]` (m), after expanding vector sums.
    pub position: [Ast; 3],
}

/// A point mass.
#[derive(Debug, Clone)]
pub struct MassDesc {
    /// Index into [`Description::points`].
    pub point: usize,
    /// Mass expression (kg), parameters only.
    pub mass: Ast,
}

/// Uniform gravity.
#[derive(Debug, Clone)]
pub struct GravityDesc {
    /// Magnitude of the acceleration (m/s^2), parameters only.
    pub acceleration: Ast,
    /// Unit direction in the inertial frame (normalised on reading).
    pub direction: [f64; 3],
}

/// A torsional spring `V = k/2 (q - rest)^2`.
#[derive(Debug, Clone)]
pub struct SpringDesc {
    /// Index into [`Description::coordinates`].
    pub coordinate: usize,
    /// Stiffness (N m/rad), parameters only.
    pub stiffness: Ast,
    /// Rest angle (rad), parameters only; `0` when absent.
    pub rest: Option<Ast>,
}

/// A Rayleigh damper `D = c/2 q'^2`.
#[derive(Debug, Clone)]
pub struct DamperDesc {
    /// Index into [`Description::coordinates`].
    pub coordinate: usize,
    /// Coefficient (N m s/rad), parameters only.
    pub coefficient: Ast,
}

/// An error in a description file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DescriptionError {
    /// The file.
    pub file: PathBuf,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// Field path (`points[2].x`), empty for file-level problems.
    pub field: String,
    /// What is wrong and, where possible, how to fix it.
    pub message: String,
}

impl fmt::Display for DescriptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": field `{}`: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for DescriptionError {}

// ---------------------------------------------------------------------------
// Raw TOML structure.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDescription {
    model: RawModel,
    #[serde(default)]
    coordinates: Vec<RawCoordinate>,
    #[serde(default)]
    parameters: Vec<RawParameter>,
    #[serde(default)]
    points: Vec<RawPoint>,
    #[serde(default)]
    masses: Vec<RawMass>,
    gravity: Option<RawGravity>,
    #[serde(default)]
    springs: Vec<RawSpring>,
    #[serde(default)]
    dampers: Vec<RawDamper>,
    chain: Option<chain::RawChain>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    name: Spanned<String>,
    #[serde(default)]
    summary: String,
    #[serde(default)]
    reference: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCoordinate {
    name: Spanned<String>,
    #[serde(default)]
    label: String,
    #[serde(default = "default_angle_unit")]
    unit: String,
    #[serde(default)]
    forcible: bool,
}

fn default_angle_unit() -> String {
    "rad".to_owned()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameter {
    name: Spanned<String>,
    default: Spanned<f64>,
    #[serde(default)]
    unit: String,
    #[serde(default)]
    meaning: String,
    #[serde(default)]
    note: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPoint {
    name: Spanned<String>,
    x: Option<Spanned<String>>,
    y: Option<Spanned<String>>,
    z: Option<Spanned<String>>,
    sum: Option<Spanned<Vec<Spanned<String>>>>,
    #[serde(default)]
    #[allow(dead_code)]
    note: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMass {
    point: Spanned<String>,
    mass: Spanned<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGravity {
    acceleration: Spanned<String>,
    #[serde(default = "default_gravity_direction")]
    direction: Spanned<[f64; 3]>,
}

fn default_gravity_direction() -> Spanned<[f64; 3]> {
    Spanned::new(0..0, [0.0, 0.0, -1.0])
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpring {
    coordinate: Spanned<String>,
    stiffness: Spanned<String>,
    rest: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDamper {
    coordinate: Spanned<String>,
    coefficient: Spanned<String>,
}

// ---------------------------------------------------------------------------
// Validation.

/// Names a user may not take: the time symbol, constants, functions, and
/// single letters the computer-algebra system reserves.
pub const RESERVED_NAMES: [&str; 10] = ["t", "pi", "e", "i", "sin", "cos", "tan", "exp", "log", "sqrt"];

/// Reads and validates a description file.
pub fn load(path: &Path) -> Result<Description, DescriptionError> {
    let text = std::fs::read_to_string(path).map_err(|e| DescriptionError {
        file: path.to_owned(),
        line: None,
        column: None,
        field: String::new(),
        message: format!("cannot read the file: {e}"),
    })?;
    parse_str(path, &text)
}

/// Parses and validates description text; `path` is used in messages only.
pub fn parse_str(path: &Path, text: &str) -> Result<Description, DescriptionError> {
    let ctx = Ctx { file: path, text };
    let raw: RawDescription = toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map(|s| ctx.line_col(s.start)).unzip();
        DescriptionError {
            file: path.to_owned(),
            line,
            column,
            field: String::new(),
            message: format!("invalid TOML: {}", e.message()),
        }
    })?;
    validate(&ctx, raw)
}

struct Ctx<'a> {
    file: &'a Path,
    text: &'a str,
}

impl Ctx<'_> {
    fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, col)
    }

    fn err(&self, span: Option<Range<usize>>, field: impl Into<String>, message: impl Into<String>) -> DescriptionError {
        let (line, column) = match span {
            Some(s) if s.end > 0 => {
                let (l, c) = self.line_col(s.start);
                (Some(l), Some(c))
            }
            _ => (None, None),
        };
        DescriptionError { file: self.file.to_owned(), line, column, field: field.into(), message: message.into() }
    }

    /// Parses an expression field; errors point inside the string literal.
    fn expr(&self, value: &Spanned<String>, field: &str) -> Result<Ast, DescriptionError> {
        let span = value.span();
        expr::parse(value.get_ref()).map_err(|e| {
            // The span covers the quoted literal; the text starts one byte later.
            let at = span.start + 1 + e.offset;
            self.err(Some(at..at + 1), field, format!("syntax error: {}", e.message))
        })
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Coordinate,
    Parameter,
}

/// Which symbols an expression may mention.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Allowed {
    /// Parameters only (masses, stiffnesses).
    Constants,
    /// Parameters, coordinates and `t` (positions).
    Kinematic,
}

struct Names {
    kinds: BTreeMap<String, Kind>,
}

impl Names {
    fn check(&self, ctx: &Ctx, value: &Spanned<String>, ast: &Ast, field: &str, allowed: Allowed) -> Result<(), DescriptionError> {
        for (name, offset) in ast.symbols() {
            let at = value.span().start + 1 + offset;
            let span = Some(at..at + 1);
            match (self.kinds.get(name), allowed) {
                (Some(Kind::Parameter), _) => {}
                (Some(Kind::Coordinate), Allowed::Kinematic) => {}
                (Some(Kind::Coordinate), Allowed::Constants) => {
                    return Err(ctx.err(span, field, format!("`{name}` is a coordinate; this field may only use parameters")));
                }
                (None, Allowed::Kinematic) if name == "t" => {}
                (None, Allowed::Constants) if name == "t" => {
                    return Err(ctx.err(span, field, "this field may not depend on time `t`"));
                }
                (None, _) => {
                    let hint = closest(name, self.kinds.keys().map(String::as_str))
                        .map(|c| format!(" (did you mean `{c}`?)"))
                        .unwrap_or_else(|| " (declare it under [[parameters]] or [[coordinates]])".to_owned());
                    return Err(ctx.err(span, field, format!("unknown symbol `{name}`{hint}")));
                }
            }
        }
        Ok(())
    }
}

fn check_identifier(ctx: &Ctx, name: &Spanned<String>, field: &str) -> Result<(), DescriptionError> {
    let s = name.get_ref();
    let span = Some(name.span());
    let valid = s.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !valid {
        return Err(ctx.err(span, field, format!("`{s}` is not a valid name (a letter, then letters, digits or `_`)")));
    }
    if s.ends_with('_') || s.contains("__") {
        return Err(ctx.err(span, field, format!("`{s}` may not end with `_` or contain `__` (reserved for generated names)")));
    }
    if RESERVED_NAMES.contains(&s.as_str()) {
        return Err(ctx.err(span, field, format!("`{s}` is reserved (time, a constant or a function); choose another name")));
    }
    Ok(())
}

fn validate(ctx: &Ctx, raw: RawDescription) -> Result<Description, DescriptionError> {
    let name = raw.model.name.get_ref().clone();
    check_identifier(ctx, &raw.model.name, "model.name")?;
    if name.chars().any(|c| c.is_ascii_uppercase()) {
        return Err(ctx.err(Some(raw.model.name.span()), "model.name", "model names are snake_case (lower-case letters, digits, `_`)"));
    }

    // Names of coordinates and parameters share one namespace.
    let mut names = Names { kinds: BTreeMap::new() };
    let mut seen: HashSet<String> = HashSet::new();
    if let Some(chain) = &raw.chain {
        chain::refuse_explicit_sections(ctx, &raw, chain)?;
    } else if raw.coordinates.is_empty() {
        return Err(ctx.err(None, "coordinates", "a model needs at least one [[coordinates]] entry (or a [chain])"));
    }
    let mut coordinates = Vec::new();
    if let Some(chain) = &raw.chain {
        coordinates = chain::coordinates(ctx, chain, &mut names, &mut seen)?;
    }
    for (i, c) in raw.coordinates.iter().enumerate() {
        let field = format!("coordinates[{i}].name");
        check_identifier(ctx, &c.name, &field)?;
        if !seen.insert(c.name.get_ref().clone()) {
            return Err(ctx.err(Some(c.name.span()), field, format!("duplicate name `{}`", c.name.get_ref())));
        }
        names.kinds.insert(c.name.get_ref().clone(), Kind::Coordinate);
        coordinates.push(CoordinateDesc {
            name: c.name.get_ref().clone(),
            label: if c.label.is_empty() { c.name.get_ref().clone() } else { c.label.clone() },
            unit: c.unit.clone(),
            forcible: c.forcible,
        });
    }
    let mut parameters = Vec::new();
    for (i, p) in raw.parameters.iter().enumerate() {
        let field = format!("parameters[{i}].name");
        check_identifier(ctx, &p.name, &field)?;
        let pname = p.name.get_ref();
        if !seen.insert(pname.clone()) {
            let what = if names.kinds.get(pname) == Some(&Kind::Coordinate) { "a coordinate" } else { "another parameter" };
            return Err(ctx.err(Some(p.name.span()), field, format!("duplicate name `{pname}`: already used by {what}")));
        }
        let value = *p.default.get_ref();
        let dfield = format!("parameters[{i}].default");
        if !value.is_finite() {
            return Err(ctx.err(Some(p.default.span()), dfield, format!("default of `{pname}` must be a finite number")));
        }
        // A length may be zero (a hub radius, an offset); a mass may not.
        if p.unit == "m" && value < 0.0 {
            return Err(ctx.err(Some(p.default.span()), dfield, format!("`{pname}` is a length (m); its default must not be negative, got {value}")));
        }
        if p.unit == "kg" && value <= 0.0 {
            return Err(ctx.err(Some(p.default.span()), dfield, format!("`{pname}` is a mass (kg); its default must be positive, got {value}")));
        }
        names.kinds.insert(pname.clone(), Kind::Parameter);
        parameters.push(ParameterDesc {
            name: pname.clone(),
            default: value,
            unit: p.unit.clone(),
            meaning: p.meaning.clone(),
            note: p.note.clone(),
        });
    }

    let gravity = gravity(ctx, &raw, &names)?;
    if let Some(chain) = &raw.chain {
        let expanded = chain::expand(ctx, chain, &names, &coordinates, &parameters)?;
        return Ok(Description {
            path: ctx.file.to_owned(),
            name,
            summary: raw.model.summary,
            reference: raw.model.reference,
            coordinates,
            parameters,
            points: expanded.points,
            masses: expanded.masses,
            gravity,
            springs: expanded.springs,
            dampers: expanded.dampers,
            compound: Some(expanded.compound),
        });
    }

    // Points, in order; sums may refer to earlier points only.
    if raw.points.is_empty() {
        return Err(ctx.err(None, "points", "a model needs at least one [[points]] entry"));
    }
    let mut points: Vec<PointDesc> = Vec::new();
    let mut point_names: HashSet<String> = HashSet::new();
    for (i, p) in raw.points.iter().enumerate() {
        let field = format!("points[{i}].name");
        check_identifier(ctx, &p.name, &field)?;
        let pname = p.name.get_ref().clone();
        if seen.contains(&pname) || !point_names.insert(pname.clone()) {
            return Err(ctx.err(Some(p.name.span()), field, format!("duplicate name `{pname}`")));
        }
        let has_xyz = p.x.is_some() || p.y.is_some() || p.z.is_some();
        let position = match (&p.sum, has_xyz) {
            (Some(_), true) => {
                return Err(ctx.err(Some(p.name.span()), format!("points[{i}]"), "give either `x`, `y`, `z` or `sum`, not both"));
            }
            (None, false) => {
                return Err(ctx.err(Some(p.name.span()), format!("points[{i}]"), "missing position: give `x`, `y`, `z` (expressions) or `sum` (a list of earlier points)"));
            }
            (None, true) => {
                let mut comps = Vec::with_capacity(3);
                for (axis, value) in [("x", &p.x), ("y", &p.y), ("z", &p.z)] {
                    let f = format!("points[{i}].{axis}");
                    let Some(value) = value else {
                        return Err(ctx.err(Some(p.name.span()), f, format!("missing `{axis}` component (write \"0\" for zero)")));
                    };
                    let ast = ctx.expr(value, &f)?;
                    names.check(ctx, value, &ast, &f, Allowed::Kinematic)?;
                    comps.push(ast);
                }
                let [x, y, z]: [Ast; 3] = comps.try_into().expect("three components");
                [x, y, z]
            }
            (Some(sum), false) => {
                if sum.get_ref().is_empty() {
                    return Err(ctx.err(Some(sum.span()), format!("points[{i}].sum"), "an empty sum; list at least one earlier point"));
                }
                let mut acc: Option<[Ast; 3]> = None;
                for (k, term) in sum.get_ref().iter().enumerate() {
                    let Some(found) = points.iter().find(|q| &q.name == term.get_ref()) else {
                        let hint = closest(term.get_ref(), points.iter().map(|q| q.name.as_str()))
                            .map(|c| format!(" (did you mean `{c}`?)"))
                            .unwrap_or_default();
                        return Err(ctx.err(Some(term.span()), format!("points[{i}].sum[{k}]"), format!("`{}` is not an earlier point{hint}", term.get_ref())));
                    };
                    acc = Some(match acc {
                        None => found.position.clone(),
                        Some([x, y, z]) => {
                            let [fx, fy, fz] = found.position.clone();
                            [add(x, fx), add(y, fy), add(z, fz)]
                        }
                    });
                }
                acc.expect("non-empty sum")
            }
        };
        points.push(PointDesc { name: pname, position });
    }

    if raw.masses.is_empty() {
        return Err(ctx.err(None, "masses", "a model needs at least one [[masses]] entry"));
    }
    let mut masses = Vec::new();
    for (i, m) in raw.masses.iter().enumerate() {
        let field = format!("masses[{i}].point");
        let Some(point) = points.iter().position(|p| &p.name == m.point.get_ref()) else {
            let hint = closest(m.point.get_ref(), points.iter().map(|q| q.name.as_str()))
                .map(|c| format!(" (did you mean `{c}`?)"))
                .unwrap_or_default();
            return Err(ctx.err(Some(m.point.span()), field, format!("unknown point `{}`{hint}", m.point.get_ref())));
        };
        let f = format!("masses[{i}].mass");
        let mass = ctx.expr(&m.mass, &f)?;
        names.check(ctx, &m.mass, &mass, &f, Allowed::Constants)?;
        let value = mass.eval(&|n| parameters.iter().find(|p| p.name == n).map(|p| p.default));
        if !value.is_some_and(|v| v.is_finite() && v > 0.0) {
            return Err(ctx.err(Some(m.mass.span()), f, format!("the mass must be positive with the default parameters, got {}", value.map_or("no value".into(), |v| v.to_string()))));
        }
        masses.push(MassDesc { point, mass });
    }

    let coordinate_index = |name: &Spanned<String>, field: &str| -> Result<usize, DescriptionError> {
        coordinates.iter().position(|c| &c.name == name.get_ref()).ok_or_else(|| {
            let hint = closest(name.get_ref(), coordinates.iter().map(|c| c.name.as_str()))
                .map(|c| format!(" (did you mean `{c}`?)"))
                .unwrap_or_default();
            ctx.err(Some(name.span()), field, format!("unknown coordinate `{}`{hint}", name.get_ref()))
        })
    };
    let mut springs = Vec::new();
    for (i, s) in raw.springs.iter().enumerate() {
        let coordinate = coordinate_index(&s.coordinate, &format!("springs[{i}].coordinate"))?;
        let f = format!("springs[{i}].stiffness");
        let stiffness = ctx.expr(&s.stiffness, &f)?;
        names.check(ctx, &s.stiffness, &stiffness, &f, Allowed::Constants)?;
        let rest = match &s.rest {
            None => None,
            Some(r) => {
                let f = format!("springs[{i}].rest");
                let ast = ctx.expr(r, &f)?;
                names.check(ctx, r, &ast, &f, Allowed::Constants)?;
                Some(ast)
            }
        };
        springs.push(SpringDesc { coordinate, stiffness, rest });
    }
    let mut dampers = Vec::new();
    for (i, d) in raw.dampers.iter().enumerate() {
        let coordinate = coordinate_index(&d.coordinate, &format!("dampers[{i}].coordinate"))?;
        let f = format!("dampers[{i}].coefficient");
        let coefficient = ctx.expr(&d.coefficient, &f)?;
        names.check(ctx, &d.coefficient, &coefficient, &f, Allowed::Constants)?;
        dampers.push(DamperDesc { coordinate, coefficient });
    }

    // Every coordinate must move some mass, or the mass matrix is singular.
    for (i, c) in coordinates.iter().enumerate() {
        let moves_mass = masses.iter().any(|m| points[m.point].position.iter().any(|e| e.mentions(&c.name)));
        if !moves_mass {
            return Err(ctx.err(
                Some(raw.coordinates[i].name.span()),
                format!("coordinates[{i}]"),
                format!("coordinate `{}` appears in no position of a point that carries a mass, so its mass matrix row would be zero", c.name),
            ));
        }
    }

    Ok(Description {
        path: ctx.file.to_owned(),
        name,
        summary: raw.model.summary,
        reference: raw.model.reference,
        coordinates,
        parameters,
        points,
        masses,
        gravity,
        springs,
        dampers,
        compound: None,
    })
}

fn gravity(ctx: &Ctx, raw: &RawDescription, names: &Names) -> Result<Option<GravityDesc>, DescriptionError> {
    let Some(g) = &raw.gravity else { return Ok(None) };
    let f = "gravity.acceleration";
    let acceleration = ctx.expr(&g.acceleration, f)?;
    names.check(ctx, &g.acceleration, &acceleration, f, Allowed::Constants)?;
    let d = *g.direction.get_ref();
    let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(ctx.err(Some(g.direction.span()), "gravity.direction", "the direction must be a non-zero finite vector [x, y, z]"));
    }
    Ok(Some(GravityDesc { acceleration, direction: d.map(|c| c / norm) }))
}

fn add(a: Ast, b: Ast) -> Ast {
    Ast::Add(Box::new(a), Box::new(b))
}

/// The closest name by edit distance, if close enough to be a typo.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1) + 1;
    candidates
        .into_iter()
        .map(|c| (levenshtein(&name.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(ca != *cb);
            cur[j + 1] = (prev[j] + cost).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Functions an expression may call, for the reference documentation.
pub fn known_functions() -> Vec<&'static str> {
    Func::ALL.iter().map(|f| f.name()).collect()
}
