//! `vltgs run`: the VL-TGS loop on a live robot over ROS 2 (feature `ros2`).

use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail};
use vltgs_core::{GeoFix, Point2};
use vltgs_cvae::Generator;
use vltgs_husky::log::DecisionLog;
use vltgs_husky::ros2::Ros2Robot;
use vltgs_husky::{Controller, Goal, GoalResolver, LoopConfig, Perception, ThreadedSink, run_realtime, selector_setup};
use vltgs_vlm::PromptTemplate;

use super::demo::{VlmArgs, load_profile};
use super::plan::parse_pair;

/// Arguments of `vltgs run`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Drives a robot over ROS 2 (pure-Rust DDS, no ROS install): the profile's LiDAR, odometry,\n\
camera and GPS topics in, cmd_vel out. The run ends at the goal (within --goal-radius), on\n\
Ctrl-C (a zero twist first, repeated for 0.5 s), or when a watchdog fault lasts (see the\n\
profile's [watchdog]); every exit stops the robot.\n\
\n\
Networking: by default DDS stays on 127.0.0.1 (a simulated robot on this machine: `vltgs\n\
sim-robot`). --ros-interface IP joins the network of that interface (repeatable; `all` joins\n\
every interface, as ROS 2 does). RustDDS's filter restricts discovery multicast and the\n\
advertised locators, not the unicast sockets it opens: on a shared network protect the robot\n\
with SROS2 or a firewall as well.")]
pub struct RunArgs {
    /// Goal in the odometry frame, metres, as X,Y.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true, group = "goal_source")]
    goal: Option<(f64, f64)>,
    /// Goal as a GNSS fix, degrees, as LAT,LON.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true, group = "goal_source")]
    goal_gps: Option<(f64, f64)>,
    /// Wait for the goal as a sensor_msgs/NavSatFix on this topic (e.g. /goal/fix).
    #[arg(long, group = "goal_source")]
    goal_topic: Option<String>,
    /// The run ends once the goal is this close, metres.
    #[arg(long, default_value_t = 1.0)]
    goal_radius: f64,
    /// DDS domain id (ROS_DOMAIN_ID).
    #[arg(long, default_value_t = 0)]
    domain: u16,
    /// Join DDS on the interface with this address (repeatable; `all`: every interface).
    #[arg(long = "ros-interface")]
    ros_interface: Vec<String>,
    /// Output directory for the decision log.
    #[arg(long)]
    out: PathBuf,
    /// Stop after this long, seconds.
    #[arg(long, default_value_t = 600.0)]
    max_time: f64,
    /// A robot profile TOML (default: the Husky).
    #[arg(long)]
    profile: Option<PathBuf>,
    #[command(flatten)]
    vlm: VlmArgs,
}

/// The interfaces to join: loopback unless told otherwise; `None` is every interface.
fn interfaces(args: &[String]) -> Result<Option<Vec<IpAddr>>> {
    if args.is_empty() {
        return Ok(Some(vec![IpAddr::from([127, 0, 0, 1])]));
    }
    if args.iter().any(|a| a == "all") {
        return Ok(None);
    }
    args.iter()
        .map(|a| a.parse::<IpAddr>().with_context(|| format!("--ros-interface {a:?} is not an IP address or `all`")))
        .collect::<Result<Vec<_>>>()
        .map(Some)
}

/// Runs `vltgs run`.
pub fn run(args: &RunArgs) -> Result<()> {
    if !(args.goal_radius.is_finite() && args.goal_radius > 0.0 && args.goal_radius <= 100.0) {
        bail!("--goal-radius must be in (0, 100] m, got {}", args.goal_radius);
    }
    if args.goal.is_none() && args.goal_gps.is_none() && args.goal_topic.is_none() {
        bail!("give the goal: --goal X,Y, --goal-gps LAT,LON or --goal-topic TOPIC");
    }
    let max_time = super::seconds("max-time", args.max_time)?;
    let mut profile = load_profile(args.profile.as_ref())?;
    args.vlm.apply(&mut profile)?;
    let nets = interfaces(&args.ros_interface)?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)).context("cannot install the Ctrl-C handler")?;
    let mut robot = Ros2Robot::connect(&profile, args.domain, nets.as_deref())?.with_stop_flag(stop.clone());
    let goal = match (args.goal, args.goal_gps, &args.goal_topic) {
        (Some((x, y)), _, _) => Goal::Odom(Point2::new(x, y)),
        (_, Some((lat, lon)), _) => Goal::Gps(GeoFix::new(lat, lon, 0.0).context("--goal-gps")?),
        (_, _, Some(topic)) => {
            println!("waiting for the goal on {topic} ...");
            Goal::Gps(robot.wait_for_goal(topic, Duration::from_secs(60))?)
        }
        _ => unreachable!("checked above"),
    };
    if stop.load(Ordering::SeqCst) {
        bail!("stopped by the operator before the run started");
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let log_path = args.out.join("decisions.mcap");
    let start_ns = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64);
    let log = DecisionLog::create(&log_path, start_ns, &profile.topics.command, profile.topics.command_stamped)?;
    let setup = selector_setup(&profile)?;
    let selector = setup.selector;
    let generator =
        Arc::new(profile.apply_lidar(Generator::embedded().context("cannot load the embedded trajectory generator")?)?);
    let perception = Perception::new(generator, &profile, PromptTemplate::default())?.with_learned(setup.learned);
    let mut controller = Controller::new(&profile)?;
    let config = LoopConfig { arrival_radius_m: args.goal_radius, ..LoopConfig::from_profile(&profile, max_time) };
    let where_ = match &nets {
        Some(n) => format!("{n:?} only"),
        None => "every interface".into(),
    };
    println!("driving over ROS 2 (domain {}, {where_}), selector {}, goal {goal:?}", args.domain, selector.name());
    let mut sink = ThreadedSink::spawn(log, 4096)?;
    let result =
        run_realtime(&mut robot, perception, selector, GoalResolver::new(goal), &mut controller, &config, &mut sink);
    let (log, lost) = sink.finish()?;
    log.finish()?;
    let report = result.with_context(|| format!("the run stopped the robot; decision log: {}", log_path.display()))?;
    let end = if report.arrived {
        "arrived at the goal"
    } else if report.operator_stop {
        "stopped by the operator"
    } else {
        "time limit reached"
    };
    println!(
        "{end} after {:.1} s: {} decisions ({} applied, {} fallbacks, {} kept), {} control cycles, \
         {} deadlines skipped, cycle start p99 {:.1} ms, {} faults, dropped {:?}, messages received {:?} \
         (lidar, odometry, camera, gps), log records lost {lost}",
        report.duration_s,
        report.decisions,
        report.applied,
        report.fallbacks,
        report.kept,
        report.ticks,
        report.missed_ticks,
        report.jitter.p99_s * 1e3,
        report.faults,
        report.dropped,
        robot.received(),
    );
    println!("decision log: {}", log_path.display());
    Ok(())
}
