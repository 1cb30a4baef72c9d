//! Blade files: TOML with units, every field's place kept for errors.

use std::collections::BTreeMap;
use std::ops::Range;

use blade_schema::line_col;
use serde::Deserialize;
use toml::Spanned;

use crate::properties::{check_model_name, BladeInputs, HingePattern, PropertyError, Root, Station};

// Blade files.

/// An error in a blade file, with its place.
pub type BladeFileError = blade_schema::FileError;

/// A parsed blade file: its inputs and where each field is.
#[derive(Debug, Clone)]
pub struct BladeFile {
    /// File name as given.
    pub file: String,
    /// The values.
    pub inputs: BladeInputs,
    spans: BTreeMap<String, Range<usize>>,
    text: String,
}

impl BladeFile {
    /// `line:column` (1-based) of a field (`length`, `span[2].r`), or of its
    /// top-level key, if the file has it.
    pub fn position(&self, field: &str) -> Option<(usize, usize)> {
        let key = field.split(['[', '.']).next().unwrap_or(field);
        self.spans.get(field).or_else(|| self.spans.get(key)).map(|s| line_col(&self.text, s.start))
    }

    /// Whether the file gives `field` (or its top-level key).
    pub fn has(&self, field: &str) -> bool {
        self.position(field).is_some()
    }

    /// Turns a property error into an error at its place in this file.
    pub fn locate(&self, e: &PropertyError) -> BladeFileError {
        BladeFileError { file: self.file.clone(), position: self.position(&e.field), field: Some(e.field.clone()), message: e.message.clone() }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBlade {
    name: Option<Spanned<String>>,
    summary: Option<Spanned<String>>,
    length: Option<Spanned<toml::Value>>,
    hub_radius: Option<Spanned<toml::Value>>,
    mass_per_length: Option<Spanned<toml::Value>>,
    flap_stiffness: Option<Spanned<toml::Value>>,
    lag_stiffness: Option<Spanned<toml::Value>>,
    torsional_stiffness: Option<Spanned<toml::Value>>,
    pitch_inertia: Option<Spanned<toml::Value>>,
    rotor_speed: Option<Spanned<toml::Value>>,
    gravity: Option<Spanned<toml::Value>>,
    joint_damping: Option<Spanned<toml::Value>>,
    root_spring: Option<Spanned<toml::Value>>,
    segments: Option<Spanned<i64>>,
    hinges: Option<Spanned<String>>,
    root: Option<Spanned<String>>,
    span: Option<Vec<RawStation>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStation {
    r: Spanned<toml::Value>,
    mass_per_length: Option<Spanned<toml::Value>>,
    flap_stiffness: Option<Spanned<toml::Value>>,
    lag_stiffness: Option<Spanned<toml::Value>>,
    torsional_stiffness: Option<Spanned<toml::Value>>,
    pitch_inertia: Option<Spanned<toml::Value>>,
}


/// The SI unit of each numeric field of a blade file.
pub fn unit_of(field: &str) -> &'static str {
    match field {
        "length" | "hub_radius" | "r" => "m",
        "mass_per_length" => "kg/m",
        "flap_stiffness" | "lag_stiffness" | "torsional_stiffness" => "N m^2",
        "pitch_inertia" => "kg m",
        "rotor_speed" => "rad/s",
        "gravity" => "m/s^2",
        "joint_damping" => "N m s/rad",
        "root_spring" => "N m/rad",
        _ => "",
    }
}

/// Parses a blade file's text (`file` names it in errors). Values are checked
/// for type and unit here; ranges by [`BladeInputs::resolve`].
pub fn parse_blade_file(text: &str, file: &str) -> Result<BladeFile, BladeFileError> {
    let err = |span: Option<Range<usize>>, field: Option<String>, message: String| BladeFileError {
        file: file.to_owned(),
        position: span.map(|s| line_col(text, s.start)),
        field,
        message,
    };
    let raw: RawBlade = toml::from_str(text).map_err(|e| err(e.span(), None, e.message().trim_end().to_owned()))?;
    let mut spans = BTreeMap::new();
    let mut number = |v: &Option<Spanned<toml::Value>>, field: String, unit: &str| -> Result<Option<f64>, BladeFileError> {
        let Some(v) = v else { return Ok(None) };
        spans.insert(field.clone(), v.span());
        let x = match v.get_ref() {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            toml::Value::String(s) => blade_schema::units::parse_value(s, unit).map_err(|e| err(Some(v.span()), Some(field.clone()), e.to_string()))?,
            other => return Err(err(Some(v.span()), Some(field), format!("expected a number (in {unit}) or a string with a unit, got {}", other.type_str()))),
        };
        if !x.is_finite() {
            return Err(err(Some(v.span()), Some(field), "must be a finite number".into()));
        }
        Ok(Some(x))
    };
    let mut inputs = BladeInputs {
        length: number(&raw.length, "length".into(), "m")?,
        hub_radius: number(&raw.hub_radius, "hub_radius".into(), "m")?,
        mass_per_length: number(&raw.mass_per_length, "mass_per_length".into(), "kg/m")?,
        flap_stiffness: number(&raw.flap_stiffness, "flap_stiffness".into(), "N m^2")?,
        lag_stiffness: number(&raw.lag_stiffness, "lag_stiffness".into(), "N m^2")?,
        torsional_stiffness: number(&raw.torsional_stiffness, "torsional_stiffness".into(), "N m^2")?,
        pitch_inertia: number(&raw.pitch_inertia, "pitch_inertia".into(), "kg m")?,
        rotor_speed: number(&raw.rotor_speed, "rotor_speed".into(), "rad/s")?,
        gravity: number(&raw.gravity, "gravity".into(), "m/s^2")?,
        joint_damping: number(&raw.joint_damping, "joint_damping".into(), "N m s/rad")?,
        root_spring: number(&raw.root_spring, "root_spring".into(), "N m/rad")?,
        ..BladeInputs::default()
    };
    if let Some(rows) = &raw.span {
        let mut stations = Vec::with_capacity(rows.len());
        for (i, row) in rows.iter().enumerate() {
            let r = number(&Some(row.r.clone()), format!("span[{i}].r"), "m")?.unwrap_or_default();
            stations.push(Station {
                r,
                mass_per_length: number(&row.mass_per_length, format!("span[{i}].mass_per_length"), "kg/m")?,
                flap_stiffness: number(&row.flap_stiffness, format!("span[{i}].flap_stiffness"), "N m^2")?,
                lag_stiffness: number(&row.lag_stiffness, format!("span[{i}].lag_stiffness"), "N m^2")?,
                torsional_stiffness: number(&row.torsional_stiffness, format!("span[{i}].torsional_stiffness"), "N m^2")?,
                pitch_inertia: number(&row.pitch_inertia, format!("span[{i}].pitch_inertia"), "kg m")?,
            });
        }
        for (field, uniform, column) in [
            ("mass_per_length", &raw.mass_per_length, stations.iter().any(|s| s.mass_per_length.is_some())),
            ("flap_stiffness", &raw.flap_stiffness, stations.iter().any(|s| s.flap_stiffness.is_some())),
            ("lag_stiffness", &raw.lag_stiffness, stations.iter().any(|s| s.lag_stiffness.is_some())),
            ("torsional_stiffness", &raw.torsional_stiffness, stations.iter().any(|s| s.torsional_stiffness.is_some())),
            ("pitch_inertia", &raw.pitch_inertia, stations.iter().any(|s| s.pitch_inertia.is_some())),
        ] {
            if let (Some(v), true) = (uniform, column) {
                return Err(err(Some(v.span()), Some(field.into()), format!("`{field}` is given both here and as a column of the `[[span]]` table; keep one")));
            }
        }
        inputs.span = Some(stations);
        if let Some(first) = rows.first() {
            spans.insert("span".into(), first.r.span());
        }
    }
    if let Some(name) = &raw.name {
        spans.insert("name".into(), name.span());
        check_model_name(name.get_ref()).map_err(|m| err(Some(name.span()), Some("name".into()), m))?;
        inputs.name = Some(name.get_ref().clone());
    }
    if let Some(summary) = &raw.summary {
        spans.insert("summary".into(), summary.span());
        inputs.summary = Some(summary.get_ref().clone());
    }
    if let Some(n) = &raw.segments {
        spans.insert("segments".into(), n.span());
        inputs.segments = Some(*n.get_ref());
    }
    if let Some(h) = &raw.hinges {
        spans.insert("hinges".into(), h.span());
        inputs.hinges = Some(HingePattern::parse(h.get_ref()).map_err(|m| err(Some(h.span()), Some("hinges".into()), m))?);
    }
    if let Some(r) = &raw.root {
        spans.insert("root".into(), r.span());
        inputs.root = Some(Root::parse(r.get_ref()).map_err(|m| err(Some(r.span()), Some("root".into()), m))?);
    }
    Ok(BladeFile { file: file.to_owned(), inputs, spans, text: text.to_owned() })
}

