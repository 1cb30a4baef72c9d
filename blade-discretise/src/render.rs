//! The discretised blade as a model description ([`RawDescription`], a tree of bodies and
//! joints, or a rotor of such blades) and its TOML text.

use blade_schema::raw::{unspanned, RawAxis, RawBody, RawCoordinate, RawDescription, RawDiscretisation, RawGravity, RawJoint, RawJointSpring, RawModel, RawMomentum, RawParameter, RawPotential, RawRotor, RawRotorBlade, RawSection, RawAerodynamics, Scalar};
use nalgebra::Vector3;

use crate::properties::{BladeProperties, Field};
use crate::segments::{Discretisation, Dof, Group, Holding, Segment};

/// Where a description came from, for its header comment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    /// The inputs, e.g. ``the blade file `x.toml` with --segments 4``.
    pub inputs: String,
    /// The command that regenerates the file.
    pub regenerate: String,
}

/// The parameters of the description being written and how values are spelled.
struct Writer<'a> {
    p: &'a BladeProperties,
    parameters: Vec<RawParameter>,
    /// The blade is uniform and plain: values are expressions of the blade's parameters.
    symbolic: bool,
    /// The parameters of the hinges' dampers (`c_zeta_1`): on a rotor, one factor per blade
    /// each (`rotor.per_blade`), for a blade whose damper differs or has failed.
    hinge_dampers: Vec<String>,
}

fn text(s: impl Into<String>) -> Scalar {
    Scalar::Text(s.into())
}

fn sp<T>(v: T) -> toml::Spanned<T> {
    unspanned(v)
}

impl Writer<'_> {
    fn param(&mut self, name: &str, value: f64, unit: &str, meaning: &str) {
        if !self.parameters.iter().any(|p| p.name.get_ref() == name) {
            self.parameters.push(RawParameter { name: sp(name.to_owned()), default: sp(value), unit: unit.to_owned(), meaning: meaning.to_owned(), note: String::new() });
        }
    }

    /// A number of the description: `0` when it is zero (to rounding of `scale`), else a
    /// parameter of its own (decimal literals multiplied out by the exact derivation would
    /// exceed 128-bit rationals), negative lengths as `-name` (a length parameter is not
    /// negative).
    fn number(&mut self, name: &str, value: f64, scale: f64, unit: &str, meaning: &str) -> String {
        if value.abs() <= 1e-14 * scale.abs().max(f64::MIN_POSITIVE) || value == 0.0 {
            return "0".into();
        }
        if (unit == "m" || unit == "kg") && value < 0.0 {
            self.param(name, -value, unit, meaning);
            return format!("-{name}");
        }
        self.param(name, value, unit, meaning);
        name.to_owned()
    }

    fn vector(&mut self, prefix: &str, v: Vector3<f64>, unit: &str, meaning: &str) -> Vec<toml::Spanned<Scalar>> {
        let scale = v.amax();
        ["x", "y", "z"].iter().enumerate().map(|(k, axis)| sp(text(self.number(&format!("{prefix}{axis}"), v[k], scale, unit, &format!("{meaning}, {axis}"))))).collect()
    }
}

/// `L/N` written for a segment count.
fn over_n(what: &str, n: usize) -> String {
    if n == 1 { what.to_owned() } else { format!("{what}/{n}") }
}

fn body(w: &mut Writer, s: &Segment, n: usize) -> RawBody {
    let name = s.name.clone();
    if w.symbolic && name != "hub" {
        // m*L/N at L/(2N) along -y; the spanwise rod's m D^3/12 about x and z, the section's
        // polar inertia i_p D about y and z (a thin section: all of it about the normal).
        let pitch = w.p.sections.get(Field::PitchInertia).is_some();
        let rod = format!("m*L^3/{}", 12 * n * n * n);
        let ip = over_n("i_p*L", n);
        let (yy, zz) = if pitch { (ip.clone(), format!("{rod} + {ip}")) } else { ("0".into(), rod.clone()) };
        return RawBody {
            name: sp(name),
            mass: Some(sp(text(over_n("m*L", n)))),
            com: Some(sp(vec![sp(text("0")), sp(text(format!("-L/{}", 2 * n))), sp(text("0"))])),
            inertia: Some(sp(vec![sp(text(rod)), sp(text(yy)), sp(text(zz))])),
            products: None,
            note: format!("segment {} .. {} m", fmt(s.from), fmt(s.to)),
        };
    }
    let scale_i = s.inertia.amax();
    let i = s.inertia;
    let mass = w.number(&format!("m_{name}"), s.mass, s.mass, "kg", &format!("mass of `{name}`"));
    let com = w.vector(&format!("c_{name}_"), s.com, "m", &format!("centre of mass of `{name}` in its frame"));
    let mut inertia = Vec::new();
    for (k, axis) in [(0usize, "xx"), (1, "yy"), (2, "zz")] {
        inertia.push(sp(text(w.number(&format!("i_{name}_{axis}"), i[(k, k)], scale_i, "kg m^2", &format!("inertia of `{name}` about its centre of mass, {axis}")))));
    }
    let products: Vec<toml::Spanned<Scalar>> = [(0usize, 1usize, "xy"), (0, 2, "xz"), (1, 2, "yz")]
        .iter()
        .map(|&(a, b, axis)| sp(text(w.number(&format!("i_{name}_{axis}"), i[(a, b)], scale_i, "kg m^2", &format!("inertia tensor entry of `{name}`, {axis}")))))
        .collect();
    let any_product = products.iter().any(|p| matches!(p.get_ref(), Scalar::Text(t) if t != "0"));
    let massless = mass == "0" && inertia.iter().all(|v| matches!(v.get_ref(), Scalar::Text(t) if t == "0"));
    RawBody {
        name: sp(name),
        mass: (!massless).then(|| sp(text(mass))),
        com: (!massless).then(|| sp(com)),
        inertia: (!massless && inertia.iter().any(|v| matches!(v.get_ref(), Scalar::Text(t) if t != "0"))).then(|| sp(inertia)),
        products: (!massless && any_product).then(|| sp(products)),
        note: if s.name == "hub" { "masses inboard of the first joint, turning with the hub".into() } else { format!("segment {} .. {} m", fmt(s.from), fmt(s.to)) },
    }
}

/// A station for the notes: six significant digits, no trailing zeros.
fn fmt(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (5 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s };
    if s == "-0" { "0".into() } else { s }
}

/// The stiffness entry of rotations `a`, `b` of a group, as written.
fn stiffness_text(w: &mut Writer, g: &Group, a: usize, b: usize, names: &[&str], n: usize) -> String {
    let k = g.stiffness[a][b];
    let diag = g.stiffness[a][a].abs().max(g.stiffness[b][b].abs());
    if w.symbolic {
        if a != b {
            return "0".into();
        }
        let ei = match g.rotations().nth(a).map(|d| d.dof) {
            Some(Dof::Lag) => "EI_lag",
            Some(Dof::Flap) => "EI_flap",
            _ => "GJ",
        };
        let factor = if g.number == 1 { 2 * n } else { n };
        return format!("{factor}*{ei}/L");
    }
    w.number(&format!("k_{}_{}{}", g.number, names[a], if a == b { String::new() } else { format!("_{}", names[b]) }), k, diag, "N m/rad", &format!("joint {} stiffness ({} , {})", g.number, names[a], names[b]))
}

/// The rotation-vector components of a group of three elastic rotations (lag, flap, pitch
/// hinges in that order): `phi = q + 1/2 sum_{i<j} q_i q_j a_i x a_j`.
fn rotation_vector(q: [&str; 3]) -> [String; 3] {
    let [l, f, p] = q;
    [format!("({l} + 0.5*{f}*{p})"), format!("({f} - 0.5*{l}*{p})"), format!("({p} + 0.5*{l}*{f})")]
}

fn joints_of(w: &mut Writer, g: &Group, parent: &str, child: &str, n: usize, potentials: &mut Vec<RawPotential>) -> Vec<RawJoint> {
    let mut out = Vec::new();
    let names: Vec<&str> = g.rotations().map(|d| d.dof.axis()).collect();
    let coupled = g.rotation_vector || (0..names.len()).any(|a| (0..names.len()).any(|b| a != b && g.stiffness[a][b] != 0.0));
    for (k, d) in g.dofs.iter().enumerate() {
        let last = k + 1 == g.dofs.len();
        let name = format!("j{}_{}", g.number, if d.dof == Dof::Axial { "axial" } else { d.dof.axis() });
        let this_child = if last { child.to_owned() } else { format!("{name}_frame") };
        let this_parent = if k == 0 { parent.to_owned() } else { format!("j{}_{}_frame", g.number, if g.dofs[k - 1].dof == Dof::Axial { "axial" } else { g.dofs[k - 1].dof.axis() }) };
        let mut j = RawJoint::bare(name, this_parent, this_child, if d.dof == Dof::Axial { "prismatic" } else { "revolute" }, 0..0);
        j.axis = Some(sp(RawAxis::Named(d.dof.axis().to_owned())));
        j.coordinate = Some(sp(d.coordinate.clone()));
        if k == 0 {
            let offset: Vec<toml::Spanned<Scalar>> = if w.symbolic {
                let y = if g.number == 1 { "-a".to_owned() } else { format!("-{}", over_n("L", n)) };
                vec![sp(text("0")), sp(text(y)), sp(text("0"))]
            } else {
                let v = w.vector(&format!("o_{}_", g.number), g.offset, "m", &format!("joint {} in its parent's frame", g.number));
                if v.iter().all(|s| matches!(s.get_ref(), Scalar::Text(t) if t == "0")) { Vec::new() } else { v }
            };
            j.offset = (!offset.is_empty()).then(|| sp(offset));
            let [a, b, c] = g.turns;
            let collective = g.number == 1 && w.p.collective_at_root();
            if let Some((param, value)) = &g.sweep_parameter {
                w.param(param, *value, "rad", "sweep angle at the kink (aft positive)");
                j.sweep = Some(sp(text(param.clone())));
            } else {
                let s = w.number(&format!("prelag_{}", g.number), a, 1.0, "rad", &format!("joint {} frame: turn about the lag axis", g.number));
                if s != "0" {
                    j.prelag = Some(sp(text(s)));
                }
            }
            let s = w.number(&format!("precone_{}", g.number), b, 1.0, "rad", &format!("joint {} frame: turn about the flap axis", g.number));
            if s != "0" {
                j.precone = Some(sp(text(s)));
            }
            let s = w.number(&format!("twist_{}", g.number), c, 1.0, "rad", &format!("joint {} frame: turn about the pitch axis (twist)", g.number));
            match (s.as_str(), collective) {
                ("0", false) => {}
                ("0", true) => j.twist = Some(sp(text("theta_0"))),
                (_, false) => j.twist = Some(sp(text(s))),
                (_, true) => j.twist = Some(sp(text(format!("{s} + theta_0")))),
            }
        }
        if d.dof == Dof::Pitch && d.holding != Holding::Elastic && w.p.collective_at_bearing() {
            j.preset = Some(sp(text("theta_0")));
        }
        // Springs: a diagonal stiffness on the joint; a coupled one in a potential below.
        if d.dof == Dof::Axial {
            let k = g.axial.unwrap_or(0.0);
            let t = w.number(&format!("k_{}_axial", g.number), k, k, "N/m", &format!("joint {} axial stiffness", g.number));
            j.spring = Some(sp(RawJointSpring { stiffness: Some(sp(text(t))), rest: None, potential: None }));
        } else if !coupled {
            let r = g.rotations().position(|x| x.dof == d.dof).expect("a rotation");
            let t = stiffness_text(w, g, r, r, &names, n);
            if t != "0" {
                j.spring = Some(sp(RawJointSpring { stiffness: Some(sp(text(t))), rest: None, potential: None }));
            }
        }
        let c = if d.holding == Holding::Elastic { (w.p.joint_damping > 0.0 || w.symbolic).then(|| "c_joint".to_owned()) } else { None };
        let c = match c {
            Some(c) => Some(c),
            None if d.damper > 0.0 => {
                let name = w.number(&format!("c_{}", d.coordinate), d.damper, d.damper, "N m s/rad", &format!("damper of the hinge `{}`", d.coordinate));
                w.hinge_dampers.push(name.clone());
                Some(name)
            }
            None => None,
        };
        j.damper = c.map(|c| sp(text(c)));
        j.note = match d.holding {
            Holding::Free => format!("{} hinge at r = {} m (free)", d.dof.axis(), fmt(g.at)),
            Holding::Hinge(_) => format!("{} hinge at r = {} m with its spring, in series with the blade over {} .. {} m", d.dof.axis(), fmt(g.at), fmt(g.span.0), fmt(g.span.1)),
            Holding::Elastic => format!("elastic joint at r = {} m: the compliance of {} .. {} m", fmt(g.at), fmt(g.span.0), fmt(g.span.1)),
        };
        out.push(j);
    }
    if coupled {
        let rot: Vec<&str> = g.rotations().map(|d| d.coordinate.as_str()).collect();
        let phi: Vec<String> = if g.rotation_vector { rotation_vector([rot[0], rot[1], rot[2]]).to_vec() } else { rot.iter().map(|s| s.to_string()).collect() };
        let mut terms = Vec::new();
        for a in 0..rot.len() {
            for b in a..rot.len() {
                let k = stiffness_text(w, g, a, b, &names, n);
                if k == "0" {
                    continue;
                }
                terms.push(if a == b { format!("0.5*{k}*{}^2", phi[a]) } else { format!("{k}*{}*{}", phi[a], phi[b]) });
            }
        }
        if !terms.is_empty() {
            potentials.push(RawPotential {
                expression: sp(terms.join(" + ")),
                note: if g.rotation_vector {
                    format!("joint {}: 1/2 phi^T K phi with phi the rotation vector of its three hinges (to second order)", g.number)
                } else {
                    format!("joint {}: 1/2 q^T K q, the coupled stiffness of its hinges", g.number)
                },
            });
        }
    }
    out
}

impl BladeProperties {
    /// The collective is the root joint's twist (no pitch hinge).
    pub(crate) fn collective_at_root(&self) -> bool {
        self.has_collective() && !self.root_hinges.iter().any(|h| h.kind == blade_schema::Hinge::Pitch)
    }
    /// The collective is the pitch bearing's preset.
    pub(crate) fn collective_at_bearing(&self) -> bool {
        self.has_collective() && self.root_hinges.iter().any(|h| h.kind == blade_schema::Hinge::Pitch)
    }
    fn has_collective(&self) -> bool {
        self.collective != 0.0 || self.air_density.is_some()
    }
}

/// The blade's coordinates, bodies, joints and potentials, its root attached to `root_parent`.
fn blade_parts(w: &mut Writer, d: &Discretisation, root_parent: &str) -> (Vec<RawCoordinate>, Vec<RawBody>, Vec<RawJoint>, Vec<RawPotential>) {
    let n = d.segments.len();
    let mut coordinates = Vec::new();
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    let mut potentials = Vec::new();
    let mut parent = root_parent.to_owned();
    if let Some(h) = &d.hub {
        let mut b = body(w, h, n);
        b.name = sp("hub_masses".to_owned());
        bodies.push(b);
        joints.push(RawJoint::bare("hub_masses".into(), root_parent.into(), "hub_masses".into(), "fixed", 0..0));
        parent = "hub_masses".into();
    }
    for (g, s) in d.groups.iter().zip(&d.segments) {
        for dof in &g.dofs {
            let label = match dof.holding {
                Holding::Elastic => format!("{} angle at joint {} (r = {} m)", dof.dof.axis(), g.number, fmt(g.at)),
                _ => format!("{} hinge angle at r = {} m", dof.dof.axis(), fmt(g.at)),
            };
            let unit = if dof.dof == Dof::Axial { "m" } else { "rad" };
            coordinates.push(RawCoordinate { name: sp(dof.coordinate.clone()), label, unit: unit.into(), forcible: true });
        }
        for (k, dof) in g.dofs.iter().enumerate() {
            if k + 1 < g.dofs.len() {
                let name = format!("j{}_{}_frame", g.number, if dof.dof == Dof::Axial { "axial" } else { dof.dof.axis() });
                bodies.push(RawBody { name: sp(name), mass: None, com: None, inertia: None, products: None, note: "massless: between the hinges of a joint".into() });
            }
        }
        let js = joints_of(w, g, &parent, &s.name, n, &mut potentials);
        joints.extend(js);
        bodies.push(body(w, s, n));
        parent = s.name.clone();
    }
    (coordinates, bodies, joints, potentials)
}

/// The description (the schema's [`RawDescription`]) which [`render`] serialises.
pub fn description(p: &BladeProperties, d: &Discretisation) -> RawDescription {
    let n = d.segments.len();
    let symbolic = p.is_plain() && p.is_uniform() && p.root == crate::properties::Root::Clamped && p.masses.is_empty() && !p.hinges.axial && p.air_density.is_none() && p.rotor.is_none();
    let mut w = Writer { p, parameters: Vec::new(), symbolic, hinge_dampers: Vec::new() };
    w.param("Omega", p.rotor_speed, "rad/s", "rotor speed");
    if symbolic {
        w.param("L", p.length, "m", "blade length, root to tip");
        w.param("a", p.hub_radius, "m", "hub radius, rotor axis to the root");
        w.param("m", p.at(Field::Mass, 0.0), "kg/m", "mass per unit length");
        for (f, name, meaning) in [(Field::FlapStiffness, "EI_flap", "flapwise bending stiffness"), (Field::LagStiffness, "EI_lag", "lagwise bending stiffness"), (Field::TorsionalStiffness, "GJ", "torsional stiffness"), (Field::PitchInertia, "i_p", "polar section inertia per length")] {
            let used = match f {
                Field::FlapStiffness => p.hinges.flap,
                Field::LagStiffness => p.hinges.lag,
                Field::TorsionalStiffness => p.hinges.pitch,
                _ => p.sections.get(f).is_some(),
            };
            if used && let Some(v) = p.sections.get(f) {
                w.param(name, v.at(0.0), f.unit(), meaning);
            }
        }
    }
    w.param("g", p.gravity, "m/s^2", "gravitational acceleration, along -z");
    if p.joint_damping > 0.0 || symbolic {
        w.param("c_joint", p.joint_damping, "N m s/rad", "damper at every elastic joint");
    }
    if p.has_collective() {
        w.param("theta_0", p.collective, "rad", "collective pitch (nose up)");
    }
    let spin = || {
        let mut j = RawJoint::bare("spin".into(), blade_schema::GROUND.into(), "hub".into(), "revolute", 0..0);
        j.axis = Some(sp(RawAxis::Named("z".into())));
        j.angle = Some(sp("Omega*t".to_owned()));
        j.note = "the hub turning at Omega about +z".into();
        j
    };
    let model = RawModel {
        name: sp(p.name.clone()),
        summary: format!(
            "{}: {} segment{}, {} joints{} ({})",
            p.summary.as_deref().unwrap_or("Blade"),
            p.segments * p.refine,
            if p.segments * p.refine == 1 { "" } else { "s" },
            p.hinges.name(),
            if p.root_hinges.is_empty() { format!(", {} root", p.root.name()) } else { format!(", {} hinges", p.root_hinges.len()) },
            if p.rotor.is_some() { "rotor" } else { "rigid segments" }
        ),
        reference: "Rigid segments joined by hinge groups carrying the blade's compliance around them (docs/model-description.md, \"Blade files\"); written by `blade chain`".to_owned(),
        rotor_speed: Some(sp("Omega".to_owned())),
        discretisation: Some(RawDiscretisation { blade: p.blade_name(), fingerprint: p.fingerprint(), segments: n as u32, order: 2 }),
    };
    let gravity = Some(RawGravity { acceleration: sp("g".to_owned()), direction: sp([0.0, 0.0, -1.0]) });
    let mut raw = RawDescription {
        model,
        coordinates: Vec::new(),
        parameters: Vec::new(),
        points: Vec::new(),
        masses: Vec::new(),
        gravity,
        springs: Vec::new(),
        dampers: Vec::new(),
        chain: None,
        bodies: Vec::new(),
        joints: Vec::new(),
        potentials: Vec::new(),
        rotor: None,
        aerodynamics: None,
    };
    match &p.rotor {
        None => {
            let (coordinates, bodies, joints, potentials) = blade_parts(&mut w, d, "hub");
            raw.coordinates = coordinates;
            raw.bodies = std::iter::once(RawBody { name: sp("hub".into()), mass: None, com: None, inertia: None, products: None, note: "massless: the frame turning with the hub".into() }).chain(bodies).collect();
            raw.joints = std::iter::once(spin()).chain(joints).collect();
            raw.potentials = potentials;
        }
        Some(r) => {
            // The hub on its springs (prismatic joints from the ground), the blade template on
            // the azimuth frame through a fixed turn (the template's blade lies along +x).
            let mut parent = blade_schema::GROUND.to_owned();
            for (i, (axis, m, k, c)) in r.hub.iter().enumerate() {
                let body = format!("hub_{axis}");
                let coordinate = format!("{axis}_h");
                raw.coordinates.push(RawCoordinate { name: sp(coordinate.clone()), label: format!("hub displacement along {axis}"), unit: "m".into(), forcible: true });
                let mass_name = w.number(&format!("M_{axis}"), *m, *m, "kg", &format!("hub mass moving along {axis}"));
                raw.bodies.push(RawBody { name: sp(body.clone()), mass: Some(sp(text(mass_name))), com: None, inertia: None, products: None, note: format!("hub carriage {}", i + 1) });
                let mut j = RawJoint::bare(format!("hub_{axis}"), parent.clone(), body.clone(), "prismatic", 0..0);
                j.axis = Some(sp(RawAxis::Named(axis.clone())));
                j.coordinate = Some(sp(coordinate));
                let kt = w.number(&format!("K_{axis}"), *k, *k, "N/m", &format!("hub spring along {axis}"));
                if kt != "0" {
                    j.spring = Some(sp(RawJointSpring { stiffness: Some(sp(text(kt))), rest: None, potential: None }));
                }
                let ct = w.number(&format!("C_{axis}"), *c, *c, "N s/m", &format!("hub damper along {axis}"));
                if ct != "0" {
                    j.damper = Some(sp(text(ct)));
                }
                raw.joints.push(j);
                parent = body;
            }
            let (mut coordinates, mut bodies, mut joints, potentials) = blade_parts(&mut w, d, "blade_frame");
            let mut turn = RawJoint::bare("blade_frame".into(), "azimuth".into(), "blade_frame".into(), "fixed", 0..0);
            turn.prelag = Some(sp(text("pi/2")));
            turn.note = "the blade along +x of the azimuth frame (the tree convention lays it along -y)".into();
            joints.insert(0, turn);
            bodies.insert(0, RawBody { name: sp("blade_frame".into()), mass: None, com: None, inertia: None, products: None, note: "massless: the blade's root frame".into() });
            coordinates.iter_mut().for_each(|c| c.label = c.label.replace("joint", "blade joint"));
            raw.rotor = Some(RawRotor {
                blades: sp(r.blades as i64),
                speed: sp("Omega".into()),
                phase: None,
                hub: (parent != blade_schema::GROUND).then(|| sp(parent.clone())),
                per_blade: w.hinge_dampers.iter().map(|name| sp(name.clone())).collect(),
                blade: RawRotorBlade { coordinates, bodies, joints, potentials, chain: None },
            });
            if raw.bodies.is_empty() {
                raw.bodies.push(RawBody { name: sp("airframe".into()), mass: None, com: None, inertia: None, products: None, note: "massless: a fixed hub".into() });
                let j = RawJoint::bare("airframe".into(), blade_schema::GROUND.into(), "airframe".into(), "fixed", 0..0);
                raw.joints.push(j);
                if let Some(rotor) = raw.rotor.as_mut() {
                    rotor.hub = Some(sp("airframe".into()));
                }
            }
        }
    }
    if let Some(rho) = p.air_density {
        raw.aerodynamics = Some(aerodynamics(&mut w, d, rho));
    }
    raw.parameters = w.parameters;
    raw
}

/// The aerodynamic sections of the blade (with `air_density`): one per segment, on the segment's
/// body, from its origin (on the elastic axis) along the span axis `-y` of the section frame, the
/// leading edge `x`; the chord, lift slope, drag and moment coefficients at the segment's middle,
/// the twist rate of the segment (the body frame already has the twist at its inboard end and the
/// collective), the aerodynamic centre's offset from the elastic axis. Uniform inflow `v_i` (found
/// by momentum theory with `--inflow momentum`), flight speed `V`, cyclic pitch `theta_1c`,
/// `theta_1s`: parameters, zero by default.
fn aerodynamics(w: &mut Writer, d: &Discretisation, rho: f64) -> RawAerodynamics {
    let p = w.p;
    w.param("rho", rho, "kg/m^3", "air density");
    w.param("v_i", 0.0, "m/s", "uniform inflow down through the disc");
    w.param("V", 0.0, "m/s", "flight speed of the hub");
    w.param("theta_1c", 0.0, "rad", "lateral cyclic pitch");
    w.param("theta_1s", 0.0, "rad", "longitudinal cyclic pitch");
    let radius = p.hub_radius + p.length;
    w.param("R_disc", radius, "m", "disc radius for momentum theory (hub radius + blade length)");
    let blades = match &p.rotor {
        Some(_) => None,
        None => {
            w.param("N_b", 1.0, "1", "blades of the rotor this blade belongs to (the disc carries N_b times its thrust)");
            Some(sp(text("N_b")))
        }
    };
    let at = |f: Field, r: f64| p.sections.get(f).map_or(0.0, |v| v.at(r));
    let geometry = crate::geometry::Geometry::new(p);
    let sections = d
        .segments
        .iter()
        .filter(|s| s.name != "hub")
        .map(|s| {
            let name = &s.name;
            let mid = 0.5 * (s.from + s.to);
            let span = s.to - s.from;
            let chord = w.number(&format!("chord_{name}"), at(Field::Chord, mid), 1.0, "m", &format!("chord of `{name}`"));
            let slope = w.number(&format!("a_{name}"), at(Field::LiftSlope, mid), 1.0, "1/rad", &format!("lift-curve slope of `{name}`"));
            let drag = w.number(&format!("cd_{name}"), at(Field::Drag, mid), 1.0, "1", &format!("drag coefficient of `{name}`"));
            let moment = w.number(&format!("cm_{name}"), at(Field::Moment, mid), 1.0, "1", &format!("moment coefficient of `{name}`"));
            let twist_rate = (at(Field::Twist, s.to) - at(Field::Twist, s.from)) / span;
            let twist = w.number(&format!("tw_{name}"), twist_rate, 1.0, "rad/m", &format!("twist rate along `{name}`"));
            let ac = at(Field::AcOffset, mid) - at(Field::ElasticAxis, mid);
            let ac = w.number(&format!("x_ac_{name}"), ac, at(Field::Chord, mid), "m", &format!("aerodynamic centre of `{name}` ahead of its elastic axis"));
            let length = w.number(&format!("span_{name}"), span, span, "m", &format!("span of `{name}`"));
            // The chord line at the segment's root in its body frame: a body on a root hinge has the
            // untwisted frame, so its section pitches by the twist there.
            let chord_line = s.frame.transpose() * geometry.section_frame(s.from) * Vector3::x();
            let pitch = w.number(&format!("pitch_{name}"), chord_line.z.atan2(chord_line.x), 1.0, "rad", &format!("pitch of `{name}`'s chord line at its root in its frame"));
            let opt = |v: String| (v != "0").then(|| sp(text(v)));
            RawSection {
                body: sp(name.clone()),
                span_axis: None,
                leading_edge: None,
                from: sp(text("0")),
                to: sp(text(length)),
                chord: sp(text(chord)),
                lift_slope: sp(text(slope)),
                drag: opt(drag),
                pitch: opt(pitch),
                twist: opt(twist),
                cyclic_cos: Some(sp(text("theta_1c"))),
                cyclic_sin: Some(sp(text("theta_1s"))),
                ac_offset: opt(ac),
                moment: opt(moment),
                azimuth: None,
                copy_of: None,
            }
        })
        .collect();
    RawAerodynamics {
        density: sp(text("rho")),
        inflow: Some(sp(text("v_i"))),
        points: None,
        form: None,
        forward: Some(sp(text("V"))),
        heading: None,
        azimuth: None,
        momentum: Some(RawMomentum { parameter: sp("v_i".into()), radius: sp(text("R_disc")), blades, climb: None }),
        pitt_peters: None,
        sections,
    }
}

/// Writes the description (TOML text, deterministic).
pub fn render(p: &BladeProperties, d: &Discretisation, origin: &Origin) -> String {
    let mut s = String::new();
    for line in [
        format!("Written by `blade chain` from {}.", origin.inputs),
        format!("Regenerate: {}", origin.regenerate),
        format!(
            "Discretisation: {} rigid segments (the exact mass, centre of mass and inertia tensor of the blade piece each stands for) joined by hinge groups whose stiffness is the inverse of the blade's section compliance integrated over the half segments on either side, turned into the group's frame; frequencies converge at second order in the segment length.",
            d.segments.len()
        ),
        "See docs/model-description.md, \"Blade files\". Edit the blade, not this file.".to_owned(),
    ] {
        s.push_str(&comment(&line));
        s.push('\n');
    }
    s.push('\n');
    // Serialising a value of plain structs of strings and numbers cannot fail.
    s.push_str(&toml::to_string(&description(p, d)).unwrap_or_default());
    s
}

/// A TOML comment line (`# text`), with control characters replaced.
fn comment(text: &str) -> String {
    let clean: String = text.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
    format!("# {clean}")
}
