//! Tables, plots, JSON and text of modal analyses: what `blade modes` and
//! `blade campbell` write and print. Files are staged and committed together
//! (see [`crate::output`]).

use blade_core::Fixed;
use std::fmt::Write as _;
use std::path::Path;

use blade_core::{Model, ModelInfo};

use super::campbell::Campbell;
use super::equilibrium::NewtonOptions;
use super::modes::{modal_analysis, ModalError, Mode};
use crate::output::{stage_json, stage_plot, Column, FileRecord, OutputError, Plot, Series, SeriesStyle, StagedSet, Table};

/// The modes of one configuration of a [`ModesTable`].
#[derive(Debug, Clone, serde::Serialize)]
pub struct ModesRow {
    /// The swept parameter's value (SI), `None` for a single configuration.
    pub value: Option<f64>,
    /// Steady equilibrium `q*` (rad).
    pub equilibrium: Vec<f64>,
    /// Residual `|F(q*, 0)|` at the equilibrium (N m).
    #[serde(skip)]
    pub residual: f64,
    /// The rotor speed of this configuration (rad/s), when the model names one.
    #[serde(skip)]
    pub rotor_speed: Option<f64>,
    /// Modes, sorted by natural frequency.
    pub modes: Vec<Mode>,
}

/// Modal analyses of one configuration or a parameter sweep.
#[derive(Debug, Clone)]
pub struct ModesTable {
    /// The model.
    pub info: &'static ModelInfo,
    /// The swept parameter, if any.
    pub parameter: Option<&'static str>,
    /// One row per configuration.
    pub rows: Vec<ModesRow>,
}

/// A modal analysis that failed, with the swept value it failed at.
#[derive(Debug, thiserror::Error)]
#[error("{}{error}", .at.as_ref().map(|(p, v)| format!("at {p} = {}: ", blade_core::Num(*v))).unwrap_or_default())]
pub struct ModesError {
    /// The swept parameter and value.
    pub at: Option<(&'static str, f64)>,
    /// Why (in the message, so not also its `source`).
    pub error: ModalError,
}

/// The modes of `model` as it is (`sweep = None`) or at each value (SI) of the
/// parameter with this index.
pub fn modes_table(model: &dyn Model, sweep: Option<(usize, &[f64])>, options: &NewtonOptions) -> Result<ModesTable, ModesError> {
    let info = model.info();
    let parameter = sweep.map(|(i, _)| info.parameters[i].name);
    let rows = match sweep {
        Some((i, values)) => modes_rows(model, i, values, options)?,
        None => vec![modes_row(model, None, options)?],
    };
    Ok(ModesTable { info, parameter, rows })
}

/// The rows of a sweep of parameter `index` over `values`, in order (each value on its own, so
/// that a shard of the values gives the same rows as the whole sweep).
///
/// # Errors
/// The first value whose modal analysis fails.
pub fn modes_rows(model: &dyn Model, index: usize, values: &[f64], options: &NewtonOptions) -> Result<Vec<ModesRow>, ModesError> {
    let mut m = model.boxed_clone();
    values
        .iter()
        .map(|&v| {
            m.set_param_by_index(index, v);
            modes_row(m.as_ref(), Some((index, v)), options)
        })
        .collect()
}

/// One row: the modes of `m` as set, `at` the swept parameter and its value.
///
/// # Errors
/// [`ModesError`] naming the configuration.
pub fn modes_row(m: &dyn Model, at: Option<(usize, f64)>, options: &NewtonOptions) -> Result<ModesRow, ModesError> {
    let info = m.info();
    let analysis = modal_analysis(m, options).map_err(|error| ModesError { at: at.map(|(i, v)| (info.parameters[i].name, v)), error })?;
    let rotor_speed = info.roles.rotor_speed.map(|i| m.params()[i]);
    Ok(ModesRow { value: at.map(|(_, v)| v), equilibrium: analysis.linear.equilibrium.q.clone(), residual: analysis.linear.equilibrium.residual, rotor_speed, modes: analysis.modes })
}

/// A row as a shard stores it (with the residual and rotor speed that `modes.json` leaves out).
pub fn store_row(row: &ModesRow) -> serde_json::Value {
    let spans: Vec<&Option<super::naming::SpanShape>> = row.modes.iter().map(|m| &m.span).collect();
    serde_json::json!({ "row": row, "residual": row.residual, "rotor_speed": row.rotor_speed, "spans": spans })
}

/// Reads back a row written by [`store_row`] for a model of `info`.
///
/// # Errors
/// A message when `v` is not such a row.
pub fn restore_row(v: &serde_json::Value, info: &'static ModelInfo) -> Result<ModesRow, String> {
    let row = v.get("row").ok_or("a stored row without its modes")?;
    let number = |x: Option<&serde_json::Value>| x.and_then(serde_json::Value::as_f64);
    let equilibrium = row.get("equilibrium").and_then(|e| e.as_array()).ok_or("a stored row without its equilibrium")?.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect();
    let mut modes: Vec<Mode> = row.get("modes").and_then(|m| m.as_array()).ok_or("a stored row without its modes")?.iter().map(|m| super::modes::restore_mode(m, info)).collect::<Result<_, _>>()?;
    if let Some(spans) = v.get("spans").and_then(|s| s.as_array()) {
        for (m, s) in modes.iter_mut().zip(spans) {
            m.span = serde_json::from_value(s.clone()).map_err(|e| format!("a stored mode shape: {e}"))?;
        }
    }
    Ok(ModesRow { value: number(row.get("value")), equilibrium, residual: number(v.get("residual")).unwrap_or(f64::NAN), rotor_speed: number(v.get("rotor_speed")), modes })
}

/// What `blade modes` prints.
pub fn modes_text(t: &ModesTable) -> String {
    let mut s = String::new();
    for row in &t.rows {
        if let (Some(p), Some(v)) = (t.parameter, row.value) {
            let _ = writeln!(s, "{p} = {}", crate::output::format_float(v));
        }
        let _ = writeln!(s, "  equilibrium q* = {:?} rad (|F| = {:.2e} N m)", row.equilibrium, row.residual);
        let width = row.modes.iter().map(|m| m.label().len()).max().unwrap_or(4).max(4);
        let _ = writeln!(s, "  {:>4} {:<width$} {:>11} {:>11} {:>11} {:>9} {:>8} {:>10} {:>8}", "mode", "name", "f_n [Hz]", "f_d [Hz]", "f_0 [Hz]", "per rev", "zeta", "stability", "dominant");
        for (k, m) in row.modes.iter().enumerate() {
            let per_rev = row.rotor_speed.and_then(|w| m.per_rev(w)).map_or("-".into(), |v| Fixed(v, 4).to_string());
            let _ = writeln!(
                s,
                "  {:>4} {:<width$} {:>11} {:>11} {:>11} {:>9} {:>8} {:>10} {:>8}",
                k + 1,
                m.label(),
                Fixed(m.natural_hz, 4),
                Fixed(m.damped_hz, 4),
                Fixed(m.undamped_hz, 4),
                per_rev,
                Fixed(m.damping_ratio, 4),
                format!("{:?}", m.stability).to_lowercase(),
                m.dominant_name
            );
        }
    }
    s
}

/// Writes `modes.csv` and `modes.json` into `dir` (which must exist).
pub fn write_modes(t: &ModesTable, dir: &Path) -> Result<Vec<FileRecord>, OutputError> {
    let info = t.info;
    let n = info.dof();
    let rows = &t.rows;
    let mut cols = vec![Column::num(t.parameter.unwrap_or("case"), "", rows.iter().enumerate().map(|(k, r)| r.value.unwrap_or(k as f64)).collect())];
    for j in 0..n {
        cols.push(Column::num(format!("{}_eq", info.coordinates[j].name), "rad", rows.iter().map(|r| r.equilibrium[j]).collect()));
    }
    for k in 0..n {
        let pick = |f: &dyn Fn(&Mode) -> f64| rows.iter().map(|r| r.modes.get(k).map_or(f64::NAN, f)).collect::<Vec<_>>();
        cols.push(Column::text(format!("mode{}_name", k + 1), rows.iter().map(|r| r.modes.get(k).map_or(String::new(), |m| m.label().to_owned())).collect()));
        cols.push(Column::num(format!("mode{}_natural", k + 1), "Hz", pick(&|m| m.natural_hz)));
        cols.push(Column::num(format!("mode{}_damped", k + 1), "Hz", pick(&|m| m.damped_hz)));
        cols.push(Column::num(format!("mode{}_undamped", k + 1), "Hz", pick(&|m| m.undamped_hz)));
        cols.push(Column::num_unitless(format!("mode{}_damping_ratio", k + 1), pick(&|m| m.damping_ratio)));
    }
    let mut set = StagedSet::new();
    set.push(Table::new(cols).stage_csv(&dir.join("modes.csv"))?);
    set.push(stage_json(&dir.join("modes.json"), &modes_json(t))?);
    if t.rows.iter().any(|r| r.modes.iter().any(|m| m.span.is_some())) {
        set.push(mode_shapes_table(t).stage_csv(&dir.join("mode_shapes.csv"))?);
        set.push(stage_json(&dir.join("mode_shapes.json"), &mode_shapes_json(t))?);
        if let Some(row) = t.rows.first() {
            for (family, unit) in [("flap", "m"), ("lag", "m"), ("torsion", "rad")] {
                let plot = mode_shape_plot(t.info, row, family, unit);
                set.push(stage_plot(&plot, &dir.join(format!("mode_shapes_{family}.png")))?);
                set.push(stage_plot(&plot, &dir.join(format!("mode_shapes_{family}.svg")))?);
            }
        }
    }
    set.commit()
}

/// Modes drawn in a mode-shape plot.
pub const SHAPES_PLOTTED: usize = 8;

/// `mode_shapes.csv`: one line per configuration, mode and body (the deflections along the span,
/// scaled as [`super::naming::name_all`] says).
pub fn mode_shapes_table(t: &ModesTable) -> Table {
    let mut config = Vec::new();
    let mut mode = Vec::new();
    let mut name = Vec::new();
    let mut freq = Vec::new();
    let mut body = Vec::new();
    let (mut station, mut flap, mut lag, mut torsion, mut axial) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (c, row) in t.rows.iter().enumerate() {
        for (k, m) in row.modes.iter().enumerate() {
            let Some(sh) = &m.span else { continue };
            for b in 0..sh.station.len() {
                config.push(row.value.unwrap_or(c as f64));
                mode.push((k + 1) as f64);
                name.push(m.label().to_owned());
                freq.push(m.natural_hz);
                body.push(sh.body[b].clone());
                station.push(sh.station[b]);
                flap.push(sh.flap[b]);
                lag.push(sh.lag[b]);
                torsion.push(sh.torsion[b]);
                axial.push(sh.axial[b]);
            }
        }
    }
    Table::new(vec![
        Column::num(t.parameter.unwrap_or("case"), "", config),
        Column::num_unitless("mode", mode),
        Column::text("name", name),
        Column::num("natural", "Hz", freq),
        Column::text("body", body),
        Column::num("station", "m", station),
        Column::num("flap", "m", flap),
        Column::num("lag", "m", lag),
        Column::num("torsion", "rad", torsion),
        Column::num("axial", "m", axial),
    ])
}

/// `mode_shapes.json`: per configuration, per mode its name, shares and deflections.
pub fn mode_shapes_json(t: &ModesTable) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = t
        .rows
        .iter()
        .map(|row| {
            let modes: Vec<serde_json::Value> = row.modes.iter().map(|m| serde_json::json!({ "name": m.name(), "label": m.label(), "natural_hz": m.natural_hz, "naming": m.naming, "span": m.span })).collect();
            serde_json::json!({ "value": row.value, "modes": modes })
        })
        .collect();
    serde_json::json!({ "model": t.info.name, "parameter": t.parameter, "conventions": "span: per massive body of the blade, root first; station = arc length along the body origins from the rotation axis (m); flap, lag, axial deflections of the body origin (m) and torsion (rad) along the axes of crate::modal::naming; each mode scaled so that its dominant family's largest deflection is +1", "rows": rows })
}

fn mode_shape_plot(info: &ModelInfo, row: &ModesRow, family: &str, unit: &str) -> Plot {
    let mut plot = Plot::new(format!("{family} deflection of the modes: {}", info.name), "station [m]", format!("{family} [{unit}]"));
    for m in row.modes.iter().take(SHAPES_PLOTTED) {
        let Some(sh) = &m.span else { continue };
        let y = match family {
            "flap" => &sh.flap,
            "lag" => &sh.lag,
            _ => &sh.torsion,
        };
        plot = plot.with_series(Series::from_xy(format!("{} {} Hz", m.label(), Fixed(m.natural_hz, 2)), &sh.station, y, SeriesStyle::LineMarkers));
    }
    plot
}

/// The content of `modes.json` (also what the Python package's `blade.modes` returns).
pub fn modes_json(t: &ModesTable) -> serde_json::Value {
    serde_json::json!({ "model": t.info.name, "parameter": t.parameter, "rows": t.rows })
}

/// What `blade campbell` prints.
pub fn campbell_text(c: &Campbell, info: &ModelInfo) -> String {
    let mut s = String::new();
    let speed = info.rotor_speed().map_or("rotor speed", |p| p.name);
    let (first, last) = (c.points.first().map_or(0.0, |p| p.omega), c.points.last().map_or(0.0, |p| p.omega));
    let _ = writeln!(s, "{} crossings of modes with the 1..{}/rev lines ({speed} = {} .. {} rad/s):", c.crossings.len(), c.max_per_rev, crate::output::format_float(first), crate::output::format_float(last));
    for x in &c.crossings {
        let _ = writeln!(s, "  {} (mode {}, {}) x {}/rev at Omega = {} rad/s ({} rpm), f = {} Hz", x.name, x.mode + 1, x.dominant, x.per_rev, Fixed(x.omega, 3), Fixed(x.omega * 60.0 / (2.0 * std::f64::consts::PI), 1), Fixed(x.frequency_hz, 3));
    }
    s
}

/// The content of `campbell.json`: the speeds and the per-rev crossings.
pub fn campbell_json(c: &Campbell, info: &ModelInfo) -> serde_json::Value {
    let omegas: Vec<f64> = c.points.iter().map(|p| p.omega).collect();
    serde_json::json!({ "model": info.name, "omega_rad_s": omegas, "tracks": c.names, "crossings": c.crossings })
}

/// Writes `campbell.csv`, `crossings.csv`, `campbell.json`, `campbell.png` and
/// `campbell.svg` into `dir` (which must exist).
pub fn write_campbell(c: &Campbell, info: &ModelInfo, dir: &Path) -> Result<Vec<FileRecord>, OutputError> {
    let (name, n) = (info.name, info.dof());
    let omegas: Vec<f64> = c.points.iter().map(|p| p.omega).collect();
    let mut cols = vec![Column::num("Omega", "rad/s", omegas.clone())];
    let freq = |k: usize| -> Vec<f64> { c.points.iter().map(|p| p.modes.as_ref().ok().and_then(|m| m.get(k)).map_or(f64::NAN, |m| m.natural_hz)).collect() };
    for k in 0..n {
        cols.push(Column::num(format!("mode{}", k + 1), "Hz", freq(k)));
        cols.push(Column::text(
            format!("mode{}_name", k + 1),
            c.points.iter().map(|p| p.modes.as_ref().ok().and_then(|m| m.get(k)).map_or(String::new(), |m| m.label().to_owned())).collect(),
        ));
        cols.push(Column::num_unitless(
            format!("mode{}_damping_ratio", k + 1),
            c.points.iter().map(|p| p.modes.as_ref().ok().and_then(|m| m.get(k)).map_or(f64::NAN, |m| m.damping_ratio)).collect(),
        ));
    }
    let mut set = StagedSet::new();
    set.push(Table::new(cols).stage_csv(&dir.join("campbell.csv"))?);
    let x = &c.crossings;
    set.push(
        Table::new(vec![
            Column::num_unitless("mode", x.iter().map(|x| (x.mode + 1) as f64).collect()),
            Column::text("name", x.iter().map(|x| x.name.clone()).collect()),
            Column::text("dominant", x.iter().map(|x| x.dominant.to_owned()).collect()),
            Column::num_unitless("per_rev", x.iter().map(|x| f64::from(x.per_rev)).collect()),
            Column::num("Omega", "rad/s", x.iter().map(|x| x.omega).collect()),
            Column::num("frequency", "Hz", x.iter().map(|x| x.frequency_hz).collect()),
        ])
        .stage_csv(&dir.join("crossings.csv"))?,
    );
    set.push(stage_json(&dir.join("campbell.json"), &campbell_json(c, info))?);
    let mut plot = Plot::new(format!("Campbell diagram: {name}"), "rotor speed Omega [rad/s]", "frequency [Hz]");
    let top = omegas.last().copied().unwrap_or(0.0);
    let bottom = omegas.first().copied().unwrap_or(0.0);
    // The fan plot shows the range of the per-rev lines (all modes when none is below it).
    let ceiling = 1.1 * f64::from(c.max_per_rev) * top.abs().max(bottom.abs()) / (2.0 * std::f64::consts::PI);
    let lowest = |k: usize| freq(k).into_iter().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
    let mut shown: Vec<usize> = (0..n).filter(|&k| lowest(k) <= ceiling).collect();
    if shown.is_empty() {
        shown = (0..n).collect();
    }
    for &k in &shown {
        let label = c.names.get(k).filter(|s| !s.is_empty()).cloned().unwrap_or_else(|| format!("mode {}", k + 1));
        plot = plot.with_series(Series::from_xy(label, &omegas, &freq(k), SeriesStyle::LineMarkers));
    }
    for k in 1..=c.max_per_rev {
        let f = |w: f64| f64::from(k) * w / (2.0 * std::f64::consts::PI);
        plot = plot.with_series(Series::line(format!("{k}/rev"), vec![(bottom, f(bottom)), (top, f(top))]));
    }
    let fmax = shown.iter().flat_map(|&k| freq(k)).filter(|v| v.is_finite()).fold(0.0, f64::max).min(if shown.len() < n { ceiling } else { f64::INFINITY });
    plot = plot.with_y_range(0.0, (fmax * 1.15).max(1.0));
    set.push(stage_plot(&plot, &dir.join("campbell.png"))?);
    set.push(stage_plot(&plot, &dir.join("campbell.svg"))?);
    set.commit()
}

/// The JSON of `blade linearise` (see [`super::state_space`] for the conventions): the model, its
/// parameters, the equilibrium, the named signals with units, and `A`, `B`, `C`, `D` row-major.
pub fn state_space_json(ss: &super::StateSpace, model: &dyn Model) -> serde_json::Value {
    use super::state_space::rows;
    let info = model.info();
    let parameters: serde_json::Map<String, serde_json::Value> = info.parameters.iter().zip(model.params()).map(|(p, v)| (p.name.to_owned(), serde_json::json!(v))).collect();
    serde_json::json!({
        "model": info.name,
        "parameters": parameters,
        "conventions": "x' = A x + B u, y = C x + D u; x = [q - q_equilibrium, q'], u = generalised forces on the forcible coordinates, y = x; matrices row-major",
        "equilibrium": info.coordinates.iter().zip(&ss.equilibrium).map(|(c, q)| serde_json::json!({ "coordinate": c.name, "unit": c.unit, "value": q })).collect::<Vec<_>>(),
        "states": ss.states,
        "inputs": ss.inputs,
        "outputs": ss.outputs,
        "A": rows(&ss.a),
        "B": rows(&ss.b),
        "C": rows(&ss.c),
        "D": rows(&ss.d),
    })
}

/// The `.npz` of `blade linearise`: `A`, `B`, `C`, `D` (float64, C order), `q_equilibrium`,
/// `states`, `state_units`, `inputs`, `input_units`, `outputs`, `output_units`,
/// `parameter_names`, `parameter_values`.
pub fn state_space_npz(ss: &super::StateSpace, model: &dyn Model) -> Result<Vec<u8>, String> {
    use crate::output::npz::{npz, Array};
    let info = model.info();
    let matrix = |m: &nalgebra::DMatrix<f64>| Array::matrix(m.nrows(), m.ncols(), (0..m.nrows()).flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)])));
    let names = |s: &[super::Signal]| Array::Text(s.iter().map(|x| x.name.clone()).collect());
    let units = |s: &[super::Signal]| Array::Text(s.iter().map(|x| x.unit.clone()).collect());
    let arrays = [
        ("A", matrix(&ss.a)),
        ("B", matrix(&ss.b)),
        ("C", matrix(&ss.c)),
        ("D", matrix(&ss.d)),
        ("q_equilibrium", Array::vector(&ss.equilibrium)),
        ("states", names(&ss.states)),
        ("state_units", units(&ss.states)),
        ("inputs", names(&ss.inputs)),
        ("input_units", units(&ss.inputs)),
        ("outputs", names(&ss.outputs)),
        ("output_units", units(&ss.outputs)),
        ("parameter_names", Array::Text(info.parameters.iter().map(|p| p.name.to_owned()).collect())),
        ("parameter_values", Array::vector(&model.params())),
    ];
    npz(&arrays).map_err(|e| e.to_string())
}

/// What `blade modes --richardson` prints after the modes: per configuration, each mode at `N` and
/// `2N` segments, extrapolated, and the error estimate.
pub fn richardson_text(x: &[super::richardson::Extrapolated], t: &ModesTable, coarse: Option<usize>, fine: Option<usize>) -> String {
    let mut s = String::new();
    let seg = |n: Option<usize>| n.map_or("?".to_owned(), |n| n.to_string());
    for e in x {
        if let (Some(p), Some(v)) = (t.parameter, e.value) {
            let _ = writeln!(s, "{p} = {}", crate::output::format_float(v));
        }
        let _ = writeln!(s, "  Richardson extrapolation (order {}) of {} and {} segments:", e.order, seg(coarse), seg(fine));
        let width = e.modes.iter().map(|m| m.label.len()).max().unwrap_or(4).max(4);
        let _ = writeln!(s, "  {:<width$} {:>12} {:>12} {:>14} {:>11} {:>9}", "name", "f_N [Hz]", "f_2N [Hz]", "f_extrap [Hz]", "error [Hz]", "error");
        for m in &e.modes {
            let _ = writeln!(s, "  {:<width$} {:>12} {:>12} {:>14} {:>11} {:>8}%", m.label, Fixed(m.coarse_hz, 5), Fixed(m.fine_hz, 5), Fixed(m.extrapolated_hz, 5), format!("{:.2e}", m.error_hz), Fixed(100.0 * m.relative_error, 4));
        }
    }
    s
}

/// Writes `richardson.csv` and `richardson.json` into `dir`.
pub fn write_richardson(x: &[super::richardson::Extrapolated], t: &ModesTable, dir: &Path) -> Result<Vec<FileRecord>, OutputError> {
    let rows: Vec<(f64, &super::richardson::ExtrapolatedMode)> = x.iter().enumerate().flat_map(|(c, e)| e.modes.iter().map(move |m| (e.value.unwrap_or(c as f64), m))).collect();
    let table = Table::new(vec![
        Column::num(t.parameter.unwrap_or("case"), "", rows.iter().map(|(v, _)| *v).collect()),
        Column::text("name", rows.iter().map(|(_, m)| m.label.clone()).collect()),
        Column::num("coarse", "Hz", rows.iter().map(|(_, m)| m.coarse_hz).collect()),
        Column::num("fine", "Hz", rows.iter().map(|(_, m)| m.fine_hz).collect()),
        Column::num("extrapolated", "Hz", rows.iter().map(|(_, m)| m.extrapolated_hz).collect()),
        Column::num("error", "Hz", rows.iter().map(|(_, m)| m.error_hz).collect()),
        Column::num_unitless("relative_error", rows.iter().map(|(_, m)| m.relative_error).collect()),
    ]);
    let mut set = StagedSet::new();
    set.push(table.stage_csv(&dir.join("richardson.csv"))?);
    set.push(stage_json(&dir.join("richardson.json"), &serde_json::json!({ "model": t.info.name, "parameter": t.parameter, "rows": x }))?);
    set.commit()
}
