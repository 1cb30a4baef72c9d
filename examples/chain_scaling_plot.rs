//! Plots the segment-chain scaling measured by `scripts/chain-scaling.sh`
//! (`docs/performance.md`, "Segment chains"):
//!
//! ```sh
//! scripts/chain-scaling.sh                     # writes target/chain-scaling/results.csv
//! cargo run --release --example chain_scaling_plot -- target/chain-scaling/results.csv docs/img/chain_scaling.png
//! ```
//!
//! Both axes are `log10` (the plot helper has linear axes only): derivation plus
//! emission time (s), operations of one right-side evaluation (M and F), and
//! the measured cost of one right side (`Model::acceleration`, ns), against the
//! number of segments, for the uniform and the general flap chains, with
//! slope-2 and slope-3 guides.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use blade::output::{render, Plot, Series};

/// family, segments, derive + emit (s), M+F operations, acceleration (ns).
type Row = (String, f64, f64, f64, f64);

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
    let csv = args.next().map(PathBuf::from).unwrap_or_else(|| PathBuf::from("target/chain-scaling/results.csv"));
    let out = args.next().map(PathBuf::from).unwrap_or_else(|| PathBuf::from("docs/img/chain_scaling.png"));
    let mut reader = csv::Reader::from_path(&csv).with_context(|| format!("cannot read `{}`", csv.display()))?;
    let headers = reader.headers()?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name).with_context(|| format!("`{}` has no column `{name}`", csv.display()));
    let (family, segments, derive, emit, ops, rhs) = (col("family")?, col("segments")?, col("derive_s")?, col("emit_s")?, col("mf_ops")?, col("rhs_ns")?);
    let mut rows: Vec<Row> = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record?;
        let num = |i: usize| -> anyhow::Result<f64> {
            record[i].trim().parse::<f64>().with_context(|| format!("`{}` row {}: `{}` is not a number", csv.display(), line + 2, &record[i]))
        };
        rows.push((record[family].to_owned(), num(segments)?, num(derive)? + num(emit)?, num(ops)?, num(rhs)?));
    }
    let mut plot = Plot::new(
        "Flap chains: generation time, operations and cost of one right side",
        "log10 N  (N = number of segments)",
        "log10 of: derive + emit [s]; M+F operations; acceleration [ns]",
    );
    for fam in ["uniform", "general"] {
        let pick = |f: &dyn Fn(&Row) -> f64| -> Vec<(f64, f64)> {
            rows.iter().filter(|r| r.0 == fam).map(|r| (r.1.log10(), f(r).log10())).collect()
        };
        plot = plot
            .with_series(Series::line_markers(format!("{fam}: derive + emit [s]"), pick(&|r| r.2)))
            .with_series(Series::line_markers(format!("{fam}: M+F operations"), pick(&|r| r.3)))
            .with_series(Series::line_markers(format!("{fam}: acceleration [ns]"), pick(&|r| r.4)));
    }
    let (lo, hi) = (2f64.log10(), 32f64.log10());
    plot = plot
        .with_series(Series::line("slope 2 (N^2)", vec![(lo, 1.5), (hi, 1.5 + 2.0 * (hi - lo))]))
        .with_series(Series::line("slope 3 (N^3)", vec![(lo, 1.5), (hi, 1.5 + 3.0 * (hi - lo))]));
    render(&plot, &out)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
