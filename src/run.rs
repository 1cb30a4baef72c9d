//! One run: integrate a [`Case`], analyse the response of every coordinate, and
//! write the results. Used by `blade simulate` and, through [`crate::batch`],
//! by `blade sweep` and `blade paper`.
//!
//! What a run computes and writes is a [`RunOptions`] value (typed, with one
//! constructor per use). A failed integration is not lost: the part computed so
//! far is kept, marked [`RunStatus::Partial`] with the reason, and written like a
//! complete run. A cancelled one ([`RunError::Interrupted`]) writes nothing.
//!
//! # Files of a run
//!
//! `timeseries.csv`, `spectrum_<q>.csv`, plots, and `summary.json` last. The
//! files are staged (written to temporary siblings) and only then renamed into
//! place, so a failed rewrite (a full disk) leaves the earlier run whole. The
//! summary records every file's size and SHA-256 and a [`fingerprint`] of
//! everything the files depend on, so [`reuse`] (for `--resume`) can tell a
//! complete run of the same inputs from one that was edited, truncated or
//! computed with other inputs or another build. A rerun removes the files of
//! the earlier run that it does not write again (only those its summary lists).

use blade_core::Fixed;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::{Deserialize, Serialize};

use crate::case::Case;
use crate::modal::{modal_analysis, NewtonOptions};
use crate::ode::{self, IntegrationError, Output, Solution, Stats};
use crate::output::{self, stage_json, stage_plot, verify, Column, FileRecord, OutputError, Plot, PlotFormat, Series, SeriesStyle, StagedSet, Table};
use crate::spectrum::{
    alias_frequency, assess_with, find_peaks, strongest_peaks, AssessOptions, Detrend, Peak, PeakOptions, SamplingWarning, Spectrum, SpectrumAnalyzer,
    SpectrumOptions, Window,
};
use crate::system::ModelSystem;

/// Peaks reported per coordinate (the strongest, within 60 dB of the maximum).
pub const MAX_PEAKS: usize = 6;

/// Whether a run searches its spectra for peaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PeakSearch {
    /// Every peak, the strongest ones and the sampling assessment ([`CoordinateAnalysis`]).
    All,
    /// Spectra only; the caller looks near known modes itself (the paper study).
    Off,
}

/// What a run's `spectrum_<q>.csv` files hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumFiles {
    /// The paper's processing and the windowed estimator.
    PaperAndWindowed,
    /// The paper's processing only (much smaller for finely sampled runs).
    PaperOnly,
}

/// What a run computes besides the integration, and what it writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOptions {
    /// Peak search.
    pub peaks: PeakSearch,
    /// Content of the spectrum files.
    pub spectra: SpectrumFiles,
    /// Formats of the run's plots (time series and spectra of every coordinate).
    pub plots: Vec<PlotFormat>,
}

impl RunOptions {
    /// Everything: peak search, both spectra, plots in these formats
    /// (`blade simulate`, `blade sweep`).
    pub fn full(plots: Vec<PlotFormat>) -> Self {
        RunOptions { peaks: PeakSearch::All, spectra: SpectrumFiles::PaperAndWindowed, plots }
    }

    /// Spectra without peak search, the paper's spectrum in the files, no
    /// plots (the paper study's runs).
    pub fn study() -> Self {
        RunOptions { peaks: PeakSearch::Off, spectra: SpectrumFiles::PaperOnly, plots: Vec::new() }
    }
}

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
    /// the maximum, at most [`MAX_PEAKS`]), sorted by frequency; empty with [`PeakSearch::Off`].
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
    /// The peak search that was done.
    pub peak_search: PeakSearch,
}

/// Why a run could not start or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The excitation does not fit the model.
    #[error(transparent)]
    System(#[from] crate::system::SystemError),
    /// The solver refused the case (tolerances, time grid); nothing was computed.
    #[error("the solver refused the case: {0}")]
    Solver(String),
    /// The cancel flag was set (Ctrl-C, SIGTERM) before the run and its analysis
    /// finished; nothing of it is kept.
    #[error("interrupted")]
    Interrupted,
}

fn cancelled(cancel: Option<&AtomicBool>) -> bool {
    cancel.is_some_and(|c| c.load(Ordering::Relaxed))
}

/// Integrates and analyses a case. Once `cancel` is set the integration stops
/// within one step (and the analysis before the next coordinate), and the run
/// ends with [`RunError::Interrupted`].
pub fn run(case: &Case, options: &RunOptions, cancel: Option<&AtomicBool>) -> Result<RunResult, RunError> {
    let model = case.model.as_ref();
    let sys = ModelSystem::new(model, &case.excitation)?;
    let times = case.time.times();
    let result = ode::integrate(case.solver.method, &case.solver.options(), &sys, Output::Times(&times), &case.initial, cancel);
    let (solution, status) = match result {
        Ok(s) => (s, RunStatus::Complete),
        Err(f) => match f.error {
            IntegrationError::Cancelled { .. } => return Err(RunError::Interrupted),
            IntegrationError::InvalidInput(m) => return Err(RunError::Solver(m)),
            e => (f.partial, RunStatus::Partial(e.to_string())),
        },
    };
    analysed(case, solution, status, options.peaks, cancel)
}

/// The result of a run from its solution: modes, spectra, peaks. Deterministic,
/// so a solution read back exactly gives the same result.
fn analysed(case: &Case, solution: Solution, status: RunStatus, peaks: PeakSearch, cancel: Option<&AtomicBool>) -> Result<RunResult, RunError> {
    let dt = case.time.dt();
    let modes = modal_summary(case, 1.0 / dt);
    let expected: Vec<f64> = modes.iter().map(|m| m.damped_hz).collect();
    let analyses = if solution.len() >= 16 { analyse(&solution, case.model.info(), dt, &expected, peaks, cancel)? } else { Vec::new() };
    Ok(RunResult { solution, status, analyses, modes, dt, peak_search: peaks })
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
/// Checks `cancel` before each coordinate.
pub fn analyse(
    solution: &Solution,
    info: &'static blade_core::ModelInfo,
    dt: f64,
    expected_hz: &[f64],
    peaks: PeakSearch,
    cancel: Option<&AtomicBool>,
) -> Result<Vec<CoordinateAnalysis>, RunError> {
    // One analyser per thread: its FFT plans are reused by every run of a sweep.
    thread_local! {
        static ANALYZER: std::cell::RefCell<SpectrumAnalyzer> = std::cell::RefCell::new(SpectrumAnalyzer::new());
    }
    let mut out = Vec::new();
    for (j, c) in info.coordinates.iter().enumerate() {
        if cancelled(cancel) {
            return Err(RunError::Interrupted);
        }
        let signal: Vec<f64> = solution.component(j).collect();
        let spectra = ANALYZER.with_borrow_mut(|a| (a.paper_spectrum(&signal, dt), a.windowed_spectrum(&signal, dt, &estimator_options())));
        let (Ok(paper), Ok(windowed)) = spectra else {
            continue;
        };
        if peaks == PeakSearch::Off {
            out.push(CoordinateAnalysis { coordinate: c.name, paper, windowed, peaks: vec![], all_peaks: vec![], warnings: vec![] });
            continue;
        }
        // The strongest peaks within 60 dB of the maximum: the chirp excitation and
        // its aliases put many small lines into the spectrum.
        let all_peaks = find_peaks(&windowed, &PeakOptions::default());
        let strong: Vec<Peak> = all_peaks.iter().filter(|p| p.log_normalised >= -3.0 * 10f64.ln()).cloned().collect();
        let mut peaks = strongest_peaks(&strong, MAX_PEAKS);
        peaks.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        let options = AssessOptions { expected_frequencies_hz: expected_hz.to_vec(), ..AssessOptions::default() };
        let warnings = assess_with(&windowed, &peaks, &options);
        out.push(CoordinateAnalysis { coordinate: c.name, paper, windowed, peaks, all_peaks, warnings });
    }
    Ok(out)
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

/// Most points drawn per line in a run's plots: longer series are reduced to
/// the minimum and maximum of each of this many equal stretches (the envelope a
/// 1200-pixel-wide plot can show), so plotting stays fast for long runs.
pub const MAX_PLOT_POINTS: usize = 50_000;

/// `(x, y)` pairs, reduced to per-bucket minima and maxima beyond [`MAX_PLOT_POINTS`].
fn plot_points(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= MAX_PLOT_POINTS {
        return x.iter().copied().zip(y.iter().copied()).collect();
    }
    let buckets = MAX_PLOT_POINTS / 2;
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let (lo, hi) = (b * n / buckets, ((b + 1) * n / buckets).max(b * n / buckets + 1));
        let (mut imin, mut imax) = (lo, lo);
        for i in lo..hi {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        let (first, second) = if imin <= imax { (imin, imax) } else { (imax, imin) };
        out.push((x[first], y[first]));
        if second != first {
            out.push((x[second], y[second]));
        }
    }
    out
}

/// The file names [`write`] writes for `result`, summary last.
fn file_names(result: &RunResult, case: &Case, options: &RunOptions) -> Vec<String> {
    let info = case.model.info();
    let mut names = vec!["timeseries.csv".to_owned()];
    names.extend(result.analyses.iter().map(|a| format!("spectrum_{}.csv", a.coordinate)));
    for f in &options.plots {
        let ext = f.extension();
        names.extend(info.coordinates.iter().map(|c| format!("timeseries_{}.{ext}", c.name)));
        names.extend(result.analyses.iter().map(|a| format!("spectrum_{}.{ext}", a.coordinate)));
    }
    names.push("summary.json".to_owned());
    names
}

/// Writes `timeseries.csv`, `spectrum_<q>.csv`, the plots of `options` and
/// `summary.json` (with the files' records and the run's [`fingerprint`]) into
/// `dir`, which must exist. Every file is staged first and renamed into place
/// only when all are written; then the files of an earlier run in `dir` that
/// this one does not write again are removed. Checks `cancel` between files
/// ([`OutputError::Interrupted`]: nothing replaced). Returns the records, summary last.
pub fn write(result: &RunResult, case: &Case, options: &RunOptions, dir: &Path, cancel: Option<&AtomicBool>) -> Result<Vec<FileRecord>, OutputError> {
    output::remove_stale_temps(dir)?;
    let earlier = read_summary(dir).map(|s| s.files).unwrap_or_default();
    let info = case.model.info();
    let n = info.dof();
    let sol = &result.solution;
    let mut set = StagedSet::new();
    let check = |path: &Path| if cancelled(cancel) { Err(OutputError::Interrupted { path: path.to_owned() }) } else { Ok(()) };
    let mut cols = vec![Column::num("t", "s", sol.times.clone())];
    for (j, c) in info.coordinates.iter().enumerate() {
        cols.push(Column::num(c.name, c.unit, sol.component(j).collect()));
    }
    for (j, c) in info.coordinates.iter().enumerate() {
        cols.push(Column::num(format!("{}_dot", c.name), format!("{}/s", c.unit), sol.component(n + j).collect()));
    }
    let path = dir.join("timeseries.csv");
    check(&path)?;
    set.push(Table::new(cols).stage_csv_cancellable(&path, cancel)?);
    for a in &result.analyses {
        let path = dir.join(format!("spectrum_{}.csv", a.coordinate));
        check(&path)?;
        set.push(spectrum_table(a, options.spectra).stage_csv_cancellable(&path, cancel)?);
    }
    for format in &options.plots {
        let ext = format.extension();
        for (j, c) in info.coordinates.iter().enumerate() {
            let path = dir.join(format!("timeseries_{}.{ext}", c.name));
            check(&path)?;
            let y: Vec<f64> = sol.component(j).collect();
            let t = Plot::new(format!("{}: {} time response", info.name, c.label), "time [s]", format!("{} [{}]", c.name, c.unit))
                .with_series(Series::new(c.name, plot_points(&sol.times, &y), SeriesStyle::Line));
            set.push(stage_plot(&t, &path)?);
        }
        for a in &result.analyses {
            let path = dir.join(format!("spectrum_{}.{ext}", a.coordinate));
            check(&path)?;
            set.push(stage_plot(&spectrum_plot(info.name, a), &path)?);
        }
    }
    let mut summary = summary_json(result, case);
    summary["fingerprint"] = serde_json::Value::String(fingerprint(case, options));
    summary["files"] = serde_json::to_value(set.records()).unwrap_or_default();
    let path = dir.join("summary.json");
    check(&path)?;
    set.push(stage_json(&path, &summary)?);
    let records = set.commit()?;
    for old in earlier {
        let plain = Path::new(&old.name).file_name().is_some_and(|f| f == old.name.as_str());
        if plain && !records.iter().any(|r| r.name == old.name) {
            output::remove_if_exists(&dir.join(&old.name))?;
        }
    }
    debug_assert_eq!(records.iter().map(|r| r.name.clone()).collect::<Vec<_>>(), file_names(result, case, options));
    Ok(records)
}

/// A fingerprint of everything a run's files depend on: the program version,
/// the integrator code (`build.rs`), the model's equations
/// ([`blade_core::ModelInfo::fingerprint`]) and parameters, the initial state,
/// the excitation, the solver, the time grid and the [`RunOptions`].
/// 64-bit FNV-1a of a canonical JSON text, as `fnv1a64:<16 hex digits>`.
pub fn fingerprint(case: &Case, options: &RunOptions) -> String {
    let info = case.model.info();
    let params: Vec<serde_json::Value> = info.parameters.iter().zip(case.model.params()).map(|(p, v)| serde_json::json!([p.name, v])).collect();
    let inputs = serde_json::json!({
        "blade": env!("CARGO_PKG_VERSION"),
        // The integrators, the ODE system and the excitation (see build.rs).
        "solver_code": env!("BLADE_SOLVER_ID"),
        "model": info.name,
        "equations": info.fingerprint,
        "parameters": params,
        "initial": case.initial,
        "excitation": case.excitation,
        "solver": case.solver,
        "time": case.time,
        "options": options,
    });
    crate::output::fingerprint_of(&inputs)
}

/// What [`reuse`] reads from a run's `summary.json`.
#[derive(Debug, Deserialize)]
struct StoredSummary {
    fingerprint: String,
    result: RunStatus,
    samples_computed: usize,
    stats: Stats,
    #[serde(default)]
    files: Vec<FileRecord>,
}

fn read_summary(dir: &Path) -> Option<StoredSummary> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// What [`reuse`] found.
#[derive(Debug)]
pub enum Reuse {
    /// A complete run of the same inputs, read back and analysed again.
    Reused(Box<RunResult>),
    /// No run there (no `summary.json`).
    Absent,
    /// A run that must be computed again, and why (other inputs or build, an
    /// edited, truncated or missing file).
    Refused(String),
}

/// The result of a run already written to `dir` by [`write`] for this case and
/// these options, read back exactly (the solution from `timeseries.csv`, whose
/// numbers round-trip) and analysed again, without integrating — provided its
/// summary has the same [`fingerprint`] and every file it lists still has the
/// recorded size and SHA-256. Checks `cancel` during the analysis.
pub fn reuse(case: &Case, options: &RunOptions, dir: &Path, cancel: Option<&AtomicBool>) -> Result<Reuse, RunError> {
    if !dir.join("summary.json").exists() {
        return Ok(Reuse::Absent);
    }
    let Some(stored) = read_summary(dir) else { return Ok(Reuse::Refused("its summary.json is not a run summary".into())) };
    if stored.fingerprint != fingerprint(case, options) {
        return Ok(Reuse::Refused("it was computed with other inputs or by another build".into()));
    }
    if let Err(m) = verify(dir, &stored.files) {
        return Ok(Reuse::Refused(format!("{m}")));
    }
    // The summary lists every file but itself.
    let mut expected: Vec<String> = stored.files.iter().map(|f| f.name.clone()).collect();
    expected.push("summary.json".to_owned());
    let dim = 2 * case.model.info().dof();
    if stored.samples_computed > case.time.samples {
        return Ok(Reuse::Refused(format!("its summary records {} samples, more than the {} asked for", stored.samples_computed, case.time.samples)));
    }
    let Ok(csv) = std::fs::read_to_string(dir.join("timeseries.csv")) else { return Ok(Reuse::Refused("`timeseries.csv` is missing".into())) };
    let mut times = Vec::with_capacity(stored.samples_computed);
    let mut states = Vec::with_capacity(stored.samples_computed * dim);
    for (k, line) in csv.lines().skip(1).enumerate() {
        let bad = || Reuse::Refused(format!("`timeseries.csv` line {} is not a row of {} numbers", k + 2, dim + 1));
        let mut fields = line.split(',');
        match fields.next().map(str::parse::<f64>) {
            Some(Ok(t)) => times.push(t),
            _ => return Ok(bad()),
        }
        let before = states.len();
        for f in fields {
            match f.parse::<f64>() {
                Ok(v) => states.push(v),
                Err(_) => return Ok(bad()),
            }
        }
        if states.len() - before != dim {
            return Ok(bad());
        }
    }
    if times.len() != stored.samples_computed {
        return Ok(Reuse::Refused(format!("`timeseries.csv` has {} samples, its summary records {}", times.len(), stored.samples_computed)));
    }
    let solution = Solution { dim, times, states, stats: stored.stats };
    let result = analysed(case, solution, stored.result, options.peaks, cancel)?;
    if file_names(&result, case, options) != expected {
        return Ok(Reuse::Refused("its files are not those this run writes".into()));
    }
    Ok(Reuse::Reused(Box::new(result)))
}

fn spectrum_table(a: &CoordinateAnalysis, files: SpectrumFiles) -> Table {
    if files == SpectrumFiles::PaperOnly {
        return Table::new(vec![Column::num("frequency", "Hz", a.paper.frequency_hz.clone()), Column::num_unitless("log_normalised", a.paper.log_normalised.clone())]);
    }
    // Paper bins and windowed bins differ in number; write both axes, padding the
    // shorter with NaN (interpolating one onto the other would be lossy).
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
        .with_series(Series::new("paper processing", plot_points(&a.paper.frequency_hz, &a.paper.log_normalised), SeriesStyle::Line))
        .with_series(Series::new("rectangular, mean removed, 2x padding", plot_points(&a.windowed.frequency_hz, &a.windowed.log_normalised), SeriesStyle::Line))
        .with_vertical_marker(a.paper.nyquist_hz, "Nyquist")
}

/// The JSON summary of a run: status, solver statistics, peaks, warnings, modes.
pub fn summary_json(result: &RunResult, case: &Case) -> serde_json::Value {
    let info = case.model.info();
    let params: serde_json::Map<String, serde_json::Value> = info.parameters.iter().zip(case.model.params()).map(|(p, v)| (p.name.to_owned(), serde_json::json!(v))).collect();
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
        "stats": { "steps": result.solution.stats.steps, "rejected": result.solution.stats.rejected, "rhs_evals": result.solution.stats.rhs_evals, "switches": result.solution.stats.switches },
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
    let above: Vec<String> = result.modes.iter().filter(|m| m.damped_hz >= 0.95 * nyquist).map(|m| format!("{} Hz ({}, seen at {} Hz)", Fixed(m.damped_hz, 2), m.dominant, Fixed(m.alias_hz, 2))).collect();
    let close = result.modes.windows(2).any(|w| (w[1].damped_hz - w[0].damped_hz).abs() < 2.0 * resolution);
    if above.is_empty() && !close {
        return None;
    }
    let mut msg = String::new();
    if !above.is_empty() {
        msg.push_str(&format!("modes at or above the Nyquist frequency {} Hz cannot be resolved: {}", Fixed(nyquist, 2), above.join(", ")));
    }
    if close {
        if !msg.is_empty() {
            msg.push_str("; ");
        }
        msg.push_str(&format!("two modes are closer than twice the resolution {} Hz: simulate longer", Fixed(resolution, 4)));
    }
    if let Ok(n) = crate::spectrum::samples_to_resolve(duration_s, fmax, 2.0) {
        msg.push_str(&format!("; {n} samples put the Nyquist frequency at twice the highest mode ({} Hz)", Fixed(fmax, 2)));
    }
    Some(msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn short_case() -> Case {
        let mut case = Case::paper(crate::test_models::find("lag_flap"));
        case.time.end = 0.5;
        case.time.samples = 100;
        case
    }

    fn no_plots() -> RunOptions {
        RunOptions::full(vec![])
    }

    #[test]
    fn fingerprint_follows_every_input() {
        let case = short_case();
        let f = fingerprint(&case, &no_plots());
        assert!(f.starts_with("fnv1a64:") && f.len() == 24, "{f}");
        assert_eq!(f, fingerprint(&case.clone(), &no_plots()));
        let mut other = case.clone();
        other.model.set_param("kb", 2900.0).unwrap();
        assert_ne!(f, fingerprint(&other, &no_plots()));
        let mut other = case.clone();
        other.time.samples = 101;
        assert_ne!(f, fingerprint(&other, &no_plots()));
        assert_ne!(f, fingerprint(&case, &RunOptions::full(vec![PlotFormat::Svg])));
        assert_ne!(f, fingerprint(&case, &RunOptions { spectra: SpectrumFiles::PaperOnly, ..no_plots() }));
        assert_ne!(f, fingerprint(&case, &RunOptions::study()));
    }

    #[test]
    fn a_written_run_is_read_back_exactly_and_tampering_is_caught() {
        let dir = std::env::temp_dir().join(format!("blade-run-reuse-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let case = short_case();
        let result = run(&case, &no_plots(), None).unwrap();
        assert!(matches!(reuse(&case, &no_plots(), &dir, None).unwrap(), Reuse::Absent), "nothing written yet");
        let records = write(&result, &case, &no_plots(), &dir, None).unwrap();
        assert_eq!(records.last().unwrap().name, "summary.json");
        let Reuse::Reused(back) = reuse(&case, &no_plots(), &dir, None).unwrap() else { panic!("complete run") };
        assert_eq!(back.solution, result.solution);
        assert_eq!(back.status, result.status);
        assert_eq!(summary_json(&back, &case), summary_json(&result, &case));
        let mut other = case.clone();
        other.model.set_param("gamma", 0.1).unwrap();
        assert!(matches!(reuse(&other, &no_plots(), &dir, None).unwrap(), Reuse::Refused(_)), "other inputs");
        assert!(matches!(reuse(&case, &RunOptions::full(vec![PlotFormat::Png]), &dir, None).unwrap(), Reuse::Refused(_)), "other files");
        // An edited spectrum (same size) and a truncated time series are refused and named.
        let spectrum = dir.join("spectrum_beta.csv");
        let mut text = std::fs::read(&spectrum).unwrap();
        let last = text.len() - 2;
        text[last] = if text[last] == b'1' { b'2' } else { b'1' };
        std::fs::write(&spectrum, &text).unwrap();
        let Reuse::Refused(why) = reuse(&case, &no_plots(), &dir, None).unwrap() else { panic!("edited file") };
        assert!(why.contains("spectrum_beta.csv") && why.contains("changed"), "{why}");
        write(&result, &case, &no_plots(), &dir, None).unwrap();
        let ts = dir.join("timeseries.csv");
        let text = std::fs::read_to_string(&ts).unwrap();
        std::fs::write(&ts, &text[..text.len() / 2]).unwrap();
        let Reuse::Refused(why) = reuse(&case, &no_plots(), &dir, None).unwrap() else { panic!("truncated file") };
        assert!(why.contains("timeseries.csv") && why.contains("bytes"), "{why}");
        // A rerun with plots then without removes the plots of the earlier run.
        write(&result, &case, &RunOptions::full(vec![PlotFormat::Svg]), &dir, None).unwrap();
        assert!(dir.join("timeseries_zeta.svg").is_file());
        write(&result, &case, &no_plots(), &dir, None).unwrap();
        assert!(!dir.join("timeseries_zeta.svg").exists(), "the earlier run's plot is removed");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn long_series_are_reduced_to_their_envelope() {
        let n = 3 * MAX_PLOT_POINTS;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let y: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1000) as f64).collect();
        let p = plot_points(&x, &y);
        assert!(p.len() <= MAX_PLOT_POINTS);
        let ymax = p.iter().map(|q| q.1).fold(f64::MIN, f64::max);
        let ymin = p.iter().map(|q| q.1).fold(f64::MAX, f64::min);
        assert_eq!((ymin, ymax), (0.0, 999.0));
        assert_eq!(plot_points(&x[..10], &y[..10]).len(), 10);
    }
}
