//! A closed-loop drive in the simulator with the offline heuristic selector (2 s modelled VLM
//! latency): `cargo run --release -p vltgs-eval --example drive_corner -- [ROUTE_M]`

use std::sync::Arc;
use std::time::Duration;

use anyhow::Result;
use vltgs_eval::closed_loop::drive::{DriveOptions, cut_route, drive};
use vltgs_husky::{NoSink, Profile};
use vltgs_sim::{ScenarioKind, WorldConfig};
use vltgs_vlm::Heuristic;

fn main() -> Result<()> {
    let route: f64 = std::env::args().nth(1).map_or(Ok(30.0), |s| s.parse())?;
    let mut world = vltgs_sim::generate(ScenarioKind::Corner, 0, &WorldConfig::default())?;
    let route = cut_route(&mut world, route)?;
    let profile = Profile::husky();
    let generator = Arc::new(vltgs_cvae::Generator::embedded()?);
    let max = Duration::from_secs_f64(3.0 * route / profile.dwa.v_max + 30.0);
    let options = DriveOptions {
        latency: Duration::from_secs(2),
        max_time: max,
        goal_radius: 1.0,
        offer: vltgs_husky::Offer::for_profile(&profile),
        operator: false,
        learned: None,
    };
    let r = drive(world, &profile, generator, &Heuristic, &options, &mut NoSink)?;
    println!(
        "route {:.1} m: drove {:.1} m in {:.1} s (sim), arrived: {}, {} failures, {} decisions, {} ticks, {:.1} s wall",
        route,
        r.distance_m,
        r.time_s,
        r.arrived,
        r.failures.len(),
        r.loop_report.decisions,
        r.loop_report.ticks,
        r.wall_s
    );
    for f in &r.failures {
        println!("  {f:?}");
    }
    Ok(())
}
