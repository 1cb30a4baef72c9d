//! Regenerates the figures and tables of the rigid-body tree models
//! (`docs/validation.md`, "Rigid bodies on trees"):
//!
//! ```sh
//! cargo run --release --example tree_validation -- docs/img
//! ```
//!
//! Writes, atomically, into the directory given (default `docs/img`):
//!
//! * `tree_lag_flap.png` and `tree_lag_flap.csv`: the flap and lag families of `uniform_lag_flap_16`
//!   (three modes each) against `lambda = Omega sqrt(m L^4/EI)`, with the rotating-beam references:
//!   Wright et al. (1982) for flap and `sqrt(omega_flap^2 - lambda^2)` of the same table for lag;
//! * `tree_articulated.png`: the flap and lag frequencies per rev of `articulated_blade` (`R = 1`)
//!   against the hinge offset `e`, with the closed forms `nu_beta^2 = 1 + 3e/(2(1 - e))` and
//!   `nu_zeta^2 = 3e/(2(1 - e)) / (1 + c^2/(4 (1 - e)^2))`;
//! * `tree_jacobi.png`: the drift of the Jacobi integral of `uniform_lfp_20` (60 coordinates,
//!   undamped, `Omega = 6`) over 1 s of dop853 at `rtol = 1e-8`, `atol = 1e-10`.
//!
//! It prints the beam comparison as a Markdown table.

use std::path::PathBuf;
use std::process::ExitCode;

use blade::beam::{family_frequencies, lag_reference, reference, WRIGHT_1982};
use blade::excitation::Excitation;
use blade::modal::{linearise, NewtonOptions};
use blade::ode::Dop853;
use blade::output::{ensure_dir, render, Column, Plot, Series, SeriesStyle, Table};
use blade::system::ModelSystem;

const MODES: usize = 3;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn model(name: &str, set: &[(&str, f64)]) -> anyhow::Result<Box<dyn blade_core::Model>> {
    let mut m = blade_models::find(name).ok_or_else(|| anyhow::anyhow!("no model `{name}`"))?;
    for (p, v) in set {
        m.set_param(p, *v)?;
    }
    Ok(m)
}

fn run() -> anyhow::Result<()> {
    let mut args = std::env::args_os().skip(1);
    let dir = args.next().map(PathBuf::from).unwrap_or_else(|| PathBuf::from("docs/img"));
    if args.next().is_some() {
        anyhow::bail!("usage: tree_validation [OUTPUT_DIR]");
    }
    ensure_dir(&dir)?;
    lag_flap(&dir)?;
    articulated(&dir)?;
    jacobi(&dir)?;
    Ok(())
}

/// The coupled chain's two families against rotating-beam theory.
fn lag_flap(dir: &std::path::Path) -> anyhow::Result<()> {
    let lambdas: Vec<f64> = (0..=24).map(|i| f64::from(i) * 0.5).collect();
    let mut flap: Vec<Vec<f64>> = vec![Vec::new(); MODES];
    let mut lag: Vec<Vec<f64>> = vec![Vec::new(); MODES];
    let mut coupling = 0.0f64;
    for &lambda in &lambdas {
        let f = family_frequencies(&blade_models::REGISTRY, "uniform_lag_flap_16", lambda, MODES)?;
        coupling = coupling.max(f.coupling);
        for k in 0..MODES {
            flap[k].push(f.flap[k]);
            lag[k].push(f.lag[k]);
        }
    }
    let refs: Vec<Option<[f64; MODES]>> = lambdas.iter().map(|&l| reference(l)).collect();
    let mut cols = vec![Column::num_unitless("lambda", lambdas.clone())];
    for k in 0..MODES {
        cols.push(Column::num_unitless(format!("flap_{}", k + 1), flap[k].clone()));
        cols.push(Column::num_unitless(format!("lag_{}", k + 1), lag[k].clone()));
        cols.push(Column::num_unitless(format!("wright_flap_{}", k + 1), refs.iter().map(|r| r.map_or(f64::NAN, |r| r[k])).collect()));
        cols.push(Column::num_unitless(
            format!("beam_lag_{}", k + 1),
            refs.iter().zip(&lambdas).map(|(r, &l)| r.map_or(f64::NAN, |r| lag_reference(r[k], l))).collect(),
        ));
    }
    Table::new(cols).write_csv(&dir.join("tree_lag_flap.csv"))?;

    let mut plot = Plot::new(
        "uniform_lag_flap_16 (16 segments, lag and flap hinge at every joint) vs. rotating-beam theory",
        "lambda = Omega sqrt(m L^4 / EI)",
        "omega sqrt(m L^4 / EI)",
    )
    .with_x_range(0.0, 12.0)
    .with_y_range(0.0, 105.0);
    let joined = |family: &[Vec<f64>]| -> Vec<(f64, f64)> {
        let mut points = Vec::new();
        for (k, series) in family.iter().enumerate() {
            if k > 0 {
                points.push((f64::NAN, f64::NAN));
            }
            points.extend(lambdas.iter().copied().zip(series.iter().copied()));
        }
        points
    };
    plot.series.push(Series::line("chain, flap family", joined(&flap)));
    plot.series.push(Series::line("chain, lag family", joined(&lag)));
    plot.series.push(Series::new("flap: Wright et al. (1982)", WRIGHT_1982.iter().flat_map(|row| (1..=MODES).map(move |k| (row[0], row[k]))).collect(), SeriesStyle::Markers));
    plot.series.push(Series::new(
        "lag: sqrt(Wright^2 - lambda^2)",
        WRIGHT_1982.iter().flat_map(|row| (1..=MODES).map(move |k| (row[0], lag_reference(row[k], row[0])))).collect(),
        SeriesStyle::Markers,
    ));
    plot.size = (1200, 900);
    render(&plot, &dir.join("tree_lag_flap.png"))?;

    println!("| lambda | mode | Wright flap | chain flap | error | beam lag | chain lag | error |");
    println!("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for row in &WRIGHT_1982 {
        let i = lambdas.iter().position(|&l| l == row[0]).ok_or_else(|| anyhow::anyhow!("lambda {} not swept", row[0]))?;
        for k in 0..MODES {
            let beam = lag_reference(row[k + 1], row[0]);
            println!(
                "| {} | {} | {:.4} | {:.4} | {:+.3} % | {:.4} | {:.4} | {:+.3} % |",
                row[0],
                k + 1,
                row[k + 1],
                flap[k][i],
                100.0 * (flap[k][i] / row[k + 1] - 1.0),
                beam,
                lag[k][i],
                100.0 * (lag[k][i] / beam - 1.0)
            );
        }
    }
    println!("largest coupling entry between the families (relative): {coupling:.1e}");
    Ok(())
}

/// The rigid articulated blade's per-rev frequencies against the hinge offset.
fn articulated(dir: &std::path::Path) -> anyhow::Result<()> {
    let chord = 0.08;
    let offsets: Vec<f64> = (0..=15).map(|i| 0.02 * f64::from(i)).collect();
    let (mut flap, mut lag, mut worst) = (Vec::new(), Vec::new(), 0.0f64);
    for &e in &offsets {
        let m = model("articulated_blade", &[("R", 1.0), ("e_h", e), ("chord", chord), ("m_b", 1.0), ("Omega", 1.0), ("k_beta", 0.0), ("k_zeta", 0.0), ("k_theta", 1e-3), ("c_zeta", 0.0)])?;
        let lin = linearise(m.as_ref(), &NewtonOptions::default())?;
        let nu_b = (lin.stiffness[(0, 0)] / lin.mass[(0, 0)]).sqrt();
        let nu_z = (lin.stiffness[(1, 1)] / lin.mass[(1, 1)]).max(0.0).sqrt();
        let closed = 3.0 * e / (2.0 * (1.0 - e));
        let chord_effect = chord * chord / (4.0 * (1.0 - e) * (1.0 - e));
        worst = worst.max((nu_b - (1.0 + closed).sqrt()).abs()).max((nu_z - (closed / (1.0 + chord_effect)).sqrt()).abs());
        flap.push((e, nu_b));
        lag.push((e, nu_z));
    }
    let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> { (0..=150).map(|i| 0.002 * f64::from(i)).map(|e| (e, f(e))).collect() };
    let plot = Plot::new(
        "articulated_blade (R = 1, chord 0.08, no hinge springs): rigid flap and lag per rev vs. hinge offset",
        "hinge offset e / R",
        "frequency / Omega",
    )
    .with_x_range(0.0, 0.3)
    .with_y_range(0.0, 1.4)
    .with_series(Series::line("nu_beta = sqrt(1 + 3e/(2(1-e)))", curve(&|e| (1.0 + 1.5 * e / (1.0 - e)).sqrt())))
    .with_series(Series::line("nu_zeta = sqrt(3e/(2(1-e)) / (1 + c^2/(4(1-e)^2)))", curve(&|e| (1.5 * e / (1.0 - e) / (1.0 + chord * chord / (4.0 * (1.0 - e) * (1.0 - e)))).sqrt())))
    .with_series(Series::new("model: flap", flap, SeriesStyle::Markers))
    .with_series(Series::new("model: lag", lag, SeriesStyle::Markers));
    render(&plot, &dir.join("tree_articulated.png"))?;
    println!("articulated_blade, e = 0 .. 0.3: largest |nu - closed form| = {worst:.1e}");
    Ok(())
}

/// The Jacobi integral of the 60-coordinate blade along an explicit integration.
fn jacobi(dir: &std::path::Path) -> anyhow::Result<()> {
    let m = model("uniform_lfp_20", &[("Omega", 6.0), ("c_joint", 0.0), ("g", 0.0)])?;
    let n = m.info().dof();
    // The initial bend and twist of the test (`tests/runtime/trees.rs`).
    let x0: Vec<f64> = (0..2 * n)
        .map(|i| {
            let (joint, hinge) = ((i % n) / 3, (i % n) % 3);
            let shape = 0.02 / 20.0 * (1.0 - joint as f64 / 20.0);
            match (i < n, hinge) {
                (true, 0) => shape,
                (true, 1) => 2.0 * shape,
                (true, _) => 0.5 * shape,
                (false, 1) => 0.1 * shape,
                (false, _) => 0.0,
            }
        })
        .collect();
    let excitation = Excitation::none();
    let sys = ModelSystem::new(m.as_ref(), &excitation)?;
    let tspan: Vec<f64> = (0..=1000).map(|i| f64::from(i) * 0.001).collect();
    let sol = Dop853::new().rtol(1e-8).atol(1e-10).max_steps(1_000_000).solve(&sys, &tspan, &x0).map_err(|f| anyhow::anyhow!("{f}"))?;
    let h0 = m.energies(0.0, &x0[..n], &x0[n..]).jacobi;
    let rest = m.energies(0.0, &vec![0.0; n], &vec![0.0; n]).jacobi;
    let oscillation = (h0 - rest).abs();
    let drift: Vec<(f64, f64)> = sol.iter().map(|(t, x)| (t, (m.energies(t, &x[..n], &x[n..]).jacobi - h0) / oscillation)).collect();
    let worst = drift.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let plot = Plot::new(
        "uniform_lfp_20 (60 coordinates), Omega = 6 rad/s, undamped: Jacobi integral along dop853 (rtol 1e-8, atol 1e-10)",
        "t [s]",
        "(h - h0) / oscillation energy",
    )
    .with_series(Series::line("(h(t) - h(0)) / (h(0) - h_rest)", drift));
    render(&plot, &dir.join("tree_jacobi.png"))?;
    println!("uniform_lfp_20: h0 = {h0:.6e} J, oscillation energy {oscillation:.3e} J, largest drift {worst:.1e} of it ({:.1e} of h0); {}", worst * oscillation / h0.abs(), sol.stats);
    Ok(())
}
