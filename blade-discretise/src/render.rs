//! The discretised blade as a model description ([`RawDescription`]) and its TOML text.

use blade_schema::raw::{unspanned, RawChain, RawDescription, RawGravity, RawLink, RawModel, RawParameter};

use crate::hencky::Discretisation;
use crate::properties::{BladeProperties, Root};

/// Where a description came from, for its header comment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    /// The inputs, e.g. ``the blade file `x.toml` with --segments 4``.
    pub inputs: String,
    /// The command that regenerates the file.
    pub regenerate: String,
}

/// Writes the chain description (TOML text, deterministic).
pub fn render(p: &BladeProperties, chain: &Discretisation, origin: &Origin) -> String {
    let n = p.segments;
    let mut s = String::new();
    for line in [
        format!("Written by `blade chain` from {}.", origin.inputs),
        format!("Regenerate: {}", origin.regenerate),
        format!(
            "Discretisation (Hencky bar chain): N = {n} rigid links of length D = L/{n}; link i carries m_i = integral of m over segment i at its centre of mass; joint springs k = 1/integral(dr/EI) between neighbouring segment mid-points (EI/D; clamped root 2*EI(0)/D)."
        ),
        if p.hinges.has_pitch() {
            "Torsion: pitch springs 1/integral(dr/GJ) in the same way; the segment's pitch inertia I_p = integral of i_p over the segment, as a thin flat section lumped at its centre: inertia [0, I_p, I_p].".to_owned()
        } else {
            String::new()
        },
        "See docs/model-description.md, \"Discretising a blade: `blade chain`\". Edit the blade, not this file.".to_owned(),
        if chain.symbolic { "Blade properties (SI units) are parameters: change them with `--set`.".to_owned() } else { "Blade parameters, then one parameter per link value computed from the blade's table (change them with `--set`).".to_owned() },
    ] {
        if line.is_empty() {
            continue;
        }
        s.push_str(&comment(&line));
        s.push('\n');
    }
    s.push('\n');
    // Serialising a value of plain structs of strings and numbers cannot fail.
    s.push_str(&toml::to_string(&description(p, chain)).unwrap_or_default());
    s
}

/// The chain as a model description (the schema's [`RawDescription`]), which
/// [`render`] serialises.
pub fn description(p: &BladeProperties, chain: &Discretisation) -> RawDescription {
    let n = p.segments;
    let summary = format!(
        "{}: {n} segment{}, {} hinges, {} root (Hencky chain)",
        p.summary.as_deref().unwrap_or(if chain.symbolic { "Uniform blade" } else { "Blade" }),
        if n == 1 { "" } else { "s" },
        p.hinges.name(),
        p.root.name()
    );
    let parameters = chain
        .parameters
        .iter()
        .map(|prm| RawParameter { name: unspanned(prm.name.clone()), default: unspanned(prm.default), unit: prm.unit.to_owned(), meaning: prm.meaning.clone(), note: prm.note.clone().unwrap_or_default() })
        .collect();
    let links = chain
        .links
        .iter()
        .map(|link| {
            let j = link.joint;
            let at = if chain.symbolic { position_text(j - 1, n) } else { format!("{:?} m", link.position) };
            let joint = if j == 1 {
                match p.root {
                    Root::Clamped => "root joint, clamped: spring over the elastic length D/2".to_owned(),
                    Root::Hinged => "root joint, hinged: root spring".to_owned(),
                }
            } else {
                "spring over the spacing D between the neighbouring mid-points".to_owned()
            };
            let seg_end = if chain.symbolic { position_text(j, n) } else { format!("{:?} m", link.end) };
            let carries = link.mass.value != 0.0 || chain.links.iter().rev().find(|l| l.joint == j).is_some_and(|l| l.coordinate == link.coordinate);
            let note = if !carries {
                format!("Joint {j} of {n}, {} hinge at r = {at} (massless, zero-length link; the next hinge of the joint follows); {joint}.", link.hinge.name())
            } else {
                format!("Joint {j} of {n}, {} hinge at r = {at}: segment {at} .. {seg_end}; {joint}.", link.hinge.name())
            };
            let label = if j == 1 { format!("{} angle at the root", link.hinge.name()) } else { format!("{} angle at joint {j} (r = {at}), relative to the inboard link", link.hinge.name()) };
            RawLink {
                note,
                hinge: unspanned(link.hinge.name().to_owned()),
                coordinate: unspanned(link.coordinate.clone()),
                label,
                hinge_to_mass: unspanned(link.hinge_to_mass.text.clone()),
                hinge_to_next: link.hinge_to_next.as_ref().map(|v| unspanned(v.text.clone())),
                mass: unspanned(link.mass.text.clone()),
                spring: unspanned(link.spring.text.clone()),
                damper: unspanned(link.damper.text.clone()),
                offset: None,
                sweep: None,
                inertia: link.inertia.as_ref().map(|i| unspanned(i.iter().map(|v| unspanned(blade_schema::raw::Scalar::Text(v.text.clone()))).collect())),
                forcible: true,
            }
        })
        .collect();
    RawDescription {
        model: RawModel {
            name: unspanned(p.name.clone()),
            summary,
            reference: "Hencky's bar chain (lumped masses at segment mid-points, joint springs EI/D) of an Euler-Bernoulli beam; written by `blade chain`".to_owned(),
            rotor_speed: None,
        },
        coordinates: Vec::new(),
        parameters,
        points: Vec::new(),
        masses: Vec::new(),
        gravity: Some(RawGravity { acceleration: unspanned("g".to_owned()), direction: unspanned([0.0, 0.0, -1.0]) }),
        springs: Vec::new(),
        dampers: Vec::new(),
        chain: Some(RawChain {
            hub_radius: unspanned("a".to_owned()),
            hub_mass: None,
            flap_angles: Some(unspanned("relative".to_owned())),
            rotor_speed: unspanned("Omega".to_owned()),
            links,
        }),
        bodies: Vec::new(),
        joints: Vec::new(),
        rotor: None,
        aerodynamics: None,
    }
}

/// `i L / n` written exactly and reduced (`0`, `L/4`, `3*L/4`, `L`).
pub(crate) fn position_text(i: usize, n: usize) -> String {
    fn gcd(a: usize, b: usize) -> usize {
        if b == 0 { a } else { gcd(b, a % b) }
    }
    if i == 0 {
        return "0".into();
    }
    let g = gcd(i, n);
    match (i / g, n / g) {
        (1, 1) => "L".into(),
        (1, b) => format!("L/{b}"),
        (a, 1) => format!("{a}*L"),
        (a, b) => format!("{a}*L/{b}"),
    }
}

/// A TOML comment line (`# text`), with control characters replaced.
fn comment(text: &str) -> String {
    let clean: String = text.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    format!("# {clean}")
}

