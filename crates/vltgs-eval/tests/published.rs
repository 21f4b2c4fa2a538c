//! The published tables (docs/results/bench-nav-*/results.json, shown in docs/BENCHMARK.md) are
//! what the code measures: two frames of the first scene are rerun with the same settings and
//! must give the same records.

use serde_json::Value;
use vltgs_cvae::Generator;
use vltgs_eval::{BenchConfig, FrameRecord, Protocol, SelectorKind, paper_methods, run_benchmark};
use vltgs_sim::{ScenarioKind, WorldConfig};

fn published(run: &str) -> Value {
    let path = format!("{}/../../docs/results/{run}/results.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

/// Equal to `tolerance`: the network computes in f32, and another CPU (other SIMD widths in
/// its matrix kernels) rounds it differently, moving a waypoint by an f32 ulp or two (~1e-6 m).
fn close(a: f64, b: &Value, tolerance: f64) -> bool {
    b.as_f64().is_some_and(|b| (a - b).abs() <= tolerance * (1.0 + b.abs()))
}

/// `metres_tolerance` (relative, as [`close`]) bounds the Fréchet and compared-length figures.
fn check(run: &str, selector: SelectorKind, metres_tolerance: f64) {
    let json = published(run);
    assert_eq!(json["selector"], selector.as_str());
    assert_eq!(json["weights"], "embedded", "the published run uses the shipped weights");
    assert!(json["odometry"].as_str().unwrap().starts_with("noisy"), "published with the default odometry");
    let scenario: ScenarioKind = json["scenarios"][0].as_str().unwrap().parse().unwrap();
    let seed = json["seeds"][0].as_u64().unwrap();
    let frames = json["frames"].as_u64().unwrap() as usize;
    let pivot_rounds = json["pivot_rounds"].as_u64().unwrap() as usize;
    let config = BenchConfig {
        protocol: Protocol {
            scenarios: vec![scenario],
            frames,
            scenes: 1,
            first_seed: seed,
            only_frames: Some(vec![0, 1]),
            ..Protocol::default()
        },
        methods: paper_methods(selector, pivot_rounds, None),
        selector,
        vlm_model: None,
        figure_frame: 0,
        world: WorldConfig::default(),
        clearance: json["lidar_clearance"].as_bool().unwrap_or(false).then(vltgs_candidates::ClearanceConfig::default),
        learned: None,
    };
    let cvae = Generator::embedded().unwrap();
    let report = run_benchmark(&config, &cvae, None, &|_, _| {}).unwrap();
    let records = json["records"].as_array().unwrap();
    assert_eq!(report.records.len(), 2 * config.methods.len());
    for r in &report.records {
        let FrameRecord { method, scenario, seed, frame, rep, .. } = r;
        let p = records
            .iter()
            .find(|p| {
                p["method"] == method.as_str()
                    && p["scenario"] == *scenario
                    && p["seed"] == *seed
                    && p["frame"] == *frame
                    && p["rep"] == *rep
            })
            .unwrap_or_else(|| panic!("{run}: no published record for {r:?}"));
        assert_eq!(
            (p["candidates"].as_u64(), p["offered"].as_u64()),
            (Some(r.candidates as u64), Some(r.offered as u64))
        );
        match &r.score {
            Some(s) => {
                let q = &p["score"];
                assert!(
                    close(s.traversability, &q["traversability"], 1e-9)
                        && close(s.frechet_m, &q["frechet_m"], metres_tolerance)
                        && close(s.compared_length_m, &q["compared_length_m"], metres_tolerance),
                    "{run}: {r:?} against {p}"
                );
            }
            None => assert!(p["score"].is_null() && p["failure"].is_string(), "{run}: {r:?} against {p}"),
        }
    }
}

#[test]
fn the_published_heuristic_and_oracle_tables_rerun_to_the_same_numbers() {
    check("bench-nav-heuristic", SelectorKind::Heuristic, 1e-4);
    check("bench-nav-oracle", SelectorKind::Oracle, 1e-4);
}

#[test]
fn the_published_tables_with_the_lidar_clearance_step_rerun_to_the_same_numbers() {
    for run in ["bench-nav-heuristic-clearance", "bench-nav-oracle-clearance"] {
        assert_eq!(published(run)["lidar_clearance"], true, "{run} was run with --clearance");
    }
    // The clearance step's grid search can turn an f32 ulp of the network's output into another
    // cell of its way round an obstacle: on another CPU a path moved by ~1.5 cm (Fréchet 9.0041
    // against 8.9895 m published, 21 Dec 2026), so its metres are compared to 0.3 %.
    check("bench-nav-heuristic-clearance", SelectorKind::Heuristic, 3e-3);
    check("bench-nav-oracle-clearance", SelectorKind::Oracle, 3e-3);
}
