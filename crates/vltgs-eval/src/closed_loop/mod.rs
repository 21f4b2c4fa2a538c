//! The closed-loop benchmark, the paper's Table II in simulation: every method drives the same
//! routes ([`default_routes`]) from start to goal with the 20 Hz DWA and its selector, as in [`drive`](drive::drive), and
//! is scored on what would need a person (collisions, leaving traversable ground, getting
//! stuck, not arriving in time), distance, time and route completion.
//!
//! ```no_run
//! use std::sync::Arc;
//! use vltgs_eval::closed_loop::{BenchDrive, DriveMethod, default_routes};
//! use vltgs_husky::Profile;
//!
//! let generator = Arc::new(vltgs_cvae::Generator::embedded()?);
//! let bench = BenchDrive::new(Profile::husky(), generator);
//! let methods = [DriveMethod::MtgHeuristic, DriveMethod::VltgsHeuristic, DriveMethod::VltgsOracle];
//! let runs = bench.run(&default_routes(&[0, 1]), &methods, |run| println!("{}", run.line()))?;
//! let summary = vltgs_eval::closed_loop::summarise(&runs);
//! println!("{}", vltgs_eval::closed_loop::table_markdown(&summary, bench.settings()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! | method | candidates | offered to the selector | selector |
//! |---|---|---|---|
//! | `MTG (heuristic)` | the CVAE's K = 5 paths of the current frame (t = 1) | all of them (MTG does not look at the camera) | shortest to the goal |
//! | `VL-TGS (heuristic)` | Algorithm 1: the last t = 2 generations pooled, de-duplicated, ordered | those in the camera's view, numbered as drawn | shortest to the goal |
//! | `VL-TGS (oracle)` | as above | as above | **ground truth** ([`GroundTruthOracle`]): the ceiling of a perfect selector |
//! | `VL-TGS (vlm: NAME)` | as above | as above | the VLM behind [`DriveMethod::Selector`] |
//!
//! What the methods get is what a robot has (scans, camera, odometry, a GPS goal); only the
//! oracle reads ground truth, and its rows say so. The simulated robot's odometry is its true
//! pose (the simulator has no odometry drift model in closed loop yet): pooling and tracking
//! run on exact odometry, for every method alike.

mod convoi;
pub mod drive;
mod oracle;
mod picture;
mod routes;
mod run;
mod summary;
mod trace;

use std::sync::Arc;
use std::time::Duration;

use rayon::prelude::*;
use serde::Serialize;
use vltgs_sim::{World, WorldConfig};
use vltgs_vlm::{Heuristic, Selector};

pub use convoi::ConvoiGenerator;
pub use oracle::{GroundTruthOracle, OFF_WALKABLE_COST, TRAVERSABILITY_TOLERANCE, progress_pick, route_pick};

pub use picture::route_picture;
pub use routes::{ROUTE_SCENARIOS, RouteSpec, default_routes};
pub(crate) use run::progress_along;
use run::scored;
pub use run::{DriveRun, FailureCounts};
pub use summary::{MethodSummary, cause_table_markdown, summarise, table_markdown};
pub use trace::{Cause, CauseRecord, DecisionTrace, DriveFacts, PROGRESS_MARGIN_M, StatusCounts, TraceSink, classify};

use drive::{DriveOptions, cut_route, drive};
use vltgs_husky::{FrameSelector, Offer, Profile, TrajectoryGenerator};

use crate::EvalError;

/// Who drives: a generator, what is offered, a selector.
#[derive(Clone)]
pub enum DriveMethod {
    /// MTG: the current generation only, every candidate offered, shortest to the goal.
    MtgHeuristic,
    /// VL-TGS with the offline shortest-to-goal selector (no VLM).
    VltgsHeuristic,
    /// VL-TGS with the ground-truth oracle: the ceiling.
    VltgsOracle,
    /// VL-TGS with the walkable-ground model's pick ([`vltgs_walkable::LearnedSelector`]: the
    /// most walkable footprint on the camera image, ties by goal order; no ground truth).
    VltgsLearned,
    /// The CoNVOI-style baseline ([`ConvoiGenerator`]: marks on rings, joined by straight
    /// lines), the current frame's candidates, shortest to the goal (the paper's CoNVOI asks a
    /// VLM; offline, the heuristic stands in).
    ConvoiHeuristic,
    /// VL-TGS with any selector (a VLM): `label` names it in the rows (`vlm: gpt-4o`).
    Selector {
        /// What the rows call the selector.
        label: String,
        /// The selector.
        selector: Arc<dyn Selector>,
    },
}

impl std::fmt::Debug for DriveMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl DriveMethod {
    /// The row's name: the method and, in brackets, who chose.
    pub fn name(&self) -> String {
        match self {
            DriveMethod::MtgHeuristic => "MTG (heuristic)".into(),
            DriveMethod::VltgsHeuristic => "VL-TGS (heuristic)".into(),
            DriveMethod::VltgsOracle => "VL-TGS (oracle: ground truth)".into(),
            DriveMethod::VltgsLearned => "VL-TGS (learned)".into(),
            DriveMethod::ConvoiHeuristic => "CoNVOI-style (heuristic)".into(),
            DriveMethod::Selector { label, .. } => format!("VL-TGS ({label})"),
        }
    }

    /// Whether the method reads the simulator's ground truth.
    pub fn uses_ground_truth(&self) -> bool {
        matches!(self, DriveMethod::VltgsOracle)
    }
}

/// The settings every drive shares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DriveSettings {
    /// Modelled selector latency, seconds of simulated time (answers are applied this long
    /// after their frame).
    pub latency_s: f64,
    /// Arrived within this distance of the goal, metres.
    pub goal_radius_m: f64,
    /// Time limit: `time_factor` x route / top speed + `time_margin_s`.
    pub time_factor: f64,
    /// See `time_factor`, seconds.
    pub time_margin_s: f64,
    /// How failures are counted.
    pub protocol: Protocol,
    /// How the ground-truth oracle ranks the candidates.
    pub oracle: OracleRanking,
}

/// How failures are counted (both are in docs/BENCHMARK.md's Table II).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// (a) No help: a failure is counted and the drive goes on from where it is.
    #[default]
    NoHelp,
    /// (b) The paper's: after each failure an operator puts the robot back on the reference
    /// route ([`vltgs_husky::sim::Intervention`]); every failure is one intervention.
    Interventions,
}

/// How [`GroundTruthOracle`] ranks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OracleRanking {
    /// Traversability, then progress along the remaining route ([`route_pick`]): the default
    /// until 24 December; a path wholly on walkable ground beats one that turns the route's
    /// corner over a metre of grass, and on the corner route that led into a dead end.
    Route,
    /// Progress along the remaining route less the metres off it and off walkable ground, in
    /// one cost ([`progress_pick`]): a path that goes back along a walkable sidewalk does not
    /// beat one that turns the route's corner over a kerb ramp. The default.
    #[default]
    Progress,
    /// Traversability, then Fréchet distance to the route (Table I's
    /// [`vltgs_metrics::oracle_pick`]; the closed-loop oracle before issue 32).
    Frechet,
}

impl Default for DriveSettings {
    /// 2 s latency (the paper's VLM: 2-4 s), 1 m goal radius, 3 x the route at top speed + 30 s,
    /// no help, the oracle ranking by progress along the route in one cost.
    fn default() -> Self {
        DriveSettings {
            latency_s: 2.0,
            goal_radius_m: 1.0,
            time_factor: 3.0,
            time_margin_s: 30.0,
            protocol: Protocol::NoHelp,
            oracle: OracleRanking::Progress,
        }
    }
}

/// Everything a run of the benchmark measured, as `results.json` holds it.
#[derive(Debug, Clone, Serialize)]
pub struct BenchDriveResults {
    /// The shared settings.
    pub settings: DriveSettings,
    /// Where pooling and tracking got their poses.
    pub odometry: &'static str,
    /// The routes driven.
    pub routes: Vec<RouteSpec>,
    /// Per route group and method, then per method over all routes.
    pub summaries: Vec<MethodSummary>,
    /// Every drive.
    pub runs: Vec<DriveRun>,
}

impl BenchDriveResults {
    /// Collects the results of `runs` on `routes`.
    pub fn new(settings: DriveSettings, routes: Vec<RouteSpec>, runs: Vec<DriveRun>) -> Self {
        BenchDriveResults {
            settings,
            odometry: "exact: the simulator's true pose, for every method",
            routes,
            summaries: summarise(&runs),
            runs,
        }
    }
}

/// The closed-loop benchmark: a profile, a generator and the shared settings.
pub struct BenchDrive {
    profile: Profile,
    generator: Arc<dyn TrajectoryGenerator>,
    settings: DriveSettings,
}

impl BenchDrive {
    /// The benchmark of `profile` with `generator`, default settings.
    pub fn new(profile: Profile, generator: Arc<dyn TrajectoryGenerator>) -> Self {
        BenchDrive { profile, generator, settings: DriveSettings::default() }
    }

    /// Replaces the settings.
    ///
    /// # Errors
    /// [`EvalError::Argument`] naming the setting that is not a finite non-negative number
    /// (or, for the goal radius and time factor, not positive).
    pub fn with_settings(mut self, settings: DriveSettings) -> Result<Self, EvalError> {
        let check = |key: &'static str, v: f64, positive: bool| {
            if v.is_finite() && (v > 0.0 || (!positive && v == 0.0)) {
                Ok(())
            } else {
                Err(EvalError::Argument {
                    what: key,
                    value: v.to_string(),
                    expected: if positive { "a finite number > 0" } else { "a finite number >= 0" },
                })
            }
        };
        check("latency (s)", settings.latency_s, false)?;
        check("goal radius (m)", settings.goal_radius_m, true)?;
        check("time factor", settings.time_factor, true)?;
        check("time margin (s)", settings.time_margin_s, false)?;
        self.settings = settings;
        Ok(self)
    }

    /// The settings.
    pub fn settings(&self) -> &DriveSettings {
        &self.settings
    }

    /// Drives every method on every route (in parallel on rayon's pool), calling `progress`
    /// after each drive; gives the runs in route, then method order.
    ///
    /// # Errors
    /// A world that cannot be generated, a route that cannot be planned, a loop error.
    pub fn run(
        &self,
        routes: &[RouteSpec],
        methods: &[DriveMethod],
        progress: impl Fn(&DriveRun) + Sync,
    ) -> Result<Vec<DriveRun>, EvalError> {
        let jobs: Vec<(&RouteSpec, &DriveMethod)> =
            routes.iter().flat_map(|r| methods.iter().map(move |m| (r, m))).collect();
        jobs.par_iter()
            .map(|(route, method)| {
                let run = self.drive_one(route, method)?;
                progress(&run);
                Ok(run)
            })
            .collect()
    }

    /// The world of `route`, its goal moved to the route's length; gives the world and the
    /// route's length.
    ///
    /// # Errors
    /// A world that cannot be generated or planned.
    pub fn world(&self, route: &RouteSpec) -> Result<(World, f64), EvalError> {
        let mut world = vltgs_sim::generate(route.scenario, route.seed, &WorldConfig::default())?;
        let length = match route.length_m {
            Some(l) => cut_route(&mut world, l)?,
            None => cut_route(&mut world, f64::INFINITY)?,
        };
        Ok((world, length))
    }

    /// Drives one method on one route.
    ///
    /// # Errors
    /// As [`BenchDrive::run`].
    pub fn drive_one(&self, route: &RouteSpec, method: &DriveMethod) -> Result<DriveRun, EvalError> {
        let (world, route_m) = self.world(route)?;
        let mut profile = self.profile.clone();
        let mut offer = Offer::for_profile(&profile);
        let mut generator = self.generator.clone();
        let oracle;
        let learned;
        let mut scorer = None;
        let selector: &dyn FrameSelector = match method {
            DriveMethod::MtgHeuristic => {
                profile.candidates.generations = 1;
                offer = Offer::All;
                &Heuristic
            }
            DriveMethod::VltgsHeuristic => &Heuristic,
            DriveMethod::ConvoiHeuristic => {
                profile.candidates.generations = 1;
                offer = Offer::All;
                generator = Arc::new(ConvoiGenerator::new(&profile)?);
                &Heuristic
            }
            DriveMethod::VltgsOracle => {
                oracle = GroundTruthOracle::new(world.clone()).with_ranking(self.settings.oracle);
                &oracle
            }
            DriveMethod::VltgsLearned => {
                // one per drive: the drives run in parallel and each keeps its own frames' scores
                learned = vltgs_husky::learned_selector(&profile)?;
                scorer = Some(learned.clone());
                &learned
            }
            DriveMethod::Selector { selector, .. } => {
                if profile.selector.fallback == vltgs_husky::SelectorFallback::Learned {
                    scorer = Some(vltgs_husky::learned_selector(&profile)?);
                }
                selector
            }
        };
        let s = &self.settings;
        let max_time = Duration::from_secs_f64(s.time_factor * route_m / profile.dwa.v_max + s.time_margin_s);
        let options = DriveOptions {
            latency: Duration::from_secs_f64(s.latency_s),
            max_time,
            goal_radius: s.goal_radius_m,
            offer,
            operator: s.protocol == Protocol::Interventions,
            learned: scorer,
        };
        // The reference route from the start, for completion: planned before the world moves
        // into the drive, rather than keeping a copy of the whole world to plan it after.
        let start = world.start_pose().translation();
        let reference = world.reference_path_world(&start)?;
        let goal = world.goal();
        let mut sink = TraceSink::new(profile.camera_model()?.intrinsics().hfov());
        let report = drive(world, &profile, generator, selector, &options, &mut sink)?;
        let facts = DriveFacts {
            sink: &sink,
            failures: &report.failures,
            arrived: report.arrived,
            trace: &report.trace,
            goal,
            end_s: report.loop_report.duration_s,
        };
        let causes = classify(&facts);
        let mut run = scored(route, method, route_m, &reference, start, report);
        run.causes = causes;
        run.statuses = sink.status_counts();
        run.decision_trace = sink.decisions;
        Ok(run)
    }
}
