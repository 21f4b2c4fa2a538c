//! `vltgs train --eval`: scores weights on held-out frames against the constant baselines.

use std::path::PathBuf;

use anyhow::Context;
use vltgs_candidates::ClearanceConfig;
use vltgs_cvae::Generator;
use vltgs_cvae::train::{EvalOptions, eval_markdown, evaluate_with_baselines, frame_obstacles};

use super::{TrainArgs, load_samples};

pub(super) fn run_eval(args: &TrainArgs) -> anyhow::Result<()> {
    let samples = load_samples(args)?;
    let load = |w: &PathBuf| Generator::load(w).with_context(|| format!("loading {}", w.display()));
    let trained = match &args.weights {
        Some(w) => load(w)?,
        None => Generator::embedded()?,
    };
    let opts = EvalOptions { coverage_threshold_m: args.coverage_threshold, ..EvalOptions::default() };
    let mut compare = Vec::new();
    for w in &args.compare {
        let name = w.file_name().map_or_else(|| w.display().to_string(), |f| f.to_string_lossy().into_owned());
        compare.push((name, load(w)?));
    }
    // The LiDAR clearance rows need each frame's scan, regenerated from its scene.
    let obstacles = match frame_obstacles(&samples) {
        Ok(o) => Some(o),
        Err(e) => {
            eprintln!("no LiDAR clearance rows: {e}");
            None
        }
    };
    let d = ClearanceConfig::default();
    let clearance = ClearanceConfig {
        target_m: args.clearance_target.unwrap_or(d.target_m),
        contact_m: args.clearance_contact.unwrap_or(d.contact_m),
        max_shift_m: args.clearance_max_shift.unwrap_or(d.max_shift_m),
        iterations: args.clearance_iterations.unwrap_or(d.iterations),
        max_detour: args.clearance_max_detour.unwrap_or(d.max_detour),
        ..d
    };
    let (rows, per_frame_ms) =
        evaluate_with_baselines(&trained, &compare, &samples, obstacles.as_deref(), &clearance, &opts)?;
    if args.json {
        let obj: serde_json::Map<String, serde_json::Value> =
            rows.iter().map(|r| (r.name.clone(), serde_json::to_value(r.report).unwrap_or_default())).collect();
        println!("{}", serde_json::Value::Object(obj));
        return Ok(());
    }
    let r0 = &rows[0].report;
    println!(
        "{} held-out frames, {} ground-truth paths, coverage threshold {} m (average Hausdorff), contact within {} m; {:.1} ms per frame",
        r0.frames, r0.truth_paths, opts.coverage_threshold_m, opts.half_width_m, per_frame_ms
    );
    print!("{}", eval_markdown(&rows));
    Ok(())
}
