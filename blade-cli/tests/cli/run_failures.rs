//! Runs that fail part-way: a diverging state (a negative spring stiffness set
//! with `--set`) and a mass matrix that is not positive definite end with a
//! clear error naming the time and state, exit 1, and keep the part computed
//! so far, marked partial.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn blade() -> Command {
    Command::new(env!("CARGO_BIN_EXE_blade"))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("blade-failures-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn simulate(args: &[&str], out: &Path) -> Output {
    blade().arg("simulate").args(args).args(["--plots", ""]).arg("--out").arg(out).output().unwrap()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Rows of `timeseries.csv` (without the header), each as numbers.
fn rows(dir: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect()
}

/// A lag hinge with a negative spring, k = -1e6 N m/rad: the lag angle grows
/// exponentially (rate about sqrt(|k| / (m l^2)) = 290 /s) until it overflows
/// near t = 2.4 s.
#[test]
fn negative_spring_diverges_with_time_state_and_a_partial_result() {
    let dir = temp_dir("diverge");
    let o = simulate(&["--model", "hinged_lag_arm", "--set", "k=-1e6", "--t-end", "5"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("error: the integration stopped early"), "{err}");
    assert!(err.contains("non-finite"), "{err}");
    assert!(err.contains("at t = ") && err.contains("state = ["), "the message names the time and state: {err}");
    assert!(err.contains(&format!("partial result was written to {}", dir.display())), "{err}");

    let s = summary(&dir);
    assert_eq!(s["result"]["status"], "partial", "{s}");
    assert!(s["result"]["error"].as_str().unwrap().contains("non-finite"), "{s}");
    let data = rows(&dir);
    assert_eq!(s["samples_computed"].as_u64(), Some(data.len() as u64));
    assert_eq!(s["time"]["samples"].as_u64(), Some(2000));
    assert!((2..2000).contains(&data.len()), "{} rows", data.len());
    // What was kept is the diverging solution up to the failure, all finite.
    let last = data.last().unwrap();
    assert!(last.iter().all(|v| v.is_finite()), "{last:?}");
    assert!(last[1].abs() > 1e100, "the lag angle diverged: {last:?}");
    assert!(last[0] > 1.0 && last[0] < 5.0, "stopped before the end: t = {}", last[0]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A negative or zero segment mass: the mass matrix is not positive definite, so the model has
/// no motion. Refused before anything is computed or written (exit 2), naming the coordinate,
/// as every analysis refuses it (one check of physical sense).
#[test]
fn mass_matrix_not_positive_definite_is_refused_by_every_analysis() {
    let dir = temp_dir("mass");
    for set in ["M_seg2=-1", "M_seg2=0"] {
        let o = simulate(&["--set", set, "--t-end", "1"], &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("the mass matrix at rest is not positive definite") && err.contains("coordinate `beta`"), "{err}");
        assert!(!dir.exists(), "nothing is written");
    }
    let hub = ["--model", "ground_resonance_hammond", "--set", "m_x=-1e4"];
    for args in [
        vec!["stability", "--omega", "10:20:5"],
        vec!["rhs", "--states", "/nonexistent.json"],
        vec!["linearise", "--out", "x.json"],
        vec!["periodic"],
    ] {
        let o = blade().args(&args).args(hub).arg("--out").arg(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("the mass matrix at rest is not positive definite") && err.contains("coordinate `x_h`"), "{args:?}: {err}");
    }
    for args in [vec!["modes"], vec!["campbell", "--omega", "0:10:5"]] {
        let o = blade().args(&args).args(["--set", "M_seg2=-1"]).arg("--out").arg(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("the mass matrix at rest is not positive definite"), "{args:?}: {err}");
    }
    assert!(!dir.exists(), "nothing is written");
}

/// A negative damper makes the flap grow without bound and turn ever faster, so that the steps
/// shrink with it: the integration stops at once with the likely cause instead of grinding
/// through its ten million steps.
#[test]
fn a_diverging_run_stops_at_once_naming_the_cause() {
    let dir = temp_dir("negative-damper");
    let start = std::time::Instant::now();
    let o = simulate(&["--set", "cb=-5000"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("the solution diverges at t = ") && err.contains("probably unstable"), "{err}");
    let s = summary(&dir);
    assert_eq!(s["result"]["status"], "partial");
    assert!(s["stats"]["steps"].as_u64().unwrap() < 200_000, "{}", s["stats"]);
    eprintln!("stopped after {:?}", start.elapsed());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// In a sweep the diverging value is kept and marked partial, the others
/// complete, and the sweep exits 1 naming it.
#[test]
fn sweep_keeps_a_diverging_value_marked_partial() {
    let dir = temp_dir("sweep");
    let o = blade()
        .args(["sweep", "--model", "hinged_lag_arm", "--param", "k", "--values=100,-1e6", "--t-end", "3", "--samples", "300", "--plots", "", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("1 of 2 runs stopped early") && err.contains("k=-1000000: right-hand side failed at t = ") && err.contains("non-finite"), "{err}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(json["points"][0]["status"], "complete");
    assert_eq!(json["points"][1]["status"], "partial");
    assert!(json["points"][1]["samples_computed"].as_u64().unwrap() < 300);
    assert_eq!(summary(&dir.join("k=-1000000"))["result"]["status"], "partial");
    std::fs::remove_dir_all(&dir).unwrap();
}
