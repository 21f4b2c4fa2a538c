//! `vltgs bench-nav` end to end on one frame per scenario.

use std::process::Command;

fn vltgs() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vltgs"))
}

#[test]
fn bench_nav_writes_results_table_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = vltgs()
        .args(["bench-nav", "--frames", "1", "--scenes", "1", "--first-seed", "7", "--quiet", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap()).unwrap();
    assert_eq!(json["seeds"], serde_json::json!([7]));
    // the default selector is the heuristic; the oracle is only a labelled ceiling row
    assert_eq!(json["selector"], "heuristic");
    assert_eq!(json["reps"], 1);
    let cells = json["cells"].as_array().unwrap();
    // MTG, PIVOT, CoNVOI, VL-TGS, the constant fan and the oracle selector-ablation row, on four scenarios
    assert_eq!(cells.len(), 6 * 4);
    for c in cells {
        assert_eq!(c["answered"].as_u64().unwrap() + c["failures"].as_u64().unwrap(), 1);
    }
    let table = std::fs::read_to_string(dir.path().join("table.md")).unwrap();
    assert!(table.contains("| Fréchet distance (m) ↓ | VL-TGS (heuristic) | I+L |"), "{table}");
    assert!(table.contains("| Traversability (%) ↑ | VL-TGS (oracle) | I+L |"), "{table}");
    for s in ["flower_bed", "curb", "crosswalk", "corner"] {
        let img = image::open(dir.path().join(format!("figure_{s}.png"))).unwrap();
        assert!(img.width() > 1000);
    }
}

#[test]
fn bench_nav_refuses_training_seeds_and_a_vlm_without_url() {
    let dir = tempfile::tempdir().unwrap();
    let out =
        vltgs().args(["bench-nav", "--first-seed", "999999", "--reps", "2", "--out"]).arg(dir.path()).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("training split"));
    let out = vltgs().args(["bench-nav", "--selector", "vlm", "--out"]).arg(dir.path()).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--vlm-base-url"));
}
