//! The validation table of `vltgs train --eval`: the trained weights beside other weights, the
//! constant baselines, a random network and the label paths, each with and without the LiDAR
//! clearance step.

use std::fmt::Write as _;
use std::time::Instant;

use crate::{CvaeError, Generator};

use super::{
    EvalOptions, EvalReport, TrainingSample, best_straight_fan, evaluate, evaluate_constant, evaluate_generator,
    generate_with_swaps, mean_paths, swap_partner,
};

/// One row of the validation table.
#[derive(Debug, Clone)]
pub struct EvalRow {
    /// What was scored (`trained`, `constant: best straight fan (...)`, ...).
    pub name: String,
    /// Its figures.
    pub report: EvalReport,
    /// Whether it has scans to swap (the label paths do not: no sensitivity figure).
    pub has_sensitivity: bool,
}

/// Scores `trained` on `samples` beside `compare` (other weights, named), the two constant
/// baselines that ignore the scan (the best straight fan searched on these frames, and the mean
/// of `trained`'s own paths), a randomly initialised network, and the label paths (planned on
/// the true map, for scale). Gives the rows in that order, `trained` first, and the milliseconds
/// per generated frame of `trained`.
///
/// With `obstacles` (each frame's LiDAR obstacle points, [`super::frame_obstacles`]), the
/// trained paths, the best fan and the mean paths are also scored after the LiDAR clearance
/// step ([`vltgs_candidates::keep_clear`] with `clearance`), each row right after its plain one:
/// what the live loop offers, and how much of it the step alone gives a constant.
///
/// # Errors
/// Any generator or scoring error.
pub fn evaluate_with_baselines(
    trained: &Generator,
    compare: &[(String, Generator)],
    samples: &[TrainingSample],
    obstacles: Option<&[Vec<vltgs_core::Point2>]>,
    clearance: &vltgs_candidates::ClearanceConfig,
    opts: &EvalOptions,
) -> Result<(Vec<EvalRow>, f64), CvaeError> {
    // The paths (and the paths from the swapped scans, kept clear of the swapped-in frame's
    // obstacles) after the clearance step.
    let with_clearance = |paths: &[Vec<vltgs_core::Path2>],
                          swapped: Option<&[Vec<vltgs_core::Path2>]>,
                          obs: &[Vec<vltgs_core::Point2>]|
     -> Result<EvalReport, CvaeError> {
        let n = samples.len();
        let own = super::cleared(paths, obs, clearance)?;
        let partner: Vec<Vec<vltgs_core::Point2>> = (0..n).map(|i| obs[swap_partner(i, n)].clone()).collect();
        let swapped = match swapped {
            Some(s) => super::cleared(s, &partner, clearance)?,
            None => super::cleared(paths, &partner, clearance)?,
        };
        evaluate(&own, Some(&swapped), samples, opts)
    };
    let row = |name: String, report: EvalReport| EvalRow { name, report, has_sensitivity: true };
    let (k, n) = (trained.config().paths, trained.config().waypoints);
    let t0 = Instant::now();
    let (trained_paths, trained_swapped) = generate_with_swaps(trained, samples)?;
    // Every frame is generated twice: as is, and with another frame's scans.
    let per_frame_ms = t0.elapsed().as_secs_f64() * 1e3 / (2 * samples.len().max(1)) as f64;
    let mut rows = vec![row("trained".into(), evaluate(&trained_paths, Some(&trained_swapped), samples, opts)?)];
    if let Some(obs) = obstacles {
        rows.push(row(
            "trained + LiDAR clearance".into(),
            with_clearance(&trained_paths, Some(&trained_swapped), obs)?,
        ));
    }
    for (name, g) in compare {
        rows.push(row(format!("compare: {name}"), evaluate_generator(g, samples, opts)?.0));
    }
    let (fan, half, length) = best_straight_fan(samples, k, n, opts)?;
    let fan_name = format!("constant: best straight fan ({k} x {length:.0} m, ±{:.0}°)", half.to_degrees());
    rows.push(row(fan_name.clone(), evaluate_constant(&fan, samples, opts)?));
    if let Some(obs) = obstacles {
        let all = vec![fan.clone(); samples.len()];
        rows.push(row(format!("{fan_name} + LiDAR clearance"), with_clearance(&all, None, obs)?));
    }
    let mean = mean_paths(&trained_paths);
    rows.push(row("constant: mean of the trained paths".into(), evaluate_constant(&mean, samples, opts)?));
    if let Some(obs) = obstacles {
        let all = vec![mean.clone(); samples.len()];
        rows.push(row(
            "constant: mean of the trained paths + LiDAR clearance".into(),
            with_clearance(&all, None, obs)?,
        ));
    }
    let random = Generator::random(trained.config().clone(), 12345)?;
    rows.push(row("random init".into(), evaluate_generator(&random, samples, opts)?.0));
    let labels: Vec<Vec<vltgs_core::Path2>> = samples.iter().map(|s| s.paths.clone()).collect();
    rows.push(EvalRow {
        name: "ground truth: the label paths (true map)".into(),
        report: evaluate(&labels, None, samples, opts)?,
        has_sensitivity: false,
    });
    Ok((rows, per_frame_ms))
}

/// The validation table as Markdown, one row per [`EvalRow`].
pub fn eval_markdown(rows: &[EvalRow]) -> String {
    let mut t = String::from(
        "| generator | traversability | coverage | matched distance | diversity | obstacle contact | scan sensitivity | spread |\n|---|---|---|---|---|---|---|---|\n",
    );
    for EvalRow { name, report: r, has_sensitivity } in rows {
        let sensitivity = if *has_sensitivity { format!("{:.2} m", r.scan_sensitivity_m) } else { "–".into() };
        let _ = writeln!(
            t,
            "| {name} | {:.1} % | {:.1} % | {:.2} m | {:.2} m | {:.1} % | {sensitivity} | {:.2} m |",
            100.0 * r.traversability,
            100.0 * r.coverage,
            r.matched_distance_m,
            r.diversity_m,
            100.0 * r.obstacle_contact,
            r.spread_m
        );
    }
    t
}
