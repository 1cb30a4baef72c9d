//! `blade sweep` end to end: tables in input order, deterministic across
//! thread counts, partial runs, input errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn blade() -> Command {
    Command::new(env!("CARGO_BIN_EXE_blade"))
}

/// A fresh, not yet existing directory under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("blade-sweep-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

const SHORT: [&str; 9] = ["sweep", "--param", "gamma", "--values=-45,0,45", "--unit", "deg", "--t-end", "5", "--samples=2000"];

fn sweep_with_threads(threads: &str, out: &Path) -> Output {
    blade().args(SHORT).arg("--out").arg(out).env("RAYON_NUM_THREADS", threads).output().unwrap()
}

/// Rows of a CSV as maps from header to field (no quoting in these files).
fn rows(csv: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_owned).collect();
    (header, lines.map(|l| l.split(',').map(str::to_owned).collect()).collect())
}

fn field<'a>(header: &[String], row: &'a [String], name: &str) -> &'a str {
    let i = header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column `{name}` in {header:?}"));
    &row[i]
}

#[test]
fn sweep_table_in_input_order_identical_for_one_and_two_threads() {
    let (a, b) = (temp_dir("t1"), temp_dir("t2"));
    let oa = sweep_with_threads("1", &a);
    assert!(oa.status.success(), "{}", String::from_utf8_lossy(&oa.stderr));
    let ob = sweep_with_threads("2", &b);
    assert!(ob.status.success(), "{}", String::from_utf8_lossy(&ob.stderr));

    let csv = std::fs::read_to_string(a.join("sweep.csv")).unwrap();
    let (header, data) = rows(&csv);
    assert_eq!(data.len(), 3, "{csv}");
    let values: Vec<&str> = data.iter().map(|r| field(&header, r, "gamma [deg]")).collect();
    assert_eq!(values, ["-45", "0", "45"], "input order");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(a.join("sweep.json")).unwrap()).unwrap();
    for (k, r) in data.iter().enumerate() {
        assert_eq!(field(&header, r, "status"), "complete");
        assert!(field(&header, r, "rhs_evals").parse::<f64>().unwrap() > 0.0);
        for c in ["zeta_peak [Hz]", "beta_peak [Hz]"] {
            let f: f64 = field(&header, r, c).parse().unwrap();
            assert!(f.is_finite() && f > 0.0, "row {k} {c}: {f}");
        }
        // The lag mode of lag_flap (~3.98 Hz): linearised, and found in the zeta
        // spectrum within the frequency resolution of the 5 s record.
        let mode1: f64 = field(&header, r, "mode1 [Hz]").parse().unwrap();
        assert!((mode1 - 3.98).abs() < 0.03, "row {k}: lag mode {mode1}");
        let peak: f64 = field(&header, r, "zeta_mode1_peak [Hz]").parse().unwrap();
        let dir = a.join(field(&header, r, "dir"));
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
        let resolution = summary["spectra"][0]["resolution_hz"].as_f64().unwrap();
        assert!((peak - mode1).abs() <= resolution, "row {k}: peak {peak} Hz vs mode {mode1} Hz, resolution {resolution} Hz");
        assert_eq!(json["points"][k]["status"], "complete");
        assert!(dir.join("timeseries.csv").is_file() && dir.join("spectrum_zeta.csv").is_file());
    }
    assert_eq!(json["parameter"], "gamma");
    assert_eq!(json["points"][0]["value"].as_f64(), Some(-45.0));
    for d in ["gamma=-45", "gamma=0", "gamma=45"] {
        assert!(a.join(d).is_dir(), "{d}");
    }
    for f in ["sweep_peaks.png", "sweep_peaks.svg"] {
        assert!(a.join(f).metadata().unwrap().len() > 0, "{f}");
    }

    for f in ["sweep.csv", "sweep.json", "gamma=-45/timeseries.csv", "gamma=45/summary.json"] {
        assert!(std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(), "{f} differs between 1 and 2 threads");
    }
    std::fs::remove_dir_all(&a).unwrap();
    std::fs::remove_dir_all(&b).unwrap();
}

/// A value whose run stops early (a negative lag spring: the solution diverges) is written and
/// marked partial; the other value still runs; exit code 1.
#[test]
fn partial_run_is_written_marked_and_exits_1() {
    let dir = temp_dir("partial");
    let o = blade().args(["sweep", "--model", "hinged_lag_arm", "--param", "k", "--values=-1e6,1000", "--t-end", "4", "--samples", "500", "--plots", "", "--out"]).arg(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("1 of 2 runs stopped early") && err.contains("k=-1000000") && err.contains("at t = "), "{err}");
    let (header, data) = rows(&std::fs::read_to_string(dir.join("sweep.csv")).unwrap());
    assert_eq!(data.len(), 2);
    assert_eq!(field(&header, &data[0], "status"), "partial");
    assert_eq!(field(&header, &data[1], "status"), "complete");
    assert_eq!(field(&header, &data[1], "samples_computed"), "500");
    let summary = std::fs::read_to_string(dir.join("k=-1000000/summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"partial\""), "{summary}");
    assert!(dir.join("k=-1000000/timeseries.csv").is_file());
    assert!(dir.join("k=1000/spectrum_zeta.csv").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn input_errors_exit_2_name_the_argument_and_write_nothing() {
    let dir = temp_dir("errors");
    let cases: &[(&[&str], &[&str])] = &[
        (&["--param", "gama", "--values=1"], &["--param", "did you mean `gamma`"]),
        (&["--param", "gamma", "--values="], &["--values", "no values"]),
        (&["--param", "gamma", "--values", " , "], &["--values", "no values"]),
        (&["--param", "gamma", "--values=-45,3kg"], &["--values", "kg"]),
        (&["--param", "gamma", "--values=1", "--unit", "kg"], &["--unit", "kg"]),
        (&["--param", "gamma", "--values=0,0"], &["--values", "more than once"]),
        (&["--param", "gamma"], &["--values"]),
        (&["--values=1"], &["--param"]),
        (&["--param", "gamma", "--values=1", "--model", "lag_flop"], &["lag_flop", "did you mean `lag_flap`"]),
        (&["--param", "gamma", "--values=1", "--samples", "1"], &["--samples"]),
        (&["--param", "gamma", "--values=1", "--plots", "gif"], &["--plots"]),
    ];
    for (args, needles) in cases {
        let o = blade().arg("sweep").args(*args).arg("--out").arg(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error:") && !err.contains("panicked"), "{args:?}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{args:?}: `{n}` not in {err}");
        }
        assert!(!dir.exists(), "{args:?} created {}", dir.display());
    }
}
