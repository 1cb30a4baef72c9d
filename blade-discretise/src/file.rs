//! Blade files: TOML with units and a span table inline (`[[span]]`) or in a CSV file
//! (`table = "props.csv"`); every value's place is kept for errors (`file:line:column`, or the
//! CSV file's row and column).

use std::collections::BTreeMap;
use std::path::Path;

use blade_schema::{line_col, Hinge};
use serde::Deserialize;
use toml::Spanned;

use crate::properties::{check_model_name, BladeInputs, Field, HingePattern, Kink, PropertyError, RootHinge, RotorInputs, Root, Station};

/// An error in a blade file or its table, with its place.
pub type BladeFileError = blade_schema::FileError;

/// A parsed blade file: its inputs and where each field is.
#[derive(Debug, Clone)]
pub struct BladeFile {
    /// File name as given.
    pub file: String,
    /// The values.
    pub inputs: BladeInputs,
    /// Field -> (file, line, column).
    places: BTreeMap<String, (String, usize, usize)>,
}

impl BladeFile {
    /// `(file, line, column)` (1-based) of a field (`length`, `span[2].r`), or of its top-level
    /// key, if the file has it.
    pub fn place(&self, field: &str) -> Option<&(String, usize, usize)> {
        let key = field.split(['[', '.']).next().unwrap_or(field);
        self.places.get(field).or_else(|| self.places.get(key))
    }

    /// `line:column` of a field in the blade file itself.
    pub fn position(&self, field: &str) -> Option<(usize, usize)> {
        self.place(field).filter(|p| p.0 == self.file).map(|p| (p.1, p.2))
    }

    /// Whether the file gives `field` (or its top-level key).
    pub fn has(&self, field: &str) -> bool {
        self.place(field).is_some()
    }

    /// Turns a property error into an error at its place in this file (or its table).
    pub fn locate(&self, e: &PropertyError) -> BladeFileError {
        match self.place(&e.field) {
            Some((file, line, col)) => BladeFileError { file: file.clone(), position: Some((*line, *col)), field: Some(e.field.clone()), message: e.message.clone() },
            None => BladeFileError { file: self.file.clone(), position: None, field: Some(e.field.clone()), message: e.message.clone() },
        }
    }
}

type Value = Option<Spanned<toml::Value>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBlade {
    name: Option<Spanned<String>>,
    summary: Option<Spanned<String>>,
    length: Value,
    hub_radius: Value,
    rotor_speed: Value,
    gravity: Value,
    joint_damping: Value,
    root_spring: Value,
    precone: Value,
    collective: Value,
    air_density: Value,
    segments: Option<Spanned<i64>>,
    refine: Option<Spanned<i64>>,
    hinges: Option<Spanned<String>>,
    root: Option<Spanned<String>>,
    table: Option<Spanned<String>>,
    span: Option<Vec<BTreeMap<Spanned<String>, Spanned<toml::Value>>>>,
    hinge: Option<Vec<RawHinge>>,
    kink: Option<Vec<RawKink>>,
    mass: Option<Vec<RawMass>>,
    rotor: Option<RawRotor>,
    // The span-wise properties as uniform values.
    mass_per_length: Value,
    flap_stiffness: Value,
    lag_stiffness: Value,
    torsional_stiffness: Value,
    axial_stiffness: Value,
    inertia_flap: Value,
    inertia_lag: Value,
    gyration_flap: Value,
    gyration_lag: Value,
    pitch_inertia: Value,
    twist: Value,
    cg_offset: Value,
    elastic_axis: Value,
    ac_offset: Value,
    chord: Value,
    lift_slope: Value,
    drag: Value,
    moment: Value,
    sweep: Value,
    droop: Value,
}

impl RawBlade {
    fn uniform(&self, f: Field) -> &Value {
        match f {
            Field::Mass => &self.mass_per_length,
            Field::FlapStiffness => &self.flap_stiffness,
            Field::LagStiffness => &self.lag_stiffness,
            Field::TorsionalStiffness => &self.torsional_stiffness,
            Field::AxialStiffness => &self.axial_stiffness,
            Field::InertiaFlap => &self.inertia_flap,
            Field::InertiaLag => &self.inertia_lag,
            Field::GyrationFlap => &self.gyration_flap,
            Field::GyrationLag => &self.gyration_lag,
            Field::PitchInertia => &self.pitch_inertia,
            Field::Twist => &self.twist,
            Field::CgOffset => &self.cg_offset,
            Field::ElasticAxis => &self.elastic_axis,
            Field::AcOffset => &self.ac_offset,
            Field::Chord => &self.chord,
            Field::LiftSlope => &self.lift_slope,
            Field::Drag => &self.drag,
            Field::Moment => &self.moment,
            Field::Sweep => &self.sweep,
            Field::Droop => &self.droop,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHinge {
    #[serde(rename = "type")]
    kind: Spanned<String>,
    at: Value,
    spring: Value,
    damper: Value,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawKink {
    at: Spanned<toml::Value>,
    sweep: Value,
    droop: Value,
    sweep_parameter: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMass {
    at: Spanned<toml::Value>,
    mass: Spanned<toml::Value>,
    offset: Value,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRotor {
    blades: Spanned<i64>,
    hub: Option<Vec<RawHub>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHub {
    axis: Spanned<String>,
    mass: Spanned<toml::Value>,
    stiffness: Spanned<toml::Value>,
    damping: Value,
}

/// The SI unit of each numeric top-level field of a blade file.
pub fn unit_of(field: &str) -> &'static str {
    if let Some(f) = Field::named(field) {
        return f.unit();
    }
    match field {
        "length" | "hub_radius" | "r" | "at" => "m",
        "rotor_speed" => "rad/s",
        "gravity" => "m/s^2",
        "joint_damping" | "damper" => "N m s/rad",
        "root_spring" | "spring" => "N m/rad",
        "precone" | "collective" => "rad",
        "air_density" => "kg/m^3",
        _ => "",
    }
}

struct Reader<'a> {
    file: &'a str,
    text: &'a str,
    places: BTreeMap<String, (String, usize, usize)>,
}

impl Reader<'_> {
    fn err(&self, span: Option<std::ops::Range<usize>>, field: Option<String>, message: String) -> BladeFileError {
        BladeFileError { file: self.file.to_owned(), position: span.map(|s| line_col(self.text, s.start)), field, message }
    }

    fn place(&mut self, field: &str, span: std::ops::Range<usize>) {
        let (l, c) = line_col(self.text, span.start);
        self.places.insert(field.to_owned(), (self.file.to_owned(), l, c));
    }

    /// A number (in `unit`) or text with a unit.
    fn number(&mut self, v: &Spanned<toml::Value>, field: &str, unit: &str) -> Result<f64, BladeFileError> {
        self.place(field, v.span());
        let x = match v.get_ref() {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            toml::Value::String(s) => blade_schema::units::parse_value(s, unit).map_err(|e| self.err(Some(v.span()), Some(field.to_owned()), e.to_string()))?,
            other => return Err(self.err(Some(v.span()), Some(field.to_owned()), format!("expected a number (in {unit}) or a string with a unit, got {}", other.type_str()))),
        };
        if !x.is_finite() {
            return Err(self.err(Some(v.span()), Some(field.to_owned()), "must be a finite number".into()));
        }
        Ok(x)
    }

    fn optional(&mut self, v: &Value, field: &str, unit: &str) -> Result<Option<f64>, BladeFileError> {
        v.as_ref().map(|v| self.number(v, field, unit)).transpose()
    }
}

/// Parses a blade file's text (`file` names it in errors; a `table` is read relative to
/// `dir`). Values are checked for type and unit here; ranges by [`BladeInputs::resolve`].
pub fn parse_blade_file(text: &str, file: &str, dir: &Path) -> Result<BladeFile, BladeFileError> {
    let mut rd = Reader { file, text, places: BTreeMap::new() };
    let raw: RawBlade = toml::from_str(text).map_err(|e| rd.err(e.span(), None, e.message().trim_end().to_owned()))?;
    let mut inputs = BladeInputs {
        length: rd.optional(&raw.length, "length", "m")?,
        hub_radius: rd.optional(&raw.hub_radius, "hub_radius", "m")?,
        rotor_speed: rd.optional(&raw.rotor_speed, "rotor_speed", "rad/s")?,
        gravity: rd.optional(&raw.gravity, "gravity", "m/s^2")?,
        joint_damping: rd.optional(&raw.joint_damping, "joint_damping", "N m s/rad")?,
        root_spring: rd.optional(&raw.root_spring, "root_spring", "N m/rad")?,
        precone: rd.optional(&raw.precone, "precone", "rad")?,
        collective: rd.optional(&raw.collective, "collective", "rad")?,
        air_density: rd.optional(&raw.air_density, "air_density", "kg/m^3")?,
        ..BladeInputs::default()
    };
    for f in Field::ALL {
        let v = rd.optional(raw.uniform(f), f.name(), f.unit())?;
        inputs.set_uniform(f, v);
    }
    match (&raw.span, &raw.table) {
        (Some(_), Some(t)) => return Err(rd.err(Some(t.span()), Some("table".into()), "give the span table inline ([[span]]) or as a file (`table`), not both".into())),
        (Some(rows), None) => {
            let mut stations = Vec::with_capacity(rows.len());
            for (i, row) in rows.iter().enumerate() {
                let mut st = Station::at(0.0);
                let mut r = None;
                for (key, value) in row {
                    let name = key.get_ref().as_str();
                    let field = format!("span[{i}].{name}");
                    if name == "r" {
                        r = Some(rd.number(value, &field, "m")?);
                        continue;
                    }
                    let Some(f) = Field::named(name) else {
                        let hint = blade_schema::did_you_mean(blade_schema::closest(name, Field::ALL.iter().map(|f| f.name()).chain(["r"])));
                        return Err(rd.err(Some(key.span()), Some(field), format!("unknown column `{name}`{hint}")));
                    };
                    st.set(f, Some(rd.number(value, &field, f.unit())?));
                }
                let Some(r) = r else {
                    let span = row.keys().next().map(|k| k.span());
                    return Err(rd.err(span, Some(format!("span[{i}].r")), "every row needs its station `r` (m from the root)".into()));
                };
                st.r = r;
                stations.push(st);
            }
            if let Some(first) = rows.first().and_then(|r| r.keys().next()) {
                rd.place("span", first.span());
            }
            inputs.span = Some(stations);
        }
        (None, Some(t)) => {
            rd.place("table", t.span());
            let path = dir.join(t.get_ref());
            let shown = path.display().to_string();
            let csv_text = std::fs::read_to_string(&path).map_err(|e| rd.err(Some(t.span()), Some("table".into()), format!("cannot read the table `{shown}`: {e}")))?;
            let (stations, places) = crate::csv::read(&csv_text, &shown)?;
            rd.places.extend(places);
            inputs.span = Some(stations);
        }
        (None, None) => {}
    }
    if let Some(rows) = &inputs.span {
        for f in Field::ALL {
            if let (Some(v), true) = (raw.uniform(f), rows.iter().any(|s| s.get(f).is_some())) {
                return Err(rd.err(Some(v.span()), Some(f.name().into()), format!("`{}` is given both here and as a column of the span table; keep one", f.name())));
            }
        }
    }
    if let Some(name) = &raw.name {
        rd.place("name", name.span());
        check_model_name(name.get_ref()).map_err(|m| rd.err(Some(name.span()), Some("name".into()), m))?;
        inputs.name = Some(name.get_ref().clone());
    }
    if let Some(summary) = &raw.summary {
        rd.place("summary", summary.span());
        inputs.summary = Some(summary.get_ref().clone());
    }
    if let Some(n) = &raw.segments {
        rd.place("segments", n.span());
        inputs.segments = Some(*n.get_ref());
    }
    if let Some(n) = &raw.refine {
        rd.place("refine", n.span());
        inputs.refine = Some(*n.get_ref());
    }
    if let Some(h) = &raw.hinges {
        rd.place("hinges", h.span());
        inputs.hinges = Some(HingePattern::parse(h.get_ref()).map_err(|m| rd.err(Some(h.span()), Some("hinges".into()), m))?);
    }
    if let Some(r) = &raw.root {
        rd.place("root", r.span());
        inputs.root = Some(Root::parse(r.get_ref()).map_err(|m| rd.err(Some(r.span()), Some("root".into()), m))?);
    }
    for (i, h) in raw.hinge.iter().flatten().enumerate() {
        let field = |k: &str| format!("hinge[{i}].{k}");
        rd.place(&field("type"), h.kind.span());
        let kind = Hinge::named(h.kind.get_ref()).ok_or_else(|| {
            let hint = blade_schema::did_you_mean(blade_schema::closest(h.kind.get_ref(), Hinge::ALL.iter().map(|k| k.name())));
            rd.err(Some(h.kind.span()), Some(field("type")), format!("unknown hinge `{}`{hint} (expected `lag`, `flap` or `pitch`)", h.kind.get_ref()))
        })?;
        let at = rd.optional(&h.at, &field("at"), "m")?.unwrap_or(0.0);
        let spring = rd.optional(&h.spring, &field("spring"), "N m/rad")?.unwrap_or(0.0);
        let damper = rd.optional(&h.damper, &field("damper"), "N m s/rad")?.unwrap_or(0.0);
        if let Some(first) = raw.hinge.as_ref().and_then(|v| v.first()) {
            rd.place("hinge", first.kind.span());
        }
        inputs.root_hinges.push(RootHinge { kind, at, spring, damper });
    }
    for (i, k) in raw.kink.iter().flatten().enumerate() {
        let field = |f: &str| format!("kink[{i}].{f}");
        let at = rd.number(&k.at, &field("at"), "m")?;
        let sweep = rd.optional(&k.sweep, &field("sweep"), "rad")?.unwrap_or(0.0);
        let droop = rd.optional(&k.droop, &field("droop"), "rad")?.unwrap_or(0.0);
        let sweep_parameter = match &k.sweep_parameter {
            None => None,
            Some(p) => {
                rd.place(&field("sweep_parameter"), p.span());
                let name = p.get_ref();
                if !name.starts_with(|c: char| c.is_ascii_alphabetic()) || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                    return Err(rd.err(Some(p.span()), Some(field("sweep_parameter")), format!("`{name}` is not a parameter name (letters, digits and `_`, starting with a letter)")));
                }
                Some(name.clone())
            }
        };
        rd.place("kink", k.at.span());
        inputs.kinks.push(Kink { at, sweep, droop, sweep_parameter });
    }
    for (i, m) in raw.mass.iter().flatten().enumerate() {
        let field = |f: &str| format!("mass[{i}].{f}");
        rd.place(&format!("mass[{i}]"), m.at.span());
        let at = rd.number(&m.at, &field("at"), "m")?;
        let mass = rd.number(&m.mass, &field("mass"), "kg")?;
        let offset = rd.optional(&m.offset, &field("offset"), "m")?.unwrap_or(0.0);
        inputs.masses.push(crate::properties::PointMass { at, mass, offset });
    }
    if let Some(r) = &raw.rotor {
        rd.place("rotor.blades", r.blades.span());
        rd.place("rotor", r.blades.span());
        let blades = usize::try_from(*r.blades.get_ref()).map_err(|_| rd.err(Some(r.blades.span()), Some("rotor.blades".into()), "must be a positive number of blades".into()))?;
        let mut hub = Vec::new();
        for (i, h) in r.hub.iter().flatten().enumerate() {
            let field = |f: &str| format!("rotor.hub[{i}].{f}");
            rd.place(&format!("rotor.hub[{i}]"), h.axis.span());
            rd.place(&field("axis"), h.axis.span());
            let m = rd.number(&h.mass, &field("mass"), "kg")?;
            let k = rd.number(&h.stiffness, &field("stiffness"), "N/m")?;
            let c = rd.optional(&h.damping, &field("damping"), "N s/m")?.unwrap_or(0.0);
            hub.push((h.axis.get_ref().clone(), m, k, c));
        }
        inputs.rotor = Some(RotorInputs { blades, hub });
    }
    Ok(BladeFile { file: file.to_owned(), inputs, places: rd.places })
}
