//! Stability of systems with periodic coefficients: a rotor in the inertial frame
//! on a moving hub (ground resonance), by multiblade coordinates or by Floquet
//! analysis, swept over the rotor speed.
//!
//! * [`steady`]: the steady state (the equilibrium, or the periodic orbit) and the coefficients
//!   `M(t)`, `C(t)`, `K(t)` about it.
//! * [`periodic`]: the periodic response of `blade periodic` (harmonics and Floquet modes).
//! * [`mbc`]: Coleman's multiblade coordinates, numerically, with the residual of
//!   time invariance.
//! * [`floquet`]: the monodromy matrix, multipliers, exponents and the frequency
//!   ambiguity resolved by harmonic content.
//! * [`rotor_modes`]: fixed-frame modes of a rotor and their names (`1L regressing`, `x_h`).
//! * [`report`]: the tables, plots and JSON of `blade stability`.
//!
//! [`analyse`] runs one rotor speed; [`sweep`] runs a list of speeds, follows
//! each mode from speed to speed by its shape (MAC tracking, so crossings and
//! veering keep names) and refines the boundaries of unstable ranges by
//! bisection.

pub mod azimuths;
pub mod floquet;
pub mod inflow;
pub mod loads;
pub mod mbc;
pub mod orbit;
pub mod periodic;
pub mod report;
pub mod rotor_modes;
pub mod steady;
pub mod trim;

use blade_core::Model;
use nalgebra::Complex;

pub use floquet::{floquet, Floquet, FloquetError, FloquetOptions};
pub use mbc::{Mbc, MbcError};
pub use rotor_modes::{mac, RotorMode};
pub use orbit::{periodic_orbit, Orbit, OrbitError, ShootingOptions};
pub use steady::{Periodic, PeriodicError, Steady};

use crate::modal::NewtonOptions;

/// How the fixed-frame modes are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StabilityMethod {
    /// Multiblade coordinates: the eigenvalues of the averaged transformed system
    /// (exact when it is time-invariant: an isotropic rotor with at least 3 blades).
    Mbc,
    /// Floquet analysis of the periodic system (any rotor).
    Floquet,
    /// Multiblade coordinates where the transformed system is time-invariant
    /// (residual at most [`StabilityOptions::mbc_tolerance`]), Floquet elsewhere.
    #[default]
    Auto,
}

impl StabilityMethod {
    /// Every method, as listed in messages.
    pub const ALL: [StabilityMethod; 3] = [StabilityMethod::Mbc, StabilityMethod::Floquet, StabilityMethod::Auto];

    /// The name as written on the command line, in Python and in the files (`mbc`, `floquet`, `auto`).
    pub fn name(self) -> &'static str {
        match self {
            StabilityMethod::Mbc => "mbc",
            StabilityMethod::Floquet => "floquet",
            StabilityMethod::Auto => "auto",
        }
    }
}

impl std::fmt::Display for StabilityMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for StabilityMethod {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        StabilityMethod::ALL.into_iter().find(|m| m.name() == s.trim()).ok_or_else(|| format!("`{s}` is not a method; use `auto`, `mbc` or `floquet`"))
    }
}

/// Settings of a stability analysis. Defaults: [`StabilityMethod::Auto`], MBC accepted as
/// time-invariant up to a residual of `1e-9`, Floquet as [`FloquetOptions::default`],
/// equilibrium as [`NewtonOptions::default`], unstable-range boundaries refined to
/// `1e-6` of the rotor speed (at most 60 bisections each).
#[derive(Debug, Clone)]
pub struct StabilityOptions {
    /// The method.
    pub method: StabilityMethod,
    /// Largest MBC residual for which [`StabilityMethod::Auto`] uses multiblade coordinates.
    pub mbc_tolerance: f64,
    /// Floquet settings.
    pub floquet: FloquetOptions,
    /// Equilibrium settings.
    pub newton: NewtonOptions,
    /// Relative tolerance of the refined boundaries.
    pub boundary_tolerance: f64,
    /// Where the inflow comes from (found by momentum theory at each speed, or as set).
    pub inflow: inflow::Inflow,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        StabilityOptions { method: StabilityMethod::Auto, mbc_tolerance: 1e-9, floquet: FloquetOptions::default(), newton: NewtonOptions::default(), boundary_tolerance: 1e-6, inflow: inflow::Inflow::AsSet }
    }
}

/// Why a stability analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StabilityError {
    /// The model names no rotor speed.
    #[error("model `{0}` names no rotor-speed parameter")]
    NoRotorSpeed(String),
    /// The linearisation failed.
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
    /// Multiblade coordinates failed.
    #[error(transparent)]
    Mbc(#[from] MbcError),
    /// Floquet failed.
    #[error(transparent)]
    Floquet(#[from] FloquetError),
    /// The eigenproblem failed.
    #[error("the eigenvalues of the transformed system could not be computed (non-finite entries?)")]
    Eigen,
    /// The momentum inflow was not found.
    #[error(transparent)]
    Inflow(#[from] inflow::InflowError),
    /// An analysis that failed in a shard (`blade stability --shard`), read back by `blade merge`:
    /// its message.
    #[error("{0}")]
    Stored(String),
    /// MBC was asked for a system it cannot make time-invariant.
    #[error("multiblade coordinates leave this system periodic (residual {residual:.2e} at Omega = {} rad/s: dissimilar blades, or fewer than 3 blades); use the method `floquet` or `auto`", blade_core::Num(*omega))]
    NotTimeInvariant {
        /// The residual.
        residual: f64,
        /// The rotor speed (rad/s).
        omega: f64,
    },
}

/// The analysis at one rotor speed.
#[derive(Debug, Clone)]
pub struct Point {
    /// Rotor speed (rad/s).
    pub omega: f64,
    /// The method used.
    pub method: StabilityMethod,
    /// The MBC residual of time invariance (`None` for a Floquet-only analysis).
    pub mbc_residual: Option<f64>,
    /// The modes, by frequency.
    pub modes: Vec<RotorMode>,
}

/// A mode counts as growing when its real part exceeds this fraction of the largest `|lambda|` of
/// its point: the eigensolver's and the monodromy integration's rounding leave undamped modes with
/// real parts of about `1e-14 |lambda|`, which must not read as instability.
pub const GROWTH_FLOOR: f64 = 1e-8;

impl Point {
    /// The largest real part (1/s): positive means unstable.
    pub fn largest_real_part(&self) -> f64 {
        self.modes.iter().map(|m| m.real_part).fold(f64::NEG_INFINITY, f64::max)
    }

    /// The largest real part less the rounding floor [`GROWTH_FLOOR`] `max |lambda|`: positive
    /// means some mode grows.
    pub fn growth_margin(&self) -> f64 {
        let scale = self.modes.iter().map(|m| m.lambda().norm()).fold(0.0, f64::max);
        self.largest_real_part() - GROWTH_FLOOR * scale
    }
}

/// Analyses `model` at rotor speed `omega` (set into its rotor-speed parameter).
///
/// # Errors
/// [`StabilityError`].
pub fn analyse(model: &dyn Model, omega: f64, options: &StabilityOptions) -> Result<Point, StabilityError> {
    let info = model.info();
    let speed = info.roles.rotor_speed.ok_or_else(|| StabilityError::NoRotorSpeed(info.name.to_owned()))?;
    let mut m = model.boxed_clone();
    m.set_param_by_index(speed, omega);
    if options.inflow == inflow::Inflow::Momentum {
        inflow::momentum_inflow(m.as_mut(), &inflow::MomentumOptions::default(), &options.newton, &orbit::ShootingOptions::default())?;
    }
    let p = Periodic::new(m.as_ref(), omega, &options.newton)?;
    let n = p.dof();
    let orbit = matches!(p.steady, Steady::Orbit(_));
    if orbit && options.method == StabilityMethod::Mbc {
        return Err(MbcError::NotSteady(info.name.to_owned()).into());
    }
    let mbc = if info.rotor.is_some() && !orbit && options.method != StabilityMethod::Floquet { Some(Mbc::new(&p)?) } else { None };
    let use_mbc = match (options.method, &mbc) {
        (StabilityMethod::Mbc, Some(b)) if b.residual > options.mbc_tolerance => return Err(StabilityError::NotTimeInvariant { residual: b.residual, omega }),
        (StabilityMethod::Mbc, None) => return Err(MbcError::NotARotor(info.name.to_owned()).into()),
        (StabilityMethod::Mbc, Some(_)) => true,
        (StabilityMethod::Auto, Some(b)) => b.residual <= options.mbc_tolerance,
        _ => false,
    };
    if use_mbc {
        let b = mbc.as_ref().expect("checked above");
        let pairs = rotor_modes::eigenpairs(&b.state, n).ok_or(StabilityError::Eigen)?;
        let weights: Vec<f64> = (0..n).map(|i| b.mass[(i, i)]).collect();
        let namer = rotor_modes::BladeNamer::of(&p);
        let modes = rotor_modes::name_modes(pairs, &weights, &b.transform.coordinates, omega, namer.as_ref());
        return Ok(Point { omega, method: StabilityMethod::Mbc, mbc_residual: Some(b.residual), modes });
    }
    let f = floquet(&p, &options.floquet)?;
    Ok(Point { omega, method: StabilityMethod::Floquet, mbc_residual: mbc.map(|b| b.residual), modes: f.modes })
}

/// A mode followed across rotor speeds.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Track {
    /// Name at the first speed where the track exists.
    pub name: String,
    /// `modes[s]`: index into `points[s].modes`, `None` where the track has no partner.
    pub modes: Vec<Option<usize>>,
}

/// A range of rotor speeds where some mode grows.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct UnstableRange {
    /// Lower boundary (rad/s), refined; `None` if the range starts at the first speed.
    pub from: Option<f64>,
    /// Upper boundary (rad/s), refined; `None` if the range reaches the last speed.
    pub to: Option<f64>,
    /// Name of the mode with the largest real part inside the range.
    pub mode: String,
    /// Largest real part in the range on the grid (1/s).
    pub largest_real_part: f64,
    /// Rotor speed of that (rad/s).
    pub at: f64,
}

/// The result of a sweep over rotor speeds.
#[derive(Debug, Clone)]
pub struct StabilitySweep {
    /// One point per speed (the analysis or why it failed).
    pub points: Vec<Result<Point, StabilityError>>,
    /// The speeds (rad/s).
    pub omegas: Vec<f64>,
    /// Modes followed by MAC.
    pub tracks: Vec<Track>,
    /// Unstable ranges, boundaries refined.
    pub ranges: Vec<UnstableRange>,
}

/// Least MAC for two modes at neighbouring speeds to be the same mode.
pub const TRACK_MAC: f64 = 0.5;

/// Follows modes from speed to speed: at each step the pairs of the largest MAC between
/// the previous shapes of the open tracks and the new modes are joined first (a greedy
/// assignment), pairs below [`TRACK_MAC`] are not joined; unpaired modes open new tracks.
pub fn track(points: &[Result<Point, StabilityError>]) -> Vec<Track> {
    let s_len = points.len();
    let mut tracks: Vec<Track> = Vec::new();
    let mut last: Vec<Option<(usize, usize)>> = Vec::new(); // per track: (point, mode) last seen
    for (s, p) in points.iter().enumerate() {
        let Ok(p) = p else { continue };
        let mut scores = Vec::new();
        for (ti, l) in last.iter().enumerate() {
            if let Some((ps, pm)) = l {
                let Ok(prev) = &points[*ps] else { continue };
                for (mi, m) in p.modes.iter().enumerate() {
                    scores.push((mac(&prev.modes[*pm].shape, &m.shape), ti, mi));
                }
            }
        }
        scores.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut used_t = vec![false; tracks.len()];
        let mut used_m = vec![false; p.modes.len()];
        for (score, ti, mi) in scores {
            if score < TRACK_MAC || used_t[ti] || used_m[mi] {
                continue;
            }
            used_t[ti] = true;
            used_m[mi] = true;
            tracks[ti].modes[s] = Some(mi);
            last[ti] = Some((s, mi));
        }
        for (mi, used) in used_m.iter().enumerate() {
            if !used {
                let mut modes = vec![None; s_len];
                modes[s] = Some(mi);
                tracks.push(Track { name: p.modes[mi].name.clone(), modes });
                last.push(Some((s, mi)));
            }
        }
    }
    tracks
}

/// Analyses every speed (in parallel), tracks the modes and refines the unstable ranges.
pub fn sweep(model: &dyn Model, omegas: &[f64], options: &StabilityOptions) -> StabilitySweep {
    finish(model, omegas, analyse_each(model, omegas, options), options, None)
}

/// The analysis at every speed of `omegas` (in parallel; each speed on its own, so that a shard of
/// the speeds gives the same points as the whole sweep).
pub fn analyse_each(model: &dyn Model, omegas: &[f64], options: &StabilityOptions) -> Vec<Result<Point, StabilityError>> {
    use rayon::prelude::*;
    omegas.par_iter().map(|&w| analyse(model, w, options)).collect()
}

/// A sweep from its points (one per speed of `omegas`): the MAC tracks and the unstable ranges,
/// boundaries refined by bisection (which analyses `model` at speeds between the grid's; once
/// `cancel` is set the bisections stop and leave their boundaries open).
pub fn finish(model: &dyn Model, omegas: &[f64], points: Vec<Result<Point, StabilityError>>, options: &StabilityOptions, cancel: Option<&std::sync::atomic::AtomicBool>) -> StabilitySweep {
    let tracks = track(&points);
    let ranges = unstable_ranges(model, omegas, &points, options, cancel);
    StabilitySweep { points, omegas: omegas.to_vec(), tracks, ranges }
}

/// A point as a shard stores it: every field, the eigenvectors as `[re, im]` pairs, or the error's
/// message; [`restore`] reads it back exactly (JSON numbers round-trip).
pub fn store(point: &Result<Point, StabilityError>) -> serde_json::Value {
    match point {
        Ok(p) => serde_json::json!({
            "omega": p.omega,
            "method": p.method,
            "mbc_residual": p.mbc_residual,
            "modes": p.modes.iter().map(|m| serde_json::json!({
                "real_part": m.real_part,
                "imag_part": m.imag_part,
                "frequency_hz": m.frequency_hz,
                "damping_ratio": m.damping_ratio,
                "name": m.name,
                "dominant": m.dominant,
                "shape": m.shape.iter().map(|c| [c.re, c.im]).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        }),
        Err(e) => serde_json::json!({ "error": e.to_string() }),
    }
}

/// Reads back a point written by [`store`].
///
/// # Errors
/// A message when `v` is not such a point.
pub fn restore(v: &serde_json::Value) -> Result<Result<Point, StabilityError>, String> {
    use crate::modal::modes::nan_or_number;
    #[derive(serde::Deserialize)]
    struct StoredMode {
        #[serde(deserialize_with = "nan_or_number")]
        real_part: f64,
        #[serde(deserialize_with = "nan_or_number")]
        imag_part: f64,
        #[serde(deserialize_with = "nan_or_number")]
        frequency_hz: f64,
        #[serde(deserialize_with = "nan_or_number")]
        damping_ratio: f64,
        name: String,
        dominant: usize,
        shape: Vec<[f64; 2]>,
    }
    #[derive(serde::Deserialize)]
    struct StoredPoint {
        #[serde(deserialize_with = "nan_or_number")]
        omega: f64,
        method: StabilityMethod,
        mbc_residual: Option<f64>,
        modes: Vec<StoredMode>,
    }
    if let Some(e) = v.get("error").and_then(|e| e.as_str()) {
        return Ok(Err(StabilityError::Stored(e.to_owned())));
    }
    let p: StoredPoint = serde_json::from_value(v.clone()).map_err(|e| format!("not a stored stability point: {e}"))?;
    let modes = p
        .modes
        .into_iter()
        .map(|m| RotorMode { real_part: m.real_part, imag_part: m.imag_part, frequency_hz: m.frequency_hz, damping_ratio: m.damping_ratio, name: m.name, dominant: m.dominant, shape: m.shape.iter().map(|[re, im]| Complex::new(*re, *im)).collect() })
        .collect();
    Ok(Ok(Point { omega: p.omega, method: p.method, mbc_residual: p.mbc_residual, modes }))
}

/// The unstable ranges of a sweep: consecutive speeds with a growing mode
/// ([`Point::growth_margin`] positive), each boundary refined by bisection between the grid
/// neighbours.
pub fn unstable_ranges(model: &dyn Model, omegas: &[f64], points: &[Result<Point, StabilityError>], options: &StabilityOptions, cancel: Option<&std::sync::atomic::AtomicBool>) -> Vec<UnstableRange> {
    let g: Vec<Option<f64>> = points.iter().map(|p| p.as_ref().ok().map(Point::growth_margin)).collect();
    let mut ranges = Vec::new();
    let mut s = 0;
    while s < omegas.len() {
        if !g[s].is_some_and(|v| v > 0.0) {
            s += 1;
            continue;
        }
        let start = s;
        while s + 1 < omegas.len() && g[s + 1].is_some_and(|v| v > 0.0) {
            s += 1;
        }
        let end = s;
        let from = (start > 0 && g[start - 1].is_some()).then(|| boundary(model, omegas[start - 1], omegas[start], options, cancel));
        let to = (end + 1 < omegas.len() && g[end + 1].is_some()).then(|| boundary(model, omegas[end], omegas[end + 1], options, cancel));
        let real = |i: usize| points[i].as_ref().ok().map(Point::largest_real_part);
        let (best, at) = (start..=end).filter_map(|i| real(i).map(|v| (v, i))).fold((f64::NEG_INFINITY, start), |b, (v, i)| if v > b.0 { (v, i) } else { b });
        let mode = points[at].as_ref().ok().and_then(|p| p.modes.iter().max_by(|a, b| a.real_part.total_cmp(&b.real_part))).map_or_else(String::new, |m| m.name.clone());
        ranges.push(UnstableRange { from: from.flatten(), to: to.flatten(), mode, largest_real_part: best, at: omegas[at] });
        s += 1;
    }
    ranges
}

/// The speed between `a` and `b` where [`Point::growth_margin`] changes sign, by bisection.
fn boundary(model: &dyn Model, a: f64, b: f64, options: &StabilityOptions, cancel: Option<&std::sync::atomic::AtomicBool>) -> Option<f64> {
    let cancelled = || cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
    let g = |w: f64| if cancelled() { None } else { analyse(model, w, options).ok().map(|p| p.growth_margin()) };
    let (mut lo, mut hi) = (a, b);
    let (mut g_lo, g_hi) = (g(lo)?, g(hi)?);
    if (g_lo > 0.0) == (g_hi > 0.0) {
        return None;
    }
    for _ in 0..60 {
        if (hi - lo) <= options.boundary_tolerance * hi.abs().max(lo.abs()) {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let g_mid = g(mid)?;
        if (g_mid > 0.0) == (g_lo > 0.0) {
            lo = mid;
            g_lo = g_mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

