//! `blade rhs`: M, F and q'' at given states, for cross-checking the equations
//! against another tool.
//!
//! Input: a JSON array of states `{ "t": s, "q": [rad], "qdot": [rad/s], "Q": [N m] }`
//! (`Q` optional, zero by default). Output (stdout or `--out`): JSON with the
//! model name, the parameter values used, and per state `M` (rows), `F` and
//! `qddot`.

use std::path::PathBuf;

use anyhow::{anyhow, Context};
use serde::{Deserialize, Serialize};

use blade_core::Registry;

use blade::request::{ModelSpec, Setting};

use crate::error::{input, runtime, CliError};

/// Arguments of `blade rhs`.
#[derive(clap::Args)]
pub struct Args {
    /// Model name (see `blade models`).
    #[arg(long)]
    pub model: String,
    /// Parameter override `name=value[unit]`, repeatable (`--set kb=2900 --set gamma=-45deg`).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<Setting>,
    /// JSON file with a list of states.
    #[arg(long)]
    pub states: PathBuf,
    /// Write the JSON here instead of stdout: a regular file is replaced atomically;
    /// `-`, `/dev/stdout`, a device or a FIFO is written through.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// One input state.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Coordinates, rad.
    pub q: Vec<f64>,
    /// Rates, rad/s.
    pub qdot: Vec<f64>,
    /// External generalised force, N m.
    #[serde(default, rename = "Q")]
    pub force: Option<Vec<f64>>,
}

/// One evaluated state.
#[derive(Debug, Serialize)]
pub struct Evaluation {
    t: f64,
    q: Vec<f64>,
    qdot: Vec<f64>,
    #[serde(rename = "Q")]
    force: Vec<f64>,
    /// Mass matrix, rows (kg m^2).
    #[serde(rename = "M")]
    mass: Vec<Vec<f64>>,
    /// Generalised forces without Q (N m).
    #[serde(rename = "F")]
    forces: Vec<f64>,
    /// Accelerations (rad/s^2).
    qddot: Vec<f64>,
}

#[derive(Serialize)]
struct Output {
    model: &'static str,
    parameters: serde_json::Map<String, serde_json::Value>,
    results: Vec<Evaluation>,
}

/// Runs `blade rhs`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let model = ModelSpec { name: args.model.clone(), set: args.set.clone(), blade: None, hold: Vec::new() }.build(registry)?;
    let path = args.states.display().to_string();
    let text = std::fs::read_to_string(&args.states).with_context(|| format!("cannot read states file `{path}`")).map_err(input)?;
    let states: Vec<State> = serde_json::from_str(&text)
        .map_err(|e| anyhow!("{path}:{}:{}: {e}", e.line(), e.column()))
        .context("expected a JSON array of {\"t\", \"q\", \"qdot\", \"Q\" (optional)}")
        .map_err(input)?;
    let info = model.info();
    let n = info.dof();
    let mut results = Vec::with_capacity(states.len());
    for (k, s) in states.into_iter().enumerate() {
        let force = s.force.unwrap_or_else(|| vec![0.0; n]);
        for (field, v) in [("q", &s.q), ("qdot", &s.qdot), ("Q", &force)] {
            if v.len() != n {
                return Err(input(anyhow!(
                    "{path}: state [{k}], field `{field}`: model `{}` has {n} coordinates ({}), got {} values",
                    info.name,
                    info.coordinates.iter().map(|c| c.name).collect::<Vec<_>>().join(", "),
                    v.len()
                )));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(input(anyhow!("{path}: state [{k}], field `{field}`[{i}] is not finite")));
            }
        }
        if !s.t.is_finite() {
            return Err(input(anyhow!("{path}: state [{k}], field `t` is not finite")));
        }
        let mut m = vec![0.0; n * n];
        let mut f = vec![0.0; n];
        let mut qdd = vec![0.0; n];
        model.mass_matrix(s.t, &s.q, &mut m);
        model.forces(s.t, &s.q, &s.qdot, &mut f);
        model.acceleration(s.t, &s.q, &s.qdot, &force, &mut qdd).map_err(|e| runtime(anyhow!("state [{k}]: {e}")))?;
        let rows = (0..n).map(|i| (0..n).map(|j| m[i + n * j]).collect()).collect();
        results.push(Evaluation { t: s.t, q: s.q, qdot: s.qdot, force, mass: rows, forces: f, qddot: qdd });
    }
    let values = model.params();
    let parameters = info.parameters.iter().zip(values).map(|(p, v)| (p.name.to_owned(), serde_json::json!(v))).collect();
    let output = Output { model: info.name, parameters, results };
    let text = serde_json::to_string_pretty(&output).map_err(runtime)? + "\n";
    match &args.out {
        Some(out) => super::write_file_output(out, text.as_bytes(), "--out"),
        None => Ok(text),
    }
}
