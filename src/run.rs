//! One run: integrate a [`Case`], analyse the response of every coordinate, and
//! write the results. Used by `blade simulate`, `blade sweep` and `blade paper`.
//!
//! A failed integration is not lost: the part computed so far is kept, marked
//! [`RunStatus::Partial`] with the error, and written like a complete run.
//!
//! A run's `summary.json` is written last and carries a [`fingerprint`] of
//! everything its files depend on, so a directory holding a `summary.json`
//! with the right fingerprint holds a complete run ([`reuse`], for `--resume`).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use crate::case::{Case, Method};
use crate::modal::{modal_analysis, NewtonOptions};
use crate::ode::{Dop853, IntegrationError, Ode45, Solution, Stats};
use crate::output::{render, write_json_atomic, Column, OutputError, Plot, Series, SeriesStyle, Table};
use crate::spectrum::{
    alias_frequency, assess_with, find_peaks, strongest_peaks, AssessOptions, Peak, PeakOptions, SamplingWarning, Spectrum,
    SpectrumAnalyzer, SpectrumOptions, Window, Detrend,
};
use crate::system::{ModelSystem, CANCELLED};

/// Peaks reported per coordinate (the strongest, within 40 dB of the maximum).
pub const MAX_PEAKS: usize = 6;

/// Whether the integration reached the end time.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "status", content = "error", rename_all = "snake_case")]
pub enum RunStatus {
    /// Reached `time.end`.
    Complete,
    /// Stopped early; the message says where and why.
    Partial(String),
}

/// The spectral analysis of one coordinate.
#[derive(Debug, Clone)]
pub struct CoordinateAnalysis {
    /// Coordinate name.
    pub coordinate: &'static str,
    /// The paper's processing (zero-padded FFT, log of |X|/max|X|).
    pub paper: Spectrum,
    /// Amplitude spectrum with [`estimator_options`] (rectangular, mean removed, 2x padding).
    pub windowed: Spectrum,
    /// The strongest peaks of the windowed spectrum (10 dB prominence, within 60 dB of
    /// the maximum, at most [`MAX_PEAKS`]), sorted by frequency.
    pub peaks: Vec<Peak>,
    /// Every peak with 10 dB prominence, sorted by frequency (for searching near a mode).
    pub all_peaks: Vec<Peak>,
    /// What the sampling cannot resolve.
    pub warnings: Vec<SamplingWarning>,
}

/// A natural mode from the linearisation, for the sampling checks.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ModeSummary {
    /// Damped frequency (Hz).
    pub damped_hz: f64,
    /// Natural frequency `|lambda| / 2 pi` (Hz).
    pub natural_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Dominant coordinate.
    pub dominant: &'static str,
    /// Where the mode appears after sampling at the run's rate (Hz).
    pub alias_hz: f64,
}

/// Everything one run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The solution at the output times (possibly partial).
    pub solution: Solution,
    /// Complete or partial.
    pub status: RunStatus,
    /// One analysis per coordinate (empty when fewer than 16 samples were computed).
    pub analyses: Vec<CoordinateAnalysis>,
    /// Modes of the linearisation at the equilibrium (empty if it failed).
    pub modes: Vec<ModeSummary>,
    /// Output sample interval, s.
    pub dt: f64,
    /// Whether the general peak search and sampling assessment ran (see [`run_with`]).
    pub peak_search: bool,
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The excitation does not fit the model.
    #[error(transparent)]
    System(#[from] crate::system::SystemError),
    /// The solver refused the case (tolerances, time grid); nothing was computed.
    #[error("the solver refused the case: {0}")]
    Solver(String),
    /// The cancel flag was set (Ctrl-C) before the run finished; nothing of it is kept.
    #[error("interrupted")]
    Interrupted,
}

/// Integrates and analyses a case.
pub fn run(case: &Case) -> Result<RunResult, RunError> {
    run_with(case, true)
}

/// As [`run`]; with `find_all_peaks = false` the spectra are computed but the
/// general peak search and sampling assessment are skipped (callers that only
/// look near known modes, such as the paper study, search bands themselves).
pub fn run_with(case: &Case, find_all_peaks: bool) -> Result<RunResult, RunError> {
    run_cancellable(case, find_all_peaks, None)
}

/// As [`run_with`]; once `cancel` is set the integration stops within one
/// step and the run ends with [`RunError::Interrupted`].
pub fn run_cancellable(case: &Case, find_all_peaks: bool, cancel: Option<&AtomicBool>) -> Result<RunResult, RunError> {
    let model = case.model.as_ref();
    let sys = ModelSystem::new(model, &case.excitation)?.with_cancel(cancel);
    let times = case.time.times();
    let (rtol, atol) = (case.solver.rtol, case.solver.atol);
    let result = match case.solver.method {
        Method::Ode45 => Ode45::new().rtol(rtol).atol(atol).solve(&sys, &times, &case.initial),
        Method::Dop853 => Dop853::new().rtol(rtol).atol(atol).solve(&sys, &times, &case.initial),
    };
    let (solution, status) = match result {
        Ok(s) => (s, RunStatus::Complete),
        Err(f) if matches!(&f.error, IntegrationError::Rhs { source, .. } if source.0 == CANCELLED) => return Err(RunError::Interrupted),
        Err(f) if matches!(&f.error, IntegrationError::InvalidInput(_)) => return Err(RunError::Solver(f.error.to_string())),
        Err(f) => (f.partial, RunStatus::Partial(f.error.to_string())),
    };
    Ok(analysed(case, solution, status, find_all_peaks))
}

/// The result of a run from its solution: modes, spectra, peaks. Deterministic,
/// so a solution read back exactly gives the same result.
fn analysed(case: &Case, solution: Solution, status: RunStatus, find_all_peaks: bool) -> RunResult {
    let dt = case.time.dt();
    let modes = modal_summary(case, 1.0 / dt);
    let expected: Vec<f64> = modes.iter().map(|m| m.damped_hz).collect();
    let analyses = if solution.len() >= 16 { analyse(&solution, case.model.info(), dt, &expected, find_all_peaks) } else { Vec::new() };
    RunResult { solution, status, analyses, modes, dt, peak_search: find_all_peaks }
}

fn modal_summary(case: &Case, fs: f64) -> Vec<ModeSummary> {
    match modal_analysis(case.model.as_ref(), &NewtonOptions::default()) {
        Ok(a) => a
            .modes
            .iter()
            .filter(|m| m.damped_hz > 0.0)
            .map(|m| ModeSummary { damped_hz: m.damped_hz, natural_hz: m.natural_hz, damping_ratio: m.damping_ratio, dominant: m.dominant_name, alias_hz: alias_frequency(m.damped_hz, fs) })
            .collect(),
        Err(_) => Vec::new(),
    }
}

/// Spectra, peaks and sampling warnings of every coordinate of a solution
/// sampled at `dt`; `expected_hz` are frequencies the analysis should be able
/// to resolve (e.g. the modal frequencies), checked against the sampling.
pub fn analyse(solution: &Solution, info: &'static blade_models::ModelInfo, dt: f64, expected_hz: &[f64], find_all_peaks: bool) -> Vec<CoordinateAnalysis> {
    // One analyser per thread: its FFT plans are reused by every run of a sweep.
    thread_local! {
        static ANALYZER: std::cell::RefCell<SpectrumAnalyzer> = std::cell::RefCell::new(SpectrumAnalyzer::new());
    }
    let mut out = Vec::new();
    for (j, c) in info.coordinates.iter().enumerate() {
        let signal: Vec<f64> = solution.component(j).collect();
        let spectra = ANALYZER.with_borrow_mut(|a| (a.paper_spectrum(&signal, dt), a.windowed_spectrum(&signal, dt, &estimator_options())));
        let (Ok(paper), Ok(windowed)) = spectra else {
            continue;
        };
        // The strongest peaks within 60 dB of the maximum: the chirp excitation and
        // its aliases put many small lines into the spectrum.
        if !find_all_peaks {
            out.push(CoordinateAnalysis { coordinate: c.name, paper, windowed, peaks: vec![], all_peaks: vec![], warnings: vec![] });
            continue;
        }
        let all_peaks = find_peaks(&windowed, &PeakOptions::default());
        let strong: Vec<Peak> = all_peaks.iter().filter(|p| p.log_normalised >= -3.0 * 10f64.ln()).cloned().collect();
        let mut peaks = strongest_peaks(&strong, MAX_PEAKS);
        peaks.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        let options = AssessOptions { expected_frequencies_hz: expected_hz.to_vec(), ..AssessOptions::default() };
        let warnings = assess_with(&windowed, &peaks, &options);
        out.push(CoordinateAnalysis { coordinate: c.name, paper, windowed, peaks, all_peaks, warnings });
    }
    out
}

/// The estimator used for runs: rectangular window (the responses are decaying
/// transients plus a chirp, and a taper would suppress the early transient that
/// carries the stiff flap modes), mean removed, zero-padded 2x, with parabolic
/// peak interpolation.
pub fn estimator_options() -> SpectrumOptions {
    SpectrumOptions { window: Window::Rectangular, zero_pad_factor: 2, detrend: Detrend::Mean }
}

/// The strongest peak of a coordinate's windowed spectrum within `[lo, hi]` Hz.
pub fn strongest_peak_in(analysis: &CoordinateAnalysis, lo: f64, hi: f64) -> Option<&Peak> {
    analysis.all_peaks.iter().filter(|p| p.frequency_hz >= lo && p.frequency_hz <= hi).max_by(|a, b| a.magnitude.total_cmp(&b.magnitude))
}

/// Writes `timeseries.csv`, `spectrum_<q>.csv`, `summary.json` and (if `plots`
/// lists `png`/`svg`) plots into `dir`. Returns the files written.
pub fn write(result: &RunResult, case: &Case, dir: &Path, plots: &[String]) -> Result<Vec<PathBuf>, OutputError> {
    write_with(result, case, dir, plots, true)
}

/// As [`write`]; with `windowed = false` the spectrum files hold the paper's
/// processing only (much smaller for finely sampled runs).
pub fn write_with(result: &RunResult, case: &Case, dir: &Path, plots: &[String], windowed: bool) -> Result<Vec<PathBuf>, OutputError> {
    let info = case.model.info();
    let n = info.dof();
    let sol = &result.solution;
    // First: without a summary the directory no longer counts as a complete run
    // (see [`reuse`]) until every file below is replaced.
    crate::output::remove_if_exists(&dir.join("summary.json"))?;
    let mut files = Vec::new();
    let mut cols = vec![Column::num("t", "s", sol.times.clone())];
    for (j, c) in info.coordinates.iter().enumerate() {
        cols.push(Column::num(c.name, c.unit, sol.component(j).collect()));
    }
    for (j, c) in info.coordinates.iter().enumerate() {
        cols.push(Column::num(format!("{}_dot", c.name), format!("{}/s", c.unit), sol.component(n + j).collect()));
    }
    let path = dir.join("timeseries.csv");
    Table::new(cols).write_csv(&path)?;
    files.push(path);
    for a in &result.analyses {
        let path = dir.join(format!("spectrum_{}.csv", a.coordinate));
        spectrum_table(a, windowed).write_csv(&path)?;
        files.push(path);
    }
    for ext in plots {
        for (j, c) in info.coordinates.iter().enumerate() {
            let t = Plot::new(format!("{}: {} time response", info.name, c.label), "time [s]", format!("{} [{}]", c.name, c.unit))
                .with_series(Series::from_xy(c.name, &sol.times, &sol.component(j).collect::<Vec<_>>(), SeriesStyle::Line));
            let path = dir.join(format!("timeseries_{}.{ext}", c.name));
            render(&t, &path)?;
            files.push(path);
        }
        for a in &result.analyses {
            let s = spectrum_plot(info.name, a);
            let path = dir.join(format!("spectrum_{}.{ext}", a.coordinate));
            render(&s, &path)?;
            files.push(path);
        }
    }
    // Last: its presence, with the fingerprint, marks the directory as complete.
    let mut summary = summary_json(result, case);
    summary["fingerprint"] = serde_json::Value::String(fingerprint(case, plots, windowed, result.peak_search));
    let path = dir.join("summary.json");
    write_json_atomic(&path, &summary)?;
    files.push(path);
    Ok(files)
}

/// The files [`write_with`] writes for `result`, summary last.
fn file_names(result: &RunResult, case: &Case, plots: &[String]) -> Vec<String> {
    let info = case.model.info();
    let mut names = vec!["timeseries.csv".to_owned()];
    names.extend(result.analyses.iter().map(|a| format!("spectrum_{}.csv", a.coordinate)));
    for ext in plots {
        names.extend(info.coordinates.iter().map(|c| format!("timeseries_{}.{ext}", c.name)));
        names.extend(result.analyses.iter().map(|a| format!("spectrum_{}.{ext}", a.coordinate)));
    }
    names.push("summary.json".to_owned());
    names
}

/// A fingerprint of everything a run's files depend on: the program version,
/// the model and its parameters, the initial state, the excitation, the
/// solver, the time grid, the plot formats and the kind of analysis.
/// 64-bit FNV-1a of a canonical JSON text, as `fnv1a64:<16 hex digits>`.
pub fn fingerprint(case: &Case, plots: &[String], windowed: bool, peak_search: bool) -> String {
    let info = case.model.info();
    let params: Vec<serde_json::Value> = info.parameters.iter().zip(case.model.params()).map(|(p, v)| serde_json::json!([p.name, v])).collect();
    let inputs = serde_json::json!({
        "blade": env!("CARGO_PKG_VERSION"),
        // The model equations and the integrators (see build.rs).
        "solver_code": env!("BLADE_SOLVER_ID"),
        "model": info.name,
        "parameters": params,
        "initial": case.initial,
        "excitation": case.excitation,
        "solver": case.solver,
        "time": case.time,
        "plots": plots,
        "windowed_spectra": windowed,
        "peak_search": peak_search,
    });
    let text = inputs.to_string();
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
    format!("fnv1a64:{hash:016x}")
}

/// What [`reuse`] reads from a run's `summary.json`.
#[derive(serde::Deserialize)]
struct StoredSummary {
    fingerprint: String,
    result: RunStatus,
    samples_computed: usize,
    stats: Stats,
}

/// The result of a run already written to `dir` by [`write_with`] for this
/// case and these options, read back exactly (the solution from
/// `timeseries.csv`, whose numbers round-trip) and analysed again, without
/// integrating. `None` when `dir` does not hold a complete run of the same
/// inputs (no `summary.json`, another fingerprint, a missing or unreadable file).
pub fn reuse(case: &Case, dir: &Path, plots: &[String], windowed: bool, find_all_peaks: bool) -> Option<RunResult> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let stored: StoredSummary = serde_json::from_str(&text).ok()?;
    if stored.fingerprint != fingerprint(case, plots, windowed, find_all_peaks) {
        return None;
    }
    let dim = 2 * case.model.info().dof();
    if stored.samples_computed > case.time.samples {
        return None;
    }
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).ok()?;
    let mut times = Vec::with_capacity(stored.samples_computed);
    let mut states = Vec::with_capacity(stored.samples_computed * dim);
    for line in csv.lines().skip(1) {
        let mut fields = line.split(',');
        times.push(fields.next()?.parse::<f64>().ok()?);
        let before = states.len();
        for f in fields {
            states.push(f.parse::<f64>().ok()?);
        }
        if states.len() - before != dim {
            return None;
        }
    }
    if times.len() != stored.samples_computed {
        return None;
    }
    let solution = Solution { dim, times, states, stats: stored.stats };
    let result = analysed(case, solution, stored.result, find_all_peaks);
    file_names(&result, case, plots).iter().all(|f| dir.join(f).is_file()).then_some(result)
}

fn spectrum_table(a: &CoordinateAnalysis, windowed: bool) -> Table {
    if !windowed {
        return Table::new(vec![
            Column::num("frequency", "Hz", a.paper.frequency_hz.clone()),
            Column::num_unitless("log_normalised", a.paper.log_normalised.clone()),
        ]);
    }
    // Paper bins and windowed bins differ in number; write the paper spectrum and
    // the windowed one interpolated on the paper's axis is lossy, so write both
    // axes, padding the shorter with NaN.
    let len = a.paper.frequency_hz.len().max(a.windowed.frequency_hz.len());
    let pad = |v: &[f64]| {
        let mut v = v.to_vec();
        v.resize(len, f64::NAN);
        v
    };
    Table::new(vec![
        Column::num("paper_frequency", "Hz", pad(&a.paper.frequency_hz)),
        Column::num_unitless("paper_log_normalised", pad(&a.paper.log_normalised)),
        Column::num("windowed_frequency", "Hz", pad(&a.windowed.frequency_hz)),
        Column::num("windowed_amplitude", "rad", pad(&a.windowed.magnitude)),
        Column::num_unitless("windowed_log_normalised", pad(&a.windowed.log_normalised)),
    ])
}

fn spectrum_plot(model: &str, a: &CoordinateAnalysis) -> Plot {
    Plot::new(format!("{model}: {} spectrum", a.coordinate), "frequency [Hz]", "normalised amplitude, natural log")
        .with_series(Series::from_xy("paper processing", &a.paper.frequency_hz, &a.paper.log_normalised, SeriesStyle::Line))
        .with_series(Series::from_xy("rectangular, mean removed, 2x padding", &a.windowed.frequency_hz, &a.windowed.log_normalised, SeriesStyle::Line))
        .with_vertical_marker(a.paper.nyquist_hz, "Nyquist")
}

/// The JSON summary of a run: status, solver statistics, peaks, warnings, modes.
pub fn summary_json(result: &RunResult, case: &Case) -> serde_json::Value {
    let info = case.model.info();
    let params: serde_json::Map<String, serde_json::Value> =
        info.parameters.iter().zip(case.model.params()).map(|(p, v)| (p.name.to_owned(), serde_json::json!(v))).collect();
    let analyses: Vec<serde_json::Value> = result
        .analyses
        .iter()
        .map(|a| {
            serde_json::json!({
                "coordinate": a.coordinate,
                "nyquist_hz": a.paper.nyquist_hz,
                "resolution_hz": a.paper.resolution_hz,
                "peaks": a.peaks.iter().map(|p| serde_json::json!({ "frequency_hz": p.frequency_hz, "log_normalised": p.log_normalised, "prominence": p.prominence })).collect::<Vec<_>>(),
                "warnings": a.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            })
        })
        .collect();
    serde_json::json!({
        "model": info.name,
        "parameters": params,
        "excitation": case.excitation.describe(info),
        "solver": { "method": case.solver.method.name(), "rtol": case.solver.rtol, "atol": case.solver.atol },
        "time": { "start": case.time.start, "end": case.time.end, "samples": case.time.samples },
        "result": result.status,
        "samples_computed": result.solution.len(),
        "stats": { "steps": result.solution.stats.steps, "rejected": result.solution.stats.rejected, "rhs_evals": result.solution.stats.rhs_evals },
        "modes": result.modes,
        "spectra": analyses,
    })
}

/// The sampling guard: when a mode of the linearisation is at or above the
/// Nyquist frequency of the run's sampling, or two modes are closer than its
/// frequency resolution, a sentence saying so and proposing a sample count
/// (Nyquist at twice the highest mode) that resolves them.
pub fn sampling_advice(result: &RunResult, duration_s: f64) -> Option<String> {
    let nyquist = 0.5 / result.dt;
    let resolution = 1.0 / duration_s;
    let fmax = result.modes.iter().map(|m| m.damped_hz).fold(0.0, f64::max);
    let above: Vec<String> = result.modes.iter().filter(|m| m.damped_hz >= 0.95 * nyquist).map(|m| format!("{:.2} Hz ({}, seen at {:.2} Hz)", m.damped_hz, m.dominant, m.alias_hz)).collect();
    let close = result.modes.windows(2).any(|w| (w[1].damped_hz - w[0].damped_hz).abs() < 2.0 * resolution);
    if above.is_empty() && !close {
        return None;
    }
    let mut msg = String::new();
    if !above.is_empty() {
        msg.push_str(&format!("modes at or above the Nyquist frequency {nyquist:.2} Hz cannot be resolved: {}", above.join(", ")));
    }
    if close {
        if !msg.is_empty() {
            msg.push_str("; ");
        }
        msg.push_str(&format!("two modes are closer than twice the resolution {resolution:.4} Hz: simulate longer"));
    }
    if let Ok(n) = crate::spectrum::samples_to_resolve(duration_s, fmax, 2.0) {
        msg.push_str(&format!("; --samples {n} puts the Nyquist frequency at twice the highest mode ({fmax:.2} Hz)"));
    }
    Some(msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn short_case() -> Case {
        let mut case = Case::paper(blade_models::find("lag_flap").unwrap());
        case.time.end = 0.5;
        case.time.samples = 100;
        case
    }

    #[test]
    fn fingerprint_follows_every_input() {
        let case = short_case();
        let f = fingerprint(&case, &[], true, true);
        assert!(f.starts_with("fnv1a64:") && f.len() == 24, "{f}");
        assert_eq!(f, fingerprint(&case.clone(), &[], true, true));
        let mut other = case.clone();
        other.model.set_param("kb", 2900.0).unwrap();
        assert_ne!(f, fingerprint(&other, &[], true, true));
        let mut other = case.clone();
        other.time.samples = 101;
        assert_ne!(f, fingerprint(&other, &[], true, true));
        assert_ne!(f, fingerprint(&case, &["svg".to_owned()], true, true));
        assert_ne!(f, fingerprint(&case, &[], false, true));
    }

    #[test]
    fn a_written_run_is_read_back_exactly() {
        let dir = std::env::temp_dir().join(format!("blade-run-reuse-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let case = short_case();
        let result = run(&case).unwrap();
        assert!(reuse(&case, &dir, &[], true, true).is_none(), "nothing written yet");
        write(&result, &case, &dir, &[]).unwrap();
        let back = reuse(&case, &dir, &[], true, true).expect("complete run");
        assert_eq!(back.solution, result.solution);
        assert_eq!(back.status, result.status);
        assert_eq!(summary_json(&back, &case), summary_json(&result, &case));
        let mut other = case.clone();
        other.model.set_param("gamma", 0.1).unwrap();
        assert!(reuse(&other, &dir, &[], true, true).is_none(), "other inputs");
        assert!(reuse(&case, &dir, &["png".to_owned()], true, true).is_none(), "other files");
        std::fs::remove_file(dir.join("spectrum_beta.csv")).unwrap();
        assert!(reuse(&case, &dir, &[], true, true).is_none(), "a file is missing");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
