//! Blade properties: what a blade file or the command line gives ([`BladeInputs`]), resolved with
//! defaults and checked into the [`BladeProperties`] the discretiser takes.

use std::fmt;

use blade_schema::limits::MAX_SEGMENTS;
use blade_schema::Num;

/// The hinges at each joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HingePattern {
    /// One flap hinge per joint.
    Flap,
    /// One lag hinge per joint.
    Lag,
    /// A lag hinge then a coincident flap hinge at each joint.
    LagFlap,
    /// A lag, a flap and a pitch hinge at each joint.
    LagFlapPitch,
}

impl HingePattern {
    /// Parses `flap`, `lag`, `lag-flap` or `lag-flap-pitch`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "flap" => Ok(HingePattern::Flap),
            "lag" => Ok(HingePattern::Lag),
            "lag-flap" => Ok(HingePattern::LagFlap),
            "lag-flap-pitch" => Ok(HingePattern::LagFlapPitch),
            other => Err(format!("unknown hinge pattern `{other}` (expected `flap`, `lag`, `lag-flap` or `lag-flap-pitch`)")),
        }
    }
    /// Name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            HingePattern::Flap => "flap",
            HingePattern::Lag => "lag",
            HingePattern::LagFlap => "lag-flap",
            HingePattern::LagFlapPitch => "lag-flap-pitch",
        }
    }
    pub(crate) fn has_flap(self) -> bool {
        self != HingePattern::Lag
    }
    pub(crate) fn has_lag(self) -> bool {
        self != HingePattern::Flap
    }
    pub(crate) fn has_pitch(self) -> bool {
        self == HingePattern::LagFlapPitch
    }
}

/// How the blade is held at the root.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Root {
    /// Cantilevered: the root joint's spring stiffens the elastic length `D/2`.
    Clamped,
    /// Articulated: the root joint has the given root spring.
    Hinged,
}

impl Root {
    /// Parses `clamped` or `hinged`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "clamped" => Ok(Root::Clamped),
            "hinged" => Ok(Root::Hinged),
            other => Err(format!("unknown root `{other}` (expected `clamped` or `hinged`)")),
        }
    }
    /// Name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Root::Clamped => "clamped",
            Root::Hinged => "hinged",
        }
    }
}

/// A span-wise property: uniform, or tabulated `(r, value)` with linear
/// interpolation (rows in the order of the blade file's `[[span]]` table).
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// The same value everywhere.
    Uniform(f64),
    /// `(r, value)` rows, `r` from the root, sorted, covering `0..L`.
    Table(Vec<(f64, f64)>),
}

/// Everything the discretiser needs, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct BladeProperties {
    /// Model name (snake_case; the description's file name).
    pub name: String,
    /// One line describing the blade.
    pub summary: Option<String>,
    /// Blade length from the first hinge to the tip, m.
    pub length: f64,
    /// Rotor axis to the first hinge, m.
    pub hub_radius: f64,
    /// Mass per unit length, kg/m.
    pub mass_per_length: Distribution,
    /// Flapwise bending stiffness `EI`, N m² (needed with flap hinges).
    pub flap_stiffness: Option<Distribution>,
    /// Lagwise bending stiffness `EI`, N m² (needed with lag hinges).
    pub lag_stiffness: Option<Distribution>,
    /// Torsional stiffness `GJ`, N m² (needed with pitch hinges).
    pub torsional_stiffness: Option<Distribution>,
    /// Pitch (polar) inertia per length `i_p`, kg m (needed with pitch hinges).
    pub pitch_inertia: Option<Distribution>,
    /// Rotor speed, rad/s.
    pub rotor_speed: f64,
    /// Gravitational acceleration along −z, m/s².
    pub gravity: f64,
    /// Torsional damper at every joint, N m s/rad.
    pub joint_damping: f64,
    /// Spring of the root joint(s) of a hinged root, N m/rad.
    pub root_spring: f64,
    /// Number of segments `N`.
    pub segments: usize,
    /// Hinges at each joint.
    pub hinges: HingePattern,
    /// Clamped or hinged root.
    pub root: Root,
}

/// A property that is missing or invalid, by field name (`segments`,
/// `span[2].r`, ...).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PropertyError {
    /// Field of the blade file (or the matching command-line argument).
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// The field has no value (rather than a bad one).
    pub missing: bool,
}

impl PropertyError {
    pub(crate) fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        PropertyError { field: field.into(), message: message.into(), missing: false }
    }
    pub(crate) fn missing(field: &str, what: &str) -> Self {
        PropertyError { field: field.to_owned(), message: format!("no value for {what}"), missing: true }
    }
    /// The top-level key of the field (`span` for `span[2].r`).
    pub fn key(&self) -> &str {
        self.field.split(['[', '.']).next().unwrap_or(&self.field)
    }
}

impl fmt::Display for PropertyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "field `{}`: {}", self.field, self.message)
    }
}

impl std::error::Error for PropertyError {}

/// One row of a `[[span]]` table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Station {
    /// Radius from the root, m.
    pub r: f64,
    /// kg/m.
    pub mass_per_length: Option<f64>,
    /// N m².
    pub flap_stiffness: Option<f64>,
    /// N m².
    pub lag_stiffness: Option<f64>,
    /// N m².
    pub torsional_stiffness: Option<f64>,
    /// kg m.
    pub pitch_inertia: Option<f64>,
}

/// Blade inputs before defaults and checks: what a blade file or the command
/// line gives (every field optional). [`BladeInputs::overlay`] puts the
/// command line over the file; [`BladeInputs::resolve`] applies defaults.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BladeInputs {
    /// Model name.
    pub name: Option<String>,
    /// One-line summary.
    pub summary: Option<String>,
    /// m.
    pub length: Option<f64>,
    /// m.
    pub hub_radius: Option<f64>,
    /// kg/m (uniform).
    pub mass_per_length: Option<f64>,
    /// N m² (uniform).
    pub flap_stiffness: Option<f64>,
    /// N m² (uniform).
    pub lag_stiffness: Option<f64>,
    /// N m² (uniform).
    pub torsional_stiffness: Option<f64>,
    /// kg m (uniform).
    pub pitch_inertia: Option<f64>,
    /// rad/s.
    pub rotor_speed: Option<f64>,
    /// m/s².
    pub gravity: Option<f64>,
    /// N m s/rad.
    pub joint_damping: Option<f64>,
    /// N m/rad.
    pub root_spring: Option<f64>,
    /// Number of segments (signed so that a negative value can be reported).
    pub segments: Option<i64>,
    /// Hinge pattern.
    pub hinges: Option<HingePattern>,
    /// Root condition.
    pub root: Option<Root>,
    /// The `[[span]]` table, if any.
    pub span: Option<Vec<Station>>,
}

impl BladeInputs {
    /// Every field given in `over` replaces the one here. A uniform value of a
    /// property replaces that property's column of the table.
    pub fn overlay(&mut self, over: &BladeInputs) {
        macro_rules! take {
            ($($f:ident),*) => { $( if over.$f.is_some() { self.$f = over.$f.clone(); } )* };
        }
        take!(name, summary, length, hub_radius, mass_per_length, flap_stiffness, lag_stiffness, torsional_stiffness, pitch_inertia, rotor_speed, gravity, joint_damping, root_spring, segments, hinges, root, span);
        if let Some(rows) = &mut self.span {
            for row in rows {
                if over.mass_per_length.is_some() {
                    row.mass_per_length = None;
                }
                if over.flap_stiffness.is_some() {
                    row.flap_stiffness = None;
                }
                if over.lag_stiffness.is_some() {
                    row.lag_stiffness = None;
                }
                if over.torsional_stiffness.is_some() {
                    row.torsional_stiffness = None;
                }
                if over.pitch_inertia.is_some() {
                    row.pitch_inertia = None;
                }
            }
        }
    }

    /// Applies the defaults (hub radius, gravity, damping, root spring 0;
    /// hinges `flap`; root `clamped`; length = the table's last `r`) and
    /// checks that every needed property has a value, then [`validate`]s.
    ///
    /// `default_name` is used when no name was given.
    pub fn resolve(&self, default_name: Option<&str>) -> Result<BladeProperties, PropertyError> {
        let hinges = self.hinges.unwrap_or(HingePattern::Flap);
        let rows = self.span.as_deref().filter(|r| !r.is_empty());
        let name = match (&self.name, default_name) {
            (Some(n), _) => n.clone(),
            (None, Some(n)) => n.to_owned(),
            (None, None) => return Err(PropertyError::missing("name", "the model name")),
        };
        let length = match (self.length, rows) {
            (Some(l), _) => l,
            (None, Some(rows)) => rows.last().map_or(0.0, |s| s.r),
            (None, None) => return Err(PropertyError::missing("length", "the blade length (m)")),
        };
        let dist = |uniform: Option<f64>, column: fn(&Station) -> Option<f64>, field: &str, what: &str| -> Result<Option<Distribution>, PropertyError> {
            if let Some(v) = uniform {
                return Ok(Some(Distribution::Uniform(v)));
            }
            let Some(rows) = rows else { return Ok(None) };
            let given: Vec<Option<f64>> = rows.iter().map(column).collect();
            if given.iter().all(Option::is_none) {
                return Ok(None);
            }
            if let Some(i) = given.iter().position(Option::is_none) {
                return Err(PropertyError::new(format!("span[{i}].{field}"), format!("the table gives {what} in some rows but not in this one")));
            }
            Ok(Some(Distribution::Table(rows.iter().zip(given).map(|(s, v)| (s.r, v.unwrap_or_default())).collect())))
        };
        let mass_per_length = dist(self.mass_per_length, |s| s.mass_per_length, "mass_per_length", "the mass per length")?
            .ok_or_else(|| PropertyError::missing("mass_per_length", "the mass per length (kg/m)"))?;
        let flap_stiffness = dist(self.flap_stiffness, |s| s.flap_stiffness, "flap_stiffness", "the flap stiffness")?;
        let lag_stiffness = dist(self.lag_stiffness, |s| s.lag_stiffness, "lag_stiffness", "the lag stiffness")?;
        let torsional_stiffness = dist(self.torsional_stiffness, |s| s.torsional_stiffness, "torsional_stiffness", "the torsional stiffness")?;
        let pitch_inertia = dist(self.pitch_inertia, |s| s.pitch_inertia, "pitch_inertia", "the pitch inertia")?;
        if hinges.has_flap() && flap_stiffness.is_none() {
            return Err(PropertyError::missing("flap_stiffness", &format!("the flap stiffness EI (N m^2), needed by `{}` hinges", hinges.name())));
        }
        if hinges.has_lag() && lag_stiffness.is_none() {
            return Err(PropertyError::missing("lag_stiffness", &format!("the lag stiffness EI (N m^2), needed by `{}` hinges", hinges.name())));
        }
        if hinges.has_pitch() && torsional_stiffness.is_none() {
            return Err(PropertyError::missing("torsional_stiffness", &format!("the torsional stiffness GJ (N m^2), needed by `{}` hinges", hinges.name())));
        }
        if hinges.has_pitch() && pitch_inertia.is_none() {
            return Err(PropertyError::missing("pitch_inertia", &format!("the pitch inertia per length (kg m), needed by `{}` hinges", hinges.name())));
        }
        let segments = self.segments.ok_or_else(|| PropertyError::missing("segments", "the number of segments"))?;
        if segments < 1 || segments as u64 > MAX_SEGMENTS as u64 {
            return Err(PropertyError::new("segments", format!("the number of segments must be between 1 and {MAX_SEGMENTS}, got {segments}")));
        }
        let props = BladeProperties {
            name,
            summary: self.summary.clone(),
            length,
            hub_radius: self.hub_radius.unwrap_or(0.0),
            mass_per_length,
            flap_stiffness: if hinges.has_flap() { flap_stiffness } else { None },
            lag_stiffness: if hinges.has_lag() { lag_stiffness } else { None },
            torsional_stiffness: if hinges.has_pitch() { torsional_stiffness } else { None },
            pitch_inertia: if hinges.has_pitch() { pitch_inertia } else { None },
            rotor_speed: self.rotor_speed.ok_or_else(|| PropertyError::missing("rotor_speed", "the rotor speed (rad/s)"))?,
            gravity: self.gravity.unwrap_or(0.0),
            joint_damping: self.joint_damping.unwrap_or(0.0),
            root_spring: self.root_spring.unwrap_or(0.0),
            segments: segments as usize,
            hinges,
            root: self.root.unwrap_or(Root::Clamped),
        };
        validate(&props)?;
        Ok(props)
    }
}

/// Whether `name` can be a model name: snake_case ASCII starting with a
/// letter, no `__`, not ending with `_`.
pub fn check_model_name(name: &str) -> Result<(), String> {
    let ok = name.starts_with(|c: char| c.is_ascii_lowercase())
        && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !name.contains("__")
        && !name.ends_with('_');
    if ok {
        Ok(())
    } else {
        Err(format!("`{name}` is not a model name: use snake_case (lower-case letters, digits and single `_`, starting with a letter), e.g. `my_blade_16`"))
    }
}

/// Checks the properties: `1 <= N <= MAX_SEGMENTS`; `L > 0`; `a >= 0`;
/// mass per length and the stiffnesses in use positive; tables sorted,
/// starting at `r = 0` and ending at `r = L`; damping and root spring
/// `>= 0`; everything finite; a valid model name.
pub fn validate(p: &BladeProperties) -> Result<(), PropertyError> {
    check_model_name(&p.name).map_err(|m| PropertyError::new("name", m))?;
    if p.segments < 1 || p.segments > MAX_SEGMENTS {
        return Err(PropertyError::new("segments", format!("the number of segments must be between 1 and {MAX_SEGMENTS}, got {}", p.segments)));
    }
    let finite = |field: &str, v: f64| if v.is_finite() { Ok(()) } else { Err(PropertyError::new(field, format!("must be a finite number, got {v}"))) };
    finite("length", p.length)?;
    if p.length <= 0.0 {
        return Err(PropertyError::new("length", format!("the blade length must be positive, got {} m", Num(p.length))));
    }
    finite("hub_radius", p.hub_radius)?;
    if p.hub_radius < 0.0 {
        return Err(PropertyError::new("hub_radius", format!("the hub radius must be >= 0, got {} m", Num(p.hub_radius))));
    }
    finite("rotor_speed", p.rotor_speed)?;
    finite("gravity", p.gravity)?;
    for (field, v, unit) in [("joint_damping", p.joint_damping, "N m s/rad"), ("root_spring", p.root_spring, "N m/rad")] {
        finite(field, v)?;
        if v < 0.0 {
            return Err(PropertyError::new(field, format!("must be >= 0, got {} {unit}", Num(v))));
        }
    }
    check_distribution(&p.mass_per_length, "mass_per_length", "kg/m", p.length)?;
    for (d, field, unit) in [
        (&p.flap_stiffness, "flap_stiffness", "N m^2"),
        (&p.lag_stiffness, "lag_stiffness", "N m^2"),
        (&p.torsional_stiffness, "torsional_stiffness", "N m^2"),
        (&p.pitch_inertia, "pitch_inertia", "kg m"),
    ] {
        if let Some(d) = d {
            check_distribution(d, field, unit, p.length)?;
        }
    }
    if p.hinges.has_flap() && p.flap_stiffness.is_none() {
        return Err(PropertyError::missing("flap_stiffness", "the flap stiffness EI (N m^2)"));
    }
    if p.hinges.has_lag() && p.lag_stiffness.is_none() {
        return Err(PropertyError::missing("lag_stiffness", "the lag stiffness EI (N m^2)"));
    }
    if p.hinges.has_pitch() && p.torsional_stiffness.is_none() {
        return Err(PropertyError::missing("torsional_stiffness", "the torsional stiffness GJ (N m^2)"));
    }
    if p.hinges.has_pitch() && p.pitch_inertia.is_none() {
        return Err(PropertyError::missing("pitch_inertia", "the pitch inertia per length (kg m)"));
    }
    Ok(())
}

fn check_distribution(d: &Distribution, field: &str, unit: &str, length: f64) -> Result<(), PropertyError> {
    let positive = |f: String, v: f64| {
        if v.is_finite() && v > 0.0 { Ok(()) } else { Err(PropertyError::new(f, format!("must be positive and finite, got {} {unit}", Num(v)))) }
    };
    match d {
        Distribution::Uniform(v) => positive(field.to_owned(), *v),
        Distribution::Table(rows) => {
            if rows.len() < 2 {
                return Err(PropertyError::new("span", format!("the table needs at least two rows (r = 0 and r = L), got {}", rows.len())));
            }
            for (i, &(r, v)) in rows.iter().enumerate() {
                if !r.is_finite() {
                    return Err(PropertyError::new(format!("span[{i}].r"), format!("must be a finite number, got {r}")));
                }
                if i > 0 && r <= rows[i - 1].0 {
                    return Err(PropertyError::new(format!("span[{i}].r"), format!("the table must be sorted by increasing `r`: r = {} m follows r = {} m", Num(r), Num(rows[i - 1].0))));
                }
                positive(format!("span[{i}].{field}"), v)?;
            }
            if rows[0].0 != 0.0 {
                return Err(PropertyError::new("span[0].r", format!("the table must start at the root, r = 0, got r = {} m", Num(rows[0].0))));
            }
            let last = rows.len() - 1;
            let end = rows[last].0;
            if (end - length).abs() > 1e-9 * length {
                return Err(PropertyError::new(format!("span[{last}].r"), format!("the table must end at the tip, r = L = {} m, got r = {} m", Num(length), Num(end))));
            }
            Ok(())
        }
    }
}

