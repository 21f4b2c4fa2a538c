//! One drive's record: what it measured (`DriveRun`, `FailureCounts`) and how a drive's
//! report is scored against its reference route.

use serde::Serialize;
use vltgs_core::Point2;
use vltgs_husky::sim::DriveFailure;

use super::drive::DriveReport;
use super::{CauseRecord, DecisionTrace, DriveMethod, RouteSpec, StatusCounts};

/// Failures of one drive by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct FailureCounts {
    /// The footprint touched ground that is not geometrically traversable.
    pub collision: usize,
    /// The robot's centre left semantically traversable ground.
    pub off_traversable: usize,
    /// Less than 0.2 m of progress in 10 s.
    pub stuck: usize,
    /// Did not arrive within the time limit.
    pub timeout: usize,
}

impl FailureCounts {
    /// All failures.
    pub fn total(&self) -> usize {
        self.collision + self.off_traversable + self.stuck + self.timeout
    }

    fn of(failures: &[DriveFailure], arrived: bool) -> Self {
        let mut c = FailureCounts { timeout: usize::from(!arrived), ..Default::default() };
        for f in failures {
            match f {
                DriveFailure::Collision { .. } => c.collision += 1,
                DriveFailure::LeftTraversable { .. } => c.off_traversable += 1,
                DriveFailure::Stuck { .. } => c.stuck += 1,
            }
        }
        c
    }
}

/// One method on one route.
#[derive(Debug, Clone, Serialize)]
pub struct DriveRun {
    /// The route's group name.
    pub route: String,
    /// The scenario.
    pub scenario: String,
    /// The world's seed.
    pub seed: u64,
    /// The method's row name.
    pub method: String,
    /// Length of the reference route to the goal, metres.
    pub route_m: f64,
    /// Whether the robot reached the goal.
    pub arrived: bool,
    /// Share of the route done: 1 − (reference route left from where the robot ended) / route.
    pub completion: f64,
    /// Distance driven, metres.
    pub distance_m: f64,
    /// Of it, metres with the centre off semantically traversable ground.
    pub off_walkable_m: f64,
    /// Simulated time to arrival (or to the time limit), seconds.
    pub time_s: f64,
    /// Failures by kind.
    pub failures: FailureCounts,
    /// Selections resolved.
    pub decisions: usize,
    /// Heuristic fallbacks (no usable answer).
    pub fallbacks: usize,
    /// Operator interventions (protocol b; 0 without help).
    pub interventions: usize,
    /// Recoveries the loop started (progress stalled).
    pub recoveries: usize,
    /// Turns to look towards a goal out of the camera's view (`[planner] look_s`).
    pub looks: usize,
    /// Paths the fast planner switched to.
    pub switches: usize,
    /// Wall-clock time of the drive, seconds.
    pub wall_s: f64,
    /// Every failure and the non-arrival, with its cause ([`super::classify`]).
    pub causes: Vec<CauseRecord>,
    /// Control cycles per DWA status.
    pub statuses: StatusCounts,
    /// Positions driven through, world frame, one per LiDAR period (not in the JSON).
    #[serde(skip)]
    pub trace: Vec<Point2>,
    /// Every selection as the loop saw it (not in `results.json`: `vltgs bench-drive` writes
    /// one file per drive).
    #[serde(skip)]
    pub decision_trace: Vec<DecisionTrace>,
}

impl DriveRun {
    /// One line for a progress log.
    pub fn line(&self) -> String {
        format!(
            "{} seed {} | {}: {} {:.0} % of {:.1} m, {:.1} m in {:.1} s, failures {} (collision {}, off {} for {:.1} m, stuck {}, timeout {}), {:.1} s wall",
            self.route,
            self.seed,
            self.method,
            if self.arrived { "arrived," } else { "stopped at" },
            100.0 * self.completion,
            self.route_m,
            self.distance_m,
            self.time_s,
            self.failures.total(),
            self.failures.collision,
            self.failures.off_traversable,
            self.off_walkable_m,
            self.failures.stuck,
            self.failures.timeout,
            self.wall_s
        )
    }
}

/// The arc length, from the route's start, of the point of the polyline `route` closest to `p`.
pub(crate) fn progress_along(route: &[Point2], p: &Point2) -> f64 {
    let (mut best, mut best_d, mut walked) = (0.0, f64::INFINITY, 0.0);
    for w in route.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ab = b - a;
        let len = ab.norm();
        let t = if len > 1e-12 { ((p - a).dot(&ab) / (len * len)).clamp(0.0, 1.0) } else { 0.0 };
        let d = (a + ab * t - p).norm();
        if d < best_d {
            (best, best_d) = (walked + t * len, d);
        }
        walked += len;
    }
    best
}

pub(super) fn scored(
    route: &RouteSpec,
    method: &DriveMethod,
    route_m: f64,
    reference: &[Point2],
    start: Point2,
    r: DriveReport,
) -> DriveRun {
    let end = r.trace.last().copied().unwrap_or(start);
    let completion = if r.arrived {
        1.0
    } else {
        // Progress along the reference route from the start: where the end point projects
        // onto it. (A planner from the end point fails when the robot ended inside an
        // obstacle.)
        (progress_along(reference, &end) / route_m.max(1e-9)).clamp(0.0, 1.0)
    };
    DriveRun {
        route: route.name.clone(),
        scenario: route.scenario.name().into(),
        seed: route.seed,
        method: method.name(),
        route_m,
        arrived: r.arrived,
        completion,
        distance_m: r.distance_m,
        off_walkable_m: r.off_walkable_m,
        time_s: r.time_s,
        failures: FailureCounts::of(&r.failures, r.arrived),
        decisions: r.loop_report.decisions,
        fallbacks: r.loop_report.fallbacks,
        interventions: r.interventions,
        recoveries: r.loop_report.recoveries,
        looks: r.loop_report.looks,
        switches: r.loop_report.switches,
        wall_s: r.wall_s,
        causes: Vec::new(),
        statuses: StatusCounts::default(),
        trace: r.trace,
        decision_trace: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_the_arc_length_of_the_closest_point() {
        let route = [Point2::new(0.0, 0.0), Point2::new(10.0, 0.0), Point2::new(10.0, 10.0)];
        assert!((progress_along(&route, &Point2::new(4.0, 1.0)) - 4.0).abs() < 1e-12);
        assert!((progress_along(&route, &Point2::new(12.0, 6.0)) - 16.0).abs() < 1e-12);
        assert_eq!(progress_along(&route, &Point2::new(-3.0, 0.0)), 0.0);
    }
}
