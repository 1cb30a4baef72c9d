//! `blade linearise`: the state-space model `A`, `B`, `C`, `D` at the equilibrium, as JSON or NumPy
//! `.npz` (conventions in `blade::modal::state_space`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::anyhow;
use blade::modal::report::{state_space_json, state_space_npz};
use blade::request::{LineariseRequest, Request};
use blade_core::Registry;

use super::ModelArgs;
use crate::error::{input, runtime, CliError};
use crate::stdio::warn;

/// Arguments of `blade linearise`.
#[derive(clap::Args)]
pub struct Args {
    /// The model.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Write the model here; the format follows the extension: `.json` or `.npz` (NumPy). Repeat it for
    /// both. `-` writes the JSON to standard output.
    #[arg(long, required = true)]
    pub out: Vec<PathBuf>,
}

/// The format of an `--out` path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Json,
    Npz,
}

fn format_of(path: &Path) -> Result<Format, CliError> {
    if path.as_os_str() == "-" {
        return Ok(Format::Json);
    }
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("json") => Ok(Format::Json),
        Some("npz") => Ok(Format::Npz),
        other => Err(input(anyhow!(
            "--out `{}`: {}; write `.json` or `.npz` (for MATLAB, `scipy.io.savemat` converts the .npz arrays)",
            path.display(),
            other.map_or_else(|| "no extension".to_owned(), |e| format!("unknown format `.{e}`"))
        ))),
    }
}

/// Runs `blade linearise`.
pub fn run(args: Args, registry: &Registry) -> Result<String, CliError> {
    let linearise = LineariseRequest { model: args.model.spec(LineariseRequest::DEFAULT_MODEL) }.validate(registry)?;
    let formats = args.out.iter().map(|p| format_of(p)).collect::<Result<Vec<_>, _>>()?;
    // Each output once: two documents on one standard output (`-`, `/dev/stdout`) would not read.
    let stdout = |p: &Path| p.as_os_str() == "-" || p == Path::new("/dev/stdout") || p == Path::new("/dev/fd/1");
    for (i, p) in args.out.iter().enumerate() {
        if args.out[..i].iter().any(|q| q == p || (stdout(q) && stdout(p))) {
            let what = if stdout(p) { "standard output".to_owned() } else { format!("`{}`", p.display()) };
            return Err(input(anyhow!("--out: {what} is given twice; give each output once")));
        }
    }
    let ss = linearise.run().map_err(runtime)?;
    let model = linearise.model();
    let mut stdout = String::new();
    for (path, format) in args.out.iter().zip(formats) {
        let bytes = match format {
            Format::Json => (serde_json::to_string_pretty(&state_space_json(&ss, model)).map_err(runtime)? + "\n").into_bytes(),
            Format::Npz => state_space_npz(&ss, model).map_err(|e| runtime(anyhow!("--out `{}`: {e}", path.display())))?,
        };
        stdout.push_str(&super::write_file_output(path, &bytes, "--out")?);
    }
    let info = model.info();
    let q: Vec<String> = info.coordinates.iter().zip(&ss.equilibrium).map(|(c, q)| format!("{} = {q:.6e} {}", c.name, c.unit)).collect();
    let summary = format!("{}: state-space model at the equilibrium ({}): {} states, {} inputs, {} outputs", info.name, q.join(", "), ss.states.len(), ss.inputs.len(), ss.outputs.len());
    if !stdout.is_empty() {
        // The JSON goes to standard output, the summary to standard error.
        warn(&summary);
        return Ok(stdout);
    }
    let mut s = summary + "\n";
    for p in &args.out {
        let _ = writeln!(s, "  wrote {}", p.display());
    }
    Ok(s)
}
