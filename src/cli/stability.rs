//! `blade stability`: fixed-frame frequencies and damping of a rotor against
//! rotor speed (multiblade coordinates or Floquet analysis), the unstable ranges
//! with their boundaries refined, as CSV, JSON, PNG and SVG.

use std::path::PathBuf;

use anyhow::anyhow;
use blade_core::Registry;

use super::{input, runtime, CliError};
use crate::output::OutputDir;
use crate::stability::report::{stability_text, write_stability};
use crate::stability::{sweep, Method, StabilityOptions};

/// Arguments of `blade stability`.
#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `blade models`): a rotor (`[rotor]`) for multiblade coordinates; any model
    /// with a rotor-speed parameter for Floquet analysis.
    #[arg(long, default_value = "ground_resonance_hammond")]
    pub model: String,
    /// Parameter override `name=value[unit]`, repeatable (`--set c_zeta_factor_1=0`: blade 1's damper removed).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Rotor speeds FROM:TO:STEP (rad/s unless `--unit`), e.g. `1:40:0.5`; every speed must be positive.
    #[arg(long)]
    pub omega: String,
    /// Unit of `--omega`: `rad/s`, `rpm` or `Hz`.
    #[arg(long)]
    pub unit: Option<String>,
    /// `mbc` (multiblade coordinates; time-invariant rotors only), `floquet`, or `auto` (MBC where its
    /// residual is at most 1e-9, Floquet elsewhere).
    #[arg(long, value_enum, default_value_t = Method::Auto)]
    pub method: Method,
    /// Output directory.
    #[arg(long, default_value = "out/stability")]
    pub out: PathBuf,
}

/// Runs `blade stability`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let mut model = crate::params::model_by_name(registry, &args.model).map_err(input)?;
    crate::params::apply_overrides(model.as_mut(), &args.set).map_err(input)?;
    let omegas = crate::units::parse_range(&args.omega, args.unit.as_deref(), "rad/s").map_err(|e| input(anyhow!("--omega: {e}")))?;
    crate::stability::check(model.as_ref(), &omegas, args.method).map_err(input)?;
    let info = model.info();
    let out = OutputDir::open(&args.out, &super::command_line()).map_err(runtime)?;
    let options = StabilityOptions { method: args.method, ..StabilityOptions::default() };
    let s = sweep(model.as_ref(), &omegas, &options);
    write_stability(&s, info, out.path()).map_err(runtime)?;
    let failed: Vec<String> = s.omegas.iter().zip(&s.points).filter_map(|(w, p)| p.as_ref().err().map(|e| format!("{w} rad/s: {e}"))).collect();
    if failed.len() == s.points.len() {
        return Err(runtime(anyhow!("no rotor speed could be analysed; first: {}", failed[0])));
    }
    for f in &failed {
        super::warn(&format!("warning: {f} (left blank)"));
    }
    super::warn(&format!("wrote {}/stability.csv, stability.json, frequency.png, frequency.svg, real_part.png, real_part.svg", args.out.display()));
    Ok(stability_text(&s, info))
}
