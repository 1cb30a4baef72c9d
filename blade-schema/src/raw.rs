//! The model-description file as written: serde types that keep the source
//! span of every value (for errors with a place) and serialise back to TOML
//! (`blade chain` builds a [`RawDescription`] and writes it with serde).
//!
//! Nothing here is validated; [`crate::description::validate`] turns a
//! [`RawDescription`] into a [`crate::Description`]. The reference of every
//! field is `docs/model-description.md`.

use serde::{Deserialize, Serialize};
use toml::Spanned;

/// A value without a place in a file (for descriptions built in memory).
pub fn unspanned<T>(value: T) -> Spanned<T> {
    Spanned::new(0..0, value)
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn is_true(b: &bool) -> bool {
    *b
}

/// A whole description file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawDescription {
    /// `[model]`.
    pub model: RawModel,
    /// `[[coordinates]]` (explicit descriptions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub coordinates: Vec<RawCoordinate>,
    /// `[[parameters]]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parameters: Vec<RawParameter>,
    /// `[[points]]` (explicit descriptions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<RawPoint>,
    /// `[[masses]]` (explicit descriptions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub masses: Vec<RawMass>,
    /// `[gravity]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<RawGravity>,
    /// `[[springs]]` (explicit descriptions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub springs: Vec<RawSpring>,
    /// `[[dampers]]` (explicit descriptions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dampers: Vec<RawDamper>,
    /// `[chain]` (chain descriptions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chain: Option<RawChain>,
    /// `[[bodies]]` (tree descriptions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<RawBody>,
    /// `[[joints]]` (tree descriptions).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<RawJoint>,
    /// `[rotor]`: `Nb` copies of a blade template on the hub (rotor descriptions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotor: Option<crate::rotor::RawRotor>,
    /// `[aerodynamics]`: sections on the bodies of a tree.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aerodynamics: Option<crate::aero::RawAerodynamics>,
}

/// `[model]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    /// Registry name, snake_case, equal to the file name.
    pub name: Spanned<String>,
    /// One line.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub summary: String,
    /// Free text (paper equations).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub reference: String,
    /// The parameter that is the rotor speed (rad/s), if any (a chain names it
    /// in `chain.rotor_speed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotor_speed: Option<Spanned<String>>,
}

/// `[[coordinates]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawCoordinate {
    /// Identifier.
    pub name: Spanned<String>,
    /// Human-readable label.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub label: String,
    /// Unit (default `rad`).
    #[serde(default = "default_angle_unit")]
    pub unit: String,
    /// Whether an external generalised force may act on it.
    #[serde(default, skip_serializing_if = "is_false")]
    pub forcible: bool,
}

fn default_angle_unit() -> String {
    "rad".to_owned()
}

/// `[[parameters]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawParameter {
    /// Identifier.
    pub name: Spanned<String>,
    /// Default value in `unit`.
    pub default: Spanned<f64>,
    /// SI unit.
    #[serde(default)]
    pub unit: String,
    /// One-line meaning.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub meaning: String,
    /// Sources, alternative values.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// `[[points]]`: a position given by components or as a sum of earlier points.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawPoint {
    /// Identifier.
    pub name: Spanned<String>,
    /// Inertial x (m), an expression.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<Spanned<String>>,
    /// Inertial y (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<Spanned<String>>,
    /// Inertial z (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<Spanned<String>>,
    /// Earlier points whose positions add up to this one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sum: Option<Spanned<Vec<Spanned<String>>>>,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// `[[masses]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawMass {
    /// The point carrying the mass.
    pub point: Spanned<String>,
    /// Mass (kg), parameters only.
    pub mass: Spanned<String>,
}

/// `[gravity]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawGravity {
    /// Magnitude (m/s^2), parameters only.
    pub acceleration: Spanned<String>,
    /// Direction in the inertial frame (normalised on reading); default down, `[0, 0, -1]`.
    #[serde(default = "default_gravity_direction")]
    pub direction: Spanned<[f64; 3]>,
}

fn default_gravity_direction() -> Spanned<[f64; 3]> {
    unspanned([0.0, 0.0, -1.0])
}

/// `[[springs]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawSpring {
    /// The coordinate.
    pub coordinate: Spanned<String>,
    /// Stiffness (N m/rad), parameters only.
    pub stiffness: Spanned<String>,
    /// Rest angle (rad), parameters only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest: Option<Spanned<String>>,
}

/// `[[dampers]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawDamper {
    /// The coordinate.
    pub coordinate: Spanned<String>,
    /// Coefficient (N m s/rad), parameters only.
    pub coefficient: Spanned<String>,
}

/// `[chain]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawChain {
    /// Rotor axis to the first hinge (m), parameters only.
    pub hub_radius: Spanned<String>,
    /// A point mass at the first hinge (kg), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hub_mass: Option<Spanned<String>>,
    /// `"relative"` (default) or `"absolute"` (the paper's Flap-Flap convention).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flap_angles: Option<Spanned<String>>,
    /// Rotor speed (rad/s), parameters only; a bare parameter name makes that
    /// parameter the model's rotor speed.
    pub rotor_speed: Spanned<String>,
    /// `[[chain.links]]`, root to tip.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<RawLink>,
}

/// `[[chain.links]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawLink {
    /// What the link is (for readers of the file; ignored by the derivation).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
    /// `"lag"` or `"flap"`.
    pub hinge: Spanned<String>,
    /// The hinge's coordinate.
    pub coordinate: Spanned<String>,
    /// Human-readable label of the coordinate.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub label: String,
    /// Hinge to the link's mass (m).
    pub hinge_to_mass: Spanned<String>,
    /// Hinge to the next hinge (m); required except on the last link.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hinge_to_next: Option<Spanned<String>>,
    /// Mass (kg).
    pub mass: Spanned<String>,
    /// Torsional spring (N m/rad).
    pub spring: Spanned<String>,
    /// Torsional damper (N m s/rad).
    pub damper: Spanned<String>,
    /// Equilibrium offset of the coordinate (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<Spanned<String>>,
    /// Sweep of the link before its hinge (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<Spanned<String>>,
    /// Principal moments of inertia of the link about its mass point, in the
    /// link frame `[x, y, z]` (kg m^2); absent for a point mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Spanned<Vec<Spanned<Scalar>>>>,
    /// Whether an external generalised force may act on the coordinate (default true).
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub forcible: bool,
}

fn yes() -> bool {
    true
}

/// A number or an expression, in a vector field (`com = [0, "-L/2", 0]`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Scalar {
    /// A literal number.
    Number(f64),
    /// An expression (parameters only, unless the field says otherwise).
    Text(String),
}

impl Scalar {
    /// The expression text (a number written as it reads back).
    pub fn text(&self) -> String {
        match self {
            Scalar::Number(v) => format!("{v}"),
            Scalar::Text(s) => s.clone(),
        }
    }
}

/// A vector of three numbers or expressions, with the place of each.
pub type RawVector = Spanned<Vec<Spanned<Scalar>>>;

/// `[[bodies]]`: a rigid body of a tree.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    /// Identifier (not `ground`).
    pub name: Spanned<String>,
    /// Mass (kg), parameters only; absent or zero for a massless frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Spanned<Scalar>>,
    /// Centre of mass in the body frame (m); default the body origin (the joint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<RawVector>,
    /// Principal moments `[Ixx, Iyy, Izz]` about the centre of mass in body
    /// axes (kg m^2); absent for a point mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<RawVector>,
    /// Off-diagonal entries `[Ixy, Ixz, Iyz]` of the inertia tensor (kg m^2;
    /// tensor entries, i.e. minus the products of inertia); default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub products: Option<RawVector>,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// An axis: a name (`flap`, `lag`, `pitch`, `x`, `y`, `z`, `-x`, ...) or a unit vector.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum RawAxis {
    /// A named axis.
    Named(String),
    /// Components in the joint frame.
    Vector(Vec<Scalar>),
}

/// A joint spring: linear about a rest value, or a potential of the coordinate.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawJointSpring {
    /// Stiffness (N m/rad or N/m), parameters only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<Spanned<Scalar>>,
    /// Rest value of the coordinate (rad or m), parameters only; default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest: Option<Spanned<Scalar>>,
    /// Potential energy (J) as an expression of the joint's coordinate and parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub potential: Option<Spanned<String>>,
}

/// `[[joints]]`: connects a body to its parent.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawJoint {
    /// Identifier.
    pub name: Spanned<String>,
    /// The parent body, or `ground`.
    pub parent: Spanned<String>,
    /// The child body.
    pub child: Spanned<String>,
    /// `revolute`, `prismatic` or `fixed`.
    #[serde(rename = "type")]
    pub kind: Spanned<String>,
    /// Axis of a revolute or prismatic joint, in the joint frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Spanned<RawAxis>>,
    /// The coordinate that drives the joint (a free joint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinate: Option<Spanned<String>>,
    /// Prescribed angle of a revolute joint (rad), parameters and `t`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<Spanned<String>>,
    /// Prescribed displacement of a prismatic joint (m), parameters and `t`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub displacement: Option<Spanned<String>>,
    /// Fixed part of the motion: the joint turns by `preset + q` (rad) or
    /// slides by `preset + q` (m); parameters only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<Spanned<Scalar>>,
    /// Joint position in the parent body frame (m); default the parent's origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<RawVector>,
    /// Sweep: a fixed rotation of the joint frame by `-sweep` about the lag axis (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<Spanned<Scalar>>,
    /// Pre-lag: a fixed rotation by `prelag` about the lag axis (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prelag: Option<Spanned<Scalar>>,
    /// Precone: a fixed rotation by `precone` about the flap axis, after the lag-axis rotation (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub precone: Option<Spanned<Scalar>>,
    /// Droop: a fixed rotation by `-droop` about the flap axis (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub droop: Option<Spanned<Scalar>>,
    /// A spring on the coordinate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring: Option<Spanned<RawJointSpring>>,
    /// A Rayleigh damper on the coordinate (N m s/rad or N s/m), parameters only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damper: Option<Spanned<Scalar>>,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}
