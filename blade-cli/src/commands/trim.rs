//! `blade trim`: the controls at which a rotor's steady state meets its targets (hover collective
//! for a thrust, the wind-tunnel trim with zero first-harmonic flapping, given hub moments), with
//! the trimmed state's Floquet stability and hub loads, as text, JSON, CSV, PNG and SVG.

use std::path::PathBuf;
use std::str::FromStr;

use blade::output::OutputDir;
use blade::request::{Request, TrimRequest};
use blade::stability::inflow::Inflow;
use blade::stability::trim::{trim_text, write_trim, Target};
use blade_core::Registry;

use super::{command_line, ModelArgs};
use crate::error::{analysis, runtime, CliError};
use crate::stdio::warn;

/// `NAME` (zero first harmonics) or `NAME=C,S`.
#[derive(Debug, Clone)]
pub struct Flapping(String, f64, f64);

impl FromStr for Flapping {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let Some((name, values)) = s.split_once('=') else { return Ok(Flapping(s.trim().to_owned(), 0.0, 0.0)) };
        let parts: Vec<&str> = values.split(',').collect();
        let number = |t: &str| t.trim().parse::<f64>().map_err(|_| format!("`{t}` is not a number (write `NAME` for zero flapping or `NAME=B1C,B1S` in rad)"));
        match parts.as_slice() {
            [c, s] => Ok(Flapping(name.trim().to_owned(), number(c)?, number(s)?)),
            _ => Err(format!("`{s}`: write `NAME` for zero flapping or `NAME=B1C,B1S` in rad")),
        }
    }
}

/// `NAME=VALUE`.
#[derive(Debug, Clone)]
pub struct Load(String, f64);

impl FromStr for Load {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (name, value) = s.split_once('=').ok_or_else(|| format!("`{s}`: write `COORDINATE=VALUE` (the mean reaction in N or N m)"))?;
        let v = value.trim().parse::<f64>().map_err(|_| format!("`{value}` is not a number"))?;
        Ok(Load(name.trim().to_owned(), v))
    }
}

/// Arguments of `blade trim`.
#[derive(clap::Args)]
pub struct Args {
    /// The model (`--set mu=0.2` for forward flight).
    #[command(flatten)]
    pub model: ModelArgs,
    /// The parameters the trim sets, comma-separated, as many as the target equations (e.g.
    /// `theta_0` in hover, `theta_0,theta_1c,theta_1s` for the wind-tunnel trim).
    #[arg(long, value_delimiter = ',', required = true)]
    pub controls: Vec<String>,
    /// Target: the disc's mean thrust (N).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "thrust_coefficient")]
    pub thrust: Option<f64>,
    /// Target: the thrust coefficient `T/(rho pi R^2 (Omega R)^2)`.
    #[arg(long, allow_negative_numbers = true)]
    pub thrust_coefficient: Option<f64>,
    /// Target: the first-harmonic flapping of a coordinate (a rotor's template coordinate: the
    /// tip-path plane's tilt), `NAME` for zero or `NAME=B1C,B1S` (rad); two equations.
    #[arg(long, allow_negative_numbers = true)]
    pub flapping: Vec<Flapping>,
    /// Target: the mean reaction of a held coordinate, `COORDINATE=VALUE` (N or N m), repeatable
    /// (`--load phi_h=0 --load theta_h=0`: zero hub moments).
    #[arg(long, allow_negative_numbers = true)]
    pub load: Vec<Load>,
    /// Target (free flight, with `--drag` and `--tilt`): the weight the rotor carries (N), balanced
    /// with the drag in the wind axes; two equations.
    #[arg(long, requires_all = ["drag", "tilt"], allow_negative_numbers = true)]
    pub weight: Option<f64>,
    /// The drag along the flight path (N) of a propulsive trim.
    #[arg(long, requires = "weight", allow_negative_numbers = true)]
    pub drag: Option<f64>,
    /// The parameter of the shaft's angle of attack (nose up, rad) of a propulsive trim, usually
    /// one of the controls (`alpha_s`).
    #[arg(long, requires = "weight")]
    pub tilt: Option<String>,
    /// `as-set` or `momentum` (the inflow parameter becomes one more unknown, balanced by momentum
    /// theory).
    #[arg(long, default_value_t)]
    pub inflow: Inflow,
    /// Output directory.
    #[arg(long, default_value = "out/trim")]
    pub out: PathBuf,
}

/// Runs `blade trim`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let mut targets = Vec::new();
    targets.extend(args.thrust.map(Target::Thrust));
    targets.extend(args.thrust_coefficient.map(Target::ThrustCoefficient));
    targets.extend(args.flapping.iter().map(|f| Target::Flapping { coordinate: f.0.clone(), cos: f.1, sin: f.2 }));
    targets.extend(args.load.iter().map(|l| Target::Load { coordinate: l.0.clone(), value: l.1 }));
    if let (Some(weight), Some(drag), Some(tilt)) = (args.weight, args.drag, &args.tilt) {
        targets.push(Target::Propulsive { weight, drag, tilt: tilt.clone() });
    }
    let request = TrimRequest { model: args.model.spec(TrimRequest::DEFAULT_MODEL), controls: args.controls.clone(), targets, inflow: args.inflow };
    let validated = request.validate(registry)?;
    let out = OutputDir::open(&args.out, &command_line()).map_err(runtime)?;
    let t = validated.run(Some(crate::interrupt::install())).map_err(|e| analysis(e, &args.out))?;
    let info = blade_core::Model::info(validated.model());
    write_trim(&t, info, out.path()).map_err(runtime)?;
    let loads = if t.loads.is_some() { ", loads.csv, loads_harmonics.csv, loads.json, hub_forces.png/.svg, hub_moments.png/.svg" } else { "" };
    warn(&format!("wrote {}/trim.json{loads}", args.out.display()));
    Ok(trim_text(&t, info))
}

