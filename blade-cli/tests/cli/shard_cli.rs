//! `blade sweep --shard K/N` and `blade merge`: a sweep run as 1, 2 and 3 shards, each shard in
//! its own process, and merged, equals the unsharded sweep byte for byte (every file, the lock
//! file aside); merging shards that do not belong together fails with a clear error and writes
//! nothing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn blade() -> Command {
    Command::new(env!("CARGO_BIN_EXE_blade"))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("blade-shard-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Five values, so that 2 and 3 shards are uneven.
const SWEEP: [&str; 10] = ["sweep", "--param", "gamma", "--values=-45,-20,0,20,45", "--unit", "deg", "--t-end", "2", "--samples=1000", "--plots=svg"];

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "exit {:?}\nstdout: {}\nstderr: {}", o.status.code(), String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    o
}

/// Every file under `dir` (relative path -> bytes), without the lock file.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else if e.file_name() != ".blade-lock" {
                out.insert(p.strip_prefix(root).unwrap().display().to_string(), std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn shards(root: &Path, n: usize, extra: &[&str]) -> Vec<PathBuf> {
    (0..n)
        .map(|k| {
            let dir = root.join(format!("shard-{k}"));
            let o = ok(blade().args(SWEEP).args(extra).arg("--shard").arg(format!("{k}/{n}")).arg("--out").arg(&dir).output().unwrap());
            assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("shard {k}/{n}")), "{}", String::from_utf8_lossy(&o.stdout));
            assert!(!dir.join("sweep.csv").exists(), "a shard writes no sweep tables");
            dir
        })
        .collect()
}

#[test]
fn merged_shards_equal_the_unsharded_sweep_byte_for_byte() {
    let root = temp_dir("equal");
    let whole = root.join("whole");
    ok(blade().args(SWEEP).arg("--out").arg(&whole).output().unwrap());
    let expected = tree(&whole);
    assert!(expected.contains_key("sweep.csv") && expected.contains_key("gamma=-20/summary.json"), "{:?}", expected.keys().collect::<Vec<_>>());
    for n in [1, 2, 3] {
        let dirs = shards(&root.join(format!("n{n}")), n, &[]);
        // Shard k holds the values i with i mod n = k.
        let held: Vec<usize> = dirs.iter().map(|d| std::fs::read_dir(d).unwrap().filter(|e| e.as_ref().unwrap().path().is_dir()).count()).collect();
        assert_eq!(held.iter().sum::<usize>(), 5, "{held:?}");
        let merged = root.join(format!("merged{n}"));
        // The shards given in reverse order: merge sorts them by index.
        let o = ok(blade().arg("merge").arg(&merged).args(dirs.iter().rev()).output().unwrap());
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("merged {n} shards")), "{}", String::from_utf8_lossy(&o.stdout));
        let got = tree(&merged);
        assert_eq!(got.keys().collect::<Vec<_>>(), expected.keys().collect::<Vec<_>>(), "{n} shards: other files");
        for (name, bytes) in &expected {
            assert!(got[name] == *bytes, "{n} shards: {name} differs");
        }
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn merging_shards_that_do_not_belong_together_fails_and_writes_nothing() {
    let root = temp_dir("refuse");
    let a = shards(&root.join("a"), 2, &[]);
    let b = shards(&root.join("b"), 2, &["--set", "kz=2900"]);
    let merge = |out: &Path, dirs: &[&PathBuf]| blade().arg("merge").arg(out).args(dirs).output().unwrap();
    let out = root.join("out");
    let cases: Vec<(Vec<&PathBuf>, &str)> = vec![
        (vec![&a[0], &b[1]], "are shards of different runs: the requests"),
        (vec![&a[0]], "shard 1/2 is missing"),
        (vec![&a[0], &a[0]], "are both shard 0/2"),
    ];
    for (dirs, fragment) in cases {
        let o = merge(&out, &dirs);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(fragment), "`{fragment}` not in: {err}");
        assert!(!out.exists(), "a refused merge writes nothing");
    }
    // A directory that is not a shard.
    let o = merge(&out, &[&a[0], &root]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no shard.json"), "{}", String::from_utf8_lossy(&o.stderr));
    // A shard whose run was edited after it finished.
    let csv = std::fs::read_dir(&a[1]).unwrap().map(|e| e.unwrap().path()).find(|p| p.is_dir()).unwrap().join("timeseries.csv");
    let mut text = std::fs::read(&csv).unwrap();
    text.extend_from_slice(b"0,0,0,0,0\n");
    std::fs::write(&csv, text).unwrap();
    let o = merge(&out, &[&a[0], &a[1]]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("rerun that shard"), "{err}");
    // A bad --shard.
    let o = blade().args(SWEEP).args(["--shard", "3/3", "--out"]).arg(root.join("bad")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("K must be less than N"), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&root);
}

/// `blade stability`, `blade campbell` and `blade modes --param` as 1, 2 and 3 shards, merged:
/// the files of the unsharded run (on one thread or two), byte for byte (tracks, crossings and unstable ranges are
/// computed by the merge from the shards' points exactly as the unsharded run computes them).
#[test]
fn analysis_shards_merge_into_the_unsharded_files() {
    let root = temp_dir("analyses");
    let commands: [(&str, Vec<&str>); 3] = [
        ("stability", vec!["stability", "--model", "ground_resonance_hammond", "--omega", "16:34:2", "--set", "c_zeta_factor_1=0"]),
        ("campbell", vec!["campbell", "--model", "flap_flap", "--omega", "0:120:15"]),
        ("modes", vec!["modes", "--model", "lag_flap", "--param", "gamma", "--values=-45,-30,0,30,45", "--unit", "deg"]),
    ];
    for (name, args) in &commands {
        let whole = root.join(format!("{name}-whole"));
        let o = ok(blade().args(args).arg("--out").arg(&whole).output().unwrap());
        let expected = tree(&whole);
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(!expected.is_empty());
        // Deterministic whatever the thread count (the Floquet columns' grouping is a setting).
        let one = root.join(format!("{name}-one-thread"));
        ok(blade().args(args).arg("--out").arg(&one).env("RAYON_NUM_THREADS", "1").output().unwrap());
        assert!(tree(&one) == expected, "{name}: one thread and two give other files");
        for n in [1, 2, 3] {
            let dirs: Vec<PathBuf> = (0..n)
                .map(|k| {
                    let d = root.join(format!("{name}-n{n}-{k}"));
                    ok(blade().args(args).arg("--shard").arg(format!("{k}/{n}")).arg("--out").arg(&d).output().unwrap());
                    assert_eq!(tree(&d).keys().collect::<Vec<_>>(), ["shard.json"], "{name}: a shard writes only its manifest");
                    d
                })
                .collect();
            let merged = root.join(format!("{name}-merged{n}"));
            let o = ok(blade().arg("merge").arg(&merged).args(dirs.iter().rev()).output().unwrap());
            assert_eq!(String::from_utf8_lossy(&o.stdout), text, "{name}, {n} shards: the merge prints what the unsharded run prints");
            let got = tree(&merged);
            assert_eq!(got.keys().collect::<Vec<_>>(), expected.keys().collect::<Vec<_>>(), "{name}, {n} shards");
            for (file, bytes) in &expected {
                assert!(got[file] == *bytes, "{name}, {n} shards: {file} differs");
            }
        }
    }
    // Shards of different commands do not merge.
    let a = root.join("stability-n2-0");
    let b = root.join("campbell-n2-1");
    let o = blade().arg("merge").arg(root.join("mixed")).arg(&a).arg(&b).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the commands"), "{}", String::from_utf8_lossy(&o.stderr));
    // `blade modes --shard` needs a sweep and an output directory.
    let o = blade().args(["modes", "--model", "lag_flap", "--shard", "0/2"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&root);
}
