//! `vltgs dataset` and `vltgs train` end to end on a few frames: files, resume, evaluation, and
//! errors that name their input.

use std::path::Path;
use std::process::Command;

fn vltgs(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vltgs")).args(args).output().expect("the vltgs binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = vltgs(args);
    assert!(out.status.success(), "vltgs {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn dataset_train_resume_and_eval() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let d = data.to_str().unwrap();
    ok(&["dataset", "--samples", "6", "--poses-per-scene", "3", "--out", d]);
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data.join("meta.json")).unwrap()).unwrap();
    assert_eq!(meta["samples"], 6);
    assert_eq!(meta["scene_seeds"][0], 1_000_000, "the training split starts at its seed base");

    let out = dir.path().join("w.bpk");
    let o = out.to_str().unwrap();
    ok(&["train", "--data", d, "--epochs", "1", "--batch", "3", "--out", o, "--lr", "1e-3"]);
    for f in ["w.bpk", "w.losses.csv", "w.losses.png", "w.ckpt/model.bpk", "w.ckpt/optimizer.bpk", "w.ckpt/state.json"]
    {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let ckpt = dir.path().join("w.ckpt");
    ok(&["train", "--data", d, "--epochs", "2", "--out", o, "--resume", ckpt.to_str().unwrap()]);
    let csv = std::fs::read_to_string(dir.path().join("w.losses.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "a header and one line per epoch across the resume:\n{csv}");

    let json = ok(&["train", "--eval", "--weights", o, "--data", d, "--json"]);
    let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    for key in ["trained", "random init"] {
        let t = v[key]["traversability"].as_f64().unwrap();
        let c = v[key]["coverage"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&c), "{key}: {v}");
        assert_eq!(v[key]["frames"], 6);
    }
    // the constant baselines are scored beside the weights; a constant never moves with the scan
    let rows = v.as_object().unwrap();
    for prefix in ["constant: best straight fan", "constant: mean of the trained paths"] {
        let (_, row) =
            rows.iter().find(|(k, _)| k.starts_with(prefix)).unwrap_or_else(|| panic!("no {prefix} row: {v}"));
        assert_eq!(row["scan_sensitivity_m"], 0.0, "{prefix}: {row}");
        assert_eq!(row["spread_m"], 0.0, "{prefix}: {row}");
        assert!((0.0..=1.0).contains(&row["obstacle_contact"].as_f64().unwrap()));
    }
    assert!(v["trained"]["scan_sensitivity_m"].as_f64().unwrap() >= 0.0);

    let half = dir.path().join("h.bpk");
    ok(&["train", "--convert", "--weights", o, "--half", "--out", half.to_str().unwrap()]);
    assert!(std::fs::metadata(&half).unwrap().len() * 10 < std::fs::metadata(&out).unwrap().len() * 6);
}

#[test]
fn bad_inputs_are_errors_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nowhere");
    let out = vltgs(&["train", "--data", missing.to_str().unwrap(), "--epochs", "1"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nowhere"), "{err}");

    let junk = dir.path().join("junk");
    std::fs::create_dir_all(&junk).unwrap();
    std::fs::write(junk.join("shard-00000.bin"), b"not a shard at all").unwrap();
    let out = vltgs(&["train", "--eval", "--data", junk.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("shard-00000.bin") && err.contains("magic"), "{err}");
    assert!(!Path::new(&junk.join("w.bpk")).exists());
}
