//! `vltgs plan`: the VL-TGS loop on a recording, in real time, writing the decision log.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use vltgs_core::{GeoFix, Point2};
use vltgs_cvae::Generator;
use vltgs_husky::extrinsics::Extrinsics;
use vltgs_husky::log::DecisionLog;
use vltgs_husky::{
    Controller, Goal, GoalResolver, LoopConfig, Perception, ReplayRobot, ThreadedSink, run_realtime, selector_setup,
};
use vltgs_io::Recording;
use vltgs_io::preflight::{PlanInput, check_lidar_fits, recorded_goal};
use vltgs_vlm::PromptTemplate;

use super::demo::{VlmArgs, load_profile};

/// Arguments of `vltgs plan`.
#[derive(Debug, clap::Args)]
#[command(after_help = "The recording is replayed in real time (as `ros2 bag play`); the loop runs Algorithm 1 on\n\
every LiDAR frame and the selector re-prompts as soon as it answers. Without --goal or --goal-gps\n\
the goal is the recording's /goal/fix (the fixtures and `vltgs sim` write one). A metric goal is\n\
in the recording's odometry frame. The decision log (<out>/decisions.mcap) opens in Foxglove.")]
pub struct PlanArgs {
    /// The input recording: an MCAP file, a rosbag2 bag directory (of .db3 or .mcap files) or
    /// a .db3 file. The LiDAR topic may carry PointCloud2 or raw VelodyneScan packets.
    #[arg(long = "bag", visible_alias = "mcap")]
    bag: PathBuf,
    /// Goal in the odometry frame, metres, as X,Y.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true, conflicts_with = "goal_gps")]
    goal: Option<(f64, f64)>,
    /// Goal as a GNSS fix, degrees, as LAT,LON.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    goal_gps: Option<(f64, f64)>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// For a recording without odometry (e.g. a LiDAR-only bag): take the robot as standing
    /// still at the origin (zero velocity history), on a synthetic 50 Hz odometry topic.
    #[arg(long)]
    assume_still: bool,
    /// A robot profile TOML (default: the Husky).
    #[arg(long)]
    profile: Option<PathBuf>,
    #[command(flatten)]
    vlm: VlmArgs,
}

/// `X,Y` as two finite numbers (for `--goal` and `--goal-gps`).
pub fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [a, b] => match (a.parse::<f64>(), b.parse::<f64>()) {
            (Ok(a), Ok(b)) if a.is_finite() && b.is_finite() => Ok((a, b)),
            _ => Err(format!("{s:?} is not two numbers")),
        },
        _ => Err(format!("{s:?}: expected two comma-separated numbers")),
    }
}

/// Runs `vltgs plan`.
pub fn run(args: &PlanArgs) -> Result<()> {
    let mut profile = load_profile(args.profile.as_ref())?;
    args.vlm.apply(&mut profile)?;
    let name = args.bag.display().to_string();
    let rec = Recording::open(&args.bag).with_context(|| format!("cannot open {name}"))?;
    let PlanInput { recording: rec, topics, resolved, odometry } =
        PlanInput::open(rec, profile.topic_map(), args.assume_still, &name)?;
    println!(
        "{} ({}): LiDAR {}, odometry {odometry}, camera {}, GPS {}",
        args.bag.display(),
        rec.storage(),
        resolved.lidar,
        resolved.camera.as_deref().unwrap_or("none (frames are decided without the selector)"),
        resolved.gps.as_deref().unwrap_or("none"),
    );
    let extrinsics = Extrinsics::resolve(&rec, &resolved, &profile)?;
    extrinsics.apply(&mut profile);
    println!("{}", extrinsics.summary());
    let goal = match (args.goal, args.goal_gps) {
        (Some((x, y)), _) => Goal::Odom(Point2::new(x, y)),
        (None, Some((lat, lon))) => Goal::Gps(GeoFix::new(lat, lon, 0.0).context("--goal-gps")?),
        (None, None) => match recorded_goal(&rec)? {
            Some(fix) => Goal::Gps(fix),
            None => bail!("no --goal or --goal-gps, and the recording has no {}", vltgs_io::sim::GOAL_FIX_TOPIC),
        },
    };
    let replay = ReplayRobot::from_recording(&rec, &topics, &name)?.with_linger(0.5);
    let frames = replay.frames().len();
    let generator =
        profile.apply_lidar(Generator::embedded().context("cannot load the embedded trajectory generator")?)?;
    println!("{}", profile.lidar.describe(generator.range_image_config()));
    let generator = Arc::new(generator);
    if let Some(first) = replay.frames().first() {
        let scans: Vec<_> = first.scans.iter().map(|s| s.as_ref().clone()).collect();
        check_lidar_fits(&scans, first.stamp_s, generator.range_image_config(), profile.lidar.model.name(), &name)?;
    }
    let span = replay.frames().last().map_or(0.0, |f| f.stamp_s);
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let log_path = args.out.join("decisions.mcap");
    let log = DecisionLog::create(&log_path, replay.start_ns(), &topics.command, profile.topics.command_stamped)?
        .with_extrinsics(&extrinsics)?;
    let setup = selector_setup(&profile)?;
    let selector = setup.selector;
    let camera = extrinsics.camera_model(&profile)?;
    let perception = Perception::new(generator, &profile, PromptTemplate::default())?
        .with_camera(camera)?
        .with_learned(setup.learned.map(|l| l.with_camera(camera)));
    let mut controller = Controller::new(&profile)?;
    let config =
        LoopConfig::from_profile(&profile, Duration::from_secs_f64(span + 2.0 * profile.selector.deadline_s + 5.0));
    println!("{}: {frames} frames over {span:.1} s, selector {}", args.bag.display(), selector.name());
    let mut replay = replay;
    // The log is written on its own thread, off the control loop's; it is closed (and
    // readable) however the run ends.
    let mut sink = ThreadedSink::spawn(log, 4096)?;
    let result =
        run_realtime(&mut replay, perception, selector, GoalResolver::new(goal), &mut controller, &config, &mut sink);
    let (log, lost) = sink.finish()?;
    log.finish()?;
    let report = result.with_context(|| format!("the run stopped; decision log so far: {}", log_path.display()))?;
    println!(
        "{} decisions ({} applied, {} fallbacks, {} kept), {} control cycles at {:.1} Hz (longest gap {:.0} ms)",
        report.decisions,
        report.applied,
        report.fallbacks,
        report.kept,
        report.ticks,
        if report.duration_s > 0.0 { (report.ticks.saturating_sub(1)) as f64 / report.duration_s } else { 0.0 },
        report.max_tick_gap_s * 1e3
    );
    println!(
        "cycle start after its deadline: p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms; {} deadlines skipped; \
         {} faults (robot braked); dropped messages {:?}; log records lost {lost}",
        report.jitter.p50_s * 1e3,
        report.jitter.p99_s * 1e3,
        report.jitter.max_s * 1e3,
        report.missed_ticks,
        report.faults,
        report.dropped,
    );
    println!("decision log: {}", log_path.display());
    Ok(())
}
