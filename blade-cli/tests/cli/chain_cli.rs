//! `blade chain` end to end: the written description (read back by the schema),
//! overwrite protection, input errors, and the shipped chains kept in sync with
//! the discretiser.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn blade() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_blade"));
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("blade-cli is in the workspace"));
    c
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("blade-chain-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str], out: &Path) -> Output {
    blade().arg("chain").args(args).arg("--out").arg(out).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn parse(path: &Path) -> toml::Value {
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const UNIFORM: [&str; 12] = ["--segments", "8", "--length", "2", "--mass-per-length", "3", "--flap-stiffness", "5", "--rotor-speed", "60 rpm", "--gravity", "9.81"];

/// The written description read back by the schema, with a value helper: an expression of the
/// description's parameters at their defaults.
struct Written {
    desc: blade_schema::Description,
    tree: blade_schema::Tree,
}

impl Written {
    fn read(path: &Path) -> Written {
        let desc = blade_schema::load(path).unwrap_or_else(|e| panic!("{e}"));
        let tree = desc.body.tree().expect("a tree");
        Written { desc, tree }
    }
    fn value(&self, a: &blade_schema::Ast) -> f64 {
        a.eval(&|n| self.desc.parameters.iter().find(|p| p.name == n).map(|p| p.default)).unwrap()
    }
    fn body(&self, name: &str) -> &blade_schema::TreeBody {
        self.tree.bodies.iter().find(|b| b.name == name).unwrap_or_else(|| panic!("no body `{name}`"))
    }
    fn spring(&self, joint: &str) -> f64 {
        let j = self.tree.joints.iter().find(|j| j.name == joint).unwrap_or_else(|| panic!("no joint `{joint}`"));
        match &j.spring {
            Some(blade_schema::JointSpring::Linear { stiffness, .. }) => self.value(stiffness),
            other => panic!("{joint}: {other:?}"),
        }
    }
}

#[test]
fn writes_a_parseable_description_from_flags() {
    let dir = temp("flags");
    let out = dir.join("blade_8.toml");
    let o = run(&UNIFORM, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("wrote") && stdout.contains("cargo xtask derive --model blade_8"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("# Written by `blade chain` from the command line: --segments 8 --length 2"), "{text}");
    let v = parse(&out);
    assert_eq!(v["model"]["name"].as_str(), Some("blade_8"));
    assert_eq!(v["model"]["discretisation"]["segments"].as_integer(), Some(8));
    let params: Vec<(&str, f64)> = v["parameters"].as_array().unwrap().iter().map(|p| (p["name"].as_str().unwrap(), p["default"].as_float().unwrap())).collect();
    let names: Vec<&str> = params.iter().map(|p| p.0).collect();
    assert_eq!(names, ["Omega", "L", "a", "m", "EI_flap", "g", "c_joint"]);
    assert!((params[0].1 - 2.0 * std::f64::consts::PI).abs() < 1e-12, "60 rpm in rad/s");
    assert_eq!((params[1].1, params[3].1, params[5].1), (2.0, 3.0, 9.81));
    // A uniform blade is written in its parameters: segments m L/8 at L/16, springs 8 EI/L (16 at the root).
    let bodies = v["bodies"].as_array().unwrap();
    let segments: Vec<&toml::Value> = bodies.iter().filter(|b| b["name"].as_str().unwrap().starts_with("seg_")).collect();
    assert_eq!(segments.len(), 8);
    for s in &segments {
        assert_eq!(s["mass"].as_str(), Some("m*L/8"));
        assert_eq!(s["com"][1].as_str(), Some("-L/16"));
        assert_eq!(s["inertia"][0].as_str(), Some("m*L^3/6144"));
    }
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints[0]["angle"].as_str(), Some("Omega*t"));
    for (j, joint) in joints[1..].iter().enumerate() {
        assert_eq!(joint["axis"].as_str(), Some("flap"));
        assert_eq!(joint["coordinate"].as_str().unwrap(), format!("beta_{}", j + 1));
        assert_eq!(joint["spring"]["stiffness"].as_str(), Some(if j == 0 { "16*EI_flap/L" } else { "8*EI_flap/L" }));
        assert_eq!(joint["offset"][1].as_str(), Some(if j == 0 { "-a" } else { "-L/8" }));
        assert_eq!(joint["damper"].as_str(), Some("c_joint"));
    }
    let w = Written::read(&out);
    assert_eq!(w.desc.coordinates.len(), 8);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tabulated_lag_flap_blade_file_with_hinged_root() {
    let dir = temp("table");
    let file = dir.join("tapered.toml");
    std::fs::write(
        &file,
        "name = \"tapered_lf\"\nsummary = \"Tapered test blade\"\nhub_radius = \"0.3 m\"\nrotor_speed = \"300 rpm\"\nlag_stiffness = 40.0\nsegments = 2\nhinges = \"lag-flap\"\nroot = \"hinged\"\nroot_spring = 7\n\n[[span]]\nr = 0.0\nmass_per_length = 2.0\nflap_stiffness = 4.0\n\n[[span]]\nr = 2.0\nmass_per_length = 1.0\nflap_stiffness = 2.0\n",
    )
    .unwrap();
    let out = dir.join("tapered_lf.toml");
    let o = blade().args(["chain", "--blade"]).arg(&file).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let w = Written::read(&out);
    let coords: Vec<&str> = w.desc.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(coords, ["zeta_1", "beta_1", "zeta_2", "beta_2"]);
    // Tabulated values are parameters of their own: m(r) = 2 - r/2, segment masses 1.75 and 1.25.
    assert!((w.value(&w.body("seg_1").mass) - 1.75).abs() < 1e-13 && (w.value(&w.body("seg_2").mass) - 1.25).abs() < 1e-13);
    // Centre of mass of [0, 1]: (1 - 1/6)/1.75 along -y.
    assert!((w.value(&w.body("seg_1").com[1]) + (1.0 - 1.0 / 6.0) / 1.75).abs() < 1e-13);
    // Interior flap spring: 1/int_{0.5}^{1.5} dr/(4 - r); lag spring 40/1.
    assert!((w.spring("j2_flap") - 1.0 / (3.5f64 / 2.5).ln()).abs() < 1e-10);
    assert!((w.spring("j2_lag") - 40.0).abs() < 1e-10);
    // The root hinges: the root spring 7 in series with the blade's first half segment.
    assert!((w.spring("j1_lag") - 1.0 / (1.0 / 7.0 + 0.5 / 40.0)).abs() < 1e-10, "{}", w.spring("j1_lag"));
    assert!((w.spring("j1_flap") - 1.0 / (1.0 / 7.0 + (4.0f64 / 3.5).ln())).abs() < 1e-10, "{}", w.spring("j1_flap"));
    // A flag overrides the table's column (uniform mass) and the name.
    let out2 = dir.join("override.toml");
    let o = blade().args(["chain", "--blade"]).arg(&file).args(["--mass-per-length", "3", "--name", "override"]).arg("--out").arg(&out2).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let w = Written::read(&out2);
    assert_eq!(w.desc.name, "override");
    assert!((w.value(&w.body("seg_1").mass) - 3.0).abs() < 1e-13 && (w.value(&w.body("seg_2").mass) - 3.0).abs() < 1e-13);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn refuses_to_overwrite_without_force() {
    let dir = temp("force");
    let out = dir.join("blade_8.toml");
    std::fs::write(&out, "keep me").unwrap();
    let o = run(&UNIFORM, &out);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("exists; pass --force"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me");
    let mut args = UNIFORM.to_vec();
    args.push("--force");
    let o = run(&args, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(parse(&out)["model"]["name"].as_str(), Some("blade_8"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_arguments_exit_2_name_the_argument_and_write_nothing() {
    let dir = temp("bad");
    let blade_file = dir.join("bad_blade.toml");
    std::fs::write(&blade_file, "length = 1.0\nmass_per_length = 1.0\nflap_stiffness = -1.0\nrotor_speed = 0\nsegments = 4\n").unwrap();
    let unsorted = dir.join("unsorted.toml");
    std::fs::write(&unsorted, "rotor_speed = 0\nsegments = 2\nflap_stiffness = 1\n[[span]]\nr = 0\nmass_per_length = 1\n[[span]]\nr = 2\nmass_per_length = 1\n[[span]]\nr = 1\nmass_per_length = 1\n").unwrap();
    let blade_arg = blade_file.display().to_string();
    let unsorted_arg = unsorted.display().to_string();
    let with = |flag: &str, value: &str| -> Vec<String> {
        let mut a: Vec<String> = UNIFORM.iter().map(|s| s.to_string()).collect();
        match a.iter().position(|x| x == flag) {
            Some(i) => a[i + 1] = value.to_owned(),
            None => a.extend([flag.to_owned(), value.to_owned()]),
        }
        a
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (with("--segments", "0"), "argument `--segments`"),
        (with("--segments", "four"), "argument `--segments`"),
        (with("--length", "-1"), "argument `--length`"),
        (with("--length", "0"), "argument `--length`"),
        (with("--length", "3 kg"), "argument `--length`: unit `kg`"),
        (with("--mass-per-length", "0"), "argument `--mass-per-length`"),
        (with("--flap-stiffness", "abc"), "argument `--flap-stiffness`"),
        (with("--hinges", "twist"), "argument `--hinges`: unknown hinge pattern `twist`"),
        (with("--hinges", "lag-flap"), "--lag-stiffness"),
        (with("--root", "free"), "argument `--root`"),
        (with("--joint-damping", "-2"), "argument `--joint-damping`"),
        (with("--name", "Bad-Name"), "argument `--name`"),
        (UNIFORM[2..].iter().map(|s| s.to_string()).collect(), "--segments"),
        (vec!["--blade".into(), blade_arg.clone()], "bad_blade.toml:3:18: field `flap_stiffness`: must be positive"),
        (vec!["--blade".into(), unsorted_arg], "unsorted.toml:11:5: field `span[2].r`: the table must be sorted"),
        (vec!["--blade".into(), dir.join("missing.toml").display().to_string()], "cannot read blade file"),
    ];
    for (k, (args, expected)) in cases.iter().enumerate() {
        let out = dir.join(format!("case_{k}.toml"));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args, &out);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(expected), "{args:?}: expected `{expected}` in: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{args:?} wrote a file");
    }
    // The flag overrides the bad value in the file.
    let out = dir.join("fixed.toml");
    let o = run(&["--blade", &blade_arg, "--flap-stiffness", "2"], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shipped_uniform_chains_are_reproduced_byte_for_byte() {
    let dir = temp("shipped");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("blade-cli is in the workspace");
    for n in [4, 8, 16] {
        let name = format!("uniform_flap_{n}");
        let out = dir.join(format!("{name}.toml"));
        let o = run(&["--blade", "blade-models/blades/unit_blade.toml", "--segments", &n.to_string(), "--hinges", "flap"], &out);
        assert!(o.status.success(), "{}", stderr(&o));
        let shipped = root.join(format!("blade-models/models/{name}.toml"));
        let expected = std::fs::read_to_string(&shipped).unwrap();
        let got = std::fs::read_to_string(&out).unwrap();
        assert!(
            got == expected,
            "{} is out of date with `blade chain`; regenerate it with\n  blade chain --blade blade-models/blades/unit_blade.toml --segments {n} --hinges flap --out blade-models/models/{name}.toml --force",
            shipped.display()
        );
    }
    // The coupled chains of the unit blade.
    for (name, extra) in [("uniform_lag_flap_16", "--segments 16 --hinges lag-flap"), ("uniform_lfp_20", "--segments 20 --hinges lag-flap-pitch --torsional-stiffness 0.25 --pitch-inertia 0.001")] {
        let out = dir.join(format!("{name}.toml"));
        let mut args = vec!["--blade", "blade-models/blades/unit_blade.toml"];
        args.extend(extra.split(' '));
        let o = run(&args, &out);
        assert!(o.status.success(), "{}", stderr(&o));
        let expected = std::fs::read_to_string(root.join(format!("blade-models/models/{name}.toml"))).unwrap();
        assert!(
            std::fs::read_to_string(&out).unwrap() == expected,
            "blade-models/models/{name}.toml is out of date with `blade chain`; regenerate it with\n  blade chain --blade blade-models/blades/unit_blade.toml {extra} --out blade-models/models/{name}.toml --force"
        );
    }
    // The tabulated blade.
    let out = dir.join("tapered_flap_8.toml");
    let o = run(&["--blade", "blade-models/blades/tapered_blade.toml"], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let expected = std::fs::read_to_string(root.join("blade-models/models/tapered_flap_8.toml")).unwrap();
    assert!(
        std::fs::read_to_string(&out).unwrap() == expected,
        "blade-models/models/tapered_flap_8.toml is out of date with `blade chain`; regenerate it with\n  blade chain --blade blade-models/blades/tapered_blade.toml --out blade-models/models/tapered_flap_8.toml --force"
    );
    // The representative blade's 30-joint chain (a CSV table, twist, offsets, a swept tip).
    let out = dir.join("representative_lfp_30.toml");
    let o = run(&["--blade", "blade-models/blades/representative_hingeless.toml", "--segments", "30", "--name", "representative_lfp_30"], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let expected = std::fs::read_to_string(root.join("blade-models/models/representative_lfp_30.toml")).unwrap();
    assert!(
        std::fs::read_to_string(&out).unwrap() == expected,
        "blade-models/models/representative_lfp_30.toml is out of date with `blade chain`; regenerate it with\n  blade chain --blade blade-models/blades/representative_hingeless.toml --segments 30 --name representative_lfp_30 --out blade-models/models/representative_lfp_30.toml --force"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
