//! Drives of the published Table II (`docs/results/bench-drive/results.json`, protocol a, and
//! `docs/results/bench-drive-b/results.json`, protocol b) rerun and checked against their
//! committed records: a change to the loop, the planner, the generator, the simulator or the
//! simulated operator that moves the published figures shows here. Rerun the benchmark
//! (docs/BENCHMARK.md gives the commands) and commit its files when the change is meant.
//!
//! The drives are short ones, checked to 1 % of the distance and 0.5 s: the loop is
//! deterministic on one machine, not across machines (docs/BENCHMARK.md, "The same table on
//! another machine"), and short drives agree across them.

use std::sync::Arc;

use vltgs_eval::closed_loop::{BenchDrive, DriveMethod, DriveSettings, Protocol, RouteSpec};
use vltgs_husky::Profile;

const RESULTS_A: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/results/bench-drive/results.json");
const RESULTS_B: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/results/bench-drive-b/results.json");

/// Reruns `method` on `route` seed `seed` under `protocol` and checks it against its record in
/// `results`.
fn check(results: &str, protocol: Protocol, route: &str, seed: u64, method: &DriveMethod) {
    let text = std::fs::read_to_string(results).expect("the published results are in the repository");
    let results: serde_json::Value = serde_json::from_str(&text).unwrap();
    let name = method.name();
    let record = results["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["route"] == route && r["seed"] == seed && r["method"] == name.as_str())
        .expect("the published run");
    let settings = DriveSettings { protocol, ..DriveSettings::default() };
    let bench = BenchDrive::new(Profile::husky(), Arc::new(vltgs_cvae::Generator::embedded().unwrap()))
        .with_settings(settings)
        .unwrap();
    let run = bench.drive_one(&RouteSpec::parse(route, seed).unwrap(), method).unwrap();
    assert_eq!(run.arrived, record["arrived"].as_bool().unwrap(), "{}", run.line());
    let failures = ["collision", "off_traversable", "stuck", "timeout"]
        .iter()
        .map(|k| record["failures"][k].as_u64().unwrap())
        .sum::<u64>();
    assert_eq!(run.failures.total() as u64, failures, "{}", run.line());
    assert_eq!(run.interventions as u64, record["interventions"].as_u64().unwrap(), "{}", run.line());
    let published = record["distance_m"].as_f64().unwrap();
    assert!((run.distance_m - published).abs() <= 0.01 * published, "{} vs {published:.2} m published", run.line());
    let published_time = record["time_s"].as_f64().unwrap();
    assert!((run.time_s - published_time).abs() <= 0.5, "{} vs {published_time:.1} s published", run.line());
}

#[test]
fn a_published_drive_reruns_to_its_record() {
    // The oracle with the default offer: the goal is out of view on 7 of its 9 decisions, so
    // the inset and the one-cost ranking both take part.
    check(RESULTS_A, Protocol::NoHelp, "flower_bed", 5, &DriveMethod::VltgsOracle);
}

#[test]
fn a_published_drive_with_interventions_reruns_to_its_record() {
    // MTG on the crossing: four interventions, each a put-back by the simulated operator. One
    // spot 1 m on would have had the footprint on an obstacle: the operator puts it down
    // farther on, where it stands clear (until then it counted a fifth intervention at once).
    check(RESULTS_B, Protocol::Interventions, "crosswalk", 5, &DriveMethod::MtgHeuristic);
}
