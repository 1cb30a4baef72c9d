//! `blade chain`: writes the model description of a discretised blade (a tree
//! of rigid segments and hinge groups, or a rotor of such blades) from its
//! properties; the discretiser is the crate `blade-discretise`.
//!
//! The properties come from a blade file (`--blade`) and/or the flags, which
//! override the file. Numbers may carry units (`--rotor-speed "300 rpm"`).
//! The output is written atomically and never over an existing file unless
//! `--force` is given.

use std::path::PathBuf;

use anyhow::anyhow;

use crate::error::{input, CliError};
use blade_discretise::{self as discretise, BladeFile, BladeInputs, HingePattern, Origin, PropertyError, Root};

/// Arguments of `blade chain`.
#[derive(clap::Args)]
pub struct Args {
    /// Blade file (TOML) with the blade's properties; the flags below override it.
    #[arg(long, value_name = "FILE")]
    pub blade: Option<PathBuf>,
    /// Model name (default: the blade file's `name`, else the output file's name).
    #[arg(long)]
    pub name: Option<String>,
    /// Number of equal segments (rigid links), >= 1.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub segments: Option<String>,
    /// Every segment split in K (the finer model of a Richardson pair: 2).
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    pub refine: Option<String>,
    /// Hinges at each joint: `flap` (default), `lag`, `lag-flap`, `lag-flap-pitch` or `lag-flap-pitch-axial`.
    #[arg(long, value_name = "PATTERN")]
    pub hinges: Option<String>,
    /// Root: `clamped` (default) or `hinged`.
    #[arg(long, value_name = "ROOT")]
    pub root: Option<String>,
    /// Blade length from the first hinge to the tip (m).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub length: Option<String>,
    /// Rotor axis to the first hinge (m; default 0).
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub hub_radius: Option<String>,
    /// Mass per unit length (kg/m), uniform.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub mass_per_length: Option<String>,
    /// Flapwise bending stiffness EI (N m^2), uniform.
    #[arg(long, value_name = "EI", allow_negative_numbers = true)]
    pub flap_stiffness: Option<String>,
    /// Lagwise bending stiffness EI (N m^2), uniform.
    #[arg(long, value_name = "EI", allow_negative_numbers = true)]
    pub lag_stiffness: Option<String>,
    /// Torsional stiffness GJ (N m^2), uniform (pitch hinges).
    #[arg(long, value_name = "GJ", allow_negative_numbers = true)]
    pub torsional_stiffness: Option<String>,
    /// Pitch (polar) inertia per length (kg m), uniform (pitch hinges).
    #[arg(long, value_name = "IP", allow_negative_numbers = true)]
    pub pitch_inertia: Option<String>,
    /// Rotor speed (rad/s; or `rpm`, `Hz`).
    #[arg(long, value_name = "OMEGA", allow_negative_numbers = true)]
    pub rotor_speed: Option<String>,
    /// Gravitational acceleration along -z (m/s^2; default 0).
    #[arg(long, value_name = "G", allow_negative_numbers = true)]
    pub gravity: Option<String>,
    /// Torsional damper at every joint (N m s/rad; default 0).
    #[arg(long, value_name = "C", allow_negative_numbers = true)]
    pub joint_damping: Option<String>,
    /// Spring of the root hinge of a hinged root (N m/rad; default 0).
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    pub root_spring: Option<String>,
    /// The description to write (normally `blade-models/models/NAME.toml`).
    #[arg(long, value_name = "PATH")]
    pub out: PathBuf,
    /// Replace PATH if it exists.
    #[arg(long)]
    pub force: bool,
}

/// The flags, in the order they are echoed in the header: (field, flag, value).
fn given(args: &Args) -> Vec<(&'static str, &'static str, &str)> {
    let all = [
        ("name", "--name", &args.name),
        ("segments", "--segments", &args.segments),
        ("refine", "--refine", &args.refine),
        ("hinges", "--hinges", &args.hinges),
        ("root", "--root", &args.root),
        ("length", "--length", &args.length),
        ("hub_radius", "--hub-radius", &args.hub_radius),
        ("mass_per_length", "--mass-per-length", &args.mass_per_length),
        ("flap_stiffness", "--flap-stiffness", &args.flap_stiffness),
        ("lag_stiffness", "--lag-stiffness", &args.lag_stiffness),
        ("torsional_stiffness", "--torsional-stiffness", &args.torsional_stiffness),
        ("pitch_inertia", "--pitch-inertia", &args.pitch_inertia),
        ("rotor_speed", "--rotor-speed", &args.rotor_speed),
        ("gravity", "--gravity", &args.gravity),
        ("joint_damping", "--joint-damping", &args.joint_damping),
        ("root_spring", "--root-spring", &args.root_spring),
    ];
    all.into_iter().filter_map(|(field, flag, v)| v.as_deref().map(|v| (field, flag, v))).collect()
}

/// The flag that sets a blade-file field.
fn flag_of(field: &str) -> Option<&'static str> {
    Some(match field {
        "name" => "--name",
        "segments" => "--segments",
        "refine" => "--refine",
        "hinges" => "--hinges",
        "root" => "--root",
        "length" => "--length",
        "hub_radius" => "--hub-radius",
        "mass_per_length" => "--mass-per-length",
        "flap_stiffness" => "--flap-stiffness",
        "lag_stiffness" => "--lag-stiffness",
        "torsional_stiffness" => "--torsional-stiffness",
        "pitch_inertia" => "--pitch-inertia",
        "rotor_speed" => "--rotor-speed",
        "gravity" => "--gravity",
        "joint_damping" => "--joint-damping",
        "root_spring" => "--root-spring",
        _ => return None,
    })
}

/// The command-line overrides as blade inputs.
fn flag_inputs(args: &Args) -> Result<BladeInputs, CliError> {
    let mut inputs = BladeInputs::default();
    for (field, flag, text) in given(args) {
        let bad = |m: String| input(anyhow!("argument `{flag}`: {m}"));
        match field {
            "name" => {
                discretise::check_model_name(text).map_err(bad)?;
                inputs.name = Some(text.to_owned());
            }
            "segments" => {
                let n: i64 = text.trim().parse().map_err(|_| bad(format!("`{text}` is not a whole number of segments")))?;
                inputs.segments = Some(n);
            }
            "refine" => {
                let n: i64 = text.trim().parse().map_err(|_| bad(format!("`{text}` is not a whole number")))?;
                inputs.refine = Some(n);
            }
            "hinges" => inputs.hinges = Some(HingePattern::parse(text.trim()).map_err(bad)?),
            "root" => inputs.root = Some(Root::parse(text.trim()).map_err(bad)?),
            _ => {
                let v = blade_schema::units::parse_value(text, discretise::unit_of(field)).map_err(|e| bad(e.to_string()))?;
                if let Some(f) = discretise::Field::named(field) {
                    inputs.set_uniform(f, Some(v));
                    continue;
                }
                let slot = match field {
                    "length" => &mut inputs.length,
                    "hub_radius" => &mut inputs.hub_radius,
                    "rotor_speed" => &mut inputs.rotor_speed,
                    "gravity" => &mut inputs.gravity,
                    "joint_damping" => &mut inputs.joint_damping,
                    _ => &mut inputs.root_spring,
                };
                *slot = Some(v);
            }
        }
    }
    Ok(inputs)
}

use super::{shell_word, write_file_output};

/// Runs `blade chain`.
pub fn run(args: Args) -> Result<String, CliError> {
    let flags = flag_inputs(&args)?;
    let file = match &args.blade {
        Some(path) => {
            let shown = path.display().to_string();
            let text = std::fs::read_to_string(path).map_err(|e| input(anyhow!("cannot read blade file `{shown}`: {e}")))?;
            let dir = path.parent().map(std::path::Path::to_path_buf).unwrap_or_default();
            Some(discretise::parse_blade_file(&text, &shown, &dir).map_err(input)?)
        }
        None => None,
    };
    let mut inputs = file.as_ref().map(|f| f.inputs.clone()).unwrap_or_default();
    inputs.overlay(&flags);

    let stem = args.out.file_stem().and_then(|s| s.to_str()).map(str::to_owned);
    let from_out = inputs.name.is_none();
    if from_out {
        let stem = stem.clone().ok_or_else(|| input(anyhow!("argument `--out`: `{}` has no file name to take the model name from; give --name", args.out.display())))?;
        discretise::check_model_name(&stem).map_err(|m| input(anyhow!("argument `--out`: the model name is taken from the file name: {m}; give --name or rename the file")))?;
    }
    let props = inputs.resolve(stem.as_deref()).map_err(|e| locate(&e, &args, file.as_ref()))?;
    let chain = discretise::discretise(&props).map_err(|e| locate(&e, &args, file.as_ref()))?;

    let target = blade::output::file_output(&args.out).map_err(|e| input(anyhow!("argument `--out`: {e}")))?;
    let replaces = matches!(target, blade::output::FileOutput::Replace(_)) && (args.out.exists() || args.out.is_symlink());
    if !args.force && replaces {
        return Err(input(anyhow!("`{}` exists; pass --force to replace it", args.out.display())));
    }

    let flags_text: Vec<String> = given(&args).iter().map(|(_, flag, v)| format!("{flag} {}", shell_word(v))).collect();
    let inputs_text = match (&args.blade, flags_text.is_empty()) {
        (Some(p), true) => format!("the blade file `{}`", p.display()),
        (Some(p), false) => format!("the blade file `{}` with {}", p.display(), flags_text.join(" ")),
        (None, _) => format!("the command line: {}", flags_text.join(" ")),
    };
    let mut regenerate = vec!["blade chain".to_owned()];
    if let Some(p) = &args.blade {
        regenerate.push(format!("--blade {}", shell_word(&p.display().to_string())));
    }
    regenerate.extend(flags_text.iter().cloned());
    regenerate.push(format!("--out blade-models/models/{}.toml --force", props.name));
    let origin = Origin { inputs: inputs_text, regenerate: regenerate.join(" ") };
    let text = discretise::render(&props, &chain, &origin);

    let mut out = write_file_output(&args.out, text.as_bytes(), "--out")?;
    if !out.is_empty() {
        // The description itself goes to standard output; the report to standard error.
        crate::stdio::warn(&report(&args, &props, &chain, stem.as_deref()));
        return Ok(std::mem::take(&mut out));
    }
    Ok(report(&args, &props, &chain, stem.as_deref()))
}

fn report(args: &Args, props: &discretise::BladeProperties, chain: &discretise::Discretisation, stem: Option<&str>) -> String {
    use std::fmt::Write as _;
    if stem != Some(props.name.as_str()) {
        crate::stdio::warn(&format!(
            "warning: the model is named `{}` but the file is `{}`; `cargo xtask derive` needs blade-models/models/{}.toml",
            props.name,
            args.out.display(),
            props.name
        ));
    }
    let coords: Vec<&str> = chain.coordinates().map(|d| d.coordinate.as_str()).collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "wrote {}: model `{}`, {} segments, {} joints, {} root, {} coordinates ({}), total mass {} kg",
        args.out.display(),
        props.name,
        chain.segments.len(),
        props.hinges.name(),
        if props.root_hinges.is_empty() { props.root.name().to_owned() } else { format!("{}-hinge", props.root_hinges.len()) },
        coords.len(),
        abbreviate(&coords),
        blade_schema::Num(format!("{:.9e}", chain.total_mass()).parse::<f64>().unwrap_or(f64::NAN)),
    );
    let _ = writeln!(s, "next: cargo xtask derive --model {}", props.name);
    s
}

fn abbreviate(coords: &[&str]) -> String {
    if coords.len() <= 4 {
        coords.join(", ")
    } else {
        format!("{}, {}, ..., {}", coords[0], coords[1], coords[coords.len() - 1])
    }
}

/// Names where a property error comes from: the flag, the blade file's field
/// (file:line:column), or the missing value with both ways to give it.
fn locate(e: &PropertyError, args: &Args, file: Option<&BladeFile>) -> CliError {
    let key = e.key();
    let flag = flag_of(key);
    let from_flag = flag.is_some_and(|f| given(args).iter().any(|(_, g, _)| *g == f));
    if from_flag && !e.field.contains('[') {
        return input(anyhow!("argument `{}`: {}", flag.unwrap_or_default(), e.message));
    }
    if let Some(f) = file.filter(|f| f.has(&e.field) && !e.missing) {
        return input(f.locate(e));
    }
    if e.missing {
        let how = match (flag, &args.blade) {
            (Some(flag), Some(p)) => format!("give {flag} or `{key}` in `{}`", p.display()),
            (Some(flag), None) => format!("give {flag} (or a blade file with `{key}`, --blade FILE)"),
            (None, _) => format!("give `{key}` in the blade file"),
        };
        return input(anyhow!("{}; {how}", e.message));
    }
    match file {
        Some(f) => input(f.locate(e)),
        None => input(anyhow!("{e}")),
    }
}
