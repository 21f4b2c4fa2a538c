//! One drive of the published Table II (`docs/results/bench-drive/results.json`) rerun and
//! checked against its committed record: a change to the loop, the planner, the generator or
//! the simulator that moves the published figures shows here. Rerun the benchmark
//! (docs/BENCHMARK.md gives the command) and commit its files when the change is meant.

use std::sync::Arc;

use vltgs_eval::closed_loop::{BenchDrive, DriveMethod, RouteSpec};
use vltgs_husky::Profile;

const RESULTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/results/bench-drive/results.json");

#[test]
fn a_published_drive_reruns_to_its_record() {
    let text = std::fs::read_to_string(RESULTS).expect("the published results are in the repository");
    let results: serde_json::Value = serde_json::from_str(&text).unwrap();
    let (route, seed, method) = ("flower_bed", 5, "VL-TGS (oracle: ground truth)");
    let record = results["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["route"] == route && r["seed"] == seed && r["method"] == method)
        .expect("the published run");
    let bench = BenchDrive::new(Profile::husky(), Arc::new(vltgs_cvae::Generator::embedded().unwrap()));
    let run = bench.drive_one(&RouteSpec::parse(route, seed).unwrap(), &DriveMethod::VltgsOracle).unwrap();
    assert_eq!(run.arrived, record["arrived"].as_bool().unwrap(), "{}", run.line());
    assert_eq!(
        run.failures.total() as u64,
        record["failures"]["collision"].as_u64().unwrap()
            + record["failures"]["off_traversable"].as_u64().unwrap()
            + record["failures"]["stuck"].as_u64().unwrap()
            + record["failures"]["timeout"].as_u64().unwrap(),
        "{}",
        run.line()
    );
    let published = record["distance_m"].as_f64().unwrap();
    assert!((run.distance_m - published).abs() <= 0.01 * published, "{} vs {published:.2} m published", run.line());
    let published_time = record["time_s"].as_f64().unwrap();
    assert!((run.time_s - published_time).abs() <= 0.5, "{} vs {published_time:.1} s published", run.line());
}
