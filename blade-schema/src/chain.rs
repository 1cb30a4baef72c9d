//! Chain descriptions: a `[chain]` of hinged links instead of explicit points.
//!
//! This module validates a chain; the derivation expands it into positions
//! (`codegen`, see `docs/model-description.md`, "Chains", for the convention).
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
//! coordinate is the elevation of its link above the rotor plane. Springs and
//! dampers act on the `q_i`.

use std::collections::HashSet;

use toml::Spanned;

use crate::error::FileError;
use crate::expr::Ast;
use crate::limits::MAX_SEGMENTS;
use crate::names::{check_identifier, Allowed, Coordinate, Ctx, Names, Parameter, SymbolKind};
use crate::raw::{RawAxis, RawBody, RawChain, RawCoordinate, RawDescription, RawJoint, RawJointSpring, RawLink, RawVector, Scalar};
pub use crate::tree::Hinge;
use crate::tree::{Inertia, Tree, GROUND};

/// A validated chain.
#[derive(Debug, Clone)]
pub struct Chain {
    /// Rotor axis to the first hinge (m), parameters only.
    pub hub_radius: Ast,
    /// Point mass at the first hinge (kg), if any.
    pub hub_mass: Option<Ast>,
    /// Rotor speed (rad/s), parameters only.
    pub rotor_speed: Ast,
    /// Convention of the flap angles.
    pub flap_angles: FlapAngles,
    /// The links, root to tip (one coordinate each, in order).
    pub links: Vec<Link>,
    /// The tree the chain stands for in relative angles ([`Chain::tree`]).
    tree: Option<Tree>,
}

/// How flap coordinates are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlapAngles {
    /// Each hinge angle relative to the inboard link (the default).
    Relative,
    /// A flap coordinate is the elevation of its link above the rotor plane
    /// (the paper's Flap-Flap convention).
    Absolute,
}

/// A validated link; its coordinate is the link's index in [`Chain::links`].
#[derive(Debug, Clone)]
pub struct Link {
    /// Kind of hinge.
    pub hinge: Hinge,
    /// Hinge to the link's mass (m), parameters only.
    pub hinge_to_mass: Ast,
    /// Hinge to the next hinge (m), absent on the last link.
    pub hinge_to_next: Option<Ast>,
    /// Mass (kg).
    pub mass: Ast,
    /// Torsional spring (N m/rad).
    pub spring: Ast,
    /// Torsional damper (N m s/rad).
    pub damper: Ast,
    /// Equilibrium offset of the coordinate (rad), absent when zero.
    pub offset: Option<Ast>,
    /// Sweep of the link before its hinge (rad), absent when zero.
    pub sweep: Option<Ast>,
    /// Principal moments of inertia about the mass point in the link frame
    /// (`x` chordwise, `y` along the link, `z` normal; kg m^2), absent for a point mass.
    pub inertia: Option<Inertia>,
}

/// A chain gives its own coordinates, points, masses, springs and dampers.
pub(crate) fn refuse_explicit_sections(ctx: &Ctx, raw: &RawDescription, chain: &RawChain) -> Result<(), FileError> {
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
    if chain.links.len() > MAX_SEGMENTS {
        return Err(ctx.err(Some(chain.links[MAX_SEGMENTS].hinge.span()), "chain.links", format!("the chain has {} links; at most {MAX_SEGMENTS} are accepted", chain.links.len())));
    }
    Ok(())
}

/// The coordinates of the links, registered in the shared namespace.
pub(crate) fn coordinates(ctx: &Ctx, chain: &RawChain, names: &mut Names, seen: &mut HashSet<String>) -> Result<Vec<Coordinate>, FileError> {
    let mut out = Vec::new();
    for (i, link) in chain.links.iter().enumerate() {
        let field = format!("chain.links[{i}].coordinate");
        check_identifier(ctx, &link.coordinate, &field)?;
        let name = link.coordinate.get_ref();
        if !seen.insert(name.clone()) {
            return Err(ctx.err(Some(link.coordinate.span()), field, format!("duplicate name `{name}`")));
        }
        names.kinds.insert(name.clone(), SymbolKind::Coordinate);
        let kind = hinge(ctx, link, "chain.links", i)?.name();
        out.push(Coordinate {
            name: name.clone(),
            label: if link.label.is_empty() { format!("{kind} angle of link {}", i + 1) } else { link.label.clone() },
            unit: "rad".into(),
            forcible: link.forcible,
        });
    }
    Ok(out)
}

/// The hinge of link `i` of the links at `field` (`chain.links`, `rotor.blade.chain.links`).
fn hinge(ctx: &Ctx, link: &RawLink, field: &str, i: usize) -> Result<Hinge, FileError> {
    let name = link.hinge.get_ref();
    Hinge::named(name).ok_or_else(|| ctx.err(Some(link.hinge.span()), format!("{field}[{i}].hinge"), format!("unknown hinge type `{name}`; use \"lag\", \"flap\" or \"pitch\"")))
}

/// The bodies and joints of a chain's links: its one layout, written as a tree, for a `[chain]`
/// ([`Chain::tree`]) and for a rotor's `[rotor.blade.chain]` template alike.
pub(crate) struct LinkTree {
    /// One coordinate per link, in order.
    pub(crate) coordinates: Vec<RawCoordinate>,
    /// `link_1` .. `link_N`.
    pub(crate) bodies: Vec<RawBody>,
    /// `hinge_1` .. `hinge_N`.
    pub(crate) joints: Vec<RawJoint>,
}

/// `-(text)` as a scalar: a number negated, an expression wrapped.
fn negated(s: &Spanned<String>) -> Spanned<Scalar> {
    let text = s.get_ref().trim();
    let value = match text.parse::<f64>() {
        Ok(v) => Scalar::Number(-v),
        Err(_) => Scalar::Text(format!("-({text})")),
    };
    Spanned::new(s.span(), value)
}

/// `(0, -length, 0)`: a distance along the link (every link points along `-y` of its frame).
fn along(s: &Spanned<String>) -> RawVector {
    Spanned::new(s.span(), vec![Spanned::new(s.span(), Scalar::Number(0.0)), negated(s), Spanned::new(s.span(), Scalar::Number(0.0))])
}

fn text(s: &Spanned<String>) -> Spanned<Scalar> {
    Spanned::new(s.span(), Scalar::Text(s.get_ref().clone()))
}

/// Whether an expression is the number zero (no spring, no damper).
fn is_zero_text(s: &Spanned<String>) -> bool {
    s.get_ref().trim().parse::<f64>().is_ok_and(|v| v == 0.0)
}

/// The layout of `links` hinged at `hub_radius` from the origin of body `parent`, the one
/// convention of chains (`docs/model-description.md`, "Chains"): link `i` (from 1) is body
/// `link_i` on the revolute joint `hinge_i` about its hinge's axis ([`Hinge::axis`]), at
/// `(0, -hinge_to_next)` of the previous link (`(0, -hub_radius, 0)` in `parent` for the
/// first), swept by `sweep` (a fixed turn about the lag axis before the hinge), turning by
/// `offset + q_i`, with its mass at `(0, -hinge_to_mass, 0)` and its principal inertia in the
/// link frame, its spring and damper on `q_i`. Refuses an unknown hinge and a missing
/// `hinge_to_next`, named at `field` (`chain.links`, `rotor.blade.chain.links`).
pub(crate) fn link_tree(ctx: &Ctx, links: &[RawLink], hub_radius: &Spanned<String>, parent: &str, field: &str) -> Result<LinkTree, FileError> {
    let n = links.len();
    let mut out = LinkTree { coordinates: Vec::with_capacity(n), bodies: Vec::with_capacity(n), joints: Vec::with_capacity(n) };
    let mut previous: Option<&RawLink> = None;
    for (i, link) in links.iter().enumerate() {
        let hinge = hinge(ctx, link, field, i)?;
        if link.hinge_to_next.is_none() && i + 1 < n {
            return Err(ctx.err(Some(link.coordinate.span()), format!("{field}[{i}].hinge_to_next"), "missing `hinge_to_next`: the distance from this hinge to the next one (m)"));
        }
        out.coordinates.push(RawCoordinate { name: link.coordinate.clone(), label: link.label.clone(), unit: "rad".to_owned(), forcible: link.forcible });
        let body = format!("link_{}", i + 1);
        out.bodies.push(RawBody { name: Spanned::new(link.coordinate.span(), body.clone()), mass: Some(text(&link.mass)), com: Some(along(&link.hinge_to_mass)), inertia: link.inertia.clone(), products: None, note: link.note.clone() });
        let (joint_parent, offset) = match previous {
            None => (parent.to_owned(), along(hub_radius)),
            Some(p) => (format!("link_{i}"), along(p.hinge_to_next.as_ref().expect("checked above"))),
        };
        let at = link.hinge.span();
        out.joints.push(RawJoint {
            axis: Some(Spanned::new(at.clone(), RawAxis::Named(hinge.name().to_owned()))),
            coordinate: Some(link.coordinate.clone()),
            preset: link.offset.as_ref().map(text),
            offset: Some(offset),
            sweep: link.sweep.as_ref().map(text),
            spring: (!is_zero_text(&link.spring)).then(|| Spanned::new(link.spring.span(), RawJointSpring { stiffness: Some(text(&link.spring)), rest: None, potential: None })),
            damper: (!is_zero_text(&link.damper)).then(|| text(&link.damper)),
            ..RawJoint::bare(format!("hinge_{}", i + 1), joint_parent, body, "revolute", at.clone())
        });
        previous = Some(link);
    }
    Ok(out)
}

/// The tree a `[chain]` stands for in relative angles: the ground turns the hub about `+z` by
/// `rotor_speed * t` (joint `spin`, body `hub`, with the hub mass at the first hinge), and the
/// links hang from the hub ([`link_tree`]); validated as any tree.
fn chain_tree(ctx: &Ctx, raw: &RawDescription, chain: &RawChain, names: &Names, coordinates: &[Coordinate], parameters: &[Parameter]) -> Result<Tree, FileError> {
    let links = link_tree(ctx, &chain.links, &chain.hub_radius, "hub", "chain.links")?;
    let at = chain.rotor_speed.span();
    let hub = RawBody {
        name: Spanned::new(at.clone(), "hub".to_owned()),
        mass: chain.hub_mass.as_ref().map(text),
        com: Some(along(&chain.hub_radius)),
        inertia: None,
        products: None,
        note: "the hub; its mass sits at the first hinge".to_owned(),
    };
    let spin = RawJoint {
        axis: Some(Spanned::new(at.clone(), RawAxis::Named("z".to_owned()))),
        angle: Some(Spanned::new(at.clone(), format!("({})*t", chain.rotor_speed.get_ref().trim()))),
        ..RawJoint::bare("spin".to_owned(), GROUND.to_owned(), "hub".to_owned(), "revolute", at.clone())
    };
    let tree = RawDescription { bodies: std::iter::once(hub).chain(links.bodies).collect(), joints: std::iter::once(spin).chain(links.joints).collect(), chain: None, ..raw.clone() };
    crate::tree::validate(ctx, &tree, names, coordinates, parameters)
}

/// A parameter-only expression of the chain, checked and evaluated at the defaults.
struct Constant {
    ast: Ast,
    value: f64,
}

fn constant(ctx: &Ctx, names: &Names, parameters: &[Parameter], value: &Spanned<String>, field: &str) -> Result<Constant, FileError> {
    let ast = ctx.expr(value, field)?;
    names.check(ctx, value, &ast, field, Allowed::Constants)?;
    let v = ast.eval(&|n| parameters.iter().find(|p| p.name == n).map(|p| p.default));
    match v {
        Some(v) if v.is_finite() => Ok(Constant { ast, value: v }),
        _ => Err(ctx.err(Some(value.span()), field, "the expression has no finite value with the default parameters")),
    }
}

fn non_negative(ctx: &Ctx, c: &Constant, value: &Spanned<String>, field: &str, what: &str) -> Result<(), FileError> {
    if c.value < 0.0 {
        return Err(ctx.err(Some(value.span()), field, format!("{what} must not be negative; it is {} with the default parameters", crate::Num(c.value))));
    }
    Ok(())
}

fn is_zero(a: &Ast) -> bool {
    matches!(a, Ast::Num(v) if *v == 0.0)
}

/// Validates the links: expressions, lengths, masses, inertias, and that every
/// coordinate moves a mass (or, for a pitch hinge, an inertia).
pub(crate) fn validate(ctx: &Ctx, raw_description: &RawDescription, chain: &RawChain, names: &Names, coordinates: &[Coordinate], parameters: &[Parameter]) -> Result<Chain, FileError> {
    let flap_angles = match chain.flap_angles.as_ref().map(|s| (s.get_ref().as_str(), s.span())) {
        None | Some(("relative", _)) => FlapAngles::Relative,
        Some(("absolute", _)) => FlapAngles::Absolute,
        Some((other, span)) => {
            return Err(ctx.err(Some(span), "chain.flap_angles", format!("unknown convention `{other}`; use \"relative\" or \"absolute\"")));
        }
    };
    let hub_radius = constant(ctx, names, parameters, &chain.hub_radius, "chain.hub_radius")?;
    non_negative(ctx, &hub_radius, &chain.hub_radius, "chain.hub_radius", "the hub radius")?;
    let rotor_speed = constant(ctx, names, parameters, &chain.rotor_speed, "chain.rotor_speed")?;
    let n = chain.links.len();

    let mut links = Vec::with_capacity(n);
    let mut values = Vec::with_capacity(n);
    let mut pitch_inertias = Vec::with_capacity(n);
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
        let (inertia, pitch_inertia) = match &raw.inertia {
            None => (None, 0.0),
            Some(v) => {
                let field = f("inertia");
                if flap_angles == FlapAngles::Absolute {
                    return Err(ctx.err(Some(v.span()), field, "link inertia needs relative angles; remove `flap_angles = \"absolute\"`"));
                }
                let items = v.get_ref();
                if items.len() != 3 {
                    return Err(ctx.err(Some(v.span()), field, format!("expected the 3 principal moments [Ix, Iy, Iz] of the link frame, got {}", items.len())));
                }
                let mut asts = Vec::new();
                let mut vals = [0.0; 3];
                for (k, item) in items.iter().enumerate() {
                    let fk = format!("{field}[{k}]");
                    let ast = ctx.scalar(item, &fk)?;
                    if let crate::raw::Scalar::Text(t) = item.get_ref() {
                        names.check(ctx, &Spanned::new(item.span(), t.clone()), &ast, &fk, Allowed::Constants)?;
                    }
                    match ast.eval(&|n| parameters.iter().find(|p| p.name == n).map(|p| p.default)) {
                        Some(x) if x.is_finite() => vals[k] = x,
                        _ => return Err(ctx.err(Some(item.span()), fk, "the expression has no finite value with the default parameters")),
                    }
                    asts.push(ast);
                }
                crate::tree::check_principal(vals).map_err(|m| ctx.err(Some(v.span()), field.clone(), m))?;
                if mass.value <= 0.0 && vals.iter().any(|x| *x != 0.0) {
                    return Err(ctx.err(Some(v.span()), field, "a link with rotational inertia needs a positive mass"));
                }
                let [xx, yy, zz]: [Ast; 3] = asts.try_into().expect("three moments");
                let z = || Ast::Num(0.0);
                (Some(Inertia { xx, yy, zz, xy: z(), xz: z(), yz: z() }).filter(|i| !i.is_zero()), vals[1])
            }
        };
        let hinge_kind = hinge(ctx, raw, "chain.links", i)?;
        if hinge_kind == Hinge::Pitch && flap_angles == FlapAngles::Absolute {
            return Err(ctx.err(Some(raw.hinge.span()), f("hinge"), "pitch hinges need relative angles; remove `flap_angles = \"absolute\"`"));
        }
        values.push((r.value, l.as_ref().map_or(0.0, |l| l.value), mass.value));
        pitch_inertias.push(pitch_inertia);
        links.push(Link {
            hinge: hinge_kind,
            hinge_to_mass: r.ast,
            hinge_to_next: l.map(|l| l.ast),
            mass: mass.ast,
            spring,
            damper,
            offset: offset.filter(|a| !is_zero(a)),
            sweep: sweep.filter(|a| !is_zero(a)),
            inertia,
        });
    }
    // Every coordinate must move a mass: some mass at or beyond its hinge at a
    // non-zero distance (lengths are non-negative, so distances add).
    for (i, coordinate) in coordinates.iter().enumerate() {
        if links[i].hinge == Hinge::Pitch {
            // The masses sit on the link axis: only pitch inertia turns with the hinge.
            if !pitch_inertias[i..].iter().any(|x| *x > 0.0) {
                return Err(ctx.err(
                    Some(chain.links[i].hinge.span()),
                    format!("chain.links[{i}].hinge"),
                    format!("pitch coordinate `{}` moves nothing: the masses sit on the link axis and no link from here outwards has a pitch inertia (`inertia = [Ix, Iy, Iz]` with Iy > 0)", coordinate.name),
                ));
            }
            continue;
        }
        let mut distance = 0.0;
        let mut moves = false;
        for &(r, l, m) in values.iter().skip(i) {
            if m > 0.0 && distance + r > 0.0 {
                moves = true;
                break;
            }
            distance += l;
        }
        if !moves {
            let raw = &chain.links[i];
            let (span, field) = if i + 1 == n { (raw.hinge_to_mass.span(), format!("chain.links[{i}].hinge_to_mass")) } else { (raw.coordinate.span(), format!("chain.links[{i}]")) };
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
    let hub_mass = match &chain.hub_mass {
        Some(hm) => {
            let m = constant(ctx, names, parameters, hm, "chain.hub_mass")?;
            non_negative(ctx, &m, hm, "chain.hub_mass", "the hub mass")?;
            (!is_zero(&m.ast)).then_some(m.ast)
        }
        None => None,
    };
    let tree = match flap_angles {
        FlapAngles::Relative => Some(chain_tree(ctx, raw_description, chain, names, coordinates, parameters)?),
        FlapAngles::Absolute => None,
    };
    Ok(Chain { hub_radius: hub_radius.ast, hub_mass, rotor_speed: rotor_speed.ast, flap_angles, links, tree })
}

impl Chain {
    /// The tree this chain stands for, in the relative-angle convention (`None` for
    /// `flap_angles = "absolute"`, whose coordinates are not joint angles): see [`link_tree`].
    pub fn tree(&self) -> Option<Tree> {
        self.tree.clone()
    }

    /// The number of runs of consecutive rotations about the same axis in the
    /// relative-angle convention, the hub's rotation about `z` being the first:
    /// a sweep (about `z`) or a hinge about the other axis starts a new run.
    ///
    /// The closed-form derivation expands each run into compound angles; its
    /// size grows exponentially with the number of runs, so chains with more
    /// than [`crate::limits::MAX_ROTATION_RUNS`] runs are derived recursively.
    pub fn rotation_runs(&self) -> usize {
        self.rotations().filter(|r| r.new_run).count()
    }

    /// The chain's rotations in the relative-angle convention, root to tip: the hub's spin
    /// (about the lag axis), then for each link its sweep (a fixed turn about the lag axis), if
    /// any, and its hinge; each marked when it starts a new run (its axis is not the previous
    /// rotation's). Consecutive rotations about one axis add their angles: the closed form's
    /// compound angles are the runs (`codegen`'s mechanics), and their number decides whether
    /// the closed form applies ([`Chain::rotation_runs`]).
    pub fn rotations(&self) -> impl Iterator<Item = Rotation<'_>> {
        let spin = Rotation { turn: Turn::Spin, axis: Hinge::Lag, new_run: true };
        let mut axis = Hinge::Lag;
        let steps = self.links.iter().enumerate().flat_map(move |(i, link)| {
            let mut out = Vec::with_capacity(2);
            if let Some(angle) = &link.sweep {
                out.push(Rotation { turn: Turn::Sweep { link: i, angle }, axis: Hinge::Lag, new_run: axis != Hinge::Lag });
                axis = Hinge::Lag;
            }
            out.push(Rotation { turn: Turn::Hinge { link: i }, axis: link.hinge, new_run: axis != link.hinge });
            axis = link.hinge;
            out
        });
        std::iter::once(spin).chain(steps)
    }
}

/// One rotation of a chain ([`Chain::rotations`]).
#[derive(Debug, Clone, Copy)]
pub struct Rotation<'a> {
    /// What turns.
    pub turn: Turn<'a>,
    /// About which axis ([`Hinge::axis`]).
    pub axis: Hinge,
    /// Whether it starts a run (its axis is not the previous rotation's).
    pub new_run: bool,
}

/// What a [`Rotation`] is.
#[derive(Debug, Clone, Copy)]
pub enum Turn<'a> {
    /// The hub's spin, `rotor_speed * t`.
    Spin,
    /// Link `link`'s sweep, a fixed turn by `-angle` about the lag axis.
    Sweep {
        /// The link.
        link: usize,
        /// The sweep angle (rad).
        angle: &'a Ast,
    },
    /// Link `link`'s hinge, turning by `offset + q`.
    Hinge {
        /// The link (and its coordinate).
        link: usize,
    },
}

impl Chain {
    /// Whether the closed-form (expanded) derivation can derive the chain:
    /// point masses on lag and flap hinges, in absolute angles or in at most
    /// [`crate::limits::MAX_ROTATION_RUNS`] runs of relative angles.
    pub fn closed_form_admissible(&self) -> bool {
        let simple = self.links.iter().all(|l| l.hinge != Hinge::Pitch && l.inertia.is_none());
        simple && (self.flap_angles == FlapAngles::Absolute || self.rotation_runs() <= crate::limits::MAX_ROTATION_RUNS)
    }
}
