//! The periodic response of a model and its Floquet stability, for one configuration or against a
//! parameter (`blade periodic`): the steady state ([`super::steady::Periodic`]: the constant
//! equilibrium where it holds, else the orbit by shooting), its harmonics in the azimuth
//! `psi = Omega t` (`beta_0`, `beta_1c`, `beta_1s`, ...), and the characteristic exponents of the
//! Floquet analysis about it.
//!
//! What `blade periodic` writes: `periodic.csv` (one row per value: every coordinate's harmonics,
//! the least stable exponent and its mode), `periodic.json` (the same with every mode), and the
//! plots `harmonics.png`/`.svg` (the first harmonics against the parameter) and
//! `real_part.png`/`.svg` (the exponents' real parts); staged and committed together.

use std::fmt::Write as _;
use std::path::Path;

use blade_core::{Fixed, Model, ModelInfo};

use super::inflow::{momentum_inflow, Inflow, InflowTrim, MomentumOptions};
use super::orbit::{harmonics, ShootingOptions};
use super::{floquet, FloquetOptions, Periodic, RotorMode, StabilityError, Steady};
use crate::modal::NewtonOptions;
use crate::output::{stage_json, stage_plot, Column, FileRecord, OutputError, Plot, Series, SeriesStyle, StagedSet, Table};

/// Harmonics reported per coordinate by default.
pub const DEFAULT_HARMONICS: usize = 2;

/// Settings of a periodic response. Defaults: 2 harmonics from 128 samples per revolution,
/// shooting and Floquet as their defaults.
#[derive(Debug, Clone)]
pub struct ResponseOptions {
    /// Harmonics reported per coordinate (`1c`, `1s`, ... up to this order).
    pub harmonics: usize,
    /// Samples per revolution of the discrete Fourier sums.
    pub samples: usize,
    /// Shooting settings.
    pub shooting: ShootingOptions,
    /// Floquet settings.
    pub floquet: FloquetOptions,
    /// Equilibrium settings (the steady state's test and the shooting's start).
    pub newton: NewtonOptions,
    /// Where the inflow comes from.
    pub inflow: Inflow,
    /// Settings of the momentum inflow.
    pub momentum: MomentumOptions,
}

impl Default for ResponseOptions {
    fn default() -> Self {
        ResponseOptions { harmonics: DEFAULT_HARMONICS, samples: 128, shooting: ShootingOptions::default(), floquet: FloquetOptions::default(), newton: NewtonOptions::default(), inflow: Inflow::AsSet, momentum: MomentumOptions::default() }
    }
}

/// The response at one configuration.
#[derive(Debug, Clone)]
pub struct Response {
    /// The swept parameter's value (SI), `None` for one configuration.
    pub value: Option<f64>,
    /// The rotor speed (rad/s).
    pub omega: f64,
    /// Whether the steady state is a periodic orbit (else the constant equilibrium).
    pub periodic: bool,
    /// Shooting iterations (0 for an equilibrium).
    pub iterations: usize,
    /// `harmonics[i] = [c0, c1, s1, c2, s2, ...]` of coordinate `i`.
    pub harmonics: Vec<Vec<f64>>,
    /// The Floquet modes about the steady state.
    pub modes: Vec<RotorMode>,
    /// The momentum inflow, when it was found (`Inflow::Momentum`).
    pub inflow: Option<InflowTrim>,
}

impl Response {
    /// The least stable mode.
    pub fn least_stable(&self) -> Option<&RotorMode> {
        self.modes.iter().max_by(|a, b| a.real_part.total_cmp(&b.real_part))
    }
}

/// The periodic response of `model` (its parameters as set) and its Floquet stability.
///
/// # Errors
/// [`StabilityError`]: no rotor speed, no steady state, a failed integration.
pub fn response(model: &dyn Model, options: &ResponseOptions) -> Result<Response, StabilityError> {
    let mut trimmed = model.boxed_clone();
    let inflow = match options.inflow {
        Inflow::AsSet => None,
        Inflow::Momentum => Some(momentum_inflow(trimmed.as_mut(), &options.momentum, &options.newton, &options.shooting)?),
    };
    let model = trimmed.as_ref();
    let info = model.info();
    let speed = info.roles.rotor_speed.ok_or_else(|| StabilityError::NoRotorSpeed(info.name.to_owned()))?;
    let omega = model.params()[speed];
    let p = Periodic::with_shooting(model, omega, &options.newton, &options.shooting)?;
    let (periodic, iterations, harmonics) = match &p.steady {
        Steady::Orbit(o) => (true, o.iterations, harmonics(model, o, options.harmonics, options.samples, &options.shooting).map_err(super::PeriodicError::from)?),
        Steady::Equilibrium(e) => (false, 0, e.q.iter().map(|q| std::iter::once(*q).chain(std::iter::repeat_n(0.0, 2 * options.harmonics)).collect()).collect()),
    };
    let f = floquet(&p, &options.floquet)?;
    Ok(Response { value: None, omega, periodic, iterations, harmonics, modes: f.modes, inflow })
}

use super::loads::harmonic_labels as labels;

/// What `blade periodic` prints.
pub fn response_text(points: &[Result<Response, StabilityError>], info: &ModelInfo, parameter: Option<&str>, harmonics: usize) -> String {
    let mut out = String::new();
    let names = labels(harmonics);
    let _ = writeln!(out, "{}: periodic response and Floquet stability ({} configuration{})", info.name, points.len(), if points.len() == 1 { "" } else { "s" });
    let mut head = format!("  {:>10} {:>8}", parameter.unwrap_or(""), "steady");
    for c in info.coordinates {
        for n in names.iter().take(3) {
            let _ = write!(head, " {:>12}", format!("{}_{n}", c.name));
        }
    }
    let _ = write!(head, " {:>12} {:>10}  least stable mode", "real [1/s]", "freq [Hz]");
    let _ = writeln!(out, "{head}");
    for p in points {
        match p {
            Ok(r) => {
                let v = r.value.map_or_else(String::new, |v| format!("{}", Fixed(v, 4)));
                let mut line = format!("  {v:>10} {:>8}", if r.periodic { "orbit" } else { "equil." });
                for h in &r.harmonics {
                    for x in h.iter().take(3) {
                        let _ = write!(line, " {:>12}", format!("{x:.5e}"));
                    }
                }
                if let Some(t) = &r.inflow {
                    let _ = write!(line, " {}={:.5e}", t.parameter, t.value);
                }
                if let Some(m) = r.least_stable() {
                    let _ = write!(line, " {:>12} {:>10}  {}{}", Fixed(m.real_part, 5), Fixed(m.frequency_hz, 4), m.name, if m.real_part > 0.0 { " (unstable)" } else { "" });
                }
                let _ = writeln!(out, "{line}");
            }
            Err(e) => {
                let _ = writeln!(out, "  failed: {e}");
            }
        }
    }
    out
}

/// The content of `periodic.json`.
pub fn response_json(points: &[Result<Response, StabilityError>], info: &ModelInfo, parameter: Option<&str>, harmonics: usize) -> serde_json::Value {
    let names = labels(harmonics);
    let rows: Vec<serde_json::Value> = points
        .iter()
        .map(|p| match p {
            Ok(r) => {
                let h: serde_json::Map<String, serde_json::Value> = info.coordinates.iter().zip(&r.harmonics).map(|(c, h)| (c.name.to_owned(), serde_json::json!(names.iter().zip(h).map(|(n, x)| (n.clone(), serde_json::json!(x))).collect::<serde_json::Map<String, serde_json::Value>>()))).collect();
                serde_json::json!({ "value": r.value, "omega": r.omega, "steady_state": if r.periodic { "orbit" } else { "equilibrium" }, "shooting_iterations": r.iterations, "momentum_inflow": r.inflow, "harmonics": h, "modes": r.modes })
            }
            Err(e) => serde_json::json!({ "error": e.to_string() }),
        })
        .collect();
    serde_json::json!({ "model": info.name, "parameter": parameter, "azimuth": "psi = Omega t; q(psi) = q_0 + sum_k (q_kc cos k psi + q_ks sin k psi)", "points": rows })
}

/// Writes the files of `blade periodic` into `dir` (which must exist).
///
/// # Errors
/// [`OutputError`] when a file cannot be written (nothing is left half-written).
pub fn write_response(points: &[Result<Response, StabilityError>], values: Option<(&str, &str, &[f64])>, info: &ModelInfo, harmonics: usize, dir: &Path) -> Result<Vec<FileRecord>, OutputError> {
    let names = labels(harmonics);
    let ok = |f: &dyn Fn(&Response) -> f64| -> Vec<f64> { points.iter().map(|p| p.as_ref().map_or(f64::NAN, f)).collect() };
    let mut cols = Vec::new();
    if let Some((name, unit, v)) = values {
        cols.push(Column::num(name, unit, v.to_vec()));
    }
    cols.push(Column::text("steady_state", points.iter().map(|p| match p {
        Ok(r) if r.periodic => "orbit".to_owned(),
        Ok(_) => "equilibrium".to_owned(),
        Err(_) => "failed".to_owned(),
    }).collect()));
    for (i, c) in info.coordinates.iter().enumerate() {
        for (k, n) in names.iter().enumerate() {
            cols.push(Column::num(format!("{}_{n}", c.name), c.unit, ok(&|r| r.harmonics[i][k])));
        }
    }
    if let Some(t) = points.iter().find_map(|p| p.as_ref().ok().and_then(|r| r.inflow.as_ref())) {
        let unit = info.parameters.iter().find(|p| p.name == t.parameter).map_or("", |p| p.unit);
        cols.push(Column::num(t.parameter, unit, ok(&|r| r.inflow.as_ref().map_or(f64::NAN, |t| t.value))));
        cols.push(Column::num("inflow", "m/s", ok(&|r| r.inflow.as_ref().map_or(f64::NAN, |t| t.inflow))));
        cols.push(Column::num("thrust", "N", ok(&|r| r.inflow.as_ref().map_or(f64::NAN, |t| t.thrust))));
    }
    cols.push(Column::num("least_stable_real_part", "1/s", ok(&|r| r.least_stable().map_or(f64::NAN, |m| m.real_part))));
    cols.push(Column::num("least_stable_frequency", "Hz", ok(&|r| r.least_stable().map_or(f64::NAN, |m| m.frequency_hz))));
    cols.push(Column::text("least_stable_mode", points.iter().map(|p| p.as_ref().ok().and_then(|r| r.least_stable()).map_or_else(String::new, |m| m.name.clone())).collect()));
    let mut set = StagedSet::new();
    set.push(Table::new(cols).stage_csv(&dir.join("periodic.csv"))?);
    set.push(stage_json(&dir.join("periodic.json"), &response_json(points, info, values.map(|v| v.0), harmonics))?);
    if let Some((name, unit, v)) = values {
        let x = format!("{name} [{unit}]");
        let mut h = Plot::new(format!("{}: harmonics of the periodic response", info.name), x.clone(), "amplitude [coordinate unit]");
        for (i, c) in info.coordinates.iter().enumerate() {
            for (k, n) in names.iter().enumerate().take(3) {
                h = h.with_series(Series::from_xy(format!("{}_{n}", c.name), v, &ok(&|r| r.harmonics[i][k]), SeriesStyle::LineMarkers));
            }
        }
        let mut real = Plot::new(format!("{}: Floquet exponents' real parts", info.name), x, "real part sigma [1/s]");
        let most = points.iter().filter_map(|p| p.as_ref().ok()).map(|r| r.modes.len()).max().unwrap_or(0);
        for k in 0..most {
            let ys: Vec<f64> = points.iter().map(|p| p.as_ref().ok().and_then(|r| r.modes.get(k)).map_or(f64::NAN, |m| m.real_part)).collect();
            real = real.with_series(Series::from_xy(format!("mode {}", k + 1), v, &ys, SeriesStyle::LineMarkers));
        }
        let (first, last) = (v.first().copied().unwrap_or(0.0), v.last().copied().unwrap_or(0.0));
        real = real.with_series(Series::line("", vec![(first, 0.0), (last, 0.0)]));
        for (plot, stem) in [(&h, "harmonics"), (&real, "real_part")] {
            set.push(stage_plot(plot, &dir.join(format!("{stem}.png")))?);
            set.push(stage_plot(plot, &dir.join(format!("{stem}.svg")))?);
        }
    }
    set.commit()
}
