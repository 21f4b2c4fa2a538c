//! A closed-loop drive in the simulator, scored as the paper's real-robot table: failures that
//! would need a person, distance and time.

use std::sync::Arc;
use std::time::{Duration, Instant};

use vltgs_core::{Path2, Point2};
use vltgs_sim::World;
use vltgs_vlm::PromptTemplate;

use vltgs_husky::sim::{DriveFailure, SimRobot};
use vltgs_husky::{
    Controller, FrameSelector, Goal, GoalResolver, LoopConfig, LoopReport, LoopSink, Offer, Perception, Profile,
    TrajectoryGenerator, run_simulated,
};

use crate::EvalError;

/// How a drive went.
#[derive(Debug, Clone)]
pub struct DriveReport {
    /// Length of the route asked for (the reference path to the goal), metres.
    pub route_m: f64,
    /// Distance driven, metres.
    pub distance_m: f64,
    /// Of it, metres driven with the centre off semantically traversable ground.
    pub off_walkable_m: f64,
    /// Simulated time, seconds.
    pub time_s: f64,
    /// Whether the goal was reached (within the goal radius).
    pub arrived: bool,
    /// Failures, in order.
    pub failures: Vec<DriveFailure>,
    /// Operator interventions ([`DriveOptions::operator`]), one per failure.
    pub interventions: usize,
    /// The loop's totals.
    pub loop_report: LoopReport,
    /// Wall-clock time of the run, seconds.
    pub wall_s: f64,
    /// The positions driven through, world frame.
    pub trace: Vec<Point2>,
}

/// Moves the world's goal along its reference route to `route_length` metres from the start
/// when the route is longer; gives the route's length then.
pub fn cut_route(world: &mut World, route_length: f64) -> Result<f64, EvalError> {
    let route = world.reference_path_world(&world.start_pose().translation())?;
    let path = Path2::new(route)?;
    let total = path.length();
    if route_length < total {
        let goal = vltgs_metrics::path::point_at(&path, route_length)?;
        world.set_goal(goal)?;
        return Ok(route_length);
    }
    Ok(total)
}

/// Limits of a drive.
#[derive(Debug, Clone)]
pub struct DriveOptions {
    /// Modelled selector latency (simulated time).
    pub latency: Duration,
    /// Give up after this much simulated time.
    pub max_time: Duration,
    /// Arrived within this distance of the goal, metres.
    pub goal_radius: f64,
    /// Which candidates the selector is offered (the live loop's, [`Offer::for_profile`], unless
    /// the selector ignores the image).
    pub offer: Offer,
    /// An operator puts the robot back on the reference route after each failure
    /// ([`vltgs_husky::sim::Intervention`], the paper's protocol).
    pub operator: bool,
    /// The walkable-ground scorer the perception runs on every prepared frame
    /// ([`Perception::with_learned`]): the selector itself when it is this
    /// [`vltgs_walkable::LearnedSelector`], else the loop's fallback; `None`: none.
    pub learned: Option<vltgs_walkable::LearnedSelector>,
}

/// Drives `world` from its start to its goal (given to the loop as a GPS fix) with `selector`.
pub fn drive(
    world: World,
    profile: &Profile,
    generator: Arc<dyn TrajectoryGenerator>,
    selector: &dyn FrameSelector,
    options: &DriveOptions,
    sink: &mut dyn LoopSink,
) -> Result<DriveReport, EvalError> {
    let started = Instant::now();
    let goal = GoalResolver::new(Goal::Gps(world.goal_fix()));
    let mut goal = goal;
    let route = world.reference_path_world(&world.start_pose().translation())?;
    let route_m = Path2::new(route.clone())?.length();
    let mut robot = SimRobot::new(world, profile.dwa.footprint, options.goal_radius);
    if options.operator {
        robot = robot.with_operator(route);
    }
    let mut perception = Perception::new(generator, profile, PromptTemplate::default())?
        .with_offer(options.offer)
        .with_learned(options.learned.clone());
    let mut controller = Controller::new(profile)?;
    let config =
        LoopConfig { simulated_latency: options.latency, ..LoopConfig::from_profile(profile, options.max_time) };
    let loop_report = run_simulated(&mut robot, &mut perception, selector, &mut goal, &mut controller, &config, sink)?;
    Ok(DriveReport {
        route_m,
        distance_m: robot.distance(),
        off_walkable_m: robot.off_distance(),
        time_s: robot.arrived_at().unwrap_or(loop_report.duration_s),
        arrived: robot.arrived_at().is_some(),
        failures: robot.failures().to_vec(),
        interventions: robot.interventions().len(),
        loop_report,
        wall_s: started.elapsed().as_secs_f64(),
        trace: robot.trace().to_vec(),
    })
}
