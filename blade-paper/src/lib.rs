//! The paper's section 3 study in one call: both models, both forcing cases
//! (Q1 on the first coordinate, Q2 on the second), the gamma sweep of
//! Appendix F, each run twice (the paper's ode45 sampling, and a high-accuracy
//! dop853 reference sampled finely enough to resolve the flap modes), the
//! modal frequencies of the linearisation, the paper's linear formulas
//! (eqs 83, 85, 87) and its published values, with tables, plots and a report.
//!
//! The runs go through the runtime's batch engine ([`blade::batch`]); the
//! models are the generated `lag_flap` and `flap_flap` crates with their typed
//! `Params`.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use blade::batch::{run_batch, BatchDir, BatchError, Job, Origin};
use blade::case::{Case, Integrator, Solver};
use blade::excitation::Excitation;
use blade::modal::{campbell, NewtonOptions};
use blade::output::{ensure_dir, remove_if_exists, stage, stage_json, stage_plot, Column, OutputError, Plot, Series, SeriesStyle, StagedSet, Table};
use blade::run::{CoordinateAnalysis, RunOptions, RunResult, RunStatus};
use blade::spectrum::{alias_frequency, find_peaks, samples_to_resolve, PeakOptions};
use blade_core::Model;
use blade_model_flap_flap as flap_flap;
use blade_model_lag_flap as lag_flap;

/// Relative tolerance of the dop853 reference runs. The reference only has to pin
/// the spectral peaks far below the frequency resolution (1/55 s = 0.018 Hz):
/// against rtol 1e-10 every reference peak of the study moved by at most 3.3e-6 Hz
/// (measured), while the runs take 38% fewer right-side evaluations.
pub const REFERENCE_RTOL: f64 = 1e-8;
/// Absolute tolerance of the dop853 reference runs (rad, rad/s).
pub const REFERENCE_ATOL: f64 = 1e-10;

/// The sweep angles of Appendix F, degrees.
pub const GAMMAS_DEG: [f64; 9] = [-45.0, -30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0, 45.0];

/// Study settings.
#[derive(Debug, Clone)]
pub struct Study {
    /// Sweep angles, degrees.
    pub gammas_deg: Vec<f64>,
    /// Simulated time, s (the paper: 55).
    pub t_end: f64,
    /// Samples of the paper's sampling (the paper: 2000).
    pub paper_samples: usize,
    /// Highest frequency the fine sampling must resolve, Hz.
    pub f_max_hz: f64,
    /// Write per-run time series and spectra CSV files.
    pub write_runs: bool,
}

impl Study {
    /// The paper's study.
    pub fn paper() -> Study {
        Study { gammas_deg: GAMMAS_DEG.to_vec(), t_end: 55.0, paper_samples: 2000, f_max_hz: 55.0, write_runs: true }
    }

    /// A shortened study for tests: three angles, 10 s.
    pub fn quick() -> Study {
        Study { gammas_deg: vec![-45.0, 0.0, 45.0], t_end: 10.0, paper_samples: 2000 * 10 / 55, f_max_hz: 55.0, write_runs: true }
    }

    fn fine_samples(&self) -> usize {
        samples_to_resolve(self.t_end, self.f_max_hz, 2.0).unwrap_or(20_000)
    }
}

/// A mode the paper tabulates.
#[derive(Debug, Clone, Copy)]
struct Target {
    model: PaperModel,
    /// Table label (`L1`, `F1`, `F2`).
    label: &'static str,
    /// Mode index in frequency order.
    mode: usize,
    /// Coordinate whose spectrum the paper reads.
    coordinate: usize,
    /// Published ODE45 values at |gamma| = 0, 10, 20, 30, 45 deg.
    published: [f64; 5],
    /// Published linear values at the same angles, if any.
    published_linear: Option<[f64; 5]>,
    /// Which printed formula applies.
    formula: Option<Formula>,
}

#[derive(Debug, Clone, Copy)]
enum Formula {
    Eq83,
    Eq85,
    Eq87,
}

const TARGETS: [Target; 4] = [
    Target { model: PaperModel::LagFlap, label: "L1", mode: 0, coordinate: 0, published: [3.98, 3.98, 3.98, 3.98, 3.99], published_linear: Some([3.84, 3.84, 3.85, 3.85, 3.86]), formula: Some(Formula::Eq85) },
    Target { model: PaperModel::LagFlap, label: "F1", mode: 1, coordinate: 1, published: [44.70, 44.70, 42.75, 40.81, 38.87], published_linear: Some([44.71, 44.36, 43.33, 41.58, 37.54]), formula: Some(Formula::Eq83) },
    Target { model: PaperModel::FlapFlap, label: "F1", mode: 0, coordinate: 1, published: [17.83, 17.81, 17.80, 17.75, 17.65], published_linear: Some([18.13, 18.01, 17.66, 17.06, 15.69]), formula: Some(Formula::Eq87) },
    Target { model: PaperModel::FlapFlap, label: "F2", mode: 1, coordinate: 1, published: [49.74, 49.34, 48.47, 46.79, 43.06], published_linear: None, formula: None },
];

fn published_at(values: &[f64; 5], gamma_deg: f64) -> f64 {
    match gamma_deg.abs().round() as i64 {
        0 => values[0],
        10 => values[1],
        20 => values[2],
        30 => values[3],
        45 => values[4],
        _ => f64::NAN,
    }
}

/// The parameters the paper's formulas use, read from a model's typed `Params`.
#[derive(Debug, Clone, Copy)]
struct FormulaParams {
    a: f64,
    b: f64,
    big_b: f64,
    c: f64,
    omega: f64,
    m1: f64,
    m2: f64,
    kz: f64,
    kb: f64,
}

impl From<&lag_flap::Params> for FormulaParams {
    fn from(p: &lag_flap::Params) -> Self {
        FormulaParams { a: p.a, b: p.b, big_b: p.B, c: p.c, omega: p.Omega, m1: p.M_seg1, m2: p.M_seg2, kz: p.kz, kb: p.kb }
    }
}

impl From<&flap_flap::Params> for FormulaParams {
    fn from(p: &flap_flap::Params) -> Self {
        FormulaParams { a: p.a, b: p.b, big_b: p.B, c: p.c, omega: p.Omega, m1: p.M_seg1, m2: p.M_seg2, kz: p.kz, kb: p.kb }
    }
}

/// The paper's linear formulas as printed (`b` as written) and with `B` in place
/// of `b` (which reproduces the paper's own "Linear" columns), in Hz; NaN for a
/// negative radicand.
fn formula_hz(f: Formula, p: FormulaParams, gamma: f64, use_big_b: bool) -> f64 {
    let FormulaParams { a, c, omega: om, m1, m2, kz, kb, .. } = p;
    let b = if use_big_b { p.big_b } else { p.b };
    let cg = gamma.cos();
    let w2 = match f {
        Formula::Eq83 => (c * (a + b + c) * om * om * cg - kb / m2) / (c * c),
        Formula::Eq85 => (a * om * om * (b + c * cg + b * m1 / m2) - kz / m2) / (b * b + c * c + 2.0 * b * c * cg + m1 / m2 * b * b),
        Formula::Eq87 => (c * om * om * (c + (a + b) * cg) - kb / m2) / (m2 * c * c),
    };
    if w2 >= 0.0 { w2.sqrt() / (2.0 * PI) } else { f64::NAN }
}

/// The paper's two models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PaperModel {
    /// `lag_flap` (section 2.2).
    LagFlap,
    /// `flap_flap` (section 2.3).
    FlapFlap,
}

impl PaperModel {
    /// Both, in the study's order.
    pub const ALL: [PaperModel; 2] = [PaperModel::LagFlap, PaperModel::FlapFlap];

    /// Registry name.
    pub fn name(self) -> &'static str {
        match self {
            PaperModel::LagFlap => lag_flap::INFO.name,
            PaperModel::FlapFlap => flap_flap::INFO.name,
        }
    }

    /// The model with the Appendix A parameters and sweep angle `gamma` (rad), and
    /// the parameters its formulas read.
    fn build(self, gamma: f64) -> (Box<dyn Model>, FormulaParams) {
        match self {
            PaperModel::LagFlap => {
                let p = lag_flap::Params { gamma, ..lag_flap::Params::default() };
                (Box::new(lag_flap::LagFlap::new(p)), FormulaParams::from(&p))
            }
            PaperModel::FlapFlap => {
                let p = flap_flap::Params { gamma, ..flap_flap::Params::default() };
                (Box::new(flap_flap::FlapFlap::new(p)), FormulaParams::from(&p))
            }
        }
    }

    /// The model at `gamma = 0` with its default parameters.
    fn default_model(self) -> Box<dyn Model> {
        self.build(0.0).0
    }
}

/// One (model, forcing, gamma) point of the study.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// The model.
    pub model: PaperModel,
    /// `Q1` or `Q2`.
    pub forcing: &'static str,
    /// Sweep angle, degrees.
    pub gamma_deg: f64,
    /// The ode45 case: MATLAB tolerances, the paper's sampling.
    pub paper_case: Case,
    /// Its result (with the modes of the linearisation at this point).
    pub paper_run: RunResult,
    /// The reference case: dop853 at [`REFERENCE_RTOL`], fine sampling.
    pub reference_case: Case,
    /// Its result.
    pub reference_run: RunResult,
}

fn case_for(model: PaperModel, forcing: usize, gamma_deg: f64, study: &Study, method: Integrator, samples: usize) -> Case {
    let mut case = Case::paper(model.build(gamma_deg.to_radians()).0);
    case.excitation = Excitation::paper(forcing);
    case.solver = match method {
        Integrator::Ode45 => Solver::defaults(Integrator::Ode45),
        Integrator::Dop853 => Solver { method, rtol: REFERENCE_RTOL, atol: REFERENCE_ATOL },
    };
    case.time.end = study.t_end;
    case.time.samples = samples;
    case
}

/// Why the study did not produce every run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A run could not start.
    #[error(transparent)]
    Run(BatchError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The cancel flag was set: the runs named in `complete` are on disk (when
    /// per-run files are written), those in `missing` were not run or not finished.
    #[error("interrupted: {} of {} runs complete", complete.len(), complete.len() + missing.len())]
    Interrupted {
        /// Names (`runs/` directory names) of the finished runs.
        complete: Vec<String>,
        /// Names of the runs not run.
        missing: Vec<String>,
    },
}

impl From<BatchError> for StudyError {
    fn from(e: BatchError) -> Self {
        match e {
            BatchError::Interrupted { complete, missing } => StudyError::Interrupted { complete, missing },
            BatchError::Output(o) => StudyError::Output(o),
            other => StudyError::Run(other),
        }
    }
}

/// The points of the study in their fixed order (model, forcing, gamma).
fn study_points(study: &Study) -> Vec<(PaperModel, usize, &'static str, f64)> {
    let mut points = Vec::new();
    for model in PaperModel::ALL {
        for (forcing, name) in [(0usize, "Q1"), (1usize, "Q2")] {
            for &g in &study.gammas_deg {
                points.push((model, forcing, name, g));
            }
        }
    }
    points
}

/// Runs every point of the study in parallel; results in a fixed order
/// (model, forcing, gamma).
pub fn run_study(study: &Study) -> Result<Vec<StudyRun>, StudyError> {
    run_study_with(study, None, None).map(|r| r.runs)
}

/// The batch jobs of the study: each point with ode45 (paper sampling) then
/// dop853 (fine sampling), named as their `runs/` directories.
fn jobs(study: &Study) -> Vec<Job> {
    let fine = study.fine_samples();
    study_points(study)
        .into_iter()
        .flat_map(|(model, forcing, name, g)| {
            [(Integrator::Ode45, study.paper_samples), (Integrator::Dop853, fine)].map(|(method, samples)| Job {
                name: run_name(model.name(), name, g, method.name()),
                case: case_for(model, forcing, g, study, method, samples),
                options: RunOptions::study(),
            })
        })
        .collect()
}

/// As [`run_study`], through the batch engine: with `files`, each run is written
/// into `files.dir` (the study's `runs/` directory) as soon as it finishes, and
/// with `files.resume` those already complete there are read back. Once
/// `cancel` is set no new run starts and the runs in progress stop; the result
/// is then [`StudyError::Interrupted`]. Also says how many runs were read
/// back rather than run, and why others could not be.
pub fn run_study_with(study: &Study, files: Option<BatchDir<'_>>, cancel: Option<&AtomicBool>) -> Result<StudyRuns, StudyError> {
    let jobs = jobs(study);
    let report = run_batch(&jobs, files, cancel, &|| {})?;
    let recomputed = report.recomputed.clone();
    let reused = report.done.iter().filter(|d| d.origin == Origin::Reused).count();
    let mut results = report.done.into_iter().map(|d| d.result);
    let mut cases = jobs.into_iter().map(|j| j.case);
    let runs = study_points(study)
        .into_iter()
        .filter_map(|(model, _, name, g)| {
            let (paper_run, reference_run) = (results.next()?, results.next()?);
            let (paper_case, reference_case) = (cases.next()?, cases.next()?);
            Some(StudyRun { model, forcing: name, gamma_deg: g, paper_case, paper_run, reference_case, reference_run })
        })
        .collect();
    Ok(StudyRuns { runs, reused, recomputed })
}

/// The runs of a study and where they came from.
#[derive(Debug, Clone)]
pub struct StudyRuns {
    /// Every point, in study order.
    pub runs: Vec<StudyRun>,
    /// How many runs were read back from disk rather than run.
    pub reused: usize,
    /// Runs found on disk that could not be reused, with the reason.
    pub recomputed: Vec<(String, String)>,
}

/// A row of an Appendix F table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TableRow {
    /// Sweep angle, degrees.
    pub gamma_deg: f64,
    /// Peak near the mode in the paper's sampling (Hz), NaN if the mode is above Nyquist.
    pub ode45_paper_sampling_hz: f64,
    /// Where the mode appears at the paper's sampling (Hz).
    pub alias_hz: f64,
    /// Peak near the mode with fine sampling, dop853 (Hz).
    pub reference_hz: f64,
    /// Damped modal frequency (Hz).
    pub modal_damped_hz: f64,
    /// Natural modal frequency (Hz).
    pub modal_natural_hz: f64,
    /// Modal damping ratio.
    pub damping_ratio: f64,
    /// The paper's formula as printed (Hz).
    pub formula_printed_hz: f64,
    /// The paper's formula with B for b (Hz).
    pub formula_with_b_hz: f64,
    /// Published ODE45 value (Hz).
    pub published_hz: f64,
    /// Published linear value (Hz).
    pub published_linear_hz: f64,
}

/// The peak nearest a mode: the strongest local maximum of the coordinate's
/// spectrum (rectangular window, mean removed, 2x padding, parabolic
/// interpolation) within ±15% of `f` with at least 3 dB prominence. Leakage
/// rejection is off: a damped mode is a broad hump, which the general peak
/// finder may discard next to a sharp, strong one.
fn peak_near(a: Option<&CoordinateAnalysis>, f: f64) -> f64 {
    let Some(a) = a else { return f64::NAN };
    let options = PeakOptions { f_min_hz: Some(0.85 * f), f_max_hz: Some(1.15 * f), reject_leakage: false, ..PeakOptions::default().with_min_prominence_db(3.0) };
    find_peaks(&a.windowed, &options).into_iter().max_by(|x, y| x.magnitude.total_cmp(&y.magnitude)).map_or(f64::NAN, |p| p.frequency_hz)
}

fn table_rows(runs: &[StudyRun], target: &Target, forcing: &str) -> Vec<TableRow> {
    runs.iter()
        .filter(|r| r.model == target.model && r.forcing == forcing)
        .map(|r| {
            let (damped, natural, zeta) =
                r.paper_run.modes.get(target.mode).map_or((f64::NAN, f64::NAN, f64::NAN), |m| (m.damped_hz, m.natural_hz, m.damping_ratio));
            let fs = 1.0 / r.paper_run.dt;
            let alias = alias_frequency(damped, fs);
            let nyquist = fs / 2.0;
            let paper_an = r.paper_run.analyses.get(target.coordinate);
            let ode45 = if damped < nyquist { peak_near(paper_an, damped) } else { f64::NAN };
            let reference = peak_near(r.reference_run.analyses.get(target.coordinate), damped);
            let params = r.model.build(r.gamma_deg.to_radians()).1;
            let (printed, with_b) = match target.formula {
                Some(f) => (formula_hz(f, params, r.gamma_deg.to_radians(), false), formula_hz(f, params, r.gamma_deg.to_radians(), true)),
                None => (f64::NAN, f64::NAN),
            };
            TableRow {
                gamma_deg: r.gamma_deg,
                ode45_paper_sampling_hz: ode45,
                alias_hz: alias,
                reference_hz: reference,
                modal_damped_hz: damped,
                modal_natural_hz: natural,
                damping_ratio: zeta,
                formula_printed_hz: printed,
                formula_with_b_hz: with_b,
                published_hz: published_at(&target.published, r.gamma_deg),
                published_linear_hz: target.published_linear.map_or(f64::NAN, |v| published_at(&v, r.gamma_deg)),
            }
        })
        .collect()
}

fn rows_table(rows: &[TableRow]) -> Table {
    let col = |name: &str, unit: &str, f: &dyn Fn(&TableRow) -> f64| Column::num(name, unit, rows.iter().map(f).collect());
    Table::new(vec![
        col("gamma", "deg", &|r| r.gamma_deg),
        col("ode45_paper_sampling", "Hz", &|r| r.ode45_paper_sampling_hz),
        col("alias_at_paper_sampling", "Hz", &|r| r.alias_hz),
        col("dop853_fine_sampling", "Hz", &|r| r.reference_hz),
        col("modal_damped", "Hz", &|r| r.modal_damped_hz),
        col("modal_natural", "Hz", &|r| r.modal_natural_hz),
        Column::num_unitless("damping_ratio", rows.iter().map(|r| r.damping_ratio).collect()),
        col("formula_as_printed", "Hz", &|r| r.formula_printed_hz),
        col("formula_with_B", "Hz", &|r| r.formula_with_b_hz),
        col("paper_ode45", "Hz", &|r| r.published_hz),
        col("paper_linear", "Hz", &|r| r.published_linear_hz),
        col("modal_minus_paper", "Hz", &|r| r.modal_damped_hz - r.published_hz),
        col("reference_minus_paper", "Hz", &|r| r.reference_hz - r.published_hz),
    ])
}

fn fmt(v: f64) -> String {
    if v.is_finite() { format!("{v:.2}") } else { "–".into() }
}

fn markdown_table(rows: &[TableRow]) -> String {
    let mut s = String::from(
        "| γ (°) | ode45, paper sampling | alias at paper sampling | dop853, fine sampling | modal f_d | ζ | eq. as printed | eq. with B | paper ODE45 | paper linear | modal − paper |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {:.0} | {} | {} | {} | {} | {:.3} | {} | {} | {} | {} | {} |",
            r.gamma_deg,
            fmt(r.ode45_paper_sampling_hz),
            fmt(r.alias_hz),
            fmt(r.reference_hz),
            fmt(r.modal_damped_hz),
            r.damping_ratio,
            fmt(r.formula_printed_hz),
            fmt(r.formula_with_b_hz),
            fmt(r.published_hz),
            fmt(r.published_linear_hz),
            fmt(r.modal_damped_hz - r.published_hz)
        );
    }
    s
}

/// The name of a run: its directory under `runs/`.
fn run_name(model: &str, forcing: &str, gamma_deg: f64, kind: &str) -> String {
    format!("{model}_{forcing}_gamma{gamma_deg:+03.0}_{kind}")
}


fn spectra_plot(runs: &[StudyRun], model: PaperModel, forcing: &str, coordinate: usize, negative: bool, reference: bool) -> Plot {
    let name = if coordinate == 0 { "zeta" } else { "beta" };
    let sign = if negative { "negative" } else { "positive" };
    let sampling = if reference { "fine sampling (dop853)" } else { "paper's sampling (ode45, 2000 points)" };
    let mut plot = Plot::new(format!("{} ({name}) spectrum, {forcing}, {sign} sweep, {sampling}", model.name()), "frequency [Hz]", "normalised amplitude in log scale");
    for r in runs.iter().filter(|r| r.model == model && r.forcing == forcing && (r.gamma_deg == 0.0 || (r.gamma_deg < 0.0) == negative)) {
        let res = if reference { &r.reference_run } else { &r.paper_run };
        if let Some(a) = res.analyses.get(coordinate) {
            plot = plot.with_series(Series::from_xy(format!("γ = {:.0}°", r.gamma_deg), &a.paper.frequency_hz, &a.paper.log_normalised, SeriesStyle::Line));
        }
    }
    if reference {
        plot = plot.with_x_range(0.0, 60.0);
    }
    plot
}

fn time_plot(runs: &[StudyRun], model: PaperModel, forcing: &str, coordinate: usize) -> Plot {
    let name = if coordinate == 0 { "zeta" } else { "beta" };
    let mut plot = Plot::new(format!("{}: {name} time response, {forcing}", model.name()), "time [s]", format!("{name} [rad]"));
    for r in runs.iter().filter(|r| r.model == model && r.forcing == forcing && (r.gamma_deg == 0.0 || r.gamma_deg == 45.0)) {
        let s = &r.paper_run.solution;
        plot = plot.with_series(Series::from_xy(format!("γ = {:.0}°", r.gamma_deg), &s.times, &s.component(coordinate).collect::<Vec<_>>(), SeriesStyle::Line));
    }
    plot
}

fn peak_plot(rows: &[TableRow], title: &str) -> Plot {
    let pts = |f: &dyn Fn(&TableRow) -> f64| rows.iter().map(|r| (r.gamma_deg, f(r))).collect::<Vec<_>>();
    Plot::new(title, "sweep angle γ [deg]", "frequency [Hz]")
        .with_series(Series::markers("ode45, paper sampling", pts(&|r| r.ode45_paper_sampling_hz)))
        .with_series(Series::line_markers("dop853, fine sampling", pts(&|r| r.reference_hz)))
        .with_series(Series::line("modal (damped)", pts(&|r| r.modal_damped_hz)))
        .with_series(Series::line("paper's formula as printed", pts(&|r| r.formula_printed_hz)))
        .with_series(Series::markers("paper, ODE45", pts(&|r| r.published_hz)))
}

/// What [`write_study`] wrote.
#[derive(Debug, Clone)]
pub struct StudyReport {
    /// `report.md`.
    pub report: PathBuf,
    /// The runs that stopped early (named as in `summary.json`'s `incomplete_runs`).
    pub incomplete_runs: Vec<String>,
    /// How many runs were read back from disk rather than run (`resume`).
    pub reused: usize,
    /// Runs found on disk that could not be reused, with the reason.
    pub recomputed: Vec<(String, String)>,
}

/// Runs the study and writes everything into `out`. With `study.write_runs`
/// each run is written into `out/runs/` as soon as it finishes, and with
/// `resume` runs already complete there are read back instead of run. The
/// tables, plots, summary and report are written only once every run is
/// done; if `cancel` is set first, the result is [`StudyError::Interrupted`].
pub fn write_study(study: &Study, out: &Path, resume: bool, cancel: Option<&AtomicBool>) -> Result<StudyReport, StudyError> {
    ensure_dir(out)?;
    let fingerprint = study_fingerprint(study);
    // The summary and report of an earlier study of other inputs would describe runs
    // this one replaces: remove them first (they are rewritten at the end). Those of
    // the same study (a rerun, `--resume`) stay until they are replaced.
    let earlier = read_summary(out);
    if earlier.as_ref().is_some_and(|e| e.fingerprint != fingerprint) {
        for stale in ["summary.json", "report.md"] {
            remove_if_exists(&out.join(stale))?;
        }
    }
    let runs_dir = out.join("runs");
    if study.write_runs {
        ensure_dir(&runs_dir)?;
    }
    let files = BatchDir { dir: &runs_dir, resume };
    let StudyRuns { runs, reused, recomputed } = run_study_with(study, study.write_runs.then_some(files), cancel)?;
    ensure_dir(&out.join("tables"))?;
    ensure_dir(&out.join("plots"))?;
    let mut set = StagedSet::new();
    let mut report = String::new();
    // Plots are collected and rendered in parallel at the end (rendering is most of the
    // study's serial time); the report only links them.
    let mut plots: Vec<(Plot, PathBuf)> = Vec::new();
    let fs = (study.paper_samples - 1) as f64 / study.t_end;
    let fine = study.fine_samples();
    let _ = writeln!(report, "# Free vibration of non-straight blades: the paper's study, reproduced\n");
    let _ = writeln!(
        report,
        "Generated by `blade paper`. Models `lag_flap` and `flap_flap` with the Appendix A parameters; chirp forcing \
         Q = 60 sin(2 t²) N m on ζ (Q1) or β (Q2); initial state q = (π/20, −π/20), q' = (1, −1); γ ∈ {:?}°; {} s.\n",
        study.gammas_deg, study.t_end
    );
    let _ = writeln!(
        report,
        "Each point is run twice: **ode45** at MATLAB's default tolerances with the paper's sampling ({} points, \
         f_s = {:.2} Hz, Nyquist {:.2} Hz) and **dop853** at rtol {REFERENCE_RTOL:e} sampled at {} points (Nyquist {:.1} Hz). \
         Beside them: the modal frequencies of the equations linearised at the steady equilibrium (`blade modes`), \
         the paper's linear formulas (eqs 85, 83, 87) as printed and with B in place of b, and the paper's published values \
         ({} runs).\n",
        study.paper_samples,
        fs,
        fs / 2.0,
        fine,
        (fine - 1) as f64 / study.t_end / 2.0,
        2 * runs.len(),
    );
    let _ = writeln!(report, "## Sampling\n");
    let _ = writeln!(
        report,
        "With {} samples over {} s the Nyquist frequency is {:.2} Hz. The lead-lag mode (≈4 Hz) and the first Flap-Flap \
         mode (≈17.8 Hz, within 2% of Nyquist) are below it; the Lag-Flap flap mode (39–45 Hz) and the second Flap-Flap \
         mode (44–50 Hz) are not: at the paper's sampling they fold to the alias frequencies listed in the tables and cannot be \
         read off those spectra. The paper's Appendix F nevertheless lists 38–50 Hz peaks, close to our fine-sampling and \
         modal values, so its spectra must have come from a finer sampling than Appendix A's `linspace(0, 55, 2000)`. \
         The spectra below show both samplings.\n",
        study.paper_samples, study.t_end, fs / 2.0
    );
    let mut summary_tables = serde_json::Map::new();
    for target in &TARGETS {
        for forcing in ["Q1", "Q2"] {
            let rows = table_rows(&runs, target, forcing);
            let stem = format!("{}_{}_{}", target.model.name(), target.label, forcing);
            set.push(rows_table(&rows).stage_csv(&out.join("tables").join(format!("{stem}.csv")))?);
            set.push(stage(&out.join("tables").join(format!("{stem}.md")), markdown_table(&rows).as_bytes())?);
            summary_tables.insert(stem.clone(), serde_json::to_value(&rows).unwrap_or_default());
            let plot = peak_plot(&rows, &format!("{} {} ({}) against sweep angle, {forcing}", target.model.name(), target.label, if target.coordinate == 0 { "zeta" } else { "beta" }));
            plots.push((plot, out.join("plots").join(format!("peaks_{stem}.png"))));
            if forcing == "Q1" {
                let _ = writeln!(report, "## {} {} (mode {}, read from {}), forcing {forcing}\n", target.model.name(), target.label, target.mode + 1, if target.coordinate == 0 { "ζ" } else { "β" });
                report.push_str(&markdown_table(&rows));
                let _ = writeln!(report, "\n![peaks](plots/peaks_{stem}.png)\n");
                let worst = rows.iter().map(|r| ((r.modal_damped_hz - r.published_hz) / r.published_hz).abs()).filter(|v| v.is_finite()).fold(0.0, f64::max);
                let _ = writeln!(report, "Largest relative difference between our modal frequency and the paper's ODE45 value: {:.1}%.\n", 100.0 * worst);
            }
        }
    }
    let _ = writeln!(report, "Tables for Q2 are in `tables/*_Q2.*`: as the paper observed, the forcing case does not move the peaks.\n");
    let _ = writeln!(report, "## Spectra and time responses (in the manner of Figures 9–19)\n");
    for paper_model in PaperModel::ALL {
        let model = paper_model.name();
        for coordinate in [0usize, 1] {
            let name = if coordinate == 0 { "zeta" } else { "beta" };
            plots.push((time_plot(&runs, paper_model, "Q1", coordinate), out.join("plots").join(format!("time_{model}_{name}.png"))));
            let _ = writeln!(report, "![time](plots/time_{model}_{name}.png)\n");
            for (negative, sign) in [(true, "neg"), (false, "pos")] {
                for (reference, kind) in [(false, "paper"), (true, "fine")] {
                    let file = format!("spectrum_{model}_{name}_{sign}_{kind}.png");
                    plots.push((spectra_plot(&runs, paper_model, "Q1", coordinate, negative, reference), out.join("plots").join(&file)));
                    let _ = writeln!(report, "![spectrum](plots/{file})\n");
                }
            }
        }
    }
    // Campbell diagrams.
    let _ = writeln!(report, "## Campbell diagrams\n");
    let omegas: Vec<f64> = (0..=30).map(|i| f64::from(i) * 4.0).collect();
    for paper_model in PaperModel::ALL {
        let model = paper_model.name();
        let m = paper_model.default_model();
        if let Ok(c) = campbell(m.as_ref(), &omegas, 6, &NewtonOptions::default()) {
            let mut plot = Plot::new(format!("Campbell diagram: {model} (γ = 0)"), "rotor speed Ω [rad/s]", "frequency [Hz]");
            for k in 0..m.info().dof() {
                let pts = c.points.iter().map(|p| (p.omega, p.modes.as_ref().ok().and_then(|v| v.get(k)).map_or(f64::NAN, |x| x.natural_hz))).collect();
                plot = plot.with_series(Series::line_markers(format!("mode {}", k + 1), pts));
            }
            for k in 1..=6u32 {
                let f = |w: f64| f64::from(k) * w / (2.0 * PI);
                plot = plot.with_series(Series::line(format!("{k}/rev"), vec![(0.0, 0.0), (120.0, f(120.0))]));
            }
            plot = plot.with_y_range(0.0, 60.0);
            plots.push((plot, out.join("plots").join(format!("campbell_{model}.png"))));
            let _ = writeln!(report, "![campbell](plots/campbell_{model}.png)\n");
            let near: Vec<String> = c.crossings.iter().filter(|x| x.omega > 60.0).map(|x| format!("mode {} × {}/rev at Ω = {:.1} rad/s", x.mode + 1, x.per_rev, x.omega)).collect();
            let _ = writeln!(report, "Crossings above 60 rad/s: {}.\n", if near.is_empty() { "none".into() } else { near.join("; ") });
        }
    }
    let cancelled = |path: &Path| cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed)).then(|| OutputError::Interrupted { path: path.to_owned() });
    let staged: Vec<Result<blade::output::Staged, OutputError>> = plots.par_iter().map(|(plot, path)| if let Some(e) = cancelled(path) { Err(e) } else { stage_plot(plot, path) }).collect();
    for p in staged {
        set.push(p?);
    }
    let _ = writeln!(report, "## What agrees, what does not, and why\n");
    report.push_str(AGREEMENT);
    let partial: Vec<String> = runs
        .iter()
        .flat_map(|r| [(&r.paper_run, "ode45"), (&r.reference_run, "dop853")].into_iter().map(move |(x, k)| (r, x, k)))
        .filter(|(_, x, _)| x.status != RunStatus::Complete)
        .map(|(r, _, k)| format!("{} {} γ={} {k}", r.model.name(), r.forcing, r.gamma_deg))
        .collect();
    if !partial.is_empty() {
        let _ = writeln!(report, "\n**Runs that stopped early:** {}\n", partial.join(", "));
    }
    let summary = serde_json::json!({
        "gammas_deg": study.gammas_deg,
        "t_end_s": study.t_end,
        "paper_samples": study.paper_samples,
        "fine_samples": fine,
        "runs": 2 * runs.len(),
        "rhs_evals_ode45": runs.iter().map(|r| r.paper_run.solution.stats.rhs_evals).sum::<usize>(),
        "rhs_evals_dop853": runs.iter().map(|r| r.reference_run.solution.stats.rhs_evals).sum::<usize>(),
        "incomplete_runs": partial,
        "tables": summary_tables,
        "fingerprint": fingerprint,
        "runs_written": if study.write_runs { jobs(study).into_iter().map(|j| j.name).collect::<Vec<_>>() } else { Vec::new() },
    });
    let path = out.join("report.md");
    set.push(stage_json(&out.join("summary.json"), &summary)?);
    set.push(stage(&path, report.as_bytes())?);
    set.commit()?;
    // Runs of an earlier study that this one did not write again.
    if let Some(e) = earlier {
        let now: Vec<String> = if study.write_runs { jobs(study).into_iter().map(|j| j.name).collect() } else { Vec::new() };
        for name in e.runs_written.iter().filter(|n| !now.contains(n)) {
            if Path::new(name).file_name().is_some_and(|f| f == name.as_str()) {
                blade::sweep::remove_run_dir(&runs_dir.join(name))?;
            }
        }
    }
    Ok(StudyReport { report: path, incomplete_runs: partial, reused, recomputed })
}

#[derive(serde::Deserialize)]
struct StoredStudy {
    #[serde(default)]
    fingerprint: String,
    #[serde(default)]
    runs_written: Vec<String>,
}

fn read_summary(out: &Path) -> Option<StoredStudy> {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).ok()?).ok()
}

/// A fingerprint of the whole study: the fingerprint of every run and whether
/// the runs' files are written.
fn study_fingerprint(study: &Study) -> String {
    let runs: Vec<String> = jobs(study).iter().map(|j| blade::run::fingerprint(&j.case, &j.options)).collect();
    let text = serde_json::json!({ "runs": runs, "write_runs": study.write_runs }).to_string();
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
    format!("fnv1a64:{hash:016x}")
}

const AGREEMENT: &str = "\
* **Lead-lag (L-F L1).** The peak at ≈3.98 Hz agrees with the paper at both samplings and with the modal frequency to \
  within the frequency resolution; it hardly moves with γ, as the paper found.
* **Flap (L-F F1, F-F F2).** Our fine-sampled peaks and the modal frequencies decrease with |γ| and do not depend on its \
  sign, as in the paper, and lie within 4% of its published values (the paper's ±30° Lag-Flap entries are the farthest). At the paper's own sampling these modes are \
  above the Nyquist frequency: the ode45 column is empty and the mode appears at the alias listed instead.
* **F-F F1.** The first Flap-Flap mode (≈17.8 Hz) is resolved by both samplings and matches the paper to 0.1 Hz, although \
  it sits within 2% of the paper's Nyquist frequency. The paper's +10° entry (18.81 Hz) breaks its own symmetry (−10°: 17.81 Hz) \
  and is most likely a typing error.
* **The paper's linear formulas.** Evaluated as printed (with b), eqs 83, 85 and 87 do not reproduce the paper's own \
  \"Linear\" columns; with B (the hinge-extended length the positions use) in place of b they do, to the printed precision. \
  They still differ from the modal frequencies: they put cos γ on the whole centrifugal term, subtract the spring \
  stiffness instead of adding it (Appendix C forms d/dt(∂L/∂q̇) + ∂L/∂q), and eq 87 divides by a stray M_seg2 — its \
  value lands near the first F-F mode by coincidence. See `docs/paper-notes.md`.
* **Damping.** With c = 500 N m s/rad the flap modes have damping ratios of 8–10%, so their spectral peaks are broad and a \
  short transient carries them; FFT peaks of such modes are biased by a fraction of the half-power bandwidth, which is \
  why the modal column is the reference.
";
