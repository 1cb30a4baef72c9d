//! Blade properties: what a blade file or the command line gives ([`BladeInputs`]), resolved with
//! defaults and checked into the [`BladeProperties`] the discretiser takes.

use std::fmt;

use blade_schema::limits::MAX_SEGMENTS;
use blade_schema::Num;


/// A span-wise property of a blade: a column of the table, or one value for the whole span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Field {
    /// Mass per length, kg/m.
    Mass,
    /// Bending stiffness about the chordwise principal axis (flapwise), N m^2.
    FlapStiffness,
    /// Bending stiffness about the normal principal axis (lagwise), N m^2.
    LagStiffness,
    /// Torsional stiffness, N m^2.
    TorsionalStiffness,
    /// Axial stiffness, N.
    AxialStiffness,
    /// Section mass moment about the chordwise axis through the centre of mass, kg m.
    InertiaFlap,
    /// Section mass moment about the normal axis through the centre of mass, kg m.
    InertiaLag,
    /// Radius of gyration about the chordwise axis, m (`inertia_flap = m k^2`).
    GyrationFlap,
    /// Radius of gyration about the normal axis, m.
    GyrationLag,
    /// Polar mass moment about the centre of mass, kg m (a thin section: all about the normal).
    PitchInertia,
    /// Orientation of the section (chord and principal axes) about the pitch axis, nose up, rad.
    Twist,
    /// Centre of mass ahead of the pitch axis along the chord, m.
    CgOffset,
    /// Elastic (tension and shear) axis ahead of the pitch axis along the chord, m.
    ElasticAxis,
    /// Aerodynamic centre ahead of the pitch axis along the chord, m.
    AcOffset,
    /// Chord, m.
    Chord,
    /// Lift-curve slope, 1/rad.
    LiftSlope,
    /// Profile-drag coefficient.
    Drag,
    /// Pitching-moment coefficient about the aerodynamic centre (nose up).
    Moment,
    /// Local sweep of the pitch axis (its azimuth, aft positive), rad.
    Sweep,
    /// Local droop of the pitch axis (its elevation, down positive), rad.
    Droop,
}

impl Field {
    /// Every field, in the order files and messages list them.
    pub const ALL: [Field; 20] = [
        Field::Mass,
        Field::FlapStiffness,
        Field::LagStiffness,
        Field::TorsionalStiffness,
        Field::AxialStiffness,
        Field::InertiaFlap,
        Field::InertiaLag,
        Field::GyrationFlap,
        Field::GyrationLag,
        Field::PitchInertia,
        Field::Twist,
        Field::CgOffset,
        Field::ElasticAxis,
        Field::AcOffset,
        Field::Chord,
        Field::LiftSlope,
        Field::Drag,
        Field::Moment,
        Field::Sweep,
        Field::Droop,
    ];

    /// The name in blade files and table headers.
    pub fn name(self) -> &'static str {
        match self {
            Field::Mass => "mass_per_length",
            Field::FlapStiffness => "flap_stiffness",
            Field::LagStiffness => "lag_stiffness",
            Field::TorsionalStiffness => "torsional_stiffness",
            Field::AxialStiffness => "axial_stiffness",
            Field::InertiaFlap => "inertia_flap",
            Field::InertiaLag => "inertia_lag",
            Field::GyrationFlap => "gyration_flap",
            Field::GyrationLag => "gyration_lag",
            Field::PitchInertia => "pitch_inertia",
            Field::Twist => "twist",
            Field::CgOffset => "cg_offset",
            Field::ElasticAxis => "elastic_axis",
            Field::AcOffset => "ac_offset",
            Field::Chord => "chord",
            Field::LiftSlope => "lift_slope",
            Field::Drag => "drag",
            Field::Moment => "moment",
            Field::Sweep => "sweep",
            Field::Droop => "droop",
        }
    }

    /// The field of a name.
    pub fn named(name: &str) -> Option<Field> {
        Field::ALL.into_iter().find(|f| f.name() == name)
    }

    /// SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Field::Mass => "kg/m",
            Field::FlapStiffness | Field::LagStiffness | Field::TorsionalStiffness => "N m^2",
            Field::AxialStiffness => "N",
            Field::InertiaFlap | Field::InertiaLag | Field::PitchInertia => "kg m",
            Field::GyrationFlap | Field::GyrationLag | Field::CgOffset | Field::ElasticAxis | Field::AcOffset | Field::Chord => "m",
            Field::Twist | Field::Sweep | Field::Droop => "rad",
            Field::LiftSlope => "1/rad",
            Field::Drag | Field::Moment => "1",
        }
    }

    /// What it is, for messages.
    pub fn meaning(self) -> &'static str {
        match self {
            Field::Mass => "the mass per length",
            Field::FlapStiffness => "the flapwise bending stiffness EI",
            Field::LagStiffness => "the lagwise bending stiffness EI",
            Field::TorsionalStiffness => "the torsional stiffness GJ",
            Field::AxialStiffness => "the axial stiffness EA",
            Field::InertiaFlap => "the flapwise section inertia",
            Field::InertiaLag => "the lagwise section inertia",
            Field::GyrationFlap => "the flapwise radius of gyration",
            Field::GyrationLag => "the lagwise radius of gyration",
            Field::PitchInertia => "the polar section inertia",
            Field::Twist => "the twist",
            Field::CgOffset => "the centre-of-mass offset",
            Field::ElasticAxis => "the elastic-axis offset",
            Field::AcOffset => "the aerodynamic-centre offset",
            Field::Chord => "the chord",
            Field::LiftSlope => "the lift-curve slope",
            Field::Drag => "the drag coefficient",
            Field::Moment => "the moment coefficient",
            Field::Sweep => "the sweep angle",
            Field::Droop => "the droop angle",
        }
    }

    fn index(self) -> usize {
        Field::ALL.iter().position(|f| *f == self).expect("listed")
    }

    /// Whether the value must be positive (masses, stiffnesses, lengths of the section).
    fn positive(self) -> bool {
        matches!(self, Field::FlapStiffness | Field::LagStiffness | Field::TorsionalStiffness | Field::AxialStiffness | Field::Chord)
    }

    fn non_negative(self) -> bool {
        matches!(self, Field::Mass | Field::InertiaFlap | Field::InertiaLag | Field::GyrationFlap | Field::GyrationLag | Field::PitchInertia | Field::LiftSlope | Field::Drag)
    }
}

/// Number of [`Field`]s.
pub const FIELDS: usize = Field::ALL.len();

/// The hinges at each elastic joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HingePattern {
    /// A lag hinge (about the section normal).
    pub lag: bool,
    /// A flap hinge (about the chord).
    pub flap: bool,
    /// A pitch hinge (about the axis): torsion.
    pub pitch: bool,
    /// A sliding joint along the axis: extension.
    pub axial: bool,
}

impl HingePattern {
    /// One flap hinge per joint.
    pub const FLAP: HingePattern = HingePattern { lag: false, flap: true, pitch: false, axial: false };
    /// One lag hinge per joint.
    pub const LAG: HingePattern = HingePattern { lag: true, flap: false, pitch: false, axial: false };
    /// A lag then a flap hinge.
    pub const LAG_FLAP: HingePattern = HingePattern { lag: true, flap: true, pitch: false, axial: false };
    /// A lag, a flap and a pitch hinge.
    pub const LAG_FLAP_PITCH: HingePattern = HingePattern { lag: true, flap: true, pitch: true, axial: false };
    /// The patterns by name.
    pub const NAMED: [(&'static str, HingePattern); 5] = [
        ("flap", HingePattern::FLAP),
        ("lag", HingePattern::LAG),
        ("lag-flap", HingePattern::LAG_FLAP),
        ("lag-flap-pitch", HingePattern::LAG_FLAP_PITCH),
        ("lag-flap-pitch-axial", HingePattern { lag: true, flap: true, pitch: true, axial: true }),
    ];

    /// Parses `flap`, `lag`, `lag-flap`, `lag-flap-pitch` or `lag-flap-pitch-axial`.
    pub fn parse(s: &str) -> Result<Self, String> {
        HingePattern::NAMED.iter().find(|(n, _)| *n == s).map(|(_, p)| *p).ok_or_else(|| {
            let names: Vec<String> = HingePattern::NAMED.iter().map(|(n, _)| format!("`{n}`")).collect();
            format!("unknown hinge pattern `{s}` (expected {}){}", names.join(", "), blade_schema::did_you_mean(blade_schema::closest(s, HingePattern::NAMED.iter().map(|(n, _)| *n))))
        })
    }

    /// Name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        HingePattern::NAMED.iter().find(|(_, p)| *p == self).map_or("custom", |(n, _)| n)
    }
}

/// How the blade is held at the root (the legacy `root` field; `[[hinge]]` entries give
/// hinges with their own stations and springs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Root {
    /// Cantilevered: the root joint's compliance is that of the blade's first half segment.
    Clamped,
    /// Articulated at the root: the root joint's hinges have the root spring.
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

/// A root hinge (`[[hinge]]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootHinge {
    /// Axis: lag (about the normal), flap (about the chordwise axis) or pitch (the bearing).
    pub kind: blade_schema::Hinge,
    /// Station on the pitch axis from the blade root, m.
    pub at: f64,
    /// Torsional spring, N m/rad (a pitch link's stiffness for the bearing).
    pub spring: f64,
    /// Torsional damper, N m s/rad.
    pub damper: f64,
}

/// A kink of the pitch axis (`[[kink]]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Kink {
    /// Station, m.
    pub at: f64,
    /// Jump of the sweep angle, rad (aft positive).
    pub sweep: f64,
    /// Jump of the droop angle, rad (down positive).
    pub droop: f64,
    /// Whether the sweep is the parameter `gamma` of the description (`sweep = "gamma"`), not a
    /// number: one derived model for every sweep angle. Only at a hinge (the paper's blade).
    pub sweep_parameter: Option<String>,
}

/// A concentrated mass (`[[mass]]`): a hub mass, a tip weight, the paper's segment masses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    /// Station on the pitch axis, m.
    pub at: f64,
    /// kg.
    pub mass: f64,
    /// Ahead of the pitch axis along the chord, m.
    pub offset: f64,
}

/// A span-wise property: uniform, or tabulated `(r, value)` with linear interpolation.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// The same value everywhere.
    Uniform(f64),
    /// `(r, value)` rows, `r` from the root, sorted, covering `0..L`.
    Table(Vec<(f64, f64)>),
}

impl Distribution {
    /// The value at `r`.
    pub fn at(&self, r: f64) -> f64 {
        match self {
            Distribution::Uniform(v) => *v,
            Distribution::Table(rows) => {
                let i = rows.partition_point(|x| x.0 <= r).clamp(1, rows.len() - 1);
                let ((r0, v0), (r1, v1)) = (rows[i - 1], rows[i]);
                if r1 == r0 { v1 } else { v0 + (v1 - v0) * (r - r0) / (r1 - r0) }
            }
        }
    }
}

/// The blade's span-wise properties: each field a distribution or absent.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sections {
    fields: Vec<Option<Distribution>>,
}

impl Sections {
    /// The distribution of a field, if given.
    pub fn get(&self, f: Field) -> Option<&Distribution> {
        self.fields.get(f.index()).and_then(Option::as_ref)
    }

    /// Sets a field.
    pub fn set(&mut self, f: Field, d: Option<Distribution>) {
        if self.fields.len() < FIELDS {
            self.fields.resize(FIELDS, None);
        }
        self.fields[f.index()] = d;
    }

    /// The value of a field at `r`, or `default` where the blade does not give it.
    pub fn at(&self, f: Field, r: f64, default: f64) -> f64 {
        self.get(f).map_or(default, |d| d.at(r))
    }

    /// Every station of a table, sorted (the breakpoints of the properties).
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut r: Vec<f64> = self.fields.iter().flatten().flat_map(|d| match d {
            Distribution::Table(rows) => rows.iter().map(|x| x.0).collect(),
            Distribution::Uniform(_) => Vec::new(),
        }).collect();
        r.sort_by(f64::total_cmp);
        r.dedup();
        r
    }

    /// The section mass moments `(i_flap, i_lag)` about the centre of mass at `r`, kg m: given,
    /// or from the radii of gyration, or the polar inertia of a thin section (all of it about
    /// the normal), or zero.
    pub fn inertias(&self, r: f64) -> (f64, f64) {
        let m = self.at(Field::Mass, r, 0.0);
        let flap = self.get(Field::InertiaFlap).map(|d| d.at(r)).or_else(|| self.get(Field::GyrationFlap).map(|d| m * d.at(r).powi(2))).unwrap_or(0.0);
        let lag = self
            .get(Field::InertiaLag)
            .map(|d| d.at(r))
            .or_else(|| self.get(Field::GyrationLag).map(|d| m * d.at(r).powi(2)))
            .or_else(|| self.get(Field::PitchInertia).map(|d| (d.at(r) - flap).max(0.0)))
            .unwrap_or(0.0);
        (flap, lag)
    }
}

/// Rotor inputs (`[rotor]` of a blade file): the blade as the template of a rotor on a hub.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorInputs {
    /// Number of blades.
    pub blades: usize,
    /// Hub degrees of freedom: `(axis "x" or "y", mass kg, stiffness N/m, damping N s/m)`.
    pub hub: Vec<(String, f64, f64, f64)>,
}

/// Everything the discretiser needs, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct BladeProperties {
    /// Model name (snake_case; the description's file name).
    pub name: String,
    /// One line describing the blade.
    pub summary: Option<String>,
    /// Length of the pitch axis from the blade root to the tip, m.
    pub length: f64,
    /// Rotor axis to the blade root, m.
    pub hub_radius: f64,
    /// Span-wise properties.
    pub sections: Sections,
    /// Rotor speed, rad/s.
    pub rotor_speed: f64,
    /// Gravitational acceleration along −z, m/s².
    pub gravity: f64,
    /// Torsional damper at every elastic joint, N m s/rad.
    pub joint_damping: f64,
    /// Spring of the root joint(s) of a legacy hinged root, N m/rad.
    pub root_spring: f64,
    /// Precone, rad.
    pub precone: f64,
    /// Collective pitch, rad (at the pitch bearing, or at a clamped root).
    pub collective: f64,
    /// Number of segments `N` of the elastic part.
    pub segments: usize,
    /// Every segment split in this many (the refined model of a Richardson pair).
    pub refine: usize,
    /// Hinges at each elastic joint.
    pub hinges: HingePattern,
    /// Clamped or (legacy) hinged root.
    pub root: Root,
    /// Root hinges with stations and springs (`[[hinge]]`); empty for a clamped root.
    pub root_hinges: Vec<RootHinge>,
    /// Kinks of the pitch axis.
    pub kinks: Vec<Kink>,
    /// Concentrated masses.
    pub masses: Vec<PointMass>,
    /// The blade as a rotor template, if any.
    pub rotor: Option<RotorInputs>,
    /// Air density for aerodynamic sections (kg/m^3), if they are to be written.
    pub air_density: Option<f64>,
}

impl BladeProperties {
    /// A value of a field at `r` (a default where it is not given).
    pub fn at(&self, f: Field, r: f64) -> f64 {
        self.sections.at(f, r, 0.0)
    }

    /// Whether the blade is straight, untwisted, with its centre of mass and elastic axis on the
    /// pitch axis and without section inertia beyond a pitch inertia: the shipped uniform chains.
    pub fn is_plain(&self) -> bool {
        let absent = |f: Field| self.sections.get(f).is_none_or(|d| matches!(d, Distribution::Uniform(v) if *v == 0.0));
        [Field::Twist, Field::CgOffset, Field::ElasticAxis, Field::Sweep, Field::Droop, Field::InertiaFlap, Field::GyrationFlap].into_iter().all(absent)
            && self.kinks.is_empty()
            && self.precone == 0.0
            && self.collective == 0.0
            && self.root_hinges.is_empty()
    }

    /// Whether every property is one number (no table).
    pub fn is_uniform(&self) -> bool {
        Field::ALL.iter().all(|&f| !matches!(self.sections.get(f), Some(Distribution::Table(_))))
    }

    /// The station of the first joint: the first root hinge's, or the root.
    pub fn elastic_start(&self) -> f64 {
        self.root_hinges.first().map_or(0.0, |h| h.at)
    }

    /// The blade's name for the pairing of its discretisations: its summary, else the model name.
    pub fn blade_name(&self) -> String {
        self.summary.clone().unwrap_or_else(|| self.name.clone())
    }

    /// A hash of everything but the name and the mesh (`fnv1a64:<16 hex digits>`): equal for
    /// the discretisations of one blade at different segment counts.
    pub fn fingerprint(&self) -> String {
        let mut same = self.clone();
        same.name = String::new();
        same.summary = None;
        same.segments = 0;
        same.refine = 0;
        let text = format!("{same:?}");
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in text.bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("fnv1a64:{h:016x}")
    }
}

/// A property that is missing or invalid, by field name (`segments`, `span[2].r`, ...).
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

/// One row of a table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Station {
    /// Arc length along the pitch axis from the root, m.
    pub r: f64,
    /// The row's values, by [`Field`] (absent where the row does not give one).
    pub values: Vec<Option<f64>>,
}

impl Station {
    /// A row at `r` with no values.
    pub fn at(r: f64) -> Station {
        Station { r, values: vec![None; FIELDS] }
    }
    /// The value of a field.
    pub fn get(&self, f: Field) -> Option<f64> {
        self.values.get(f.index()).copied().flatten()
    }
    /// Sets the value of a field.
    pub fn set(&mut self, f: Field, v: Option<f64>) {
        if self.values.len() < FIELDS {
            self.values.resize(FIELDS, None);
        }
        self.values[f.index()] = v;
    }
}

/// Blade inputs before defaults and checks: what a blade file or the command line gives
/// (every field optional). [`BladeInputs::overlay`] puts the command line over the file;
/// [`BladeInputs::resolve`] applies defaults.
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
    /// Uniform values by [`Field`].
    pub uniform: Vec<Option<f64>>,
    /// rad/s.
    pub rotor_speed: Option<f64>,
    /// m/s².
    pub gravity: Option<f64>,
    /// N m s/rad.
    pub joint_damping: Option<f64>,
    /// N m/rad.
    pub root_spring: Option<f64>,
    /// rad.
    pub precone: Option<f64>,
    /// rad.
    pub collective: Option<f64>,
    /// Number of segments (signed so that a negative value can be reported).
    pub segments: Option<i64>,
    /// Refinement factor (signed for the same reason).
    pub refine: Option<i64>,
    /// Hinge pattern.
    pub hinges: Option<HingePattern>,
    /// Root condition.
    pub root: Option<Root>,
    /// The table, if any.
    pub span: Option<Vec<Station>>,
    /// `[[hinge]]` entries.
    pub root_hinges: Vec<RootHinge>,
    /// `[[kink]]` entries.
    pub kinks: Vec<Kink>,
    /// `[[mass]]` entries.
    pub masses: Vec<PointMass>,
    /// `[rotor]`.
    pub rotor: Option<RotorInputs>,
    /// kg/m^3.
    pub air_density: Option<f64>,
}

impl BladeInputs {
    /// The uniform value of a field.
    pub fn uniform(&self, f: Field) -> Option<f64> {
        self.uniform.get(f.index()).copied().flatten()
    }

    /// Sets the uniform value of a field.
    pub fn set_uniform(&mut self, f: Field, v: Option<f64>) {
        if self.uniform.len() < FIELDS {
            self.uniform.resize(FIELDS, None);
        }
        self.uniform[f.index()] = v;
    }

    /// Every field given in `over` replaces the one here. A uniform value of a property
    /// replaces that property's column of the table.
    pub fn overlay(&mut self, over: &BladeInputs) {
        macro_rules! take {
            ($($f:ident),*) => { $( if over.$f.is_some() { self.$f = over.$f.clone(); } )* };
        }
        take!(name, summary, length, hub_radius, rotor_speed, gravity, joint_damping, root_spring, precone, collective, segments, refine, hinges, root, span, rotor, air_density);
        for f in Field::ALL {
            if let Some(v) = over.uniform(f) {
                self.set_uniform(f, Some(v));
                if let Some(rows) = &mut self.span {
                    for row in rows {
                        row.set(f, None);
                    }
                }
            }
        }
        if !over.root_hinges.is_empty() {
            self.root_hinges = over.root_hinges.clone();
        }
        if !over.kinks.is_empty() {
            self.kinks = over.kinks.clone();
        }
        if !over.masses.is_empty() {
            self.masses = over.masses.clone();
        }
    }

    /// Applies the defaults (hub radius, gravity, damping, root spring, precone and collective
    /// 0; hinges `flap`; root `clamped`; length = the table's last `r`; refinement 1) and
    /// checks that every needed property has a value, then [`validate`]s.
    ///
    /// `default_name` is used when no name was given.
    pub fn resolve(&self, default_name: Option<&str>) -> Result<BladeProperties, PropertyError> {
        let hinges = self.hinges.unwrap_or(HingePattern::FLAP);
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
        let mut sections = Sections::default();
        for f in Field::ALL {
            let d = if let Some(v) = self.uniform(f) {
                Some(Distribution::Uniform(v))
            } else if let Some(rows) = rows {
                let given: Vec<Option<f64>> = rows.iter().map(|s| s.get(f)).collect();
                if given.iter().all(Option::is_none) {
                    None
                } else if let Some(i) = given.iter().position(Option::is_none) {
                    return Err(PropertyError::new(format!("span[{i}].{}", f.name()), format!("the table gives {} in some rows but not in this one", f.meaning())));
                } else {
                    Some(Distribution::Table(rows.iter().zip(given).map(|(s, v)| (s.r, v.unwrap_or_default())).collect()))
                }
            } else {
                None
            };
            sections.set(f, d);
        }
        if sections.get(Field::Mass).is_none() {
            return Err(PropertyError::missing("mass_per_length", "the mass per length (kg/m)"));
        }
        let need = |f: Field, why: &str| -> Result<(), PropertyError> {
            if sections.get(f).is_none() {
                return Err(PropertyError::missing(f.name(), &format!("{} ({}), needed by {why}", f.meaning(), f.unit())));
            }
            Ok(())
        };
        let elastic = self.segments != Some(0);
        if elastic && hinges.lag {
            need(Field::LagStiffness, &format!("`{}` hinges", hinges.name()))?;
        }
        if elastic && hinges.flap {
            need(Field::FlapStiffness, &format!("`{}` hinges", hinges.name()))?;
        }
        if elastic && hinges.pitch {
            need(Field::TorsionalStiffness, &format!("`{}` hinges", hinges.name()))?;
            if [Field::PitchInertia, Field::InertiaLag, Field::GyrationLag, Field::InertiaFlap, Field::GyrationFlap].iter().all(|&f| sections.get(f).is_none()) && [Field::CgOffset].iter().all(|&f| sections.get(f).is_none()) {
                return Err(PropertyError::missing("pitch_inertia", "the section's polar inertia (kg m: `pitch_inertia`, or `inertia_lag` and `inertia_flap`, or radii of gyration), needed by pitch hinges"));
            }
        }
        if elastic && hinges.axial {
            need(Field::AxialStiffness, "axial joints")?;
        }
        let segments = self.segments.ok_or_else(|| PropertyError::missing("segments", "the number of segments"))?;
        let least = i64::from(self.root_hinges.is_empty());
        if segments < least || segments as u64 > MAX_SEGMENTS as u64 {
            let what = if least == 0 { "0 (a rigid blade on its hinges)" } else { "1" };
            return Err(PropertyError::new("segments", format!("the number of segments must be between {what} and {MAX_SEGMENTS}, got {segments}")));
        }
        let refine = self.refine.unwrap_or(1);
        if refine < 1 || (segments as u64).saturating_mul(refine as u64) > MAX_SEGMENTS as u64 {
            return Err(PropertyError::new("refine", format!("the refinement must be at least 1 and keep the segments at most {MAX_SEGMENTS}, got {refine}")));
        }
        let root = self.root.unwrap_or(if self.root_hinges.is_empty() { Root::Clamped } else { Root::Hinged });
        if root == Root::Clamped && !self.root_hinges.is_empty() {
            return Err(PropertyError::new("root", "`root = \"clamped\"` contradicts the [[hinge]] entries; remove one of them"));
        }
        if !self.root_hinges.is_empty() && self.root_spring.is_some() {
            return Err(PropertyError::new("root_spring", "give each [[hinge]] its `spring`; `root_spring` is for `root = \"hinged\"` without [[hinge]] entries"));
        }
        let props = BladeProperties {
            name,
            summary: self.summary.clone(),
            length,
            hub_radius: self.hub_radius.unwrap_or(0.0),
            sections,
            rotor_speed: self.rotor_speed.ok_or_else(|| PropertyError::missing("rotor_speed", "the rotor speed (rad/s)"))?,
            gravity: self.gravity.unwrap_or(0.0),
            joint_damping: self.joint_damping.unwrap_or(0.0),
            root_spring: self.root_spring.unwrap_or(0.0),
            precone: self.precone.unwrap_or(0.0),
            collective: self.collective.unwrap_or(0.0),
            segments: segments as usize,
            refine: refine as usize,
            hinges,
            root,
            root_hinges: self.root_hinges.clone(),
            kinks: self.kinks.clone(),
            masses: self.masses.clone(),
            rotor: self.rotor.clone(),
            air_density: self.air_density,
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

fn deg(v: f64) -> String {
    format!("{} deg", Num(v.to_degrees()))
}

/// Checks the properties: the segments; `L > 0`; `a >= 0`; masses and stiffnesses positive,
/// inertias not negative; tables sorted from `r = 0` to `r = L`; offsets within the chord (or a
/// quarter of the length without a chord); angles in range (twist within 90 deg, sweep, droop,
/// precone and the kinks within 60 deg); hinges in order inside the blade; kinks inside it;
/// everything finite; a valid model name.
pub fn validate(p: &BladeProperties) -> Result<(), PropertyError> {
    check_model_name(&p.name).map_err(|m| PropertyError::new("name", m))?;
    if (p.segments == 0 && p.root_hinges.is_empty()) || p.segments > MAX_SEGMENTS {
        return Err(PropertyError::new("segments", format!("the number of segments must be between 1 and {MAX_SEGMENTS} (0 only for a rigid blade on [[hinge]]s), got {}", p.segments)));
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
    let limit = 60f64.to_radians();
    for (field, v) in [("precone", p.precone), ("collective", p.collective)] {
        finite(field, v)?;
        if v.abs() > limit {
            return Err(PropertyError::new(field, format!("must be within 60 deg, got {}", deg(v))));
        }
    }
    for f in Field::ALL {
        let Some(d) = p.sections.get(f) else { continue };
        check_distribution(d, f, p.length)?;
    }
    // Offsets within the chord where a chord is given, else within a quarter of the length.
    for f in [Field::CgOffset, Field::ElasticAxis, Field::AcOffset] {
        let Some(d) = p.sections.get(f) else { continue };
        let rows: Vec<(usize, f64)> = match d {
            Distribution::Uniform(_) => vec![(usize::MAX, 0.0)],
            Distribution::Table(rows) => rows.iter().enumerate().map(|(i, x)| (i, x.0)).collect(),
        };
        for (i, r) in rows {
            let v = d.at(r);
            let (bound, what) = match p.sections.get(Field::Chord) {
                Some(c) => (c.at(r), "the chord"),
                None => (0.25 * p.length, "a quarter of the blade length (no chord is given)"),
            };
            if v.abs() > bound {
                let field = if i == usize::MAX { f.name().to_owned() } else { format!("span[{i}].{}", f.name()) };
                return Err(PropertyError::new(field, format!("{} of {} m is outside {what}, {} m", f.meaning(), Num(v), Num(bound))));
            }
        }
    }
    for (f, bound) in [(Field::Twist, 90f64.to_radians()), (Field::Sweep, limit), (Field::Droop, limit)] {
        let Some(d) = p.sections.get(f) else { continue };
        let values: Vec<(String, f64)> = match d {
            Distribution::Uniform(v) => vec![(f.name().to_owned(), *v)],
            Distribution::Table(rows) => rows.iter().enumerate().map(|(i, x)| (format!("span[{i}].{}", f.name()), x.1)).collect(),
        };
        for (field, v) in values {
            if v.abs() > bound {
                return Err(PropertyError::new(field, format!("{} of {} is out of range (within {}); angles are in rad unless written with a unit, e.g. \"-8 deg\"", f.meaning(), deg(v), deg(bound))));
            }
        }
    }
    for (f, alternatives) in [(Field::InertiaFlap, Field::GyrationFlap), (Field::InertiaLag, Field::GyrationLag)] {
        if p.sections.get(f).is_some() && p.sections.get(alternatives).is_some() {
            return Err(PropertyError::new(alternatives.name(), format!("give {} or {}, not both", f.name(), alternatives.name())));
        }
    }
    if p.sections.get(Field::PitchInertia).is_some() && (p.sections.get(Field::InertiaLag).is_some() || p.sections.get(Field::GyrationLag).is_some()) {
        return Err(PropertyError::new("pitch_inertia", "give the polar `pitch_inertia` (a thin section) or the lagwise section inertia, not both"));
    }
    let start = p.elastic_start();
    for (i, h) in p.root_hinges.iter().enumerate() {
        let field = format!("hinge[{i}].at");
        finite(&field, h.at)?;
        if h.at < 0.0 || h.at >= p.length {
            return Err(PropertyError::new(field, format!("a hinge sits on the blade, 0 <= at < L = {} m, got {} m", Num(p.length), Num(h.at))));
        }
        if i > 0 && h.at < p.root_hinges[i - 1].at {
            return Err(PropertyError::new(field, "the hinges are listed root to tip (increasing `at`)"));
        }
        if p.root_hinges[..i].iter().any(|o| o.kind == h.kind && o.at == h.at) {
            return Err(PropertyError::new(format!("hinge[{i}].type"), format!("two {} hinges at the same station", h.kind.name())));
        }
        for (name, v) in [("spring", h.spring), ("damper", h.damper)] {
            finite(&format!("hinge[{i}].{name}"), v)?;
            if v < 0.0 {
                return Err(PropertyError::new(format!("hinge[{i}].{name}"), format!("must be >= 0, got {}", Num(v))));
            }
        }
    }
    for (i, k) in p.kinks.iter().enumerate() {
        let field = format!("kink[{i}].at");
        finite(&field, k.at)?;
        if k.at <= 0.0 || k.at >= p.length {
            return Err(PropertyError::new(field, format!("a kink sits inside the blade, 0 < at < L = {} m, got {} m", Num(p.length), Num(k.at))));
        }
        for (name, v) in [("sweep", k.sweep), ("droop", k.droop)] {
            finite(&format!("kink[{i}].{name}"), v)?;
            if v.abs() > limit {
                return Err(PropertyError::new(format!("kink[{i}].{name}"), format!("must be within 60 deg, got {}", deg(v))));
            }
        }
    }
    for (i, m) in p.masses.iter().enumerate() {
        for (name, v) in [("at", m.at), ("mass", m.mass), ("offset", m.offset)] {
            finite(&format!("mass[{i}].{name}"), v)?;
        }
        if m.at < 0.0 || m.at > p.length {
            return Err(PropertyError::new(format!("mass[{i}].at"), format!("a mass sits on the blade, 0 <= at <= L = {} m, got {} m", Num(p.length), Num(m.at))));
        }
        if m.mass <= 0.0 {
            return Err(PropertyError::new(format!("mass[{i}].mass"), format!("must be positive, got {} kg", Num(m.mass))));
        }
    }
    let distributed = match p.sections.get(Field::Mass) {
        Some(Distribution::Uniform(v)) => *v > 0.0,
        Some(Distribution::Table(rows)) => rows.iter().any(|r| r.1 > 0.0),
        None => false,
    };
    if !distributed && !p.masses.iter().any(|m| m.at > p.elastic_start()) {
        return Err(PropertyError::new("mass_per_length", "the blade has no mass outboard of its root: give a positive mass per length or [[mass]] entries"));
    }
    if start >= p.length {
        return Err(PropertyError::new("hinge", "the last hinge must be inboard of the tip"));
    }
    if let Some(r) = &p.rotor {
        if !(1..=12).contains(&r.blades) {
            return Err(PropertyError::new("rotor.blades", format!("a rotor has 1 to 12 blades, got {}", r.blades)));
        }
        for (i, (axis, m, k, c)) in r.hub.iter().enumerate() {
            if axis != "x" && axis != "y" {
                return Err(PropertyError::new(format!("rotor.hub[{i}].axis"), format!("a hub moves along `x` or `y`, got `{axis}`")));
            }
            if !(*m > 0.0 && *k >= 0.0 && *c >= 0.0) {
                return Err(PropertyError::new(format!("rotor.hub[{i}]"), "the hub's mass must be positive, its stiffness and damping not negative"));
            }
        }
    }
    if let Some(rho) = p.air_density {
        finite("air_density", rho)?;
        if rho < 0.0 {
            return Err(PropertyError::new("air_density", format!("must be >= 0, got {}", Num(rho))));
        }
        for f in [Field::Chord, Field::LiftSlope] {
            if p.sections.get(f).is_none() {
                return Err(PropertyError::missing(f.name(), &format!("{} ({}), needed by the aerodynamic sections (`air_density` is given)", f.meaning(), f.unit())));
            }
        }
    }
    Ok(())
}

fn check_distribution(d: &Distribution, f: Field, length: f64) -> Result<(), PropertyError> {
    let unit = f.unit();
    let check = |field: String, v: f64| {
        if !v.is_finite() {
            return Err(PropertyError::new(field, format!("must be a finite number, got {v}")));
        }
        if f.positive() && v <= 0.0 {
            return Err(PropertyError::new(field, format!("must be positive, got {} {unit}", Num(v))));
        }
        if f.non_negative() && v < 0.0 {
            return Err(PropertyError::new(field, format!("must not be negative, got {} {unit}", Num(v))));
        }
        Ok(())
    };
    match d {
        Distribution::Uniform(v) => check(f.name().to_owned(), *v),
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
                check(format!("span[{i}].{}", f.name()), v)?;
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
