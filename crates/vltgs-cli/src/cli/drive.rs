//! `vltgs drive`: the VL-TGS loop in closed loop in the simulator.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use vltgs_cvae::Generator;
use vltgs_eval::closed_loop::drive::{DriveOptions, cut_route, drive};
use vltgs_husky::log::DecisionLog;
use vltgs_husky::selector_setup;
use vltgs_husky::sim::DriveFailure;
use vltgs_sim::{ScenarioKind, WorldConfig};

use super::demo::{VlmArgs, load_profile};

/// Arguments of `vltgs drive`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Simulated time: the controller ticks at the profile's rate (20 Hz), LiDAR scans come at 10 Hz,\n\
camera images are rendered only when a query is prepared, and each answer is applied --latency-s\n\
after its frame (or after the selector's real latency when longer). The goal is given to the loop\n\
as a GPS fix. Failures are what would need a person: collisions (the footprint on ground that is\n\
not geometrically traversable), leaving semantically traversable ground, stuck (< 0.2 m in 10 s)."
)]
pub struct DriveArgs {
    /// Scenario: flower_bed, curb, crosswalk, corner, campus or paper_route (about 100 m round a building).
    #[arg(long, default_value = "corner")]
    scenario: String,
    /// Seed of the procedural world.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Route length, metres: the goal is moved along the reference route to this distance
    /// (the scenario's whole route when it is shorter).
    #[arg(long, default_value_t = 100.0)]
    route_length: f64,
    /// Modelled selector latency, seconds of simulated time.
    #[arg(long, default_value_t = 2.0)]
    latency_s: f64,
    /// Arrival radius around the goal, metres.
    #[arg(long, default_value_t = 1.0)]
    goal_radius: f64,
    /// Give up after this much simulated time, seconds (default: 3 x route / top speed + 30 s).
    #[arg(long)]
    max_time_s: Option<f64>,
    /// Also write the decision log (<out>/decisions.mcap).
    #[arg(long)]
    out: Option<PathBuf>,
    /// A robot profile TOML (default: the Husky).
    #[arg(long)]
    profile: Option<PathBuf>,
    #[command(flatten)]
    vlm: VlmArgs,
}

/// Runs `vltgs drive`.
pub fn run(args: &DriveArgs) -> Result<()> {
    if !(args.route_length.is_finite() && args.route_length > 0.0) {
        bail!("--route-length must be a positive number of metres, got {}", args.route_length);
    }
    if !(args.latency_s.is_finite() && args.latency_s >= 0.0) {
        bail!("--latency-s must be >= 0, got {}", args.latency_s);
    }
    let mut profile = load_profile(args.profile.as_ref())?;
    args.vlm.apply(&mut profile)?;
    let kind: ScenarioKind = args.scenario.parse().with_context(|| format!("--scenario {:?}", args.scenario))?;
    let mut world = vltgs_sim::generate(kind, args.seed, &WorldConfig::default())
        .with_context(|| format!("cannot generate {} with seed {}", kind.name(), args.seed))?;
    let route = cut_route(&mut world, args.route_length)?;
    if route + 1e-6 < args.route_length {
        println!(
            "{} seed {}: its route is {route:.1} m long, shorter than {:.0} m: driving all of it",
            kind.name(),
            args.seed,
            args.route_length
        );
    }
    let setup = selector_setup(&profile)?;
    let selector = setup.selector;
    let generator = Arc::new(Generator::embedded().context("cannot load the embedded trajectory generator")?);
    let max_time_s = args.max_time_s.unwrap_or(3.0 * route / profile.dwa.v_max + 30.0);
    if !(max_time_s.is_finite() && max_time_s > 0.0) {
        bail!("--max-time-s must be a positive number of seconds, got {max_time_s}");
    }
    let max_time = Duration::from_secs_f64(max_time_s);
    let latency = Duration::from_secs_f64(args.latency_s);
    let mut log = match &args.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
            let t0 = vltgs_io::sim::SIM_CLOCK_OFFSET_NS;
            Some(DecisionLog::create(
                dir.join("decisions.mcap"),
                t0,
                &profile.topics.command,
                profile.topics.command_stamped,
            )?)
        }
        None => None,
    };
    let mut none = vltgs_husky::NoSink;
    let sink: &mut dyn vltgs_husky::LoopSink = match log.as_mut() {
        Some(l) => l,
        None => &mut none,
    };
    let options = DriveOptions {
        latency,
        max_time,
        goal_radius: args.goal_radius,
        offer: vltgs_husky::Offer::for_profile(&profile),
        operator: false,
        learned: setup.learned,
    };
    let r = drive(world, &profile, generator, &selector, &options, sink)?;
    if let Some(l) = log {
        l.finish()?;
    }
    println!(
        "{} seed {}, route {:.1} m, selector {}: {} after {:.1} m in {:.1} s (simulated; {:.1} s of CPU wall time)",
        kind.name(),
        args.seed,
        route,
        selector.name(),
        if r.arrived { "arrived" } else { "did not arrive" },
        r.distance_m,
        r.time_s,
        r.wall_s
    );
    let count = |f: fn(&DriveFailure) -> bool| r.failures.iter().filter(|x| f(x)).count();
    println!(
        "failures: {} ({} collisions, {} left traversable ground, {} stuck > 10 s); {} decisions, {} fallbacks",
        r.failures.len(),
        count(|f| matches!(f, DriveFailure::Collision { .. })),
        count(|f| matches!(f, DriveFailure::LeftTraversable { .. })),
        count(|f| matches!(f, DriveFailure::Stuck { .. })),
        r.loop_report.decisions,
        r.loop_report.fallbacks
    );
    for f in &r.failures {
        let (what, at, p) = match f {
            DriveFailure::Collision { at_s, position } => ("collision", at_s, position),
            DriveFailure::LeftTraversable { at_s, position } => ("left traversable ground", at_s, position),
            DriveFailure::Stuck { at_s, position } => ("stuck", at_s, position),
        };
        println!("  {at:6.1} s  {what} at ({:.1}, {:.1}) m", p.x, p.y);
    }
    if let Some(dir) = &args.out {
        println!("decision log: {}", dir.join("decisions.mcap").display());
    }
    Ok(())
}
