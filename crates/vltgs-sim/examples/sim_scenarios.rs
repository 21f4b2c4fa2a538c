//! Writes, for each benchmark scenario (and a campus), the camera image, the top-down picture
//! and the LiDAR range image of the initial frame as PNGs.
//!
//! `cargo run -p vltgs-sim --release --example sim_scenarios -- --out DIR [--seed N] [--hd]`
//! (`--hd`: the camera preset at its full 1280x720 instead of 640x360)

use anyhow::{Context, bail};
use std::path::PathBuf;
use std::time::Instant;
use vltgs_sim::{Camera, ScenarioKind, WorldConfig, generate, render_frame, render_range_image};

fn main() -> anyhow::Result<()> {
    let mut out: Option<PathBuf> = None;
    let mut seed = 1u64;
    let mut config = WorldConfig::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = Some(args.next().context("--out needs a directory")?.into()),
            "--seed" => seed = args.next().context("--seed needs a number")?.parse()?,
            "--hd" => config.camera = Camera::default().resized(1280, 720)?,
            "-h" | "--help" => {
                println!("usage: sim_scenarios --out DIR [--seed N] [--hd]");
                return Ok(());
            }
            other => bail!("unknown argument {other:?}"),
        }
    }
    let out = out.context("missing --out DIR")?;
    std::fs::create_dir_all(&out)?;
    for kind in ScenarioKind::BENCHMARK.into_iter().chain([ScenarioKind::Campus]) {
        let t0 = Instant::now();
        let world = generate(kind, seed, &config)?;
        let t1 = Instant::now();
        let frame = world.initial_frame()?;
        let t2 = Instant::now();
        let name = kind.name();
        frame.image.save(out.join(format!("{name}_camera.png")))?;
        render_frame(&frame).save(out.join(format!("{name}_topdown.png")))?;
        render_range_image(&frame.scans[2], 6).save(out.join(format!("{name}_range.png")))?;
        println!(
            "{name:>10}: seed {seed}, {} primitives, goal ({:.1}, {:.1}) m in the robot frame, reference {:.1} m, {} points; world {:.0} ms, frame {:.0} ms",
            world.primitive_count(),
            frame.goal.x,
            frame.goal.y,
            frame.reference_path.length(),
            frame.scans[2].cloud.len(),
            (t1 - t0).as_secs_f64() * 1e3,
            (t2 - t1).as_secs_f64() * 1e3,
        );
    }
    println!("wrote PNGs to {}", out.display());
    Ok(())
}
