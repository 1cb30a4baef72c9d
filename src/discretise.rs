//! The discretiser behind `blade chain`: blade properties → a chain description.
//!
//! A *blade file* (TOML, SI units) gives the span-wise properties of a straight
//! blade; [`discretise`] turns them into a chain of rigid links joined by
//! hinges with torsional springs, and [`render`] writes that chain as a model
//! description with a `[chain]` table (`blade-models/models/*.toml`, schema in
//! `docs/model-description.md`), which `cargo xtask derive` then turns into
//! code.
//!
//! # Discretisation (Hencky's bar chain)
//!
//! The blade, of length `L` from the first hinge (which sits at the hub radius
//! `a`), is cut into `N` equal segments of length `D = L/N`; segment `i`
//! spans `[(i-1)D, iD]` (`r` measured from the first hinge). Each segment is a
//! rigid link hinged at its inboard end `x_i = (i-1)D`:
//!
//! * its mass `m_i = ∫ m(r) dr` over the segment, exact for the piecewise-linear
//!   table (trapezoid rule on every linear piece);
//! * the mass sits at the segment's centre of mass, `hinge_to_mass =
//!   ∫ m(r)(r - x_i) dr / m_i` (the mid-point `D/2` for a uniform blade), and
//!   `hinge_to_next = D`;
//! * the spring of an interior joint `j` (at `x_j`) is the flexibility of the
//!   beam between the two neighbouring segment mid-points `c_{j-1} = x_j - D/2`
//!   and `c_j = x_j + D/2`: `k_j = 1 / ∫ dr/EI(r)` over `[c_{j-1}, c_j]`, that is
//!   `D` divided by the harmonic mean of `EI` over the span (`EI/D` for a
//!   uniform blade);
//! * a clamped root is the same formula over the elastic length between the
//!   wall and the first mid-point, `[0, D/2]`: `k_1 = 2 EI(0)/D` for a uniform
//!   blade. A hinged (articulated) root has the given root spring instead
//!   (default 0).
//!
//! This is Hencky's bar chain: with the masses at the mid-points and springs
//! `EI/D` between them, the equations of the linearised chain are the central-
//! difference discretisation of the Euler–Bernoulli beam `(EI w'')'' + m ẅ = 0`,
//! the joint moment being `M = EI · (angle change)/D` — the moment-curvature
//! relation `M = EI w''` with `w''` replaced by the difference of the slopes
//! of two neighbouring links over their spacing `D`. The frequencies converge
//! at second order in `D`. The harmonic mean (rather than `EI` at the joint)
//! is used because, for the nearly constant bending moment over one spacing,
//! the angle change across it is `M ∫ dr/EI`: the span's pieces act as springs
//! in series, which is exact for a stepped or steeply tapered section, agrees
//! with `EI(x_j)` to second order for a smooth one, and is identical for a
//! uniform blade. The springs use the mid-points (spacing `D`), not the
//! centres of mass, so that they depend on the stiffness alone.
//!
//! Expected accuracy (linearised uniform cantilever, first three flap modes,
//! `omega sqrt(m L^4/EI)` against Wright et al. 1982, non-rotating `lambda = 0`
//! and rotating `lambda = Omega sqrt(m L^4/EI) = 12`):
//!
//! | N | lambda = 0 | lambda = 12 |
//! | --- | --- | --- |
//! | 4 | −1.66 / −0.63 / +14.8 % | −2.85 / +6.11 / +29.4 % |
//! | 8 | −0.41 / −0.34 / +1.30 % | −1.07 / +0.85 / +3.69 % |
//! | 16 | −0.10 / −0.09 / +0.25 % | −0.31 / +0.15 / +0.74 % |
//! | 32 | −0.025 / −0.024 / +0.060 % | −0.081 / +0.033 / +0.174 % |
//!
//! The errors fall by 4 per doubling of `N`.
//!
//! # Hinge patterns
//!
//! `flap` (one flap hinge per joint, coordinates `beta_1..beta_N`), `lag`
//! (`zeta_1..zeta_N`), `lag-flap` (at joint `j` a lag hinge `zeta_j` then a
//! coincident flap hinge `beta_j`; the lag link is massless and of zero
//! length) or `lag-flap-pitch` (then also a coincident pitch hinge `theta_j`,
//! which carries the segment). Angles are relative (each to the previous link).
//!
//! With pitch hinges each segment also has rotational inertia: a thin flat
//! section, its chordwise mass distribution lumped at the segment's centre,
//! `[I_x, I_y, I_z] = [0, I_p, I_p]` in the link frame with `I_p = ∫ i_p dr`
//! over the segment (`i_p` the pitch inertia per length, kg m), so that the
//! torsion of the chain is the central-difference discretisation of
//! `(GJ theta')' = i_p (theta'' + Omega^2 theta)` (the propeller moment), with
//! joint springs `GJ/D` as for bending. Lumping the spanwise distribution keeps
//! the bending equations those of the point-mass chain.
//!
//! # Uniform and tabulated blades
//!
//! For a uniform blade the description keeps the blade properties as
//! parameters (`L`, `a`, `m`, `EI_flap`, `EI_lag`, `Omega`, `g`, `c_joint`,
//! and `k_root` for a hinged root), so `--set` changes them; link values are
//! exact expressions such as `m*L/16` and `32*EI_flap/L`. For a tabulated
//! blade (`[[span]]` rows) every link value is a parameter of its own
//! (`m_<coordinate>`, `r_<coordinate>`, `k_<coordinate>`) whose default is
//! the computed value in the shortest round-trip representation (literals
//! would be multiplied out by the exact derivation into rationals beyond 128
//! bits), with `hinge_to_next = "L/N"`; `L`, `a`, `Omega`, `g`, `c_joint`
//! (`k_root`) are parameters too.
//!
//! # Blade files
//!
//! ```toml
//! name = "my_blade"            # optional: the model name (default: the output file's name)
//! summary = "..."              # optional
//! length = 7.0                 # m (default with a table: its last `r`)
//! hub_radius = 0.4             # m, default 0
//! mass_per_length = 10.0       # kg/m, or a column of the table
//! flap_stiffness = 2.0e5       # N m^2, or a column of the table (needed with flap hinges)
//! lag_stiffness = 4.0e6        # N m^2, or a column of the table (needed with lag hinges)
//! torsional_stiffness = 1.0e5  # N m^2, or a column of the table (needed with pitch hinges)
//! pitch_inertia = 0.05         # kg m (polar inertia per length), or a column (pitch hinges)
//! rotor_speed = "300 rpm"      # rad/s (numbers, or text with a unit)
//! gravity = 9.81               # m/s^2, default 0
//! joint_damping = 0.0          # N m s/rad, default 0
//! segments = 16                # >= 1
//! hinges = "flap"              # "flap" (default), "lag", "lag-flap" or "lag-flap-pitch"
//! root = "clamped"             # "clamped" (default) or "hinged"
//! root_spring = 0.0            # N m/rad, hinged root only, default 0
//!
//! [[span]]                     # optional table, r from the root (0 .. L), sorted,
//! r = 0.0                      # linear interpolation between rows
//! mass_per_length = 12.0
//! flap_stiffness = 3.0e5
//! ```

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;

pub use blade_schema::limits::MAX_SEGMENTS;
pub use blade_schema::Hinge;
use blade_schema::raw::{unspanned, RawChain, RawDescription, RawGravity, RawLink, RawModel, RawParameter};
use serde::Deserialize;
use toml::Spanned;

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
    fn has_flap(self) -> bool {
        self != HingePattern::Lag
    }
    fn has_lag(self) -> bool {
        self != HingePattern::Flap
    }
    fn has_pitch(self) -> bool {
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
    fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        PropertyError { field: field.into(), message: message.into(), missing: false }
    }
    fn missing(field: &str, what: &str) -> Self {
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
        return Err(PropertyError::new("length", format!("the blade length must be positive, got {} m", blade_core::Num(p.length))));
    }
    finite("hub_radius", p.hub_radius)?;
    if p.hub_radius < 0.0 {
        return Err(PropertyError::new("hub_radius", format!("the hub radius must be >= 0, got {} m", blade_core::Num(p.hub_radius))));
    }
    finite("rotor_speed", p.rotor_speed)?;
    finite("gravity", p.gravity)?;
    for (field, v, unit) in [("joint_damping", p.joint_damping, "N m s/rad"), ("root_spring", p.root_spring, "N m/rad")] {
        finite(field, v)?;
        if v < 0.0 {
            return Err(PropertyError::new(field, format!("must be >= 0, got {} {unit}", blade_core::Num(v))));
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
        if v.is_finite() && v > 0.0 { Ok(()) } else { Err(PropertyError::new(f, format!("must be positive and finite, got {} {unit}", blade_core::Num(v)))) }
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
                    return Err(PropertyError::new(format!("span[{i}].r"), format!("the table must be sorted by increasing `r`: r = {r} m follows r = {} m", rows[i - 1].0)));
                }
                positive(format!("span[{i}].{field}"), v)?;
            }
            if rows[0].0 != 0.0 {
                return Err(PropertyError::new("span[0].r", format!("the table must start at the root, r = 0, got r = {} m", rows[0].0)));
            }
            let last = rows.len() - 1;
            let end = rows[last].0;
            if (end - length).abs() > 1e-9 * length {
                return Err(PropertyError::new(format!("span[{last}].r"), format!("the table must end at the tip, r = L = {length} m, got r = {end} m")));
            }
            Ok(())
        }
    }
}

/// A piecewise-linear function on `[0, L]`.
struct Piecewise {
    r: Vec<f64>,
    v: Vec<f64>,
}

impl Piecewise {
    fn new(d: &Distribution, length: f64) -> Self {
        match d {
            Distribution::Uniform(v) => Piecewise { r: vec![0.0, length], v: vec![*v, *v] },
            Distribution::Table(rows) => {
                let mut r: Vec<f64> = rows.iter().map(|x| x.0).collect();
                // The last row is at L within rounding (checked); make it exact.
                if let Some(last) = r.last_mut() {
                    *last = length;
                }
                Piecewise { r, v: rows.iter().map(|x| x.1).collect() }
            }
        }
    }

    fn at_piece(&self, k: usize, x: f64) -> f64 {
        let (r0, r1, v0, v1) = (self.r[k], self.r[k + 1], self.v[k], self.v[k + 1]);
        if x <= r0 {
            v0
        } else if x >= r1 {
            v1
        } else {
            v0 + (v1 - v0) * (x - r0) / (r1 - r0)
        }
    }

    /// Calls `f(lo, hi, v(lo), v(hi))` for every linear piece of `[a, b]`.
    fn pieces(&self, a: f64, b: f64, mut f: impl FnMut(f64, f64, f64, f64)) {
        for k in 0..self.r.len() - 1 {
            let lo = a.max(self.r[k]);
            let hi = b.min(self.r[k + 1]);
            if hi > lo {
                f(lo, hi, self.at_piece(k, lo), self.at_piece(k, hi));
            }
        }
    }

    /// `∫ v dx` over `[a, b]` (exact).
    fn integral(&self, a: f64, b: f64) -> f64 {
        let mut s = 0.0;
        self.pieces(a, b, |lo, hi, v0, v1| s += (hi - lo) * (v0 + v1) / 2.0);
        s
    }

    /// `∫ v (x - o) dx` over `[a, b]` (exact).
    fn moment(&self, a: f64, b: f64, o: f64) -> f64 {
        let mut s = 0.0;
        self.pieces(a, b, |lo, hi, v0, v1| {
            let (p, q) = (lo - o, hi - o);
            s += (hi - lo) / 6.0 * (v0 * (2.0 * p + q) + v1 * (p + 2.0 * q));
        });
        s
    }

    /// `∫ dx / v` over `[a, b]` (exact for linear `v > 0`).
    fn flexibility(&self, a: f64, b: f64) -> f64 {
        let mut s = 0.0;
        self.pieces(a, b, |lo, hi, v0, v1| s += (hi - lo) / log_mean(v0, v1));
        s
    }
}

/// The logarithmic mean `(b - a) / ln(b/a)` of two positive numbers (`a` if equal).
fn log_mean(a: f64, b: f64) -> f64 {
    let u = (b - a) / a;
    if u.abs() < 1e-12 { a * (1.0 + u / 2.0) } else { (b - a) / u.ln_1p() }
}

/// A value of the description: the number and how it is written.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    /// At the blade's properties.
    pub value: f64,
    /// The expression written to the description.
    pub text: String,
}

impl Value {
    fn number(value: f64) -> Self {
        Value { value, text: format!("{value:?}") }
    }
    fn expr(value: f64, text: String) -> Self {
        Value { value, text }
    }
}

/// One link of the chain (one hinge), root to tip.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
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
    pub hinge_to_mass: Value,
    /// Hinge to the next hinge, m (`None` on the last link).
    pub hinge_to_next: Option<Value>,
    /// kg.
    pub mass: Value,
    /// N m/rad.
    pub spring: Value,
    /// N m s/rad.
    pub damper: Value,
    /// Principal moments `[I_x, I_y, I_z]` about the mass point in the link frame, kg m² (pitch hinges only).
    pub inertia: Option<[Value; 3]>,
}

/// A parameter of the description.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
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
pub struct Chain {
    /// Whether link values are expressions of the blade parameters (uniform
    /// blade) rather than one parameter per link value (tabulated blade).
    pub symbolic: bool,
    /// Parameters, in the order written.
    pub parameters: Vec<Parameter>,
    /// Links, root to tip.
    pub links: Vec<Link>,
}

impl Chain {
    /// Sum of the link masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass.value).sum()
    }
}

/// Discretises the blade (after [`validate`]): see the module documentation.
pub fn discretise(p: &BladeProperties) -> Result<Chain, PropertyError> {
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

    let spring = |ei: &(Piecewise, &str), j: usize| -> Value {
        let (f, name) = ei;
        if j == 0 {
            match p.root {
                Root::Hinged => Value::expr(p.root_spring, "k_root".into()),
                Root::Clamped => {
                    let k = 1.0 / f.flexibility(0.0, mid(0));
                    if symbolic { Value::expr(k, format!("{}*{name}/L", 2 * n)) } else { Value::number(k) }
                }
            }
        } else {
            let k = 1.0 / f.flexibility(mid(j - 1), mid(j));
            if symbolic { Value::expr(k, format!("{n}*{name}/L")) } else { Value::number(k) }
        }
    };
    let damper = Value::expr(p.joint_damping, "c_joint".into());
    let mut links = Vec::new();
    for j in 0..n {
        let (x0, x1) = (x(j), x(j + 1));
        let m = mu.integral(x0, x1);
        let h = mu.moment(x0, x1, x0) / m;
        let last = j + 1 == n;
        let (mass, to_mass, to_next) = if symbolic {
            let mass_text = if n == 1 { "m*L".to_owned() } else { format!("m*L/{n}") };
            (Value::expr(m, mass_text), Value::expr(h, format!("L/{}", 2 * n)), Value::expr(x1 - x0, d_text.clone()))
        } else {
            (Value::number(m), Value::number(h), Value::number(x1 - x0))
        };
        let zero = || if symbolic { Value::expr(0.0, "0".into()) } else { Value::number(0.0) };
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
            let v = if symbolic { Value::expr(i_p, if n == 1 { "i_p*L".to_owned() } else { format!("i_p*L/{n}") }) } else { Value::number(i_p) };
            [zero(), v.clone(), v]
        });
        let count = hinges.len();
        for (k, (hinge, prefix, stiffness)) in hinges.into_iter().enumerate() {
            let carries = k + 1 == count;
            links.push(Link {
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
        parameters.push(Parameter { name: name.to_owned(), default, unit, meaning: meaning.to_owned(), note })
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
            let mut per_link = |v: &mut Value, prefix: &str, unit: &'static str, meaning: &str| {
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
    Ok(Chain { symbolic, parameters, links })
}

/// Where a description came from, for its header comment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    /// The inputs, e.g. ``the blade file `x.toml` with --segments 4``.
    pub inputs: String,
    /// The command that regenerates the file.
    pub regenerate: String,
}

/// Writes the chain description (TOML text, deterministic).
pub fn render(p: &BladeProperties, chain: &Chain, origin: &Origin) -> String {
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
pub fn description(p: &BladeProperties, chain: &Chain) -> RawDescription {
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
fn position_text(i: usize, n: usize) -> String {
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

// ---------------------------------------------------------------------------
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

use blade_schema::line_col;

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
            toml::Value::String(s) => crate::units::parse_value(s, unit).map_err(|e| err(Some(v.span()), Some(field.clone()), e.to_string()))?,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(n: usize) -> BladeProperties {
        BladeProperties {
            name: "test_blade".into(),
            summary: None,
            length: 2.0,
            hub_radius: 0.25,
            mass_per_length: Distribution::Uniform(3.0),
            flap_stiffness: Some(Distribution::Uniform(5.0)),
            lag_stiffness: None,
            torsional_stiffness: None,
            pitch_inertia: None,
            rotor_speed: 10.0,
            gravity: 9.81,
            joint_damping: 0.5,
            root_spring: 0.0,
            segments: n,
            hinges: HingePattern::Flap,
            root: Root::Clamped,
        }
    }

    fn origin() -> Origin {
        Origin { inputs: "a test".into(), regenerate: "blade chain ...".into() }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-13 * b.abs().max(1.0)
    }

    /// A linear table: m(r) = 1 + r, EI(r) = 4 - r on [0, 2].
    fn linear(n: usize) -> BladeProperties {
        BladeProperties {
            mass_per_length: Distribution::Table(vec![(0.0, 1.0), (0.5, 1.5), (2.0, 3.0)]),
            flap_stiffness: Some(Distribution::Table(vec![(0.0, 4.0), (0.5, 3.5), (2.0, 2.0)])),
            ..uniform(n)
        }
    }

    #[test]
    fn uniform_chain_values_and_expressions() {
        let p = uniform(16);
        let c = discretise(&p).unwrap();
        assert!(c.symbolic);
        assert_eq!(c.links.len(), 16);
        assert!(close(c.total_mass(), 3.0 * 2.0));
        let d = 2.0 / 16.0;
        for (j, l) in c.links.iter().enumerate() {
            assert_eq!(l.coordinate, format!("beta_{}", j + 1));
            assert!(close(l.mass.value, 3.0 * d));
            assert!(close(l.hinge_to_mass.value, d / 2.0), "{}", l.hinge_to_mass.value);
            let k = if j == 0 { 2.0 * 5.0 / d } else { 5.0 / d };
            assert!(close(l.spring.value, k), "{j}: {} vs {k}", l.spring.value);
            assert_eq!(l.damper.text, "c_joint");
        }
        let (first, last) = (&c.links[0], &c.links[15]);
        assert_eq!(first.hinge_to_mass.text, "L/32");
        assert_eq!(first.hinge_to_next.as_ref().unwrap().text, "L/16");
        assert_eq!(first.mass.text, "m*L/16");
        assert_eq!(first.spring.text, "32*EI_flap/L");
        assert_eq!(c.links[1].spring.text, "16*EI_flap/L");
        assert!(last.hinge_to_next.is_none());
        let names: Vec<_> = c.parameters.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["L", "a", "m", "EI_flap", "Omega", "g", "c_joint"]);
    }

    #[test]
    fn one_segment() {
        let c = discretise(&uniform(1)).unwrap();
        assert_eq!(c.links.len(), 1);
        assert_eq!(c.links[0].mass.text, "m*L");
        assert_eq!(c.links[0].hinge_to_mass.text, "L/2");
        assert_eq!(c.links[0].spring.text, "2*EI_flap/L");
        assert!(close(c.links[0].spring.value, 5.0));
    }

    #[test]
    fn linear_table_total_mass_centres_and_springs_are_exact() {
        for n in [1, 3, 4, 7] {
            let p = linear(n);
            let c = discretise(&p).unwrap();
            assert!(!c.symbolic);
            // ∫_0^2 (1 + r) dr = 4.
            assert!(close(c.total_mass(), 4.0), "{n}: {}", c.total_mass());
            let d = 2.0 / n as f64;
            for (j, l) in c.links.iter().enumerate() {
                let (x0, x1) = (j as f64 * d, (j + 1) as f64 * d);
                let m = (x1 - x0) + (x1 * x1 - x0 * x0) / 2.0;
                // ∫ (1 + r)(r - x0) dr over the segment.
                let f = |r: f64| r * r / 2.0 + r * r * r / 3.0 - x0 * (r + r * r / 2.0);
                let h = (f(x1) - f(x0)) / m;
                assert!(close(l.mass.value, m), "{n}/{j}");
                assert!(close(l.hinge_to_mass.value, h), "{n}/{j}: {} vs {h}", l.hinge_to_mass.value);
                assert!(l.hinge_to_mass.value > d / 2.0, "the centre of mass lies outboard of the mid-point");
                // Each tabulated value is a parameter of its own, defaulting to the value.
                assert_eq!(l.mass.text, format!("m_{}", l.coordinate));
                let mass_param = c.parameters.iter().find(|q| q.name == l.mass.text).expect("mass parameter");
                assert_eq!(mass_param.default, l.mass.value);
                // 1/∫ dr/(4 - r) = 1/ln((4 - a)/(4 - b)).
                let (a, b) = if j == 0 { (0.0, d / 2.0) } else { (x0 - d / 2.0, x0 + d / 2.0) };
                let k = 1.0 / ((4.0 - a) / (4.0 - b)).ln();
                assert!((l.spring.value - k).abs() < 1e-12 * k, "{n}/{j}: {} vs {k}", l.spring.value);
            }
        }
        let chain = discretise(&linear(2)).unwrap();
        let names: Vec<_> = chain.parameters.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["L", "a", "Omega", "m_beta_1", "r_beta_1", "k_beta_1", "m_beta_2", "r_beta_2", "k_beta_2", "g", "c_joint"]);
        assert_eq!(chain.links[0].hinge_to_next.as_ref().unwrap().text, "L/2");
    }

    #[test]
    fn root_clamped_vs_hinged() {
        let clamped = discretise(&uniform(4)).unwrap();
        assert!(close(clamped.links[0].spring.value, 2.0 * 5.0 / 0.5));
        let hinged = discretise(&BladeProperties { root: Root::Hinged, root_spring: 7.0, ..uniform(4) }).unwrap();
        assert_eq!(hinged.links[0].spring.text, "k_root");
        assert_eq!(hinged.links[0].spring.value, 7.0);
        assert_eq!(hinged.links[1].spring, clamped.links[1].spring);
        assert_eq!(hinged.parameters.last().unwrap().name, "k_root");
        assert!(!clamped.parameters.iter().any(|p| p.name == "k_root"));
    }

    #[test]
    fn lag_flap_has_massless_zero_length_lag_links() {
        let p = BladeProperties { hinges: HingePattern::LagFlap, lag_stiffness: Some(Distribution::Uniform(50.0)), ..uniform(3) };
        let c = discretise(&p).unwrap();
        let coords: Vec<_> = c.links.iter().map(|l| l.coordinate.as_str()).collect();
        assert_eq!(coords, ["zeta_1", "beta_1", "zeta_2", "beta_2", "zeta_3", "beta_3"]);
        for pair in c.links.chunks(2) {
            let (lag, flap) = (&pair[0], &pair[1]);
            assert_eq!((lag.hinge, flap.hinge), (Hinge::Lag, Hinge::Flap));
            assert_eq!((lag.mass.text.as_str(), lag.hinge_to_mass.text.as_str()), ("0", "0"));
            assert_eq!(lag.hinge_to_next.as_ref().unwrap().text, "0");
            assert!(lag.spring.text.contains("EI_lag") && flap.spring.text.contains("EI_flap"));
        }
        assert_eq!(c.links[0].spring.text, "6*EI_lag/L");
        assert!(c.links[5].hinge_to_next.is_none() && c.links[5].mass.value > 0.0);
        let names: Vec<_> = c.parameters.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["L", "a", "m", "EI_flap", "EI_lag", "Omega", "g", "c_joint"]);
        // Lag only: no flap stiffness needed, lag coordinates.
        let lag = BladeProperties { hinges: HingePattern::Lag, flap_stiffness: None, lag_stiffness: Some(Distribution::Uniform(50.0)), ..uniform(2) };
        let c = discretise(&lag).unwrap();
        assert_eq!(c.links.iter().map(|l| l.coordinate.as_str()).collect::<Vec<_>>(), ["zeta_1", "zeta_2"]);
        assert!(close(c.links[0].mass.value, 3.0));
    }

    #[test]
    fn invalid_properties_are_refused_by_field() {
        let field = |p: BladeProperties| discretise(&p).unwrap_err().field;
        assert_eq!(field(uniform(0)), "segments");
        assert_eq!(field(uniform(MAX_SEGMENTS + 1)), "segments");
        assert_eq!(field(BladeProperties { length: 0.0, ..uniform(4) }), "length");
        assert_eq!(field(BladeProperties { length: -1.0, ..uniform(4) }), "length");
        assert_eq!(field(BladeProperties { length: f64::NAN, ..uniform(4) }), "length");
        assert_eq!(field(BladeProperties { hub_radius: -0.1, ..uniform(4) }), "hub_radius");
        assert_eq!(field(BladeProperties { mass_per_length: Distribution::Uniform(0.0), ..uniform(4) }), "mass_per_length");
        assert_eq!(field(BladeProperties { flap_stiffness: Some(Distribution::Uniform(-2.0)), ..uniform(4) }), "flap_stiffness");
        assert_eq!(field(BladeProperties { flap_stiffness: None, ..uniform(4) }), "flap_stiffness");
        assert_eq!(field(BladeProperties { hinges: HingePattern::LagFlap, ..uniform(3) }), "lag_stiffness");
        // Long lag-flap chains derive recursively: no limit below MAX_SEGMENTS.
        let p = BladeProperties { hinges: HingePattern::LagFlap, lag_stiffness: Some(Distribution::Uniform(1.0)), ..uniform(64) };
        assert_eq!(discretise(&p).unwrap().links.len(), 128);
        let lfp = BladeProperties { hinges: HingePattern::LagFlapPitch, lag_stiffness: Some(Distribution::Uniform(1.0)), ..uniform(4) };
        assert_eq!(field(lfp.clone()), "torsional_stiffness");
        let lfp = BladeProperties { torsional_stiffness: Some(Distribution::Uniform(2.0)), ..lfp };
        assert_eq!(field(lfp.clone()), "pitch_inertia");
        assert_eq!(field(BladeProperties { pitch_inertia: Some(Distribution::Uniform(-1.0)), ..lfp }), "pitch_inertia");
        assert_eq!(field(BladeProperties { joint_damping: -1.0, ..uniform(4) }), "joint_damping");
        assert_eq!(field(BladeProperties { name: "Bad-Name".into(), ..uniform(4) }), "name");
        let table = |rows: Vec<(f64, f64)>| BladeProperties { mass_per_length: Distribution::Table(rows), ..uniform(4) };
        assert_eq!(field(table(vec![(0.0, 1.0), (1.5, 1.0), (1.0, 1.0), (2.0, 1.0)])), "span[2].r");
        assert_eq!(field(table(vec![(0.0, 1.0), (1.0, 1.0), (1.0, 1.0), (2.0, 1.0)])), "span[2].r");
        assert_eq!(field(table(vec![(0.1, 1.0), (2.0, 1.0)])), "span[0].r");
        assert_eq!(field(table(vec![(0.0, 1.0), (1.9, 1.0)])), "span[1].r");
        assert_eq!(field(table(vec![(0.0, 1.0), (2.5, 1.0)])), "span[1].r");
        assert_eq!(field(table(vec![(0.0, 1.0), (1.0, 0.0), (2.0, 1.0)])), "span[1].mass_per_length");
        assert_eq!(field(table(vec![(0.0, 1.0)])), "span");
        let e = discretise(&table(vec![(0.0, 1.0), (1.9, 1.0)])).unwrap_err();
        assert!(e.message.contains("end at the tip"), "{e}");
        assert!(HingePattern::parse("twist").unwrap_err().contains("unknown hinge pattern `twist`"));
        assert!(Root::parse("free").is_err());
        assert_eq!(HingePattern::parse("lag-flap"), Ok(HingePattern::LagFlap));
    }

    #[test]
    fn resolve_defaults_and_missing_fields() {
        let base = BladeInputs {
            length: Some(1.0),
            mass_per_length: Some(1.0),
            flap_stiffness: Some(1.0),
            rotor_speed: Some(0.0),
            segments: Some(4),
            ..BladeInputs::default()
        };
        let p = base.resolve(Some("unit_4")).unwrap();
        assert_eq!((p.hub_radius, p.gravity, p.joint_damping, p.hinges, p.root), (0.0, 0.0, 0.0, HingePattern::Flap, Root::Clamped));
        assert_eq!(p.name, "unit_4");
        for (inputs, field) in [
            (BladeInputs { segments: None, ..base.clone() }, "segments"),
            (BladeInputs { segments: Some(0), ..base.clone() }, "segments"),
            (BladeInputs { segments: Some(-3), ..base.clone() }, "segments"),
            (BladeInputs { length: None, ..base.clone() }, "length"),
            (BladeInputs { rotor_speed: None, ..base.clone() }, "rotor_speed"),
            (BladeInputs { mass_per_length: None, ..base.clone() }, "mass_per_length"),
            (BladeInputs { hinges: Some(HingePattern::Lag), ..base.clone() }, "lag_stiffness"),
        ] {
            assert_eq!(inputs.resolve(Some("x")).unwrap_err().field, field);
        }
        assert_eq!(base.resolve(None).unwrap_err().field, "name");
        // A table column gives the property; its last row the length; a flag overrides the column.
        let rows = vec![
            Station { r: 0.0, mass_per_length: Some(2.0), ..Station::default() },
            Station { r: 3.0, mass_per_length: Some(1.0), ..Station::default() },
        ];
        let mut tab = BladeInputs { length: None, mass_per_length: None, span: Some(rows), ..base.clone() };
        let p = tab.resolve(Some("x")).unwrap();
        assert_eq!(p.length, 3.0);
        assert!(matches!(p.mass_per_length, Distribution::Table(_)));
        assert!(close(discretise(&p).unwrap().total_mass(), 4.5));
        tab.overlay(&BladeInputs { mass_per_length: Some(5.0), ..BladeInputs::default() });
        assert_eq!(tab.resolve(Some("x")).unwrap().mass_per_length, Distribution::Uniform(5.0));
        let mut partial = tab.clone();
        partial.span.as_mut().unwrap()[1].flap_stiffness = Some(1.0);
        partial.flap_stiffness = None;
        assert_eq!(partial.resolve(Some("x")).unwrap_err().field, "span[0].flap_stiffness");
    }

    #[test]
    fn blade_files_parse_with_units_and_report_places() {
        let text = "name = \"b\"\nlength = \"2 m\"\nrotor_speed = \"60 rpm\"\nsegments = 2\nhinges = \"lag-flap\"\nroot = \"hinged\"\n\n[[span]]\nr = 0\nmass_per_length = 1.0\nflap_stiffness = 2.0\nlag_stiffness = 3\n\n[[span]]\nr = 2.0\nmass_per_length = 1.0\nflap_stiffness = 2.0\nlag_stiffness = 3\n";
        let f = parse_blade_file(text, "b.toml").unwrap();
        assert!((f.inputs.rotor_speed.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(f.inputs.hinges, Some(HingePattern::LagFlap));
        assert_eq!(f.position("span[1].r"), Some((15, 5)));
        assert_eq!(f.position("length"), Some((2, 10)));
        let p = f.inputs.resolve(None).unwrap();
        assert_eq!(p.root, Root::Hinged);
        assert!(!discretise(&p).unwrap().symbolic);

        let bad = |t: &str| parse_blade_file(t, "b.toml").unwrap_err().to_string();
        assert_eq!(bad("length = 1\nhinges = \"twist\"\n"), "b.toml:2:10: field `hinges`: unknown hinge pattern `twist` (expected `flap`, `lag`, `lag-flap` or `lag-flap-pitch`)");
        assert!(bad("lenght = 1\n").starts_with("b.toml:1:1: unknown field `lenght`"), "{}", bad("lenght = 1\n"));
        assert!(bad("length = \"3 kg\"\n").starts_with("b.toml:1:10: field `length`: unit `kg`"));
        assert!(bad("length = [1]\n").contains("field `length`: expected a number"));
        assert!(bad("segments = 2.5\n").starts_with("b.toml:1:12:"), "{}", bad("segments = 2.5\n"));
        assert!(bad("length = \n").starts_with("b.toml:1:"));
        assert!(bad("name = \"Bad Name\"\n").contains("field `name`"));
        let both = "mass_per_length = 1\n[[span]]\nr = 0\nmass_per_length = 1\n";
        assert!(bad(both).starts_with("b.toml:1:19: field `mass_per_length`: `mass_per_length` is given both"), "{}", bad(both));
    }

    #[test]
    fn rendered_description_parses_as_toml_with_the_schema_fields() {
        for p in [uniform(4), linear(3), BladeProperties { hinges: HingePattern::LagFlap, root: Root::Hinged, lag_stiffness: Some(Distribution::Uniform(1.0)), summary: Some("quote \" and \\ back".into()), ..uniform(2) }] {
            let c = discretise(&p).unwrap();
            let text = render(&p, &c, &origin());
            let v: toml::Value = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(v["model"]["name"].as_str(), Some("test_blade"));
            assert_eq!(v["chain"]["hub_radius"].as_str(), Some("a"));
            assert_eq!(v["chain"]["rotor_speed"].as_str(), Some("Omega"));
            assert_eq!(v["chain"]["flap_angles"].as_str(), Some("relative"));
            assert!(v["chain"].get("hub_mass").is_none());
            assert_eq!(v["gravity"]["acceleration"].as_str(), Some("g"));
            let links = v["chain"]["links"].as_array().unwrap();
            assert_eq!(links.len(), c.links.len());
            for (raw, link) in links.iter().zip(&c.links) {
                assert_eq!(raw["coordinate"].as_str(), Some(link.coordinate.as_str()));
                assert_eq!(raw["mass"].as_str(), Some(link.mass.text.as_str()));
                assert_eq!(raw["spring"].as_str(), Some(link.spring.text.as_str()));
                if !c.symbolic && link.mass.value != 0.0 {
                    // The link names its parameter, whose default round-trips the value.
                    let prm = v["parameters"].as_array().unwrap().iter().find(|q| q["name"].as_str() == raw["mass"].as_str()).unwrap();
                    assert_eq!(prm["default"].as_float(), Some(link.mass.value), "round trip");
                }
            }
            let params = v["parameters"].as_array().unwrap();
            assert_eq!(params.len(), c.parameters.len());
            for (raw, prm) in params.iter().zip(&c.parameters) {
                assert_eq!(raw["default"].as_float(), Some(prm.default));
            }
            assert!(text.starts_with("# Written by `blade chain` from a test."));
            assert_eq!(render(&p, &c, &origin()), text, "deterministic");
        }
    }

    #[test]
    fn positions_are_reduced_fractions() {
        assert_eq!(position_text(0, 4), "0");
        assert_eq!(position_text(2, 4), "L/2");
        assert_eq!(position_text(3, 4), "3*L/4");
        assert_eq!(position_text(4, 4), "L");
        assert_eq!(log_mean(2.0, 2.0), 2.0);
        assert!((log_mean(1.0, std::f64::consts::E) - (std::f64::consts::E - 1.0)).abs() < 1e-15);
    }
}
