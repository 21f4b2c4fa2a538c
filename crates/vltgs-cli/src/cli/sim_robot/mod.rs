//! `vltgs sim-robot`: a simulated Husky on ROS 2, for `vltgs run` without a robot (feature `ros2`).

use std::net::IpAddr;
use std::path::PathBuf;

use anyhow::{Context, Result};
use vltgs_core::Point2;
mod peer;

use peer::SimPeer;
use vltgs_sim::{ScenarioKind, WorldConfig};

use super::demo::load_profile;

/// Arguments of `vltgs sim-robot`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Publishes what a Husky would (odometry, PointCloud2, camera, GPS on the profile's topics, and\n\
the goal on /goal/fix) from a vltgs-sim world, and drives under the cmd_vel it hears, in real\n\
time, on 127.0.0.1 only. It ends when the robot has stood still within --goal-radius of the\n\
goal for a second, or after --max-time, and prints where the robot is. Ground truth: the\n\
simulator knows the world; `vltgs run` gets only the topics."
)]
pub struct SimRobotArgs {
    /// Scenario: flower-bed, curb, crosswalk, corner, campus or paper-route.
    #[arg(long, default_value = "campus")]
    scenario: String,
    /// World seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The goal this far straight ahead of the start pose, metres (default: the scenario's goal).
    #[arg(long)]
    goal_ahead: Option<f64>,
    /// Arrival radius, metres.
    #[arg(long, default_value_t = 1.0)]
    goal_radius: f64,
    /// DDS domain id (ROS_DOMAIN_ID).
    #[arg(long, default_value_t = 0)]
    domain: u16,
    /// Stop after this long, seconds.
    #[arg(long, default_value_t = 600.0)]
    max_time: f64,
    /// A robot profile TOML (default: the Husky): its topics and footprint.
    #[arg(long)]
    profile: Option<PathBuf>,
}

/// Runs `vltgs sim-robot`.
pub fn run(args: &SimRobotArgs) -> Result<()> {
    let profile = load_profile(args.profile.as_ref())?;
    let kind: ScenarioKind = args.scenario.parse()?;
    let world = vltgs_sim::generate(kind, args.seed, &WorldConfig::default())?;
    let goal = match args.goal_ahead {
        Some(d) if d.is_finite() && d > 0.0 => world.start_pose().transform_point(&Point2::new(d, 0.0)),
        Some(d) => anyhow::bail!("--goal-ahead must be a positive distance, got {d}"),
        None => world.goal(),
    };
    let max_time = super::seconds("max-time", args.max_time)?;
    let loopback = [IpAddr::from([127, 0, 0, 1])];
    let mut peer = SimPeer::connect(&profile, world, goal, args.domain, Some(&loopback))
        .context("cannot join DDS on 127.0.0.1")?;
    let fix = peer.goal_fix();
    println!(
        "simulated {} (seed {}) on ROS 2 domain {}, 127.0.0.1 only; goal {:.7},{:.7}",
        args.scenario, args.seed, args.domain, fix.latitude_deg, fix.longitude_deg
    );
    let r = peer.run(max_time, args.goal_radius)?;
    println!(
        "{}: {:.2} m from the goal, drove {:.1} m in {:.1} s, {} commands, {} simulator failures (ground truth)",
        if r.arrived { "arrived" } else { "stopped" },
        r.distance_to_goal_m,
        r.driven_m,
        r.seconds,
        r.commands,
        r.failures.len()
    );
    Ok(())
}
