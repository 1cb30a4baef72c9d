//! Every input and usage error of the runs (issue: bad input and faults), table-driven:
//! the exit code, a message that names the place (argument, file:line:column,
//! field), no panic, and an output directory left exactly as it was.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn blade() -> Command {
    Command::new(env!("CARGO_BIN_EXE_blade"))
}

/// A fresh directory under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("blade-errors-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file under `dir` (relative path) with its contents; directories as `None`.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Option<Vec<u8>>>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            if p.is_dir() {
                out.insert(rel, None);
                walk(root, &p, out);
            } else {
                out.insert(rel, Some(std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

struct Case {
    /// Arguments (the output directory is appended as `--out DIR` when `out` is set).
    args: Vec<String>,
    /// Expected exit code.
    code: i32,
    /// Texts the message must contain (the place and the problem).
    needles: Vec<String>,
    out: bool,
}

fn case(args: &[&str], code: i32, needles: &[&str]) -> Case {
    Case { args: args.iter().map(|s| s.to_string()).collect(), code, needles: needles.iter().map(|s| s.to_string()).collect(), out: true }
}

#[test]
fn every_run_error_exits_with_its_code_names_the_place_and_changes_no_file() {
    let base = temp_dir("table");
    let file = |name: &str, text: &str| {
        let p = base.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let malformed = file("malformed.toml", "model = \"lag_flap\"\n[time\nend = 3\n");
    let unknown_field = file("unknown_field.toml", "[time]\nende = 3\n");
    let wrong_type = file("wrong_type.toml", "[time]\nend = \"soon\"\n");
    let wrong_type_samples = file("wrong_type_samples.toml", "[time]\nsamples = 2.5\n");
    let unknown_model = file("unknown_model.toml", "model = \"lag_flop\"\n");
    let unknown_param = file("unknown_param.toml", "[parameters]\ngama = \"10 deg\"\n");
    let bad_unit = file("bad_unit.toml", "[parameters]\ngamma = \"10 kg\"\n");
    let not_number = file("not_number.toml", "[parameters]\nkb = \"stiff\"\n");
    let t_end = file("t_end.toml", "[time]\nstart = 2\nend = 1\n");
    let samples = file("samples.toml", "[time]\nsamples = 1\n");
    let rtol = file("rtol.toml", "[solver]\nrtol = -1e-3\n");
    let atol = file("atol.toml", "[solver]\natol = 0\n");
    let coords = file("coords.toml", "[initial]\nq = [0.1, 0.2, 0.3]\n");
    let coordinate = file("coordinate.toml", "[[excitation]]\ncoordinate = \"zetta\"\n");
    let plots = file("plots.toml", "[outputs]\nplots = [\"gif\"]\n");
    let method = file("method.toml", "[solver]\nmethod = \"euler\"\n");
    let states3 = file("states3.json", "[{\"t\": 0, \"q\": [0.1, 0.2, 0.3], \"qdot\": [0, 0]}]");
    let states_bad = file("states_bad.json", "[{\"t\": 0, \"q\": [0.1, 0.2],\n \"qdot\": [0, 0], \"x\": 1}]");
    let missing = base.join("no_such_case.toml").display().to_string();
    // An output directory that cannot be created, even by root: its parent is a file.
    let blocker = file("blocker", "a file, not a directory\n");
    let unwritable = format!("{blocker}/out");

    let cases = vec![
        // --set: unknown model or parameter (with the nearest name), not a number, wrong unit.
        case(&["simulate", "--model", "lag_flop"], 2, &["unknown model `lag_flop`", "did you mean `lag_flap`"]),
        case(&["simulate", "--set", "gama=1"], 2, &["no parameter `gama`", "did you mean `gamma`"]),
        case(&["simulate", "--set", "kb"], 2, &["`kb` is not an override"]),
        case(&["simulate", "--set", "kb=stiff"], 2, &["parameter `kb`", "`stiff` is not a number"]),
        case(&["simulate", "--set", "gamma=3kg"], 2, &["parameter `gamma`", "unit `kg`", "use `rad` or `deg`"]),
        case(&["simulate", "--set", "Omega=1e308Hz"], 2, &["parameter `Omega`", "not a finite number"]),
        // Time grid, samples, tolerances, method, plots.
        case(&["simulate", "--t-end", "0"], 2, &["--t-end", "after the start"]),
        case(&["simulate", "--t-end=-1"], 2, &["--t-end", "got -1"]),
        case(&["simulate", "--samples", "1"], 2, &["--samples", "between 2 and", "got 1"]),
        case(&["simulate", "--samples", "100000000000"], 2, &["--samples", "between 2 and"]),
        case(&["simulate", "--rtol=-1e-3"], 2, &["--rtol", "positive finite"]),
        case(&["simulate", "--atol=-1"], 2, &["--atol", "positive finite"]),
        case(&["simulate", "--rtol", "1e-20"], 2, &["--rtol", "at least"]),
        case(&["simulate", "--rtol", "fast"], 2, &["--rtol", "fast"]),
        case(&["simulate", "--method", "rk4"], 2, &["--method", "`rk4`"]),
        case(&["simulate", "--plots", "gif"], 2, &["--plots", "`gif`"]),
        case(&["simulate", "--model", "hinged_flap_arm"], 2, &["excitation", "not forcible"]),
        // Case files: unreadable, malformed TOML, unknown field, wrong types, and every check.
        case(&["simulate", "--case", &missing], 2, &[&missing, "cannot read"]),
        case(&["simulate", "--case", &malformed], 2, &[&format!("{malformed}:2:")]),
        case(&["simulate", "--case", &unknown_field], 2, &[&format!("{unknown_field}:2:1"), "ende"]),
        case(&["simulate", "--case", &wrong_type], 2, &[&format!("{wrong_type}:2:7"), "string"]),
        case(&["simulate", "--case", &wrong_type_samples], 2, &[&format!("{wrong_type_samples}:2:11"), "float"]),
        case(&["simulate", "--case", &unknown_model], 2, &[&format!("{unknown_model}:1:9: field `model`"), "did you mean `lag_flap`"]),
        case(&["simulate", "--case", &unknown_param], 2, &[&format!("{unknown_param}:2:8: field `parameters.gama`"), "did you mean `gamma`"]),
        case(&["simulate", "--case", &bad_unit], 2, &[&format!("{bad_unit}:2:9: field `parameters.gamma`"), "unit `kg`"]),
        case(&["simulate", "--case", &not_number], 2, &[&format!("{not_number}:2:6: field `parameters.kb`"), "not a number"]),
        case(&["simulate", "--case", &t_end], 2, &[&format!("{t_end}:3:7: field `time.end`"), "greater than time.start"]),
        case(&["simulate", "--case", &samples], 2, &[&format!("{samples}:2:11: field `time.samples`"), "at least 2"]),
        case(&["simulate", "--case", &rtol], 2, &[&format!("{rtol}:2:8: field `solver.rtol`"), "positive finite"]),
        case(&["simulate", "--case", &atol], 2, &[&format!("{atol}:2:8: field `solver.atol`"), "positive finite"]),
        case(&["simulate", "--case", &coords], 2, &[&format!("{coords}:2:5: field `initial.q`"), "2 coordinates (zeta, beta), got 3"]),
        case(&["simulate", "--case", &coordinate], 2, &[&format!("{coordinate}:2:14: field `excitation[0].coordinate`"), "did you mean `zeta`"]),
        case(&["simulate", "--case", &plots], 2, &[&format!("{plots}:2:9: field `outputs.plots`"), "`gif`"]),
        case(&["simulate", "--case", &method], 2, &[&format!("{method}:2:10: field `solver.method`"), "`euler`"]),
        // Sweeps: no values, bad values, unknown parameter.
        case(&["sweep", "--param", "gamma", "--values="], 2, &["--values", "no values"]),
        case(&["sweep", "--param", "gamma", "--values=1,x"], 2, &["--values", "`x` is not a number"]),
        case(&["sweep", "--param", "gama", "--values=1"], 2, &["--param", "did you mean `gamma`"]),
        case(&["sweep", "--param", "gamma", "--values=1", "--rtol=-1"], 2, &["--rtol"]),
        // Usage errors from the argument parser.
        case(&["simulate", "--frobnicate"], 2, &["--frobnicate"]),
        case(&["paper", "--resume", "--no-runs"], 2, &["--resume", "--no-runs"]),
        // States files: wrong number of coordinates, malformed.
        Case { out: false, ..case(&["rhs", "--model", "lag_flap", "--states", &states3], 2, &[&format!("{states3}: state [0], field `q`"), "2 coordinates (zeta, beta), got 3 values"]) },
        Case { out: false, ..case(&["rhs", "--model", "lag_flap", "--states", &states_bad], 2, &[&format!("{states_bad}:2:"), "unknown field `x`"]) },
        // An output directory that cannot be created: an I/O failure, exit 1, before any run.
        Case { out: false, ..case(&["simulate", "--out", &unwritable], 1, &[&format!("cannot create output directory `{unwritable}`"), "not a directory"]) },
        Case { out: false, ..case(&["sweep", "--param", "gamma", "--values=0,1", "--out", &unwritable], 1, &["cannot create output directory"]) },
        Case { out: false, ..case(&["paper", "--quick", "--out", &unwritable], 1, &["cannot create output directory"]) },
        Case { out: false, ..case(&["simulate", "--out", &blocker], 1, &[&format!("`{blocker}`"), "not a directory"]) },
    ];

    // An output directory with earlier results that must survive untouched.
    let out = base.join("out");
    std::fs::create_dir_all(out.join("earlier")).unwrap();
    std::fs::write(out.join("earlier/summary.json"), "{}\n").unwrap();
    std::fs::write(out.join("timeseries.csv"), "t [s]\n0\n").unwrap();
    let before_out = snapshot(&out);
    let before_base = snapshot(&base);

    let mut failures = Vec::new();
    for c in &cases {
        let mut cmd = blade();
        cmd.args(&c.args);
        if c.out {
            cmd.arg("--out").arg(&out);
        }
        let o = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let mut problems = Vec::new();
        if o.status.code() != Some(c.code) {
            problems.push(format!("exit code {:?}, expected {}", o.status.code(), c.code));
        }
        if !err.starts_with("error:") {
            problems.push("stderr does not start with `error:`".into());
        }
        if err.contains("panicked") || err.contains("RUST_BACKTRACE") {
            problems.push("panic".into());
        }
        let first_line = err.lines().next().unwrap_or("");
        let parts: Vec<&str> = first_line.split(": ").collect();
        if parts.windows(2).any(|w| w[0] == w[1]) {
            problems.push("a part of the message is repeated".into());
        }
        for n in &c.needles {
            if !err.contains(n.as_str()) {
                problems.push(format!("`{n}` missing"));
            }
        }
        if snapshot(&out) != before_out {
            problems.push("the output directory changed".into());
        }
        if snapshot(&base) != before_base {
            problems.push("a file next to the output directory changed".into());
        }
        if !problems.is_empty() {
            failures.push(format!("{:?}: {}\n  stderr: {err}", c.args, problems.join("; ")));
        }
    }
    assert!(failures.is_empty(), "{} of {} cases failed:\n{}", failures.len(), cases.len(), failures.join("\n"));
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn linearise_writes_json_and_npz_and_refuses_bad_outputs() {
    let dir = std::env::temp_dir().join(format!("blade-linearise-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (json, npz) = (dir.join("lf.json"), dir.join("lf.npz"));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_blade")).args(["linearise", "--model", "lag_flap", "--set", "gamma=20deg", "--out"]).arg(&json).arg("--out").arg(&npz).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("4 states, 2 inputs, 4 outputs"), "{}", String::from_utf8_lossy(&o.stdout));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["A"].as_array().unwrap().len(), 4);
    assert_eq!(v["B"][2].as_array().unwrap().len(), 2);
    assert_eq!(v["states"][3]["name"], "beta_dot");
    assert_eq!(v["inputs"][0]["unit"], "N m");
    let bytes = std::fs::read(&npz).unwrap();
    assert_eq!(&bytes[..2], b"PK");
    for name in ["A.npy", "B.npy", "C.npy", "D.npy", "q_equilibrium.npy", "states.npy"] {
        assert!(bytes.windows(name.len()).any(|w| w == name.as_bytes()), "{name} not in the archive");
    }
    // The same model twice gives the same bytes.
    let again = dir.join("again.npz");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_blade")).args(["linearise", "--model", "lag_flap", "--set", "gamma=20deg", "--out"]).arg(&again).output().unwrap();
    assert!(o.status.success());
    assert_eq!(std::fs::read(&again).unwrap(), bytes);
    // To standard output.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_blade")).args(["linearise", "--model", "flap_flap", "--out", "-"]).output().unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "flap_flap");
    // Bad input: exit 2, a message naming the argument, nothing written.
    for (args, fragment) in [
        (vec!["--model", "lag_flap", "--out", "x.mat"], "unknown format `.mat`"),
        (vec!["--model", "lag_flp", "--out", "x.json"], "lag_flap"),
        (vec!["--model", "ground_resonance_hammond", "--out", "x.json"], "blade stability"),
        (vec!["--model", "lag_flap", "--set", "gama=1", "--out", "x.json"], "gamma"),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_blade")).arg("linearise").args(&args).current_dir(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(fragment), "{args:?}: `{fragment}` not in {err}");
        assert!(!dir.join("x.json").exists() && !dir.join("x.mat").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
