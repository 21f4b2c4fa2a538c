//! Table II's figures: per route group and method, mean ± standard deviation over the runs.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;
use vltgs_metrics::Summary;

use super::{Cause, DriveRun, DriveSettings};

/// One method on one route group (or on all routes: group `all`).
#[derive(Debug, Clone, Serialize)]
pub struct MethodSummary {
    /// The route group (`corner-100m`, `flower_bed`, ..., `all`).
    pub route: String,
    /// The method's row name.
    pub method: String,
    /// Runs (seeds).
    pub runs: usize,
    /// Runs that reached the goal.
    pub arrived: usize,
    /// Route completion per run, 0..1.
    pub completion: Summary,
    /// All failures per run.
    pub failures: Summary,
    /// Collisions per run.
    pub collision: Summary,
    /// Departures from traversable ground per run.
    pub off_traversable: Summary,
    /// Stuck episodes per run.
    pub stuck: Summary,
    /// Timeouts (did not arrive) per run.
    pub timeout: Summary,
    /// Distance driven, metres, over the runs that arrived.
    pub distance_m: Summary,
    /// Time to the goal, seconds, over the runs that arrived.
    pub time_s: Summary,
    /// Metres driven off semantically traversable ground per run (all runs).
    pub off_walkable_m: Summary,
    /// Length of the reference routes, metres.
    pub route_m: Summary,
    /// Heuristic fallbacks per run (no usable answer from the selector).
    pub fallbacks: Summary,
    /// Operator interventions per run (protocol b).
    pub interventions: Summary,
    /// Recoveries per run.
    pub recoveries: Summary,
    /// Turns to look towards a goal out of view per run.
    pub looks: Summary,
}

fn summary_of(route: &str, method: &str, runs: &[&DriveRun]) -> MethodSummary {
    let per = |f: &dyn Fn(&DriveRun) -> f64| Summary::of_values(runs.iter().map(|r| f(r)));
    let arrived: Vec<&&DriveRun> = runs.iter().filter(|r| r.arrived).collect();
    MethodSummary {
        route: route.into(),
        method: method.into(),
        runs: runs.len(),
        arrived: arrived.len(),
        completion: per(&|r| r.completion),
        failures: per(&|r| r.failures.total() as f64),
        collision: per(&|r| r.failures.collision as f64),
        off_traversable: per(&|r| r.failures.off_traversable as f64),
        stuck: per(&|r| r.failures.stuck as f64),
        timeout: per(&|r| r.failures.timeout as f64),
        distance_m: Summary::of_values(arrived.iter().map(|r| r.distance_m)),
        time_s: Summary::of_values(arrived.iter().map(|r| r.time_s)),
        off_walkable_m: per(&|r| r.off_walkable_m),
        route_m: per(&|r| r.route_m),
        fallbacks: per(&|r| r.fallbacks as f64),
        interventions: per(&|r| r.interventions as f64),
        recoveries: per(&|r| r.recoveries as f64),
        looks: per(&|r| r.looks as f64),
    }
}

/// Summaries per route group and method, in the order the runs first name them, then one
/// `all` group per method over every run.
pub fn summarise(runs: &[DriveRun]) -> Vec<MethodSummary> {
    let mut groups: Vec<(String, String)> = Vec::new();
    let mut by: BTreeMap<(String, String), Vec<&DriveRun>> = BTreeMap::new();
    for r in runs {
        let key = (r.route.clone(), r.method.clone());
        if !by.contains_key(&key) {
            groups.push(key.clone());
        }
        by.entry(key).or_default().push(r);
    }
    let mut out: Vec<MethodSummary> = groups.iter().map(|k| summary_of(&k.0, &k.1, &by[k])).collect();
    let mut methods: Vec<&str> = Vec::new();
    for r in runs {
        if !methods.contains(&r.method.as_str()) {
            methods.push(&r.method);
        }
    }
    for m in methods {
        let all: Vec<&DriveRun> = runs.iter().filter(|r| r.method == m).collect();
        out.push(summary_of("all", m, &all));
    }
    out
}

/// The table as Markdown: one row per route group and method.
pub fn table_markdown(summaries: &[MethodSummary], settings: &DriveSettings) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "Closed loop in the simulator, {}: each method drives each route from start to goal (20 Hz DWA; selector answers applied {:.1} s after their frame; goal radius {:.1} m; time limit {:.0} x route / top speed + {:.0} s). Failures per run (mean ± std over the runs): collision (footprint on ground that is not geometrically traversable), off (centre off semantically traversable ground: departures, and off (m) the metres driven so, over every run), stuck (< 0.2 m in 10 s), timeout (no arrival); looks: turns to look towards a goal out of the camera's view. Distance and time over the runs that arrived. Odometry is the simulator's true pose for every method. Only rows marked *oracle: ground truth* read the simulator's maps.\n",
        match settings.protocol {
            super::Protocol::NoHelp => "protocol (a), no help (a failure is counted and the drive goes on)",
            super::Protocol::Interventions =>
                "protocol (b), the paper's (after each failure a simulated operator puts the robot back on the reference route, 1 m past the nearest point or the first place up to 5 m on where it stands clear, facing along it: interventions = failures other than timeouts)",
        },
        settings.latency_s,
        settings.goal_radius_m,
        settings.time_factor,
        settings.time_margin_s
    );
    let _ = writeln!(
        t,
        "| route | method | arrived | completion | failures | collision | off | off (m) | stuck | timeout | interventions | recoveries | looks | distance (m) | time (s) | fallbacks |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for s in summaries {
        let completion = s.completion.scaled(100.0);
        let _ = writeln!(
            t,
            "| {} ({:.0} m) | {} | {}/{} | {} % | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.route,
            s.route_m.mean,
            s.method,
            s.arrived,
            s.runs,
            completion.cell(0),
            s.failures.cell(2),
            s.collision.cell(2),
            s.off_traversable.cell(2),
            s.off_walkable_m.cell(1),
            s.stuck.cell(2),
            s.timeout.cell(2),
            s.interventions.cell(2),
            s.recoveries.cell(2),
            s.looks.cell(2),
            s.distance_m.cell(1),
            s.time_s.cell(1),
            s.fallbacks.cell(1)
        );
    }
    t
}

/// Every failure and non-arrival by cause, one row per method over all its runs: failure
/// events (collision, off, stuck) and non-arrivals counted apart, as `failures / non-arrivals`.
pub fn cause_table_markdown(runs: &[DriveRun]) -> String {
    let mut methods: Vec<&str> = Vec::new();
    for r in runs {
        if !methods.contains(&r.method.as_str()) {
            methods.push(&r.method);
        }
    }
    let mut t = String::new();
    let _ = writeln!(
        t,
        "Causes (failure events / non-arrivals), summed over the runs; the classification reads the drive's trace, DWA status and the world's goal (an analysis, not what a robot knows).\n"
    );
    let _ = write!(t, "| method | runs | not arrived |");
    for c in Cause::ALL {
        let _ = write!(t, " {} |", c.name());
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "|---|---|---|{}", "---|".repeat(Cause::ALL.len()));
    for m in methods {
        let these: Vec<&DriveRun> = runs.iter().filter(|r| r.method == m).collect();
        let missed = these.iter().filter(|r| !r.arrived).count();
        let _ = write!(t, "| {m} | {} | {missed} |", these.len());
        for c in Cause::ALL {
            let of = |no_arrival: bool| {
                these
                    .iter()
                    .flat_map(|r| &r.causes)
                    .filter(|x| x.cause == c && (x.event == "no_arrival") == no_arrival)
                    .count()
            };
            let _ = write!(t, " {} / {} |", of(false), of(true));
        }
        let _ = writeln!(t);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::FailureCounts;

    fn run(route: &str, method: &str, arrived: bool, collisions: usize, distance: f64) -> DriveRun {
        DriveRun {
            route: route.into(),
            scenario: "corner".into(),
            seed: 0,
            method: method.into(),
            route_m: 20.0,
            arrived,
            completion: if arrived { 1.0 } else { 0.5 },
            distance_m: distance,
            off_walkable_m: 0.0,
            time_s: distance,
            failures: FailureCounts { collision: collisions, timeout: usize::from(!arrived), ..Default::default() },
            decisions: 3,
            fallbacks: 0,
            interventions: 0,
            recoveries: 0,
            looks: 0,
            switches: 0,
            wall_s: 0.1,
            causes: Vec::new(),
            statuses: Default::default(),
            trace: Vec::new(),
            decision_trace: Vec::new(),
        }
    }

    #[test]
    fn stat_is_mean_and_sample_std() {
        let s = Summary::of_values([1.0, 2.0, 3.0]);
        assert_eq!((s.n, s.mean), (3, 2.0));
        assert!((s.std - 1.0).abs() < 1e-12);
        assert_eq!(Summary::of_values([5.0]).std, 0.0);
        assert!(Summary::of_values([]).mean.is_nan());
    }

    #[test]
    fn groups_keep_order_and_distance_counts_only_arrivals() {
        let runs = vec![
            run("b", "m1", true, 1, 20.0),
            run("b", "m2", false, 0, 5.0),
            run("a", "m1", true, 0, 22.0),
            run("b", "m1", false, 2, 9.0),
        ];
        let s = summarise(&runs);
        let names: Vec<(&str, &str)> = s.iter().map(|x| (x.route.as_str(), x.method.as_str())).collect();
        assert_eq!(names, [("b", "m1"), ("b", "m2"), ("a", "m1"), ("all", "m1"), ("all", "m2")]);
        let b1 = &s[0];
        assert_eq!((b1.runs, b1.arrived), (2, 1));
        assert_eq!(b1.distance_m.mean, 20.0);
        assert_eq!(b1.failures.mean, 2.0); // (1) and (2 + timeout)
        assert_eq!(b1.completion.mean, 0.75);
        assert_eq!(s[1].distance_m.n, 0);
        let table = table_markdown(&s, &DriveSettings::default());
        assert!(table.contains("| b (20 m) | m2 | 0/1 | 50 ± 0 % |"), "{table}");
        assert!(table.contains("| – | – |"), "no arrival, no distance: {table}");
        assert!(table.contains("protocol (a)"), "{table}");
    }
}
