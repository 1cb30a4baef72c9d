//! Hencky's bar chain: the link values of a blade's segments (see the crate documentation).

use blade_schema::Hinge;

use crate::piecewise::Piecewise;
use crate::properties::{validate, BladeProperties, Distribution, PropertyError, Root};

/// A value of the description: the number and how it is written.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueText {
    /// At the blade's properties.
    pub value: f64,
    /// The expression written to the description.
    pub text: String,
}

impl ValueText {
    fn number(value: f64) -> Self {
        ValueText { value, text: format!("{value:?}") }
    }
    fn expr(value: f64, text: String) -> Self {
        ValueText { value, text }
    }
}

/// One link of the chain (one hinge), root to tip.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteLink {
    /// Hinge kind.
    pub hinge: Hinge,
    /// Generalised coordinate (`beta_j`, `zeta_j`).
    pub coordinate: String,
    /// 1-based joint number.
    pub joint: usize,
    /// Radius of the hinge from the first hinge, m.
    pub position: f64,
    /// Radius of the outboard end of the link's segment, m.
    pub end: f64,
    /// Hinge to the link's point mass, m.
    pub hinge_to_mass: ValueText,
    /// Hinge to the next hinge, m (`None` on the last link).
    pub hinge_to_next: Option<ValueText>,
    /// kg.
    pub mass: ValueText,
    /// N m/rad.
    pub spring: ValueText,
    /// N m s/rad.
    pub damper: ValueText,
    /// Principal moments `[I_x, I_y, I_z]` about the mass point in the link frame, kg m² (pitch hinges only).
    pub inertia: Option<[ValueText; 3]>,
}

/// A parameter of the description.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteParameter {
    /// Name.
    pub name: String,
    /// Default (the blade's value).
    pub default: f64,
    /// SI unit.
    pub unit: &'static str,
    /// One line.
    pub meaning: String,
    /// Optional note.
    pub note: Option<String>,
}

/// The discretised blade.
#[derive(Debug, Clone, PartialEq)]
pub struct Discretisation {
    /// Whether link values are expressions of the blade parameters (uniform
    /// blade) rather than one parameter per link value (tabulated blade).
    pub symbolic: bool,
    /// Parameters, in the order written.
    pub parameters: Vec<DiscreteParameter>,
    /// Links, root to tip.
    pub links: Vec<DiscreteLink>,
}

impl Discretisation {
    /// Sum of the link masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass.value).sum()
    }
}

/// Discretises the blade (after [`validate`]): see the module documentation.
pub fn discretise(p: &BladeProperties) -> Result<Discretisation, PropertyError> {
    validate(p)?;
    let n = p.segments;
    let l = p.length;
    let symbolic = matches!(p.mass_per_length, Distribution::Uniform(_))
        && [&p.flap_stiffness, &p.lag_stiffness, &p.torsional_stiffness, &p.pitch_inertia].iter().all(|d| !matches!(d, Some(Distribution::Table(_))));
    let mu = Piecewise::new(&p.mass_per_length, l);
    let flap = p.flap_stiffness.as_ref().map(|d| (Piecewise::new(d, l), "EI_flap"));
    let lag = p.lag_stiffness.as_ref().map(|d| (Piecewise::new(d, l), "EI_lag"));
    let torsion = p.torsional_stiffness.as_ref().map(|d| (Piecewise::new(d, l), "GJ"));
    let pitch_inertia = p.pitch_inertia.as_ref().map(|d| Piecewise::new(d, l));
    let x = |i: usize| if i == n { l } else { l * i as f64 / n as f64 };
    let mid = |i: usize| (x(i) + x(i + 1)) / 2.0;
    let d_text = if n == 1 { "L".to_owned() } else { format!("L/{n}") };

    let spring = |ei: &(Piecewise, &str), j: usize| -> ValueText {
        let (f, name) = ei;
        if j == 0 {
            match p.root {
                Root::Hinged => ValueText::expr(p.root_spring, "k_root".into()),
                Root::Clamped => {
                    let k = 1.0 / f.flexibility(0.0, mid(0));
                    if symbolic { ValueText::expr(k, format!("{}*{name}/L", 2 * n)) } else { ValueText::number(k) }
                }
            }
        } else {
            let k = 1.0 / f.flexibility(mid(j - 1), mid(j));
            if symbolic { ValueText::expr(k, format!("{n}*{name}/L")) } else { ValueText::number(k) }
        }
    };
    let damper = ValueText::expr(p.joint_damping, "c_joint".into());
    let mut links = Vec::new();
    for j in 0..n {
        let (x0, x1) = (x(j), x(j + 1));
        let m = mu.integral(x0, x1);
        let h = mu.moment(x0, x1, x0) / m;
        let last = j + 1 == n;
        let (mass, to_mass, to_next) = if symbolic {
            let mass_text = if n == 1 { "m*L".to_owned() } else { format!("m*L/{n}") };
            (ValueText::expr(m, mass_text), ValueText::expr(h, format!("L/{}", 2 * n)), ValueText::expr(x1 - x0, d_text.clone()))
        } else {
            (ValueText::number(m), ValueText::number(h), ValueText::number(x1 - x0))
        };
        let zero = || if symbolic { ValueText::expr(0.0, "0".into()) } else { ValueText::number(0.0) };
        let coordinate = |prefix: &str| format!("{prefix}_{}", j + 1);
        // The hinges of this joint, root side first; the last one carries the segment,
        // the others are massless links of zero length.
        let mut hinges: Vec<(Hinge, &str, &(Piecewise, &str))> = Vec::new();
        if let Some(ei) = &lag {
            hinges.push((Hinge::Lag, "zeta", ei));
        }
        if let Some(ei) = &flap {
            hinges.push((Hinge::Flap, "beta", ei));
        }
        if let Some(gj) = &torsion {
            hinges.push((Hinge::Pitch, "theta", gj));
        }
        let inertia = pitch_inertia.as_ref().map(|ip| {
            let i_p = ip.integral(x0, x1);
            let v = if symbolic { ValueText::expr(i_p, if n == 1 { "i_p*L".to_owned() } else { format!("i_p*L/{n}") }) } else { ValueText::number(i_p) };
            [zero(), v.clone(), v]
        });
        let count = hinges.len();
        for (k, (hinge, prefix, stiffness)) in hinges.into_iter().enumerate() {
            let carries = k + 1 == count;
            links.push(DiscreteLink {
                hinge,
                coordinate: coordinate(prefix),
                joint: j + 1,
                position: x0,
                end: x1,
                hinge_to_mass: if carries { to_mass.clone() } else { zero() },
                hinge_to_next: if !carries {
                    Some(zero())
                } else if last {
                    None
                } else {
                    Some(to_next.clone())
                },
                mass: if carries { mass.clone() } else { zero() },
                spring: spring(stiffness, j),
                damper: damper.clone(),
                inertia: if carries { inertia.clone() } else { None },
            });
        }
    }

    let mut parameters = Vec::new();
    let mut param = |name: &str, default, unit: &'static str, meaning: &str, note: Option<String>| {
        parameters.push(DiscreteParameter { name: name.to_owned(), default, unit, meaning: meaning.to_owned(), note })
    };
    if symbolic {
        let uniform = |d: Option<&Distribution>| match d {
            Some(Distribution::Uniform(v)) => Some(*v),
            _ => None,
        };
        param("L", l, "m", "blade length, first hinge to tip", None);
        param("a", p.hub_radius, "m", "hub radius, rotor axis to the first hinge", None);
        param("m", uniform(Some(&p.mass_per_length)).unwrap_or_default(), "kg/m", "mass per unit length", None);
        if let Some(v) = uniform(p.flap_stiffness.as_ref()) {
            param("EI_flap", v, "N m^2", "flapwise bending stiffness", None);
        }
        if let Some(v) = uniform(p.lag_stiffness.as_ref()) {
            param("EI_lag", v, "N m^2", "lagwise (chordwise) bending stiffness", None);
        }
        if let Some(v) = uniform(p.torsional_stiffness.as_ref()) {
            param("GJ", v, "N m^2", "torsional stiffness", None);
        }
        if let Some(v) = uniform(p.pitch_inertia.as_ref()) {
            param("i_p", v, "kg m", "pitch (polar) mass moment of inertia per unit length", None);
        }
        let ei = if p.flap_stiffness.is_some() { "EI_flap" } else { "EI_lag" };
        param("Omega", p.rotor_speed, "rad/s", "rotor speed", Some(format!("rotating-beam parameter lambda = Omega*sqrt(m*L^4/{ei})")));
    } else {
        param("L", l, "m", "blade length, first hinge to tip", None);
        param("a", p.hub_radius, "m", "hub radius, rotor axis to the first hinge", None);
        param("Omega", p.rotor_speed, "rad/s", "rotor speed", None);
        // One parameter per tabulated link value: long decimal literals multiplied out
        // by the derivation would exceed exact 128-bit rationals, and per-link
        // parameters can be changed with `--set`.
        for link in &mut links {
            let c = link.coordinate.clone();
            let mut per_link = |v: &mut ValueText, prefix: &str, unit: &'static str, meaning: &str| {
                if v.value != 0.0 {
                    let name = format!("{prefix}_{c}");
                    param(&name, v.value, unit, &format!("{meaning} of link `{c}` (from the table)"), None);
                    v.text = name;
                }
            };
            per_link(&mut link.mass, "m", "kg", "point mass");
            per_link(&mut link.hinge_to_mass, "r", "m", "hinge to point mass");
            if let Some([_, iy, iz]) = &mut link.inertia {
                per_link(iy, "Ip", "kg m^2", "pitch inertia");
                iz.text = iy.text.clone();
            }
            if link.joint > 1 || p.root == Root::Clamped {
                per_link(&mut link.spring, "k", "N m/rad", "joint spring");
            }
            if let Some(next) = &mut link.hinge_to_next
                && next.value != 0.0
            {
                next.text = d_text.clone();
            }
        }
    }
    param("g", p.gravity, "m/s^2", "gravitational acceleration, along -z", None);
    param("c_joint", p.joint_damping, "N m s/rad", "torsional damper at every joint", None);
    if p.root == Root::Hinged {
        param("k_root", p.root_spring, "N m/rad", "spring of the root hinge (hinged root)", None);
    }
    Ok(Discretisation { symbolic, parameters, links })
}

