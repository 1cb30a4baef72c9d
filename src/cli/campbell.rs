//! `blade campbell`: natural frequencies against rotor speed (the fan plot), the
//! per-rev lines and their crossings, as CSV, JSON, PNG and SVG.

use std::path::PathBuf;

use anyhow::anyhow;

use super::{input, runtime, CliError};
use crate::modal::{campbell, NewtonOptions, ROTOR_SPEED_PARAMETER};
use crate::output::{ensure_dir, render, write_json_atomic, Column, Plot, Series, SeriesStyle, Table};

/// Arguments of `blade campbell`.
#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `blade models`).
    #[arg(long, default_value = "lag_flap")]
    pub model: String,
    /// Parameter override `name=value[unit]`, repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Rotor speeds FROM:TO:STEP (rad/s unless `--unit`), e.g. `0:120:2`.
    #[arg(long)]
    pub omega: String,
    /// Unit of `--omega`: `rad/s`, `rpm` or `Hz`.
    #[arg(long)]
    pub unit: Option<String>,
    /// Highest per-rev line.
    #[arg(long, default_value_t = 6)]
    pub per_rev: u32,
    /// Output directory.
    #[arg(long, default_value = "out/campbell")]
    pub out: PathBuf,
}

/// Runs `blade campbell`.
pub fn run(args: Args) -> Result<(), CliError> {
    let mut model = crate::params::model_by_name(&args.model).map_err(input)?;
    crate::params::apply_overrides(model.as_mut(), &args.set).map_err(input)?;
    let omegas = crate::units::parse_range(&args.omega, args.unit.as_deref(), "rad/s").map_err(|e| input(anyhow!("--omega: {e}")))?;
    if args.per_rev == 0 {
        return Err(input(anyhow!("--per-rev must be at least 1")));
    }
    let c = campbell(model.as_ref(), &omegas, args.per_rev, &NewtonOptions::default()).map_err(input)?;
    let info = model.info();
    let n = info.dof();
    ensure_dir(&args.out).map_err(runtime)?;
    write_campbell(&args.out, info.name, n, &c).map_err(runtime)?;
    println!("{} crossings of modes with the 1..{}/rev lines ({} = {} .. {} rad/s):", c.crossings.len(), args.per_rev, ROTOR_SPEED_PARAMETER, omegas[0], omegas[omegas.len() - 1]);
    for x in &c.crossings {
        println!("  mode {} ({}) x {}/rev at Omega = {:.3} rad/s ({:.1} rpm), f = {:.3} Hz", x.mode + 1, x.dominant, x.per_rev, x.omega, x.omega * 60.0 / (2.0 * std::f64::consts::PI), x.frequency_hz);
    }
    let failed: Vec<f64> = c.points.iter().filter(|p| p.modes.is_err()).map(|p| p.omega).collect();
    if !failed.is_empty() {
        eprintln!("warning: no equilibrium/modes at Omega = {failed:?} rad/s (left blank)");
    }
    eprintln!("wrote {}/campbell.csv, crossings.csv, campbell.json, campbell.png, campbell.svg", args.out.display());
    Ok(())
}

fn write_campbell(dir: &std::path::Path, name: &str, n: usize, c: &crate::modal::Campbell) -> Result<(), crate::output::OutputError> {
    let omegas: Vec<f64> = c.points.iter().map(|p| p.omega).collect();
    let mut cols = vec![Column::num("Omega", "rad/s", omegas.clone())];
    let freq = |k: usize| -> Vec<f64> { c.points.iter().map(|p| p.modes.as_ref().ok().and_then(|m| m.get(k)).map_or(f64::NAN, |m| m.natural_hz)).collect() };
    for k in 0..n {
        cols.push(Column::num(format!("mode{}", k + 1), "Hz", freq(k)));
        cols.push(Column::num_unitless(
            format!("mode{}_damping_ratio", k + 1),
            c.points.iter().map(|p| p.modes.as_ref().ok().and_then(|m| m.get(k)).map_or(f64::NAN, |m| m.damping_ratio)).collect(),
        ));
    }
    Table::new(cols).write_csv(&dir.join("campbell.csv"))?;
    let x = &c.crossings;
    Table::new(vec![
        Column::num_unitless("mode", x.iter().map(|x| (x.mode + 1) as f64).collect()),
        Column::text("dominant", x.iter().map(|x| x.dominant.to_owned()).collect()),
        Column::num_unitless("per_rev", x.iter().map(|x| f64::from(x.per_rev)).collect()),
        Column::num("Omega", "rad/s", x.iter().map(|x| x.omega).collect()),
        Column::num("frequency", "Hz", x.iter().map(|x| x.frequency_hz).collect()),
    ])
    .write_csv(&dir.join("crossings.csv"))?;
    write_json_atomic(&dir.join("campbell.json"), &serde_json::json!({ "model": name, "omega_rad_s": omegas, "crossings": x }))?;
    let mut plot = Plot::new(format!("Campbell diagram: {name}"), "rotor speed Omega [rad/s]", "frequency [Hz]");
    for k in 0..n {
        plot = plot.with_series(Series::from_xy(format!("mode {}", k + 1), &omegas, &freq(k), SeriesStyle::LineMarkers));
    }
    let top = omegas.last().copied().unwrap_or(0.0);
    for k in 1..=c.max_per_rev {
        let f = |w: f64| f64::from(k) * w / (2.0 * std::f64::consts::PI);
        plot = plot.with_series(Series::line(format!("{k}/rev"), vec![(omegas[0], f(omegas[0])), (top, f(top))]));
    }
    let fmax = (0..n).flat_map(freq).filter(|v| v.is_finite()).fold(0.0, f64::max);
    plot = plot.with_y_range(0.0, (fmax * 1.15).max(1.0));
    render(&plot, &dir.join("campbell.png"))?;
    render(&plot, &dir.join("campbell.svg"))
}
