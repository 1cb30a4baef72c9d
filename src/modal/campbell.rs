//! Campbell (fan) diagrams: natural frequencies against rotor speed, with the
//! per-revolution excitation lines `f = k Omega / 2 pi` and their crossings.
//!
//! Modes keep their identity across speeds: mode `k` is the `k`-th lowest at the
//! first speed, and at each further speed the mode whose undamped shape matches
//! it best (the modal assurance criterion, best pairs first; [`track_modes`]), so
//! a curve that crosses another keeps its name and its crossings with the
//! per-rev lines are its own. Each track is named (`1F`, `2L`, [`super::naming`]) by its mode
//! at the first speed.

use blade_core::Model;

/// Most per-rev lines drawn.
pub const MAX_PER_REV: u32 = 100;

use super::equilibrium::NewtonOptions;
use super::modes::{modal_analysis, ModalError, Mode};

/// One rotor speed of the diagram.
#[derive(Debug, Clone)]
pub struct CampbellPoint {
    /// Rotor speed (rad/s).
    pub omega: f64,
    /// Modes at this speed, `modes[k]` mode `k` of the diagram (followed by shape from the first
    /// speed, see [`track_modes`]); `Err` where the modal analysis failed.
    pub modes: Result<Vec<Mode>, ModalError>,
}

/// A crossing of a mode with a per-rev line: a resonance speed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// Mode index (frequency order at the first speed, followed by shape).
    pub mode: usize,
    /// The track's name ([`Campbell::names`]).
    pub name: String,
    /// Dominant coordinate of the mode near the crossing.
    pub dominant: &'static str,
    /// Harmonic `k` of the `k/rev` line.
    pub per_rev: u32,
    /// Rotor speed at the crossing (rad/s), linearly interpolated.
    pub omega: f64,
    /// Frequency at the crossing (Hz).
    pub frequency_hz: f64,
}

/// A Campbell diagram.
#[derive(Debug, Clone)]
pub struct Campbell {
    /// One entry per requested rotor speed, in order.
    pub points: Vec<CampbellPoint>,
    /// Crossings with the 1/rev .. `max_per_rev`/rev lines, by speed.
    pub crossings: Vec<Crossing>,
    /// Highest harmonic drawn.
    pub max_per_rev: u32,
    /// The name of each track (`1F`, `2L`; the dominant coordinate where the model's bodies cannot
    /// be read): the name of its mode at the first speed with modes, so a track keeps its name
    /// through crossings and veerings (where its mode's own name at a speed can change: each
    /// point's modes keep theirs).
    pub names: Vec<String>,
}

/// Why a Campbell diagram cannot be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CampbellError {
    /// The model's description names no rotor-speed parameter.
    #[error("model `{model}` has no rotor-speed parameter (its description names none: `[model] rotor_speed`, or a chain's `rotor_speed`)")]
    NoRotorSpeed {
        /// Model name.
        model: &'static str,
    },
    /// Fewer than two speeds, or non-finite ones.
    #[error("a Campbell diagram needs at least two finite rotor speeds")]
    TooFewSpeeds,
}

/// Modal analysis at each rotor speed in `omegas` (rad/s): [`campbell_points`], then [`finish`].
///
/// # Errors
/// [`CampbellError::NoRotorSpeed`]; [`CampbellError::TooFewSpeeds`] for fewer than two speeds or
/// non-finite ones.
pub fn campbell(model: &dyn Model, omegas: &[f64], max_per_rev: u32, options: &NewtonOptions) -> Result<Campbell, CampbellError> {
    if omegas.len() < 2 || omegas.iter().any(|w| !w.is_finite()) {
        return Err(CampbellError::TooFewSpeeds);
    }
    Ok(finish(campbell_points(model, omegas, options)?, max_per_rev))
}

/// The modal analysis at every speed of `omegas`, each speed on its own (in parallel), so that a
/// shard of the speeds gives the same points as the whole diagram. Where Newton's method from the
/// start of `options` fails, the speed is approached from rest in [`CONTINUATION_STEPS`] equal
/// steps, each starting from the last equilibrium (coning grows smoothly with speed).
///
/// # Errors
/// [`CampbellError::NoRotorSpeed`].
pub fn campbell_points(model: &dyn Model, omegas: &[f64], options: &NewtonOptions) -> Result<Vec<CampbellPoint>, CampbellError> {
    use rayon::prelude::*;
    let info = model.info();
    let Some(index) = info.roles.rotor_speed else {
        return Err(CampbellError::NoRotorSpeed { model: info.name });
    };
    Ok(omegas.par_iter().map(|&omega| CampbellPoint { omega, modes: modes_at(model, index, omega, options) }).collect())
}

/// Steps of the continuation in speed of [`campbell_points`].
pub const CONTINUATION_STEPS: u32 = 8;

/// The modes of `model` at rotor speed `omega` (parameter `index`), approached from rest in
/// [`CONTINUATION_STEPS`] steps where Newton's method from the start of `options` fails.
///
/// # Errors
/// The last [`ModalError`] of the continuation.
pub fn modes_at(model: &dyn Model, index: usize, omega: f64, options: &NewtonOptions) -> Result<Vec<Mode>, ModalError> {
    let mut m = model.boxed_clone();
    m.set_param_by_index(index, omega);
    let direct = modal_analysis(m.as_ref(), options);
    if direct.is_ok() {
        return direct.map(|a| a.modes);
    }
    let mut start = options.start.clone();
    let mut last = direct;
    for k in 1..=CONTINUATION_STEPS {
        m.set_param_by_index(index, omega * f64::from(k) / f64::from(CONTINUATION_STEPS));
        last = modal_analysis(m.as_ref(), &NewtonOptions { start: start.clone(), ..options.clone() });
        match &last {
            Ok(a) => start = Some(a.linear.equilibrium.q.clone()),
            Err(_) => break,
        }
    }
    last.map(|a| a.modes)
}

/// A Campbell diagram from its points: the modes followed by shape ([`track_modes`]) and the
/// crossings with the per-rev lines.
pub fn finish(mut points: Vec<CampbellPoint>, max_per_rev: u32) -> Campbell {
    track_modes(&mut points);
    let names: Vec<String> = points.iter().find_map(|p| p.modes.as_ref().ok()).map(|m| m.iter().map(|m| m.name().to_owned()).collect()).unwrap_or_default();
    let crossings = find_crossings(&points, max_per_rev, &names);
    Campbell { points, crossings, max_per_rev, names }
}

/// A point as a shard stores it (every field of every mode, or the error's message).
pub fn store(point: &CampbellPoint) -> serde_json::Value {
    match &point.modes {
        Ok(modes) => serde_json::json!({ "omega": point.omega, "modes": modes }),
        Err(e) => serde_json::json!({ "omega": point.omega, "error": e.to_string() }),
    }
}

/// Reads back a point written by [`store`] for a model of `info`.
///
/// # Errors
/// A message when `v` is not such a point.
pub fn restore(v: &serde_json::Value, info: &'static blade_core::ModelInfo) -> Result<CampbellPoint, String> {
    let omega = v.get("omega").and_then(serde_json::Value::as_f64).ok_or("a stored Campbell point without its speed")?;
    if let Some(e) = v.get("error").and_then(|e| e.as_str()) {
        return Ok(CampbellPoint { omega, modes: Err(ModalError::Stored(e.to_owned())) });
    }
    let modes = v.get("modes").and_then(|m| m.as_array()).ok_or("a stored Campbell point without its modes")?;
    Ok(CampbellPoint { omega, modes: Ok(modes.iter().map(|m| super::modes::restore_mode(m, info)).collect::<Result<_, _>>()?) })
}

/// The modal assurance criterion of two real shapes, `(u . v)^2 / (|u|^2 |v|^2)`.
fn mac(u: &[f64], v: &[f64]) -> f64 {
    let dot: f64 = u.iter().zip(v).map(|(a, b)| a * b).sum();
    let (nu, nv) = (u.iter().map(|x| x * x).sum::<f64>(), v.iter().map(|x| x * x).sum::<f64>());
    if nu > 0.0 && nv > 0.0 { dot * dot / (nu * nv) } else { 0.0 }
}

/// Reorders the modes of every speed so that `modes[k]` continues `modes[k]` of the last speed
/// that had modes: the pairs of the largest MAC between the undamped shapes are joined first.
/// At the first speed the order is by frequency. Speeds with another number of modes (a real
/// eigenvalue pair that appeared) are left in frequency order and restart the tracking.
pub fn track_modes(points: &mut [CampbellPoint]) {
    let mut previous: Option<Vec<Vec<f64>>> = None;
    for p in points.iter_mut() {
        let Ok(modes) = &mut p.modes else { continue };
        let shapes = |m: &Mode| if m.undamped_shape.is_empty() { m.shape.clone() } else { m.undamped_shape.clone() };
        if let Some(prev) = &previous
            && prev.len() == modes.len()
        {
            let mut scores: Vec<(f64, usize, usize)> = Vec::with_capacity(prev.len() * modes.len());
            for (a, u) in prev.iter().enumerate() {
                for (b, m) in modes.iter().enumerate() {
                    scores.push((mac(u, &shapes(m)), a, b));
                }
            }
            scores.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
            let mut slot: Vec<Option<usize>> = vec![None; prev.len()];
            let mut taken = vec![false; modes.len()];
            for (_, a, b) in scores {
                if slot[a].is_none() && !taken[b] {
                    slot[a] = Some(b);
                    taken[b] = true;
                }
            }
            let old = std::mem::take(modes);
            let mut old: Vec<Option<Mode>> = old.into_iter().map(Some).collect();
            *modes = slot.iter().map(|b| old[b.expect("every slot is filled: equal counts")].take().expect("each mode once")).collect();
        }
        previous = Some(modes.iter().map(shapes).collect());
    }
}

fn find_crossings(points: &[CampbellPoint], max_per_rev: u32, names: &[String]) -> Vec<Crossing> {
    let mut out = Vec::new();
    let two_pi = 2.0 * std::f64::consts::PI;
    for w in points.windows(2) {
        let (Ok(a), Ok(b)) = (&w[0].modes, &w[1].modes) else { continue };
        for (i, (ma, mb)) in a.iter().zip(b).enumerate() {
            for k in 1..=max_per_rev {
                let line = |omega: f64| f64::from(k) * omega / two_pi;
                let da = ma.natural_hz - line(w[0].omega);
                let db = mb.natural_hz - line(w[1].omega);
                if da == 0.0 || da.signum() != db.signum() {
                    let s = if da == db { 0.0 } else { da / (da - db) };
                    let omega = w[0].omega + s * (w[1].omega - w[0].omega);
                    out.push(Crossing {
                        mode: i,
                        name: names.get(i).cloned().unwrap_or_default(),
                        dominant: if s < 0.5 { ma.dominant_name } else { mb.dominant_name },
                        per_rev: k,
                        omega,
                        frequency_hz: line(omega),
                    });
                }
            }
        }
    }
    out.sort_by(|x, y| x.omega.total_cmp(&y.omega).then(x.per_rev.cmp(&y.per_rev)));
    out
}
