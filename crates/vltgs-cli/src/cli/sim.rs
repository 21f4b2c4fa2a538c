//! `vltgs sim`: a simulated scene as a standard ROS 2 recording (MCAP, CDR, `ros2msg` schemas).

use anyhow::{Context, Result};
use std::path::PathBuf;
use vltgs_io::{RecordingWriter, TopicMap};
use vltgs_sim::{FrameOptions, ScenarioKind, WorldConfig};

/// Arguments of `vltgs sim`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Topics: /velodyne_points (3 scans), /odometry/filtered (10 samples at 10 Hz),\n\
/camera/color/image_raw/compressed + /camera/color/camera_info, /gps/fix, /goal/fix, /reference_path.\n\
Open the file in Foxglove, or play it with `ros2 bag play`.")]
pub struct SimArgs {
    /// Scenario: flower_bed, curb, crosswalk, corner, campus or paper_route.
    #[arg(long, value_parser = parse_scenario)]
    scenario: ScenarioKind,
    /// Seed of the procedural world (the same seed gives the same scene).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output MCAP file.
    #[arg(long)]
    out: PathBuf,
    /// Leave out the camera image (faster).
    #[arg(long)]
    no_image: bool,
    /// Prefix every topic with this namespace (e.g. a200_0000).
    #[arg(long)]
    namespace: Option<String>,
}

fn parse_scenario(s: &str) -> Result<ScenarioKind, String> {
    s.parse::<ScenarioKind>().map_err(|e| e.to_string())
}

/// Runs `vltgs sim`.
pub fn run(args: &SimArgs) -> Result<()> {
    let world = vltgs_sim::generate(args.scenario, args.seed, &WorldConfig::default())
        .with_context(|| format!("cannot generate {} with seed {}", args.scenario.name(), args.seed))?;
    let opts = FrameOptions { image: !args.no_image, ..FrameOptions::default() };
    let frame = world
        .frame(world.start_pose(), &world.approach_velocities(), 0.0, &opts)
        .context("cannot simulate the start frame")?;
    let topics = match &args.namespace {
        Some(ns) => TopicMap::husky().with_namespace(ns),
        None => TopicMap::husky(),
    };
    let mut w = RecordingWriter::create(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let n = vltgs_io::sim::write_frame(&mut w, &frame, &topics)?;
    w.finish().with_context(|| format!("cannot finish {}", args.out.display()))?;
    println!(
        "wrote {} ({} messages): {} seed {}, {} LiDAR points in the last scan, goal {:.1} m away",
        args.out.display(),
        n,
        args.scenario.name(),
        args.seed,
        frame.scans.last().map_or(0, |s| s.cloud.len()),
        frame.goal.coords.norm()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_names() {
        assert_eq!(parse_scenario("crosswalk").unwrap(), ScenarioKind::Crosswalk);
        assert_eq!(parse_scenario("Flower-Bed").unwrap(), ScenarioKind::FlowerBed);
        assert_eq!(parse_scenario("flowerbed").unwrap(), ScenarioKind::FlowerBed);
        assert!(parse_scenario("moon").is_err());
    }
}
