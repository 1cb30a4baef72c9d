//! Parameter sweeps: one [`run`](crate::run::run) per value of one parameter,
//! in parallel, and the summary across the values (`blade sweep`).
//!
//! The runs are independent and each is single-threaded, so they are spread
//! over rayon's pool; results are collected in input order, so every file
//! written is the same whatever the number of threads.
//!
//! [`run_points`] writes each run's files as soon as it finishes, can reuse
//! runs already complete on disk (`--resume`) and stops early when its cancel
//! flag is set (Ctrl-C), keeping the finished runs; [`write_summary`] then
//! writes the tables across the values. Files in the sweep directory `DIR`:
//!
//! * `DIR/<param>=<value>/`: each run's files ([`crate::run::write`]);
//! * `DIR/sweep.csv`, `DIR/sweep.json`: per value, the run status, the work
//!   (rhs evaluations), the modal frequencies and, per coordinate, the
//!   strongest spectral peak and the strongest peak within ±20 % of each
//!   modal frequency;
//! * `DIR/sweep_peaks.<png|svg>`: those frequencies against the swept value.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::case::Case;
use crate::output::{ensure_dir, render, write_json_atomic, Column, OutputError, Plot, Series, SeriesStyle, Table};
use crate::run::{reuse, run, run_cancellable, strongest_peak_in, RunError, RunResult, RunStatus};

/// Half-width of the window around a modal frequency in which its peak is
/// searched, relative to the frequency.
pub const MODE_WINDOW: f64 = 0.2;

/// One value of the sweep with its run.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// The parameter value, SI.
    pub value: f64,
    /// The case that was run (the base case with the parameter set).
    pub case: Case,
    /// What the run produced (possibly [`RunStatus::Partial`]).
    pub result: RunResult,
    /// Whether the result was read back from an earlier, complete run on disk.
    pub reused: bool,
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

/// Runs `case` once per value of parameter `param_index` (SI values), in
/// parallel, returning the points in the order of `values`.
///
/// A run that stops early is a point with [`RunStatus::Partial`]; an error
/// that prevents a run from starting (the excitation does not fit the model)
/// is returned for the first value it occurs at.
pub fn sweep(case: &Case, param_index: usize, values: &[f64]) -> Result<Vec<SweepPoint>, RunError> {
    values
        .par_iter()
        .map(|&value| {
            let c = point_case(case, param_index, value);
            run(&c).map(|result| SweepPoint { value, case: c, result, reused: false })
        })
        .collect()
}

fn point_case(case: &Case, param_index: usize, value: f64) -> Case {
    let mut c = case.clone();
    c.model.set_param_by_index(param_index, value);
    c
}

/// Where [`run_points`] writes each point's files.
#[derive(Debug, Clone, Copy)]
pub struct PointFiles<'a> {
    /// The sweep directory; point `v` goes to `dir/<param>=<v>/`.
    pub dir: &'a Path,
    /// How values are shown in directory names.
    pub display: &'a ValueDisplay,
    /// Plot formats of each run.
    pub plots: &'a [String],
    /// Reuse points whose directory already holds a complete run of the same
    /// inputs ([`crate::run::reuse`]) instead of running them again.
    pub resume: bool,
}

/// Why [`run_points`] did not produce every point.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A run could not start (the excitation or the solver settings do not fit the case).
    #[error(transparent)]
    Run(RunError),
    /// A point's files could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The cancel flag was set: the points at `complete` (indices into the
    /// values) are on disk, those at `missing` were not run or not finished.
    #[error("interrupted: {} of {} runs complete", complete.len(), complete.len() + missing.len())]
    Interrupted {
        /// Indices of the finished points.
        complete: Vec<usize>,
        /// Indices of the points not run.
        missing: Vec<usize>,
    },
}

/// Runs `case` once per value of parameter `param_index` (SI values) in
/// parallel, writing each run into its directory as soon as it finishes;
/// returns the points in the order of `values`. With `files.resume`, points
/// already complete on disk are read back instead of run. Once `cancel` is
/// set no new run starts and the runs in progress stop; the result is then
/// [`SweepError::Interrupted`] and only finished runs are on disk. `done` is
/// called after each point (from the worker thread).
pub fn run_points(case: &Case, param_index: usize, values: &[f64], files: &PointFiles, cancel: Option<&AtomicBool>, done: &(dyn Fn() + Sync)) -> Result<Vec<SweepPoint>, SweepError> {
    let param = case.model.info().parameters[param_index].name;
    // Tables of an earlier sweep in this directory would sit beside runs of this one
    // if this one is interrupted: remove them first (they are rewritten at the end).
    for stale in ["sweep.csv", "sweep.json", "sweep_peaks.png", "sweep_peaks.svg"] {
        crate::output::remove_if_exists(&files.dir.join(stale))?;
    }
    let outcomes: Vec<Result<Option<SweepPoint>, SweepError>> = values
        .par_iter()
        .map(|&value| {
            let c = point_case(case, param_index, value);
            let sub = files.dir.join(point_dir_name(param, files.display, value));
            if files.resume
                && let Some(result) = reuse(&c, &sub, files.plots, true, true)
            {
                done();
                return Ok(Some(SweepPoint { value, case: c, result, reused: true }));
            }
            if cancel.is_some_and(|f| f.load(Ordering::Relaxed)) {
                return Ok(None);
            }
            let result = match run_cancellable(&c, true, cancel) {
                Ok(r) => r,
                Err(RunError::Interrupted) => return Ok(None),
                Err(e) => return Err(SweepError::Run(e)),
            };
            ensure_dir(&sub)?;
            crate::run::write(&result, &c, &sub, files.plots)?;
            done();
            Ok(Some(SweepPoint { value, case: c, result, reused: false }))
        })
        .collect();
    let mut points = Vec::with_capacity(values.len());
    let (mut complete, mut missing) = (Vec::new(), Vec::new());
    for (k, o) in outcomes.into_iter().enumerate() {
        match o? {
            Some(p) => {
                complete.push(k);
                points.push(p);
            }
            None => missing.push(k),
        }
    }
    if missing.is_empty() { Ok(points) } else { Err(SweepError::Interrupted { complete, missing }) }
}

/// The directory name of a point: `<param>=<value>` with the value in `display`'s unit.
pub fn point_dir_name(param: &str, display: &ValueDisplay, value: f64) -> String {
    format!("{param}={}", display.text(value))
}

/// Per-point quantities of the summary.
struct PointSummary {
    status: &'static str,
    error: Option<String>,
    samples: usize,
    rhs_evals: u64,
    modes_hz: Vec<f64>,
    /// Per coordinate: (strongest peak, peak per mode), Hz, NaN when none.
    peaks: Vec<(f64, Vec<f64>)>,
}

fn summarise(p: &SweepPoint, n_modes: usize) -> PointSummary {
    let info = p.case.model.info();
    let r = &p.result;
    let modes_hz: Vec<f64> = (0..n_modes).map(|k| r.modes.get(k).map_or(f64::NAN, |m| m.damped_hz)).collect();
    let peaks = info
        .coordinates
        .iter()
        .map(|c| {
            let Some(a) = r.analyses.iter().find(|a| a.coordinate == c.name) else {
                return (f64::NAN, vec![f64::NAN; n_modes]);
            };
            let strongest = a.peaks.iter().max_by(|x, y| x.magnitude.total_cmp(&y.magnitude)).map_or(f64::NAN, |p| p.frequency_hz);
            let near = modes_hz
                .iter()
                .map(|&f| if f.is_finite() { strongest_peak_in(a, f * (1.0 - MODE_WINDOW), f * (1.0 + MODE_WINDOW)).map_or(f64::NAN, |p| p.frequency_hz) } else { f64::NAN })
                .collect();
            (strongest, near)
        })
        .collect();
    let (status, error) = match &r.status {
        RunStatus::Complete => ("complete", None),
        RunStatus::Partial(e) => ("partial", Some(e.clone())),
    };
    PointSummary { status, error, samples: r.solution.len(), rhs_evals: r.solution.stats.rhs_evals as u64, modes_hz, peaks }
}

fn opt(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Writes every point's run into `dir/<param>=<value>/` and the sweep summary
/// ([`write_summary`]) into `dir`, creating the directories. Returns the files written.
pub fn write(points: &[SweepPoint], param_index: usize, display: &ValueDisplay, dir: &Path, plots: &[String]) -> Result<Vec<PathBuf>, OutputError> {
    ensure_dir(dir)?;
    let Some(first) = points.first() else { return Ok(Vec::new()) };
    let param = first.case.model.info().parameters[param_index].name;
    // The runs' own files, in parallel (each point writes its own directory).
    let per_point: Vec<Result<Vec<PathBuf>, OutputError>> = points
        .par_iter()
        .map(|p| {
            let sub = dir.join(point_dir_name(param, display, p.value));
            ensure_dir(&sub)?;
            crate::run::write(&p.result, &p.case, &sub, plots)
        })
        .collect();
    let mut files = Vec::new();
    for f in per_point {
        files.extend(f?);
    }
    files.extend(write_summary(points, param_index, display, dir, plots)?);
    Ok(files)
}

/// Writes the sweep summary (`sweep.csv`, `sweep.json`, `sweep_peaks.<ext>`
/// for each of `plots`) into `dir`. Returns the files written.
pub fn write_summary(points: &[SweepPoint], param_index: usize, display: &ValueDisplay, dir: &Path, plots: &[String]) -> Result<Vec<PathBuf>, OutputError> {
    ensure_dir(dir)?;
    let Some(first) = points.first() else { return Ok(Vec::new()) };
    let info = first.case.model.info();
    let param = info.parameters[param_index].name;
    let si_unit = info.parameters[param_index].unit;
    let mut files = Vec::new();

    let n_modes = points.iter().map(|p| p.result.modes.len()).max().unwrap_or(0);
    let sums: Vec<PointSummary> = points.iter().map(|p| summarise(p, n_modes)).collect();
    let shown: Vec<f64> = points.iter().map(|p| display.show(p.value)).collect();

    let mut cols = vec![Column::num(param, display.unit.clone(), shown.clone())];
    if display.factor != 1.0 || display.unit != si_unit {
        cols.push(Column::num(format!("{param}_si"), si_unit, points.iter().map(|p| p.value).collect()));
    }
    cols.push(Column::text("dir", points.iter().map(|p| point_dir_name(param, display, p.value)).collect()));
    cols.push(Column::text("status", sums.iter().map(|s| s.status.to_owned()).collect()));
    cols.push(Column::num_unitless("samples_computed", sums.iter().map(|s| s.samples as f64).collect()));
    cols.push(Column::num_unitless("rhs_evals", sums.iter().map(|s| s.rhs_evals as f64).collect()));
    for k in 0..n_modes {
        cols.push(Column::num(format!("mode{}", k + 1), "Hz", sums.iter().map(|s| s.modes_hz[k]).collect()));
    }
    for (j, c) in info.coordinates.iter().enumerate() {
        cols.push(Column::num(format!("{}_peak", c.name), "Hz", sums.iter().map(|s| s.peaks[j].0).collect()));
        for k in 0..n_modes {
            cols.push(Column::num(format!("{}_mode{}_peak", c.name, k + 1), "Hz", sums.iter().map(|s| s.peaks[j].1[k]).collect()));
        }
    }
    let path = dir.join("sweep.csv");
    Table::new(cols).write_csv(&path)?;
    files.push(path);

    let rows: Vec<serde_json::Value> = points
        .iter()
        .zip(&sums)
        .zip(&shown)
        .map(|((p, s), &v)| {
            let coords: Vec<serde_json::Value> = info
                .coordinates
                .iter()
                .zip(&s.peaks)
                .map(|(c, (strongest, near))| {
                    serde_json::json!({
                        "coordinate": c.name,
                        "strongest_peak_hz": opt(*strongest),
                        "mode_peaks_hz": near.iter().map(|&f| opt(f)).collect::<Vec<_>>(),
                    })
                })
                .collect();
            serde_json::json!({
                "value": v,
                "value_si": p.value,
                "dir": point_dir_name(param, display, p.value),
                "status": s.status,
                "error": s.error,
                "samples_requested": p.case.time.samples,
                "samples_computed": s.samples,
                "rhs_evals": s.rhs_evals,
                "modes": p.result.modes,
                "coordinates": coords,
            })
        })
        .collect();
    let json = serde_json::json!({
        "model": info.name,
        "parameter": param,
        "unit": display.unit,
        "si_unit": si_unit,
        "mode_window": MODE_WINDOW,
        "points": rows,
    });
    let path = dir.join("sweep.json");
    write_json_atomic(&path, &json)?;
    files.push(path);

    if !plots.is_empty() {
        let plot = peaks_plot(info, param, display, &shown, &sums, n_modes);
        for ext in plots {
            let path = dir.join(format!("sweep_peaks.{ext}"));
            render(&plot, &path)?;
            files.push(path);
        }
    }
    Ok(files)
}

fn peaks_plot(info: &blade_models::ModelInfo, param: &str, display: &ValueDisplay, x: &[f64], sums: &[PointSummary], n_modes: usize) -> Plot {
    let x_label = if display.unit.is_empty() { param.to_owned() } else { format!("{param} [{}]", display.unit) };
    let mut plot = Plot::new(format!("{}: spectral peaks against {param}", info.name), x_label, "frequency [Hz]");
    for k in 0..n_modes {
        let y: Vec<f64> = sums.iter().map(|s| s.modes_hz[k]).collect();
        plot = plot.with_series(Series::from_xy(format!("mode {} (linearised)", k + 1), x, &y, SeriesStyle::Line));
    }
    for (j, c) in info.coordinates.iter().enumerate() {
        let y: Vec<f64> = sums.iter().map(|s| s.peaks[j].0).collect();
        plot = plot.with_series(Series::from_xy(format!("{}: strongest peak", c.name), x, &y, SeriesStyle::Markers));
        for k in 0..n_modes {
            let y: Vec<f64> = sums.iter().map(|s| s.peaks[j].1[k]).collect();
            if y.iter().any(|v| v.is_finite()) {
                plot = plot.with_series(Series::from_xy(format!("{}: peak near mode {}", c.name, k + 1), x, &y, SeriesStyle::LineMarkers));
            }
        }
    }
    plot
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_show_in_the_given_unit() {
        let deg = ValueDisplay { unit: "deg".into(), factor: std::f64::consts::PI / 180.0 };
        let v = crate::units::parse_value("-45 deg", "rad").unwrap();
        assert_eq!(deg.text(v), "-45");
        assert_eq!(deg.text(-0.0), "0");
        assert_eq!(point_dir_name("gamma", &deg, crate::units::parse_value("10 deg", "rad").unwrap()), "gamma=10");
        assert_eq!(ValueDisplay::si("N m/rad").text(2900.0), "2900");
        assert_eq!(ValueDisplay::si("rad").text(0.1), "0.1");
    }
}
