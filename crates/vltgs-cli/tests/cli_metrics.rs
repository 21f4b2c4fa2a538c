//! `vltgs metrics` end to end on the fixtures.

use std::path::PathBuf;
use std::process::Command;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").join(name)
}

fn vltgs(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vltgs")).args(args).output().expect("run vltgs")
}

fn metrics_args(extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = vec![
        "metrics".into(),
        "--reference".into(),
        fixture("reference.csv").display().to_string(),
        "--candidate".into(),
        fixture("candidate.csv").display().to_string(),
    ];
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn run_ok(extra: &[&str]) -> String {
    let args = metrics_args(extra);
    let out = vltgs(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn json_has_exactly_the_keys_and_sane_values() {
    let map = fixture("sidewalk_map.png").display().to_string();
    let out = run_ok(&["--map", &map, "--resolution", "0.1", "--origin", "-2,-6", "--json"]);
    assert_eq!(out.lines().count(), 1, "one JSON object: {out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let obj = v.as_object().unwrap();
    let keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    assert_eq!(
        keys,
        [
            "discrete_frechet",
            "frechet",
            "hausdorff_segment",
            "hausdorff_vertex",
            "traversability",
            "traversability_length"
        ]
    );
    let get = |k: &str| obj[k].as_f64().unwrap();
    assert!(get("discrete_frechet") >= get("frechet"));
    assert!(get("frechet") >= get("hausdorff_segment"));
    // The candidate (i + 0.05, 0.1 i + 0.02), i = 1..=16, runs straight through the flower bed
    // (8 <= x < 13, 0.5 <= y < 3): i = 1..=7 and 13, 14 are on the sidewalk, 8..=12 on the bed,
    // 15 and 16 on the grass (y >= 1.5): 9 of 16 waypoints.
    let t = get("traversability");
    assert!((t - 9.0 / 16.0).abs() < 1e-12, "{t}");
    let tl = get("traversability_length");
    assert!(tl > 0.3 && tl < 0.7, "{tl}");
}

#[test]
fn only_selects_keys_and_table_is_readable() {
    let out = run_ok(&["--only", "frechet,hausdorff_vertex", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v.as_object().unwrap().len(), 2);
    let table = run_ok(&[]);
    assert!(table.contains("frechet") && table.contains(" m"), "{table}");
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "x,y\n0,0\n1,abc\n").unwrap();
    let out = vltgs(&["metrics", "--reference", bad.to_str().unwrap(), "--candidate", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.csv") && err.contains("line 3"), "{err}");

    let out = vltgs(&["metrics", "--reference", "/nonexistent.csv", "--candidate", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent.csv"));

    let args = metrics_args(&["--only", "nonsense"]);
    let out = vltgs(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nonsense"));

    // an RGB map is not a class-id map
    let rgb = dir.path().join("rgb.png");
    image::RgbImage::new(4, 4).save(&rgb).unwrap();
    let args = metrics_args(&["--map", rgb.to_str().unwrap(), "--resolution", "0.1"]);
    let out = vltgs(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("grayscale"), "{}", String::from_utf8_lossy(&out.stderr));
}
