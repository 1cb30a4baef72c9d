//! Hub loads along the steady state (`blade loads`, and the trimmed orbit of `blade trim`).
//!
//! The rotor's hub is held by joints whose coordinates are held at zero ([`crate::hold::Held`]);
//! the reactions of those joints, `-Q_h = F_h - M_hf q_f''`, are the loads the rotor puts on its
//! support: with the support of `articulated_rotor_aero` (prismatic x, y, z and revolute x, y, z at
//! the hub centre, all in the ground frame since they do not move) the three hub forces (N) and
//! the three hub moments (N m) in the fixed frame. They are sampled at `samples` equally spaced
//! instants of one revolution (the constant equilibrium or the periodic orbit) and resolved into
//! harmonics of the azimuth `psi = Omega t`, `L(t) = c_0 + sum_k (c_k cos(k psi) + s_k sin(k psi))`
//! (a discrete Fourier sum, exact below `samples/2` per rev).
//!
//! What reaches the hub of `Nb` identical, identically moving blades: blade `k`'s root load in the
//! rotating frame is one periodic function `f(psi_k)`, turned into the fixed frame by `psi_k`, and
//! the sum over the blades cancels every fixed-frame harmonic but the multiples of `Nb` (the
//! vertical force and the torque: `p Nb`; the in-plane forces and the moments: `p Nb` from the
//! rotating `p Nb +- 1`). A dissimilar blade lets the others through (1/rev from a mass or pitch
//! imbalance). The mean vertical force is the mean aerodynamic thrust: the blades' vertical
//! momentum is periodic, so the mean of its rate vanishes (without gravity).

use blade_core::Model;

use super::orbit::{sample, ShootingOptions};
use super::Steady;
use crate::hold::Held;
use crate::modal::state_space::force_unit;

/// Settings of the hub loads. Defaults: 120 instants per revolution, harmonics up to 12/rev.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadOptions {
    /// Instants per revolution.
    pub samples: usize,
    /// Highest harmonic reported (per rev); below `samples/2`.
    pub harmonics: usize,
}

impl LoadOptions {
    /// Harmonics by default.
    pub const DEFAULT_HARMONICS: usize = 12;
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions { samples: 120, harmonics: Self::DEFAULT_HARMONICS }
    }
}

/// The hub loads along one revolution of the steady state.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HubLoads {
    /// The rotor speed (rad/s).
    pub omega: f64,
    /// The held coordinates whose reactions these are (`x_h`, ..., `psi_h`).
    pub names: Vec<&'static str>,
    /// Their units (`N` along a prismatic joint, `N m` about a revolute one).
    pub units: Vec<String>,
    /// The instants (s), from 0 over one revolution (the last left out).
    pub time: Vec<f64>,
    /// `values[s][l]`: load `l` at instant `s`.
    pub values: Vec<Vec<f64>>,
    /// `harmonics[l] = [c0, c1, s1, c2, s2, ...]` of load `l` in `psi = Omega t`.
    pub harmonics: Vec<Vec<f64>>,
    /// The sections' mean thrust along `+z` over the revolution (N), if the model has sections.
    pub thrust: Option<f64>,
}

impl HubLoads {
    /// The amplitude `sqrt(c_k^2 + s_k^2)` of harmonic `k` of load `l`.
    pub fn amplitude(&self, l: usize, k: usize) -> f64 {
        if k == 0 {
            return self.harmonics[l][0].abs();
        }
        self.harmonics[l][2 * k - 1].hypot(self.harmonics[l][2 * k])
    }
}

/// Why the loads could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoadsError {
    /// No coordinate is held, so there is no support to load.
    #[error("no coordinate is held, so no support carries the loads; hold the hub's coordinates (`--hold x_h,y_h,...`)")]
    NothingHeld,
    /// The settings cannot resolve the harmonics.
    #[error("{samples} instants per revolution cannot resolve harmonics up to {harmonics}/rev (need more than twice as many)")]
    Resolution {
        /// Instants.
        samples: usize,
        /// Highest harmonic.
        harmonics: usize,
    },
    /// The steady state could not be sampled or the accelerations solved.
    #[error("the hub loads could not be evaluated: {0}")]
    Evaluation(String),
}

/// The states of the steady state at `samples` instants of one revolution.
///
/// # Errors
/// The orbit's integration failing.
pub fn states(model: &dyn Model, steady: &Steady, omega: f64, samples: usize, shooting: &ShootingOptions) -> Result<Vec<(f64, Vec<f64>)>, String> {
    let period = 2.0 * std::f64::consts::PI / omega;
    match steady {
        Steady::Orbit(o) => sample(model, o, samples, shooting).map_err(|e| e.to_string()),
        Steady::Equilibrium(e) => {
            let x: Vec<f64> = e.q.iter().copied().chain(std::iter::repeat_n(0.0, e.q.len())).collect();
            Ok((0..samples).map(|s| (period * s as f64 / samples as f64, x.clone())).collect())
        }
    }
}

/// `[c0, c1, s1, ...]` of equally spaced samples of one period.
pub fn fourier(values: &[f64], harmonics: usize) -> Vec<f64> {
    let n = values.len();
    let mut c = vec![values.iter().sum::<f64>() / n as f64];
    for k in 1..=harmonics {
        let (mut a, mut b) = (0.0, 0.0);
        for (s, v) in values.iter().enumerate() {
            let psi = 2.0 * std::f64::consts::PI * ((k * s) % n) as f64 / n as f64;
            a += v * psi.cos();
            b += v * psi.sin();
        }
        c.push(2.0 * a / n as f64);
        c.push(2.0 * b / n as f64);
    }
    c
}

/// The hub loads of `held` (its parameters as set) along its steady state `steady` at `omega`.
///
/// # Errors
/// [`LoadsError`].
pub fn hub_loads(held: &Held, steady: &Steady, omega: f64, options: &LoadOptions, shooting: &ShootingOptions) -> Result<HubLoads, LoadsError> {
    if held.held().is_empty() {
        return Err(LoadsError::NothingHeld);
    }
    if options.samples <= 2 * options.harmonics {
        return Err(LoadsError::Resolution { samples: options.samples, harmonics: options.harmonics });
    }
    let nf = held.info().dof();
    let zero = vec![0.0; nf];
    let at = states(held, steady, omega, options.samples, shooting).map_err(LoadsError::Evaluation)?;
    let mut values = Vec::with_capacity(at.len());
    let mut thrust = 0.0;
    let mut aero = true;
    for (t, x) in &at {
        values.push(held.reactions(*t, &x[..nf], &x[nf..], &zero).map_err(|e| LoadsError::Evaluation(e.to_string()))?);
        match held.aerodynamics(*t, &x[..nf], &x[nf..]) {
            Some(a) => thrust += a.thrust,
            None => aero = false,
        }
    }
    let full = held.full().info();
    let names: Vec<&'static str> = held.held().iter().map(|&i| full.coordinates[i].name).collect();
    let units = held.held().iter().map(|&i| force_unit(full.coordinates[i].unit)).collect();
    let harmonics = (0..names.len()).map(|l| fourier(&values.iter().map(|v| v[l]).collect::<Vec<_>>(), options.harmonics)).collect();
    Ok(HubLoads { omega, names, units, time: at.iter().map(|(t, _)| *t).collect(), values, harmonics, thrust: aero.then(|| thrust / at.len() as f64) })
}

/// The content of `loads.json`.
pub fn loads_json(loads: &HubLoads, model: &str) -> serde_json::Value {
    let names = harmonic_labels(loads.harmonics.first().map_or(0, |h| (h.len() - 1) / 2));
    let harmonics: serde_json::Map<String, serde_json::Value> = loads.names.iter().zip(&loads.harmonics).map(|(n, h)| ((*n).to_owned(), serde_json::json!(names.iter().zip(h).map(|(k, x)| (k.clone(), serde_json::json!(x))).collect::<serde_json::Map<String, serde_json::Value>>()))).collect();
    let values: serde_json::Map<String, serde_json::Value> = loads.names.iter().enumerate().map(|(l, n)| ((*n).to_owned(), serde_json::json!(loads.values.iter().map(|v| v[l]).collect::<Vec<f64>>()))).collect();
    serde_json::json!({
        "model": model,
        "omega": loads.omega,
        "convention": "the loads the rotor puts on its support along the held coordinates (the reactions -Q_h = F_h - M_hf q_f''); harmonics in psi = Omega t: L = c_0 + sum_k (c_k cos k psi + s_k sin k psi)",
        "loads": loads.names,
        "units": loads.units,
        "time": loads.time,
        "values": values,
        "harmonics": harmonics,
        "thrust": loads.thrust,
    })
}

/// `0`, `1c`, `1s`, ...
pub fn harmonic_labels(harmonics: usize) -> Vec<String> {
    std::iter::once("0".to_owned()).chain((1..=harmonics).flat_map(|k| [format!("{k}c"), format!("{k}s")])).collect()
}

/// Stages the files of the hub loads into `dir`: `loads.csv` (one row per instant), `loads_harmonics.csv`
/// (one row per load), `loads.json`, and `hub_forces` / `hub_moments` `.png` and `.svg` (the loads
/// against the azimuth over one revolution).
///
/// # Errors
/// [`crate::output::OutputError`] when a file cannot be staged.
pub fn stage_loads(loads: &HubLoads, model: &str, dir: &std::path::Path, set: &mut crate::output::StagedSet) -> Result<(), crate::output::OutputError> {
    use crate::output::{stage_json, stage_plot, Column, Plot, Series, SeriesStyle, Table};
    let psi: Vec<f64> = loads.time.iter().map(|t| (loads.omega * t).to_degrees()).collect();
    let mut cols = vec![Column::num("t", "s", loads.time.clone()), Column::num("psi", "deg", psi.clone())];
    for (l, (n, u)) in loads.names.iter().zip(&loads.units).enumerate() {
        cols.push(Column::num(*n, u.as_str(), loads.values.iter().map(|v| v[l]).collect()));
    }
    set.push(Table::new(cols).stage_csv(&dir.join("loads.csv"))?);
    let labels = harmonic_labels(loads.harmonics.first().map_or(0, |h| (h.len() - 1) / 2));
    let mut cols = vec![Column::text("load", loads.names.iter().map(|n| (*n).to_owned()).collect()), Column::text("unit", loads.units.clone())];
    for (k, label) in labels.iter().enumerate() {
        cols.push(Column::num(format!("h_{label}"), "", loads.harmonics.iter().map(|h| h[k]).collect()));
    }
    set.push(Table::new(cols).stage_csv(&dir.join("loads_harmonics.csv"))?);
    set.push(stage_json(&dir.join("loads.json"), &loads_json(loads, model))?);
    for (unit, stem, what) in [("N", "hub_forces", "forces"), ("N m", "hub_moments", "moments")] {
        let of: Vec<usize> = (0..loads.names.len()).filter(|&l| loads.units[l] == unit).collect();
        if of.is_empty() {
            continue;
        }
        let mut plot = Plot::new(format!("{model}: support {what} over one revolution (mean removed)"), "azimuth psi [deg]", format!("load - mean [{unit}]"));
        for l in of {
            let y: Vec<f64> = loads.values.iter().map(|v| v[l] - loads.harmonics[l][0]).collect();
            plot = plot.with_series(Series::from_xy(format!("{} (mean {:.4e})", loads.names[l], loads.harmonics[l][0]), &psi, &y, SeriesStyle::Line));
        }
        set.push(stage_plot(&plot, &dir.join(format!("{stem}.png")))?);
        set.push(stage_plot(&plot, &dir.join(format!("{stem}.svg")))?);
    }
    Ok(())
}

/// What `blade loads` prints: each load's mean and its harmonics' amplitudes.
pub fn loads_text(loads: &HubLoads, model: &str) -> String {
    use std::fmt::Write as _;
    let h = loads.harmonics.first().map_or(0, |h| (h.len() - 1) / 2);
    let mut out = format!("{model}: loads on the held coordinates at Omega = {} rad/s (what the model puts on its support: a rotor's hub loads; amplitudes per rev)\n", blade_core::Num(loads.omega));
    let mut head = format!("  {:<10} {:>5} {:>13}", "load", "unit", "mean");
    for k in 1..=h.min(8) {
        let _ = write!(head, " {:>11}", format!("{k}/rev"));
    }
    let _ = writeln!(out, "{head}");
    for (l, (n, u)) in loads.names.iter().zip(&loads.units).enumerate() {
        let mut row = format!("  {n:<10} {u:>5} {:>13.6e}", loads.harmonics[l][0]);
        for k in 1..=h.min(8) {
            let _ = write!(row, " {:>11.4e}", loads.amplitude(l, k));
        }
        let _ = writeln!(out, "{row}");
    }
    if let Some(t) = loads.thrust {
        let _ = writeln!(out, "  sections' mean thrust {t:.6e} N");
    }
    out
}
