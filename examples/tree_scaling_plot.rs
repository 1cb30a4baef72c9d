//! Plots the scaling of the recursive derivation measured by `scripts/tree-scaling.sh`
//! (`docs/performance.md`, "Rigid-body trees"):
//!
//! ```sh
//! scripts/tree-scaling.sh                      # writes target/tree-scaling/results.csv
//! cargo run --release --example tree_scaling_plot -- target/tree-scaling/results.csv docs/img/tree_scaling.png
//! ```
//!
//! Both axes are `log10` (the plot helper has linear axes only), against the number of segments `N`
//! of the flap-lag-pitch blade (`3N` coordinates): derive + emit time (s), operations of `M` and `F`,
//! operations of the articulated-body accelerations, the measured `M`-and-`F` evaluation and
//! `Model::acceleration` (ns), and `M`, `F` with the dense Cholesky solve (ns); slope-1, -2 and -3 guides.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use blade::output::{render, Plot, Series};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> anyhow::Result<()> {
    let mut args = std::env::args_os().skip(1);
    let csv = args.next().map(PathBuf::from).unwrap_or_else(|| PathBuf::from("target/tree-scaling/results.csv"));
    let out = args.next().map(PathBuf::from).unwrap_or_else(|| PathBuf::from("docs/img/tree_scaling.png"));
    let mut reader = csv::Reader::from_path(&csv).with_context(|| format!("cannot read `{}`", csv.display()))?;
    let headers = reader.headers()?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name).with_context(|| format!("`{}` has no column `{name}`", csv.display()));
    let names = ["segments", "derive_s", "emit_s", "mf_ops", "aba_ops", "mf_ns", "acceleration_ns", "dense_ns"];
    let idx: Vec<usize> = names.iter().map(|n| col(n)).collect::<anyhow::Result<_>>()?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record?;
        let row = idx
            .iter()
            .map(|&i| record[i].trim().parse::<f64>().with_context(|| format!("`{}` row {}: `{}` is not a number", csv.display(), line + 2, &record[i])))
            .collect::<anyhow::Result<Vec<f64>>>()?;
        rows.push(row);
    }
    let pick = |f: &dyn Fn(&[f64]) -> f64| -> Vec<(f64, f64)> { rows.iter().filter(|r| f(r) > 0.0).map(|r| (r[0].log10(), f(r).log10())).collect() };
    let mut plot = Plot::new(
        "Flap-lag-pitch blades of N segments (3N coordinates): generation time, operations, cost",
        "log10 N  (N = number of segments)",
        "log10 of: derive + emit [s]; operations; time [ns]",
    )
    .with_series(Series::line_markers("derive + emit [s]", pick(&|r| r[1] + r[2])))
    .with_series(Series::line_markers("M and F: operations", pick(&|r| r[3])))
    .with_series(Series::line_markers("articulated-body accelerations: operations", pick(&|r| r[4])))
    .with_series(Series::line_markers("M and F: one evaluation [ns]", pick(&|r| r[5])))
    .with_series(Series::line_markers("Model::acceleration [ns]", pick(&|r| r[6])))
    .with_series(Series::line_markers("M, F and dense solve [ns]", pick(&|r| r[7])));
    let (lo, hi) = (4f64.log10(), 24f64.log10());
    for (slope, label) in [(1.0, "slope 1 (N)"), (2.0, "slope 2 (N^2)"), (3.0, "slope 3 (N^3)")] {
        plot = plot.with_series(Series::line(label, vec![(lo, 2.0), (hi, 2.0 + slope * (hi - lo))]));
    }
    plot.size = (1200, 900);
    render(&plot, &out)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
