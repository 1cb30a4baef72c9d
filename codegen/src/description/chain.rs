//! Chain descriptions: a `[chain]` of hinged links instead of explicit points.
//!
//! # Convention
//!
//! The hub turns at `Omega` about `+z`; `u0 = (0, -1, 0)`; `Rz(p)`, `Rx(p)` are
//! right-handed rotations. The first hinge is at `h_1 = a Rz(Omega t) u0` (the
//! hub mass, if any, sits there). With relative angles (the default)
//!
//! ```text
//! R_0 = Rz(Omega t),  R_i = R_{i-1} Rz(-gamma_i) H_i(offset_i + q_i),
//! H = Rz(q) for a lag hinge, Rx(-q) for a flap hinge,
//! d_i = R_i u0,  mass_i = h_i + r_i d_i,  h_{i+1} = h_i + l_i d_i.
//! ```
//!
//! With `flap_angles = "absolute"` (the paper's Flap-Flap convention) a flap
//! coordinate is the elevation of its link above the rotor plane:
//! `d_i = Rz(Omega t + sum_{lag j <= i} (offset_j + q_j) - sum_{j <= i} gamma_i) Rx(-(offset_f + q_f)) u0`,
//! `f` the last flap link up to `i`. Springs and dampers act on the `q_i`.
//!
//! # Compound angles
//!
//! Consecutive rotations about the same axis are merged, and each link's
//! position is written in the accumulated angle of its run
//! (`phi_i = offset_i + q_i + phi_previous`). A flap chain without sweep offsets
//! is then a planar chain in absolute link angles, whose kinetic energy has
//! `O(N^2)` terms per mass instead of the nested angle-sum expansions of
//! relative angles. See [`super::CompoundAngles`].

use std::collections::HashSet;

use serde::Deserialize;
use toml::Spanned;

use super::{check_identifier, Allowed, CompoundAngles, CoordinateDesc, Ctx, DamperDesc, DescriptionError, Kind, MassDesc, Names, ParameterDesc, PointDesc, RawDescription, SpringDesc};
use crate::expr::{Ast, Func};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawChain {
    hub_radius: Spanned<String>,
    hub_mass: Option<Spanned<String>>,
    rotor_speed: Spanned<String>,
    #[serde(default)]
    flap_angles: Option<Spanned<String>>,
    #[serde(default)]
    links: Vec<RawLink>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLink {
    hinge: Spanned<String>,
    coordinate: Spanned<String>,
    #[serde(default)]
    label: String,
    hinge_to_mass: Spanned<String>,
    hinge_to_next: Option<Spanned<String>>,
    mass: Spanned<String>,
    spring: Spanned<String>,
    damper: Spanned<String>,
    offset: Option<Spanned<String>>,
    sweep: Option<Spanned<String>>,
    #[serde(default = "yes")]
    forcible: bool,
}

fn yes() -> bool {
    true
}

/// Most runs of same-axis rotations a relative-angle chain may have (the hub's
/// rotation counts as the first run): three lag-flap alternations.
pub const MAX_ROTATION_RUNS: usize = 6;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Hinge {
    Lag,
    Flap,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    Z,
    X,
}

/// What a chain expands to.
pub(super) struct Expanded {
    pub points: Vec<PointDesc>,
    pub masses: Vec<MassDesc>,
    pub springs: Vec<SpringDesc>,
    pub dampers: Vec<DamperDesc>,
    pub compound: CompoundAngles,
}

/// A chain gives its own coordinates, points, masses, springs and dampers.
pub(super) fn refuse_explicit_sections(ctx: &Ctx, raw: &RawDescription, chain: &RawChain) -> Result<(), DescriptionError> {
    let given = [
        ("coordinates", !raw.coordinates.is_empty()),
        ("points", !raw.points.is_empty()),
        ("masses", !raw.masses.is_empty()),
        ("springs", !raw.springs.is_empty()),
        ("dampers", !raw.dampers.is_empty()),
    ];
    if let Some((section, _)) = given.iter().find(|(_, g)| *g) {
        return Err(ctx.err(
            None,
            *section,
            format!("a [chain] description takes its coordinates, masses, springs and dampers from [[chain.links]]; remove the [[{section}]] entries"),
        ));
    }
    if chain.links.is_empty() {
        return Err(ctx.err(Some(chain.rotor_speed.span()), "chain.links", "the chain has no links; add at least one [[chain.links]] entry"));
    }
    Ok(())
}

/// The coordinates of the links, registered in the shared namespace.
pub(super) fn coordinates(ctx: &Ctx, chain: &RawChain, names: &mut Names, seen: &mut HashSet<String>) -> Result<Vec<CoordinateDesc>, DescriptionError> {
    let mut out = Vec::new();
    for (i, link) in chain.links.iter().enumerate() {
        let field = format!("chain.links[{i}].coordinate");
        check_identifier(ctx, &link.coordinate, &field)?;
        let name = link.coordinate.get_ref();
        if !seen.insert(name.clone()) {
            return Err(ctx.err(Some(link.coordinate.span()), field, format!("duplicate name `{name}`")));
        }
        names.kinds.insert(name.clone(), Kind::Coordinate);
        let kind = match hinge(ctx, link, i)? {
            Hinge::Lag => "lag",
            Hinge::Flap => "flap",
        };
        out.push(CoordinateDesc {
            name: name.clone(),
            label: if link.label.is_empty() { format!("{kind} angle of link {}", i + 1) } else { link.label.clone() },
            unit: "rad".into(),
            forcible: link.forcible,
        });
    }
    Ok(out)
}

fn hinge(ctx: &Ctx, link: &RawLink, i: usize) -> Result<Hinge, DescriptionError> {
    match link.hinge.get_ref().as_str() {
        "lag" => Ok(Hinge::Lag),
        "flap" => Ok(Hinge::Flap),
        other => Err(ctx.err(Some(link.hinge.span()), format!("chain.links[{i}].hinge"), format!("unknown hinge type `{other}`; use \"lag\" or \"flap\""))),
    }
}

/// A parameter-only expression of the chain, checked and evaluated at the defaults.
struct Constant {
    ast: Ast,
    value: f64,
}

fn constant(ctx: &Ctx, names: &Names, parameters: &[ParameterDesc], value: &Spanned<String>, field: &str) -> Result<Constant, DescriptionError> {
    let ast = ctx.expr(value, field)?;
    names.check(ctx, value, &ast, field, Allowed::Constants)?;
    let v = ast.eval(&|n| parameters.iter().find(|p| p.name == n).map(|p| p.default));
    match v {
        Some(v) if v.is_finite() => Ok(Constant { ast, value: v }),
        _ => Err(ctx.err(Some(value.span()), field, "the expression has no finite value with the default parameters")),
    }
}

fn non_negative(ctx: &Ctx, c: &Constant, value: &Spanned<String>, field: &str, what: &str) -> Result<(), DescriptionError> {
    if c.value < 0.0 {
        return Err(ctx.err(Some(value.span()), field, format!("{what} must not be negative; it is {} with the default parameters", c.value)));
    }
    Ok(())
}

/// Expands the links into positions in compound angles (see the module docs).
pub(super) fn expand(ctx: &Ctx, chain: &RawChain, names: &Names, coordinates: &[CoordinateDesc], parameters: &[ParameterDesc]) -> Result<Expanded, DescriptionError> {
    let absolute = match chain.flap_angles.as_ref().map(|s| (s.get_ref().as_str(), s.span())) {
        None | Some(("relative", _)) => false,
        Some(("absolute", _)) => true,
        Some((other, span)) => {
            return Err(ctx.err(Some(span), "chain.flap_angles", format!("unknown convention `{other}`; use \"relative\" or \"absolute\"")));
        }
    };
    let hub_radius = constant(ctx, names, parameters, &chain.hub_radius, "chain.hub_radius")?;
    non_negative(ctx, &hub_radius, &chain.hub_radius, "chain.hub_radius", "the hub radius")?;
    let omega = constant(ctx, names, parameters, &chain.rotor_speed, "chain.rotor_speed")?;
    let n = chain.links.len();

    struct Link {
        hinge: Hinge,
        r: Constant,
        l: Option<Constant>,
        mass: Constant,
        spring: Ast,
        damper: Ast,
        offset: Option<Ast>,
        sweep: Option<Ast>,
    }
    let mut links = Vec::with_capacity(n);
    for (i, raw) in chain.links.iter().enumerate() {
        let f = |name: &str| format!("chain.links[{i}].{name}");
        let r = constant(ctx, names, parameters, &raw.hinge_to_mass, &f("hinge_to_mass"))?;
        non_negative(ctx, &r, &raw.hinge_to_mass, &f("hinge_to_mass"), "`hinge_to_mass` (a length)")?;
        let l = match &raw.hinge_to_next {
            Some(v) => {
                let c = constant(ctx, names, parameters, v, &f("hinge_to_next"))?;
                non_negative(ctx, &c, v, &f("hinge_to_next"), "`hinge_to_next` (a length)")?;
                Some(c)
            }
            None if i + 1 < n => {
                return Err(ctx.err(Some(raw.coordinate.span()), f("hinge_to_next"), "missing `hinge_to_next`: the distance from this hinge to the next one (m)"));
            }
            None => None,
        };
        let mass = constant(ctx, names, parameters, &raw.mass, &f("mass"))?;
        non_negative(ctx, &mass, &raw.mass, &f("mass"), "the mass")?;
        let spring = constant(ctx, names, parameters, &raw.spring, &f("spring"))?.ast;
        let damper = constant(ctx, names, parameters, &raw.damper, &f("damper"))?.ast;
        let offset = raw.offset.as_ref().map(|v| constant(ctx, names, parameters, v, &f("offset")).map(|c| c.ast)).transpose()?;
        let sweep = raw.sweep.as_ref().map(|v| constant(ctx, names, parameters, v, &f("sweep")).map(|c| c.ast)).transpose()?;
        links.push(Link { hinge: hinge(ctx, raw, i)?, r, l, mass, spring, damper, offset: offset.filter(|a| !is_zero(a)), sweep: sweep.filter(|a| !is_zero(a)) });
    }
    // Every coordinate must move a mass: some mass at or beyond its hinge at a
    // non-zero distance (lengths are non-negative, so distances add).
    for (i, coordinate) in coordinates.iter().enumerate() {
        let mut distance = 0.0;
        let mut moves = false;
        for link in links.iter().skip(i) {
            if link.mass.value > 0.0 && distance + link.r.value > 0.0 {
                moves = true;
                break;
            }
            distance += link.l.as_ref().map_or(0.0, |l| l.value);
        }
        if !moves {
            let raw = &chain.links[i];
            let (span, field) = if i + 1 == n {
                (raw.hinge_to_mass.span(), format!("chain.links[{i}].hinge_to_mass"))
            } else {
                (raw.coordinate.span(), format!("chain.links[{i}]"))
            };
            return Err(ctx.err(
                Some(span),
                field,
                format!(
                    "coordinate `{}` moves no mass with the default parameters (every mass from this link outwards is zero or sits on the hinge); give a positive mass and a positive `hinge_to_mass`",
                    coordinate.name
                ),
            ));
        }
    }

    // Compound angles and the rotation runs of each link.
    let phi_names: Vec<String> = coordinates.iter().map(|c| format!("phi__{}", c.name)).collect();
    let phi = |k: usize| Ast::Sym { name: phi_names[k].clone(), offset: 0 };
    let omega_t = mul(omega.ast.clone(), Ast::Sym { name: "t".into(), offset: 0 });
    let mut previous = vec![None; n];
    let mut directions: Vec<[Ast; 3]> = Vec::with_capacity(n);
    // A run: axis, fixed (parameter or time) angle terms, the last link in it.
    struct Run {
        axis: Axis,
        fixed: Vec<Ast>,
        last: Option<usize>,
    }
    let run_angle = |run: &Run| -> Ast {
        let mut a = run.fixed.iter().cloned().fold(num(0.0), add);
        if let Some(k) = run.last {
            a = match run.axis {
                Axis::Z => add(a, phi(k)),
                Axis::X => sub(a, phi(k)),
            };
        }
        a
    };
    let mut runs = vec![Run { axis: Axis::Z, fixed: vec![omega_t.clone()], last: None }];
    let (mut last_lag, mut last_flap) = (None, None);
    let mut sweeps: Vec<Ast> = Vec::new();
    for (i, link) in links.iter().enumerate() {
        if absolute {
            if let Some(g) = &link.sweep {
                sweeps.push(neg(g.clone()));
            }
            match link.hinge {
                Hinge::Lag => {
                    previous[i] = last_lag;
                    last_lag = Some(i);
                }
                Hinge::Flap => last_flap = Some(i),
            }
            let mut fixed = vec![omega_t.clone()];
            fixed.extend(sweeps.iter().cloned());
            let mut rs = vec![Run { axis: Axis::Z, fixed, last: last_lag }];
            if last_flap.is_some() {
                rs.push(Run { axis: Axis::X, fixed: Vec::new(), last: last_flap });
            }
            directions.push(rotate(rs.iter().map(|r| (r.axis, run_angle(r)))));
            continue;
        }
        if let Some(g) = &link.sweep {
            match runs.last_mut() {
                Some(r) if r.axis == Axis::Z => r.fixed.push(neg(g.clone())),
                _ => runs.push(Run { axis: Axis::Z, fixed: vec![neg(g.clone())], last: None }),
            }
        }
        let axis = match link.hinge {
            Hinge::Lag => Axis::Z,
            Hinge::Flap => Axis::X,
        };
        match runs.last_mut() {
            Some(r) if r.axis == axis => {
                previous[i] = r.last;
                r.last = Some(i);
            }
            _ => runs.push(Run { axis, fixed: Vec::new(), last: Some(i) }),
        }
        directions.push(rotate(runs.iter().map(|r| (r.axis, run_angle(r)))));
    }

    // Runs about alternating axes cannot be accumulated into compound angles; the
    // expanded equations grow exponentially with their number.
    if !absolute && runs.len() > MAX_ROTATION_RUNS {
        let i = chain.links.len() - 1;
        return Err(ctx.err(
            Some(chain.links[i].hinge.span()),
            "chain.links",
            format!(
                "the chain has {} runs of hinges about alternating axes (a lag hinge or a sweep after a flap hinge starts a new run); \
                 the expanded equations grow exponentially with the number of runs (measured: 6 runs derive in 2.5 s into 1.2 MB of Rust, \
                 8 runs in 45 s into 9.9 MB), so at most {MAX_ROTATION_RUNS} are accepted. Put the lag hinges and sweeps before the \
                 first flap hinge, use flap_angles = \"absolute\", or shorten the chain",
                runs.len()
            ),
        ));
    }

    // Positions: h_1 = a Rz(Omega t) u0; mass_i = h_i + r_i d_i; h_{i+1} = h_i + l_i d_i.
    let mut hinge_at = rotate([(Axis::Z, omega_t.clone())].into_iter()).map(|c| mul(hub_radius.ast.clone(), c));
    let mut points = Vec::new();
    let mut masses = Vec::new();
    if let Some(hm) = &chain.hub_mass {
        let m = constant(ctx, names, parameters, hm, "chain.hub_mass")?;
        non_negative(ctx, &m, hm, "chain.hub_mass", "the hub mass")?;
        if !is_zero(&m.ast) {
            points.push(PointDesc { name: "hub".into(), position: hinge_at.clone() });
            masses.push(MassDesc { point: points.len() - 1, mass: m.ast });
        }
    }
    let mut springs = Vec::new();
    let mut dampers = Vec::new();
    for (i, (link, d)) in links.iter().zip(&directions).enumerate() {
        let at = |len: &Ast| -> [Ast; 3] { [0, 1, 2].map(|k| add(hinge_at[k].clone(), mul(len.clone(), d[k].clone()))) };
        if !is_zero(&link.mass.ast) {
            points.push(PointDesc { name: format!("mass_{}", coordinates[i].name), position: at(&link.r.ast) });
            masses.push(MassDesc { point: points.len() - 1, mass: link.mass.ast.clone() });
        }
        if let Some(l) = &link.l {
            hinge_at = at(&l.ast);
        }
        if !is_zero(&link.spring) {
            springs.push(SpringDesc { coordinate: i, stiffness: link.spring.clone(), rest: None });
        }
        if !is_zero(&link.damper) {
            dampers.push(DamperDesc { coordinate: i, coefficient: link.damper.clone() });
        }
    }
    let offsets = links.iter().map(|l| l.offset.clone()).collect();
    Ok(Expanded { points, masses, springs, dampers, compound: CompoundAngles { names: phi_names, previous, offsets } })
}

/// `R_1 R_2 ... R_k u0` for rotations `(axis, angle)` listed left to right.
fn rotate(rotations: impl DoubleEndedIterator<Item = (Axis, Ast)>) -> [Ast; 3] {
    let mut v = [num(0.0), num(-1.0), num(0.0)];
    for (axis, angle) in rotations.rev() {
        let (s, c) = (Ast::Call(Func::Sin, Box::new(angle.clone())), Ast::Call(Func::Cos, Box::new(angle)));
        let [x, y, z] = v;
        v = match axis {
            Axis::Z => [sub(mul(c.clone(), x.clone()), mul(s.clone(), y.clone())), add(mul(s, x), mul(c, y)), z],
            Axis::X => [x, sub(mul(c.clone(), y.clone()), mul(s.clone(), z.clone())), add(mul(s, y), mul(c, z))],
        };
    }
    v
}

fn num(v: f64) -> Ast {
    Ast::Num(v)
}

fn is_zero(a: &Ast) -> bool {
    matches!(a, Ast::Num(v) if *v == 0.0)
}

fn is_one(a: &Ast) -> bool {
    matches!(a, Ast::Num(v) if *v == 1.0)
}

fn add(a: Ast, b: Ast) -> Ast {
    match (is_zero(&a), is_zero(&b)) {
        (true, _) => b,
        (_, true) => a,
        _ => Ast::Add(Box::new(a), Box::new(b)),
    }
}

fn neg(a: Ast) -> Ast {
    match a {
        Ast::Num(v) => Ast::Num(-v),
        Ast::Neg(inner) => *inner,
        other => Ast::Neg(Box::new(other)),
    }
}

fn sub(a: Ast, b: Ast) -> Ast {
    match (is_zero(&a), is_zero(&b)) {
        (_, true) => a,
        (true, _) => neg(b),
        _ => Ast::Sub(Box::new(a), Box::new(b)),
    }
}

fn mul(a: Ast, b: Ast) -> Ast {
    if is_zero(&a) || is_zero(&b) {
        return num(0.0);
    }
    match (&a, &b) {
        _ if is_one(&a) => b,
        _ if is_one(&b) => a,
        (Ast::Num(x), _) if *x == -1.0 => neg(b),
        (_, Ast::Num(y)) if *y == -1.0 => neg(a),
        _ => Ast::Mul(Box::new(a), Box::new(b)),
    }
}
