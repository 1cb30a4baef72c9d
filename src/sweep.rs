//! Parameter sweeps: one run per value of a parameter, in parallel, through
//! the batch engine ([`crate::batch`]), and the sweep tables (peaks and modal
//! frequencies against the swept value).
//!
//! A sweep directory holds one run directory per value (`<param>=<value>/`) and
//! the tables `sweep.csv`, `sweep.json` and `sweep_peaks.<ext>`, written (staged,
//! then renamed) only when every run is finished. `sweep.json` carries a
//! fingerprint of the whole sweep. A new sweep of other inputs into a used
//! directory removes the earlier sweep's tables when it starts (they would
//! otherwise sit beside its new runs if it were interrupted), keeps them when
//! the inputs are the same (a rerun or `--resume`, which rewrites them
//! identically), and when it finishes removes the earlier sweep's run
//! directories and plots that it did not write again.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use crate::batch::{run_batch, BatchDir, BatchError, Job, Origin};
use crate::case::Case;
use crate::output::{ensure_dir, remove_if_exists, stage_json, stage_plot, Column, FileRecord, OutputError, Plot, PlotFormat, Series, SeriesStyle, StagedSet, Table};
use crate::run::{strongest_peak_in, Reuse, RunOptions, RunResult, RunStatus};
use crate::shard::{MergeError, Shard};
use crate::request::ValueDisplay;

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

/// A sweep of runs: a base case, the swept parameter and its values (SI), validated
/// ([`crate::request::SweepRequest`]).
#[derive(Debug, Clone)]
pub struct RunSweep {
    /// The case every run starts from.
    pub case: Case,
    /// Index of the swept parameter.
    pub param_index: usize,
    /// Its values, SI.
    pub values: Vec<f64>,
    /// How values are shown in directory names and tables.
    pub display: ValueDisplay,
    /// What each run computes and writes.
    pub options: RunOptions,
}

impl RunSweep {
    /// The swept parameter's name.
    pub fn param(&self) -> &'static str {
        self.case.model.info().parameters[self.param_index].name
    }

    /// The case of one value.
    pub fn point_case(&self, value: f64) -> Case {
        let mut c = self.case.clone();
        c.model.set_param_by_index(self.param_index, value);
        c
    }

    /// Directory names of the points, in value order.
    pub fn dir_names(&self) -> Vec<String> {
        self.values.iter().map(|&v| point_dir_name(self.param(), &self.display, v)).collect()
    }

    /// The batch jobs of the sweep, in value order.
    pub fn jobs(&self) -> Vec<Job> {
        self.values.iter().zip(self.dir_names()).map(|(&v, name)| Job { name, case: self.point_case(v), options: self.options.clone() }).collect()
    }

    /// A fingerprint of the whole sweep: every run's fingerprint and the display unit.
    pub fn fingerprint(&self) -> String {
        let runs: Vec<String> = self.jobs().iter().map(|j| format!("{}={}", j.name, crate::run::fingerprint(&j.case, &j.options))).collect();
        crate::output::fingerprint_of(&serde_json::json!({ "runs": runs, "unit": self.display.unit, "plots": self.options.plots }))
    }
}

/// What [`run_sweep`] produced.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// One point per value, in value order.
    pub points: Vec<SweepPoint>,
    /// Points whose directory held a run that could not be reused, with the reason.
    pub recomputed: Vec<(String, String)>,
}

/// Runs the sweep's points of `shard` ([`Shard::WHOLE`] for all) through the
/// batch engine, writing each run into `files.dir/<param>=<value>/` as it
/// finishes (see [`crate::batch`]). Removes the tables of an earlier sweep of
/// other inputs first, and a shard manifest that is not this shard's.
pub fn run_sweep(sweep: &RunSweep, shard: Shard, files: BatchDir<'_>, cancel: Option<&AtomicBool>, done: &(dyn Fn() + Sync)) -> Result<SweepOutcome, BatchError> {
    if read_sweep_json(files.dir).is_some_and(|old| old.fingerprint != sweep.fingerprint()) {
        for stale in table_names(&PlotFormat::ALL) {
            remove_if_exists(&files.dir.join(stale))?;
        }
    }
    if crate::shard::read_manifest(files.dir).is_ok_and(|m| shard == Shard::WHOLE || m.fingerprint != sweep.fingerprint() || m.shard != shard) {
        remove_if_exists(&files.dir.join(crate::shard::MANIFEST))?;
    }
    let selected = shard.select(sweep.values.len());
    let all = sweep.jobs();
    let jobs: Vec<Job> = selected.iter().map(|&i| all[i].clone()).collect();
    let report = run_batch(&jobs, Some(files), cancel, done)?;
    let points = selected
        .iter()
        .map(|&i| sweep.values[i])
        .zip(jobs)
        .zip(report.done)
        .map(|((value, job), d)| SweepPoint { value, case: job.case, result: d.result, reused: d.origin == Origin::Reused })
        .collect();
    Ok(SweepOutcome { points, recomputed: report.recomputed })
}

/// Writes a finished shard's manifest (`shard.json`, atomically) into `dir`, beside its runs.
/// `request` (the sweep's request, serialised with absolute paths) rebuilds the sweep when
/// merging (see [`crate::shard::Manifest::request`]).
pub fn write_shard_manifest(sweep: &RunSweep, shard: Shard, request: serde_json::Value, dir: &Path) -> Result<FileRecord, OutputError> {
    let names = sweep.dir_names();
    let manifest = crate::shard::Manifest {
        kind: crate::shard::SWEEP_KIND.to_owned(),
        shard,
        model: sweep.case.model.info().name.to_owned(),
        parameter: sweep.param().to_owned(),
        fingerprint: sweep.fingerprint(),
        build: crate::shard::Build::of(sweep.case.model.as_ref()),
        request,
        total_points: names.len(),
        points: shard.select(names.len()).into_iter().map(|i| names[i].clone()).collect(),
        results: None,
        results_digest: None,
    };
    crate::output::write_json_atomic(&dir.join(crate::shard::MANIFEST), &manifest)
}

/// The verified runs of a complete set of shards, ready to be written by [`write_merged`].
#[derive(Debug, Clone)]
pub struct Merged {
    /// One point per value, in value order, read back from its shard.
    pub points: Vec<SweepPoint>,
    /// The run directory each point was read from.
    pub sources: Vec<PathBuf>,
}

/// Verifies the shards of `sweep` (a set checked by [`crate::shard::check_set`]): computed by this
/// build with the inputs `sweep` has now, and every run intact; each run is read back from its
/// shard ([`crate::run::reuse`]). Nothing is computed or written.
///
/// # Errors
/// [`MergeError::Incompatible`] when the shards are not of this sweep and build,
/// [`MergeError::Run`] for a run that cannot be reused.
pub fn merge_shards(sweep: &RunSweep, shards: &[(PathBuf, crate::shard::Manifest)], cancel: Option<&AtomicBool>) -> Result<Merged, MergeError> {
    crate::shard::check_build(shards, &crate::shard::Build::of(sweep.case.model.as_ref()), &sweep.fingerprint())?;
    let names = sweep.dir_names();
    let mut merged = Merged { points: Vec::with_capacity(names.len()), sources: Vec::with_capacity(names.len()) };
    for ((name, job), &value) in names.iter().zip(sweep.jobs()).zip(&sweep.values) {
        let Some((shard_dir, _)) = shards.iter().find(|(_, m)| m.points.contains(name)) else {
            return Err(MergeError::Incompatible(format!("no shard holds the point {name}")));
        };
        let from = shard_dir.join(name);
        let result = match crate::run::reuse(&job.case, &job.options, &from, cancel) {
            Ok(Reuse::Reused(r)) => *r,
            Ok(Reuse::Refused(why)) => return Err(MergeError::Run { dir: from, why }),
            Ok(Reuse::Absent) => return Err(MergeError::Run { dir: from, why: "the run is missing (no summary.json)".into() }),
            Err(error) => return Err(MergeError::Read { dir: from, error }),
        };
        merged.points.push(SweepPoint { value, case: job.case, result, reused: true });
        merged.sources.push(from);
    }
    Ok(merged)
}

/// Writes verified shards into `out`: each run's files copied (each atomically, the run's
/// `summary.json` last), then the sweep tables as [`write_summary`] writes them for an
/// unsharded run: the same files, byte for byte. Returns the tables' records.
pub fn write_merged(sweep: &RunSweep, merged: &Merged, out: &Path) -> Result<Vec<FileRecord>, OutputError> {
    if read_sweep_json(out).is_some_and(|old| old.fingerprint != sweep.fingerprint()) {
        for stale in table_names(&PlotFormat::ALL) {
            remove_if_exists(&out.join(stale))?;
        }
    }
    for (from, name) in merged.sources.iter().zip(sweep.dir_names()) {
        copy_run(from, &out.join(name))?;
    }
    write_summary(sweep, &merged.points, out)
}

/// Copies a verified run directory: the files its `summary.json` lists, then `summary.json`.
fn copy_run(from: &Path, to: &Path) -> Result<(), OutputError> {
    #[derive(serde::Deserialize)]
    struct Listed {
        files: Vec<FileRecord>,
    }
    ensure_dir(to)?;
    crate::output::remove_stale_temps(to)?;
    let read = |p: &Path| std::fs::read(p).map_err(|e| OutputError::io(crate::output::Operation::Read, p, e));
    let summary = read(&from.join("summary.json"))?;
    let listed: Listed = serde_json::from_slice(&summary).map_err(|e| OutputError::io(crate::output::Operation::Read, &from.join("summary.json"), std::io::Error::new(std::io::ErrorKind::InvalidData, e)))?;
    for f in &listed.files {
        // Only plain names (verified by `reuse`); never a path out of the directory.
        if Path::new(&f.name).file_name().is_some_and(|n| n == f.name.as_str()) {
            crate::output::write_atomic(&to.join(&f.name), &read(&from.join(&f.name))?)?;
        }
    }
    crate::output::write_atomic(&to.join("summary.json"), &summary)?;
    Ok(())
}

/// The table files of a sweep with plots in `plots`.
fn table_names(plots: &[PlotFormat]) -> Vec<String> {
    let mut names = vec!["sweep.csv".to_owned()];
    names.extend(plots.iter().map(|f| format!("sweep_peaks.{}", f.extension())));
    names.push("sweep.json".to_owned());
    names
}

#[derive(serde::Deserialize)]
struct StoredSweep {
    #[serde(default)]
    fingerprint: String,
    #[serde(default)]
    points: Vec<StoredPoint>,
}

#[derive(serde::Deserialize)]
struct StoredPoint {
    dir: String,
}

fn read_sweep_json(dir: &Path) -> Option<StoredSweep> {
    serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).ok()?).ok()
}

/// Removes a run directory of an earlier sweep: the files its summary lists,
/// then the directory if that left it empty. A directory without a run summary
/// is not blade's and is left alone.
pub fn remove_run_dir(dir: &Path) -> Result<(), OutputError> {
    #[derive(serde::Deserialize)]
    struct Listed {
        files: Vec<FileRecord>,
    }
    let Some(listed) = std::fs::read_to_string(dir.join("summary.json")).ok().and_then(|t| serde_json::from_str::<Listed>(&t).ok()) else { return Ok(()) };
    for f in &listed.files {
        if Path::new(&f.name).file_name().is_some_and(|n| n == f.name.as_str()) {
            remove_if_exists(&dir.join(&f.name))?;
        }
    }
    let _ = std::fs::remove_file(dir.join(crate::output::LOCK_FILE));
    let _ = std::fs::remove_dir(dir);
    Ok(())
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

/// Writes the sweep tables (`sweep.csv`, `sweep_peaks.<ext>` for each plot
/// format, `sweep.json` last, with the sweep's fingerprint) into `dir`: staged,
/// then renamed. Then removes what an earlier sweep left that this one did not
/// write again (its run directories and plots). Returns the tables' records.
pub fn write_summary(sweep: &RunSweep, points: &[SweepPoint], dir: &Path) -> Result<Vec<FileRecord>, OutputError> {
    ensure_dir(dir)?;
    let earlier = read_sweep_json(dir);
    let Some(first) = points.first() else { return Ok(Vec::new()) };
    let info = first.case.model.info();
    let (param_index, display, plots) = (sweep.param_index, &sweep.display, &sweep.options.plots);
    let param = info.parameters[param_index].name;
    let si_unit = info.parameters[param_index].unit;
    let mut set = StagedSet::new();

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
    set.push(Table::new(cols).stage_csv(&dir.join("sweep.csv"))?);

    if !plots.is_empty() {
        let plot = peaks_plot(info, param, display, &shown, &sums, n_modes);
        for f in plots {
            set.push(stage_plot(&plot, &dir.join(format!("sweep_peaks.{}", f.extension())))?);
        }
    }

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
        "fingerprint": sweep.fingerprint(),
        "tables": set.records(),
        "points": rows,
    });
    set.push(stage_json(&dir.join("sweep.json"), &json)?);
    let records = set.commit()?;

    // What an earlier sweep left that this one did not write again.
    for f in PlotFormat::ALL {
        if !plots.contains(&f) {
            remove_if_exists(&dir.join(format!("sweep_peaks.{}", f.extension())))?;
        }
    }
    if let Some(old) = earlier {
        let now = sweep.dir_names();
        for p in old.points {
            let plain = Path::new(&p.dir).file_name().is_some_and(|n| n == p.dir.as_str());
            if plain && !now.contains(&p.dir) {
                remove_run_dir(&dir.join(&p.dir))?;
            }
        }
    }
    Ok(records)
}

/// The directory of a point's run.
pub fn point_dir(dir: &Path, sweep: &RunSweep, value: f64) -> PathBuf {
    dir.join(point_dir_name(sweep.param(), &sweep.display, value))
}

fn peaks_plot(info: &blade_core::ModelInfo, param: &str, display: &ValueDisplay, x: &[f64], sums: &[PointSummary], n_modes: usize) -> Plot {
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
        let v = blade_schema::units::parse_value("-45 deg", "rad").unwrap();
        assert_eq!(deg.text(v), "-45");
        assert_eq!(deg.text(-0.0), "0");
        assert_eq!(point_dir_name("gamma", &deg, blade_schema::units::parse_value("10 deg", "rad").unwrap()), "gamma=10");
        assert_eq!(ValueDisplay::si("N m/rad").text(2900.0), "2900");
        assert_eq!(ValueDisplay::si("rad").text(0.1), "0.1");
    }
}
