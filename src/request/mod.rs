//! Typed analysis requests: what a user asks of the runtime, as data.
//!
//! Each analysis has one request type ([`SimulateRequest`], [`SweepRequest`], [`ModesRequest`],
//! [`CampbellRequest`], [`StabilityRequest`], [`PeriodicRequest`], [`LineariseRequest`], [`TrimRequest`],
//! [`LoadsRequest`]) that the
//! command line (`blade-cli`) builds from its flags and the Python package from its keyword
//! arguments. A request is plain, serialisable data (a shard manifest stores the request it was
//! computed from, and `blade merge` validates it again); [`Request::validate`] turns it into the
//! analysis it describes, or refuses it with a [`RequestError`] that names the [`Field`] at
//! fault. Validation owns every refusal (a rotor in `modes`, a rotor speed that is not positive,
//! momentum inflow without the model data, a mass matrix that is not positive definite) and
//! every default (the model, `per_rev`, `harmonics`: each request's `DEFAULT_*` constants), so
//! that the front ends only translate.
//!
//! The analyses themselves live in [`crate::modal`], [`crate::stability`], [`crate::run`] and
//! [`crate::sweep`]; the validated analysis types here call them.

pub mod blade;
pub mod campbell;
pub mod linearise;
pub mod loads;
pub mod modes;
pub mod periodic;
pub mod simulate;
pub mod stability;
pub mod sweep;
pub mod trim;

use std::fmt;
use std::str::FromStr;

use blade_core::{Model, Num, Registry};

use crate::hold::Held;
use serde::{Deserialize, Serialize};

pub use blade::{BladeSpec, DiscretisedBlade};
pub use campbell::{CampbellAnalysis, CampbellRequest};
pub use linearise::{LineariseAnalysis, LineariseRequest};
pub use loads::{LoadsAnalysis, LoadsRequest};
pub use modes::{ModesAnalysis, ModesOutput, ModesRequest};
pub use periodic::{PeriodicAnalysis, PeriodicOutput, PeriodicRequest};
pub use simulate::SimulateRequest;
pub use stability::{StabilityAnalysis, StabilityRequest};
pub use sweep::SweepRequest;
pub use trim::{TrimAnalysis, TrimRequest};

/// A request that validates into the analysis it describes.
pub trait Request: Serialize + for<'de> Deserialize<'de> {
    /// The validated analysis.
    type Analysis;

    /// Checks the request against the models of `registry` before anything is computed or
    /// written.
    ///
    /// # Errors
    /// A [`RequestError`] naming the field at fault.
    fn validate(&self, registry: &Registry) -> Result<Self::Analysis, RequestError>;
}

/// The part of a request a [`RequestError`] is about. The command line names it by its flag
/// (`--omega`), the Python package by its argument (`omega=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// The model name (the message names the model).
    Model,
    /// A parameter override (the message names the parameter).
    Set,
    /// The case file (the message names the file and its place).
    Case,
    /// The swept parameter.
    Param,
    /// The swept parameter's values.
    Values,
    /// The unit of the values or of the rotor speeds.
    Unit,
    /// The rotor speeds.
    Omega,
    /// The stability method.
    Method,
    /// Where the inflow comes from.
    Inflow,
    /// The harmonics of a periodic response.
    Harmonics,
    /// The highest per-rev line of a Campbell diagram.
    PerRev,
    /// The integrator of a run.
    Integrator,
    /// The relative tolerance of a run.
    Rtol,
    /// The absolute tolerance of a run.
    Atol,
    /// The number of output samples of a run.
    Samples,
    /// The end time of a run.
    TEnd,
    /// The plot formats.
    Plots,
    /// The shard of a sharded analysis.
    Shard,
    /// The blade file of a model discretised at run time.
    Blade,
    /// The segments of a blade file's chain.
    Segments,
    /// The Richardson extrapolation of a discretised blade's frequencies.
    Richardson,
    /// The azimuths of a rotor's linearisation.
    Azimuths,
    /// The coordinates held at zero.
    Hold,
    /// The controls of a trim.
    Controls,
    /// The targets of a trim.
    Targets,
    /// The harmonics of the hub loads.
    LoadHarmonics,
}

/// A request that cannot be analysed: what is wrong, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct RequestError {
    /// The field at fault, if the error is about one.
    pub field: Option<Field>,
    /// What is wrong (without the field's name: the front end adds it).
    pub message: String,
}

impl RequestError {
    /// An error about `field`.
    pub fn new(field: Field, message: impl fmt::Display) -> Self {
        RequestError { field: Some(field), message: message.to_string() }
    }

    /// An error about the request as a whole (a model that cannot be analysed this way).
    pub fn general(message: impl fmt::Display) -> Self {
        RequestError { field: None, message: message.to_string() }
    }
}

/// A parameter value as given: an SI number, or text with an optional unit (`"20deg"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// In the parameter's SI unit.
    Number(f64),
    /// A number with an optional unit, as on the command line (`-45 deg`, `300 rpm`).
    Text(String),
}

/// One parameter override.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    /// The parameter.
    pub name: String,
    /// Its value.
    pub value: ParamValue,
}

impl Setting {
    /// `name = value` in SI units.
    pub fn number(name: impl Into<String>, value: f64) -> Self {
        Setting { name: name.into(), value: ParamValue::Number(value) }
    }
}

impl FromStr for Setting {
    type Err = crate::params::ParamError;

    /// `name=value[unit]` (`kb=2900`, `gamma=-45deg`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, value) = s.split_once('=').ok_or_else(|| crate::params::ParamError::NotAnOverride(s.to_owned()))?;
        Ok(Setting { name: name.trim().to_owned(), value: ParamValue::Text(value.to_owned()) })
    }
}

/// A model of the registry with parameter overrides, applied in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelSpec {
    /// The registry name.
    pub name: String,
    /// Overrides of its defaults.
    #[serde(default)]
    pub set: Vec<Setting>,
    /// A blade file discretised at run time in place of the registry's model `name`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blade: Option<BladeSpec>,
    /// Coordinates held at zero (a support that does not move, [`crate::hold::Held`]); `hub`
    /// names every fixed-frame coordinate of a rotor.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hold: Vec<String>,
}

impl ModelSpec {
    /// The model with its defaults.
    pub fn named(name: impl Into<String>) -> Self {
        ModelSpec { name: name.into(), set: Vec::new(), blade: None, hold: Vec::new() }
    }

    /// The model with these overrides, checked for physical sense ([`check_physics`]).
    ///
    /// # Errors
    /// An unknown model ([`Field::Model`]), an unknown parameter or a bad value ([`Field::Set`]),
    /// parameters that leave the mass matrix not positive definite.
    pub fn build(&self, registry: &Registry) -> Result<Box<dyn Model>, RequestError> {
        let mut model = self.build_unchecked(registry)?;
        apply(model.as_mut(), &self.set)?;
        check_physics(model.as_ref())?;
        self.held(model)
    }

    /// The model with its overrides and the coordinates [`ModelSpec::hold`] holds, or, when it
    /// holds none and `hub` is set, every fixed-frame coordinate of a rotor (what `blade trim`
    /// and `blade loads` do: a rotor's hub loads are its held hub's reactions).
    ///
    /// # Errors
    /// As [`ModelSpec::build`]; an unknown or repeated held coordinate ([`Field::Hold`]).
    pub fn build_held(&self, registry: &Registry, hub: bool) -> Result<Held, RequestError> {
        let mut model = self.build_unchecked(registry)?;
        apply(model.as_mut(), &self.set)?;
        check_physics(model.as_ref())?;
        let names = if self.hold.is_empty() && hub && !hub_coordinates(model.info()).is_empty() { vec!["hub".to_owned()] } else { self.hold.clone() };
        let names = hold_names(model.info(), &names)?;
        Held::new(model, &names).map_err(|e| RequestError::new(Field::Hold, e))
    }

    fn held(&self, model: Box<dyn Model>) -> Result<Box<dyn Model>, RequestError> {
        if self.hold.is_empty() {
            return Ok(model);
        }
        let names = hold_names(model.info(), &self.hold)?;
        let held = Held::new(model, &names).map_err(|e| RequestError::new(Field::Hold, e))?;
        check_physics(&held)?;
        Ok(Box::new(held))
    }

    /// The model of a blade file: [`ModelSpec::blade`] with these overrides.
    pub fn of_blade(blade: BladeSpec, set: Vec<Setting>) -> Self {
        ModelSpec { name: String::new(), set, blade: Some(blade), hold: Vec::new() }
    }

    /// The model with its overrides and its segments multiplied by `refine` (a blade file only;
    /// the registry's models are built as they are).
    ///
    /// # Errors
    /// As [`ModelSpec::build`].
    pub fn build_refined(&self, registry: &Registry, refine: u32) -> Result<Box<dyn Model>, RequestError> {
        let mut model = match &self.blade {
            Some(b) => b.model(refine)?,
            None => self.build_unchecked(registry)?,
        };
        apply(model.as_mut(), &self.set)?;
        check_physics(model.as_ref())?;
        self.held(model)
    }

    fn build_unchecked(&self, registry: &Registry) -> Result<Box<dyn Model>, RequestError> {
        match &self.blade {
            Some(b) => b.model(1),
            None => registry.model(&self.name).map_err(|e| RequestError::new(Field::Model, e)),
        }
    }
}

/// A rotor's hub coordinates: its fixed-frame coordinates but the inflow states.
fn hub_coordinates(info: &blade_core::ModelInfo) -> Vec<usize> {
    info.rotor.map(|r| r.fixed).unwrap_or_default().iter().copied().filter(|&i| !info.roles.is_inflow_state(i)).collect()
}

/// The held coordinates' names with `hub` written out as a rotor's fixed-frame coordinates (unless
/// the model has a coordinate named `hub`).
///
/// # Errors
/// [`Field::Hold`]: `hub` for a model that is not a rotor on a moving hub.
fn hold_names(info: &blade_core::ModelInfo, names: &[String]) -> Result<Vec<String>, RequestError> {
    let mut out = Vec::new();
    for n in names {
        if n.trim() == "hub" && info.coordinate_index("hub").is_none() {
            let fixed = hub_coordinates(info);
            if fixed.is_empty() {
                return Err(RequestError::new(Field::Hold, format!("`hub` holds a rotor's fixed-frame coordinates, and model `{}` has none; name the coordinates to hold", info.name)));
            }
            out.extend(fixed.iter().map(|&i| info.coordinates[i].name.to_owned()));
        } else {
            out.push(n.trim().to_owned());
        }
    }
    Ok(out)
}

/// Applies overrides in order.
///
/// # Errors
/// [`Field::Set`] naming the parameter.
pub fn apply(model: &mut dyn Model, set: &[Setting]) -> Result<(), RequestError> {
    for s in set {
        let index = crate::params::parameter_index(model, &s.name).map_err(|e| RequestError::new(Field::Set, e))?;
        let value = match &s.value {
            ParamValue::Number(v) if v.is_finite() => *v,
            ParamValue::Number(v) => return Err(RequestError::new(Field::Set, format!("parameter `{}`: {} is not a finite number", s.name, Num(*v)))),
            ParamValue::Text(text) => {
                let unit = model.info().parameters[index].unit;
                blade_schema::units::parse_value(text, unit).map_err(|e| RequestError::new(Field::Set, format!("parameter `{}`: {e}", s.name)))?
            }
        };
        model.set_param_by_index(index, value);
    }
    Ok(())
}

/// The one check of physical sense every analysis makes before it computes: at rest
/// (`t = 0`, `q = 0`, `q' = 0`) the mass matrix must be finite, symmetric and positive
/// definite (a negative or zero mass or inertia makes it indefinite or singular, and an
/// analysis of such a system would run without bound or report nonsense), and the forces
/// finite.
///
/// # Errors
/// [`Field::Set`]: the parameters, naming the coordinate where positive definiteness fails.
pub fn check_physics(model: &dyn Model) -> Result<(), RequestError> {
    let info = model.info();
    let n = info.dof();
    let zero = vec![0.0; n];
    let mut m = vec![0.0; n * n];
    model.mass_matrix(0.0, &zero, &mut m);
    let mut f = vec![0.0; n];
    model.forces(0.0, &zero, &zero, &mut f);
    let refuse = |why: String| RequestError::new(Field::Set, format!("model `{}` with these parameters: {why}; check the masses and inertias", info.name));
    // Pitt–Peters inflow is normalised by the tip speed and carried by the air.
    if let (Some(states), Some(speed)) = (info.roles.inflow_states, info.roles.rotor_speed) {
        let (omega, speed) = (model.params()[speed], &info.parameters[speed]);
        let density = model.aerodynamics(0.0, &zero, &zero).map_or(0.0, |a| a.density);
        if !(omega > 0.0 && density > 0.0) {
            return Err(RequestError::new(Field::Set, format!("model `{}` carries Pitt–Peters inflow states ({}, ...), which need a turning rotor in air: `{}` = {} rad/s and the air density {} kg/m^3 must be positive", info.name, info.coordinates[states[0]].name, speed.name, Num(omega), Num(density))));
        }
    }
    if let Some(i) = m.iter().position(|x| !x.is_finite()) {
        return Err(refuse(format!("the mass matrix at rest has a non-finite entry ({}, {})", i % n + 1, i / n + 1)));
    }
    if let Some(i) = f.iter().position(|x| !x.is_finite()) {
        return Err(refuse(format!("the force on `{}` at rest is not finite", info.coordinates[i].name)));
    }
    match cholesky_pivot(&m, n) {
        None => Ok(()),
        Some((k, pivot)) => Err(refuse(format!(
            "the mass matrix at rest is not positive definite (its Cholesky pivot of coordinate `{}` is {} {}), so no motion of the model is defined",
            info.coordinates[k].name,
            Num(pivot),
            mass_unit(info.coordinates[k].unit)
        ))),
    }
}

/// The unit of a mass-matrix diagonal entry for a coordinate in `unit`.
fn mass_unit(unit: &str) -> &'static str {
    if unit == "m" { "kg" } else { "kg m^2" }
}

/// The first Cholesky pivot of the column-major `n x n` matrix `m` that is not positive
/// relative to the matrix' scale (`1e-12` of its largest diagonal entry), with its value;
/// `None` when `m` is positive definite.
fn cholesky_pivot(m: &[f64], n: usize) -> Option<(usize, f64)> {
    let scale = (0..n).map(|i| m[i + n * i].abs()).fold(0.0, f64::max);
    let floor = 1e-12 * scale;
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let mut d = m[j + n * j];
        for k in 0..j {
            d -= l[j + n * k] * l[j + n * k];
        }
        if d.is_nan() || d <= floor {
            return Some((j, d));
        }
        let djj = d.sqrt();
        l[j + n * j] = djj;
        for i in j + 1..n {
            let mut s = 0.5 * (m[i + n * j] + m[j + n * i]);
            for k in 0..j {
                s -= l[i + n * k] * l[j + n * k];
            }
            l[i + n * j] = s / djj;
        }
    }
    None
}

/// Values of a swept parameter: text as on the command line (`-45,0,45` with an optional
/// default unit), or SI numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Values {
    /// Comma-separated values, each with an optional unit; `unit` applies to those without one
    /// and is the unit values are shown in.
    Text {
        /// The list.
        text: String,
        /// The default and display unit.
        unit: Option<String>,
    },
    /// SI values, shown in SI.
    Numbers(Vec<f64>),
}

/// A parameter swept over values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamSweep {
    /// The parameter.
    pub param: String,
    /// Its values.
    pub values: Values,
}

impl ParamSweep {
    /// Checks the sweep for `model`: a known parameter, a unit that fits it, at least one value,
    /// at most [`blade_schema::units::MAX_POINTS`], every value finite, no value twice (as shown
    /// in the display unit, so that every point has its own name).
    ///
    /// # Errors
    /// [`Field::Param`], [`Field::Unit`] or [`Field::Values`].
    pub fn validate(&self, model: &dyn Model) -> Result<SweepValues, RequestError> {
        let param = &self.param;
        let index = crate::params::parameter_index(model, param).map_err(|e| RequestError::new(Field::Param, e))?;
        let si_unit = model.info().parameters[index].unit;
        let (si, display) = match &self.values {
            Values::Text { text, unit } => {
                let display = match unit {
                    None => ValueDisplay::si(si_unit),
                    Some(u) => {
                        let factor = blade_schema::units::parse_value(&format!("1 {u}"), si_unit).map_err(|e| RequestError::new(Field::Unit, format!("parameter `{param}`: {e}")))?;
                        ValueDisplay { unit: u.trim().to_owned(), factor }
                    }
                };
                if text.split(',').all(|s| s.trim().is_empty()) {
                    return Err(RequestError::new(Field::Values, "no values given; write e.g. `-45,0,45` with the unit `deg`"));
                }
                let si = blade_schema::units::parse_list(text, unit.as_deref(), si_unit).map_err(|e| RequestError::new(Field::Values, format!("parameter `{param}`: {e}")))?;
                (si, display)
            }
            Values::Numbers(v) => {
                if v.is_empty() {
                    return Err(RequestError::new(Field::Values, "no values given"));
                }
                if v.len() > blade_schema::units::MAX_POINTS {
                    return Err(RequestError::new(Field::Values, format!("{} values; at most {} are accepted", v.len(), blade_schema::units::MAX_POINTS)));
                }
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(RequestError::new(Field::Values, format!("parameter `{param}`: {} is not a finite number", Num(*x))));
                }
                (v.clone(), ValueDisplay::si(si_unit))
            }
        };
        let mut seen = std::collections::HashSet::new();
        for &v in &si {
            if !seen.insert(display.text(v)) {
                return Err(RequestError::new(Field::Values, format!("`{}` appears more than once", display.text(v))));
            }
        }
        Ok(SweepValues { index, si, display })
    }
}

/// How swept values are shown: in `unit`, where one `unit` is `factor` SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueDisplay {
    /// Unit text (`deg`, `rad`, `N m/rad`).
    pub unit: String,
    /// SI value of one `unit`.
    pub factor: f64,
}

impl ValueDisplay {
    /// The value in the SI unit itself.
    pub fn si(unit: &str) -> Self {
        ValueDisplay { unit: unit.to_owned(), factor: 1.0 }
    }

    /// `si` expressed in this unit, rounded to 12 significant digits so that
    /// e.g. `-45 deg` read and converted to radians shows as `-45`, not
    /// `-45.00000000000001`.
    pub fn show(&self, si: f64) -> f64 {
        round_sig(si / self.factor, 12)
    }

    /// Deterministic text of `si` in this unit (no unit suffix): `-45`, `0.5`, `2900`.
    pub fn text(&self, si: f64) -> String {
        crate::output::format_float(self.show(si))
    }
}

fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return if x == 0.0 { 0.0 } else { x };
    }
    let s = format!("{:.*e}", (digits - 1) as usize, x);
    s.parse().unwrap_or(x)
}

/// The swept parameter and its values, checked ([`crate::request::ParamSweep::validate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepValues {
    /// Index of the parameter.
    pub index: usize,
    /// The values, SI.
    pub si: Vec<f64>,
    /// How they are shown.
    pub display: ValueDisplay,
}

/// Rotor speeds: a range `FROM:TO:STEP` (in `unit`, default rad/s), or rad/s numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Speeds {
    /// `FROM:TO:STEP`, inclusive.
    Range {
        /// The range.
        text: String,
        /// Its unit: `rad/s` (default), `rpm` or `Hz`.
        unit: Option<String>,
    },
    /// The speeds, rad/s.
    List(Vec<f64>),
}

impl Speeds {
    /// The speeds in rad/s: at most [`blade_schema::units::MAX_POINTS`], every one finite.
    ///
    /// # Errors
    /// [`Field::Omega`].
    pub fn resolve(&self) -> Result<Vec<f64>, RequestError> {
        let omegas = match self {
            Speeds::Range { text, unit } => blade_schema::units::parse_range(text, unit.as_deref(), "rad/s").map_err(|e| RequestError::new(Field::Omega, e))?,
            Speeds::List(v) => {
                if v.len() > blade_schema::units::MAX_POINTS {
                    return Err(RequestError::new(Field::Omega, format!("{} speeds; at most {} are accepted", v.len(), blade_schema::units::MAX_POINTS)));
                }
                v.clone()
            }
        };
        if omegas.is_empty() {
            return Err(RequestError::new(Field::Omega, "no rotor speeds given"));
        }
        if let Some(w) = omegas.iter().find(|w| !w.is_finite()) {
            return Err(RequestError::new(Field::Omega, format!("every rotor speed must be finite, got {} rad/s", Num(*w))));
        }
        Ok(omegas)
    }
}

/// Why a validated analysis did not produce its result.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The cancel flag was set (Ctrl-C, SIGTERM, `KeyboardInterrupt`).
    #[error("interrupted")]
    Interrupted,
    /// Not a single point of the analysis could be computed: nothing is written.
    #[error("no {what} could be analysed; first: {first}")]
    NothingAnalysed {
        /// What the points are (`rotor speed`, `configuration`).
        what: &'static str,
        /// The first point's failure.
        first: String,
    },
    /// The analysis failed (its message names the configuration).
    #[error("{0}")]
    Failed(String),
}

/// Returns [`AnalysisError::Interrupted`] once `cancel` is set.
pub fn check_cancel(cancel: Option<&std::sync::atomic::AtomicBool>) -> Result<(), AnalysisError> {
    match cancel {
        Some(c) if c.load(std::sync::atomic::Ordering::Relaxed) => Err(AnalysisError::Interrupted),
        _ => Ok(()),
    }
}

/// `f` at every index, in parallel, in order; each point first checks `cancel` (so that an
/// interruption stops at the next point), and the whole once more at the end.
///
/// # Errors
/// [`AnalysisError::Interrupted`].
pub fn each<T: Send>(indices: &[usize], cancel: Option<&std::sync::atomic::AtomicBool>, f: impl Fn(usize) -> T + Sync) -> Result<Vec<T>, AnalysisError> {
    use rayon::prelude::*;
    let points = indices
        .par_iter()
        .map(|&i| {
            check_cancel(cancel)?;
            Ok(f(i))
        })
        .collect::<Result<Vec<T>, AnalysisError>>()?;
    check_cancel(cancel)?;
    Ok(points)
}

/// The error when no point was analysed (naming the first failure), `None` when some were.
pub fn none_analysed<T, E: fmt::Display>(points: &[Result<T, E>], what: &'static str) -> Option<AnalysisError> {
    if points.iter().any(Result::is_ok) {
        return None;
    }
    let first = points.iter().find_map(|p| p.as_ref().err()).map(ToString::to_string).unwrap_or_default();
    Some(AnalysisError::NothingAnalysed { what, first })
}

/// A rotor's equations are periodic while a fixed-frame coordinate is free: refused by the
/// analyses of one frozen instant (`modes`, `campbell`, `linearise`). On a fixed hub (`--hold hub`)
/// they are not ([`crate::modal::modes::is_periodic_rotor`]).
fn refuse_rotor(model: &dyn Model) -> Result<(), RequestError> {
    match crate::modal::modes::is_periodic_rotor(model.info()) {
        true => Err(RequestError::new(Field::Model, crate::modal::ModalError::periodic(model.info()))),
        false => Ok(()),
    }
}

/// The index of the rotor-speed parameter, or the refusal of an analysis that needs one.
fn rotor_speed(model: &dyn Model, what: &str) -> Result<usize, RequestError> {
    let info = model.info();
    info.roles.rotor_speed.ok_or_else(|| RequestError::new(Field::Model, format!("model `{}` names no rotor-speed parameter ([model] rotor_speed), so it has no {what}", info.name)))
}

/// The rotor-speed parameter, refused when the model names none or its value is not positive.
fn positive_rotor_speed(model: &dyn Model, what: &str) -> Result<usize, RequestError> {
    let speed = rotor_speed(model, what)?;
    positive_speeds(&[model.params()[speed]], Field::Set).map_err(|e| RequestError::new(Field::Set, format!("the rotor speed `{}`: {}", model.info().parameters[speed].name, e.message)))?;
    Ok(speed)
}

/// Refuses momentum inflow for a model without `[aerodynamics.momentum]`.
fn check_inflow(model: &dyn Model, inflow: crate::stability::inflow::Inflow) -> Result<(), RequestError> {
    crate::stability::inflow::check(model.info(), inflow).map_err(|e| RequestError::new(Field::Inflow, e))
}

/// Refuses rotor speeds that are not positive (a periodic system needs a period).
fn positive_speeds(omegas: &[f64], field: Field) -> Result<(), RequestError> {
    match omegas.iter().find(|w| w.is_nan() || **w <= 0.0) {
        Some(w) => Err(RequestError::new(field, format!("every rotor speed must be positive (a periodic system needs a period), got {} rad/s", Num(*w)))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_pivots_name_the_failing_coordinate() {
        // [[2, 1], [1, 2]] is positive definite; [[1, 2], [2, 1]] is not (pivot 1 - 4 = -3).
        assert_eq!(cholesky_pivot(&[2.0, 1.0, 1.0, 2.0], 2), None);
        let (k, d) = cholesky_pivot(&[1.0, 2.0, 2.0, 1.0], 2).unwrap();
        assert_eq!(k, 1);
        assert!((d + 3.0).abs() < 1e-15);
        assert_eq!(cholesky_pivot(&[0.0, 0.0, 0.0, 1.0], 2).map(|p| p.0), Some(0));
        assert_eq!(cholesky_pivot(&[1.0, 1.0, 1.0, 1.0], 2).map(|p| p.0), Some(1), "singular");
    }

    #[test]
    fn settings_parse_from_the_command_line_form() {
        let s: Setting = "gamma=-45deg".parse().unwrap();
        assert_eq!(s, Setting { name: "gamma".into(), value: ParamValue::Text("-45deg".into()) });
        assert!("gamma".parse::<Setting>().is_err());
        let json = serde_json::to_string(&vec![Setting::number("kb", 2900.0), s]).unwrap();
        assert_eq!(json, r#"[{"name":"kb","value":2900.0},{"name":"gamma","value":"-45deg"}]"#);
    }
}
